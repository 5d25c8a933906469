//! Integrators and the progressive render driver.
//!
//! [`render`] refines a [`Film`] in waves. Each wave adds samples to the
//! pixels that need them, in parallel over bands of rows (rayon, in the
//! caller's thread pool; each band splats into its own block, merged in
//! band order), then hands the film to the progress callback,
//! which may stop the render. Wave sizes double (1, 2, 4, ... samples per
//! pixel, as pbrt-v4's progressive waves), so snapshots come early and then
//! cost little. Sample `s` of pixel `p` always uses the random stream
//! `(seed, p, s)`: for sample-count and adaptive budgets the image is the
//! same for every thread count.
//!
//! A wave runs in chunks of bands sized from the measured throughput so
//! that the callback also hears from the driver at least every
//! [`Start::report_every`] (0.25 s by default) of wall time. Chunking does
//! not change the image: every pixel gets the same samples in the same
//! order and every splat sum the same additions in the same (band) order.
//! A render stopped between chunks is described by its [`Position`]; with
//! the film it is a [`RenderState`] that [`render_from`] continues to the
//! bit-identical image of an uninterrupted render.
//!
//! [`render_radiosity`] runs the same driver with the radiosity integrator,
//! which looks a finished radiosity solution up instead of tracing paths.

pub mod path;
pub mod radiosity;

use super::Camera;
use super::film::{Film, PixelStats};
use super::filter::Filter;
use super::geometry::RenderScene;
use super::sampler::Sampler;
use super::splat::{MAX_RADIUS, SplatBlock};
use crate::accel::{Ray, RayCaster};
use crate::material::Rgb;
use path::PathTracer;
pub use radiosity::render_radiosity;
use rayon::prelude::*;
use std::time::{Duration, Instant};
use thiserror::Error;

/// The film layer the path tracer writes.
pub const FINAL_LAYER: &str = "final";

/// Image rows per parallel work item.
pub const BAND_ROWS: usize = 2;

/// Per-pixel trials (Rushmeier, Patterson & Veerasamy 1993; the progressive multi-pass method of
/// Chen, Rushmeier, Miller & Turner 1991 uses the same rule): sample a pixel until the standard
/// error of its mean,
/// relative to its luminance, is below `accuracy`, with at least
/// `min_samples` and at most `max_samples` (paper: 5 %, 10, 30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    pub accuracy: f64,
    pub min_samples: u32,
    pub max_samples: u32,
}

/// How long to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Samples per pixel.
    Samples(u32),
    /// Wall-clock time; checked between waves.
    Time(Duration),
    /// Per-pixel trials until converged.
    Adaptive(Adaptive),
}

/// The integrators (a closed set).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    Path(PathTracer),
}

/// Everything [`render`] needs besides the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    pub integrator: Integrator,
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

/// State reported to the progress callback after each wave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Waves done (1 after the first).
    pub wave: u32,
    /// Samples taken so far, all pixels.
    pub samples: u64,
    pub elapsed: Duration,
    /// Fewest and most samples in any pixel.
    pub min_spp: u32,
    pub max_spp: u32,
    /// Estimated fraction of the budget done (0..1).
    pub fraction: f64,
    /// Where the render stands (with the film, a resumable state).
    pub position: Position,
}

/// Where a render stands: with the film, everything a resumed render needs
/// to go on exactly as an uninterrupted one would (the sample index of a
/// pixel is its sample count, so the random streams need nothing more).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Position {
    /// Waves finished.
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
}

impl Default for Start {
    fn default() -> Self {
        Start { from: None, report_every: Duration::from_millis(250) }
    }
}

/// What a render produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOutput {
    pub film: Film,
    pub samples: u64,
    pub elapsed: Duration,
    pub waves: u32,
    /// True when the callback stopped the render early.
    pub stopped: bool,
    /// Where it stopped (with the film, a state to resume from).
    pub position: Position,
}

/// Invalid render options.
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
}

