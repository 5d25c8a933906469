//! The exact engine against closed forms, closure, reciprocity and View3D.

use radiant::formfactor::analytic::{point_to_polygon, polygon_to_polygon};
use radiant::formfactor::exact::{ExactEngine, ExactOptions, ExactWorkspace, HiddenRule};
use radiant::formfactor::{FormFactorEngine, FormFactorRow, matrix_error, surface_matrix};
use radiant::geom::{Mesh, Vec3};
use radiant::progress::Silent;

/// The six faces of the box [lo, hi], facing out (`outward`) or in.
fn add_box(mesh: &mut Mesh, name: &str, lo: Vec3, hi: Vec3, outward: bool, split: usize) {
    let s = mesh.add_surface(name);
    for axis in 0..3 {
        for side in [false, true] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for a in 0..split {
                for b in 0..split {
                    let corner = |da: usize, db: usize| {
                        let mut p = [0.0; 3];
                        p[axis] = if side { hi[axis] } else { lo[axis] };
                        p[u] = lo[u] + (hi[u] - lo[u]) * (a + da) as f64 / split as f64;
                        p[v] = lo[v] + (hi[v] - lo[v]) * (b + db) as f64 / split as f64;
                        Vec3::from_array(p)
                    };
                    // u × v = +axis: counter-clockwise seen from +axis.
                    let mut quad = vec![corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                    if side != outward {
                        quad.reverse();
                    }
                    mesh.add_polygon(s, &quad).unwrap();
                }
            }
        }
    }
}

/// Occluders that are convex bodies (the rest are flat polygons).
fn convex_bodies(engine: &ExactEngine) -> usize {
    engine.occluders().flat_patch.iter().filter(|p| p.is_none()).count()
}

fn engine_row(engine: &ExactEngine, i: usize) -> FormFactorRow {
    let mut ws: ExactWorkspace = engine.workspace();
    let mut row = FormFactorRow::new(engine.mesh().patches().len());
    engine.row(i, &mut ws, &mut row);
    row
}

#[test]
fn thin_blocker_hides_its_exact_shadow() {
    // Emitter: a tiny plate at the origin facing +z; receiver: the square
    // [-1, 1]² at z = 2 facing down; blocker: a thin closed box over
    // [0, 0.5]² at z ∈ [1, 1 + t]. From (almost) the origin the blocker's
    // bottom face shadows exactly [0, 1]² of the receiver, and its top face
    // a slightly smaller square nested in it, so the visible factor is the
    // receiver's minus the shadow's (a contour integral of the projected
    // square), to O(emitter size) and O(t).
    let mut mesh = Mesh::new();
    let e = 1e-4;
    let s = mesh.add_surface("emitter");
    mesh.add_polygon(
        s,
        &[Vec3::new(-e, -e, 0.0), Vec3::new(e, -e, 0.0), Vec3::new(e, e, 0.0), Vec3::new(-e, e, 0.0)],
    )
    .unwrap();
    let r = mesh.add_surface("receiver");
    let receiver = [
        Vec3::new(-1.0, -1.0, 2.0),
        Vec3::new(-1.0, 1.0, 2.0),
        Vec3::new(1.0, 1.0, 2.0),
        Vec3::new(1.0, -1.0, 2.0),
    ];
    mesh.add_polygon(r, &receiver).unwrap();
    let t = 1e-6;
    add_box(&mut mesh, "blocker", Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.5, 1.0 + t), true, 1);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    assert_eq!(convex_bodies(&engine), 1, "the closed box is one convex occluder");
    let shadow = [
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(0.0, 1.0, 2.0),
        Vec3::new(1.0, 1.0, 2.0),
        Vec3::new(1.0, 0.0, 2.0),
    ];
    let exact =
        point_to_polygon(Vec3::ZERO, Vec3::Z, &receiver) - point_to_polygon(Vec3::ZERO, Vec3::Z, &shadow);
    let f = engine_row(&engine, 0).values()[1];
    // Emitter half-width 1e-4 and thickness 1e-6 move the shadow's edges by
    // about 1e-4 of the receiver's size: F changes by less than 1e-4·F.
    assert!((f - exact).abs() < 1e-4 * exact, "{f} vs {exact}");
}

