//! `radiant.heat(case, ...)`: net radiation exchange in an enclosure, the
//! steps of `radiant heat CASE.toml` (the library's case reader, mesh
//! loader and solver, the command line's engine) without the files: the
//! per-surface table of the CSV and a summary.

use crate::errors::{IntoPyResult, Stopped, bad_input, to_py};
use crate::viewfactors::{EngineArgs, subdivide};
use crate::watch::{self, Watch};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use radiant::formfactor::{FormFactorEngine, FormFactorRow};
use radiant::geom::Mesh;
use radiant::heat::{
    self, DEFAULT_CLOSURE_TOLERANCE, HeatCase, HeatSolution, Method, Nodes, Openings, SolveError,
    SolveOptions, SurfaceRow,
};
use radiant::progress::Flow;
use radiant::scene::{self, SurfaceMode};
use radiant_cli::engines::{AnyEngine, EngineVisitor};
use radiant_cli::failure::{InputContext, bad_input_msg};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The name a case given as a dict has in messages; its mesh path is
/// relative to the working directory.
const DICT_CASE: &str = "<case dict>";

/// Solves a heat case (a TOML file's path, or a dict with its keys);
/// returns the per-surface table (the CSV's columns) and a summary.
#[pyfunction(name = "heat")]
#[pyo3(signature = (
    case, *, solver="auto", subdivide=1, ff_method=None, resolution=None, emitter_subdivide=None,
    samples=None, seed=None, tolerance=1e-10, require_closed=false, progress=None
))]
#[allow(clippy::too_many_arguments)]
pub fn solve_case<'py>(
    py: Python<'py>,
    case: &Bound<'py, PyAny>,
    solver: &str,
    subdivide: u32,
    ff_method: Option<&str>,
    resolution: Option<u32>,
    emitter_subdivide: Option<u32>,
    samples: Option<u32>,
    seed: Option<u64>,
    tolerance: f64,
    require_closed: bool,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let requested = ff_method.map(EngineArgs::method).transpose()?;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(bad_input(format!("tolerance={tolerance}: give a positive number")));
    }
    let nodes = if subdivide > 1 { Nodes::Patches } else { Nodes::Surfaces };
    let solver = solver_method(solver)?;
    let case = read_case(case)?;
    let loaded = py.detach(|| case_mesh(&case)).py_err()?;
    crate::mesh::warn_all(py, &loaded.warnings)?;
    let mesh = loaded.mesh;
    let mut problem = case.problem(&mesh).input().py_err()?;
    if require_closed {
        problem.openings = Openings::RequireClosed { tolerance: DEFAULT_CLOSURE_TOLERANCE };
    }
    let patches = self::subdivide(&mesh, subdivide, None)?;
    let args = EngineArgs { method: requested, resolution, emitter_subdivide, samples, seed };
    let options = args.options(patches.patches().len())?;
    let node_count = match nodes {
        Nodes::Surfaces => patches.surfaces().len(),
        Nodes::Patches => patches.patches().len(),
    };
    let method = solver.unwrap_or_else(|| heat::method_for_size(node_count));
    let solve_options = SolveOptions { method, nodes, tolerance, ..SolveOptions::default() };
    let outcome = watch::run(py, progress, |watch| -> anyhow::Result<_> {
        let engine = AnyEngine::new(&patches, &options)?;
        Ok(engine.visit(Solve { problem: &problem, options: &solve_options, watch }))
    })?;
    let (solution, complete_factors) = outcome.value.py_err()?;
    let solution = solution.map_err(|e| solve_error(&case.file, e))?;
    if !complete_factors
        || (outcome.stopped_by_callback && solution.termination == heat::Termination::Stopped)
    {
        let when = if complete_factors {
            format!("after {} iterations", solution.iterations)
        } else {
            "during the view factors".to_string()
        };
        return Err(Stopped::new_err(format!("interrupted {when}; nothing was returned")));
    }
    Ok((table(py, &solution.surface_rows())?, summary(py, &solution)?))
}

