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
        if self.randomize {
            config = config.randomized();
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

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled(name: &str) -> Option<PathBuf> {
        Some(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../protocols")
                .join(name),
        )
    }

    fn load(name: &str) -> ExperimentConfig {
        ProtocolArgs {
            protocol: bundled(name),
            ..Default::default()
        }
        .config()
        .unwrap()
    }

    #[test]
    fn the_bundled_protocol_files_are_the_defaults() {
        assert_eq!(load("paper.toml"), ExperimentConfig::default());
        let with_dr = ProtocolArgs {
            randomize: true,
            ..Default::default()
        };
        assert_eq!(load("transfer.toml"), with_dr.config().unwrap());
    }

    #[test]
    fn no_push_applies_on_top_of_a_file() {
        let a = ProtocolArgs {
            protocol: bundled("paper.toml"),
            no_push: true,
            ..Default::default()
        };
        let c = a.config().unwrap();
        assert_eq!(c.noise.push_rate, 0.0);
        assert_eq!(
            c.noise.actuator_sd,
            ExperimentConfig::default().noise.actuator_sd
        );
        assert!(c.randomization.is_none());
    }
}
