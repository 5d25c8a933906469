//! Net-radiation solvers against closed-form enclosures (Siegel & Howell;
//! Incropera & DeWitt), with exact factor matrices served by DenseEngine.
//!
//! Tolerances: the iterative solvers stop at a residual r = 1e-13 max J;
//! the radiosity error is at most ‖(I - ρF)⁻¹‖ r, and the row sums of ρF
//! are at most 1 - ε_min at known-temperature nodes, so the error in J is
//! under r / ε_min (re-radiating nodes add the few reflections the
//! network needs, a factor of order 10 in these cases). With
//! q of the order of J (temperatures far apart) that is < 1e-11 relative;
//! the tests ask for 1e-10 for the solvers and 1e-12 for LU (rounding).

use radiant::formfactor::{DenseEngine, FormFactorEngine};
use radiant::heat::validation::{
    area_mesh, closed_problem, concentric_spheres, gray, nested_factors, triangular_duct,
    triangular_duct_factors, two_surface_heat_flux,
};
use radiant::heat::{
    Bands, Boundary, Emissivity, HeatCase, HeatProblem, HeatSolution, Method, Nodes, Openings,
    STEFAN_BOLTZMANN, SolveError, SolveOptions, Termination, solve,
};
use radiant::progress::Flow;
use rand::{RngExt, SeedableRng};
use std::path::Path;

const METHODS: [Method; 3] = [Method::Direct, Method::GaussSeidel, Method::Shooting];

fn options(method: Method, nodes: Nodes) -> SolveOptions {
    SolveOptions { method, nodes, tolerance: 1e-13, ..SolveOptions::default() }
}

fn run(problem: &HeatProblem, engine: &DenseEngine, method: Method, nodes: Nodes) -> HeatSolution {
    let solution = solve(problem, engine, &options(method, nodes), &mut |_| Flow::Continue).unwrap();
    assert_eq!(solution.termination, Termination::Converged, "{method:?}");
    solution
}

/// Solves with all three methods, checks each against `check` and the
/// closed-enclosure energy balance, and returns them.
fn all_methods(problem: &HeatProblem, engine: &DenseEngine, nodes: Nodes) -> Vec<HeatSolution> {
    METHODS
        .iter()
        .map(|&m| {
            let s = run(problem, engine, m, nodes);
            assert!(s.energy_residual.abs() < 1e-10, "{m:?}: energy residual {:e}", s.energy_residual);
            s
        })
        .collect()
}

fn relative_error(actual: f64, expected: f64) -> f64 {
    ((actual - expected) / expected).abs()
}

/// Tolerance on q for a method (see the module comment).
fn tolerance(method: Method) -> f64 {
    if method == Method::Direct { 1e-12 } else { 1e-10 }
}

fn two_surface(area_ratio: f64, e1: f64, e2: f64) -> (HeatProblem, DenseEngine) {
    let mesh = area_mesh(&[("inner", &[area_ratio]), ("outer", &[1.0])]);
    let problem = closed_problem(vec![
        gray("inner", e1, Boundary::Temperature(1000.0)),
        gray("outer", e2, Boundary::Temperature(300.0)),
    ]);
    (problem, DenseEngine::new(mesh, nested_factors(area_ratio)).unwrap())
}

#[test]
fn concentric_spheres_cylinders_and_parallel_plates() {
    // (A1/A2, F_21): spheres r1/r2 = 0.5 -> 0.25, cylinders r1/r2 = 0.4,
    // parallel plates: area ratio 1 (F_12 = F_21 = 1, F_22 = 0).
    for ratio in [0.25, 0.4, 1.0] {
        for (e1, e2) in [(0.3, 0.7), (0.9, 0.1), (1.0, 1.0), (0.05, 1.0)] {
            let (problem, engine) = two_surface(ratio, e1, e2);
            let expected = two_surface_heat_flux(1000.0, 300.0, e1, e2, ratio);
            for s in all_methods(&problem, &engine, Nodes::Surfaces) {
                let inner = s.surface("inner").unwrap();
                let outer = s.surface("outer").unwrap();
                assert!(
                    relative_error(inner.heat_flux, expected) < tolerance(s.method),
                    "{:?} {ratio} {e1} {e2}",
                    s.method
                );
                assert!(relative_error(outer.heat_rate, -inner.heat_rate) < tolerance(s.method));
            }
        }
    }
}

