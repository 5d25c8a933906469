//! Net radiation on meshed enclosures with the hemi-cube engine against
//! closed forms (Siegel & Howell; Incropera & DeWitt): a three-surface box
//! with re-radiating walls, a black box, concentric cubes, spheres and
//! finite cylinders (a convex body inside an enclosure: F_12 = 1, the
//! nested two-surface formula), and finite parallel plates closed by a
//! re-radiating or a black surround. The hemi-cube's errors (pixel
//! aliasing of F, the centroid approximation of each patch) and the
//! faceting of curved surfaces shrink with resolution and mesh refinement;
//! `convergence_table` (ignored; `cargo test -p radiant --release --test
//! heat_meshed -- --ignored --nocapture`) prints the table in
//! docs/BENCHMARKS-heat.md.

#[path = "heat_meshed/shapes.rs"]
mod shapes;

use radiant::formfactor::closed_form::parallel_rectangles;
use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
use radiant::geom::{Mesh, Subdivision, Vec3};
use radiant::heat::validation::{closed_problem, gray, two_surface_heat_flux};
use radiant::heat::{Boundary, HeatProblem, Method, Nodes, STEFAN_BOLTZMANN, SolveOptions, solve};
use radiant::progress::Flow;

const CORNER: [[usize; 4]; 6] =
    [[1, 3, 2, 0], [6, 7, 5, 4], [4, 5, 1, 0], [3, 7, 6, 2], [2, 6, 4, 0], [5, 7, 3, 1]];

/// A cube of side `s` centred at (0.5, 0.5, 0.5); faces inward, or outward.
fn add_cube(mesh: &mut Mesh, names: [&str; 6], s: f64, inward: bool) {
    let c = |k: usize| {
        let o = 0.5 - 0.5 * s;
        Vec3::new(o + s * (k & 1) as f64, o + s * ((k >> 1) & 1) as f64, o + s * ((k >> 2) & 1) as f64)
    };
    for (face, name) in CORNER.iter().zip(names) {
        let id = match mesh.surfaces().iter().position(|x| x.name == name) {
            Some(id) => id as u32,
            None => mesh.add_surface(name),
        };
        let mut v: Vec<Vec3> = face.iter().map(|&k| c(k)).collect();
        if !inward {
            v.reverse();
        }
        mesh.add_polygon(id, &v).unwrap();
    }
}

/// Heat flux of surface `name` with the hemi-cube at `resolution` on
/// `patches`.
fn flux(patches: &Mesh, problem: &HeatProblem, resolution: u32, name: &str) -> f64 {
    let options = HemicubeOptions { resolution, coherence: Coherence::ALL_ON, grid_cells: None };
    let engine = HemicubeEngine::new(patches, options).unwrap();
    let solve_options =
        SolveOptions { method: Method::Direct, nodes: Nodes::Surfaces, ..SolveOptions::default() };
    let s = solve(problem, &engine, &solve_options, &mut |_| Flow::Continue).unwrap();
    s.surface(name).unwrap().heat_flux
}

/// A case whose mesh at refinement level k (1, 2, 4, ...) is `mesh(k)`.
struct Case {
    name: &'static str,
    mesh: Box<dyn Fn(u32) -> Mesh>,
    problem: HeatProblem,
    surface: &'static str,
    exact: f64,
}

fn eb(t: f64) -> f64 {
    STEFAN_BOLTZMANN * t.powi(4)
}

