//! The selection stage (`tfswalk optimize --select`): a 3-run evaluation is easily fooled by
//! lucky noise, so the last distinct best-so-far walks (and the CMA-ES mean) are re-evaluated over
//! many trials with the same noise draws, and the steadiest is kept beside the paper's answer.

use crate::objective::Objective;
use crate::stats::{TrialStats, param_columns, param_values};
use crate::write_atomic;
use anyhow::Result;
use gait::GaitFile;
use optim::{AnyOptimizer, RunState};
use serde::{Deserialize, Serialize};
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
    /// Fixed trials for all, or racing (trials is then the most per candidate).
    pub method: SelectionMethod,
}

/// How the selection stage spends its trials.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SelectionMethod {
    /// Racing (the default): rounds of [`RACE_ROUND`] trials with the same noise draws for every
    /// candidate; after [`RACE_MIN`] trials a candidate leaves the race once the leader's paired
    /// mean eq. 9 exceeds its own by two standard errors, unless it has fallen in fewer trials than
    /// the leader, or not at all while some walk of the race has (since 2026-12-17: a fall is a
    /// rare event a few trials hide); the race ends when one is left or every
    /// survivor has had `trials`. The pick: the highest mean eq. 9 among the survivors (then the
    /// fewest falls).
    #[default]
    Racing,
    /// The race of 2026-12-16: as [`SelectionMethod::Racing`], but the two standard errors alone
    /// decide who leaves, falls or not (what the closed-loop rounds of the shipped walks used).
    #[serde(rename = "racing-se")]
    RacingSe,
    /// Every candidate over exactly `trials` trials; the pick: the fewest falls, then the highest
    /// mean fitness (the stage before 2026-12-16).
    Fixed,
}

impl SelectionMethod {
    /// Every method, in the order the error message lists them.
    const ALL: [SelectionMethod; 3] = [
        SelectionMethod::Racing,
        SelectionMethod::RacingSe,
        SelectionMethod::Fixed,
    ];

    /// The method's name on the command line and in config files.
    pub fn name(self) -> &'static str {
        match self {
            SelectionMethod::Racing => "racing",
            SelectionMethod::RacingSe => "racing-se",
            SelectionMethod::Fixed => "fixed",
        }
    }
}

impl std::str::FromStr for SelectionMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SelectionMethod::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = SelectionMethod::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "unknown selection method '{s}' (expected {} or {})",
                    names[..names.len() - 1].join(", "),
                    names[names.len() - 1]
                )
            })
    }
}

/// Trials per candidate and round of a race.
pub const RACE_ROUND: usize = 5;
/// Trials before a race eliminates anyone.
pub const RACE_MIN: usize = 10;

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
/// the CMA-ES mean, raced or each over `trials` trials with the same noise ([`SelectionMethod`]).
/// Writes selection.csv and selected_gait.json; returns the pick's file.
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
    anyhow::ensure!(
        !points.is_empty(),
        "the selection stage has no candidate (empty history)"
    );
    let (candidates, pick, rule) = match stage.method {
        SelectionMethod::Fixed => {
            let candidates: Vec<Candidate> = points
                .into_iter()
                .map(|(label, x)| {
                    let runs = objective.trials(&x, stage.trials, stage.seed, SELECT_STREAM);
                    let stats = TrialStats::of(&runs);
                    Candidate { label, x, stats }
                })
                .collect();
            let pick = (0..candidates.len())
                .min_by(|&p, &q| {
                    let (p, q) = (&candidates[p].stats, &candidates[q].stats);
                    (p.falls, -p.fitness_mean)
                        .partial_cmp(&(q.falls, -q.fitness_mean))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .expect("the candidates are not empty (checked above)");
            (
                candidates,
                pick,
                "fewest falls, then highest mean fitness, over the same noise draws".to_string(),
            )
        }
        SelectionMethod::Racing | SelectionMethod::RacingSe => {
            let falls_count = stage.method == SelectionMethod::Racing;
            let (candidates, pick) = race(
                points,
                stage.trials,
                objective.legs.len(),
                falls_count,
                |x, runs| objective.legs_trials(x, runs, stage.seed, SELECT_STREAM),
            );
            let unless = if falls_count {
                ", unless it has fallen less often than the leader, or not at all while another \
                 walk has"
            } else {
                ""
            };
            let rule = format!(
                "racing: rounds of 5 trials over the same noise draws; a candidate leaves once the \
                 leader's paired mean fitness is better by 2 standard errors (after 10 \
                 trials){unless}; the pick has the highest mean fitness among the survivors"
            );
            (candidates, pick, rule)
        }
    };
    let pick = &candidates[pick];
    let mut csv =
        String::from("candidate,trials,x_mean,x_sd,y_abs_mean,time_mean,falls,fitness_mean");
    csv += &param_columns(&objective.walk);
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
                "method": stage.method,
                "rule": rule,
                "stats": pick.stats,
            }),
        );
    }
    let path = stage.dir.join("selected_gait.json");
    file.save(&path)?;
    Ok(path)
}

