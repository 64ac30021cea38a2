//! The paper's study on our models (`tfswalk reproduce`) — the six Robonova-I optimizations (GA and
//! PSO × SM, AM, CM; 1500 evaluations of 3 runs; Tables 1–3), the two Nao ones (PSO × SM, CM;
//! Tables 8–9), 50-trial evaluations of each best walk, and `reproduction.md` with our numbers
//! beside the paper's (Tables 5, 6, 10, 11) and a verdict on each qualitative claim. Restartable:
//! finished optimizations are reused, interrupted ones resumed.

use crate::config::OptimizeConfig;
use crate::report::{
    ReportConfig, TABLE11, convergence_chart, evaluations_to_best, read_history, table6,
    table11_row, write_report,
};
use crate::stats::TrialStats;
use crate::write_atomic;
use anyhow::{Context, Result};
use gait::{GaitFile, Model};
use optim::{Algo, Observer};
use report::markdown_table;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// How the study runs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReproduceConfig {
    /// A small version CI can afford: 40 evaluations of 1 run for the Robonova-I (one PSO
    /// generation of 200 for the Nao), 5 evaluation trials per walk.
    pub quick: bool,
    /// Output directory (default runs/reproduce, or runs/reproduce-quick when quick).
    pub out: Option<PathBuf>,
    /// Also write the Markdown report here (default: docs/reproduction.md for the full study;
    /// none when quick).
    pub doc: Option<PathBuf>,
    /// Seed of every optimization and evaluation.
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// Seeds per cell: each optimization (and its evaluation) runs with seeds `seed`,
    /// `seed + 1`, …; tables and claims then use the medians, with the spread beside them.
    /// 0 or 1: one seed, the run directories named as before.
    pub seeds: usize,
    /// Only these robots' rows (`robonova`, `nao`); empty: all of them.
    pub robots: Vec<String>,
    /// The PSO rows' swarm size instead of their table's (Table 2: 20; Table 8: 200, a figure the
    /// paper's extraction flags as uncertain — SimSpark's own run of the pipeline used 20).
    pub pso_particles: Option<usize>,
}

/// What the study wrote.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The run directory's reproduction.md.
    pub report: PathBuf,
    /// The document written beside it, with the folder of its figures.
    pub doc: Option<(PathBuf, PathBuf)>,
}

/// Makes the observers that watch each optimization of the study (e.g. a progress display).
pub type ObserverFactory<'a> = dyn FnMut(&OptimizeConfig) -> Vec<Box<dyn Observer>> + 'a;

/// One optimization of the study, with the paper's figures for it.
struct Study {
    robot: &'static str,
    algo: Algo,
    model: Model,
    /// Table 5: D and evaluations (Robonova-I only).
    paper_d: Option<(f64, usize)>,
    /// Table 11: x mean, |y| mean, falls of 50 (Nao only).
    paper_trials: Option<(f64, f64, usize)>,
    /// The paper's best parameters (Tables 6 and 10).
    paper_preset: &'static str,
}

