//! `radiant heat CASE.toml`: net radiation exchange in an enclosure, with
//! results as CSV (per surface) or VTU (per patch), and a view-factor cache.

mod cache;
mod image;
mod preview;
pub mod shard;
mod specular;

use crate::Common;
use crate::engines::{
    AnyEngine, Choice, EngineFlags, EngineVisitor, FlagNames, Method as FfMethod, MethodOptions,
};
use crate::failure::{InputContext, Stopped, bad_input, bad_input_msg};
use crate::progress::{Bar, CountedRows};
use crate::serve::{Gate, ServeArgs};
use anyhow::Result;
use preview::HeatPreview;
use radiant::formfactor::hemicube::Coherence;
use radiant::formfactor::{DenseEngine, FormFactorEngine};
use radiant::geom::{Mesh, Subdivision};
use radiant::heat::{
    self, Boundary, CorrectionOutcome, DEFAULT_CLOSURE_TOLERANCE, HeatCase, HeatProblem, HeatSolution,
    Method, Nodes, Openings, SolveError, SolveOptions, SurfaceRow,
};
use radiant::io::{CellMesh, DataArray};
use radiant::progress::Flow;
use radiant::scene::{self, SurfaceMode};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const EXAMPLES: &str = "Examples:
  radiant heat duct.toml
  radiant heat furnace.toml --output results.csv --json
  radiant heat furnace.toml --subdivide 8 --output results.vtu --cache .vfcache
  radiant heat big.toml --method gauss-seidel --ff-method hemicube --resolution 300
  radiant heat case.toml --require-closed
  radiant heat furnace.toml --subdivide 12 --method gauss-seidel --serve   # watch it converge
  radiant heat examples/furnace/furnace.toml --subdivide 6 --ff-method exact --image T.png --eye 3.2,-1.6,2.2";

/// Largest dense matrix the cache builds (bytes).
const CACHE_LIMIT_BYTES: u64 = 4 << 30;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// By size: direct up to radiant::heat::DIRECT_MAX_NODES nodes,
    /// Gauss-Seidel above (the summary says which and why).
    Auto,
    /// Dense LU (small N).
    Direct,
    /// Gauss-Seidel sweeps with rows recomputed (O(N) memory).
    GaussSeidel,
    /// Progressive shooting of the largest unshot power.
    Shooting,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The case file (TOML; see docs/heat-case-format.md).
    pub case: PathBuf,
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    pub method: SolverArg,
    /// Splits every polygon into K x K patches and solves per patch (K > 1).
    #[arg(long, default_value_t = 1)]
    pub subdivide: u32,
    /// Form-factor engine [default: auto: exact up to 2,000 patches, the
    /// hemi-cube beyond].
    #[arg(long, value_enum)]
    pub ff_method: Option<FfMethod>,
    /// Exact engine: each occluded pair refined to this fraction of its
    /// unoccluded factor [default: 1e-3, View3D's default accuracy].
    #[arg(long)]
    pub ff_tolerance: Option<f64>,
    /// Hemi-cube resolution R [default: 150].
    #[arg(long, short = 'r')]
    pub resolution: Option<u32>,
    /// Hemi-cube variant (see `radiant viewfactors --help`) [default: the
    /// fastest, sc+pc+fc+sb].
    #[arg(long)]
    pub coherence: Option<Coherence>,
    /// Shooter subdivision for rows with partly occluded pairs (hybrid) [default: 2].
    #[arg(long)]
    pub emitter_subdivide: Option<u32>,
    /// Rays per patch for --ff-method raycast [default: 10000].
    #[arg(long)]
    pub samples: Option<u32>,
    /// Seed of the ray-casting streams [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Iterations stop at this relative change.
    #[arg(long, default_value_t = 1e-10)]
    pub tolerance: f64,
    /// Refuses an enclosure that is not closed (whatever the case says).
    #[arg(long)]
    pub require_closed: bool,
    /// Caches view factors in this directory, keyed by mesh and options.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Output: .csv (per surface) or .vtu (per patch cell data).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub specular: specular::SpecularArgs,
    #[command(flatten)]
    pub picture: image::ImageArgs,
    #[command(flatten)]
    pub serve: ServeArgs,
    #[command(flatten)]
    pub shard: crate::shard::ShardArgs,
    #[command(flatten)]
    pub common: Common,
}

