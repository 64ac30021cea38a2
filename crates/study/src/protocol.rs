//! The experiment protocol of a run: the paper's unless a protocol file changes it, with domain
//! randomization and pushes switched by two flags (`--protocol`, `--randomize`, `--no-push`), and
//! the command-tracking fitness instead of eq. 9 by a third (`--command vx,vy,wz`).

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use sim::ExperimentConfig;
use std::path::{Path, PathBuf};

/// How each run is set up: a protocol file (or the paper's defaults), then randomization and
/// pushes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProtocolSpec {
    /// A protocol file (TOML, or JSON if it ends in .json) with any fields of
    /// [`sim::ExperimentConfig`]; the others keep the paper's defaults.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Domain randomization in every run: the file's ranges, else the defaults in `sim::noise`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub randomize: bool,
    /// No random pushes (the league server cannot push a robot).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub no_push: bool,
    /// The command (vx m/s, vy m/s, ωz rad/s) of the tracking fitness ([`sim::tracking`]) that
    /// replaces eq. 9; absent: eq. 9 (or the file's own `[tracking]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub command: Option<[f64; 3]>,
}

/// Three comma-separated numbers as typed after a flag (`0.3, 0,1`), if that is what `s` is.
pub fn parse_triple(s: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    v.try_into().ok()
}

/// Parses a command `vx,vy,wz` (m/s, m/s, rad/s) as typed after `--command`.
pub fn parse_command(s: &str) -> Result<[f64; 3], String> {
    let c = parse_triple(s)
        .ok_or_else(|| format!("'{s}': expected vx,vy,wz (m/s, m/s, rad/s), e.g. 0.3,0,0.5"))?;
    sim::tracking::Tracking::new(c)
        .check()
        .map_err(|e| format!("'{s}': {}", e.trim_start_matches("tracking.command ")))?;
    Ok(c)
}

/// Reads a protocol file: TOML (errors name the file and line), or JSON if it ends in `.json`.
pub fn load_protocol_file(path: &Path) -> Result<ExperimentConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read protocol file {}", path.display()))?;
    crate::config::parse_file(path, &text)
}

impl ProtocolSpec {
    /// The protocol: the file's (or the paper's defaults), then `randomize` and `no_push`.
    pub fn resolve(&self) -> Result<ExperimentConfig> {
        let mut config = match &self.file {
            None => ExperimentConfig::default(),
            Some(path) => {
                let c = load_protocol_file(path)?;
                c.check()
                    .map_err(|e| anyhow::anyhow!("protocol file {}: {e}", path.display()))?;
                c
            }
        };
        if self.randomize {
            config = config.randomized();
        }
        if self.no_push {
            config.noise.push_rate = 0.0;
        }
        if let Some(command) = self.command {
            config.tracking = Some(match config.tracking {
                Some(t) => sim::tracking::Tracking { command, ..t },
                None => sim::tracking::Tracking::new(command),
            });
        }
        config
            .check()
            .map_err(|e| anyhow::anyhow!("protocol: {e}"))?;
        Ok(config)
    }

    /// [`ProtocolSpec::resolve`] for a commanded walk, whose commands come from elsewhere (a
    /// course, a grid of commands): a tracking command is refused, naming `what` runs.
    pub fn resolve_commanded(&self, what: &str) -> Result<ExperimentConfig> {
        if let Some([vx, vy, wz]) = self.command {
            anyhow::bail!(
                "--command {vx},{vy},{wz}: {what} gives its own commands (--command scores the \
                 runs of optimize and evaluate)"
            );
        }
        self.resolve()
    }

    /// The flags as they would be typed (for a walk's provenance).
    pub fn flags(&self) -> String {
        let mut s = String::new();
        if let Some(p) = &self.file {
            s += &format!(" --protocol {}", p.display());
        }
        if self.randomize {
            s += " --randomize";
        }
        if self.no_push {
            s += " --no-push";
        }
        if let Some([vx, vy, wz]) = self.command {
            s += &format!(" --command {vx},{vy},{wz}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled(name: &str) -> Option<PathBuf> {
        Some(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../protocols")
                .join(name),
        )
    }

    fn load(name: &str) -> ExperimentConfig {
        ProtocolSpec {
            file: bundled(name),
            ..Default::default()
        }
        .resolve()
        .unwrap()
    }

    #[test]
    fn the_bundled_protocol_files_are_the_defaults() {
        assert_eq!(load("paper.toml"), ExperimentConfig::default());
        let with_dr = ProtocolSpec {
            randomize: true,
            ..Default::default()
        };
        assert_eq!(load("transfer.toml"), with_dr.resolve().unwrap());
    }

    #[test]
    fn a_command_sets_the_tracking_fitness_and_is_parsed_with_clear_errors() {
        let spec = ProtocolSpec {
            command: Some([0.0, 0.2, -0.5]),
            ..Default::default()
        };
        let c = spec.resolve().unwrap();
        assert_eq!(
            c.tracking,
            Some(sim::tracking::Tracking::new([0.0, 0.2, -0.5]))
        );
        assert_eq!(spec.flags(), " --command 0,0.2,-0.5");
        assert_eq!(parse_command(" 0.3, 0 ,1").unwrap(), [0.3, 0.0, 1.0]);
        assert_eq!(
            parse_command("0.3,0").unwrap_err(),
            "'0.3,0': expected vx,vy,wz (m/s, m/s, rad/s), e.g. 0.3,0,0.5"
        );
        assert_eq!(
            parse_command("0,0,30").unwrap_err(),
            "'0,0,30': wz = 30.0: must be a number in [-10, 10]"
        );
        assert!(parse_command("0,nan,0").is_err());
    }

    #[test]
    fn no_push_applies_on_top_of_a_file() {
        let a = ProtocolSpec {
            file: bundled("paper.toml"),
            no_push: true,
            ..Default::default()
        };
        let c = a.resolve().unwrap();
        assert_eq!(c.noise.push_rate, 0.0);
        assert_eq!(
            c.noise.actuator_sd,
            ExperimentConfig::default().noise.actuator_sd
        );
        assert!(c.randomization.is_none());
    }

    #[test]
    fn a_bad_field_in_a_protocol_file_names_file_and_field() {
        let dir = std::env::temp_dir().join(format!("study-protocol-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.toml");
        std::fs::write(&path, "walk_s = 20.0\n[noise]\npush_rat = 0.1\n").unwrap();
        let e = format!("{:#}", load_protocol_file(&path).unwrap_err());
        assert!(
            e.contains("bad.toml") && e.contains("noise") && e.contains("push_rat"),
            "{e}"
        );
    }
}
