//! Heat results a thermal engineer can trust, with the default engine and
//! one node per surface: closed forms to well within 0.5 %, heat rates of a
//! closed enclosure that sum to zero, the three solvers agreeing on the
//! same (corrected) factors, and ill-posed or out-of-range cases refused.

use radiant::formfactor::FormFactorEngine;
use radiant::formfactor::analytic::polygon_to_polygon;
use radiant::formfactor::closed_form::{parallel_rectangles, perpendicular_rectangles};
use radiant::formfactor::exact::{ExactEngine, ExactOptions};
use radiant::geom::{Mesh, Subdivision, Vec3};
use radiant::heat::validation::{closed_problem, concentric_spheres, gray, two_surface_heat_flux};
use radiant::heat::{
    Boundary, CorrectionOutcome, HeatProblem, HeatSolution, Method, Nodes, STEFAN_BOLTZMANN, SolveError,
    SolveOptions, solve,
};
use radiant::progress::Flow;

/// Corners of the box [lo, hi] by bit k (x, y, z), and its faces
/// counter-clockwise seen from inside: x-, x+, y-, y+, z-, z+.
const FACES: [[usize; 4]; 6] =
    [[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]];

/// Adds the box's faces to the named surfaces (facing in, or out).
fn add_box(mesh: &mut Mesh, names: [&str; 6], lo: Vec3, hi: Vec3, inward: bool) {
    let corner = |k: usize| {
        Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    };
    for (face, name) in FACES.iter().zip(names) {
        let id = match mesh.surfaces().iter().position(|s| s.name == name) {
            Some(id) => id as u32,
            None => mesh.add_surface(name),
        };
        let mut v: Vec<Vec3> = face.iter().map(|&k| corner(k)).collect();
        if !inward {
            v.reverse();
        }
        mesh.add_polygon(id, &v).unwrap();
    }
}

fn eb(t: f64) -> f64 {
    STEFAN_BOLTZMANN * t.powi(4)
}

fn run<E: FormFactorEngine>(
    problem: &HeatProblem,
    engine: &E,
    method: Method,
) -> Result<HeatSolution, SolveError> {
    let options = SolveOptions { method, nodes: Nodes::Surfaces, ..SolveOptions::default() };
    solve(problem, engine, &options, &mut |_| Flow::Continue)
}

fn heat_flux(mesh: &Mesh, problem: &HeatProblem, name: &str) -> f64 {
    let engine = ExactEngine::new(mesh, ExactOptions::default());
    run(problem, &engine, Method::Direct).unwrap().surface(name).unwrap().heat_flux
}

/// The case: a cube of side 0.3 (ε 0.7, 900 K) in the unit cube
/// (ε 0.4, 300 K).
fn concentric_cubes() -> (Mesh, HeatProblem) {
    let mut mesh = Mesh::new();
    add_box(&mut mesh, ["outer"; 6], Vec3::ZERO, Vec3::ONE, true);
    add_box(&mut mesh, ["inner"; 6], Vec3::splat(0.35), Vec3::splat(0.65), false);
    let problem = closed_problem(vec![
        gray("outer", 0.4, Boundary::Temperature(300.0)),
        gray("inner", 0.7, Boundary::Temperature(900.0)),
    ]);
    (mesh, problem)
}

/// The three-surface network with a re-radiating surface R (Incropera &
/// DeWitt eq. 13.30): q₁ A₁ = (E_b1 − E_b2) / (R₁ + 1 / (A₁F₁₂ + 1 / (1 /
/// (A₁F₁R) + 1 / (A₂F₂R))) + R₂), R_k = (1 − ε_k) / (ε_k A_k).
fn reradiating_network(a: [f64; 2], e: [f64; 2], t: [f64; 2], f12: f64, f1r: f64, f2r: f64) -> f64 {
    let space = 1.0 / (a[0] * f12 + 1.0 / (1.0 / (a[0] * f1r) + 1.0 / (a[1] * f2r)));
    let surface = |k: usize| (1.0 - e[k]) / (e[k] * a[k]);
    (eb(t[0]) - eb(t[1])) / (surface(0) + space + surface(1)) / a[0]
}

