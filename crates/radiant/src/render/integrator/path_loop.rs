//! The path loop: a ray traced vertex by vertex, a [`VertexPolicy`]
//! deciding at each surface hit what the vertex adds (emission counted
//! with or without multiple importance sampling, or skipped; light
//! sampled; a radiosity solution looked up) and how the path goes on
//! (scatter by the whole material or by its diffuse-like or specular-like
//! part, Chen et al. 1991 eq. 5, or stop).
//!
//! The loop owns what every path shares: the throughput `beta`, the last
//! scattering's density (for MIS), Russian roulette after `rr_depth`
//! vertices with survival probability `min(max(beta), 0.95)` (as
//! Mitsuba 3) and the depth limit.

use crate::accel::{Ray, RayCaster};
use crate::geom::Vec3;
use crate::material::{Frame, Material, Rgb};
use crate::render::geometry::{RenderScene, TriangleInfo};
use crate::render::sampler::Sampler;
use std::borrow::Cow;

/// A surface point on a ray.
pub(crate) struct Vertex<'a> {
    pub p: Vec3,
    pub triangle: u32,
    /// Barycentric coordinates of the hit in its triangle (`u`, `v`).
    pub uv: [f32; 2],
    pub info: &'a TriangleInfo,
    /// The material at the point (its textures looked up).
    pub material: Cow<'a, Material>,
    /// The shading frame (interpolated normal, first axis along dp/du).
    pub frame: Frame,
    /// Outgoing direction (toward the previous vertex), shading frame.
    pub wo: Vec3,
}

impl Vertex<'_> {
    /// True when the path arrived on the side that reflects (the front,
    /// or either side of a two-sided material).
    pub fn faces_path(&self) -> bool {
        self.wo.z > 0.0 || self.material.is_two_sided()
    }
}

/// The path so far, as a policy sees it at a vertex.
pub(crate) struct Walk {
    /// Throughput from the camera to this vertex.
    pub beta: Rgb,
    /// Segments so far (1 at the first hit).
    pub depth: u32,
    /// Density of the scattering that led here, or `None` after a delta
    /// lobe or the camera.
    pub last_pdf: Option<f64>,
    /// The previous vertex (the camera at depth 1).
    pub last_p: Vec3,
}

/// How a path goes on after a vertex.
// A `Material` by value (large since the Sandford-Robertson table): one
// `Next` per path vertex lives on the stack; boxing it would allocate per
// bounce in the hottest loop.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Next {
    /// Sample `material` for the next direction and multiply the
    /// throughput by its weight times `scale` (a Russian-roulette or
    /// lobe-choice weight; 1 for none).
    Scatter {
        material: Material,
        scale: f64,
    },
    Stop,
}

/// What a path does at each vertex.
pub(crate) trait VertexPolicy {
    /// What the path estimates (one or several radiances).
    type Out;

    /// Adds what a ray leaving the scene brings (the lights at infinity)
    /// to `out`; nothing by default.
    fn escaped(&self, _scene: &RenderScene, _ray: &Ray, _walk: &Walk, _out: &mut Self::Out) {}

    /// Adds the vertex's contribution to `out` and says how to go on.
    fn visit<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        out: &mut Self::Out,
    ) -> Next;
}

/// Depth limits of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Limits {
    pub max_depth: u32,
    /// Depth from which Russian roulette may end a path (`u32::MAX`: never).
    pub rr_depth: u32,
}

/// Traces `ray` through `scene`, letting `policy` decide at each vertex.
pub(crate) fn walk<C: RayCaster + ?Sized, P: VertexPolicy>(
    scene: &RenderScene,
    caster: &C,
    ray: Ray,
    limits: Limits,
    s: &mut Sampler,
    policy: &P,
    out: &mut P::Out,
) {
    let mut ray = ray;
    let mut walk = Walk { beta: Rgb::WHITE, depth: 0, last_pdf: None, last_p: ray.origin.as_dvec3() };
    for depth in 1..=limits.max_depth {
        walk.depth = depth;
        let Some(hit) = caster.intersect(&ray) else {
            policy.escaped(scene, &ray, &walk, out);
            break;
        };
        let v = vertex(scene, &ray, hit.t, hit.triangle, [hit.u, hit.v]);
        let Next::Scatter { material, scale } = policy.visit(scene, caster, &v, &walk, s, out) else { break };
        let Some(bs) = material.sample(v.wo, s.next_3d()) else { break };
        walk.beta *= bs.weight;
        if scale != 1.0 {
            walk.beta = walk.beta * scale;
        }
        walk.last_pdf = (!bs.delta).then_some(bs.pdf);
        walk.last_p = v.p;
        if depth >= limits.rr_depth {
            let q = walk.beta.max_component().min(0.95);
            if s.next_1d() >= q {
                break;
            }
            walk.beta = walk.beta / q;
        }
        let wi = v.frame.to_world(bs.wi);
        ray = spawn(scene, &v, wi);
    }
}

/// The vertex where `ray` hits `triangle` at distance `t`.
pub(crate) fn vertex<'a>(
    scene: &'a RenderScene,
    ray: &Ray,
    t: f32,
    triangle: u32,
    uv: [f32; 2],
) -> Vertex<'a> {
    let info = scene.triangle(triangle);
    let p = ray.origin.as_dvec3() + t as f64 * ray.direction.as_dvec3();
    let (frame, tex) = scene.shading(triangle, [uv[0] as f64, uv[1] as f64]);
    let wo = frame.to_local(-ray.direction.as_dvec3().normalize());
    let material = scene.materials()[info.material as usize].at(tex);
    Vertex { p, triangle, uv, info, material, frame, wo }
}

/// A ray leaving `v` along world direction `wi`, its origin pushed off
/// the surface to the side `wi` leaves on.
pub(crate) fn spawn(scene: &RenderScene, v: &Vertex, wi: Vec3) -> Ray {
    let side = if wi.dot(v.info.normal) >= 0.0 { 1.0 } else { -1.0 };
    let origin = v.p + side * scene.epsilon() * v.info.normal;
    Ray::new(origin.as_vec3(), wi.as_vec3())
}

/// True when the segment from the ray origin of `from` to `to` is clear
/// (stopping `epsilon` short of `to`).
pub(crate) fn visible<C: RayCaster + ?Sized>(scene: &RenderScene, caster: &C, from: &Ray, to: Vec3) -> bool {
    let d = to - from.origin.as_dvec3();
    let length = d.length();
    let t_max = ((length - scene.epsilon()) / length).max(0.0) as f32;
    !caster.occluded(&Ray { origin: from.origin, direction: d.as_vec3(), t_min: 0.0, t_max })
}
