//! The hemi-cube paper's Table 1 (Rushmeier, Baum & Hall 1991): form-factor time for
//! geometries 1 and 2 at two hemi-cube resolutions, per acceleration;
//! with `--engine gpu` also the paper's HW columns (HW, HW+SC, HW+SC+PC)
//! and the batched GPU mode, drawn with wgpu on the first adapter.

use super::timed;
use crate::Common;
use anyhow::Result;
use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
use radiant::formfactor::{FormFactorEngine, SurfaceMatrix, surface_matrix};
use radiant::progress::Silent;
use radiant_gpu::{GpuMode, GpuOptions, PhaseTimes};
use serde::Serialize;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Hemi-cube resolutions R.
    #[arg(long, value_delimiter = ',', default_values_t = [50, 300])]
    pub resolutions: Vec<u32>,
    /// Built-in geometries.
    #[arg(long, value_delimiter = ',', default_values_t = ["geometry1".to_string(), "geometry2".to_string()])]
    pub geometries: Vec<String>,
    /// Skip the all-threads column.
    #[arg(long)]
    pub single_only: bool,
    /// Timed runs per cell; the fastest is reported (this machine is shared
    /// and noisy).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// `cpu`: the software variants; `gpu`: those and the GPU ones.
    #[arg(long, value_enum, default_value_t = EngineArg::Cpu)]
    pub engine: EngineArg,
}

/// Which engines the table covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineArg {
    Cpu,
    Gpu,
}

/// The GPU columns: the paper's HW variants and the batched mode.
const GPU_VARIANTS: [(&str, GpuMode); 4] = [
    ("HW", GpuMode::Hw),
    ("HW+SC", GpuMode::HwSpatial),
    ("HW+SC+PC", GpuMode::HwSpatialPixel),
    ("GPU batched", GpuMode::Batched),
];

/// One variant of the table: a label and the engine options.
struct Variant {
    label: &'static str,
    coherence: Coherence,
    face_culling: bool,
}

const VARIANTS: [Variant; 6] = [
    Variant { label: "SW (none)", coherence: Coherence::None, face_culling: false },
    Variant { label: "SC", coherence: Coherence::Spatial, face_culling: false },
    Variant { label: "SC+FC", coherence: Coherence::Spatial, face_culling: true },
    Variant { label: "PC", coherence: Coherence::Pixel, face_culling: false },
    Variant { label: "SC+PC", coherence: Coherence::Both, face_culling: false },
    Variant { label: "SC+PC+FC", coherence: Coherence::Both, face_culling: true },
];

/// The paper's seconds on an SGI Personal Iris (Rushmeier, Baum & Hall 1991, Table 1):
/// (geometry, R, [SW, HW, HWSC, HWSCPC]).
const PAPER: [(&str, u32, [f64; 4]); 4] = [
    ("geometry1", 50, [118.0, 72.0, 60.0, 54.0]),
    ("geometry1", 300, [1353.0, 387.0, 380.0, 201.0]),
    ("geometry2", 50, [66.0, 42.0, 35.0, 32.0]),
    ("geometry2", 300, [855.0, 282.0, 276.0, 141.0]),
];

#[derive(Serialize)]
struct Row {
    geometry: String,
    resolution: u32,
    variant: &'static str,
    seconds_1_thread: f64,
    speedup: f64,
    seconds_all_threads: Option<f64>,
    threads: usize,
    /// max |F(variant) - F(none)| over the surface matrix.
    max_difference_to_none: f64,
    /// The adapter a GPU variant drew with: "name (backend, type)".
    device: Option<String>,
    /// A GPU variant's time per phase, as fractions of the phases' sum
    /// (1-thread runs).
    phases: Option<PhaseShares>,
}

/// Shares of a GPU variant's time (see `radiant_gpu::PhaseTimes`).
#[derive(Serialize)]
struct PhaseShares {
    prepare: f64,
    gpu: f64,
    readback: f64,
    sum: f64,
}

impl From<PhaseTimes> for PhaseShares {
    fn from(t: PhaseTimes) -> PhaseShares {
        let total = t.total().max(f64::MIN_POSITIVE);
        PhaseShares {
            prepare: t.prepare / total,
            gpu: t.gpu / total,
            readback: t.readback / total,
            sum: t.sum / total,
        }
    }
}

/// One variant's measurement before it is compared with the baseline.
struct Measured {
    label: &'static str,
    values: Vec<f64>,
    seconds: f64,
    all: Option<f64>,
    device: Option<String>,
    phases: Option<PhaseShares>,
}

/// The result and the shortest time of `repeat` runs on `threads` threads.
fn fastest<T: Send>(repeat: usize, threads: usize, f: impl Fn() -> T + Send + Sync) -> Result<(T, f64)> {
    let (mut value, mut best) = timed(threads, &f)?;
    for _ in 1..repeat.max(1) {
        let (v, s) = timed(threads, &f)?;
        if s < best {
            (value, best) = (v, s);
        }
    }
    Ok((value, best))
}

/// The matrix, its time on 1 thread and (unless `single_only`) on all.
fn measure<E: FormFactorEngine>(
    engine: &E,
    args: &Args,
    threads: usize,
) -> Result<(Vec<f64>, f64, Option<f64>)> {
    let (matrix, seconds) = fastest(args.repeat, 1, || surface_matrix(engine, &Silent))?;
    let matrix: SurfaceMatrix = matrix?;
    let all = if args.single_only {
        None
    } else {
        Some(fastest(args.repeat, threads, || surface_matrix(engine, &Silent))?.1)
    };
    Ok((matrix.values().to_vec(), seconds, all))
}

