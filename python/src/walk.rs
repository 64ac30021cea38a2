//! Walks: the gait models, presets and gait files, and the targets a walk commands.

use crate::OrValueError;
use gait::{GaitFile, KneeVariant, Model, Params};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

const MODELS: [Model; 4] = [Model::Sm, Model::Am, Model::Cm, Model::Xm];

/// A walking model by name, the error listing the models.
pub(crate) fn model(name: &str) -> PyResult<Model> {
    name.parse().map_err(PyValueError::new_err)
}

/// The walking models' names, smallest first (sm ⊂ am ⊂ cm ⊂ xm).
#[pyfunction]
pub fn models() -> Vec<&'static str> {
    MODELS.iter().map(|m| m.name()).collect()
}

/// The parameters of `model`, in the order of its vectors (search points, bounds).
#[pyfunction]
pub fn model_params(model: &str) -> PyResult<Vec<&'static str>> {
    Ok(self::model(model)?
        .params()
        .iter()
        .map(|p| p.name())
        .collect())
}

/// The presets' names (paper:…, learned:…).
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    gait::preset_names()
}

/// The gait joints' names, in the column order of `Gait.targets` and `Gait.sample`.
#[pyfunction]
pub fn joints() -> Vec<&'static str> {
    gait::WALK_JOINTS.iter().map(|j| j.name()).collect()
}

/// A walk: a model, its parameter values and how it is played (knee equation, heading hold,
/// start-up ramp, transfer adjustments), as a gait file holds it.
#[pyclass(frozen, module = "tfswalk")]
#[derive(Clone)]
pub struct Gait {
    pub(crate) file: GaitFile,
}

impl Gait {
    /// The walk `arg` names: a `Gait` itself or a preset name / gait file path string.
    pub(crate) fn resolve(arg: &Bound<'_, PyAny>) -> PyResult<GaitFile> {
        if let Ok(g) = arg.cast::<Gait>() {
            return Ok(g.get().file.clone());
        }
        let name: String = arg.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "gait: a tfswalk.Gait or a preset name / gait file path (str)",
            )
        })?;
        study::walks::load_gait(&name).py()
    }
}

#[pymethods]
impl Gait {
    /// A preset (paper:…, learned:…) or a gait file (.json).
    #[staticmethod]
    fn load(preset_or_file: &str) -> PyResult<Gait> {
        Ok(Gait {
            file: study::walks::load_gait(preset_or_file).py()?,
        })
    }

    /// A gait file's JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Gait> {
        Ok(Gait {
            file: GaitFile::from_json(text).py()?,
        })
    }

    /// The walk of `model` at point `x` (parameters in `model_params(model)` order), played
    /// with `knee` ("paper", the equation as printed, or "smooth"; default "paper", as `tfswalk
    /// optimize`).
    #[staticmethod]
    #[pyo3(signature = (model, x, knee = None))]
    fn from_vector(
        model: &str,
        x: PyReadonlyArray1<'_, f64>,
        knee: Option<&str>,
    ) -> PyResult<Gait> {
        let m = self::model(model)?;
        let x = x.as_slice()?;
        if x.len() != m.dim() {
            return Err(PyValueError::new_err(format!(
                "x: {} numbers for model {} of {} parameters",
                x.len(),
                m.name(),
                m.dim()
            )));
        }
        study::remote::check_batch(&[x.to_vec()], m.dim())
            .map_err(|e| PyValueError::new_err(format!("x: {e}")))?;
        let mut file = GaitFile::new(m, Params::from_vector(m, x));
        if let Some(k) = knee {
            file.knee = k.parse::<KneeVariant>().map_err(PyValueError::new_err)?;
        }
        file.check().py()?;
        Ok(Gait { file })
    }

    /// The walking model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.file.model.name()
    }

    /// The knee equation ("paper" or "smooth").
    #[getter]
    fn knee(&self) -> &'static str {
        self.file.knee.name()
    }

    /// The period T (s), with the file's transfer adjustments.
    #[getter]
    fn period(&self) -> f64 {
        self.file.gait().period()
    }

    /// The model's parameters by name.
    #[getter]
    fn params(&self) -> std::collections::BTreeMap<&'static str, f64> {
        self.file
            .model
            .params()
            .iter()
            .map(|p| (p.name(), self.file.params.get(*p)))
            .collect()
    }

    /// The parameters as a vector of `model` (default: its own; a larger model gets zeros for
    /// the parameters this walk lacks).
    #[pyo3(signature = (model = None))]
    fn to_vector<'py>(
        &self,
        py: Python<'py>,
        model: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = match model {
            Some(m) => self::model(m)?,
            None => self.file.model,
        };
        Ok(self.file.params.to_vector(m).into_pyarray(py))
    }

    /// The joint targets (rad) at time `t` (s), in `joints()` order.
    fn targets<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!(
                "t = {t}: must be a finite time"
            )));
        }
        let q = self.file.gait().targets(t);
        Ok(gait::walk_targets(&q).to_vec().into_pyarray(py))
    }

    /// The joint targets sampled at `rate` Hz for `duration` s: (times of shape (n,), targets of
    /// shape (n, 12) in `joints()` order), as `tfswalk gait sample` writes them.
    #[pyo3(signature = (duration = 2.0, rate = 100.0))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        duration: f64,
        rate: f64,
    ) -> PyResult<(crate::Vector<'py>, Bound<'py, PyArray2<f64>>)> {
        study::limits::seconds("duration", duration, false).py()?;
        study::limits::rate("rate", rate).py()?;
        let s = self.file.gait().sample(duration, rate);
        let t: Vec<f64> = s.iter().map(|(t, _)| *t).collect();
        let q: Vec<Vec<f64>> = s
            .iter()
            .map(|(_, q)| gait::walk_targets(q).to_vec())
            .collect();
        Ok((t.into_pyarray(py), PyArray2::from_vec2(py, &q)?))
    }

    /// The gait file's JSON text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.file.to_json()).py()
    }

    /// Writes the gait file (atomically).
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.file.save(&path).py()
    }

    fn __repr__(&self) -> String {
        let p: Vec<String> = self
            .file
            .model
            .params()
            .iter()
            .map(|p| format!("{}={:.4}", p.name(), self.file.params.get(*p)))
            .collect();
        format!("Gait({}: {})", self.file.model.name(), p.join(", "))
    }
}
