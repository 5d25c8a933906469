//! Reflectance hemispheres (Hall & Rushmeier 1993, §5.1, Fig. 6): the
//! bidirectional reflectance ρ_bd(r, i) = I(r) / E(i) (Eq. 3, 1/sr; the
//! BRDF) of one material tabulated at the nodes of a uniform hemisphere
//! mesh, one hemisphere per incidence angle and band, built from any of
//! radiant's [`Material`]s; values for other incidence angles are
//! interpolated between the two nearest hemispheres, as the paper does.
//!
//! The mesh is uniform in angle: rings θ_j = j (π/2) / J, j = 0..=J (pole to
//! horizon), and sectors φ_k = k 2π / K. A material is tabulated with the
//! incident direction in the plane φ = 0; an incident direction of azimuth
//! φ_i reads the table at φ - φ_i, so the model must be isotropic
//! (checked when the table is built). With the incident irradiance of the
//! hemi-cube pixel groups H_g (Eq. 15, W/m²) the reflected radiance at node
//! n is I_n = Σ_g ρ_bd(g, n) H_g (Eq. 16, W/(m² sr)), and the radiance shot
//! through a pixel is interpolated bilinearly in (θ, φ) between the four
//! nodes around its direction (the paper's Gouraud shading of the
//! hemisphere onto the hemi-cube).

use crate::geom::Vec3;
use crate::material::Material;
use std::f64::consts::{FRAC_PI_2, PI};
use thiserror::Error;

/// Node counts of a reflectance hemisphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HemisphereResolution {
    /// Ring intervals J from the pole to the horizon (J + 1 rings of nodes).
    pub rings: usize,
    /// Sectors K around the normal.
    pub sectors: usize,
    /// Incidence-angle intervals between 0 and π/2 (one hemisphere per
    /// end point).
    pub incidence: usize,
}

impl Default for HemisphereResolution {
    /// 9 rings of 32 nodes (11.25° apart) at 17 incidence angles.
    fn default() -> Self {
        HemisphereResolution { rings: 8, sectors: 32, incidence: 16 }
    }
}

/// Why a reflectance hemisphere cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum HemisphereError {
    #[error("a reflectance hemisphere needs at least 1 ring, 4 sectors and 1 incidence interval, got {0:?}")]
    Resolution(HemisphereResolution),
    #[error(
        "the material is anisotropic: one reflectance hemisphere per incidence angle cannot represent it"
    )]
    Anisotropic,
    #[error("the material has a delta lobe (mirror, glass): it is not a general reflector")]
    Delta,
}

/// Incidence angles are tabulated up to this cosine at grazing incidence
/// (the BRDF of a ray exactly in the plane is not defined).
const GRAZING_COS: f64 = 1e-3;

/// ρ_bd of one material per incidence angle, node and band (RGB).
#[derive(Clone, Debug)]
pub struct ReflectanceHemisphere {
    resolution: HemisphereResolution,
    /// [incidence][ring][sector][band], 1/sr.
    table: Vec<f64>,
    /// Directional-hemispherical reflectance ρ_dh(θ_i) (Eq. 4) per
    /// incidence angle and band.
    albedo: Vec<[f64; 3]>,
}

impl ReflectanceHemisphere {
    /// Tabulates `material` (isotropic, without delta lobes).
    pub fn new(material: &Material, resolution: HemisphereResolution) -> Result<Self, HemisphereError> {
        let HemisphereResolution { rings, sectors, incidence } = resolution;
        if rings < 1 || sectors < 4 || incidence < 1 {
            return Err(HemisphereError::Resolution(resolution));
        }
        if material.is_delta() {
            return Err(HemisphereError::Delta);
        }
        check_isotropic(material)?;
        let mut table = Vec::with_capacity((incidence + 1) * (rings + 1) * sectors * 3);
        let mut albedo = Vec::with_capacity(incidence + 1);
        for m in 0..=incidence {
            let wi = incident(m as f64 / incidence as f64);
            for j in 0..=rings {
                for k in 0..sectors {
                    let wo = node_direction(j, k, resolution);
                    table.extend_from_slice(&material.eval(wo, wi).to_array());
                }
            }
            albedo.push(directional_albedo(material, wi));
        }
        Ok(ReflectanceHemisphere { resolution, table, albedo })
    }

    /// The node counts.
    pub fn resolution(&self) -> HemisphereResolution {
        self.resolution
    }

    /// Number of nodes, (J + 1) K.
    pub fn nodes(&self) -> usize {
        (self.resolution.rings + 1) * self.resolution.sectors
    }

    /// ρ_dh (Eq. 4) for incidence at cosine `cos_theta`, per band,
    /// interpolated between the tabulated angles.
    pub fn albedo(&self, cos_theta: f64) -> [f64; 3] {
        let (m, t) = self.incidence_cell(cos_theta);
        let (a, b) = (self.albedo[m], self.albedo[(m + 1).min(self.resolution.incidence)]);
        [0, 1, 2].map(|c| (1.0 - t) * a[c] + t * b[c])
    }