const FLAG_NAMES: FlagNames = FlagNames { method: "--ff-method", tolerance: "--ff-tolerance" };

impl Args {
    fn flags(&self) -> EngineFlags {
        EngineFlags {
            method: self.ff_method,
            tolerance: self.ff_tolerance,
            resolution: self.resolution,
            coherence: self.coherence,
            grid: None,
            emitter_subdivide: self.emitter_subdivide,
            samples: self.samples,
            seed: self.seed,
        }
    }

    fn nodes(&self) -> Nodes {
        if self.subdivide > 1 { Nodes::Patches } else { Nodes::Surfaces }
    }

    /// The solver for `node_count` nodes, and with `--method auto` the
    /// line saying why.
    fn solver(&self, node_count: usize) -> (Method, Option<String>) {
        match self.method {
            SolverArg::Auto => (heat::method_for_size(node_count), Some(heat::size_choice_note(node_count))),
            SolverArg::Direct => (Method::Direct, None),
            SolverArg::GaussSeidel => (Method::GaussSeidel, None),
            SolverArg::Shooting => (Method::Shooting, None),
        }
    }

    /// The number of unknowns: surfaces, or patches with `--subdivide`.
    fn node_count(&self, patches: &Mesh) -> usize {
        match self.nodes() {
            Nodes::Surfaces => patches.surfaces().len(),
            Nodes::Patches => patches.patches().len(),
        }
    }

    fn solve_options(&self, method: Method) -> Result<SolveOptions> {
        Ok(SolveOptions {
            method,
            nodes: self.nodes(),
            tolerance: self.tolerance,
            specular: self.specular.options()?,
            ..SolveOptions::default()
        })
    }
}

fn validate(args: &Args) -> Result<()> {
    if args.subdivide == 0 || args.subdivide > 1000 {
        return Err(bad_input_msg(format!("--subdivide {}: give a number from 1 to 1000", args.subdivide)));
    }
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        return Err(bad_input_msg(format!("--tolerance {}: give a positive number", args.tolerance)));
    }
    if let (Some(path), None) = (&args.output, args.shard.shard) {
        output_format(path)?;
    }
    args.picture.validate(args.serve.serve.is_some())
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Csv,
    Vtu,
}

