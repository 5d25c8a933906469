//! Engine tests: closed-form factors (Howell's catalogue), closure,
//! reciprocity, occlusion, raster edge cases through the whole pipeline,
//! and agreement of the coherence variants.

use super::delta::point_polygon_factor;
use super::*;
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::{Mesh, Subdivision, SurfaceId, Vec3};

/// Howell C-11: parallel, directly opposed unit squares at distance 1.
const OPPOSED: f64 = 0.199_824_4;
/// Howell C-14: perpendicular unit squares with a common edge.
const ADJACENT: f64 = 0.200_043_9;

/// The quad o, o + e1, o + e1 + e2, o + e2 (normal e1 x e2).
fn quad(o: Vec3, e1: Vec3, e2: Vec3) -> [Vec3; 4] {
    [o, o + e1, o + e1 + e2, o + e2]
}

fn add(mesh: &mut Mesh, s: SurfaceId, q: [Vec3; 4]) {
    mesh.add_polygon(s, &q).unwrap();
}

/// The six walls of the unit cube, normals inward, one surface each:
/// floor, ceiling, x0, x1, y0, y1.
fn add_room(mesh: &mut Mesh) {
    let (o, x, y, z) = (Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z);
    let walls = [
        ("floor", quad(o, x, y)),
        ("ceiling", quad(z, y, x)),
        ("x0", quad(o, y, z)),
        ("x1", quad(x, z, y)),
        ("y0", quad(o, z, x)),
        ("y1", quad(y, x, z)),
    ];
    for (name, q) in walls {
        let s = mesh.add_surface(name);
        add(mesh, s, q);
    }
}

/// An axis-aligned cube with corner `c` and side `a`, normals outward.
fn add_box(mesh: &mut Mesh, s: SurfaceId, c: Vec3, a: f64) {
    let (x, y, z) = (a * Vec3::X, a * Vec3::Y, a * Vec3::Z);
    for q in
        [quad(c, y, x), quad(c + z, x, y), quad(c, z, y), quad(c + x, y, z), quad(c, x, z), quad(c + y, z, x)]
    {
        add(mesh, s, q);
    }
}

/// The paper's test geometry 1: the unit cube enclosure with a 4 x 4 x 4
/// array of cubes of side 0.1 centred at (0.125 + 0.25 i, ...): 390 polygons.
pub(super) fn geometry1() -> Mesh {
    let mut mesh = Mesh::new();
    add_room(&mut mesh);
    let cubes = mesh.add_surface("cubes");
    for k in 0..64 {
        let centre = Vec3::new((k % 4) as f64, (k / 4 % 4) as f64, (k / 16) as f64) * 0.25 + 0.125;
        add_box(&mut mesh, cubes, centre - 0.05, 0.1);
    }
    mesh
}

fn engine(mesh: &Mesh, resolution: u32, coherence: Coherence) -> HemicubeEngine<'_> {
    let options = HemicubeOptions { resolution, coherence, grid_cells: None };
    HemicubeEngine::new(mesh, options).unwrap()
}

/// Surface-to-surface factors: area-weighted sums of patch rows.
fn surface_factors(engine: &HemicubeEngine, from: SurfaceId) -> Vec<f64> {
    let mesh = engine.mesh();
    let mut ws = engine.workspace();
    let mut row = FormFactorRow::new(mesh.patches().len());
    let mut out = vec![0.0; mesh.surfaces().len()];
    for (i, p) in mesh.patches().iter().enumerate().filter(|(_, p)| p.surface == from) {
        engine.row(i, &mut ws, &mut row);
        for (j, f) in row.nonzeros() {
            out[mesh.patches()[j].surface as usize] += p.area * f;
        }
    }
    let area = mesh.surfaces()[from as usize].area;
    out.iter_mut().for_each(|f| *f /= area);
    out
}

fn room(k: u32) -> Mesh {
    let mut mesh = Mesh::new();
    add_room(&mut mesh);
    mesh.subdivided(Subdivision { factor: k, max_area: None })
}