    /// The tabulated incidence interval and the fraction within it for an
    /// incident direction at cosine `cos_theta` to the normal.
    fn incidence_cell(&self, cos_theta: f64) -> (usize, f64) {
        let n = self.resolution.incidence;
        let x = cos_theta.clamp(0.0, 1.0).acos() / FRAC_PI_2 * n as f64;
        let m = (x.floor() as usize).min(n - 1);
        (m, (x - m as f64).clamp(0.0, 1.0))
    }

    /// Eq. 16: adds to `nodes` (node-major, 3 bands) the reflected radiance
    /// Σ ρ_bd(ω_i, n) H of an irradiance `irradiance` (W/m² per band)
    /// arriving from the unit direction `wi` (local frame, z = normal).
    pub fn reflect(&self, wi: Vec3, irradiance: [f64; 3], nodes: &mut [[f64; 3]]) {
        let HemisphereResolution { rings, sectors, .. } = self.resolution;
        let (m, t) = self.incidence_cell(wi.z);
        let m1 = (m + 1).min(self.resolution.incidence);
        let phi_i = wi.y.atan2(wi.x);
        for k in 0..sectors {
            // Node azimuth relative to the incident plane, in sectors.
            let (k0, k1, s) = sector_cell(k as f64 - phi_i / (2.0 * PI) * sectors as f64, sectors);
            for j in 0..=rings {
                let at = |m: usize, k: usize| &self.table[((m * (rings + 1) + j) * sectors + k) * 3..][..3];
                let out = &mut nodes[j * sectors + k];
                for c in 0..3 {
                    let lo = (1.0 - s) * at(m, k0)[c] + s * at(m, k1)[c];
                    let hi = (1.0 - s) * at(m1, k0)[c] + s * at(m1, k1)[c];
                    out[c] += ((1.0 - t) * lo + t * hi) * irradiance[c];
                }
            }
        }
    }

    /// The radiance at unit direction `wo` (local frame) interpolated
    /// bilinearly between the four nodes around it (Eq. 17's I_p).
    pub fn interpolate(&self, nodes: &[[f64; 3]], wo: Vec3) -> [f64; 3] {
        let HemisphereResolution { rings, sectors, .. } = self.resolution;
        let x = wo.z.clamp(0.0, 1.0).acos() / FRAC_PI_2 * rings as f64;
        let j = (x.floor() as usize).min(rings - 1);
        let t = (x - j as f64).clamp(0.0, 1.0);
        let phi = wo.y.atan2(wo.x);
        let (k0, k1, s) = sector_cell(phi / (2.0 * PI) * sectors as f64, sectors);
        let at = |j: usize, k: usize| nodes[j * sectors + k];
        [0, 1, 2].map(|c| {
            let lo = (1.0 - s) * at(j, k0)[c] + s * at(j, k1)[c];
            let hi = (1.0 - s) * at(j + 1, k0)[c] + s * at(j + 1, k1)[c];
            (1.0 - t) * lo + t * hi
        })
    }
}

/// The two sectors around a (fractional, any sign) sector position and the
/// fraction towards the second.
fn sector_cell(position: f64, sectors: usize) -> (usize, usize, f64) {
    let p = position.rem_euclid(sectors as f64);
    let k0 = (p.floor() as usize).min(sectors - 1);
    (k0, (k0 + 1) % sectors, p - k0 as f64)
}

/// The incident direction at fraction `x` of the way from the normal to
/// grazing (in the plane φ = 0).
fn incident(x: f64) -> Vec3 {
    let theta = (x * FRAC_PI_2).min(GRAZING_COS.acos());
    Vec3::new(theta.sin(), 0.0, theta.cos())
}

