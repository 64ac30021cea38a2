//! Balance feedback (this project's, beside the paper's open-loop walk; closed loop, as the paper
//! names for future work): corrections of the ankle and hip pitch and roll proportional to the
//! torso's tilt error and angular rate, saturated, added to the pattern's targets. Stored in a
//! gait file as `"balance": {...}`; a walk without it plays bit for bit as before.
//!
//! The torso's tilt is its roll φ (about +X, positive: the left side up) and pitch θ (about +Y,
//! positive: leaning forward) with the heading taken out (from the world's up axis seen in the
//! torso frame). The error is the tilt minus the tilt the torso had when walking began (a walk
//! leans by design); the rate is the torso's angular velocity in its own frame (ω_x for roll, ω_y
//! for pitch: a gyro's reading). Each corrected joint j gets
//!
//! Δ_j = clamp(kp_j·e + kd_j·ω, −limit, limit)
//!
//! on both legs, with e and ω of its plane (pitch for the ankle and hip pitch, roll for the ankle
//! and hip roll). The sign is the crate's conventions' (see the crate documentation): with a sole
//! planted, the torso's pitch is −(θh + θk + θa) and its roll −(θhr + θar), so a positive
//! correction of any of these joints rotates a forward- (right-) leaning torso back — positive
//! gains restore. Roll corrections are rotations about the torso's +X on both legs (not
//! mirrored), as XM's sway is.
//!
//! ```
//! use gait::balance::{Balance, BalanceState};
//! let b = Balance { ankle_pitch: [0.5, 0.05], ..Balance::default() };
//! let mut state = BalanceState::new(b);
//! let upright = [1.0, 0.0, 0.0, 0.0];
//! let mut cmd = [0.0; gait::NUM_GAIT_JOINTS];
//! state.apply(upright, [0.0; 3], &mut cmd); // the first call takes the reference tilt
//! assert_eq!(cmd, [0.0; gait::NUM_GAIT_JOINTS]);
//! let h = 0.05f64; // leaning forward by 0.1 rad
//! state.apply([h.cos(), 0.0, h.sin(), 0.0], [0.0; 3], &mut cmd);
//! assert!(cmd[2] > 0.0 && cmd[8] > 0.0); // both ankles push the toes down
//! ```

use crate::tfs::JointTargets;
use serde::{Deserialize, Serialize};

/// The gains of balance feedback: each joint's [kp (rad per rad of tilt), kd (rad per rad/s)],
/// and the largest correction of any joint (rad).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Balance {
    /// Ankle pitch from the torso's pitch error and rate.
    pub ankle_pitch: [f64; 2],
    /// Hip pitch from the torso's pitch error and rate.
    pub hip_pitch: [f64; 2],
    /// Ankle roll from the torso's roll error and rate.
    pub ankle_roll: [f64; 2],
    /// Hip roll from the torso's roll error and rate.
    pub hip_roll: [f64; 2],
    /// The saturation of every correction (rad); 0 takes [`DEFAULT_LIMIT`].
    pub limit: f64,
}

/// The saturation when a file gives none (rad).
pub const DEFAULT_LIMIT: f64 = 0.2;

/// The largest gain a file may give (rad per rad, rad per rad/s).
pub const MAX_GAIN: f64 = 10.0;

impl Balance {
    /// Checks every gain (finite, |k| ≤ [`MAX_GAIN`]) and the limit (in [0, 1] rad); the message
    /// names the field.
    pub fn check(&self) -> Result<(), String> {
        for (name, [kp, kd]) in [
            ("ankle_pitch", self.ankle_pitch),
            ("hip_pitch", self.hip_pitch),
            ("ankle_roll", self.ankle_roll),
            ("hip_roll", self.hip_roll),
        ] {
            for (i, k) in [kp, kd].into_iter().enumerate() {
                if !(k.is_finite() && k.abs() <= MAX_GAIN) {
                    return Err(format!(
                        "balance.{name}[{i}] = {k}: must be a number in [-{MAX_GAIN}, {MAX_GAIN}]"
                    ));
                }
            }
        }
        if !(self.limit.is_finite() && (0.0..=1.0).contains(&self.limit)) {
            return Err(format!(
                "balance.limit = {}: must be a number in [0, 1] rad (0: {DEFAULT_LIMIT})",
                self.limit
            ));
        }
        Ok(())
    }

    /// The saturation in force.
    pub fn saturation(&self) -> f64 {
        if self.limit > 0.0 {
            self.limit
        } else {
            DEFAULT_LIMIT
        }
    }
}

