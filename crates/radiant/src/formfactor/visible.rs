//! The hidden part of a receiver seen from a point, and its factor.
//!
//! From a point x in front of receiver j, the set of points y of j hidden
//! by a convex occluder B is j ∩ C, C the cone of directions from x that
//! meet B ([`Cone`]), provided B has first been clipped to the front of j's
//! plane (a segment from x to y ∈ j lies wholly in front of that plane, so
//! only that part of B can cut it; see [`Polytope::clip_front_into`]). Only the
//! part P of j in front of dx's tangent plane counts, so each hidden set is
//! the convex polygon Q_k = P ∩ C_k, and several occluders hide their union.
//!
//! The factor of a planar region is Lambert's contour integral over its
//! boundary (Baum, Rushmeier & Winget 1989, eq. 4),
//!
//! F_{dx→Q} = (1 / 2π) Σ_edges γ n · (R_b × R_a) / |R_b × R_a|,
//!
//! a sum of independent terms, one per boundary segment a → b. The boundary
//! of Q_1 ∪ … ∪ Q_m is made of the parts of each Q_k's edges that lie
//! inside no other Q_l, so the union's factor is the sum of the terms of
//! those parts: O(m² E) work for m polygons of E edges, exact to rounding,
//! without cutting the union into convex pieces (which can multiply the
//! pieces at every overlap). Edges shared by two polygons count once when
//! both have the region on the same side (edges along j's boundary or dx's
//! tangent plane, which every Q_k shares; the lower k keeps them) and twice
//! with opposite directions when the region lies on both sides, where their
//! terms cancel.
//!
//! [`Polytope::clip_front_into`]: super::occluder::Polytope::clip_front_into

use super::analytic::{edge_term, point_to_planar};
use super::occluder::Cone;
use crate::geom::Vec3;
use std::f64::consts::PI;

/// Relative distance (to the receiver's extent) under which a segment's
/// end counts as lying on an edge line of another polygon.
const ON_LINE: f64 = 1e-12;

/// Scratch for [`hidden_factor`].
#[derive(Clone, Debug, Default)]
pub struct HiddenScratch {
    /// j clipped to the front of dx's tangent plane.
    front: Vec<Vec3>,
    work: Vec<Vec3>,
    buffer: Vec<Vec3>,
    /// The hidden polygons Q_k, end to end, with their end offsets.
    hidden: Vec<Vec3>,
    ends: Vec<usize>,
    /// Their bounding boxes.
    boxes: Vec<(Vec3, Vec3)>,
    /// Parameter intervals of one edge covered by other polygons.
    covered: Vec<(f64, f64)>,
}

/// The part of convex polygon `p` with m · (y − apex) ≥ 0, into `out`
/// (Sutherland-Hodgman against one plane); empty when under a triangle.
fn clip_half(p: &[Vec3], apex: Vec3, m: Vec3, out: &mut Vec<Vec3>) {
    out.clear();
    let n = p.len();
    for k in 0..n {
        let (a, b) = (p[k], p[(k + 1) % n]);
        let (sa, sb) = (m.dot(a - apex), m.dot(b - apex));
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            out.push(a + (b - a) * (sa / (sa - sb)));
        }
    }
    if out.len() < 3 {
        out.clear();
    }
}

/// Appends p ∩ C to `out` (nothing when they do not overlap); `work` and
/// `buffer` are scratch.
fn append_clipped(
    p: &[Vec3],
    cone: &Cone,
    out: &mut Vec<Vec3>,
    work: &mut Vec<Vec3>,
    buffer: &mut Vec<Vec3>,
) {
    if cone.empty {
        return;
    }
    work.clear();
    work.extend_from_slice(p);
    for &m in &cone.normals {
        // Most planes leave the polygon whole or empty: no copy then.
        let inside = work.iter().filter(|v| m.dot(**v - cone.apex) >= 0.0).count();
        if inside == work.len() {
            continue;
        }
        if inside == 0 {
            return;
        }
        clip_half(work, cone.apex, m, buffer);
        std::mem::swap(work, buffer);
        if work.is_empty() {
            return;
        }
    }
    out.extend_from_slice(work);
}