#[test]
fn closed_forms_with_one_node_per_surface() {
    // Concentric cubes: F_inner,outer = 1, the nested two-surface formula.
    let (mesh, problem) = concentric_cubes();
    let exact = two_surface_heat_flux(900.0, 300.0, 0.7, 0.4, 0.54 / 6.0);
    let q = heat_flux(&mesh, &problem, "inner");
    assert!((q / exact - 1.0).abs() < 1e-4, "concentric cubes: {q} vs {exact}");
    // The unit cube, hot floor and cold ceiling (parallel squares, C-11),
    // side walls re-radiating.
    let mut parallel = Mesh::new();
    add_box(&mut parallel, ["wall", "wall", "wall", "wall", "hot", "cold"], Vec3::ZERO, Vec3::ONE, true);
    let f12 = parallel_rectangles(1.0, 1.0, 1.0);
    // The conditions in the mesh's surface order.
    let reradiating = |mesh: &Mesh| {
        let condition = |name: &str| match name {
            "wall" => gray("wall", 0.5, Boundary::HeatFlux(0.0)),
            "hot" => gray("hot", 0.8, Boundary::Temperature(1000.0)),
            _ => gray("cold", 0.6, Boundary::Temperature(300.0)),
        };
        closed_problem(mesh.surfaces().iter().map(|s| condition(&s.name)).collect())
    };
    let problem = reradiating(&parallel);
    let exact = reradiating_network([1.0, 1.0], [0.8, 0.6], [1000.0, 300.0], f12, 1.0 - f12, 1.0 - f12);
    let q = heat_flux(&parallel, &problem, "hot");
    assert!((q / exact - 1.0).abs() < 1e-4, "parallel squares: {q} vs {exact}");
    // Hot floor and cold adjacent wall (perpendicular squares, C-14).
    let mut perpendicular = Mesh::new();
    add_box(&mut perpendicular, ["cold", "wall", "wall", "wall", "hot", "wall"], Vec3::ZERO, Vec3::ONE, true);
    let f12 = perpendicular_rectangles(1.0, 1.0, 1.0);
    let q = heat_flux(&perpendicular, &reradiating(&perpendicular), "hot");
    let exact = reradiating_network([1.0, 1.0], [0.8, 0.6], [1000.0, 300.0], f12, 1.0 - f12, 1.0 - f12);
    assert!((q / exact - 1.0).abs() < 1e-4, "perpendicular squares: {q} vs {exact}");
}

#[test]
fn heat_rates_balance_and_the_solvers_agree() {
    // A box with a block near the floor and re-radiating walls: occluded
    // pairs, so the raw factors miss closure a little; corrected, the heat
    // rates sum to zero, and direct, Gauss-Seidel and shooting agree.
    let mut mesh = Mesh::new();
    add_box(
        &mut mesh,
        ["walls", "walls", "walls", "walls", "burner", "roof"],
        Vec3::ZERO,
        Vec3::new(2.0, 1.0, 1.0),
        true,
    );
    add_box(&mut mesh, ["load"; 6], Vec3::new(1.3, 0.3, 0.2), Vec3::new(1.7, 0.7, 0.5), false);
    let problem = closed_problem(vec![
        gray("walls", 0.4, Boundary::HeatFlux(0.0)),
        gray("burner", 0.9, Boundary::Temperature(1400.0)),
        gray("roof", 0.4, Boundary::HeatFlux(0.0)),
        gray("load", 0.7, Boundary::Temperature(600.0)),
    ]);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    let solutions: Vec<HeatSolution> = [Method::Direct, Method::GaussSeidel, Method::Shooting]
        .iter()
        .map(|&m| run(&problem, &engine, m).unwrap())
        .collect();
    let direct = &solutions[0];
    assert!(direct.correction.closed);
    assert!(
        matches!(direct.correction.outcome, CorrectionOutcome::Applied { .. }),
        "{:?}",
        direct.correction
    );
    assert!(direct.correction.closure_before > 1e-7, "the raw rows are not exactly closed");
    for s in &solutions {
        let rows = s.surface_rows();
        let net: f64 = rows.iter().map(|r| r.heat_rate).sum();
        let scale: f64 = rows.iter().map(|r| r.heat_rate.abs()).sum();
        assert!(net.abs() <= 1e-9 * scale, "{:?}: Σ Q = {net} of {scale}", s.method);
        assert_eq!(s.open_heat_rate, 0.0);
        for (a, b) in rows.iter().zip(direct.surface_rows()) {
            let tolerance = 1e-6 * scale;
            assert!(
                (a.heat_rate - b.heat_rate).abs() <= tolerance,
                "{:?} {}: {} vs {}",
                s.method,
                a.surface,
                a.heat_rate,
                b.heat_rate
            );
            assert!((a.temperature - b.temperature).abs() <= 1e-6 * b.temperature);
        }
    }
}