/// A race among `points` (see [`SelectionMethod::Racing`]) of at most `trials` trials each;
/// `run(x, runs)` plays the trials `runs` of `x` in each of the `legs` legs; `falls_count` keeps
/// in the race the walks that fell less ([`SelectionMethod::RacingSe`] without). Returns every
/// candidate with its statistics over the trials it ran, and the index of the pick.
fn race(
    points: Vec<(String, Vec<f64>)>,
    trials: usize,
    legs: usize,
    falls_count: bool,
    run: impl Fn(&[f64], std::ops::Range<usize>) -> Vec<Vec<sim::RunResult>>,
) -> (Vec<Candidate>, usize) {
    let n = points.len();
    // Per candidate, per leg, the trials run so far.
    let mut runs: Vec<Vec<Vec<sim::RunResult>>> = vec![vec![Vec::new(); legs]; n];
    let mut alive: Vec<bool> = vec![true; n];
    let mut done = 0;
    // One score per trial: the mean over the legs of that trial's eq. 9.
    let scores = |legs: &[Vec<sim::RunResult>]| -> Vec<f64> {
        let trials = legs[0].len();
        (0..trials)
            .map(|r| legs.iter().map(|l| l[r].fitness).sum::<f64>() / legs.len() as f64)
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    while done < trials && alive.iter().filter(|a| **a).count() > 1 {
        let next = (done + RACE_ROUND).min(trials);
        let racing: Vec<usize> = (0..n).filter(|&c| alive[c]).collect();
        for c in racing {
            let more = run(&points[c].1, done..next);
            for (leg, m) in runs[c].iter_mut().zip(more) {
                leg.extend(m);
            }
        }
        done = next;
        if done < RACE_MIN {
            continue;
        }
        let s: Vec<Option<Vec<f64>>> = (0..n).map(|c| alive[c].then(|| scores(&runs[c]))).collect();
        let leader = (0..n)
            .filter(|&c| alive[c])
            .max_by(|&a, &b| {
                mean(s[a].as_deref().unwrap_or_default())
                    .total_cmp(&mean(s[b].as_deref().unwrap_or_default()))
            })
            .expect("a candidate is alive");
        let lead = s[leader].clone().unwrap_or_default();
        let falls = |c: usize| runs[c].iter().flatten().filter(|r| r.fell).count();
        // A candidate that has fallen less often than the leader stays, and so does one that has
        // not fallen once any walk of the race has: a fall is a rare, large loss whose absence
        // over a few trials the leader's standard error does not see (a walk that falls in one
        // trial of four shows no fall in ten trials one time in 18).
        let some_fell = (0..n).any(|c| falls(c) > 0);
        let stays =
            |c: usize| falls_count && (falls(c) < falls(leader) || (some_fell && falls(c) == 0));
        let others: Vec<usize> = (0..n)
            .filter(|&c| alive[c] && c != leader && !stays(c))
            .collect();
        for c in others {
            let own = s[c].as_deref().unwrap_or_default();
            let d: Vec<f64> = lead.iter().zip(own).map(|(a, b)| a - b).collect();
            let m = mean(&d);
            let var =
                d.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (d.len() as f64 - 1.0).max(1.0);
            let se = (var / d.len() as f64).sqrt();
            if m - 2.0 * se > 0.0 {
                alive[c] = false;
            }
        }
    }
    if done == 0 {
        // A single candidate: it still gets its trials, for the statistics.
        for c in 0..n {
            runs[c] = run(&points[c].1, 0..trials);
        }
    }
    let candidates: Vec<Candidate> = points
        .into_iter()
        .zip(&runs)
        .map(|((label, x), legs)| Candidate {
            label,
            x,
            stats: TrialStats::of(&legs.concat()),
        })
        .collect();
    let pick = (0..n)
        .filter(|&c| alive[c])
        .max_by(|&a, &b| {
            let (p, q) = (&candidates[a].stats, &candidates[b].stats);
            p.fitness_mean
                .total_cmp(&q.fitness_mean)
                .then(q.falls.cmp(&p.falls))
        })
        .expect("a candidate is alive");
    (candidates, pick)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial of "walk" x: fitness x[0] plus noise that trial r shares across candidates (common
    /// random numbers) and a little of its own.
    fn trial(x: &[f64], r: usize) -> sim::RunResult {
        let shared = ((r as f64 * 12.9898).sin() * 43758.5453).fract() * 4.0;
        let own = 2.0 * ((r as f64 * 78.233 + x[0] * 3.1).sin() * 12345.678).fract();
        sim::RunResult {
            fitness: x[0] + shared + own,
            ..sim::RunResult::empty()
        }
    }

    fn play(x: &[f64], runs: std::ops::Range<usize>) -> Vec<Vec<sim::RunResult>> {
        vec![runs.map(|r| trial(x, r)).collect()]
    }

    #[test]
    fn a_race_drops_clearly_worse_candidates_early_and_picks_the_best() {
        let points = vec![
            ("bad".to_string(), vec![0.0]),
            ("good".to_string(), vec![10.0]),
            ("close".to_string(), vec![9.9]),
            ("worse".to_string(), vec![5.0]),
        ];
        let (c, pick) = race(points, 100, 1, true, play);
        assert_eq!(c[pick].label, "good");
        // The clearly worse ones left at the first check (10 trials); the close one, whose
        // difference the noise hides, ran to the end beside the best.
        assert_eq!(c[0].stats.trials, RACE_MIN);
        assert_eq!(c[3].stats.trials, RACE_MIN);
        assert_eq!(c[2].stats.trials, 100);
        assert_eq!(c[1].stats.trials, 100);
    }

    #[test]
    fn a_walk_that_falls_less_than_the_leader_stays_in_the_race() {
        // "lucky" walks far in its first 10 trials and then falls in every third; "steady" walks
        // half as far and never falls. After 10 trials the lucky one leads by far more than two
        // standard errors, yet the steady one, with fewer falls, runs on and wins.
        let play = |x: &[f64], runs: std::ops::Range<usize>| {
            let r = runs
                .map(|r| {
                    let fell = x[0] < 0.0 || (x[0] > 0.0 && r >= RACE_MIN && r % 3 == 0);
                    sim::RunResult {
                        fitness: if fell {
                            -50.0
                        } else {
                            10.0 + 10.0 * x[0] + 0.01 * r as f64
                        },
                        fell,
                        ..sim::RunResult::empty()
                    }
                })
                .collect();
            vec![r]
        };
        // A third walk that falls every time: falls are a risk in this race.
        let points = vec![
            ("lucky".into(), vec![1.0]),
            ("steady".into(), vec![0.0]),
            ("faller".into(), vec![-1.0]),
        ];
        let (c, pick) = race(points.clone(), 30, 1, true, play);
        assert_eq!(c[pick].label, "steady");
        assert_eq!((c[0].stats.trials, c[1].stats.trials), (30, 30));
        assert_eq!(c[2].stats.trials, RACE_MIN);
        assert_eq!((c[0].stats.falls, c[1].stats.falls), (6, 0));
        // The race of standard errors alone (racing-se) drops the steady walk at 10 trials.
        let (c, pick) = race(points, 30, 1, false, play);
        assert_eq!(
            (c[pick].label.as_str(), c[1].stats.trials),
            ("lucky", RACE_MIN)
        );
    }

    #[test]
    fn a_race_of_one_still_measures_it() {
        let (c, pick) = race(vec![("only".into(), vec![1.0])], 7, 1, true, play);
        assert_eq!((pick, c[0].stats.trials), (0, 7));
    }
}