fn cases() -> Vec<Case> {
    let box_names = ["hot", "cold", "wall", "wall", "wall", "wall"];
    let mut boxed = Mesh::new();
    add_cube(&mut boxed, box_names, 1.0, true);
    let f12 = parallel_rectangles(1.0, 1.0, 1.0);
    // Re-radiating walls: the three-surface network with R = F1R = 1 - F12.
    let reradiating = closed_problem(vec![
        gray("hot", 0.8, Boundary::Temperature(1000.0)),
        gray("cold", 0.6, Boundary::Temperature(300.0)),
        gray("wall", 0.5, Boundary::HeatFlux(0.0)),
    ]);
    let q3 = (eb(1000.0) - eb(300.0)) / (0.25 + 1.0 / (f12 + (1.0 - f12) / 2.0) + 0.4 / 0.6);
    let black = closed_problem(vec![
        gray("hot", 1.0, Boundary::Temperature(1000.0)),
        gray("cold", 1.0, Boundary::Temperature(300.0)),
        gray("wall", 1.0, Boundary::Temperature(500.0)),
    ]);
    let qb = eb(1000.0) - f12 * eb(300.0) - (1.0 - f12) * eb(500.0);
    let mut nested = Mesh::new();
    add_cube(&mut nested, ["outer"; 6], 1.0, true);
    add_cube(&mut nested, ["inner"; 6], 0.5, false);
    let two = closed_problem(vec![
        gray("outer", 0.5, Boundary::Temperature(300.0)),
        gray("inner", 0.7, Boundary::Temperature(800.0)),
    ]);
    let qn = two_surface_heat_flux(800.0, 300.0, 0.7, 0.5, 0.25);
    let split = |mesh: Mesh| -> Box<dyn Fn(u32) -> Mesh> {
        Box::new(move |k| mesh.subdivided(Subdivision { factor: k, max_area: None }))
    };
    let mut all = vec![
        Case {
            name: "box, re-radiating walls",
            mesh: split(boxed.clone()),
            problem: reradiating,
            surface: "hot",
            exact: q3,
        },
        Case { name: "black box", mesh: split(boxed), problem: black, surface: "hot", exact: qb },
        Case { name: "concentric cubes", mesh: split(nested), problem: two, surface: "inner", exact: qn },
    ];
    all.extend(shapes::cases());
    all
}

/// A convex body inside an enclosure, two surfaces, closed form with the
/// meshed areas: F_12 = 1 and reciprocity fix F_21 and F_22, so the
/// closure and reciprocity correction of a closed enclosure's factors
/// makes any engine's heat rates exact (to rounding): these cases no longer
/// show the hemi-cube's factor errors. (The cylinders' closed form uses the
/// circles' areas, so they keep their faceting error.)
fn nested(name: &str) -> bool {
    name == "concentric cubes" || name == "concentric spheres"
}

fn error(case: &Case, k: u32, resolution: u32) -> f64 {
    (flux(&(case.mesh)(k), &case.problem, resolution, case.surface) / case.exact - 1.0).abs()
}

#[test]
fn hemicube_errors_shrink_with_mesh_and_resolution() {
    for case in cases().into_iter().filter(|c| !shapes::CURVED_OR_PLATES.contains(&c.name)) {
        let coarse = error(&case, 1, 32);
        let middle = error(&case, 2, 128);
        let fine = error(&case, 4, 256);
        eprintln!("{}: {coarse:.3e} -> {middle:.3e} -> {fine:.3e}", case.name);
        if nested(case.name) {
            assert!(coarse < 1e-9 && middle < 1e-9 && fine < 1e-9, "{}: {coarse} {middle} {fine}", case.name);
            continue;
        }
        assert!(fine < middle && middle < coarse, "{}: {coarse} {middle} {fine}", case.name);
        // At K = 4 the patches are 1/4 wide. Across the unit box that is
        // small and the error is ~1e-3; between the concentric cubes the
        // gap (0.25) equals the patch size, so the centroid approximation
        // of each patch's hemi-cube costs O(1e-2).
        let bound = if case.name == "concentric cubes" { 1e-2 } else { 2e-3 };
        assert!(fine < bound, "{}: {fine}", case.name);
    }
}

#[test]
#[ignore]
fn convergence_table() {
    println!("| case | K (mesh K x K per wall) | R = 32 | R = 64 | R = 128 | R = 256 | R = 512 |");
    println!("|---|---|---|---|---|---|---|");
    for case in cases() {
        for k in [1, 2, 4, 8].into_iter().filter(|&k| k <= shapes::max_level(case.name)) {
            let errors: Vec<String> = [32, 64, 128, 256, 512]
                .iter()
                .map(|&r| match r > shapes::max_resolution(case.name) {
                    true => "-".to_string(),
                    false => format!("{:.2e}", error(&case, k, r)),
                })
                .collect();
            println!("| {} | {k} | {} |", case.name, errors.join(" | "));
        }
    }
}
