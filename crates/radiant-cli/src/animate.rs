//! `radiant animate`: an animated scene solved frame by frame with
//! progressive refinement radiosity, each frame starting from the previous
//! frame's solution and shooting only the change (or from scratch, for
//! comparison), optionally filtered over time; every frame written as a
//! PNG or EXR image, the element radiosities drawn (`--integrator
//! radiosity`) or rendered by the progressive multi-pass method with the
//! frame's solution as its radiosity pass (`--integrator pmm`). Interruptible (Ctrl-C, exit 130) and resumable at the
//! first frame not written.

mod frames;

use crate::Common;
use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::radiosity::output::{self, Display};
use anyhow::Result;
use frames::{Checkpoint, FramePattern, FrameRange};
use radiant::animation::{
    AnimatedScene, FilterKind, FrameReport, PosedSystem, Sequence, SequenceOptions, Start, TemporalFilter,
    builtin_animation, load_animated,
};
use radiant::formfactor::hemicube::{Coherence, HemicubeOptions};
use radiant::geom::Subdivision;
use radiant::io::CellMesh;
use radiant::material::Rgb;
use radiant::progress::Flow;
use radiant::radiosity::{DiffuseOptics, RadiositySettings};
use radiant::radiosity::{StopReason, StopRule};
use radiant::render::Filter;
use radiant::render::pmm::{GivenRadiosity, PmmSettings, PrrStop, render_with_radiosity};
use radiant::render::{Budget, Integrator, Observer, RenderOptions};
use radiant::render::{Camera, Image};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  radiant animate --builtin cornell-slide -o frames/%04d.png
  radiant animate scene.toml --frames 0..48 --fps 24 -o out/%03d.exr
  radiant animate --builtin cornell-slide --filter gaussian --filter-width 1.5 -o f/%04d.png
  radiant animate --builtin cornell-slide --from-scratch --json -o f/%04d.png
  radiant animate --builtin cornell-slide -o f/%04d.png --resume
  ffmpeg -framerate 24 -i f/%04d.png -pix_fmt yuv420p slide.mp4   (a video, where ffmpeg is installed)";

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    None,
    /// Mean over 2r + 1 frames centred on each (r = --filter-width, default 1).
    Box,
    /// Gaussian weights of deviation --filter-width frames (default 1), cut at 3 deviations.
    Gaussian,
    /// y = a x + (1 - a) y_previous, a = --filter-width (default 0.5); no look-ahead.
    Exponential,
}

/// Where the temporal filter runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterSpace {
    /// On element radiosities: each element follows its object (motion
    /// compensated).
    Elements,
    /// On image pixels: a fixed place on the screen (not motion compensated).
    Pixels,
}

