//! Ask/tell black-box optimizers over a bounded box, **maximizing**.
//!
//! * [`pso`] — the paper's PSO (eq. 7, 8 and inelastic boundary collisions), Tables 2 and 8.
//! * [`ga`] — the paper's real-valued GA (shifted roulette, one-point crossover, replacement
//!   mutation, survival of the S_m fittest), Table 3.
//! * [`cmaes`] — CMA-ES after Hansen's tutorial, with box handling and optional IPOP restarts.
//! * [`runner`] — one generic loop (ask → evaluate a batch → tell) for any [`Optimizer`], with
//!   observers beside it (history, checkpoints, progress), stopping rules beside the budget, points a
//!   caller injects, and the evaluation counter handed to the objective.
//! * [`functions`] — standard test functions for benchmarking the optimizers.
//!
//! Every optimizer owns a seeded ChaCha8 generator; its whole state (generator included) serializes
//! with serde, so stopping after any generation and resuming gives bit-identically the same run.
//!
//! ```
//! use optim::{Bounds, OptimizerConfig, Runner, RunState};
//! use std::sync::atomic::AtomicBool;
//!
//! // Maximize −‖x‖² over [−5, 5]³ with CMA-ES, settings from a serde config.
//! let config: OptimizerConfig = serde_json::from_str(r#"{"algo": "cmaes", "sigma0": 0.3}"#).unwrap();
//! let mut opt = config.build(Bounds::cube(3, -5.0, 5.0), 7);
//! let mut state = RunState::default();
//! let sphere = |batch: &[Vec<f64>], _first: u64| {
//!     batch.iter().map(|x| -x.iter().map(|v| v * v).sum::<f64>()).collect()
//! };
//! Runner::new(2000).run(&mut opt, &mut state, sphere, &mut [], &AtomicBool::new(false)).unwrap();
//! let (_, best) = optim::Optimizer::best(&opt).unwrap();
//! assert!(best > -1e-6);
//! ```

pub mod bounds;
pub mod cmaes;
pub mod functions;
pub mod ga;
pub mod pso;
pub mod runner;

pub use bounds::{Bounds, BoundsError};
pub use cmaes::{Cmaes, CmaesConfig, CovarianceUpdate, NoiseHandling};
pub use ga::{Ga, GaConfig};
pub use pso::{Pso, PsoConfig};
pub use runner::{
    Checkpoint, CheckpointError, HistoryEntry, Observer, RunError, RunState, Runner, StopReason,
    StopRules,
};

use serde::{Deserialize, Serialize};

/// The ask/tell interface every optimizer implements (a user's own optimizer too: the
/// [`Runner`] drives any type implementing it). The caller evaluates each batch (in parallel, or on
/// other machines) and reports the points with their fitness values; higher is better.
pub trait Optimizer {
    /// Candidates to evaluate next (each inside the bounds).
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// The evaluated points and their fitness, in the order of the last [`Optimizer::ask`]. A
    /// caller may replace asked points by its own (an injected start walk, say): the optimizer
    /// learns from the points it is told, not from the ones it asked for.
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]);
    /// The best candidate seen so far and its fitness.
    fn best(&self) -> Option<(&[f64], f64)>;
    /// The search box.
    fn bounds(&self) -> &Bounds;
    /// Why the optimizer considers its search over (a termination criterion), if it does; the
    /// runner then stops with [`StopReason::Terminated`]. Default: never.
    fn termination(&self) -> Option<Termination> {
        None
    }
}

/// An optimizer's own termination criteria (pycma's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Termination {
    /// The recent function values span less than the tolerance.
    TolFun,
    /// The search distribution is smaller than the tolerance in every coordinate.
    TolX,
    /// The recent bests have not improved on older ones.
    Stagnation,
    /// The covariance matrix's condition number exceeds 1e14.
    ConditionCov,
    /// Three quarters of the population scored alike in consecutive generations.
    TolFlatFitness,
}

impl Termination {
    /// The criterion's name.
    pub fn name(self) -> &'static str {
        match self {
            Termination::TolFun => "tolfun",
            Termination::TolX => "tolx",
            Termination::Stagnation => "stagnation",
            Termination::ConditionCov => "conditioncov",
            Termination::TolFlatFitness => "tolflatfitness",
        }
    }
}

