//! Built-in geometries: the source document's two hemi-cube test
//! geometries and small enclosures with closed-form view factors.
//!
//! Test geometry 1 and 2 are those of Rushmeier, Baum & Hall 1991 (Figures 4a and 4b,
//! Table 1). Geometry 2 is built exactly as the reference mesh
//! `data/reference/viewfactors/geometry2_n4.obj` (same vertices, faces and
//! face order), so results can be compared face by face with View3D's.
//! All lengths are in metres; every enclosure wall faces into the enclosure.

use super::surfaces::{MeshBuilder, SurfaceMode};
use crate::geom::{Mesh, Vec3};
use glam::DMat3;
use thiserror::Error;

/// A built-in geometry's name and what it is (for help texts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Builtin {
    pub name: &'static str,
    pub description: &'static str,
}

/// The built-in geometries [`builtin`] knows.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "geometry1",
        description: "unit cube enclosure and a 4 x 4 x 4 array of cubes of side 0.1 (the hemi-cube paper's test geometry 1, 390 polygons)",
    },
    Builtin {
        name: "geometry1-n<K>",
        description: "geometry 1 with each wall split K x K, K = 1 to 1000 (geometry1-n4: 480 polygons, as in the View3D comparison)",
    },
    Builtin {
        name: "geometry2",
        description: "unit cube enclosure and two tilted cylinders of 140 polygons each (the hemi-cube paper's test geometry 2, 286 polygons)",
    },
    Builtin {
        name: "geometry2-n<K>",
        description: "geometry 2 with each wall split K x K, K = 1 to 1000 (geometry2-n4 is the View3D reference mesh, 376 polygons)",
    },
    Builtin { name: "cube", description: "closed unit cube, walls facing inward (6 polygons)" },
    Builtin { name: "parallel-plates", description: "two unit squares facing each other 1 apart" },
    Builtin {
        name: "perpendicular-plates",
        description: "two unit squares at a right angle sharing an edge",
    },
];

/// An unknown built-in name.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unknown built-in geometry {name:?}; valid names: {}", valid_names())]
pub struct UnknownBuiltin {
    pub name: String,
}

fn valid_names() -> String {
    BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
}

/// Largest K of `geometry2-n<K>` (6 million wall polygons).
const MAX_WALL_SPLIT: u32 = 1000;

/// The built-in geometry called `name` (see [`BUILTINS`]).
pub fn builtin_mesh(name: &str, mode: SurfaceMode) -> Result<Mesh, UnknownBuiltin> {
    let walls = |n: &str| n.parse::<u32>().ok().filter(|n| (1..=MAX_WALL_SPLIT).contains(n));
    match name {
        "geometry1" => Ok(geometry1(mode)),
        "geometry2" => Ok(geometry2(1, mode)),
        "cube" => Ok(cube(mode)),
        "parallel-plates" => Ok(parallel_plates(mode)),
        "perpendicular-plates" => Ok(perpendicular_plates(mode)),
        _ => match (
            name.strip_prefix("geometry1-n").and_then(walls),
            name.strip_prefix("geometry2-n").and_then(walls),
        ) {
            (Some(n), _) => Ok(geometry1_walls(n, mode)),
            (_, Some(n)) => Ok(geometry2(n, mode)),
            _ => Err(UnknownBuiltin { name: name.to_owned() }),
        },
    }
}

/// Which way a box's faces point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Facing {
    Inward,
    Outward,
}

const AXES: [char; 3] = ['x', 'y', 'z'];

