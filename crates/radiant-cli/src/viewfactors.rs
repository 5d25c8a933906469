//! `radiant viewfactors`: the view-factor matrix of a mesh.

use crate::Common;
use crate::engines::{AnyEngine, Method, MethodOptions};
use crate::failure::{InputContext, Stopped, bad_input, bad_input_msg};
use crate::progress::Bar;
use anyhow::{Context, Result};
use clap::ValueEnum;
use radiant::formfactor::hemicube::{Coherence, HemicubeOptions};
use radiant::formfactor::{self, MatrixStats};
use radiant::geom::{Mesh, Subdivision};
use radiant::io::{MatrixFormat, MatrixOptions, plot};
use radiant::scene::{self, SurfaceMode};
use std::path::PathBuf;
use std::time::Instant;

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

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mesh file (OBJ); or use --builtin.
    pub mesh: Option<PathBuf>,
    /// A built-in geometry: geometry1, geometry2, cube, ...
    #[arg(long, conflicts_with = "mesh")]
    pub builtin: Option<String>,
    #[arg(long, value_enum, default_value_t = Method::Exact)]
    pub method: Method,
    /// Hemi-cube resolution R: top face R x R pixels, side faces R x R/2.
    #[arg(long, short = 'r', default_value_t = 150)]
    pub resolution: u32,
    /// Hemi-cube variant: sw, or any of sc, pc (the paper's spatial and
    /// pixel coherence), fc, sb (radiant's face culling and span buffer)
    /// joined by + (all give the same factors to rounding).
    #[arg(long, default_value_t = Coherence::default())]
    pub coherence: Coherence,
    /// Spatial grid cells per axis (default: chosen from the patch count).
    #[arg(long)]
    pub grid: Option<u32>,
    /// K: with --method exact, the emitter is split into K x K cells for
    /// the occluded part's quadrature (4 reaches View3D's accuracy on the
    /// hemi-cube paper's geometry 2); with --method hybrid, rows with partly occluded
    /// pairs re-estimate visibility from K x K sub-emitters (1 = never).
    #[arg(long, default_value_t = 2)]
    pub emitter_subdivide: u32,
    #[arg(long, value_enum, default_value_t = SurfacesArg::Groups)]
    pub surfaces: SurfacesArg,
    /// Splits every polygon into K x K patches.
    #[arg(long, default_value_t = 1)]
    pub subdivide: u32,
    /// Splits polygons further until no patch is larger than this area.
    #[arg(long)]
    pub max_area: Option<f64>,
    /// Rays per patch for --method raycast.
    #[arg(long, default_value_t = 10_000)]
    pub samples: u32,
    /// Seed of the random streams (--method raycast).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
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
    pub common: Common,
}

fn validate(args: &Args) -> Result<()> {
    if args.mesh.is_none() && args.builtin.is_none() {
        return Err(bad_input_msg("give a mesh file or --builtin NAME (see --help)"));
    }
    // Checked whatever the method, so an absurd value is never silently ignored.
    radiant::formfactor::hemicube::validate_resolution(args.resolution).map_err(bad_input)?;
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
    if args.samples == 0 {
        return Err(bad_input_msg("--samples 0: give at least one ray per patch"));
    }
    if !(args.threshold.is_finite() && args.threshold >= 0.0) {
        return Err(bad_input_msg(format!("--threshold {}: give a non-negative number", args.threshold)));
    }
    Ok(())
}

/// Loads the mesh the arguments name.
pub fn load_mesh(mesh: Option<&PathBuf>, builtin: Option<&str>, surfaces: SurfacesArg) -> Result<Mesh> {
    let mode = match surfaces {
        SurfacesArg::Groups => SurfaceMode::Groups,
        SurfacesArg::Faces => SurfaceMode::Faces,
    };
    match (mesh, builtin) {
        (Some(path), _) => scene::load_obj(path, mode).input(),
        (None, Some(name)) => scene::builtin_mesh(name, mode).input(),
        (None, None) => Err(bad_input_msg("no mesh given")),
    }
}

