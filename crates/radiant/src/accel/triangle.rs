//! Watertight ray/triangle intersection (Woop, Benthin & Wald 2013,
//! "Watertight Ray/Triangle Intersection", JCGT 2(1)).
//!
//! The ray is mapped by a shear and scale to the +z axis; the triangle's
//! vertices, translated to the ray origin, are sheared the same way and
//! the 2D edge functions U, V, W of the origin against the projected edges
//! decide the hit. Every edge function is computed from the two vertices of
//! its edge only, in the same order for both triangles sharing the edge, so
//! a ray through a shared edge or vertex hits at least one of the triangles
//! (no cracks). Edge functions that round to exactly zero are recomputed in
//! `f64` (the paper's fallback), which resolves the remaining ties.
//!
//! Both sides are hit: the signs of U, V, W only have to agree.
//!
//! This one-triangle form serves the brute-force and grid casters and is
//! the slow twin of the BVH's four-lane test ([`super::block`]), which
//! must return the same bits.

use super::{Ray, Vec3f};

/// The per-ray part of the test: the dominant axis permutation and the
/// shear constants (paper, Fig. 6: `kz`, `kx`, `ky`, `Sx`, `Sy`, `Sz`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WatertightRay {
    origin: Vec3f,
    /// Rows of the shear as vectors: `x' = p[kx] - Sx p[kz]` is
    /// `rows[0] . p` with `rows[0] = e_kx - Sx e_kz`, and likewise for y'
    /// and `z' = Sz p[kz]`. The zero and unit entries make each dot
    /// product round exactly like the paper's two-term expression, so the
    /// test stays watertight without indexing by axis in the inner loop.
    rows: [Vec3f; 3],
    t_min: f32,
}

/// Where a ray crosses a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TriangleHit {
    pub t: f32,
    /// Weight of vertex 1.
    pub u: f32,
    /// Weight of vertex 2.
    pub v: f32,
}

/// The ray's axis permutation and shear (paper, Fig. 6): `k = [kx, ky,
/// kz]` with `kz` the dominant axis of the direction, and `s = [Sx, Sy,
/// Sz]`, so that a point `p` relative to the origin maps to
/// `(p[kx] - Sx p[kz], p[ky] - Sy p[kz], Sz p[kz])`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Shear {
    pub k: [usize; 3],
    pub s: [f32; 3],
}

impl Shear {
    /// `None` for a zero or non-finite direction or origin, or a NaN
    /// `t_min`: such a ray hits nothing.
    #[inline(always)]
    pub fn new(ray: &Ray) -> Option<Shear> {
        let d = ray.direction;
        if !d.is_finite() || !ray.origin.is_finite() || d == Vec3f::ZERO || ray.t_min.is_nan() {
            return None;
        }
        let kz = d.abs().max_position();
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the projected triangle (paper, Sec. 3).
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Shear { k: [kx, ky, kz], s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]] })
    }
}

impl WatertightRay {
    /// Precomputes the shear for `ray`; `None` for a ray that hits nothing
    /// (see [`Shear::new`]).
    #[inline]
    pub fn new(ray: &Ray) -> Option<WatertightRay> {
        let Shear { k: [kx, ky, kz], s: [sx, sy, sz] } = Shear::new(ray)?;
        let unit = |k: usize| Vec3f::AXES[k];
        let rows = [unit(kx) - sx * unit(kz), unit(ky) - sy * unit(kz), sz * unit(kz)];
        Some(WatertightRay { origin: ray.origin, rows, t_min: ray.t_min })
    }

    /// The hit with `triangle` for `t` in `(t_min, t_max)`, if any.
    #[inline(always)]
    pub fn intersect(&self, triangle: &[Vec3f; 3], t_max: f32) -> Option<TriangleHit> {
        let [rx, ry, rz] = self.rows;
        let a = triangle[0] - self.origin;
        let b = triangle[1] - self.origin;
        let c = triangle[2] - self.origin;
        let (ax, ay) = (rx.dot(a), ry.dot(a));
        let (bx, by) = (rx.dot(b), ry.dot(b));
        let (cx, cy) = (rx.dot(c), ry.dot(c));
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            u = edge_f64(cx, cy, bx, by);
            v = edge_f64(ax, ay, cx, cy);
            w = edge_f64(bx, by, ax, ay);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        let t_scaled = u * rz.dot(a) + v * rz.dot(b) + w * rz.dot(c);
        // t = T / det, compared with the range after the division, unlike
        // the paper's division-free test (Fig. 6): T against t_max * det
        // rounds differently from T * (1 / det), so of two hits a rounding
        // apart the one tested first could win. Compared after dividing,
        // the closest hit is the least reported t in any order of tests.
        // A zero or NaN determinant gives an infinite or NaN t: no hit.
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t > self.t_min && t < t_max) {
            return None;
        }
        Some(TriangleHit { t, u: v * inv, v: w * inv })
    }
}

