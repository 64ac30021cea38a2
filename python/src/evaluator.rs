//! `Evaluator`: batches of search points (a numpy array) → fitness, on every core.

use crate::robot::Robot;
use crate::walk::{Gait, model};
use crate::{OrValueError, rows};
use gait::{KneeVariant, WalkTemplate};
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sim::{ExperimentConfig, RunResult};
use std::sync::Arc;
use study::{Objective, ProtocolSpec};

/// Evaluates walks on one robot under one protocol with the Rust evaluator: eq. 9 averaged over
/// `runs` noisy runs, candidate i of a batch drawing its noise from index `first_index + i`,
/// exactly as `tfswalk optimize` does, so the same seed and index give the same fitness, bit for
/// bit, whatever the thread count.
#[pyclass(frozen, module = "tfswalk")]
pub struct Evaluator {
    objective: Arc<Objective>,
    robot: Arc<sim::Robot>,
    space: gait::SearchSpace,
}

/// One per-run figure: its name and how to read it off a run.
type Field = (&'static str, fn(&RunResult) -> f64);

/// The per-run figures `evaluate_batch(statistics=True)` and `evaluate` return.
const RUN_FIELDS: [Field; 6] = [
    ("x", |r| r.x),
    ("y", |r| r.y),
    ("time", |r| r.time),
    ("fitness", |r| r.fitness),
    ("punishment", |r| r.punishment),
    ("fell", |r| f64::from(u8::from(r.fell || r.unstable))),
];

/// The per-run outcomes of `results` (n candidates × r runs each) as (n, r) arrays.
fn statistics<'py>(py: Python<'py>, results: &[Vec<RunResult>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, f) in RUN_FIELDS {
        let col: Vec<Vec<f64>> = results
            .iter()
            .map(|runs| runs.iter().map(f).collect())
            .collect();
        d.set_item(name, PyArray2::from_vec2(py, &col)?)?;
    }
    Ok(d)
}

impl Evaluator {
    fn template(&self, model: Option<&str>, knee: Option<&str>) -> PyResult<WalkTemplate> {
        let mut walk = match model {
            Some(m) => WalkTemplate::paper(self::model(m)?),
            None => self.objective.walk,
        };
        if let Some(k) = knee {
            walk.knee = k.parse::<KneeVariant>().map_err(PyValueError::new_err)?;
        }
        Ok(walk)
    }
}

#[pymethods]
impl Evaluator {
    /// `robot` (a Robot or a name/path), `protocol` (a protocol file; default the paper's),
    /// `runs` per evaluation, `threads` (0 = one per core), `randomize` (domain randomization)
    /// and `no_push` (no random pushes), as `tfswalk optimize`'s flags.
    #[new]
    #[pyo3(signature = (robot, protocol = None, *, runs = 3, threads = 0, randomize = false, no_push = false))]
    fn new(
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        protocol: Option<std::path::PathBuf>,
        runs: usize,
        threads: usize,
        randomize: bool,
        no_push: bool,
    ) -> PyResult<Evaluator> {
        let robot = Robot::resolve(robot)?;
        study::limits::threads("threads", threads).py()?;
        study::limits::trials("runs", runs).py()?;
        let spec = ProtocolSpec {
            file: protocol,
            randomize,
            no_push,
            command: None,
        };
        let exp = ExperimentConfig {
            runs,
            ..spec.resolve().py()?
        };
        let r = robot.clone();
        let objective = py.detach(move || {
            Objective::new(
                &r,
                &exp,
                threads,
                None,
                WalkTemplate::paper(gait::Model::Am),
            )
        });
        Ok(Evaluator {
            objective: Arc::new(objective),
            space: robot.space.clone(),
            robot,
        })
    }

