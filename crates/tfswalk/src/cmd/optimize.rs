//! `tfswalk optimize`: the walk optimization (the README's main job).
//!
//! DIR receives `config.json` (the exact configuration), `checkpoint.json` (after every
//! generation, written atomically), `history.csv` (best-so-far per generation), `best_gait.json`
//! (the best walk, with its provenance), `summary.json` and, at the end, the report of
//! `tfswalk report` (plots, `report.md`, `evaluation.json`). `--resume` continues a run in DIR
//! bit-identically; Ctrl-C stops after the generation in flight with the checkpoint written.

use super::objective::Objective;
use super::robot::load_robot;
use super::selection::{Stage, select};
use super::util::{param_columns, param_values, write_atomic};
use anyhow::{Context, Result, bail};
use clap::Args;
use gait::{GaitFile, Model, Params};
use indicatif::{ProgressBar, ProgressStyle};
use optim::runner::CheckpointObserver;
use optim::{
    Algo, AnyOptimizer, Bounds, Checkpoint, Ga, GaConfig, Observer, Optimizer, Pso, PsoConfig,
    RunState, Runner, StopReason,
};
use serde_json::json;
use sim::ExperimentConfig;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// `tfswalk optimize` flags.
#[derive(Args, Clone)]
pub struct OptimizeArgs {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// Walking model: sm, am or cm (the paper's), or xm (CM plus seven extra Fourier terms; this
    /// project's, not the paper's: see docs/models.md).
    #[arg(long, default_value = "am")]
    pub model: Model,
    /// Optimizer: pso (paper Table 2; Table 8 on table9 robots), ga (Table 3) or cmaes.
    #[arg(long, default_value = "pso")]
    pub algo: Algo,
    /// Evaluation budget (whole generations; the paper used 1500).
    #[arg(long, default_value_t = 1500)]
    pub evals: usize,
    /// Runs averaged per evaluation (each with its own noise).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Seed of the optimizer and of every noise stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output directory (default runs/<robot>-<model>-<algo>-s<seed>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run saved in the output directory.
    #[arg(long)]
    pub resume: bool,
    /// Print a final JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
    /// Start from this walk (a gait file or preset of the same model) instead of a random point:
    /// the CMA-ES mean starts there with step size --sigma0. Only with --algo cmaes.
    #[arg(long)]
    pub init: Option<String>,
    /// Knee equation: paper (eq. 2 as printed, the reference) or smooth (a half-sine that starts
    /// and ends at Ok; see the gait crate).
    #[arg(long, default_value = "paper")]
    pub knee: gait::KneeVariant,
    /// Heading hold (closed loop, this project's; the paper's walk is open-loop): steer the walks
    /// back to the heading they started with, changing the two legs' hip pitch swing by ∓gain ×
    /// the heading error (rad, filtered over one period; at most ±50 %; positive: a turn to the
    /// left lengthens the right leg's swing, which turns the Nao back). The walks written carry it
    /// as "heading_hold". Unset: open-loop, as the paper.
    #[arg(long, value_name = "GAIN")]
    pub heading_gain: Option<f64>,
    /// Start-up ramp of every walk evaluated: the steps (half-periods) over which the amplitudes
    /// rise from 0 after settling. The paper's is 3; a longer one (this project's option) eases a
    /// fast walk's first steps from standing. The walks written carry it as "startup".
    #[arg(long, value_name = "STEPS", default_value_t = gait::PAPER_RAMP_STEPS)]
    pub ramp_steps: f64,
    #[command(flatten)]
    pub protocol: super::protocol::ProtocolArgs,
    /// Evaluation trials of the best walk for the report written at the end (plots, report.md;
    /// see `tfswalk report`); 0 = no report.
    #[arg(long, default_value_t = 50)]
    pub report_trials: usize,
    /// CMA-ES initial step size, as a fraction of each parameter's range.
    #[arg(long, default_value_t = 0.3)]
    pub sigma0: f64,
    /// Selection stage, an addition beside the paper's protocol (0 = off): after the budget,
    /// re-evaluate the last N distinct best-so-far walks (and, with cmaes, the final mean) over
    /// --select-trials trials each, all with the same noise draws, and write the one with the
    /// fewest falls, then the highest mean fitness, to selected_gait.json (the table of all of
    /// them to selection.csv). A 3-run evaluation can be fooled by lucky draws; this cannot as
    /// easily.
    #[arg(long, default_value_t = 0)]
    pub select: usize,
    /// Trials per candidate of the selection stage (--select).
    #[arg(long, default_value_t = 20)]
    pub select_trials: usize,
    /// Transfer-aware fitness, an addition beside the paper's (off when absent): every
    /// evaluation also runs the walk with its amplitudes × S under domain randomization — the
    /// form the paper carried to the real Robonova-I (S = 0.6) — and the fitness is the mean of
    /// both halves' eq. 9 (--runs runs each); the selection stage counts both halves' falls.
    #[arg(long)]
    pub transfer_scale: Option<f64>,
    /// The transfer leg's own protocol file (same format as --protocol; needs
    /// --transfer-scale): e.g. narrower randomization ranges that hold the draws a walk fails on
    /// (evaluate --randomize --out lists each trial's draw). Randomization is on in it (its
    /// [randomization] ranges, else the defaults), --runs and --no-push apply. Default: the run's
    /// protocol with randomization on.
    #[arg(long, value_name = "FILE")]
    pub transfer_protocol: Option<PathBuf>,
}

