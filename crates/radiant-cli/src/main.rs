//! The `radiant` command-line program: turns flags into validated options,
//! runs the library, reports errors as one clear message with exit code 2
//! for bad input or an output that cannot be written, 1 for other
//! failures and 130 when interrupted (see [`failure`] and the README's
//! table).

/// `println!` that does not panic when stdout cannot be written (a full
/// disk, a closed pipe): the failure is remembered and the program exits
/// with code 2 at the end ([`failure::stdout_failure`]).
macro_rules! println {
    () => { $crate::failure::print_stdout(format_args!("")) };
    ($($arg:tt)*) => { $crate::failure::print_stdout(format_args!($($arg)*)) };
}

/// `eprintln!` that does not panic when stderr cannot be written: there is
/// nowhere left to report it, so the message is dropped.
macro_rules! eprintln {
    () => { $crate::failure::print_stderr(format_args!("")) };
    ($($arg:tt)*) => { $crate::failure::print_stderr(format_args!($($arg)*)) };
}

mod animate;
mod bench;
mod camera;
mod fit_brdf;
mod heat;
mod merge;
mod progress;
mod radiosity;
mod render;
mod render_checkpoint;
mod render_gsii;
mod render_output;
mod render_phases;
mod render_pmm;
mod render_shard;
mod render_watch;
mod scene_args;
mod serve;
mod shard;
mod simplify;
mod viewfactors;

use clap::{Parser, Subcommand};
use radiant_cli::{engines, failure, preflight};

/// Progressive radiant energy transfer: form factors, radiosity, radiation
/// heat transfer and image synthesis.
#[derive(Parser)]
#[command(name = "radiant", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Computes the radiation view-factor (form-factor) matrix of a mesh.
    #[command(after_help = viewfactors::EXAMPLES)]
    Viewfactors(Box<viewfactors::Args>),
    /// Radiation heat transfer in an enclosure (net radiation method).
    #[command(after_help = heat::EXAMPLES)]
    Heat(Box<heat::Args>),
    /// Progressive refinement radiosity of a scene (interruptible, resumable).
    #[command(after_help = radiosity::EXAMPLES)]
    Radiosity(Box<radiosity::Args>),
    /// Renders a scene (default: the built-in Cornell box) to EXR and PNG.
    #[command(after_help = render::EXAMPLES)]
    Render(Box<render::Args>),
    /// Solves and renders an animated scene frame by frame, each frame
    /// from the previous one's solution (interruptible, resumable).
    #[command(after_help = animate::EXAMPLES)]
    Animate(Box<animate::Args>),
    /// Fits Ward's or Sandford-Robertson's BRDF to measured samples, point by
    /// point and by lobe features.
    #[command(after_help = fit_brdf::EXAMPLES)]
    FitBrdf(Box<fit_brdf::Args>),
    /// Simplifies a scene for indirect illumination (GSII): clusters of
    /// small surfaces become boxes; writes OBJ or TOML and a report.
    #[command(after_help = simplify::EXAMPLES)]
    Simplify(Box<simplify::Args>),
    /// Joins the parts of a sharded run (--shard I/N) into exactly what
    /// one machine would have written.
    #[command(after_help = merge::EXAMPLES)]
    Merge(Box<merge::Args>),
    /// Reproduces a table of the source document on this machine.
    #[command(after_help = bench::EXAMPLES)]
    Bench(Box<bench::Args>),
}

/// Options every subcommand shares.
#[derive(clap::Args, Clone, Debug)]
pub struct Common {
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// No progress bars or summaries on stderr.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Prints a one-line JSON summary on stdout.
    #[arg(long, global = true)]
    pub json: bool,
    /// Refuses files a scene or case refers to (meshes, material
    /// libraries, glTF buffers and images) that lie outside DIR, through
    /// `..`, absolute paths or links. Default: off; with --serve, the
    /// scene file's directory.
    #[arg(long, global = true, value_name = "DIR")]
    pub sandbox: Option<std::path::PathBuf>,
}

impl Common {
    /// Sets up the global thread pool.
    pub fn thread_pool(&self) -> anyhow::Result<()> {
        if let Some(n) = self.threads {
            if n == 0 || n > 4096 {
                return Err(failure::bad_input_msg(format!("--threads {n}: give a number from 1 to 4096")));
            }
            rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
        }
        Ok(())
    }
}

/// The command line, every argument allowed to take a negative number
/// (so `--time -1` is refused by the command's own check, with a message
/// about the value, not as "unexpected argument").
fn command_line() -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    fn negatives(command: clap::Command) -> clap::Command {
        command.mut_args(|a| a.allow_negative_numbers(true)).mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// The directory scene references must stay in: --sandbox, else for a
/// served run the scene file's directory (the working directory for a
/// built-in scene).
fn sandbox(command: &Command) -> Option<std::path::PathBuf> {
    let (common, served, scene) = match command {
        Command::Render(a) => (&a.common, a.serve.serve.is_some(), a.scene.as_ref()),
        Command::Radiosity(a) => (&a.common, a.serve.serve.is_some(), a.scene.as_ref()),
        Command::Animate(a) => (&a.common, false, a.scene.as_ref()),
        Command::Viewfactors(a) => (&a.common, false, None),
        Command::Heat(a) => (&a.common, false, None),
        Command::FitBrdf(a) => (&a.common, false, None),
        Command::Bench(a) => (&a.common, false, None),
        Command::Merge(a) => (&a.common, false, None),
        Command::Simplify(a) => (&a.common, false, a.scene.as_ref()),
    };
    let scene_dir = || scene.and_then(|s| s.parent()).filter(|d| !d.as_os_str().is_empty());
    common.sandbox.clone().or_else(|| served.then(|| scene_dir().unwrap_or(std::path::Path::new(".")).into()))
}

fn run(command: Command) -> anyhow::Result<()> {
    if let Some(dir) = sandbox(&command) {
        radiant::io::input::set_sandbox(Some(&dir))
            .map_err(|e| failure::bad_input_msg(format!("--sandbox {}: {e}", dir.display())))?;
    }
    match command {
        Command::Viewfactors(args) => viewfactors::run(*args),
        Command::Heat(args) => heat::run(*args),
        Command::Radiosity(args) => radiosity::run(*args),
        Command::Render(args) => render::run(*args),
        Command::Animate(args) => animate::run(*args),
        Command::FitBrdf(args) => fit_brdf::run(*args),
        Command::Bench(args) => bench::run(*args),
        Command::Merge(args) => merge::run(*args),
        Command::Simplify(args) => simplify::run(*args),
    }
}

fn main() {
    let cli = command_line();
    progress::install_interrupt_handler();
    let result = run(cli.command).and_then(|()| failure::stdout_failure());
    if let Err(error) = result {
        eprintln!("radiant: error: {}", failure::describe(&error));
        std::process::exit(failure::exit_code(&error));
    }
}
