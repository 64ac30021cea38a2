//! The sidestep term (this project's, beside the paper's straight walks): each leg's hip roll
//! moves its foot sideways while it swings and back while it stands, so the swing foot reaches
//! out and the stance leg pushes the body after it. Stored in a gait file as `"sidestep": {...}`
//! (a walk learned to step sideways, `tfswalk optimize --command 0,vy,0 --tune-sidestep`); the
//! commanded walk ([`crate::omni`]) plays the same term with the amplitude its command sets. A
//! walk without it plays bit for bit as before.
//!
//! For the leg whose phase is p (s into its period; the right leg's is the left's plus T/2),
//! q = (p − (τ + `phase`)·T) mod T and g(q) = ½(1 − cos 2πq/T): 0 when the knee begins to lift
//! (with `phase` 0), 1 half a period later, 0 again after a period. The leg's hip roll gains
//! d = `roll`·g(q), its ankle roll −`ankle`·d, and on robots with hip yaw joints its hip yaw
//! `yaw`·(2g(q) − 1) (a turn within each step that can undo one the sidestep makes). Hip rolls
//! are about the torso's +X on both legs (the crate's sign conventions), so a positive `roll`
//! moves both feet to the robot's left while they swing: the walk steps left; a negative one
//! steps right. The pattern being
//! left–right symmetric, the walk with `roll` and `yaw` negated is its mirror image, half a
//! period later.
//!
//! ```
//! use gait::Sidestep;
//! let walk = gait::preset("paper:robonova-cm-pso").unwrap().gait();
//! let mut stepping = walk;
//! stepping.sidestep = Some(Sidestep { roll: 0.1, ..Sidestep::default() });
//! let (a, b) = (walk.targets_scaled(1.0, 1.0), stepping.targets_scaled(1.0, 1.0));
//! // Only the rolls change; the hip roll's change is taken back at the ankle.
//! assert_eq!(a[0], b[0]);
//! assert!(((b[3] - a[3]) + (b[4] - a[4])).abs() < 1e-12);
//! ```

use crate::tfs::{Gait, GaitJoint, JointTargets};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The sidestep's settings (`"sidestep": {"roll": …, "phase": …, "ankle": …}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidestep {
    /// Hip roll at the profile's peak (rad, in [−[`MAX_ROLL`], [`MAX_ROLL`]]; positive steps left).
    pub roll: f64,
    /// The profile's shift after the knee's lift, in periods (in [−0.5, 0.5]; default 0).
    #[serde(default, skip_serializing_if = "crate::serde_field::is_zero")]
    pub phase: f64,
    /// The share of the hip roll that the ankle roll takes back (in [0, 2]; default 1: the sole
    /// stays parallel to the torso).
    #[serde(
        default = "crate::serde_field::one",
        skip_serializing_if = "crate::serde_field::is_one"
    )]
    pub ankle: f64,
    /// Hip yaw (rad, in [−[`MAX_YAW`], [`MAX_YAW`]]; default 0) following the same profile as
    /// yaw·(2g − 1) on each leg: with it a walk whose sidestep would turn it can turn back
    /// within each step. Only robots with hip yaw joints play it.
    #[serde(default, skip_serializing_if = "crate::serde_field::is_zero")]
    pub yaw: f64,
}

impl Default for Sidestep {
    fn default() -> Sidestep {
        Sidestep {
            roll: 0.0,
            phase: 0.0,
            ankle: 1.0,
            yaw: 0.0,
        }
    }
}

/// The largest sidestep hip roll (rad).
pub const MAX_ROLL: f64 = 1.0;

/// The largest sidestep hip yaw (rad).
pub const MAX_YAW: f64 = 0.5;

/// The largest share of the sidestep's hip roll its ankle roll takes back.
pub const MAX_ANKLE: f64 = 2.0;

/// What an optimization tunes with the pattern (`tune_sidestep`), in the search vector's order.
pub const TUNED: [&str; 4] = ["roll", "phase", "ankle", "yaw"];

/// The search box of each of [`TUNED`].
pub const TUNED_BOUNDS: [[f64; 2]; 4] = [[-0.3, 0.3], [-0.5, 0.5], [0.0, 1.5], [-0.2, 0.2]];

