//! The radiosity integrator: a radiosity solution seen through a camera.
//!
//! A camera ray is traced against the solution's elements; at the hit the
//! vertex radiosities of the element are interpolated (Gouraud; vertex
//! values are the area-weighted means of the elements around each vertex,
//! Cohen & Greenberg 1985) and shown as the radiance of a Lambertian
//! surface, `L = B / π` (W/(m² sr) from W/m²). Emitters are included: an
//! area light of radiance `L_e` has `E = π L_e` in the solution, so it is
//! seen at `L_e`, as the path tracer sees it. Back sides are black, as the
//! path tracer's one-sided surfaces are.
//!
//! [`solve_radiosity`] prepares such a solution from a render [`Scene`]:
//! the diffuse part of each material as reflectance ([`DiffuseOptics`]),
//! progressive refinement with hemi-cube shooters
//! (Cohen, Chen, Wallace & Greenberg 1988), and the display radiosity with
//! the ambient term for the power not yet shot.

use super::{Flow, Progress, RenderError, RenderOptions, RenderOutput, drive};
use crate::accel::{Bvh, Ray, RayCaster, Vec3f};
use crate::formfactor::hemicube::{HemicubeError, HemicubeOptions};
use crate::geom::{Subdivision, Vec3};
use crate::io::CellMesh;
use crate::material::{Material, Rgb};
use crate::progress;
use crate::radiosity::{
    HemicubeShooter, ProgressiveRefinement, ProgressiveState, RadiosityScene, SceneError, ShotReport,
    StopReason, StopRule,
};
use crate::render::{Camera, Film, GouraudMesh, Sampler};
use crate::scene::{Emitter, Scene};
use std::f64::consts::PI;
use thiserror::Error;

/// What radiosity sees of a render scene, per surface and RGB band:
/// reflectance ρ (the weakly directional part of each material, its
/// diffuse albedo) and emission E = π L_e of the area emitters (W/m²),
/// with warnings for what radiosity cannot represent.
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
}

impl Default for RadiositySettings {
    fn default() -> Self {
        RadiositySettings {
            patches: Subdivision { factor: 4, max_area: None },
            elements: Subdivision { factor: 2, max_area: None },
            stop: StopRule::default(),
            hemicube: HemicubeOptions { resolution: 150, ..HemicubeOptions::default() },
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

/// A solved scene, ready to render.
#[derive(Clone, Debug)]
pub struct RadiositySolution {
    pub view: RadiosityView,
    pub patches: usize,
    pub elements: usize,
    pub shots: u64,
    pub unshot_fraction: f64,
    pub reason: StopReason,
    pub warnings: Vec<String>,
}

/// Meshes `scene`, shoots until `settings.stop` or until `observe` (called
/// after every shot with the system and its state, e.g. to display the
/// solution so far) says stop, and returns the display radiosity
/// (B_e + ρ_e × ambient) as a [`RadiosityView`].
pub fn solve_radiosity(
    scene: &Scene,
    settings: &RadiositySettings,
    observe: &mut dyn FnMut(&ShotReport, &RadiosityScene, &ProgressiveState) -> progress::Flow,
) -> Result<RadiositySolution, RadiosityError> {
    let optics = DiffuseOptics::of(scene);
    let patches = scene.mesh().subdivided(settings.patches);
    let system = RadiosityScene::new(patches, settings.elements, &optics.reflectance, &optics.emission)?;
    let shooter = HemicubeShooter::new(&system, settings.hemicube)?;
    let mut prr = ProgressiveRefinement::new(&system, &shooter);
    let reason = prr.run(&settings.stop, |report, state| observe(report, &system, state));
    let cells = CellMesh::welded(system.elements());
    Ok(RadiositySolution {
        view: RadiosityView::new(&cells, system.bands(), &prr.display_radiosity()),
        patches: system.patches().patches().len(),
        elements: system.elements().patches().len(),
        shots: prr.state().shots,
        unshot_fraction: prr.unshot_fraction(),
        reason,
        warnings: optics.warnings,
    })
}

/// Element triangles with their vertex radiance, and a BVH over them.
#[derive(Clone, Debug)]
pub struct RadiosityView {
    bvh: Bvh,
    /// The fanned triangles and their corner radiance B / π (the
    /// rasteriser's mesh, so both images interpolate the same values).
    mesh: GouraudMesh,
    /// Unit front normal of each triangle.
    normals: Vec<Vec3>,
}

impl RadiosityView {
    /// From radiosity per cell (W/m², `bands` values per cell), averaged to
    /// the points.
    pub fn new(cells: &CellMesh, bands: usize, cell_radiosity: &[f64]) -> RadiosityView {
        RadiosityView::of(GouraudMesh::new(cells, bands, cell_radiosity))
    }

    /// From radiosity per point (W/m², `bands` values per point; the first
    /// three bands are RGB, missing ones 0).
    pub fn from_points(cells: &CellMesh, bands: usize, point_radiosity: &[f64]) -> RadiosityView {
        RadiosityView::of(GouraudMesh::from_points(cells, bands, point_radiosity))
    }

    fn of(mesh: GouraudMesh) -> RadiosityView {
        let normals =
            mesh.triangles.iter().map(|[a, b, c]| (*b - *a).cross(*c - *a).normalize_or_zero()).collect();
        let triangles: Vec<[Vec3f; 3]> = mesh.triangles.iter().map(|t| t.map(|v| v.as_vec3())).collect();
        RadiosityView { bvh: Bvh::new(&triangles), mesh, normals }
    }

    /// The radiance arriving along `ray` (W/(m² sr), RGB): the interpolated
    /// B / π of the nearest element's front side, black on a miss or a back
    /// side.
    pub fn radiance(&self, ray: &Ray) -> Rgb {
        let Some(hit) = self.bvh.intersect(ray) else { return Rgb::BLACK };
        let t = hit.triangle as usize;
        if self.normals[t].dot(ray.direction.as_dvec3()) >= 0.0 {
            return Rgb::BLACK;
        }
        let weights = [1.0 - hit.u - hit.v, hit.u, hit.v];
        self.mesh.radiance[t].iter().zip(weights).fold(Rgb::BLACK, |l, (&corner, w)| l + corner * w as f64)
    }
}

/// Renders `view` through `camera` with the progressive driver of
/// [`render`](super::render): the budget, seed and pixel filter of
/// `options` (its `integrator` is not consulted). Jittered pixel samples
/// give the same reconstruction as the path tracer's, so the two images
/// compare pixel for pixel.
pub fn render_radiosity(
    view: &RadiosityView,
    camera: &Camera,
    options: &RenderOptions,
    progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    options.check_sampling()?;
    let radiance = |ray: Ray, _: &mut Sampler| view.radiance(&ray);
    drive(camera, options, &radiance, progress)
}
