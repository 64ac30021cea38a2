//! The TFS equations (SPEC.md §2: eq. 1, 2, 5, 6), the start-up (settling and amplitude ramp) and the
//! joint targets as pure functions of time. Sign conventions: see the crate documentation.

use crate::model::{Model, Param, Params};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// The joints a gait drives. Every other joint of a robot stays at its rest angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitJoint {
    /// Left hip pitch.
    LeftHipPitch,
    /// Left knee (pitch).
    LeftKnee,
    /// Left ankle pitch.
    LeftAnklePitch,
    /// Left hip roll.
    LeftHipRoll,
    /// Left ankle roll.
    LeftAnkleRoll,
    /// Left shoulder pitch.
    LeftShoulderPitch,
    /// Right hip pitch.
    RightHipPitch,
    /// Right knee (pitch).
    RightKnee,
    /// Right ankle pitch.
    RightAnklePitch,
    /// Right hip roll.
    RightHipRoll,
    /// Right ankle roll.
    RightAnkleRoll,
    /// Right shoulder pitch.
    RightShoulderPitch,
    /// Left hip yaw: a rotation of the leg about the torso's +Z (toes to the left when
    /// positive), not mirrored. The straight walks hold it at 0; the commanded walk turns with
    /// it. Optional: a robot without one leaves it unmapped.
    LeftHipYaw,
    /// Right hip yaw (about +Z, like the left's).
    RightHipYaw,
}

/// Number of gait joints.
pub const NUM_GAIT_JOINTS: usize = 14;

/// All gait joints, in the order of [`JointTargets`] and of CSV columns.
pub const GAIT_JOINTS: [GaitJoint; NUM_GAIT_JOINTS] = [
    GaitJoint::LeftHipPitch,
    GaitJoint::LeftKnee,
    GaitJoint::LeftAnklePitch,
    GaitJoint::LeftHipRoll,
    GaitJoint::LeftAnkleRoll,
    GaitJoint::LeftShoulderPitch,
    GaitJoint::RightHipPitch,
    GaitJoint::RightKnee,
    GaitJoint::RightAnklePitch,
    GaitJoint::RightHipRoll,
    GaitJoint::RightAnkleRoll,
    GaitJoint::RightShoulderPitch,
    GaitJoint::LeftHipYaw,
    GaitJoint::RightHipYaw,
];

/// The joints the straight walks (the paper's models) drive: every gait joint but the optional
/// hip yaws, which they hold at 0. The columns of a straight walk's tables (`gait sample`,
/// `export`), in [`JointTargets`] order (the first twelve).
pub const WALK_JOINTS: [GaitJoint; 12] = {
    let mut out = [GaitJoint::LeftHipPitch; 12];
    let mut i = 0;
    while i < 12 {
        out[i] = GAIT_JOINTS[i];
        i += 1;
    }
    out
};

/// The targets of the straight walks' joints in `q` ([`WALK_JOINTS`]: the first twelve), what
/// a straight walk's tables hold.
pub fn walk_targets(q: &JointTargets) -> &[f64] {
    &q[..WALK_JOINTS.len()]
}

impl GaitJoint {
    /// The joint's name, e.g. `left_hip_pitch`.
    pub fn name(self) -> &'static str {
        match self {
            GaitJoint::LeftHipPitch => "left_hip_pitch",
            GaitJoint::LeftKnee => "left_knee",
            GaitJoint::LeftAnklePitch => "left_ankle_pitch",
            GaitJoint::LeftHipRoll => "left_hip_roll",
            GaitJoint::LeftAnkleRoll => "left_ankle_roll",
            GaitJoint::LeftShoulderPitch => "left_shoulder_pitch",
            GaitJoint::RightHipPitch => "right_hip_pitch",
            GaitJoint::RightKnee => "right_knee",
            GaitJoint::RightAnklePitch => "right_ankle_pitch",
            GaitJoint::RightHipRoll => "right_hip_roll",
            GaitJoint::RightAnkleRoll => "right_ankle_roll",
            GaitJoint::RightShoulderPitch => "right_shoulder_pitch",
            GaitJoint::LeftHipYaw => "left_hip_yaw",
            GaitJoint::RightHipYaw => "right_hip_yaw",
        }
    }

    /// Looks a joint up by its name.
    pub fn from_name(name: &str) -> Option<GaitJoint> {
        GAIT_JOINTS.into_iter().find(|j| j.name() == name)
    }

    /// Whether a robot may leave this joint unmapped without saying so (the hip yaws: a robot
    /// without them turns by a differential stride).
    pub fn optional(self) -> bool {
        matches!(self, GaitJoint::LeftHipYaw | GaitJoint::RightHipYaw)
    }

    /// The index of this joint in [`JointTargets`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for GaitJoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Target angles (rad) of the gait joints, indexed by [`GaitJoint::index`].
