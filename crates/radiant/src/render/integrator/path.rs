//! Unidirectional path tracing (Kajiya 1986) with next-event estimation and
//! multiple importance sampling.
//!
//! Estimates the rendering equation (Chen, Rushmeier, Miller & Turner 1991, eq. 4):
//! `L_o = L_e + integral f_r L_i cos(theta_i) dw_i`. At each non-delta
//! vertex one light is sampled (area, point, spot, environment or
//! directional) and one BSDF direction is drawn; for area and environment
//! lights the two are combined with Veach's power
//! heuristic `w = p_a^2 / (p_a^2 + p_b^2)` (Veach & Guibas 1995). Paths are
//! ended by Russian roulette after `rr_depth` vertices with survival
//! probability `min(max(beta), 0.95)` (as Mitsuba 3; Chen, Rushmeier, Miller & Turner 1991, eq. 11,
//! plays the same role) and by `max_depth`.
//!
//! Depth counts path segments as Mitsuba's `max_depth` does: 1 sees emitters
//! only, 2 adds direct illumination.

use crate::accel::{Hit, Ray, RayCaster};
use crate::geom::Vec3;
use crate::material::{Frame, Material, Rgb};
use crate::render::geometry::{RenderScene, TriangleInfo};
use crate::render::sampler::Sampler;
use std::borrow::Cow;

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
fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 { 0.0 } else { a2 / (a2 + b2) }
}

/// A surface point on a ray.
struct Vertex<'a> {
    p: Vec3,
    info: &'a TriangleInfo,
    /// The material at the point (its textures looked up).
    material: Cow<'a, Material>,
    /// The shading frame (interpolated normal, tangent along dp/du).
    frame: Frame,
    /// Outgoing direction (toward the previous vertex), local frame.
    wo: Vec3,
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
        let (mut l, mut beta, mut ray) = (Rgb::BLACK, Rgb::WHITE, ray);
        // Density of the last BSDF sample, or None after a delta lobe / the
        // camera (then emission is counted without MIS).
        let mut last_pdf: Option<f64> = None;
        let mut last_p = ray.origin.as_dvec3();
        for depth in 1..=self.max_depth {
            let Some(hit) = caster.intersect(&ray) else {
                l += beta * self.escaped(scene, &ray, last_pdf);
                break;
            };
            let v = self.vertex(scene, &ray, &hit);
            // Emitters radiate from their geometric front (shading normals
            // change how they reflect, not where they emit).
            let cos_emit = -v.info.normal.dot(ray.direction.as_dvec3().normalize());
            if cos_emit > 0.0 && !v.info.emission.is_black() {
                let weight = match last_pdf {
                    None => 1.0,
                    Some(pb) => {
                        let d = v.p.distance(last_p);
                        power_heuristic(
                            pb,
                            scene.lights().pdf_triangle(hit.triangle, v.info.area, d, cos_emit),
                        )
                    }
                };
                l += beta * v.info.emission * weight;
            }
            if depth == self.max_depth || (v.wo.z <= 0.0 && !v.material.is_two_sided()) {
                break;
            }
            if !v.material.is_delta() {
                l += beta * self.direct(scene, caster, &v, s);
            }
            let Some(bs) = v.material.sample(v.wo, s.next_3d()) else { break };
            beta *= bs.weight;
            last_pdf = (!bs.delta).then_some(bs.pdf);
            last_p = v.p;
            if depth >= self.rr_depth {
                let q = beta.max_component().min(0.95);
                if s.next_1d() >= q {
                    break;
                }
                beta = beta / q;
            }
            let wi = v.frame.to_world(bs.wi);
            ray = self.spawn(scene, &v, wi);
        }
        l
    }

    /// Radiance from the lights at infinity along a ray that leaves the
    /// scene, MIS-weighted against their sampling in [`Self::direct`].
    fn escaped(&self, scene: &RenderScene, ray: &Ray, last_pdf: Option<f64>) -> Rgb {
        let d = ray.direction.as_dvec3().normalize();
        let l = scene.lights().environment_radiance(d);
        match last_pdf {
            _ if l.is_black() => l,
            None => l,
            Some(pb) => l * power_heuristic(pb, scene.lights().pdf_environment(d)),
        }
    }

    fn vertex<'a>(&self, scene: &'a RenderScene, ray: &Ray, hit: &Hit) -> Vertex<'a> {
        let info = scene.triangle(hit.triangle);
        let p = ray.origin.as_dvec3() + hit.t as f64 * ray.direction.as_dvec3();
        let (frame, uv) = scene.shading(hit.triangle, [hit.u as f64, hit.v as f64]);
        let wo = frame.to_local(-ray.direction.as_dvec3().normalize());
        Vertex { p, info, material: scene.materials()[info.material as usize].at(uv), frame, wo }
    }

    /// A ray leaving `v` along world direction `wi`, its origin pushed off
    /// the surface to the side `wi` leaves on.
    fn spawn(&self, scene: &RenderScene, v: &Vertex, wi: Vec3) -> Ray {
        let side = if wi.dot(v.info.normal) >= 0.0 { 1.0 } else { -1.0 };
        let origin = v.p + side * scene.epsilon() * v.info.normal;
        Ray::new(origin.as_vec3(), wi.as_vec3())
    }

    /// Next-event estimate at `v`: one light sample, MIS-weighted for area
    /// lights.
    fn direct<C: RayCaster + ?Sized>(
        &self,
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
        let shadow = self.spawn(scene, v, ls.wi);
        let to_light = ls.point - shadow.origin.as_dvec3();
        let length = to_light.length();
        let t_max = ((length - scene.epsilon()) / length).max(0.0) as f32;
        let segment = Ray { origin: shadow.origin, direction: to_light.as_vec3(), t_min: 0.0, t_max };
        if caster.occluded(&segment) {
            return Rgb::BLACK;
        }
        let weight = if ls.delta { 1.0 } else { power_heuristic(ls.pdf, v.material.pdf(v.wo, wi)) };
        f * ls.radiance * (wi.z.abs() * weight / ls.pdf)
    }
}