/// Adds the six faces of the box `[lo, hi]`, each split `n x n`, in the
/// order x-, x+, y-, y+, z-, z+; `name(axis, side)` names face `side` (0 at
/// `lo`, 1 at `hi`) across `axis`.
///
/// Face `(axis a, side 0)` facing inward spans the next two axes (u, v) =
/// (a+1, a+2) so that u x v = +a; the other side or facing swaps them. Cells
/// run u-major, each counter-clockwise from its (u, v)-lowest corner, as in
/// the reference mesh.
fn add_box(
    b: &mut MeshBuilder,
    lo: Vec3,
    hi: Vec3,
    n: u32,
    facing: Facing,
    name: impl Fn(usize, usize) -> String,
) {
    for axis in 0..3 {
        for side in 0..2 {
            let (next, after) = ((axis + 1) % 3, (axis + 2) % 3);
            let swap = (side == 1) != (facing == Facing::Outward);
            let (u, v) = if swap { (after, next) } else { (next, after) };
            let mut origin = lo;
            origin[axis] = if side == 0 { lo[axis] } else { hi[axis] };
            let point = |i: u32, j: u32| {
                let mut p = origin;
                p[u] = lo[u] + (hi[u] - lo[u]) * f64::from(i) / f64::from(n);
                p[v] = lo[v] + (hi[v] - lo[v]) * f64::from(j) / f64::from(n);
                p
            };
            let group = name(axis, side);
            for i in 0..n {
                for j in 0..n {
                    let quad = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)];
                    b.add_face(Some(&group), &quad).expect("box faces are valid rectangles");
                }
            }
        }
    }
}

/// The unit cube enclosure `[0,1]^3`, walls split `n x n`, facing inward;
/// surfaces `wall_x0`, `wall_x1`, `wall_y0`, `wall_y1`, `wall_z0`, `wall_z1`.
fn add_enclosure(b: &mut MeshBuilder, n: u32) {
    add_box(b, Vec3::ZERO, Vec3::ONE, n, Facing::Inward, |axis, side| format!("wall_{}{side}", AXES[axis]));
}

fn finish(b: MeshBuilder) -> Mesh {
    b.finish().expect("built-in geometries have faces")
}

/// The closed unit cube `[0,1]^3`, six walls facing inward.
pub fn cube(mode: SurfaceMode) -> Mesh {
    let mut b = MeshBuilder::new(mode);
    add_enclosure(&mut b, 1);
    finish(b)
}

/// Test geometry 1 of Rushmeier, Baum & Hall 1991 (Fig. 4a: "Sixty-four cubes evenly distributed in a
/// cubical enclosure"): the unit enclosure (each wall split `walls x
/// walls`, inward) and a 4 x 4 x 4 array of cubes of side 0.1 centred at
/// 0.125 + 0.25 i, faces outward; cube faces are surfaces
/// `cube_<i>_<j>_<k>_<x|y|z><m|p>` (m at the low side). 6 + 384 = 390
/// polygons with whole walls ([`geometry1`]), 96 + 384 = 480 with walls
/// split 4 x 4.
pub fn geometry1_walls(walls: u32, mode: SurfaceMode) -> Mesh {
    let mut b = MeshBuilder::new(mode);
    add_enclosure(&mut b, walls.max(1));
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                let centre = Vec3::new(i as f64, j as f64, k as f64) * 0.25 + 0.125;
                let name =
                    |axis: usize, side: usize| format!("cube_{i}_{j}_{k}_{}{}", AXES[axis], ["m", "p"][side]);
                add_box(&mut b, centre - 0.05, centre + 0.05, 1, Facing::Outward, name);
            }
        }
    }
    finish(b)
}

/// Test geometry 1 with whole walls: 390 polygons.
pub fn geometry1(mode: SurfaceMode) -> Mesh {
    geometry1_walls(1, mode)
}

/// Segments around a cylinder and stacks along it: 20 x 6 side quads and
/// 2 x 10 cap kites make the document's 140 polygons per cylinder.
const SEGMENTS: usize = 20;
const STACKS: usize = 6;

/// A closed cylinder: axis +y in its own frame, then rotated about its
/// centre.
struct Cylinder {
    name: &'static str,
    centre: Vec3,
    radius: f64,
    height: f64,
    world_from_cylinder: DMat3,
}