#[test]
fn triangular_duct_with_a_reradiating_wall() {
    let mesh = area_mesh(&[("hot", &[1.0]), ("cold", &[1.0]), ("wall", &[1.0])]);
    let engine = DenseEngine::new(mesh, triangular_duct_factors()).unwrap();
    for (e1, e2, e3) in [(0.8, 0.4, 0.5), (0.2, 0.9, 1.0), (1.0, 1.0, 0.1)] {
        let problem = closed_problem(vec![
            gray("hot", e1, Boundary::Temperature(1200.0)),
            gray("cold", e2, Boundary::Temperature(400.0)),
            gray("wall", e3, Boundary::HeatFlux(0.0)),
        ]);
        let (q1, t3) = triangular_duct(1200.0, 400.0, e1, e2);
        for s in all_methods(&problem, &engine, Nodes::Surfaces) {
            let tol = tolerance(s.method);
            assert!(relative_error(s.surface("hot").unwrap().heat_flux, q1) < tol, "{:?}", s.method);
            assert!(relative_error(s.surface("cold").unwrap().heat_flux, -q1) < tol);
            // T from σT⁴ = J: a fourth root, so T errs a quarter as much.
            assert!(relative_error(s.surface("wall").unwrap().temperature, t3) < tol, "{:?}", s.method);
        }
    }
}

#[test]
fn black_enclosure_flux_is_emission_minus_incident() {
    let mesh = area_mesh(&[("a", &[1.0]), ("b", &[1.0]), ("c", &[1.0])]);
    let factors = triangular_duct_factors();
    let engine = DenseEngine::new(mesh, factors.clone()).unwrap();
    let temperatures = [900.0, 600.0, 300.0];
    let problem = closed_problem(
        ["a", "b", "c"]
            .iter()
            .zip(temperatures)
            .map(|(n, t)| gray(n, 1.0, Boundary::Temperature(t)))
            .collect(),
    );
    let eb: Vec<f64> = temperatures.iter().map(|t| STEFAN_BOLTZMANN * t.powi(4)).collect();
    for s in all_methods(&problem, &engine, Nodes::Surfaces) {
        for (i, r) in s.surface_rows().iter().enumerate() {
            let incident: f64 = (0..3).map(|j| factors[i * 3 + j] * eb[j]).sum();
            assert!(relative_error(r.heat_flux, eb[i] - incident) < tolerance(s.method));
            assert!(relative_error(r.radiosity, eb[i]) < 1e-12);
        }
    }
}

/// A random closed reciprocal matrix: symmetric G ≥ 0 (G_ij = A_i F_ij),
/// A_i = Σ_j G_ij, F_ij = G_ij / A_i; about a third of the entries zero.
fn random_enclosure(seed: u64, patches: usize) -> (Vec<f64>, Vec<f64>) {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut g = vec![0.0; patches * patches];
    for i in 0..patches {
        for j in i..patches {
            let v: f64 = rng.random();
            let v = if v < 0.35 { 0.0 } else { v };
            g[i * patches + j] = v;
            g[j * patches + i] = v;
        }
    }
    let areas: Vec<f64> = g.chunks(patches).map(|r| r.iter().sum()).collect();
    let f = (0..patches * patches).map(|k| g[k] / areas[k / patches]).collect();
    (areas, f)
}

fn mixed_problem() -> HeatProblem {
    closed_problem(vec![
        gray("hot", 0.3, Boundary::Temperature(1100.0)),
        gray("insulated", 0.6, Boundary::HeatFlux(0.0)),
        gray("heated", 0.8, Boundary::HeatFlux(2.0e4)),
        gray("cold", 0.95, Boundary::Temperature(350.0)),
    ])
}