impl Args {
    fn method_options(&self) -> MethodOptions {
        MethodOptions {
            method: self.method,
            hemicube: HemicubeOptions {
                resolution: self.resolution,
                coherence: self.coherence,
                grid_cells: self.grid,
            },
            emitter_subdivision: self.emitter_subdivide,
            samples: self.samples,
            seed: self.seed,
        }
    }
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    args.common.thread_pool()?;
    if let Some(path) = &args.output {
        MatrixFormat::from_path(path).input()?;
    }
    crate::preflight::writable(
        args.output.iter().chain(&args.plot).chain(&args.write_mesh).map(|p| p.as_path()),
    )?;
    let mesh = load_mesh(args.mesh.as_ref(), args.builtin.as_deref(), args.surfaces)?;
    mesh.validate().input()?;
    if let Some(path) = &args.write_mesh {
        radiant::io::write_obj(path, &mesh).input()?;
    }
    let subdivision = Subdivision { factor: args.subdivide, max_area: args.max_area };
    crate::preflight::subdivision(&mesh, subdivision, 1, "--subdivide/--max-area")?;
    crate::preflight::dense_matrix(mesh.surfaces().len())?;
    let patches = mesh.subdivided(subdivision);
    let engine = AnyEngine::new(&patches, &args.method_options())?;
    let start = Instant::now();
    let bar = Bar::new(patches.patches().len(), "patch rows", args.common.quiet);
    let result = engine.surface_matrix(&bar);
    bar.finish();
    let mut matrix =
        result.map_err(|e| Stopped(format!("interrupted: view factors {e}; nothing was written")))?;
    let seconds = start.elapsed().as_secs_f64();
    let repair = if args.repair {
        Some(formfactor::repair_closure(&mut matrix).context("--repair failed")?)
    } else {
        None
    };
    let stats = formfactor::matrix_stats(&matrix, &patches);
    let dropped = match &args.output {
        Some(path) => {
            let options = MatrixOptions { sparse_threshold: args.threshold };
            let report = radiant::io::write_matrix(path, matrix.names(), matrix.values(), options).input()?;
            Some(report.dropped.iter().copied().fold(0.0, f64::max))
        }
        None => None,
    };
    let plot = match &args.plot {
        Some(path) => {
            let scale =
                plot::write_matrix_png(path, matrix.values(), matrix.len(), args.plot_floor, PLOT_SIDE)
                    .input()?;
            Some(PlotReport {
                path: path.display().to_string(),
                log10_low: scale.low,
                log10_high: scale.high,
            })
        }
        None => None,
    };
    let summary = Summary {
        surfaces: matrix.len(),
        patches: patches.patches().len(),
        method: args.method,
        resolution: args.resolution,
        seconds,
        threads: rayon::current_num_threads(),
        stats: &stats,
        repair: repair.as_ref(),
        dropped_mass_max: dropped,
        output: args.output.as_ref().map(|p| p.display().to_string()),
        plot,
    };
    summary.print(args.common.json, args.common.quiet)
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
struct Summary<'a> {
    surfaces: usize,
    patches: usize,
    method: Method,
    resolution: u32,
    seconds: f64,
    threads: usize,
    stats: &'a MatrixStats,
    repair: Option<&'a formfactor::RepairReport>,
    /// Largest row mass dropped by the .npz threshold.
    dropped_mass_max: Option<f64>,
    output: Option<String>,
    plot: Option<PlotReport>,
}

impl Summary<'_> {
    fn print(&self, json: bool, quiet: bool) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        }
        if quiet {
            return Ok(());
        }
        let st = self.stats;
        eprintln!(
            "{} surfaces ({} patches), {:?}, R = {}: {:.3} s on {} threads",
            self.surfaces, self.patches, self.method, self.resolution, self.seconds, self.threads
        );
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
            eprintln!(
                "WARNING: {} entries outside [0, 1], e.g. {:?}",
                st.out_of_range_count, st.out_of_range
            );
        }
        for (i, f) in &st.planar_self_view {
            eprintln!("WARNING: planar surface {i} sees itself: F_ii = {f:.3e}");
        }
        if let Some(r) = self.repair {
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
