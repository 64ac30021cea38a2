//! Exporting a walk (`tfswalk export GAIT`): joint tables (CSV, JSON) sampled at a rate, and a
//! RoboBASIC program for the real Robonova-I, with the paper's transfer adjustments (`scale`,
//! `period`, `ramp_steps`).
//!
//! The exported sequence is what the robot is commanded from power-up: 1.5 s settling from the
//! rest pose into the initial posture, the start-up amplitude ramp, then walking.

use crate::walks::{apply_transfer, load_gait};
use anyhow::{Context, Result, bail};
use gait::{GaitJoint, JointTargets, NUM_GAIT_JOINTS, WALK_JOINTS};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// `t,left_hip_pitch,…` (s, rad).
    Csv,
    /// `{rate_hz, joints, t, targets, gait}`.
    Json,
    /// A RoboBASIC program for the MR-C3024 controller.
    Robobasic,
}

/// What to export and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportConfig {
    /// A gait file or preset.
    pub gait: String,
    /// Output format.
    pub format: Format,
    /// Samples (frames) per second.
    pub rate: f64,
    /// Multiply every amplitude (the paper used 0.6 on the real robot).
    pub scale: Option<f64>,
    /// Override the period T (s).
    pub period: Option<f64>,
    /// Override the start-up ramp (steps).
    pub ramp_steps: Option<f64>,
    /// Seconds of walking after the settling (CSV/JSON; RoboBASIC writes the start-up, then loops
    /// one period forever).
    pub seconds: f64,
    /// RoboBASIC servo table; default: the bundled robots/robonova/servos.toml.
    pub servo_map: Option<PathBuf>,
    /// Export a walk outside its gait file's search space without a warning.
    #[serde(default)]
    pub allow_out_of_bounds: bool,
}

/// An export: the text and what a user should be warned about.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The file's text.
    pub text: String,
    /// Warnings (a heading hold played open-loop, servo values clamped).
    pub warnings: Vec<String>,
}

/// One servo of the RoboBASIC table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// MR-C3024 channel 0..23.
    pub channel: usize,
    /// The gait joint it plays (absent for a servo held at `fixed`).
    pub joint: Option<String>,
    /// Direction +1 or −1.
    #[serde(default = "gait::serde_field::one")]
    pub dir: f64,
    /// Zero offset (servo units).
    #[serde(default)]
    pub offset: f64,
    /// A constant unit value for servos that no gait joint drives.
    pub fixed: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ServoMap {
    servo: Vec<Servo>,
}

const BUNDLED_MAP: &str = include_str!("../../../robots/robonova/servos.toml");

/// Loads and checks a servo table.
pub fn load_servo_map(path: Option<&PathBuf>) -> Result<Vec<(Servo, Option<usize>)>> {
    let (text, name) = match path {
        Some(p) => (
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?,
            p.display().to_string(),
        ),
        None => (
            BUNDLED_MAP.to_string(),
            "robots/robonova/servos.toml".into(),
        ),
    };
    let map: ServoMap = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{name}: {}", e.to_string().replace('\n', " ")))?;
    let mut out = Vec::new();
    for s in map.servo {
        if s.channel >= 24 {
            bail!("{name}: servo channel {} is not in 0..23", s.channel);
        }
        if s.dir != 1.0 && s.dir != -1.0 {
            bail!("{name}: servo {}: dir must be 1 or -1", s.channel);
        }
        let idx = match (&s.joint, s.fixed) {
            (Some(j), None) => Some(
                GaitJoint::from_name(j)
                    .with_context(|| {
                        format!("{name}: servo {}: '{j}' is not a gait joint", s.channel)
                    })?
                    .index(),
            ),
            (None, Some(_)) => None,
            _ => bail!(
                "{name}: servo {}: give exactly one of joint or fixed",
                s.channel
            ),
        };
        out.push((s, idx));
    }
    Ok(out)
}

/// Servo units of a frame: 100 + dir·degrees + offset, clamped to 10..190; returns the number of
/// values that had to be clamped.
pub fn servo_units(map: &[(Servo, Option<usize>)], q: &JointTargets) -> ([f64; 24], usize) {
    let mut units = [100.0; 24];
    let mut clamped = 0;
    for (s, idx) in map {
        let u = match idx {
            Some(i) => 100.0 + s.dir * q[*i].to_degrees() + s.offset,
            None => s.fixed.unwrap_or(100.0),
        };
        if !(10.0..=190.0).contains(&u) {
            clamped += 1;
        }
        units[s.channel] = u.clamp(10.0, 190.0).round();
    }
    (units, clamped)
}

