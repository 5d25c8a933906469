//! `radiant render`'s observer of a running render: the progress bars,
//! the live preview, Ctrl-C, the images written every `--progress-every`
//! and the checkpoints every `--checkpoint-every`.
//!
//! Ctrl-C (or the preview's interrupt) during a radiosity pre-pass ends
//! the shooting and goes on with what there is; the next wave then stops
//! the render (Ctrl-C) so the image so far and a checkpoint are written.

use crate::progress::Bar;
use crate::render_checkpoint::Key;
use crate::render_output::Outputs;
use crate::render_phases::Timeline;
use crate::serve::{Gate, Preview};
use radiant::progress::Progress as _;
use radiant::render::{Camera, Film, Filter, Flow, Observer, PassPlan, Progress, Stage, StageFlow};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The observer; `write_error` holds the first failure to write a
/// progress image (which stops the render; a checkpoint that cannot be
/// written is a warning).
pub struct Watch<'a> {
    pub quiet: bool,
    pub preview: Option<&'a Preview>,
    pub outputs: &'a Outputs,
    pub exposure: f64,
    pub progress_every: Option<Duration>,
    pub checkpoint: Option<(&'a PathBuf, &'a Key, Duration)>,
    /// The camera and filter radiosity frames are seen through.
    pub view: (Camera, Filter),
    /// The unshot fraction a radiosity pre-pass stops at.
    pub stop_fraction: f64,
    pub write_error: Option<anyhow::Error>,
    /// The phases so far (`--json`'s `phases`).
    pub timeline: Timeline,
    bar: Option<Bar>,
    started: Instant,
    stage_start: Instant,
    last_write: Instant,
    last_checkpoint: Instant,
}

impl<'a> Watch<'a> {
    pub fn new(
        quiet: bool,
        preview: Option<&'a Preview>,
        outputs: &'a Outputs,
        view: (Camera, Filter),
    ) -> Self {
        let now = Instant::now();
        Watch {
            quiet,
            preview,
            outputs,
            exposure: 0.0,
            progress_every: None,
            checkpoint: None,
            view,
            stop_fraction: 0.0,
            write_error: None,
            timeline: Timeline::default(),
            bar: None,
            started: now,
            stage_start: now,
            last_write: now,
            last_checkpoint: now,
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish();
        }
    }

    /// Writes the images and the checkpoint when they are due; false
    /// (after recording the error) when writing an image failed.
    fn write_due(&mut self, p: &Progress, film: &Film) -> bool {
        if self.progress_every.is_some_and(|e| self.last_write.elapsed() >= e) {
            self.last_write = Instant::now();
            if let Err(e) = self.outputs.write(film, self.exposure) {
                self.write_error = Some(e);
                return false;
            }
        }
        if let Some((path, key, every)) = self.checkpoint
            && self.last_checkpoint.elapsed() >= every
        {
            self.last_checkpoint = Instant::now();
            // A checkpoint that cannot be written (a full disk) does not
            // end the render: it goes on and still writes its image.
            if let Err(e) = key.write(path, film, p.position) {
                crate::render_checkpoint::warn_unsaved(&e);
            }
        }
        true
    }

    fn shot(&mut self, stage: &Stage) -> StageFlow {
        let Stage::Shot { report, system, state } = *stage else { return StageFlow::Continue };
        let bar = self.bar.get_or_insert_with(|| Bar::radiosity(self.quiet));
        let mut flow = match bar.shot(report, self.stop_fraction) {
            radiant::progress::Flow::Stop => StageFlow::EndStage,
            radiant::progress::Flow::Continue => StageFlow::Continue,
        };
        if let Some(p) = self.preview {
            match p.shot(report, system, state) {
                Gate::Stop => flow = StageFlow::Stop,
                Gate::Interrupt => flow = StageFlow::EndStage,
                Gate::Go => {}
            }
            // The solution the camera pass will show, whatever the throttle.
            if flow != StageFlow::Continue || report.unshot_fraction <= self.stop_fraction {
                p.radiosity_frame(system, state, true);
            }
        }
        flow
    }
}

impl Observer for Watch<'_> {
    fn wave(&mut self, p: &Progress, film: &Film) -> Flow {
        // First, as a pause blocks here and Ctrl-C may come meanwhile.
        let user_stop = self.preview.is_some_and(|v| v.wave(p, film) == Gate::Stop);
        let bar = self.bar.get_or_insert_with(|| Bar::new(1000, "‰ of the pass budget", self.quiet));
        let flow = bar.advance((p.fraction * 1000.0) as usize, 1000);
        if !self.write_due(p, film) {
            return Flow::Stop;
        }
        if flow == radiant::progress::Flow::Stop || user_stop { Flow::Stop } else { Flow::Continue }
    }

    fn stage(&mut self, stage: &Stage) -> StageFlow {
        match stage {
            Stage::Begin { name, .. } => {
                self.finish();
                self.timeline.mark((*name).to_string());
                self.stage_start = Instant::now();
                if *name == "radiosity"
                    && let Some(p) = self.preview
                {
                    p.begin_radiosity(self.view.0, self.view.1);
                }
                StageFlow::Continue
            }
            Stage::Shot { .. } => self.shot(stage),
            Stage::Step { .. } => {
                if crate::progress::stop_requested() {
                    StageFlow::Stop
                } else {
                    StageFlow::Continue
                }
            }
            Stage::Done { summary, warnings } => {
                self.finish();
                if !self.quiet {
                    warnings.iter().for_each(|w| eprintln!("radiant: warning: {w}"));
                    eprintln!("{summary} in {:.2} s", self.stage_start.elapsed().as_secs_f64());
                }
                StageFlow::Continue
            }
        }
    }

    fn pass_begins(&mut self, pass: usize, plan: &PassPlan) {
        self.finish();
        self.timeline.mark(format!("pass {}", plan.name));
        if let Some(p) = self.preview {
            p.begin_pass(pass, plan.name);
        }
        if !self.quiet && pass > 0 {
            eprintln!(
                "pass {}: {} (from {:.2} s)",
                pass + 1,
                plan.name,
                self.started.elapsed().as_secs_f64()
            );
        }
    }
}
