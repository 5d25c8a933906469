//! Radiation heat transfer with the row-at-a-time Gauss-Seidel solver
//! (Rushmeier, Baum & Hall 1991: one row of factors at a time) on patch nodes: time per sweep,
//! sweeps to converge
//! (or done within a budget) and peak memory, which must stay O(N) plus one
//! factor row per thread. Sizes too large to sweep in the time at hand can
//! be timed on a sample of rows instead (`--sample-from`): the seconds per
//! sweep are then extrapolated, N / K times the time of K evenly spaced
//! rows computed as the solver does (in parallel), and no sweep is run.

use super::peak_memory_mib;
use super::scaling::subdivide_to;
use crate::Common;
use anyhow::Result;
use radiant::formfactor::hemicube::{HemicubeEngine, HemicubeOptions};
use radiant::formfactor::{FormFactorEngine, FormFactorRow};
use radiant::heat::{
    Boundary, Emissivity, HeatProblem, Method, Nodes, Openings, SolveOptions, SurfaceCondition, solve,
};
use radiant::progress::Flow;
use radiant::scene::SurfaceMode;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Target node (patch) counts.
    #[arg(long, value_delimiter = ',', default_values_t = [1000, 10000, 64000])]
    pub sizes: Vec<usize>,
    /// Hemi-cube resolution.
    #[arg(long, default_value_t = 50)]
    pub resolution: u32,
    /// Sweeps stop at this residual max |ΔJ| / max |J|.
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,
    /// Seconds per size at most (checked after each sweep).
    #[arg(long, default_value_t = 300.0)]
    pub budget: f64,
    /// Sizes of at least this many nodes are not solved: the time per
    /// sweep is extrapolated from `--sample-rows` evenly spaced rows.
    #[arg(long)]
    pub sample_from: Option<usize>,
    /// Rows timed for a sampled size.
    #[arg(long, default_value_t = 512)]
    pub sample_rows: usize,
}

#[derive(Serialize)]
struct Point {
    nodes: usize,
    /// Closure pass before the sweeps (one row per node, for the check).
    setup_seconds: f64,
    sweeps: usize,
    seconds_per_sweep: f64,
    /// Rows timed when the time per sweep is extrapolated (no sweep run).
    sampled_rows: Option<usize>,
    residual: f64,
    converged: bool,
    peak_mib: Option<f64>,
    /// (Peak − resident memory before the solve) over N (bytes per node).
    peak_bytes_per_node: Option<f64>,
}

/// The unit cube: first wall hot (1000 K, ε 0.8), second cold (300 K,
/// ε 0.6), the others re-radiating (q = 0, ε 0.5).
fn problem(mesh: &radiant::geom::Mesh) -> HeatProblem {
    let surfaces = mesh
        .surfaces()
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let (e, boundary) = match k {
                0 => (0.8, Boundary::Temperature(1000.0)),
                1 => (0.6, Boundary::Temperature(300.0)),
                _ => (0.5, Boundary::HeatFlux(0.0)),
            };
            SurfaceCondition {
                name: s.name.clone(),
                emissivity: Emissivity::Gray(e),
                boundary,
                specular_fraction: 0.0,
            }
        })
        .collect();
    HeatProblem { surfaces, bands: None, ambient_temperature: 0.0, openings: Openings::Allowed }
}

