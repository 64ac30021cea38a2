//! Ask/tell black-box optimizers over a bounded box, **maximizing**.
//!
//! * [`pso`] — the paper's PSO (eq. 7, 8 and inelastic boundary collisions), Tables 2 and 8.
//! * [`ga`] — the paper's real-valued GA (shifted roulette, one-point crossover, replacement
//!   mutation, survival of the S_m fittest), Table 3.
//! * [`cmaes`] — CMA-ES after Hansen's tutorial, with box handling and optional IPOP restarts.
//! * [`runner`] — one generic loop (ask → evaluate a batch → tell) with observers beside it: history,
//!   checkpoints, progress.
//! * [`functions`] — standard test functions for benchmarking the optimizers.
//!
//! Every optimizer owns a seeded ChaCha8 generator; its whole state (generator included) serializes
//! with serde, so stopping after any generation and resuming gives bit-identically the same run.

pub mod bounds;
pub mod cmaes;
pub mod functions;
pub mod ga;
pub mod pso;
pub mod runner;

pub use bounds::{Bounds, BoundsError};
pub use cmaes::{Cmaes, CmaesConfig};
pub use ga::{Ga, GaConfig};
pub use pso::{Pso, PsoConfig};
pub use runner::{
    Checkpoint, CheckpointError, HistoryEntry, Observer, RunState, Runner, StopReason,
};

use serde::{Deserialize, Serialize};

/// The ask/tell interface every optimizer implements. The caller evaluates each batch (in parallel,
/// or on other machines) and reports the fitness values in the same order; higher is better.
pub trait Optimizer {
    /// Candidates to evaluate next (each inside the bounds).
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// Fitness of the candidates returned by the last [`Optimizer::ask`], in order.
    fn tell(&mut self, fitness: &[f64]);
    /// The best candidate seen so far and its fitness.
    fn best(&self) -> Option<(&[f64], f64)>;
    /// The search box.
    fn bounds(&self) -> &Bounds;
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

impl AnyOptimizer {
    /// A fresh optimizer of `algo` with its default (paper) settings.
    pub fn new(algo: Algo, bounds: Bounds, seed: u64) -> AnyOptimizer {
        match algo {
            Algo::Pso => AnyOptimizer::Pso(Pso::new(PsoConfig::table2(), bounds, seed)),
            Algo::Ga => AnyOptimizer::Ga(Ga::new(GaConfig::table3(), bounds, seed)),
            Algo::Cmaes => {
                AnyOptimizer::Cmaes(Box::new(Cmaes::new(CmaesConfig::default(), bounds, seed)))
            }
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
    fn tell(&mut self, fitness: &[f64]) {
        self.inner_mut().tell(fitness)
    }
    fn best(&self) -> Option<(&[f64], f64)> {
        self.inner().best()
    }
    fn bounds(&self) -> &Bounds {
        self.inner().bounds()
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
