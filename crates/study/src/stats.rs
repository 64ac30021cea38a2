//! Statistics of a set of trials in the layout of the paper's Table 11, and the per-trial CSV.

use serde::{Deserialize, Serialize};
use sim::{Evaluator, RunResult};

/// Statistics of a set of trials, in the layout of the paper's Table 11.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// The randomization draw of each of `trials` trials (noise index 0, as [`Evaluator::trials`]);
/// empty when `ev` does not randomize.
pub fn draw_columns(ev: &Evaluator, seed: u64, trials: usize) -> Vec<DrawColumns> {
    (0..trials as u64)
        .filter_map(|r| ev.draw(seed, 0, r).map(|d| d.columns(&ev.robot)))
        .collect()
}

/// The columns that end a CSV row describing a walk: one per entry of `walk`'s search vector,
/// named as in gait files (",Oh,A,…", then ",balance.ankle_pitch.kp,…" for tuned gains);
/// history.csv and selection.csv share them.
pub fn param_columns(walk: &gait::WalkTemplate) -> String {
    let model = walk.model.params().iter().map(|p| format!(",{}", p.name()));
    model
        .chain(walk.tuned().iter().map(|g| format!(",{}", g.name)))
        .collect()
}

/// A walk's parameter vector for those columns (",v1,v2,…", full precision).
pub fn param_values(x: &[f64]) -> String {
    x.iter().map(|v| format!(",{v}")).collect()
}