fn run_size(target: usize, args: &Args) -> Result<Point> {
    let mesh = subdivide_to(&radiant::scene::cube(SurfaceMode::Groups), target);
    let options = HemicubeOptions { resolution: args.resolution, ..HemicubeOptions::default() };
    let engine = HemicubeEngine::new(&mesh, options)?;
    if args.sample_from.is_some_and(|from| mesh.patches().len() >= from) {
        return Ok(sample_size(&engine, args.sample_rows));
    }
    let solve_options = SolveOptions {
        method: Method::GaussSeidel,
        nodes: Nodes::Patches,
        tolerance: args.tolerance,
        max_iterations: 100_000,
        ..SolveOptions::default()
    };
    let baseline = reset_peak_memory();
    let start = Instant::now();
    let mut sweep_ends = Vec::new();
    let mut residual = f64::NAN;
    let solution = solve(&problem(&mesh), &engine, &solve_options, &mut |p| {
        sweep_ends.push(start.elapsed().as_secs_f64());
        residual = p.residual;
        if start.elapsed().as_secs_f64() > args.budget { Flow::Stop } else { Flow::Continue }
    })?;
    let sweeps = sweep_ends.len();
    // Consecutive sweep ends give the sweep time; with one sweep, half of
    // (closure pass + sweep), the two being the same N rows.
    let seconds_per_sweep = match sweep_ends.as_slice() {
        [] => f64::NAN,
        [one] => one / 2.0,
        [first, .., last] => (last - first) / (sweeps - 1) as f64,
    };
    let setup_seconds = sweep_ends.first().map_or(f64::NAN, |t| t - seconds_per_sweep);
    let peak_mib = peak_memory_mib();
    let nodes = mesh.patches().len();
    Ok(Point {
        nodes,
        setup_seconds,
        sweeps,
        seconds_per_sweep,
        sampled_rows: None,
        residual,
        converged: solution.termination == radiant::heat::Termination::Converged,
        peak_mib,
        peak_bytes_per_node: peak_mib.zip(baseline).map(|(m, b)| (m - b) * 1024.0 * 1024.0 / nodes as f64),
    })
}

/// Times `rows` evenly spaced rows of the engine, in parallel with one
/// workspace and row per worker as the solver holds them, and extrapolates
/// the seconds per sweep (all N rows).
fn sample_size(engine: &HemicubeEngine, rows: usize) -> Point {
    let n = engine.mesh().patches().len();
    let rows = rows.clamp(1, n);
    let baseline = reset_peak_memory();
    let start = Instant::now();
    (0..rows).into_par_iter().for_each_init(
        || (engine.workspace(), FormFactorRow::new(n)),
        |(workspace, row), k| engine.row(k * n / rows, workspace, row),
    );
    let seconds_per_sweep = start.elapsed().as_secs_f64() * n as f64 / rows as f64;
    let peak_mib = peak_memory_mib();
    Point {
        nodes: n,
        setup_seconds: seconds_per_sweep,
        sweeps: 0,
        seconds_per_sweep,
        sampled_rows: Some(rows),
        residual: f64::NAN,
        converged: false,
        peak_mib,
        peak_bytes_per_node: peak_mib.zip(baseline).map(|(m, b)| (m - b) * 1024.0 * 1024.0 / n as f64),
    }
}

/// Resets the process's peak resident memory (VmHWM) to the current one
/// (Linux: `5` to /proc/self/clear_refs) and returns the current (MiB).
fn reset_peak_memory() -> Option<f64> {
    std::fs::write("/proc/self/clear_refs", "5").ok()?;
    peak_memory_mib()
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    let threads = rayon::current_num_threads();
    let mut sizes = args.sizes.clone();
    sizes.sort_unstable();
    let mut points = Vec::new();
    for target in sizes {
        let point = run_size(target, &args)?;
        if !common.quiet {
            eprintln!(
                "N = {}: {} sweeps, {:.3} s per sweep",
                point.nodes, point.sweeps, point.seconds_per_sweep
            );
        }
        points.push(point);
    }
    if common.json {
        println!(
            "{}",
            serde_json::json!({ "threads": threads, "resolution": args.resolution, "points": points })
        );
        return Ok(());
    }
    println!(
        "R = {}, {threads} threads, tolerance {:e}, budget {} s",
        args.resolution, args.tolerance, args.budget
    );
    println!(
        "| N | closure pass (s) | s per sweep | sweeps | residual | converged | peak (MiB) | (peak - before) / N (bytes) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for p in &points {
        let per_sweep = match p.sampled_rows {
            Some(k) => format!("{:.1} (from {k} rows)", p.seconds_per_sweep),
            None => format!("{:.3}", p.seconds_per_sweep),
        };
        println!(
            "| {} | {:.2} | {per_sweep} | {} | {:.1e} | {} | {:.1} | {:.0} |",
            p.nodes,
            p.setup_seconds,
            p.sweeps,
            p.residual,
            p.converged,
            p.peak_mib.unwrap_or(f64::NAN),
            p.peak_bytes_per_node.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}