#[test]
fn every_flux_given_in_a_closed_enclosure_is_undetermined() {
    let (mesh, _) = concentric_cubes();
    let problem = closed_problem(vec![
        gray("outer", 0.4, Boundary::HeatFlux(-10.0)),
        gray("inner", 0.7, Boundary::HeatFlux(100.0)),
    ]);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    assert_eq!(run(&problem, &engine, Method::GaussSeidel).unwrap_err(), SolveError::Undetermined);
}

#[test]
fn temperatures_and_fluxes_beyond_the_floating_point_range_are_refused() {
    let (mesh, _) = concentric_cubes();
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    for boundary in [Boundary::Temperature(1e100), Boundary::Temperature(1e60), Boundary::HeatFlux(1e300)] {
        let problem = closed_problem(vec![
            gray("outer", 0.4, Boundary::Temperature(300.0)),
            gray("inner", 0.7, boundary),
        ]);
        let err = run(&problem, &engine, Method::Direct).unwrap_err();
        assert!(matches!(err, SolveError::Problem(_)), "{boundary:?}: {err}");
        let why = err.to_string();
        assert!(why.contains("from 0 to 1e6 K") || why.contains("out of range"), "{why}");
    }
}

#[test]
fn open_geometry_sees_the_surroundings_and_is_not_corrected() {
    // Two parallel squares alone: the rows sum to F_12 and the rest leaves.
    let mut mesh = Mesh::new();
    let a = mesh.add_surface("bottom");
    mesh.add_polygon(a, &[Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]).unwrap();
    let b = mesh.add_surface("top");
    mesh.add_polygon(
        b,
        &[Vec3::Z, Vec3::new(0.0, 1.0, 1.0), Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 0.0, 1.0)],
    )
    .unwrap();
    let problem = closed_problem(vec![
        gray("bottom", 1.0, Boundary::Temperature(1000.0)),
        gray("top", 1.0, Boundary::Temperature(0.0)),
    ]);
    let engine = ExactEngine::new(&mesh, ExactOptions::default());
    let s = run(&problem, &engine, Method::Direct).unwrap();
    assert!(!s.correction.closed);
    assert_eq!(s.correction.outcome, CorrectionOutcome::Open);
    // Black plates, the top at 0 K: the bottom loses all it emits.
    let q = s.surface("bottom").unwrap().heat_flux;
    assert!((q / eb(1000.0) - 1.0).abs() < 1e-12, "{q}");
    let f12 = parallel_rectangles(1.0, 1.0, 1.0);
    let top = s.surface("top").unwrap().heat_flux;
    assert!((top / (-f12 * eb(1000.0)) - 1.0).abs() < 1e-6, "{top}");
}

/// A closed-form case: mesh, problem, surface and its exact heat flux.
type TableCase = (&'static str, Mesh, HeatProblem, &'static str, f64);

/// Two coaxial regular 64-gons of radius 0.5 a unit apart (hot below,
/// cold above) closed by the 64-gon prism between them, re-radiating.
fn coaxial_disks() -> TableCase {
    let n = 64;
    let at = |k: usize, z: f64| {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        Vec3::new(0.5 * t.cos(), 0.5 * t.sin(), z)
    };
    let mut mesh = Mesh::new();
    let hot = mesh.add_surface("hot");
    let bottom: Vec<Vec3> = (0..n).map(|k| at(k, 0.0)).collect();
    mesh.add_polygon(hot, &bottom).unwrap();
    let cold = mesh.add_surface("cold");
    let top: Vec<Vec3> = (0..n).rev().map(|k| at(k, 1.0)).collect();
    mesh.add_polygon(cold, &top).unwrap();
    let side = mesh.add_surface("side");
    for k in 0..n {
        mesh.add_polygon(side, &[at(k, 0.0), at(k, 1.0), at(k + 1, 1.0), at(k + 1, 0.0)]).unwrap();
    }
    let problem = closed_problem(vec![
        gray("hot", 0.8, Boundary::Temperature(1000.0)),
        gray("cold", 0.6, Boundary::Temperature(300.0)),
        gray("side", 0.5, Boundary::HeatFlux(0.0)),
    ]);
    // F12 of the two polygons (Howell C-41 for their inscribed disks is
    // 0.0 .. 0.2% off): the contour integral to 1e-11.
    let f12 = polygon_to_polygon(&bottom, &top, 1e-11).value;
    let a = mesh.surfaces()[0].area;
    let exact = reradiating_network([a, a], [0.8, 0.6], [1000.0, 300.0], f12, 1.0 - f12, 1.0 - f12);
    ("coaxial disks (64-gons), side re-radiating", mesh, problem, "hot", exact)
}