const STUDIES: [Study; 8] = [
    Study {
        robot: "robonova",
        algo: Algo::Ga,
        model: Model::Sm,
        paper_d: Some((6.16, 1500)),
        paper_trials: None,
        paper_preset: "paper:robonova-sm-ga",
    },
    Study {
        robot: "robonova",
        algo: Algo::Ga,
        model: Model::Am,
        paper_d: Some((8.3, 1500)),
        paper_trials: None,
        paper_preset: "paper:robonova-am-ga",
    },
    Study {
        robot: "robonova",
        algo: Algo::Ga,
        model: Model::Cm,
        paper_d: Some((5.77, 1500)),
        paper_trials: None,
        paper_preset: "paper:robonova-cm-ga",
    },
    Study {
        robot: "robonova",
        algo: Algo::Pso,
        model: Model::Sm,
        paper_d: Some((5.58, 860)),
        paper_trials: None,
        paper_preset: "paper:robonova-sm-pso",
    },
    Study {
        robot: "robonova",
        algo: Algo::Pso,
        model: Model::Am,
        paper_d: Some((7.2, 1449)),
        paper_trials: None,
        paper_preset: "paper:robonova-am-pso",
    },
    Study {
        robot: "robonova",
        algo: Algo::Pso,
        model: Model::Cm,
        paper_d: Some((7.99, 1493)),
        paper_trials: None,
        paper_preset: "paper:robonova-cm-pso",
    },
    Study {
        robot: "nao",
        algo: Algo::Pso,
        model: Model::Sm,
        paper_d: None,
        paper_trials: Some((11.86, 3.77, 1)),
        paper_preset: "paper:nao-sm-pso",
    },
    Study {
        robot: "nao",
        algo: Algo::Pso,
        model: Model::Cm,
        paper_d: None,
        paper_trials: Some((13.08, 2.18, 1)),
        paper_preset: "paper:nao-cm-pso",
    },
];

/// One cell of the study over its seeds: the outcome of the seed with the median D (its walk and
/// convergence stand for the cell), and every seed's outcome.
struct Cell {
    median: Outcome,
    seeds: Vec<Outcome>,
}

/// The median of some numbers (the lower middle one of an even count, so it is one of them).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[(v.len() - 1) / 2]
}

impl Cell {
    fn of(seeds: Vec<Outcome>) -> Cell {
        let d = median(seeds.iter().map(|o| o.best_d).collect());
        let pick = seeds.iter().position(|o| o.best_d == d).unwrap_or(0);
        let m = &seeds[pick];
        let stat = |f: fn(&TrialStats) -> f64| median(seeds.iter().map(|o| f(&o.stats)).collect());
        let median = Outcome {
            best_d: d,
            evals_to_best: median(seeds.iter().map(|o| o.evals_to_best as f64).collect()) as usize,
            evals: m.evals,
            stats: TrialStats {
                x_mean: stat(|s| s.x_mean),
                x_sd: stat(|s| s.x_sd),
                y_abs_mean: stat(|s| s.y_abs_mean),
                y_abs_sd: stat(|s| s.y_abs_sd),
                time_mean: stat(|s| s.time_mean),
                time_sd: stat(|s| s.time_sd),
                falls: stat(|s| s.falls as f64) as usize,
                fitness_mean: stat(|s| s.fitness_mean),
                ..m.stats.clone()
            },
            best: m.best.clone(),
            history: m.history.clone(),
        };
        Cell { median, seeds }
    }

    /// "median [min–max]" of a figure over the seeds (just the number for one seed).
    fn spread(&self, f: impl Fn(&Outcome) -> f64, digits: usize) -> String {
        let v: Vec<f64> = self.seeds.iter().map(&f).collect();
        let m = f(&self.median);
        if v.len() < 2 {
            return format!("{m:.digits$}");
        }
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        format!("{m:.digits$} [{lo:.digits$}–{hi:.digits$}]")
    }
}

/// What one study produced.
struct Outcome {
    best_d: f64,
    evals_to_best: usize,
    evals: usize,
    stats: TrialStats,
    best: GaitFile,
    history: Vec<(usize, f64)>,
}