#[test]
fn slab_wider_than_the_shaft_hides_everything() {
    // A slab wider than the floor-ceiling shaft hides everything: the
    // pair's factor is exactly 0 (the open plates are flat occluders of
    // each other's pairs only, which they own, so they change nothing).
    let mut mesh = Mesh::new();
    let a = mesh.add_surface("floor");
    mesh.add_polygon(
        a,
        &[
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
    )
    .unwrap();
    let b = mesh.add_surface("ceiling");
    mesh.add_polygon(
        b,
        &[
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
        ],
    )
    .unwrap();
    add_box(&mut mesh, "slab", Vec3::new(-0.5, -0.5, 0.4), Vec3::new(1.5, 1.5, 0.6), true, 1);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    assert_eq!(convex_bodies(&engine), 1);
    assert_eq!(engine_row(&engine, 0).values()[1], 0.0, "a slab wider than the shaft hides the ceiling");
}

#[test]
fn enclosure_with_blocker_closes_and_is_reciprocal() {
    // A unit box (walls split 2 x 2, inward) around a convex box blocker:
    // rows sum to 1 and A_i F_ij = A_j F_ji. The hidden part's rule is the
    // only approximation; K = 4, m = 3 resolves the penumbrae to ~1e-4 of
    // a row (measured: 4e-5 on geometry 2 at these settings).
    let mut mesh = Mesh::new();
    add_box(&mut mesh, "room", Vec3::ZERO, Vec3::ONE, false, 2);
    add_box(&mut mesh, "block", Vec3::new(0.3, 0.35, 0.25), Vec3::new(0.6, 0.7, 0.55), true, 1);
    let engine = ExactEngine::new(
        &mesh,
        ExactOptions { hidden: HiddenRule::Fixed { cells: 4, order: 3 }, ..ExactOptions::default() },
    );
    assert_eq!(engine.occluders().bodies.len(), 1, "the room is an enclosure, the block an occluder");
    let patches = mesh.patches();
    let rows: Vec<Vec<f64>> = (0..patches.len()).map(|i| engine_row(&engine, i).values().to_vec()).collect();
    for (i, row) in rows.iter().enumerate() {
        let sum: f64 = row.iter().sum();
        assert!((sum - 1.0).abs() < 5e-4, "row {i}: sum {sum}");
        for (j, &f) in row.iter().enumerate() {
            let gap = (patches[i].area * f - patches[j].area * rows[j][i]).abs();
            assert!(gap < 2e-4 * patches[i].area, "({i}, {j}): {gap}");
        }
    }
    // Pairs the block cannot touch are the exact unoccluded factors: the
    // floor and a wall patch beside each other under nothing.
    let (floor, wall) = (0, 1);
    let exact =
        polygon_to_polygon(patches[floor].polygon.vertices(), patches[wall].polygon.vertices(), 1e-10).value;
    assert!((rows[floor][wall] - exact).abs() < 1e-6, "{} vs {exact}", rows[floor][wall]);
}

/// The default engine's matrix of builtin `name` against View3D's tight
/// one (data/reference/README.md), with the engine's own
/// estimate of the mean row error.
fn against_view3d(name: &str, fixture: &str) -> (radiant::formfactor::MatrixError, f64) {
    let mesh = radiant::scene::builtin_mesh(name, radiant::scene::SurfaceMode::Faces).unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/reference/viewfactors")
        .join(fixture);
    let (_, reference) = radiant::io::read_npy_f64(&path).unwrap();
    let m = surface_matrix(&ExactEngine::new(&mesh, ExactOptions::default()), &Silent).unwrap();
    let total: f64 = m.areas().iter().sum();
    let estimate = m.row_errors().iter().zip(m.areas()).map(|(e, a)| e * a).sum::<f64>() / total;
    (matrix_error(m.values(), &reference, m.areas()), estimate)
}

#[test]
fn geometry2_default_meets_view3d_accuracy() {
    // View3D's own default matrix: 1.27e-4 and 2.24e-4 from the tight one.
    let (e, estimate) = against_view3d("geometry2-n4", "geometry2_n4.view3d_tight.npy");
    assert!(e.mean_row_l1 <= 1.27e-4 && e.max_entry <= 2.24e-4, "{e:?}");
    // The engine's estimate bounds the error it makes (View3D's tight
    // matrix is itself about 1e-5 from converged).
    assert!(estimate >= e.mean_row_l1 - 2e-5, "estimate {estimate} for {e:?}");
}

#[test]
#[ignore = "about 25 CPU seconds"]
fn geometry1_default_meets_view3d_accuracy() {
    // View3D's own default matrix: 3.14e-4 and 4.03e-5 from the tight one.
    let (e, estimate) = against_view3d("geometry1-n4", "geometry1_n4.view3d_tight.npy");
    assert!(e.mean_row_l1 <= 3.14e-4, "{e:?}");
    assert!(estimate >= e.mean_row_l1 - 5e-5, "estimate {estimate} for {e:?}");
}

#[test]
fn fixed_rule_converges_to_view3d_on_geometry2() {
    // The slow twin: the composite K x K rule of order 3 (K = 4).
    let mesh = radiant::scene::builtin_mesh("geometry2-n4", radiant::scene::SurfaceMode::Faces).unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/reference/viewfactors/geometry2_n4.view3d_tight.npy");
    let (_, reference) = radiant::io::read_npy_f64(&path).unwrap();
    let fixed = ExactOptions { hidden: HiddenRule::Fixed { cells: 4, order: 3 }, ..ExactOptions::default() };
    let m = surface_matrix(&ExactEngine::new(&mesh, fixed), &Silent).unwrap();
    let e = matrix_error(m.values(), &reference, m.areas());
    assert!(e.mean_row_l1 <= 6e-5 && e.max_entry <= 1.3e-4, "{e:?}");
}

#[test]
fn upper_rows_mirrored_are_the_full_rows() {
    // The reciprocal path (pairs j > i, mirrored) against full rows.
    let mut mesh = Mesh::new();
    add_box(&mut mesh, "room", Vec3::ZERO, Vec3::ONE, false, 2);
    add_box(&mut mesh, "block", Vec3::new(0.3, 0.35, 0.25), Vec3::new(0.6, 0.7, 0.55), true, 1);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    let n = mesh.patches().len();
    let patches = mesh.patches();
    for i in 0..n {
        let full = engine_row(&engine, i);
        for j in 0..n {
            let mirrored = if j > i {
                full.values()[j]
            } else {
                engine_row(&engine, j).values()[i] * patches[j].area / patches[i].area
            };
            assert!(
                (full.values()[j] - mirrored).abs() <= 1e-15,
                "({i}, {j}): {} vs {mirrored}",
                full.values()[j]
            );
        }
    }
}

/// A regular n-gon of radius r at height z, facing +z or −z, as a fan of
/// n triangles around its centre (an open, non-convex component).
fn add_fan(mesh: &mut Mesh, name: &str, r: f64, z: f64, n: usize, up: bool) {
    let s = mesh.add_surface(name);
    let point = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        Vec3::new(r * t.cos(), r * t.sin(), z)
    };
    let c = Vec3::new(0.0, 0.0, z);
    for k in 0..n {
        let tri = if up { [c, point(k), point(k + 1)] } else { [c, point(k + 1), point(k)] };
        mesh.add_polygon(s, &tri).unwrap();
    }
}

