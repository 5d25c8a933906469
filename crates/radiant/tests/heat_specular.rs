//! Specular radiation heat transfer (surfaces with a `specular_fraction`)
//! against closed forms and an independent Monte Carlo: concentric
//! spheres and long cylinders (mirror ends make them infinitely long),
//! parallel plates in a mirror box (infinite plates) and open ones (the
//! image method), a mixed box against a photon Monte Carlo written here.
//! `specular_table` (ignored; `cargo test -p radiant --release --test
//! heat_specular -- --ignored --nocapture`) prints the table in
//! docs/BENCHMARKS-heat.md.

use radiant::accel::{Bvh, Ray, RayCaster};
use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
use radiant::formfactor::{AnalyticEngine, FormFactorEngine};
use radiant::geom::{Mesh, Vec3};
use radiant::heat::validation::{
    GraySurface, ValidationCase, closed_problem, gray, plates_in_mirror_box, specular_concentric_cylinders,
    specular_concentric_spheres, specular_parallel_plates,
};
use radiant::heat::{
    Boundary, HeatProblem, HeatSolution, Method, Nodes, STEFAN_BOLTZMANN, SolveOptions, SpecularOptions,
    SurfaceCondition, solve,
};
use radiant::progress::Flow;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

fn surface(temperature: f64, emissivity: f64, specular_fraction: f64) -> GraySurface {
    GraySurface { temperature, emissivity, specular_fraction }
}

fn rays(rays_per_surface: u32) -> SpecularOptions {
    SpecularOptions { rays_per_surface, ..SpecularOptions::default() }
}

fn solve_with<E: FormFactorEngine>(
    problem: &HeatProblem,
    engine: &E,
    nodes: Nodes,
    specular: SpecularOptions,
) -> HeatSolution {
    let options = SolveOptions { method: Method::Direct, nodes, specular, ..SolveOptions::default() };
    solve(problem, engine, &options, &mut |_| Flow::Continue).unwrap()
}

/// Hemi-cube factors at resolution 100 (curved meshes, occluded pairs).
fn hemicube(case: &ValidationCase, specular: SpecularOptions) -> HeatSolution {
    let options = HemicubeOptions { resolution: 100, coherence: Coherence::ALL_ON, grid_cells: None };
    let engine = HemicubeEngine::new(&case.mesh, options).unwrap();
    solve_with(&case.problem, &engine, Nodes::Surfaces, specular)
}

/// Exact factors (unoccluded scenes: plates, boxes).
fn exact(case: &ValidationCase, nodes: Nodes, specular: SpecularOptions) -> HeatSolution {
    solve_with(&case.problem, &AnalyticEngine::new(&case.mesh, 1e-10), nodes, specular)
}

/// The raw exchange factors close and are reciprocal within a few
/// standard errors of the traced part, and the corrected ones balance.
fn assert_consistent(s: &HeatSolution, bound: f64) {
    let r = s.specular.as_ref().expect("a specular problem reports its paths");
    assert!(r.closure_before < bound && r.reciprocity_before < bound, "{r:?}");
    assert!(s.energy_residual.abs() < 1e-12, "energy residual {}", s.energy_residual);
    assert!(r.truncated < 1e-5, "{r:?}");
}

#[test]
fn concentric_spheres_match_the_nested_closed_form() {
    // 2 x 512 triangles; the answer is independent of the inner surface's
    // specularity. Measured at 400k rays: 0.50 % (mirror shell), faceting
    // of the inner sphere being most of it (0.12 % at 2 x 2048).
    for (s1, s2, bound) in [(0.0, 1.0, 0.01), (0.5, 0.5, 0.01)] {
        let case =
            specular_concentric_spheres(0.5, 1.0, 8, surface(1000.0, 0.6, s1), surface(300.0, 0.3, s2));
        let s = hemicube(&case, rays(100_000));
        assert!(case.max_relative_error(&s) < bound, "s1 {s1} s2 {s2}: {}", case.max_relative_error(&s));
        assert_consistent(&s, 5e-3);
    }
}

#[test]
fn long_cylinders_with_mirror_ends_match_the_closed_forms() {
    // Diffuse shell: the mirror ends alone carry the exchange that the
    // finite cylinders would lose; specular shell: 1/e1 + 1/e2 - 1. Four
    // rings along the axis: with two, the hemi-cube's factors of the long
    // patches (not the traced paths) are 1 % off.
    for s2 in [0.0, 1.0] {
        let case = specular_concentric_cylinders(
            (0.5, 1.0, 1.0),
            (64, 4),
            surface(1000.0, 0.6, 0.0),
            surface(300.0, 0.5, s2),
        );
        let s = hemicube(&case, rays(50_000));
        assert!(case.max_relative_error(&s) < 5e-3, "s2 {s2}: {}", case.max_relative_error(&s));
    }
}