impl Cylinder {
    /// Ring `stack` (0 at the bottom), segment `k`: angle 2 pi k / 20 from
    /// +z towards +x.
    fn ring_point(&self, stack: usize, k: usize) -> Vec3 {
        let phi = std::f64::consts::TAU * (k % SEGMENTS) as f64 / SEGMENTS as f64;
        let y = -0.5 * self.height + self.height * stack as f64 / STACKS as f64;
        self.to_world(Vec3::new(self.radius * phi.sin(), y, self.radius * phi.cos()))
    }

    fn to_world(&self, local: Vec3) -> Vec3 {
        self.centre + self.world_from_cylinder * local
    }

    /// Side quads stack by stack, then the cap kites alternating top and
    /// bottom; all faces outward.
    fn add_to(&self, b: &mut MeshBuilder) {
        let side = format!("{}_side", self.name);
        for s in 0..STACKS {
            for k in 0..SEGMENTS {
                let quad = [
                    self.ring_point(s, k),
                    self.ring_point(s, k + 1),
                    self.ring_point(s + 1, k + 1),
                    self.ring_point(s + 1, k),
                ];
                b.add_face(Some(&side), &quad).expect("cylinder side quads are valid");
            }
        }
        let (top, bottom) = (format!("{}_cap_top", self.name), format!("{}_cap_bot", self.name));
        let top_centre = self.to_world(Vec3::new(0.0, 0.5 * self.height, 0.0));
        let bottom_centre = self.to_world(Vec3::new(0.0, -0.5 * self.height, 0.0));
        for i in (0..SEGMENTS).step_by(2) {
            let t = [
                top_centre,
                self.ring_point(STACKS, i),
                self.ring_point(STACKS, i + 1),
                self.ring_point(STACKS, i + 2),
            ];
            b.add_face(Some(&top), &t).expect("cap kites are valid");
            let d =
                [bottom_centre, self.ring_point(0, i + 2), self.ring_point(0, i + 1), self.ring_point(0, i)];
            b.add_face(Some(&bottom), &d).expect("cap kites are valid");
        }
    }
}

/// Test geometry 2 of Rushmeier, Baum & Hall 1991 (Fig. 4b: "Two cylinders of different size and
/// orientation in a cubical enclosure"): the unit enclosure with each wall
/// split `walls x walls` (inward), a cylinder of radius 0.1 and height 0.3
/// centred at (0.7, 0.5, 0.5) tilted 20 degrees about x, and one of radius
/// 0.2 and height 0.4 centred at (0.3, 0.4, 0.6) tilted 30 degrees about z
/// (axes +y before the tilt), 140 polygons each. Surfaces `wall_*`,
/// `cyl1_side`, `cyl1_cap_top`, `cyl1_cap_bot`, `cyl2_*`.
///
/// # Panics
/// If `walls` is 0.
pub fn geometry2(walls: u32, mode: SurfaceMode) -> Mesh {
    assert!(walls > 0, "geometry2 needs at least one polygon per wall");
    let mut b = MeshBuilder::new(mode);
    add_enclosure(&mut b, walls);
    let cylinders = [
        Cylinder {
            name: "cyl1",
            centre: Vec3::new(0.7, 0.5, 0.5),
            radius: 0.1,
            height: 0.3,
            world_from_cylinder: DMat3::from_rotation_x(20f64.to_radians()),
        },
        Cylinder {
            name: "cyl2",
            centre: Vec3::new(0.3, 0.4, 0.6),
            radius: 0.2,
            height: 0.4,
            world_from_cylinder: DMat3::from_rotation_z(30f64.to_radians()),
        },
    ];
    cylinders.iter().for_each(|c| c.add_to(&mut b));
    finish(b)
}

