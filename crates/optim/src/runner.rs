//! One loop for every optimizer: ask → evaluate the batch (a function the caller gives) → tell,
//! until the budget of evaluations is spent, a stopping rule fires or a stop is requested. History,
//! checkpoints and progress are [`Observer`]s beside the loop, so an optimizer's code holds only its
//! algorithm.
//!
//! The loop is generic over any [`Optimizer`] (a user's own too), keeps the evaluation counter in
//! its [`RunState`] and hands it to the objective as the noise index of the batch's first
//! candidate, so no caller has to advance it by hand. Points queued with [`Runner::inject`] replace
//! the first candidates of the next batches and are told to the optimizer as evaluated: a start walk
//! for any algorithm.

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
    /// Evaluations spent: also the noise index of the next batch's first candidate.
    pub evaluations: usize,
    /// Generations completed.
    pub generations: usize,
    /// One entry per generation.
    pub history: Vec<HistoryEntry>,
}

impl RunState {
    /// Generations since the best fitness last improved (0 right after an improvement).
    pub fn stagnant_generations(&self) -> usize {
        let Some(last) = self.history.last() else {
            return 0;
        };
        self.history
            .iter()
            .rev()
            .take_while(|h| h.best_fitness == last.best_fitness)
            .count()
            .saturating_sub(1)
    }
}

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The budget was spent.
    Budget,
    /// A stop was requested (e.g. Ctrl-C); the generation in flight was completed first.
    Interrupted,
    /// [`StopRules::max_generations`] generations were run.
    MaxGenerations,
    /// The best fitness reached [`StopRules::target_fitness`].
    Target,
    /// The best fitness did not improve for [`StopRules::stagnation`] generations.
    Stagnation,
    /// The optimizer's own termination criterion ([`Optimizer::termination`]).
    Terminated(crate::Termination),
}

impl StopReason {
    /// Whether the run ended as planned (any reason but an interrupt).
    pub fn finished(self) -> bool {
        self != StopReason::Interrupted
    }
}

/// Stopping rules beside the evaluation budget (all off by default).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopRules {
    /// Stop after this many generations in all.
    pub max_generations: Option<usize>,
    /// Stop once the best fitness is at least this.
    pub target_fitness: Option<f64>,
    /// Stop when the best fitness has not improved for this many generations.
    pub stagnation: Option<usize>,
}

impl StopRules {
    /// Whether a rule fires for `state`.
    pub fn check(&self, state: &RunState) -> Option<StopReason> {
        if self.max_generations.is_some_and(|g| state.generations >= g) {
            return Some(StopReason::MaxGenerations);
        }
        let best = state.history.last().map(|h| h.best_fitness);
        if let (Some(t), Some(b)) = (self.target_fitness, best)
            && b >= t
        {
            return Some(StopReason::Target);
        }
        if self
            .stagnation
            .is_some_and(|n| state.history.len() > n && state.stagnant_generations() >= n)
        {
            return Some(StopReason::Stagnation);
        }
        None
    }
}

/// What an observer or the run returns as an error.
pub type RunError = Box<dyn std::error::Error + Send + Sync>;

/// Something that watches the loop: called once before the first generation, after each
/// generation is told, and once at the end. Only [`Observer::on_generation`] must be written.
pub trait Observer<O: ?Sized = AnyOptimizer> {
    /// Before the first generation of this call to [`Runner::run`] (after a resume too).
    fn on_init(&mut self, _optimizer: &O, _state: &RunState) -> Result<(), RunError> {
        Ok(())
    }
    /// After generation `state.generations`; an error stops the run.
    fn on_generation(
        &mut self,
        optimizer: &O,
        state: &RunState,
        batch: &[Vec<f64>],
        fitness: &[f64],
    ) -> Result<(), RunError>;
    /// When the loop ends, with the reason.
    fn on_final(
        &mut self,
        _optimizer: &O,
        _state: &RunState,
        _reason: StopReason,
    ) -> Result<(), RunError> {
        Ok(())
    }
}

/// The loop, its budget and its stopping rules.
#[derive(Debug, Clone, Default)]
pub struct Runner {
    /// Evaluations to spend. A generation is never cut short, so a run may end up to one batch
    /// past the budget.
    pub budget: usize,
    /// Rules that end the run before the budget.
    pub rules: StopRules,
    /// Points to evaluate in place of the next batches' first candidates, in order.
    pub injected: Vec<Vec<f64>>,
}

impl Runner {
    /// A runner with `budget` evaluations, no stopping rules and nothing injected.
    pub fn new(budget: usize) -> Runner {
        Runner {
            budget,
            ..Runner::default()
        }
    }

    /// With these stopping rules.
    pub fn with_rules(mut self, rules: StopRules) -> Runner {
        self.rules = rules;
        self
    }

    /// Queues `x` to be evaluated in place of the next batch's first free candidate and told to the
    /// optimizer as such (e.g. a known walk to start from, for any algorithm).
    pub fn inject(&mut self, x: Vec<f64>) {
        self.injected.push(x);
    }

    /// Runs until the budget is spent, a rule fires or `stop` is set. `evaluate(batch, first)`
    /// maps a batch to its fitness values (higher is better), in order; `first` is the number of
    /// evaluations spent before it ([`RunState::evaluations`]), the noise index of its first
    /// candidate.
    pub fn run<O: Optimizer + ?Sized>(
        &mut self,
        optimizer: &mut O,
        state: &mut RunState,
        mut evaluate: impl FnMut(&[Vec<f64>], u64) -> Vec<f64>,
        observers: &mut [&mut dyn Observer<O>],
        stop: &AtomicBool,
    ) -> Result<StopReason, RunError> {
        self.try_run(
            optimizer,
            state,
            |batch, first| Ok(evaluate(batch, first)),
            observers,
            stop,
        )
    }

