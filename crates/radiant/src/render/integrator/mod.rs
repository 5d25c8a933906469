//! Integrators and the progressive render driver.
//!
//! An integrator is a [`Technique`] (the seam, [`technique`]): a scene
//! pre-pass, per-camera-sample radiance into named film layers, and
//! light-tracing splats onto any pixel. The driver ([`driver`]) refines a
//! [`Film`] pass by pass, in waves. Each wave adds samples to the pixels
//! that need them, in parallel over bands of rows (rayon, in the caller's
//! thread pool; each band splats into its own block, merged in band
//! order), then hands the film to the observer, which may stop the
//! render. Wave sizes double (1, 2, 4, ... samples per pixel, as
//! pbrt-v4's progressive waves), so snapshots come early and then cost
//! little. Sample `s` of pixel `p` in a pass always uses the random
//! stream `(seed of the pass, p, s)`: for sample-count and adaptive
//! budgets the image is the same for every thread count.
//!
//! A wave runs in chunks of bands sized from the measured throughput so
//! that the observer also hears from the driver at least every
//! [`Start::report_every`] (0.25 s by default) of wall time. Chunking does
//! not change the image. A render stopped between chunks is described by
//! its [`Position`]; with the film it is a [`RenderState`] that
//! [`render_from`] continues to the bit-identical image of an
//! uninterrupted render.
//!
//! [`render_scene`] runs any [`Integrator`] on a [`Scene`]; [`render`] and
//! [`render_from`] the path tracer on a prepared [`RenderScene`].

mod bands;
mod driver;
pub mod light;
pub mod path;
pub(crate) mod path_loop;
pub mod radiosity;
pub mod technique;

use super::film::{Film, PixelStats};
use super::filter::Filter;
use super::geometry::RenderScene;
use super::splat::MAX_RADIUS;
use crate::accel::{Bvh, RayCaster};
use crate::radiosity::RadiositySettings;
use crate::scene::Scene;
pub use driver::drive;
use path::PathTracer;
pub use radiosity::render_radiosity;
use std::time::Duration;
pub use technique::{MAX_PASSES, Observer, PassPlan, Prepared, Replay, Stage, StageFlow, Technique};
use thiserror::Error;

/// The film layer the path tracer writes.
pub const FINAL_LAYER: &str = "final";

/// Image rows per parallel work item.
pub const BAND_ROWS: usize = 2;

/// Per-pixel trials (Chen et al. 1991, "Progressive Refinement": trials
/// until the sample standard deviation relative to the displayed radiance
/// is below the user's accuracy; the same rule as Rushmeier, Patterson &
/// Veerasamy 1993's GSII): sample a pixel until the standard error of its
/// mean, relative to its displayed luminance, is below `accuracy`, with at
/// least `min_samples` and at most `max_samples` (GSII paper: 5 %, 10, 30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    pub accuracy: f64,
    pub min_samples: u32,
    pub max_samples: u32,
}

/// How long to render (a pass, or a whole render).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Samples per pixel.
    Samples(u32),
    /// Wall-clock time; checked between waves.
    Time(Duration),
    /// Per-pixel trials until converged.
    Adaptive(Adaptive),
}

/// The integrators (a closed set), with their settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    Path(PathTracer),
    /// Light tracing with connections to the camera.
    Light(light::LightTracer),
    /// The progressive multi-pass method (Chen et al. 1991).
    Pmm(crate::render::pmm::PmmSettings),
    /// Geometric simplification for indirect illumination (Rushmeier,
    /// Patterson & Veerasamy 1993) on the multi-pass method.
    Gsii(crate::render::gsii::GsiiSettings),
    /// Progressive refinement radiosity of the diffuse parts, seen
    /// through the camera (`L = B / π`).
    Radiosity(RadiositySettings),
}

impl Integrator {
    /// The settings the image depends on, as stable text (names and
    /// numbers spelled out here, not the types' debug output, so that a
    /// checkpoint stays valid when a type is renamed).
    pub fn key(&self) -> String {
        match self {
            Integrator::Path(p) => format!("path max_depth {} rr_depth {}", p.max_depth, p.rr_depth),
            Integrator::Light(l) => format!("light max_depth {} rr_depth {}", l.max_depth, l.rr_depth),
            Integrator::Radiosity(r) => format!("radiosity {}", radiosity_key(r)),
            Integrator::Pmm(p) => p.key(),
            Integrator::Gsii(g) => g.key(),
        }
    }
}

