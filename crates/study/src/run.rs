//! An optimization run and its directory.
//!
//! The directory receives `config.json` (the [`OptimizeConfig`], loadable again with `tfswalk
//! optimize --config`), `protocol.json` (the resolved protocol: robot name, search space,
//! experiment and transfer leg), `checkpoint.json` (after every generation), `history.csv`
//! (best-so-far per generation), `best_gait.json` (the best walk, with its provenance),
//! `summary.json` and, with a selection stage, `selection.csv` and `selected_gait.json`.
//!
//! Resume rules: a directory that holds a run is never overwritten; `resume` continues it
//! bit-identically when the checkpoint's configuration matches (the budget, stopping rules,
//! threads, output, report and selection may change; see [`OptimizeConfig::identity`]).

use crate::config::OptimizeConfig;
use crate::objective::Objective;
use crate::protocol::ProtocolSpec;
use crate::selection::{Stage, select};
use crate::stats::{param_columns, param_values};
use crate::walks::{load_gait, load_robot};
use crate::write_atomic;
use anyhow::{Context, Result, bail};
use gait::{GaitFile, SearchSpace, WalkTemplate};
use optim::runner::CheckpointObserver;
use optim::{
    AnyOptimizer, Bounds, Checkpoint, Observer, Optimizer, OptimizerConfig, RunError, RunState,
    Runner, StopReason,
};
use serde::{Deserialize, Serialize};
use serde_json::json;
use sim::{ExperimentConfig, Robot};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The protocol a run resolved from its config (written as `protocol.json`): what a report needs
/// to evaluate its walks again, and what a resume must find unchanged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResolvedProtocol {
    /// The robot's name.
    pub robot_name: String,
    /// The search space's bounds.
    pub search_space: SearchSpace,
    /// The experiment protocol of every evaluation.
    pub experiment: ExperimentConfig,
    /// The transfer leg's protocol and amplitude scale, when there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transfer: Option<(ExperimentConfig, f64)>,
}

/// A prepared run: the robot, its search space, the objective and the resolved protocol.
pub struct Study {
    /// The configuration.
    pub config: OptimizeConfig,
    /// The robot.
    pub robot: Arc<Robot>,
    /// The search space (the robot's own or the config's `space` file).
    pub space: SearchSpace,
    /// The objective every evaluation maximizes.
    pub objective: Objective,
    /// The resolved protocol.
    pub protocol: ResolvedProtocol,
}

/// The PSO settings of the paper for a robot (its description's `pso` field), the defaults of
/// the other algorithms: what `--algo` means on that robot.
pub fn optimizer_for(algo: optim::Algo, robot: &Robot) -> OptimizerConfig {
    match (algo, robot.spec.pso) {
        (optim::Algo::Pso, sim::PsoSettings::Table8) => {
            OptimizerConfig::Pso(optim::PsoConfig::table8())
        }
        _ => OptimizerConfig::default_for(algo),
    }
}

/// The transfer leg's protocol: `own` (a transfer protocol file's) if given, else the run's
/// protocol `exp`; either way with domain randomization on (its own ranges if it has them) and
/// `exp`'s runs per evaluation.
pub fn transfer_protocol(
    exp: &ExperimentConfig,
    own: Option<ExperimentConfig>,
) -> ExperimentConfig {
    ExperimentConfig {
        runs: exp.runs,
        ..own.unwrap_or_else(|| exp.clone()).randomized()
    }
}