impl Sidestep {
    /// Checks every field's range; the message names the field, its value and the range.
    pub fn check(&self) -> Result<(), String> {
        for (name, v, [lo, hi]) in [
            ("sidestep.roll", self.roll, [-MAX_ROLL, MAX_ROLL]),
            ("sidestep.phase", self.phase, [-0.5, 0.5]),
            ("sidestep.ankle", self.ankle, [0.0, MAX_ANKLE]),
            ("sidestep.yaw", self.yaw, [-MAX_YAW, MAX_YAW]),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!("{name} = {v}: must be a number in [{lo}, {hi}]"));
            }
        }
        Ok(())
    }

    /// The tuned values, in [`TUNED`]'s order.
    pub fn to_vector(&self) -> Vec<f64> {
        vec![self.roll, self.phase, self.ankle, self.yaw]
    }

    /// These settings with the tuned values `v` (in [`TUNED`]'s order).
    pub fn with_vector(&self, v: &[f64]) -> Sidestep {
        Sidestep {
            roll: v[0],
            phase: v[1],
            ankle: v[2],
            yaw: v[3],
        }
    }

    /// The mirror image: the same sidestep the other way (roll and yaw negated).
    pub fn mirrored(&self) -> Sidestep {
        Sidestep {
            roll: -self.roll,
            yaw: -self.yaw,
            ..*self
        }
    }

    /// Adds the term, its roll × `scale`, to `gait`'s targets `cmd` at time `t`.
    pub fn apply(&self, gait: &Gait, t: f64, scale: f64, cmd: &mut JointTargets) {
        if (self.roll == 0.0 && self.yaw == 0.0) || scale == 0.0 {
            return;
        }
        let period = gait.period();
        let legs = [
            (0, GaitJoint::LeftHipYaw, t),
            (6, GaitJoint::RightHipYaw, t + period / 2.0),
        ];
        for (offset, yaw_joint, phase) in legs {
            let g = gait.reach(phase, self.phase);
            let d = scale * self.roll * g;
            cmd[offset + 3] += d;
            cmd[offset + 4] -= self.ankle * d;
            if self.yaw != 0.0 {
                cmd[yaw_joint.index()] += scale * self.yaw * (2.0 * g - 1.0);
            }
        }
    }
}

impl Gait {
    /// The swing profile g of the leg whose phase is `phase` (s into its period), shifted by
    /// `shift` periods: 0 when its knee begins to lift (plus the shift), 1 half a period later,
    /// back to 0 after a period.
    pub fn reach(&self, phase: f64, shift: f64) -> f64 {
        let period = self.period();
        let q = (phase - (self.params.get(crate::Param::Tau) + shift) * period).rem_euclid(period);
        0.5 * (1.0 - (2.0 * PI * q / period).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk() -> Gait {
        crate::preset("paper:robonova-cm-pso").unwrap().gait()
    }

    #[test]
    fn the_mirror_steps_the_other_way_half_a_period_later() {
        let mut left = walk();
        left.sidestep = Some(Sidestep {
            roll: 0.12,
            phase: 0.1,
            ankle: 0.8,
            yaw: 0.05,
        });
        let mut right = left;
        right.sidestep = left.sidestep.map(|s| s.mirrored());
        let half = left.period() / 2.0;
        for k in 0..40 {
            let t = 2.0 + k as f64 * 0.037;
            let (a, b) = (
                left.targets_scaled(t, 1.0),
                right.targets_scaled(t + half, 1.0),
            );
            // Legs swapped; pitches equal, rolls negated.
            for j in 0..6 {
                let sign = if j == 3 || j == 4 { -1.0 } else { 1.0 };
                assert!((a[j] - sign * b[j + 6]).abs() < 1e-12, "t {t} joint {j}");
                assert!(
                    (a[j + 6] - sign * b[j]).abs() < 1e-12,
                    "t {t} joint {}",
                    j + 6
                );
            }
            // The hip yaws (12, 13) swapped and negated.
            assert!((a[12] + b[13]).abs() < 1e-12 && (a[13] + b[12]).abs() < 1e-12);
            assert!(a[12] != 0.0);
        }
    }

    #[test]
    fn no_roll_or_no_term_leaves_the_walk_as_it_was() {
        let plain = walk();
        let mut zero = plain;
        zero.sidestep = Some(Sidestep::default());
        for k in 0..20 {
            let t = k as f64 * 0.05;
            assert_eq!(plain.targets(t), zero.targets(t));
        }
    }

    #[test]
    fn bad_fields_are_named() {
        let s = Sidestep {
            ankle: 3.0,
            ..Sidestep::default()
        };
        assert_eq!(
            s.check().unwrap_err(),
            "sidestep.ankle = 3: must be a number in [0, 2]"
        );
        let s = Sidestep {
            roll: f64::NAN,
            ..Sidestep::default()
        };
        assert!(s.check().unwrap_err().starts_with("sidestep.roll = NaN"));
    }
}
