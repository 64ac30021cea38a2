//! An evaluation: N independent noisy trials of one walk (the paper's Table 11 protocol).

use crate::config::EvaluateConfig;
use crate::stats::{DrawColumns, TrialStats, draw_columns};
use crate::walks::{load_robot, prepare_walk};
use anyhow::Result;
use sim::{Evaluator, RunResult, Trajectory};
use std::sync::Arc;

/// What an evaluation measured.
pub struct Trials {
    /// Each trial's outcome and trajectory.
    pub results: Vec<(RunResult, Trajectory)>,
    /// The robot's name.
    pub robot: String,
    /// Each trial's randomization draw (empty when randomization is off).
    pub draws: Vec<DrawColumns>,
    /// The statistics of the trials.
    pub stats: TrialStats,
    /// Warnings for the user (a walk outside the robot's search space).
    pub warnings: Vec<String>,
}

/// Runs the evaluation `config` describes. Trial r of seed s draws its noise from stream
/// (s, 0, r), whatever the thread count.
pub fn evaluate(config: &EvaluateConfig) -> Result<Trials> {
    crate::limits::trials("--trials", config.trials)?;
    crate::limits::threads("--threads", config.threads)?;
    let robot = Arc::new(load_robot(&config.robot)?);
    let mut warnings = Vec::new();
    let gait = prepare_walk(&robot, &config.gait, &config.adjustments(), &mut warnings)?;
    let ev = Evaluator::new(robot.clone(), config.protocol.resolve()?, config.threads);
    let draws = draw_columns(&ev, config.seed, config.trials);
    let results = ev.trials(&gait, config.trials, config.seed, 0);
    let runs: Vec<RunResult> = results.iter().map(|r| r.0).collect();
    Ok(Trials {
        stats: TrialStats::of(&runs),
        results,
        robot: robot.name().to_string(),
        draws,
        warnings,
    })
}
