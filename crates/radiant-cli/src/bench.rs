//! `radiant bench`: the source document's tables and our comparisons,
//! re-measured on this machine, every ratio from one run.

mod accuracy;
mod heat;
mod mitsuba;
mod prr;
mod scaling;
mod table1;

use crate::Common;
use anyhow::Result;

pub const EXAMPLES: &str = "Examples:
  radiant bench table1                       # the paper's Table 1 (hemi-cube variants)
  radiant bench table1 --variants sc,sc+pc   # chosen variants (SW always runs)
  radiant bench table1 --resolutions 50      # a quicker run
  radiant bench accuracy                     # accuracy vs time against View3D on geometry 2
  radiant bench accuracy --geometry 1 --quick  # the same on geometry 1 (64 cubes)
  radiant bench scaling --sizes 1000,4000    # time and memory against N
  radiant bench mitsuba --budgets 1,10,60    # equal-time RMSE against Mitsuba 3 (Cornell box)
  radiant bench prr --elements 1000,10000    # PRR time to 10 %, 1 %, 0.1 % unshot
  radiant bench heat --sizes 1000,10000      # Gauss-Seidel heat: time per sweep, memory / N";

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub table: Table,
    #[command(flatten)]
    pub common: Common,
}

#[derive(clap::Subcommand, Debug)]
pub enum Table {
    /// Table 1 of the hemi-cube paper: time per variant (the paper's SW,
    /// SC, PC, SC+PC; radiant's FC and SB), geometries 1 and 2.
    Table1(table1::Args),
    /// Accuracy against time for each method on geometry 1 or 2, against
    /// View3D's tight matrices in data/reference/viewfactors.
    Accuracy(accuracy::Args),
    /// Time and peak memory against the number of patches.
    Scaling(scaling::Args),
    /// Equal-time image error (RMSE against a reference) of the path
    /// tracer against Mitsuba 3 on the same Cornell box scene file.
    Mitsuba(mitsuba::Args),
    /// Progressive refinement radiosity: time to 10 %, 1 %, 0.1 % unshot
    /// on geometry 1 and the Cornell box.
    Prr(prr::Args),
    /// Heat transfer, row-at-a-time Gauss-Seidel on patch nodes: time per
    /// sweep, sweeps, peak memory per node.
    Heat(heat::Args),
}

pub fn run(args: Args) -> Result<()> {
    args.common.thread_pool()?;
    match args.table {
        Table::Table1(t) => table1::run(t, &args.common),
        Table::Accuracy(t) => accuracy::run(t, &args.common),
        Table::Scaling(t) => scaling::run(t, &args.common),
        Table::Mitsuba(t) => mitsuba::run(t, &args.common),
        Table::Prr(t) => prr::run(t, &args.common),
        Table::Heat(t) => heat::run(t, &args.common),
    }
}

/// Runs `f` on a pool of `threads` threads and returns its result and the
/// wall-clock seconds it took.
pub fn timed<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<(T, f64)> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    Ok(pool.install(|| {
        let start = std::time::Instant::now();
        let value = f();
        (value, start.elapsed().as_secs_f64())
    }))
}

/// CPU seconds the calling thread has run so far (Linux: the first field
/// of /proc/thread-self/schedstat, nanoseconds); `None` where unreadable.
pub fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(nanos * 1e-9)
}

/// Runs `f` on a pool of one thread and returns its result, the wall
/// seconds and the CPU seconds of that thread (the paper's measure; on a
/// loaded machine much steadier than the wall clock, which also counts
/// the time spent waiting for a core).
pub fn timed_one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> Result<(T, f64, Option<f64>)> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    Ok(pool.install(|| {
        let (start, cpu) = (std::time::Instant::now(), thread_cpu_seconds());
        let value = f();
        let cpu = cpu.zip(thread_cpu_seconds()).map(|(a, b)| b - a);
        (value, start.elapsed().as_secs_f64(), cpu)
    }))
}

/// Peak resident memory of this process so far (MiB), from /proc.
pub fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