#[test]
fn plates_in_a_mirror_box_are_infinite_plates() {
    // Exact for any specularity of the plates, to the mirrors' own
    // emissivity (1e-6) and the paths ended after 1000 reflections
    // (grazing between two mirror walls), whose energy is re-emitted
    // diffusely by the walls: the error is within that share.
    let case = plates_in_mirror_box(1.0, 0.5, 3, [surface(1000.0, 0.3, 0.5), surface(300.0, 0.4, 1.0)]);
    for nodes in [Nodes::Surfaces, Nodes::Patches] {
        let s = exact(&case, nodes, rays(50_000));
        let ended = s.specular.as_ref().unwrap().truncated;
        assert!(
            case.max_relative_error(&s) < ended + 1e-5,
            "{nodes:?}: {} ({ended})",
            case.max_relative_error(&s)
        );
        assert!(s.energy_residual.abs() < 1e-12);
    }
}

#[test]
fn open_specular_plates_match_the_image_method() {
    // One mirror plate: every traced path reflects once or more, so the
    // traced part is a third of the exchange; measured 2.4e-4 at 400k rays
    // per surface (the binomial standard error of the reflected share is
    // ~1e-3 of it at 100k).
    let case = specular_parallel_plates(1.0, 0.5, 2, [surface(1000.0, 0.3, 1.0), surface(300.0, 0.4, 0.7)]);
    let s = exact(&case, Nodes::Surfaces, rays(100_000));
    assert!(case.max_relative_error(&s) < 3e-3, "{}", case.max_relative_error(&s));
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let case = specular_concentric_spheres(0.5, 1.0, 3, surface(1000.0, 0.6, 0.3), surface(300.0, 0.3, 0.8));
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| hemicube(&case, rays(20_000)).node_results)
    };
    assert_eq!(run(1), run(3));
}

/// The mixed box: hot diffuse floor, partly specular cold ceiling and
/// walls, all at known temperatures.
fn mixed_box() -> (Mesh, HeatProblem) {
    let mut mesh = Mesh::new();
    let names = ["floor", "ceiling", "walls"];
    let ids: Vec<u32> = names.iter().map(|n| mesh.add_surface(*n)).collect();
    let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
    let (w, h) = (2.0, 1.0);
    let faces = [
        (0, [p(0., 0., 0.), p(w, 0., 0.), p(w, w, 0.), p(0., w, 0.)]),
        (1, [p(0., 0., h), p(0., w, h), p(w, w, h), p(w, 0., h)]),
        (2, [p(0., 0., 0.), p(0., 0., h), p(w, 0., h), p(w, 0., 0.)]),
        (2, [p(w, w, 0.), p(w, w, h), p(0., w, h), p(0., w, 0.)]),
        (2, [p(0., w, 0.), p(0., w, h), p(0., 0., h), p(0., 0., 0.)]),
        (2, [p(w, 0., 0.), p(w, 0., h), p(w, w, h), p(w, w, 0.)]),
    ];
    for (s, face) in faces {
        mesh.add_polygon(ids[s], &face).unwrap();
    }
    let condition = |name: &str, e: f64, t: f64, s: f64| SurfaceCondition {
        specular_fraction: s,
        ..gray(name, e, Boundary::Temperature(t))
    };
    let problem = closed_problem(vec![
        condition("floor", 0.8, 1200.0, 0.0),
        condition("ceiling", 0.2, 400.0, 0.9),
        condition("walls", 0.4, 700.0, 0.5),
    ]);
    (mesh, problem)
}

