//! `Optimizer`: the project's PSO, GA and CMA-ES through ask/tell.

use crate::robot::Robot;
use crate::walk::model;
use crate::{OrValueError, rows};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use optim::{AnyOptimizer, Bounds, Optimizer as _, OptimizerConfig};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Mutex;

/// An optimizer (pso, ga or cmaes) over a box, asked for candidates and told their fitness
/// (higher is better). Its state is JSON (`to_json`/`from_json`), as a run's checkpoint.json
/// holds it.
#[pyclass(frozen, module = "tfswalk")]
pub struct Optimizer {
    inner: Mutex<AnyOptimizer>,
}

impl Optimizer {
    fn lock(&self) -> std::sync::MutexGuard<'_, AnyOptimizer> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl Optimizer {
    /// `algo` ("pso", "ga", "cmaes") over the box [`lower`, `upper`], seeded with `seed`.
    /// `settings` (JSON text of the optimizer's fields, e.g. '{"particles": 20}' or
    /// '{"sigma0": 0.2, "noise_handling": "uh"}') override the defaults; unknown fields and bad
    /// values are refused naming the field.
    #[new]
    #[pyo3(signature = (algo, lower, upper, seed = 1, settings = None))]
    fn new(
        algo: &str,
        lower: PyReadonlyArray1<'_, f64>,
        upper: PyReadonlyArray1<'_, f64>,
        seed: u64,
        settings: Option<&str>,
    ) -> PyResult<Optimizer> {
        let config = config(algo, settings)?;
        let bounds = Bounds::new(lower.as_slice()?.to_vec(), upper.as_slice()?.to_vec()).py()?;
        Ok(Optimizer {
            inner: Mutex::new(config.build(bounds, seed)),
        })
    }

    /// `algo` over `robot`'s search space for `model`, with the settings `tfswalk optimize
    /// --algo` uses on that robot (the paper's PSO of Table 8 on the Nao) unless `settings`
    /// says otherwise.
    #[staticmethod]
    #[pyo3(signature = (robot, model, algo = "pso", seed = 1, settings = None))]
    fn for_robot(
        robot: &Bound<'_, PyAny>,
        model: &str,
        algo: &str,
        seed: u64,
        settings: Option<&str>,
    ) -> PyResult<Optimizer> {
        let robot = Robot::resolve(robot)?;
        let m = self::model(model)?;
        let config = match settings {
            Some(_) => config(algo, settings)?,
            None => {
                let a: optim::Algo = algo.parse().map_err(PyValueError::new_err)?;
                study::run::optimizer_for(a, &robot)
            }
        };
        let (lo, hi) = robot.space.limits(m);
        let bounds = Bounds::new(lo, hi).py()?;
        Ok(Optimizer {
            inner: Mutex::new(config.build(bounds, seed)),
        })
    }

    /// The next candidates, shape (n, d).
    fn ask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let batch = self.lock().ask();
        Ok(PyArray2::from_vec2(py, &batch)?)
    }

    /// Tells the points evaluated (shape (n, d); those asked, or others) and their fitness.
    fn tell(&self, x: &Bound<'_, PyAny>, fitness: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let mut opt = self.lock();
        let d = opt.bounds().dim();
        let points = rows(x, Some(d), "x")?;
        let f = fitness.as_slice()?;
        if f.len() != points.len() {
            return Err(PyValueError::new_err(format!(
                "fitness: {} values for {} points",
                f.len(),
                points.len()
            )));
        }
        if let Some(i) = f.iter().position(|v| v.is_nan()) {
            return Err(PyValueError::new_err(format!(
                "fitness[{i}] = NaN: every fitness must be a number (a fall is a low one)"
            )));
        }
        opt.tell(&points, f);
        Ok(())
    }

    /// The best point told so far and its fitness, or None.
    #[getter]
    fn best<'py>(&self, py: Python<'py>) -> Option<(Bound<'py, PyArray1<f64>>, f64)> {
        self.lock()
            .best()
            .map(|(x, f)| (x.to_vec().into_pyarray(py), f))
    }

    /// Why the optimizer considers its search over (tolfun, tolx, stagnation, conditioncov),
    /// or None.
    #[getter]
    fn termination(&self) -> Option<&'static str> {
        self.lock().termination().map(|t| t.name())
    }

    /// The algorithm's name.
    #[getter]
    fn algo(&self) -> &'static str {
        self.lock().algo().name()
    }

    /// The search box as (lower, upper).
    #[getter]
    fn bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let opt = self.lock();
        let b = opt.bounds();
        (b.lo.clone().into_pyarray(py), b.hi.clone().into_pyarray(py))
    }

    /// The whole state as JSON text (restore with `Optimizer.from_json`: it continues bit for
    /// bit).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&*self.lock()).py()
    }

    /// An optimizer from `to_json`'s text, checked for consistency.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Optimizer> {
        let opt: AnyOptimizer = study::config::parse_json("optimizer state", text).py()?;
        opt.validate().map_err(PyValueError::new_err)?;
        Ok(Optimizer {
            inner: Mutex::new(opt),
        })
    }

    fn __repr__(&self) -> String {
        let opt = self.lock();
        format!(
            "Optimizer({}, {} dimensions)",
            opt.algo().name(),
            opt.bounds().dim()
        )
    }
}

/// The optimizer config of `algo` with `settings` (JSON object text) over its defaults.
fn config(algo: &str, settings: Option<&str>) -> PyResult<OptimizerConfig> {
    let a: optim::Algo = algo.parse().map_err(PyValueError::new_err)?;
    let mut v = serde_json::to_value(OptimizerConfig::default_for(a)).py()?;
    if let Some(text) = settings {
        let extra: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
        let Some(extra) = extra.as_object() else {
            return Err(PyValueError::new_err("settings: must be a JSON object"));
        };
        for (k, x) in extra {
            v[k] = x.clone();
        }
    }
    v["algo"] = serde_json::json!(a.name());
    let config: OptimizerConfig = study::config::parse_json("settings", &v.to_string()).py()?;
    config
        .check()
        .map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
    Ok(config)
}
