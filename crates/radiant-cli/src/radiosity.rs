//! `radiant radiosity`: progressive refinement radiosity of a render scene,
//! interruptible and resumable, with VTU/PLY/EXR/PNG outputs and a
//! convergence log.

pub(crate) mod output;

use crate::Common;
use crate::engines::gpu_error;
use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::serve::{Gate, Preview, ServeArgs};
use anyhow::Result;
use radiant::formfactor::hemicube::{Coherence, HemicubeOptions};
use radiant::geom::Subdivision;
use radiant::io::CellMesh;
use radiant::progress::Flow;
use radiant::radiosity::DiffuseOptics;
use radiant::radiosity::{
    AdaptiveError, AdaptiveOptions, AdaptiveRefinement, ProgressiveRefinement, ProgressiveState,
    RadiosityScene, ReceiverVisibility, ShooterKind, ShotReport, StopReason, StopRule,
};
use radiant::scene::{self, Scene};
use radiant_gpu::{GpuContext, GpuMode, GpuOptions, GpuShooter};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  radiant radiosity --builtin cornell-box --output box.png
  radiant radiosity scene.toml --subdivide 4 --elements 2 --stop 0.001 --output s.vtu --output s.exr
  radiant radiosity --builtin cornell-box --receiver-side --log conv.csv --json
  radiant radiosity --builtin cornell-box --shooter gpu -r 100 --output box.png
  radiant radiosity --builtin cornell-box --subdivide 4 --adaptive 0.3 --output box.vtu
  radiant radiosity --builtin cornell-box --checkpoint run.ckpt --checkpoint-every 30 --output a.png
  radiant radiosity --builtin cornell-box --resume run.ckpt --output a.png
  radiant radiosity --builtin cornell-box --subdivide 8 --stop 0 --output a.png --serve 127.0.0.1:0";

/// Checkpoint written on an interrupt when no --checkpoint was given.
const DEFAULT_CHECKPOINT: &str = "radiosity.ckpt";

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum VisibilityArg {
    /// A shadow ray from each element to the shooter's centroid.
    Ray,
    /// Elements that win a pixel of the shooter's hemi-cube.
    ItemBuffer,
}

/// Who computes the factors a shot is received with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShooterArg {
    /// A hemi-cube at the shooting patch (CPU).
    Hemicube,
    /// Analytic factors from each element to the shooter (see --visibility).
    Receiver,
    /// The shooting patch's hemi-cube drawn on the GPU (wgpu; batched, the
    /// elements resident on the device). Not with --adaptive.
    Gpu,
}

impl ShooterArg {
    fn name(self) -> &'static str {
        match self {
            ShooterArg::Hemicube => "hemicube",
            ShooterArg::Receiver => "receiver",
            ShooterArg::Gpu => "gpu",
        }
    }
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A TOML scene file; or use --builtin.
    pub scene: Option<PathBuf>,
    /// A built-in scene: cornell-box, cornell-box-mitsuba.
    #[arg(long, conflicts_with = "scene")]
    pub builtin: Option<String>,
    /// Stop when the unshot power falls below this fraction of the initial.
    #[arg(long, default_value_t = 0.01)]
    pub stop: f64,
    /// Stop after this many shots in total (counting a resumed run's).
    #[arg(long)]
    pub max_shots: Option<u64>,
    /// Stop after this many seconds of this run.
    #[arg(long)]
    pub time: Option<f64>,
    /// Hemi-cube resolution R (top face R x R pixels).
    #[arg(long, short = 'r', default_value_t = 150)]
    pub resolution: u32,
    /// Splits every scene polygon into K x K shooting patches.
    #[arg(long, default_value_t = 1)]
    pub subdivide: u32,
    /// Splits patches further until none is larger than this area.
    #[arg(long)]
    pub patch_area: Option<f64>,
    /// Splits every patch into K x K receiving elements.
    #[arg(long, default_value_t = 1)]
    pub elements: u32,
    /// How shots are received.
    #[arg(long, value_enum, default_value_t = ShooterArg::Hemicube)]
    pub shooter: ShooterArg,
    /// The same as --shooter receiver.
    #[arg(long, conflicts_with = "shooter")]
    pub receiver_side: bool,
    /// Visibility for --receiver-side.
    #[arg(long, value_enum, default_value_t = VisibilityArg::Ray)]
    pub visibility: VisibilityArg,
    /// Adaptive subdivision: after each shot, neighbouring elements of a
    /// patch whose radiosities differ by more than this fraction (of the
    /// larger, in any band) are split into four, and the shot re-evaluated.
    #[arg(long, value_name = "THRESHOLD")]
    pub adaptive: Option<f64>,
    /// With --adaptive: split at most this many times below an initial
    /// element.
    #[arg(long, default_value_t = 3, requires = "adaptive")]
    pub adaptive_depth: u8,
    /// Writes the solver state here (atomically) every --checkpoint-every
    /// seconds and when the run stops.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    #[arg(long, default_value_t = 60.0)]
    pub checkpoint_every: f64,
    /// Continues from a checkpoint of the same scene and options.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Convergence log (CSV: shots, seconds, unshot fraction); an SVG plot
    /// is written beside it.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Output files: .vtu, .ply, .exr, .png (repeat for several).
    #[arg(long, short)]
    pub output: Vec<PathBuf>,
    /// Image size for .exr/.png (default: the scene camera's).
    #[arg(long, requires = "height")]
    pub width: Option<u32>,
    #[arg(long, requires = "width")]
    pub height: Option<u32>,
    #[command(flatten)]
    pub serve: ServeArgs,
    #[command(flatten)]
    pub common: Common,
}

