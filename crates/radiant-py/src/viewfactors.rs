//! `radiant.view_factors(mesh, ...)`: the surface view-factor matrix, by
//! the engine the command line builds for the same method and options
//! ([`radiant_cli::engines::AnyEngine`]), so the values are the same bits
//! as `radiant viewfactors`'s.

use crate::errors::{IntoPyResult, Stopped, bad_input, to_py};
use crate::mesh::PyMesh;
use crate::watch;
use anyhow::Context;
use clap::ValueEnum;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use radiant::formfactor::hemicube;
use radiant::formfactor::{self, SurfaceMatrix};
use radiant::geom::{Mesh, Subdivision};
use radiant_cli::engines::{AnyEngine, EngineFlags, FlagNames, Method, MethodOptions};
use radiant_cli::preflight;
use std::time::Instant;

/// The engine options as given in Python (`None`: the command line's
/// default; `method` None: its `auto` choice by the patch count).
#[derive(Clone, Copy, Debug)]
pub struct EngineArgs {
    pub method: Option<Method>,
    pub resolution: Option<u32>,
    pub emitter_subdivide: Option<u32>,
    pub samples: Option<u32>,
    pub seed: Option<u64>,
}

/// The keyword names the errors give for the method and its tolerance.
const KEYWORDS: FlagNames = FlagNames { method: "method", tolerance: "tolerance" };

impl EngineArgs {
    /// Parses the method's command-line name.
    pub fn method(name: &str) -> PyResult<Method> {
        Method::from_str(name, false).map_err(|_| {
            let names: Vec<String> = Method::value_variants()
                .iter()
                .filter_map(|m| m.to_possible_value().map(|v| v.get_name().to_string()))
                .collect();
            bad_input(format!("method={name:?}: give one of {}", names.join(", ")))
        })
    }

    /// The options the command line resolves from the same flags for a
    /// mesh of `patches` patches ([`EngineFlags::resolve`]: its defaults,
    /// its checks, its `auto` choice).
    pub fn options(&self, patches: usize) -> PyResult<MethodOptions> {
        if self.samples == Some(0) {
            return Err(bad_input("samples=0: give at least one ray per patch"));
        }
        if let Some(resolution) = self.resolution {
            hemicube::validate_resolution(resolution)
                .map_err(|e| bad_input(format!("resolution={resolution}: {e}")))?;
        }
        let flags = EngineFlags {
            method: self.method,
            tolerance: None,
            resolution: self.resolution,
            coherence: None,
            grid: None,
            emitter_subdivide: self.emitter_subdivide,
            samples: self.samples,
            seed: self.seed,
        };
        flags.resolve(patches, KEYWORDS).map(|(options, _)| options).py_err()
    }
}

/// The patches a subdivision makes, refused (MemoryError, ValueError)
/// before allocating when there would be too many.
pub fn subdivide(mesh: &Mesh, factor: u32, max_area: Option<f64>) -> PyResult<Mesh> {
    if factor == 0 || factor > 1000 {
        return Err(bad_input(format!("subdivide={factor}: give a number from 1 to 1000")));
    }
    if let Some(a) = max_area.filter(|a| !(a.is_finite() && *a > 0.0)) {
        return Err(bad_input(format!("max_area={a}: give a positive area")));
    }
    let subdivision = Subdivision { factor, max_area };
    preflight::subdivision(mesh, subdivision, 1, "subdivide/max_area").py_err()?;
    Ok(mesh.subdivided(subdivision))
}

/// What [`view_factors`] returns: F, the surface names and the report.
type ViewFactors<'py> = (Bound<'py, PyArray2<f64>>, Vec<String>, Bound<'py, PyAny>);

/// The surface view-factor matrix F (F[i, j]: the fraction of the energy
/// leaving surface i that reaches surface j), the surface names and a
/// report (closure, reciprocity, the engine, time).
#[pyfunction]
#[pyo3(signature = (
    mesh, method=None, *, subdivide=1, max_area=None, resolution=None, emitter_subdivide=None,
    samples=None, seed=None, repair=false, progress=None
))]
#[allow(clippy::too_many_arguments)]
pub fn view_factors<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    method: Option<&str>,
    subdivide: u32,
    max_area: Option<f64>,
    resolution: Option<u32>,
    emitter_subdivide: Option<u32>,
    samples: Option<u32>,
    seed: Option<u64>,
    repair: bool,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<ViewFactors<'py>> {
    let method = Some(method.map(EngineArgs::method).transpose()?.unwrap_or(Method::Exact));
    preflight::dense_matrix(mesh.mesh.surfaces().len()).py_err()?;
    let patches = self::subdivide(&mesh.mesh, subdivide, max_area)?;
    let options = EngineArgs { method, resolution, emitter_subdivide, samples, seed }
        .options(patches.patches().len())?;
    let start = Instant::now();
    let outcome = watch::run(py, progress, |watch| -> anyhow::Result<_> {
        let engine = AnyEngine::new(&patches, &options)?;
        let matrix = engine.surface_matrix(watch);
        Ok(matrix)
    })?;
    let mut matrix = match outcome.value.py_err()? {
        Ok(matrix) => matrix,
        Err(stop) => {
            return Err(Stopped::new_err(format!("interrupted: view factors {stop}; nothing was returned")));
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let repaired = if repair {
        Some(formfactor::repair_closure(&mut matrix).context("repair failed").map_err(to_py)?)
    } else {
        None
    };
    let report = serde_json::json!({
        "surfaces": matrix.len(),
        "patches": patches.patches().len(),
        "method": options.method,
        "resolution": options.hemicube.resolution,
        "seconds": seconds,
        "threads": rayon::current_num_threads(),
        "stats": formfactor::matrix_stats(&matrix, &patches),
        "repair": repaired,
    });
    let names = matrix.names().to_vec();
    Ok((matrix_array(py, matrix)?, names, crate::json::to_py(py, &report)?))
}

/// The matrix as an (s, s) float64 array that owns the values.
fn matrix_array(py: Python<'_>, matrix: SurfaceMatrix) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let s = matrix.len();
    matrix.values().to_vec().into_pyarray(py).reshape([s, s])
}
