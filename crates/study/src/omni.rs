//! `tfswalk omni learn`: an omni walk made from a straight one by measurement. Each term's scale
//! (the backward stride, the sidestep's hip roll, the differential stride of turning) is tried at
//! a few candidate values, each held as a full command for a few seconds in several noisy trials;
//! the largest value whose trials all stay up gives the term, and the speed measured at it
//! becomes the walk's range (what the full command achieves). The straight walk's own speed is
//! the forward range.

use crate::protocol::ProtocolSpec;
use crate::walks::{load_gait, load_robot};
use anyhow::{Result, bail};
use gait::omni::{Command, OmniFile, OmniSettings, OmniWalk, Range};
use serde::{Deserialize, Serialize};
use sim::Evaluator;
use sim::course::{GoTo, Step};
use std::sync::Arc;

/// What `omni learn` measures with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// The straight walk (preset or gait file); default `learned:<robot>`.
    pub walk: Option<String>,
    /// Trials per candidate.
    pub trials: usize,
    /// Seconds each candidate's command is held.
    pub seconds: f64,
    /// Seed of the trials' noise.
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// The protocol (noise, pushes).
    pub protocol: ProtocolSpec,
}

impl Default for LearnConfig {
    fn default() -> Self {
        LearnConfig {
            robot: "robonova".into(),
            walk: None,
            trials: 5,
            seconds: 8.0,
            seed: 1,
            threads: 0,
            protocol: ProtocolSpec::default(),
        }
    }
}

/// One candidate measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trial {
    /// The term ("forward", "stepping", "backward", "lateral", "turn").
    pub term: &'static str,
    /// The candidate scale.
    pub value: f64,
    /// Mean achieved (vx, vy, wz) over the command's second half, of the trials that stayed up.
    pub achieved: [f64; 3],
    /// Trials that fell.
    pub falls: usize,
}

/// Candidate values of each term (the backward ones: b, the negated stride at full backward
/// speed; 0 steps with no swing, which already walks backwards on the robots here).
const BACKWARD: [f64; 5] = [0.6, 0.4, 0.2, 0.1, 0.0];
const LATERAL: [f64; 5] = [0.16, 0.12, 0.08, 0.04, 0.02];
const TURN: [f64; 6] = [1.0, 0.75, 0.5, 0.25, 0.15, 0.1];
/// Strides tried for stepping in place, smallest first (0: no swing).
const STEPPING: [f64; 8] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];

