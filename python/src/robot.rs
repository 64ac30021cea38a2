//! `Robot`: a bundled robot or a robot description, loaded and compiled once.

use crate::OrValueError;
use pyo3::prelude::*;
use std::sync::Arc;

/// A robot: a bundled name (robonova, nao, t1, k1) or a robot description (.toml) over an MJCF
/// or URDF model, compiled by MuJoCo.
#[pyclass(frozen, module = "tfswalk")]
pub struct Robot {
    pub(crate) inner: Arc<sim::Robot>,
}

impl Robot {
    /// The robot `arg` names: a `Robot` itself or a name/path string.
    pub(crate) fn resolve(arg: &Bound<'_, PyAny>) -> PyResult<Arc<sim::Robot>> {
        if let Ok(r) = arg.cast::<Robot>() {
            return Ok(r.get().inner.clone());
        }
        let name: String = arg.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "robot: a tfswalk.Robot or a bundled name / description path (str)",
            )
        })?;
        Ok(Arc::new(study::walks::load_robot(&name).py()?))
    }
}

#[pymethods]
impl Robot {
    /// Loads a bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_toml: &str) -> PyResult<Robot> {
        let arg = name_or_toml.to_string();
        let inner = py.detach(|| study::walks::load_robot(&arg)).py()?;
        Ok(Robot {
            inner: Arc::new(inner),
        })
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// Where it was loaded from: the bundled name or the description's path.
    #[getter]
    fn origin(&self) -> String {
        self.inner.origin.clone()
    }

    /// Degrees of freedom of its model.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Total mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }

    /// Torso height standing in the rest pose (m).
    #[getter]
    fn standing_height(&self) -> f64 {
        self.inner.standing_height()
    }

    /// Control period (s): one joint command per period.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.spec.control_period
    }

    /// The gait joints' names mapped to the model's joint names.
    #[getter]
    fn joints(&self) -> std::collections::BTreeMap<String, String> {
        self.inner
            .spec
            .joints
            .iter()
            .map(|(k, v)| (k.clone(), v.joint.clone()))
            .collect()
    }

    /// The robot's search space for `model` (sm, am, cm, xm): (lower, upper) arrays, the
    /// parameters in `tfswalk.gait.model_params(model)` order.
    fn bounds<'py>(&self, py: Python<'py>, model: &str) -> PyResult<crate::Box2<'py>> {
        let model = crate::walk::model(model)?;
        Ok(crate::box2(py, self.inner.space.limits(model)))
    }

    /// The optimizer settings `tfswalk optimize --algo ALGO` uses on this robot (the paper's
    /// Table 8 PSO on the Nao, the defaults elsewhere), as JSON text with its "algo" field.
    fn optimizer_settings(&self, algo: &str) -> PyResult<String> {
        let a: optim::Algo = algo
            .parse()
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
        serde_json::to_string(&study::run::optimizer_for(a, &self.inner)).py()
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}: {} DOF, {:.2} kg, standing {:.3} m)",
            self.inner.name(),
            self.inner.dof(),
            self.inner.mass(),
            self.inner.standing_height()
        )
    }
}

/// The bundled robots' names.
#[pyfunction]
pub fn bundled_robots() -> Vec<&'static str> {
    sim::BUNDLED.iter().map(|b| b.name).collect()
}