    /// The evaluator of a run's config (JSON text of `tfswalk optimize`'s config.json): its
    /// robot, protocol, runs, walk and transfer leg, on `threads` threads.
    #[staticmethod]
    #[pyo3(signature = (config_json, threads = 0))]
    fn from_config(py: Python<'_>, config_json: &str, threads: usize) -> PyResult<Evaluator> {
        let config: study::OptimizeConfig =
            study::config::parse_json("config", config_json).py()?;
        let study = py
            .detach(move || study::Study::new(&study::OptimizeConfig { threads, ..config }))
            .py()?;
        Ok(Evaluator {
            objective: Arc::new(study.objective),
            robot: study.robot,
            space: study.space,
        })
    }

    /// The fitness of each row of `x` (shape (n, d), d the model's parameter count) read as a
    /// walk of `model` (default: the evaluator's own, "am" or the config's), candidate i with
    /// noise index `first_index + i` of `seed`. `knee` overrides the knee equation. With
    /// `statistics`, also a dict of (n, runs) arrays: x, y, time, fitness, punishment, fell.
    /// The GIL is released while the walks run.
    #[pyo3(signature = (x, model = None, seed = 1, first_index = 0, *, knee = None, statistics = false))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate_batch<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        model: Option<&str>,
        seed: u64,
        first_index: u64,
        knee: Option<&str>,
        statistics: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let walk = self.template(model, knee)?;
        let batch = rows(x, Some(walk.model.dim()), "x")?;
        let objective = self.objective.clone();
        let out = py.detach(move || objective.evaluate(&walk, &batch, seed, first_index));
        let fitness: Vec<f64> = out.iter().map(|(f, _)| *f).collect();
        let fitness = fitness.into_pyarray(py).into_any();
        if !statistics {
            return Ok(fitness);
        }
        let runs: Vec<Vec<RunResult>> = out.into_iter().map(|(_, r)| r).collect();
        Ok((fitness, self::statistics(py, &runs)?)
            .into_pyobject(py)?
            .into_any())
    }

    /// `trials` independent trials of `gait` (trial r of `seed` from noise stream (seed, 0, r),
    /// as `tfswalk evaluate`): a dict of the Table 11 statistics (x_mean, x_sd, y_abs_mean,
    /// y_abs_sd, time_mean, time_sd, falls, fitness_mean, trials) and per-trial arrays (x, y,
    /// time, fitness, fell).
    #[pyo3(signature = (gait, trials = 50, seed = 1))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        gait: &Bound<'py, PyAny>,
        trials: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        study::limits::trials("trials", trials).py()?;
        let g = Gait::resolve(gait)?.gait();
        let objective = self.objective.clone();
        let runs: Vec<RunResult> = py.detach(move || {
            objective.legs[0]
                .0
                .trials(&g, trials, seed, 0)
                .into_iter()
                .map(|(r, _)| r)
                .collect()
        });
        let stats = study::TrialStats::of(&runs);
        let d = PyDict::new(py);
        let v = serde_json::to_value(&stats).py()?;
        for (k, v) in v.as_object().expect("an object") {
            if let Some(n) = v.as_u64() {
                d.set_item(k, n)?;
            } else {
                d.set_item(k, v.as_f64())?;
            }
        }
        for (name, f) in RUN_FIELDS {
            d.set_item(
                name,
                runs.iter().map(f).collect::<Vec<f64>>().into_pyarray(py),
            )?;
        }
        Ok(d)
    }

    /// The robot.
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.robot.clone(),
        }
    }

    /// Runs per evaluation.
    #[getter]
    fn runs(&self) -> usize {
        self.objective.legs[0].0.config.runs.max(1)
    }

    /// Worker threads of its pool.
    #[getter]
    fn threads(&self) -> usize {
        self.objective.legs[0].0.threads()
    }

    /// Its walk's model name (what `evaluate_batch` reads rows as by default).
    #[getter]
    fn model(&self) -> &'static str {
        self.objective.walk.model.name()
    }

    /// The search space's bounds of `model` (default: its own), as (lower, upper) arrays.
    #[pyo3(signature = (model = None))]
    fn bounds<'py>(&self, py: Python<'py>, model: Option<&str>) -> PyResult<crate::Box2<'py>> {
        let m = self.template(model, None)?.model;
        Ok(crate::box2(py, self.space.limits(m)))
    }
}
