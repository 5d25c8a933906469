//! Light tracing (particle tracing with next-event connections to the
//! camera; Arvo 1986's "backward ray tracing", the seed's LRT): paths
//! start on the lights ([`LightSet::sample_emission`](crate::render::LightSet::sample_emission))
//! and at every non-delta vertex splat the radiance they send to the
//! camera onto the film pixel they project to, any pixel of the image.
//!
//! A vertex `y` with flux weight `β` arriving from direction `ω_i`
//! contributes `β f(ω_cam, ω_i) |cos θ_y| W / d²` (the camera's
//! importance `W` from [`Camera::project`]), a light point its emitted
//! radiance the same way; the layer's value is the sum over the paths
//! traced. The image is box-filtered (a splat lands in one pixel). Paths
//! seen by the camera only through a delta surface (a mirror's image of
//! a light) are not found; the path tracer finds those.

use super::Budget;
use super::path_loop::{spawn, vertex, visible};
use super::technique::{PassPlan, Technique};
use crate::accel::{Ray, RayCaster};
use crate::geom::Vec3;
use crate::material::{Material, Rgb};
use crate::render::Camera;
use crate::render::film::{FilmLayout, LayerKind, Term};
use crate::render::geometry::RenderScene;
use crate::render::sampler::Sampler;

/// The layer light paths splat into.
pub const LIGHT_LAYER: &str = "light";

/// Light tracer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightTracer {
    /// Longest path in segments from the light.
    pub max_depth: u32,
    /// Depth from which Russian roulette may end a path.
    pub rr_depth: u32,
}

impl Default for LightTracer {
    fn default() -> Self {
        LightTracer { max_depth: 65, rr_depth: 5 }
    }
}

/// The factor that turns a camera-side (radiance) BSDF weight into a
/// light-side (flux) one: refraction scales radiance by `1/η²` but
/// carries flux unscaled (Veach 1997, ch. 5, non-symmetric scattering).
pub(crate) fn flux_scale(material: &Material, wo: Vec3, wi: Vec3) -> f64 {
    match material {
        Material::Dielectric(d) if wo.z * wi.z < 0.0 => {
            let eta = if wo.z > 0.0 { d.ior } else { 1.0 / d.ior };
            eta * eta
        }
        _ => 1.0,
    }
}

/// The light tracer as a one-pass technique with one light layer.
pub(crate) struct LightTechnique<'a, C: RayCaster + ?Sized> {
    pub tracer: LightTracer,
    pub scene: &'a RenderScene,
    pub caster: &'a C,
    pub budget: Budget,
}

impl<C: RayCaster + ?Sized> LightTechnique<'_, C> {
    /// Splats what the camera sees of point `p` (normal `n`) sending
    /// radiance `radiance(ω_cam)` toward it.
    fn connect(
        &self,
        p: Vec3,
        n: Vec3,
        radiance: impl Fn(Vec3) -> Rgb,
        splat: &mut dyn FnMut(f64, f64, Rgb),
    ) {
        let camera: &Camera = self.scene.camera();
        let Some((x, y, importance)) = camera.project(p) else { return };
        let to_eye = camera.eye() - p;
        let d2 = to_eye.length_squared();
        let w = to_eye / d2.sqrt();
        let cos = w.dot(n).abs();
        let l = radiance(w);
        if l.is_black() || cos == 0.0 {
            return;
        }
        let side = if w.dot(n) >= 0.0 { 1.0 } else { -1.0 };
        let from = Ray::new((p + side * self.scene.epsilon() * n).as_vec3(), w.as_vec3());
        if visible(self.scene, self.caster, &from, camera.eye()) {
            splat(x, y, l * (cos * importance / d2));
        }
    }
}

impl<C: RayCaster + ?Sized> Technique for LightTechnique<'_, C> {
    fn layout(&self) -> FilmLayout {
        FilmLayout {
            layers: vec![(LIGHT_LAYER.into(), LayerKind::Light)],
            develop: vec![Term::shown(LIGHT_LAYER)],
        }
    }

    fn passes(&self) -> Vec<PassPlan> {
        vec![PassPlan {
            name: "light tracing",
            camera_layers: vec![],
            light_layer: Some(LIGHT_LAYER),
            budget: self.budget,
        }]
    }

    fn sample(&self, _pass: usize, _ray: Ray, _s: &mut Sampler, _out: &mut [Rgb]) {}

    fn light_path(&self, _pass: usize, s: &mut Sampler, splat: &mut dyn FnMut(f64, f64, Rgb)) {
        let Some(e) = self.scene.lights().sample_emission(s.next_2d(), s.next_2d()) else { return };
        if let (Some(n), Some(emitted)) = (e.normal, e.emitted) {
            self.connect(e.point, n, |w| if w.dot(n) > 0.0 { emitted } else { Rgb::BLACK }, splat);
        }
        let offset = e.normal.map_or(Vec3::ZERO, |n| self.scene.epsilon() * n);
        let mut ray = Ray::new((e.point + offset).as_vec3(), e.direction.as_vec3());
        let mut beta = e.weight;
        let start = beta.max_component().max(1e-300);
        for depth in 1..self.tracer.max_depth {
            let Some(hit) = self.caster.intersect(&ray) else { return };
            let v = vertex(self.scene, &ray, hit.t, hit.triangle, [hit.u, hit.v]);
            if !v.faces_path() {
                return;
            }
            if !v.material.is_delta() {
                let frame = &v.frame;
                let wi = v.wo;
                self.connect(v.p, v.info.normal, |w| beta * v.material.eval(frame.to_local(w), wi), splat);
            }
            let Some(bs) = v.material.sample(v.wo, s.next_3d()) else { return };
            beta = beta * bs.weight * flux_scale(&v.material, v.wo, bs.wi);
            if depth >= self.tracer.rr_depth {
                let q = (beta.max_component() / start).min(0.95);
                if s.next_1d() >= q {
                    return;
                }
                beta = beta / q;
            }
            ray = spawn(self.scene, &v, v.frame.to_world(bs.wi));
        }
    }
}
