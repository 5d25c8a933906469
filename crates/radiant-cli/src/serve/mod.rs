//! `--serve`: a live preview of a running computation in the browser.
//!
//! The point of the progressive methods is a user who watches the image
//! evolve and interrupts the radiosity pass when it is good enough (Chen,
//! Rushmeier, Miller & Turner 1991; Rushmeier, Patterson & Veerasamy 1993),
//! or the heat solution while it converges (Rushmeier, Baum & Hall 1991). A [`Preview`] is the sink the solver loops call after each
//! shot, wave or sweep: it records the progress, publishes the current solution
//! into a latest-value slot at most every [`FRAME_INTERVAL`] (a cheap copy;
//! frames are made and encoded on the server's threads) and answers with
//! the user's wish ([`Gate`]); a pause blocks there until resumed (Ctrl-C
//! still stops). The HTTP server (axum on a current-thread tokio runtime,
//! on its own thread) serves one embedded page, its event stream and the
//! frames; see [`http`].

mod frame;
mod http;
mod state;

use crate::failure::bad_input_msg;
use anyhow::Result;
pub use frame::Picture;
use frame::{Frame, Source};
use radiant::io::CellMesh;
use radiant::radiosity::{ProgressiveState, RadiosityScene, ShotReport};
use radiant::render::{Camera, Film, Filter, Progress};
use state::{Pass, Shared, lock};
use std::cell::{Cell, RefCell};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Least time between published sources and between frames: at most four
/// frames a second reach the page.
const FRAME_INTERVAL: Duration = Duration::from_millis(250);

/// Relative standard error of a converged pixel when the run sets none
/// (the 5 % of Rushmeier, Patterson & Veerasamy 1993).
const DEFAULT_ACCURACY: f64 = 0.05;

/// The default preview address.
const DEFAULT_ADDR: &str = "127.0.0.1:8080";

/// The preview flags of `radiant render`, `radiant radiosity` and `radiant heat`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ServeArgs {
    /// Live preview in the browser at ADDR (default 127.0.0.1:8080; port 0
    /// picks a free port; the URL is printed on stderr). Give it after the
    /// scene file, or as --serve=ADDR.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub serve: Option<String>,
    /// Allows a --serve address other machines can reach (no
    /// authentication: anyone who reaches it can pause or stop the run).
    #[arg(long, requires = "serve")]
    pub serve_public: bool,
}

/// Drawing work for the server's worker: a [`Picture`], or `None` if it
/// cannot be drawn.
pub type PictureJob = Box<dyn FnOnce() -> Option<Picture> + Send>;

/// What the solver should do after reporting progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gate {
    Go,
    /// End the radiosity pass (and go on with the next one).
    Interrupt,
    /// Stop and save what there is.
    Stop,
}

/// The solver's side of the preview.
pub struct Preview {
    shared: Arc<Shared>,
    last_publish: Cell<Option<Instant>>,
    /// The welded element mesh of the radiosity pass, by element count
    /// (adaptive refinement only adds elements).
    cells: RefCell<Option<(usize, Arc<CellMesh>)>>,
    /// Camera and pixel filter radiosity frames are seen through.
    view: Cell<Option<(Camera, Filter)>>,
}

/// The address `--serve` names, resolved.
fn address(text: &str) -> Result<SocketAddr> {
    let bad =
        |why: String| bad_input_msg(format!("--serve {text}: {why} (give HOST:PORT, e.g. {DEFAULT_ADDR})"));
    let mut addrs = text.to_socket_addrs().map_err(|e| bad(e.to_string()))?;
    addrs.next().ok_or_else(|| bad("no address".into()))
}

