//! Time and peak memory of the view-factor matrix against the number of
//! patches (geometry 1 subdivided), with the fitted exponent of time vs N.

use super::{peak_memory_mib, timed};
use crate::Common;
use crate::engines::{AnyEngine, Method, MethodOptions};
use anyhow::Result;
use radiant::formfactor::hemicube::HemicubeOptions;
use radiant::geom::{Mesh, Subdivision};
use radiant::progress::Silent;
use serde::Serialize;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Target patch counts.
    #[arg(long, value_delimiter = ',', default_values_t = [1000, 4000, 16000, 64000])]
    pub sizes: Vec<usize>,
    /// Hemi-cube resolution.
    #[arg(long, default_value_t = 100)]
    pub resolution: u32,
    #[arg(long, value_enum, default_value_t = Method::Hemicube)]
    pub method: Method,
}

#[derive(Serialize)]
struct Point {
    patches: usize,
    seconds: f64,
    peak_mib: Option<f64>,
}

/// The subdivision of `mesh` whose patch count is closest to `target`
/// (by bisection on the maximum patch area).
pub(super) fn subdivide_to(mesh: &Mesh, target: usize) -> Mesh {
    let total: f64 = mesh.surfaces().iter().map(|s| s.area).sum();
    let (mut lo, mut hi) = (total / (target as f64 * 64.0), total);
    let mut best = mesh.clone();
    for _ in 0..40 {
        let mid = (lo * hi).sqrt();
        let m = mesh.subdivided(Subdivision { factor: 1, max_area: Some(mid) });
        if m.patches().len() > target {
            lo = mid
        } else {
            hi = mid
        }
        if m.patches().len().abs_diff(target) < best.patches().len().abs_diff(target) {
            best = m;
        }
    }
    best
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    let mesh = radiant::scene::builtin_mesh("geometry1", radiant::scene::SurfaceMode::Groups)
        .map_err(crate::failure::bad_input)?;
    let threads = rayon::current_num_threads();
    let mut points = Vec::new();
    let mut sizes = args.sizes.clone();
    sizes.sort_unstable();
    for target in sizes {
        let patches = subdivide_to(&mesh, target);
        let options = MethodOptions {
            method: args.method,
            hemicube: HemicubeOptions { resolution: args.resolution, ..HemicubeOptions::default() },
            emitter_subdivision: 1,
            samples: 1000,
            seed: 1,
            tolerance: radiant::formfactor::exact::DEFAULT_TOLERANCE,
        };
        let (matrix, seconds) = timed(threads, || -> Result<_> {
            let engine = AnyEngine::new(&patches, &options)?;
            Ok(engine.surface_matrix(&Silent)?)
        })?;
        matrix?;
        let point = Point { patches: patches.patches().len(), seconds, peak_mib: peak_memory_mib() };
        if !common.quiet {
            eprintln!(
                "N = {}: {:.2} s, peak {:.0} MiB",
                point.patches,
                point.seconds,
                point.peak_mib.unwrap_or(f64::NAN)
            );
        }
        points.push(point);
    }
    let exponent = fitted_exponent(&points);
    if common.json {
        println!("{}", serde_json::json!({ "threads": threads, "points": points, "exponent": exponent }));
        return Ok(());
    }
    println!("| patches N | time (s, {threads} threads) | peak memory (MiB) |");
    println!("|---|---|---|");
    for p in &points {
        println!("| {} | {:.2} | {:.0} |", p.patches, p.seconds, p.peak_mib.unwrap_or(f64::NAN));
    }
    println!("\nfitted exponent of time vs N: {exponent:.2}");
    Ok(())
}

/// Least-squares slope of log t against log N.
fn fitted_exponent(points: &[Point]) -> f64 {
    let xy: Vec<(f64, f64)> = points.iter().map(|p| ((p.patches as f64).ln(), p.seconds.ln())).collect();
    let n = xy.len() as f64;
    let (mx, my) = (xy.iter().map(|p| p.0).sum::<f64>() / n, xy.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}
