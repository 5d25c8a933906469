//! Progressive refinement radiosity: time (all threads) until the unshot
//! power falls to 10 %, 1 % and 0.1 % of the initial, on geometry 1
//! subdivided and on the Cornell box, at about 1k, 10k and 100k elements.

use super::scaling::subdivide_to;
use crate::Common;
use anyhow::Result;
use radiant::formfactor::hemicube::{Coherence, HemicubeOptions};
use radiant::geom::{Mesh, Subdivision};
use radiant::progress::Flow;
use radiant::radiosity::{AdaptiveRefinement, RadiosityScene, ShooterKind, StopRule};
use radiant::scene::SurfaceMode;
use serde::Serialize;
use std::time::Instant;

/// The unshot fractions timed.
const MILESTONES: [f64; 3] = [0.1, 0.01, 0.001];

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Target element counts.
    #[arg(long, value_delimiter = ',', default_values_t = [1000, 10000, 100000])]
    pub elements: Vec<usize>,
    /// Each patch is split into K x K elements.
    #[arg(long, default_value_t = 2)]
    pub per_patch: u32,
    /// Hemi-cube resolution.
    #[arg(long, default_value_t = 100)]
    pub resolution: u32,
    /// Seconds of shooting per case at most.
    #[arg(long, default_value_t = 120.0)]
    pub budget: f64,
}

#[derive(Serialize)]
struct Case {
    scene: &'static str,
    patches: usize,
    elements: usize,
    setup_seconds: f64,
    /// (shots, seconds) when the unshot fraction reached each milestone;
    /// None when the budget ran out first.
    reached: Vec<Option<(u64, f64)>>,
    shots: u64,
    seconds: f64,
    final_unshot_fraction: f64,
}

/// Per-surface values, one per band.
type PerSurface = Vec<Vec<f64>>;

/// Geometry 1 (gray, ρ = 0.5, the enclosure's first wall emitting
/// 1 W/m²) or the Cornell box (its materials and light, RGB).
fn optics(name: &str) -> Result<(Mesh, PerSurface, PerSurface)> {
    if name == "geometry1" {
        let mesh = radiant::scene::geometry1(SurfaceMode::Groups);
        let n = mesh.surfaces().len();
        let emission = (0..n).map(|s| vec![if s == 0 { 1.0 } else { 0.0 }]).collect();
        return Ok((mesh, vec![vec![0.5]; n], emission));
    }
    let scene = radiant::scene::builtin_scene(name).map_err(crate::failure::bad_input)?;
    let radiant::radiosity::DiffuseOptics { reflectance, emission, .. } =
        radiant::radiosity::DiffuseOptics::of(&scene);
    Ok((scene.mesh().clone(), reflectance, emission))
}

fn run_case(name: &'static str, target: usize, args: &Args) -> Result<Case> {
    let start = Instant::now();
    let (mesh, reflectance, emission) = optics(name)?;
    let k = args.per_patch.max(1);
    let patches = subdivide_to(&mesh, target.div_ceil((k * k) as usize));
    let system =
        RadiosityScene::new(patches, Subdivision { factor: k, max_area: None }, &reflectance, &emission)?;
    let hemicube =
        HemicubeOptions { resolution: args.resolution, coherence: Coherence::default(), grid_cells: None };
    let mut prr = AdaptiveRefinement::new(system, ShooterKind::Hemicube(hemicube), None);
    let setup_seconds = start.elapsed().as_secs_f64();
    let rule = StopRule { unshot_fraction: MILESTONES[2], max_shots: None, max_seconds: Some(args.budget) };
    let mut reached = vec![None; MILESTONES.len()];
    prr.run(&rule, |report, _, _| {
        for (m, slot) in MILESTONES.iter().zip(&mut reached) {
            if slot.is_none() && report.unshot_fraction <= *m {
                *slot = Some((report.shots, report.seconds));
            }
        }
        Flow::Continue
    })?;
    let (scene, state) = (prr.scene(), prr.state());
    Ok(Case {
        scene: name,
        patches: scene.patches().patches().len(),
        elements: scene.elements().patches().len(),
        setup_seconds,
        reached,
        shots: state.shots,
        seconds: start.elapsed().as_secs_f64() - setup_seconds,
        final_unshot_fraction: state.unshot_fraction(scene),
    })
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    let threads = rayon::current_num_threads();
    let mut cases = Vec::new();
    for name in ["geometry1", "cornell-box"] {
        for &target in &args.elements {
            let case = run_case(name, target, &args)?;
            if !common.quiet {
                eprintln!(
                    "{name}, {} elements: {} shots in {:.1} s",
                    case.elements, case.shots, case.seconds
                );
            }
            cases.push(case);
        }
    }
    if common.json {
        println!(
            "{}",
            serde_json::json!({ "threads": threads, "resolution": args.resolution, "cases": cases })
        );
        return Ok(());
    }
    println!(
        "R = {}, {threads} threads, budget {} s per case; cells: seconds (shots)",
        args.resolution, args.budget
    );
    println!("| scene | patches | elements | setup (s) | 10 % unshot | 1 % | 0.1 % | final unshot |");
    println!("|---|---|---|---|---|---|---|---|");
    let cell = |r: &Option<(u64, f64)>| match r {
        Some((shots, s)) => format!("{s:.2} ({shots})"),
        None => "not reached".to_string(),
    };
    for c in &cases {
        println!(
            "| {} | {} | {} | {:.2} | {} | {} | {} | {:.2e} |",
            c.scene,
            c.patches,
            c.elements,
            c.setup_seconds,
            cell(&c.reached[0]),
            cell(&c.reached[1]),
            cell(&c.reached[2]),
            c.final_unshot_fraction
        );
    }
    Ok(())
}
