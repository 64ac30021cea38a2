//! `tfswalk evaluate`: the paper's Table 11 protocol — N independent 20 s trials of one walk. The
//! flags convert into a [`study::EvaluateConfig`] and [`study::evaluate`] runs it.

use anyhow::{Context, Result};
use clap::Args;
use sim::{ExperimentConfig, RunResult, Trajectory};
use std::path::PathBuf;
use study::stats::{DrawColumns, TrialStats, trials_csv};
use study::{EvaluateConfig, Trials, write_atomic};

/// `tfswalk evaluate` flags.
#[derive(Args)]
pub struct EvaluateArgs {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// A gait file or preset (e.g. paper:robonova-cm-pso).
    #[arg(long)]
    pub gait: String,
    #[command(flatten)]
    pub run: TrialArgs,
    #[command(flatten)]
    pub protocol: super::protocol::ProtocolArgs,
    #[command(flatten)]
    pub adjust: WalkArgs,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also write trials.csv and one trajectory CSV per trial into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The adjustments a walk is played with (shared by `evaluate` and `replay`).
#[derive(Args, Clone, Copy)]
pub struct WalkArgs {
    /// Multiply every amplitude (the paper's transfer used 0.6).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Override the period T (s).
    #[arg(long)]
    pub period: Option<f64>,
    /// Override the walk's start-up ramp: the steps (half-periods) over which the amplitudes rise
    /// from 0 (default: the gait file's "startup", else the paper's 3).
    #[arg(long, value_name = "STEPS")]
    pub ramp_steps: Option<f64>,
    /// Play this knee equation instead of the walk's own: paper (eq. 2 as printed) or smooth (the
    /// reading the paper's presets play, which reproduces the paper in SimSpark).
    #[arg(long)]
    pub knee: Option<gait::KneeVariant>,
    /// Play a walk outside the robot's search space without the warning on stderr.
    #[arg(long)]
    pub allow_out_of_bounds: bool,
}

/// How a set of independent trials runs (shared by `evaluate` and `report`).
#[derive(Args, Clone, Copy)]
pub struct TrialArgs {
    /// Independent 20 s trials (the Table 11 protocol).
    #[arg(long, default_value_t = 50)]
    pub trials: usize,
    /// Seed of the trials' noise streams.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

impl EvaluateArgs {
    /// The evaluation these flags describe.
    pub fn config(&self) -> EvaluateConfig {
        EvaluateConfig {
            robot: self.robot.clone(),
            gait: self.gait.clone(),
            trials: self.run.trials,
            seed: self.run.seed,
            threads: self.run.threads,
            protocol: self.protocol.spec(),
            scale: self.adjust.scale,
            period: self.adjust.period,
            ramp_steps: self.adjust.ramp_steps,
            knee: self.adjust.knee,
            allow_out_of_bounds: self.adjust.allow_out_of_bounds,
        }
    }
}

/// Writes trials.csv (with each trial's randomization `draws`, if any), the trajectories and the
/// X–Y plot (`xy.png`, `xy.svg`) into `dir`.
pub fn write_outputs(
    dir: &std::path::Path,
    results: &[(RunResult, Trajectory)],
    draws: &[DrawColumns],
    title: &str,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let runs: Vec<RunResult> = results.iter().map(|r| r.0).collect();
    write_atomic(&dir.join("trials.csv"), &trials_csv(&runs, draws))?;
    let tdir = dir.join("trajectories");
    std::fs::create_dir_all(&tdir).with_context(|| format!("cannot create {}", tdir.display()))?;
    for (i, (_, t)) in results.iter().enumerate() {
        write_atomic(&tdir.join(format!("trial_{i:03}.csv")), &t.to_csv())?;
    }
    let settle = ExperimentConfig::default().settle_s;
    study::report::xy_chart(title, results, settle).write(&dir.join("xy"))?;
    Ok(())
}

/// Runs `tfswalk evaluate`.
pub fn run(a: EvaluateArgs) -> Result<()> {
    let Trials {
        results,
        robot,
        draws,
        stats,
        warnings,
    } = study::evaluate(&a.config())?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if let Some(dir) = &a.out {
        let title = format!(
            "Torso X–Y paths: {} on {robot}, {} trials",
            a.gait, a.run.trials
        );
        write_outputs(dir, &results, &draws, &title)?;
    }
    print_stats(
        &stats,
        a.json,
        &format!("{} on {robot}", a.gait),
        a.run.seed,
    )
}

/// Prints trial statistics: one JSON object, or a short table headed by `what`.
pub fn print_stats(s: &TrialStats, json: bool, what: &str, seed: u64) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string(s)?);
    } else {
        println!("{what}: {} trials of 20 s (seed {seed})", s.trials);
        println!("  x distance   {:7.3} ± {:.3} m", s.x_mean, s.x_sd);
        println!("  |y| deviation{:7.3} ± {:.3} m", s.y_abs_mean, s.y_abs_sd);
        println!("  time walked  {:7.2} ± {:.2} s", s.time_mean, s.time_sd);
        println!("  falls        {} / {}", s.falls, s.trials);
        println!("  mean fitness {:7.3}", s.fitness_mean);
    }
    Ok(())
}
