//! Terminal progress: indicatif bars (hidden when stderr is not a terminal
//! or with `--quiet`) that also carry the Ctrl-C stop flag.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use radiant::formfactor::{FormFactorEngine, FormFactorRow};
use radiant::geom::Mesh;
use radiant::progress::{Flow, Progress};
use radiant::radiosity::ShotReport;
use std::io::IsTerminal;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

static STOP: AtomicBool = AtomicBool::new(false);
/// Set once the computation asked whether to stop (it polls).
static POLLED: AtomicBool = AtomicBool::new(false);
/// Set once the computation saw the stop (it winds down and saves).
static SEEN: AtomicBool = AtomicBool::new(false);
static HANDLER: OnceLock<()> = OnceLock::new();

/// How long a Ctrl-C waits for a computation that has never asked whether
/// to stop (loading, building, a factor pass): it has nothing to save.
const GRACE_BEFORE_POLLING: Duration = Duration::from_millis(500);

/// How long a Ctrl-C waits for a computation that polls (every wave,
/// shot, sweep or row, about every 0.25 s) to see the stop before the
/// program exits without it.
const GRACE_WHILE_POLLING: Duration = Duration::from_secs(2);

/// Installs the Ctrl-C handler once: the first Ctrl-C asks the running
/// computation to stop at a consistent point (it then writes what it has
/// and exits with code 130); one that does not see the request in time
/// ([`GRACE_BEFORE_POLLING`], [`GRACE_WHILE_POLLING`]) is ended at once,
/// also with 130, as is the program at a second Ctrl-C.
pub fn install_interrupt_handler() {
    HANDLER.get_or_init(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                eprintln!("\ninterrupted again: exiting now");
                std::process::exit(130);
            }
            eprintln!("\ninterrupt: stopping at the next consistent point (Ctrl-C again to exit now)");
            let grace =
                if POLLED.load(Ordering::SeqCst) { GRACE_WHILE_POLLING } else { GRACE_BEFORE_POLLING };
            let start = std::time::Instant::now();
            while start.elapsed() < grace {
                if SEEN.load(Ordering::SeqCst) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            eprintln!("radiant: interrupted before a point where the work can be saved: exiting; nothing more was written");
            std::process::exit(130);
        });
    });
}

/// True once the user asked to stop (and the computation, asking, has
/// now seen it).
pub fn stop_requested() -> bool {
    POLLED.store(true, Ordering::SeqCst);
    let stop = STOP.load(Ordering::SeqCst);
    if stop {
        SEEN.store(true, Ordering::SeqCst);
    }
    stop
}

/// A progress bar that stops the computation on Ctrl-C.
pub struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar for `total` units of `what` (e.g. "rows"); hidden when quiet or
    /// when stderr is not a terminal.
    pub fn new(total: usize, what: &str, quiet: bool) -> Bar {
        let template = format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {what} (eta {{eta}})");
        Bar::with_template(total, &template, quiet)
    }

    /// A bar for progressive refinement radiosity down to the unshot
    /// fraction `stop`: the unshot power falls roughly geometrically with
    /// the shots, so the bar shows log(unshot) / log(stop) (in ‰; a `stop`
    /// of 0 is drawn as 1e-6), with the shots and the unshot fraction.
    pub fn radiosity(quiet: bool) -> Bar {
        Bar::with_template(1000, "{elapsed_precise} [{bar:40}] {msg}", quiet)
    }

    fn with_template(total: usize, template: &str, quiet: bool) -> Bar {
        let bar = ProgressBar::with_draw_target(
            Some(total as u64),
            if quiet || !std::io::stderr().is_terminal() {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.enable_steady_tick(Duration::from_millis(250));
        Bar { bar }
    }

    /// Shows a shot of a radiosity pass stopping at unshot fraction `stop`;
    /// stops the pass on Ctrl-C.
    pub fn shot(&self, report: &ShotReport, stop: f64) -> Flow {
        let goal = stop.max(1e-6).ln();
        let done = report.unshot_fraction.max(1e-300).ln() / goal;
        self.bar.set_position((done.clamp(0.0, 1.0) * 1000.0) as u64);
        self.bar.set_message(format!(
            "{} shots, unshot {:.3e} (stop {stop:.1e})",
            report.shots, report.unshot_fraction
        ));
        if stop_requested() { Flow::Stop } else { Flow::Continue }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    fn advance(&self, done: usize, _total: usize) -> Flow {
        self.bar.set_position(done as u64);
        if stop_requested() { Flow::Stop } else { Flow::Continue }
    }
}

/// A form-factor engine that moves a bar by one for every row it computes
/// (the heat solvers ask for rows themselves: once for the dense matrix,
/// every sweep for Gauss-Seidel).
pub struct CountedRows<'a, E> {
    engine: &'a E,
    bar: &'a Bar,
    rows: AtomicU64,
}

impl<'a, E: FormFactorEngine> CountedRows<'a, E> {
    pub fn new(engine: &'a E, bar: &'a Bar) -> CountedRows<'a, E> {
        CountedRows { engine, bar, rows: AtomicU64::new(0) }
    }
}

impl<E: FormFactorEngine> FormFactorEngine for CountedRows<'_, E> {
    type Workspace = E::Workspace;

    fn mesh(&self) -> &Mesh {
        self.engine.mesh()
    }

    fn workspace(&self) -> E::Workspace {
        self.engine.workspace()
    }

    fn row(&self, shooter: usize, workspace: &mut E::Workspace, row: &mut FormFactorRow) {
        self.engine.row(shooter, workspace, row);
        self.count();
    }

    fn reciprocal(&self) -> bool {
        self.engine.reciprocal()
    }

    fn upper_row(&self, shooter: usize, workspace: &mut E::Workspace, row: &mut FormFactorRow) {
        self.engine.upper_row(shooter, workspace, row);
        self.count();
    }
}

impl<E: FormFactorEngine> CountedRows<'_, E> {
    fn count(&self) {
        let done = self.rows.fetch_add(1, Ordering::Relaxed) + 1;
        let n = self.engine.mesh().patches().len().max(1) as u64;
        self.bar.bar.set_position(done % n);
    }
}

impl Bar {
    /// A bar over the `rows` factor rows of a heat solve, with the
    /// iteration and its residual as the message.
    pub fn heat(rows: usize, quiet: bool) -> Bar {
        Bar::with_template(rows, "{elapsed_precise} [{bar:40}] {pos}/{len} rows {msg}", quiet)
    }

    /// Shows a finished iteration and says whether to stop.
    pub fn iteration(&self, iteration: usize, residual: f64) -> Flow {
        self.bar.set_message(format!("(iteration {iteration}, residual {residual:.2e})"));
        if stop_requested() { Flow::Stop } else { Flow::Continue }
    }
}