fn validate(args: &Args) -> Result<()> {
    if args.scene.is_none() && args.builtin.is_none() {
        return Err(bad_input_msg("give a scene file or --builtin NAME (see --help)"));
    }
    if !(args.stop.is_finite() && (0.0..1.0).contains(&args.stop)) {
        return Err(bad_input_msg(format!("--stop {}: give a fraction in [0, 1)", args.stop)));
    }
    for (flag, k) in [("--subdivide", args.subdivide), ("--elements", args.elements)] {
        if k == 0 || k > 1000 {
            return Err(bad_input_msg(format!("{flag} {k}: give a number from 1 to 1000")));
        }
    }
    let positive = |flag: &str, v: Option<f64>| match v.filter(|v| !(v.is_finite() && *v > 0.0)) {
        Some(v) => Err(bad_input_msg(format!("{flag} {v}: give a positive number"))),
        None => Ok(()),
    };
    positive("--patch-area", args.patch_area)?;
    positive("--adaptive", args.adaptive)?;
    if !(1..=8).contains(&args.adaptive_depth) {
        return Err(bad_input_msg(format!("--adaptive-depth {}: give 1 to 8", args.adaptive_depth)));
    }
    positive("--time", args.time)?;
    positive("--checkpoint-every", Some(args.checkpoint_every))?;
    if let Some(bad) = args.output.iter().find(|p| !output::known_extension(p)) {
        return Err(bad_input_msg(format!(
            "{}: unknown output format; use .vtu, .ply, .exr or .png",
            bad.display()
        )));
    }
    if shooter(args) == ShooterArg::Gpu && args.adaptive.is_some() {
        return Err(bad_input_msg("--adaptive works with the CPU shooters only; drop it or --shooter gpu"));
    }
    if let Some(log) = args.log.as_ref().filter(|p| p.extension().is_none_or(|e| e != "csv")) {
        return Err(bad_input_msg(format!("--log {}: the log is a .csv file", log.display())));
    }
    Ok(())
}

/// The shooter asked for (--receiver-side is --shooter receiver).
fn shooter(args: &Args) -> ShooterArg {
    if args.receiver_side { ShooterArg::Receiver } else { args.shooter }
}