/// Learns an omni walk; `progress` hears of each candidate measured.
pub fn learn(
    config: &LearnConfig,
    mut progress: impl FnMut(&Trial),
) -> Result<(OmniFile, Vec<Trial>)> {
    crate::limits::trials("--trials", config.trials)?;
    crate::limits::seconds("--seconds", config.seconds, false)?;
    let robot = Arc::new(load_robot(&config.robot)?);
    let walk_name = config
        .walk
        .clone()
        .unwrap_or_else(|| format!("learned:{}", robot.name()));
    let base = load_gait(&walk_name)?;
    let ev = Evaluator::new(
        robot.clone(),
        config.protocol.resolve_commanded("omni learn")?,
        config.threads,
    );
    // Provisional settings: every range 1, so a command is its scale.
    let unit = OmniSettings {
        range: Range {
            forward: 1.0,
            backward: 1.0,
            lateral: 1.0,
            turn: 1.0,
        },
        stride_zero: 0.0,
        backward_stride: 1.0,
        lateral_roll: 0.0,
        turn_stride: 0.0,
        accel: [100.0, 100.0, 100.0],
    };
    let mut trials = Vec::new();
    let mut measure = |term: &'static str, value: f64, settings: OmniSettings, c: Command| {
        let walk = OmniWalk {
            gait: base.gait(),
            settings,
        };
        let steps = [Step::Drive {
            command: c,
            seconds: config.seconds,
        }];
        let res = ev.course(&walk, &steps, &GoTo::default(), config.trials, config.seed);
        let up: Vec<[f64; 3]> = res
            .iter()
            .filter(|(r, _)| r.completed)
            .filter_map(|(r, _)| r.steps.first().and_then(|s| s.achieved))
            .collect();
        let n = up.len().max(1) as f64;
        let achieved = [0, 1, 2].map(|k| up.iter().map(|a| a[k]).sum::<f64>() / n);
        let t = Trial {
            term,
            value,
            achieved,
            falls: res.len() - up.len(),
        };
        progress(&t);
        trials.push(t);
        t
    };
    let fwd = measure(
        "forward",
        1.0,
        unit,
        Command {
            vx: 1.0,
            vy: 0.0,
            wz: 0.0,
        },
    );
    if fwd.falls > 0 || fwd.achieved[0] <= 0.0 {
        bail!(
            "{walk_name} does not walk forward steadily on {} ({} of {} trials fell, {:.3} m/s): \
             an omni walk needs a straight walk that does",
            robot.name(),
            fwd.falls,
            config.trials,
            fwd.achieved[0]
        );
    }
    // Stepping with no swing: its drift sets the stride that steps in place. A robot that falls
    // stepping with no swing (the T1's walks) steps with the smallest stride that stays up.
    let mut stepping = None;
    for z in STEPPING {
        let t = measure(
            "stepping",
            z,
            OmniSettings {
                stride_zero: z,
                ..unit
            },
            Command {
                vx: 1e-9,
                vy: 0.0,
                wz: 0.0,
            },
        );
        if t.falls == 0 {
            stepping = Some(t);
            break;
        }
    }
    let Some(still) = stepping else {
        bail!(
            "{walk_name} on {}: stepping in place falls at every stride tried ({:?}, {} trials each)",
            robot.name(),
            STEPPING,
            config.trials
        );
    };
    // Where the drift crosses zero between that stride and the straight walk's, but never a
    // stride below the smallest that stayed up.
    let (z0, v0, v1) = (still.value, still.achieved[0], fwd.achieved[0]);
    let zero = (z0 + (1.0 - z0) * (-v0 / (v1 - v0)))
        .max(if z0 > 0.0 { z0 } else { -0.9 })
        .clamp(-0.9, 0.9);
    let unit = OmniSettings {
        stride_zero: zero,
        ..unit
    };
    // The largest candidate whose trials all stayed up and moved the right way; none: the walk
    // has no such command (its range 0).
    let mut largest = |term: &'static str,
                       candidates: &[f64],
                       set: fn(OmniSettings, f64) -> OmniSettings,
                       command: [f64; 3],
                       moved: fn(&Trial) -> bool|
     -> Option<Trial> {
        for &v in candidates {
            let t = measure(term, v, set(unit, v), Command::from_array(command));
            if t.falls == 0 && moved(&t) {
                return Some(t);
            }
        }
        None
    };
    let back = largest(
        "backward",
        &BACKWARD,
        |s, b| OmniSettings {
            backward_stride: b,
            ..s
        },
        [-1.0, 0.0, 0.0],
        |t| t.achieved[0] < 0.0,
    );
    let side = largest(
        "lateral",
        &LATERAL,
        |s, l| OmniSettings {
            lateral_roll: l,
            ..s
        },
        [0.0, 1.0, 0.0],
        |t| t.achieved[1].abs() > 0.005,
    );
    let turn = largest(
        "turn",
        &TURN,
        |s, k| OmniSettings {
            turn_stride: k,
            ..s
        },
        [0.0, 0.0, 1.0],
        |t| t.achieved[2].abs() > 0.02,
    );
    // A term whose every candidate fell is absent: range 0 (the walk refuses such commands).
    let range = Range {
        forward: fwd.achieved[0],
        backward: back.map_or(0.0, |t| -t.achieved[0]),
        lateral: side.map_or(0.0, |t| t.achieved[1].abs()),
        turn: turn.map_or(0.0, |t| t.achieved[2].abs()),
    };
    let or_one = |v: f64| if v > 0.0 { v } else { 1.0 };
    let settings = OmniSettings {
        range,
        stride_zero: zero,
        // Without a backward command the stride never goes below stepping in place.
        backward_stride: back.map_or(-zero, |t| t.value),
        lateral_roll: side.map_or(0.0, |t| t.value * t.achieved[1].signum()),
        turn_stride: turn.map_or(0.0, |t| t.value * t.achieved[2].signum()),
        // Sideways and turning: the whole range in a second; forward and back in four (a fast
        // walk that stops in a second falls: measured on the Nao, courses/mixed.toml fell 10 of
        // 10 from 0.41 m/s with 0.81 m/s², 0 of 6 with 0.2 m/s²).
        accel: [
            range.forward / 4.0,
            or_one(range.lateral),
            or_one(range.turn),
        ],
    };
    settings.check().map_err(anyhow::Error::msg)?;
    let file = OmniFile {
        walk: base,
        omni: settings,
        description: Some(format!(
            "omni walk of {} on {}: measured by tfswalk omni learn",
            walk_name,
            robot.name()
        )),
        provenance: Some(serde_json::json!({
            "command": format!(
                "tfswalk omni learn --robot {} --walk {walk_name} --trials {} --seconds {} --seed {}{}",
                config.robot,
                config.trials,
                config.seconds,
                config.seed,
                config.protocol.flags()
            ),
            "commit": crate::commit(),
            "config": config,
            "measured": trials,
        })),
    };
    Ok((file, trials))
}
