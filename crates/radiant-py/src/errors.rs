//! Failures as Python exceptions, worded as the command line words them
//! ([`radiant_cli::failure::describe`]): a refused allocation is a
//! `MemoryError`, bad input (a malformed file with its file:line, an
//! absurd option) a `ValueError`, a stopped run `radiant.Stopped`, and
//! anything else a `RuntimeError`.

use pyo3::exceptions::{PyException, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use radiant::limits::LimitError;
use radiant_cli::failure::{self, BadInput, Stopped as StoppedRun};

pyo3::create_exception!(
    radiant,
    Stopped,
    PyException,
    "A computation stopped before its end (its progress callback returned False); nothing was returned."
);

/// The exception for an error of the command layer or the library.
pub fn to_py(error: anyhow::Error) -> PyErr {
    let message = failure::describe(&error);
    if refused_memory(&error) {
        PyMemoryError::new_err(message)
    } else if error.chain().any(|e| e.is::<BadInput>()) {
        PyValueError::new_err(message)
    } else if error.chain().any(|e| e.is::<StoppedRun>()) {
        Stopped::new_err(message)
    } else {
        PyRuntimeError::new_err(message)
    }
}

/// True when a memory budget refused the work (looking inside the bad-input
/// mark, which wraps its cause).
fn refused_memory(error: &anyhow::Error) -> bool {
    error.chain().any(|e| {
        matches!(e.downcast_ref::<LimitError>(), Some(LimitError::Memory { .. }))
            || e.downcast_ref::<BadInput>().is_some_and(|b| refused_memory(&b.0))
    })
}

/// A bad-input error from a message (a `ValueError`).
pub fn bad_input(message: impl std::fmt::Display) -> PyErr {
    to_py(failure::bad_input_msg(message))
}

/// Converts the errors of a `Result` with [`to_py`].
pub trait IntoPyResult<T> {
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for anyhow::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