/// The gains an optimization tunes with the pattern (`tfswalk optimize --tune-balance`), in the
/// order they follow the model's parameters in the search vector: each joint's kp then kd.
pub const TUNED: [&str; 8] = [
    "ankle_pitch.kp",
    "ankle_pitch.kd",
    "hip_pitch.kp",
    "hip_pitch.kd",
    "ankle_roll.kp",
    "ankle_roll.kd",
    "hip_roll.kp",
    "hip_roll.kd",
];

/// The search box of each tuned gain: kp in [0, 1] rad per rad, kd in [0, 0.1] rad per rad/s
/// (the restoring signs only).
pub const TUNED_BOUNDS: [[f64; 2]; 8] = [
    [0.0, 1.0],
    [0.0, 0.1],
    [0.0, 1.0],
    [0.0, 0.1],
    [0.0, 1.0],
    [0.0, 0.1],
    [0.0, 1.0],
    [0.0, 0.1],
];

impl Balance {
    /// The tuned gains as a vector in [`TUNED`]'s order.
    pub fn to_vector(&self) -> [f64; 8] {
        let [a, h, r, s] = [
            self.ankle_pitch,
            self.hip_pitch,
            self.ankle_roll,
            self.hip_roll,
        ];
        [a[0], a[1], h[0], h[1], r[0], r[1], s[0], s[1]]
    }

    /// These settings (their limit) with the gains of `v`, in [`TUNED`]'s order.
    pub fn with_vector(&self, v: &[f64]) -> Balance {
        Balance {
            ankle_pitch: [v[0], v[1]],
            hip_pitch: [v[2], v[3]],
            ankle_roll: [v[4], v[5]],
            hip_roll: [v[6], v[7]],
            limit: self.limit,
        }
    }
}

/// The torso's (roll, pitch), rad, of its orientation quaternion (w, x, y, z), heading removed.
pub fn tilt([w, x, y, z]: [f64; 4]) -> [f64; 2] {
    // The world's up axis in the torso frame: the third row of the rotation matrix.
    let ux = 2.0 * (x * z - w * y);
    let uy = 2.0 * (y * z + w * x);
    let uz = 1.0 - 2.0 * (x * x + y * y);
    [uy.atan2(uz), (-ux).atan2(uz)]
}

/// The corrections of one control period (rad, both legs alike).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Corrections {
    /// Added to both ankle pitches.
    pub ankle_pitch: f64,
    /// Added to both hip pitches.
    pub hip_pitch: f64,
    /// Added to both ankle rolls (about the torso's +X).
    pub ankle_roll: f64,
    /// Added to both hip rolls (about the torso's +X).
    pub hip_roll: f64,
}

/// Balance feedback during one walk: the gains and the reference tilt (taken at the first update,
/// when walking begins).
#[derive(Debug, Clone, Copy)]
pub struct BalanceState {
    balance: Balance,
    reference: Option<[f64; 2]>,
}

impl BalanceState {
    /// Feedback with `balance`'s gains.
    pub fn new(balance: Balance) -> BalanceState {
        BalanceState {
            balance,
            reference: None,
        }
    }

    /// Feedback for `gait`'s balance option, if it has one.
    pub fn of(gait: &crate::Gait) -> Option<BalanceState> {
        gait.balance.map(BalanceState::new)
    }

    /// The corrections for the torso's orientation `quat` (w, x, y, z) and angular rate `gyro`
    /// (rad/s, torso frame).
    pub fn corrections(&mut self, quat: [f64; 4], gyro: [f64; 3]) -> Corrections {
        let now = tilt(quat);
        let reference = *self.reference.get_or_insert(now);
        let e = [now[0] - reference[0], now[1] - reference[1]];
        let limit = self.balance.saturation();
        let term =
            |[kp, kd]: [f64; 2], e: f64, rate: f64| (kp * e + kd * rate).clamp(-limit, limit);
        let b = &self.balance;
        Corrections {
            ankle_pitch: term(b.ankle_pitch, e[1], gyro[1]),
            hip_pitch: term(b.hip_pitch, e[1], gyro[1]),
            ankle_roll: term(b.ankle_roll, e[0], gyro[0]),
            hip_roll: term(b.hip_roll, e[0], gyro[0]),
        }
    }

