//! The exact engine's accuracy and time on one thread against a reference
//! matrix (View3D's tight run, data/reference/viewfactors), for
//! docs/BENCHMARKS.md section 2:
//!
//! `cargo run --release --example exact_accuracy -- MESH.obj REF.npy SPEC...`
//!
//! SPEC is `a:TOL:ORDER` (adaptive hidden part to relative tolerance TOL,
//! Gauss order ORDER per cell; the default is `a:1e-3:3`) or
//! `f:K:ORDER` (the fixed K x K composite rule, the slow twin). With
//! `SAVE=DIR` each matrix is written to DIR as .npy.
use radiant::formfactor::exact::{ExactEngine, ExactOptions, HiddenRule};
use radiant::formfactor::{matrix_error, surface_matrix};
use radiant::progress::Silent;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mesh = radiant::scene::load_obj(&a[1], radiant::scene::SurfaceMode::Faces).unwrap();
    let (_, reference) = radiant::io::read_npy_f64(std::path::Path::new(&a[2])).unwrap();
    for spec in &a[3..] {
        let parts: Vec<&str> = spec.split(':').collect();
        let hidden = match parts[0] {
            "a" => HiddenRule::Adaptive {
                tolerance: parts[1].parse().unwrap(),
                order: parts[2].parse().unwrap(),
            },
            _ => HiddenRule::Fixed { cells: parts[1].parse().unwrap(), order: parts[2].parse().unwrap() },
        };
        let engine = ExactEngine::new(&mesh, ExactOptions { hidden, ..ExactOptions::default() });
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let t = Instant::now();
        let m = pool.install(|| surface_matrix(&engine, &Silent)).unwrap();
        let s = t.elapsed().as_secs_f64();
        let e = matrix_error(m.values(), &reference, m.areas());
        let closure = m.rows().map(|r| (1.0 - r.iter().sum::<f64>()).abs()).fold(0.0, f64::max);
        if let Ok(dir) = std::env::var("SAVE") {
            let path = std::path::PathBuf::from(dir).join(format!("{}.npy", spec.replace(':', "_")));
            radiant::io::write_matrix(
                &path,
                m.names(),
                m.values(),
                radiant::io::MatrixOptions { sparse_threshold: 0.0 },
            )
            .unwrap();
        }
        let est = m.row_errors().iter().zip(m.areas()).map(|(e, a)| e * a).sum::<f64>()
            / m.areas().iter().sum::<f64>();
        println!(
            "{spec}: {s:.3} s  mean row L1 {:.3e}  max {:.3e}  closure {:.2e}  estimated mean row L1 {est:.3e}",
            e.mean_row_l1, e.max_entry, closure
        );
    }
}