impl Study {
    /// Checks `config`, loads its robot and search space, resolves its protocol and builds the
    /// objective.
    pub fn new(config: &OptimizeConfig) -> Result<Study> {
        config.check()?;
        let robot = Arc::new(load_robot(&config.robot)?);
        let space = match &config.space {
            None => robot.space.clone(),
            Some(path) => crate::space::load_space(path, &robot.space)?,
        };
        let exp = ExperimentConfig {
            runs: config.runs,
            ..config.protocol.resolve()?
        };
        let transfer = match &config.transfer {
            None => None,
            Some(t) => {
                let own = t
                    .protocol
                    .as_ref()
                    .map(|path| {
                        ProtocolSpec {
                            file: Some(path.clone()),
                            randomize: false,
                            no_push: config.protocol.no_push,
                            command: config.protocol.command,
                        }
                        .resolve()
                    })
                    .transpose()?;
                Some((transfer_protocol(&exp, own), t.scale))
            }
        };
        let objective = Objective::new(&robot, &exp, config.threads, transfer.clone(), config.walk);
        let protocol = ResolvedProtocol {
            robot_name: robot.name().to_string(),
            search_space: space.clone(),
            experiment: exp,
            transfer,
        };
        Ok(Study {
            config: config.clone(),
            robot,
            space,
            objective,
            protocol,
        })
    }

    /// The search box of the config's model.
    pub fn bounds(&self) -> Result<Bounds> {
        let (mut lo, mut hi) = self.space.limits(self.config.walk.model);
        for g in self.config.walk.tuned() {
            lo.push(g.bounds[0]);
            hi.push(g.bounds[1]);
        }
        Bounds::new(lo, hi).context("search space")
    }

    /// The start walk of `init` as a point of the search box, checked against the space.
    pub fn init_point(&self) -> Result<Option<Vec<f64>>> {
        let Some(init) = &self.config.init else {
            return Ok(None);
        };
        let model = self.config.walk.model;
        let g = load_gait(init)?;
        anyhow::ensure!(
            model.contains(g.model),
            "--init {init}: a {} walk, but --model is {} (a walk of a smaller model can start a \
             larger one: sm ⊂ am ⊂ cm ⊂ xm)",
            g.model.name(),
            model.name()
        );
        let mut x = g.params.to_vector(model);
        self.space
            .validate(model, &x)
            .with_context(|| format!("--init {init}: outside the search space"))?;
        // The start walk's gains, else the template's, within their box.
        let walk = &self.config.walk;
        let gains = walk.tuned_values(&g.gait());
        for (v, tuned) in gains.iter().zip(walk.tuned()) {
            let [lo, hi] = tuned.bounds;
            anyhow::ensure!(
                (lo..=hi).contains(v),
                "--init {init}: {} = {v} is outside the tuned box [{lo}, {hi}]",
                tuned.name
            );
        }
        x.extend(gains);
        Ok(Some(x))
    }

    /// What a checkpoint stores and a resume compares.
    fn checkpoint_config(&self) -> serde_json::Value {
        json!({ "config": self.config.identity(), "protocol": self.protocol })
    }
}

/// The provenance of the walks a run writes, derived from its config: the command that runs it,
/// the seed, the commit of the binary and the whole config.
pub fn provenance(config: &OptimizeConfig) -> serde_json::Value {
    json!({
        "command": config.command(),
        "seed": config.seed,
        "commit": crate::commit(),
        "config": config.identity(),
    })
}

/// Writes history.csv and best_gait.json after every generation.
struct Outputs {
    dir: PathBuf,
    walk: WalkTemplate,
    provenance: serde_json::Value,
    space: String,
}

impl Outputs {
    fn best_gait(&self, best: &[f64]) -> GaitFile {
        let (params, walk) = self.walk.split(best);
        let mut g = walk.file(params);
        g.space = SearchSpace::named(&self.space).map(|s| s.name);
        g.provenance = Some(self.provenance.clone());
        g
    }

