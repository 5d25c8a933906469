//! Accuracy against time for every method on the hemi-cube paper's test
//! geometry 2, against View3D 4.0's matrix (data/reference/README.md): View3D
//! took 5.19 CPU-seconds at its defaults, and its default matrix is
//! 1.3e-4 (area-weighted mean row L1) and 2.2e-4 (max entry) from its
//! tight-tolerance matrix, which is the reference here.

use super::timed;
use crate::Common;
use crate::engines::{AnyEngine, Method, MethodOptions};
use crate::failure::{InputContext, bad_input_msg};
use crate::viewfactors::SurfacesArg;
use anyhow::Result;
use radiant::formfactor::hemicube::HemicubeOptions;
use radiant::formfactor::{MatrixError, matrix_error};
use radiant::geom::{Mesh, Subdivision};
use radiant::progress::Silent;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// View3D's point: CPU seconds and its default matrix's errors.
const VIEW3D: (f64, f64, f64) = (5.19, 1.3e-4, 2.2e-4);

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder with geometry2_n4.obj and the View3D .npy matrices (default:
    /// the repository's data/reference/viewfactors).
    #[arg(long)]
    pub reference: Option<PathBuf>,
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
    seconds: f64,
    mean_row_l1: f64,
    max_entry: f64,
    meets_view3d_accuracy: bool,
}

/// The repository's copy of the View3D reference (data/reference/viewfactors).
fn find_reference() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/viewfactors");
    dir.join("geometry2_n4.obj").is_file().then_some(dir)
}

fn configurations(quick: bool) -> Vec<(Method, u32, u32, u32, u32)> {
    // (method, R, mesh subdivision, emitter subdivision, samples)
    let mut c = Vec::new();
    let resolutions: &[u32] = if quick { &[100, 300] } else { &[50, 100, 200, 400, 800] };
    for &r in resolutions {
        c.push((Method::Hemicube, r, 1, 1, 0));
    }
    for &r in if quick { &[200][..] } else { &[100, 200][..] } {
        c.push((Method::Hemicube, r, 2, 1, 0));
    }
    for &(r, e) in if quick {
        &[(100, 1), (200, 2)][..]
    } else {
        &[(100, 1), (200, 1), (100, 2), (200, 2), (300, 2), (300, 3)][..]
    } {
        c.push((Method::Hybrid, r, 1, e, 0));
    }
    for &k in if quick { &[2, 4][..] } else { &[1, 2, 3, 4][..] } {
        c.push((Method::Exact, 0, 1, k, 0));
    }
    for &n in if quick { &[10_000][..] } else { &[10_000, 100_000][..] } {
        c.push((Method::Raycast, 0, 1, 1, n));
    }
    c
}

fn load(reference: &Path) -> Result<(Mesh, Vec<f64>)> {
    let obj = reference.join("geometry2_n4.obj");
    let mesh = crate::viewfactors::load_mesh(Some(&obj), None, SurfacesArg::Faces)?;
    let npy = reference.join("geometry2_n4.view3d_tight.npy");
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
    let (mesh, reference) = load(&dir)?;
    let mut points = Vec::new();
    for (method, resolution, subdivide, emitter_subdivide, samples) in configurations(args.quick) {
        let patches = mesh.subdivided(Subdivision { factor: subdivide, max_area: None });
        let options = MethodOptions {
            method,
            hemicube: HemicubeOptions { resolution: resolution.max(2), ..HemicubeOptions::default() },
            emitter_subdivision: emitter_subdivide,
            samples: samples.max(1),
            seed: 1,
        };
        let (matrix, seconds) = timed(args.bench_threads, || -> Result<_> {
            let engine = AnyEngine::new(&patches, &options)?;
            Ok(engine.surface_matrix(&Silent)?)
        })?;
        let matrix = matrix?;
        let values: Vec<f64> = matrix.rows().flatten().copied().collect();
        let MatrixError { mean_row_l1, max_entry, .. } = matrix_error(&values, &reference, matrix.areas());
        let point = Point {
            method,
            resolution,
            subdivide,
            emitter_subdivide,
            samples,
            seconds,
            mean_row_l1,
            max_entry,
            meets_view3d_accuracy: mean_row_l1 <= VIEW3D.1 && max_entry <= VIEW3D.2,
        };
        if !common.quiet {
            eprintln!(
                "{:?} R={} sub={} emitter={} samples={}: {:.3} s, mean row L1 {:.2e}, max {:.2e}",
                method, resolution, subdivide, emitter_subdivide, samples, seconds, mean_row_l1, max_entry
            );
        }
        points.push(point);
    }
    if common.json {
        println!("{}", serde_json::to_string(&points)?);
        return Ok(());
    }
    println!(
        "| method | R | subdivide | emitter subdivide | samples | time (s, {} thread) | mean row L1 | max entry | meets View3D |",
        args.bench_threads
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| View3D 4.0 defaults | | | | | {:.2} (CPU) | {:.1e} | {:.1e} | (reference point) |",
        VIEW3D.0, VIEW3D.1, VIEW3D.2
    );
    for p in &points {
        println!(
            "| {:?} | {} | {} | {} | {} | {:.3} | {:.2e} | {:.2e} | {} |",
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
    Ok(())
}
