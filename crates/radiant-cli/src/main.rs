//! The `radiant` command-line program: turns flags into validated options,
//! runs the library, reports errors as one clear message with exit code 2
//! for bad input, 1 for other failures and 130 when interrupted.

mod bench;
mod camera;
mod engines;
mod failure;
mod heat;
mod progress;
mod radiosity;
mod render;
mod render_checkpoint;
mod scene_args;
mod serve;
mod viewfactors;

use clap::{Parser, Subcommand};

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
    /// Reproduces a table of the source document on this machine.
    #[command(after_help = bench::EXAMPLES)]
    Bench(bench::Args),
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

fn main() {
    let cli = Cli::parse();
    progress::install_interrupt_handler();
    let result = match cli.command {
        Command::Viewfactors(args) => viewfactors::run(*args),
        Command::Heat(args) => heat::run(*args),
        Command::Radiosity(args) => radiosity::run(*args),
        Command::Render(args) => render::run(*args),
        Command::Bench(args) => bench::run(args),
    };
    if let Err(error) = result {
        eprintln!("radiant: error: {}", failure::describe(&error));
        std::process::exit(failure::exit_code(&error));
    }
}