    /// The selection stage's pick as a gait file: its command names the stage's flags.
    fn selected_gait(&self, x: &[f64], s: &crate::config::Selection) -> GaitFile {
        let mut g = self.best_gait(x);
        if let Some(serde_json::Value::Object(p)) = &mut g.provenance
            && let Some(serde_json::Value::String(cmd)) = p.get_mut("command")
        {
            *cmd += &format!(" --select {} --select-trials {}", s.candidates, s.trials);
            if s.method != crate::selection::SelectionMethod::default() {
                *cmd += &format!(" --select-method {}", s.method.name());
            }
        }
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
    ) -> Result<(), RunError> {
        let mut csv =
            String::from("generation,evaluations,best_fitness,generation_best,generation_mean");
        csv += &param_columns(&self.walk);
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

/// The result of an optimization.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The run directory.
    pub dir: PathBuf,
    /// Best fitness.
    pub best_fitness: f64,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Generations run.
    pub generations: usize,
    /// Where the best walk is.
    pub best_gait_file: PathBuf,
    /// Wall seconds of this call.
    pub seconds: f64,
    /// Why the loop ended.
    pub reason: StopReason,
    /// Interrupted (a stop request).
    pub interrupted: bool,
    /// The selection stage's pick (with a selection stage).
    pub selected_gait_file: Option<PathBuf>,
}

/// Where the batches of a run are evaluated when not by [`Study::objective`] in this process: on
/// other machines ([`crate::remote`]: a cluster, a program speaking JSON lines). Whatever
/// evaluates them must give what the objective gives, bit for bit; the run's directory, its
/// checkpoints and its resume are the same either way.
pub trait Batches {
    /// The fitness of each point of `batch` under `study`'s objective, in order; candidate i
    /// draws its noise from index `first + i` (as [`Objective::fitness`] with the run's seed).
    fn fitness(&mut self, study: &Study, batch: &[Vec<f64>], first: u64) -> Result<Vec<f64>>;
}

/// Runs (or, with `resume`, continues) the optimization `config` describes, in its directory.
/// `stop` ends it after the generation in flight (checkpoint kept); `observers` watch each
/// generation beside the run's own outputs (progress bars, logs).
pub fn optimize(
    config: &OptimizeConfig,
    resume: bool,
    stop: &AtomicBool,
    observers: &mut [&mut dyn Observer],
) -> Result<Outcome> {
    optimize_with(config, resume, stop, observers, None)
}

/// [`optimize`] with the batches evaluated by `batches` instead of in this process (`None`: in
/// this process). The selection stage, if any, runs in this process.
pub fn optimize_with(
    config: &OptimizeConfig,
    resume: bool,
    stop: &AtomicBool,
    observers: &mut [&mut dyn Observer],
    mut batches: Option<&mut dyn Batches>,
) -> Result<Outcome> {
    let study = Study::new(config)?;
    let dir = config.dir(study.robot.name());
    let ck_path = dir.join("checkpoint.json");
    let ck_config = study.checkpoint_config();
    let mut runner = Runner::new(config.evals).with_rules(config.stop);
    let (mut opt, mut state) = if resume {
        if !ck_path.exists() {
            bail!(
                "--resume: no checkpoint in {} (start a run there first)",
                dir.display()
            );
        }
        let ck: Checkpoint = Checkpoint::load(&ck_path)?;
        if ck.config != ck_config {
            bail!(
                "--resume: the checkpoint in {} was made with a different configuration \
                 (robot, space, walk, optimizer, runs, seed, init or protocol); see its config.json",
                dir.display()
            );
        }
        // A checkpoint edited by hand into valid JSON may still be inconsistent.
        let bounds = study.bounds()?;
        let inconsistent = |why: String| {
            anyhow::anyhow!(
                "--resume: checkpoint {} is inconsistent: {why}",
                ck_path.display()
            )
        };
        ck.optimizer.validate().map_err(inconsistent)?;
        if *ck.optimizer.bounds() != bounds {
            return Err(inconsistent(format!(
                "its search box is not the run's ({} dimensions)",
                bounds.dim()
            )));
        }
        if ck.optimizer.algo() != config.optimizer.algo() {
            return Err(inconsistent(format!(
                "it holds a {} optimizer, the run's is {}",
                ck.optimizer.algo().name(),
                config.optimizer.algo().name()
            )));
        }
        if ck.state.evaluations != ck.state.history.last().map_or(0, |h| h.evaluations)
            || ck.state.generations != ck.state.history.len()
        {
            return Err(inconsistent(
                "its evaluation count does not match its history".into(),
            ));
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
        let mut opt = config.optimizer.build(study.bounds()?, config.seed);
        if let Some(x) = study.init_point()? {
            match &mut opt {
                // CMA-ES starts its mean there (step size sigma0); the others evaluate it first.
                AnyOptimizer::Cmaes(c) => {
                    let sigma = c.config.sigma0;
                    c.start_at(&x, sigma)
                }
                _ => runner.inject(x),
            }
        }
        (opt, RunState::default())
    };
    write_atomic(
        &dir.join("config.json"),
        &serde_json::to_string_pretty(config)?,
    )?;
    write_atomic(
        &dir.join("protocol.json"),
        &serde_json::to_string_pretty(&study.protocol)?,
    )?;
    let mut outputs = Outputs {
        dir: dir.clone(),
        walk: config.walk,
        provenance: provenance(config),
        space: study.space.name.clone(),
    };
    let mut checkpoint = CheckpointObserver {
        path: ck_path,
        config: ck_config,
    };
    let started = Instant::now();
    let objective = &study.objective;
    let seed = config.seed;
    let mut all: Vec<&mut dyn Observer> = vec![&mut checkpoint, &mut outputs];
    all.extend(observers.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    let reason = runner
        .try_run(
            &mut opt,
            &mut state,
            |batch, first| match batches.as_deref_mut() {
                None => Ok(objective.fitness(batch, seed, first)),
                Some(b) => {
                    let f = b.fitness(&study, batch, first)?;
                    if let Some(i) = f.iter().position(|v| v.is_nan()) {
                        return Err(format!(
                            "the batch evaluator returned NaN for candidate {} (noise index {})",
                            i,
                            first + i as u64
                        )
                        .into());
                    }
                    Ok(f)
                }
            },
            &mut all,
            stop,
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    drop(all);
    let (best, best_fitness) = opt
        .best()
        .map(|(x, f)| (x.to_vec(), f))
        .context("no evaluation was made")?;
    let best_gait_file = dir.join("best_gait.json");
    outputs.best_gait(&best).save(&best_gait_file)?;
    let interrupted = !reason.finished();
    let selected_gait_file = match config.selection {
        Some(s) if !interrupted => {
            let stage = Stage {
                candidates: s.candidates,
                trials: s.trials,
                seed,
                dir: dir.clone(),
                method: s.method,
            };
            Some(select(&stage, objective, &opt, &state, |x| {
                outputs.selected_gait(x, &s)
            })?)
        }
        _ => None,
    };
    let seconds = started.elapsed().as_secs_f64();
    write_atomic(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&json!({
            "best_fitness": best_fitness,
            "evaluations": state.evaluations,
            "generations": state.generations,
            "best": best,
            "seconds_this_call": seconds,
            "stop_reason": reason,
            "interrupted": interrupted,
            "selected_gait_file": selected_gait_file,
        }))?,
    )?;
    Ok(Outcome {
        dir,
        best_fitness,
        evaluations: state.evaluations,
        generations: state.generations,
        best_gait_file,
        seconds,
        reason,
        interrupted,
        selected_gait_file,
    })
}

/// Reads a run directory's configuration and resolved protocol. Directories written before
/// `protocol.json` existed kept the experiment inside `config.json`; those are read too.
pub fn read_run(
    dir: &Path,
) -> Result<(Option<OptimizeConfig>, serde_json::Value, ExperimentConfig)> {
    let path = dir.join("config.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{} (is this a `tfswalk optimize` directory?)",
            path.display()
        )
    })?;
    let raw: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
    let config = serde_json::from_value::<OptimizeConfig>(raw.clone()).ok();
    let protocol_path = dir.join("protocol.json");
    let experiment = if protocol_path.exists() {
        let p: ResolvedProtocol = serde_json::from_str(&std::fs::read_to_string(&protocol_path)?)
            .with_context(|| format!("{}", protocol_path.display()))?;
        p.experiment
    } else {
        serde_json::from_value(
            raw.get("experiment")
                .with_context(|| format!("{}: field 'experiment' missing", path.display()))?
                .clone(),
        )
        .with_context(|| format!("{}: field 'experiment'", path.display()))?
    };
    Ok((config, raw, experiment))
}
