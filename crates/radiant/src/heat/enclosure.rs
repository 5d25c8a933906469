//! Is a mesh a closed enclosure? Decided from the geometry alone, so that a
//! form-factor engine's closure error is never mistaken for an opening.
//!
//! The mesh's polygons (each counter-clockwise about its front normal) are
//! a closed surface when their boundaries cancel: along every line, each
//! stretch of polygon edge is covered as often in one direction as in the
//! other. Coverage is compared on the line, not vertex by vertex, so
//! T-junctions (a wall split in two beside an undivided one) still close.
//! A closed surface bounds the radiating region when the fronts face into
//! a bounded region: the signed volume (1/3) Σ_f A_f n_f · c_f (divergence
//! theorem with outward normals) is then negative, since the fronts point
//! into it. Outward-facing bodies alone are closed surfaces too, but with
//! positive volume: what they emit escapes.

use crate::geom::{Mesh, Vec3};
use std::collections::HashMap;

/// Relative size (to the mesh's extent) under which two points on a line
/// count as the same.
const TOLERANCE: f64 = 1e-7;

/// What the geometry says about the enclosure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnclosureShape {
    /// Every edge is matched and the fronts face into a bounded region.
    pub closed: bool,
    /// Total length of polygon edges not matched by an edge running the
    /// other way (length units): the rims of the openings.
    pub open_edge_length: f64,
    /// Signed volume of the region the fronts face (negative when bounded).
    pub signed_volume: f64,
}

/// A line in space on a grid: its canonical direction (to 1e-6) and the
/// point of it nearest the origin (to the tolerance).
type LineKey = ([i64; 3], [i64; 3]);

/// An edge's signed interval (t_a, t_b) along its line's direction.
type Interval = (f64, f64);

/// Checks whether `mesh` is a closed enclosure.
pub fn enclosure_shape(mesh: &Mesh) -> EnclosureShape {
    let extent = mesh.bounds().extent().max_element().max(f64::MIN_POSITIVE);
    let tol = TOLERANCE * extent;
    let mut lines: HashMap<LineKey, Vec<Interval>> = HashMap::new();
    let mut signed_volume = 0.0;
    for patch in mesh.patches() {
        signed_volume += patch.area * patch.normal.dot(patch.centroid) / 3.0;
        let v = patch.polygon.vertices();
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let Some((key, interval)) = on_line(a, b, tol) else { continue };
            lines.entry(key).or_default().push(interval);
        }
    }
    let open_edge_length: f64 = lines.values_mut().map(|edges| unmatched_length(edges, tol)).sum();
    EnclosureShape { closed: open_edge_length <= tol && signed_volume < 0.0, open_edge_length, signed_volume }
}

/// The line of edge a → b as a key (canonical direction d and the point
/// of the line nearest the origin, on grids of 1e-6 and `tol`) and the
/// edge's signed interval along d: (t_a, t_b), running backwards when
/// t_b < t_a.
fn on_line(a: Vec3, b: Vec3, tol: f64) -> Option<(LineKey, Interval)> {
    let mut d = (b - a).normalize_or_zero();
    if d == Vec3::ZERO || (b - a).length() <= tol {
        return None;
    }
    let lead = if d.x.abs() > 1e-6 {
        d.x
    } else if d.y.abs() > 1e-6 {
        d.y
    } else {
        d.z
    };
    if lead < 0.0 {
        d = -d;
    }
    let foot = a - a.dot(d) * d;
    let key = ((d * 1e6).round().as_i64vec3().to_array(), (foot / tol).round().as_i64vec3().to_array());
    Some((key, (a.dot(d), b.dot(d))))
}

/// Length along one line where forward and backward edges do not cancel.
fn unmatched_length(edges: &[Interval], tol: f64) -> f64 {
    let mut events: Vec<(f64, i32)> = Vec::with_capacity(2 * edges.len());
    for &(ta, tb) in edges {
        let (lo, hi, sign) = if ta < tb { (ta, tb, 1) } else { (tb, ta, -1) };
        events.push((lo, sign));
        events.push((hi, -sign));
    }
    events.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    let (mut coverage, mut unmatched) = (0, 0.0);
    let mut k = 0;
    while k < events.len() {
        // Events within the tolerance happen at one point.
        let at = events[k].0;
        while k < events.len() && events[k].0 <= at + tol {
            coverage += events[k].1;
            k += 1;
        }
        if coverage != 0 && k < events.len() {
            unmatched += events[k].0 - at;
        }
    }
    unmatched
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{SurfaceMode, builtin_mesh};

    #[test]
    fn enclosures_are_closed_and_plates_or_bodies_are_not() {
        for name in ["cube", "geometry1", "geometry2", "geometry2-n4"] {
            let shape = enclosure_shape(&builtin_mesh(name, SurfaceMode::Groups).unwrap());
            assert!(shape.closed, "{name}: {shape:?}");
        }
        let plates = enclosure_shape(&builtin_mesh("parallel-plates", SurfaceMode::Groups).unwrap());
        assert!(!plates.closed && (plates.open_edge_length - 8.0).abs() < 1e-9, "{plates:?}");
        // The cube turned inside out: a closed surface facing outward.
        let cube = builtin_mesh("cube", SurfaceMode::Groups).unwrap();
        let mut outward = Mesh::new();
        let s = outward.add_surface("body");
        for p in cube.patches() {
            let mut v = p.polygon.vertices().to_vec();
            v.reverse();
            outward.add_polygon(s, &v).unwrap();
        }
        let shape = enclosure_shape(&outward);
        assert!(!shape.closed && shape.open_edge_length == 0.0 && shape.signed_volume > 0.0, "{shape:?}");
    }

    #[test]
    fn t_junctions_close_and_a_missing_wall_opens() {
        // The unit cube with its floor split in two halves (T-junctions on
        // two walls' bottom edges), then without one of the halves.
        let cube = builtin_mesh("cube", SurfaceMode::Groups).unwrap();
        let build = |with_second_half: bool| {
            let mut mesh = Mesh::new();
            let s = mesh.add_surface("walls");
            for p in &cube.patches()[..4] {
                mesh.add_polygon(s, p.polygon.vertices()).unwrap();
            }
            mesh.add_polygon(s, cube.patches()[5].polygon.vertices()).unwrap();
            let f = mesh.add_surface("floor");
            let half = |x0: f64| {
                [
                    Vec3::new(x0, 0.0, 0.0),
                    Vec3::new(x0 + 0.5, 0.0, 0.0),
                    Vec3::new(x0 + 0.5, 1.0, 0.0),
                    Vec3::new(x0, 1.0, 0.0),
                ]
            };
            mesh.add_polygon(f, &half(0.0)).unwrap();
            if with_second_half {
                mesh.add_polygon(f, &half(0.5)).unwrap();
            }
            mesh
        };
        assert_eq!(cube.patches()[4].normal, Vec3::Z, "the cube's fifth face is the floor");
        let closed = enclosure_shape(&build(true));
        assert!(closed.closed, "{closed:?}");
        let open = enclosure_shape(&build(false));
        assert!(!open.closed && (open.open_edge_length - 3.0).abs() < 1e-9, "{open:?}");
    }
}
