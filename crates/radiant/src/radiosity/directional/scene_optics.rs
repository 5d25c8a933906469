//! The directional optics of a render [`Scene`]: which materials the
//! non-Lambertian group reflects (ideal mirrors by Eq. 10, isotropic
//! glossy models through reflectance hemispheres, Hall & Rushmeier 1993)
//! and which stay with their diffuse part ([`crate::radiosity::DiffuseOptics`]).

use super::{HemisphereResolution, Reflection, SurfaceOptics};
use crate::material::Material;
use crate::radiosity::DiffuseOptics;
use crate::scene::Scene;

/// Largest reflectance a directional surface gets in the radiosity scene
/// (which needs ρ < 1): its display ambient and energy estimates only.
const MAX_REFLECTANCE: f64 = 0.999;

/// Per surface of `scene`, the optics the directional solver uses, with
/// `optics`' reflectance of the directional surfaces replaced by their
/// directional-hemispherical reflectance at normal incidence; `None` when
/// every surface is Lambertian (the diffuse solver is then the whole
/// answer).
pub fn directional_optics(scene: &Scene, optics: &mut DiffuseOptics) -> Option<Vec<SurfaceOptics>> {
    let surfaces = scene.mesh().surfaces().len();
    let mut any = false;
    let out = (0..surfaces)
        .map(|s| {
            let m = scene.material_of(s as u32);
            let (reflection, rho) = match &m.material {
                Material::Mirror(mirror) => (Reflection::Mirror, mirror.reflectance.to_array()),
                Material::Phong(_) | Material::Ward(_) => {
                    match Reflection::general(&m.material, HemisphereResolution::default()) {
                        Ok(r) => {
                            let rho = match &r {
                                Reflection::General { hemisphere, .. } => hemisphere.albedo(1.0),
                                _ => [0.0; 3],
                            };
                            (r, rho)
                        }
                        Err(_) => return SurfaceOptics::LAMBERTIAN,
                    }
                }
                _ => return SurfaceOptics::LAMBERTIAN,
            };
            any = true;
            optics.reflectance[s] = rho.iter().map(|r| r.clamp(0.0, MAX_REFLECTANCE)).collect();
            optics.warnings.retain(|w| !w.contains(&format!("{:?}", m.name)));
            SurfaceOptics { reflection, spot: None }
        })
        .collect();
    any.then_some(out)
}