#[test]
fn cube_faces_match_howell_and_converge() {
    let error = |k: u32, r: u32| {
        let mesh = room(k);
        let f = surface_factors(&engine(&mesh, r, Coherence::ALL_ON), 0);
        let adjacent = (2..6).map(|s| (f[s] - ADJACENT).abs()).fold(0.0, f64::max);
        (f[1] - OPPOSED).abs().max(adjacent)
    };
    let coarse = error(2, 40);
    let fine = error(6, 160);
    // Point-to-patch sampling of the emitter (error O(1/k^2)) and pixel
    // aliasing of the receivers' edges (O(1/R)) both shrink.
    assert!(fine < 0.5 * coarse, "coarse {coarse:e}, fine {fine:e}");
    assert!(fine < 2e-3, "fine {fine:e}");
}

#[test]
fn rows_in_a_closed_cube_sum_to_one() {
    let mesh = room(3);
    for coherence in Coherence::all() {
        let e = engine(&mesh, 64, coherence);
        let mut ws = e.workspace();
        let mut row = FormFactorRow::new(mesh.patches().len());
        for i in 0..mesh.patches().len() {
            e.row(i, &mut ws, &mut row);
            // Every pixel sees a wall: the row is the sum of all 3 R² delta
            // factors, 1 up to summation rounding.
            assert!((row.sum() - 1.0).abs() < 1e-12, "{coherence:?} row {i}: {}", row.sum());
        }
    }
}

#[test]
fn opposed_plates_alone_match_howell() {
    let mut mesh = Mesh::new();
    let a = mesh.add_surface("a");
    add(&mut mesh, a, quad(Vec3::ZERO, Vec3::X, Vec3::Y));
    let b = mesh.add_surface("b");
    add(&mut mesh, b, quad(Vec3::Z, Vec3::Y, Vec3::X));
    let mesh = mesh.subdivided(Subdivision { factor: 8, max_area: None });
    let f = surface_factors(&engine(&mesh, 200, Coherence::ALL_ON), 0);
    assert!((f[1] - OPPOSED).abs() < 1e-3, "{}", f[1]);
}

/// Two parallel unit plates at distance 1, with an optional blocker
/// (a 0.3 square facing the lower plate, centred) at height 0.5.
fn plates(blocker: bool) -> Mesh {
    let mut mesh = Mesh::new();
    let a = mesh.add_surface("a");
    add(&mut mesh, a, quad(Vec3::ZERO, Vec3::X, Vec3::Y));
    let b = mesh.add_surface("b");
    add(&mut mesh, b, quad(Vec3::Z, Vec3::Y, Vec3::X));
    if blocker {
        let c = mesh.add_surface("blocker");
        add(&mut mesh, c, quad(Vec3::new(0.35, 0.35, 0.5), 0.3 * Vec3::Y, 0.3 * Vec3::X));
    }
    mesh
}

#[test]
fn a_blocker_lowers_the_factor_and_coverage_ignores_it() {
    let (open, blocked) = (plates(false), plates(true));
    let (e_open, e_blocked) =
        (engine(&open, 100, Coherence::ALL_ON), engine(&blocked, 100, Coherence::ALL_ON));
    let (mut ws_open, mut ws_blocked) = (e_open.workspace(), e_blocked.workspace());
    let mut free = FormFactorRow::new(2);
    e_open.row(0, &mut ws_open, &mut free);
    let (mut visible, mut unoccluded) = (FormFactorRow::new(3), FormFactorRow::new(3));
    e_blocked.row_with_coverage(0, &mut ws_blocked, &mut visible, &mut unoccluded);
    // From the centre (0.5, 0.5, 0) the blocker is seen within the upper
    // plate's cone, with the point-to-square factor of its own square.
    let blocker =
        point_polygon_factor(Vec3::Z, &quad(Vec3::new(-0.15, -0.15, 0.5), Vec3::X * 0.3, Vec3::Y * 0.3));
    assert!((visible.values()[2] - blocker).abs() < 0.03 * blocker, "{} vs {blocker}", visible.values()[2]);
    assert!(visible.values()[1] < free.values()[1] - 0.9 * blocker);
    for j in 0..3 {
        assert!(visible.values()[j] <= unoccluded.values()[j] * (1.0 + 1e-12));
    }
    // The occluded plate's coverage is the unobstructed factor.
    assert!((unoccluded.values()[1] - free.values()[1]).abs() < 1e-13);
    assert!((visible.values()[1] + visible.values()[2] - free.values()[1]).abs() < 1e-13);
}