/// Net heat rates (W) by a photon Monte Carlo, independent of the
/// exchange factors and the net-radiation equations (Modest, Radiative
/// Heat Transfer, ch. 8): `bundles` energy bundles per surface leave
/// uniformly over it in cosine-weighted directions, each carrying ε σT⁴ A
/// / bundles; at every hit a random number decides absorption (ε),
/// specular (ρˢ) or diffuse (ρᵈ) reflection. Returns Q per surface and its
/// standard error (multinomial counts).
fn photon_monte_carlo(mesh: &Mesh, problem: &HeatProblem, bundles: u32) -> (Vec<f64>, Vec<f64>) {
    let mut triangles = Vec::new();
    let mut patch_of = Vec::new();
    for (k, patch) in mesh.patches().iter().enumerate() {
        for t in patch.polygon.triangles() {
            triangles.push(t.map(|v| v.as_vec3()));
            patch_of.push(k);
        }
    }
    let bvh = Bvh::new(&triangles);
    let surfaces = &problem.surfaces;
    let n = surfaces.len();
    let mut rng = Pcg32::seed_from_u64(7);
    let (mut q, mut variance) = (vec![0.0; n], vec![0.0; n]);
    for (i, source) in surfaces.iter().enumerate() {
        let Boundary::Temperature(t) = source.boundary else { unreachable!() };
        let e = source.emissivity.in_band(0);
        let power = e * STEFAN_BOLTZMANN * t.powi(4) * mesh.surfaces()[i].area;
        q[i] += power;
        let mut absorbed = vec![0u32; n];
        let own: Vec<usize> =
            (0..mesh.patches().len()).filter(|&k| mesh.patches()[k].surface as usize == i).collect();
        for _ in 0..bundles {
            // A patch of the surface by area, a uniform point on it.
            let mut pick = rng.random::<f64>() * mesh.surfaces()[i].area;
            let k = *own
                .iter()
                .find(|&&k| {
                    pick -= mesh.patches()[k].area;
                    pick <= 0.0
                })
                .unwrap_or(own.last().unwrap());
            let v = mesh.patches()[k].polygon.vertices();
            let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
            let corner = if a + b > 1.0 {
                v[0] + (v[1] - v[0]) * (1.0 - a) + (v[3] - v[0]) * (1.0 - b)
            } else {
                v[2] + (v[1] - v[2]) * a + (v[3] - v[2]) * b
            };
            let mut origin = corner;
            let mut normal = mesh.patches()[k].normal;
            let mut direction = cosine(normal, &mut rng);
            loop {
                let ray = Ray::new((origin + 1e-5 * normal).as_vec3(), direction.as_vec3());
                let hit = bvh.intersect(&ray).expect("the box is closed");
                let j = patch_of[hit.triangle as usize];
                let target = &surfaces[mesh.patches()[j].surface as usize];
                let s = mesh.patches()[j].surface as usize;
                let (ej, rs) = (target.emissivity.in_band(0), target.specular_reflectance(0));
                let u = rng.random::<f64>();
                origin = ray.at(hit.t).as_dvec3();
                normal = mesh.patches()[j].normal;
                if u < ej {
                    absorbed[s] += 1;
                    break;
                } else if u < ej + rs {
                    direction = direction - 2.0 * direction.dot(normal) * normal;
                } else {
                    direction = cosine(normal, &mut rng);
                }
            }
        }
        let share = power / bundles as f64;
        for (s, &count) in absorbed.iter().enumerate() {
            let p = count as f64 / bundles as f64;
            q[s] -= share * count as f64;
            variance[s] += share * share * bundles as f64 * p * (1.0 - p);
        }
    }
    (q, variance.iter().map(|v| v.sqrt()).collect())
}

/// A cosine-distributed direction about `normal` (Malley's method).
fn cosine(normal: Vec3, rng: &mut Pcg32) -> Vec3 {
    let (u, w) = (rng.random::<f64>(), rng.random::<f64>());
    let (s, c) = (std::f64::consts::TAU * w).sin_cos();
    let (t, b) = normal.any_orthonormal_pair();
    u.sqrt() * (c * t + s * b) + (1.0 - u).sqrt() * normal
}

#[test]
fn mixed_box_matches_an_independent_photon_monte_carlo() {
    // One node per patch of a 4 x 4 split: with one per surface the
    // net-radiation model's uniform radiosity is itself 0.3 % off the
    // Monte Carlo (docs/BENCHMARKS-heat.md), at 4 x 4 under 0.15 %.
    let (mesh, problem) = mixed_box();
    let patches = mesh.subdivided(radiant::geom::Subdivision { factor: 4, max_area: None });
    let engine = AnalyticEngine::new(&patches, 1e-10);
    let solved: Vec<Vec<f64>> = [1, 2]
        .iter()
        .map(|&seed| {
            let options = SpecularOptions { seed, ..rays(100_000) };
            let s = solve_with(&problem, &engine, Nodes::Patches, options);
            s.surface_rows().iter().map(|r| r.heat_rate).collect()
        })
        .collect();
    let (q, sigma) = photon_monte_carlo(&mesh, &problem, 200_000);
    for k in 0..q.len() {
        // The solver's own spread, from two seeds: σ ≈ |Δ| / √2.
        let solver_sigma = (solved[0][k] - solved[1][k]).abs() / 2f64.sqrt();
        let bound = 4.0 * (sigma[k].powi(2) + solver_sigma.powi(2)).sqrt();
        assert!(
            (solved[0][k] - q[k]).abs() < bound,
            "surface {k}: {} vs MC {} ± {}",
            solved[0][k],
            q[k],
            sigma[k]
        );
    }
}