/// The scene the arguments name, with the camera resized if asked.
fn load(args: &Args) -> Result<Scene> {
    let scene = match (&args.scene, &args.builtin) {
        (Some(path), _) => scene::load_scene(path).input()?,
        (None, Some(name)) => scene::builtin_scene(name).input()?,
        (None, None) => return Err(bad_input_msg("no scene given")),
    };
    match (args.width, args.height) {
        (Some(w), Some(h)) => {
            let camera = scene.camera().with_size(w, h).input()?;
            Ok(scene.with_camera(camera))
        }
        _ => Ok(scene),
    }
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    args.common.thread_pool()?;
    let svg = args.log.as_ref().map(|p| p.with_extension("svg"));
    let outputs = args.output.iter().chain(&args.log).chain(&svg).chain(&args.checkpoint);
    crate::preflight::writable(outputs.map(|p| p.as_path()))?;
    let scene = load(&args)?;
    if args.output.iter().any(|p| output::is_image(p)) {
        crate::preflight::image(scene.camera().width(), scene.camera().height(), 1)?;
    }
    let DiffuseOptics { reflectance, emission, warnings } = DiffuseOptics::of(&scene);
    let subdivision = Subdivision { factor: args.subdivide, max_area: args.patch_area };
    crate::preflight::subdivision(
        scene.mesh(),
        subdivision,
        args.elements,
        "--subdivide/--patch-area/--elements",
    )?;
    let patches = scene.mesh().subdivided(subdivision);
    let elements = Subdivision { factor: args.elements, max_area: None };
    let system = RadiosityScene::new(patches, elements, &reflectance, &emission).input()?;
    if !args.common.quiet {
        warnings.iter().for_each(|w| eprintln!("warning: {w}"));
    }
    let hemicube =
        HemicubeOptions { resolution: args.resolution, coherence: Coherence::default(), grid_cells: None };
    let preview = || Preview::start(&args.serve, None);
    if shooter(&args) == ShooterArg::Gpu {
        let gpu = GpuOptions { resolution: args.resolution, mode: GpuMode::Batched, batch: None };
        let ctx = GpuContext::new().map_err(gpu_error)?;
        let (resumed, saved) = match &args.resume {
            Some(path) => read_checkpoint(path, &system).map(|(scene, state)| (Some(scene), Some(state)))?,
            None => (None, None),
        };
        let elements = resumed.as_ref().unwrap_or(&system);
        let shooter = GpuShooter::new(elements, ctx, gpu).map_err(gpu_error)?;
        let mut prr = ProgressiveRefinement::new(elements, &shooter);
        if let (Some(state), Some(path)) = (saved, &args.resume) {
            state
                .check_options(&prr.state().options)
                .map_err(|e| bad_input_msg(format!("{}: {e}", path.display())))?;
            prr = ProgressiveRefinement::resume(elements, &shooter, state);
        }
        let solver = Solver::Progressive { scene: elements, prr: Box::new(prr) };
        return solve(&args, &scene, &system, solver, preview()?.as_ref());
    }
    let kind = match (shooter(&args), args.visibility) {
        (ShooterArg::Receiver, VisibilityArg::Ray) => {
            ShooterKind::Receiver(ReceiverVisibility::Ray, hemicube)
        }
        (ShooterArg::Receiver, VisibilityArg::ItemBuffer) => {
            ShooterKind::Receiver(ReceiverVisibility::ItemBuffer, hemicube)
        }
        _ => ShooterKind::Hemicube(hemicube),
    };
    let adaptive =
        args.adaptive.map(|threshold| AdaptiveOptions { threshold, max_depth: args.adaptive_depth });
    // Build the shooter once up front, so bad options fail before any work.
    kind.build(&system).input()?;
    let prr = match &args.resume {
        Some(path) => {
            let (scene, state) = read_checkpoint(path, &system)?;
            AdaptiveRefinement::resume(scene, kind, adaptive, state)
                .map_err(|e| bad_input_msg(format!("{}: {e}", path.display())))?
        }
        None => AdaptiveRefinement::new(system.clone(), kind, adaptive),
    };
    solve(&args, &scene, &system, Solver::Adaptive(Box::new(prr)), preview()?.as_ref())
}

/// What a run drives: radiant's adaptive solver with one of its own
/// shooters, or plain progressive refinement with the GPU shooter (which
/// the adaptive solver, rebuilding radiant's shooters, cannot hold).
enum Solver<'s> {
    Adaptive(Box<AdaptiveRefinement>),
    Progressive { scene: &'s RadiosityScene, prr: Box<ProgressiveRefinement<'s, GpuShooter<'s>>> },
}

impl Solver<'_> {
    fn scene(&self) -> &RadiosityScene {
        match self {
            Solver::Adaptive(a) => a.scene(),
            Solver::Progressive { scene, .. } => scene,
        }
    }

    fn state(&self) -> &ProgressiveState {
        match self {
            Solver::Adaptive(a) => a.state(),
            Solver::Progressive { prr, .. } => prr.state(),
        }
    }

    /// Shoots until `rule` or `observe` (after every shot) says stop.
    fn run(
        &mut self,
        rule: &StopRule,
        mut observe: impl FnMut(&ShotReport, &RadiosityScene, &ProgressiveState) -> Flow,
    ) -> Result<StopReason, AdaptiveError> {
        match self {
            Solver::Adaptive(a) => a.run(rule, observe),
            Solver::Progressive { scene, prr } => {
                Ok(prr.run(rule, |report, state| observe(report, scene, state)))
            }
        }
    }
}

