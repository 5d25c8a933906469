//! `radiant._radiant`, the native module of the Python package `radiant`
//! (`python/radiant/__init__.py` wraps it): meshes as NumPy arrays, view
//! factors, heat cases and rendered images through the same library calls,
//! engine choice and render options as the `radiant` command, the GIL
//! released while Rust works.

mod errors;
mod heat;
mod json;
mod mesh;
mod render;
mod viewfactors;
mod watch;

use pyo3::prelude::*;

#[pymodule]
fn _radiant(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("Stopped", m.py().get_type::<errors::Stopped>())?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_function(wrap_pyfunction!(mesh::load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::builtin_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors::view_factors, m)?)?;
    m.add_function(wrap_pyfunction!(heat::solve_case, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    Ok(())
}