/// The validation table of docs/BENCHMARKS-heat.md.
#[test]
#[ignore]
fn specular_table() {
    let timed = |f: &dyn Fn() -> (ValidationCase, HeatSolution)| {
        let start = std::time::Instant::now();
        let (case, s) = f();
        let traced = match &s.specular {
            Some(r) => {
                format!("{:.1e} | {:.1e} | {:.1e}", r.closure_before, r.reciprocity_before, r.truncated)
            }
            None => "(diffuse: nothing traced) | | ".to_string(),
        };
        println!(
            "| {:.3} % | {:.1e} | {traced} | {:.1} |",
            100.0 * case.max_relative_error(&s),
            s.energy_residual.abs(),
            start.elapsed().as_secs_f64()
        );
    };
    println!("| case | mesh | error | energy | closure | reciprocity | truncated | s |");
    let (inner, default) = (surface(1000.0, 0.6, 0.0), SpecularOptions::default());
    for s2 in [0.0, 0.5, 1.0] {
        for level in [4, 8, 16, 24] {
            print!("| spheres r1/r2 = 0.5, e 0.6/0.3, s2 = {s2} | {} triangles ", 16 * level * level);
            let case = specular_concentric_spheres(0.5, 1.0, level, inner, surface(300.0, 0.3, s2));
            timed(&|| (case.clone(), hemicube(&case, default)));
        }
    }
    for s2 in [0.0, 1.0] {
        for segments in [32, 64, 128] {
            print!("| cylinders r1/r2 = 0.5, mirror ends, s2 = {s2} | {segments} sides ");
            let case =
                specular_concentric_cylinders((0.5, 1.0, 1.0), (segments, 2), inner, surface(300.0, 0.3, s2));
            timed(&|| (case.clone(), hemicube(&case, default)));
        }
    }
    print!("| plates in a mirror box, s = 0.5/1 | 3 x 3 cells ");
    let case = plates_in_mirror_box(1.0, 0.5, 3, [surface(1000.0, 0.3, 0.5), surface(300.0, 0.4, 1.0)]);
    timed(&|| (case.clone(), exact(&case, Nodes::Surfaces, default)));
    print!("| open plates d/side = 0.5, s = 1/0.7 (image method) | 2 x 2 cells ");
    let case = specular_parallel_plates(1.0, 0.5, 2, [surface(1000.0, 0.3, 1.0), surface(300.0, 0.4, 0.7)]);
    timed(&|| (case.clone(), exact(&case, Nodes::Surfaces, default)));
}

/// The mixed box against the photon Monte Carlo as the nodes refine
/// (docs/BENCHMARKS-heat.md).
#[test]
#[ignore]
fn mixed_box_table() {
    let default = SpecularOptions::default();
    let (mesh, problem) = mixed_box();
    let (q, sigma) = photon_monte_carlo(&mesh, &problem, 2_000_000);
    for k in [1, 4, 8] {
        // One node per patch of a k x k split: the net-radiation model's
        // uniform radiosity per node is the remaining approximation.
        let patches = mesh.subdivided(radiant::geom::Subdivision { factor: k, max_area: None });
        let nodes = if k == 1 { Nodes::Surfaces } else { Nodes::Patches };
        let start = std::time::Instant::now();
        let s = solve_with(&problem, &AnalyticEngine::new(&patches, 1e-10), nodes, default);
        let solve_seconds = start.elapsed().as_secs_f64();
        for (j, r) in s.surface_rows().iter().enumerate() {
            println!(
                "mixed box {k}x{k} {}: solver {:.6e} W ({solve_seconds:.1} s), photon MC {:.6e} ± {:.1e} W, difference {:.2} % = {:.2} σ",
                r.surface,
                r.heat_rate,
                q[j],
                sigma[j],
                100.0 * (r.heat_rate / q[j] - 1.0),
                (r.heat_rate - q[j]) / sigma[j]
            );
        }
    }
}
