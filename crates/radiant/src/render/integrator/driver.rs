//! The progressive driver shared by every [`Technique`]: its passes in
//! order, each after its scene pre-pass, in waves of camera samples and
//! light paths (see the module docs of [`super`]).

use super::bands::{CameraPassRef, Wave, run_bands, run_light_paths, shown};
use super::technique::{MAX_PASSES, Observer, PassPlan, Replay, Stage, StageFlow, Technique};
use super::{
    BAND_ROWS, Budget, Position, Progress, RenderError, RenderOptions, RenderOutput, RenderState, Start,
};
use crate::render::Camera;
use crate::render::film::{Film, FilmLayout, LayerKind, PixelStats};
use std::time::{Duration, Instant};

/// The random-stream seed of pass `pass` (pass 0 uses the render's seed
/// itself) and of its light paths.
fn pass_seed(seed: u64, pass: usize, light: bool) -> u64 {
    let salt = (pass as u64) << 1 | light as u64;
    if salt == 0 { seed } else { seed ^ salt.wrapping_mul(0xA24B_AED4_963E_E407) }
}

/// A pass's layers as film indices.
struct PassLayers {
    camera: Vec<usize>,
    light: Option<usize>,
}

fn pass_layers(film: &Film, plan: &PassPlan) -> Result<PassLayers, RenderError> {
    let index = |name: &str| {
        film.layer_index(name).ok_or_else(|| {
            RenderError::Settings(format!("pass {:?} writes a layer {name:?} the film lacks", plan.name))
        })
    };
    let camera = plan.camera_layers.iter().map(|n| index(n)).collect::<Result<Vec<_>, _>>()?;
    let light = plan.light_layer.map(index).transpose()?;
    if camera.iter().any(|&l| film.layers()[l].kind() != LayerKind::Camera)
        || light.is_some_and(|l| film.layers()[l].kind() != LayerKind::Light)
        || (camera.is_empty() && light.is_none())
    {
        return Err(RenderError::Settings(format!("pass {:?}: layers of the wrong kind", plan.name)));
    }
    Ok(PassLayers { camera, light })
}

/// Runs `technique` through `camera` from `start`: the budget of
/// `options` bounds the whole render when it is a time, the seed and
/// filter are the render's (the caller has checked them).
pub fn drive(
    technique: &mut dyn Technique,
    camera: &Camera,
    options: &RenderOptions,
    start: Start,
    observer: &mut dyn Observer,
) -> Result<RenderOutput, RenderError> {
    let plans = technique.passes();
    if plans.is_empty() || plans.len() > MAX_PASSES {
        return Err(RenderError::Settings(format!("{} passes (1 to {MAX_PASSES} allowed)", plans.len())));
    }
    plans.iter().try_for_each(|p| super::check_budget(p.budget))?;
    let (width, height) = (camera.width(), camera.height());
    let bands = (height as usize).div_ceil(BAND_ROWS);
    let layout = technique.layout();
    let resumed = start.from.is_some();
    let report_every = start.report_every;
    let RenderState { mut film, position: mut at } = match start.from {
        Some(state) => check_state(state, &layout, width, height, bands, plans.len())?,
        None => RenderState {
            film: Film::with_layout(width, height, &layout)
                .map_err(|e| RenderError::Settings(e.to_string()))?,
            position: Position::default(),
        },
    };
    let layers = plans.iter().map(|p| pass_layers(&film, p)).collect::<Result<Vec<_>, _>>()?;
    let band_range = match &start.rows {
        None => 0..bands,
        Some(_) if layers.iter().any(|l| l.light.is_some()) => {
            return Err(RenderError::Settings(
                "a render of some rows only (a shard) cannot trace light paths: they reach every row".into(),
            ));
        }
        Some(rows) => bands_reaching(rows, options.filter.radius(), height),
    };
    let clock = Clock { start: Instant::now(), before: at.elapsed, limit: time_limit(options.budget) };
    if resumed {
        let finished = at.pass as usize + usize::from(at.prepared);
        for k in 0..finished.min(plans.len()) {
            let mut control = |s: &Stage| observer.stage(s);
            technique.prepare(k, Replay::Exactly(at.prepass[k]), &mut control)?;
        }
    }
    let mut stopped = false;
    while (at.pass as usize) < plans.len() {
        let k = at.pass as usize;
        if !at.prepared {
            let replay = if at.prepass[k] > 0 { Replay::From(at.prepass[k]) } else { Replay::Fresh };
            let mut control = |s: &Stage| match observer.stage(s) {
                StageFlow::Continue if clock.out_of_time() => StageFlow::EndStage,
                flow => flow,
            };
            let prepared = technique.prepare(k, replay, &mut control)?;
            at.prepass[k] = prepared.steps;
            if prepared.stopped {
                stopped = true;
                break;
            }
            at.prepared = true;
        }
        observer.pass_begins(k, &plans[k]);
        let pass = PassRun {
            band_range: band_range.clone(),
            technique: &*technique,
            plans: &plans,
            layers: &layers,
            k,
            camera,
            options,
            clock: &clock,
        };
        if pass.run(&mut film, &mut at, report_every, observer) {
            stopped = true;
            break;
        }
        if k + 1 == plans.len() || clock.out_of_time() {
            // The last pass stays current: a resumed render with a larger
            // budget goes on with it.
            break;
        }
        at = Position {
            pass: at.pass + 1,
            prepass: at.prepass,
            elapsed: clock.elapsed(),
            ..Position::default()
        };
    }
    at.elapsed = clock.elapsed();
    let samples = total_samples(&film, &layers);
    Ok(RenderOutput { film, samples, elapsed: at.elapsed, waves: at.waves, stopped, position: at })
}

