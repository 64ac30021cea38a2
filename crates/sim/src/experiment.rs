//! The experiment protocol of SPEC.md §3 — its settings, a run's outcome and its fitness (eq. 9).
//! The walk task that runs it, on any plant, is [`crate::episode`].
//!
//! One **run**: place the robot (with pose jitter), settle for 1.5 s into the gait's initial
//! posture, walk for 20 s with the three-step amplitude ramp, stop early when the fall rule fires.
//! Score D = (x − x0) − |y − y0| + 0.1·Δt − ΣP, where (x0, y0) is the torso position when walking
//! starts, (x, y) where it ends, Δt the seconds walked without falling, and the punishments
//! P1 = 50 (fell), P2 = 80 (fell or failed to hold the posture while settling: the torso ended
//! more than `posture_drift` horizontally from where the posture puts it over the planted feet), P3 = 60 (stayed in place: x − x0 below `stayed_threshold`).
//! A run whose simulation diverges (NaN/Inf state or MuJoCo's bad-acceleration warning) is scored as
//! a fall. One **evaluation** is the mean over `runs` runs, each with its own noise stream.

use crate::noise::{DomainRandomization, NoiseConfig};
use crate::tracking::{Tracked, Tracking};
use gait::{GAIT_JOINTS, NUM_GAIT_JOINTS};
use serde::{Deserialize, Serialize};

pub use crate::episode::{noisy_targets, settle_drift};
pub use crate::plant::run_once;
pub use crate::randomization::DrDraw;

/// Durations, punishments and noise of the protocol. The defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentConfig {
    /// Settling time before walking (s).
    pub settle_s: f64,
    /// Walking time (s).
    pub walk_s: f64,
    /// Runs per evaluation.
    pub runs: usize,
    /// P1: fell while walking.
    pub fall_punishment: f64,
    /// P2: unstable initial posture.
    pub unstable_punishment: f64,
    /// P3: stayed in place.
    pub stayed_punishment: f64,
    /// Forward progress (m) below which P3 applies.
    pub stayed_threshold: f64,
    /// Horizontal torso drift (m) during settling, beyond the shift the posture itself causes
    /// ([`crate::robot::Robot::posture_shift`]), above which the posture counts as not held (P2).
    pub posture_drift: f64,
    /// Evaluation noise.
    pub noise: NoiseConfig,
    /// Domain randomization (off when absent).
    pub randomization: Option<DomainRandomization>,
    /// The command-tracking fitness instead of eq. 9 ([`crate::tracking`]; absent: eq. 9).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<Tracking>,
    /// One push of a given impulse at a given time while walking, beside the random ones (the
    /// push-recovery measurement, `tfswalk push`); in process only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub push: Option<ScheduledPush>,
}

/// One push on the torso while walking: `impulse` N·s over `duration` s (a constant horizontal
/// force), `at` s after walking began, towards `direction_deg` in the robot's frame at that moment
/// (0: forward, the push from behind; 90: to the robot's left; 180: backwards; 270: to its right).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduledPush {
    /// When (s after walking began).
    pub at: f64,
    /// Impulse (N·s).
    pub impulse: f64,
    /// Direction (degrees, robot frame, counter-clockwise from forward).
    pub direction_deg: f64,
    /// Duration (s).
    #[serde(default = "default_push_s")]
    pub duration: f64,
}

fn default_push_s() -> f64 {
    0.1
}

impl ScheduledPush {
    /// Checks the fields; the message names the field, its value and its range.
    pub fn check(&self) -> Result<(), String> {
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "push.{name} = {v:?}: must be a number in [{lo}, {hi}]"
                ))
            }
        };
        within("at", self.at, 0.0, crate::validate::MAX_PHASE_S)?;
        within("impulse", self.impulse, 0.0, 1e4)?;
        within("direction_deg", self.direction_deg, -360.0, 360.0)?;
        within("duration", self.duration, 1e-3, 10.0)
    }
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            settle_s: 1.5,
            walk_s: 20.0,
            runs: 3,
            fall_punishment: 50.0,
            unstable_punishment: 80.0,
            stayed_punishment: 60.0,
            stayed_threshold: 0.1,
            posture_drift: 0.05,
            noise: NoiseConfig::default(),
            randomization: None,
            tracking: None,
            push: None,
        }
    }
}

impl ExperimentConfig {
    /// This protocol with domain randomization on: its own `[randomization]` ranges when it has
    /// them, else the defaults in [`crate::noise`]. The one rule for `--randomize` and for the
    /// transfer leg of `optimize --transfer-scale`.
    pub fn randomized(&self) -> ExperimentConfig {
        ExperimentConfig {
            randomization: Some(self.randomization.unwrap_or_default()),
            ..self.clone()
        }
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Forward distance x − x0 (m).
    pub x: f64,
    /// Signed lateral deviation y − y0 (m).
    pub y: f64,
    /// Seconds walked without falling.
    pub time: f64,
    /// The fall rule fired while walking (or the simulation diverged).
    pub fell: bool,
    /// P2: the posture was not held while settling.
    pub unstable: bool,
    /// P3: stayed in place.
    pub stayed: bool,
    /// The simulation diverged (counted as a fall).
    pub diverged: bool,
    /// Sum of punishments.
    pub punishment: f64,
    /// Eq. 9 (or the tracking fitness when the protocol has one).
    pub fitness: f64,
    /// The tracking fitness's measurements and terms (runs under a `[tracking]` protocol).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracked: Option<Tracked>,
}

/// The mean over runs, with every run's details.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean fitness over the runs.
    pub fitness: f64,
    /// Each run.
    pub runs: Vec<RunResult>,
}

