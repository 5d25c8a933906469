//! Accuracy against time for every method on the hemi-cube paper's test
//! geometries 1 and 2 (builtins `geometry1-n4`, `geometry2-n4`), against
//! View3D 4.0's tight-tolerance matrices (data/reference/README.md). At its
//! defaults View3D took 22.6 and 4.08 CPU seconds, and its default matrices
//! are 3.14e-4 and 1.27e-4 (area-weighted mean row L1) from the tight ones.

use super::{timed, timed_one_thread};
use crate::Common;
use crate::engines::{AnyEngine, Method, MethodOptions};
use crate::failure::{InputContext, bad_input_msg};
use anyhow::Result;
use radiant::formfactor::exact::DEFAULT_TOLERANCE;
use radiant::formfactor::hemicube::HemicubeOptions;
use radiant::formfactor::{MatrixError, matrix_error};
use radiant::geom::{Mesh, Subdivision};
use radiant::progress::Silent;
use radiant::scene::{SurfaceMode, builtin_mesh};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// View3D's point on geometries 1 and 2: CPU seconds at its defaults and
/// its default matrix's mean row L1 and largest entry error against its
/// tight matrix (data/reference/README.md).
const VIEW3D: [(f64, f64, f64); 2] = [(22.6, 3.14e-4, 4.03e-5), (4.08, 1.27e-4, 2.24e-4)];

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder with the View3D matrices geometry<G>_n4.view3d_tight.npy
    /// (default: the repository's data/reference/viewfactors).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// The test geometry: 1 (480 faces, 64 cubes) or 2 (376 faces, two
    /// cylinders).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=2))]
    pub geometry: u32,
    /// Threads for each timing (1 compares with View3D's CPU seconds).
    #[arg(long, default_value_t = 1)]
    pub bench_threads: usize,
    /// Quicker run: fewer points on each curve.
    #[arg(long)]
    pub quick: bool,
}

#[derive(Serialize)]
struct Point {
    method: Method,
    resolution: u32,
    subdivide: u32,
    emitter_subdivide: u32,
    samples: u32,
    /// Exact engine: the hidden part's relative tolerance.
    tolerance: f64,
    seconds: f64,
    /// CPU seconds of the one thread (`--bench-threads 1`).
    cpu_seconds: Option<f64>,
    mean_row_l1: f64,
    max_entry: f64,
    meets_view3d_accuracy: bool,
}

/// The repository's copy of the View3D reference (data/reference/viewfactors).
fn find_reference() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/viewfactors");
    dir.join("geometry2_n4.view3d_tight.npy").is_file().then_some(dir)
}

/// (method, R, mesh subdivision, emitter subdivision, samples, tolerance).
type Configuration = (Method, u32, u32, u32, u32, f64);

fn configurations(quick: bool) -> Vec<Configuration> {
    let mut c = Vec::new();
    let resolutions: &[u32] = if quick { &[100, 300] } else { &[50, 100, 200, 400, 800] };
    for &r in resolutions {
        c.push((Method::Hemicube, r, 1, 1, 0, 0.0));
    }
    for &r in if quick { &[200][..] } else { &[100, 200][..] } {
        c.push((Method::Hemicube, r, 2, 1, 0, 0.0));
    }
    for &(r, e) in if quick {
        &[(100, 1), (200, 2)][..]
    } else {
        &[(100, 1), (200, 1), (100, 2), (200, 2), (300, 2), (300, 3)][..]
    } {
        c.push((Method::Hybrid, r, 1, e, 0, 0.0));
    }
    for &t in if quick { &[1e-2, DEFAULT_TOLERANCE][..] } else { &[1e-2, 3e-3, DEFAULT_TOLERANCE, 3e-4][..] }
    {
        c.push((Method::Exact, 0, 1, 1, 0, t));
    }
    for &n in if quick { &[10_000][..] } else { &[10_000, 100_000][..] } {
        c.push((Method::Raycast, 0, 1, 1, n, 0.0));
    }
    c
}