/// The parameter interval of the segment a → b inside convex polygon `q`
/// (counter-clockwise about `front`), or `None`. A segment along one of
/// q's edge lines counts as inside across that line when `keep_shared`
/// and the edge runs the same way, and as outside otherwise.
fn inside_interval(
    a: Vec3,
    b: Vec3,
    q: &[Vec3],
    front: Vec3,
    eps: f64,
    keep_shared: bool,
) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let n = q.len();
    for k in 0..n {
        let (c, d) = (q[k], q[(k + 1) % n]);
        let edge = d - c;
        let length = edge.length();
        if length <= eps {
            continue;
        }
        let across = front.cross(edge / length);
        let (sa, sb) = (across.dot(a - c), across.dot(b - c));
        if sa.abs() <= eps && sb.abs() <= eps {
            if keep_shared && edge.dot(b - a) > 0.0 {
                continue;
            }
            return None;
        }
        if sa <= 0.0 && sb <= 0.0 {
            return None;
        }
        let t = sa / (sa - sb);
        if sa < 0.0 {
            lo = lo.max(t);
        } else if sb < 0.0 {
            hi = hi.min(t);
        }
        if lo >= hi {
            return None;
        }
    }
    Some((lo, hi))
}

/// The point and planes one union is measured from.
#[derive(Clone, Copy)]
struct View {
    x: Vec3,
    /// dx's unit normal.
    normal: Vec3,
    /// The receiver's unit front normal.
    front: Vec3,
    /// [`ON_LINE`] times the receiver's extent.
    eps: f64,
}

/// Σ of the terms of the parts of edge a → b of polygon `k` that lie
/// inside no other polygon.
fn exposed_term(view: &View, k: usize, a: Vec3, b: Vec3, s: &mut HiddenScratch) -> f64 {
    let View { x, normal, front, eps } = *view;
    s.covered.clear();
    let (lo, hi) = (a.min(b) - eps, a.max(b) + eps);
    let mut start = 0;
    for (l, &end) in s.ends.iter().enumerate() {
        let (box_lo, box_hi) = s.boxes[l];
        if l != k
            && box_lo.cmple(hi).all()
            && lo.cmple(box_hi).all()
            && let Some(iv) = inside_interval(a, b, &s.hidden[start..end], front, eps, l < k)
        {
            s.covered.push(iv);
        }
        start = end;
    }
    s.covered.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    let point = |t: f64| a + (b - a) * t - x;
    let (mut sum, mut from) = (0.0, 0.0f64);
    for &(lo, hi) in &s.covered {
        if lo > from {
            sum += edge_term(normal, point(from), point(lo));
        }
        from = from.max(hi);
    }
    if from < 1.0 {
        sum += edge_term(normal, point(from), point(1.0));
    }
    sum
}