impl Evaluation {
    /// The mean of `runs`' fitness.
    pub fn from_runs(runs: Vec<RunResult>) -> Evaluation {
        let fitness = runs.iter().map(|r| r.fitness).sum::<f64>() / runs.len().max(1) as f64;
        Evaluation { fitness, runs }
    }
}

/// Torso pose and gait-joint angles at the control rate, for plots and replay.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Time since the run started (s).
    pub t: Vec<f64>,
    /// Torso position (m) and orientation quaternion (w, x, y, z).
    pub torso: Vec<[f64; 7]>,
    /// Measured gait-joint angles (rad, gait conventions), in `GAIT_JOINTS` order.
    pub joints: Vec<[f64; NUM_GAIT_JOINTS]>,
    /// The actuator controls applied in each period (`data.ctrl`), for replay and benchmarks.
    #[serde(skip)]
    pub ctrl: Vec<Vec<f64>>,
}

impl Trajectory {
    /// CSV with header `t,x,y,z,qw,qx,qy,qz,<gait joints>`.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t,x,y,z,qw,qx,qy,qz");
        for j in GAIT_JOINTS {
            s.push(',');
            s.push_str(j.name());
        }
        s.push('\n');
        for i in 0..self.t.len() {
            write!(s, "{:.4}", self.t[i]).unwrap();
            for v in self.torso[i] {
                write!(s, ",{v:.6}").unwrap();
            }
            for v in self.joints[i] {
                write!(s, ",{v:.6}").unwrap();
            }
            s.push('\n');
        }
        s
    }
}

impl RunResult {
    /// Books one control period: a fall while walking is P1, while settling P2; otherwise the
    /// time walked so far is `walked_s`. Returns true when the run must stop.
    pub fn after_tick(&mut self, fallen: bool, walking: bool, walked_s: f64) -> bool {
        if fallen {
            if walking {
                self.fell = true;
            } else {
                self.unstable = true;
            }
            return true;
        }
        if walking {
            self.time = walked_s;
        }
        false
    }

    /// A run that has not started: nothing walked, nothing punished.
    pub fn empty() -> RunResult {
        RunResult {
            x: 0.0,
            y: 0.0,
            time: 0.0,
            fell: false,
            unstable: false,
            stayed: false,
            diverged: false,
            punishment: 0.0,
            fitness: 0.0,
            tracked: None,
        }
    }

    /// Eq. 9 from the run's outcome (x, y, time, fell, unstable): sets `stayed` (P3: forward
    /// progress below the threshold, unless the posture already failed), the punishments and
    /// D = x − |y| + 0.1·Δt − ΣP.
    ///
    /// Under a tracking protocol ([`crate::tracking`]) the score is F = P − E − w·H + 0.1·Δt − ΣP
    /// from `tracked` (a run with nothing tracked, one that failed while settling, counts as
    /// having stayed at its start).
    pub fn score(&mut self, cfg: &ExperimentConfig) {
        let p = |on: bool, v: f64| if on { v } else { 0.0 };
        let base = match &cfg.tracking {
            None => {
                self.stayed = !self.unstable && self.x < cfg.stayed_threshold;
                self.x - self.y.abs()
            }
            Some(t) => {
                let tracked = *self
                    .tracked
                    .get_or_insert_with(|| t.measure([0.0, 0.0], 0.0, self.time));
                self.stayed = !self.unstable && t.stayed(cfg, &tracked);
                t.score(&tracked)
            }
        };
        self.punishment = p(self.fell, cfg.fall_punishment)
            + p(self.unstable, cfg.unstable_punishment)
            + p(self.stayed, cfg.stayed_punishment);
        self.fitness = base + 0.1 * self.time - self.punishment;
    }
}

#[cfg(test)]
mod tests {
    use super::{DomainRandomization, ExperimentConfig};

    #[test]
    fn randomized_keeps_a_protocols_own_ranges() {
        let plain = ExperimentConfig::default();
        assert_eq!(plain.randomized().randomization, Some(Default::default()));
        let dr = DomainRandomization {
            friction: [0.95, 1.05],
            ..Default::default()
        };
        let own = ExperimentConfig {
            randomization: Some(dr),
            ..Default::default()
        };
        assert_eq!(own.randomized().randomization, Some(dr));
        assert_eq!(own.randomized().noise, own.noise);
    }
}
