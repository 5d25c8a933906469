//! Radiosity of a render [`Scene`]: the diffuse part of each material as
//! reflectance ([`DiffuseOptics`]), progressive refinement with hemi-cube
//! shooters (Cohen, Chen, Wallace & Greenberg 1988), and the display
//! radiosity with the ambient term for the power not yet shot.
//!
//! The render side sees a solution through a camera
//! ([`crate::render::RadiosityView`]); the solver itself knows nothing of
//! cameras or films.

use super::directional::{DirectionalError, DirectionalSystem, SurfaceOptics, directional_optics};
use super::{
    HemicubeShooter, ProgressiveRefinement, ProgressiveState, RadiosityScene, SceneError, ShotReport,
    StopReason, StopRule,
};
use crate::formfactor::hemicube::{HemicubeError, HemicubeOptions};
use crate::geom::Subdivision;
use crate::material::Material;
use crate::progress;
use crate::scene::{Emitter, Scene};
use std::f64::consts::PI;
use thiserror::Error;

/// What radiosity sees of a render scene, per surface and RGB band:
/// reflectance ρ (the weakly directional part of each material, its
/// diffuse albedo, Chen et al. 1991 eq. 5's ρ_l) and emission E = π L_e
/// of the area emitters (W/m²), with warnings for what radiosity cannot
/// represent.
#[derive(Clone, Debug, PartialEq)]
pub struct DiffuseOptics {
    pub reflectance: Vec<Vec<f64>>,
    pub emission: Vec<Vec<f64>>,
    pub warnings: Vec<String>,
}

impl DiffuseOptics {
    pub fn of(scene: &Scene) -> DiffuseOptics {
        let surfaces = scene.mesh().surfaces().len();
        let mut warnings = Vec::new();
        let reflectance = (0..surfaces)
            .map(|s| {
                let m = scene.material_of(s as u32);
                if !matches!(m.material, Material::Lambertian(_)) {
                    warnings.push(format!("material {:?}: only its diffuse part is used", m.name));
                }
                m.material.split().weak.to_array().to_vec()
            })
            .collect();
        let mut emission = vec![vec![0.0; 3]; surfaces];
        for e in scene.emitters() {
            match e {
                Emitter::Area { surface, radiance, .. } => {
                    for (x, l) in emission[*surface as usize].iter_mut().zip(radiance.to_array()) {
                        *x += PI * l;
                    }
                }
                _ => warnings.push(
                    "point, spot, environment and directional lights are ignored by radiosity".to_string(),
                ),
            }
        }
        warnings.dedup();
        DiffuseOptics { reflectance, emission, warnings }
    }
}

/// How [`solve_radiosity`] meshes and solves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiositySettings {
    /// Scene polygons into shooting patches.
    pub patches: Subdivision,
    /// Patches into receiving elements.
    pub elements: Subdivision,
    pub stop: StopRule,
    pub hemicube: HemicubeOptions,
    /// Mirrors and isotropic glossy surfaces reflect directionally (Hall &
    /// Rushmeier 1993, [`super::directional`]) instead of by their diffuse
    /// part only. Off by default: the camera image does not yet trace
    /// through them, and their group shoots on one thread (minutes on the
    /// pmm test room where the diffuse solve takes seconds).
    pub directional: bool,
}

impl Default for RadiositySettings {
    fn default() -> Self {
        RadiositySettings {
            patches: Subdivision { factor: 4, max_area: None },
            elements: Subdivision { factor: 2, max_area: None },
            stop: StopRule::default(),
            hemicube: HemicubeOptions { resolution: 150, ..HemicubeOptions::default() },
            directional: false,
        }
    }
}

/// Why a scene's radiosity could not be solved.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RadiosityError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Hemicube(#[from] HemicubeError),
}

/// A solved scene: the system, the state the shooting reached and the
/// display radiosity B + ρ × ambient per element (W/m², element-major).
#[derive(Clone, Debug)]
pub struct RadiositySolution {
    pub system: RadiosityScene,
    pub state: ProgressiveState,
    pub display: Vec<f64>,
    pub unshot_fraction: f64,
    pub reason: StopReason,
    pub warnings: Vec<String>,
}

impl RadiositySolution {
    /// "N patches, M elements, S shots, unshot U (reason)".
    pub fn summary(&self) -> String {
        format!(
            "radiosity: {} patches, {} elements, {} shots, unshot {:.3e} ({:?})",
            self.system.patches().patches().len(),
            self.system.elements().patches().len(),
            self.state.shots,
            self.unshot_fraction,
            self.reason
        )
    }
}

/// Meshes `scene`, shoots until `settings.stop` or until `observe` (called
/// after every shot with the system and its state, e.g. to display the
/// solution so far) says stop, and returns the solution with its display
/// radiosity (B_e + ρ_e × ambient).
pub fn solve_radiosity(
    scene: &Scene,
    settings: &RadiositySettings,
    observe: &mut dyn FnMut(&ShotReport, &RadiosityScene, &ProgressiveState) -> progress::Flow,
) -> Result<RadiositySolution, RadiosityError> {
    let mut optics = DiffuseOptics::of(scene);
    let directional = if settings.directional { directional_optics(scene, &mut optics) } else { None };
    let patches = scene.mesh().subdivided(settings.patches);
    let system = RadiosityScene::new(patches, settings.elements, &optics.reflectance, &optics.emission)?;
    if let Some(surfaces) = directional {
        return solve_directional(system, surfaces, settings, optics.warnings, observe);
    }
    let shooter = HemicubeShooter::new(&system, settings.hemicube)?;
    let mut prr = ProgressiveRefinement::new(&system, &shooter);
    let reason = prr.run(&settings.stop, |report, state| observe(report, &system, state));
    let display = prr.display_radiosity();
    let unshot_fraction = prr.unshot_fraction();
    let state = prr.into_state();
    Ok(RadiositySolution { system, state, display, unshot_fraction, reason, warnings: optics.warnings })
}

/// [`solve_radiosity`] for a scene with mirrors or glossy surfaces: the
/// directional group of Hall & Rushmeier (1993) with pixel groups of 4 × 4.
fn solve_directional(
    system: RadiosityScene,
    surfaces: Vec<SurfaceOptics>,
    settings: &RadiositySettings,
    warnings: Vec<String>,
    observe: &mut dyn FnMut(&ShotReport, &RadiosityScene, &ProgressiveState) -> progress::Flow,
) -> Result<RadiositySolution, RadiosityError> {
    let directional =
        DirectionalSystem::new(&system, surfaces, settings.hemicube, 4).map_err(|e| match e {
            DirectionalError::Hemicube(h) => RadiosityError::Hemicube(h),
            other => RadiosityError::Scene(SceneError::Elements(other.to_string())),
        })?;
    let mut solver = directional.refinement();
    let group = directional.members()[0];
    let reason = solver.run(&settings.stop, |r, state| {
        let patch = r.patch.unwrap_or(group);
        let report =
            ShotReport { shots: r.shots, patch, unshot_fraction: r.unshot_fraction, seconds: r.seconds };
        observe(&report, &system, state)
    });
    let display = solver.display_radiosity();
    let unshot_fraction = solver.unshot_fraction();
    let state = solver.into_state();
    drop(directional);
    Ok(RadiositySolution { system, state, display, unshot_fraction, reason, warnings })
}
