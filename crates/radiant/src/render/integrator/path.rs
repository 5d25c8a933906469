//! Unidirectional path tracing (Kajiya 1986) with next-event estimation and
//! multiple importance sampling: the path loop ([`super::path_loop`]) with
//! the policy "count emission (MIS-weighted after a non-delta bounce),
//! sample a light at every non-delta vertex, scatter by the whole
//! material".
//!
//! Estimates the rendering equation (Chen, Rushmeier, Miller & Turner 1991, eq. 4):
//! `L_o = L_e + integral f_r L_i cos(theta_i) dw_i`. At each non-delta
//! vertex one light is sampled (area, point, spot, environment or
//! directional) and one BSDF direction
//! is drawn; for area lights the two are combined with Veach's power
//! heuristic `w = p_a^2 / (p_a^2 + p_b^2)` (Veach & Guibas 1995). Paths are
//! ended by Russian roulette after `rr_depth` vertices with survival
//! probability `min(max(beta), 0.95)` (as Mitsuba 3; Chen, Rushmeier, Miller & Turner 1991, eq. 11,
//! plays the same role) and by `max_depth`.
//!
//! Depth counts path segments as Mitsuba's `max_depth` does: 1 sees emitters
//! only, 2 adds direct illumination.

use super::path_loop::{Limits, Next, Vertex, VertexPolicy, Walk, spawn, walk};
use super::technique::{PassPlan, Technique};
use super::{Budget, FINAL_LAYER};
use crate::accel::{Ray, RayCaster};
use crate::material::Rgb;
use crate::render::film::FilmLayout;
use crate::render::geometry::RenderScene;
use crate::render::sampler::Sampler;

/// Path tracer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathTracer {
    /// Longest path in segments (>= 1).
    pub max_depth: u32,
    /// Depth from which Russian roulette may end a path.
    pub rr_depth: u32,
}

impl Default for PathTracer {
    fn default() -> Self {
        PathTracer { max_depth: 65, rr_depth: 5 }
    }
}

/// Veach's power heuristic (beta = 2) for two one-sample strategies.
pub(crate) fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 { 0.0 } else { a2 / (a2 + b2) }
}

/// The path tracer's vertex policy.
struct Unidirectional {
    max_depth: u32,
}

impl VertexPolicy for Unidirectional {
    type Out = Rgb;

    fn visit<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        l: &mut Rgb,
    ) -> Next {
        // Emitters radiate from their geometric front (shading normals
        // change how they reflect, not where they emit).
        let cos_emit = v.info.normal.dot(v.frame.to_world(v.wo));
        if cos_emit > 0.0 && !v.info.emission.is_black() {
            let weight = match walk.last_pdf {
                None => 1.0,
                Some(pb) => {
                    let d = v.p.distance(walk.last_p);
                    power_heuristic(pb, scene.lights().pdf_triangle(v.triangle, v.info.area, d, cos_emit))
                }
            };
            *l += walk.beta * v.info.emission * weight;
        }
        if walk.depth == self.max_depth || (v.wo.z <= 0.0 && !v.material.is_two_sided()) {
            return Next::Stop;
        }
        if !v.material.is_delta() {
            *l += walk.beta * direct(scene, caster, v, s);
        }
        Next::Scatter { material: v.material.as_ref().clone(), scale: 1.0 }
    }

    /// Radiance from the lights at infinity, MIS-weighted against their
    /// sampling in [`direct`].
    fn escaped(&self, scene: &RenderScene, ray: &Ray, walk: &Walk, l: &mut Rgb) {
        let d = ray.direction.as_dvec3().normalize();
        let le = scene.lights().environment_radiance(d);
        if le.is_black() {
            return;
        }
        let weight = match walk.last_pdf {
            None => 1.0,
            Some(pb) => power_heuristic(pb, scene.lights().pdf_environment(d)),
        };
        *l += walk.beta * le * weight;
    }
}

impl PathTracer {
    /// One sample of the radiance arriving along `ray` (W/(m^2 sr) per band).
    pub fn radiance<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        ray: Ray,
        s: &mut Sampler,
    ) -> Rgb {
        let mut l = Rgb::BLACK;
        let limits = Limits { max_depth: self.max_depth, rr_depth: self.rr_depth };
        walk(scene, caster, ray, limits, s, &Unidirectional { max_depth: self.max_depth }, &mut l);
        l
    }
}

/// Next-event estimate at `v`: one light sample, MIS-weighted for area
/// lights.
pub(crate) fn direct<C: RayCaster + ?Sized>(
    scene: &RenderScene,
    caster: &C,
    v: &Vertex,
    s: &mut Sampler,
) -> Rgb {
    let Some(ls) = scene.lights().sample(v.p, s.next_2d()) else { return Rgb::BLACK };
    let wi = v.frame.to_local(ls.wi);
    let f = v.material.eval(v.wo, wi);
    // Transmissive materials take light from below (wi.z < 0) too.
    if f.is_black() || wi.z == 0.0 {
        return Rgb::BLACK;
    }
    let shadow = spawn(scene, v, ls.wi);
    if !super::path_loop::visible(scene, caster, &shadow, ls.point) {
        return Rgb::BLACK;
    }
    let weight = if ls.delta { 1.0 } else { power_heuristic(ls.pdf, v.material.pdf(v.wo, wi)) };
    f * ls.radiance * (wi.z.abs() * weight / ls.pdf)
}

/// The path tracer as a one-pass technique writing the final layer.
pub(crate) struct PathTechnique<'a, C: RayCaster + ?Sized> {
    pub tracer: PathTracer,
    pub scene: &'a RenderScene,
    pub caster: &'a C,
    pub budget: Budget,
}

impl<C: RayCaster + ?Sized> Technique for PathTechnique<'_, C> {
    fn layout(&self) -> FilmLayout {
        FilmLayout::camera(&[FINAL_LAYER])
    }

    fn passes(&self) -> Vec<PassPlan> {
        vec![PassPlan {
            name: "path tracing",
            camera_layers: vec![FINAL_LAYER],
            light_layer: None,
            budget: self.budget,
        }]
    }

    fn sample(&self, _pass: usize, ray: Ray, s: &mut Sampler, out: &mut [Rgb]) {
        out[0] = self.tracer.radiance(self.scene, self.caster, ray, s);
    }
}
