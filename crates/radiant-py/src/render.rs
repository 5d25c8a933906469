//! `radiant.render(scene, ...)`: the image of a scene, the steps of
//! `radiant render` without the files: the scene read by the library's
//! loader (or a built-in), the options built by the command layer's
//! [`RenderRequest`] (so the same inputs give the same options, messages
//! and image), the render on its own thread with the GIL released.

use crate::errors::{IntoPyResult, bad_input};
use crate::watch::{self, Watch};
use numpy::{IntoPyArray, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use radiant::geom::NonPlanar;
use radiant::progress::Flow;
use radiant::render::{Film, Image, Observer, Progress, Stage, StageFlow, Start, render_scene};
use radiant::scene::{self, LoadOptions, RenderHints, Scene};
use radiant_cli::failure::InputContext;
use radiant_cli::render_request::{FilterArg, IntegratorArg, PmmRequest, Prepared, RenderRequest, sized};
use std::path::PathBuf;

/// The image, the layers by name and the summary.
type Rendered<'py> = (Bound<'py, PyArray3<f32>>, Bound<'py, PyDict>, Bound<'py, PyAny>);

/// The progress a render reports: thousandths of the pass under way.
const PROGRESS_TOTAL: usize = 1000;

/// Renders a scene, as `radiant render` does.
///
/// `scene` is the path of any file `radiant render` reads (radiant TOML,
/// Mitsuba 3 XML, OBJ, glTF, PLY, STL, serialized; the loader's warnings
/// become `UserWarning`s), or `builtin="NAME"` a built-in scene (default:
/// the Cornell box). Returns `(image, layers, summary)`: `image` the
/// developed linear radiance (W/(m² sr)) as an (H, W, 3) float32 array,
/// equal to the command's EXR (or `.npy`) output for the same inputs;
/// `layers` a dict of the film's layers (name -> (H, W, 3) float32 mean
/// radiance; a pmm render's components); `summary` a dict of the render
/// (integrator, size, spp, samples, seconds, mean_rgb, stopped).
///
/// The keywords are the command's flags (`radiant render --help`; None:
/// its default): `integrator` ("path", "light", "radiosity", "pmm"), one
/// of `spp` (default the scene file's, else 64), `time` (seconds) and
/// `accuracy` (with `min_spp`, `max_spp`), `width`, `height`, `seed`,
/// `max_depth`, `filter` ("box", "gaussian"), `default_light` (False:
/// `--no-default-light`), radiosity's `stop`, `patch_size`, `elements`,
/// pmm's `prr_stop` (a fraction, or seconds like "2s"), `prr_final`,
/// `source_threshold`, `photons`, `neighbours`, `low_frequency`, and a
/// Mitsuba file's `defines` (a list of (name, value)) and `strict`.
/// `progress(done, total)` is called about ten times a second with the
/// thousandths of the pass under way; returning False stops the render
/// at its next wave and returns the image so far (`summary["stopped"]`).
#[pyfunction]
#[pyo3(signature = (
    scene=None, *, builtin=None, integrator="path", spp=None, time=None, accuracy=None,
    min_spp=None, max_spp=None, width=None, height=None, seed=None, max_depth=None, filter=None,
    default_light=true, stop=None, patch_size=None, elements=None, prr_stop=None, prr_final=None,
    source_threshold=None, photons=None, neighbours=None, low_frequency=true, defines=None,
    strict=false, progress=None
))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    scene: Option<PathBuf>,
    builtin: Option<&str>,
    integrator: &str,
    spp: Option<u32>,
    time: Option<f64>,
    accuracy: Option<f64>,
    min_spp: Option<u32>,
    max_spp: Option<u32>,
    width: Option<u32>,
    height: Option<u32>,
    seed: Option<u64>,
    max_depth: Option<u32>,
    filter: Option<&str>,
    default_light: bool,
    stop: Option<f64>,
    patch_size: Option<f64>,
    elements: Option<u32>,
    prr_stop: Option<String>,
    prr_final: Option<f64>,
    source_threshold: Option<f64>,
    photons: Option<u64>,
    neighbours: Option<u32>,
    low_frequency: bool,
    defines: Option<Vec<(String, String)>>,
    strict: bool,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Rendered<'py>> {
    if spp.is_some() as u8 + time.is_some() as u8 + accuracy.is_some() as u8 > 1 {
        return Err(bad_input("give one of spp, time and accuracy"));
    }
    let d = RenderRequest::default();
    let p = d.pmm.clone();
    let request = RenderRequest {
        integrator: integrator_arg(integrator)?,
        spp,
        time,
        accuracy,
        min_spp: min_spp.unwrap_or(d.min_spp),
        max_spp: max_spp.unwrap_or(d.max_spp),
        seed: seed.unwrap_or(d.seed),
        max_depth,
        filter: filter.map(filter_arg).transpose()?,
        default_light,
        stop: stop.unwrap_or(d.stop),
        patch_size: patch_size.unwrap_or(d.patch_size),
        elements: elements.unwrap_or(d.elements),
        pmm: PmmRequest {
            prr_stop: prr_stop.unwrap_or(p.prr_stop),
            prr_final: prr_final.unwrap_or(p.prr_final),
            source_threshold: source_threshold.unwrap_or(p.source_threshold),
            photons: photons.unwrap_or(p.photons),
            neighbours: neighbours.unwrap_or(p.neighbours),
            low_frequency,
        },
        ..d
    };
    let load = LoadOptions {
        defines: defines.unwrap_or_default(),
        strict,
        non_planar: NonPlanar::Split,
        ..LoadOptions::default()
    };
    let (loaded, hints, warnings) = py.detach(|| load_scene(scene, builtin, &load)).py_err()?;
    crate::mesh::warn_all(py, &warnings)?;
    let loaded = sized(loaded, width, height).py_err()?;
    let Prepared { scene, options, warning } = request.prepare(loaded, &hints).py_err()?;
    crate::mesh::warn_all(py, warning.as_slice())?;
    let outcome = watch::run(py, progress, |watch| {
        render_scene(&scene, &options, Start::default(), &mut Watched { watch })
    })?;
    let output = outcome.value.input().py_err()?;
    let film = &output.film;
    let layers = PyDict::new(py);
    for layer in film.layers() {
        if let Some(image) = film.mean_image(layer.name()) {
            layers.set_item(layer.name(), array(py, &image)?)?;
        }
    }
    let seconds = output.elapsed.as_secs_f64();
    let pixels = (f64::from(film.width()) * f64::from(film.height())).max(1.0);
    let summary = serde_json::json!({
        "integrator": request.integrator,
        "width": film.width(),
        "height": film.height(),
        "spp": output.samples as f64 / pixels,
        "samples": output.samples,
        "seconds": seconds,
        "samples_per_s": output.samples as f64 / seconds.max(1e-9),
        "threads": rayon::current_num_threads(),
        "mean_rgb": film.display_image().mean().to_array(),
        "stopped": output.stopped,
    });
    Ok((array(py, &film.display_image())?, layers, crate::json::to_py(py, &summary)?))
}