/// The configuration stored with a run (compared on resume).
/// `transfer` is the transfer leg's protocol when a --transfer-protocol file gave it.
fn config_json(
    a: &OptimizeArgs,
    robot: &sim::Robot,
    exp: &ExperimentConfig,
    transfer: Option<&ExperimentConfig>,
) -> serde_json::Value {
    let mut config = json!({
        "robot": a.robot,
        "robot_name": robot.name(),
        "model": a.model.name(),
        "algo": a.algo.name(),
        "evals": a.evals,
        "runs": a.runs,
        "seed": a.seed,
        "init": a.init,
        "knee": a.knee.name(),
        "sigma0": a.sigma0,
        "search_space": robot.space,
        "experiment": exp,
    });
    // Only when set, so the checkpoints of runs without it still resume.
    if let Some(t) = a.transfer_scale {
        config["transfer_scale"] = json!(t);
    }
    if let Some(t) = transfer {
        config["transfer_experiment"] = json!(t);
    }
    if let Some(k) = a.heading_gain {
        config["heading_gain"] = json!(k);
    }
    if a.ramp_steps != gait::PAPER_RAMP_STEPS {
        config["ramp_steps"] = json!(a.ramp_steps);
    }
    config
}

fn fresh_optimizer(algo: Algo, bounds: Bounds, seed: u64, table9: bool) -> AnyOptimizer {
    match algo {
        Algo::Pso => AnyOptimizer::Pso(Pso::new(
            if table9 {
                PsoConfig::table8()
            } else {
                PsoConfig::table2()
            },
            bounds,
            seed,
        )),
        Algo::Ga => AnyOptimizer::Ga(Ga::new(GaConfig::table3(), bounds, seed)),
        Algo::Cmaes => AnyOptimizer::new(Algo::Cmaes, bounds, seed),
    }
}

/// Writes history.csv and best_gait.json after every generation.
struct Outputs {
    dir: PathBuf,
    model: Model,
    knee: gait::KneeVariant,
    heading: Option<gait::HeadingHold>,
    ramp_steps: f64,
    provenance: serde_json::Value,
    space: String,
}

impl Outputs {
    /// The selection stage's pick as a gait file: its command names the stage's flags.
    fn selected_gait(&self, x: &[f64], candidates: usize, trials: usize) -> GaitFile {
        let mut g = self.best_gait(x);
        if let Some(serde_json::Value::Object(p)) = &mut g.provenance
            && let Some(serde_json::Value::String(cmd)) = p.get_mut("command")
        {
            *cmd += &format!(" --select {candidates} --select-trials {trials}");
        }
        g
    }

