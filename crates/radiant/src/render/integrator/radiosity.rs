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
//! Where the scene has delta surfaces (mirrors, smooth glass, smooth
//! metals) the camera rays are traced through them to the first other
//! surface ([`SpecularView`]); elsewhere the view is the lookup alone.
//!
//! As a [`Technique`], the solve ([`solve_radiosity`]) is the scene
//! pre-pass and the lookup the camera pass.

use super::path_loop::{Limits, Next, Vertex, VertexPolicy, Walk, walk};
use super::technique::{PassPlan, Prepared, Replay, Stage, StageFlow, Technique};
use super::{Budget, FINAL_LAYER, Flow, Progress, RenderError, RenderOptions, RenderOutput, Start, drive};
use crate::accel::{Bvh, Ray, RayCaster, Vec3f};
use crate::geom::Vec3;
use crate::io::CellMesh;
use crate::material::Rgb;
use crate::progress;
use crate::radiosity::{RadiositySettings, RadiositySolution, StopRule, solve_radiosity};
use crate::render::film::FilmLayout;
use crate::render::pmm::world::{corner_table, element_scene, interpolate};
use crate::render::{Camera, Film, GouraudMesh, RenderScene, Sampler};
use crate::scene::Scene;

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

    /// The display radiosity of a solution.
    pub fn of_solution(solution: &RadiositySolution) -> RadiosityView {
        let cells = CellMesh::welded(solution.system.elements());
        RadiosityView::new(&cells, solution.system.bands(), &solution.display)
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

/// A view seen through the camera: one pass writing the final layer.
struct ViewTechnique<'a> {
    view: &'a RadiosityView,
    budget: Budget,
}

impl Technique for ViewTechnique<'_> {
    fn layout(&self) -> FilmLayout {
        FilmLayout::camera(&[FINAL_LAYER])
    }

    fn passes(&self) -> Vec<PassPlan> {
        vec![PassPlan {
            name: "radiosity view",
            camera_layers: vec![FINAL_LAYER],
            light_layer: None,
            budget: self.budget,
        }]
    }

    fn sample(&self, _pass: usize, ray: Ray, _s: &mut Sampler, out: &mut [Rgb]) {
        out[0] = self.view.radiance(&ray);
    }
}

/// Renders `view` through `camera` with the progressive driver: the
/// budget, seed and pixel filter of `options` (its `integrator` is not
/// consulted). Jittered pixel samples give the same reconstruction as the
/// path tracer's, so the two images compare pixel for pixel.
pub fn render_radiosity(
    view: &RadiosityView,
    camera: &Camera,
    options: &RenderOptions,
    mut progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    options.check_sampling()?;
    let mut technique = ViewTechnique { view, budget: options.budget };
    drive(&mut technique, camera, options, Start::default(), &mut progress)
}

/// The most delta bounces a camera ray follows through mirrors and glass
/// before it is taken as black.
const MAX_SPECULAR_BOUNCES: u32 = 16;

/// The solution seen through mirrors, smooth glass and smooth metals: a
/// camera ray is traced through the delta surfaces (reflection and
/// refraction sampled by their Fresnel weights) to the first surface
/// without a delta lobe, whose interpolated B / π it shows (the two-pass
/// idea of Wallace, Cohen & Greenberg 1987: view-dependent specular
/// transfer ray-traced, view-independent diffuse transfer from the
/// radiosity solution). Glossy surfaces show their own B / π, as in
/// [`RadiosityView`].
struct SpecularView {
    /// The solution's elements as ray-tracing triangles, with materials.
    scene: RenderScene,
    bvh: Bvh,
    /// Per triangle, its corners' B / π (RGB).
    radiance: Vec<[Rgb; 3]>,
}

impl SpecularView {
    fn new(scene: &Scene, solution: &RadiositySolution) -> Result<SpecularView, RenderError> {
        let rs = element_scene(scene, &solution.system)?;
        let bands = solution.system.bands();
        let rgb: Vec<f64> = solution
            .display
            .chunks_exact(bands)
            .flat_map(|b| (0..3).map(move |k| b.get(k).map_or(0.0, |v| v / std::f64::consts::PI)))
            .collect();
        let radiance = corner_table(&CellMesh::welded(solution.system.elements()), &rgb);
        Ok(SpecularView { bvh: Bvh::new(rs.triangles()), scene: rs, radiance })
    }

