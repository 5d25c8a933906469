//! Faces as files give them: measured for planarity and convexity, and
//! split into triangles when they are not planar convex polygons.
//!
//! A face's plane is the one through its vertex mean with Newell's normal
//! (Newell's method: the normal of the best-fitting plane of a polygon,
//! exact for a planar one; Sutherland, Sproull & Schumacker 1974). Its
//! non-planarity is the largest vertex distance from that plane divided by
//! the face's diameter. Faces that are not planar convex polygons are
//! triangulated by ear clipping (Meisters 1975: every simple polygon of
//! more than three vertices has two non-overlapping ears) in that plane:
//! every triangle of the result has its vertices on the face, so each is
//! exactly planar and the union covers the face's projection.

use super::Vec3;

/// Relative tolerance for planarity: largest vertex distance from the
/// face's plane divided by its diameter. Below it a face is used as one
/// planar polygon; above it, as triangles of its own vertices.
pub const PLANARITY_TOLERANCE: f64 = 1e-5;

/// Relative tolerance for a zero area or a straight angle: area divided by
/// diameter squared.
pub(crate) const DEGENERACY_TOLERANCE: f64 = 1e-12;

/// Newell's vector of a vertex loop: twice the area times the unit normal.
pub fn newell(vertices: &[Vec3]) -> Vec3 {
    let n = vertices.len();
    (0..n).fold(Vec3::ZERO, |acc, k| acc + vertices[k].cross(vertices[(k + 1) % n]))
}

/// Largest distance between two vertices.
pub fn diameter(vertices: &[Vec3]) -> f64 {
    let mut d: f64 = 0.0;
    for (a, p) in vertices.iter().enumerate() {
        for q in &vertices[a + 1..] {
            d = d.max(p.distance(*q));
        }
    }
    d
}

/// The largest vertex distance from the face's Newell plane divided by its
/// diameter (0 for a planar face); None when the face has no area.
pub fn non_planarity(vertices: &[Vec3]) -> Option<f64> {
    let normal = newell(vertices).try_normalize()?;
    let diameter = diameter(vertices);
    let mean = vertices.iter().sum::<Vec3>() / vertices.len() as f64;
    let off = vertices.iter().map(|v| (*v - mean).dot(normal).abs()).fold(0.0, f64::max);
    Some(off / diameter)
}

/// True when every corner of the loop turns left about `normal` (or goes
/// straight on), i.e. the polygon is convex and counter-clockwise.
pub fn is_convex(vertices: &[Vec3], normal: Vec3) -> bool {
    let n = vertices.len();
    let d = diameter(vertices);
    (0..n).all(|k| {
        let (a, b, c) = (vertices[k], vertices[(k + 1) % n], vertices[(k + 2) % n]);
        (b - a).cross(c - b).dot(normal) > -DEGENERACY_TOLERANCE * d * d
    })
}

/// Triangles (indices into `vertices`, counter-clockwise about the face's
/// Newell normal) covering the face, by ear clipping in its plane. A loop
/// that is not simple (it crosses itself) still gives `n - 2` triangles:
/// when no ear is left, the sharpest remaining corner is cut. Triangles may
/// be degenerate where vertices are collinear; callers drop those.
pub fn ear_clip(vertices: &[Vec3]) -> Vec<[usize; 3]> {
    let n = vertices.len();
    if n < 3 {
        return Vec::new();
    }
    let normal = newell(vertices).try_normalize().unwrap_or(Vec3::Z);
    let (u, v) = normal.any_orthonormal_pair();
    let flat: Vec<[f64; 2]> = vertices.iter().map(|p| [p.dot(u), p.dot(v)]).collect();
    let mut ring: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut k = 0;
    let mut misses = 0;
    while ring.len() > 3 {
        let m = ring.len();
        let (a, b, c) = (ring[(k + m - 1) % m], ring[k % m], ring[(k + 1) % m]);
        if is_ear(&flat, &ring, a, b, c) || misses >= m {
            let b_at = k % m;
            let cut = if misses >= m { sharpest(&flat, &ring) } else { b_at };
            let mm = ring.len();
            out.push([ring[(cut + mm - 1) % mm], ring[cut], ring[(cut + 1) % mm]]);
            ring.remove(cut);
            k = cut.min(ring.len() - 1);
            misses = 0;
        } else {
            k = (k + 1) % m;
            misses += 1;
        }
    }
    out.push([ring[0], ring[1], ring[2]]);
    out
}