/// Which algorithm, by its command-line name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// The paper's particle swarm.
    Pso,
    /// The paper's genetic algorithm.
    Ga,
    /// CMA-ES.
    Cmaes,
}

impl std::str::FromStr for Algo {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "pso" => Ok(Algo::Pso),
            "ga" => Ok(Algo::Ga),
            "cmaes" => Ok(Algo::Cmaes),
            _ => Err(format!(
                "unknown algorithm '{s}' (expected pso, ga or cmaes)"
            )),
        }
    }
}

impl Algo {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Pso => "pso",
            Algo::Ga => "ga",
            Algo::Cmaes => "cmaes",
        }
    }
}

/// Any of the optimizers, as one serializable value (what checkpoints store).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AnyOptimizer {
    /// PSO.
    Pso(Pso),
    /// GA.
    Ga(Ga),
    /// CMA-ES (boxed: its matrices make it the largest).
    Cmaes(Box<Cmaes>),
}

/// Which optimizer with which settings, as one serde value: `{"algo": "pso", "particles": 20,
/// ...}`, `{"algo": "ga", ...}` or `{"algo": "cmaes", "sigma0": 0.3, ...}`; fields left out take the
/// defaults ([`PsoConfig::table2`], [`GaConfig::table3`], [`CmaesConfig::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "algo", rename_all = "lowercase")]
pub enum OptimizerConfig {
    /// The paper's PSO.
    Pso(PsoConfig),
    /// The paper's GA.
    Ga(GaConfig),
    /// CMA-ES.
    Cmaes(CmaesConfig),
}

impl OptimizerConfig {
    /// The default settings of `algo` (PSO: Table 2, GA: Table 3, CMA-ES: Hansen's defaults).
    pub fn default_for(algo: Algo) -> OptimizerConfig {
        match algo {
            Algo::Pso => OptimizerConfig::Pso(PsoConfig::table2()),
            Algo::Ga => OptimizerConfig::Ga(GaConfig::table3()),
            Algo::Cmaes => OptimizerConfig::Cmaes(CmaesConfig::default()),
        }
    }

    /// Which algorithm.
    pub fn algo(&self) -> Algo {
        match self {
            OptimizerConfig::Pso(_) => Algo::Pso,
            OptimizerConfig::Ga(_) => Algo::Ga,
            OptimizerConfig::Cmaes(_) => Algo::Cmaes,
        }
    }

    /// Checks every setting's range; the message names the field, its value and the range.
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v}: must be a positive number"))
            }
        };
        let at_least = |name: &str, v: usize, min: usize| {
            if v >= min {
                Ok(())
            } else {
                Err(format!("{name} = {v}: must be at least {min}"))
            }
        };
        match self {
            OptimizerConfig::Pso(c) => {
                at_least("particles", c.particles, 1)?;
                for (n, v) in [("omega", c.omega), ("phi_p", c.phi_p), ("phi_g", c.phi_g)] {
                    if !v.is_finite() || v < 0.0 {
                        return Err(format!("{n} = {v}: must be a number ≥ 0"));
                    }
                }
                if !(0.0..=1.0).contains(&c.epsilon) {
                    return Err(format!("epsilon = {}: must be in [0, 1]", c.epsilon));
                }
                if !c.init_velocity_scale.is_finite() || c.init_velocity_scale < 0.0 {
                    return Err(format!(
                        "init_velocity_scale = {}: must be a number ≥ 0",
                        c.init_velocity_scale
                    ));
                }
            }
            OptimizerConfig::Ga(c) => {
                at_least("initial", c.initial, 1)?;
                at_least("max_population", c.max_population, 1)?;
                at_least("selected", c.selected, 1)?;
                if !(0.0..=1.0).contains(&c.mutation) {
                    return Err(format!("mutation = {}: must be in [0, 1]", c.mutation));
                }
            }
            OptimizerConfig::Cmaes(c) => {
                positive("sigma0", c.sigma0)?;
                at_least("max_evaluations", c.max_evaluations, 1)?;
                if c.initial_design > 100_000 {
                    return Err(format!(
                        "initial_design = {}: must be in 0..=100000",
                        c.initial_design
                    ));
                }
                if let Some(p) = c.population {
                    at_least("population", p, 2)?;
                }
                if !c.bound_penalty.is_finite() || c.bound_penalty < 0.0 {
                    return Err(format!(
                        "bound_penalty = {}: must be a number ≥ 0",
                        c.bound_penalty
                    ));
                }
            }
        }
        Ok(())
    }

    /// A fresh optimizer with these settings over `bounds`, seeded with `seed`.
    pub fn build(&self, bounds: Bounds, seed: u64) -> AnyOptimizer {
        match *self {
            OptimizerConfig::Pso(c) => AnyOptimizer::Pso(Pso::new(c, bounds, seed)),
            OptimizerConfig::Ga(c) => AnyOptimizer::Ga(Ga::new(c, bounds, seed)),
            OptimizerConfig::Cmaes(c) => AnyOptimizer::Cmaes(Box::new(Cmaes::new(c, bounds, seed))),
        }
    }
}

