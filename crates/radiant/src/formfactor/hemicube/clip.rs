//! Sutherland-Hodgman clipping of a convex polygon to a face's frustum
//! (Rushmeier, Baum & Hall 1991).
//!
//! In face coordinates (a, b, d) the frustum is d ± a >= 0, d - b >= 0 and
//! d + b >= 0 (top) or b >= 0 (side), plus a near plane d >= near. The near
//! plane keeps the perspective division finite; it removes only geometry
//! inside the cube |a|, |b| <= d < near around the eye, which subtends a
//! visible solid angle only for surfaces closer than `near` to the patch
//! centroid. The engine sets near = 1e-7 x the mesh diagonal, below the
//! relative resolution (2^-24) of the f32 depth buffer.
//!
//! An edge cut by a plane gets its new vertex computed from the endpoint
//! inside the plane towards the one outside, so two polygons sharing the
//! edge (in either direction) get bit-identical vertices and the raster's
//! fill rule stays crack-free after clipping.

/// Most vertices a clipped polygon can have: 4 + one per plane.
pub const MAX_CLIPPED: usize = 4 + 5;

/// A convex polygon in face coordinates (a, b, d).
#[derive(Clone, Copy, Debug)]
pub struct FacePolygon {
    pub vertices: [[f64; 3]; MAX_CLIPPED],
    pub len: usize,
}

impl FacePolygon {
    /// A polygon from up to 4 vertices.
    pub fn new(vertices: &[[f64; 3]]) -> FacePolygon {
        let mut p = FacePolygon { vertices: [[0.0; 3]; MAX_CLIPPED], len: vertices.len() };
        p.vertices[..vertices.len()].copy_from_slice(vertices);
        p
    }

    /// The vertices.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices[..self.len]
    }
}

/// A plane `dot(normal, p) - offset >= 0` (inside).
#[derive(Clone, Copy, Debug)]
struct Plane {
    normal: [f64; 3],
    offset: f64,
}

impl Plane {
    #[inline]
    fn distance(&self, p: &[f64; 3]) -> f64 {
        self.normal[0] * p[0] + self.normal[1] * p[1] + self.normal[2] * p[2] - self.offset
    }
}

/// The five planes of a face frustum with near distance `near`.
fn planes(side: bool, near: f64) -> [Plane; 5] {
    let plane = |a, b, d| Plane { normal: [a, b, d], offset: 0.0 };
    let bottom = if side { plane(0.0, 1.0, 0.0) } else { plane(0.0, 1.0, 1.0) };
    [
        plane(-1.0, 0.0, 1.0),
        plane(1.0, 0.0, 1.0),
        plane(0.0, -1.0, 1.0),
        bottom,
        Plane { normal: [0.0, 0.0, 1.0], offset: near },
    ]
}

/// Clips `polygon` to the frustum of a top (`side` = false) or side face.
/// Returns `None` when nothing is left.
pub fn clip_to_frustum(polygon: &FacePolygon, side: bool, near: f64) -> Option<FacePolygon> {
    let planes = planes(side, near);
    let mut outside_all = [true; 5];
    let mut inside_all = true;
    for v in polygon.vertices() {
        for (k, plane) in planes.iter().enumerate() {
            let inside = plane.distance(v) >= 0.0;
            outside_all[k] &= !inside;
            inside_all &= inside;
        }
    }
    if outside_all.iter().any(|&o| o) {
        return None;
    }
    if inside_all {
        return Some(*polygon);
    }
    let mut current = *polygon;
    for plane in &planes {
        current = clip_to_plane(&current, plane);
        if current.len < 3 {
            return None;
        }
    }
    Some(current)
}

