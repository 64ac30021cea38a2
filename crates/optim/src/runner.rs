//! One loop for every optimizer: ask → evaluate the batch (a function the caller gives) → tell,
//! until the budget of evaluations is spent or a stop is requested. History, checkpoints and progress
//! are [`Observer`]s beside the loop, so an optimizer's code holds only its algorithm.

use crate::{AnyOptimizer, Optimizer};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// The best-so-far after one generation (a row of the convergence history).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryEntry {
    /// Generation number (1-based).
    pub generation: usize,
    /// Evaluations spent so far.
    pub evaluations: usize,
    /// Best fitness so far.
    pub best_fitness: f64,
    /// The generation's own best fitness.
    pub generation_best: f64,
    /// The generation's mean fitness (finite values only).
    pub generation_mean: f64,
    /// Best vector so far.
    pub best: Vec<f64>,
}

/// The runner's own progress, saved in checkpoints beside the optimizer.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// Evaluations spent.
    pub evaluations: usize,
    /// Generations completed.
    pub generations: usize,
    /// One entry per generation.
    pub history: Vec<HistoryEntry>,
}

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The budget was spent.
    Budget,
    /// A stop was requested (e.g. Ctrl-C); the generation in flight was completed first.
    Interrupted,
}

/// Something that watches the loop: called after each generation is told.
pub trait Observer {
    /// After generation `state.generations`; an error stops the run.
    fn on_generation(
        &mut self,
        optimizer: &AnyOptimizer,
        state: &RunState,
        batch: &[Vec<f64>],
        fitness: &[f64],
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>>;
}

/// The loop and its budget.
#[derive(Debug, Clone, Copy)]
pub struct Runner {
    /// Evaluations to spend. A generation is never cut short, so a run may end up to one batch
    /// past the budget.
    pub budget: usize,
}

impl Runner {
    /// Runs until the budget is spent or `stop` is set. `evaluate` maps a batch to its fitness
    /// values (higher is better), in order.
    pub fn run(
        &self,
        optimizer: &mut AnyOptimizer,
        state: &mut RunState,
        mut evaluate: impl FnMut(&[Vec<f64>]) -> Vec<f64>,
        observers: &mut [&mut dyn Observer],
        stop: &AtomicBool,
    ) -> Result<StopReason, Box<dyn std::error::Error + Send + Sync>> {
        while state.evaluations < self.budget {
            if stop.load(Ordering::SeqCst) {
                return Ok(StopReason::Interrupted);
            }
            let batch = optimizer.ask();
            let fitness = evaluate(&batch);
            assert_eq!(fitness.len(), batch.len(), "one fitness per candidate");
            optimizer.tell(&fitness);
            state.evaluations += batch.len();
            state.generations += 1;
            let (best, best_fitness) = optimizer
                .best()
                .map(|(x, f)| (x.to_vec(), f))
                .unwrap_or((vec![], f64::NEG_INFINITY));
            let finite: Vec<f64> = fitness.iter().copied().filter(|f| f.is_finite()).collect();
            state.history.push(HistoryEntry {
                generation: state.generations,
                evaluations: state.evaluations,
                best_fitness,
                generation_best: fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                generation_mean: if finite.is_empty() {
                    f64::NAN
                } else {
                    finite.iter().sum::<f64>() / finite.len() as f64
                },
                best,
            });
            for o in observers.iter_mut() {
                o.on_generation(optimizer, state, &batch, &fitness)?;
            }
        }
        Ok(StopReason::Budget)
    }
}

/// A checkpoint could not be written or read.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// File system trouble.
    #[error("checkpoint {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a checkpoint of this format.
    #[error("checkpoint {path} is corrupt: {msg}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        msg: String,
    },
}

/// Everything needed to resume a run bit-identically: the optimizer (generator included), the
/// runner's state and the caller's configuration (to refuse resuming with different settings).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version.
    pub version: u32,
    /// The optimizer's full state.
    pub optimizer: AnyOptimizer,
    /// The runner's state.
    pub state: RunState,
    /// The caller's configuration, compared on resume.
    pub config: serde_json::Value,
}

