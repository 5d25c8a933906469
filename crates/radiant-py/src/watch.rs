//! Long Rust work run from Python: the work runs on its own thread with the
//! GIL released, while the calling thread wakes every [`TICK`] to run
//! Python's signal handlers (so Ctrl-C raises `KeyboardInterrupt` in the
//! caller) and the user's progress callback, which may return `False` to
//! stop. Both ask the work to stop through [`Watch`], the library's
//! [`Progress`] seam, at its next consistent point.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyBool;
use radiant::progress::{Flow, Progress};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// How often the caller's thread looks at signals and calls back.
const TICK: Duration = Duration::from_millis(100);

/// Progress of the work (units done of a total), and the stop request.
#[derive(Debug, Default)]
pub struct Watch {
    done: AtomicUsize,
    total: AtomicUsize,
    stop: AtomicBool,
}

impl Watch {
    /// Records progress without asking whether to stop.
    pub fn record(&self, done: usize, total: usize) {
        self.done.store(done, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }

    /// True once a stop was asked for.
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The flow a computation should take now.
    pub fn flow(&self) -> Flow {
        if self.stop_requested() { Flow::Stop } else { Flow::Continue }
    }

    fn request_stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    fn progress(&self) -> (usize, usize) {
        (self.done.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed))
    }
}

impl Progress for Watch {
    fn advance(&self, done: usize, total: usize) -> Flow {
        self.record(done, total);
        self.flow()
    }
}

/// How a watched run ended.
pub struct Outcome<T> {
    /// What the work returned (a partial result when it was stopped).
    pub value: T,
    /// True when the progress callback returned `False`.
    pub stopped_by_callback: bool,
}

/// Runs `work` on a thread of its own with the GIL released, calling
/// `callback(done, total)` about every [`TICK`] and once at the end. A
/// Ctrl-C (or an exception raised by the callback) stops the work and is
/// raised once the work has returned; a callback that returns `False`
/// stops the work and is reported in [`Outcome::stopped_by_callback`].
pub fn run<T: Send>(
    py: Python<'_>,
    callback: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&Watch) -> T + Send,
) -> PyResult<Outcome<T>> {
    let watch = Watch::default();
    let mut raised: Option<PyErr> = None;
    let mut stopped_by_callback = false;
    let finished = AtomicBool::new(false);
    let joined = std::thread::scope(|scope| {
        let (watch, finished) = (&watch, &finished);
        let worker = scope.spawn(move || {
            let value = work(watch);
            finished.store(true, Ordering::Release);
            value
        });
        loop {
            let finished = py.detach(|| wait_for(finished, TICK));
            if raised.is_none() {
                let tick = py.check_signals().and_then(|()| call_back(callback, watch));
                match tick {
                    Ok(true) => {}
                    Ok(false) => {
                        stopped_by_callback = !finished;
                        watch.request_stop();
                    }
                    Err(e) => {
                        raised = Some(e);
                        watch.request_stop();
                    }
                }
            }
            if finished {
                break;
            }
        }
        py.detach(move || worker.join())
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let value = joined.map_err(|panic| {
        PyRuntimeError::new_err(format!("radiant: internal error: {}", panic_text(&*panic)))
    })?;
    Ok(Outcome { value, stopped_by_callback })
}

/// Calls the progress callback; `Ok(false)` when it asks to stop (returns
/// exactly `False`; `None` and anything else continue).
fn call_back(callback: Option<&Bound<'_, PyAny>>, watch: &Watch) -> PyResult<bool> {
    let Some(callback) = callback else { return Ok(true) };
    let (done, total) = watch.progress();
    let answer = callback.call1((done, total))?;
    Ok(answer.cast::<PyBool>().map_or(true, |b| b.is_true()))
}

/// Waits up to `limit` for `flag`, looking every few milliseconds; true
/// when it was raised.
fn wait_for(flag: &AtomicBool, limit: Duration) -> bool {
    let step = Duration::from_millis(2);
    let mut waited = Duration::ZERO;
    while !flag.load(Ordering::Acquire) {
        if waited >= limit {
            return false;
        }
        std::thread::sleep(step);
        waited += step;
    }
    true
}

fn panic_text(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "the computation panicked".to_string())
}