impl Preview {
    /// Starts the server when `--serve` was given and prints its URL.
    /// `accuracy` is the relative error of a converged pixel (default 5 %).
    pub fn start(args: &ServeArgs, accuracy: Option<f64>) -> Result<Option<Preview>> {
        let Some(text) = &args.serve else { return Ok(None) };
        let addr = address(text)?;
        if !addr.ip().is_loopback() {
            if !args.serve_public {
                return Err(bad_input_msg(format!(
                    "--serve {text}: other machines could reach this address; add --serve-public to allow it"
                )));
            }
            eprintln!(
                "radiant: warning: the preview at {addr} is open to the network without authentication: anyone who reaches it can pause or stop this run"
            );
        }
        let listener =
            std::net::TcpListener::bind(addr).map_err(|e| bad_input_msg(format!("--serve {text}: {e}")))?;
        listener.set_nonblocking(true)?;
        let bound = listener.local_addr()?;
        let shared = Arc::new(Shared::new());
        http::spawn(listener, shared.clone())?;
        spawn_worker(shared.clone(), accuracy.unwrap_or(DEFAULT_ACCURACY))?;
        eprintln!("radiant: preview at http://{bound}/");
        Ok(Some(Preview {
            shared,
            last_publish: Cell::new(None),
            cells: RefCell::new(None),
            view: Cell::new(None),
        }))
    }

    fn begin(&self, pass: Pass, plot: &'static str) {
        *lock(&self.shared.pass_start) = Instant::now();
        lock(&self.shared.controls).interrupt = false;
        self.last_publish.set(None);
        self.shared.update(|s| {
            s.pass = pass;
            s.plot = plot;
            s.history.clear();
            s.elapsed_s = 0.0;
        });
    }

    /// The radiosity pass begins; its frames are seen through `camera`.
    pub fn begin_radiosity(&self, camera: Camera, filter: Filter) {
        self.view.set(Some((camera, filter)));
        self.begin(Pass::Radiosity, "unshot fraction vs shots");
    }

    /// The camera pass begins (an interrupt of the radiosity pass is spent).
    fn begin_camera(&self) {
        self.begin(Pass::Camera, "relative RMS error vs seconds");
    }

    /// Pass `number` (0-based) of a multi-pass render, called `name`,
    /// begins its camera samples: shown beside the stage on the page.
    pub fn begin_pass(&self, number: usize, name: &str) {
        self.begin_camera();
        self.shared.update(|s| (s.pass_number, s.pass_name) = (number + 1, name.to_string()));
    }

    /// The heat solve begins: each sweep's residual is plotted until it
    /// reaches `tolerance`.
    pub fn begin_heat(&self, tolerance: f64) {
        self.begin(Pass::Heat, "residual max|ΔJ| / max|J| vs sweeps");
        self.shared.update(|s| s.tolerance = tolerance);
    }

    /// Records a sweep and its residual, publishes the picture `draw`
    /// makes (drawn on the server's worker) when a frame is due, and
    /// returns the user's wish ([`Preview::gate`]).
    pub fn sweep(&self, sweep: u64, residual: f64, draw: impl FnOnce() -> PictureJob) -> Gate {
        let elapsed = self.shared.pass_seconds();
        self.shared.update(|s| {
            (s.elapsed_s, s.sweeps, s.residual) = (elapsed, sweep, residual);
            s.record(sweep as f64, residual);
        });
        if self.due() {
            self.shared.publish(Source::Picture(draw()));
        }
        self.gate()
    }

    /// Publishes a picture now (e.g. the final solution).
    pub fn picture(&self, draw: PictureJob) {
        self.last_publish.set(Some(Instant::now()));
        self.shared.publish(Source::Picture(draw));
    }

    /// True once `FRAME_INTERVAL` has passed since the last publication.
    fn due(&self) -> bool {
        let due = self.last_publish.get().is_none_or(|t| t.elapsed() >= FRAME_INTERVAL);
        if due {
            self.last_publish.set(Some(Instant::now()));
        }
        due
    }

    /// Records a shot, publishes the solution when a frame is due, and
    /// returns the user's wish ([`Preview::gate`]).
    pub fn shot(&self, report: &ShotReport, system: &RadiosityScene, state: &ProgressiveState) -> Gate {
        let elapsed = self.shared.pass_seconds();
        self.shared.update(|s| {
            (s.elapsed_s, s.shots, s.unshot_fraction) = (elapsed, report.shots, report.unshot_fraction);
            s.record(report.shots as f64, report.unshot_fraction);
        });
        self.radiosity_frame(system, state, false);
        self.gate()
    }