impl RenderOptions {
    fn check(&self) -> Result<(), RenderError> {
        let Integrator::Path(p) = self.integrator;
        if p.max_depth == 0 {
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
        match self.budget {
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
}

/// True when a pixel meets the adaptive criterion. The luminance of the
/// per-band standard errors bounds the standard error of the luminance
/// (triangle inequality), so the test is conservative.
fn converged(p: &PixelStats, a: &Adaptive) -> bool {
    let mean = p.mean().luminance();
    let error = p.std_error().luminance();
    error <= a.accuracy * mean || (mean == 0.0 && error == 0.0)
}

/// The driver's plan for one wave.
struct Wave {
    /// Samples to add to every pixel that wants them.
    size: u32,
    /// Cap on the samples of a pixel.
    cap: u32,
    adaptive: Option<Adaptive>,
}

impl Wave {
    fn samples_for(&self, p: &PixelStats) -> u32 {
        let n = p.count();
        match &self.adaptive {
            Some(a) if n >= a.min_samples && converged(p, a) => 0,
            Some(a) if n < a.min_samples => a.min_samples - n,
            _ => self.size.min(self.cap.saturating_sub(n)),
        }
    }
}

/// Renders `scene` into a new film of the camera's size, calling
/// `progress` after every wave and at least every 0.25 s. The ray caster
/// must have been built from `scene.triangles()`.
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
    progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    options.check()?;
    let Integrator::Path(path) = options.integrator;
    let radiance = |ray: Ray, s: &mut Sampler| path.radiance(scene, caster, ray, s);
    drive_from(scene.camera(), options, &radiance, start, progress)
}

/// One sample of the radiance arriving along a camera ray
/// (W/(m^2 sr) per band), drawing any random numbers from the sampler.
type RadianceFn<'a> = dyn Fn(Ray, &mut Sampler) -> Rgb + Sync + 'a;

/// The progressive driver shared by the integrators: waves of samples
/// through `camera`, each estimated by `radiance`. Uses the budget, seed
/// and filter of `options` (checked by the caller).
fn drive(
    camera: &Camera,
    options: &RenderOptions,
    radiance: &RadianceFn,
    progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    drive_from(camera, options, radiance, Start::default(), progress)
}

/// [`drive`] from `start`.
fn drive_from(
    camera: &Camera,
    options: &RenderOptions,
    radiance: &RadianceFn,
    start: Start,
    progress: &mut dyn FnMut(&Progress, &Film) -> Flow,
) -> Result<RenderOutput, RenderError> {
    let (width, height) = (camera.width(), camera.height());
    let bands = (height as usize).div_ceil(BAND_ROWS);
    let RenderState { mut film, position: mut at } = match start.from {
        Some(state) => check_state(state, width, height, bands)?,
        None => RenderState { film: Film::new(width, height, &[FINAL_LAYER]), position: Position::default() },
    };
    let (clock, before) = (Instant::now(), at.elapsed);
    let elapsed = || before + clock.elapsed();
    let pixels = width as f64 * height as f64;
    // Seconds of computation per sample, measured over the last chunk.
    let mut rate: Option<f64> = None;
    let mut last_report = Instant::now();
    let mut stopped = false;
    'waves: loop {
        if at.wave_size == 0 {
            at.wave_size = wave_size(options.budget, at.waves, elapsed(), rate.map(|r| r * pixels));
        }
        let wave = Wave::new(options.budget, at.wave_size);
        let (whole, mut added) = (at.bands_done == 0, 0u64);
        while (at.bands_done as usize) < bands {
            let first = at.bands_done as usize;
            let per_band = wave.size as f64 * (width as usize * BAND_ROWS) as f64;
            let n = chunk_bands(start.report_every, rate.map(|r| r * per_band), bands - first);
            let chunk_start = Instant::now();
            let taken = run_bands(camera, radiance, options, &wave, &mut film, first..first + n);
            if taken > 0 {
                rate = Some(chunk_start.elapsed().as_secs_f64() / taken as f64);
            }
            added += taken;
            at.bands_done += n as u32;
            if (at.bands_done as usize) < bands && last_report.elapsed() >= start.report_every {
                last_report = Instant::now();
                at.elapsed = elapsed();
                if progress(&report(&film, at, options.budget), &film) == Flow::Stop {
                    stopped = true;
                    break 'waves;
                }
            }
        }
        at = Position { waves: at.waves + 1, wave_size: 0, bands_done: 0, elapsed: elapsed() };
        last_report = Instant::now();
        let report = report(&film, at, options.budget);
        if progress(&report, &film) == Flow::Stop {
            stopped = true;
            break;
        }
        if (whole && added == 0) || report.fraction >= 1.0 {
            break;
        }
    }
    at.elapsed = elapsed();
    let samples = film.sample_count(FINAL_LAYER);
    Ok(RenderOutput { film, samples, elapsed: at.elapsed, waves: at.waves, stopped, position: at })
}

/// Refuses a state that is not of a `width` x `height` render of
/// `bands` bands (a film of the final layer only, a position inside it).
fn check_state(
    state: RenderState,
    width: u32,
    height: u32,
    bands: usize,
) -> Result<RenderState, RenderError> {
    let film = &state.film;
    let at = state.position;
    let layers_ok = film.layers().len() == 1 && film.layer(FINAL_LAYER).is_some();
    let position_ok = (at.bands_done as usize) < bands.max(1) && (at.bands_done == 0 || at.wave_size > 0);
    if film.width() == width && film.height() == height && layers_ok && position_ok {
        return Ok(state);
    }
    Err(RenderError::OtherState {
        width: film.width(),
        height: film.height(),
        layers: film.layers().iter().map(|l| l.name().to_string()).collect(),
        position: at,
    })
}

/// Bands in the next chunk: what takes about `every` at the measured
/// `seconds_per_band` (at least one per worker thread, so the chunk keeps
/// them all busy; at most the `left` ones).
fn chunk_bands(every: Duration, seconds_per_band: Option<f64>, left: usize) -> usize {
    let least = rayon::current_num_threads().max(1);
    let fits = seconds_per_band.map_or(least, |s| (every.as_secs_f64() / s.max(1e-12)).min(1e9) as usize);
    fits.max(least).min(left)
}

/// Largest wave (samples per pixel), so snapshots keep coming.
const MAX_WAVE: u32 = 64;

/// The size of the wave after `waves` finished ones: 1, 2, 4, ...,
/// [`MAX_WAVE`]; a time budget shrinks it to what the measured rate says
/// fits in the time left.
fn wave_size(budget: Budget, waves: u32, elapsed: Duration, seconds_per_spp: Option<f64>) -> u32 {
    let size = 1u32.checked_shl(waves).unwrap_or(u32::MAX).min(MAX_WAVE);
    let Budget::Time(t) = budget else { return size };
    let left = t.saturating_sub(elapsed).as_secs_f64();
    seconds_per_spp.map_or(size, |r| (left / r.max(1e-12)).clamp(1.0, size as f64) as u32)
}

impl Wave {
    /// A wave of `size` samples per pixel under `budget`.
    fn new(budget: Budget, size: u32) -> Wave {
        match budget {
            Budget::Samples(n) => Wave { size, cap: n, adaptive: None },
            Budget::Time(_) => Wave { size, cap: u32::MAX, adaptive: None },
            Budget::Adaptive(a) => Wave { size, cap: a.max_samples, adaptive: Some(a) },
        }
    }
}

fn report(film: &Film, position: Position, budget: Budget) -> Progress {
    let elapsed = position.elapsed;
    let counts = film.layer(FINAL_LAYER).map(|l| l.pixels()).unwrap_or(&[]);
    let min_spp = counts.iter().map(PixelStats::count).min().unwrap_or(0);
    let max_spp = counts.iter().map(PixelStats::count).max().unwrap_or(0);
    let fraction = match budget {
        Budget::Samples(n) => min_spp as f64 / n as f64,
        Budget::Time(t) => elapsed.as_secs_f64() / t.as_secs_f64(),
        Budget::Adaptive(a) => {
            let done = counts.iter().filter(|p| p.count() >= a.max_samples || converged(p, &a)).count();
            done as f64 / counts.len().max(1) as f64
        }
    };
    Progress {
        wave: position.waves,
        samples: film.sample_count(FINAL_LAYER),
        elapsed,
        min_spp,
        max_spp,
        fraction: fraction.min(1.0),
        position,
    }
}

/// Adds this wave's samples to every pixel of bands `bands`, in parallel;
/// returns how many were taken. Each band splats into its own block,
/// merged in band order afterwards. Adaptive waves do not splat: with
/// unequal sample counts the weighted average would lean toward the pixels
/// that took more samples (the dark, noisy ones: -7 % image mean measured
/// on the Cornell box at 64 x 64), so those images are box-filtered (each
/// pixel the mean of its own samples).
fn run_bands(
    camera: &Camera,
    radiance: &RadianceFn,
    options: &RenderOptions,
    wave: &Wave,
    film: &mut Film,
    bands: std::ops::Range<usize>,
) -> u64 {
    let (width, height) = (film.width() as usize, film.height() as usize);
    let Some(layer) = film.layer_mut(FINAL_LAYER) else { return 0 };
    let all = layer.pixels_mut();
    let end = (bands.end * BAND_ROWS * width).min(all.len());
    let blocks: Vec<(u64, SplatBlock)> = all[(bands.start * BAND_ROWS * width).min(end)..end]
        .par_chunks_mut(width * BAND_ROWS)
        .enumerate()
        .map(|(k, pixels)| {
            let band = bands.start + k;
            let first = band * BAND_ROWS * width;
            let rows = band * BAND_ROWS..(band * BAND_ROWS + pixels.len().div_ceil(width));
            let mut block = SplatBlock::new(width, height, rows, &options.filter);
            let mut taken = 0u64;
            for (k, stats) in pixels.iter_mut().enumerate() {
                let n = wave.samples_for(stats);
                for _ in 0..n {
                    let (x, y, l) =
                        pixel_sample(camera, radiance, options.seed, first + k, width, stats.count());
                    stats.add(l);
                    if wave.adaptive.is_none() {
                        block.add(x, y, l);
                    }
                }
                taken += n as u64;
            }
            (taken, block)
        })
        .collect();
    blocks.iter().for_each(|(_, block)| block.merge_into(layer));
    blocks.iter().map(|(taken, _)| taken).sum()
}

/// Sample `s` of the pixel with row-major index `index`: the film point
/// (uniform in the pixel, px) and the radiance arriving through it.
fn pixel_sample(
    camera: &Camera,
    radiance: &RadianceFn,
    seed: u64,
    index: usize,
    width: usize,
    s: u32,
) -> (f64, f64, Rgb) {
    let mut sampler = Sampler::new(seed, index as u64, s as u64);
    let [u, v] = sampler.next_2d();
    let (x, y) = ((index % width) as f64 + u, (index / width) as f64 + v);
    let l = radiance(camera.ray(x, y), &mut sampler);
    // A non-finite sample (a numerical accident) would poison the pixel's
    // mean for good; it is dropped as black, as pbrt-v4 does.
    (x, y, if l.is_finite() { l } else { Rgb::BLACK })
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
        let often = Start { from: None, report_every: Duration::ZERO };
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
}