#[allow(clippy::too_many_arguments)]
fn run_study(
    s: &Study,
    a: &ReproduceConfig,
    seed: u64,
    observers: &mut ObserverFactory<'_>,
    dir: &Path,
    evals: usize,
    runs: usize,
    trials: usize,
) -> Result<Outcome> {
    let mut name = format!("{}-{}-{}", s.robot, s.model.name(), s.algo.name());
    if a.seeds > 1 {
        name += &format!("-s{seed}");
    }
    let run_dir = dir.join(name);
    let summary = run_dir.join("summary.json");
    let done = std::fs::read_to_string(&summary)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| {
            v["evaluations"].as_u64().unwrap_or(0) as usize >= evals && v["interrupted"] == false
        });
    if done {
        eprintln!("reproduce: {} already done, reusing it", run_dir.display());
    } else {
        let robot = crate::walks::load_robot(s.robot)?;
        let config = OptimizeConfig {
            robot: s.robot.into(),
            // The knee the paper's presets play (the reading that walks in SimSpark).
            walk: gait::WalkTemplate {
                knee: gait::PAPER_PRESET_KNEE,
                ..gait::WalkTemplate::paper(s.model)
            },
            optimizer: match (crate::run::optimizer_for(s.algo, &robot), a.pso_particles) {
                (optim::OptimizerConfig::Pso(p), Some(n)) => {
                    optim::OptimizerConfig::Pso(optim::PsoConfig { particles: n, ..p })
                }
                (o, _) => o,
            },
            evals,
            runs,
            seed,
            threads: a.threads,
            out: Some(run_dir.clone()),
            report_trials: trials,
            ..Default::default()
        };
        let resume = run_dir.join("checkpoint.json").exists();
        eprintln!(
            "reproduce: {} {} {} ({evals} evaluations of {runs} runs){}",
            s.robot,
            s.algo.name(),
            s.model.name(),
            if resume { ", resuming" } else { "" }
        );
        let stop = AtomicBool::new(false);
        let mut watching = observers(&config);
        let mut refs: Vec<&mut dyn Observer> = watching
            .iter_mut()
            .map(|o| &mut **o as &mut dyn Observer)
            .collect();
        crate::optimize(&config, resume, &stop, &mut refs)?;
    }
    // The best walk's evaluation (evaluation.json) comes with the run's report; make it if missing.
    let eval_path = run_dir.join("evaluation.json");
    if !done || !eval_path.exists() {
        write_report(&ReportConfig {
            dir: run_dir.clone(),
            trials,
            seed,
            threads: a.threads,
        })?;
    }
    let stats: TrialStats = serde_json::from_str(&std::fs::read_to_string(&eval_path)?)
        .with_context(|| format!("{}", eval_path.display()))?;
    let history = read_history(&run_dir)?;
    let best = GaitFile::load(&run_dir.join("best_gait.json"))
        .with_context(|| format!("{}/best_gait.json", run_dir.display()))?;
    Ok(Outcome {
        best_d: history.last().map_or(f64::NAN, |h| h.1),
        evals_to_best: evaluations_to_best(&history),
        evals: history.last().map_or(0, |h| h.0),
        stats,
        best,
        history,
    })
}

fn verdict(holds: bool) -> &'static str {
    if holds {
        "**holds**"
    } else {
        "**does not hold**"
    }
}

