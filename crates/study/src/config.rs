//! The configurations of an optimization and of an evaluation, as serde values: what the command
//! line converts its flags into, what a TOML or JSON file gives (`tfswalk optimize --config`), what
//! a run directory's `config.json` holds, and what Python or a cluster hands to the library.
//!
//! Unknown fields are refused and every error names the file and the path of the bad field
//! (`optimizer.sigma0`, `walk.knee`, …).

use crate::protocol::ProtocolSpec;
use anyhow::{Result, bail};
use gait::WalkTemplate;
use optim::{OptimizerConfig, StopRules};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The transfer leg of the objective (`optimize --transfer-scale`): every evaluation also runs the
/// walk with its amplitudes × `scale` under domain randomization, and the fitness is the mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferLeg {
    /// Amplitude scale of the transferred walk (the paper's real Robonova-I used 0.6).
    pub scale: f64,
    /// The leg's own protocol file (randomization on in it); default: the run's protocol.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub protocol: Option<PathBuf>,
}

/// The selection stage after the budget (`optimize --select`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Selection {
    /// How many of the last distinct best-so-far walks to re-evaluate (plus the CMA-ES mean).
    pub candidates: usize,
    /// Trials per candidate and leg (racing: the most a candidate gets).
    #[serde(default = "default_select_trials")]
    pub trials: usize,
    /// Racing (the default), racing-se (the race of 2026-12-16) or fixed trials for all.
    #[serde(default)]
    pub method: crate::selection::SelectionMethod,
}

fn default_select_trials() -> usize {
    20
}

fn default_report_trials() -> usize {
    50
}

/// Everything an optimization run is: robot, search space, walk, optimizer, budget, protocol and
/// the additions beside the paper's protocol. The defaults are the README's main job (the
/// Robonova-I's AM walk with the paper's PSO, 1500 evaluations of 3 runs, seed 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizeConfig {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    pub robot: String,
    /// A search-space file (TOML of bounds) replacing the robot's own; see [`crate::space`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub space: Option<PathBuf>,
    /// The walks searched: model, knee, heading hold, start-up ramp.
    pub walk: WalkTemplate,
    /// The optimizer and its settings.
    pub optimizer: OptimizerConfig,
    /// Evaluation budget (whole generations; the paper used 1500).
    pub evals: usize,
    /// Runs averaged per evaluation.
    pub runs: usize,
    /// Seed of the optimizer and of every noise stream.
    pub seed: u64,
    /// A walk to start from (gait file or preset): CMA-ES's mean starts there (step size
    /// `optimizer.sigma0`); PSO and GA evaluate it as their first candidate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub init: Option<String>,
    /// The experiment protocol.
    pub protocol: ProtocolSpec,
    /// The transfer leg (off when absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transfer: Option<TransferLeg>,
    /// The selection stage (off when absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selection: Option<Selection>,
    /// Stopping rules beside the budget.
    #[serde(skip_serializing_if = "is_default_rules")]
    pub stop: StopRules,
    /// Trials of the report's evaluation at the end (0 = no report).
    pub report_trials: usize,
    /// Worker threads (0 = one per core); results do not depend on it.
    pub threads: usize,
    /// Output directory (default `runs/<robot>-<model>-<algo>-s<seed>`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub out: Option<PathBuf>,
}

fn is_default_rules(r: &StopRules) -> bool {
    *r == StopRules::default()
}

impl Default for OptimizeConfig {
    fn default() -> Self {
        OptimizeConfig {
            robot: "robonova".into(),
            space: None,
            walk: WalkTemplate::paper(gait::Model::Am),
            optimizer: OptimizerConfig::default_for(optim::Algo::Pso),
            evals: 1500,
            runs: 3,
            seed: 1,
            init: None,
            protocol: ProtocolSpec::default(),
            transfer: None,
            selection: None,
            stop: StopRules::default(),
            report_trials: default_report_trials(),
            threads: 0,
            out: None,
        }
    }
}

/// Parses a config file's text: TOML, or JSON when `path` ends in `.json`. Unknown fields are
/// refused; the error names the file, the path of the bad field and, for TOML, the line.
pub fn parse_file<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    if path.extension().is_some_and(|e| e == "json") {
        return parse_json(&path.display().to_string(), text);
    }
    let de = toml::Deserializer::parse(text).map_err(|e| toml_error(path, text, &e, ""))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let at = e.path().to_string();
        toml_error(path, text, e.inner(), &at)
    })
}

/// Parses JSON text (a config from Python, a task from another machine); unknown fields are
/// refused and the error names `what` and the path of the bad field.
pub fn parse_json<T: DeserializeOwned>(what: &str, text: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let at = e.path().to_string();
        let inner = e.into_inner();
        anyhow::anyhow!("{what}: {}{inner}", field_prefix(&at))
    })
}

fn field_prefix(at: &str) -> String {
    if at.is_empty() || at == "." {
        String::new()
    } else {
        format!("field '{at}': ")
    }
}