/// Exports the walk `a` names.
pub fn export(a: &ExportConfig) -> Result<Exported> {
    crate::limits::rate("--rate", a.rate)?;
    crate::limits::seconds("--seconds", a.seconds, false)?;
    let mut file = load_gait(&a.gait)?;
    let mut warnings = Vec::new();
    // The walk's own space (a gait file names it), else the Robonova-I's Table 1.
    let space = file
        .search_space()
        .unwrap_or_else(gait::SearchSpace::table1);
    let outside = space.outside(file.model, &file.params);
    // The shipped presets are exempt: their provenance names the space they were found in.
    if !outside.is_empty() && !a.allow_out_of_bounds && gait::preset(&a.gait).is_none() {
        warnings.push(format!(
            "{} lies outside its search space ({}): {} (--allow-out-of-bounds silences this)",
            a.gait,
            space.name,
            outside.join(", ")
        ));
    }
    apply_transfer(&mut file, a.scale, a.period, a.ramp_steps)?;
    let gait = file.gait();
    if gait.heading.is_some() {
        warnings.push(
            "the walk's heading hold needs the torso's yaw while walking; the exported \
             joint tables play its pattern open-loop"
                .to_string(),
        );
    }
    let rest = [0.0; NUM_GAIT_JOINTS];
    let settle = gait.startup.settle_s;
    let frames = |until: f64| -> Vec<(f64, JointTargets)> {
        let n = (until * a.rate + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| {
                let t = i as f64 / a.rate;
                (t, gait.command(&rest, t))
            })
            .collect()
    };
    let text = match a.format {
        Format::Csv => {
            let mut s = String::from("t");
            for j in WALK_JOINTS {
                s.push(',');
                s.push_str(j.name());
            }
            s.push('\n');
            for (t, q) in frames(settle + a.seconds) {
                write!(s, "{t:.4}")?;
                for v in gait::walk_targets(&q) {
                    write!(s, ",{v:.6}")?;
                }
                s.push('\n');
            }
            s
        }
        Format::Json => {
            let f = frames(settle + a.seconds);
            serde_json::to_string_pretty(&json!({
                "rate_hz": a.rate,
                "settle_s": settle,
                "units": "s, rad",
                "joints": WALK_JOINTS.map(|j| j.name()),
                "t": f.iter().map(|x| x.0).collect::<Vec<_>>(),
                "targets": f.iter().map(|x| gait::walk_targets(&x.1).to_vec()).collect::<Vec<_>>(),
                "gait": file.to_json(),
            }))?
        }
        Format::Robobasic => robobasic(a, &file, &gait, &rest, &mut warnings)?,
    };
    Ok(Exported { text, warnings })
}

fn robobasic(
    a: &ExportConfig,
    file: &gait::GaitFile,
    gait: &gait::Gait,
    rest: &JointTargets,
    warnings: &mut Vec<String>,
) -> Result<String> {
    let map = load_servo_map(a.servo_map.as_ref())?;
    let dt = 1.0 / a.rate;
    let delay_ms = (1000.0 * dt).round().max(1.0) as u32;
    let period = gait.period();
    // Start-up: settling plus the 3-step (1.5-period) ramp, then one period that loops.
    let ramp_end = gait.startup.settle_s + gait.startup.ramp_steps * period / 2.0;
    let startup_frames = (ramp_end * a.rate).ceil() as usize;
    let loop_frames = (period * a.rate).round().max(1.0) as usize;
    let loop_start = startup_frames as f64 * dt;
    let mut clamped = 0;
    let mut frame = |s: &mut String, t: f64| -> Result<()> {
        let (u, c) = servo_units(&map, &gait.command(rest, t));
        clamped += c;
        let g = |k: usize| {
            u[6 * k..6 * k + 6]
                .iter()
                .map(|v| format!("{v:.0}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(s, "MOVE G6A, {}", g(0))?;
        writeln!(s, "MOVE G6D, {}", g(3))?;
        writeln!(s, "MOVE G6B, {}", g(1))?;
        writeln!(s, "MOVE G6C, {}", g(2))?;
        writeln!(s, "DELAY {delay_ms}")?;
        Ok(())
    };
    let mut s = String::new();
    writeln!(
        s,
        "' tfswalk export: {} walk '{}'",
        file.model.name(),
        a.gait
    )?;
    writeln!(
        s,
        "' amplitude scale {}, period {:.3} s, {:.0} frames/s; servo units = 100 + dir*deg + offset",
        file.transfer.amplitude_scale, period, a.rate
    )?;
    writeln!(
        s,
        "' start-up: {:.2} s settling and ramp, then one period repeated",
        loop_start
    )?;
    writeln!(s, "DIM I AS INTEGER")?;
    writeln!(s, "PTP SETON")?;
    writeln!(s, "PTP ALLON")?;
    writeln!(s, "GETMOTORSET G6A, 1, 1, 1, 1, 1, 0")?;
    writeln!(s, "GETMOTORSET G6B, 1, 1, 1, 0, 0, 0")?;
    writeln!(s, "GETMOTORSET G6C, 1, 1, 1, 0, 0, 0")?;
    writeln!(s, "GETMOTORSET G6D, 1, 1, 1, 1, 1, 0")?;
    writeln!(s, "MOTOR G24")?;
    writeln!(s, "SPEED 15")?;
    writeln!(s, "' --- start-up ---")?;
    for i in 0..startup_frames {
        frame(&mut s, i as f64 * dt)?;
    }
    writeln!(s, "' --- walking: keeps the pulse train going ---")?;
    writeln!(s, "WALK_LOOP:")?;
    for i in 0..loop_frames {
        frame(&mut s, loop_start + i as f64 * dt)?;
    }
    writeln!(s, "GOTO WALK_LOOP")?;
    writeln!(s, "END")?;
    if clamped > 0 {
        warnings.push(format!(
            "{clamped} servo values were outside 10..190 and were clamped"
        ));
    }
    Ok(s)
}