/// The render's time: before this run and in it, and its limit.
struct Clock {
    start: Instant,
    before: Duration,
    limit: Option<Duration>,
}

impl Clock {
    fn elapsed(&self) -> Duration {
        self.before + self.start.elapsed()
    }

    fn out_of_time(&self) -> bool {
        self.limit.is_some_and(|t| self.elapsed() >= t)
    }
}

fn time_limit(budget: Budget) -> Option<Duration> {
    if let Budget::Time(t) = budget { Some(t) } else { None }
}

/// Samples of every pass: trial-layer samples and light paths.
fn total_samples(film: &Film, layers: &[PassLayers]) -> u64 {
    let count = |l: usize| film.sample_count(film.layers()[l].name());
    layers.iter().map(|p| p.camera.first().map_or(0, |&l| count(l)) + p.light.map_or(0, count)).sum()
}

/// One pass being run.
struct PassRun<'a> {
    /// The bands rendered (all but for a shard of rows).
    band_range: std::ops::Range<usize>,
    technique: &'a dyn Technique,
    plans: &'a [PassPlan],
    layers: &'a [PassLayers],
    k: usize,
    camera: &'a Camera,
    options: &'a RenderOptions,
    clock: &'a Clock,
}

impl PassRun<'_> {
    /// Runs waves until the pass's budget, the render's time or the
    /// observer says stop; true when the observer stopped the render.
    fn run(
        &self,
        film: &mut Film,
        at: &mut Position,
        report_every: Duration,
        observer: &mut dyn Observer,
    ) -> bool {
        let plan = &self.plans[self.k];
        let layers = &self.layers[self.k];
        let (width, height) = (film.width() as usize, film.height() as usize);
        let bands =
            if layers.camera.is_empty() { 0 } else { self.band_range.end.min(height.div_ceil(BAND_ROWS)) };
        let pixels = (width * height) as f64;
        let camera_pass = CameraPassRef {
            technique: self.technique,
            pass: self.k,
            layers: &layers.camera,
            camera: self.camera,
            seed: pass_seed(self.options.seed, self.k, false),
            filter: &self.options.filter,
        };
        // Seconds of computation per sample, measured over the last chunk.
        let mut rate: Option<f64> = None;
        let mut last_report = Instant::now();
        loop {
            if at.wave_size == 0 {
                let per_wave = rate.map(|r| r * pixels);
                at.wave_size = wave_size(plan.budget, self.clock, at.waves, per_wave);
            }
            let wave = Wave::new(plan.budget, at.wave_size);
            let (whole, mut added) = (at.bands_done == 0, 0u64);
            at.bands_done = at.bands_done.max(self.band_range.start.min(bands) as u32);
            while (at.bands_done as usize) < bands {
                let first = at.bands_done as usize;
                let per_band = wave.size as f64 * (width * BAND_ROWS) as f64;
                let n = chunk_bands(report_every, rate.map(|r| r * per_band), bands - first);
                let chunk_start = Instant::now();
                let taken = run_bands(&camera_pass, &wave, film, first..first + n);
                if taken > 0 {
                    rate = Some(chunk_start.elapsed().as_secs_f64() / taken as f64);
                }
                added += taken;
                at.bands_done += n as u32;
                if (at.bands_done as usize) < bands && last_report.elapsed() >= report_every {
                    last_report = Instant::now();
                    at.elapsed = self.clock.elapsed();
                    if observer.wave(&self.report(film, *at), film) == super::Flow::Stop {
                        return true;
                    }
                }
            }
            if let Some(light) = layers.light {
                added += self.light_wave(film, &wave, light, &mut rate);
            }
            *at = Position {
                waves: at.waves + 1,
                wave_size: 0,
                bands_done: 0,
                elapsed: self.clock.elapsed(),
                ..*at
            };
            last_report = Instant::now();
            let report = self.report(film, *at);
            if observer.wave(&report, film) == super::Flow::Stop {
                return true;
            }
            if (whole && added == 0) || report.fraction >= 1.0 || self.clock.out_of_time() {
                return false;
            }
        }
    }

    /// The light paths of one wave: `size` per pixel (up to a sample
    /// budget's), numbered on from those already traced.
    fn light_wave(&self, film: &mut Film, wave: &Wave, light: usize, rate: &mut Option<f64>) -> u64 {
        let pixels = film.width() as u64 * film.height() as u64;
        let done = film.layers()[light].light_paths();
        let cap = (wave.cap as u64).saturating_mul(pixels);
        let count = (wave.size as u64 * pixels).min(cap.saturating_sub(done));
        let seed = pass_seed(self.options.seed, self.k, true);
        let started = Instant::now();
        run_light_paths(self.technique, self.k, seed, done..done + count, film, light);
        if count > 0 && rate.is_none() {
            *rate = Some(started.elapsed().as_secs_f64() / count as f64);
        }
        count
    }

    fn report(&self, film: &Film, position: Position) -> Progress {
        let plan = &self.plans[self.k];
        let layers = &self.layers[self.k];
        let pixels = (film.width() as u64 * film.height() as u64).max(1);
        let (min_spp, max_spp, fraction) = match layers.camera.first() {
            Some(&trial) => camera_fraction(film, &layers.camera, trial, plan.budget, position.elapsed),
            None => {
                let spp = layers.light.map_or(0, |l| film.layers()[l].light_paths() / pixels) as u32;
                (spp, spp, budget_fraction(plan.budget, spp, position.elapsed))
            }
        };
        Progress {
            pass: self.k,
            pass_name: plan.name,
            wave: position.waves,
            samples: total_samples(film, self.layers),
            elapsed: position.elapsed,
            min_spp,
            max_spp,
            fraction: fraction.min(1.0),
            position,
        }
    }
}

