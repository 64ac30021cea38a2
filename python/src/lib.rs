//! `tfswalk._tfswalk`, the compiled half of the Python package `tfswalk` (python/tfswalk): the
//! workspace's library crates behind PyO3 classes and functions. The Python half adds the
//! keyword-argument front ends, the `gait` and `distributed` modules and the type stubs.
//!
//! Every long call releases the GIL (`Python::detach`) and runs on the Rust evaluator's own thread
//! pool; every error is a Python `ValueError` whose text is the command line's message, never a
//! crash of the interpreter.

use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod evaluator;
mod optimizer;
mod robot;
mod run;
mod walk;

/// An error of the library as a Python `ValueError`, its causes joined as the CLI prints them.
pub(crate) fn value_error(e: impl Into<anyhow::Error>) -> PyErr {
    PyValueError::new_err(format!("{:#}", e.into()))
}

/// A library result as a Python result.
pub(crate) trait OrValueError<T> {
    /// The error as a `ValueError`.
    fn py(self) -> PyResult<T>;
}

impl<T, E: Into<anyhow::Error>> OrValueError<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(value_error)
    }
}

/// `x` (a 2-D numpy array, or anything numpy turns into one) as rows, checked: 2-D, `dim`
/// columns (when given), every number finite. `what` names the argument in errors.
pub(crate) fn rows(
    x: &Bound<'_, PyAny>,
    dim: Option<usize>,
    what: &str,
) -> PyResult<Vec<Vec<f64>>> {
    let py = x.py();
    let np = py.import("numpy")?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let a = np
        .call_method("ascontiguousarray", (x,), Some(&kwargs))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    let a = a.cast_into::<numpy::PyArray2<f64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{what}: shape {shape:?}: must be 2-D (one row per candidate, one column per parameter)"
        ))
    })?;
    let a = a.readonly();
    let a = a.as_array();
    let (n, d) = a.dim();
    if let Some(dim) = dim
        && d != dim
    {
        return Err(PyValueError::new_err(format!(
            "{what}: shape ({n}, {d}): needs {dim} columns (one per parameter)"
        )));
    }
    let v: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
    study::remote::check_batch(&v, d).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    Ok(v)
}

/// A float vector for Python.
pub(crate) type Vector<'py> = Bound<'py, numpy::PyArray1<f64>>;

/// A search box for Python: (lower, upper).
pub(crate) type Box2<'py> = (Vector<'py>, Vector<'py>);

/// `(lo, hi)` as numpy arrays.
pub(crate) fn box2(py: Python<'_>, (lo, hi): (Vec<f64>, Vec<f64>)) -> Box2<'_> {
    use numpy::IntoPyArray;
    (lo.into_pyarray(py), hi.into_pyarray(py))
}

/// The module.
#[pymodule]
fn _tfswalk(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("COMMIT", study::commit())?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<walk::Gait>()?;
    m.add_class::<evaluator::Evaluator>()?;
    m.add_class::<optimizer::Optimizer>()?;
    m.add_function(wrap_pyfunction!(walk::models, m)?)?;
    m.add_function(wrap_pyfunction!(walk::model_params, m)?)?;
    m.add_function(wrap_pyfunction!(walk::presets, m)?)?;
    m.add_function(wrap_pyfunction!(walk::joints, m)?)?;
    m.add_function(wrap_pyfunction!(robot::bundled_robots, m)?)?;
    m.add_function(wrap_pyfunction!(run::optimize, m)?)?;
    m.add_function(wrap_pyfunction!(run::worker_config, m)?)?;
    m.add_function(wrap_pyfunction!(run::replay, m)?)?;
    m.add_function(wrap_pyfunction!(run::course, m)?)?;
    Ok(())
}
