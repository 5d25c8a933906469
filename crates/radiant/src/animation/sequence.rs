//! A sequence of frames solved one after the other: each frame's system is
//! the animated scene's radiosity system posed at the frame's time
//! ([`PosedSystem::at`]), and its solution starts either from the previous
//! frame's, carried over by shooting only the change
//! ([`carry_over_windowed`]), or
//! from scratch (for comparison and for the first frame).
//!
//! Either way a frame is solved until the same stop rule holds: the
//! unshot power (its magnitude, negative unshot radiosity included) below
//! the rule's fraction of the frame's emitted power, so the two starts
//! give solutions within the same convergence tolerance of the exact one.

use super::motion::Animation;
use super::pose::{PoseError, PosedSystem};
use super::update::{CachedSystem, UpdateReport, carry_over_windowed};
use crate::formfactor::hemicube::{HemicubeError, HemicubeOptions};
use crate::progress::Flow;
use crate::radiosity::{
    HemicubeShooter, ProgressiveRefinement, ProgressiveState, RadiosityScene, Shooter, ShotReport,
    StopReason, StopRule,
};
use std::time::Instant;
use thiserror::Error;

/// How each frame's solution starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// From the previous frame's, shooting only the change (Chen 1990).
    Incremental,
    /// From B = E, as if the frame were alone.
    FromScratch,
}

/// What every frame of a sequence is solved with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SequenceOptions {
    pub hemicube: HemicubeOptions,
    /// Per frame: the unshot fraction to reach, and the frame's own shot
    /// and time budgets (counted from the frame's start).
    pub stop: StopRule,
    pub start: Start,
    /// Most bytes of receiver-factor rows kept per frame (rows past it are
    /// rasterised again when the next frame's update needs them).
    pub cache_bytes: usize,
}

/// Why a frame could not be solved.
#[derive(Debug, Error)]
pub enum SequenceError {
    #[error(transparent)]
    Pose(#[from] PoseError),
    #[error("hemi-cube: {0}")]
    Hemicube(#[from] HemicubeError),
}

/// What solving one frame did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameReport {
    /// The frame's time (s).
    pub time: f64,
    pub reason: StopReason,
    /// Shots of this frame (the update's deliveries not counted).
    pub shots: u64,
    /// What the update from the previous frame did (`None`: from scratch).
    pub update: Option<UpdateReport>,
    /// Hemi-cubes rasterised for this frame (rows not found in a cache):
    /// the cost of the frame in the unit that dominates it.
    pub rows_rasterised: usize,
    /// Unshot fraction at the end of the frame.
    pub unshot_fraction: f64,
    /// Wall time of the frame (s).
    pub seconds: f64,
}

/// Frames solved in turn (module docs).
pub struct Sequence<'a> {
    posed: &'a PosedSystem,
    animation: &'a Animation,
    options: SequenceOptions,
    previous: Option<(CachedSystem, ProgressiveState)>,
}

impl<'a> Sequence<'a> {
    /// A sequence of `posed` moving by `animation`; the hemi-cube options
    /// are checked on the rest system.
    pub fn new(
        posed: &'a PosedSystem,
        animation: &'a Animation,
        options: SequenceOptions,
    ) -> Result<Sequence<'a>, SequenceError> {
        HemicubeShooter::new(posed.rest(), options.hemicube)?;
        Ok(Sequence { posed, animation, options, previous: None })
    }

    /// Continues after a frame solved earlier (a checkpoint's): `state` is
    /// the solution of the frame at `time` (s), the next [`Sequence::solve`]
    /// starts from it.
    pub fn resume(&mut self, time: f64, state: ProgressiveState) -> Result<(), SequenceError> {
        let system = self.posed.at(self.animation, time)?;
        self.previous = Some((CachedSystem::new(system, self.options.cache_bytes), state));
        Ok(())
    }

    /// The solver options every frame's state carries
    /// ([`ProgressiveState::options`]).
    pub fn options_key(&self) -> String {
        let rest = self.posed.rest();
        match HemicubeShooter::new(rest, self.options.hemicube) {
            Ok(shooter) => format!("{}, {}", shooter.options(), rest.element_options()),
            Err(e) => e.to_string(),
        }
    }

    /// The last frame solved: its system and state.
    pub fn last(&self) -> Option<(&RadiosityScene, &ProgressiveState)> {
        self.previous.as_ref().map(|(c, s)| (&c.system, s))
    }

    /// Solves the frame at `time` (s); `observe` sees every shot and may
    /// stop the frame (its state is then a consistent partial solution,
    /// [`StopReason::Interrupted`]).
    pub fn solve(
        &mut self,
        time: f64,
        mut observe: impl FnMut(&ShotReport, &ProgressiveState) -> Flow,
    ) -> Result<FrameReport, SequenceError> {
        let start = Instant::now();
        let current = CachedSystem::new(self.posed.at(self.animation, time)?, self.options.cache_bytes);
        let previous = self.previous.take();
        let (state, reason, update, shots, old_rows) = {
            let shooter = current.shooter(HemicubeShooter::new(&current.system, self.options.hemicube)?);
            let (mut prr, update, old_rows) = match previous
                .filter(|_| self.options.start == Start::Incremental)
            {
                Some((old, state)) => {
                    let old_shooter = old.shooter(HemicubeShooter::new(&old.system, self.options.hemicube)?);
                    let misses = old.cache.misses();
                    let (state, report) = carry_over_windowed(
                        (&old.system, &old_shooter),
                        (&current.system, &shooter),
                        state,
                        self.options.hemicube,
                    )?;
                    let old_rows = old.cache.misses() - misses;
                    (ProgressiveRefinement::resume(&current.system, &shooter, state), Some(report), old_rows)
                }
                None => (ProgressiveRefinement::new(&current.system, &shooter), None, 0),
            };
            let before = prr.state().shots;
            let rule =
                StopRule { max_shots: self.options.stop.max_shots.map(|n| before + n), ..self.options.stop };
            let reason = prr.run(&rule, &mut observe);
            let state = prr.into_state();
            let shots = state.shots - before;
            (state, reason, update, shots, old_rows)
        };
        let rows_rasterised = current.cache.misses() + old_rows;
        let report = FrameReport {
            time,
            reason,
            shots,
            update,
            rows_rasterised,
            unshot_fraction: state.unshot_fraction(&current.system),
            seconds: start.elapsed().as_secs_f64(),
        };
        self.previous = Some((current, state));
        Ok(report)
    }
}

#[cfg(test)]
#[path = "sequence_tests.rs"]
mod tests;
