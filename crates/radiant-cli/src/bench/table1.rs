//! The hemi-cube paper's Table 1 (Rushmeier, Baum & Hall 1991): form-factor
//! time for geometries 1 and 2 at two hemi-cube resolutions, per variant.
//! The software variants are the paper's SW, SC, PC and SC+PC, then
//! radiant's extensions (FC, SB) in rows of their own; each row gives its
//! speedup over SW and its incremental speedup over the variant without
//! its last switch (SC over SW, PC over SC, ...), beside the paper's
//! seconds and incremental speedups. With `--engine gpu` also the paper's
//! HW columns (HW, HW+SC, HW+SC+PC) and the batched GPU mode, drawn with
//! wgpu on the first adapter.
//!
//! Timing: the variants of one geometry and resolution are run in turn,
//! `--repeat` rounds, and each keeps its fastest run, so that every ratio
//! compares runs interleaved in time on the same (shared) machine. The
//! software variants are timed in CPU seconds of their one thread, as the
//! paper's table is (steady on a loaded machine, where the wall clock also
//! counts waits for a core; the wall time is kept in the JSON); the GPU
//! variants in wall seconds (the device's work is not the host thread's).

use super::{timed, timed_one_thread};
use crate::Common;
use anyhow::Result;
use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
use radiant::formfactor::{FormFactorEngine, SurfaceMatrix, surface_matrix};
use radiant::progress::Silent;
use radiant_gpu::{GpuMode, GpuOptions, PhaseTimes};
use serde::Serialize;

/// The variants timed by default: the paper's four, then the extensions
/// alone and on top of the paper's variants (every row's base included).
const DEFAULT_VARIANTS: [&str; 11] =
    ["sw", "sc", "pc", "sc+pc", "fc", "sc+fc", "sc+pc+fc", "sb", "pc+sb", "sc+pc+sb", "sc+pc+fc+sb"];

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Hemi-cube resolutions R.
    #[arg(long, value_delimiter = ',', default_values_t = [50, 300])]
    pub resolutions: Vec<u32>,
    /// Built-in geometries.
    #[arg(long, value_delimiter = ',', default_values_t = ["geometry1".to_string(), "geometry2".to_string()])]
    pub geometries: Vec<String>,
    /// Software variants (`--coherence` values), comma-separated; `sw` is
    /// always timed first (the baseline). Default: the paper's four and
    /// the extensions FC and SB alone and combined.
    #[arg(long, value_delimiter = ',', default_values = DEFAULT_VARIANTS)]
    pub variants: Vec<Coherence>,
    /// Skip the all-threads column.
    #[arg(long)]
    pub single_only: bool,
    /// Timed rounds; each variant reports its fastest (this machine is
    /// shared and noisy).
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

/// The paper's seconds on an SGI Personal Iris (its Table 1):
/// (geometry, R, [SW, HW, HWSC, HWSCPC]).
const PAPER: [(&str, u32, [f64; 4]); 4] = [
    ("geometry1", 50, [118.0, 72.0, 60.0, 54.0]),
    ("geometry1", 300, [1353.0, 387.0, 380.0, 201.0]),
    ("geometry2", 50, [66.0, 42.0, 35.0, 32.0]),
    ("geometry2", 300, [855.0, 282.0, 276.0, 141.0]),
];

/// The paper's times for one geometry and resolution.
fn paper(geometry: &str, resolution: u32) -> Option<[f64; 4]> {
    PAPER.iter().find(|(g, r, _)| *g == geometry && *r == resolution).map(|(_, _, t)| *t)
}