impl AnyOptimizer {
    /// A fresh optimizer of `algo` with its default (paper) settings.
    pub fn new(algo: Algo, bounds: Bounds, seed: u64) -> AnyOptimizer {
        OptimizerConfig::default_for(algo).build(bounds, seed)
    }

    /// Checks a state read from a checkpoint (dimensions, population, finite values); the
    /// message says what is inconsistent.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            AnyOptimizer::Pso(o) => o.validate(),
            AnyOptimizer::Ga(o) => o.validate(),
            AnyOptimizer::Cmaes(o) => o.validate(),
        }
    }

    /// Which algorithm this is.
    pub fn algo(&self) -> Algo {
        match self {
            AnyOptimizer::Pso(_) => Algo::Pso,
            AnyOptimizer::Ga(_) => Algo::Ga,
            AnyOptimizer::Cmaes(_) => Algo::Cmaes,
        }
    }

    fn inner(&self) -> &dyn Optimizer {
        match self {
            AnyOptimizer::Pso(o) => o,
            AnyOptimizer::Ga(o) => o,
            AnyOptimizer::Cmaes(o) => o.as_ref(),
        }
    }

    fn inner_mut(&mut self) -> &mut dyn Optimizer {
        match self {
            AnyOptimizer::Pso(o) => o,
            AnyOptimizer::Ga(o) => o,
            AnyOptimizer::Cmaes(o) => o.as_mut(),
        }
    }
}

impl Optimizer for AnyOptimizer {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        self.inner_mut().ask()
    }
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        self.inner_mut().tell(points, fitness)
    }
    fn best(&self) -> Option<(&[f64], f64)> {
        self.inner().best()
    }
    fn bounds(&self) -> &Bounds {
        self.inner().bounds()
    }
    fn termination(&self) -> Option<Termination> {
        self.inner().termination()
    }
}

/// Keeps the best candidate seen so far (shared by every optimizer).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct BestSoFar {
    /// The best candidate, if any was told.
    pub x: Option<Vec<f64>>,
    /// Its fitness (−∞ before any).
    pub f: f64,
}

impl BestSoFar {
    /// Nothing seen yet.
    pub fn new() -> BestSoFar {
        BestSoFar {
            x: None,
            f: f64::NEG_INFINITY,
        }
    }

    /// Offers a candidate; keeps it when strictly better (NaN never wins).
    pub fn offer(&mut self, x: &[f64], f: f64) {
        if self.x.is_none() || f > self.f {
            self.x = Some(x.to_vec());
            self.f = f;
        }
    }

    /// The best as a pair.
    pub fn get(&self) -> Option<(&[f64], f64)> {
        self.x.as_deref().map(|x| (x, self.f))
    }
}

/// Replaces NaN fitness by −∞ so that a broken evaluation never wins.
pub(crate) fn sane(f: f64) -> f64 {
    if f.is_nan() { f64::NEG_INFINITY } else { f }
}