pub type JointTargets = [f64; NUM_GAIT_JOINTS];

/// Which knee equation to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KneeVariant {
    /// Eq. 2 as printed: Ok + C·sin(2π(t − t2)/T) on I1, Ok on I2. It jumps at t = kT + T/2 (from
    /// Ok + C·sin(2π(1/2 − τ)) to Ok) and at t = kT (from Ok to Ok − C·sin(2πτ)), and dips below Ok
    /// before t2. The reference model; a robot's servo model smooths the steps.
    #[default]
    Paper,
    /// A smooth reading offered beside the paper's: the knee's active half-period starts at t2,
    /// θk = Ok + C·sin(2π(t − t2)/T) on [kT + t2, kT + t2 + T/2) and Ok elsewhere — a positive
    /// half-sine that starts and ends at Ok, continuous everywhere.
    Smooth,
}

impl KneeVariant {
    /// `paper` or `smooth`.
    pub fn name(self) -> &'static str {
        match self {
            KneeVariant::Paper => "paper",
            KneeVariant::Smooth => "smooth",
        }
    }
}

impl FromStr for KneeVariant {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(KneeVariant::Paper),
            "smooth" => Ok(KneeVariant::Smooth),
            _ => Err(format!(
                "unknown knee variant '{s}' (expected paper or smooth)"
            )),
        }
    }
}

/// Steps (half-periods) of the paper's start-up amplitude ramp.
pub const PAPER_RAMP_STEPS: f64 = 3.0;

/// The start-up heuristic: settle into the initial posture, then ramp the amplitudes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StartUp {
    /// Length of the settling phase before walking (s). Paper: 1.5 s.
    pub settle_s: f64,
    /// Part of the settling phase spent moving from the rest pose to the initial posture (s); the
    /// robot then holds the posture for the rest of the settling phase. Default 1.0 s (a cosine blend).
    pub move_s: f64,
    /// Number of steps (half-periods) over which every amplitude rises linearly from 0. Paper: 3.
    pub ramp_steps: f64,
}

impl Default for StartUp {
    fn default() -> Self {
        StartUp {
            settle_s: 1.5,
            move_s: 1.0,
            ramp_steps: PAPER_RAMP_STEPS,
        }
    }
}

/// A walk: a model, its parameters and the start-up. Cheap to copy; every method is pure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// The walking model.
    pub model: Model,
    /// Its parameters (unused ones are ignored).
    pub params: Params,
    /// Which knee equation.
    pub knee: KneeVariant,
    /// Settling and amplitude ramp.
    pub startup: StartUp,
    /// Closed-loop heading hold (this project's, beside the paper's open-loop walk; see
    /// [`crate::steer`]); `None` plays the pattern open-loop, as the paper does.
    #[serde(default)]
    pub heading: Option<crate::steer::HeadingHold>,
    /// Balance feedback from the torso's tilt and rate (this project's; see [`crate::balance`]);
    /// `None`: none, as the paper.
    #[serde(default)]
    pub balance: Option<crate::balance::Balance>,
    /// Step timing from foot contact (this project's; see [`crate::timing`]); `None`: the
    /// pattern's clock is the walk's, as the paper.
    #[serde(default)]
    pub timing: Option<crate::timing::StepTiming>,
    /// The speed servo (this project's; see [`crate::pace`]); `None`: the stride as learned.
    #[serde(default)]
    pub pace: Option<crate::pace::SpeedServo>,
    /// The sidestep term (this project's; see [`crate::sidestep`]); `None`: none, as the paper.
    #[serde(default)]
    pub sidestep: Option<crate::sidestep::Sidestep>,
}

/// The left leg's and arm's angles at one phase (before mirroring).
struct Side {
    hip_pitch: f64,
    knee: f64,
    /// Ankle pitch beyond the parallel-sole rule (XM's Ps, Pc; 0 otherwise).
    ankle_pitch: f64,
    hip_roll: f64,
    /// Lateral sway (XM's Ss, Sc; 0 otherwise): added to the hip roll and counter-rotated at the ankle
    /// like it, but the same raw value on both legs, so both legs lean the same way.
    sway: f64,
    shoulder: f64,
}