impl Checkpoint {
    /// Writes atomically: a temporary file beside `path`, then a rename, so a kill never leaves a
    /// half-written checkpoint.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        };
        let text = serde_json::to_string(self).expect("checkpoints serialize");
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads a checkpoint.
    pub fn load(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let text = std::fs::read_to_string(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            msg: e.to_string(),
        })
    }
}

/// An observer that writes a [`Checkpoint`] after every generation.
pub struct CheckpointObserver {
    /// Where.
    pub path: PathBuf,
    /// The configuration stored with it.
    pub config: serde_json::Value,
}

impl Observer for CheckpointObserver {
    fn on_generation(
        &mut self,
        optimizer: &AnyOptimizer,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        Checkpoint {
            version: 1,
            optimizer: optimizer.clone(),
            state: state.clone(),
            config: self.config.clone(),
        }
        .save(&self.path)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::functions::Function;
    use crate::{Algo, Bounds};

    fn eval(batch: &[Vec<f64>]) -> Vec<f64> {
        batch
            .iter()
            .map(|x| -Function::Rosenbrock.eval(x))
            .collect()
    }

    /// Stops after `stop_after` generations, checkpoints through JSON text, resumes: the result must
    /// equal an uninterrupted run bit for bit.
    fn resume_equivalence(algo: Algo) {
        let bounds = Bounds::cube(4, -5.0, 5.0);
        let runner = Runner { budget: 600 };
        let never = AtomicBool::new(false);

        let mut whole = AnyOptimizer::new(algo, bounds.clone(), 42);
        let mut whole_state = RunState::default();
        runner
            .run(&mut whole, &mut whole_state, eval, &mut [], &never)
            .unwrap();

        let dir = std::env::temp_dir().join(format!(
            "optim-resume-{}-{}",
            algo.name(),
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("checkpoint.json");
        let mut first = AnyOptimizer::new(algo, bounds, 42);
        let mut state = RunState::default();
        let short = Runner { budget: 200 };
        let mut ck = CheckpointObserver {
            path: path.clone(),
            config: serde_json::json!({"algo": algo.name()}),
        };
        short
            .run(&mut first, &mut state, eval, &mut [&mut ck], &never)
            .unwrap();
        drop(first);
        let loaded = Checkpoint::load(&path).unwrap();
        let (mut opt, mut state) = (loaded.optimizer, loaded.state);
        runner
            .run(&mut opt, &mut state, eval, &mut [], &never)
            .unwrap();
        assert_eq!(state, whole_state, "{}", algo.name());
        assert_eq!(opt.best(), whole.best());
    }

    #[test]
    fn checkpoint_resume_is_bit_identical_pso() {
        resume_equivalence(Algo::Pso);
    }

    #[test]
    fn checkpoint_resume_is_bit_identical_ga() {
        resume_equivalence(Algo::Ga);
    }

    #[test]
    fn checkpoint_resume_is_bit_identical_cmaes() {
        resume_equivalence(Algo::Cmaes);
    }

    #[test]
    fn stop_flag_interrupts_between_generations() {
        let mut opt = AnyOptimizer::new(Algo::Pso, Bounds::cube(2, -1.0, 1.0), 1);
        let mut state = RunState::default();
        let stop = AtomicBool::new(false);
        let mut calls = 0;
        let reason = Runner { budget: 1000 }
            .run(
                &mut opt,
                &mut state,
                |b| {
                    calls += 1;
                    if calls == 3 {
                        stop.store(true, Ordering::SeqCst);
                    }
                    eval(b)
                },
                &mut [],
                &stop,
            )
            .unwrap();
        assert_eq!(reason, StopReason::Interrupted);
        assert_eq!(state.generations, 3);
        assert_eq!(state.evaluations, 60);
    }

    #[test]
    fn corrupt_checkpoint_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("optim-corrupt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.json");
        std::fs::write(&path, "{\"version\": 1, \"optim").unwrap();
        let e = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(e.contains("corrupt") && e.contains("c.json"), "{e}");
    }
}
