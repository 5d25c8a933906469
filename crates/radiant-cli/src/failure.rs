//! How the program fails: bad input or an output that cannot be written
//! exits with code 2, anything else with 1, an interruption with 130; each
//! as one clear message, never a panic trace.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | done |
//! | 1 | internal failure (a bug, a GPU device lost) |
//! | 2 | bad input (flags, files, values, sizes over the limits) or an output that cannot be written |
//! | 130 | interrupted (Ctrl-C, or a stop from the preview): what was written is reported |

use std::fmt;
use std::io::Write as _;
use std::sync::Mutex;

/// The first failed write to stdout, if any.
static STDOUT_ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Writes a line to stdout (the crate's `println!`), remembering a failure.
pub fn print_stdout(args: fmt::Arguments) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")).and_then(|()| out.flush()) {
        let mut first = STDOUT_ERROR.lock().unwrap_or_else(|e| e.into_inner());
        first.get_or_insert_with(|| e.to_string());
    }
}

/// Writes a line to stderr (the crate's `eprintln!`); a failure is
/// dropped, as there is nowhere to report it.
pub fn print_stderr(args: fmt::Arguments) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|()| err.write_all(b"\n"));
}

/// An unwritable-output error when a write to stdout failed.
pub fn stdout_failure() -> anyhow::Result<()> {
    match STDOUT_ERROR.lock().unwrap_or_else(|e| e.into_inner()).take() {
        Some(e) => Err(bad_input_msg(format!("cannot write to standard output: {e}"))),
        None => Ok(()),
    }
}

/// Marks an error as the user's input being wrong (exit code 2).
#[derive(Debug)]
pub struct BadInput(pub anyhow::Error);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&describe(&self.0))
    }
}

/// An error and its causes as one line, leaving out causes whose text the
/// message already holds (library errors often quote their source).
pub fn describe(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if !message.contains(&text) {
            if !message.is_empty() {
                message.push_str(": ");
            }
            message.push_str(&text);
        }
    }
    message
}

impl std::error::Error for BadInput {}

/// Marks a run stopped by the user (exit code 130).
#[derive(Debug)]
pub struct Stopped(pub String);

impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Stopped {}

/// Wraps any error as bad input.
pub fn bad_input(error: impl Into<anyhow::Error>) -> anyhow::Error {
    BadInput(error.into()).into()
}

/// A bad-input error from a message.
pub fn bad_input_msg(message: impl fmt::Display) -> anyhow::Error {
    BadInput(anyhow::anyhow!("{message}")).into()
}

/// The exit code for an error: 2 for bad input (including a file that
/// cannot be read or written, and a size over the limits), 130 when
/// stopped, 1 otherwise.
pub fn exit_code(error: &anyhow::Error) -> i32 {
    let input_or_output = |e: &(dyn std::error::Error + 'static)| {
        e.is::<BadInput>()
            || e.is::<std::io::Error>()
            || e.is::<radiant::io::WriteError>()
            || e.is::<radiant::io::ImageWriteError>()
            || e.is::<radiant::limits::LimitError>()
    };
    if error.chain().any(|e| e.is::<Stopped>()) {
        130
    } else if error.chain().any(input_or_output) {
        2
    } else {
        1
    }
}

/// Extension to mark `Result` errors as bad input.
pub trait InputContext<T> {
    fn input(self) -> anyhow::Result<T>;
}

impl<T, E: Into<anyhow::Error>> InputContext<T> for Result<T, E> {
    fn input(self) -> anyhow::Result<T> {
        self.map_err(bad_input)
    }
}
