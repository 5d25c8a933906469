//! Reports (serde values of the library's report types) as Python dicts.

use pyo3::prelude::*;

/// `value` as the Python object `json.loads` makes of it.
pub fn to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (value.to_string(),))
}