#[derive(Serialize)]
struct Row {
    geometry: String,
    resolution: u32,
    variant: String,
    /// "paper" (SW, SC, PC, SC+PC), "extension" (with FC or SB) or "gpu".
    kind: &'static str,
    /// One thread: CPU seconds of the thread (software variants; wall
    /// seconds where unreadable) or wall seconds (GPU variants), see `clock`.
    seconds_1_thread: f64,
    clock: &'static str,
    wall_seconds_1_thread: f64,
    /// Time of SW / time of this variant.
    speedup: f64,
    /// The variant without its last switch (order sc, pc, fc, sb), and
    /// its time / this variant's time.
    base: Option<String>,
    incremental_speedup: Option<f64>,
    /// The paper's column for this variant and its seconds.
    paper_column: Option<&'static str>,
    paper_seconds: Option<f64>,
    /// The paper's incremental speedup of the same acceleration: HW/HWSC
    /// for SC, HWSC/HWSCPC for PC.
    paper_incremental: Option<f64>,
    seconds_all_threads: Option<f64>,
    threads: usize,
    /// max |F(variant) - F(SW)| over the surface matrix.
    max_difference_to_sw: f64,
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

/// One variant's measurement before it is compared with the others.
struct Measured {
    label: String,
    kind: &'static str,
    values: Vec<f64>,
    seconds: f64,
    clock: &'static str,
    wall: f64,
    all: Option<f64>,
    device: Option<String>,
    phases: Option<PhaseShares>,
}

/// The variant without its last switch in the order sc, pc, fc, sb.
fn base_of(c: Coherence) -> Option<Coherence> {
    let mut base = c;
    let switch = [&mut base.span_buffer, &mut base.face_culling, &mut base.pixel, &mut base.spatial]
        .into_iter()
        .find(|s| **s)?;
    *switch = false;
    Some(base)
}

/// The paper's column for a software variant, and its incremental speedup
/// for the variant's last acceleration (HW/HWSC for SC, HWSC/HWSCPC for
/// PC on top of SC). PC alone has no column in the paper.
fn paper_of(c: Coherence, t: [f64; 4]) -> (Option<&'static str>, Option<f64>, Option<f64>) {
    match c {
        Coherence::SW => (Some("SW"), Some(t[0]), None),
        Coherence::SC => (Some("HWSC"), Some(t[2]), Some(t[1] / t[2])),
        Coherence::SC_PC => (Some("HWSCPC"), Some(t[3]), Some(t[2] / t[3])),
        _ => (None, None, None),
    }
}

/// The software variants, SW first, interleaved `repeat` rounds (each
/// keeps its fastest 1-thread run); then the all-threads times.
fn cpu_variants(
    mesh: &radiant::geom::Mesh,
    resolution: u32,
    args: &Args,
    threads: usize,
) -> Result<Vec<Measured>> {
    let mut variants = vec![Coherence::SW];
    variants.extend(args.variants.iter().copied().filter(|&c| c != Coherence::SW));
    let engines: Vec<HemicubeEngine> = variants
        .iter()
        .map(|&coherence| {
            HemicubeEngine::new(mesh, HemicubeOptions { resolution, coherence, grid_cells: None })
                .map_err(crate::failure::bad_input)
        })
        .collect::<Result<_>>()?;
    // Per variant: the matrix, and the (CPU or wall, wall) seconds of its fastest run.
    let mut best: Vec<Option<(SurfaceMatrix, f64, f64)>> = engines.iter().map(|_| None).collect();
    let mut clock = "cpu";
    for _ in 0..args.repeat.max(1) {
        for (engine, best) in engines.iter().zip(&mut best) {
            let (matrix, wall, cpu) = timed_one_thread(|| surface_matrix(engine, &Silent))?;
            clock = if cpu.is_some() { clock } else { "wall" };
            let seconds = cpu.unwrap_or(wall);
            if best.as_ref().is_none_or(|(_, s, _)| seconds < *s) {
                *best = Some((matrix?, seconds, wall));
            }
        }
    }
    let mut measured = Vec::new();
    for ((engine, best), coherence) in engines.iter().zip(best).zip(variants) {
        let Some((matrix, seconds, wall)) = best else { continue };
        let all = if args.single_only { None } else { Some(fastest(args.repeat, threads, engine)?) };
        measured.push(Measured {
            label: coherence.to_string(),
            kind: if coherence.has_extension() { "extension" } else { "paper" },
            values: matrix.values().to_vec(),
            seconds,
            clock,
            wall,
            all,
            device: None,
            phases: None,
        });
    }
    Ok(measured)
}

/// The shortest time of the surface matrix in `repeat` runs on `threads`.
fn fastest<E: FormFactorEngine>(repeat: usize, threads: usize, engine: &E) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..repeat.max(1) {
        best = best.min(timed(threads, || surface_matrix(engine, &Silent))?.1);
    }
    Ok(best)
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
            let (mut matrix, mut seconds) = (None, f64::INFINITY);
            engine.reset_phase_times();
            for _ in 0..args.repeat.max(1) {
                let (m, s) = timed(1, || surface_matrix(&engine, &Silent))?;
                if s < seconds {
                    (matrix, seconds) = (Some(m?), s);
                }
            }
            let phases = engine.phase_times();
            let all = if args.single_only { None } else { Some(fastest(args.repeat, threads, &engine)?) };
            let device = Some(engine.context().describe());
            let values = matrix.map(|m| m.values().to_vec()).unwrap_or_default();
            Ok(Measured {
                label: label.to_string(),
                kind: "gpu",
                values,
                seconds,
                clock: "wall",
                wall: seconds,
                all,
                device,
                phases: Some(phases.into()),
            })
        })
        .collect()
}

