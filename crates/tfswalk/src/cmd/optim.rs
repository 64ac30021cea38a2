//! `tfswalk optim bench`: run an optimizer on a standard test function.

use anyhow::{Result, bail};
use clap::Subcommand;
use optim::Algo;
use optim::functions::{Function, benchmark};
use serde_json::json;

/// Optimizer subcommands.
#[derive(Subcommand)]
pub enum OptimCmd {
    /// Minimize a test function (domain [-5, 5]^D; Rastrigin [-5.12, 5.12]^D) and report the best
    /// value and the evaluations it took to reach 1e-8 (the budget when never reached).
    Bench {
        /// sphere, rosenbrock, rastrigin or ellipsoid.
        #[arg(long)]
        function: Function,
        /// Dimension D.
        #[arg(long, default_value_t = 10)]
        dim: usize,
        /// pso (Table 2 settings), ga (Table 3) or cmaes (default settings).
        #[arg(long)]
        algo: Algo,
        /// Evaluation budget.
        #[arg(long, default_value_t = 10_000)]
        evals: usize,
        /// Seed of the optimizer's generator.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Runs an optim subcommand.
pub fn run(cmd: OptimCmd) -> Result<()> {
    let OptimCmd::Bench {
        function,
        dim,
        algo,
        evals,
        seed,
        json,
    } = cmd;
    if dim == 0 {
        bail!("--dim must be at least 1");
    }
    if evals == 0 {
        bail!("--evals must be at least 1");
    }
    let r = benchmark(function, dim, algo, evals, seed);
    let to_target = r.evals_to_target.unwrap_or(r.evals);
    if json {
        println!(
            "{}",
            json!({
                "function": function.name(),
                "dim": dim,
                "algo": algo.name(),
                "evals": r.evals,
                "best": r.best,
                "evals_to_1e-8": to_target,
                "reached": r.evals_to_target.is_some(),
                "seed": seed,
            })
        );
    } else {
        println!(
            "{} on {}-D {}: best {:.3e} after {} evaluations; {}",
            algo.name(),
            dim,
            function.name(),
            r.best,
            r.evals,
            match r.evals_to_target {
                Some(n) => format!("reached 1e-8 after {n} evaluations"),
                None => "did not reach 1e-8".into(),
            }
        );
    }
    Ok(())
}
