//! `tfswalk export GAIT`: joint tables (CSV, JSON) sampled at a rate, and a RoboBASIC program for
//! the real Robonova-I, with the paper's transfer adjustments ([`study::export`]).

use super::util::write_atomic;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use study::export::{ExportConfig, export};

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// `t,left_hip_pitch,…` (s, rad).
    Csv,
    /// `{rate_hz, joints, t, targets, gait}`.
    Json,
    /// A RoboBASIC program for the MR-C3024 controller.
    Robobasic,
}

/// `tfswalk export` flags.
#[derive(Args)]
pub struct ExportArgs {
    /// A gait file or preset (e.g. learned:robonova-open).
    pub gait: String,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: Format,
    /// Samples (frames) per second.
    #[arg(long, default_value_t = 50.0)]
    pub rate: f64,
    /// Multiply every amplitude (A, B, C, D+, D−, E and XM's terms); the paper used 0.6 on the real robot.
    #[arg(long)]
    pub scale: Option<f64>,
    /// Override the period T (s).
    #[arg(long)]
    pub period: Option<f64>,
    /// Override the walk's start-up ramp: the steps (half-periods) over which the amplitudes rise
    /// from 0 (default: the gait file's "startup", else the paper's 3).
    #[arg(long, value_name = "STEPS")]
    pub ramp_steps: Option<f64>,
    /// Seconds of walking after the settling (CSV/JSON; RoboBASIC writes the start-up, then loops
    /// one period forever).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// RoboBASIC servo table (channel, gait joint, dir, offset); default: the bundled
    /// robots/robonova/servos.toml.
    #[arg(long)]
    pub servo_map: Option<PathBuf>,
    /// Export a walk outside its search space (the gait file's, else Table 1) without the
    /// warning on stderr.
    #[arg(long)]
    pub allow_out_of_bounds: bool,
    /// Write here instead of stdout.
    #[arg(long, short)]
    pub out: Option<PathBuf>,
}

impl From<Format> for study::export::Format {
    fn from(f: Format) -> Self {
        match f {
            Format::Csv => study::export::Format::Csv,
            Format::Json => study::export::Format::Json,
            Format::Robobasic => study::export::Format::Robobasic,
        }
    }
}

/// Runs `tfswalk export`.
pub fn run(a: ExportArgs) -> Result<()> {
    let e = export(&ExportConfig {
        gait: a.gait,
        format: a.format.into(),
        rate: a.rate,
        scale: a.scale,
        period: a.period,
        ramp_steps: a.ramp_steps,
        seconds: a.seconds,
        servo_map: a.servo_map,
        allow_out_of_bounds: a.allow_out_of_bounds,
    })?;
    for w in &e.warnings {
        eprintln!("warning: {w}");
    }
    match &a.out {
        Some(p) => {
            write_atomic(p, &e.text)?;
            eprintln!("wrote {}", p.display());
        }
        None => print!("{}", e.text),
    }
    Ok(())
}
