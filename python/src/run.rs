//! Runs of the study from Python: `optimize` (the CLI's run, its directory, checkpoints and
//! resume; batches optionally evaluated by a Python callable such as the Dask bridge) and
//! `replay`.

use crate::OrValueError;
use numpy::{PyArray2, PyReadonlyArray1};
use optim::{AnyOptimizer, Observer, RunError, RunState};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// A run's batches handed to a Python callable `evaluate(x, first_index) -> fitness`.
struct PyBatches {
    evaluate: Py<PyAny>,
    /// The exception the callable raised, to raise again once the run has stopped.
    raised: Option<PyErr>,
}

impl study::Batches for PyBatches {
    fn fitness(
        &mut self,
        _study: &study::Study,
        batch: &[Vec<f64>],
        first: u64,
    ) -> anyhow::Result<Vec<f64>> {
        let result = Python::attach(|py| -> PyResult<Vec<f64>> {
            let x = PyArray2::from_vec2(py, batch)?;
            let f = self.evaluate.call1(py, (x, first))?;
            let f = f.bind(py);
            match f.extract::<PyReadonlyArray1<'_, f64>>() {
                Ok(a) => Ok(a.as_array().to_vec()),
                Err(_) => f.extract::<Vec<f64>>(),
            }
        });
        result.map_err(|e| {
            let msg = format!("evaluate: {e}");
            self.raised = Some(e);
            anyhow::anyhow!(msg)
        })
    }
}

/// Each generation: Python's signals checked (Ctrl-C stops the run after the generation, its
/// checkpoint kept) and `on_generation(generation, evaluations, best_fitness)` called.
struct PyProgress<'a> {
    on_generation: Option<Py<PyAny>>,
    stop: &'a AtomicBool,
    raised: Option<PyErr>,
}

impl Observer for PyProgress<'_> {
    fn on_generation(
        &mut self,
        _optimizer: &AnyOptimizer,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), RunError> {
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                self.stop.store(true, Ordering::SeqCst);
                self.raised = Some(e);
                return Ok(());
            }
            if let Some(f) = &self.on_generation {
                let best = state.history.last().map_or(f64::NAN, |h| h.best_fitness);
                if let Err(e) = f.call1(py, (state.generations, state.evaluations, best)) {
                    let msg = format!("on_generation: {e}");
                    self.raised = Some(e);
                    return Err(msg.into());
                }
            }
            Ok(())
        })
    }
}

/// Runs (or with `resume` continues) the optimization of `config_json` (a run config's JSON,
/// as `tfswalk optimize --config` reads it) in its directory, the report at the end when
/// `report_trials` > 0, as `tfswalk optimize` does. `evaluate(x, first_index)`, when given,
/// evaluates each batch instead of this process (it must return what this process would).
/// Returns the outcome as JSON text.
#[pyfunction]
#[pyo3(signature = (config_json, resume = false, evaluate = None, on_generation = None))]
pub fn optimize(
    py: Python<'_>,
    config_json: &str,
    resume: bool,
    evaluate: Option<Py<PyAny>>,
    on_generation: Option<Py<PyAny>>,
) -> PyResult<String> {
    let config: study::OptimizeConfig = study::config::parse_json("config", config_json).py()?;
    let stop = AtomicBool::new(false);
    let mut progress = PyProgress {
        on_generation,
        stop: &stop,
        raised: None,
    };
    let mut batches = evaluate.map(|evaluate| PyBatches {
        evaluate,
        raised: None,
    });
    let result = py.detach(|| -> anyhow::Result<serde_json::Value> {
        let outcome = study::optimize_with(
            &config,
            resume,
            &stop,
            &mut [&mut progress],
            batches.as_mut().map(|b| b as &mut dyn study::Batches),
        )?;
        let mut v = serde_json::to_value(&outcome)?;
        if !outcome.interrupted && config.report_trials > 0 {
            let r = study::report::write_report(&study::report::ReportConfig {
                dir: outcome.dir.clone(),
                trials: config.report_trials,
                seed: config.seed,
                threads: config.threads,
            })?;
            v["report"] = serde_json::json!({ "files": r.files, "stats": r.stats });
        }
        Ok(v)
    });
    if let Some(e) = batches.and_then(|b| b.raised).or(progress.raised) {
        return Err(e);
    }
    Ok(result.py()?.to_string())
}

/// `config_json` as the workers of a cluster receive it (files by absolute paths, threads 0):
/// JSON text, checked.
#[pyfunction]
pub fn worker_config(config_json: &str) -> PyResult<String> {
    let config: study::OptimizeConfig = study::config::parse_json("config", config_json).py()?;
    config.check().py()?;
    serde_json::to_string(&study::remote::for_workers(&config)).py()
}

/// Films the replay of `config_json` (a `tfswalk replay` config: robot, gaits, seed, trial,
/// seconds, fps, protocol, adjustments) and writes it to `out`: a self-contained HTML page, or
/// with `.gif`/`.mp4` a video of `width` × `height` per walk. Returns a summary as JSON text.
#[pyfunction]
#[pyo3(signature = (config_json, out, width = 640, height = 480))]
pub fn replay(
    py: Python<'_>,
    config_json: &str,
    out: PathBuf,
    width: usize,
    height: usize,
) -> PyResult<String> {
    let config: study::ReplayConfig = study::config::parse_json("replay", config_json).py()?;
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let video = match ext.as_str() {
        "html" | "htm" => None,
        "gif" => Some(report::video::Format::Gif),
        "mp4" => Some(report::video::Format::Mp4),
        _ => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "out = {}: must end in .html, .gif or .mp4",
                out.display()
            )));
        }
    };
    let camera = sim::video::Camera {
        width,
        height,
        ..sim::video::Camera::default()
    };
    let result = py.detach(|| -> anyhow::Result<serde_json::Value> {
        if video.is_some() {
            camera.check()?;
        }
        let r = study::replay(&config)?;
        let frames = match video {
            None => {
                study::replay::write_replay(&out, &r)?;
                None
            }
            Some(f) => Some(study::replay::write_video(&out, f, &r, &camera, |_, _| {})?),
        };
        let lanes: Vec<_> = r
            .doc
            .lanes
            .iter()
            .map(|l| {
                serde_json::json!({
                    "gait": l.label, "x": l.outcome.x, "y": l.outcome.y,
                    "time": l.outcome.time, "fell": l.outcome.fell,
                    "unstable": l.outcome.unstable, "fitness": l.outcome.fitness,
                })
            })
            .collect();
        Ok(serde_json::json!({
            "file": out, "video_frames": frames, "robot": r.doc.robot, "fps": r.doc.fps,
            "lanes": lanes, "warnings": r.warnings,
        }))
    });
    Ok(result.py()?.to_string())
}

/// Plays the course of `config_json` (a `tfswalk course` config: robot, walk, course, trials,
/// seed, threads, protocol) with a commanded walk; returns the summary and each trial's result
/// (its path in the start frame included) as JSON text.
#[pyfunction]
pub fn course(py: Python<'_>, config_json: &str) -> PyResult<String> {
    let config: study::course::CourseConfig =
        study::config::parse_json("course", config_json).py()?;
    let result = py.detach(|| -> anyhow::Result<serde_json::Value> {
        let r = study::course::course(&config)?;
        Ok(serde_json::json!({
            "robot": r.robot,
            "summary": r.summary,
            "trials": r.results.iter().map(|(t, _)| t).collect::<Vec<_>>(),
        }))
    });
    Ok(result.py()?.to_string())
}