    /// Adds the corrections for `quat` and `gyro` to the targets `cmd`.
    pub fn apply(&mut self, quat: [f64; 4], gyro: [f64; 3], cmd: &mut JointTargets) {
        let c = self.corrections(quat, gyro);
        for leg in [0, 6] {
            cmd[leg] += c.hip_pitch;
            cmd[leg + 2] += c.ankle_pitch;
            cmd[leg + 3] += c.hip_roll;
            cmd[leg + 4] += c.ankle_roll;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotation of `a` rad about the unit axis `axis`.
    fn rot(axis: [f64; 3], a: f64) -> [f64; 4] {
        let (s, c) = (a / 2.0).sin_cos();
        [c, axis[0] * s, axis[1] * s, axis[2] * s]
    }

    fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        let [aw, ax, ay, az] = a;
        let [bw, bx, by, bz] = b;
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    }

    #[test]
    fn tilt_is_roll_and_pitch_whatever_the_heading() {
        let [r, p] = tilt(rot([0.0, 1.0, 0.0], 0.2));
        assert!(r.abs() < 1e-12 && (p - 0.2).abs() < 1e-12);
        let [r, p] = tilt(rot([1.0, 0.0, 0.0], -0.1));
        assert!((r + 0.1).abs() < 1e-12 && p.abs() < 1e-12);
        // Heading first, then a lean in the torso's frame: the same tilt.
        let q = mul(rot([0.0, 0.0, 1.0], 2.0), rot([0.0, 1.0, 0.0], 0.15));
        let [r, p] = tilt(q);
        assert!(r.abs() < 1e-12 && (p - 0.15).abs() < 1e-12, "{r} {p}");
    }

    #[test]
    fn each_term_responds_in_the_restoring_direction_and_saturates() {
        let b = Balance {
            ankle_pitch: [1.0, 0.1],
            hip_pitch: [0.5, 0.0],
            ankle_roll: [1.0, 0.1],
            hip_roll: [0.5, 0.0],
            limit: 0.05,
        };
        let mut s = BalanceState::new(b);
        let upright = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(s.corrections(upright, [0.0; 3]), Corrections::default());
        // Leaning forward: ankle and hip pitch corrections positive (they rotate the torso back
        // with the sole planted: its pitch is −(θh + θk + θa)).
        let c = s.corrections(rot([0.0, 1.0, 0.0], 0.04), [0.0; 3]);
        assert!((c.ankle_pitch - 0.04).abs() < 1e-12 && (c.hip_pitch - 0.02).abs() < 1e-12);
        assert_eq!((c.ankle_roll, c.hip_roll), (0.0, 0.0));
        // Leaning backwards, and a backward pitch rate: negative.
        let c = s.corrections(rot([0.0, 1.0, 0.0], -0.01), [0.0, -0.2, 0.0]);
        assert!((c.ankle_pitch + 0.03).abs() < 1e-12, "{c:?}");
        // Leaning right (roll > 0): positive roll corrections, saturated at the limit.
        let c = s.corrections(rot([1.0, 0.0, 0.0], 0.3), [0.0; 3]);
        assert_eq!((c.ankle_roll, c.hip_roll), (0.05, 0.05));
        // The targets: both legs, hip pitch 0, ankle pitch 2, hip roll 3, ankle roll 4.
        let mut cmd = [0.0; crate::NUM_GAIT_JOINTS];
        s.apply(rot([0.0, 1.0, 0.0], 0.04), [0.0; 3], &mut cmd);
        for leg in [0, 6] {
            assert!((cmd[leg + 2] - 0.04).abs() < 1e-12 && (cmd[leg] - 0.02).abs() < 1e-12);
            assert_eq!((cmd[leg + 1], cmd[leg + 5]), (0.0, 0.0));
        }
    }

    #[test]
    fn the_reference_is_the_tilt_when_walking_begins() {
        let mut s = BalanceState::new(Balance {
            ankle_pitch: [1.0, 0.0],
            ..Balance::default()
        });
        let lean = rot([0.0, 1.0, 0.0], 0.1);
        assert_eq!(s.corrections(lean, [0.0; 3]).ankle_pitch, 0.0);
        let more = rot([0.0, 1.0, 0.0], 0.13);
        assert!((s.corrections(more, [0.0; 3]).ankle_pitch - 0.03).abs() < 1e-12);
    }

    #[test]
    fn the_tuned_vector_round_trips() {
        let b = Balance {
            ankle_pitch: [0.1, 0.01],
            hip_pitch: [0.2, 0.02],
            ankle_roll: [0.3, 0.03],
            hip_roll: [0.4, 0.04],
            limit: 0.1,
        };
        assert_eq!(
            Balance::default().with_vector(&b.to_vector()),
            Balance { limit: 0.0, ..b }
        );
        assert_eq!(b.with_vector(&b.to_vector()), b);
        assert_eq!(TUNED.len(), TUNED_BOUNDS.len());
    }

    #[test]
    fn bad_gains_are_named() {
        let mut b = Balance::default();
        b.check().unwrap();
        b.hip_roll[1] = f64::NAN;
        assert_eq!(
            b.check().unwrap_err(),
            "balance.hip_roll[1] = NaN: must be a number in [-10, 10]"
        );
        b.hip_roll[1] = 0.0;
        b.limit = 2.0;
        assert!(b.check().unwrap_err().starts_with("balance.limit = 2"));
        assert_eq!(Balance::default().saturation(), DEFAULT_LIMIT);
    }
}