fn random_engine(seed: u64) -> DenseEngine {
    let (areas, f) = random_enclosure(seed, 16);
    let names = ["hot", "insulated", "heated", "cold"];
    let groups: Vec<(&str, &[f64])> = names.iter().zip(areas.chunks(4)).map(|(n, a)| (*n, a)).collect();
    DenseEngine::new(area_mesh(&groups), f).unwrap()
}

#[test]
fn three_solvers_agree_on_random_enclosures_per_patch() {
    for seed in 1..=4 {
        let engine = random_engine(seed);
        let solutions = all_methods(&mixed_problem(), &engine, Nodes::Patches);
        let reference = &solutions[0];
        for s in &solutions[1..] {
            for (a, b) in s.node_results.iter().zip(&reference.node_results) {
                assert!(relative_error(a.radiosity, b.radiosity) < 1e-10, "seed {seed} {:?}", s.method);
                assert!(relative_error(a.temperature, b.temperature) < 1e-10);
                assert!((a.heat_flux - b.heat_flux).abs() < 1e-10 * b.radiosity);
            }
        }
    }
}

#[test]
fn surface_nodes_use_area_weighted_surface_factors() {
    let engine = random_engine(7);
    let areas: Vec<f64> = engine.mesh().patches().iter().map(|p| p.area).collect();
    let n = areas.len();
    // F_IJ = Σ_{i∈I} A_i Σ_{j∈J} F_ij / A_I, by hand, for 4 surfaces of 4 patches.
    let mut f = vec![0.0; 16];
    for i in 0..n {
        for j in 0..n {
            f[(i / 4) * 4 + j / 4] += areas[i] * engine.factors()[i * n + j];
        }
    }
    let surface_areas: Vec<f64> = areas.chunks(4).map(|a| a.iter().sum()).collect();
    f.iter_mut().enumerate().for_each(|(k, v)| *v /= surface_areas[k / 4]);
    let names = ["hot", "insulated", "heated", "cold"];
    let groups: Vec<(&str, &[f64])> =
        names.iter().zip(surface_areas.chunks(1)).map(|(n, a)| (*n, a)).collect();
    let by_hand = DenseEngine::new(area_mesh(&groups), f).unwrap();
    let expected = run(&mixed_problem(), &by_hand, Method::Direct, Nodes::Surfaces);
    for s in all_methods(&mixed_problem(), &engine, Nodes::Surfaces) {
        for (a, b) in s.surface_rows().iter().zip(expected.surface_rows()) {
            assert!(relative_error(a.radiosity, b.radiosity) < 1e-10, "{:?}", s.method);
            assert!(relative_error(a.area, b.area) < 1e-12);
        }
    }
}

/// Area-proportional patch factors of the meshed concentric spheres
/// (F_ij = F_IJ A_j / A_J: reciprocal and closed) make uniform radiosity
/// exact, so the patch solve must reproduce the closed form.
#[test]
fn meshed_spheres_per_patch_match_the_closed_form() {
    let case = concentric_spheres(0.5, 1.0, 3, (900.0, 0.4), (300.0, 0.7));
    let mesh = &case.mesh;
    let surface_areas: Vec<f64> = mesh.surfaces().iter().map(|s| s.area).collect();
    let surface_f = nested_factors(surface_areas[0] / surface_areas[1]);
    let patches = mesh.patches();
    let f: Vec<f64> = patches
        .iter()
        .flat_map(|p| {
            let from = p.surface as usize;
            patches.iter().map(move |q| (from, q))
        })
        .map(|(from, q)| {
            surface_f[from * 2 + q.surface as usize] * q.area / surface_areas[q.surface as usize]
        })
        .collect();
    let engine = DenseEngine::new(mesh.clone(), f).unwrap();
    for s in all_methods(&case.problem, &engine, Nodes::Patches) {
        assert!(
            case.max_relative_error(&s) < tolerance(s.method),
            "{:?}: {:e}",
            s.method,
            case.max_relative_error(&s)
        );
    }
}