/// How each frame's image is made from its radiosity solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AnimateIntegrator {
    /// The element radiosities, Gouraud shaded.
    Radiosity,
    /// The progressive multi-pass method (as `render --integrator pmm`),
    /// the frame's solution being its radiosity pass.
    Pmm,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A TOML scene file with [[animation]] keyframes, or a .gltf/.glb file
    /// with node animations; or use --builtin.
    pub scene: Option<PathBuf>,
    /// A built-in animated scene: cornell-slide.
    #[arg(long, conflicts_with = "scene")]
    pub builtin: Option<String>,
    /// Frame files: a .png or .exr path with %d or %0Nd for the frame number.
    #[arg(long, short)]
    pub output: PathBuf,
    /// Frames A..B, both included (default: 0 to the frame of the last key).
    #[arg(long)]
    pub frames: Option<String>,
    /// Frames per second: frame k shows the scene at t = k / fps.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f64,
    /// Per frame: stop when the unshot power falls below this fraction of
    /// the emitted power.
    #[arg(long, default_value_t = 0.01)]
    pub stop: f64,
    /// Per frame: at most this many shots.
    #[arg(long)]
    pub max_shots: Option<u64>,
    /// Per frame: at most this many seconds of shooting.
    #[arg(long)]
    pub time: Option<f64>,
    /// Hemi-cube resolution R (top face R x R pixels).
    #[arg(long, short = 'r', default_value_t = 150)]
    pub resolution: u32,
    /// Splits every scene polygon into K x K shooting patches.
    #[arg(long, default_value_t = 4)]
    pub subdivide: u32,
    /// Splits patches further until none is larger than this area.
    #[arg(long)]
    pub patch_area: Option<f64>,
    /// Splits every patch into K x K receiving elements.
    #[arg(long, default_value_t = 2)]
    pub elements: u32,
    /// What draws each frame: its radiosity solution, or the multi-pass
    /// method on that solution (--filter-space pixels for filters).
    #[arg(long, value_enum, default_value_t = AnimateIntegrator::Radiosity)]
    pub integrator: AnimateIntegrator,
    /// Pmm: caustic photons traced from the sources per frame.
    #[arg(long, default_value_t = 262_144)]
    pub photons: u64,
    /// Pmm: no low-frequency pass (path-traced indirect light).
    #[arg(long)]
    pub no_low_frequency: bool,
    /// Solves every frame from scratch instead of from the previous one.
    #[arg(long)]
    pub from_scratch: bool,
    /// Temporal filter of the frames.
    #[arg(long, value_enum, default_value_t = FilterArg::None)]
    pub filter: FilterArg,
    /// The filter's parameter: box radius (frames), gaussian deviation
    /// (frames) or exponential weight.
    #[arg(long)]
    pub filter_width: Option<f64>,
    #[arg(long, value_enum, default_value_t = FilterSpace::Elements)]
    pub filter_space: FilterSpace,
    /// Most MiB of form-factor rows kept per frame for the next frame's update.
    #[arg(long, default_value_t = 512)]
    pub cache_mib: usize,
    /// The sequence's checkpoint (the last frame written and its solution),
    /// rewritten after every frame and kept (so a finished sequence can be
    /// extended with --resume); default: animate.ckpt beside the frames.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Continues an interrupted (or shorter) sequence at the frame after
    /// its checkpoint's (same scene and options; no --filter).
    #[arg(long)]
    pub resume: bool,
    /// Image size (default: the scene camera's).
    #[arg(long, requires = "height")]
    pub width: Option<u32>,
    #[arg(long, requires = "width")]
    pub height: Option<u32>,
    #[command(flatten)]
    pub common: Common,
}

fn filter_kind(args: &Args) -> Result<FilterKind> {
    let width = args.filter_width;
    let kind = match args.filter {
        FilterArg::None => FilterKind::None,
        FilterArg::Box => {
            let r = width.unwrap_or(1.0);
            if !(r >= 0.0 && r.fract() == 0.0) {
                return Err(bad_input_msg(format!(
                    "--filter-width {r}: a box radius is a whole number of frames"
                )));
            }
            FilterKind::Box { radius: r as usize }
        }
        FilterArg::Gaussian => FilterKind::Gaussian { sigma: width.unwrap_or(1.0) },
        FilterArg::Exponential => FilterKind::Exponential { alpha: width.unwrap_or(0.5) },
    };
    kind.check().map_err(|e| bad_input_msg(format!("--filter {e}")))?;
    Ok(kind)
}

fn validate(args: &Args) -> Result<()> {
    if args.scene.is_none() && args.builtin.is_none() {
        return Err(bad_input_msg("give a scene file or --builtin NAME (see --help)"));
    }
    if !(args.stop.is_finite() && (0.0..1.0).contains(&args.stop)) {
        return Err(bad_input_msg(format!("--stop {}: give a fraction in [0, 1)", args.stop)));
    }
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 1000.0) {
        return Err(bad_input_msg(format!("--fps {}: give more than 0 and at most 1000", args.fps)));
    }
    for (flag, k) in [("--subdivide", args.subdivide), ("--elements", args.elements)] {
        if k == 0 || k > 1000 {
            return Err(bad_input_msg(format!("{flag} {k}: give a number from 1 to 1000")));
        }
    }
    for (flag, v) in [("--patch-area", args.patch_area), ("--time", args.time)] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad_input_msg(format!("{flag} {v}: give a positive number")));
        }
    }
    if args.integrator == AnimateIntegrator::Pmm
        && args.filter != FilterArg::None
        && args.filter_space == FilterSpace::Elements
    {
        return Err(bad_input_msg(
            "--integrator pmm draws pixels, not elements: filter them with --filter-space pixels",
        ));
    }
    if args.resume && args.filter != FilterArg::None {
        return Err(bad_input_msg(
            "--resume works without --filter (the filter's window is not checkpointed)",
        ));
    }
    Ok(())
}

