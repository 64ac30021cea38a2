//! The report of an optimization run (`tfswalk report DIR`): convergence (the paper's Figs. 5–6),
//! the best walk's joint trajectories (Fig. 11), the X–Y torso paths of its evaluation trials
//! (Fig. 9), as PNG and SVG, a 3D replay of its first trial (`replay.html`), and `report.md` with
//! Tables 5, 6 and 11 in the paper's layout; plus the charts and tables the reproduction and
//! `evaluate --out` share.

use crate::stats::{TrialStats, draw_columns, trials_csv};
use crate::walks::load_robot;
use crate::write_atomic;
use anyhow::{Context, Result, bail};
use gait::{Gait, GaitFile, WALK_JOINTS};
use report::{Chart, Series, SeriesStyle, markdown_table};
use serde::{Deserialize, Serialize};
use sim::{Evaluator, RunResult, Trajectory};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which run to report on, and how its best walk is evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportConfig {
    /// A directory written by an optimization.
    pub dir: PathBuf,
    /// Evaluation trials of the best walk (and of the selection stage's pick).
    pub trials: usize,
    /// Seed of the trials' noise.
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
}

/// What a report wrote and measured.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// "ALGO MODEL on robot".
    pub label: String,
    /// The files written (charts as PNG and SVG, report.md, evaluation files).
    pub files: Vec<PathBuf>,
    /// The run's best fitness (eq. 9, the last history row).
    pub best_fitness: f64,
    /// The best walk's trial statistics.
    pub stats: TrialStats,
    /// The selection stage's pick's, on the same trials (a run with `--select`).
    pub selected: Option<TrialStats>,
}

/// One row of history.csv: evaluations so far and the best fitness so far.
pub fn read_history(dir: &Path) -> Result<Vec<(usize, f64)>> {
    let path = dir.join("history.csv");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{} (is this a `tfswalk optimize` directory?)",
            path.display()
        )
    })?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let mut f = line.split(',');
        let parse = |v: Option<&str>| v.and_then(|v| v.parse::<f64>().ok());
        let (_, evals, best) = (f.next(), parse(f.next()), parse(f.next()));
        match (evals, best) {
            (Some(e), Some(b)) => rows.push((e as usize, b)),
            _ => bail!("{} line {}: malformed row", path.display(), i + 1),
        }
    }
    Ok(rows)
}

/// The evaluation at which the final best fitness was first reached (Table 5's "evaluations").
pub fn evaluations_to_best(history: &[(usize, f64)]) -> usize {
    let best = history.last().map_or(f64::NAN, |h| h.1);
    history.iter().find(|h| h.1 >= best).map_or(0, |h| h.0)
}

/// Best fitness against evaluations, one line per run.
pub fn convergence_chart(title: &str, runs: &[(String, Vec<(usize, f64)>)]) -> Chart {
    Chart {
        title: title.into(),
        x_label: "evaluations".into(),
        y_label: "best fitness D (eq. 9, m)".into(),
        series: runs
            .iter()
            .map(|(label, h)| Series {
                label: label.clone(),
                points: h.iter().map(|&(e, f)| (e as f64, f)).collect(),
                style: SeriesStyle::Line,
            })
            .collect(),
        equal_axes: false,
    }
}

/// The left side's commanded joint angles over two periods of steady walking (after the ramp).
pub fn joints_chart(title: &str, gait: &Gait) -> Chart {
    let t0 = 2.0 * gait.period();
    let n = 400;
    let samples: Vec<(f64, [f64; gait::NUM_GAIT_JOINTS])> = (0..=n)
        .map(|i| {
            let t = 2.0 * gait.period() * i as f64 / n as f64;
            (t, gait.targets(t0 + t))
        })
        .collect();
    Chart {
        title: title.into(),
        x_label: "time in the cycle (s)".into(),
        y_label: "joint angle (rad)".into(),
        series: WALK_JOINTS
            .iter()
            .enumerate()
            .filter(|(_, j)| j.name().starts_with("left_"))
            .map(|(k, j)| Series {
                label: j.name().into(),
                points: samples.iter().map(|(t, q)| (*t, q[k])).collect(),
                style: SeriesStyle::Line,
            })
            .collect(),
        equal_axes: false,
    }
}

