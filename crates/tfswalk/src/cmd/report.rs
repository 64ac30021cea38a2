//! `tfswalk report DIR`: the plots and tables of an optimization run ([`study::report`]).

use super::evaluate::TrialArgs;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use study::report::{ReportConfig, write_report};

/// `tfswalk report` flags.
#[derive(Args)]
pub struct ReportArgs {
    /// A directory written by `tfswalk optimize`.
    pub dir: PathBuf,
    /// The best walk's evaluation trials, for the X–Y plot and Table 11.
    #[command(flatten)]
    pub run: TrialArgs,
    /// Print nothing (the files are still written).
    #[arg(long)]
    pub quiet: bool,
}

impl ReportArgs {
    /// The report these flags ask for.
    pub fn config(&self) -> ReportConfig {
        ReportConfig {
            dir: self.dir.clone(),
            trials: self.run.trials,
            seed: self.run.seed,
            threads: self.run.threads,
        }
    }
}

/// Runs `tfswalk report DIR`.
pub fn run(a: ReportArgs) -> Result<()> {
    let r = write_report(&a.config())?;
    if a.quiet {
        return Ok(());
    }
    println!("report for {} in {}:", r.label, a.dir.display());
    for p in &r.files {
        println!("  {}", p.display());
    }
    println!(
        "  best fitness {:.3}; {}",
        r.best_fitness,
        trials_line(&r.stats)
    );
    if let Some(s) = &r.selected {
        println!("  selected walk; {}", trials_line(s));
    }
    Ok(())
}

/// "N trials: x … ± … m, |y| … m, falls F", as the report's summary lines print it.
fn trials_line(s: &study::TrialStats) -> String {
    format!(
        "{} trials: x {:.2} ± {:.2} m, |y| {:.2} m, falls {}",
        s.trials, s.x_mean, s.x_sd, s.y_abs_mean, s.falls
    )
}
