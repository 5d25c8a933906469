//! Timing of every variant on test geometry 1 (Rushmeier et al. 1991,
//! Table 1), single thread: `cargo test -p radiant --release
//! hemicube_timing -- --ignored --nocapture`. Without SB the faces are
//! depth buffers (O(pixels) per face); with SB span lists (O(spans)), so
//! SB's advantage grows with the resolution.

use super::tests::geometry1;
use super::*;
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use std::time::Instant;

/// Milliseconds per row over all rows of `mesh`, best of `repeats` passes.
fn ms_per_row(engine: &HemicubeEngine, coverage: bool, repeats: usize) -> f64 {
    let n = engine.mesh().patches().len();
    let mut ws = engine.workspace();
    let (mut visible, mut unoccluded) = (FormFactorRow::new(n), FormFactorRow::new(n));
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let start = Instant::now();
        for i in 0..n {
            if coverage {
                engine.row_with_coverage(i, &mut ws, &mut visible, &mut unoccluded);
            } else {
                engine.row(i, &mut ws, &mut visible);
            }
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e3 / n as f64);
    }
    best
}

#[test]
#[ignore = "timing; run in release with --nocapture"]
fn hemicube_timing() {
    let mesh = geometry1();
    for resolution in [50, 150, 300, 600] {
        let repeats = match resolution {
            ..=100 => 10,
            101..=300 => 3,
            _ => 1,
        };
        let mut sw = 0.0;
        for coherence in Coherence::all() {
            let options = HemicubeOptions { resolution, coherence, grid_cells: None };
            let engine = HemicubeEngine::new(&mesh, options).unwrap();
            let ms = ms_per_row(&engine, false, repeats);
            let with_coverage = ms_per_row(&engine, true, repeats);
            if coherence == Coherence::SW {
                sw = ms;
            }
            println!(
                "R={resolution:4} {coherence:<12} grid {:?}: {ms:.4} ms/row ({:.2}x SW), with coverage {with_coverage:.4}",
                engine.grid_cells(),
                sw / ms
            );
        }
    }
}