/// The animated scene the arguments name, with the camera resized if asked.
fn load(args: &Args) -> Result<AnimatedScene> {
    let mut animated = match (&args.scene, &args.builtin) {
        (Some(path), _) => {
            let (animated, warnings) = load_animated(path).input()?;
            if !args.common.quiet {
                warnings.iter().for_each(|w| eprintln!("warning: {w}"));
            }
            animated
        }
        (None, Some(name)) => builtin_animation(name).ok_or_else(|| {
            let names = radiant::animation::BUILTIN_ANIMATIONS.join(", ");
            bad_input_msg(format!("unknown built-in animation {name:?}; valid names: {names}"))
        })?,
        (None, None) => return Err(bad_input_msg("no scene given")),
    };
    if let (Some(w), Some(h)) = (args.width, args.height) {
        let camera = animated.scene.camera().with_size(w, h).input()?;
        animated.scene = animated.scene.with_camera(camera);
    }
    Ok(animated)
}

/// One frame's summary (JSON).
#[derive(serde::Serialize)]
struct FrameSummary {
    frame: i64,
    time: f64,
    shots: u64,
    rows_rasterised: usize,
    reshot_patches: Option<usize>,
    /// Still patches re-shot through windowed rows, and the elements their
    /// hemi-cubes drew.
    windowed_patches: Option<usize>,
    windowed_elements: Option<usize>,
    unshot_fraction: f64,
    seconds: f64,
    stop_reason: String,
}

impl FrameSummary {
    fn new(frame: i64, r: &FrameReport) -> FrameSummary {
        FrameSummary {
            frame,
            time: r.time,
            shots: r.shots,
            rows_rasterised: r.rows_rasterised,
            reshot_patches: r.update.map(|u| u.reshot_patches),
            windowed_patches: r.update.map(|u| u.windowed_patches),
            windowed_elements: r.update.map(|u| u.windowed_elements),
            unshot_fraction: r.unshot_fraction,
            seconds: r.seconds,
            stop_reason: format!("{:?}", r.reason),
        }
    }
}

#[derive(serde::Serialize)]
struct Summary {
    frames_written: usize,
    first: i64,
    last: i64,
    patches: usize,
    elements: usize,
    start: &'static str,
    filter: String,
    seconds: f64,
    shots: u64,
    rows_rasterised: usize,
    per_frame: Vec<FrameSummary>,
}