    /// Publishes the radiosity solution (when due, or always with `force`).
    pub fn radiosity_frame(&self, system: &RadiosityScene, state: &ProgressiveState, force: bool) {
        let Some((camera, filter)) = self.view.get() else { return };
        if !(self.due() || force) {
            return;
        }
        let n = system.elements().patches().len();
        let cells = {
            let mut cache = self.cells.borrow_mut();
            match cache.as_ref() {
                Some((count, cells)) if *count == n => cells.clone(),
                _ => cache.insert((n, Arc::new(CellMesh::welded(system.elements())))).1.clone(),
            }
        };
        let display = state.display_radiosity(system);
        self.shared.publish(Source::Radiosity {
            cells,
            bands: system.bands(),
            display,
            camera: Box::new(camera),
            filter,
        });
    }

    /// Records a camera wave, publishes a copy of the film when a frame is
    /// due or the budget is done, and returns the user's wish.
    pub fn wave(&self, p: &Progress, film: &Film) -> Gate {
        let pixels = (film.width() as f64 * film.height() as f64).max(1.0);
        let elapsed = p.elapsed.as_secs_f64();
        let eta = (p.fraction > 0.0).then(|| elapsed * (1.0 - p.fraction) / p.fraction);
        self.shared.update(|s| {
            (s.elapsed_s, s.spp, s.min_spp, s.max_spp) =
                (elapsed, p.samples as f64 / pixels, p.min_spp, p.max_spp);
            (s.fraction, s.eta_s) = (p.fraction, eta);
        });
        if self.due() || p.fraction >= 1.0 {
            self.shared.publish(Source::Film(film.clone()));
        }
        self.gate()
    }

    /// The user's wish; blocks while paused (until resumed, stopped or
    /// Ctrl-C).
    pub fn gate(&self) -> Gate {
        let mut c = lock(&self.shared.controls);
        while c.paused && !c.stop && !crate::progress::stop_requested() {
            c = match self.shared.resumed.wait_timeout(c, Duration::from_millis(100)) {
                Ok((c, _)) => c,
                Err(poisoned) => poisoned.into_inner().0,
            };
        }
        if c.stop {
            Gate::Stop
        } else if c.interrupt {
            Gate::Interrupt
        } else {
            Gate::Go
        }
    }

    /// True when the user stopped or interrupted the run from the page (a
    /// deliberate end, not a failure).
    pub fn ended_by_user(&self) -> bool {
        let c = lock(&self.shared.controls);
        c.stop || c.interrupt
    }

    /// Shows the last published frame and "done" to open pages, waiting
    /// (at most two seconds) until the frame is made and every page's event
    /// stream has sent "done" and ended.
    pub fn finish(&self) {
        let open = || self.shared.clients.load(std::sync::atomic::Ordering::SeqCst) > 0;
        let deadline = Instant::now() + 8 * FRAME_INTERVAL;
        let wait = |until: &dyn Fn() -> bool| {
            while !until() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
        };
        if open() {
            wait(&|| self.shared.idle(false));
        }
        self.shared.update(|s| s.pass = Pass::Done);
        wait(&|| !open());
    }
}

/// Starts the thread that turns published sources into frames, at most
/// one per [`FRAME_INTERVAL`], in its own one-thread pool so the solver's
/// threads are left alone.
fn spawn_worker(shared: Arc<Shared>, accuracy: f64) -> Result<()> {
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(1).thread_name(|_| "preview-render".into()).build()?;
    std::thread::Builder::new().name("preview-frames".into()).spawn(move || {
        let mut id = 0;
        loop {
            let Some(source) = shared.take(Duration::from_secs(60)) else { continue };
            let started = Instant::now();
            let camera = matches!(source, Source::Film(_));
            id += 1;
            if let Some(frame) = pool.install(|| Frame::new(id, source, accuracy)) {
                let (converged, noise) = (frame.converged_fraction, frame.noise);
                shared.store_frame(frame, |s| {
                    if camera {
                        s.converged_fraction = converged;
                        s.record(s.elapsed_s, noise);
                    }
                });
            }
            shared.idle(true);
            std::thread::sleep(FRAME_INTERVAL.saturating_sub(started.elapsed()));
        }
    })?;
    Ok(())
}