impl Gait {
    /// A gait with the paper's knee and start-up.
    pub fn new(model: Model, params: Params) -> Gait {
        Gait {
            model,
            params,
            knee: KneeVariant::Paper,
            startup: StartUp::default(),
            heading: None,
            balance: None,
            timing: None,
            pace: None,
            sidestep: None,
        }
    }

    /// The walking period T (s).
    pub fn period(&self) -> f64 {
        self.params.get(Param::T)
    }

    /// How long the start-up amplitude ramp lasts (s): its steps of half a period each.
    pub fn ramp_seconds(&self) -> f64 {
        self.startup.ramp_steps * self.period() / 2.0
    }

    /// The amplitude factor at time `t` after the start of walking: rises linearly from 0 at t = 0
    /// to 1 at t = ramp_steps·T/2 (1.5 periods for the paper's three steps), 1 afterwards.
    pub fn ramp(&self, t: f64) -> f64 {
        let len = self.ramp_seconds();
        if len <= 0.0 {
            1.0
        } else {
            (t / len).clamp(0.0, 1.0)
        }
    }

    fn side(&self, phase: f64, scale: f64) -> Side {
        let p = &self.params;
        let period = self.period();
        let w = 2.0 * PI / period;
        let s = (w * phase).sin();
        let first_half = phase < period / 2.0;
        // eq. 1
        let hip_amp = if first_half {
            p.get(Param::A)
        } else {
            p.get(Param::B)
        };
        let hip_pitch = p.get(Param::Oh) + scale * hip_amp * s;
        // XM's extra Fourier terms (zero for SM, AM, CM)
        let xm = |sin: Param, cos: Param, k: f64| {
            if self.model.has(sin) {
                scale * (p.get(sin) * (k * w * phase).sin() + p.get(cos) * (k * w * phase).cos())
            } else {
                0.0
            }
        };
        let hip_pitch = hip_pitch
            + xm(Param::H2s, Param::H2c, 2.0)
            + if self.model.has(Param::Hc) {
                scale * p.get(Param::Hc) * (w * phase).cos()
            } else {
                0.0
            };
        let ankle_pitch = xm(Param::Ps, Param::Pc, 1.0);
        let sway = xm(Param::Ss, Param::Sc, 1.0);
        // eq. 2 (or the smooth reading)
        let t2 = p.get(Param::Tau) * period;
        let c = scale * p.get(Param::C);
        let knee = p.get(Param::Ok)
            + match self.knee {
                KneeVariant::Paper if first_half => c * (w * (phase - t2)).sin(),
                KneeVariant::Paper => 0.0,
                KneeVariant::Smooth => {
                    let q = (phase - t2).rem_euclid(period);
                    if q < period / 2.0 {
                        c * (w * q).sin()
                    } else {
                        0.0
                    }
                }
            };
        // eq. 5: the arm swings against the leg of the same side
        let shoulder = if !self.model.has(Param::Dp) {
            0.0
        } else {
            let d = if first_half {
                p.get(Param::Dm)
            } else {
                p.get(Param::Dp)
            };
            -scale * d * s
        };
        // eq. 6
        let hip_roll = if self.model.has(Param::E) && first_half {
            scale * p.get(Param::E) * s
        } else {
            0.0
        };
        Side {
            hip_pitch,
            knee,
            ankle_pitch,
            hip_roll,
            sway,
            shoulder,
        }
    }

    /// Joint targets at time `t` (s) after the start of walking, amplitudes scaled by `scale`
    /// (the ramp is not applied). `t` may be negative; the functions are periodic.
    pub fn targets_scaled(&self, t: f64, scale: f64) -> JointTargets {
        let period = self.period();
        let left = self.side(t.rem_euclid(period), scale);
        let right = self.side((t + period / 2.0).rem_euclid(period), scale);
        let mut out = [0.0; NUM_GAIT_JOINTS];
        for (offset, side, mirror) in [(0, left, 1.0), (6, right, -1.0)] {
            out[offset] = side.hip_pitch;
            out[offset + 1] = side.knee;
            out[offset + 2] = -(side.hip_pitch + side.knee) + side.ankle_pitch;
            // The sway is mirrored like E; a full-period term, half a period later on the right it
            // has changed sign, so after the mirror both legs have the same raw value (lean alike).
            let roll = mirror * (side.hip_roll + side.sway);
            out[offset + 3] = roll;
            out[offset + 4] = -roll;
            out[offset + 5] = side.shoulder;
        }
        if let Some(step) = &self.sidestep {
            step.apply(self, t, scale, &mut out);
        }
        out
    }