/// The software variants on one geometry and resolution.
fn cpu_variants(
    mesh: &radiant::geom::Mesh,
    resolution: u32,
    args: &Args,
    threads: usize,
) -> Result<Vec<Measured>> {
    VARIANTS
        .iter()
        .map(|v| {
            let options = HemicubeOptions {
                resolution,
                coherence: v.coherence,
                grid_cells: None,
                face_culling: v.face_culling,
            };
            let engine = HemicubeEngine::new(mesh, options).map_err(crate::failure::bad_input)?;
            let (values, seconds, all) = measure(&engine, args, threads)?;
            Ok(Measured { label: v.label, values, seconds, all, device: None, phases: None })
        })
        .collect()
}

/// The GPU variants; phase shares from the 1-thread runs.
fn gpu_variants(
    mesh: &radiant::geom::Mesh,
    resolution: u32,
    args: &Args,
    threads: usize,
) -> Result<Vec<Measured>> {
    GPU_VARIANTS
        .iter()
        .map(|&(label, mode)| {
            let engine = crate::engines::gpu_engine(mesh, GpuOptions { resolution, mode, batch: None })?;
            let (matrix, seconds) = fastest(args.repeat, 1, || {
                engine.reset_phase_times();
                surface_matrix(&engine, &Silent)
            })?;
            let phases = engine.phase_times();
            let all = if args.single_only {
                None
            } else {
                Some(fastest(args.repeat, threads, || surface_matrix(&engine, &Silent))?.1)
            };
            let device = Some(engine.context().describe());
            let values = matrix?.values().to_vec();
            Ok(Measured { label, values, seconds, all, device, phases: Some(phases.into()) })
        })
        .collect()
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    let threads = rayon::current_num_threads();
    let mut rows = Vec::new();
    for name in &args.geometries {
        let mesh = radiant::scene::builtin_mesh(name, radiant::scene::SurfaceMode::Groups)
            .map_err(crate::failure::bad_input)?;
        for &resolution in &args.resolutions {
            let mut measured = cpu_variants(&mesh, resolution, &args, threads)?;
            if args.engine == EngineArg::Gpu {
                measured.extend(gpu_variants(&mesh, resolution, &args, threads)?);
            }
            let (base_seconds, base_values) = (measured[0].seconds, measured[0].values.clone());
            for m in measured {
                let difference =
                    m.values.iter().zip(&base_values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                let row = Row {
                    geometry: name.clone(),
                    resolution,
                    variant: m.label,
                    seconds_1_thread: m.seconds,
                    speedup: base_seconds / m.seconds,
                    seconds_all_threads: m.all,
                    threads,
                    max_difference_to_none: difference,
                    device: m.device,
                    phases: m.phases,
                };
                if !common.quiet {
                    eprintln!(
                        "{:<10} R={:<4} {:<11} {:>8.3} s  x{:<6.2} all threads: {}",
                        row.geometry,
                        row.resolution,
                        row.variant,
                        row.seconds_1_thread,
                        row.speedup,
                        row.seconds_all_threads.map_or("-".into(), |s| format!("{s:.3} s"))
                    );
                }
                rows.push(row);
            }
        }
    }
    if common.json {
        println!("{}", serde_json::to_string(&rows)?);
    } else {
        print_markdown(&rows, threads);
    }
    Ok(())
}

fn print_markdown(rows: &[Row], threads: usize) {
    println!(
        "| geometry | R | variant | 1 thread (s) | speedup vs SW | {threads} threads (s) | max |ΔF| vs SW | paper (s, SGI Iris) | GPU phases: prepare/gpu/readback/sum |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let paper = PAPER
            .iter()
            .find(|(g, res, _)| *g == r.geometry && *res == r.resolution)
            .map(|(_, _, t)| match r.variant {
                "SW (none)" => format!("SW {}", t[0]),
                "SC+PC" => format!("HWSCPC {} (HW {}, HWSC {})", t[3], t[1], t[2]),
                "HW" => format!("HW {}", t[1]),
                "HW+SC" => format!("HWSC {}", t[2]),
                "HW+SC+PC" => format!("HWSCPC {}", t[3]),
                _ => String::new(),
            })
            .unwrap_or_default();
        let phases = r.phases.as_ref().map_or(String::new(), |p| {
            format!(
                "{:.0}/{:.0}/{:.0}/{:.0} %",
                100.0 * p.prepare,
                100.0 * p.gpu,
                100.0 * p.readback,
                100.0 * p.sum
            )
        });
        println!(
            "| {} | {} | {} | {:.3} | {:.2} | {} | {:.1e} | {} | {} |",
            r.geometry,
            r.resolution,
            r.variant,
            r.seconds_1_thread,
            r.speedup,
            r.seconds_all_threads.map_or("-".into(), |s| format!("{s:.3}")),
            r.max_difference_to_none,
            paper,
            phases
        );
    }
    let mut devices: Vec<&str> = rows.iter().filter_map(|r| r.device.as_deref()).collect();
    devices.dedup();
    for device in devices {
        println!("\nGPU variants drawn on: {device}");
    }
}
