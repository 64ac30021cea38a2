//! `tfswalk optim bench`: run an optimizer on a standard test function.

use anyhow::{Result, bail};
use clap::Subcommand;
use optim::functions::{BenchResult, Function, benchmark_with};
use optim::{Algo, CovarianceUpdate, OptimizerConfig};
use serde_json::json;

/// Optimizer subcommands.
#[derive(Subcommand)]
pub enum OptimCmd {
    /// Minimize a test function (domain [-5, 5]^D; Rastrigin [-5.12, 5.12]^D) and report the best
    /// value and the evaluations it took to reach 1e-8 (the budget when never reached: spent, or
    /// the optimizer terminated first).
    Bench {
        /// sphere, rosenbrock, rastrigin, ellipsoid or rotated-ellipsoid.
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
        /// Seed of the optimizer's generator (the first of --seeds).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Run seeds seed, seed+1, …, seed+N−1 and report the medians (evaluations to 1e-8
        /// counting the budget for a run that never reached it, and best value).
        #[arg(long, default_value_t = 1, value_name = "N")]
        seeds: u64,
        /// CMA-ES with IPOP restarts (the population doubled at each restart, at most 9).
        #[arg(long)]
        ipop: bool,
        /// CMA-ES's covariance update: active (default, the reference's) or classic.
        #[arg(long, default_value = "active")]
        cmaes_update: CovarianceUpdate,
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
        seeds,
        ipop,
        cmaes_update,
        json,
    } = cmd;
    if dim == 0 || dim > 1000 {
        bail!("--dim = {dim}: must be in 1..=1000");
    }
    if evals == 0 {
        bail!("--evals must be at least 1");
    }
    if !(1..=1000).contains(&seeds) {
        bail!("--seeds = {seeds}: must be in 1..=1000");
    }
    let config = match OptimizerConfig::default_for(algo) {
        OptimizerConfig::Cmaes(c) => OptimizerConfig::Cmaes(optim::CmaesConfig {
            restarts: ipop,
            update: cmaes_update,
            ..c
        }),
        _ if ipop => bail!("--ipop is CMA-ES's (--algo cmaes)"),
        other => other,
    };
    let runs: Vec<BenchResult> = (seed..seed + seeds)
        .map(|s| benchmark_with(function, dim, &config, evals, s))
        .collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        }
    };
    // A run that never reached 1e-8 (budget spent, or the optimizer terminated) counts the budget.
    let to: Vec<usize> = runs
        .iter()
        .map(|r| r.evals_to_target.unwrap_or(evals))
        .collect();
    if seeds > 1 {
        let reached = runs.iter().filter(|r| r.evals_to_target.is_some()).count();
        let med_to = median(to.iter().map(|v| *v as f64).collect());
        let med_best = median(runs.iter().map(|r| r.best).collect());
        if json {
            println!(
                "{}",
                json!({
                    "function": function.name(),
                    "dim": dim,
                    "algo": algo.name(),
                    "seeds": seeds,
                    "first_seed": seed,
                    "evals_to_1e-8": med_to,
                    "best": med_best,
                    "reached": reached,
                    "per_seed_evals_to_1e-8": to,
                    "per_seed_best": runs.iter().map(|r| r.best).collect::<Vec<_>>(),
                })
            );
        } else {
            println!(
                "{} on {}-D {}, seeds {}..{}: median {med_to} evaluations to 1e-8 ({reached} of \
                 {seeds} reached it), median best {med_best:.3e}; per seed {to:?}",
                algo.name(),
                dim,
                function.name(),
                seed,
                seed + seeds - 1
            );
        }
        return Ok(());
    }
    let r = &runs[0];
    let to_target = to[0];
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
