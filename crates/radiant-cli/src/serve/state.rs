//! What the solver thread and the preview server share: the user's
//! controls (pause, interrupt, stop), the progress shown on the page, the
//! latest-value slot the solver publishes into and the newest encoded
//! frame.
//!
//! The solver never waits on the server: publishing replaces the slot's
//! content under a short lock, and the server's worker takes it when it is
//! ready for the next frame (so a slow browser or encoder only skips
//! frames). The only wait on the solver thread is a pause the user asked
//! for.

use super::frame::{Frame, Source};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError, RwLock};
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// Points kept in the convergence plot; beyond this every other one is
/// dropped (so the plot spans the whole pass at half the density).
const HISTORY: usize = 512;

/// Locks a mutex, going on with the data if a thread panicked holding it
/// (every value here stays consistent between statements).
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The computation stage shown on the page.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pass {
    /// Before the first pass starts.
    #[default]
    Starting,
    /// Progressive refinement radiosity shooting (Chen, Rushmeier, Miller & Turner 1991: the
    /// interruptible radiosity pass).
    Radiosity,
    /// Camera samples (Monte Carlo or the radiosity solution's lookup).
    Camera,
    /// Radiation heat transfer: Gauss-Seidel sweeps (or a direct solve).
    Heat,
    /// Finished; outputs written.
    Done,
}

/// Requests from the page.
#[derive(Clone, Copy, Debug, Default)]
pub struct Controls {
    pub paused: bool,
    /// End the radiosity pass now (cleared when the next pass begins).
    pub interrupt: bool,
    /// Stop everything and save what there is.
    pub stop: bool,
}

/// The progress the page shows (sent as JSON in every event).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Status {
    pub pass: Pass,
    /// The multi-pass integrator's pass under way ("radiosity", "high
    /// frequency", ...; empty for a single-pass render) and its number.
    pub pass_name: String,
    pub pass_number: usize,
    pub paused: bool,
    /// Seconds since the pass began.
    pub elapsed_s: f64,
    /// Radiosity: shots done and unshot power / initial unshot power.
    pub shots: u64,
    pub unshot_fraction: f64,
    /// Camera: mean, fewest and most samples per pixel.
    pub spp: f64,
    pub min_spp: u32,
    pub max_spp: u32,
    /// Camera: estimated fraction of the budget done (0..1).
    pub fraction: f64,
    /// Camera: pixels whose relative standard error is below the target.
    pub converged_fraction: f64,
    /// Camera: estimated seconds left, elapsed × (1 - f) / f.
    pub eta_s: Option<f64>,
    /// Heat: sweeps done, the last sweep's residual max |ΔJ| / max |J|,
    /// the tolerance it must reach, and what the false colours span.
    pub sweeps: u64,
    pub residual: f64,
    pub tolerance: f64,
    pub legend: Vec<String>,
    /// Id of the newest frame (0: none yet), its size and layers.
    pub frame: u64,
    pub width: u32,
    pub height: u32,
    pub layers: Vec<String>,
    /// What the plot shows, and its points (x, y) for this pass.
    pub plot: &'static str,
    pub history: Vec<[f64; 2]>,
}

impl Status {
    /// Adds a plot point, halving the density when the history is full.
    pub fn record(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        if self.history.len() >= HISTORY {
            let kept: Vec<[f64; 2]> = self.history.iter().copied().step_by(2).collect();
            self.history = kept;
        }
        self.history.push([x, y]);
    }
}

/// The latest-value slot, and whether the worker is making a frame of a
/// source it took.
#[derive(Default)]
struct Slot {
    source: Option<Source>,
    busy: bool,
}

/// State shared by the solver thread, the frame worker and the server.
pub struct Shared {
    pub controls: Mutex<Controls>,
    /// Signalled when a pause ends or a stop is asked.
    pub resumed: Condvar,
    /// The latest source the solver published, not yet taken by the worker.
    slot: Mutex<Slot>,
    pub slot_filled: Condvar,
    pub status: Mutex<Status>,
    pub frame: RwLock<Option<Arc<Frame>>>,
    /// Bumped whenever the status or the frame changes (wakes SSE streams).
    pub version: watch::Sender<u64>,
    /// Open event streams.
    pub clients: AtomicUsize,
    /// The eviction flags of the open event streams, oldest first.
    streams: Mutex<std::collections::VecDeque<Arc<AtomicBool>>>,
    /// When the current pass began.
    pub pass_start: Mutex<Instant>,
}

impl Shared {
    pub fn new() -> Shared {
        Shared {
            controls: Mutex::new(Controls::default()),
            resumed: Condvar::new(),
            slot: Mutex::new(Slot::default()),
            slot_filled: Condvar::new(),
            status: Mutex::new(Status::default()),
            frame: RwLock::new(None),
            version: watch::Sender::new(0),
            clients: AtomicUsize::new(0),
            streams: Mutex::new(std::collections::VecDeque::new()),
            pass_start: Mutex::new(Instant::now()),
        }
    }

    /// Changes the status and wakes the event streams.
    pub fn update(&self, change: impl FnOnce(&mut Status)) {
        change(&mut lock(&self.status));
        self.version.send_modify(|v| *v += 1);
    }

