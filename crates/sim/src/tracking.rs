//! The command-tracking fitness (this project's, beside the paper's eq. 9): how well a walk
//! follows one command c = (vx, vy, ωz) — forward and sideways speed (m/s) and turning rate
//! (rad/s) in the robot's frame when it starts walking. `tfswalk optimize --command vx,vy,wz`
//! optimizes a walk for it; a protocol file sets it as `[tracking] command = [vx, vy, wz]`.
//!
//! Over the Δt seconds walked, the commanded pose follows the arc of c from the start pose:
//! p*(Δt) (m, start frame) and ψ*(Δt) = ωz·Δt. With the torso's measured displacement p in the
//! start frame (the heading the robot had when walking began) and its measured turn ψ
//! (unwrapped, rad):
//!
//! * progress P = min(p · u, |p*(Δt)|), u the unit vector towards p*(Δt): the way made along the
//!   commanded path, up to the commanded distance (0 when the command stays in place);
//! * position error E = |p − p*(Δt)| — the mean velocity error × Δt;
//! * heading error H = |ψ − ψ*(Δt)| — the mean yaw-rate error × Δt;
//!
//! F = P − E − w·H + 0.1·Δt − ΣP, with w = `yaw_weight` metres per radian and the paper's
//! punishments: P1 (fell), P2 (posture not held while settling) and P3 (stayed in place) when
//! the command moves at least `stayed_threshold` over the walk but the progress is below it. At
//! c = (v, 0, 0) a straight walk of x metres scores v·Δt − 2·|x − v·Δt| + 0.1·Δt: the commanded
//! speed is the best, a faster walk loses as a slower one does.

use crate::experiment::ExperimentConfig;
use serde::{Deserialize, Serialize};

/// The tracking fitness's settings (`[tracking]` of a protocol).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracking {
    /// The command (vx m/s, vy m/s, ωz rad/s), robot frame at the start of walking.
    pub command: [f64; 3],
    /// Fitness (m) per radian of heading error.
    #[serde(default = "default_yaw_weight")]
    pub yaw_weight: f64,
    /// Fitness (m) per radian of the heading's RMS deviation from the commanded heading over
    /// the walk (default 0: none). The heading error above compares the end of the walk only;
    /// a walk that turns away and back (a sideways walk that crabs along its path turned
    /// 0.5 rad, facing back at the end) escapes it, not this.
    #[serde(default, skip_serializing_if = "gait::serde_field::is_zero")]
    pub drift_weight: f64,
}

fn default_yaw_weight() -> f64 {
    1.0
}

/// The largest speed (m/s) or turning rate (rad/s) a tracking command may ask for.
pub const MAX_COMMAND: f64 = 10.0;

/// What a run measured for the tracking fitness, and its terms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tracked {
    /// Displacement while walking (m), start frame: forward, left.
    pub moved: [f64; 2],
    /// Turn while walking (rad, unwrapped, counter-clockwise).
    pub turned: f64,
    /// Progress P along the commanded path, up to the commanded distance (m).
    pub progress: f64,
    /// Position error E (m).
    pub position_error: f64,
    /// Heading error H (rad).
    pub heading_error: f64,
    /// The heading's RMS deviation from the commanded heading over the walk, D (rad; 0 where
    /// not measured).
    #[serde(default)]
    pub heading_rms: f64,
}

impl Tracking {
    /// A tracking fitness for `command` with the default heading weight.
    pub fn new(command: [f64; 3]) -> Tracking {
        Tracking {
            command,
            yaw_weight: default_yaw_weight(),
            drift_weight: 0.0,
        }
    }

    /// Checks the fields; the message names the field, its value and its range.
    pub fn check(&self) -> Result<(), String> {
        for (i, name) in ["vx", "vy", "wz"].iter().enumerate() {
            let v = self.command[i];
            if !(v.is_finite() && v.abs() <= MAX_COMMAND) {
                return Err(format!(
                    "tracking.command {name} = {v:?}: must be a number in [-{MAX_COMMAND}, {MAX_COMMAND}]"
                ));
            }
        }
        for (name, w) in [
            ("yaw_weight", self.yaw_weight),
            ("drift_weight", self.drift_weight),
        ] {
            if !(w.is_finite() && (0.0..=100.0).contains(&w)) {
                return Err(format!(
                    "tracking.{name} = {w:?}: must be a number in [0, 100] m/rad"
                ));
            }
        }
        Ok(())
    }

    /// The commanded pose after `t` seconds from the start pose: (x, y) m and heading rad.
    pub fn plan(&self, t: f64) -> [f64; 3] {
        let [vx, vy, wz] = self.command;
        let a = wz * t;
        if wz.abs() * t < 1e-9 {
            return [vx * t, vy * t, a];
        }
        // The arc: ∫ R(wz·s)·(vx, vy) ds.
        let (s, c) = a.sin_cos();
        [
            (vx * s + vy * (c - 1.0)) / wz,
            (vx * (1.0 - c) + vy * s) / wz,
            a,
        ]
    }