/// Twice the signed area of the 2D triangle `a b c`.
fn cross2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// `a b c` is an ear: a strictly convex corner at `b` whose triangle holds
/// no other vertex of the remaining loop (on its boundary counts as in).
fn is_ear(flat: &[[f64; 2]], ring: &[usize], a: usize, b: usize, c: usize) -> bool {
    let (pa, pb, pc) = (flat[a], flat[b], flat[c]);
    let area = cross2(pa, pb, pc);
    let scale = [pa, pb, pc].iter().map(|p| p[0].abs().max(p[1].abs())).fold(0.0, f64::max).max(1e-300);
    if area <= DEGENERACY_TOLERANCE * scale * scale {
        return false;
    }
    ring.iter().filter(|&&i| i != a && i != b && i != c).all(|&i| {
        let p = flat[i];
        if p == pa || p == pb || p == pc {
            return true;
        }
        !(cross2(pa, pb, p) >= 0.0 && cross2(pb, pc, p) >= 0.0 && cross2(pc, pa, p) >= 0.0)
    })
}

/// The position in `ring` of the corner with the largest left turn (the
/// least bad cut when no ear exists).
fn sharpest(flat: &[[f64; 2]], ring: &[usize]) -> usize {
    let m = ring.len();
    let turn = |k: usize| cross2(flat[ring[(k + m - 1) % m]], flat[ring[k]], flat[ring[(k + 1) % m]]);
    (0..m).max_by(|&x, &y| turn(x).total_cmp(&turn(y))).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(v: &[Vec3], tris: &[[usize; 3]]) -> f64 {
        tris.iter().map(|t| 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).length()).sum()
    }

    /// An L-shaped hexagon (area 3) and a comb of 5 teeth: ear clipping
    /// covers each exactly once, with every triangle facing the polygon's
    /// normal.
    #[test]
    fn non_convex_polygons_are_covered_once() {
        let l = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)];
        let mut comb = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 1.0)];
        for k in (0..5).rev() {
            let x = 2.0 * k as f64;
            comb.extend([(x + 1.0, 1.0), (x + 1.0, 3.0), (x, 3.0), (x, 1.0)]);
        }
        for (loop2d, exact) in [(l.to_vec(), 3.0), (comb, 10.0 + 5.0 * 2.0)] {
            let v: Vec<Vec3> = loop2d.iter().map(|&(x, y)| Vec3::new(x, y, 0.5 * x)).collect();
            assert!(!is_convex(&v, newell(&v).normalize()));
            let tris = ear_clip(&v);
            assert_eq!(tris.len(), v.len() - 2);
            assert!((area(&v, &tris) - exact * 1.25f64.sqrt()).abs() < 1e-12, "{}", area(&v, &tris));
            let n = newell(&v);
            assert!(tris.iter().all(|t| (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).dot(n) > -1e-12));
        }
    }

    /// A quad with one corner lifted by h: non-planarity h / diameter
    /// about its Newell plane, and its two triangles keep the four
    /// vertices.
    #[test]
    fn lifted_quad_measures_and_splits() {
        let h = 1e-3;
        let v = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, h), Vec3::Y];
        // The Newell plane passes through the mean at a quarter-h tilt: each
        // vertex is h/4 off it (projected on the unit normal).
        let relative = non_planarity(&v).unwrap();
        let n = newell(&v).normalize();
        assert!((relative - 0.25 * h * n.z / diameter(&v)).abs() < 1e-15, "{relative}");
        let tris = ear_clip(&v);
        assert_eq!(tris.len(), 2);
        let mut used: Vec<usize> = tris.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used, [0, 1, 2, 3]);
        assert_eq!(non_planarity(&[Vec3::ZERO, Vec3::X, 2.0 * Vec3::X]), None);
    }

    /// An L: its three ears cover it exactly, leaving a degenerate last
    /// triangle on the diagonal (the case callers drop).
    #[test]
    fn an_l_leaves_a_degenerate_remainder() {
        let l = [(0.1, 0.9), (0.5, 0.9), (0.5, 0.7), (0.3, 0.7), (0.3, 0.5), (0.1, 0.5)];
        let v: Vec<Vec3> = l.iter().map(|&(x, z)| Vec3::new(x, 0.001, z)).collect();
        let tris = ear_clip(&v);
        let area_of = |t: &[usize; 3]| 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).length();
        assert_eq!(tris.iter().filter(|t| area_of(t) > 1e-12).count(), 3, "{tris:?}");
        assert!((area(&v, &tris) - 0.12).abs() < 1e-12);
    }

    /// A bow-tie (self-crossing) loop still gives n - 2 triangles, from
    /// its own vertices, without looping for ever.
    #[test]
    fn self_crossing_loops_terminate() {
        let v = [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::X, Vec3::Y, Vec3::new(0.5, 2.0, 0.0)];
        let tris = ear_clip(&v);
        assert_eq!(tris.len(), 3);
        assert!(tris.iter().flatten().all(|&i| i < v.len()));
    }
}
