//! The render seam above `Li`: what an integrator does at each level of a
//! render (pbrt-v4's `Integrator::Render` / `EvaluatePixelSample` / `Li`
//! split, with the pre-pass and the light-tracing level of multi-pass
//! methods).
//!
//! A [`Technique`] declares its film ([`FilmLayout`]) and its passes
//! ([`PassPlan`]). Before each pass the driver calls
//! [`Technique::prepare`], the scene pre-pass (a radiosity solve, its
//! continuation, a light or photon pass), which reports [`Stage`]s and may
//! be ended or stopped by the observer. In a pass the driver asks for
//! camera samples ([`Technique::sample`], the radiance per pass layer
//! along one camera ray) and for light paths
//! ([`Technique::light_path`], splats onto any film pixel), in waves. A
//! pre-pass must be deterministic given its [`Replay`]: a resumed render
//! replays each finished pre-pass exactly (by the counter it reported,
//! e.g. the shots of a radiosity solve), so the resumed image is the
//! uninterrupted one.

use super::{Budget, Flow, Progress, RenderError};
use crate::accel::Ray;
use crate::material::Rgb;
use crate::radiosity::{ProgressiveState, RadiosityScene, ShotReport};
use crate::render::film::{Film, FilmLayout};
use crate::render::sampler::Sampler;

/// Most passes of a technique (the size of [`super::Position::prepass`]).
pub const MAX_PASSES: usize = 4;

/// One pass of a render: the layers each camera sample adds to (the first
/// is the pass's trial layer, whose sample count is the sample index and
/// whose statistics decide adaptive convergence), an optional light layer
/// that light paths splat into, and when the pass is done.
#[derive(Clone, Debug, PartialEq)]
pub struct PassPlan {
    /// What the pass computes, in words ("path tracing", "high frequency").
    pub name: &'static str,
    pub camera_layers: Vec<&'static str>,
    pub light_layer: Option<&'static str>,
    pub budget: Budget,
}

/// How a pre-pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Replay {
    /// From the start, until its own rule or the observer ends it.
    Fresh,
    /// Exactly the `n` steps a finished pre-pass reported.
    Exactly(u64),
    /// The `n` steps an interrupted pre-pass had done, then on as `Fresh`.
    From(u64),
}

/// What a pre-pass reports while it runs.
#[derive(Clone, Copy)]
pub enum Stage<'a> {
    /// A pre-pass step begins (e.g. "radiosity").
    Begin { pass: usize, name: &'static str },
    /// A progressive radiosity shot was made.
    Shot { report: &'a ShotReport, system: &'a RadiosityScene, state: &'a ProgressiveState },
    /// Another step's progress (0..1).
    Step { name: &'static str, fraction: f64 },
    /// A step ended: a summary for the user, and warnings.
    Done { summary: &'a str, warnings: &'a [String] },
}

/// The observer's answer to a [`Stage`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageFlow {
    Continue,
    /// End this pre-pass step here and go on (the user's "interrupt").
    EndStage,
    /// Stop the render.
    Stop,
}

/// What a pre-pass did: its step count (what [`Replay::Exactly`] replays)
/// and whether the observer stopped the render during it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Prepared {
    pub steps: u64,
    pub stopped: bool,
}

/// The levels of an integrator.
pub trait Technique: Sync {
    /// The layers it writes and how they develop.
    fn layout(&self) -> FilmLayout;

    /// Its passes, in order (at most [`MAX_PASSES`]).
    fn passes(&self) -> Vec<PassPlan>;

    /// The scene pre-pass before pass `pass`.
    fn prepare(
        &mut self,
        pass: usize,
        replay: Replay,
        control: &mut dyn FnMut(&Stage) -> StageFlow,
    ) -> Result<Prepared, RenderError> {
        let _ = (pass, replay, control);
        Ok(Prepared::default())
    }

    /// One camera sample of pass `pass` along `ray`: the radiance
    /// (W/(m² sr), RGB) for each of the pass's camera layers, added to
    /// `out` (zeros on entry).
    fn sample(&self, pass: usize, ray: Ray, s: &mut Sampler, out: &mut [Rgb]);

    /// One light path of pass `pass`: `splat(x, y, L)` adds radiance `L`
    /// at film point (x, y) (px) to the pass's light layer; the layer's
    /// value is the sum over the light paths traced.
    fn light_path(&self, pass: usize, s: &mut Sampler, splat: &mut dyn FnMut(f64, f64, Rgb)) {
        let _ = (pass, s, splat);
    }
}

/// Who watches a render: every wave (and chunk), every pre-pass stage,
/// every pass's start.
pub trait Observer {
    fn wave(&mut self, progress: &Progress, film: &Film) -> Flow;

    fn stage(&mut self, stage: &Stage) -> StageFlow {
        let _ = stage;
        StageFlow::Continue
    }

    fn pass_begins(&mut self, pass: usize, plan: &PassPlan) {
        let _ = (pass, plan);
    }
}

impl<F: FnMut(&Progress, &Film) -> Flow> Observer for F {
    fn wave(&mut self, progress: &Progress, film: &Film) -> Flow {
        self(progress, film)
    }
}
