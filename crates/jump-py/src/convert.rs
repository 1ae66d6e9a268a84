//! At the boundary: serde records to Python objects (through JSON text, whose numbers
//! round-trip bit for bit), rows of numbers to 2-D numpy arrays, Python sequences to knots.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

/// `value` as Python's `json.loads` of its JSON text: dicts, lists, floats, None.
pub fn to_python<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("serialising a record: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// The rows (each of `width` numbers) as a float64 array of shape `(rows, width)`.
pub fn rows<'py, R: AsRef<[f64]>>(py: Python<'py>, rows: &[R], width: usize) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.as_ref().iter().copied()).collect();
    let n = flat.len().checked_div(width).unwrap_or(rows.len());
    Array2::from_shape_vec((n, width), flat)
        .expect("every row has `width` numbers")
        .into_pyarray(py)
}

/// Knot values muscle-major (`n_muscles x knots`) as an array of that shape.
pub fn knots<'py>(py: Python<'py>, params: &[f64], n_muscles: usize) -> Bound<'py, PyArray2<f64>> {
    let k = params.len().checked_div(n_muscles).unwrap_or(0);
    Array2::from_shape_vec((n_muscles, k), params.to_vec())
        .expect("muscle-major knots")
        .into_pyarray(py)
}

/// A Python number or array-like as float64 values (flattened, C order) and its shape.
pub fn floats(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let array = py.import("numpy")?.call_method1("asarray", (value, "float64"))?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    let flat: Vec<f64> = array.call_method0("ravel")?.call_method0("tolist")?.extract()?;
    Ok((flat, shape))
}

/// Show `text` as a Python `UserWarning` (the CLI prints it as `warning: ...`).
pub fn warn(py: Python<'_>, text: &str) -> PyResult<()> {
    py.import("warnings")?.call_method1(
        "warn",
        (text, py.get_type::<pyo3::exceptions::PyUserWarning>(), 2),
    )?;
    Ok(())
}