/// [`Integrator::key`] of radiosity settings.
pub(crate) fn radiosity_key(r: &RadiositySettings) -> String {
    let sub = |s: &crate::geom::Subdivision| format!("{} {:?}", s.factor, s.max_area);
    let h = &r.hemicube;
    format!(
        "patches {} elements {} stop {} {:?} {:?} hemicube {} {} {:?}",
        sub(&r.patches),
        sub(&r.elements),
        r.stop.unshot_fraction,
        r.stop.max_shots,
        r.stop.max_seconds,
        h.resolution,
        h.coherence,
        h.grid_cells
    )
}

/// Everything a render needs besides the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    pub integrator: Integrator,
    /// The budget of the render (of its camera pass for single-pass
    /// integrators; a time budget bounds every pass).
    pub budget: Budget,
    pub seed: u64,
    pub filter: Filter,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            integrator: Integrator::Path(PathTracer::default()),
            budget: Budget::Samples(64),
            seed: 0,
            filter: Filter::default(),
        }
    }
}

/// Whether a long computation should go on: the one flow type of every
/// solver ([`crate::progress::Flow`]).
pub use crate::progress::Flow;

/// State reported to the observer after each wave (and chunk).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The pass under way and its name.
    pub pass: usize,
    pub pass_name: &'static str,
    /// Waves of this pass done (1 after the first).
    pub wave: u32,
    /// Samples taken so far, all pixels, all passes.
    pub samples: u64,
    pub elapsed: Duration,
    /// Fewest and most samples of this pass in any pixel.
    pub min_spp: u32,
    pub max_spp: u32,
    /// Estimated fraction of this pass's budget done (0..1).
    pub fraction: f64,
    /// Where the render stands (with the film, a resumable state).
    pub position: Position,
}

/// Where a render stands: with the film, everything a resumed render needs
/// to go on exactly as an uninterrupted one would (the sample index of a
/// pixel is its sample count in the pass's trial layer, so the random
/// streams need nothing more; each finished pre-pass is replayed by its
/// step count).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Position {
    /// The pass under way.
    pub pass: u32,
    /// True once that pass's pre-pass has finished.
    pub prepared: bool,
    /// Steps of each pass's pre-pass ([`Prepared::steps`]).
    pub prepass: [u64; MAX_PASSES],
    /// Waves of the pass finished.
    pub waves: u32,
    /// Samples per pixel of the wave under way; 0 between waves.
    pub wave_size: u32,
    /// Bands (of [`BAND_ROWS`] rows, from the top) of that wave done.
    pub bands_done: u32,
    /// Render time before this point (a time budget counts it).
    pub elapsed: Duration,
}

/// A film and the driver's position in it: what a checkpoint stores.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderState {
    pub film: Film,
    pub position: Position,
}

/// How the driver runs, beyond what the image depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    /// A state to continue from (a fresh film when `None`).
    pub from: Option<RenderState>,
    /// Longest wall time between two progress reports while a wave runs
    /// (up to one chunk of bands, sized from the measured throughput).
    pub report_every: Duration,
    /// Renders only the image rows `rows` exactly (a shard of a render
    /// split by rows): the bands that reach them (theirs and those within
    /// the pixel filter's radius) are rendered as in a whole render and
    /// merged in the same order, so these rows' pixels are bit-identical
    /// to the whole render's; rows outside are incomplete. Light paths
    /// splat anywhere, so a technique with them is refused. `None`: all.
    pub rows: Option<std::ops::Range<u32>>,
}

impl Default for Start {
    fn default() -> Self {
        Start { from: None, report_every: Duration::from_millis(250), rows: None }
    }
}

/// What a render produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOutput {
    pub film: Film,
    pub samples: u64,
    pub elapsed: Duration,
    /// Waves of the last pass.
    pub waves: u32,
    /// True when the observer stopped the render early.
    pub stopped: bool,
    /// Where it stopped (with the film, a state to resume from).
    pub position: Position,
}