/// The torso's X–Y path in each trial, relative to where walking started.
pub fn xy_chart(title: &str, trials: &[(RunResult, Trajectory)], settle_s: f64) -> Chart {
    Chart {
        title: title.into(),
        x_label: "x, forward (m)".into(),
        y_label: "y, left (m)".into(),
        series: trials
            .iter()
            .map(|(_, tr)| {
                let start =
                    tr.t.iter()
                        .position(|&t| t >= settle_s)
                        .map_or([0.0, 0.0], |i| [tr.torso[i][0], tr.torso[i][1]]);
                Series {
                    label: String::new(),
                    points: tr
                        .t
                        .iter()
                        .zip(&tr.torso)
                        .filter(|(t, _)| **t >= settle_s)
                        .map(|(_, p)| (p[0] - start[0], p[1] - start[1]))
                        .collect(),
                    style: SeriesStyle::Line,
                }
            })
            .collect(),
        equal_axes: true,
    }
}

/// Table 11's row of a walk.
pub fn table11_row(name: &str, s: &TrialStats) -> Vec<String> {
    vec![
        name.into(),
        format!("{:.2}", s.x_mean),
        format!("{:.2}", s.x_sd),
        format!("{:.2}", s.y_abs_mean),
        format!("{:.2}", s.y_abs_sd),
        format!("{:.2}", s.time_mean),
        format!("{:.2}", s.time_sd),
        format!("{}/{}", s.falls, s.trials),
    ]
}

/// Table 11's header.
pub const TABLE11: [&str; 8] = [
    "walk",
    "X mean (m)",
    "X sd",
    "|Y| mean (m)",
    "|Y| sd",
    "time mean (s)",
    "time sd",
    "falls",
];

/// Table 6's layout: one column per walk, one row per parameter.
pub fn table6(walks: &[(String, GaitFile)]) -> String {
    let mut header = vec![""];
    header.extend(walks.iter().map(|(n, _)| n.as_str()));
    let rows = gait::model::ALL_PARAMS
        .iter()
        .filter(|p| walks.iter().any(|(_, g)| g.model.has(**p)))
        .map(|p| {
            let mut r = vec![p.name().to_string()];
            for (_, g) in walks {
                r.push(if g.model.has(*p) {
                    format!("{:.3}", g.params.get(*p))
                } else {
                    "–".into()
                });
            }
            r
        })
        .collect::<Vec<_>>();
    markdown_table(&header, &rows)
}

