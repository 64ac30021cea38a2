//! Push recovery (`tfswalk push`): the largest push a walk survives in every trial, from the
//! front, the back and each side, at the left leg's mid-stance — the figure that shows what
//! feedback buys ([`gait::balance`]).
//!
//! Each trial walks with the protocol's noise (random pushes off unless the protocol file turns
//! them on) and gets one push ([`sim::experiment::ScheduledPush`]): a constant horizontal force on
//! the torso for `duration` s, at the first mid-stance of the left leg (τ·T + 3T/4 into a period)
//! after the start-up ramp and two more periods, and walks on for `after` s. The largest impulse
//! survived by all trials is found by doubling from 5 % of the robot's mass (in N·s) until a trial
//! falls, then bisecting `steps` times.

use crate::protocol::ProtocolSpec;
use crate::walks::{load_gait, load_robot};
use anyhow::Result;
use gait::Param;
use serde::{Deserialize, Serialize};
use sim::experiment::ScheduledPush;
use sim::{Evaluator, ExperimentConfig};
use std::sync::Arc;

/// What `tfswalk push` measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PushConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// The walk (gait file or preset).
    pub gait: String,
    /// Trials per impulse (all must stay up).
    pub trials: usize,
    /// Seed of the trials' noise.
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// Push duration (s).
    pub duration: f64,
    /// Walking after the push (s).
    pub after: f64,
    /// Bisection steps after the doubling.
    pub steps: usize,
    /// The protocol (random pushes off unless it says otherwise).
    pub protocol: ProtocolSpec,
}

impl Default for PushConfig {
    fn default() -> Self {
        PushConfig {
            robot: "robonova".into(),
            gait: "learned:robonova-open".into(),
            trials: 10,
            seed: 1,
            threads: 0,
            duration: 0.1,
            after: 3.0,
            steps: 6,
            protocol: ProtocolSpec {
                no_push: true,
                ..ProtocolSpec::default()
            },
        }
    }
}

/// The four directions: the name of where the push comes from, and the direction it pushes
/// (degrees, robot frame).
pub const DIRECTIONS: [(&str, f64); 4] = [
    ("front", 180.0),
    ("back", 0.0),
    ("left", 270.0),
    ("right", 90.0),
];

/// The largest push survived from one direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PushResult {
    /// Where the push came from: front, back, left or right.
    pub from: &'static str,
    /// The largest impulse survived by every trial (N·s).
    pub impulse: f64,
    /// The smallest that threw a trial (N·s): the bracket's top.
    pub failed_at: f64,
    /// The same as a change of the whole robot's velocity (m/s).
    pub delta_v: f64,
}

/// What a push measurement found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PushReport {
    /// The robot's name.
    pub robot: String,
    /// When the pushes came (s after walking began).
    pub at: f64,
    /// Per direction.
    pub results: Vec<PushResult>,
}

/// Measures the largest push survived from each direction; `progress` hears of each impulse
/// tried (direction, impulse, falls).
pub fn push(config: &PushConfig, mut progress: impl FnMut(&str, f64, usize)) -> Result<PushReport> {
    crate::limits::trials("--trials", config.trials)?;
    crate::limits::threads("--threads", config.threads)?;
    crate::limits::seconds("--after", config.after, false)?;
    anyhow::ensure!(
        config.duration.is_finite() && config.duration > 0.0 && config.duration <= 10.0,
        "--duration {}: must be in (0, 10] s",
        config.duration
    );
    anyhow::ensure!(
        config.steps <= 30,
        "--steps {}: must be at most 30",
        config.steps
    );
    let robot = Arc::new(load_robot(&config.robot)?);
    let gait = load_gait(&config.gait)?.gait();
    let period = gait.period();
    let tau = gait.params.get(Param::Tau);
    let periods = (gait.startup.ramp_steps / 2.0).ceil() + 2.0;
    let at = (periods + (tau + 0.75).rem_euclid(1.0)) * period;
    let base = config.protocol.resolve_commanded("push")?;
    let mut ev = Evaluator::new(
        robot.clone(),
        ExperimentConfig {
            walk_s: at + config.duration + config.after,
            ..base
        },
        config.threads,
    );
    let mass = robot.mass();
    let mut results = Vec::new();
    for (from, direction_deg) in DIRECTIONS {
        let mut falls = |impulse: f64| {
            ev.config.push = Some(ScheduledPush {
                at,
                impulse,
                direction_deg,
                duration: config.duration,
            });
            let n = ev
                .trials(&gait, config.trials, config.seed, 0)
                .iter()
                .filter(|(r, _)| r.fell || r.unstable)
                .count();
            progress(from, impulse, n);
            n
        };
        // A push the robot survives, then one it does not.
        let (mut lo, mut hi) = (0.0, 0.05 * mass);
        if falls(0.0) > 0 {
            hi = 0.0;
        } else {
            let mut found = false;
            for _ in 0..12 {
                if falls(hi) > 0 {
                    found = true;
                    break;
                }
                lo = hi;
                hi *= 2.0;
            }
            anyhow::ensure!(
                found,
                "{} survived every push up to {hi} N·s from the {from}",
                config.gait
            );
            for _ in 0..config.steps {
                let mid = 0.5 * (lo + hi);
                if falls(mid) > 0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
        }
        results.push(PushResult {
            from,
            impulse: lo,
            failed_at: hi,
            delta_v: lo / mass,
        });
    }
    Ok(PushReport {
        robot: robot.name().to_string(),
        at,
        results,
    })
}