#[test]
fn open_enclosure_equals_a_black_surroundings_surface() {
    // Two sides of the triangular duct; the third side is an opening to
    // surroundings at 500 K, the same as a black side at 500 K.
    let open_mesh = area_mesh(&[("a", &[1.0]), ("b", &[1.0])]);
    let open = DenseEngine::new(open_mesh, vec![0.0, 0.5, 0.5, 0.0]).unwrap();
    let mut problem = closed_problem(vec![
        gray("a", 0.6, Boundary::Temperature(1000.0)),
        gray("b", 0.3, Boundary::HeatFlux(0.0)),
    ]);
    problem.ambient_temperature = 500.0;
    let closed_mesh = area_mesh(&[("a", &[1.0]), ("b", &[1.0]), ("opening", &[1.0])]);
    let closed = DenseEngine::new(closed_mesh, triangular_duct_factors()).unwrap();
    let mut with_wall = problem.clone();
    with_wall.surfaces.push(gray("opening", 1.0, Boundary::Temperature(500.0)));
    with_wall.ambient_temperature = 0.0;
    let expected = run(&with_wall, &closed, Method::Direct, Nodes::Surfaces);
    let q_opening = expected.surface("opening").unwrap().heat_rate;
    for s in all_methods(&problem, &open, Nodes::Surfaces) {
        for name in ["a", "b"] {
            let (x, y) = (s.surface(name).unwrap(), expected.surface(name).unwrap());
            assert!(relative_error(x.radiosity, y.radiosity) < tolerance(s.method), "{:?}", s.method);
            assert!(relative_error(x.temperature, y.temperature) < tolerance(s.method));
        }
        // Net power into the surroundings is what the black wall absorbs.
        assert!(relative_error(s.open_heat_rate, -q_opening) < tolerance(s.method));
        assert!(
            (s.closure.open_fraction - 0.5).abs() < 1e-15 && (s.closure.max_deviation - 0.5).abs() < 1e-15
        );
    }
}

#[test]
fn require_closed_refuses_with_the_measured_error() {
    let (mut problem, _) = two_surface(0.25, 0.5, 0.5);
    let mesh = area_mesh(&[("inner", &[0.25]), ("outer", &[1.0])]);
    let leaky = DenseEngine::new(mesh, vec![0.0, 0.999, 0.25, 0.75]).unwrap();
    problem.openings = Openings::RequireClosed { tolerance: 1e-4 };
    let err = solve(&problem, &leaky, &SolveOptions::default(), &mut |_| Flow::Continue).unwrap_err();
    assert_eq!(err, SolveError::NotClosed { patch: 0, deviation: 1.0 - 0.999, tolerance: 1e-4 });
    assert!(err.to_string().contains("1.000e-3"), "{err}");
    problem.openings = Openings::RequireClosed { tolerance: 2e-3 };
    assert!(solve(&problem, &leaky, &SolveOptions::default(), &mut |_| Flow::Continue).is_ok());
}

#[test]
fn refusals_and_impossible_inputs() {
    let (problem, engine) = two_surface(0.25, 0.5, 0.5);
    let tiny = SolveOptions { method: Method::Direct, max_direct_nodes: 1, ..SolveOptions::default() };
    let err = solve(&problem, &engine, &tiny, &mut |_| Flow::Continue).unwrap_err();
    assert!(matches!(err, SolveError::TooLargeForDirect { nodes: 2, limit: 1, bytes: 64 }), "{err}");
    let mut all_flux = problem.clone();
    all_flux.surfaces.iter_mut().for_each(|s| s.boundary = Boundary::HeatFlux(0.0));
    let err = solve(&all_flux, &engine, &SolveOptions::default(), &mut |_| Flow::Continue).unwrap_err();
    assert_eq!(err, SolveError::Undetermined);
    // The inner sphere cannot absorb 1 MW/m²: the 300 K shell sends it far
    // less, so no temperature satisfies the flux.
    let mut sink = problem.clone();
    sink.surfaces[0].boundary = Boundary::HeatFlux(-1.0e6);
    let err = solve(&sink, &engine, &SolveOptions::default(), &mut |_| Flow::Continue).unwrap_err();
    assert!(matches!(err, SolveError::Unphysical { ref surface, .. } if surface == "inner"), "{err}");
}