/// Fewest and most trials in a pixel and the fraction of the budget done.
fn camera_fraction(
    film: &Film,
    layers: &[usize],
    trial: usize,
    budget: Budget,
    elapsed: Duration,
) -> (u32, u32, f64) {
    let counts: &[PixelStats] = film.layers()[trial].pixels();
    let min_spp = counts.iter().map(PixelStats::count).min().unwrap_or(0);
    let max_spp = counts.iter().map(PixelStats::count).max().unwrap_or(0);
    let fraction = match budget {
        Budget::Adaptive(a) => {
            let done = counts
                .iter()
                .enumerate()
                .filter(|(k, p)| {
                    p.count() >= a.max_samples || super::converged(p, shown(film, layers, p, *k), &a)
                })
                .count();
            done as f64 / counts.len().max(1) as f64
        }
        _ => budget_fraction(budget, min_spp, elapsed),
    };
    (min_spp, max_spp, fraction)
}

fn budget_fraction(budget: Budget, min_spp: u32, elapsed: Duration) -> f64 {
    match budget {
        Budget::Samples(n) => min_spp as f64 / n as f64,
        Budget::Time(t) => elapsed.as_secs_f64() / t.as_secs_f64(),
        Budget::Adaptive(_) => 0.0,
    }
}

/// Refuses a state that is not of this technique's `width` x `height`
/// film of `bands` bands and `passes` passes.
fn check_state(
    state: RenderState,
    layout: &FilmLayout,
    width: u32,
    height: u32,
    bands: usize,
    passes: usize,
) -> Result<RenderState, RenderError> {
    let film = &state.film;
    let at = state.position;
    let position_ok = (at.bands_done as usize) < bands.max(1)
        && (at.bands_done == 0 || at.wave_size > 0)
        && (at.pass as usize) < passes;
    if film.width() == width && film.height() == height && film.layout() == *layout && position_ok {
        return Ok(state);
    }
    Err(RenderError::OtherState {
        width: film.width(),
        height: film.height(),
        layers: film.layers().iter().map(|l| l.name().to_string()).collect(),
        position: at,
    })
}

/// The bands whose samples reach image rows `rows` of an image `height`
/// rows high through a pixel filter of radius `radius` (px): those within
/// `ceil(radius)` rows of them.
fn bands_reaching(rows: &std::ops::Range<u32>, radius: f64, height: u32) -> std::ops::Range<usize> {
    let reach = radius.ceil() as u32;
    let first = rows.start.saturating_sub(reach) as usize / BAND_ROWS;
    let last = ((rows.end.saturating_add(reach)).min(height) as usize).div_ceil(BAND_ROWS);
    first..last.max(first)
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
/// [`MAX_WAVE`]; a time limit (the pass's or the render's) shrinks it to
/// what the measured rate says fits in the time left.
fn wave_size(budget: Budget, clock: &Clock, waves: u32, seconds_per_spp: Option<f64>) -> u32 {
    let size = 1u32.checked_shl(waves).unwrap_or(u32::MAX).min(MAX_WAVE);
    let limit = match budget {
        Budget::Time(t) => Some(t),
        _ => clock.limit,
    };
    let Some(t) = limit else { return size };
    let left = t.saturating_sub(clock.elapsed()).as_secs_f64();
    seconds_per_spp.map_or(size, |r| (left / r.max(1e-12)).clamp(1.0, size as f64) as u32)
}