#[test]
fn reciprocity_holds_in_a_room_with_a_box() {
    let mut mesh = Mesh::new();
    add_room(&mut mesh);
    let b = mesh.add_surface("box");
    add_box(&mut mesh, b, Vec3::new(0.3, 0.35, 0.2), 0.3);
    let mesh = mesh.subdivided(Subdivision { factor: 4, max_area: None });
    let e = engine(&mesh, 100, Coherence::ALL_ON);
    let n = mesh.surfaces().len();
    let f: Vec<Vec<f64>> = (0..n as SurfaceId).map(|s| surface_factors(&e, s)).collect();
    let area = |s: usize| mesh.surfaces()[s].area;
    for (s, row) in f.iter().enumerate() {
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-11);
        for (t, &f_st) in row.iter().enumerate() {
            let (st, ts) = (area(s) * f_st, area(t) * f[t][s]);
            // Both sides carry the centroid-sampling and aliasing error of a
            // 4 x 4 split and R = 100: about 1 % of the factor here.
            assert!((st - ts).abs() <= 0.03 * st.max(ts) + 1e-4, "{s}->{t}: {st} vs {ts}");
        }
    }
}

/// A one-patch mesh of `receiver`, seen from the origin with normal +z.
fn point_row(receiver: &[Vec3], resolution: u32) -> f64 {
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("r");
    mesh.add_polygon(s, receiver).unwrap();
    let e = engine(&mesh, resolution, Coherence::ALL_ON);
    let mut ws = e.workspace();
    let mut row = FormFactorRow::new(1);
    e.row_from_point(Vec3::ZERO, Vec3::Z, None, &mut ws, &mut row, None);
    row.values()[0]
}

#[test]
fn split_quads_cover_what_the_quad_covers() {
    let q = quad(Vec3::new(-0.3, -0.2, 0.7), Vec3::new(0.9, 0.1, 0.3), Vec3::new(-0.1, 0.8, -0.2));
    let whole = point_row(&q, 64);
    let halves = point_row(&[q[0], q[1], q[2]], 64) + point_row(&[q[0], q[2], q[3]], 64);
    let others = point_row(&[q[1], q[2], q[3]], 64) + point_row(&[q[1], q[3], q[0]], 64);
    assert!((whole - halves).abs() < 1e-15, "{whole} vs {halves}");
    assert!((whole - others).abs() < 1e-15, "{whole} vs {others}");
}

#[test]
fn polygons_crossing_the_eye_plane_keep_their_upper_part() {
    // A wall at x = 0.4 from z = -1 to 1, and its part above z = 0.
    let wall = |z0: f64| quad(Vec3::new(0.4, -0.5, z0), Vec3::new(0.0, 0.0, 1.0 - z0), Vec3::Y);
    let (full, upper) = (point_row(&wall(-1.0), 100), point_row(&wall(0.0), 100));
    let exact = point_polygon_factor(Vec3::Z, &wall(0.0));
    assert!((full - upper).abs() < 1e-15, "{full} vs {upper}");
    assert!((full - exact).abs() < 0.01 * exact, "{full} vs {exact}");
}

#[test]
fn a_square_moving_across_a_face_edge_stays_continuous() {
    // A small square tilted to face the eye, slid along the circle through
    // the top/side boundary at 45 degrees.
    let mut previous: Option<f64> = None;
    for step in 0..=20 {
        let t = 0.55 + 0.5 * step as f64 / 20.0;
        let centre = 1.5 * Vec3::new(t.cos(), 0.13, t.sin());
        let n = -centre.normalize();
        let e1 = n.cross(Vec3::Y).normalize() * 0.4;
        let e2 = n.cross(e1);
        let corner = centre - 0.5 * (e1 + e2);
        let q = quad(corner, e1, e2);
        let exact = point_polygon_factor(Vec3::Z, &q);
        let f = point_row(&q, 200);
        assert!((f - exact).abs() < 0.03 * exact, "step {step}: {f} vs {exact}");
        if let Some(p) = previous {
            assert!((f - p).abs() < 0.05 * exact, "jump at step {step}");
        }
        previous = Some(f);
    }
}