    fn best_gait(&self, best: &[f64]) -> GaitFile {
        let mut g = GaitFile::new(self.model, Params::from_vector(self.model, best));
        g.space = gait::SearchSpace::named(&self.space).map(|s| s.name);
        g.knee = self.knee;
        g.heading = self.heading;
        g.ramp_steps = self.ramp_steps;
        g.provenance = Some(self.provenance.clone());
        g
    }
}

impl Observer for Outputs {
    fn on_generation(
        &mut self,
        optimizer: &AnyOptimizer,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut csv =
            String::from("generation,evaluations,best_fitness,generation_best,generation_mean");
        csv += &param_columns(self.model);
        csv.push('\n');
        for h in &state.history {
            csv += &format!(
                "{},{},{},{},{}",
                h.generation, h.evaluations, h.best_fitness, h.generation_best, h.generation_mean
            );
            csv += &param_values(&h.best);
            csv.push('\n');
        }
        write_atomic(&self.dir.join("history.csv"), &csv)?;
        if let Some((best, _)) = optimizer.best() {
            self.best_gait(best)
                .save(&self.dir.join("best_gait.json"))?;
        }
        Ok(())
    }
}

/// Progress: a bar on a terminal, one log line per generation otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    budget: usize,
    started: Instant,
    start_evals: usize,
}

impl Observer for Progress {
    fn on_generation(
        &mut self,
        optimizer: &AnyOptimizer,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let best = optimizer.best().map_or(f64::NAN, |b| b.1);
        let secs = self.started.elapsed().as_secs_f64();
        let rate = (state.evaluations - self.start_evals) as f64 / secs.max(1e-9);
        match &self.bar {
            Some(bar) => {
                bar.set_position(state.evaluations.min(self.budget) as u64);
                bar.set_message(format!("best {best:.3}, {rate:.1} evals/s"));
            }
            None => eprintln!(
                "generation {:4}  evaluations {:5}/{}  best {best:.3}  {rate:.1} evals/s  eta {:.0} s",
                state.generations,
                state.evaluations,
                self.budget,
                (self.budget.saturating_sub(state.evaluations)) as f64 / rate.max(1e-9)
            ),
        }
        Ok(())
    }
}

/// The result of an optimization.
pub struct Outcome {
    /// Best fitness.
    pub best_fitness: f64,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Where the best walk is.
    pub best_gait_file: PathBuf,
    /// Wall seconds.
    pub seconds: f64,
    /// Interrupted by Ctrl-C.
    pub interrupted: bool,
    /// The selection stage's pick (with --select).
    pub selected_gait_file: Option<PathBuf>,
}

fn commit() -> String {
    option_env!("TFSWALK_COMMIT")
        .unwrap_or("unknown")
        .to_string()
}