/// Invalid render options, or a pre-pass that failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RenderError {
    #[error("the sample budget must be at least 1 sample per pixel")]
    NoSamples,
    #[error("adaptive sampling needs 0 < accuracy and 1 <= min_samples <= max_samples, got {0:?}")]
    Adaptive(Adaptive),
    #[error("the maximum path depth must be at least 1")]
    MaxDepth,
    #[error("the pixel filter's radius must be in (0, {max}] px, got {radius}")]
    FilterRadius { radius: f64, max: f64 },
    #[error(
        "the state to resume is not one of this render: a {width} x {height} film with layers {layers:?} at {position:?}"
    )]
    OtherState { width: u32, height: u32, layers: Vec<String>, position: Position },
    #[error("{0}")]
    Prepass(String),
    #[error("{0}")]
    Settings(String),
}

impl RenderOptions {
    /// Checks the integrator's settings, the budget and the filter.
    pub(crate) fn check(&self) -> Result<(), RenderError> {
        let depth = match self.integrator {
            Integrator::Path(p) => p.max_depth,
            Integrator::Light(l) => l.max_depth,
            Integrator::Radiosity(_) => 1,
            Integrator::Pmm(p) => p.max_depth,
            Integrator::Gsii(g) => g.pmm.max_depth,
        };
        if depth == 0 {
            return Err(RenderError::MaxDepth);
        }
        self.check_sampling()
    }

    /// Checks the budget and the filter (what every integrator uses).
    fn check_sampling(&self) -> Result<(), RenderError> {
        let radius = self.filter.radius();
        if !(radius > 0.0 && radius <= MAX_RADIUS) {
            return Err(RenderError::FilterRadius { radius, max: MAX_RADIUS });
        }
        check_budget(self.budget)
    }
}

/// A budget that can be spent: at least one sample, positive time, a
/// sensible adaptive criterion.
pub(crate) fn check_budget(budget: Budget) -> Result<(), RenderError> {
    match budget {
        Budget::Samples(0) => Err(RenderError::NoSamples),
        Budget::Time(t) if t.is_zero() => Err(RenderError::NoSamples),
        Budget::Adaptive(a)
            if a.accuracy.is_nan()
                || a.accuracy <= 0.0
                || a.min_samples == 0
                || a.min_samples > a.max_samples =>
        {
            Err(RenderError::Adaptive(a))
        }
        _ => Ok(()),
    }
}

/// True when a pixel's trials meet the adaptive criterion: the standard
/// error of the trial mean at most `accuracy` times the displayed
/// luminance `shown`. The luminance of the per-band standard errors
/// bounds the standard error of the luminance (triangle inequality), so
/// the test is conservative.
fn converged(p: &PixelStats, shown: f64, a: &Adaptive) -> bool {
    let error = p.std_error().luminance();
    error <= a.accuracy * shown || (shown == 0.0 && error == 0.0)
}

/// Renders `scene` into a new film of the camera's size with the path
/// tracer of `options` (the only integrator that needs nothing beyond a
/// [`RenderScene`]; [`render_scene`] runs any), calling `progress` after
/// every wave and at least every 0.25 s. The ray caster must have been
/// built from `scene.triangles()`.
pub fn render<C: RayCaster + ?Sized>(
    scene: &RenderScene,
    caster: &C,
    options: &RenderOptions,
    progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    render_from(scene, caster, options, Start::default(), progress)
}

/// [`render`], continuing from `start.from` when given (a state of a
/// render of the same scene and options; the budget may differ) and
/// reporting every `start.report_every`.
pub fn render_from<C: RayCaster + ?Sized>(
    scene: &RenderScene,
    caster: &C,
    options: &RenderOptions,
    start: Start,
    mut progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    options.check()?;
    let Integrator::Path(settings) = options.integrator else {
        return Err(RenderError::Settings(format!(
            "render_from runs the path tracer; give {} to render_scene",
            options.integrator.key()
        )));
    };
    let mut technique = path::PathTechnique { tracer: settings, scene, caster, budget: options.budget };
    drive(&mut technique, scene.camera(), options, start, &mut progress)
}