#[test]
fn slivers_and_edge_on_polygons_are_harmless() {
    // Edge-on: the plane z = x through the eye.
    let edge_on = [Vec3::new(0.1, -0.5, 0.1), Vec3::new(0.8, -0.5, 0.8), Vec3::new(0.8, 0.5, 0.8)];
    assert_eq!(point_row(&edge_on, 50), 0.0);
    // A sliver 1e-6 wide: at most one pixel per row it crosses.
    let sliver = [Vec3::new(0.5, 0.100001, 1.0), Vec3::new(0.5, 0.1, 1.0), Vec3::new(-0.5, 0.1, 1.0)];
    let d = DeltaFormFactors::new(50).unwrap();
    let widest = d.face(Face::Top).iter().copied().fold(0.0, f64::max);
    let f = point_row(&sliver, 50);
    assert!((0.0..=25.0 * widest).contains(&f), "{f}");
}

#[test]
fn coherence_variants_agree_within_the_summation_bound() {
    let mesh = geometry1();
    let resolution = 50;
    let reference = engine(&mesh, resolution, Coherence::SW);
    let delta_min = reference.delta_form_factors().min_delta();
    let n = mesh.patches().len();
    let mut ws = reference.workspace();
    let shooters: Vec<usize> = (0..n).step_by(7).collect();
    let rows: Vec<(FormFactorRow, FormFactorRow)> = shooters
        .iter()
        .map(|&i| {
            let (mut v, mut u) = (FormFactorRow::new(n), FormFactorRow::new(n));
            reference.row_with_coverage(i, &mut ws, &mut v, &mut u);
            (v, u)
        })
        .collect();
    let occluded = rows.iter().filter(|(v, u)| (0..n).any(|j| v.values()[j] < 0.999 * u.values()[j])).count();
    assert!(occluded > shooters.len() / 2, "the scene must have occlusion");
    for coherence in Coherence::all() {
        let e = engine(&mesh, resolution, coherence);
        let mut ws = e.workspace();
        let (mut v, mut u) = (FormFactorRow::new(n), FormFactorRow::new(n));
        let mut differs = false;
        for (&i, (rv, ru)) in shooters.iter().zip(&rows) {
            e.row_with_coverage(i, &mut ws, &mut v, &mut u);
            for j in 0..n {
                for (a, b) in [(v.values()[j], rv.values()[j]), (u.values()[j], ru.values()[j])] {
                    // 4 ε n_ij with n_ij <= F / δ_min pixels (module docs).
                    let bound = 4.0 * f64::EPSILON * (b / delta_min + 1.0);
                    assert!((a - b).abs() <= bound, "{coherence} {i}->{j}: {a} vs {b}");
                    differs |= a != b;
                }
            }
        }
        // SC and FC only drop polygons that cover no pixel: the same sums in
        // the same order, bit for bit. PC changes the order (so the bound
        // is exercised); so may SB, which sums per segment.
        if !coherence.pixel && !coherence.span_buffer {
            assert!(!differs, "{coherence}: rows differ from SW");
        }
        assert!(differs || !coherence.pixel, "{coherence}: bit-identical to SW, the bound is not exercised");
    }
}

#[test]
fn bad_options_are_errors() {
    let mesh = room(1);
    let with = |resolution, grid_cells| {
        HemicubeEngine::new(&mesh, HemicubeOptions { resolution, grid_cells, ..HemicubeOptions::default() })
            .map(|_| ())
    };
    assert_eq!(with(51, None), Err(HemicubeError::Resolution(51)));
    assert_eq!(with(10_000, None), Err(HemicubeError::ResolutionTooLarge(10_000)));
    assert_eq!(with(50, Some(0)), Err(HemicubeError::GridCells(0)));
    assert_eq!(with(50, Some(4)), Ok(()));
    assert_eq!(
        HemicubeEngine::new(&Mesh::new(), HemicubeOptions::default()).map(|_| ()),
        Err(HemicubeError::EmptyMesh)
    );
}