/// Reads and checks a checkpoint; any problem is bad input naming the file.
fn read_checkpoint(path: &Path, base: &RadiosityScene) -> Result<(RadiosityScene, ProgressiveState)> {
    let bytes = radiant::io::input::read(path)
        .map_err(|e| bad_input_msg(format!("{}: cannot read: {e}", path.display())))?;
    ProgressiveState::from_bytes(&bytes, base).map_err(|e| bad_input_msg(format!("{}: {e}", path.display())))
}

/// Writes a checkpoint atomically, after checking that the bytes decode to
/// the same state and elements, so a good file is never replaced by a
/// broken one.
fn write_checkpoint(
    path: &Path,
    state: &ProgressiveState,
    scene: &RadiosityScene,
    base: &RadiosityScene,
) -> Result<()> {
    let same = |bytes: &[u8]| {
        ProgressiveState::from_bytes(bytes, base)
            .is_ok_and(|(s, decoded)| &decoded == state && s.elements() == scene.elements())
    };
    Ok(radiant::io::write_verified(path, &state.to_bytes(scene), same)?)
}

fn solve(
    args: &Args,
    scene: &Scene,
    base: &RadiosityScene,
    mut prr: Solver<'_>,
    preview: Option<&Preview>,
) -> Result<()> {
    let rule = StopRule { unshot_fraction: args.stop, max_shots: args.max_shots, max_seconds: args.time };
    let mut log = vec![ShotReport {
        shots: prr.state().shots,
        patch: 0,
        unshot_fraction: prr.state().unshot_fraction(prr.scene()),
        seconds: 0.0,
    }];
    let start = Instant::now();
    let mut last_checkpoint = Instant::now();
    if let Some(p) = preview {
        p.begin_radiosity(*scene.camera(), radiant::render::Filter::default());
    }
    let bar = crate::progress::Bar::radiosity(args.common.quiet);
    let reason = prr.run(&rule, |report, system, state| {
        log.push(*report);
        let flow = bar.shot(report, args.stop);
        if let Some(path) = &args.checkpoint
            && last_checkpoint.elapsed().as_secs_f64() >= args.checkpoint_every
        {
            // A checkpoint that cannot be written (a full disk) does not
            // end the run: it goes on, and its outputs are still written.
            if let Err(e) = write_checkpoint(path, state, system, base) {
                crate::render_checkpoint::warn_unsaved(&e);
            }
            last_checkpoint = Instant::now();
        }
        let user_stop = preview.is_some_and(|p| p.shot(report, system, state) != Gate::Go);
        if flow == Flow::Stop || user_stop { Flow::Stop } else { Flow::Continue }
    });
    bar.finish();
    let reason = reason?;
    let seconds = start.elapsed().as_secs_f64();
    let (system, state) = (prr.scene(), prr.state());
    if let Some(p) = preview {
        p.radiosity_frame(system, state, true);
    }
    let interrupted = reason == StopReason::Interrupted && !preview.is_some_and(Preview::ended_by_user);
    let checkpoint = match (&args.checkpoint, interrupted) {
        (Some(path), _) => Some(path.clone()),
        (None, true) => Some(PathBuf::from(DEFAULT_CHECKPOINT)),
        (None, false) => None,
    };
    let checkpoint = checkpoint.filter(|path| {
        let written = write_checkpoint(path, state, system, base);
        written.as_ref().inspect_err(|e| crate::render_checkpoint::warn_unsaved(e)).is_ok()
    });
    let display = output::Display::new(
        CellMesh::welded(system.elements()),
        system.bands(),
        state.radiosity.clone(),
        state.display_radiosity(system),
    );
    for path in &args.output {
        output::write(path, &display, scene.camera())?;
    }
    if let Some(path) = &args.log {
        output::write_log(path, &log)?;
    }
    let summary = Summary::new(system, state, reason, seconds, args, checkpoint.as_deref());
    summary.print(args.common.json, args.common.quiet)?;
    preview.iter().for_each(|p| p.finish());
    if interrupted {
        let resume =
            checkpoint.as_deref().map_or(" were written, but no checkpoint could be".to_string(), |c| {
                let c = c.display();
                format!(" and the checkpoint {c} were written; resume with the same options and --resume {c}")
            });
        return Err(Stopped(format!("interrupted after {} shots; outputs{resume}", state.shots)).into());
    }
    Ok(())
}