    /// The terms for a walk of `time` s that moved `moved` (start frame) and turned `turned`.
    pub fn measure(&self, moved: [f64; 2], turned: f64, time: f64) -> Tracked {
        let [px, py, pa] = self.plan(time);
        let len = px.hypot(py);
        let progress = if len > 1e-12 {
            ((moved[0] * px + moved[1] * py) / len).min(len)
        } else {
            0.0
        };
        Tracked {
            moved,
            turned,
            progress,
            position_error: (moved[0] - px).hypot(moved[1] - py),
            heading_error: (turned - pa).abs(),
            heading_rms: 0.0,
        }
    }

    /// Whether P3 applies: the command moves at least the threshold over the whole walk and the
    /// progress stayed below it.
    pub fn stayed(&self, cfg: &ExperimentConfig, tracked: &Tracked) -> bool {
        let [px, py, _] = self.plan(cfg.walk_s);
        px.hypot(py) >= cfg.stayed_threshold && tracked.progress < cfg.stayed_threshold
    }

    /// F's tracking terms, P − E − w·H − w_d·D (the run's score adds 0.1·Δt and subtracts the
    /// punishments, as eq. 9's does).
    pub fn score(&self, tracked: &Tracked) -> f64 {
        tracked.progress
            - tracked.position_error
            - self.yaw_weight * tracked.heading_error
            - self.drift_weight * tracked.heading_rms
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_is_the_commanded_arc() {
        let t = Tracking::new([0.5, 0.0, 0.0]);
        assert_eq!(t.plan(4.0), [2.0, 0.0, 0.0]);
        // A quarter turn at 1 m/s forward on a circle of radius 2 m.
        let q = Tracking::new([1.0, 0.0, 0.5]);
        let [x, y, a] = q.plan(std::f64::consts::PI);
        assert!(
            (x - 2.0).abs() < 1e-12 && (y - 2.0).abs() < 1e-12,
            "{x} {y}"
        );
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Sideways, left.
        let [x, y, _] = Tracking::new([0.0, 0.2, 0.0]).plan(5.0);
        assert!(x.abs() < 1e-12 && (y - 1.0).abs() < 1e-12);
        // Continuous at wz → 0.
        let near = Tracking::new([0.4, 0.1, 1e-8]).plan(3.0);
        let at = Tracking::new([0.4, 0.1, 0.0]).plan(3.0);
        assert!((near[0] - at[0]).abs() < 1e-6 && (near[1] - at[1]).abs() < 1e-6);
    }

    #[test]
    fn on_speed_scores_best_and_errors_cost() {
        let t = Tracking::new([0.5, 0.0, 0.0]);
        let score = |x: f64, y: f64, turn: f64| t.score(&t.measure([x, y], turn, 20.0));
        let on = score(10.0, 0.0, 0.0);
        assert!((on - 10.0).abs() < 1e-12);
        assert!(
            (score(12.0, 0.0, 0.0) - 8.0).abs() < 1e-12,
            "overshoot loses: vT - 2(x - vT)"
        );
        assert!((score(8.0, 0.0, 0.0) - 6.0).abs() < 1e-12, "2x - vT");
        assert!(score(10.0, 1.0, 0.0) < on);
        assert!((score(10.0, 0.0, 0.5) - (on - 0.5)).abs() < 1e-12);
        // In place: any motion costs.
        let stay = Tracking::new([0.0, 0.0, 0.0]);
        let m = stay.measure([0.3, -0.4], 0.0, 10.0);
        assert_eq!(m.progress, 0.0);
        assert!((m.position_error - 0.5).abs() < 1e-12);
        // Turning in place: the heading is what counts.
        let turn = Tracking::new([0.0, 0.0, 0.5]);
        assert!((turn.measure([0.0, 0.0], 4.0, 10.0).heading_error - 1.0).abs() < 1e-12);
    }

    #[test]
    fn p3_applies_only_to_commands_that_move() {
        let cfg = ExperimentConfig::default();
        let stay = Tracking::new([0.0, 0.0, 0.3]);
        assert!(!stay.stayed(&cfg, &stay.measure([0.0, 0.0], 6.0, 20.0)));
        let go = Tracking::new([0.0, -0.2, 0.0]);
        assert!(go.stayed(&cfg, &go.measure([0.0, 0.0], 0.0, 20.0)));
        assert!(!go.stayed(&cfg, &go.measure([0.0, -1.0], 0.0, 20.0)));
    }

    #[test]
    fn bad_fields_are_named() {
        let mut t = Tracking::new([0.5, f64::NAN, 0.0]);
        assert_eq!(
            t.check().unwrap_err(),
            "tracking.command vy = NaN: must be a number in [-10, 10]"
        );
        t.command[1] = 0.0;
        t.yaw_weight = -1.0;
        assert!(
            t.check()
                .unwrap_err()
                .starts_with("tracking.yaw_weight = -1.0")
        );
    }
}