/// The table's rows for one geometry and resolution (SW first).
fn rows_of(geometry: &str, resolution: u32, measured: Vec<Measured>, threads: usize) -> Vec<Row> {
    let (sw_seconds, sw_values) = (measured[0].seconds, measured[0].values.clone());
    let times: Vec<(String, f64)> = measured.iter().map(|m| (m.label.clone(), m.seconds)).collect();
    let time_of = |label: &str| times.iter().find(|(l, _)| l == label).map(|(_, s)| *s);
    let paper_times = paper(geometry, resolution);
    measured
        .into_iter()
        .map(|m| {
            let coherence = (m.kind != "gpu").then(|| m.label.parse::<Coherence>().ok()).flatten();
            let base = match coherence {
                Some(c) => base_of(c).map(|b| b.to_string()),
                None => gpu_base(&m.label).map(str::to_string),
            };
            let incremental = base.as_deref().and_then(time_of).map(|b| b / m.seconds);
            let (paper_column, paper_seconds, paper_incremental) = match (coherence, paper_times) {
                (Some(c), Some(t)) => paper_of(c, t),
                (None, Some(t)) => gpu_paper_column(&m.label, t),
                _ => (None, None, None),
            };
            let difference = m.values.iter().zip(&sw_values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            Row {
                geometry: geometry.to_string(),
                resolution,
                variant: m.label,
                kind: m.kind,
                seconds_1_thread: m.seconds,
                clock: m.clock,
                wall_seconds_1_thread: m.wall,
                speedup: sw_seconds / m.seconds,
                base,
                incremental_speedup: incremental,
                paper_column,
                paper_seconds,
                paper_incremental,
                seconds_all_threads: m.all,
                threads,
                max_difference_to_sw: difference,
                device: m.device,
                phases: m.phases,
            }
        })
        .collect()
}

/// The GPU variant without its last acceleration.
fn gpu_base(label: &str) -> Option<&'static str> {
    match label {
        "HW+SC" => Some("HW"),
        "HW+SC+PC" => Some("HW+SC"),
        _ => None,
    }
}

/// The paper's column for a GPU variant (its HW columns).
fn gpu_paper_column(label: &str, t: [f64; 4]) -> (Option<&'static str>, Option<f64>, Option<f64>) {
    match label {
        "HW" => (Some("HW"), Some(t[1]), None),
        "HW+SC" => (Some("HWSC"), Some(t[2]), Some(t[1] / t[2])),
        "HW+SC+PC" => (Some("HWSCPC"), Some(t[3]), Some(t[2] / t[3])),
        _ => (None, None, None),
    }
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
            for row in rows_of(name, resolution, measured, threads) {
                if !common.quiet {
                    eprintln!(
                        "{:<10} R={:<4} {:<12} {:>8.3} s  x{:<6.2} incremental {}",
                        row.geometry,
                        row.resolution,
                        row.variant,
                        row.seconds_1_thread,
                        row.speedup,
                        row.incremental_speedup.map_or("-".into(), |s| format!("x{s:.2}"))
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
        "| geometry | R | variant | kind | 1 thread (CPU s; GPU: wall s) | x SW | incremental | paper (s, SGI Iris) | paper incremental | {threads} threads (s) | max abs dF vs SW | GPU phases: prepare/gpu/readback/sum |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let or_blank = |v: Option<String>| v.unwrap_or_default();
    for r in rows {
        let phases = r.phases.as_ref().map_or(String::new(), |p| {
            let pct = |x: f64| format!("{:.0}", 100.0 * x);
            format!("{}/{}/{}/{} %", pct(p.prepare), pct(p.gpu), pct(p.readback), pct(p.sum))
        });
        let incremental = r.base.as_ref().zip(r.incremental_speedup).map(|(b, s)| format!("{s:.2} over {b}"));
        let paper = r.paper_column.zip(r.paper_seconds).map(|(c, s)| format!("{c} {s}"));
        println!(
            "| {} | {} | {} | {} | {:.3} | {:.2} | {} | {} | {} | {} | {:.1e} | {} |",
            r.geometry,
            r.resolution,
            r.variant,
            r.kind,
            r.seconds_1_thread,
            r.speedup,
            or_blank(incremental),
            or_blank(paper),
            or_blank(r.paper_incremental.map(|s| format!("{s:.2}"))),
            r.seconds_all_threads.map_or("-".into(), |s| format!("{s:.3}")),
            r.max_difference_to_sw,
            phases
        );
    }
    print_best(rows);
    let mut devices: Vec<&str> = rows.iter().filter_map(|r| r.device.as_deref()).collect();
    devices.dedup();
    for device in devices {
        println!("\nGPU variants drawn on: {device}");
    }
}

/// Per geometry and resolution: the best software variant's speedup over
/// SW against the paper's best (HWSCPC over SW).
fn print_best(rows: &[Row]) {
    println!();
    let mut keys: Vec<(&str, u32)> = rows.iter().map(|r| (r.geometry.as_str(), r.resolution)).collect();
    keys.dedup();
    for (geometry, resolution) in keys {
        let software =
            rows.iter().filter(|r| r.geometry == geometry && r.resolution == resolution && r.kind != "gpu");
        let Some(best) = software.max_by(|a, b| a.speedup.total_cmp(&b.speedup)) else { continue };
        let paper = paper(geometry, resolution).map_or(String::new(), |t| {
            let ratio = t[0] / t[3];
            let verdict = if best.speedup > ratio { "beats" } else { "does not beat" };
            format!(": {verdict} the paper's HWSCPC {ratio:.1}x over SW")
        });
        println!(
            "- {geometry} R = {resolution}: best software variant {} at {:.2}x over SW{paper}",
            best.variant, best.speedup
        );
    }
}