/// Power bookkeeping of the solution so far (W, summed over bands).
#[derive(serde::Serialize)]
struct Energy {
    /// Σ_p A_p E_p.
    emitted: f64,
    /// Σ_e A_e (1 - ρ_e)/ρ_e (B_e - E_e) over elements with ρ_e > 0.
    absorbed_by_reflectors: f64,
    /// Σ_p A_p ΔB_p, still to shoot.
    unshot: f64,
    /// (emitted - absorbed - unshot) / emitted: what left through openings,
    /// fell on black surfaces, or was lost to the factors' closure error.
    unaccounted_fraction: f64,
}

fn energy(system: &RadiosityScene, state: &ProgressiveState) -> Energy {
    let bands = system.bands();
    let elements = system.elements().patches();
    let patches = system.patches().patches();
    let emitted: f64 =
        (0..patches.len()).map(|p| patches[p].area * system.emission(p).iter().sum::<f64>()).sum();
    let mut absorbed = 0.0;
    for (e, x) in elements.iter().enumerate() {
        let emission = system.emission(system.patch_of(e));
        for (b, rho) in system.reflectance(e).iter().enumerate() {
            if *rho > 0.0 {
                absorbed += x.area * (1.0 - rho) / rho * (state.radiosity[e * bands + b] - emission[b]);
            }
        }
    }
    let unshot: f64 = (0..patches.len()).map(|p| state.unshot_power(system, p)).sum();
    let unaccounted_fraction = if emitted > 0.0 { (emitted - absorbed - unshot) / emitted } else { 0.0 };
    Energy { emitted, absorbed_by_reflectors: absorbed, unshot, unaccounted_fraction }
}

#[derive(serde::Serialize)]
struct Summary {
    shots: u64,
    unshot_fraction: f64,
    seconds: f64,
    stop_reason: String,
    patches: usize,
    elements: usize,
    bands: usize,
    shooter: &'static str,
    resolution: u32,
    threads: usize,
    /// The solver options that change the numbers (a checkpoint is tied to them).
    options: String,
    energy: Energy,
    checkpoint: Option<String>,
    outputs: Vec<String>,
}

impl Summary {
    fn new(
        system: &RadiosityScene,
        state: &ProgressiveState,
        reason: StopReason,
        seconds: f64,
        args: &Args,
        checkpoint: Option<&Path>,
    ) -> Summary {
        Summary {
            shots: state.shots,
            unshot_fraction: state.unshot_fraction(system),
            seconds,
            stop_reason: format!("{reason:?}"),
            patches: system.patches().patches().len(),
            elements: system.elements().patches().len(),
            bands: system.bands(),
            shooter: shooter(args).name(),
            resolution: args.resolution,
            threads: rayon::current_num_threads(),
            energy: energy(system, state),
            options: state.options.clone(),
            checkpoint: checkpoint.map(|p| p.display().to_string()),
            outputs: args.output.iter().map(|p| p.display().to_string()).collect(),
        }
    }

    fn print(&self, json: bool, quiet: bool) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        }
        if quiet {
            return Ok(());
        }
        eprintln!(
            "{} patches, {} elements: {} shots in {:.3} s, unshot {:.3e} ({}, {} shooter, R = {})",
            self.patches,
            self.elements,
            self.shots,
            self.seconds,
            self.unshot_fraction,
            self.stop_reason,
            self.shooter,
            self.resolution
        );
        let e = &self.energy;
        eprintln!(
            "energy: emitted {:.6e} W, absorbed by reflectors {:.6e} W, unshot {:.6e} W, unaccounted {:.3e}",
            e.emitted, e.absorbed_by_reflectors, e.unshot, e.unaccounted_fraction
        );
        for o in self.outputs.iter().chain(&self.checkpoint) {
            eprintln!("wrote {o}");
        }
        Ok(())
    }
}