/// Runs an optimization with `stop` as its interrupt flag.
pub fn optimize(a: &OptimizeArgs, stop: &AtomicBool) -> Result<Outcome> {
    anyhow::ensure!(a.evals > 0, "--evals must be at least 1");
    anyhow::ensure!(a.runs > 0, "--runs must be at least 1");
    anyhow::ensure!(
        a.transfer_scale.is_none_or(|t| t > 0.0 && t.is_finite()),
        "--transfer-scale must be a positive number (the paper's transfer used 0.6)"
    );
    anyhow::ensure!(
        a.transfer_protocol.is_none() || a.transfer_scale.is_some(),
        "--transfer-protocol is the transfer leg's protocol: it needs --transfer-scale"
    );
    anyhow::ensure!(
        a.heading_gain.is_none_or(f64::is_finite),
        "--heading-gain must be a number (stride change per radian of heading error)"
    );
    super::util::check_ramp_steps(a.ramp_steps)?;
    anyhow::ensure!(
        a.select == 0 || a.select_trials > 0,
        "--select-trials must be at least 1"
    );
    let robot = Arc::new(load_robot(&a.robot)?);
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "runs/{}-{}-{}-s{}",
            robot.name(),
            a.model.name(),
            a.algo.name(),
            a.seed
        ))
    });
    let ck_path = dir.join("checkpoint.json");
    let exp = ExperimentConfig {
        runs: a.runs,
        ..a.protocol.config()?
    };
    // The transfer leg's protocol file, loaded as --protocol is (Objective::transfer turns its
    // randomization on).
    let own_transfer = a
        .transfer_protocol
        .as_ref()
        .map(|path| {
            super::protocol::ProtocolArgs {
                protocol: Some(path.clone()),
                randomize: false,
                no_push: a.protocol.no_push,
            }
            .config()
        })
        .transpose()?;
    let transfer = a
        .transfer_scale
        .map(|s| (Objective::transfer(&exp, own_transfer), s));
    // Recorded only when a file gave it, so runs without one keep their config.json (and resume).
    let recorded = transfer
        .as_ref()
        .filter(|_| a.transfer_protocol.is_some())
        .map(|t| &t.0);
    let config = config_json(a, &robot, &exp, recorded);
    let (mut opt, mut state) = if a.resume {
        if !ck_path.exists() {
            bail!(
                "--resume: no checkpoint in {} (start a run there first)",
                dir.display()
            );
        }
        let ck = Checkpoint::load(&ck_path)?;
        let mut saved = ck.config.clone();
        let mut now = config.clone();
        // The budget may be extended on resume; everything else must match.
        saved["evals"] = json!(null);
        now["evals"] = json!(null);
        if saved != now {
            bail!(
                "--resume: the checkpoint in {} was made with a different configuration \
                 (robot, model, algo, runs, seed or protocol); see its config.json",
                dir.display()
            );
        }
        (ck.optimizer, ck.state)
    } else {
        if ck_path.exists() || dir.join("best_gait.json").exists() {
            bail!(
                "{} already holds a run: pass --resume to continue it, or choose another --out",
                dir.display()
            );
        }
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
        let (lo, hi) = robot.space.limits(a.model);
        let bounds = Bounds::new(lo, hi).context("search space")?;
        let mut opt = fresh_optimizer(a.algo, bounds, a.seed, robot.space.name == "table9");
        if let AnyOptimizer::Cmaes(c) = &mut opt {
            c.sigma_override(a.sigma0);
        }
        if let Some(init) = &a.init {
            let g = super::util::load_gait(init)?;
            anyhow::ensure!(
                a.model.contains(g.model),
                "--init {init}: a {} walk, but --model is {} (a walk of a smaller model can start a \
                 larger one: sm ⊂ am ⊂ cm ⊂ xm)",
                g.model.name(),
                a.model.name()
            );
            let x = g.params.to_vector(a.model);
            robot
                .space
                .validate(a.model, &x)
                .with_context(|| format!("--init {init}: outside the robot's search space"))?;
            match &mut opt {
                AnyOptimizer::Cmaes(c) => c.start_at(&x, a.sigma0),
                _ => bail!("--init is supported with --algo cmaes only"),
            }
        }
        (opt, RunState::default())
    };
    write_atomic(
        &dir.join("config.json"),
        &serde_json::to_string_pretty(&config)?,
    )?;
    let heading = a.heading_gain.map(|gain| gait::HeadingHold { gain });
    let objective = Objective {
        heading,
        ramp_steps: a.ramp_steps,
        ..Objective::new(&robot, &exp, a.threads, transfer, a.model, a.knee)
    };
    let provenance = json!({
        "command": format!(
            "tfswalk optimize --robot {} --model {} --algo {} --evals {} --runs {} --seed {}{}{}",
            a.robot, a.model.name(), a.algo.name(), a.evals, a.runs, a.seed,
            if a.knee == gait::KneeVariant::Paper { String::new() } else { format!(" --knee {}", a.knee.name()) }
                + &a.heading_gain.map(|k| format!(" --heading-gain {k}")).unwrap_or_default()
                + &if a.ramp_steps == gait::PAPER_RAMP_STEPS { String::new() } else { format!(" --ramp-steps {}", a.ramp_steps) }
                + &a.protocol.flags()
                + &a.transfer_scale.map(|t| format!(" --transfer-scale {t}")).unwrap_or_default()
                + &a.transfer_protocol.as_ref().map(|p| format!(" --transfer-protocol {}", p.display())).unwrap_or_default(),
            a.init.as_ref().map(|i| format!(" --init {i} --sigma0 {}", a.sigma0)).unwrap_or_default()
        ),
        "seed": a.seed,
        "commit": commit(),
    });
    let mut outputs = Outputs {
        dir: dir.clone(),
        model: a.model,
        knee: a.knee,
        heading,
        ramp_steps: a.ramp_steps,
        provenance,
        space: robot.space.name.clone(),
    };
    let mut checkpoint = CheckpointObserver {
        path: ck_path,
        config,
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(a.evals as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} evals  {msg}  eta {eta}",
            )
            .expect("a valid template"),
        );
        b.set_position(state.evaluations as u64);
        b
    });
    let mut progress = Progress {
        bar,
        budget: a.evals,
        started: Instant::now(),
        start_evals: state.evaluations,
    };
    let seed = a.seed;
    let started = Instant::now();
    let mut index = state.evaluations as u64;
    let reason = Runner { budget: a.evals }
        .run(
            &mut opt,
            &mut state,
            |batch| {
                let fitness = objective.fitness(batch, seed, index);
                index += batch.len() as u64;
                fitness
            },
            &mut [&mut checkpoint, &mut outputs, &mut progress],
            stop,
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(b) = &progress.bar {
        b.finish();
    }
    let (best, best_fitness) = opt
        .best()
        .map(|(x, f)| (x.to_vec(), f))
        .context("no evaluation was made")?;
    let best_gait_file = dir.join("best_gait.json");
    outputs.best_gait(&best).save(&best_gait_file)?;
    let interrupted = reason == StopReason::Interrupted;
    let selected_gait_file = if !interrupted && a.select > 0 {
        let stage = Stage {
            candidates: a.select,
            trials: a.select_trials,
            seed: a.seed,
            dir: dir.clone(),
        };
        Some(select(&stage, &objective, &opt, &state, |x| {
            outputs.selected_gait(x, a.select, a.select_trials)
        })?)
    } else {
        None
    };
    let seconds = started.elapsed().as_secs_f64();
    write_atomic(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&json!({
            "best_fitness": best_fitness,
            "evaluations": state.evaluations,
            "generations": state.generations,
            "best": best,
            "seconds_this_session": seconds,
            "interrupted": interrupted,
            "selected_gait_file": selected_gait_file,
        }))?,
    )?;
    if !interrupted && a.report_trials > 0 {
        super::report::run(super::report::ReportArgs {
            dir: dir.clone(),
            run: super::evaluate::TrialArgs {
                trials: a.report_trials,
                seed: a.seed,
                threads: a.threads,
            },
            quiet: a.json,
        })?;
    }
    Ok(Outcome {
        best_fitness,
        evaluations: state.evaluations,
        best_gait_file,
        seconds,
        interrupted,
        selected_gait_file,
    })
}

/// Runs `tfswalk optimize`.
pub fn run(a: OptimizeArgs) -> Result<()> {
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || {
            eprintln!("\ninterrupt: stopping after the generation in flight (checkpoint kept)");
            stop.store(true, Ordering::SeqCst);
        });
    }
    let o = optimize(&a, &stop)?;
    if a.json {
        let mut summary = json!({
            "best_fitness": o.best_fitness,
            "evaluations": o.evaluations,
            "best_gait_file": o.best_gait_file,
            "seconds": o.seconds,
            "interrupted": o.interrupted,
        });
        if let Some(f) = &o.selected_gait_file {
            summary["selected_gait_file"] = json!(f);
        }
        println!("{summary}");
    } else {
        println!(
            "{} after {} evaluations ({:.1} s): best fitness {:.3}; best walk in {}",
            if o.interrupted { "interrupted" } else { "done" },
            o.evaluations,
            o.seconds,
            o.best_fitness,
            o.best_gait_file.display()
        );
        if let Some(f) = &o.selected_gait_file {
            println!(
                "selection stage: the steadiest walk is in {} (see selection.csv)",
                f.display()
            );
        }
        if o.interrupted {
            println!("resume with the same flags plus --resume");
        }
    }
    Ok(())
}