/// The solver's name (as `radiant heat --method`); `None` for "auto",
/// which chooses by the node count as the command does.
fn solver_method(name: &str) -> PyResult<Option<Method>> {
    match name {
        "auto" => Ok(None),
        "direct" => Ok(Some(Method::Direct)),
        "gauss-seidel" => Ok(Some(Method::GaussSeidel)),
        "shooting" => Ok(Some(Method::Shooting)),
        other => Err(bad_input(format!(
            "solver={other:?}: give \"auto\", \"direct\", \"gauss-seidel\" or \"shooting\""
        ))),
    }
}

/// The case from a path, or from a dict through its TOML text.
fn read_case(case: &Bound<'_, PyAny>) -> PyResult<HeatCase> {
    if let Ok(dict) = case.cast::<PyDict>() {
        let table = toml_table(dict).map_err(|what| bad_input(format!("{DICT_CASE}: {what}")))?;
        let text = toml::to_string(&table).map_err(|e| bad_input(format!("{DICT_CASE}: {e}")))?;
        return HeatCase::parse(&text, Path::new(DICT_CASE)).input().py_err();
    }
    let path: PathBuf =
        case.extract().map_err(|_| bad_input("case: give the path of a case file or a dict"))?;
    HeatCase::read(&path).input().py_err()
}

/// The case's mesh, with errors named by the case's mesh line (as the
/// command line names them).
fn case_mesh(case: &HeatCase) -> anyhow::Result<scene::LoadedMesh> {
    let mesh_error = |e: &dyn std::fmt::Display| {
        bad_input_msg(format!("{}:{}: mesh: {e}", case.file.display(), case.mesh.line))
    };
    let path = radiant::io::input::resolve(Path::new(""), &case.mesh.value).map_err(|e| mesh_error(&e))?;
    scene::load_mesh(&path, SurfaceMode::Groups, &Default::default()).map_err(|e| mesh_error(&e))
}

/// A solver error as the command line classes it: a problem of the case
/// is bad input (ValueError) naming the case, a failure of the solver is not.
fn solve_error(file: &Path, e: SolveError) -> PyErr {
    match e {
        SolveError::Problem(_)
        | SolveError::Options(_)
        | SolveError::TooLargeForDirect { .. }
        | SolveError::NotClosed { .. }
        | SolveError::Undetermined
        | SolveError::NotFinite(_)
        | SolveError::Unphysical { .. } => bad_input(format!("{}: {e}", file.display())),
        other => to_py(anyhow::Error::new(other)),
    }
}

/// Runs the solver on whichever engine was built; also says whether every
/// factor row was computed (a stop during the factor pass leaves rows out).
struct Solve<'a> {
    problem: &'a heat::HeatProblem,
    options: &'a SolveOptions,
    watch: &'a Watch,
}

impl EngineVisitor for Solve<'_> {
    type Output = (Result<HeatSolution, SolveError>, bool);

    fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
        let watched = WatchedRows {
            engine,
            watch: self.watch,
            rows: AtomicUsize::new(0),
            skipped: AtomicBool::new(false),
        };
        let watch = self.watch;
        let mut observer = |_: &heat::Progress<'_>| watch.flow();
        let solution = heat::solve(self.problem, &watched, self.options, &mut observer);
        (solution, !watched.skipped.load(Ordering::Relaxed))
    }
}

/// An engine that counts its rows into the [`Watch`] and, once a stop is
/// asked for, returns empty rows so the factor pass ends at once (its
/// result is then discarded: see [`Solve`]).
struct WatchedRows<'a, E> {
    engine: &'a E,
    watch: &'a Watch,
    rows: AtomicUsize,
    skipped: AtomicBool,
}