/// Runs the study (restartable: finished optimizations are reused, interrupted ones resumed).
pub fn reproduce(a: &ReproduceConfig, observers: &mut ObserverFactory<'_>) -> Result<Reproduction> {
    let (evals, runs, trials, nao_evals) = if a.quick {
        (40, 1, 5, 200)
    } else {
        (1500, 3, 50, 1500)
    };
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(if a.quick {
            "runs/reproduce-quick"
        } else {
            "runs/reproduce"
        })
    });
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    if let Some(n) = a.pso_particles {
        anyhow::ensure!(
            (2..=10_000).contains(&n),
            "--pso-particles = {n}: must be a swarm of 2 to 10000 particles"
        );
    }
    anyhow::ensure!(
        a.seeds <= 100,
        "--seeds = {}: must be a number of seeds in [1, 100]",
        a.seeds
    );
    for r in &a.robots {
        anyhow::ensure!(
            STUDIES.iter().any(|s| s.robot == r),
            "--robot {r}: the study has robonova and nao rows"
        );
    }
    let studies: Vec<&Study> = STUDIES
        .iter()
        .filter(|s| a.robots.is_empty() || a.robots.iter().any(|r| r == s.robot))
        .collect();
    let n = a.seeds.max(1);
    let mut out = Vec::new();
    for s in &studies {
        let e = if s.robot == "nao" { nao_evals } else { evals };
        let mut cell = Vec::new();
        for k in 0..n as u64 {
            cell.push(run_study(
                s,
                a,
                a.seed + k,
                observers,
                &dir,
                e,
                runs,
                trials,
            )?);
        }
        out.push(Cell::of(cell));
    }
    // Convergence plots, one per robot and algorithm (the paper's Figs. 5 and 6).
    let mut figures = Vec::new();
    for (robot, algo) in [
        ("robonova", Algo::Ga),
        ("robonova", Algo::Pso),
        ("nao", Algo::Pso),
    ] {
        let lines: Vec<(String, Vec<(usize, f64)>)> = studies
            .iter()
            .zip(&out)
            .filter(|(s, _)| s.robot == robot && s.algo == algo)
            .map(|(s, o)| (s.model.name().to_uppercase(), o.median.history.clone()))
            .collect();
        if lines.is_empty() {
            continue;
        }
        let name = format!("convergence-{robot}-{}", algo.name());
        convergence_chart(
            &format!(
                "{} on {robot}: best fitness so far",
                algo.name().to_uppercase()
            ),
            &lines,
        )
        .write(&dir.join(&name))?;
        figures.push(name);
    }
    let md = markdown(
        a, &dir, evals, runs, trials, nao_evals, &studies, &out, &figures, &dir,
    )?;
    write_atomic(&dir.join("reproduction.md"), &md)?;
    let mut written = Reproduction {
        report: dir.join("reproduction.md"),
        doc: None,
    };
    let doc = a
        .doc
        .clone()
        .or_else(|| (!a.quick).then(|| PathBuf::from("docs/reproduction.md")));
    if let Some(doc) = doc {
        // The document gets its own copy of the figures, beside it, so its links work in the
        // repository (run directories are not committed).
        let fig_dir = doc.with_extension("");
        std::fs::create_dir_all(&fig_dir)
            .with_context(|| format!("cannot create {}", fig_dir.display()))?;
        for f in &figures {
            for ext in ["png", "svg"] {
                let name = format!("{f}.{ext}");
                std::fs::copy(dir.join(&name), fig_dir.join(&name))
                    .with_context(|| format!("cannot copy {name} to {}", fig_dir.display()))?;
            }
        }
        let rel = PathBuf::from(fig_dir.file_name().unwrap_or_default());
        let md = markdown(
            a, &dir, evals, runs, trials, nao_evals, &studies, &out, &figures, &rel,
        )?;
        write_atomic(&doc, &md)?;
        written.doc = Some((doc, fig_dir));
    }
    Ok(written)
}