    /// Joint targets at time `t` (s) after the start of walking, with the start-up ramp applied.
    /// Before walking (t < 0) this is the initial posture.
    pub fn targets(&self, t: f64) -> JointTargets {
        self.targets_scaled(t, self.ramp(t))
    }

    /// The targets sampled at `rate` Hz from t = 0 to `duration` s (the last sample at or before
    /// `duration`): each sample's time and its targets, in [`GAIT_JOINTS`] order.
    pub fn sample(&self, duration: f64, rate: f64) -> Vec<(f64, JointTargets)> {
        let n = (duration * rate + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| {
                let t = i as f64 / rate;
                (t, self.targets(t))
            })
            .collect()
    }

    /// The initial posture: the offsets, with ankles keeping the soles parallel to the torso.
    pub fn initial_posture(&self) -> JointTargets {
        self.targets_scaled(0.0, 0.0)
    }

    /// Targets during settling, `t` seconds after the experiment starts (0 ≤ t ≤ settle_s): a cosine
    /// blend from `rest` to the initial posture over `move_s`, then hold.
    pub fn settling_targets(&self, rest: &JointTargets, t: f64) -> JointTargets {
        let init = self.initial_posture();
        let u = if self.startup.move_s > 0.0 {
            (t / self.startup.move_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let w = 0.5 - 0.5 * (PI * u).cos();
        let mut out = [0.0; NUM_GAIT_JOINTS];
        for i in 0..NUM_GAIT_JOINTS {
            out[i] = rest[i] + w * (init[i] - rest[i]);
        }
        out
    }

    /// Targets at time `t` since the experiment started: settling for `settle_s`, then walking.
    pub fn command(&self, rest: &JointTargets, t: f64) -> JointTargets {
        if t < self.startup.settle_s {
            self.settling_targets(rest, t)
        } else {
            self.targets(t - self.startup.settle_s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset;

    /// Table 6's CM + PSO set with eq. 2 as printed.
    fn cm() -> Gait {
        let mut g = preset("paper:robonova-cm-pso").unwrap().gait();
        g.knee = KneeVariant::Paper;
        g
    }

    fn close(a: &JointTargets, b: &JointTargets, tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn periodic_after_the_ramp() {
        for name in [
            "paper:robonova-cm-pso",
            "paper:nao-sm-pso",
            "paper:robonova-am-ga",
        ] {
            let g = preset(name).unwrap().gait();
            let t0 = 1.5 * g.period() + 0.0123;
            for k in 0..40 {
                let t = t0 + k as f64 * 0.0371;
                assert!(
                    close(&g.targets(t), &g.targets(t + g.period()), 1e-9),
                    "{name} t={t}"
                );
                assert!(close(&g.targets(t), &g.targets(t + 3.0 * g.period()), 1e-9));
            }
        }
    }

    #[test]
    fn right_side_is_left_shifted_by_half_a_period_with_rolls_mirrored() {
        let g = cm();
        let half = g.period() / 2.0;
        for k in 0..50 {
            let t = 0.013 + k as f64 * 0.0537;
            let now = g.targets_scaled(t, 1.0);
            let later = g.targets_scaled(t + half, 1.0);
            for i in 0..6 {
                let sign = if i == 3 || i == 4 { -1.0 } else { 1.0 };
                assert!(
                    (now[6 + i] - sign * later[i]).abs() < 1e-12,
                    "joint {i} t {t}"
                );
            }
        }
    }

    #[test]
    fn hip_and_shoulder_continuous_at_half_period_boundaries() {
        let g = cm();
        let period = g.period();
        let eps = 1e-9;
        for k in 0..4 {
            for boundary in [k as f64 * period, k as f64 * period + period / 2.0] {
                let a = g.targets_scaled(boundary - eps, 1.0);
                let b = g.targets_scaled(boundary + eps, 1.0);
                for j in [
                    GaitJoint::LeftHipPitch,
                    GaitJoint::LeftShoulderPitch,
                    GaitJoint::LeftHipRoll,
                    GaitJoint::RightHipPitch,
                    GaitJoint::RightShoulderPitch,
                ] {
                    assert!(
                        (a[j.index()] - b[j.index()]).abs() < 1e-6,
                        "{j} at {boundary}"
                    );
                }
            }
        }
    }

    #[test]
    fn paper_knee_jumps_at_half_period_by_the_documented_amount() {
        let g = cm();
        let p = g.params;
        let period = g.period();
        let eps = 1e-9;
        let k = GaitJoint::LeftKnee.index();
        let before = g.targets_scaled(period / 2.0 - eps, 1.0)[k];
        let after = g.targets_scaled(period / 2.0 + eps, 1.0)[k];
        let expected =
            p.get(Param::Ok) + p.get(Param::C) * (2.0 * PI * (0.5 - p.get(Param::Tau))).sin();
        assert!((before - expected).abs() < 1e-6);
        assert!((after - p.get(Param::Ok)).abs() < 1e-12);
        assert!((before - after).abs() > 0.1, "the paper's knee jumps");
        // At kT it jumps again, from Ok down to Ok − C·sin(2πτ) (below Ok until t2).
        let a = g.targets_scaled(period - eps, 1.0)[k];
        let b = g.targets_scaled(period + eps, 1.0)[k];
        assert!((a - p.get(Param::Ok)).abs() < 1e-12);
        let dip = p.get(Param::Ok) - p.get(Param::C) * (2.0 * PI * p.get(Param::Tau)).sin();
        assert!((b - dip).abs() < 1e-6);
        // Continuous everywhere inside I1.
        let t2 = p.get(Param::Tau) * period;
        let x = g.targets_scaled(t2 - eps, 1.0)[k];
        let y = g.targets_scaled(t2 + eps, 1.0)[k];
        assert!((x - y).abs() < 1e-6 && (x - p.get(Param::Ok)).abs() < 1e-6);
    }

    #[test]
    fn smooth_knee_is_continuous_and_never_below_ok() {
        let mut g = cm();
        g.knee = KneeVariant::Smooth;
        let ok = g.params.get(Param::Ok);
        let k = GaitJoint::LeftKnee.index();
        let n = 2000;
        let dt = g.period() / n as f64;
        let mut prev = g.targets_scaled(0.0, 1.0)[k];
        for i in 1..=2 * n {
            let v = g.targets_scaled(i as f64 * dt, 1.0)[k];
            assert!(v >= ok - 1e-12);
            assert!(
                (v - prev).abs()
                    < 2.0 * PI * g.params.get(Param::C) * dt / g.period() * 1.01 + 1e-12
            );
            prev = v;
        }
    }

    #[test]
    fn ankle_pitch_keeps_sole_parallel_and_ankle_roll_counters_hip_roll() {
        let g = cm();
        for i in 0..100 {
            let q = g.targets(i as f64 * 0.047);
            for off in [0, 6] {
                assert!((q[off] + q[off + 1] + q[off + 2]).abs() < 1e-12);
                assert!((q[off + 3] + q[off + 4]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn ramp_values_at_start_middle_and_end() {
        let g = cm();
        let period = g.period();
        assert_eq!(g.ramp(0.0), 0.0);
        assert!((g.ramp(0.75 * period) - 0.5).abs() < 1e-12);
        assert!((g.ramp(1.5 * period) - 1.0).abs() < 1e-12);
        assert_eq!(g.ramp(10.0), 1.0);
        assert_eq!(g.ramp(-1.0), 0.0);
        // At t = 0 the targets are the initial posture.
        assert!(close(&g.targets(0.0), &g.initial_posture(), 1e-12));
        // Half-way through the ramp, every deviation from the posture is half the nominal one.
        let t = 0.75 * period;
        let (half, full, init) = (g.targets(t), g.targets_scaled(t, 1.0), g.initial_posture());
        for i in [0, 3, 5, 6, 9, 11] {
            assert!(((half[i] - init[i]) - 0.5 * (full[i] - init[i])).abs() < 1e-12);
        }
    }

    #[test]
    fn sm_moves_no_arm_or_roll_and_am_no_roll() {
        let sm = preset("paper:robonova-sm-pso").unwrap().gait();
        let am = preset("paper:robonova-am-pso").unwrap().gait();
        for i in 0..50 {
            let t = i as f64 * 0.05;
            let q = sm.targets(t);
            assert_eq!([q[3], q[4], q[5], q[9], q[10], q[11]], [0.0; 6]);
            let q = am.targets(t);
            assert_eq!([q[3], q[4], q[9], q[10]], [0.0; 4]);
        }
    }

    #[test]
    fn settling_blends_from_rest_to_initial_posture() {
        let g = cm();
        let rest = [0.0; NUM_GAIT_JOINTS];
        assert!(close(&g.command(&rest, 0.0), &rest, 1e-12));
        assert!(close(&g.command(&rest, 1.2), &g.initial_posture(), 1e-12));
        assert!(close(&g.command(&rest, 1.5), &g.targets(0.0), 1e-12));
        assert!(close(&g.command(&rest, 2.0), &g.targets(0.5), 1e-12));
    }

    /// `cm()` as an XM walk with the extra terms set as given.
    fn xm(terms: &[(Param, f64)]) -> Gait {
        let mut g = cm();
        g.model = Model::Xm;
        for (p, v) in terms {
            g.params.set(*p, *v);
        }
        g
    }

    #[test]
    fn xm_with_zero_terms_moves_exactly_as_cm() {
        let (c, x) = (cm(), xm(&[]));
        for k in 0..200 {
            let t = -0.5 + k as f64 * 0.0173;
            assert_eq!(c.targets(t), x.targets(t), "t {t}");
        }
    }

    #[test]
    fn each_xm_term_moves_only_its_joints() {
        let base = cm();
        let idx = |j: GaitJoint| j.index();
        let (lh, la, lr, lar) = (
            idx(GaitJoint::LeftHipPitch),
            idx(GaitJoint::LeftAnklePitch),
            idx(GaitJoint::LeftHipRoll),
            idx(GaitJoint::LeftAnkleRoll),
        );
        let (rh, ra, rr, rar) = (
            idx(GaitJoint::RightHipPitch),
            idx(GaitJoint::RightAnklePitch),
            idx(GaitJoint::RightHipRoll),
            idx(GaitJoint::RightAnkleRoll),
        );
        let w = 2.0 * PI / base.period();
        for k in 0..40 {
            let t = 0.011 + k as f64 * 0.0291;
            let b = base.targets_scaled(t, 0.5);
            let diff = |g: Gait| {
                let x = g.targets_scaled(t, 0.5);
                let mut d = [0.0; NUM_GAIT_JOINTS];
                for i in 0..NUM_GAIT_JOINTS {
                    d[i] = x[i] - b[i];
                }
                d
            };
            let only = |d: &JointTargets, joints: &[usize]| {
                (0..NUM_GAIT_JOINTS).all(|i| joints.contains(&i) || d[i].abs() < 1e-12)
            };
            // Hip terms: the hip pitch, with the ankle keeping the sole parallel.
            let d = diff(xm(&[(Param::Hc, 0.1)]));
            assert!(only(&d, &[lh, la, rh, ra]));
            assert!((d[lh] - 0.5 * 0.1 * (w * t).cos()).abs() < 1e-12);
            assert!((d[la] + d[lh]).abs() < 1e-12);
            let d = diff(xm(&[(Param::H2s, 0.1), (Param::H2c, -0.05)]));
            let h2 = 0.5 * (0.1 * (2.0 * w * t).sin() - 0.05 * (2.0 * w * t).cos());
            assert!(only(&d, &[lh, la, rh, ra]) && (d[lh] - h2).abs() < 1e-12);
            // The second harmonic repeats every half period, so both legs get the same.
            assert!((d[rh] - h2).abs() < 1e-12);
            // Ankle terms: the ankle pitch alone.
            let d = diff(xm(&[(Param::Ps, 0.1), (Param::Pc, 0.04)]));
            assert!(only(&d, &[la, ra]));
            assert!((d[la] - 0.5 * (0.1 * (w * t).sin() + 0.04 * (w * t).cos())).abs() < 1e-12);
            assert!(
                (d[ra] + d[la]).abs() < 1e-12,
                "the right leg half a period later"
            );
            // Sway: both hip rolls the same raw value, ankle rolls counter-rotating.
            let d = diff(xm(&[(Param::Ss, 0.05), (Param::Sc, 0.02)]));
            let s = 0.5 * (0.05 * (w * t).sin() + 0.02 * (w * t).cos());
            assert!(only(&d, &[lr, lar, rr, rar]));
            assert!((d[lr] - s).abs() < 1e-12 && (d[rr] - s).abs() < 1e-12);
            assert!((d[lar] + s).abs() < 1e-12 && (d[rar] + s).abs() < 1e-12);
        }
    }

    #[test]
    fn xm_terms_ramp_and_scale_like_amplitudes() {
        let g = xm(&[(Param::Ps, 0.1), (Param::Ss, 0.05), (Param::Hc, 0.1)]);
        assert_eq!(g.targets(0.0), g.initial_posture());
        let half = g.params.scale_amplitudes(0.5);
        for p in [Param::Ps, Param::Ss, Param::Hc] {
            assert_eq!(half.get(p), 0.5 * g.params.get(p));
        }
    }
}