fn output_format(path: &Path) -> Result<Format> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("csv") => Ok(Format::Csv),
        Some("vtu") => Ok(Format::Vtu),
        _ => Err(bad_input_msg(format!("{}: unknown output format; use .csv or .vtu", path.display()))),
    }
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    args.specular.options()?;
    args.common.thread_pool()?;
    crate::preflight::writable(args.output.iter().chain(&args.picture.image).map(|p| p.as_path()))?;
    let case = HeatCase::read(&args.case).input()?;
    let mesh_error = |e: &dyn std::fmt::Display| {
        bad_input_msg(format!("{}:{}: mesh: {e}", case.file.display(), case.mesh.line))
    };
    let mesh_path =
        radiant::io::input::resolve(Path::new(""), &case.mesh.value).map_err(|e| mesh_error(&e))?;
    let loaded =
        scene::load_mesh(&mesh_path, SurfaceMode::Groups, &Default::default()).map_err(|e| mesh_error(&e))?;
    crate::scene_args::print_warnings(&loaded.warnings, args.common.quiet);
    let mesh = loaded.mesh;
    let mut problem = case.problem(&mesh).input()?;
    if args.require_closed {
        problem.openings = Openings::RequireClosed { tolerance: DEFAULT_CLOSURE_TOLERANCE };
    }
    let subdivision = Subdivision { factor: args.subdivide, max_area: None };
    crate::preflight::subdivision(&mesh, subdivision, 1, "--subdivide")?;
    let patches = mesh.subdivided(subdivision);
    if args.picture.image.is_some() {
        args.picture.camera(&patches)?;
    }
    let (options, ff_choice) = args.flags().resolve(patches.patches().len(), FLAG_NAMES)?;
    if let Some(target) = args.shard.target(args.output.as_deref())? {
        return shard::run(&patches, &options, target, args.shard.shard_resume, &args.common);
    }
    if !args.common.quiet {
        eprintln!("{}", ff_choice.reason);
    }
    let (method, choice) = args.solver(args.node_count(&patches));
    let preview = start_preview(&args, &patches, &problem)?;
    let run = Run { args: &args, options: args.solve_options(method)?, preview: preview.as_ref() };
    let (solution, cache_note) = match &args.cache {
        Some(dir) => solve_cached(&problem, &patches, &options, &run, dir)?,
        None => (solve_with(&problem, &AnyEngine::new(&patches, &options)?, &run)?, None),
    };
    if let Some(preview) = &preview {
        preview.finish(&solution);
    }
    if let Some(path) = &args.output {
        match output_format(path)? {
            Format::Csv => write_csv(path, &solution.surface_rows())?,
            Format::Vtu => write_patch_vtu(path, &patches, &solution)?,
        }
    }
    let picture = match &args.picture.image {
        Some(path) => {
            let field = args.picture.field;
            Some(args.picture.write(path, &patches, &patch_values(&patches, &solution, |r| field.of(r)))?)
        }
        None => None,
    };
    Summary::new(&solution, &problem, &args, &ff_choice, cache_note, picture, choice).print(
        &solution,
        args.common.json,
        args.common.quiet,
    )?;
    if solution.termination == heat::Termination::Stopped
        && preview.as_ref().is_some_and(HeatPreview::ended_by_user)
    {
        eprintln!(
            "radiant: stopped from the preview after {} iterations: the result is the last complete iterate, NOT converged",
            solution.iterations
        );
        return Ok(());
    }
    if solution.termination == heat::Termination::Stopped {
        let written = match &args.output {
            Some(path) => format!("the partial result was written to {}", path.display()),
            None => "no --output was given, nothing was written".to_string(),
        };
        return Err(Stopped(format!(
            "interrupted after {} iterations: {written}; it is the last complete iterate, NOT converged (termination \"Stopped\")",
            solution.iterations
        ))
        .into());
    }
    Ok(())
}

/// The `--serve` preview, seen through the `--image` camera flags.
fn start_preview(args: &Args, patches: &Mesh, problem: &HeatProblem) -> Result<Option<HeatPreview>> {
    if args.serve.serve.is_none() {
        return Ok(None);
    }
    let camera = args.picture.camera_of_size(patches, preview::WIDTH, preview::HEIGHT)?;
    HeatPreview::start(&args.serve, patches, problem, args.nodes(), camera, args.tolerance)
}

/// Solves with factors from the cache, computing and storing them first
/// on a miss. Returns the solution and what the cache did.
fn solve_cached(
    problem: &HeatProblem,
    patches: &Mesh,
    options: &MethodOptions,
    run: &Run,
    dir: &Path,
) -> Result<(HeatSolution, Option<String>)> {
    let key = cache::key(patches, options);
    if let Some(dense) = cache::load(dir, key, patches) {
        let note = format!("view factors from the cache {}", cache::path(dir, key).display());
        return Ok((solve_generic(problem, &dense, run)?, Some(note)));
    }
    let engine = AnyEngine::new(patches, options)?;
    let dense = dense_of(&engine, run.args.common.quiet)?;
    let stored = cache::store(dir, key, dense.factors(), patches.patches().len())?;
    let note = format!("view factors computed and cached in {}", stored.display());
    Ok((solve_generic(problem, &dense, run)?, Some(note)))
}