impl<E: FormFactorEngine> FormFactorEngine for WatchedRows<'_, E> {
    type Workspace = E::Workspace;

    fn mesh(&self) -> &Mesh {
        self.engine.mesh()
    }

    fn workspace(&self) -> E::Workspace {
        self.engine.workspace()
    }

    fn row(&self, shooter: usize, workspace: &mut E::Workspace, row: &mut FormFactorRow) {
        self.watched(row, |row| self.engine.row(shooter, workspace, row));
    }

    fn reciprocal(&self) -> bool {
        self.engine.reciprocal()
    }

    fn upper_row(&self, shooter: usize, workspace: &mut E::Workspace, row: &mut FormFactorRow) {
        self.watched(row, |row| self.engine.upper_row(shooter, workspace, row));
    }
}

impl<E: FormFactorEngine> WatchedRows<'_, E> {
    /// Fills `row` by `fill` and counts it, or leaves it empty once a stop
    /// is asked for.
    fn watched(&self, row: &mut FormFactorRow, fill: impl FnOnce(&mut FormFactorRow)) {
        if self.watch.flow() == Flow::Stop {
            self.skipped.store(true, Ordering::Relaxed);
            row.clear();
            return;
        }
        fill(row);
        let done = self.rows.fetch_add(1, Ordering::Relaxed) + 1;
        let n = self.engine.mesh().patches().len().max(1);
        self.watch.record(done % n, n);
    }
}

/// The CSV's columns: `surface` (names) and the numbers as float64 arrays.
fn table<'py>(py: Python<'py>, rows: &[SurfaceRow]) -> PyResult<Bound<'py, PyDict>> {
    let table = PyDict::new(py);
    let mut columns = SurfaceRow::CSV_HEADER.split(',');
    if let Some(name) = columns.next() {
        table.set_item(name, rows.iter().map(|r| r.surface.clone()).collect::<Vec<_>>())?;
    }
    for (k, name) in columns.enumerate() {
        table.set_item(name, rows.iter().map(|r| r.values()[k]).collect::<Vec<_>>().into_pyarray(py))?;
    }
    Ok(table)
}

/// What `radiant heat --json` reports of the solve.
fn summary<'py>(py: Python<'py>, s: &HeatSolution) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::json!({
        "surfaces": s.surface_names.len(),
        "nodes": s.node_results.len(),
        "method": format!("{:?}", s.method),
        "iterations": s.iterations,
        "temperature_iterations": s.temperature_iterations,
        "termination": format!("{:?}", s.termination),
        "energy_residual": s.energy_residual,
        "open_heat_rate": s.open_heat_rate,
        "closure_max_deviation": s.closure.max_deviation,
        "seconds": s.elapsed.as_secs_f64(),
    });
    crate::json::to_py(py, &value)
}

/// A dict of case keys as a TOML table (str, bool, int, float, lists,
/// dicts and NumPy scalars); an error names the key path.
fn toml_table(dict: &Bound<'_, PyDict>) -> Result<toml::Table, String> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key.extract().map_err(|_| format!("key {key}: keys must be strings"))?;
        let value = toml_value(&value).map_err(|what| format!("{key}: {what}"))?;
        table.insert(key, value);
    }
    Ok(table)
}

fn toml_value(value: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    use toml::Value;
    if value.is_instance_of::<PyBool>() {
        return value.extract::<bool>().map(Value::Boolean).map_err(text);
    }
    if value.is_instance_of::<PyString>() {
        return value.extract::<String>().map(Value::String).map_err(text);
    }
    if value.is_instance_of::<PyInt>() {
        return value.extract::<i64>().map(Value::Integer).map_err(text);
    }
    if value.is_instance_of::<PyFloat>() {
        return value.extract::<f64>().map(Value::Float).map_err(text);
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return toml_table(dict).map(Value::Table);
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.extract().map_err(text)?;
        return items.iter().map(toml_value).collect::<Result<Vec<_>, _>>().map(Value::Array);
    }
    // NumPy scalars and arrays: their Python value.
    if let Ok(item) = value.call_method0("tolist") {
        return toml_value(&item);
    }
    let kind = value.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
    Err(format!("{kind} is not a TOML value"))
}

fn text(error: impl Into<PyErr>) -> String {
    error.into().to_string()
}