/// One Sutherland-Hodgman pass: the part of `polygon` inside `plane`.
fn clip_to_plane(polygon: &FacePolygon, plane: &Plane) -> FacePolygon {
    let mut out = FacePolygon { vertices: [[0.0; 3]; MAX_CLIPPED], len: 0 };
    let v = polygon.vertices();
    for k in 0..v.len() {
        let (p, q) = (&v[k], &v[(k + 1) % v.len()]);
        let (dp, dq) = (plane.distance(p), plane.distance(q));
        if dp >= 0.0 {
            push(&mut out, *p);
            if dq < 0.0 {
                push(&mut out, crossing(p, dp, q, dq));
            }
        } else if dq >= 0.0 {
            push(&mut out, crossing(q, dq, p, dp));
        }
    }
    out
}

#[inline]
fn push(polygon: &mut FacePolygon, v: [f64; 3]) {
    // A convex polygon gains at most one vertex per plane, so this holds
    // within MAX_CLIPPED; the guard only protects against NaN input.
    if polygon.len < MAX_CLIPPED {
        polygon.vertices[polygon.len] = v;
        polygon.len += 1;
    }
}

/// The point where the edge from `inside` (distance `di` >= 0) to
/// `outside` (distance `d_out` < 0) meets the plane.
#[inline]
fn crossing(inside: &[f64; 3], di: f64, outside: &[f64; 3], d_out: f64) -> [f64; 3] {
    let t = di / (di - d_out);
    std::array::from_fn(|k| inside[k] + t * (outside[k] - inside[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area_on_screen(p: &FacePolygon) -> f64 {
        let v: Vec<[f64; 2]> = p.vertices().iter().map(|v| [v[0] / v[2], v[1] / v[2]]).collect();
        (0..v.len())
            .map(|k| {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum::<f64>()
            .abs()
            / 2.0
    }

    #[test]
    fn a_plane_covering_the_view_clips_to_the_screen() {
        let big = FacePolygon::new(&[[-5.0, -5.0, 2.0], [5.0, -5.0, 2.0], [5.0, 5.0, 2.0], [-5.0, 5.0, 2.0]]);
        let top = clip_to_frustum(&big, false, 1e-6).unwrap();
        assert!((area_on_screen(&top) - 4.0).abs() < 1e-12);
        let side = clip_to_frustum(&big, true, 1e-6).unwrap();
        assert!((area_on_screen(&side) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn polygons_behind_or_outside_are_dropped_and_inside_ones_kept() {
        let behind = FacePolygon::new(&[[0.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]]);
        assert!(clip_to_frustum(&behind, false, 1e-6).is_none());
        let below = FacePolygon::new(&[[0.0, -0.1, 1.0], [0.5, -0.1, 1.0], [0.0, -0.5, 1.0]]);
        assert!(clip_to_frustum(&below, true, 1e-6).is_none());
        let inside = FacePolygon::new(&[[0.0, 0.0, 1.0], [0.5, 0.0, 1.0], [0.0, 0.5, 1.0]]);
        assert_eq!(clip_to_frustum(&inside, true, 1e-6).unwrap().vertices(), inside.vertices());
    }

    #[test]
    fn a_shared_edge_clips_to_identical_vertices() {
        // Two triangles sharing the edge p-q, which leaves the frustum.
        let (p, q) = ([0.2, 0.1, 1.0], [3.0, 0.3, 1.0]);
        let a = clip_to_frustum(&FacePolygon::new(&[p, q, [0.1, 0.8, 1.0]]), false, 1e-6).unwrap();
        let b = clip_to_frustum(&FacePolygon::new(&[q, p, [0.4, -0.7, 1.0]]), false, 1e-6).unwrap();
        let cut = [1.0, 0.1 + 0.2 * 0.8 / 2.8, 1.0];
        let find = |poly: &FacePolygon| {
            poly.vertices().iter().find(|v| v[0] > 0.99 && (0.0..0.25).contains(&v[1])).copied()
        };
        let (va, vb) = (find(&a).unwrap(), find(&b).unwrap());
        assert_eq!(va, vb);
        assert!((va[1] - cut[1]).abs() < 1e-15);
    }
}
