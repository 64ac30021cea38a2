//! Heading hold: closed-loop steering offered beside the paper's open-loop walk.
//!
//! The paper's walk is a pattern played over time; its future work names closed-loop use of
//! sensors (SPEC.md §7). An open-loop walk's heading wanders (the Nao's turns 20–80° in 20 s), so
//! its forward distance is capped by its heading, not its speed. Heading hold measures the torso's
//! yaw (what an IMU gives; the league server sends the torso's orientation), low-pass filters its
//! error against the heading the walk started with, and lengthens the hip pitch swing of one leg
//! while shortening the other's: the left swing × (1 + u), the right × (1 − u), with
//! u = clamp(−gain · filtered error, ±[`MAX_STEER`]). So with a positive gain a turn to the left
//! (positive error) lengthens the right leg's swing. That is the direction that turns the Nao
//! back: measured with the heading hold's sign reversed, its heading ran away (−9° at 3 s, −100°
//! at 7 s) and it fell; a robot whose walk turns the other way takes a negative gain. Only the
//! hip pitch swing about Oh is
//! scaled; the ankle keeps the sole-parallel rule. No other joint and no parameter changes, and a
//! walk without heading hold (every walk of the paper's models unless asked) plays bit for bit as
//! before.

use crate::tfs::{Gait, JointTargets};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The largest stride change heading hold makes: ±50 % of the hip pitch swing.
pub const MAX_STEER: f64 = 0.5;

/// Heading hold's settings, stored in a gait file as `"heading_hold": {"gain": K}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingHold {
    /// Stride change per radian of (filtered) heading error, 1/rad; positive: a leftward error
    /// lengthens the right leg's swing.
    pub gain: f64,
}

/// The yaw (rad, about +Z, counter-clockwise seen from above) of a unit quaternion (w, x, y, z).
pub fn yaw_of(q: [f64; 4]) -> f64 {
    let [w, x, y, z] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// An angle wrapped into (−π, π].
pub fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

/// The controller's state during one walk: the reference heading (taken at the first update, when
/// walking starts) and the filtered error. The filter's time constant is one walking period, so
/// the yaw the steps themselves swing through is averaged out.
#[derive(Debug, Clone)]
pub struct HeadingFilter {
    hold: HeadingHold,
    tau: f64,
    reference: Option<f64>,
    error: f64,
}

impl HeadingFilter {
    /// A controller for `gait`'s heading hold, if it has one.
    pub fn of(gait: &Gait) -> Option<HeadingFilter> {
        gait.heading
            .map(|hold| HeadingFilter::new(hold, gait.period()))
    }

    /// A controller with gain `hold` whose filter's time constant is `tau` (s).
    pub fn new(hold: HeadingHold, tau: f64) -> HeadingFilter {
        HeadingFilter {
            hold,
            tau,
            reference: None,
            error: 0.0,
        }
    }

    /// The filtered heading error (rad; 0 before the first update).
    pub fn error(&self) -> f64 {
        self.error
    }

    /// Updates the filter with the torso's yaw (rad) measured `dt` seconds after the previous
    /// update and returns the stride change u ∈ [−MAX_STEER, MAX_STEER].
    pub fn update(&mut self, yaw: f64, dt: f64) -> f64 {
        let reference = *self.reference.get_or_insert(yaw);
        let err = (yaw - reference + PI).rem_euclid(2.0 * PI) - PI;
        self.error += dt / (self.tau + dt) * (err - self.error);
        (-self.hold.gain * self.error).clamp(-MAX_STEER, MAX_STEER)
    }

    /// Steers `cmd` (a walking command of `gait`) for the measured torso yaw: updates the filter
    /// and applies its stride change (see [`Gait::steer`]).
    pub fn apply(&mut self, gait: &Gait, yaw: f64, dt: f64, cmd: &mut JointTargets) {
        let u = self.update(yaw, dt);
        gait.steer(cmd, u);
    }
}

impl Gait {
    /// Lengthens the left leg's hip pitch swing about Oh by the factor 1 + u and the right leg's by
    /// 1 − u, the ankles keeping the soles parallel (θa = −(θh + θk) + XM's extra ankle terms, so
    /// the ankle takes the hip's change negated).
    pub fn steer(&self, cmd: &mut JointTargets, u: f64) {
        self.stride(cmd, 1.0 + u, 1.0 - u);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Param;
    use crate::preset;

    fn walk() -> Gait {
        let mut g = preset("paper:robonova-cm-pso").unwrap().gait();
        g.heading = Some(HeadingHold { gain: 2.0 });
        g
    }

    #[test]
    fn yaw_of_a_rotation_about_z() {
        let a: f64 = 0.7;
        let q = [(a / 2.0).cos(), 0.0, 0.0, (a / 2.0).sin()];
        assert!((yaw_of(q) - a).abs() < 1e-12);
        assert!((yaw_of([1.0, 0.0, 0.0, 0.0])).abs() < 1e-15);
    }

    #[test]
    fn steer_lengthens_one_stride_and_keeps_the_soles_parallel() {
        let g = walk();
        let t = 0.3 * g.period() + 5.0;
        let plain = g.targets(t);
        let mut cmd = plain;
        g.steer(&mut cmd, 0.2);
        let oh = g.params.get(Param::Oh);
        assert!(((cmd[0] - oh) - 1.2 * (plain[0] - oh)).abs() < 1e-12);
        assert!(((cmd[6] - oh) - 0.8 * (plain[6] - oh)).abs() < 1e-12);
        for o in [0, 6] {
            // hip + knee + ankle pitch is unchanged (the sole's pitch), knees and rolls untouched
            let sole = |c: &JointTargets| c[o] + c[o + 1] + c[o + 2];
            assert!((sole(&cmd) - sole(&plain)).abs() < 1e-12);
            assert_eq!(cmd[o + 1], plain[o + 1]);
            assert_eq!(cmd[o + 3..o + 6], plain[o + 3..o + 6]);
        }
        let mut same = plain;
        g.steer(&mut same, 0.0);
        assert_eq!(same, plain);
    }

    #[test]
    fn the_filter_steers_back_towards_the_start_heading_and_saturates() {
        let g = walk();
        let mut f = HeadingFilter::of(&g).unwrap();
        assert_eq!(f.update(0.3, 0.02), 0.0, "the first yaw is the reference");
        // Turned left by 0.1 rad: the error builds up through the filter, u < 0 (the right
        // stride longer).
        let mut u = 0.0;
        for _ in 0..500 {
            u = f.update(0.4, 0.02);
        }
        assert!((u + 0.2).abs() < 1e-9, "gain 2 × 0.1 rad once settled: {u}");
        for _ in 0..500 {
            u = f.update(0.3 - 1.0, 0.02);
        }
        assert_eq!(u, MAX_STEER);
        // The error wraps: a heading just across ±π from the reference is a small error.
        let mut f = HeadingFilter::of(&g).unwrap();
        f.update(PI - 0.01, 0.02);
        for _ in 0..500 {
            u = f.update(-PI + 0.01, 0.02);
        }
        assert!((u + 0.04).abs() < 1e-9, "{u}");
        assert!(HeadingFilter::of(&preset("paper:robonova-cm-pso").unwrap().gait()).is_none());
    }
}