    /// Applies a control request from the page.
    pub fn control(&self, change: impl FnOnce(&mut Controls)) {
        let paused = {
            let mut c = lock(&self.controls);
            change(&mut c);
            c.paused && !c.stop
        };
        self.resumed.notify_all();
        self.update(|s| s.paused = paused);
    }

    /// Replaces the slot's content with a newer source.
    pub fn publish(&self, source: Source) {
        lock(&self.slot).source = Some(source);
        self.slot_filled.notify_one();
    }

    /// Waits up to `timeout` for a published source and takes it; the
    /// worker is then busy until [`Shared::store_frame`] or
    /// [`Shared::idle`]'s `done`.
    pub fn take(&self, timeout: Duration) -> Option<Source> {
        let guard = lock(&self.slot);
        let (mut guard, _) = self
            .slot_filled
            .wait_timeout_while(guard, timeout, |s| s.source.is_none())
            .unwrap_or_else(PoisonError::into_inner);
        let source = guard.source.take();
        guard.busy = source.is_some();
        source
    }

    /// With `done`, marks the worker's frame as made; returns true when
    /// every published source has been made into a frame (or replaced).
    pub fn idle(&self, done: bool) -> bool {
        let mut slot = lock(&self.slot);
        slot.busy &= !done;
        slot.source.is_none() && !slot.busy
    }

    pub fn latest_frame(&self) -> Option<Arc<Frame>> {
        self.frame.read().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// Stores a new frame and announces it.
    pub fn store_frame(&self, frame: Frame, change: impl FnOnce(&mut Status)) {
        let (id, width, height) = (frame.id, frame.width, frame.height);
        let (layers, legend) = (frame.layer_names(), frame.legend.clone());
        *self.frame.write().unwrap_or_else(PoisonError::into_inner) = Some(Arc::new(frame));
        self.update(|s| {
            (s.frame, s.width, s.height, s.layers, s.legend) = (id, width, height, layers, legend);
            change(s);
        });
    }

    /// Seconds since the current pass began.
    pub fn pass_seconds(&self) -> f64 {
        lock(&self.pass_start).elapsed().as_secs_f64()
    }

    /// An event-stream slot, or `None` when `max` streams are open.
    /// Takes one of `max` event-stream slots; when all are taken, the
    /// oldest stream is told to end ([`ClientGuard::evicted`]), so clients
    /// holding streams open cannot lock the page out: the newest wins.
    pub fn join(self: &Arc<Self>, max: usize) -> ClientGuard {
        let evicted = Arc::new(AtomicBool::new(false));
        let mut streams = lock(&self.streams);
        while streams.len() >= max.max(1) {
            if let Some(oldest) = streams.pop_front() {
                oldest.store(true, Ordering::SeqCst);
            }
        }
        streams.push_back(evicted.clone());
        self.clients.fetch_add(1, Ordering::SeqCst);
        ClientGuard { shared: self.clone(), evicted }
    }
}

/// Holds one of the capped event-stream slots until dropped.
pub struct ClientGuard {
    shared: Arc<Shared>,
    evicted: Arc<AtomicBool>,
}

impl ClientGuard {
    /// True once a newer stream took this one's slot.
    pub fn evicted(&self) -> bool {
        self.evicted.load(Ordering::SeqCst)
    }
}

impl Drop for ClientGuard {
    fn drop(&mut self) {
        lock(&self.shared.streams).retain(|s| !Arc::ptr_eq(s, &self.evicted));
        self.shared.clients.fetch_sub(1, Ordering::SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_halves_when_full_and_keeps_the_first_point() {
        let mut s = Status::default();
        (0..HISTORY + 1).for_each(|k| s.record(k as f64, 1.0));
        assert_eq!(s.history.len(), HISTORY / 2 + 1);
        assert_eq!(s.history[0], [0.0, 1.0]);
        assert_eq!(s.history.last(), Some(&[HISTORY as f64, 1.0]));
        s.record(f64::NAN, 1.0);
        assert_eq!(s.history.len(), HISTORY / 2 + 1, "non-finite points are dropped");
    }

    #[test]
    fn event_streams_are_capped_the_oldest_evicted_and_released() {
        let shared = Arc::new(Shared::new());
        let guards: Vec<_> = (0..3).map(|_| shared.join(2)).collect();
        let evicted: Vec<bool> = guards.iter().map(ClientGuard::evicted).collect();
        assert_eq!(evicted, [true, false, false], "the third stream takes the oldest's slot");
        assert_eq!(lock(&shared.streams).len(), 2);
        drop(guards);
        assert_eq!((lock(&shared.streams).len(), shared.clients.load(Ordering::SeqCst)), (0, 0));
        assert!(!shared.join(2).evicted(), "a dropped stream frees its slot");
    }

    #[test]
    fn publishing_keeps_only_the_latest_source() {
        let shared = Shared::new();
        let film = |w| Source::Film(radiant::render::Film::new(w, 1, &["final"]));
        shared.publish(film(1));
        shared.publish(film(2));
        assert!(!shared.idle(false), "a source waits");
        assert!(matches!(shared.take(Duration::ZERO), Some(Source::Film(f)) if f.width() == 2));
        assert!(!shared.idle(false), "the worker is making its frame");
        assert!(shared.idle(true));
        assert!(shared.take(Duration::from_millis(1)).is_none());
    }
}
