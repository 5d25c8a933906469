//! Specular radiation heat transfer against closed forms.

use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
use radiant::heat::validation::{
    GraySurface, ValidationCase, plates_in_mirror_box, specular_concentric_cylinders,
    specular_concentric_spheres, specular_parallel_plates,
};
use radiant::heat::{HeatSolution, Method, Nodes, SolveOptions, SpecularOptions, solve};
use radiant::progress::Flow;

fn surface(temperature: f64, emissivity: f64, specular_fraction: f64) -> GraySurface {
    GraySurface { temperature, emissivity, specular_fraction }
}

fn run(case: &ValidationCase, resolution: u32, specular: SpecularOptions) -> HeatSolution {
    let options = HemicubeOptions { resolution, coherence: Coherence::ALL_ON, grid_cells: None };
    let engine = HemicubeEngine::new(&case.mesh, options).unwrap();
    let options =
        SolveOptions { method: Method::Direct, nodes: Nodes::Surfaces, specular, ..SolveOptions::default() };
    solve(&case.problem, &engine, &options, &mut |_| Flow::Continue).unwrap()
}

fn report(name: &str, case: &ValidationCase, s: &HeatSolution) {
    let sp = s.specular.clone().unwrap_or(radiant::heat::SpecularReport {
        rays: 0,
        reflections: 0,
        truncated: 0.0,
        bounce_limited: 0,
        closure_before: 0.0,
        reciprocity_before: 0.0,
        seconds: 0.0,
    });
    eprintln!(
        "{name}: err {:.3e} energy {:.2e} closure_before {:.2e} recip {:.2e} truncated {:.2e} rays {} refl {} {:.2}s",
        case.max_relative_error(s),
        s.energy_residual,
        sp.closure_before,
        sp.reciprocity_before,
        sp.truncated,
        sp.rays,
        sp.reflections,
        sp.seconds
    );
    for (n, q) in &case.expected_heat_flux {
        eprintln!("  {n}: {} vs {q}", s.surface(n).unwrap().heat_flux);
    }
}

#[test]
fn probe() {
    let o = SpecularOptions::default();
    for s2 in [0.0, 0.5, 1.0] {
        let case =
            specular_concentric_spheres(0.5, 1.0, 8, surface(1000.0, 0.6, 0.0), surface(300.0, 0.3, s2));
        if s2 == 0.0 {
            continue;
        }
        let s = run(&case, 100, o);
        report(&format!("spheres s2={s2}"), &case, &s);
    }
    let case = specular_concentric_cylinders(
        (0.5, 1.0, 1.0),
        (64, 4),
        surface(1000.0, 0.6, 0.0),
        surface(300.0, 0.3, 1.0),
    );
    let s = run(&case, 100, o);
    report("cyl s2=1", &case, &s);
    let case = specular_concentric_cylinders(
        (0.5, 1.0, 1.0),
        (64, 4),
        surface(1000.0, 0.6, 0.0),
        surface(300.0, 0.3, 0.0),
    );
    let s = run(&case, 100, o);
    report("cyl s2=0 mirror ends", &case, &s);
    let case = specular_parallel_plates(1.0, 0.5, 4, [surface(1000.0, 0.3, 1.0), surface(300.0, 0.4, 0.7)]);
    let s = run(&case, 100, o);
    report("open plates", &case, &s);
    let case = plates_in_mirror_box(1.0, 0.5, 4, [surface(1000.0, 0.3, 0.5), surface(300.0, 0.4, 0.0)]);
    let s = run(&case, 100, o);
    report("mirror box", &case, &s);
}

#[test]
fn probe2() {
    let o = SpecularOptions::default();
    for level in [8, 16] {
        let case =
            specular_concentric_spheres(0.5, 1.0, level, surface(1000.0, 0.6, 0.0), surface(300.0, 0.3, 1.0));
        let s = run(&case, 100, o);
        report(&format!("spheres level {level} s2=1"), &case, &s);
    }
    for s1 in [0.0, 1.0] {
        let case =
            specular_parallel_plates(1.0, 0.5, 4, [surface(1000.0, 0.3, s1), surface(300.0, 0.4, 0.0)]);
        let s = run_exact(&case, o);
        report(&format!("open plates s1 {s1}"), &case, &s);
    }
}

fn run_exact(case: &ValidationCase, specular: SpecularOptions) -> HeatSolution {
    let engine = radiant::formfactor::AnalyticEngine::new(&case.mesh, 1e-9);
    let options =
        SolveOptions { method: Method::Direct, nodes: Nodes::Surfaces, specular, ..SolveOptions::default() };
    solve(&case.problem, &engine, &options, &mut |_| Flow::Continue).unwrap()
}
