//! `radiant viewfactors`: the view-factor matrix of a mesh.

use crate::Common;
use crate::engines::{self, AnyEngine, EngineFlags, FlagNames, Method};
use crate::failure::{InputContext, Stopped, bad_input, bad_input_msg};
use crate::progress::Bar;
use anyhow::{Context, Result};
use clap::ValueEnum;
use radiant::formfactor::hemicube::Coherence;
use radiant::formfactor::{self, MatrixStats, SurfaceMatrix};
use radiant::geom::{Mesh, NonPlanar, Subdivision};
use radiant::io::{MatrixFormat, MatrixOptions, plot};
use radiant::scene::{self, LoadOptions, SurfaceMode};
use std::path::PathBuf;
use std::time::Instant;

pub mod shard;
mod stream;

pub const EXAMPLES: &str = "Examples:
  radiant viewfactors --builtin geometry1
  radiant viewfactors enclosure.obj --subdivide 4 --output F.csv
  radiant viewfactors mesh.obj --surfaces faces --method hybrid --output F.npy
  radiant viewfactors big.obj --output F.npz --threshold 1e-6
  radiant viewfactors --builtin geometry2 --plot F.png          # picture of log10 F_ij
  radiant viewfactors --builtin geometry2 --method raycast --samples 100000 --json";

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SurfacesArg {
    /// Each OBJ group or object is a surface.
    Groups,
    /// Each face is a surface.
    Faces,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NonPlanarArg {
    /// Split into triangles and report them in a warning.
    Split,
    /// Refuse the mesh (exit code 2), naming the face.
    Error,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mesh file: OBJ, PLY, STL, glTF, Mitsuba serialized, or a scene
    /// (TOML, Mitsuba XML) whose surfaces are used; or use --builtin.
    pub mesh: Option<PathBuf>,
    /// A built-in geometry: geometry1, geometry2, cube, ...
    #[arg(long, conflicts_with = "mesh")]
    pub builtin: Option<String>,
    /// Form-factor method [default: auto: exact up to 2,000 patches, the
    /// hemi-cube beyond, with its accuracy checked on sampled rows].
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Exact method: each occluded pair's hidden part is refined until its
    /// estimated error is at most this fraction of its unoccluded factor
    /// [default: 1e-3, View3D's default accuracy on the hemi-cube paper's geometries].
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Hemi-cube resolution R: top face R x R pixels, side faces R x R/2 [default: 150].
    #[arg(long, short = 'r')]
    pub resolution: Option<u32>,
    /// Hemi-cube variant: sw, or any of sc, pc (the paper's spatial and
    /// pixel coherence), fc, sb (radiant's face culling and span buffer)
    /// joined by + (all give the same factors to rounding) [default:
    /// sc+pc+fc+sb].
    #[arg(long)]
    pub coherence: Option<Coherence>,
    /// Spatial grid cells per axis (default: chosen from the patch count).
    #[arg(long)]
    pub grid: Option<u32>,
    /// K: with --method hybrid, rows with partly occluded pairs re-estimate
    /// visibility from K x K sub-emitters (1 = never) [default: 2].
    #[arg(long)]
    pub emitter_subdivide: Option<u32>,
    #[arg(long, value_enum, default_value_t = SurfacesArg::Groups)]
    pub surfaces: SurfacesArg,
    /// Faces off their plane (beyond 1e-5 of their diameter, where the
    /// engines would no longer be exact for them): split into triangles of
    /// their own vertices and reported, or refused.
    #[arg(long, value_enum, default_value_t = NonPlanarArg::Split)]
    pub non_planar: NonPlanarArg,
    /// Splits every polygon into K x K patches.
    #[arg(long, default_value_t = 1)]
    pub subdivide: u32,
    /// Splits polygons further until no patch is larger than this area.
    #[arg(long)]
    pub max_area: Option<f64>,
    /// Rays per patch for --method raycast [default: 10000].
    #[arg(long)]
    pub samples: Option<u32>,
    /// Seed of the random streams (--method raycast) [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Rows computed again with the exact engine to state the accuracy of
    /// a fast method [default: 4 when auto chose one, else 0].
    #[arg(long)]
    pub check_rows: Option<usize>,
    /// Memory (GiB) a dense matrix may take [default: 80 % of the memory
    /// available now]; beyond it dense output is refused and .npz streamed.
    #[arg(long)]
    pub max_memory: Option<f64>,
    /// Output file: .csv, .npy, .txt (dense) or .npz (sparse CSR).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Writes a picture of the matrix (PNG): row i, column j coloured by
    /// log10 F_ij (viridis, from --plot-floor to the largest entry).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Smallest factor the --plot picture resolves; smaller ones are dark.
    #[arg(long, default_value_t = 1e-6)]
    pub plot_floor: f64,
    /// Entries below this are dropped from a .npz output.
    #[arg(long, default_value_t = 0.0)]
    pub threshold: f64,
    /// Enforces closure while keeping reciprocity (reported, never silent).
    #[arg(long)]
    pub repair: bool,
    /// Writes the (built-in or loaded) mesh as OBJ.
    #[arg(long)]
    pub write_mesh: Option<PathBuf>,
    #[command(flatten)]
    pub shard: crate::shard::ShardArgs,
    #[command(flatten)]
    pub common: Common,
}

fn validate(args: &Args) -> Result<()> {
    if args.mesh.is_none() && args.builtin.is_none() {
        return Err(bad_input_msg("give a mesh file or --builtin NAME (see --help)"));
    }
    if let Some(r) = args.resolution {
        radiant::formfactor::hemicube::validate_resolution(r).map_err(bad_input)?;
    }
    if let Some(m) = args.max_memory.filter(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(bad_input_msg(format!("--max-memory {m}: give a positive number of GiB")));
    }
    if args.subdivide == 0 || args.subdivide > 1000 {
        return Err(bad_input_msg(format!("--subdivide {}: give a number from 1 to 1000", args.subdivide)));
    }
    if let Some(a) = args.max_area.filter(|a| !(a.is_finite() && *a > 0.0)) {
        return Err(bad_input_msg(format!("--max-area {a}: give a positive area")));
    }
    if !(args.plot_floor.is_finite() && args.plot_floor > 0.0) {
        return Err(bad_input_msg(format!("--plot-floor {}: give a positive number", args.plot_floor)));
    }
    if let Some(path) =
        args.plot.as_ref().filter(|p| !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
    {
        return Err(bad_input_msg(format!("--plot {}: the picture is a PNG; name it .png", path.display())));
    }
    if !(args.threshold.is_finite() && args.threshold >= 0.0) {
        return Err(bad_input_msg(format!("--threshold {}: give a non-negative number", args.threshold)));
    }
    Ok(())
}

/// Loads the mesh the arguments name (any format [`scene::load_mesh`]
/// reads, or a built-in), printing the loader's warnings unless `quiet`.
pub fn load_mesh(
    mesh: Option<&PathBuf>,
    builtin: Option<&str>,
    surfaces: SurfacesArg,
    non_planar: NonPlanarArg,
    quiet: bool,
) -> Result<Mesh> {
    let mode = match surfaces {
        SurfacesArg::Groups => SurfaceMode::Groups,
        SurfacesArg::Faces => SurfaceMode::Faces,
    };
    let non_planar = match non_planar {
        NonPlanarArg::Split => NonPlanar::Split,
        NonPlanarArg::Error => NonPlanar::Refuse,
    };
    match (mesh, builtin) {
        (Some(path), _) => {
            let options = LoadOptions { non_planar, ..LoadOptions::default() };
            let loaded = scene::load_mesh(path, mode, &options).input()?;
            let note = "(--non-planar error refuses such faces)";
            let warnings: Vec<String> = loaded
                .warnings
                .into_iter()
                .map(|w| if w.contains("not planar") { format!("{w} {note}") } else { w })
                .collect();
            crate::scene_args::print_warnings(&warnings, quiet);
            Ok(loaded.mesh)
        }
        (None, Some(name)) => scene::builtin_mesh(name, mode).input(),
        (None, None) => Err(bad_input_msg("no mesh given")),
    }
}

impl Args {
    fn flags(&self) -> EngineFlags {
        EngineFlags {
            method: self.method,
            tolerance: self.tolerance,
            resolution: self.resolution,
            coherence: self.coherence,
            grid: self.grid,
            emitter_subdivide: self.emitter_subdivide,
            samples: self.samples,
            seed: self.seed,
        }
    }
}

const FLAG_NAMES: FlagNames = FlagNames { method: "--method", tolerance: "--tolerance" };

/// Rows the exact engine computes again when auto chose a fast method: on
/// a large mesh each costs about as much as a few hundred fast rows.
const AUTO_CHECK_ROWS: usize = 4;

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    args.common.thread_pool()?;
    let target = args.shard.target(args.output.as_deref())?;
    if target.is_some() && args.plot.is_some() {
        return Err(bad_input_msg(
            "--plot with --shard: a shard holds part of the matrix; plot the merged file",
        ));
    }
    if let (Some(path), None) = (&args.output, target) {
        MatrixFormat::from_path(path).input()?;
    }
    crate::preflight::writable(
        args.output.iter().chain(&args.plot).chain(&args.write_mesh).map(|p| p.as_path()),
    )?;
    let mesh = load_mesh(
        args.mesh.as_ref(),
        args.builtin.as_deref(),
        args.surfaces,
        args.non_planar,
        args.common.quiet,
    )?;
    mesh.validate().input()?;
    if let Some(path) = &args.write_mesh {
        radiant::io::write_obj(path, &mesh).input()?;
    }
    let format = match target {
        Some(_) => Some(MatrixFormat::Npz), // a part may hold a streamed matrix
        None => args.output.as_ref().map(|p| MatrixFormat::from_path(p)).transpose().input()?,
    };
    let subdivision = Subdivision { factor: args.subdivide, max_area: args.max_area };
    crate::preflight::subdivision(&mesh, subdivision, 1, "--subdivide/--max-area")?;
    let patches = mesh.subdivided(subdivision);
    let (options, choice) = args.flags().resolve(patches.patches().len(), FLAG_NAMES)?;
    let streamed = plan_memory(&args, &patches, format)?;
    if !args.common.quiet {
        eprintln!("{}", choice.reason);
    }
    if let Some((which, path)) = target {
        let header = shard::header(&args, &patches, &options, streamed, which)?;
        if args.shard.shard_resume && crate::shard::already_done(path, &header, args.common.quiet) {
            return Ok(());
        }
        let engine = AnyEngine::new(&patches, &options)?;
        let limits = (args.threshold, args.repair);
        let header =
            shard::compute(&engine, &patches, streamed, limits, (which, path), header, args.common.quiet)?;
        return crate::shard::report(&header, path, args.common.json, args.common.quiet);
    }
    let engine = AnyEngine::new(&patches, &options)?;
    let start = Instant::now();
    let bar = Bar::new(patches.patches().len(), "patch rows", args.common.quiet);
    let computed = match (&args.output, streamed) {
        (Some(path), true) => {
            stream::to_npz(&engine, &patches, path, args.threshold, &bar).map(|r| r.map(Computed::Streamed))
        }
        _ => engine.surface_matrix(&bar).map(|m| Ok(Computed::Dense(m))),
    };
    bar.finish();
    let computed =
        computed.map_err(|e| Stopped(format!("interrupted: view factors {e}; nothing was written")))??;
    let seconds = start.elapsed().as_secs_f64();
    let check_rows = args.check_rows.unwrap_or(if args.method.is_none() && choice.method != Method::Exact {
        AUTO_CHECK_ROWS
    } else {
        0
    });
    let accuracy =
        (check_rows > 0).then(|| engines::sampled_accuracy(&engine, &patches, check_rows, options.tolerance));
    let mut summary = Summary {
        surfaces: patches.surfaces().len(),
        patches: patches.patches().len(),
        method: choice.method,
        choice: choice.reason.clone(),
        resolution: options.hemicube.resolution,
        seconds,
        threads: rayon::current_num_threads(),
        stats: None,
        estimated_row_error: None,
        sampled_accuracy: accuracy,
        repair: None,
        dropped_mass_max: None,
        streamed: None,
        output: args.output.as_ref().map(|p| p.display().to_string()),
        plot: None,
    };
    match computed {
        Computed::Dense(matrix) => finish_dense(&args, matrix, &patches, &mut summary)?,
        Computed::Streamed(report) => {
            summary.dropped_mass_max = Some(report.dropped_max);
            summary.streamed = Some(report);
        }
    }
    summary.print(args.common.json, args.common.quiet)
}

/// What the computation produced.
enum Computed {
    Dense(SurfaceMatrix),
    Streamed(stream::StreamReport),
}

/// Decides whether the matrix can be held densely: returns true when it
/// is to be streamed to a .npz, and refuses (exit code 2, with the
/// estimate) a dense output or picture that would not fit.
fn plan_memory(args: &Args, patches: &Mesh, format: Option<MatrixFormat>) -> Result<bool> {
    let s = patches.surfaces().len() as u64;
    let bytes = 8 * s * s;
    let limit = args.max_memory.map_or_else(memory_limit, |g| (g * GIB) as u64);
    if bytes <= limit {
        return Ok(false);
    }
    let need = format!(
        "a dense {s} x {s} view-factor matrix needs {:.1} GiB, more than the {:.1} GiB allowed (--max-memory)",
        bytes as f64 / GIB,
        limit as f64 / GIB
    );
    if format != Some(MatrixFormat::Npz) {
        return Err(bad_input_msg(format!(
            "{need}; write it sparse instead: --output F.npz (rows are streamed to the file), with --threshold 1e-6 to drop small factors"
        )));
    }
    if args.plot.is_some() || args.repair {
        return Err(bad_input_msg(format!(
            "{need}: --plot and --repair need it whole; leave them out to stream the .npz"
        )));
    }
    if !stream::surfaces_contiguous(patches) {
        return Err(bad_input_msg(format!(
            "{need}, and its surfaces' polygons are not consecutive in the mesh, so rows cannot be streamed; use --surfaces faces"
        )));
    }
    Ok(true)
}

const GIB: f64 = (1u64 << 30) as f64;

/// 80 % of the memory available now (Linux `MemAvailable`), or 8 GiB when
/// unknown.
fn memory_limit() -> u64 {
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    available.map_or(8 << 30, |kib| kib * 1024 / 10 * 8)
}

/// The statistics, repair, output and picture of a dense matrix.
fn finish_dense(args: &Args, mut matrix: SurfaceMatrix, patches: &Mesh, summary: &mut Summary) -> Result<()> {
    if args.repair {
        summary.repair = Some(formfactor::repair_closure(&mut matrix).context("--repair failed")?);
    }
    summary.stats = Some(formfactor::matrix_stats(&matrix, patches));
    let errors = matrix.row_errors();
    if errors.iter().any(|&e| e > 0.0) {
        let total: f64 = matrix.areas().iter().sum();
        let mean = errors.iter().zip(matrix.areas()).map(|(e, a)| e * a).sum::<f64>() / total;
        summary.estimated_row_error = Some((mean, errors.iter().copied().fold(0.0, f64::max)));
    }
    if let Some(path) = &args.output {
        let options = MatrixOptions { sparse_threshold: args.threshold };
        let report = radiant::io::write_matrix(path, matrix.names(), matrix.values(), options).input()?;
        summary.dropped_mass_max = Some(report.dropped.iter().copied().fold(0.0, f64::max));
    }
    if let Some(path) = &args.plot {
        let scale = plot::write_matrix_png(path, matrix.values(), matrix.len(), args.plot_floor, PLOT_SIDE)
            .input()?;
        summary.plot = Some(PlotReport {
            path: path.display().to_string(),
            log10_low: scale.low,
            log10_high: scale.high,
        });
    }
    Ok(())
}

/// Largest side of a --plot picture in pixels (entries are scaled up to
/// fill it; larger matrices are reduced by block maxima).
const PLOT_SIDE: usize = 1024;

/// Where the matrix picture went and the range its colours span.
#[derive(serde::Serialize)]
struct PlotReport {
    path: String,
    log10_low: f64,
    log10_high: f64,
}

/// What a run reports.
#[derive(serde::Serialize)]
struct Summary {
    surfaces: usize,
    patches: usize,
    method: Method,
    /// The engine chosen and why, as shown to the user.
    choice: String,
    resolution: u32,
    seconds: f64,
    threads: usize,
    stats: Option<MatrixStats>,
    /// The engine's own estimate of Σ_J |error of F_IJ|: (area-weighted
    /// mean over rows, largest row).
    estimated_row_error: Option<(f64, f64)>,
    /// The chosen engine against the exact one on sampled rows.
    sampled_accuracy: Option<engines::SampledAccuracy>,
    repair: Option<formfactor::RepairReport>,
    /// Largest row mass dropped by the .npz threshold.
    dropped_mass_max: Option<f64>,
    streamed: Option<stream::StreamReport>,
    output: Option<String>,
    plot: Option<PlotReport>,
}

fn print_stats(st: &MatrixStats) {
    if st.open {
        eprintln!(
            "open scene: {:.4} of the energy escapes (area-weighted mean); row sums {:.6} .. {:.6}",
            st.escaping, st.row_sum_min, st.row_sum_max
        );
    } else {
        eprintln!(
            "closure: row sums {:.6} .. {:.6}, max |1 - sum| = {:.2e}",
            st.row_sum_min, st.row_sum_max, st.closure_max_error
        );
    }
    eprintln!("reciprocity: max |A_i F_ij - A_j F_ji| / max A_i F_ij = {:.2e}", st.reciprocity);
    if st.out_of_range_count > 0 {
        eprintln!("WARNING: {} entries outside [0, 1], e.g. {:?}", st.out_of_range_count, st.out_of_range);
    }
    for (i, f) in &st.planar_self_view {
        eprintln!("WARNING: planar surface {i} sees itself: F_ii = {f:.3e}");
    }
}

impl Summary {
    fn print(&self, json: bool, quiet: bool) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        }
        if quiet {
            return Ok(());
        }
        eprintln!(
            "{} surfaces ({} patches), {}: {:.3} s on {} threads",
            self.surfaces, self.patches, self.choice, self.seconds, self.threads
        );
        if let Some((mean, max)) = self.estimated_row_error {
            eprintln!(
                "estimated error (the engine's own): Σ_j |ΔF_ij| {mean:.1e} per row on average (area-weighted), {max:.1e} at most"
            );
        }
        if let Some(a) = &self.sampled_accuracy {
            eprintln!(
                "accuracy: {} patch rows recomputed exactly differ by Σ_j |ΔF_ij| = {:.2e} on average, |ΔF_ij| <= {:.2e} ({:.1} s)",
                a.rows, a.mean_row_l1, a.max_entry, a.seconds
            );
        }
        if let Some(st) = &self.stats {
            print_stats(st);
        }
        if let Some(r) = &self.streamed {
            eprintln!(
                "streamed {} rows, {} entries kept; row sums {:.6} .. {:.6}",
                r.rows, r.kept, r.row_sum_min, r.row_sum_max
            );
        }
        if let Some(r) = &self.repair {
            eprintln!(
                "repaired closure (reciprocity kept): max |1 - sum| {:.2e} -> {:.2e}, max change {:.2e}",
                r.closure_before, r.closure_after, r.max_change
            );
        }
        if let Some(d) = self.dropped_mass_max {
            eprintln!("threshold dropped at most {d:.3e} of a row's sum");
        }
        if let Some(o) = &self.output {
            eprintln!("wrote {o}");
        }
        if let Some(p) = &self.plot {
            eprintln!(
                "wrote {} (viridis, log10 F from {:.1} to {:.2}; darkest = F <= 10^{:.1})",
                p.path, p.log10_low, p.log10_high, p.log10_low
            );
        }
        Ok(())
    }
}