/// A frame solved and waiting for its filter: what its image needs.
struct Solved {
    frame: i64,
    /// The frame rendered by the multi-pass method (`--integrator pmm`).
    pmm: Option<Image>,
    cells: CellMesh,
    bands: usize,
    camera: Camera,
    radiosity: Vec<f64>,
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    let filter = filter_kind(&args)?;
    let pattern = FramePattern::parse(&args.output)?;
    args.common.thread_pool()?;
    let animated = load(&args)?;
    let range = match &args.frames {
        Some(text) => FrameRange::parse(text)?,
        None => FrameRange::until(animated.animation.end(), args.fps),
    };
    let checkpoint_path = args.checkpoint.clone().unwrap_or_else(|| pattern.beside("animate.ckpt"));
    crate::preflight::writable([pattern.path(range.first).as_path(), checkpoint_path.as_path()])?;
    let camera = animated.scene.camera();
    crate::preflight::image(camera.width(), camera.height(), 1)?;
    let DiffuseOptics { reflectance, emission, warnings } = DiffuseOptics::of(&animated.scene);
    let subdivision = Subdivision { factor: args.subdivide, max_area: args.patch_area };
    let flags = "--subdivide/--patch-area/--elements";
    crate::preflight::subdivision(animated.scene.mesh(), subdivision, args.elements, flags)?;
    let (patches, polygon_of_patch) = animated.scene.mesh().subdivided_with_parents(subdivision);
    let elements = Subdivision { factor: args.elements, max_area: None };
    let posed = PosedSystem::new(patches, elements, reflectance, emission).input()?;
    if !args.common.quiet {
        warnings.iter().for_each(|w| eprintln!("warning: {w}"));
    }
    let options = SequenceOptions {
        hemicube: HemicubeOptions {
            resolution: args.resolution,
            coherence: Coherence::default(),
            grid_cells: None,
        },
        stop: StopRule { unshot_fraction: args.stop, max_shots: args.max_shots, max_seconds: args.time },
        start: if args.from_scratch { Start::FromScratch } else { Start::Incremental },
        cache_bytes: args.cache_mib.saturating_mul(1 << 20),
    };
    let mut sequence = Sequence::new(&posed, &animated.animation, options).input()?;
    let checkpoint = Checkpoint { path: checkpoint_path, fps: args.fps };
    let first =
        if args.resume { checkpoint.resume(&mut sequence, &posed, &animated, range)? } else { range.first };
    let time_of = |frame: i64| frame as f64 / args.fps;
    let mut filter_state = TemporalFilter::new(filter);
    let mut waiting: VecDeque<Solved> = VecDeque::new();
    let start = Instant::now();
    let bar = crate::progress::Bar::new((range.last - first + 1) as usize, "frames", args.common.quiet);
    let mut per_frame = Vec::new();
    let mut written = 0;
    let mut stopped_at = None;
    for frame in first..=range.last {
        let report = sequence
            .solve(time_of(frame), |_, _| {
                if crate::progress::stop_requested() { Flow::Stop } else { Flow::Continue }
            })
            .input()?;
        if report.reason == StopReason::Interrupted {
            stopped_at = Some(frame);
            break;
        }
        per_frame.push(FrameSummary::new(frame, &report));
        let (system, state) = sequence.last().expect("a frame was just solved");
        let pmm = match args.integrator {
            AnimateIntegrator::Radiosity => None,
            AnimateIntegrator::Pmm => {
                let given = GivenRadiosity {
                    system: system.clone(),
                    polygon_of_patch: polygon_of_patch.clone(),
                    state: state.clone(),
                };
                match pmm_frame(&args, &animated, time_of(frame), &options, given)? {
                    Some(image) => Some(image),
                    None => {
                        stopped_at = Some(frame);
                        break;
                    }
                }
            }
        };
        let solved = Solved {
            frame,
            pmm,
            cells: CellMesh::welded(system.elements()),
            bands: system.bands(),
            camera: animated.camera_at(time_of(frame)).input()?,
            radiosity: state.display_radiosity(system),
        };
        written += emit(&args, &pattern, &mut filter_state, &mut waiting, Some(solved))?;
        if filter == FilterKind::None {
            checkpoint.write(frame, system, state);
        }
        radiant::progress::Progress::advance(&bar, (frame - first + 1) as usize, 0);
    }
    if stopped_at.is_none() {
        written += emit(&args, &pattern, &mut filter_state, &mut waiting, None)?;
    }
    bar.finish();
    let summary = Summary {
        frames_written: written,
        first,
        last: stopped_at.map_or(range.last, |f| f - 1),
        patches: posed.rest().patches().patches().len(),
        elements: posed.rest().elements().patches().len(),
        start: if args.from_scratch { "from-scratch" } else { "incremental" },
        filter: format!("{filter:?} on {:?}", args.filter_space).to_lowercase(),
        seconds: start.elapsed().as_secs_f64(),
        shots: per_frame.iter().map(|f| f.shots).sum(),
        rows_rasterised: per_frame.iter().map(|f| f.rows_rasterised).sum(),
        per_frame,
    };
    print_summary(&summary, &args)?;
    if let Some(frame) = stopped_at {
        let how = if filter == FilterKind::None {
            format!(
                "; continue with the same options and --resume (checkpoint {})",
                checkpoint.path.display()
            )
        } else {
            String::new()
        };
        return Err(
            Stopped(format!("interrupted in frame {frame}; {written} frames were written{how}")).into()
        );
    }
    Ok(())
}

