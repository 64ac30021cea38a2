//! The selection stage (`tfswalk optimize --select`): a 3-run evaluation is easily fooled by
//! lucky noise, so the last distinct best-so-far walks (and the CMA-ES mean) are re-evaluated over
//! many trials with the same noise draws, and the steadiest is kept beside the paper's answer.

use crate::objective::Objective;
use crate::stats::{TrialStats, param_columns, param_values};
use crate::write_atomic;
use anyhow::{Context, Result};
use gait::GaitFile;
use optim::{AnyOptimizer, RunState};
use serde_json::json;
use std::path::PathBuf;

/// How the stage runs.
pub struct Stage {
    /// How many of the last distinct best-so-far walks to re-evaluate.
    pub candidates: usize,
    /// Trials per candidate (per leg of the objective).
    pub trials: usize,
    /// The run's seed.
    pub seed: u64,
    /// The run's directory (selection.csv, selected_gait.json).
    pub dir: PathBuf,
}

/// The noise index of the selection stage's trials: far above any evaluation index, so its
/// draws are never an optimizer evaluation's, and the same for every candidate.
const SELECT_STREAM: u64 = 1 << 40;

/// One walk of the selection stage and its trial statistics.
struct Candidate {
    label: String,
    x: Vec<f64>,
    stats: TrialStats,
}

/// The selection stage (`--select`): the last `n` distinct best-so-far walks of the history, plus
/// the CMA-ES mean, each over `trials` trials with the same noise; the pick is the first by
/// (falls, −mean fitness). Writes selection.csv and selected_gait.json; returns the pick's file.
pub fn select(
    stage: &Stage,
    objective: &Objective,
    opt: &AnyOptimizer,
    state: &RunState,
    file_of: impl Fn(&[f64]) -> GaitFile,
) -> Result<PathBuf> {
    // Each distinct best-so-far walk, labelled by the evaluation count at which it was found.
    let mut distinct: Vec<(String, Vec<f64>)> = Vec::new();
    for h in &state.history {
        if distinct.last().is_none_or(|(_, x)| *x != h.best) {
            distinct.push((format!("best@{}", h.evaluations), h.best.clone()));
        }
    }
    let mut points = distinct.split_off(distinct.len().saturating_sub(stage.candidates));
    if let AnyOptimizer::Cmaes(c) = opt {
        points.push(("cmaes-mean".to_string(), c.mean()));
    }
    let candidates: Vec<Candidate> = points
        .into_iter()
        .map(|(label, x)| {
            let runs = objective.trials(&x, stage.trials, stage.seed, SELECT_STREAM);
            let stats = TrialStats::of(&runs);
            Candidate { label, x, stats }
        })
        .collect();
    let pick = candidates
        .iter()
        .min_by(|p, q| {
            (p.stats.falls, -p.stats.fitness_mean)
                .partial_cmp(&(q.stats.falls, -q.stats.fitness_mean))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .context("the selection stage has no candidate (empty history)")?;
    let mut csv =
        String::from("candidate,trials,x_mean,x_sd,y_abs_mean,time_mean,falls,fitness_mean");
    csv += &param_columns(objective.walk.model);
    csv.push('\n');
    for c in &candidates {
        let s = &c.stats;
        csv += &format!(
            "{},{},{},{},{},{},{},{}",
            c.label, s.trials, s.x_mean, s.x_sd, s.y_abs_mean, s.time_mean, s.falls, s.fitness_mean
        );
        csv += &param_values(&c.x);
        csv.push('\n');
    }
    write_atomic(&stage.dir.join("selection.csv"), &csv)?;
    let mut file = file_of(&pick.x);
    if let Some(serde_json::Value::Object(p)) = &mut file.provenance {
        p.insert(
            "selection".into(),
            json!({
                "picked": pick.label,
                "candidates": candidates.len(),
                "trials": stage.trials,
                "rule": "fewest falls, then highest mean fitness, over the same noise draws",
                "stats": pick.stats,
            }),
        );
    }
    let path = stage.dir.join("selected_gait.json");
    file.save(&path)?;
    Ok(path)
}