#[test]
fn callbacks_see_progress_and_can_stop() {
    let engine = random_engine(3);
    for method in [Method::GaussSeidel, Method::Shooting] {
        let mut residuals = Vec::new();
        let mut stop_after_five = |p: &radiant::heat::Progress| {
            residuals.push(p.residual);
            assert_eq!(p.radiosity.len(), 16);
            if residuals.len() == 5 { Flow::Stop } else { Flow::Continue }
        };
        let s =
            solve(&mixed_problem(), &engine, &options(method, Nodes::Patches), &mut stop_after_five).unwrap();
        assert_eq!(
            (s.termination, s.iterations, residuals.len()),
            (Termination::Stopped, 5, 5),
            "{method:?}"
        );
        assert!(residuals[4] < residuals[0], "{method:?}: {residuals:?}");
    }
}

/// Parallel plates with band emissivities: each band is a two-plate
/// problem, q = Σ_b (E_b1 - E_b2) / (1/ε_1b + 1/ε_2b - 1).
fn banded_plates(boundary2: Boundary) -> (HeatProblem, DenseEngine) {
    let mesh = area_mesh(&[("one", &[1.0]), ("two", &[1.0])]);
    let engine = DenseEngine::new(mesh, nested_factors(1.0)).unwrap();
    let problem = HeatProblem {
        surfaces: vec![
            radiant::heat::SurfaceCondition {
                name: "one".into(),
                emissivity: Emissivity::Banded(vec![0.9, 0.2, 0.6]),
                boundary: Boundary::Temperature(1500.0),
                specular_fraction: 0.0,
            },
            radiant::heat::SurfaceCondition {
                name: "two".into(),
                emissivity: Emissivity::Banded(vec![0.3, 0.8, 0.5]),
                boundary: boundary2,
                specular_fraction: 0.0,
            },
        ],
        bands: Some(Bands::new(vec![2.0, 5.0]).unwrap()),
        ambient_temperature: 0.0,
        openings: Openings::Allowed,
    };
    (problem, engine)
}

fn banded_plates_flux(t2: f64) -> f64 {
    let bands = Bands::new(vec![2.0, 5.0]).unwrap();
    let (e1, e2) = ([0.9, 0.2, 0.6], [0.3, 0.8, 0.5]);
    (0..3)
        .map(|b| {
            (bands.emissive_power(b, 1500.0) - bands.emissive_power(b, t2))
                / (1.0 / e1[b] + 1.0 / e2[b] - 1.0)
        })
        .sum()
}

#[test]
fn banded_plates_match_the_band_sum() {
    let (problem, engine) = banded_plates(Boundary::Temperature(600.0));
    let expected = banded_plates_flux(600.0);
    for s in all_methods(&problem, &engine, Nodes::Surfaces) {
        assert!(relative_error(s.surface("one").unwrap().heat_flux, expected) < tolerance(s.method));
    }
    // Known flux on plate two: the temperature iteration must find 600 K.
    let (problem, engine) = banded_plates(Boundary::HeatFlux(-expected));
    for s in all_methods(&problem, &engine, Nodes::Surfaces) {
        let two = s.surface("two").unwrap();
        assert!(relative_error(two.temperature, 600.0) < 1e-10, "{:?}: {}", s.method, two.temperature);
        assert!(s.temperature_iterations > 2, "a non-gray split needs iterating");
        println!(
            "{:?}: {} temperature iterations, {} solver iterations",
            s.method, s.temperature_iterations, s.iterations
        );
    }
}

