//! `tfswalk optimize`: the walk optimization (the README's main job). The flags convert into a
//! [`study::OptimizeConfig`] (or `--config FILE` gives one) and [`study::optimize`] runs it; this
//! module adds the progress display and the report at the end.
//!
//! DIR receives what [`study::run`] documents (`config.json`, `protocol.json`,
//! `checkpoint.json`, `history.csv`, `best_gait.json`, `summary.json`, the selection stage's
//! files) and, at the end, the report of `tfswalk report` (plots, `report.md`,
//! `evaluation.json`). `--resume` continues a run in DIR bit-identically; Ctrl-C stops after the
//! generation in flight with the checkpoint written.

use anyhow::{Context, Result};
use clap::Args;
use gait::{Model, WalkTemplate};
use indicatif::{ProgressBar, ProgressStyle};
use optim::{Algo, AnyOptimizer, Observer, Optimizer, OptimizerConfig, RunError, RunState};
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use study::{OptimizeConfig, Selection, TransferLeg};

/// Parses `--balance JSON` (gains checked).
fn parse_balance(s: &str) -> Result<gait::Balance, String> {
    parse_json(s, r#"{"ankle_pitch": [0.2, 0.05]}"#, gait::Balance::check)
}

/// Parses a JSON option of type `T` (`--balance`, `--step-timing`, `--speed-servo`), checked by
/// `check`; `example` shows the expected form.
fn parse_json<T: serde::de::DeserializeOwned>(
    s: &str,
    example: &str,
    check: impl Fn(&T) -> Result<(), String>,
) -> Result<T, String> {
    let v: T =
        serde_json::from_str(s).map_err(|e| format!("'{s}': {e} (expected e.g. {example})"))?;
    check(&v)?;
    Ok(v)
}

/// Parses `--step-timing JSON`.
fn parse_timing(s: &str) -> Result<gait::StepTiming, String> {
    parse_json(s, r#"{"gain": 0.5}"#, gait::StepTiming::check)
}

/// Parses `--speed-servo JSON`.
fn parse_servo(s: &str) -> Result<gait::SpeedServo, String> {
    parse_json(s, r#"{"speed": 0.6, "gain": 0.5}"#, gait::SpeedServo::check)
}

/// Parses `--sidestep JSON`.
fn parse_sidestep(s: &str) -> Result<gait::Sidestep, String> {
    parse_json(s, r#"{"roll": 0.05}"#, gait::Sidestep::check)
}

/// Flags that describe the run and so cannot be combined with `--config FILE`.
const RUN_FLAGS: [&str; 38] = [
    "robot",
    "space",
    "model",
    "algo",
    "evals",
    "runs",
    "seed",
    "init",
    "knee",
    "heading_gain",
    "balance",
    "tune_balance",
    "step_timing",
    "tune_timing",
    "speed_servo",
    "tune_speed",
    "sidestep",
    "tune_sidestep",
    "ramp_steps",
    "report_trials",
    "sigma0",
    "select",
    "select_trials",
    "transfer_scale",
    "transfer_protocol",
    "protocol",
    "randomize",
    "no_push",
    "command",
    "max_generations",
    "target_fitness",
    "stagnation",
    "cmaes_update",
    "noise_handling",
    "max_evaluations",
    "select_method",
    "ipop",
    "initial_design",
];

/// `tfswalk optimize` flags.
#[derive(Args, Clone)]
pub struct OptimizeArgs {
    /// The whole run from a config file (TOML, or JSON: a run directory's config.json is one),
    /// instead of the flags below; --out, --threads, --resume and --json still apply.
    #[arg(long, value_name = "FILE", conflicts_with_all = RUN_FLAGS)]
    pub config: Option<PathBuf>,
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// A search-space file (TOML of bounds per parameter, e.g. `Hc = [-0.4, 0.4]`, optionally
    /// `base = "table9"`) over the robot's own space: the search box without a copy of the robot
    /// description.
    #[arg(long, value_name = "FILE")]
    pub space: Option<PathBuf>,
    /// Walking model: sm, am or cm (the paper's), or xm (CM plus seven extra Fourier terms; this
    /// project's, not the paper's: see docs/models.md).
    #[arg(long, default_value = "am")]
    pub model: Model,
    /// Optimizer: pso (paper Table 2; Table 8 on robots whose description says pso = "table8", the
    /// Nao), ga (Table 3) or cmaes.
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
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output directory (default runs/<robot>-<model>-<algo>-s<seed>, or the config's "out").
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run saved in the output directory.
    #[arg(long)]
    pub resume: bool,
    /// Print a final JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
    /// Evaluate each generation's candidates on a Dask cluster: the scheduler's address
    /// (tcp://HOST:PORT). Needs the Python package (pip install ./python) with dask.distributed
    /// in python3 or TFSWALK_PYTHON; the results are the same, bit for bit, as without it, and so
    /// are the run directory, its checkpoints and --resume (docs/cluster.md).
    #[arg(long, value_name = "ADDRESS")]
    pub dask: Option<String>,
    /// Start from this walk (a gait file or preset of the same or a smaller model): the CMA-ES
    /// mean starts there with step size --sigma0; PSO and GA evaluate it as their first
    /// candidate (and learn from it).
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
    /// Balance feedback with these gains in every walk evaluated (closed loop, this project's; see
    /// docs/feedback.md): JSON with any of ankle_pitch, hip_pitch, ankle_roll, hip_roll ([kp, kd]
    /// each) and limit (rad), e.g. '{"ankle_pitch":[0.2,0.05]}'. The walks written carry it.
    #[arg(long, value_name = "JSON", value_parser = parse_balance)]
    pub balance: Option<gait::Balance>,
    /// Tune the balance gains (kp and kd of the ankle and hip pitch and roll; kp in [0, 1], kd in
    /// [0, 0.1]) together with the pattern: they follow the model's parameters in the search
    /// vector, starting from --init's walk's gains or --balance's (its limit kept).
    #[arg(long)]
    pub tune_balance: bool,
    /// Step timing from foot contact in every walk evaluated (closed loop, this project's; see
    /// docs/feedback.md): the pattern's clock sped up or slowed down so that each foot lands at
    /// its usual phase. JSON with gain (0..=1: the fraction of a touchdown's phase error
    /// corrected), limit (largest correction per touchdown, fraction of the period; 0: 0.1) and
    /// clearance (m a sole must rise above the other to count as swinging; 0: 0.005), e.g.
    /// '{"gain":0.5}'. The walks written carry it as "step_timing".
    #[arg(long, value_name = "JSON", value_parser = parse_timing)]
    pub step_timing: Option<gait::StepTiming>,
    /// Tune step timing's gain (in [0, 1]) with the pattern, after the balance gains in the search
    /// vector, starting from --init's walk's or --step-timing's (gain 0 when neither has one).
    #[arg(long)]
    pub tune_timing: bool,
    /// The speed servo in every walk evaluated (closed loop, this project's; see
    /// docs/feedback.md): the stride adapts at each step to keep the commanded speed. JSON with
    /// speed (m/s), gain (stride change per m/s of error per step), min and max (the stride's
    /// range; default 0.5 and 1.2), e.g. '{"speed":0.6,"gain":0.5}'. The walks written carry it
    /// as "speed_servo".
    #[arg(long, value_name = "JSON", value_parser = parse_servo)]
    pub speed_servo: Option<gait::SpeedServo>,
    /// Tune the speed servo's gain (in [0, 2] stride per m/s) with the pattern, last in the search
    /// vector, starting from --init's walk's or --speed-servo's (its speed and stride range kept;
    /// without --speed-servo the servo is commanded 1 m/s).
    #[arg(long)]
    pub tune_speed: bool,
    /// The sidestep term in every walk evaluated (this project's; docs/omni.md): each hip roll
    /// moves its foot sideways while the leg swings and back while it stands. JSON with roll
    /// (rad at the profile's peak; positive steps left), phase (the profile's shift in periods,
    /// default 0), ankle (the share of the hip roll the ankle takes back, default 1) and yaw (hip
    /// yaw on the same profile, rad, default 0; robots with hip yaw joints), e.g.
    /// '{"roll":0.05}'. The walks written carry it as "sidestep".
    #[arg(long, value_name = "JSON", value_parser = parse_sidestep)]
    pub sidestep: Option<gait::Sidestep>,
    /// Tune the sidestep's roll (in [-0.3, 0.3] rad), phase (in [-0.5, 0.5]), ankle share (in
    /// [0, 1.5]) and hip yaw (in [-0.2, 0.2] rad) with the pattern, last in the search vector, starting from --init's walk's or
    /// --sidestep's (else no sidestep). With --command 0,VY,0 this learns a walk that steps
    /// sideways.
    #[arg(long)]
    pub tune_sidestep: bool,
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
    /// CMA-ES's covariance update: active (the reference implementation's default, with its
    /// termination criteria) or classic (tfswalk's CMA-ES before 2026-12-16, which made the
    /// learned walks: it reproduces their runs bit for bit).
    #[arg(long, default_value = "active", value_name = "UPDATE")]
    pub cmaes_update: optim::CovarianceUpdate,
    /// CMA-ES's uncertainty handling for the noisy walk fitness: off, or uh (UH-CMA-ES: a few
    /// candidates re-evaluated each generation; when their ranks move more than chance, σ and
    /// the evaluations averaged per candidate grow, up to --max-evaluations). For a walk that
    /// does not fall from one command: --noise-handling uh --ipop --initial-design 150 --select 8
    /// (0 falls in 50 trials on five calibrated-Nao seeds; docs/performance.md).
    #[arg(long, default_value = "off", value_name = "MODE")]
    pub noise_handling: optim::NoiseHandling,
    /// CMA-ES with IPOP restarts: when a termination criterion fires (e.g. every candidate fell
    /// alike), restart with a doubled population instead of ending the run (at most 9 times).
    #[arg(long)]
    pub ipop: bool,
    /// CMA-ES's initial design (an addition beside the reference): each start and IPOP restart
    /// first evaluates N walks uniform in the search box and starts the search at the best of
    /// them, instead of at one uniform random mean that may not even hold its posture (31 of 60
    /// random Robonova-I walks did not); 0 = off. Not with --init, whose walk is the start.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub initial_design: usize,
    /// With --noise-handling uh: the most evaluations (each of --runs runs) averaged into one
    /// candidate's value.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub max_evaluations: usize,
    /// Stop after this many generations in all (a stopping rule beside the budget).
    #[arg(long, value_name = "N")]
    pub max_generations: Option<usize>,
    /// Stop once the best fitness reaches this value.
    #[arg(long, value_name = "FITNESS")]
    pub target_fitness: Option<f64>,
    /// Stop when the best fitness has not improved for this many generations.
    #[arg(long, value_name = "GENERATIONS")]
    pub stagnation: Option<usize>,
    /// Selection stage, an addition beside the paper's protocol (0 = off): after the budget,
    /// re-evaluate the last N distinct best-so-far walks (and, with cmaes, the final mean) with
    /// the same noise draws — raced, or --select-trials trials each (--select-method) — and
    /// write the pick to selected_gait.json (the table of all of them to selection.csv). A 3-run
    /// evaluation can be fooled by lucky draws; this cannot as easily. Default: the robot
    /// description's `select` (0 for the bundled robots; `robot init` writes 8).
    #[arg(long)]
    pub select: Option<usize>,
    /// Trials per candidate of the selection stage (--select); with racing, the most a
    /// candidate gets.
    #[arg(long, default_value_t = 20)]
    pub select_trials: usize,
    /// How the selection stage spends its trials: racing (rounds of 5 with the same noise draws;
    /// a candidate leaves once the leader is better by 2 standard errors, unless it has fallen
    /// less often than the leader, or not at all while another walk has), racing-se (the 2
    /// standard errors alone: the race of 2026-12-16) or fixed (every candidate --select-trials
    /// trials; the pick has the fewest falls, as before 2026-12-16).
    #[arg(long, default_value = "racing", value_name = "METHOD")]
    pub select_method: study::selection::SelectionMethod,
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

impl OptimizeArgs {
    /// The run these flags describe (`--config FILE`'s, with --out and --threads applied).
    pub fn config(&self) -> Result<OptimizeConfig> {
        if let Some(path) = &self.config {
            let mut c = OptimizeConfig::load(path)?;
            if self.out.is_some() {
                c.out.clone_from(&self.out);
            }
            if self.threads != 0 {
                c.threads = self.threads;
            }
            return Ok(c);
        }
        study::walks::check_ramp_steps(self.ramp_steps)?;
        anyhow::ensure!(
            self.heading_gain.is_none_or(f64::is_finite),
            "--heading-gain must be a number (stride change per radian of heading error)"
        );
        anyhow::ensure!(
            self.transfer_scale.is_none_or(|t| t > 0.0 && t.is_finite()),
            "--transfer-scale must be a positive number (the paper's transfer used 0.6)"
        );
        anyhow::ensure!(
            self.transfer_protocol.is_none() || self.transfer_scale.is_some(),
            "--transfer-protocol is the transfer leg's protocol: it needs --transfer-scale"
        );
        anyhow::ensure!(self.select_trials > 0, "--select-trials must be at least 1");
        anyhow::ensure!(
            (1..=1000).contains(&self.max_evaluations),
            "--max-evaluations = {}: must be in 1..=1000",
            self.max_evaluations
        );
        anyhow::ensure!(
            self.noise_handling == optim::NoiseHandling::Off || self.algo == Algo::Cmaes,
            "--noise-handling uh is CMA-ES's (--algo cmaes)"
        );
        anyhow::ensure!(
            !self.ipop || self.algo == Algo::Cmaes,
            "--ipop is CMA-ES's (--algo cmaes)"
        );
        anyhow::ensure!(
            self.initial_design == 0 || self.algo == Algo::Cmaes,
            "--initial-design is CMA-ES's (--algo cmaes)"
        );
        anyhow::ensure!(
            self.initial_design == 0 || self.init.is_none(),
            "--initial-design and --init both choose where the search starts: give one"
        );
        anyhow::ensure!(
            self.initial_design <= 100_000,
            "--initial-design = {}: must be in 0..=100000",
            self.initial_design
        );
        anyhow::ensure!(
            self.target_fitness.is_none_or(|t| !t.is_nan()),
            "--target-fitness must be a number"
        );
        anyhow::ensure!(
            self.sigma0.is_finite() && self.sigma0 > 0.0,
            "--sigma0 = {}: must be a positive fraction of each parameter's range",
            self.sigma0
        );
        // PSO's settings are the robot's (the paper's Table 8 on the Nao); --sigma0 is CMA-ES's.
        let robot = study::walks::load_robot(&self.robot)?;
        let select = self.select.unwrap_or(robot.spec.select);
        let optimizer = match study::run::optimizer_for(self.algo, &robot) {
            OptimizerConfig::Cmaes(c) => OptimizerConfig::Cmaes(optim::CmaesConfig {
                sigma0: self.sigma0,
                update: self.cmaes_update,
                noise_handling: self.noise_handling,
                max_evaluations: self.max_evaluations,
                restarts: self.ipop,
                initial_design: self.initial_design,
                ..c
            }),
            other => other,
        };
        Ok(OptimizeConfig {
            robot: self.robot.clone(),
            space: self.space.clone(),
            walk: WalkTemplate {
                model: self.model,
                knee: self.knee,
                heading_hold: self.heading_gain.map(|gain| gait::HeadingHold { gain }),
                ramp_steps: self.ramp_steps,
                balance: self.balance,
                tune_balance: self.tune_balance,
                step_timing: self.step_timing,
                tune_timing: self.tune_timing,
                speed_servo: self.speed_servo,
                tune_speed: self.tune_speed,
                sidestep: self.sidestep,
                tune_sidestep: self.tune_sidestep,
            },
            optimizer,
            evals: self.evals,
            runs: self.runs,
            seed: self.seed,
            init: self.init.clone(),
            protocol: self.protocol.spec(),
            transfer: self.transfer_scale.map(|scale| TransferLeg {
                scale,
                protocol: self.transfer_protocol.clone(),
            }),
            selection: (select > 0).then_some(Selection {
                candidates: select,
                trials: self.select_trials,
                method: self.select_method,
            }),
            stop: optim::StopRules {
                max_generations: self.max_generations,
                target_fitness: self.target_fitness,
                stagnation: self.stagnation,
            },
            report_trials: self.report_trials,
            threads: self.threads,
            out: self.out.clone(),
        })
    }
}

/// Progress: a bar on a terminal, one log line per generation otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    budget: usize,
    started: Instant,
    start_evals: usize,
}

impl Observer for Progress {
    fn on_init(&mut self, _: &AnyOptimizer, state: &RunState) -> Result<(), RunError> {
        self.start_evals = state.evaluations;
        if let Some(b) = &self.bar {
            b.set_position(state.evaluations as u64);
        }
        Ok(())
    }

    fn on_generation(
        &mut self,
        optimizer: &AnyOptimizer,
        state: &RunState,
        _batch: &[Vec<f64>],
        _fitness: &[f64],
    ) -> Result<(), RunError> {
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

    fn on_final(
        &mut self,
        _: &AnyOptimizer,
        _: &RunState,
        _: optim::StopReason,
    ) -> Result<(), RunError> {
        if let Some(b) = &self.bar {
            b.finish();
        }
        Ok(())
    }
}

/// The progress display of a run of `config`.
pub fn progress(config: &OptimizeConfig) -> Progress {
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(config.evals as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} evals  {msg}  eta {eta}",
            )
            .expect("a valid template"),
        );
        b
    });
    Progress {
        bar,
        budget: config.evals,
        started: Instant::now(),
        start_evals: 0,
    }
}

/// Runs `config` with a progress display and, when it finished and asks for one, the report.
pub fn optimize(
    config: &OptimizeConfig,
    resume: bool,
    quiet: bool,
    stop: &AtomicBool,
    batches: Option<&mut dyn study::Batches>,
) -> Result<study::Outcome> {
    let mut progress = progress(config);
    let outcome = study::optimize_with(config, resume, stop, &mut [&mut progress], batches)?;
    if !outcome.interrupted && config.report_trials > 0 {
        super::report::run(super::report::ReportArgs {
            dir: outcome.dir.clone(),
            run: super::evaluate::TrialArgs {
                trials: config.report_trials,
                seed: config.seed,
                threads: config.threads,
            },
            quiet,
        })
        .context("the report at the end of the run")?;
    }
    Ok(outcome)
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
    let config = a.config()?;
    let mut dask = match &a.dask {
        Some(address) => {
            let bridge = study::remote::External::dask(address)?;
            if !a.json {
                eprintln!("dask: {address}: {}", bridge.ready);
            }
            Some(bridge)
        }
        None => None,
    };
    let o = optimize(
        &config,
        a.resume,
        a.json,
        &stop,
        dask.as_mut().map(|d| d as &mut dyn study::Batches),
    )?;
    if a.json {
        let mut summary = json!({
            "best_fitness": o.best_fitness,
            "evaluations": o.evaluations,
            "best_gait_file": o.best_gait_file,
            "seconds": o.seconds,
            "interrupted": o.interrupted,
            "stop_reason": o.reason,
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