fn dense_of(engine: &AnyEngine, quiet: bool) -> Result<DenseEngine> {
    struct Dense {
        quiet: bool,
    }
    impl EngineVisitor for Dense {
        type Output = Result<DenseEngine, radiant::formfactor::DenseError>;
        fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
            let bar = Bar::heat(engine.mesh().patches().len(), self.quiet);
            let dense = DenseEngine::from_engine(&CountedRows::new(engine, &bar), CACHE_LIMIT_BYTES);
            bar.finish();
            dense
        }
    }
    engine.visit(Dense { quiet }).map_err(bad_input)
}

/// What a solve needs besides the problem and the factors.
struct Run<'a> {
    args: &'a Args,
    options: SolveOptions,
    preview: Option<&'a HeatPreview>,
}

fn solve_with(problem: &HeatProblem, engine: &AnyEngine, run: &Run) -> Result<HeatSolution> {
    struct Solve<'a>(&'a HeatProblem, &'a Run<'a>);
    impl EngineVisitor for Solve<'_> {
        type Output = Result<HeatSolution>;
        fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
            solve_generic(self.0, engine, self.1)
        }
    }
    engine.visit(Solve(problem, run))
}

/// Runs the solver. Ctrl-C, or "stop and save" in the preview, stops it
/// after the current sweep or shot (the factor pass before the first
/// sweep, and the dense cache matrix, run to their end first); the caller
/// writes that iterate as a partial result.
fn solve_generic<E: FormFactorEngine>(problem: &HeatProblem, engine: &E, run: &Run) -> Result<HeatSolution> {
    let args = run.args;
    let bar = Bar::heat(engine.mesh().patches().len(), args.common.quiet);
    let counted = CountedRows::new(engine, &bar);
    let mut observer = |p: &heat::Progress<'_>| {
        let page = run.preview.map_or(Gate::Go, |preview| preview.sweep(p));
        match (bar.iteration(p.iteration, p.residual), page) {
            (Flow::Stop, _) | (_, Gate::Stop) => Flow::Stop,
            _ => Flow::Continue,
        }
    };
    let solution = heat::solve(problem, &counted, &run.options, &mut observer);
    bar.finish();
    let solution = solution.map_err(|e| match e {
        SolveError::Problem(_)
        | SolveError::Options(_)
        | SolveError::TooLargeForDirect { .. }
        | SolveError::NotClosed { .. }
        | SolveError::NotFinite(_)
        | SolveError::Undetermined
        | SolveError::Unphysical { .. }
        | SolveError::SpecularTooLarge { .. } => bad_input_msg(format!("{}: {e}", args.case.display())),
        other => anyhow::Error::new(other),
    })?;
    Ok(solution)
}

/// The per-surface CSV of the ARCHITECTURE.md contract.
fn write_csv(path: &Path, rows: &[SurfaceRow]) -> Result<()> {
    let mut f = radiant::io::AtomicFile::create(path)?;
    writeln!(f, "{}", SurfaceRow::CSV_HEADER)?;
    for r in rows {
        let values: Vec<String> = r.values().iter().map(f64::to_string).collect();
        writeln!(f, "{},{}", csv_field(&r.surface), values.join(","))?;
    }
    Ok(f.commit()?)
}

/// A CSV field, quoted when needed (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// One value per patch (a surface node's value on each of its patches).
fn patch_values(patches: &Mesh, solution: &HeatSolution, f: impl Fn(&heat::NodeResult) -> f64) -> Vec<f64> {
    let node = |k: usize| match solution.nodes {
        Nodes::Patches => &solution.node_results[k],
        Nodes::Surfaces => &solution.node_results[patches.patches()[k].surface as usize],
    };
    (0..patches.patches().len()).map(|k| f(node(k))).collect()
}