fn toml_error(path: &Path, text: &str, e: &toml::de::Error, at: &str) -> anyhow::Error {
    let line = sim::toml_error_line(text, e).map_or(String::new(), |l| format!(", line {l}"));
    anyhow::anyhow!(
        "{}{line}: {}{}",
        path.display(),
        field_prefix(at),
        e.message()
    )
}

impl OptimizeConfig {
    /// Reads a config file (TOML, or JSON if it ends in `.json`; a run directory's `config.json`
    /// is one) and checks it.
    pub fn load(path: &Path) -> Result<OptimizeConfig> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read config file {}: {e}", path.display()))?;
        let c: OptimizeConfig = parse_file(path, &text)?;
        c.check()
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        Ok(c)
    }

    /// Checks every field's range; the message names the field, its value and the range.
    pub fn check(&self) -> Result<()> {
        if self.evals == 0 {
            bail!("evals = 0: must be at least 1");
        }
        if self.runs == 0 || self.runs > sim::validate::MAX_RUNS {
            bail!(
                "runs = {}: must be in 1..={}",
                self.runs,
                sim::validate::MAX_RUNS
            );
        }
        if self.evals > 1_000_000_000 {
            bail!("evals = {}: must be in 1..=1000000000", self.evals);
        }
        crate::limits::threads("threads", self.threads)?;
        if self.report_trials > 0 {
            crate::limits::trials("report_trials", self.report_trials)?;
        }
        self.walk.check().map_err(|e| anyhow::anyhow!("walk.{e}"))?;
        self.optimizer
            .check()
            .map_err(|e| anyhow::anyhow!("optimizer.{e}"))?;
        if let OptimizerConfig::Cmaes(c) = &self.optimizer
            && c.initial_design > 0
            && self.init.is_some()
        {
            bail!(
                "optimizer.initial_design = {}: must be 0 with init (both choose where the search starts)",
                c.initial_design
            );
        }
        if let Some(t) = &self.transfer
            && !(t.scale.is_finite() && t.scale > 0.0)
        {
            bail!(
                "transfer.scale = {}: must be a positive number (the paper's transfer used 0.6)",
                t.scale
            );
        }
        if let Some(s) = &self.selection {
            if s.candidates == 0 {
                bail!(
                    "selection.candidates = 0: must be at least 1 (leave selection out for none)"
                );
            }
            crate::limits::trials("selection.trials", s.trials)?;
        }
        if let Some(t) = self.stop.target_fitness
            && t.is_nan()
        {
            bail!("stop.target_fitness = NaN: must be a number");
        }
        if let Some([_, _, wz]) = self.protocol.command
            && wz != 0.0
            && self.walk.heading_hold.is_some()
        {
            bail!(
                "protocol.command turns (wz = {wz}) but walk.heading_hold steers back to the start \
                 heading: leave heading hold out for a turning command"
            );
        }
        Ok(())
    }

    /// The run directory: `out`, else `runs/<robot>-<model>-<algo>-s<seed>` with the robot's name
    /// (`…-c<vx>_<vy>_<wz>` after it for a tracking run's command).
    pub fn dir(&self, robot_name: &str) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            let command = self
                .protocol
                .command
                .map_or(String::new(), |[vx, vy, wz]| format!("-c{vx}_{vy}_{wz}"));
            PathBuf::from(format!(
                "runs/{robot_name}-{}-{}-s{}{command}",
                self.walk.model.name(),
                self.optimizer.algo().name(),
                self.seed
            ))
        })
    }

    /// The command line that runs this config, as typed (a walk's provenance): the flags of every
    /// setting the command line has. Optimizer settings beyond `--algo` and `--sigma0` have no
    /// flag; the provenance keeps the whole config beside it.
    pub fn command(&self) -> String {
        let w = &self.walk;
        let mut s = format!("tfswalk optimize --robot {}", self.robot);
        if let Some(p) = &self.space {
            s += &format!(" --space {}", p.display());
        }
        s += &format!(
            " --model {} --algo {} --evals {} --runs {} --seed {}",
            w.model.name(),
            self.optimizer.algo().name(),
            self.evals,
            self.runs,
            self.seed
        );
        if w.knee != gait::KneeVariant::Paper {
            s += &format!(" --knee {}", w.knee.name());
        }
        if let Some(h) = w.heading_hold {
            s += &format!(" --heading-gain {}", h.gain);
        }
        if w.ramp_steps != gait::PAPER_RAMP_STEPS {
            s += &format!(" --ramp-steps {}", w.ramp_steps);
        }
        if let Some(b) = &w.balance {
            let json = serde_json::to_string(b).expect("plain data");
            s += &format!(" --balance '{json}'");
        }
        if w.tune_balance {
            s += " --tune-balance";
        }
        if let Some(t) = &w.step_timing {
            let json = serde_json::to_string(t).expect("plain data");
            s += &format!(" --step-timing '{json}'");
        }
        if w.tune_timing {
            s += " --tune-timing";
        }
        if let Some(p) = &w.speed_servo {
            let json = serde_json::to_string(p).expect("plain data");
            s += &format!(" --speed-servo '{json}'");
        }
        if w.tune_speed {
            s += " --tune-speed";
        }
        if let Some(p) = &w.sidestep {
            let json = serde_json::to_string(p).expect("plain data");
            s += &format!(" --sidestep '{json}'");
        }
        if w.tune_sidestep {
            s += " --tune-sidestep";
        }
        s += &self.protocol.flags();
        if let Some(t) = &self.transfer {
            s += &format!(" --transfer-scale {}", t.scale);
            if let Some(p) = &t.protocol {
                s += &format!(" --transfer-protocol {}", p.display());
            }
        }
        if let OptimizerConfig::Cmaes(c) = &self.optimizer {
            if c.update == optim::CovarianceUpdate::Classic {
                s += " --cmaes-update classic";
            }
            if c.restarts {
                s += " --ipop";
            }
            if c.initial_design > 0 {
                s += &format!(" --initial-design {}", c.initial_design);
            }
            if c.noise_handling == optim::NoiseHandling::Uh {
                s += &format!(
                    " --noise-handling uh --max-evaluations {}",
                    c.max_evaluations
                );
            }
        }
        if let Some(i) = &self.init {
            s += &format!(" --init {i}");
            if let OptimizerConfig::Cmaes(c) = &self.optimizer {
                s += &format!(" --sigma0 {}", c.sigma0);
            }
        }
        s
    }

    /// What must match for a checkpoint to resume: the config less the settings a resume may
    /// change (budget, stopping rules, threads, output, report, selection).
    pub fn identity(&self) -> OptimizeConfig {
        OptimizeConfig {
            evals: 0,
            stop: StopRules::default(),
            threads: 0,
            out: None,
            report_trials: 0,
            selection: None,
            ..self.clone()
        }
    }
}