/// Renders `scene` with any integrator: prepares what it needs (the ray
/// tracing scene and its BVH, a radiosity solution, ...) and drives its
/// passes from `start`, reporting to `observer`.
pub fn render_scene(
    scene: &Scene,
    options: &RenderOptions,
    start: Start,
    observer: &mut dyn Observer,
) -> Result<RenderOutput, RenderError> {
    options.check()?;
    match options.integrator {
        Integrator::Path(tracer) => {
            let rs = RenderScene::new(scene);
            let bvh = Bvh::new(rs.triangles());
            let mut technique =
                path::PathTechnique { tracer, scene: &rs, caster: &bvh, budget: options.budget };
            drive(&mut technique, scene.camera(), options, start, observer)
        }
        Integrator::Light(tracer) => {
            let rs = RenderScene::new(scene);
            let bvh = Bvh::new(rs.triangles());
            let mut technique =
                light::LightTechnique { tracer, scene: &rs, caster: &bvh, budget: options.budget };
            drive(&mut technique, scene.camera(), options, start, observer)
        }
        Integrator::Pmm(settings) => {
            let mut technique = crate::render::pmm::Pmm::new(scene, settings)?;
            drive(&mut technique, scene.camera(), options, start, observer)
        }
        Integrator::Gsii(settings) => {
            settings.check()?;
            let simplified = crate::render::gsii::simplify(scene, &settings.simplify)?;
            let r_close = settings.r_close.unwrap_or(simplified.thresholds.r_close);
            let mut technique = crate::render::pmm::Pmm::gsii(scene, &simplified, settings.pmm, r_close)?;
            drive(&mut technique, scene.camera(), options, start, observer)
        }
        Integrator::Radiosity(settings) => {
            let mut technique = radiosity::RadiosityTechnique::new(scene, settings, options.budget);
            drive(&mut technique, scene.camera(), options, start, observer)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Bvh;
    use crate::render::checkpoint::tests::small_box;

    /// Reporting after every chunk (each as many bands as threads) instead
    /// of every 0.25 s leaves the image bit-identical, and the callback
    /// does hear from inside the waves.
    #[test]
    fn report_interval_does_not_change_the_image() {
        let scene = small_box(20, 15);
        let bvh = Bvh::new(scene.triangles());
        let options = RenderOptions { budget: Budget::Samples(6), ..RenderOptions::default() };
        let mut reports = 0;
        let mut count = |_: &Progress, _: &Film| {
            reports += 1;
            Flow::Continue
        };
        let often = Start { from: None, report_every: Duration::ZERO, ..Start::default() };
        let chunked = render_from(&scene, &bvh, &options, often, &mut count).unwrap();
        let plain = render(&scene, &bvh, &options, &mut |_, _| Flow::Continue).unwrap();
        assert_eq!(chunked.film, plain.film);
        // Waves 1, 2, 3 (capped from 4) over 8 bands, in chunks of at most
        // `threads` bands: more reports than waves unless 8+ threads.
        assert_eq!(chunked.waves, 3);
        if rayon::current_num_threads() < 8 {
            assert!(reports > 3, "{reports} reports");
        }
    }

    /// A render of some rows only (a shard) gives those rows' pixel
    /// statistics and splat sums bit-identical to the whole render's,
    /// across a band boundary and with the Gaussian filter's 2-row reach,
    /// and leaves rows beyond the reach unrendered.
    #[test]
    fn a_render_of_some_rows_matches_the_whole_render_there() {
        let scene = small_box(16, 15);
        let bvh = Bvh::new(scene.triangles());
        let options = RenderOptions { budget: Budget::Samples(5), ..RenderOptions::default() };
        let whole = render(&scene, &bvh, &options, &mut |_, _| Flow::Continue).unwrap().film;
        let rows = Start { rows: Some(5..9), ..Start::default() };
        let part = render_from(&scene, &bvh, &options, rows, &mut |_, _| Flow::Continue).unwrap().film;
        let (a, b) = (&whole.layers()[0], &part.layers()[0]);
        let w = 16;
        assert_eq!(a.pixels()[5 * w..9 * w], b.pixels()[5 * w..9 * w]);
        assert_eq!(a.splats()[5 * w..9 * w], b.splats()[5 * w..9 * w]);
        // Bands 1..6 (rows 2..12) were rendered; rows 0..2 and 12.. were not.
        assert!(b.pixels()[..2 * w].iter().chain(&b.pixels()[12 * w..]).all(|p| p.count() == 0));
        assert!(b.pixels()[2 * w..12 * w].iter().all(|p| p.count() == 5));
        // Rows 3 and 10 are rendered but miss splats from outside: not the whole's.
        assert_ne!(a.splats()[3 * w..4 * w], b.splats()[3 * w..4 * w]);
    }
}
