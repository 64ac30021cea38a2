//! The experiment-protocol flags shared by `evaluate` and `optimize`: a protocol file, domain
//! randomization, pushes off.

use anyhow::{Context, Result};
use clap::Args;
use sim::ExperimentConfig;
use std::path::PathBuf;

/// How each run is set up (the paper's protocol unless changed here).
#[derive(Args, Clone, Debug, Default)]
pub struct ProtocolArgs {
    /// A protocol file (TOML, or JSON if it ends in .json) with any fields of sim's
    /// ExperimentConfig — settle_s, walk_s, punishments, posture_drift, [noise] (pose_xy, yaw_deg,
    /// actuator_sd, push_rate, push_force, push_duration), [randomization] (friction, mass,
    /// com_shift, servo_strength, servo_speed, latency_periods, joint_offset, backlash); the
    /// others keep the paper's defaults. A [randomization] table turns it on.
    #[arg(long, value_name = "FILE")]
    pub protocol: Option<PathBuf>,
    /// Domain randomization in every run (friction, masses, COM, servo strength/speed, latency,
    /// offsets, backlash): the protocol file's ranges, else the defaults in sim::noise.
    #[arg(long)]
    pub randomize: bool,
    /// Turn the random pushes off: the league server cannot push a robot, so T1/K1 walks are
    /// optimized and compared this way.
    #[arg(long)]
    pub no_push: bool,
}

impl ProtocolArgs {
    /// The protocol: the file's (or the paper's defaults), then --randomize and --no-push.
    pub fn config(&self) -> Result<ExperimentConfig> {
        let mut config = match &self.protocol {
            None => ExperimentConfig::default(),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read protocol file {}", path.display()))?;
                if path.extension().is_some_and(|e| e == "json") {
                    serde_json::from_str(&text)
                        .with_context(|| format!("protocol file {}", path.display()))?
                } else {
                    toml::from_str(&text).map_err(|e| {
                        let line = e
                            .span()
                            .map(|s| text[..s.start].matches('\n').count() + 1)
                            .map_or(String::new(), |l| format!(", line {l}"));
                        anyhow::anyhow!("protocol file {}{line}: {}", path.display(), e.message())
                    })?
                }
            }
        };
        if self.randomize && config.randomization.is_none() {
            config.randomization = Some(Default::default());
        }
        if self.no_push {
            config.noise.push_rate = 0.0;
        }
        Ok(config)
    }

    /// The flags as they would be typed (for a walk's provenance).
    pub fn flags(&self) -> String {
        let mut s = String::new();
        if let Some(p) = &self.protocol {
            s += &format!(" --protocol {}", p.display());
        }
        if self.randomize {
            s += " --randomize";
        }
        if self.no_push {
            s += " --no-push";
        }
        s
    }
}