/// Everything an evaluation is: N independent trials of one walk on one robot (the paper's
/// Table 11 protocol), with the transfer adjustments of `--scale`, `--period`, `--ramp-steps`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluateConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// A gait file or preset.
    pub gait: String,
    /// Independent trials.
    pub trials: usize,
    /// Seed of the trials' noise streams.
    pub seed: u64,
    /// Worker threads (0 = one per core); results do not depend on it.
    pub threads: usize,
    /// The experiment protocol.
    pub protocol: ProtocolSpec,
    /// Multiply every amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Override the period T (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Override the start-up ramp (steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_steps: Option<f64>,
    /// Play this knee equation instead of the walk's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knee: Option<gait::KneeVariant>,
    /// Play a walk outside the robot's search space without a warning.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub allow_out_of_bounds: bool,
}

impl EvaluateConfig {
    /// The walk's adjustments.
    pub fn adjustments(&self) -> crate::walks::Adjustments {
        crate::walks::Adjustments {
            scale: self.scale,
            period: self.period,
            ramp_steps: self.ramp_steps,
            knee: self.knee,
            allow_out_of_bounds: self.allow_out_of_bounds,
        }
    }
}

impl Default for EvaluateConfig {
    fn default() -> Self {
        EvaluateConfig {
            robot: "robonova".into(),
            gait: "learned:robonova-open".into(),
            trials: 50,
            seed: 1,
            threads: 0,
            protocol: ProtocolSpec::default(),
            scale: None,
            period: None,
            ramp_steps: None,
            knee: None,
            allow_out_of_bounds: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_round_trips_through_toml_and_json() {
        let c = OptimizeConfig {
            robot: "nao".into(),
            walk: WalkTemplate {
                knee: gait::KneeVariant::Smooth,
                heading_hold: Some(gait::HeadingHold { gain: 0.2 }),
                ramp_steps: 6.0,
                ..WalkTemplate::paper(gait::Model::Xm)
            },
            optimizer: OptimizerConfig::Cmaes(optim::CmaesConfig {
                sigma0: 0.05,
                ..Default::default()
            }),
            transfer: Some(TransferLeg {
                scale: 0.6,
                protocol: None,
            }),
            selection: Some(Selection {
                candidates: 12,
                trials: 100,
                method: crate::selection::SelectionMethod::Fixed,
            }),
            init: Some("learned:nao".into()),
            ..Default::default()
        };
        let json = serde_json::to_string_pretty(&c).unwrap();
        let back: OptimizeConfig = parse_file(Path::new("c.json"), &json).unwrap();
        assert_eq!(back, c);
        let toml_text = toml::to_string(&c).unwrap();
        let back: OptimizeConfig = parse_file(Path::new("c.toml"), &toml_text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn a_bad_field_is_named_with_its_path() {
        let e = parse_file::<OptimizeConfig>(
            Path::new("run.toml"),
            "robot = \"nao\"\n[walk]\nmodel = \"cm\"\nkne = \"smooth\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("run.toml") && e.contains("walk") && e.contains("kne"),
            "{e}"
        );
        let e = parse_file::<OptimizeConfig>(
            Path::new("run.json"),
            r#"{"optimizer": {"algo": "cmaes", "sigma0": "big"}}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("run.json") && e.contains("optimizer"), "{e}");
        let c = OptimizeConfig {
            runs: 0,
            ..Default::default()
        };
        assert!(c.check().unwrap_err().to_string().contains("runs = 0"));
    }
}
