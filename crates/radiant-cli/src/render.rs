//! `radiant render`: renders a scene (the built-in Cornell box by default)
//! to EXR and PNG.
//!
//! Flags become a validated [`Plan`] before anything is rendered, so bad
//! input (an unknown scene, a zero-size image, a bad camera, a missing
//! mesh, an output that cannot be written) exits with code 2 and leaves no
//! image behind. Images are written atomically: at the end, every
//! `--progress-every` seconds, and once more when Ctrl-C stops the render
//! (exit code 130, the image so far kept, with a checkpoint that
//! `--resume` continues to the image of an uninterrupted render).

use crate::Common;
use crate::camera::CameraArgs;
use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::render_checkpoint::{DEFAULT_CHECKPOINT, Key};
use crate::render_output::{Outputs, Summary, writable_dir, write_text};
use crate::render_watch::Watch;
use crate::scene_args::{SceneArgs, print_warnings};
use crate::serve::{Preview, ServeArgs};
use anyhow::Result;
use radiant::render::{Integrator, RenderOptions, RenderScene, Start, render_scene};
use radiant::scene::{self, RenderHints, Scene};
use radiant_cli::render_request::{GsiiRequest, PmmRequest, Prepared, RenderRequest, seconds, sized};
use std::path::PathBuf;
use std::time::Duration;

pub const EXAMPLES: &str = "Examples:
  radiant render                                   # built-in Cornell box -> radiant.exr + radiant.png
  radiant render --builtin cornell-box-mitsuba --spp 256 --output box    # box.exr + box.png
  radiant render scene.toml --time 10 --output scene.exr --stddev scene_sd.exr
  radiant render cornell_box.xml --accuracy 0.05 --min-spp 10 --max-spp 30
  radiant render matpreview.xml -D spp=16 --strict    # Mitsuba parameters; refuse what cannot be rendered
  radiant render bunny.ply --spp 32                   # bare meshes (PLY, STL, serialized) render grey
  radiant render --builtin cornell-box --write-scene box.toml          # export, no render
  radiant render --width 64 --height 64 --spp 16 --json --quiet
  radiant render model.obj --eye 0,1,5 --target 0,0.5,0 --fov 45 --spp 64
  radiant render room.glb --spp 64 --exposure 9.4     # glTF nits / candela -> W: see docs/scene-format.md
  radiant render --integrator radiosity --stop 0.001 --elements 3 --spp 16 --output box_rad
  radiant render --integrator radiosity --stop 0 --serve    # watch and interrupt it at http://127.0.0.1:8080/
  radiant render --integrator pmm --builtin pmm-room --time 30 --output room   # the 1991 test room
  radiant render --integrator gsii --builtin office --output office   # simplified radiosity, detailed view
  radiant render --integrator pmm --prr-stop 2s --accuracy 0.03 --serve          # watch each pass
  radiant render --spp 1024 --checkpoint box.ckpt --checkpoint-every 60 --output box
  radiant render --spp 1024 --checkpoint box.ckpt --checkpoint-every 60 --output box --resume box.ckpt
  radiant render --spp 4096 --resume box.ckpt --output box    # more samples on a finished render";