/// Σ over the hidden part of F_{dx→hidden}: the factor from the
/// differential area at `x` (unit normal `normal`) to the part of receiver
/// `j` (convex, counter-clockwise about its unit front normal `front`) that
/// `cones` hide. Each cone must come from an occluder clipped to the front
/// of j's plane.
pub fn hidden_factor(
    x: Vec3,
    normal: Vec3,
    j: &[Vec3],
    front: Vec3,
    cones: &[Cone],
    scratch: &mut HiddenScratch,
) -> f64 {
    let s = scratch;
    clip_half(j, x, normal, &mut s.front);
    if s.front.is_empty() {
        return 0.0;
    }
    s.hidden.clear();
    s.ends.clear();
    s.boxes.clear();
    let eps = ON_LINE * extent(&s.front);
    for cone in cones {
        let start = s.hidden.len();
        append_clipped(&s.front, cone, &mut s.hidden, &mut s.work, &mut s.buffer);
        if s.hidden.len() > start {
            let q = &s.hidden[start..];
            if twice_area(q, front) > eps * extent(q) {
                let bounds = q.iter().fold((q[0], q[0]), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
                s.boxes.push(bounds);
                s.ends.push(s.hidden.len());
            } else {
                s.hidden.truncate(start);
            }
        }
    }
    match s.ends.len() {
        0 => 0.0,
        1 => point_to_planar(x, normal, &s.hidden, front),
        _ => union_factor(View { x, normal, front, eps }, s),
    }
}

/// The largest coordinate difference from the first vertex.
fn extent(p: &[Vec3]) -> f64 {
    p.iter().fold(0.0f64, |m, v| m.max((*v - p[0]).abs().max_element()))
}

/// Twice the signed area of planar polygon `p` about unit normal `front`.
fn twice_area(p: &[Vec3], front: Vec3) -> f64 {
    (1..p.len() - 1).map(|k| front.dot((p[k] - p[0]).cross(p[k + 1] - p[0]))).sum()
}

/// F_{dx→Q_1 ∪ … ∪ Q_m} by the terms of the union's boundary.
fn union_factor(view: View, s: &mut HiddenScratch) -> f64 {
    let mut sum = 0.0;
    let mut start = 0;
    for k in 0..s.ends.len() {
        let end = s.ends[k];
        for e in start..end {
            let (a, b) = (s.hidden[e], s.hidden[if e + 1 == end { start } else { e + 1 }]);
            sum += exposed_term(&view, k, a, b, s);
        }
        start = end;
    }
    (sum / (2.0 * PI)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formfactor::occluder::Polytope;
    use proptest::prelude::*;

    /// F_{dx→P ∩ ⋂_{k ∈ S} C_k} for the subset S of `cones` (bit mask).
    fn intersection_factor(
        x: Vec3,
        normal: Vec3,
        j: &[Vec3],
        front: Vec3,
        cones: &[Cone],
        mask: usize,
    ) -> f64 {
        let (mut p, mut buffer) = (j.to_vec(), Vec::new());
        for (k, cone) in cones.iter().enumerate() {
            if mask & (1 << k) != 0 {
                let mut out = Vec::new();
                append_clipped(&p, cone, &mut out, &mut Vec::new(), &mut buffer);
                p = out;
            }
        }
        if p.len() < 3 { 0.0 } else { point_to_planar(x, normal, &p, front) }
    }

    fn square(centre: Vec3, half: f64, z: f64) -> Vec<Vec3> {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|(u, v)| Vec3::new(centre.x + u * half, centre.y + v * half, z))
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]

        /// The boundary sum equals inclusion-exclusion over every subset of
        /// up to four overlapping flat blockers (both exact to rounding).
        #[test]
        fn union_matches_inclusion_exclusion(
            blockers in proptest::collection::vec((-0.6..0.6f64, -0.6..0.6f64, 0.1..0.5f64, 0.3..1.7f64), 1..5),
            tilt in -0.5..0.5f64,
            share in proptest::bool::ANY,
        ) {
            let x = Vec3::new(0.1, -0.2, 0.0);
            let normal = Vec3::new(tilt, 0.2, 1.0).normalize();
            // Receiver at z = 2 facing down (counter-clockwise from below).
            let j = [Vec3::new(-1.0, -1.0, 2.0), Vec3::new(-1.0, 1.0, 2.0), Vec3::new(1.0, 1.0, 2.0), Vec3::new(1.0, -1.0, 2.0)];
            let front = -Vec3::Z;
            let cones: Vec<Cone> = blockers
                .iter()
                .enumerate()
                .map(|(k, &(cx, cy, half, z))| {
                    // `share`: every blocker at one height, so edges of their
                    // shadows may coincide with j's boundary together.
                    let z = if share { 1.0 } else { z };
                    let half = if share && k % 2 == 0 { 2.0 } else { half };
                    let body = Polytope::flat(&square(Vec3::new(cx, cy, 0.0), half, z), Vec3::Z);
                    let mut cone = Cone::default();
                    body.hidden_cone(x, &mut Vec::new(), &mut cone);
                    cone
                })
                .collect();
            let mut scratch = HiddenScratch::default();
            let f = hidden_factor(x, normal, &j, front, &cones, &mut scratch);
            let twin: f64 = (1..1usize << cones.len())
                .map(|mask| {
                    let sign = if mask.count_ones() % 2 == 1 { 1.0 } else { -1.0 };
                    sign * intersection_factor(x, normal, &j, front, &cones, mask)
                })
                .sum();
            prop_assert!((f - twin).abs() < 1e-12, "boundary {} vs inclusion-exclusion {}", f, twin);
        }
    }
}
