//! `tfswalk reproduce`: the paper's study on our models ([`study::reproduce`]): the six Robonova-I
//! optimizations, the two Nao ones, 50-trial evaluations of each best walk, and `reproduction.md`
//! with our numbers beside the paper's. Restartable.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use study::reproduce::{ReproduceConfig, reproduce};

/// `tfswalk reproduce` flags.
#[derive(Args)]
pub struct ReproduceArgs {
    /// A small version CI can afford: 40 evaluations of 1 run for the Robonova-I (one PSO
    /// generation of 200 for the Nao), 5 evaluation trials per walk.
    #[arg(long)]
    pub quick: bool,
    /// Output directory (default runs/reproduce, or runs/reproduce-quick with --quick).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the Markdown report here (default: docs/reproduction.md for the full study;
    /// none with --quick).
    #[arg(long)]
    pub doc: Option<PathBuf>,
    /// Seed of every optimization and evaluation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Seeds per cell: every optimization and evaluation runs with seeds --seed, --seed + 1, …;
    /// the tables and the verdicts on the paper's claims then use the medians, with the spread
    /// [min–max] beside them.
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
    /// Only this robot's rows (robonova or nao; repeatable). Default: all.
    #[arg(long)]
    pub robot: Vec<String>,
    /// The PSO rows' swarm size instead of their table's (Table 2: 20; Table 8: 200, which the
    /// paper's extraction flags as uncertain; SimSpark's own run of the Nao pipeline used 20).
    #[arg(long)]
    pub pso_particles: Option<usize>,
}

/// Runs `tfswalk reproduce`.
pub fn run(a: ReproduceArgs) -> Result<()> {
    let config = ReproduceConfig {
        quick: a.quick,
        out: a.out,
        doc: a.doc,
        seed: a.seed,
        threads: a.threads,
        seeds: a.seeds,
        robots: a.robot,
        pso_particles: a.pso_particles,
    };
    let r = reproduce(&config, &mut |c| {
        vec![Box::new(super::optimize::progress(c))]
    })?;
    println!("reproduction report: {}", r.report.display());
    if let Some((doc, figures)) = r.doc {
        println!(
            "also written to {} (figures in {})",
            doc.display(),
            figures.display()
        );
    }
    Ok(())
}