fn table_cases() -> Vec<TableCase> {
    let box_case = |names: [&'static str; 6], f12: f64, name: &'static str| -> TableCase {
        let mut mesh = Mesh::new();
        add_box(&mut mesh, names, Vec3::ZERO, Vec3::ONE, true);
        let condition = |n: &str| match n {
            "wall" => gray("wall", 0.5, Boundary::HeatFlux(0.0)),
            "hot" => gray("hot", 0.8, Boundary::Temperature(1000.0)),
            _ => gray("cold", 0.6, Boundary::Temperature(300.0)),
        };
        let problem = closed_problem(mesh.surfaces().iter().map(|s| condition(&s.name)).collect());
        let exact = reradiating_network([1.0, 1.0], [0.8, 0.6], [1000.0, 300.0], f12, 1.0 - f12, 1.0 - f12);
        (name, mesh, problem, "hot", exact)
    };
    let (cubes, cubes_problem) = concentric_cubes();
    let cubes_exact = two_surface_heat_flux(900.0, 300.0, 0.7, 0.4, 0.54 / 6.0);
    let spheres = concentric_spheres(0.5, 1.0, 6, (800.0, 0.7), (300.0, 0.5));
    let spheres_exact = spheres.expected_heat_flux[0].1;
    vec![
        box_case(
            ["wall", "wall", "wall", "wall", "hot", "cold"],
            parallel_rectangles(1.0, 1.0, 1.0),
            "parallel squares (unit box, side walls re-radiating)",
        ),
        box_case(
            ["cold", "wall", "wall", "wall", "hot", "wall"],
            perpendicular_rectangles(1.0, 1.0, 1.0),
            "perpendicular squares (unit box, others re-radiating)",
        ),
        coaxial_disks(),
        ("concentric cubes (0.3 in 1)", cubes, cubes_problem, "inner", cubes_exact),
        (
            "concentric spheres (octahedral, 288 + 288 triangles)",
            spheres.mesh,
            spheres.problem,
            "inner",
            spheres_exact,
        ),
    ]
}

/// Most patches the table computes factors for (and solves directly).
const TABLE_PATCHES: usize = 4096;

/// Relative error of the heat flux of `surface` on `mesh` split K x K,
/// with one node per surface or per patch; `None` beyond
/// [`TABLE_PATCHES`].
fn table_cell(
    mesh: &Mesh,
    problem: &HeatProblem,
    surface: &str,
    exact: f64,
    k: u32,
    nodes: Nodes,
) -> Option<f64> {
    let patches = mesh.subdivided(Subdivision { factor: k, max_area: None });
    if patches.patches().len() > TABLE_PATCHES {
        return None;
    }
    let engine = ExactEngine::new(&patches, ExactOptions::default());
    let options = SolveOptions { method: Method::Direct, nodes, ..SolveOptions::default() };
    let s = solve(problem, &engine, &options, &mut |_| Flow::Continue).unwrap();
    Some((s.surface(surface).unwrap().heat_flux / exact - 1.0).abs())
}

/// The table of docs/BENCHMARKS-heat.md: relative error of the heat flux
/// with the default engine against the network solution, one node per
/// surface (factors from the mesh as given, and from every polygon split
/// 4 x 4) and one node per patch (what `--subdivide K` solves).
/// `cargo test -p radiant --release --test heat_trust closed_form_table -- --ignored --nocapture`
#[test]
#[ignore = "a table for the docs; several minutes"]
fn closed_form_table() {
    println!(
        "| case | no flags (one node per surface) | one node per surface, factors on 4 x 4 patches | --subdivide 2 (per patch) | --subdivide 4 (per patch) |"
    );
    println!("|---|---|---|---|---|");
    for (name, mesh, problem, surface, exact) in table_cases() {
        let cells = [(1, Nodes::Surfaces), (4, Nodes::Surfaces), (2, Nodes::Patches), (4, Nodes::Patches)]
            .map(|(k, nodes)| match table_cell(&mesh, &problem, surface, exact, k, nodes) {
                Some(e) => format!("{e:.1e}"),
                None => "-".to_string(),
            });
        println!("| {name} | {} |", cells.join(" | "));
    }
}

#[test]
fn every_closed_form_case_is_within_a_tenth_of_a_percent_with_one_node_per_surface() {
    for (name, mesh, problem, surface, exact) in table_cases() {
        let q = heat_flux(&mesh, &problem, surface);
        assert!((q / exact - 1.0).abs() < 1e-3, "{name}: {q} vs {exact}");
    }
}