/// Per-patch cell data: heat flux, temperature, radiosity, irradiance,
/// emissivity (surface values on every patch of a surface node).
fn write_patch_vtu(path: &Path, patches: &Mesh, solution: &HeatSolution) -> Result<()> {
    let column = |f: fn(&heat::NodeResult) -> f64| patch_values(patches, solution, f);
    let columns = [
        ("heat_flux", column(|r| r.heat_flux)),
        ("temperature", column(|r| r.temperature)),
        ("radiosity", column(|r| r.radiosity)),
        ("irradiance", column(|r| r.irradiance)),
        ("emissivity", column(|r| r.emissivity)),
    ];
    let cell: Vec<DataArray> =
        columns.iter().map(|(name, values)| DataArray { name, components: 1, values }).collect();
    Ok(radiant::io::write_vtu(path, &CellMesh::welded(patches), &[], &cell)?)
}

#[derive(serde::Serialize)]
struct Summary {
    surfaces: usize,
    nodes: usize,
    method: String,
    /// The form-factor engine and why it was chosen.
    form_factors: String,
    iterations: usize,
    temperature_iterations: usize,
    termination: String,
    /// (Σ Q_i - Q_open) / (Σ |Q_i| + |Q_open|).
    energy_residual: f64,
    open_heat_rate: f64,
    /// max |1 - Σ_j F_ij| of the raw patch rows.
    closure_max_deviation: f64,
    correction: CorrectionSummary,
    /// The traced specular paths, when some surface is specular.
    specular: Option<specular::SpecularSummary>,
    seconds: f64,
    cache: Option<String>,
    output: Option<String>,
    image: Option<image::ImageReport>,
    /// With `--method auto`: which solver the size chose, and why.
    solver_choice: Option<String>,
    /// With one node per surface: the surfaces of given heat flux taken
    /// as isothermal ([`isothermal_note`]).
    model_note: Option<String>,
}

/// With one node per surface, a surface whose heat flux is given (a
/// re-radiating wall) gets one temperature, which real walls do not have:
/// the line that says so and how to see what it costs, or `None`.
fn isothermal_note(problem: &HeatProblem, nodes: Nodes) -> Option<String> {
    let given: Vec<&str> = problem
        .surfaces
        .iter()
        .filter(|s| matches!(s.boundary, Boundary::HeatFlux(_)))
        .map(|s| s.name.as_str())
        .collect();
    (nodes == Nodes::Surfaces && !given.is_empty()).then(|| {
        format!(
            "note: one node per surface: {} (heat flux given) each at one temperature; real walls are not isothermal, and --subdivide K (one node per patch) shows how much that changes the heat rates",
            given.join(", ")
        )
    })
}

/// The factor correction as reported.
#[derive(serde::Serialize)]
struct CorrectionSummary {
    /// The geometry is a closed enclosure.
    closed: bool,
    /// "applied", "open", "rows recomputed" or "failed: ...".
    outcome: String,
    /// max and area-weighted mean |1 - Σ_j F_ij| of the raw node rows.
    closure_before: f64,
    closure_mean_before: f64,
    reciprocity_before: f64,
    max_change: Option<f64>,
    /// W the raw matrix would have left unbalanced at the solution.
    raw_imbalance: f64,
    /// raw_imbalance over the largest |Q_i|.
    raw_imbalance_relative: f64,
}

impl CorrectionSummary {
    fn new(s: &HeatSolution) -> CorrectionSummary {
        let c = &s.correction;
        let largest = s.surface_rows().iter().map(|r| r.heat_rate.abs()).fold(0.0, f64::max);
        let (outcome, max_change) = match &c.outcome {
            CorrectionOutcome::Applied { max_change } => ("applied".to_string(), Some(*max_change)),
            CorrectionOutcome::Open => ("open".to_string(), None),
            CorrectionOutcome::RowsRecomputed => ("rows recomputed".to_string(), None),
            CorrectionOutcome::Failed(why) => (format!("failed: {why}"), None),
            CorrectionOutcome::Pending => ("pending".to_string(), None),
        };
        CorrectionSummary {
            closed: c.closed,
            outcome,
            closure_before: c.closure_before,
            closure_mean_before: c.closure_mean_before,
            reciprocity_before: c.reciprocity_before,
            max_change,
            raw_imbalance: c.raw_imbalance,
            raw_imbalance_relative: if largest > 0.0 { c.raw_imbalance.abs() / largest } else { 0.0 },
        }
    }