/// The 2D edge function `px * qy - py * qx` in `f64`, for the ties that
/// round to zero in `f32`.
#[cold]
pub(crate) fn edge_f64(px: f32, py: f32, qx: f32, qy: f32) -> f32 {
    (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
}

/// The hit of `ray` with one triangle, for tests and one-off queries.
pub fn intersect_triangle(ray: &Ray, triangle: &[Vec3f; 3]) -> Option<super::Hit> {
    let hit = WatertightRay::new(ray)?.intersect(triangle, ray.t_max)?;
    Some(super::Hit { t: hit.t, triangle: 0, u: hit.u, v: hit.v })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const TRI: [Vec3f; 3] = [Vec3f::new(0.0, 0.0, 0.0), Vec3f::new(1.0, 0.0, 0.0), Vec3f::new(0.0, 1.0, 0.0)];

    #[test]
    fn front_and_back_hits_give_t_and_barycentrics() {
        for (z, dz) in [(1.0, -1.0), (-2.0, 1.0)] {
            let ray = Ray::new(Vec3f::new(0.25, 0.5, z), Vec3f::new(0.0, 0.0, dz));
            let hit = intersect_triangle(&ray, &TRI).unwrap();
            assert_relative_eq!(hit.t, z.abs());
            assert_relative_eq!(hit.u, 0.25);
            assert_relative_eq!(hit.v, 0.5);
            let p = (1.0 - hit.u - hit.v) * TRI[0] + hit.u * TRI[1] + hit.v * TRI[2];
            assert_relative_eq!(p.distance(ray.at(hit.t)), 0.0, epsilon = 1e-6);
        }
    }

    #[test]
    fn misses_outside_and_respects_t_range() {
        let down = Vec3f::new(0.0, 0.0, -1.0);
        assert!(intersect_triangle(&Ray::new(Vec3f::new(0.6, 0.6, 1.0), down), &TRI).is_none());
        let mut ray = Ray::new(Vec3f::new(0.2, 0.2, 1.0), down);
        ray.t_max = 1.0;
        assert!(intersect_triangle(&ray, &TRI).is_none(), "t_max is exclusive");
        ray.t_max = 1.001;
        assert!(intersect_triangle(&ray, &TRI).is_some());
        ray.t_min = 1.0;
        assert!(intersect_triangle(&ray, &TRI).is_none(), "t_min is exclusive");
        let behind = Ray::new(Vec3f::new(0.2, 0.2, -1.0), down);
        assert!(intersect_triangle(&behind, &TRI).is_none());
    }

    #[test]
    fn parallel_rays_and_degenerate_triangles_miss() {
        let along = Ray::new(Vec3f::new(-1.0, 0.2, 0.0), Vec3f::X);
        assert!(intersect_triangle(&along, &TRI).is_none(), "a ray in the plane has det = 0");
        let line = [Vec3f::ZERO, Vec3f::X, 2.0 * Vec3f::X];
        let ray = Ray::new(Vec3f::new(0.5, 0.0, 1.0), -Vec3f::Z);
        assert!(intersect_triangle(&ray, &line).is_none());
        let point = [Vec3f::ONE; 3];
        assert!(intersect_triangle(&Ray::new(Vec3f::new(1.0, 1.0, 2.0), -Vec3f::Z), &point).is_none());
    }

    #[test]
    fn shared_edge_is_hit_by_one_of_two_triangles() {
        // Two triangles of the unit square share the diagonal (0,0)-(1,1).
        let t1 = [Vec3f::ZERO, Vec3f::X, Vec3f::new(1.0, 1.0, 0.0)];
        let t2 = [Vec3f::ZERO, Vec3f::new(1.0, 1.0, 0.0), Vec3f::Y];
        for k in 0..=1000 {
            let s = k as f32 / 1000.0;
            let direction = Vec3f::new(0.1, -0.3, -1.0);
            let on_edge = Ray::new(Vec3f::new(s, s, 0.0) - direction, direction);
            assert!(
                intersect_triangle(&on_edge, &t1).is_some() || intersect_triangle(&on_edge, &t2).is_some(),
                "ray through the shared edge at s = {s} escaped"
            );
        }
    }
}