    /// [`Runner::run`] with an evaluation that can fail (a batch sent to other machines, say): an
    /// error ends the run with that error, before the batch is told, so the last checkpoint is
    /// the state before it and a resume evaluates it again.
    pub fn try_run<O: Optimizer + ?Sized>(
        &mut self,
        optimizer: &mut O,
        state: &mut RunState,
        mut evaluate: impl FnMut(&[Vec<f64>], u64) -> Result<Vec<f64>, RunError>,
        observers: &mut [&mut dyn Observer<O>],
        stop: &AtomicBool,
    ) -> Result<StopReason, RunError> {
        for o in observers.iter_mut() {
            o.on_init(optimizer, state)?;
        }
        let reason = loop {
            if state.evaluations >= self.budget {
                break StopReason::Budget;
            }
            if let Some(r) = self.rules.check(state) {
                break r;
            }
            if let Some(t) = optimizer.termination() {
                break StopReason::Terminated(t);
            }
            if stop.load(Ordering::SeqCst) {
                break StopReason::Interrupted;
            }
            let mut batch = optimizer.ask();
            let n = self.injected.len().min(batch.len());
            for (slot, x) in batch.iter_mut().zip(self.injected.drain(..n)) {
                if x.len() != slot.len() {
                    return Err(format!(
                        "an injected point has {} coordinates, the search space {}",
                        x.len(),
                        slot.len()
                    )
                    .into());
                }
                *slot = optimizer.bounds().clamp(&x);
            }
            let fitness = evaluate(&batch, state.evaluations as u64)?;
            if fitness.len() != batch.len() {
                return Err(format!(
                    "the objective returned {} values for {} candidates",
                    fitness.len(),
                    batch.len()
                )
                .into());
            }
            optimizer.tell(&batch, &fitness);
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
        };
        for o in observers.iter_mut() {
            o.on_final(optimizer, state, reason)?;
        }
        Ok(reason)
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

/// The checkpoint format this version writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

/// Everything needed to resume a run bit-identically: the optimizer (generator included), the
/// runner's state and the caller's configuration (to refuse resuming with different settings).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint<O = AnyOptimizer> {
    /// Format version.
    pub version: u32,
    /// The optimizer's full state.
    pub optimizer: O,
    /// The runner's state.
    pub state: RunState,
    /// The caller's configuration, compared on resume.
    pub config: serde_json::Value,
}

impl<O: Serialize + serde::de::DeserializeOwned> Checkpoint<O> {
    /// Writes atomically ([`atomic_file::write`]), so a kill never leaves a half-written
    /// checkpoint.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        let text = serde_json::to_string(self).expect("checkpoints serialize");
        atomic_file::write(path, text.as_bytes()).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads a checkpoint; a version other than [`CHECKPOINT_VERSION`] is refused.
    pub fn load(path: &Path) -> Result<Checkpoint<O>, CheckpointError> {
        let text = std::fs::read_to_string(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Checkpoint::from_json(&text, path)
    }

    /// Parses a checkpoint's text (read from `path`, which errors name); a version other than
    /// [`CHECKPOINT_VERSION`] is refused.
    pub fn from_json(text: &str, path: &Path) -> Result<Checkpoint<O>, CheckpointError> {
        let ck: Checkpoint<O> =
            serde_json::from_str(text).map_err(|e| CheckpointError::Corrupt {
                path: path.to_path_buf(),
                msg: e.to_string(),
            })?;
        if ck.version != CHECKPOINT_VERSION {
            return Err(CheckpointError::Corrupt {
                path: path.to_path_buf(),
                msg: format!(
                    "version = {}: this tfswalk reads version {CHECKPOINT_VERSION}",
                    ck.version
                ),
            });
        }
        Ok(ck)
    }
}

/// An observer that writes a [`Checkpoint`] after every generation.
pub struct CheckpointObserver {
    /// Where.
    pub path: PathBuf,
    /// The configuration stored with it.
    pub config: serde_json::Value,
}

impl<O: Optimizer + Clone + Serialize + serde::de::DeserializeOwned> Observer<O>
    for CheckpointObserver
{
    fn on_generation(
        &mut self,
        optimizer: &O,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), RunError> {
        Checkpoint {
            version: CHECKPOINT_VERSION,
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

    fn eval(batch: &[Vec<f64>], _first: u64) -> Vec<f64> {
        batch
            .iter()
            .map(|x| -Function::Rosenbrock.eval(x))
            .collect()
    }

    /// Stops after `stop_after` generations, checkpoints through JSON text, resumes: the result must
    /// equal an uninterrupted run bit for bit.
    fn resume_equivalence(algo: Algo) {
        let bounds = Bounds::cube(4, -5.0, 5.0);
        let mut runner = Runner::new(600);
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
        let mut short = Runner::new(200);
        let mut ck = CheckpointObserver {
            path: path.clone(),
            config: serde_json::json!({"algo": algo.name()}),
        };
        short
            .run(&mut first, &mut state, eval, &mut [&mut ck], &never)
            .unwrap();
        drop(first);
        let loaded: Checkpoint = Checkpoint::load(&path).unwrap();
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
        let reason = Runner::new(1000)
            .run(
                &mut opt,
                &mut state,
                |b, first| {
                    calls += 1;
                    if calls == 3 {
                        stop.store(true, Ordering::SeqCst);
                    }
                    eval(b, first)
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
        let e = Checkpoint::<AnyOptimizer>::load(&path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("corrupt") && e.contains("c.json"), "{e}");
    }
}
