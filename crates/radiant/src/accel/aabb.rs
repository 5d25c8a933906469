//! Axis-aligned boxes in `f32` and the ray/box slab test.

use super::{Ray, Vec3f};

/// An axis-aligned box; empty when `min > max` on some axis. Boxes may be
/// flat (zero extent along an axis): a wall of an axis-aligned room is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aabb3f {
    pub min: Vec3f,
    pub max: Vec3f,
}

impl Aabb3f {
    pub const EMPTY: Aabb3f = Aabb3f { min: Vec3f::INFINITY, max: Vec3f::NEG_INFINITY };

    /// The bounds of a triangle.
    pub fn of_triangle(t: &[Vec3f; 3]) -> Aabb3f {
        Aabb3f { min: t[0].min(t[1]).min(t[2]), max: t[0].max(t[1]).max(t[2]) }
    }

    pub fn union(self, other: Aabb3f) -> Aabb3f {
        Aabb3f { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    pub fn grow(self, p: Vec3f) -> Aabb3f {
        Aabb3f { min: self.min.min(p), max: self.max.max(p) }
    }

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// Half the surface area, the SAH's measure (0 for an empty box). A
    /// flat box keeps the area of its face, so flat walls still compare.
    pub fn half_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.max - self.min;
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// The ray quantities the slab test uses, computed once per ray (Williams
/// et al. 2005, "An efficient and robust ray-box intersection algorithm").
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SlabRay {
    pub origin: Vec3f,
    /// 1 / direction, with zero components replaced by a tiny value of the
    /// same sign so that no `0 * inf = NaN` appears for rays in a slab plane.
    pub inv_dir: Vec3f,
    pub t_min: f32,
}

/// Widens a box's far distance to cover the rounding of the three slab
/// products: 1 + 2 gamma(3) (Ize 2013, "Robust BVH Ray Traversal"), so a
/// triangle on a box face is never culled by the box.
pub(crate) const FAR_SCALE: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

impl SlabRay {
    #[inline(always)]
    pub fn new(ray: &Ray) -> SlabRay {
        let safe = |d: f32| if d.abs() < 1e-30 { 1e-30f32.copysign(d) } else { d };
        let d = ray.direction;
        let inv_dir = Vec3f::new(1.0 / safe(d.x), 1.0 / safe(d.y), 1.0 / safe(d.z));
        SlabRay { origin: ray.origin, inv_dir, t_min: ray.t_min }
    }

    /// The entry distance into `[min, max]` when the ray meets the box
    /// within `(t_min, t_max)`, else `None`. Plain compares (not the
    /// NaN-aware `f32::min`): the inverse direction is finite, so no NaN.
    #[inline(always)]
    pub fn hit(&self, min: Vec3f, max: Vec3f, t_max: f32) -> Option<f32> {
        let (o, inv) = (self.origin, self.inv_dir);
        let (x0, x1) = ((min.x - o.x) * inv.x, (max.x - o.x) * inv.x);
        let (y0, y1) = ((min.y - o.y) * inv.y, (max.y - o.y) * inv.y);
        let (z0, z1) = ((min.z - o.z) * inv.z, (max.z - o.z) * inv.z);
        let enter = fmax(fmax(fmin(x0, x1), fmin(y0, y1)), fmax(fmin(z0, z1), self.t_min));
        let exit = fmin(fmin(fmax(x0, x1), fmax(y0, y1)), fmax(z0, z1)) * FAR_SCALE;
        (enter <= fmin(exit, t_max)).then_some(enter)
    }
}

#[inline(always)]
pub(crate) fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
pub(crate) fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}