/// Gives a solved frame (or, with `None`, the end of the sequence) to the
/// filter and writes the frames it hands back; returns how many.
fn emit(
    args: &Args,
    pattern: &FramePattern,
    filter: &mut TemporalFilter,
    waiting: &mut VecDeque<Solved>,
    solved: Option<Solved>,
) -> Result<usize> {
    let ready = match solved {
        Some(s) => {
            let (frame, values) = match args.filter_space {
                FilterSpace::Elements => (s.frame, s.radiosity.clone()),
                FilterSpace::Pixels => (s.frame, pixels(&render(&s, &s.radiosity)?)),
            };
            waiting.push_back(s);
            filter.push(frame, values)
        }
        None => filter.finish(),
    };
    let count = ready.len();
    for (frame, values) in ready {
        let position =
            waiting.iter().position(|s| s.frame == frame).expect("the filter hands back frames it took");
        let s = &waiting[position];
        let image = match args.filter_space {
            FilterSpace::Elements => render(s, &values)?,
            FilterSpace::Pixels => from_pixels(s.camera.width(), s.camera.height(), &values),
        };
        let path = pattern.path(frame);
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("exr") => radiant::io::write_exr(&path, &image)?,
            _ => radiant::io::write_png(&path, &image, 0.0)?,
        }
        // The filter keeps the values it still needs; the images of this
        // frame and those before it are done.
        while waiting.front().is_some_and(|w| w.frame <= frame) {
            waiting.pop_front();
        }
    }
    Ok(count)
}

/// The image of a frame's element values (display radiosity, W/m²), or
/// its multi-pass image.
fn render(s: &Solved, values: &[f64]) -> Result<Image> {
    if let Some(image) = &s.pmm {
        return Ok(image.clone());
    }
    let display = Display::new(s.cells.clone(), s.bands, values.to_vec(), values.to_vec());
    output::image(&display, &s.camera)
}

/// Stops a render when Ctrl-C is pressed.
struct Interruptible;

impl Observer for Interruptible {
    fn wave(&mut self, _: &radiant::render::Progress, _: &radiant::render::Film) -> Flow {
        if crate::progress::stop_requested() { Flow::Stop } else { Flow::Continue }
    }
}

/// The frame at `time` rendered by the multi-pass method on its solution
/// (`None`: interrupted). Its radiosity passes end at the sequence's stop
/// fraction, which the given solution meets: they add no shots.
fn pmm_frame(
    args: &Args,
    animated: &AnimatedScene,
    time: f64,
    sequence: &SequenceOptions,
    given: GivenRadiosity,
) -> Result<Option<Image>> {
    let scene = animated.at(time).input()?;
    let defaults = PmmSettings::default();
    let settings = PmmSettings {
        radiosity: RadiositySettings {
            hemicube: sequence.hemicube,
            patches: Subdivision { factor: args.subdivide, max_area: args.patch_area },
            elements: Subdivision { factor: args.elements, max_area: None },
            ..defaults.radiosity
        },
        prr_stop: PrrStop { unshot_fraction: args.stop, seconds: None },
        final_fraction: args.stop,
        photons: args.photons,
        low: if args.no_low_frequency { None } else { defaults.low },
        ..defaults
    };
    let options = RenderOptions {
        integrator: Integrator::Pmm(settings),
        budget: Budget::Samples(64),
        seed: 0,
        filter: Filter::default(),
    };
    let out = render_with_radiosity(&scene, given, &options, &mut Interruptible).input()?;
    Ok((!out.stopped).then(|| out.film.display_image()))
}

fn pixels(image: &Image) -> Vec<f64> {
    image.pixels.iter().flat_map(|p| p.to_array()).collect()
}

fn from_pixels(width: u32, height: u32, values: &[f64]) -> Image {
    let pixels = values.chunks_exact(3).map(|c| Rgb::new(c[0], c[1], c[2])).collect();
    Image { width, height, pixels }
}

fn print_summary(s: &Summary, args: &Args) -> Result<()> {
    if args.common.json {
        println!("{}", serde_json::to_string(s)?);
    }
    if !args.common.quiet {
        eprintln!(
            "{} frames ({}..{}) of {} patches, {} elements, {}: {} shots, {} hemi-cubes in {:.2} s ({})",
            s.frames_written,
            s.first,
            s.last,
            s.patches,
            s.elements,
            s.start,
            s.shots,
            s.rows_rasterised,
            s.seconds,
            s.filter
        );
    }
    Ok(())
}