fn load(reference: &Path, geometry: u32) -> Result<(Mesh, Vec<f64>)> {
    let mesh = builtin_mesh(&format!("geometry{geometry}-n4"), SurfaceMode::Faces).input()?;
    let npy = reference.join(format!("geometry{geometry}_n4.view3d_tight.npy"));
    let (shape, values) = radiant::io::read_npy_f64(&npy).input()?;
    let n = mesh.surfaces().len();
    if shape != [n, n] {
        return Err(bad_input_msg(format!("{}: shape {shape:?}, expected [{n}, {n}]", npy.display())));
    }
    Ok((mesh, values))
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    let dir = args
        .reference
        .clone()
        .or_else(find_reference)
        .ok_or_else(|| bad_input_msg("no data/reference/viewfactors found: give --reference DIR"))?;
    let (mesh, reference) = load(&dir, args.geometry)?;
    let view3d = VIEW3D[args.geometry as usize - 1];
    let mut points = Vec::new();
    for (method, resolution, subdivide, emitter_subdivide, samples, tolerance) in configurations(args.quick) {
        let patches = mesh.subdivided(Subdivision { factor: subdivide, max_area: None });
        let options = MethodOptions {
            method,
            hemicube: HemicubeOptions { resolution: resolution.max(2), ..HemicubeOptions::default() },
            emitter_subdivision: emitter_subdivide,
            samples: samples.max(1),
            seed: 1,
            tolerance: if tolerance > 0.0 { tolerance } else { DEFAULT_TOLERANCE },
        };
        let compute = || -> Result<_> { Ok(AnyEngine::new(&patches, &options)?.surface_matrix(&Silent)?) };
        let (matrix, seconds, cpu) = match args.bench_threads {
            1 => timed_one_thread(compute)?,
            n => timed(n, compute).map(|(m, s)| (m, s, None))?,
        };
        let matrix = matrix?;
        let values: Vec<f64> = matrix.rows().flatten().copied().collect();
        let MatrixError { mean_row_l1, max_entry, .. } = matrix_error(&values, &reference, matrix.areas());
        let point = Point {
            method,
            resolution,
            subdivide,
            emitter_subdivide,
            samples,
            tolerance,
            seconds,
            cpu_seconds: cpu,
            mean_row_l1,
            max_entry,
            meets_view3d_accuracy: mean_row_l1 <= view3d.1,
        };
        if !common.quiet {
            eprintln!(
                "{method:?} R={resolution} sub={subdivide} emitter={emitter_subdivide} samples={samples} \
                 tolerance={tolerance:.0e}: {seconds:.3} s ({cpu:?} CPU s), mean row L1 {mean_row_l1:.2e}, \
                 max {max_entry:.2e}"
            );
        }
        points.push(point);
    }
    if common.json {
        println!("{}", serde_json::to_string(&points)?);
        return Ok(());
    }
    print_table(&points, view3d, args.bench_threads);
    Ok(())
}

fn print_table(points: &[Point], view3d: (f64, f64, f64), threads: usize) {
    println!(
        "| method | R | subdivide | emitter subdivide | samples | tolerance | time (s, {threads} thread) | CPU s | mean row L1 | max entry | meets View3D (mean row L1) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    println!(
        "| View3D 4.0 defaults | | | | | | | {:.2} | {:.2e} | {:.2e} | (reference point) |",
        view3d.0, view3d.1, view3d.2
    );
    for p in points {
        let tolerance =
            if p.method == Method::Exact { format!("{:.0e}", p.tolerance) } else { String::new() };
        let cpu = p.cpu_seconds.map_or(String::new(), |c| format!("{c:.3}"));
        println!(
            "| {:?} | {} | {} | {} | {} | {tolerance} | {:.3} | {cpu} | {:.2e} | {:.2e} | {} |",
            p.method,
            p.resolution,
            p.subdivide,
            p.emitter_subdivide,
            p.samples,
            p.seconds,
            p.mean_row_l1,
            p.max_entry,
            if p.meets_view3d_accuracy { "yes" } else { "no" }
        );
    }
}