    /// The lines the report prints, with a warning above 1 % closure error.
    fn print(&self) {
        if !self.closed {
            return;
        }
        let raw = format!(
            "the raw factors miss closure by up to {:.2e} (area-weighted {:.2e}); reciprocity {:.2e}",
            self.closure_before, self.closure_mean_before, self.reciprocity_before
        );
        match (self.outcome.as_str(), self.max_change) {
            ("applied", Some(change)) => eprintln!(
                "closed enclosure: {raw}; corrected by the least change (max |ΔF| = {change:.2e}) so the heat rates balance; uncorrected they would be off by {:.3e} W ({:.2e} of the largest heat rate)",
                self.raw_imbalance, self.raw_imbalance_relative
            ),
            (outcome, _) => eprintln!("closed enclosure: {raw}; not corrected ({outcome})"),
        }
        if self.closure_before > 0.01 {
            eprintln!(
                "WARNING: the view factors miss closure by {:.1} % in some row: the heat rates are only as good as that; refine the method (--ff-tolerance, --resolution) or the mesh",
                100.0 * self.closure_before
            );
        }
    }
}

impl Summary {
    fn new(
        s: &HeatSolution,
        problem: &HeatProblem,
        args: &Args,
        choice: &Choice,
        cache: Option<String>,
        image: Option<image::ImageReport>,
        solver_choice: Option<String>,
    ) -> Summary {
        Summary {
            surfaces: s.surface_names.len(),
            nodes: s.node_results.len(),
            method: format!("{:?}", s.method),
            form_factors: choice.reason.clone(),
            iterations: s.iterations,
            temperature_iterations: s.temperature_iterations,
            termination: format!("{:?}", s.termination),
            energy_residual: s.energy_residual,
            open_heat_rate: s.open_heat_rate,
            closure_max_deviation: s.closure.max_deviation,
            correction: CorrectionSummary::new(s),
            specular: s.specular.as_ref().map(specular::SpecularSummary::new),
            seconds: s.elapsed.as_secs_f64(),
            cache,
            output: args.output.as_ref().map(|p| p.display().to_string()),
            image,
            solver_choice,
            model_note: isothermal_note(problem, args.nodes()),
        }
    }

    fn print(&self, solution: &HeatSolution, json: bool, quiet: bool) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        }
        if quiet {
            return Ok(());
        }
        eprintln!("{:>16} {:>12} {:>14} {:>14}", "surface", "T (K)", "q (W/m^2)", "Q (W)");
        for r in solution.surface_rows() {
            eprintln!(
                "{:>16} {:>12.3} {:>14.6e} {:>14.6e}",
                r.surface, r.temperature, r.heat_flux, r.heat_rate
            );
        }
        let open = if self.correction.closed {
            String::new()
        } else {
            format!(", open {:.3e} W", self.open_heat_rate)
        };
        eprintln!(
            "{} nodes, {}: {} iterations ({}), energy residual {:.3e}{open}, {:.3} s",
            self.nodes, self.method, self.iterations, self.termination, self.energy_residual, self.seconds
        );
        self.correction.print();
        if let Some(specular) = &self.specular {
            specular.print();
        }
        if let Some(note) = &self.model_note {
            eprintln!("{note}");
        }
        if let Some(note) = &self.solver_choice {
            eprintln!("{note}");
        }
        if let Some(note) = &self.cache {
            eprintln!("{note}");
        }
        if let Some(path) = &self.output {
            eprintln!("wrote {path}");
        }
        if let Some(i) = &self.image {
            eprintln!("wrote {} ({:?}, viridis from {:.6e} to {:.6e})", i.path, i.field, i.low, i.high);
        }
        Ok(())
    }
}