/// The unit direction of node (ring j, sector k).
fn node_direction(j: usize, k: usize, r: HemisphereResolution) -> Vec3 {
    let theta = j as f64 / r.rings as f64 * FRAC_PI_2;
    let phi = k as f64 / r.sectors as f64 * 2.0 * PI;
    Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

/// ρ_dh(ω_i) = ∫ f_r(ω_o, ω_i) cos θ_o dω_o (Eq. 4) by the midpoint rule
/// in (cos² θ_o, φ_o), where cos θ dω = ½ d(cos² θ) dφ: uniform weights in
/// projected solid angle, 96 × 192 cells.
fn directional_albedo(material: &Material, wi: Vec3) -> [f64; 3] {
    const U: usize = 96;
    const V: usize = 192;
    let mut sum = [0.0; 3];
    for a in 0..U {
        let cos2 = (a as f64 + 0.5) / U as f64;
        let (cos, sin) = (cos2.sqrt(), (1.0 - cos2).sqrt());
        for b in 0..V {
            let phi = (b as f64 + 0.5) / V as f64 * 2.0 * PI;
            let f = material.eval(Vec3::new(sin * phi.cos(), sin * phi.sin(), cos), wi).to_array();
            for c in 0..3 {
                sum[c] += f[c];
            }
        }
    }
    sum.map(|s| s * PI / (U * V) as f64)
}

/// Refuses a model whose value changes when both directions turn about
/// the normal together (a few fixed direction pairs and angles).
fn check_isotropic(material: &Material) -> Result<(), HemisphereError> {
    let turn = |w: Vec3, a: f64| Vec3::new(w.x * a.cos() - w.y * a.sin(), w.x * a.sin() + w.y * a.cos(), w.z);
    let pairs = [
        (Vec3::new(0.3, 0.1, 0.9).normalize(), Vec3::new(-0.4, 0.2, 0.8).normalize()),
        (Vec3::new(0.6, -0.2, 0.5).normalize(), Vec3::new(-0.5, 0.1, 0.6).normalize()),
    ];
    for (wo, wi) in pairs {
        let f = material.eval(wo, wi);
        for a in [0.7, 1.9, 4.0] {
            let g = material.eval(turn(wo, a), turn(wi, a));
            if (f - g).map(f64::abs).max_component() > 1e-9 * (1.0 + f.max_component()) {
                return Err(HemisphereError::Anisotropic);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Phong, Rgb, Ward};

    #[test]
    fn lambertian_hemisphere_is_flat_and_its_albedo_is_rho() {
        let m = Material::lambertian(Rgb::new(0.2, 0.5, 0.8)).unwrap();
        let h = ReflectanceHemisphere::new(&m, HemisphereResolution::default()).unwrap();
        let mut nodes = vec![[0.0; 3]; h.nodes()];
        h.reflect(Vec3::new(0.3, -0.4, 0.7).normalize(), [2.0, 2.0, 2.0], &mut nodes);
        // Nodes at the horizon see cos θ_o = 0, where the one-sided model is 0.
        let wo = Vec3::new(0.1, 0.5, 0.6).normalize();
        let i = h.interpolate(&nodes, wo);
        for (c, rho) in [0.2, 0.5, 0.8].into_iter().enumerate() {
            assert!((i[c] - 2.0 * rho / PI).abs() < 1e-12, "{i:?}");
            assert!((h.albedo(0.4)[c] - rho).abs() < 1e-12);
        }
    }

    #[test]
    fn glossy_albedo_matches_the_material_and_anisotropy_is_refused() {
        let phong = Material::Phong(Phong::new(Rgb::splat(0.3), Rgb::splat(0.5), 20.0).unwrap());
        let h = ReflectanceHemisphere::new(&phong, HemisphereResolution::default()).unwrap();
        // Normal incidence: the lobe is whole, ρ_dh = kd + ks (n + 2)/(n + 2) = 0.8.
        assert!((h.albedo(1.0)[0] - 0.8).abs() < 2e-3, "{:?}", h.albedo(1.0));
        // Grazing incidence loses part of the lobe below the horizon.
        assert!(h.albedo(0.1)[0] < h.albedo(1.0)[0]);
        let ward = Material::Ward(Ward::new(Rgb::splat(0.2), Rgb::splat(0.2), 0.1, 0.3).unwrap());
        assert_eq!(
            ReflectanceHemisphere::new(&ward, HemisphereResolution::default()).err(),
            Some(HemisphereError::Anisotropic)
        );
        let mirror = Material::mirror(Rgb::splat(0.9)).unwrap();
        assert_eq!(
            ReflectanceHemisphere::new(&mirror, HemisphereResolution::default()).err(),
            Some(HemisphereError::Delta)
        );
    }

    #[test]
    fn interpolation_reproduces_node_values_and_reflection_peaks_in_the_mirror_direction() {
        let phong = Material::Phong(Phong::new(Rgb::splat(0.0), Rgb::splat(0.9), 8.0).unwrap());
        let r = HemisphereResolution { rings: 16, sectors: 64, incidence: 32 };
        let h = ReflectanceHemisphere::new(&phong, r).unwrap();
        let mut nodes = vec![[0.0; 3]; h.nodes()];
        let theta: f64 = 0.6;
        let wi = Vec3::new(theta.sin() * 0.5f64.cos(), theta.sin() * 0.5f64.sin(), theta.cos());
        h.reflect(wi, [1.0; 3], &mut nodes);
        let mirror = Vec3::new(-wi.x, -wi.y, wi.z);
        let exact = phong.eval(mirror, wi).r;
        let got = h.interpolate(&nodes, mirror)[0];
        assert!((got - exact).abs() < 0.05 * exact, "{got} vs {exact}");
        let away = h.interpolate(&nodes, Vec3::new(wi.x, wi.y, wi.z))[0];
        assert!(away < 0.2 * got);
    }
}