#[allow(clippy::too_many_arguments)]
fn markdown(
    a: &ReproduceConfig,
    dir: &Path,
    evals: usize,
    runs: usize,
    trials: usize,
    nao_evals: usize,
    studies: &[&Study],
    out: &[Cell],
    figures: &[String],
    fig_dir: &Path,
) -> Result<String> {
    let n = a.seeds.max(1);
    let mut md = format!(
        "# Reproduction of Máximo, Colombini & Ribeiro (2017) on tfswalk's models\n\n\
         Command: `tfswalk reproduce{}{}{}{}` (seed {}{}, commit {}). Robonova-I: {evals} evaluations of {runs} \
         run(s) per optimization; Nao: {nao_evals} evaluations; every best walk then evaluated over \
         {trials} independent noisy 20 s trials (the Table 11 protocol); the walks play the smooth \
         knee, as the paper's presets do (docs/models.md). Output: `{}`.\n\n",
        if a.quick { " --quick" } else { "" },
        a.out
            .as_ref()
            .map(|o| format!(" --out {}", o.display()))
            .unwrap_or_default(),
        if n > 1 {
            format!(" --seeds {n}")
        } else {
            String::new()
        },
        a.robots
            .iter()
            .map(|r| format!(" --robot {r}"))
            .collect::<String>()
            + &a.pso_particles
                .map(|n| format!(" --pso-particles {n}"))
                .unwrap_or_default(),
        a.seed,
        if n > 1 {
            format!(
                " to {}: each cell's figures are the median over the {n} seeds, [min–max] beside \
                 it; its walk and convergence curve are those of the seed with the median D",
                a.seed + n as u64 - 1
            )
        } else {
            String::new()
        },
        crate::commit(),
        dir.display()
    );
    let cells = || studies.iter().copied().zip(out);
    let rows: Vec<Vec<String>> = cells()
        .filter_map(|(s, o)| {
            let (pd, pe) = s.paper_d?;
            Some(vec![
                s.algo.name().to_uppercase(),
                s.model.name().to_uppercase(),
                o.spread(|x| x.best_d, 2),
                format!(
                    "{}/{}",
                    o.spread(|x| x.evals_to_best as f64, 0),
                    o.median.evals
                ),
                format!("{pd}"),
                format!("{pe}"),
            ])
        })
        .collect();
    if !rows.is_empty() {
        md += "## Table 5 — best walk performance D (Robonova-I)\n\n";
        md += &markdown_table(
            &[
                "algorithm",
                "model",
                "D (ours)",
                "evaluations to best / total (ours)",
                "D (paper)",
                "evaluations (paper)",
            ],
            &rows,
        );
    }
    let ours: Vec<(String, GaitFile)> = cells()
        .filter(|(s, _)| s.robot == "robonova")
        .map(|(s, o)| {
            (
                format!(
                    "{}+{}",
                    s.model.name().to_uppercase(),
                    s.algo.name().to_uppercase()
                ),
                o.median.best.clone(),
            )
        })
        .collect();
    if !ours.is_empty() {
        md += "\n## Table 6 — best parameters, Robonova-I (ours, then the paper's)\n\n";
        md += &table6(&ours);
        let paper: Vec<(String, GaitFile)> = cells()
            .filter(|(s, _)| s.robot == "robonova")
            .filter_map(|(s, _)| {
                Some((
                    format!(
                        "paper {}+{}",
                        s.model.name().to_uppercase(),
                        s.algo.name().to_uppercase()
                    ),
                    gait::preset(s.paper_preset)?,
                ))
            })
            .collect();
        md += "\n";
        md += &table6(&paper);
    }
    let nao: Vec<(String, GaitFile)> = cells()
        .filter(|(s, _)| s.robot == "nao")
        .flat_map(|(s, o)| {
            let m = s.model.name().to_uppercase();
            [(format!("{m} (ours)"), o.median.best.clone())]
                .into_iter()
                .chain(gait::preset(s.paper_preset).map(|p| (format!("{m} (paper)"), p)))
        })
        .collect();
    if !nao.is_empty() {
        md += "\n## Table 10 — best parameters, Nao (ours, then the paper's)\n\n";
        md += &table6(&nao);
    }
    md += &format!("\n## Table 11 — {trials} trials of 20 s of each best walk\n\n");
    let mut rows = Vec::new();
    for (s, o) in cells() {
        let name = format!(
            "{} {}+{}",
            s.robot,
            s.model.name().to_uppercase(),
            s.algo.name().to_uppercase()
        );
        if o.seeds.len() > 1 {
            for (k, seed) in o.seeds.iter().enumerate() {
                rows.push(table11_row(
                    &format!("{name} (ours, seed {})", a.seed + k as u64),
                    &seed.stats,
                ));
            }
            rows.push(vec![
                format!("**{name} (ours, median of {})**", o.seeds.len()),
                o.spread(|x| x.stats.x_mean, 2),
                String::new(),
                o.spread(|x| x.stats.y_abs_mean, 2),
                String::new(),
                o.spread(|x| x.stats.time_mean, 2),
                String::new(),
                format!(
                    "{}/{}",
                    o.spread(|x| x.stats.falls as f64, 0),
                    o.median.stats.trials
                ),
            ]);
        } else {
            rows.push(table11_row(&format!("{name} (ours)"), &o.median.stats));
        }
        if let Some((x, y, falls)) = s.paper_trials {
            rows.push(vec![
                format!("{} {} (paper)", s.robot, s.model.name().to_uppercase()),
                format!("{x}"),
                String::new(),
                format!("{y}"),
                String::new(),
                String::new(),
                String::new(),
                format!("{falls}/50"),
            ]);
        }
    }
    md += &markdown_table(&TABLE11, &rows);
    // The qualitative claims, on the medians.
    let d = |robot: &str, algo: Algo, model: Model| {
        cells()
            .find(|(s, _)| s.robot == robot && s.algo == algo && s.model == model)
            .map(|(_, o)| o)
    };
    md += "\n## The paper's qualitative claims, checked here\n\n";
    let robonova = |algo, model| d("robonova", algo, model);
    let have_robonova = [Algo::Ga, Algo::Pso].iter().all(|&al| {
        [Model::Sm, Model::Am, Model::Cm]
            .iter()
            .all(|&m| robonova(al, m).is_some())
    });
    if have_robonova {
        let cell = |al, m| robonova(al, m).expect("checked above");
        // D of model `better` against `worse` on the Robonova-I, for GA and PSO.
        let pair = |better: Model, worse: Model| {
            [Algo::Ga, Algo::Pso].map(|al| (cell(al, better), cell(al, worse)))
        };
        let line = |claim: &str, p: [(&Cell, &Cell); 2], holds: bool, remark: &str| {
            let dd = |c: &Cell| c.spread(|x| x.best_d, 2);
            format!(
                "- {claim}: GA {} vs {}, PSO {} vs {} — {}{remark}.\n",
                dd(p[0].0),
                dd(p[0].1),
                dd(p[1].0),
                dd(p[1].1),
                verdict(holds)
            )
        };
        let arm = pair(Model::Am, Model::Sm);
        md += &line(
            "*Arm swing improves the walk* (D of AM > SM, Robonova-I)",
            arm,
            arm.iter()
                .all(|(am, sm)| am.median.best_d > sm.median.best_d),
            "",
        );
        let sway = pair(Model::Cm, Model::Am);
        md += &line(
            "*Coronal sway improves it further* (D of CM > AM)",
            sway,
            sway.iter()
                .any(|(cm, am)| cm.median.best_d > am.median.best_d),
            " (the paper itself saw it only with PSO)",
        );
        let conv = [Algo::Ga, Algo::Pso]
            .map(|al| [Model::Sm, Model::Am, Model::Cm].map(|m| cell(al, m).median.evals_to_best));
        md += &format!(
            "- *More parameters converge slower* (evaluations to the best, SM ≤ AM ≤ CM): GA {:?}, PSO {:?} — {}.\n",
            conv[0],
            conv[1],
            verdict(conv.iter().all(|c| c[0] <= c[1] && c[1] <= c[2]))
        );
    }
    if let (Some(cm), Some(sm)) = (
        d("nao", Algo::Pso, Model::Cm),
        d("nao", Algo::Pso, Model::Sm),
    ) {
        let y = |c: &Cell| c.spread(|x| x.stats.y_abs_mean, 2);
        md += &format!(
            "- *CM deviates sideways less than SM* (Nao, mean |y| over the trials; the paper: −40%): CM {} m vs SM {} m — {}.\n",
            y(cm),
            y(sm),
            verdict(cm.median.stats.y_abs_mean < sm.median.stats.y_abs_mean)
        );
    }
    md += "\nEach verdict is read off the numbers above (the medians, when there are several seeds) \
           and nothing else; a walk that barely moves (x well under a metre) deviates little \
           sideways for that reason alone.\n";
    md += "\n## Figures\n\n";
    for f in figures {
        md += &format!("![{f}]({}/{f}.png)\n", fig_dir.display());
    }
    Ok(md)
}