pub use radiant_cli::render_request::{FilterArg, IntegratorArg};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene file: radiant TOML (.toml), Mitsuba 3 XML (.xml), Wavefront
    /// OBJ with its MTL materials (.obj), glTF 2.0 (.gltf, .glb; its first
    /// camera, else a framing of the bounds), or a bare mesh (.ply, .stl,
    /// .serialized; grey, framed). The format is read from the content.
    /// Default: the built-in cornell-box.
    pub scene: Option<PathBuf>,
    /// A built-in scene: cornell-box, cornell-box-mitsuba, pmm-room (the 1991
    /// multi-pass test room), pmm-spot-wall (its Fig. 8), pmm-mirror-caustic
    /// (a spotlight reaching the floor only through a mirror),
    /// pmm-window-spot (its equivalent without the mirror), office and
    /// office-bright (the GSII paper's office, mean reflectance 0.41 and
    /// 0.56).
    #[arg(long, conflicts_with = "scene")]
    pub builtin: Option<String>,
    #[arg(long, value_enum, default_value_t = IntegratorArg::Path)]
    pub integrator: IntegratorArg,
    /// Samples per pixel (default: a Mitsuba file's sample_count, else 64).
    #[arg(long, conflicts_with_all = ["time", "accuracy"])]
    pub spp: Option<u32>,
    /// Renders for this many seconds (checked between sample waves).
    #[arg(long, conflicts_with = "accuracy")]
    pub time: Option<f64>,
    /// Per-pixel adaptive trials until the standard error of the pixel's
    /// luminance is below this fraction of it (the document used 0.05).
    #[arg(long)]
    pub accuracy: Option<f64>,
    /// With --accuracy: samples every pixel gets first.
    #[arg(long, default_value_t = 10, requires = "accuracy")]
    pub min_spp: u32,
    /// With --accuracy: samples no pixel goes beyond.
    #[arg(long, default_value_t = 30, requires = "accuracy")]
    pub max_spp: u32,
    /// Image width in pixels (default: the scene's); the field of view
    /// keeps its axis.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (default: the scene's).
    #[arg(long)]
    pub height: Option<u32>,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Seed of the per-pixel random streams (same seed, same image).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Longest path in segments (1: emitters only, 2: direct light;
    /// default: a Mitsuba file's max_depth, else 65).
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Pixel filter (default: a Mitsuba file's rfilter, else gaussian).
    #[arg(long, value_enum)]
    pub filter: Option<FilterArg>,
    /// PNG exposure in stops (the PNG shows radiance x 2^exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f64,
    /// Output image: F.exr (linear float), F.png (sRGB), F.npy (linear
    /// float32, height x width x 3), or a name without extension for both
    /// F.exr and F.png. May be repeated.
    #[arg(long, short, default_value = "radiant")]
    pub output: Vec<PathBuf>,
    /// Also writes the per-pixel standard error of the mean (EXR).
    #[arg(long)]
    pub stddev: Option<PathBuf>,
    /// Writes the images every S seconds while rendering.
    #[arg(long)]
    pub progress_every: Option<f64>,
    /// Radiosity: stop when the unshot power falls below this fraction of
    /// the initial.
    #[arg(long, default_value_t = 0.01)]
    pub stop: f64,
    /// Radiosity: largest shooting patch, as a fraction of the scene's
    /// bounding-box diagonal (patches are at most this squared in area).
    #[arg(long, default_value_t = 1.0 / 16.0)]
    pub patch_size: f64,
    /// Radiosity: splits every patch into K x K receiving elements.
    #[arg(long, default_value_t = 2)]
    pub elements: u32,
    /// Radiosity: mirrors and isotropic glossy surfaces reflect
    /// directionally (Hall & Rushmeier 1993) instead of by their diffuse
    /// part only; slower (their group shoots on one thread), and the
    /// camera image does not yet trace through them.
    #[arg(long)]
    pub directional: bool,
    /// Writes the render state here (atomically) every --checkpoint-every
    /// seconds and at the end; Ctrl-C writes one (here, else render.ckpt).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints.
    #[arg(long, default_value_t = 30.0, requires = "checkpoint")]
    pub checkpoint_every: f64,
    /// Continues a render from its checkpoint (same scene, size, seed,
    /// filter, depth and kind of budget; --spp or --time may grow).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Renders a scene without emitters unlit (black) instead of under the
    /// default uniform white environment.
    #[arg(long)]
    pub no_default_light: bool,
    /// Writes the scene (after --width/--height) as radiant TOML and exits
    /// without rendering.
    #[arg(long)]
    pub write_scene: Option<PathBuf>,
    /// Writes a built-in room (pmm-room, ...) as Mitsuba 3 XML with its
    /// own shapes (rectangle, cube, sphere, cylinder) and exits.
    #[arg(long, requires = "builtin")]
    pub write_mitsuba: Option<PathBuf>,
    #[command(flatten)]
    pub pmm: crate::render_pmm::PmmArgs,
    #[command(flatten)]
    pub gsii: crate::render_gsii::GsiiArgs,
    #[command(flatten)]
    pub scene_args: SceneArgs,
    #[command(flatten)]
    pub serve: ServeArgs,
    #[command(flatten)]
    pub shard: crate::shard::ShardArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Everything a render needs, checked.
pub struct Plan {
    pub scene: Scene,
    pub options: RenderOptions,
    pub outputs: Outputs,
    pub progress_every: Option<Duration>,
    pub checkpoint_every: Duration,
}

/// Loads the scene the arguments name (any format [`scene::load`] reads,
/// or a built-in), printing the loader's warnings, and applies
/// --width/--height.
fn load_scene(args: &Args) -> Result<(Scene, RenderHints)> {
    let (scene, hints) = match (&args.scene, &args.builtin) {
        (Some(path), _) => {
            let loaded = scene::load(path, &args.scene_args.options()).input()?;
            print_warnings(&loaded.warnings, args.common.quiet);
            (loaded.scene, loaded.hints)
        }
        (None, name) => {
            (scene::builtin_scene(name.as_deref().unwrap_or("cornell-box")).input()?, RenderHints::default())
        }
    };
    let scene = with_camera_flags(scene, args)?;
    Ok((sized(scene, args.width, args.height)?, hints))
}

/// The scene with --eye/--target/--up/--fov replacing its camera's.
fn with_camera_flags(scene: Scene, args: &Args) -> Result<Scene> {
    let camera = args.camera.apply(scene.camera())?;
    Ok(scene.with_camera(camera))
}

/// The flags as the options every front end builds.
fn request(args: &Args) -> RenderRequest {
    let p = &args.pmm;
    RenderRequest {
        integrator: args.integrator,
        spp: args.spp,
        time: args.time,
        accuracy: args.accuracy,
        min_spp: args.min_spp,
        max_spp: args.max_spp,
        seed: args.seed,
        max_depth: args.max_depth,
        filter: args.filter,
        default_light: !args.no_default_light,
        stop: args.stop,
        patch_size: args.patch_size,
        elements: args.elements,
        directional: args.directional,
        pmm: PmmRequest {
            prr_stop: p.prr_stop.clone(),
            prr_final: p.prr_final,
            source_threshold: p.source_threshold,
            photons: p.photons,
            neighbours: p.neighbours,
            low_frequency: !p.no_low_frequency,
        },
        gsii: GsiiRequest { simplify: args.gsii.simplify.values(), r_close: args.gsii.r_close },
    }
}

fn plan(args: &Args) -> Result<Plan> {
    let (scene, hints) = load_scene(args)?;
    let Prepared { scene, options, warning } = request(args).prepare(scene, &hints)?;
    if let (Some(w), false) = (warning, args.common.quiet) {
        eprintln!("radiant: warning: {w}");
    }
    if !args.exposure.is_finite() {
        return Err(bad_input_msg("--exposure must be a finite number of stops"));
    }
    let progress_every = args.progress_every.map(|s| seconds("progress-every", s)).transpose()?;
    let checkpoint_every = seconds("checkpoint-every", args.checkpoint_every)?;
    if let Some(path) = &args.checkpoint {
        writable_dir(path)?;
    }
    let outputs = match args.shard.shard {
        Some(_) => Outputs::default(), // the part is written instead
        None => Outputs::from_args(args)?,
    };
    Ok(Plan { scene, options, outputs, progress_every, checkpoint_every })
}

pub fn run(args: Args) -> Result<()> {
    args.common.thread_pool()?;
    if let Some(path) = &args.write_scene {
        writable_dir(path)?;
        let (scene, _) = load_scene(&args)?;
        write_text(path, &scene::write_scene(&scene))?;
        if !args.common.quiet {
            eprintln!("wrote {}", path.display());
        }
        return Ok(());
    }
    if let Some(path) = &args.write_mitsuba {
        writable_dir(path)?;
        let name = args.builtin.as_deref().unwrap_or_default();
        let recipe = scene::pmm_recipe(name).ok_or_else(|| {
            bad_input_msg(format!(
                "--write-mitsuba: {name} is not a room built from shapes (give one of {})",
                scene::PMM_ROOMS.join(", ")
            ))
        })?;
        write_text(path, &recipe.mitsuba_xml(args.spp.unwrap_or(64)))?;
        if !args.common.quiet {
            eprintln!("wrote {}", path.display());
        }
        return Ok(());
    }
    let target = crate::render_shard::target(&args)?;
    let plan = plan(&args)?;
    if let Some(target) = target {
        return crate::render_shard::run(&args, &plan, target);
    }
    let key = Key::new(&RenderScene::new(&plan.scene), &plan.options);
    let from = args.resume.as_ref().map(|path| key.read(path)).transpose()?;
    let preview = Preview::start(&args.serve, args.accuracy)?;
    let mut watch = Watch::new(
        args.common.quiet,
        preview.as_ref(),
        &plan.outputs,
        (*plan.scene.camera(), plan.options.filter),
    );
    watch.exposure = args.exposure;
    watch.progress_every = plan.progress_every;
    watch.checkpoint = args.checkpoint.as_ref().map(|path| (path, &key, plan.checkpoint_every));
    watch.stop_fraction = stop_fraction(&plan.options);
    let result = render_scene(&plan.scene, &plan.options, Start { from, ..Start::default() }, &mut watch);
    watch.finish();
    watch.timeline.close();
    let write_error = watch.write_error.take();
    let output = result.input()?;
    if let Some(e) = write_error {
        return Err(e.context("writing a progress image"));
    }
    plan.outputs.write(&output.film, args.exposure)?;
    let interrupted = output.stopped && !preview.as_ref().is_some_and(Preview::ended_by_user);
    let checkpoint = match (&args.checkpoint, interrupted) {
        (Some(path), _) => Some(path.clone()),
        (None, true) => Some(PathBuf::from(DEFAULT_CHECKPOINT)),
        (None, false) => None,
    };
    let checkpoint = checkpoint.filter(|path| {
        key.write(path, &output.film, output.position)
            .inspect_err(crate::render_checkpoint::warn_unsaved)
            .is_ok()
    });
    let summary = Summary::new(&output, &plan, args.integrator).with_phases(watch.timeline.phases());
    summary.print(args.common.json, args.common.quiet)?;
    preview.iter().for_each(Preview::finish);
    if interrupted {
        let resume = checkpoint.map_or(String::new(), |c| {
            let c = c.display();
            format!(" and the checkpoint {c}; resume with the same command plus --resume {c}")
        });
        return Err(Stopped(format!(
            "interrupted after {} samples; the image so far was written{resume}",
            output.samples
        ))
        .into());
    }
    Ok(())
}

/// The unshot fraction the integrator's radiosity pre-pass stops at (for
/// the progress bar).
fn stop_fraction(options: &RenderOptions) -> f64 {
    match options.integrator {
        Integrator::Radiosity(r) => r.stop.unshot_fraction,
        Integrator::Pmm(p) => p.prr_stop.unshot_fraction,
        Integrator::Gsii(g) => g.pmm.prr_stop.unshot_fraction,
        Integrator::Path(_) | Integrator::Light(_) => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Render {
        #[command(flatten)]
        args: Args,
    }

    #[test]
    fn no_flags_make_the_default_request() {
        let args = Render::parse_from(["render"]).args;
        assert_eq!(request(&args), RenderRequest::default());
    }
}