    fn radiance(&self, ray: Ray, s: &mut Sampler) -> Rgb {
        let limits = Limits { max_depth: MAX_SPECULAR_BOUNCES + 1, rr_depth: u32::MAX };
        let mut l = Rgb::BLACK;
        walk(&self.scene, &self.bvh, ray, limits, s, &ThroughDelta { radiance: &self.radiance }, &mut l);
        l
    }
}

/// The vertex policy of [`SpecularView`].
struct ThroughDelta<'a> {
    radiance: &'a [[Rgb; 3]],
}

impl VertexPolicy for ThroughDelta<'_> {
    type Out = Rgb;

    fn visit<C: RayCaster + ?Sized>(
        &self,
        _scene: &RenderScene,
        _caster: &C,
        v: &Vertex,
        walk: &Walk,
        _s: &mut Sampler,
        out: &mut Rgb,
    ) -> Next {
        if !v.faces_path() {
            return Next::Stop;
        }
        if v.material.is_delta() {
            return Next::Scatter { material: v.material.clone().into_owned(), scale: 1.0 };
        }
        *out += walk.beta * interpolate(self.radiance, v.triangle, v.uv);
        Next::Stop
    }
}

/// The radiosity integrator: the solve as the pre-pass, the view as the
/// camera pass (through delta surfaces where the scene has any).
pub(crate) struct RadiosityTechnique<'a> {
    scene: &'a Scene,
    settings: RadiositySettings,
    budget: Budget,
    view: Option<RadiosityView>,
    specular: Option<SpecularView>,
}

impl<'a> RadiosityTechnique<'a> {
    pub fn new(scene: &'a Scene, settings: RadiositySettings, budget: Budget) -> Self {
        RadiosityTechnique { scene, settings, budget, view: None, specular: None }
    }
}

impl Technique for RadiosityTechnique<'_> {
    fn layout(&self) -> FilmLayout {
        FilmLayout::camera(&[FINAL_LAYER])
    }

    fn passes(&self) -> Vec<PassPlan> {
        vec![PassPlan {
            name: "radiosity view",
            camera_layers: vec![FINAL_LAYER],
            light_layer: None,
            budget: self.budget,
        }]
    }

    /// Solves the radiosity: fresh, by the settings' stop rule (the
    /// observer may end the shooting early), or exactly the shots of an
    /// earlier solve.
    fn prepare(
        &mut self,
        pass: usize,
        replay: Replay,
        control: &mut dyn FnMut(&Stage) -> StageFlow,
    ) -> Result<Prepared, RenderError> {
        let mut stop = self.settings.stop;
        let floor = match replay {
            Replay::Exactly(n) => {
                stop = StopRule { unshot_fraction: 0.0, max_shots: Some(n), max_seconds: None };
                n
            }
            Replay::From(n) => n,
            Replay::Fresh => 0,
        };
        control(&Stage::Begin { pass, name: "radiosity" });
        let settings = RadiositySettings { stop, ..self.settings };
        let mut stopped = false;
        let solution =
            solve_radiosity(self.scene, &settings, &mut |report, system, state| match control(&Stage::Shot {
                report,
                system,
                state,
            }) {
                StageFlow::Stop => {
                    stopped = true;
                    progress::Flow::Stop
                }
                StageFlow::EndStage if report.shots >= floor => progress::Flow::Stop,
                _ => progress::Flow::Continue,
            })
            .map_err(|e| RenderError::Prepass(e.to_string()))?;
        control(&Stage::Done { summary: &solution.summary(), warnings: &solution.warnings });
        let delta = self.scene.materials().iter().any(|m| m.material.is_delta());
        self.specular = if delta { Some(SpecularView::new(self.scene, &solution)?) } else { None };
        self.view = Some(RadiosityView::of_solution(&solution));
        Ok(Prepared { steps: solution.state.shots, stopped })
    }

    fn sample(&self, _pass: usize, ray: Ray, s: &mut Sampler, out: &mut [Rgb]) {
        match (&self.specular, &self.view) {
            (Some(specular), _) => out[0] = specular.radiance(ray, s),
            (None, Some(view)) => out[0] = view.radiance(&ray),
            (None, None) => {}
        }
    }
}