#[test]
fn coplanar_fans_do_not_occlude_facing_disks() {
    // Coaxial disks (Howell C-41, r1 = 0.5, r2 = 1, h = 1) as two fans of
    // 128 triangles: each triangle is a flat occluder (the fallback), but
    // one lying in the emitter's or the receiver's plane cannot cut a
    // segment between them, so every pair is unoccluded and the exact
    // engine returns the analytic factors (the fixed Gauss rule is within
    // 3e-7 of them per pair). This also bounds the work: before, every
    // fan triangle touched every shaft (they share the centre) and the
    // edge-on triangles were taken to hide everything.
    let mut mesh = Mesh::new();
    add_fan(&mut mesh, "a", 0.5, 0.0, 128, true);
    add_fan(&mut mesh, "b", 1.0, 1.0, 128, false);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    assert_eq!(engine.occluders().bodies.len(), 256, "open fans occlude triangle by triangle");
    let m = surface_matrix(&engine, &Silent).unwrap();
    let analytic = surface_matrix(&radiant::formfactor::AnalyticEngine::new(&mesh, 1e-8), &Silent).unwrap();
    assert!((m.get(0, 1) - analytic.get(0, 1)).abs() < 1e-6, "{} vs {}", m.get(0, 1), analytic.get(0, 1));
    assert!((m.get(1, 0) - analytic.get(1, 0)).abs() < 1e-6, "{} vs {}", m.get(1, 0), analytic.get(1, 0));
    assert_eq!((m.get(0, 0), m.get(1, 1)), (0.0, 0.0), "a flat fan does not see itself");
    // The inscribed 128-gons are 0.04 % short of the disks' areas.
    let exact = radiant::formfactor::closed_form::coaxial_disks(0.5, 1.0, 1.0);
    assert!((m.get(0, 1) - exact).abs() < 1e-3 * exact, "{} vs C-41 {exact}", m.get(0, 1));
}
