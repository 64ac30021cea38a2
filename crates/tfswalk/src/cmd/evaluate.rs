//! `tfswalk evaluate`: the paper's Table 11 protocol — N independent 20 s trials of one walk.

use super::robot::load_robot;
use super::util::{load_gait, write_atomic};
use anyhow::{Context, Result};
use clap::Args;
use serde::{Deserialize, Serialize};
use sim::{Evaluator, ExperimentConfig, RunResult, Trajectory};
use std::path::PathBuf;
use std::sync::Arc;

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
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also write trials.csv and one trajectory CSV per trial into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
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

/// Statistics of a set of trials, in the layout of the paper's Table 11.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrialStats {
    /// Number of trials.
    pub trials: usize,
    /// Mean forward distance (m).
    pub x_mean: f64,
    /// Its standard deviation.
    pub x_sd: f64,
    /// Mean |lateral deviation| (m).
    pub y_abs_mean: f64,
    /// Its standard deviation.
    pub y_abs_sd: f64,
    /// Mean time walked (s).
    pub time_mean: f64,
    /// Its standard deviation.
    pub time_sd: f64,
    /// Trials that fell (settling included).
    pub falls: usize,
    /// Mean eq. 9 fitness.
    pub fitness_mean: f64,
}

fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count().max(1) as f64;
    let m = v.clone().sum::<f64>() / n;
    let var = v.map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, var.sqrt())
}

impl TrialStats {
    /// Statistics of `runs`.
    pub fn of(runs: &[RunResult]) -> TrialStats {
        let (x_mean, x_sd) = mean_sd(runs.iter().map(|r| r.x));
        let (y_abs_mean, y_abs_sd) = mean_sd(runs.iter().map(|r| r.y.abs()));
        let (time_mean, time_sd) = mean_sd(runs.iter().map(|r| r.time));
        TrialStats {
            trials: runs.len(),
            x_mean,
            x_sd,
            y_abs_mean,
            y_abs_sd,
            time_mean,
            time_sd,
            falls: runs.iter().filter(|r| r.fell || r.unstable).count(),
            fitness_mean: runs.iter().map(|r| r.fitness).sum::<f64>() / runs.len().max(1) as f64,
        }
    }
}

/// One trial's domain-randomization draw as named numbers ([`sim::DrDraw::columns`]).
pub type DrawColumns = Vec<(String, f64)>;

/// Per-trial CSV; with `draws` (one per trial, under domain randomization) each row also lists
/// its trial's draw, so falls can be traced to the friction, offsets, ... that caused them.
pub fn trials_csv(runs: &[RunResult], draws: &[DrawColumns]) -> String {
    let mut s = String::from("trial,x,y,time,fell,unstable,stayed,diverged,punishment,fitness");
    for (name, _) in draws.first().into_iter().flatten() {
        s += &format!(",dr_{name}");
    }
    s.push('\n');
    for (i, r) in runs.iter().enumerate() {
        s += &format!(
            "{i},{:.6},{:.6},{:.3},{},{},{},{},{},{:.6}",
            r.x, r.y, r.time, r.fell, r.unstable, r.stayed, r.diverged, r.punishment, r.fitness
        );
        for (_, v) in draws.get(i).into_iter().flatten() {
            s += &format!(",{v:.6}");
        }
        s.push('\n');
    }
    s
}

/// What `evaluate` measured: each trial with its trajectory, the robot's name, and each trial's
/// randomization draw (empty without `--randomize`).
pub struct Trials {
    /// Each trial's outcome and trajectory.
    pub results: Vec<(RunResult, Trajectory)>,
    /// The robot's name.
    pub robot: String,
    /// Each trial's randomization draw (empty when randomization is off).
    pub draws: Vec<DrawColumns>,
}

/// The randomization draw of each of `trials` trials (noise index 0, as [`Evaluator::trials`]);
/// empty when `ev` does not randomize.
pub fn draw_columns(ev: &Evaluator, seed: u64, trials: usize) -> Vec<DrawColumns> {
    (0..trials as u64)
        .filter_map(|r| ev.draw(seed, 0, r).map(|d| d.columns(&ev.robot)))
        .collect()
}

/// Runs the trials and returns results with trajectories.
pub fn run_trials(a: &EvaluateArgs) -> Result<Trials> {
    anyhow::ensure!(a.run.trials > 0, "--trials must be at least 1");
    let robot = Arc::new(load_robot(&a.robot)?);
    let mut file = load_gait(&a.gait)?;
    super::util::apply_transfer(&mut file, a.scale, a.period, a.ramp_steps)?;
    let gait = file.gait();
    let config = a.protocol.config()?;
    let ev = Evaluator::new(robot.clone(), config, a.run.threads);
    let draws = draw_columns(&ev, a.run.seed, a.run.trials);
    Ok(Trials {
        results: ev.trials(&gait, a.run.trials, a.run.seed, 0),
        robot: robot.name().to_string(),
        draws,
    })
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
    super::report::xy_chart(title, results, settle).write(&dir.join("xy"))?;
    Ok(())
}

/// Runs `tfswalk evaluate`.
pub fn run(a: EvaluateArgs) -> Result<()> {
    let Trials {
        results,
        robot,
        draws,
    } = run_trials(&a)?;
    let runs: Vec<RunResult> = results.iter().map(|r| r.0).collect();
    let s = TrialStats::of(&runs);
    if let Some(dir) = &a.out {
        let title = format!(
            "Torso X–Y paths: {} on {robot}, {} trials",
            a.gait, a.run.trials
        );
        write_outputs(dir, &results, &draws, &title)?;
    }
    s.print(a.json, &format!("{} on {robot}", a.gait), a.run.seed)
}

impl TrialStats {
    /// Prints the statistics: one JSON object, or a short table headed by `what`.
    pub fn print(&self, json: bool, what: &str, seed: u64) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        } else {
            println!("{what}: {} trials of 20 s (seed {seed})", self.trials);
            println!("  x distance   {:7.3} ± {:.3} m", self.x_mean, self.x_sd);
            println!(
                "  |y| deviation{:7.3} ± {:.3} m",
                self.y_abs_mean, self.y_abs_sd
            );
            println!(
                "  time walked  {:7.2} ± {:.2} s",
                self.time_mean, self.time_sd
            );
            println!("  falls        {} / {}", self.falls, self.trials);
            println!("  mean fitness {:7.3}", self.fitness_mean);
        }
        Ok(())
    }
}