#[test]
fn banded_with_equal_band_emissivities_is_the_gray_problem() {
    let mesh = area_mesh(&[("hot", &[1.0]), ("cold", &[1.0]), ("wall", &[1.0])]);
    let engine = DenseEngine::new(mesh, triangular_duct_factors()).unwrap();
    let gray_problem = closed_problem(vec![
        gray("hot", 0.7, Boundary::Temperature(1200.0)),
        gray("cold", 0.4, Boundary::Temperature(400.0)),
        gray("wall", 0.5, Boundary::HeatFlux(0.0)),
    ]);
    let mut banded = gray_problem.clone();
    banded.bands = Some(Bands::new(vec![1.5, 3.0, 8.0]).unwrap());
    for s in banded.surfaces.iter_mut() {
        s.emissivity = Emissivity::Banded(vec![s.emissivity.in_band(0); 4]);
    }
    for method in METHODS {
        let g = run(&gray_problem, &engine, method, Nodes::Surfaces);
        let b = run(&banded, &engine, method, Nodes::Surfaces);
        for (x, y) in b.surface_rows().iter().zip(g.surface_rows()) {
            assert!(relative_error(x.radiosity, y.radiosity) < 1e-10, "{method:?} {}", x.surface);
            assert!(relative_error(x.temperature, y.temperature) < 1e-10);
            assert!((x.heat_flux - y.heat_flux).abs() < 1e-10 * y.radiosity);
        }
        println!("{method:?}: {} temperature iterations", b.temperature_iterations);
    }
}

/// Non-gray re-radiating wall: the solution is a fixed point, so fixing
/// the wall at the temperature found must give it zero net flux.
#[test]
fn banded_reradiating_wall_is_a_fixed_point() {
    let mesh = area_mesh(&[("hot", &[1.0]), ("cold", &[1.0]), ("wall", &[1.0])]);
    let engine = DenseEngine::new(mesh, triangular_duct_factors()).unwrap();
    let banded = |name: &str, e: [f64; 2], b: Boundary| radiant::heat::SurfaceCondition {
        name: name.into(),
        emissivity: Emissivity::Banded(e.to_vec()),
        boundary: b,
        specular_fraction: 0.0,
    };
    let mut problem = closed_problem(vec![
        banded("hot", [0.9, 0.3], Boundary::Temperature(1400.0)),
        banded("cold", [0.2, 0.8], Boundary::Temperature(350.0)),
        banded("wall", [0.1, 0.9], Boundary::HeatFlux(0.0)),
    ]);
    problem.bands = Some(Bands::new(vec![3.0]).unwrap());
    for s in all_methods(&problem, &engine, Nodes::Surfaces) {
        let wall = s.surface("wall").unwrap();
        let mut fixed = problem.clone();
        fixed.surfaces[2].boundary = Boundary::Temperature(wall.temperature);
        let check = run(&fixed, &engine, Method::Direct, Nodes::Surfaces);
        let q = check.surface("wall").unwrap().heat_flux;
        let hot = check.surface("hot").unwrap().heat_flux;
        assert!(q.abs() < 1e-9 * hot, "{:?}: wall flux {q} at {} K", s.method, wall.temperature);
        println!(
            "{:?}: wall {} K after {} temperature iterations",
            s.method, wall.temperature, s.temperature_iterations
        );
    }
}

#[test]
fn case_file_to_solution() {
    let text = r#"mesh = "duct.obj"
[defaults]
emissivity = 0.5
heat_flux = 0.0
[[surface]]
name = "hot"
emissivity = 0.8
temperature = 1200
[[surface]]
name = "cold"
emissivity = 0.4
temperature = 400
"#;
    let case = HeatCase::parse(text, Path::new("duct.toml")).unwrap();
    let mesh = area_mesh(&[("hot", &[1.0]), ("cold", &[1.0]), ("wall", &[1.0])]);
    let problem = case.problem(&mesh).unwrap();
    let engine = DenseEngine::new(mesh, triangular_duct_factors()).unwrap();
    let s = run(&problem, &engine, Method::GaussSeidel, Nodes::Surfaces);
    let (q1, _) = triangular_duct(1200.0, 400.0, 0.8, 0.4);
    assert!(relative_error(s.surface("hot").unwrap().heat_flux, q1) < 1e-10);
}