/// Asserts that a variant's item buffer (for SB painted from the segments)
/// equals the reference's, pixel for pixel, on every face.
fn assert_same_items(raster: &HemicubeWorkspace, spans: &HemicubeWorkspace, what: &str) {
    for face in Face::ALL {
        let (a, b) = (raster.item_buffer().items(face), spans.item_buffer().items(face));
        if let Some(q) = (0..a.len()).find(|&q| a[q] != b[q]) {
            panic!("{what}: {face:?} pixel {q}: SW {} vs variant {}", a[q], b[q]);
        }
    }
}

#[test]
fn every_variant_reproduces_the_item_buffer_on_geometry1() {
    let mesh = geometry1();
    let n = mesh.patches().len();
    for resolution in [50, 86] {
        let reference = engine(&mesh, resolution, Coherence::SW);
        let mut ws = reference.workspace();
        let mut row = FormFactorRow::new(n);
        for coherence in Coherence::all().skip(1) {
            let e = engine(&mesh, resolution, coherence);
            let mut ws_variant = e.workspace();
            for i in (0..n).step_by(9) {
                reference.row(i, &mut ws, &mut row);
                e.row(i, &mut ws_variant, &mut row);
                assert_same_items(&ws, &ws_variant, &format!("R = {resolution}, {coherence}, row {i}"));
            }
        }
    }
}

/// A random scene in front of the origin (normal +z): quads and triangles
/// facing the eye, some crossing each other, pairs sharing an edge (a
/// quad split along its diagonal), slivers, and exact duplicates (depth
/// ties, which go to the smaller id).
fn random_scene(seed: u64) -> Mesh {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("random");
    let point = |rng: &mut rand_pcg::Pcg64| {
        Vec3::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-0.5..2.0))
    };
    for k in 0..60 {
        let (o, a, b) = (point(&mut rng), point(&mut rng) * 0.4, point(&mut rng) * 0.4);
        let c = o + a + b;
        let face_eye = |vertices: &mut [Vec3]| {
            let normal = (vertices[1] - vertices[0]).cross(vertices[2] - vertices[0]);
            if normal.dot(vertices[0]) > 0.0 {
                vertices.reverse();
            }
        };
        let mut polygons: Vec<Vec<Vec3>> = match k % 5 {
            // Two triangles sharing the diagonal o-c.
            0 => vec![vec![o, o + a, c], vec![o, c, o + b]],
            // A sliver: b shrunk to a thousandth.
            1 => vec![vec![o, o + a, o + a + b * 1e-3, o + b * 1e-3]],
            // A quad and its exact duplicate.
            2 => vec![vec![o, o + a, c, o + b]; 2],
            _ => vec![vec![o, o + a, c, o + b]],
        };
        for p in &mut polygons {
            face_eye(p);
            let _ = mesh.add_polygon(s, p);
        }
    }
    mesh
}

#[test]
fn spans_reproduce_the_item_buffer_on_random_scenes() {
    let eyes = [(Vec3::ZERO, Vec3::Z), (Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.3, 0.1, 1.0).normalize())];
    for seed in 0..6 {
        let mesh = random_scene(seed);
        let n = mesh.patches().len();
        assert!(n > 60, "seed {seed}: {n} patches");
        let mut row = FormFactorRow::new(n);
        for resolution in [32, 100] {
            let reference = engine(&mesh, resolution, Coherence::SW);
            let mut ws = reference.workspace();
            let pixel_sb = Coherence { pixel: true, span_buffer: true, ..Coherence::SW };
            for coherence in [pixel_sb, Coherence::ALL_ON] {
                let e = engine(&mesh, resolution, coherence);
                let mut ws_spans = e.workspace();
                for &(eye, normal) in &eyes {
                    reference.row_from_point(eye, normal, None, &mut ws, &mut row, None);
                    e.row_from_point(eye, normal, None, &mut ws_spans, &mut row, None);
                    let what = format!("seed {seed}, R = {resolution}, {coherence}, eye {eye}");
                    assert_same_items(&ws, &ws_spans, &what);
                }
            }
        }
    }
}