/// Two unit squares 1 apart facing each other: `bottom` (z = 0, normal +z)
/// and `top` (z = 1, normal -z). F(bottom -> top) = 0.19982 (Howell's
/// catalogue C-11, parallel equal rectangles).
pub fn parallel_plates(mode: SurfaceMode) -> Mesh {
    let mut b = MeshBuilder::new(mode);
    let square = |z: f64| {
        [Vec3::new(0.0, 0.0, z), Vec3::X + z * Vec3::Z, Vec3::new(1.0, 1.0, z), Vec3::Y + z * Vec3::Z]
    };
    b.add_face(Some("bottom"), &square(0.0)).expect("valid square");
    let mut top = square(1.0);
    top.reverse();
    b.add_face(Some("top"), &top).expect("valid square");
    finish(b)
}

/// Two unit squares at a right angle sharing the edge x = z = 0:
/// `horizontal` (z = 0, normal +z) and `vertical` (x = 0, normal +x).
/// F = 0.20004 either way (Howell's catalogue C-14, perpendicular
/// rectangles with a common edge).
pub fn perpendicular_plates(mode: SurfaceMode) -> Mesh {
    let mut b = MeshBuilder::new(mode);
    b.add_face(Some("horizontal"), &[Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y])
        .expect("valid square");
    b.add_face(Some("vertical"), &[Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 1.0, 1.0), Vec3::Z])
        .expect("valid square");
    finish(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry1_has_390_surfaces_facing_the_right_way() {
        let m = geometry1(SurfaceMode::Groups);
        assert_eq!(m.surfaces().len(), 390);
        assert_eq!(m.patches().len(), 390);
        let (walls, cubes) = m.patches().split_at(6);
        assert!(walls.iter().all(|p| (p.area - 1.0).abs() < 1e-15));
        assert!(cubes.iter().all(|p| (p.area - 0.01).abs() < 1e-15));
        assert!(
            walls.iter().all(|p| (Vec3::splat(0.5) - p.centroid).dot(p.normal) > 0.0),
            "walls face inward"
        );
        assert_eq!(cube(SurfaceMode::Groups).patches(), walls);
        for (c, faces) in cubes.chunks(6).enumerate() {
            let centre = faces.iter().map(|p| p.centroid).sum::<Vec3>() / 6.0;
            let index = Vec3::new((c / 16) as f64, (c / 4 % 4) as f64, (c % 4) as f64);
            assert!((centre - (0.125 + 0.25 * index)).abs().max_element() < 1e-15);
            assert!(
                faces.iter().all(|p| (centre - p.centroid).dot(p.normal) < 0.0),
                "cube {c} faces outward"
            );
        }
        assert_eq!(m.surfaces()[6].name, "cube_0_0_0_xm");
        assert_eq!(m.surfaces()[389].name, "cube_3_3_3_zp");
    }

    #[test]
    fn lookup_by_name_and_a_helpful_error() {
        assert_eq!(builtin_mesh("geometry2-n4", SurfaceMode::Faces).unwrap().patches().len(), 376);
        assert_eq!(builtin_mesh("geometry2", SurfaceMode::Groups).unwrap().patches().len(), 286);
        assert_eq!(builtin_mesh("geometry1-n4", SurfaceMode::Faces).unwrap().patches().len(), 480);
        assert_eq!(builtin_mesh("parallel-plates", SurfaceMode::Groups).unwrap().surfaces().len(), 2);
        let err = builtin_mesh("geometry3", SurfaceMode::Groups).unwrap_err().to_string();
        assert!(err.contains("geometry3") && err.contains("perpendicular-plates"), "{err}");
        assert!(builtin_mesh("geometry2-n0", SurfaceMode::Groups).is_err());
        assert!(builtin_mesh("geometry2-n1001", SurfaceMode::Groups).is_err());
    }

    #[test]
    fn plates_face_each_other() {
        let pp = parallel_plates(SurfaceMode::Groups);
        assert_eq!([pp.patches()[0].normal, pp.patches()[1].normal], [Vec3::Z, -Vec3::Z]);
        let perp = perpendicular_plates(SurfaceMode::Groups);
        assert_eq!([perp.patches()[0].normal, perp.patches()[1].normal], [Vec3::Z, Vec3::X]);
    }
}