/// Writes the report of the run in `config.dir`: the charts, `evaluation.json`,
/// `evaluation_trials.csv` and `report.md`.
pub fn write_report(config: &ReportConfig) -> Result<RunReport> {
    let dir = &config.dir;
    crate::limits::trials("--trials", config.trials)?;
    crate::limits::threads("--threads", config.threads)?;
    // A run's config (older run directories: their config.json's own keys) and protocol.
    let (run_config, raw, exp) = crate::run::read_run(dir)?;
    let (robot_arg, algo, model) = match &run_config {
        Some(c) => (
            c.robot.clone(),
            c.optimizer.algo().name().to_string(),
            c.walk.model.name().to_string(),
        ),
        None => (
            raw["robot"]
                .as_str()
                .with_context(|| format!("{}/config.json: field 'robot' missing", dir.display()))?
                .to_string(),
            raw["algo"].as_str().unwrap_or("?").to_string(),
            raw["model"].as_str().unwrap_or("?").to_string(),
        ),
    };
    let robot = Arc::new(load_robot(&robot_arg)?);
    let label = format!(
        "{} {} on {}",
        algo.to_uppercase(),
        model.to_uppercase(),
        robot.name()
    );
    let history = read_history(dir)?;
    let best = GaitFile::load(&dir.join("best_gait.json"))
        .with_context(|| format!("{}/best_gait.json", dir.display()))?;
    let written = [
        convergence_chart(
            &format!("Convergence: {label}"),
            &[(label.clone(), history.clone())],
        )
        .write(&dir.join("convergence"))?,
        joints_chart(
            &format!("Joint trajectories of the best walk ({label})"),
            &best.gait(),
        )
        .write(&dir.join("joints"))?,
    ];
    let ev = Evaluator::new(robot.clone(), exp.clone(), config.threads);
    let trials = ev.trials(&best.gait(), config.trials, config.seed, 0);
    let runs: Vec<RunResult> = trials.iter().map(|t| t.0).collect();
    let stats = TrialStats::of(&runs);
    let xy = xy_chart(
        &format!(
            "Torso X–Y paths, {} trials of 20 s ({label})",
            config.trials
        ),
        &trials,
        exp.settle_s,
    )
    .write(&dir.join("xy"))?;
    write_atomic(
        &dir.join("evaluation.json"),
        &serde_json::to_string_pretty(&stats)?,
    )?;
    write_atomic(
        &dir.join("evaluation_trials.csv"),
        &trials_csv(&runs, &draw_columns(&ev, config.seed, config.trials)),
    )?;
    let best_fitness = history.last().map_or(f64::NAN, |h| h.1);
    // With a selection stage (`optimize --select`), its pick beside the best walk, same trials.
    let mut table6_rows = vec![(label.clone(), best.clone())];
    let mut table11_rows = vec![table11_row(&label, &stats)];
    let selected_path = dir.join("selected_gait.json");
    let mut selected_stats = None;
    if selected_path.exists() {
        let selected = GaitFile::load(&selected_path)
            .with_context(|| format!("{}", selected_path.display()))?;
        let runs: Vec<RunResult> = ev
            .trials(&selected.gait(), config.trials, config.seed, 0)
            .into_iter()
            .map(|t| t.0)
            .collect();
        let name = format!("selected ({label})");
        let stats = TrialStats::of(&runs);
        table11_rows.push(table11_row(&name, &stats));
        table6_rows.push((name, selected));
        selected_stats = Some(stats);
    }
    // Trial 0 of the evaluation above, filmed: the best walk (and the selection's pick beside it).
    let lanes: Vec<(String, Gait)> = table6_rows
        .iter()
        .map(|(name, file)| (name.clone(), file.gait()))
        .collect();
    let replay = crate::replay::film(
        robot.clone(),
        exp.clone(),
        &lanes,
        config.seed,
        0,
        30.0,
        None,
    )?;
    let replay_path = dir.join("replay.html");
    crate::replay::write_replay(&replay_path, &replay)?;
    let md = format!(
        "# Report: {label}\n\n\
         Run directory `{}`; command: `{}`.\n\n\
         ## Table 5 layout — best walk performance\n\n{}\n\
         ## Table 6 layout — best parameters\n\n{}\n\
         ## Table 11 layout — {} independent 20 s trials of the best walk (seed {}; with a \
         selection stage, its pick too)\n\n{}\n\
         ## Figures\n\n\
         ![convergence](convergence.png) ![joints](joints.png) ![xy](xy.png)\n\n\
         (also as SVG; trials in evaluation_trials.csv, statistics in evaluation.json)\n\n\
         [replay.html](replay.html): trial 0 of those trials in 3D — open it in a browser.\n",
        dir.display(),
        best.provenance
            .as_ref()
            .and_then(|p| p["command"].as_str())
            .unwrap_or("?"),
        markdown_table(
            &[
                "algorithm",
                "model",
                "D",
                "evaluations (to best)",
                "evaluations (total)"
            ],
            &[vec![
                algo.to_uppercase(),
                model.to_uppercase(),
                format!("{best_fitness:.2}"),
                evaluations_to_best(&history).to_string(),
                history.last().map_or(0, |h| h.0).to_string(),
            ]]
        ),
        table6(&table6_rows),
        config.trials,
        config.seed,
        markdown_table(&TABLE11, &table11_rows),
    );
    write_atomic(&dir.join("report.md"), &md)?;
    let mut files: Vec<PathBuf> = written.into_iter().flatten().chain(xy).collect();
    files.extend(["report.md", "evaluation.json", "evaluation_trials.csv"].map(|f| dir.join(f)));
    files.push(replay_path);
    Ok(RunReport {
        label,
        files,
        best_fitness,
        stats,
        selected: selected_stats,
    })
}