/// The scene a path or a built-in's name gives (the Cornell box when
/// neither is), what its file asked for, and the loader's warnings.
fn load_scene(
    path: Option<PathBuf>,
    builtin: Option<&str>,
    options: &LoadOptions,
) -> anyhow::Result<(Scene, RenderHints, Vec<String>)> {
    match (path, builtin) {
        (Some(_), Some(_)) => {
            Err(radiant_cli::failure::bad_input_msg("give a scene path or builtin=NAME, not both"))
        }
        (Some(path), None) => {
            let loaded = scene::load(&path, options).input()?;
            Ok((loaded.scene, loaded.hints, loaded.warnings))
        }
        (None, name) => {
            let scene = scene::builtin_scene(name.unwrap_or("cornell-box")).input()?;
            Ok((scene, RenderHints::default(), Vec::new()))
        }
    }
}

/// The integrator's name (as `radiant render --integrator`).
fn integrator_arg(name: &str) -> PyResult<IntegratorArg> {
    clap::ValueEnum::from_str(name, false).map_err(|_| {
        bad_input(format!(
            "integrator={name:?}: give \"path\", \"light\", \"radiosity\", \"pmm\" or \"gsii\""
        ))
    })
}

/// The filter's name (as `radiant render --filter`).
fn filter_arg(name: &str) -> PyResult<FilterArg> {
    clap::ValueEnum::from_str(name, false)
        .map_err(|_| bad_input(format!("filter={name:?}: give \"box\" or \"gaussian\"")))
}

/// An image as an (H, W, 3) float32 array (the values of the EXR the
/// command writes).
fn array<'py>(py: Python<'py>, image: &Image) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let values: Vec<f32> = image.pixels.iter().flat_map(|p| [p.r as f32, p.g as f32, p.b as f32]).collect();
    values.into_pyarray(py).reshape([image.height as usize, image.width as usize, 3])
}

/// The render's observer: records each wave's progress in the [`Watch`]
/// and stops the render (or its pre-pass) once a stop is asked for.
struct Watched<'a> {
    watch: &'a Watch,
}

impl Observer for Watched<'_> {
    fn wave(&mut self, p: &Progress, _film: &Film) -> Flow {
        let done = (p.fraction.clamp(0.0, 1.0) * PROGRESS_TOTAL as f64) as usize;
        self.watch.record(done, PROGRESS_TOTAL);
        self.watch.flow()
    }

    fn stage(&mut self, _stage: &Stage) -> StageFlow {
        match self.watch.flow() {
            Flow::Stop => StageFlow::Stop,
            Flow::Continue => StageFlow::Continue,
        }
    }
}
