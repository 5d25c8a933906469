//! Ray casting: the query interface shared by every acceleration structure.
//!
//! Ray tracing works in `f32` (positions, directions, distances): it is the
//! inner loop of the image-synthesis half, and single precision is accurate
//! enough for visibility once hit points are offset along the normal.
//!
//! Three casters share the [`RayCaster`] trait: [`Bvh`] (the fast one),
//! [`UniformGrid`] (the document's spatial subdivision) and [`BruteForce`]
//! (the slow twin both are tested against). All use the watertight
//! triangle test of [`intersect_triangle`]; the BVH runs it on blocks of
//! four triangles at once, with AVX2 intrinsics where the CPU has them
//! and portable code elsewhere, all with the same result bits. Batches of
//! rays go through [`RayCaster::intersect_many`] and
//! [`RayCaster::occluded_many`], which the BVH walks several at a time.

mod aabb;
mod block;
mod brute;
mod bvh;
mod grid;
mod kernels;
mod pages;
mod sah;
#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(test)]
mod tests;
mod traverse;
mod triangle;
mod wide;

pub use brute::BruteForce;
pub use bvh::{Bvh, BvhError, BvhStats};
pub use glam::Vec3 as Vec3f;
pub use grid::{GSII_RESOLUTION, UniformGrid};
pub use triangle::intersect_triangle;

/// A ray `origin + t * direction` for `t` in `(t_min, t_max)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3f,
    /// Need not be normalised; `t` is measured in units of its length.
    pub direction: Vec3f,
    pub t_min: f32,
    pub t_max: f32,
}

impl Ray {
    /// A ray over `(0, infinity)`.
    pub fn new(origin: Vec3f, direction: Vec3f) -> Ray {
        Ray { origin, direction, t_min: 0.0, t_max: f32::INFINITY }
    }

    /// The segment from `a` to `b`, without its end points (shadow rays).
    pub fn segment(a: Vec3f, b: Vec3f, epsilon: f32) -> Ray {
        Ray { origin: a, direction: b - a, t_min: epsilon, t_max: 1.0 - epsilon }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3f {
        self.origin + t * self.direction
    }
}

/// The closest intersection of a ray with a triangle of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the triangle in the list the structure was built from.
    pub triangle: u32,
    /// Barycentric coordinates of the hit: point = (1-u-v) p0 + u p1 + v p2.
    pub u: f32,
    pub v: f32,
}

/// Closest-hit and any-hit queries over a fixed set of triangles.
pub trait RayCaster: Sync {
    /// The closest hit with `t` in `(t_min, t_max)`, if any. Triangles are
    /// hit from both sides; the caller decides what a back-side hit means.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;

    /// True when any triangle is hit with `t` in `(t_min, t_max)`.
    fn occluded(&self, ray: &Ray) -> bool;

    /// `hits[i] = self.intersect(&rays[i])` for every ray, the same answers
    /// as one ray at a time; a caster may trace the rays together (the
    /// [`Bvh`] overlaps their memory accesses), so pass a batch where one
    /// is at hand (camera rays of a tile, shadow rays to one light, the
    /// rays of a light-tracing pass).
    ///
    /// # Panics
    ///
    /// When the slices differ in length.
    fn intersect_many(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit per ray");
        for (ray, hit) in rays.iter().zip(hits) {
            *hit = self.intersect(ray);
        }
    }

    /// `occluded[i] = self.occluded(&rays[i])` for every ray, as
    /// [`RayCaster::intersect_many`].
    ///
    /// # Panics
    ///
    /// When the slices differ in length.
    fn occluded_many(&self, rays: &[Ray], occluded: &mut [bool]) {
        assert_eq!(rays.len(), occluded.len(), "one answer per ray");
        for (ray, answer) in rays.iter().zip(occluded) {
            *answer = self.occluded(ray);
        }
    }
}
