//! The commanded (omnidirectional) walk: a straight TFS walk whose terms a command sets.
//!
//! A command c = (vx, vy, ωz) — forward and sideways speed (m/s, robot frame) and turning rate
//! (rad/s, counter-clockwise) — becomes three scales of the straight walk's terms (this project's,
//! beside the paper's straight walk):
//!
//! * **stride** s_x: the hip pitch swing about Oh times s_x, the ankle keeping the sole
//!   parallel, the arms' swing alike. A walk stepping with no swing (s_x = 0) drifts (the
//!   robots here drift backwards), so the stride is affine in vx: s_x = z + (1 − z)·vx/forward
//!   for vx ≥ 0 and s_x = z − (z + b)·|vx|/backward for vx < 0, where `stride_zero` z is the
//!   stride that steps in place and `backward_stride` b the (negated) stride of the fastest
//!   backward command; s_x = 1 is the straight walk. With `forward_speeds` (speeds measured at a
//!   quarter, half and three quarters of the way from z to 1) the forward part follows them
//!   instead of being affine.
//! * **turning** s_w = ωz / turn_rate: the left leg's swing times (s_x + k_w·s_w), the right's
//!   times (s_x − k_w·s_w) (as heading hold does, [`crate::steer`]); with s_x = 0 the legs swing
//!   against each other and the robot turns in place.
//!   While turning the stride that steps in place may differ (`turn_stride_zero` z_w: the
//!   stepping stride is z + |s_w|·(z_w − z), so the full forward and backward commands keep
//!   their strides); the T1's walks step in place with no swing and then lean back and fall
//!   when they turn, but turn with half their swing.
//! * **turning by hip yaw** (robots with hip yaw joints): each hip yaw gets
//!   a·s_w·(2·g(q) − 1), g the sidestep's profile below, so the swinging leg's toes turn from −a
//!   to +a while the standing leg's turn from +a to −a, which turns the body on its planted foot:
//!   2a a step, ω ≈ 4a/T (`turn_yaw` a). Each hip roll and ankle roll add `yaw_roll`'s rolls per
//!   rad of yaw, which keep the sole in place and level (a hip yaw turns the leg about the
//!   thigh). The straight walk holds the yaws at 0 (s_w = 0). With `turn_stride_fast` (a
//!   differential stride for turning at the straight walk's stride) turning blends from the
//!   in-place terms to it with the stride's share u of the way from stepping in place to the
//!   straight walk's: k_w·(1 − u) + fast·u, the yaw × (1 − u).
//! * **sidestep** s_y = vy / lateral: each hip roll gets d = s_y·L·g(q), the ankle roll −d (the
//!   sole stays parallel), where q is the leg's time since its knee began to lift and
//!   g = (1 − cos 2πq/T)/2 rises from 0 to 1 while the leg swings and falls back while it stands:
//!   the swing leg reaches out, the stance leg pushes the body after it. Hip roll angles are
//!   rotations about the torso's +X on both legs (not mirrored), so both feet move the same way.
//! * **a learned sideways walk** (`sideways`, optional): a walk of its own that steps left at
//!   the sideways range (learned under the tracking fitness, `tfswalk optimize --command 0,vy,0
//!   --tune-sidestep`: its pattern and its [`crate::sidestep`] term). A sideways command then
//!   blends the joint targets: (1 − |s_y|)·(the terms above, without their sidestep) +
//!   |s_y|·(the sideways walk, mirrored for s_y < 0: its sidestep's roll and yaw negated),
//!   turning by hip yaw among the terms blended (added whole on top, the T1's random course fell
//!   in 8 of 10 trials, blended in 6 of 10, before [`OmniWalk::lateral_limit`]). The two walks
//!   may have different periods; they are played at the same phase, which advances at the
//!   blended period ((1 − |s_y|)·T + |s_y|·T_side), so the blend is continuous in time and in c.
//!   With `sideways_speeds` (the speeds measured at |s_y| = ¼, ½, ¾, the slower way of each)
//!   |s_y| follows them instead of |vy|/lateral ([`OmniSettings::sideways_fraction`]): the T1's
//!   sideways walk, half of it blended in, steps 0.04 m/s, not half of its 0.26 m/s.
//! * **a learned backward walk** (`backward`, optional): a walk of its own that walks backwards
//!   at the backward range (`tfswalk optimize --command -0.45,0,0`). A backward command then
//!   blends the targets alike, (1 − u)·(the terms above stepping in place) + u·(the backward
//!   walk), u = [`OmniSettings::backward_fraction`] of |vx| (with `backward_speeds`, the speeds
//!   measured at u = ¼, ½, ¾, u follows them: the T1's walks backwards at 0.023, 0.085 and
//!   0.188 m/s there, 0.445 m/s whole), at the blended period, and vx changes at
//!   `backward_accel` while either command walks backwards. It sidesteps only below half its
//!   share ([`OmniWalk::lateral_limit`]). Blending the two walks' parameters instead (one
//!   pattern, one knee lift) fell far more: a first T1 walk stopping from its backward range in
//!   15 and 18 of 20 trials in process, against 2 of 20 blending the targets.
//! * **a learned fast walk** (`fast`, optional): a walk of its own that walks forward faster
//!   than the straight walk (`tfswalk optimize ... --init` the straight walk). The straight
//!   walk's speed is then `straight_speed` and the forward range the fast walk's; a forward
//!   command above the straight walk's speed blends the targets, (1 − u)·(the terms above at
//!   the straight walk's stride) + u·(the fast walk), u = (vx − straight_speed)/(forward −
//!   straight_speed), at the blended period, the fast walk turning by the same differential
//!   stride as the terms at speed. Below the straight walk's speed nothing changes: the fast
//!   walk is not blended with stepping in place (the Nao's faster walk as the straight walk
//!   itself, stepping in place under its own stride, fell in 12 of 20 trials of
//!   `courses/sidestep.toml`, 2026-12-18).
//!
//! Every term is affine in c (vx piecewise, at 0 and at the straight walk's speed), so the
//! targets are continuous in c; at c = (straight walk's speed, 0, 0) the walk is the straight
//! walk, bit for bit. A [`Player`] plays a walk under changing commands:
//! a new command is approached at step boundaries (every T/2), each component by at most its
//! acceleration limit × T/2 per step (a walk with `combined` approaches the command scaled down
//! so that its shares of the ranges sum to at most that, [`OmniSettings::combined_limit`]); the
//! zero command lowers every amplitude to the initial
//! posture (standing) at the walk's start-up ramp rate, but not below the stride's share of the
//! way from stepping in place to the straight walk's (or |s_y|, the sidestep's share of its
//! range, or |s_w| turning by hip yaw, if larger; [`OmniWalk::moving_share`]) over
//! [`SLOWING_SHARE`] (capped at 1): a walk at speed first slows its stride (or its sidestep, or
//! its turn) with its legs swinging whole, then lowers them as it comes to stepping in
//! place (lowering them at speed threw the T1 forward in 5 of 5 trials stopping from full speed;
//! an early learned sideways walk of the T1 stopping from 0.3 m/s at 0.3 m/s² fell in 5 of 5
//! without the sidestep's share, 4 of 5 with it, and in none at a quarter of that acceleration,
//! what `omni learn` gives a sideways walk) — and a new command raises them again. A walk with `turn_stride_fast` (its
//! turning at speed a stride of its own) plays turning and sidestep at speed at most
//! max(1 − u, [`TURN_AT_SPEED`]) of their ranges, u the forward command's share
//! ([`OmniSettings::turn_limit`]): its in-place terms are measured stepping in place.
//! A player told its plant's control period ([`Player::with_control_period`]) keeps a blended
//! period that it holds off the beat of that period ([`off_beat`]): a pattern held for whole
//! control cycles near a whole number of them a period is sampled well and badly by turns.

use crate::model::Param;
use crate::sidestep::Sidestep;
use crate::steer::{HeadingFilter, HeadingHold, MAX_STEER};
use crate::tfs::{Gait, GaitJoint, JointTargets};
use serde::{Deserialize, Serialize};

/// A walking command.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Command {
    /// Forward speed (m/s, robot frame; negative: backwards).
    #[serde(default)]
    pub vx: f64,
    /// Sideways speed (m/s, positive to the robot's left).
    #[serde(default)]
    pub vy: f64,
    /// Turning rate (rad/s, positive counter-clockwise seen from above).
    #[serde(default)]
    pub wz: f64,
}

impl Command {
    /// Standing still.
    pub const STOP: Command = Command {
        vx: 0.0,
        vy: 0.0,
        wz: 0.0,
    };

    /// The components as an array (vx, vy, wz).
    pub fn to_array(self) -> [f64; 3] {
        [self.vx, self.vy, self.wz]
    }

    /// A command from (vx, vy, wz).
    pub fn from_array([vx, vy, wz]: [f64; 3]) -> Command {
        Command { vx, vy, wz }
    }

    /// Whether every component is zero.
    pub fn is_stop(self) -> bool {
        self.to_array().iter().all(|v| *v == 0.0)
    }
}

/// What a commanded walk does at full scale of each term: the range of commands it takes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// The fastest forward command (m/s, > 0): the straight walk's own speed at stride 1, or
    /// with a learned fast walk (`OmniSettings::straight_speed`), the fast walk's.
    pub forward: f64,
    /// Backward speed at the backward stride (m/s, ≥ 0; 0: the walk does not walk backwards).
    pub backward: f64,
    /// Sideways speed at sidestep 1, either way (m/s, ≥ 0; 0: no sidestep).
    pub lateral: f64,
    /// Turning rate at turning 1, either way (rad/s, ≥ 0; 0: no turning).
    pub turn: f64,
}

/// How the command sets the walk's terms (stored in an omni walk file beside the straight walk).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OmniSettings {
    /// The commands the walk takes, and the speeds the scales are measured in.
    pub range: Range,
    /// The stride that steps in place (vx = 0), z.
    #[serde(default)]
    pub stride_zero: f64,
    /// The stride at the fastest backward command (vx = −range.backward), negated: b (s_x = −b
    /// there; b may be negative when stepping in place already walks backwards).
    pub backward_stride: f64,
    /// With a learned fast walk: the straight walk's own forward speed (m/s, in (0,
    /// range.forward)), from which forward commands blend to the fast walk at range.forward
    /// (None: no fast walk, range.forward is the straight walk's speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straight_speed: Option<f64>,
    /// Hip roll of the sidestep at s_y = 1 (rad).
    pub lateral_roll: f64,
    /// The share of the sidestep's hip roll that its ankle roll takes back (in [0, 2]; default
    /// 1: the sole stays parallel to the torso, [`Sidestep::ankle`]). Less leaves the sole
    /// tilted with the leg, its inner edge down as the leg reaches out: the Nao sidestepping by
    /// 0.32 rad of hip roll fell in 21 of 100 trials of `courses/sidestep.toml` in process with
    /// the paper's pushes at 1, in 1 of 100 at 0.25 (2026-12-18).
    #[serde(
        default = "crate::serde_field::one",
        skip_serializing_if = "crate::serde_field::is_one"
    )]
    pub lateral_ankle: f64,
    /// Differential stride at s_w = 1, k_w (fraction of the hip swing).
    pub turn_stride: f64,
    /// The stride that steps in place while turning at the full rate (|s_w| = 1), z_w: the
    /// stepping-in-place stride moves from `stride_zero` towards it with |s_w| (None: no change).
    /// A walk that steps in place with little swing may need more of it to turn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_stride_zero: Option<f64>,
    /// Forward speeds (m/s) measured a quarter, half and three quarters of the way from stepping
    /// in place to the straight walk's stride; a forward command's stride interpolates them
    /// (None: the stride is affine in vx). A walk learned at one stride may walk much slower at
    /// half of it than half as fast (the T1's: 0.2 m/s at half its stride).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forward_speeds: Option<[f64; 3]>,
    /// The differential stride at s_w = 1 when walking at the straight walk's stride (None: the
    /// same as stepping in place, `turn_stride`). With it, turning blends from the in-place terms
    /// (`turn_stride`, `turn_yaw`) to this one as the stride goes from stepping in place to the
    /// straight walk's: the same term turns a walk differently, even the other way, at speed (the
    /// T1's hip yaw turns it the wrong way at full stride).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_stride_fast: Option<f64>,
    /// Hip yaw amplitude at s_w = 1, a (rad; 0: no yaw, the robot turns by the differential
    /// stride alone). Only robots with hip yaw joints play it.
    #[serde(default, skip_serializing_if = "crate::serde_field::is_zero")]
    pub turn_yaw: f64,
    /// Hip roll and ankle roll per rad of hip yaw, `[hip, ankle]` for the left and the right leg:
    /// what keeps each sole in place and level as its hip yaw turns (from the robot's kinematics,
    /// `sim::Robot::yaw_roll`; 0: none).
    #[serde(default, skip_serializing_if = "is_unset")]
    pub yaw_roll: [[f64; 2]; 2],
    /// Largest change per second of the active command: (vx m/s², vy m/s², ωz rad/s²).
    pub accel: [f64; 3],
    /// Backward speeds (m/s, positive) measured at a quarter, half and three quarters of a
    /// learned backward walk's share; a backward command's share interpolates them (None:
    /// affine). The T1's walks backwards at 0.023, 0.085 and 0.188 m/s there (0.445 m/s
    /// whole): with an affine share a command of −0.22 m/s would walk at −0.085.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backward_speeds: Option<[f64; 3]>,
    /// Largest change per second of vx (m/s²) while the command walks backwards or is told to
    /// (None: `accel[0]`): a learned backward walk stops more slowly than the straight walk
    /// (a first T1 walk, stopping from 0.38 m/s at 0.24 m/s², fell in 6 of 10 trials in
    /// process, at 0.05 m/s² in none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backward_accel: Option<f64>,
    /// Sideways speeds (m/s, positive; the slower way of each) measured at a quarter, half and
    /// three quarters of a learned sideways walk's share; a sideways command's share
    /// interpolates them (None: affine, |vy|/lateral).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sideways_speeds: Option<[f64; 3]>,
    /// Heading hold while the walk is not told to turn (rad/s of turning per rad of heading
    /// error, in [0, 20]; None: none): the heading the walk had when its turning command became
    /// 0 is held by turning against the error (low-pass filtered over a period), at most
    /// [`HOLD_SHARE`] of the turning range. A walk whose sidestep turns it holds its heading so.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_gain: Option<f64>,
    /// The largest sum of a played command's shares of its ranges, |vx|/(forward or backward) +
    /// |vy|/lateral + |ωz|/turn (None: no limit, each component within its own range): a
    /// command beyond it is played scaled down to it, every component alike (walk engines
    /// bound their commands so; the Nao sidestepping by 0.32 rad of hip roll fell in 9 of 20
    /// trials of `courses/random.toml` in process, stepping backwards, sideways and turning at
    /// once; in 2 with a limit of 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub combined: Option<f64>,
}

impl OmniSettings {
    /// Checks every field's range; the message names the field, its value and the range.
    pub fn check(&self) -> Result<(), String> {
        let r = &self.range;
        for (name, v) in [
            ("range.backward", r.backward),
            ("range.lateral", r.lateral),
            ("range.turn", r.turn),
        ] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return Err(format!(
                    "{name} = {v}: must be a number in [0, 100] (0: the walk has no such command)"
                ));
            }
        }
        for (name, v) in [
            ("range.forward", r.forward),
            ("accel[0]", self.accel[0]),
            ("accel[1]", self.accel[1]),
            ("accel[2]", self.accel[2]),
            ("backward_accel", self.backward_accel.unwrap_or(1.0)),
            ("combined", self.combined.unwrap_or(1.0)),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 100.0) {
                return Err(format!("{name} = {v}: must be a number in (0, 100]"));
            }
        }
        for (name, v, max) in [
            ("stride_zero", self.stride_zero, 1.0),
            (
                "turn_stride_zero",
                self.turn_stride_zero.unwrap_or(0.0),
                1.0,
            ),
            (
                "turn_stride_fast",
                self.turn_stride_fast.unwrap_or(0.0),
                2.0,
            ),
            ("backward_stride", self.backward_stride, 2.0),
            ("lateral_roll", self.lateral_roll, 1.0),
            ("turn_stride", self.turn_stride, 2.0),
            ("turn_yaw", self.turn_yaw, MAX_TURN_YAW),
        ] {
            if !(v.is_finite() && v.abs() <= max) {
                return Err(format!("{name} = {v}: must be a number in [-{max}, {max}]"));
            }
        }
        if let Some(v) = self.straight_speed
            && !(v.is_finite() && v > 0.0 && v < r.forward)
        {
            return Err(format!(
                "straight_speed = {v}: must be a speed in (0, {}) m/s (below range.forward, the fast walk's)",
                r.forward
            ));
        }
        let ankle = self.lateral_ankle;
        if !(ankle.is_finite() && (0.0..=crate::sidestep::MAX_ANKLE).contains(&ankle)) {
            let max = crate::sidestep::MAX_ANKLE;
            return Err(format!(
                "lateral_ankle = {ankle}: must be a number in [0, {max}]"
            ));
        }
        if let Some(k) = self.heading_gain
            && !(k.is_finite() && (0.0..=20.0).contains(&k))
        {
            return Err(format!(
                "heading_gain = {k}: must be a number in [0, 20] (rad/s per rad)"
            ));
        }
        for (name, speeds) in [
            ("forward_speeds", self.forward_speeds),
            ("backward_speeds", self.backward_speeds),
            ("sideways_speeds", self.sideways_speeds),
        ] {
            for (k, v) in speeds.iter().flatten().enumerate() {
                if !(v.is_finite() && (-100.0..=100.0).contains(v)) {
                    return Err(format!(
                        "{name}[{k}] = {v}: must be a number in [-100, 100] (m/s)"
                    ));
                }
            }
        }
        for (leg, pair) in self.yaw_roll.iter().enumerate() {
            for (k, v) in pair.iter().enumerate() {
                if !(v.is_finite() && v.abs() <= MAX_YAW_ROLL) {
                    return Err(format!(
                        "yaw_roll[{leg}][{k}] = {v}: must be a number in [-{MAX_YAW_ROLL}, {MAX_YAW_ROLL}]"
                    ));
                }
            }
        }
        Ok(())
    }

    /// `c` scaled down, every component alike, so that the sum of its shares of the ranges is at
    /// most [`Self::combined`] (`c` itself without that limit or within it).
    pub fn combined_limit(&self, c: Command) -> Command {
        let Some(most) = self.combined else {
            return c;
        };
        let sum: f64 = self.range_shares(c).iter().sum();
        if sum <= most {
            return c;
        }
        Command::from_array(c.to_array().map(|v| v * most / sum))
    }

    /// The shares of its ranges of each component of `c`, |vx|/(forward or backward),
    /// |vy|/lateral, |ωz|/turn (0 for a component whose range is 0).
    pub fn range_shares(&self, c: Command) -> [f64; 3] {
        let r = &self.range;
        let per = |v: f64, range: f64| if range > 0.0 { v.abs() / range } else { 0.0 };
        let vx_range = if c.vx < 0.0 { r.backward } else { r.forward };
        [per(c.vx, vx_range), per(c.vy, r.lateral), per(c.wz, r.turn)]
    }

    /// The command played next, `next`, after `now` under the combined limit: where the sum of
    /// `next`'s shares is over [`Self::combined`], the components that grow (in magnitude) grow
    /// only by the share of it that the others leave, all alike, while those that shrink move as
    /// they were to: a command changing from one component to another first lets go of the old
    /// one, and the command played, not only the one asked for, stays within the limit
    /// (`omni:nao` on `courses/random.toml` in process, 100 trials: 94 completed with it, 93
    /// without, 2026-12-18).
    pub fn combined_step(&self, now: Command, next: Command) -> Command {
        let Some(most) = self.combined else {
            return next;
        };
        let (a, b) = (now.to_array(), next.to_array());
        let (sa, sb) = (self.range_shares(now), self.range_shares(next));
        if sb.iter().sum::<f64>() <= most {
            return next;
        }
        let grows = |i: usize| sb[i] > sa[i];
        let kept: f64 = (0..3).map(|i| if grows(i) { sa[i] } else { sb[i] }).sum();
        let growth: f64 = (0..3).filter(|&i| grows(i)).map(|i| sb[i] - sa[i]).sum();
        let k = ((most - kept) / growth).clamp(0.0, 1.0);
        Command::from_array(std::array::from_fn(|i| {
            if grows(i) {
                a[i] + k * (b[i] - a[i])
            } else {
                b[i]
            }
        }))
    }

    /// Checks that `c` is within the range; the message names the component and its range.
    pub fn check_command(&self, c: Command) -> Result<(), String> {
        let r = &self.range;
        let within = |name: &str, v: f64, lo: f64, hi: f64, unit: &str| {
            if v.is_finite() && v >= lo - 1e-12 && v <= hi + 1e-12 {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {v}: must be in [{lo}, {hi}] {unit} (the walk's range)"
                ))
            }
        };
        // A range of 0 (no such command) reads [0, …], not [-0, …].
        let neg = |v: f64| if v == 0.0 { 0.0 } else { -v };
        within("vx", c.vx, neg(r.backward), r.forward, "m/s")?;
        within("vy", c.vy, neg(r.lateral), r.lateral, "m/s")?;
        within("wz", c.wz, neg(r.turn), r.turn, "rad/s")
    }

    /// The scales (stride s_x, sidestep s_y, turning s_w) of command `c`.
    pub fn scales(&self, c: Command) -> [f64; 3] {
        let r = &self.range;
        // A command the walk does not have (range 0) is always 0, so its scale is 0.
        let per = |v: f64, range: f64| if range > 0.0 { v / range } else { 0.0 };
        let sw = per(c.wz, r.turn);
        let z = self.stepping_stride(sw);
        let straight = self.straight();
        let sx = if c.vx == straight || (c.vx > straight && self.straight_speed.is_some()) {
            1.0
        } else if c.vx >= 0.0 {
            z + (1.0 - z) * self.forward_fraction(c.vx)
        } else {
            z - (z + self.backward_stride) * (-c.vx) / r.backward
        };
        [sx, per(c.vy, r.lateral), sw]
    }

    /// The fastest turn (rad/s) played while walking forward at `vx`: the turning range, except
    /// for a walk that turns at speed by its own differential stride (`turn_stride_fast`), which
    /// turns at most `max(1 − u, TURN_AT_SPEED)` of its range at u = `forward_fraction(vx)` of
    /// its forward command (its in-place terms blended with its stride fall between: the T1 at
    /// 0.46 m/s turning 1.08 rad/s fell in 10 of 10 trials with the league's one-cycle delay,
    /// at 0.6 rad/s in none).
    pub fn turn_limit(&self, vx: f64) -> f64 {
        self.range.turn * self.in_place_share(vx)
    }

    /// The fastest sidestep (m/s) played while walking forward at `vx`: as [`Self::turn_limit`],
    /// the sidestep (measured stepping in place) scaled alike (the K1 sidestepping at speed fell
    /// in 5 of 20 trials of `courses/random.toml` in process, in none with the limit).
    pub fn lateral_limit(&self, vx: f64) -> f64 {
        self.range.lateral * self.in_place_share(vx)
    }

    /// The share of the in-place terms' ranges (turning, sidestep) played at forward speed `vx`:
    /// 1, or for a walk with `turn_stride_fast` max(1 − u, TURN_AT_SPEED).
    fn in_place_share(&self, vx: f64) -> f64 {
        if self.turn_stride_fast.is_none() || vx <= 0.0 || self.range.forward <= 0.0 {
            return 1.0;
        }
        let u = self
            .forward_fraction(vx.min(self.straight()))
            .clamp(0.0, 1.0);
        (1.0 - u).max(TURN_AT_SPEED)
    }

    /// The stride that steps in place at turning scale `sw`.
    pub fn stepping_stride(&self, sw: f64) -> f64 {
        match self.turn_stride_zero {
            Some(zw) => self.stride_zero + sw.abs() * (zw - self.stride_zero),
            None => self.stride_zero,
        }
    }

    /// How far stride `sx` is from stepping in place (0) to the straight walk's (1), at turning
    /// scale `sw`; 0 for backward strides.
    pub fn speed_share(&self, sx: f64, sw: f64) -> f64 {
        let z = self.stepping_stride(sw);
        if z >= 1.0 {
            1.0
        } else {
            ((sx - z) / (1.0 - z)).clamp(0.0, 1.0)
        }
    }

    /// The fraction u of the way from stepping in place (u = 0) to the straight walk's stride
    /// (u = 1) that walks forward at `vx` (0 ≤ vx ≤ [`Self::straight`]): vx/straight, or, with
    /// `forward_speeds`, the piecewise-linear inverse of the speeds measured at u = 0, ¼, ½, ¾, 1
    /// (made strictly increasing, so the stride is continuous in vx).
    pub fn forward_fraction(&self, vx: f64) -> f64 {
        fraction(vx, self.straight(), self.forward_speeds)
    }

    /// The straight walk's own forward speed (m/s): `straight_speed`, or without a fast walk
    /// the forward range.
    pub fn straight(&self) -> f64 {
        self.straight_speed.unwrap_or(self.range.forward)
    }

    /// The share of a learned fast walk (0 at the straight walk's speed and below, 1 at the
    /// forward range) that walks forward at `vx`; 0 without `straight_speed`.
    pub fn fast_fraction(&self, vx: f64) -> f64 {
        match self.straight_speed {
            Some(v) if vx > v => ((vx - v) / (self.range.forward - v)).clamp(0.0, 1.0),
            _ => 0.0,
        }
    }

    /// The share of a learned backward walk (0 stepping in place, 1 the whole walk) that walks
    /// backwards at `speed` (m/s, 0 ≤ speed ≤ range.backward): as [`Self::forward_fraction`]
    /// with `backward_speeds`.
    pub fn backward_fraction(&self, speed: f64) -> f64 {
        fraction(speed, self.range.backward, self.backward_speeds)
    }

    /// The share of a learned sideways walk (0 stepping in place, 1 the whole walk) that steps
    /// sideways at `speed` (m/s, 0 ≤ speed ≤ range.lateral, either way): as
    /// [`Self::forward_fraction`] with `sideways_speeds`.
    pub fn sideways_fraction(&self, speed: f64) -> f64 {
        fraction(speed, self.range.lateral, self.sideways_speeds)
    }
}

/// The fraction u (0..=1) that moves at `v` (0 ≤ v ≤ `full`) when u = 1 moves at `full` and u =
/// ¼, ½, ¾ at `speeds` (None: v/full): the piecewise-linear inverse, made strictly increasing.
fn fraction(v: f64, full: f64, speeds: Option<[f64; 3]>) -> f64 {
    let Some(at) = speeds else {
        return v / full;
    };
    let eps = 1e-3 * full;
    let mut sp = [0.0, at[0], at[1], at[2], full];
    for i in 1..4 {
        sp[i] = sp[i].clamp(sp[i - 1] + eps, full - (4 - i) as f64 * eps);
    }
    let i = (0..3).find(|&i| v <= sp[i + 1]).unwrap_or(3);
    let w = ((v - sp[i]) / (sp[i + 1] - sp[i])).clamp(0.0, 1.0);
    0.25 * (i as f64 + w)
}

/// Stopping from speed, the amplitudes stay whole until the stride's share of the way from
/// stepping in place to the straight walk's falls below this, then lower with it.
pub const SLOWING_SHARE: f64 = 0.1;

/// An omni walk's scales of a command ([`OmniWalk::scales`]): stride s_x, sidestep s_y,
/// turning s_w, the learned backward walk's share s_b and the learned fast walk's s_f.
pub type Scales = [f64; 5];

/// A walk that turns at speed by its own differential stride turns and sidesteps at its full
/// forward command at most this share of its turning and sidestep ranges (see
/// [`OmniSettings::turn_limit`]).
pub const TURN_AT_SPEED: f64 = 0.25;

/// A walk with a sideways walk sidesteps only below this share of the way from stepping in place
/// to its forward range (see [`OmniWalk::lateral_limit`]).
pub const SIDEWAYS_BELOW: f64 = 0.5;

/// A blended period is kept at least this many control cycles from a whole number of them
/// ([`off_beat`]).
pub const BEAT_MARGIN: f64 = 0.2;

/// Period `p` (s) kept at least [`BEAT_MARGIN`] control cycles of `cycle` s from a whole number
/// of them: a period of k + d cycles, |d| < the margin, becomes k ± the margin (the side of d),
/// unless one of the walks blended (periods `own`, s; 0: none) has its own period within the
/// margin of the same k (it was learned on that beat: the K1's backward walk, 10.05 cycles,
/// blended at 10.2 cycles near its whole share, fell more on `courses/backward.toml`).
/// A pattern held for whole control cycles samples each period at phases that drift by d cycles
/// a period, so near a whole number its steps change slowly from well sampled to badly sampled
/// and back, a beat of 1/|d| periods. The Nao's walks blended at such periods fell, in process
/// without pushes at 20 ms: its backward walk at a tenth of its share (7.87 and 8.13 cycles) in
/// 15 and 16 of 20 trials of 14 s, its fast walk at two thirds (6.06 cycles) in 20 of 20, where
/// the commands beside them (7.72, 8.27, 6.0 cycles) and every one of them at a 10 ms control
/// period fell in none (2026-12-18). The learned walks' own periods, played whole, are left as
/// they were learned.
pub fn off_beat(p: f64, cycle: f64, own: &[f64]) -> f64 {
    let n = p / cycle;
    let k = n.round();
    let d = n - k;
    let learned_on = |o: &f64| *o > 0.0 && (o / cycle - k).abs() < BEAT_MARGIN;
    if d.abs() >= BEAT_MARGIN || own.iter().any(learned_on) {
        p
    } else if d >= 0.0 {
        (k + BEAT_MARGIN) * cycle
    } else {
        (k - BEAT_MARGIN) * cycle
    }
}

/// The largest share of the turning range that heading hold (`heading_gain`) uses.
pub const HOLD_SHARE: f64 = 0.25;

/// The largest hip yaw amplitude of turning (rad), either way.
pub const MAX_TURN_YAW: f64 = 0.6;

/// The largest roll per rad of hip yaw that `yaw_roll` may give.
pub const MAX_YAW_ROLL: f64 = 5.0;

fn is_unset(v: &[[f64; 2]; 2]) -> bool {
    v.iter().flatten().all(|c| *c == 0.0)
}

/// A straight walk and how a command changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OmniWalk {
    /// The straight walk (played at c = (range.forward, 0, 0)).
    pub gait: Gait,
    /// How the command sets its terms.
    pub settings: OmniSettings,
    /// A learned walk that steps left at `settings.range.lateral` (None: the sidestep term,
    /// `lateral_roll`, steps sideways); see the module's documentation.
    pub sideways: Option<Gait>,
    /// A learned walk that walks backwards at `settings.range.backward` (None: the backward
    /// stride, `backward_stride`, walks backwards); see the module's documentation.
    pub backward: Option<Gait>,
    /// A learned walk that walks forward at `settings.range.forward`, faster than the straight
    /// walk (at `settings.straight_speed`; None, or without that speed: the straight walk is
    /// the fastest); see the module's documentation.
    pub fast: Option<Gait>,
}

impl Gait {
    /// Scales the left leg's hip pitch swing about Oh by `kl` and the right leg's by `kr`, the
    /// ankles keeping the soles parallel (θa = −(θh + θk) + XM's ankle terms, so the ankle takes
    /// the hip's change negated).
    pub fn stride(&self, cmd: &mut JointTargets, kl: f64, kr: f64) {
        let oh = self.params.get(Param::Oh);
        for (offset, k) in [(0, kl), (6, kr)] {
            let hip = oh + k * (cmd[offset] - oh);
            cmd[offset + 2] -= hip - cmd[offset];
            cmd[offset] = hip;
        }
    }
}

impl OmniWalk {
    /// The joint targets at time `t` (s since walking started) under scales `s` = (s_x, s_y,
    /// s_w, s_b) with every amplitude × `amp` (the stand/start ramp, 0..=1).
    pub fn targets(&self, t: f64, s: Scales, amp: f64) -> JointTargets {
        self.targets_held(t, s, amp, 0.0)
    }

    /// The scales of command `c`: the settings' (stride s_x, sidestep s_y, turning s_w;
    /// [`OmniSettings::scales`]), the fast walk's share s_f ([`OmniSettings::fast_fraction`],
    /// 0 without a fast walk) and the backward walk's share s_b, 0 but for a backward
    /// command with a backward walk, whose share is [`OmniSettings::backward_fraction`]`(|vx|)`
    /// and whose s_x the stride that steps in place (the straight walk's terms then step in
    /// place beneath it); with a sideways walk s_y is its share,
    /// ±[`OmniSettings::sideways_fraction`]`(|vy|)`. (Until 2026-12-18 s_x carried the
    /// backward share as −s_b, which read the strides of a walk that steps in place with a
    /// negative stride, the Nao's, as backward shares: its backward walk was blended in at
    /// every forward command below the stride 0, a tenth of it standing still.)
    pub fn scales(&self, c: Command) -> Scales {
        let [mut sx, mut sy, sw] = self.settings.scales(c);
        let mut sb = 0.0;
        let set = &self.settings;
        if self.backward.is_some() && c.vx < 0.0 && set.range.backward > 0.0 {
            sb = set.backward_fraction(-c.vx);
            sx = set.stepping_stride(sw);
        }
        if self.sideways.is_some() && c.vy != 0.0 && set.range.lateral > 0.0 {
            sy = set.sideways_fraction(c.vy.abs()).copysign(c.vy);
        }
        let sf = if self.fast.is_some() {
            set.fast_fraction(c.vx)
        } else {
            0.0
        };
        [sx, sy, sw, sb, sf]
    }

    /// The shares of the learned walks (sideways, backward, fast) blended in under scales `s`,
    /// their sum at most 1.
    fn shares(&self, s: Scales) -> [f64; 3] {
        let share = |walk: &Option<Gait>, v: f64| {
            if walk.is_some() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let u = [
            share(&self.sideways, s[1].abs()),
            share(&self.backward, s[3]),
            share(&self.fast, s[4]),
        ];
        let sum: f64 = u.iter().sum();
        if sum > 1.0 { u.map(|v| v / sum) } else { u }
    }

    /// The learned walks with their shares under scales `s` and whether each plays mirrored
    /// (the sideways walk stepping right).
    fn learned(&self, s: Scales) -> [(Option<Gait>, f64, bool); 3] {
        let [us, ub, uf] = self.shares(s);
        [
            (self.sideways, us, s[1] < 0.0),
            (self.backward, ub, false),
            (self.fast, uf, false),
        ]
    }

    /// How far scales `s` are from stepping in place (0) to a full command's (1): the stride's
    /// share of the way to the straight walk's, |s_y| (never less than the sideways walk's
    /// share), the backward walk's share, or, turning by hip yaw, |s_w|, the largest. (The Nao
    /// stopping from a turn in place by its hip yaw-pitch joints fell in 8 of 20 trials of
    /// `courses/mixed.toml` in process lowering its legs while it still turned, in 1 of 20
    /// slowing the turn first.)
    pub fn moving_share(&self, s: Scales) -> f64 {
        let [_, back, fast] = self.shares(s);
        let turning = if self.settings.turn_yaw != 0.0 {
            s[2].abs()
        } else {
            0.0
        };
        self.settings
            .speed_share(s[0], s[2])
            .max(s[1].abs())
            .max(back)
            .max(fast)
            .max(turning)
    }

    /// [`Self::targets`] with the torso's heading `error` (rad, filtered; positive: turned
    /// left) heard by the learned walks that hold their heading: each steers its stride by
    /// clamp(−gain·error, ±[`crate::steer::MAX_STEER`]), as it was learned with
    /// ([`Gait::steer`]).
    pub fn targets_held(&self, t: f64, s: Scales, amp: f64, error: f64) -> JointTargets {
        let learned = self.learned(s);
        let [us, ub, uf] = learned.map(|(_, u, _)| u);
        if us == 0.0 && ub == 0.0 && uf == 0.0 {
            let (mut cmd, yaw) = self.terms(t, [s[0], s[1], s[2]], amp);
            self.turn(t, yaw, &mut cmd);
            return cmd;
        }
        // The straight walk's terms, stepping in place under a backward walk and without the
        // sidestep under a sideways walk.
        let sx = if ub > 0.0 {
            self.settings.stepping_stride(s[2])
        } else {
            s[0]
        };
        let sy = if self.sideways.is_some() { 0.0 } else { s[1] };
        let (mut out, yaw) = self.terms(t, [sx, sy, s[2]], amp);
        self.turn(t, yaw, &mut out);
        for a in out.iter_mut() {
            *a *= 1.0 - us - ub - uf;
        }
        // The fast walk turns by the straight walk's differential stride at speed.
        let (kw, _) = self.differential(s[0], s[2]);
        for (k, (walk, u, mirror)) in learned.into_iter().enumerate() {
            let Some(mut walk) = walk.filter(|_| u > 0.0) else {
                continue;
            };
            if mirror {
                walk.sidestep = walk.sidestep.map(|st| st.mirrored());
            }
            let mut other = walk.targets_scaled(t / self.gait.period() * walk.period(), amp);
            // The fast walk, last of `learned`.
            if k == 2 && kw != 0.0 {
                walk.stride(&mut other, 1.0 + kw, 1.0 - kw);
            }
            if let Some(hold) = walk.heading {
                let steer = (-hold.gain * error).clamp(-MAX_STEER, MAX_STEER);
                if steer != 0.0 {
                    walk.steer(&mut other, steer);
                }
            }
            for (a, b) in out.iter_mut().zip(other) {
                *a += u * b;
            }
        }
        out
    }

    /// The fastest sidestep (m/s) played while walking forward at `vx`: with a sideways walk,
    /// its range × max(0, 1 − u/[`SIDEWAYS_BELOW`]), u = `forward_fraction(vx)` (a walk learned
    /// to step sideways blends badly into one at speed: the T1's random course fell in 6 of 10
    /// trials in process with both of the league's loops under [`OmniSettings::lateral_limit`],
    /// in none under this), else [`OmniSettings::lateral_limit`]; walking backwards with a
    /// backward walk, the same with u = `backward_fraction(|vx|)`, its share.
    pub fn lateral_limit(&self, vx: f64) -> f64 {
        let set = &self.settings;
        let below = |u: f64| set.range.lateral * (1.0 - u / SIDEWAYS_BELOW).max(0.0);
        if vx < 0.0 && self.backward.is_some() && set.range.backward > 0.0 {
            let back = (-vx).min(set.range.backward);
            return below(set.backward_fraction(back).clamp(0.0, 1.0));
        }
        if self.sideways.is_none() {
            return set.lateral_limit(vx);
        }
        if vx <= 0.0 || set.range.forward <= 0.0 {
            return set.range.lateral;
        }
        below(set.forward_fraction(vx.min(set.straight())).clamp(0.0, 1.0))
    }

    /// The own periods (s) of the walks blended under scales `s`: the straight walk's, then each
    /// learned walk's with a share (0 where it has none).
    pub fn own_periods(&self, s: Scales) -> [f64; 4] {
        let mut out = [self.gait.period(), 0.0, 0.0, 0.0];
        for (k, (walk, u, _)) in self.learned(s).into_iter().enumerate() {
            if let Some(w) = walk.filter(|_| u > 0.0) {
                out[k + 1] = w.period();
            }
        }
        out
    }

    /// Whether scales `s` blend two walks: a learned walk's share strictly between 0 and 1.
    pub fn blending(&self, s: Scales) -> bool {
        self.shares(s).iter().any(|u| *u > 0.0 && *u < 1.0)
    }

    /// The period (s) the pattern plays at under scales `s`: the straight walk's, blended
    /// towards each learned walk's by its share.
    pub fn period(&self, s: Scales) -> f64 {
        let t = self.gait.period();
        let mut p = t;
        for (walk, u, _) in self.learned(s) {
            if let Some(w) = walk.filter(|_| u > 0.0) {
                p += u * (w.period() - t);
            }
        }
        p
    }

    /// The straight walk's terms at time `t`: stride, differential stride and the sidestep
    /// term, and the hip yaw amplitude of turning ([`Self::turn`] plays it).
    fn terms(&self, t: f64, s: [f64; 3], amp: f64) -> (JointTargets, f64) {
        let g = &self.gait;
        let mut cmd = g.targets_scaled(t, amp);
        let [sx, sy, sw] = s;
        let set = &self.settings;
        let (kw, yaw_share) = self.differential(sx, sw);
        if (sx + kw, sx - kw) != (1.0, 1.0) {
            g.stride(&mut cmd, sx + kw, sx - kw);
        }
        if sx != 1.0 {
            for shoulder in [5, 11] {
                cmd[shoulder] *= sx;
            }
        }
        if sy != 0.0 {
            let step = Sidestep {
                roll: set.lateral_roll,
                ankle: set.lateral_ankle,
                ..Sidestep::default()
            };
            step.apply(g, t, amp * sy, &mut cmd);
        }
        (cmd, amp * sw * yaw_share * set.turn_yaw)
    }

    /// Turning at stride `sx` and turning scale `sw`: the differential stride k_w and the share
    /// of the hip yaw amplitude played, blended from the in-place terms to the at-speed one
    /// (when the walk has one) with the stride's share of the way to the straight walk's.
    fn differential(&self, sx: f64, sw: f64) -> (f64, f64) {
        let set = &self.settings;
        match set.turn_stride_fast {
            Some(fast) => {
                let u = set.speed_share(sx, sw);
                (sw * (set.turn_stride * (1.0 - u) + fast * u), 1.0 - u)
            }
            None => (set.turn_stride * sw, 1.0),
        }
    }

    /// Turning by hip yaw at amplitude `yaw` (rad): each hip yaw follows its leg's swing profile
    /// g(q) as yaw·(2g − 1), with the rolls that keep the sole in place and level.
    fn turn(&self, t: f64, yaw: f64, cmd: &mut JointTargets) {
        if yaw == 0.0 {
            return;
        }
        let g = &self.gait;
        let period = g.period();
        let profile = [t, t + period / 2.0].map(|p| g.reach(p, 0.0));
        let legs = [
            (0, GaitJoint::LeftHipYaw, profile[0]),
            (6, GaitJoint::RightHipYaw, profile[1]),
        ];
        for ((offset, joint, q), [hip, ankle]) in legs.into_iter().zip(self.settings.yaw_roll) {
            let y = yaw * (2.0 * q - 1.0);
            cmd[joint.index()] += y;
            cmd[offset + 3] += hip * y;
            cmd[offset + 4] += ankle * y;
        }
    }
}

/// Plays an [`OmniWalk`] under commands that change while it walks (see the module's
/// documentation): rate limits at step boundaries, stopping, standing and starting again.
#[derive(Debug, Clone)]
pub struct Player {
    walk: OmniWalk,
    target: Command,
    active: Command,
    /// The walk's scales of `active`.
    scales: Scales,
    amp: f64,
    step: i64,
    last_t: f64,
    /// The pattern's clock minus `t`: with a sideways walk the phase advances at the blended
    /// period, so the straight walk's clock runs ahead of or behind the time walked.
    offset: f64,
    /// Heading hold: the filter of the heading error from the heading held (None: not
    /// holding), when the heading was last heard (s), the turning it asks for (rad/s) and the
    /// filtered error the learned walks that hold their heading steer against.
    hold: Option<HeadingFilter>,
    heard_t: f64,
    hold_turn: f64,
    error: f64,
    /// The plant's control period (s; None: not known), which a blended period keeps off the
    /// beat of ([`off_beat`]).
    cycle: Option<f64>,
    /// Whether the active command stayed the same at the last step boundary.
    settled: bool,
}

impl Player {
    /// A player standing in the walk's initial posture, commanded to stand.
    pub fn new(walk: OmniWalk) -> Player {
        Player {
            scales: walk.scales(Command::STOP),
            walk,
            target: Command::STOP,
            active: Command::STOP,
            amp: 0.0,
            step: 0,
            last_t: 0.0,
            offset: 0.0,
            hold: None,
            heard_t: 0.0,
            hold_turn: 0.0,
            error: 0.0,
            cycle: None,
            settled: true,
        }
    }

    /// This player for a plant that holds each target for `cycle` seconds (its control period;
    /// the Nao's, the T1's and the K1's 20 ms): while two walks are blended, the period played is
    /// kept off the beat of it ([`off_beat`]). A period that is not `cycle` or more is ignored.
    pub fn with_control_period(mut self, cycle: f64) -> Player {
        self.cycle = (cycle.is_finite() && cycle > 0.0).then_some(cycle);
        self
    }

    /// The period played under the current scales: the walk's blended period
    /// ([`OmniWalk::period`]), off the beat of the control period where the player knows it, two
    /// walks are blended and the command played held at the last step boundary (a beat builds
    /// up over periods; a command on its way passes through: the Nao stopping from walking
    /// backwards fell in 5 of 200 trials of `courses/backward.toml` kept off it on the way, in
    /// none so, and in 5 of 100 kept off it whenever the blend's period held).
    pub fn played_period(&self) -> f64 {
        let p = self.walk.period(self.scales);
        match self.cycle {
            Some(cycle) if self.settled && self.walk.blending(self.scales) => {
                off_beat(p, cycle, &self.walk.own_periods(self.scales))
            }
            _ => p,
        }
    }

    /// Hears the torso's heading (rad; any fixed frame) after the targets of time `last_t`
    /// were played: with `heading_gain`, while neither the command asked for nor the one played
    /// turns, the walk turns against the filtered error from the heading it had when that began
    /// (see [`OmniSettings::heading_gain`]), and a learned walk (sideways, backward) with
    /// heading hold ([`crate::HeadingHold`]) steers its stride against it as it was learned to;
    /// a turning command, or standing, lets go.
    pub fn heard_heading(&mut self, yaw: f64) {
        let set = &self.walk.settings;
        let learned_hold = [self.walk.sideways, self.walk.backward, self.walk.fast]
            .iter()
            .flatten()
            .any(|w| w.heading.is_some());
        let holding = self.target.wz == 0.0 && self.active.wz == 0.0 && self.amp > 0.0;
        if !holding || (set.heading_gain.is_none() && !learned_hold) {
            (self.hold, self.hold_turn, self.error) = (None, 0.0, 0.0);
            self.heard_t = self.last_t;
            return;
        }
        let dt = (self.last_t - self.heard_t).max(0.0);
        self.heard_t = self.last_t;
        let period = self.walk.gait.period();
        let filter = self
            .hold
            .get_or_insert_with(|| HeadingFilter::new(HeadingHold { gain: 0.0 }, period));
        filter.update(yaw, dt);
        // Only the learned walks that hold their heading steer against it.
        self.error = filter.error();
        let most = HOLD_SHARE * set.range.turn;
        self.hold_turn = match set.heading_gain {
            Some(gain) if set.range.turn > 0.0 => (-gain * self.error).clamp(-most, most),
            _ => 0.0,
        };
    }

    /// Commands `c` from now on; refused (the previous command kept) outside the walk's range.
    pub fn command(&mut self, c: Command) -> Result<(), String> {
        self.walk.settings.check_command(c)?;
        self.target = c;
        Ok(())
    }

    /// The command being played (after the rate limits).
    pub fn active(&self) -> Command {
        self.active
    }

    /// The walk it plays.
    pub fn walk(&self) -> &OmniWalk {
        &self.walk
    }

    /// The command asked for.
    pub fn target(&self) -> Command {
        self.target
    }

    /// The amplitude factor (0 standing, 1 walking).
    pub fn amplitude(&self) -> f64 {
        self.amp
    }

    /// The joint targets at time `t` (s since walking started; called with increasing `t`).
    pub fn targets(&mut self, t: f64) -> JointTargets {
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        let period = self.walk.gait.period();
        let played = self.played_period();
        if played != period {
            self.offset += dt * (period / played - 1.0);
        }
        let clock = t + self.offset;
        let half = period / 2.0;
        let step = (clock / half).floor() as i64;
        while self.step < step {
            self.step += 1;
            self.advance(self.played_period() / 2.0);
        }
        // Lower the amplitudes for the zero command, raise them for any other. While the stride
        // slows from walking (or the sidestep from stepping sideways) they stay at least at its
        // share of the way from stepping in place to the straight walk's (or to the sideways
        // range), so a walk stops from speed by slowing down, not by lowering its legs at speed.
        let mut s = self.scales;
        if self.hold_turn != 0.0 {
            s[2] = (s[2] + self.hold_turn / self.walk.settings.range.turn).clamp(-1.0, 1.0);
        }
        let stand = self.target.is_stop();
        let ramp = (self.walk.gait.startup.ramp_steps * half).max(1e-9);
        let goal = if stand { 0.0 } else { 1.0 };
        let rate = dt / ramp;
        let moving = self.walk.moving_share(s);
        let slowing = (moving / SLOWING_SHARE).min(1.0).min(self.amp);
        self.amp = if goal > self.amp {
            (self.amp + rate).min(goal)
        } else {
            (self.amp - rate).max(goal.max(slowing))
        };
        // The learned walks' own heading hold, as they were learned with (crate::steer).
        self.walk.targets_held(clock, s, self.amp, self.error)
    }

    /// One step boundary: the active command moves towards the target, each component by at most
    /// its acceleration × `half` (s) (vx by `backward_accel` where the walk has one and either
    /// command walks backwards), within the combined limit ([`OmniSettings::combined_step`]).
    fn advance(&mut self, half: f64) {
        let a = self.active.to_array();
        let g = self.walk.settings.combined_limit(self.target).to_array();
        let mut out = [0.0; 3];
        let set = &self.walk.settings;
        for i in 0..3 {
            let accel = match set.backward_accel {
                Some(back) if i == 0 && (a[0] < 0.0 || g[0] < 0.0) => back,
                _ => set.accel[i],
            };
            let most = accel * half;
            out[i] = a[i] + (g[i] - a[i]).clamp(-most, most);
        }
        let mut out = set
            .combined_step(self.active, Command::from_array(out))
            .to_array();
        // The in-place terms' limits at the new forward speed (turn_limit, lateral_limit).
        let share = set.in_place_share(out[0]);
        let (side, turn) = (self.walk.lateral_limit(out[0]), set.range.turn * share);
        out[1] = out[1].clamp(-side, side);
        out[2] = out[2].clamp(-turn, turn);
        let next = Command::from_array(out);
        self.settled = next == self.active;
        self.active = next;
        self.scales = self.walk.scales(self.active);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset;

    fn walk() -> OmniWalk {
        OmniWalk {
            gait: preset("paper:robonova-cm-pso").unwrap().gait(),
            settings: OmniSettings {
                range: Range {
                    forward: 0.3,
                    backward: 0.15,
                    lateral: 0.1,
                    turn: 0.8,
                },
                stride_zero: 0.0,
                backward_stride: 1.0,
                lateral_roll: 0.1,
                turn_stride: 0.5,
                turn_stride_zero: Some(0.5),
                forward_speeds: Some([0.01, 0.08, 0.2]),
                turn_stride_fast: None,
                turn_yaw: 0.2,
                yaw_roll: [[0.5, -0.1], [0.4, -0.2]],
                accel: [0.5, 0.5, 2.0],
                backward_speeds: None,
                sideways_speeds: None,
                backward_accel: None,
                heading_gain: None,
                combined: None,
                lateral_ankle: 1.0,
                straight_speed: None,
            },
            sideways: None,
            backward: None,
            fast: None,
        }
    }

    #[test]
    fn the_full_forward_command_is_the_straight_walk_bit_for_bit() {
        let w = walk();
        let s = w.settings.scales(Command {
            vx: 0.3,
            vy: 0.0,
            wz: 0.0,
        });
        assert_eq!(s, [1.0, 0.0, 0.0]);
        for k in 0..200 {
            let t = k as f64 * 0.037;
            assert_eq!(
                w.targets(t, [s[0], s[1], s[2], 0.0, 0.0], 1.0),
                w.gait.targets_scaled(t, 1.0)
            );
        }
    }

    /// Asserts that `w`'s targets move by less than 1e-5 rad when any command component moves
    /// 1e-7 either way, at a few commands (through 0 and away from it).
    fn assert_continuous(w: &OmniWalk) {
        let at = |c: Command| w.targets(1.234, w.scales(c), 1.0);
        for base in [
            Command::STOP,
            Command {
                vx: 0.1,
                vy: -0.05,
                wz: 0.3,
            },
            Command {
                vx: -0.1,
                vy: 0.0,
                wz: 0.0,
            },
        ] {
            for (i, dv) in [0, 1, 2].into_iter().flat_map(|i| [(i, 1e-7), (i, -1e-7)]) {
                let mut a = base.to_array();
                a[i] += dv;
                let d = largest_change(&at(base), &at(Command::from_array(a)));
                assert!(d < 1e-5, "component {i} {dv:+e} at {base:?}: jump {d}");
            }
        }
    }

    #[test]
    fn targets_are_continuous_in_the_command() {
        assert_continuous(&walk());
    }

    /// The largest difference between two sets of targets (rad).
    fn largest_change(a: &JointTargets, b: &JointTargets) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    /// `walk()` with a sideways walk of its own: another period, a crouch and a sidestep.
    fn with_sideways() -> OmniWalk {
        let mut w = walk();
        let mut side = w.gait;
        side.params.set(Param::T, 0.8 * w.gait.period());
        side.params.set(Param::Oh, side.params.get(Param::Oh) - 0.1);
        side.sidestep = Some(Sidestep {
            roll: 0.08,
            phase: 0.1,
            ankle: 0.9,
            yaw: 0.0,
        });
        w.sideways = Some(side);
        w
    }

    #[test]
    fn a_sideways_walk_is_blended_in_continuously_and_played_whole_at_the_full_command() {
        let w = with_sideways();
        let side = w.sideways.unwrap();
        assert_continuous(&w);
        // At s_y = ±1 it is the sideways walk (mirrored to the right) at the same phase.
        let t = 2.0 + 0.3 * w.gait.period();
        let ts = t / w.gait.period() * side.period();
        assert_eq!(
            w.targets(t, [0.0, 1.0, 0.0, 0.0, 0.0], 1.0),
            side.targets_scaled(ts, 1.0)
        );
        let mut right = side;
        right.sidestep = side.sidestep.map(|s| s.mirrored());
        assert_eq!(
            w.targets(t, [0.0, -1.0, 0.0, 0.0, 0.0], 1.0),
            right.targets_scaled(ts, 1.0)
        );
        // Halfway, halfway between; the period blends alike.
        let (a, b) = (
            w.targets(t, [0.0, 0.0, 0.0, 0.0, 0.0], 1.0),
            w.targets(t, [0.0, 0.5, 0.0, 0.0, 0.0], 1.0),
        );
        let full = side.targets_scaled(ts, 1.0);
        for j in 0..a.len() {
            assert!((b[j] - 0.5 * (a[j] + full[j])).abs() < 1e-12, "joint {j}");
        }
        assert!((w.period([0.0, 0.5, 0.0, 0.0, 0.0]) - 0.9 * w.gait.period()).abs() < 1e-12);
        // It sidesteps only below half of the way to the forward range.
        let set = w.settings;
        assert_eq!(w.lateral_limit(0.0), set.range.lateral);
        let quarter = set.forward_speeds.unwrap()[0];
        assert!((w.lateral_limit(quarter) - 0.5 * set.range.lateral).abs() < 1e-12);
        assert_eq!(w.lateral_limit(set.forward_speeds.unwrap()[1]), 0.0);
        assert_eq!(walk().lateral_limit(0.2), set.lateral_limit(0.2));
        // Without a sideways command the walk is as without a sideways walk.
        assert_eq!(
            w.targets(t, [0.4, 0.0, 0.2, 0.0, 0.0], 1.0),
            walk().targets(t, [0.4, 0.0, 0.2, 0.0, 0.0], 1.0)
        );
    }

    #[test]
    fn an_omni_file_carries_its_sideways_walk_and_names_a_bad_one() {
        let mut side = preset("paper:robonova-cm-pso").unwrap();
        side.sidestep = Some(Sidestep {
            roll: 0.05,
            ..Sidestep::default()
        });
        let file = OmniFile {
            walk: preset("paper:robonova-cm-pso").unwrap(),
            omni: walk().settings,
            sideways: Some(side.clone()),
            backward: None,
            fast: None,
            description: None,
            provenance: None,
        };
        let text = file.to_json().to_string();
        let back = OmniFile::from_json(&text).unwrap();
        assert_eq!(back, file);
        assert_eq!(back.omni_walk().sideways.unwrap().sidestep, side.sidestep);
        let bad = text.replace("\"roll\":0.05", "\"roll\":5.0");
        assert_eq!(
            OmniFile::from_json(&bad).unwrap_err(),
            "sideways: field 'sidestep.roll': 5: must be a number in [-1, 1]"
        );
        let named = serde_json::json!({"walk": "paper:robonova-cm-pso", "omni": walk().settings,
            "sideways": "no-such-walk"});
        assert_eq!(
            OmniFile::from_json(&named.to_string()).unwrap_err(),
            "field 'sideways': 'no-such-walk' is not a preset (a walk file's object goes inline)"
        );
    }

    #[test]
    fn heading_hold_turns_against_the_error_while_not_turning_and_lets_go_when_told_to_turn() {
        let mut w = walk();
        w.settings.heading_gain = Some(2.0);
        let mut p = Player::new(w);
        let forward = Command {
            vx: 0.1,
            vy: 0.0,
            wz: 0.0,
        };
        p.command(forward).unwrap();
        let (ly, ry) = (
            GaitJoint::LeftHipYaw.index(),
            GaitJoint::RightHipYaw.index(),
        );
        let yaws = |p: &mut Player, t0: f64, yaw: f64| {
            // The largest hip yaw over a period, the heading heard after every tick.
            let mut most = 0.0f64;
            for k in 0..100 {
                let c = p.targets(t0 + k as f64 * 0.01);
                p.heard_heading(yaw);
                most = most.max(c[ly].abs()).max(c[ry].abs());
            }
            most
        };
        // Holding from the heading it had (0.3 rad) and keeping it: no turning.
        assert_eq!(yaws(&mut p, 0.0, 0.3), 0.0);
        // Turned 0.4 rad left of it: it turns right, at most a quarter of the range.
        let most = yaws(&mut p, 1.0, 0.7);
        assert!(most > 0.0);
        for _ in 0..5 {
            yaws(&mut p, 2.0, 0.7);
        }
        let s = p.walk().settings;
        let c = p.targets(7.0);
        let full = p
            .walk()
            .targets(7.0, [s.scales(forward)[0], 0.0, -HOLD_SHARE, 0.0, 0.0], 1.0);
        assert!((c[ly] - full[ly]).abs() < 1e-9, "{} vs {}", c[ly], full[ly]);
        // Told to turn, it lets go (the turn is the command's alone), and holds anew after.
        p.command(Command { wz: 0.2, ..forward }).unwrap();
        p.heard_heading(0.7);
        assert!(p.hold.is_none());
        assert_eq!(p.hold_turn, 0.0);
    }

    #[test]
    fn a_sideways_walks_share_follows_its_measured_speeds() {
        let mut w = with_sideways();
        let c = |vy: f64| Command {
            vx: 0.0,
            vy,
            wz: 0.0,
        };
        let full = w.settings.range.lateral;
        // Affine without measured speeds.
        assert!((w.scales(c(0.5 * full))[1] - 0.5).abs() < 1e-12);
        // A walk that steps 0.01, 0.03 and 0.06 m/s at a quarter, half and three quarters of
        // its 0.1 m/s: half the range (0.05) is two thirds of the way from ½ to ¾, either way.
        w.settings.sideways_speeds = Some([0.01, 0.03, 0.06]);
        for sign in [1.0, -1.0] {
            let s = w.scales(c(sign * 0.05))[1];
            assert!((s - sign * (0.5 + 0.25 * 2.0 / 3.0)).abs() < 1e-9, "{s}");
            assert_eq!(w.scales(c(sign * full))[1], sign);
            assert_eq!(w.scales(c(sign * 0.01))[1], sign * 0.25);
        }
        assert_eq!(w.scales(c(0.0))[1], 0.0);
        assert_continuous(&w);
        // Without a sideways walk the measured speeds are not used.
        let mut plain = walk();
        plain.settings.sideways_speeds = Some([0.01, 0.03, 0.06]);
        assert_eq!(plain.scales(c(0.05)), walk().scales(c(0.05)));
    }

    /// `walk()` with a backward walk of its own: another period, a lean and a backward swing.
    fn with_backward() -> OmniWalk {
        let mut w = walk();
        let mut back = w.gait;
        back.params.set(Param::T, 1.2 * w.gait.period());
        back.params
            .set(Param::Oh, back.params.get(Param::Oh) + 0.05);
        back.params.set(Param::A, -back.params.get(Param::A));
        w.backward = Some(back);
        w.settings.backward_accel = Some(0.05);
        w
    }

    #[test]
    fn a_backward_walk_is_blended_in_continuously_from_stepping_in_place() {
        let w = with_backward();
        let back = w.backward.unwrap();
        let set = w.settings;
        assert_continuous(&w);
        let c = |vx: f64, vy: f64| Command { vx, vy, wz: 0.0 };
        // A backward command's s_b is the backward walk's share, its stride the one that steps
        // in place; forward ones are as without it (s_b 0).
        assert_eq!(
            w.scales(c(-set.range.backward, 0.0)),
            [0.0, 0.0, 0.0, 1.0, 0.0]
        );
        assert_eq!(w.scales(c(-0.5 * set.range.backward, 0.0))[3], 0.5);
        assert_eq!(w.scales(c(0.2, 0.0)), walk().scales(c(0.2, 0.0)));
        assert_eq!(w.scales(c(0.2, 0.0))[3], 0.0);
        // A walk that steps in place with a negative stride (the Nao's, which drifts forwards
        // with no swing) stands and walks slowly forwards without its backward walk.
        let mut neg = with_backward();
        neg.settings.stride_zero = -0.1;
        let mut plain = walk();
        plain.settings.stride_zero = -0.1;
        for vx in [0.0, 0.001] {
            let s = neg.scales(c(vx, 0.0));
            assert!(s[0] < 0.0 && s[3] == 0.0, "{s:?}");
            assert_eq!(neg.targets(1.3, s, 1.0), plain.targets(1.3, s, 1.0));
        }
        // At the full backward command it is the backward walk at the same phase.
        let t = 2.0 + 0.3 * w.gait.period();
        let tb = t / w.gait.period() * back.period();
        assert_eq!(
            w.targets(t, [0.0, 0.0, 0.0, 1.0, 0.0], 1.0),
            back.targets_scaled(tb, 1.0)
        );
        // Halfway, halfway between stepping in place and it; the period blends alike.
        let still = walk().targets(t, [set.stride_zero, 0.0, 0.0, 0.0, 0.0], 1.0);
        let half = w.targets(t, [0.0, 0.0, 0.0, 0.5, 0.0], 1.0);
        let full = back.targets_scaled(tb, 1.0);
        for j in 0..half.len() {
            assert!(
                (half[j] - 0.5 * (still[j] + full[j])).abs() < 1e-12,
                "joint {j}"
            );
        }
        assert!((w.period([0.0, 0.0, 0.0, 0.5, 0.0]) - 1.1 * w.gait.period()).abs() < 1e-12);
        // It sidesteps only below half of the way to the backward range, and the shares of a
        // sideways and a backward walk together never exceed the whole.
        assert_eq!(w.lateral_limit(-0.5 * set.range.backward), 0.0);
        let quarter = w.lateral_limit(-0.25 * set.range.backward);
        assert!((quarter - 0.5 * set.range.lateral).abs() < 1e-12);
        let mut both = w;
        both.sideways = with_sideways().sideways;
        let [us, ub, _] = both.shares([0.0, 0.6, 0.0, 0.8, 0.0]);
        assert!((us + ub - 1.0).abs() < 1e-12 && us < 0.6 && ub < 0.8);
        // Stopping from backwards keeps the legs swinging while the backward walk's share falls.
        assert_eq!(w.moving_share([0.0, 0.0, 0.0, 0.4, 0.0]), 0.4);
        let mut p = Player::new(w);
        p.command(c(-set.range.backward, 0.0)).unwrap();
        let mut k = 0;
        while p.active().vx > -set.range.backward || p.amplitude() < 1.0 {
            p.targets(k as f64 * 0.01);
            k += 1;
        }
        p.command(Command::STOP).unwrap();
        // It slows at the backward rate, 0.05 m/s² (not accel[0], 0.5 m/s²), a step at a time.
        let before = p.active().vx;
        while p.active().vx == before {
            p.targets(k as f64 * 0.01);
            k += 1;
        }
        let slowed = p.active().vx - before;
        assert!(
            (slowed - 0.05 * back.period() / 2.0).abs() < 1e-9,
            "{slowed}"
        );
        while p.active().vx < -0.5 * set.range.backward {
            p.targets(k as f64 * 0.01);
            k += 1;
        }
        assert_eq!(
            p.amplitude(),
            1.0,
            "still walking at half the backward speed"
        );
        for _ in 0..2000 {
            p.targets(k as f64 * 0.01);
            k += 1;
        }
        assert_eq!((p.active(), p.amplitude()), (Command::STOP, 0.0));
    }

    /// `walk()` with a fast walk (a longer swing at a shorter period) at 0.4 m/s above its
    /// straight walk's 0.3.
    fn with_fast() -> OmniWalk {
        let mut fast = preset("paper:robonova-cm-pso").unwrap();
        fast.params.set(Param::A, fast.params.get(Param::A) * 1.2);
        fast.params.set(Param::T, fast.params.get(Param::T) * 0.9);
        let mut w = walk();
        w.settings.range.forward = 0.4;
        w.settings.straight_speed = Some(0.3);
        w.fast = Some(fast.gait());
        w
    }

    #[test]
    fn a_fast_walk_blends_in_above_the_straight_walks_speed_only() {
        let w = with_fast();
        let fast = w.fast.unwrap();
        let c = |vx: f64, wz: f64| Command { vx, vy: 0.0, wz };
        let at = |w: &OmniWalk, t: f64, c: Command| w.targets(t, w.scales(c), 1.0);
        for t in [0.0, 0.123, 0.77, 2.5] {
            // At and below the straight walk's speed: the walk without the fast one, bit for bit.
            for vx in [0.3, 0.2, 0.05, 0.0, -0.1] {
                assert_eq!(at(&w, t, c(vx, 0.3)), at(&walk(), t, c(vx, 0.3)));
            }
            assert_eq!(at(&w, t, c(0.3, 0.0)), walk().gait.targets_scaled(t, 1.0));
            // At the forward range: the fast walk at the same phase.
            let phase = t / w.gait.period() * fast.period();
            assert_eq!(at(&w, t, c(0.4, 0.0)), fast.targets_scaled(phase, 1.0));
            // Continuous in vx at the straight walk's speed.
            let (a, b) = (at(&w, t, c(0.3, 0.0)), at(&w, t, c(0.3 + 1e-7, 0.0)));
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-5, "{a:?} {b:?}");
            }
        }
        assert!((w.scales(c(0.35, 0.0))[4] - 0.5).abs() < 1e-12);
        assert_eq!(w.scales(c(0.4, 0.0))[0], 1.0);
        let half = w.period(w.scales(c(0.35, 0.0)));
        assert!((half - 0.5 * (w.gait.period() + fast.period())).abs() < 1e-12);
        assert_eq!(w.moving_share(w.scales(c(0.4, 0.0))), 1.0);
    }

    #[test]
    fn a_fast_walk_turns_by_the_differential_stride_at_speed() {
        let mut w = with_fast();
        w.settings.turn_stride_fast = Some(0.4);
        let fast = w.fast.unwrap();
        let t = 0.6;
        let s = w.scales(Command {
            vx: 0.4,
            vy: 0.0,
            wz: 0.2,
        });
        let mut want = fast.targets_scaled(t / w.gait.period() * fast.period(), 1.0);
        let kw = 0.4 * 0.2 / 0.8;
        fast.stride(&mut want, 1.0 + kw, 1.0 - kw);
        assert_eq!(w.targets(t, s, 1.0), want);
        // A player reaches the forward range and plays the fast walk whole.
        let mut p = Player::new(w);
        p.command(Command {
            vx: 0.4,
            vy: 0.0,
            wz: 0.0,
        })
        .unwrap();
        for k in 0..3000 {
            p.targets(k as f64 * 0.01);
        }
        assert_eq!(p.active().vx, 0.4);
        let played = p.targets(30.0);
        assert_eq!(
            played,
            w.targets(30.0 + p.offset, w.scales(p.active()), 1.0)
        );
    }

    #[test]
    fn the_command_played_keeps_within_the_combined_limit_on_its_way() {
        let mut w = walk();
        w.settings.combined = Some(1.0);
        let set = w.settings;
        let turn = Command {
            wz: set.range.turn,
            ..Command::STOP
        };
        let side = Command {
            vy: set.range.lateral,
            ..Command::STOP
        };
        // The largest sum of shares played from a turn to a sidestep, and where it ends.
        let most = |w: OmniWalk| {
            let mut p = Player::new(w);
            p.command(turn).unwrap();
            let mut most: f64 = 0.0;
            for k in 0..3000 {
                if k == 1000 {
                    assert_eq!(p.active(), turn);
                    p.command(side).unwrap();
                }
                p.targets(k as f64 * 0.01);
                if k >= 1000 {
                    most = most.max(set.range_shares(p.active()).iter().sum());
                }
            }
            (most, p.active())
        };
        let (limited, end) = most(w);
        assert!(limited <= 1.0 + 1e-9, "{limited}");
        assert_eq!(end, side);
        // Without the limit the two overlap on the way.
        let (free, _) = most(walk());
        assert!(free > 1.05, "{free}");
    }

    #[test]
    fn a_blended_period_is_kept_off_the_beat_of_the_control_period() {
        let c = 0.02;
        let cycles = |p: f64| p / c;
        for (n, want) in [
            (7.87, 7.8),
            (8.13, 8.2),
            (8.0, 8.2),
            (6.64, 6.64),
            (7.72, 7.72),
        ] {
            assert!(
                (cycles(off_beat(n * c, c, &[0.1, 0.4])) - want).abs() < 1e-9,
                "{n}"
            );
        }
        // Near a walk's own period on a beat it was learned on, the blend's own.
        assert_eq!(off_beat(10.1 * c, c, &[0.25, 10.05 * c]), 10.1 * c);
        assert!((cycles(off_beat(9.1 * c, c, &[0.25, 10.05 * c])) - 9.2).abs() < 1e-9);
        // A player that knows its control period plays a blend off the beat, the walks whole
        // as they are.
        let mut w = with_fast();
        // The fast walk's period: 6.5 control cycles of 20 ms, far from the straight walk's.
        let fast_t = 6.5 * c / 2.0;
        let mut f = preset("paper:robonova-cm-pso").unwrap();
        f.params.set(Param::T, fast_t);
        w.fast = Some(f.gait());
        let (t0, tf) = (w.gait.period(), f.gait().period());
        // A player walking at vx for 40 s, told the control period or not.
        let held = |vx: f64, cycle: Option<f64>| {
            let mut p = Player::new(w);
            if let Some(cycle) = cycle {
                p = p.with_control_period(cycle);
            }
            p.command(Command {
                vx,
                vy: 0.0,
                wz: 0.0,
            })
            .unwrap();
            for k in 0..2000 {
                p.targets(k as f64 * c);
            }
            p
        };
        for (vx, want) in [(0.3, t0), (0.4, tf)] {
            assert_eq!(held(vx, Some(c)).played_period(), want, "{vx}");
        }
        // On the way from the straight walk's period to 6.5 cycles the blend's own period comes
        // near whole numbers of cycles: each is played at least the margin away.
        let mut near = 0;
        for k in 1..100 {
            let vx = 0.3 + 0.1 * k as f64 / 100.0;
            let p = held(vx, Some(c));
            let own = cycles(w.period(w.scales(p.active())));
            let played = cycles(p.played_period());
            // The straight walk's own period (about 18.85 cycles) is on the beat of 19: there the
            // blend's own is played.
            let learned_on = [t0, tf]
                .iter()
                .any(|o| (cycles(*o) - own.round()).abs() < BEAT_MARGIN);
            if learned_on {
                assert_eq!(played, own, "{vx}");
                continue;
            }
            assert!(
                (played - played.round()).abs() >= BEAT_MARGIN - 1e-9,
                "{vx}: {played}"
            );
            assert!(
                (played - own).abs() <= BEAT_MARGIN + 1e-9,
                "{vx}: {own} {played}"
            );
            near += usize::from((own - own.round()).abs() < BEAT_MARGIN);
            // Without the control period the blend's own.
            let q = held(vx, None);
            assert_eq!(q.played_period(), w.period(w.scales(q.active())));
        }
        assert!(near > 5, "{near}");
    }

    #[test]
    fn a_fast_walk_and_its_speed_come_together_in_a_file() {
        let w = with_fast();
        let mut fast = preset("paper:robonova-cm-pso").unwrap();
        fast.params.set(Param::T, fast.params.get(Param::T) * 0.9);
        let file = OmniFile {
            walk: preset("paper:robonova-cm-pso").unwrap(),
            omni: w.settings,
            sideways: None,
            backward: None,
            fast: Some(fast.clone()),
            description: None,
            provenance: None,
        };
        let text = file.to_json().to_string();
        let read = OmniFile::from_json(&text).unwrap();
        assert_eq!(read, file);
        assert_eq!(read.omni_walk().fast, Some(fast.gait()));
        let mut no_speed = file.clone();
        no_speed.omni.straight_speed = None;
        let err = OmniFile::from_json(&no_speed.to_json().to_string()).unwrap_err();
        assert!(
            err.starts_with("field 'fast': a fast walk needs omni.straight_speed"),
            "{err}"
        );
        let no_walk = OmniFile { fast: None, ..file };
        let err = OmniFile::from_json(&no_walk.to_json().to_string()).unwrap_err();
        assert!(
            err.starts_with("omni.straight_speed = 0.3: only a walk with a fast walk"),
            "{err}"
        );
        let mut set = w.settings;
        set.straight_speed = Some(0.4);
        assert_eq!(
            set.check().unwrap_err(),
            "straight_speed = 0.4: must be a speed in (0, 0.4) m/s (below range.forward, the fast walk's)"
        );
    }

    #[test]
    fn an_omni_file_carries_its_backward_walk() {
        let mut back = preset("paper:robonova-cm-pso").unwrap();
        // A backward swing lies outside the paper's table: a walk learned in a space of its own.
        back.params.set(Param::A, -0.1);
        back.space = None;
        let file = OmniFile {
            walk: preset("paper:robonova-cm-pso").unwrap(),
            omni: walk().settings,
            sideways: None,
            backward: Some(back.clone()),
            fast: None,
            description: None,
            provenance: None,
        };
        let text = file.to_json().to_string();
        let read = OmniFile::from_json(&text).unwrap();
        assert_eq!(read, file);
        assert_eq!(read.omni_walk().backward, Some(back.gait()));
        let named = serde_json::json!({"walk": "paper:robonova-cm-pso", "omni": walk().settings,
            "backward": "no-such-walk"});
        assert_eq!(
            OmniFile::from_json(&named.to_string()).unwrap_err(),
            "field 'backward': 'no-such-walk' is not a preset (a walk file's object goes inline)"
        );
    }

    #[test]
    fn the_player_steps_sideways_at_the_blended_period_without_jumps() {
        // The largest change of any target in one 10 ms tick over 8 s of the command.
        let play = |w: OmniWalk| {
            let mut p = Player::new(w);
            p.command(Command {
                vx: 0.0,
                vy: 0.1,
                wz: 0.0,
            })
            .unwrap();
            let dt = 0.01;
            let mut last = p.targets(0.0);
            let mut biggest = 0.0f64;
            for k in 1..800 {
                let now = p.targets(k as f64 * dt);
                let jump = largest_change(&now, &last);
                biggest = biggest.max(jump);
                last = now;
            }
            (p, biggest)
        };
        let w = with_sideways();
        let (mut p, biggest) = play(w);
        let (_, plain) = play(walk());
        let side = w.sideways.unwrap();
        let alone = (1..800)
            .map(|k| {
                largest_change(
                    &side.targets(k as f64 * 0.01),
                    &side.targets((k - 1) as f64 * 0.01),
                )
            })
            .fold(plain, f64::max);
        // The full command reached (accel 0.5 m/s²), played at the sideways walk's period: no
        // target moves more in 10 ms than the two walks' own do (their knee is the paper's).
        assert_eq!(p.active().vy, 0.1);
        assert!(
            biggest < 1.05 * alone,
            "largest change in one tick {biggest}, the walks' own {alone}"
        );
        // Later, the targets are the sideways walk's at the phase the clock has reached.
        let t = 8.0;
        let got = p.targets(t);
        let side = w.sideways.unwrap();
        let found = (0..2000).any(|i| {
            let ts = i as f64 * side.period() / 2000.0;
            side.targets_scaled(ts, 1.0)
                .iter()
                .zip(&got)
                .all(|(a, b)| (a - b).abs() < 2e-3)
        });
        assert!(found, "the player plays the sideways walk at some phase");
    }

    #[test]
    fn turning_in_place_swings_the_legs_against_each_other_and_sidestep_moves_both_feet() {
        let w = walk();
        let oh = w.gait.params.get(Param::Oh);
        let t = 2.0 + 0.25 * w.gait.period();
        let turn = w.targets(t, [0.0, 0.0, 1.0, 0.0, 0.0], 1.0);
        let straight = w.gait.targets_scaled(t, 1.0);
        // Left swing × 0.5, right × −0.5.
        assert!(((turn[0] - oh) - 0.5 * (straight[0] - oh)).abs() < 1e-12);
        assert!(((turn[6] - oh) + 0.5 * (straight[6] - oh)).abs() < 1e-12);
        // Soles parallel: hip + knee + ankle pitch unchanged.
        for o in [0, 6] {
            let sum = |c: &JointTargets| c[o] + c[o + 1] + c[o + 2];
            assert!((sum(&turn) - sum(&straight)).abs() < 1e-12);
        }
        let side = w.targets(t, [0.0, 1.0, 0.0, 0.0, 0.0], 1.0);
        let none = w.targets(t, [0.0, 0.0, 0.0, 0.0, 0.0], 1.0);
        for o in [0, 6] {
            let d = side[o + 3] - none[o + 3];
            assert!((0.0..=0.1 + 1e-12).contains(&d));
            assert!((side[o + 4] - none[o + 4] + d).abs() < 1e-12);
        }
    }

    #[test]
    fn the_sidestep_s_ankle_takes_back_its_share_of_the_hip_roll_within_range() {
        let mut w = walk();
        w.settings.lateral_ankle = 0.25;
        let none = |w: &OmniWalk, t| w.targets(t, [0.0, 0.0, 0.0, 0.0, 0.0], 1.0);
        let mut moved = false;
        for k in 0..50 {
            let t = 2.0 + k as f64 * w.gait.period() / 50.0;
            let (side, still) = (w.targets(t, [0.0, 1.0, 0.0, 0.0, 0.0], 1.0), none(&w, t));
            for o in [0, 6] {
                let d = side[o + 3] - still[o + 3];
                moved |= d > 0.01;
                assert!((side[o + 4] - still[o + 4] + 0.25 * d).abs() < 1e-12);
            }
        }
        assert!(moved);
        // The default (1) is left out of the file, so files written before read alike.
        let json = serde_json::to_value(walk().settings).unwrap();
        assert!(json.get("lateral_ankle").is_none(), "{json}");
        let json = serde_json::to_value(w.settings).unwrap();
        assert_eq!(json["lateral_ankle"], 0.25);
        w.settings.lateral_ankle = 2.5;
        assert_eq!(
            w.settings.check().unwrap_err(),
            "lateral_ankle = 2.5: must be a number in [0, 2]"
        );
    }

    #[test]
    fn turning_turns_the_hip_yaws_against_each_other_with_the_rolls_that_keep_the_soles() {
        let w = walk();
        let period = w.gait.period();
        let tau = w.gait.params.get(Param::Tau);
        let (ly, ry) = (
            GaitJoint::LeftHipYaw.index(),
            GaitJoint::RightHipYaw.index(),
        );
        let none = |t: f64| w.targets(t, [0.0, 0.0, 0.0, 0.0, 0.0], 1.0);
        for k in 0..100 {
            let t = 2.0 + k as f64 * period / 100.0;
            let turn = w.targets(t, [0.0, 0.0, 1.0, 0.0, 0.0], 1.0);
            // The straight walk holds the yaws at 0; turning, the right is the left negated.
            assert_eq!((none(t)[ly], none(t)[ry]), (0.0, 0.0));
            assert!((turn[ly] + turn[ry]).abs() < 1e-12);
            assert!(turn[ly].abs() <= 0.2 + 1e-12);
            for (o, yaw, [hip, ankle]) in [(0, turn[ly], [0.5, -0.1]), (6, turn[ry], [0.4, -0.2])] {
                assert!((turn[o + 3] - none(t)[o + 3] - hip * yaw).abs() < 1e-12);
                assert!((turn[o + 4] - none(t)[o + 4] - ankle * yaw).abs() < 1e-12);
            }
        }
        // The left toes turn from −a to +a while its knee lifts (the leg swings), and back while
        // it stands: counter-clockwise for s_w > 0.
        let lift = 2.0 * period + tau * period;
        let at = |t: f64, sw: f64| w.targets(t, [0.0, 0.0, sw, 0.0, 0.0], 1.0)[ly];
        assert!((at(lift, 1.0) + 0.2).abs() < 1e-9);
        assert!((at(lift + period / 2.0, 1.0) - 0.2).abs() < 1e-9);
        assert!((at(lift + period / 2.0, -0.5) + 0.1).abs() < 1e-9);
        // While turning the walk steps in place with `turn_stride_zero`'s stride; the full
        // forward command keeps the straight walk's.
        let s = &w.settings;
        let c = |vx: f64, wz: f64| Command { vx, vy: 0.0, wz };
        assert_eq!(s.scales(c(0.0, 0.8)), [0.5, 0.0, 1.0]);
        assert_eq!(s.scales(c(0.0, -0.4)), [0.25, 0.0, -0.5]);
        assert_eq!(s.scales(c(0.3, 0.8))[0], 1.0);
    }

    #[test]
    fn turning_at_speed_blends_from_the_yaw_to_the_fast_differential_stride() {
        let mut w = walk();
        w.settings.turn_stride_fast = Some(0.3);
        let oh = w.gait.params.get(Param::Oh);
        let ly = GaitJoint::LeftHipYaw.index();
        let t = 2.0 + 0.3 * w.gait.period();
        let straight = w.gait.targets_scaled(t, 1.0);
        // At the straight walk's stride: no yaw, the legs' swings × (1 ± 0.3·s_w).
        let fast = w.targets(t, [1.0, 0.0, 0.5, 0.0, 0.0], 1.0);
        assert_eq!(fast[ly], 0.0);
        assert!(((fast[0] - oh) - 1.15 * (straight[0] - oh)).abs() < 1e-12);
        assert!(((fast[6] - oh) - 0.85 * (straight[6] - oh)).abs() < 1e-12);
        // Stepping in place while turning (stride 0.5 at s_w = 1): the yaw whole, k_w = 0.5.
        let still = w.targets(t, [0.5, 0.0, 1.0, 0.0, 0.0], 1.0);
        let in_place = {
            let mut v = w;
            v.settings.turn_stride_fast = None;
            v.targets(t, [0.5, 0.0, 1.0, 0.0, 0.0], 1.0)
        };
        assert_eq!(still, in_place);
        // Halfway: half the yaw.
        let half = w.targets(t, [0.75, 0.0, 1.0, 0.0, 0.0], 1.0);
        assert!((half[ly] - 0.5 * still[ly]).abs() < 1e-12);
    }

    #[test]
    fn a_walk_that_turns_at_speed_by_its_stride_turns_and_sidesteps_less_the_faster_it_walks() {
        let mut w = walk();
        // Without a fast turning stride, the whole range at any speed.
        let s = w.settings;
        assert_eq!(s.turn_limit(0.3), s.range.turn);
        w.settings.turn_stride_fast = Some(0.3);
        let s = w.settings;
        assert_eq!(s.turn_limit(0.0), s.range.turn);
        assert_eq!(s.turn_limit(-0.1), s.range.turn);
        assert!((s.turn_limit(0.3) - TURN_AT_SPEED * s.range.turn).abs() < 1e-12);
        let u = s.forward_fraction(0.08);
        assert!((s.turn_limit(0.08) - (1.0 - u) * s.range.turn).abs() < 1e-12);
        assert!((s.lateral_limit(0.08) - (1.0 - u) * s.range.lateral).abs() < 1e-12);
        assert_eq!(s.lateral_limit(0.0), s.range.lateral);
        // The player plays the limit, and the whole turn again once it has stopped walking.
        let mut p = Player::new(w);
        let full = Command {
            vx: 0.3,
            vy: 0.1,
            wz: -0.8,
        };
        p.command(full).unwrap();
        let mut t = 0.0;
        while t < 6.0 {
            p.targets(t);
            let a = p.active();
            assert!(a.wz.abs() <= s.turn_limit(a.vx) + 1e-12, "{a:?}");
            assert!(a.vy.abs() <= s.lateral_limit(a.vx) + 1e-12, "{a:?}");
            t += 0.01;
        }
        assert_eq!(p.active().vx, 0.3);
        assert!((p.active().wz + TURN_AT_SPEED * 0.8).abs() < 1e-12);
        assert!((p.active().vy - TURN_AT_SPEED * 0.1).abs() < 1e-12);
        p.command(Command { vx: 0.0, ..full }).unwrap();
        while t < 12.0 {
            p.targets(t);
            t += 0.01;
        }
        assert_eq!(p.active().wz, -0.8);
    }

    #[test]
    fn the_stride_follows_the_measured_forward_speeds() {
        let mut s = walk().settings;
        // Speeds 0.01, 0.08, 0.2 m/s at a quarter, half and three quarters of the stride; 0.3 at
        // the full stride (stepping in place at stride 0).
        let sx = |s: &OmniSettings, vx: f64| {
            s.scales(Command {
                vx,
                vy: 0.0,
                wz: 0.0,
            })[0]
        };
        for (vx, u) in [
            (0.0, 0.0),
            (0.01, 0.25),
            (0.08, 0.5),
            (0.2, 0.75),
            (0.3, 1.0),
            (0.14, 0.625),
        ] {
            assert!(
                (sx(&s, vx) - u).abs() < 1e-12,
                "{vx}: {} vs {u}",
                sx(&s, vx)
            );
        }
        // Speeds that do not increase are made to, so the stride still rises with vx.
        s.forward_speeds = Some([0.1, 0.05, 0.4]);
        let mut last = -1.0;
        for k in 0..=300 {
            let v = sx(&s, 0.3 * k as f64 / 300.0);
            assert!(v > last, "{k}");
            last = v;
        }
        s.forward_speeds = None;
        assert!((sx(&s, 0.15) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_player_obeys_the_rate_limits_stops_stands_and_restarts() {
        let w = walk();
        let half = w.gait.period() / 2.0;
        let mut p = Player::new(w);
        p.command(Command {
            vx: 0.3,
            vy: 0.0,
            wz: 0.8,
        })
        .unwrap();
        let dt = 0.01;
        let mut last = p.active();
        let mut t = 0.0;
        while t < 6.0 {
            p.targets(t);
            let a = p.active();
            assert!((a.vx - last.vx).abs() <= 0.5 * half + 1e-12);
            assert!((a.wz - last.wz).abs() <= 2.0 * half + 1e-12);
            last = a;
            t += dt;
        }
        assert_eq!(p.active().vx, 0.3);
        assert_eq!(p.amplitude(), 1.0);
        p.command(Command::STOP).unwrap();
        while t < 12.0 {
            p.targets(t);
            t += dt;
        }
        assert!(p.active().is_stop());
        assert_eq!(p.amplitude(), 0.0);
        // Standing is the initial posture.
        assert_eq!(p.targets(t), w.gait.initial_posture());
        p.command(Command {
            vx: -0.1,
            vy: 0.05,
            wz: 0.0,
        })
        .unwrap();
        for _ in 0..300 {
            p.targets(t);
            t += dt;
        }
        assert!(p.amplitude() == 1.0 && p.active().vx == -0.1);
    }

    #[test]
    fn stopping_from_speed_slows_the_stride_before_it_lowers_the_legs() {
        let w = walk();
        let s = w.settings;
        let mut p = Player::new(w);
        p.command(Command {
            vx: 0.3,
            vy: 0.0,
            wz: 0.0,
        })
        .unwrap();
        let dt = 0.01;
        let mut t = 0.0;
        while t < 4.0 {
            p.targets(t);
            t += dt;
        }
        p.command(Command::STOP).unwrap();
        let mut was = 1.0;
        while !p.active().is_stop() || p.amplitude() > 0.0 {
            p.targets(t);
            let share = s.speed_share(s.scales(p.active())[0], 0.0);
            // Whole while the stride is more than a tenth of the way from stepping in place.
            if share > SLOWING_SHARE {
                assert_eq!(p.amplitude(), 1.0, "at {t:.2} s, stride share {share:.3}");
            }
            assert!(p.amplitude() <= was);
            was = p.amplitude();
            t += dt;
            assert!(t < 10.0, "stops within 0.6 s at 0.5 m/s² and a ramp");
        }
    }

    #[test]
    fn stopping_from_turning_by_hip_yaw_slows_the_turn_before_it_lowers_the_legs() {
        // The amplitude the player lowers to, per tick, stopping from turning in place at the
        // full rate; accel 0.8 rad/s² so that the turn takes a second to stop.
        let stop = |turn_yaw: f64| {
            let mut w = walk();
            w.settings.turn_yaw = turn_yaw;
            w.settings.accel[2] = 0.8;
            let mut p = Player::new(w);
            let full = Command {
                vx: 0.0,
                vy: 0.0,
                wz: 0.8,
            };
            p.command(full).unwrap();
            let dt = 0.01;
            let mut t = 0.0;
            while t < 3.0 {
                p.targets(t);
                t += dt;
            }
            assert_eq!(p.active(), full);
            p.command(Command::STOP).unwrap();
            let mut seen = vec![];
            while !p.active().is_stop() || p.amplitude() > 0.0 {
                p.targets(t);
                seen.push((p.active().wz / 0.8, p.amplitude()));
                t += dt;
                assert!(t < 10.0, "stops");
            }
            seen
        };
        // By hip yaw: whole while the turn is more than a tenth of its range.
        for (share, amp) in stop(0.2) {
            if share > SLOWING_SHARE {
                assert_eq!(amp, 1.0, "turning share {share:.3}");
            }
        }
        // By the differential stride alone the legs lower at once, as a walk stepping in place.
        let bare = stop(0.0);
        assert!(bare.iter().any(|&(share, amp)| share > 0.5 && amp < 1.0));
    }

    #[test]
    fn the_combined_limit_scales_a_command_down_along_itself() {
        let mut set = walk().settings;
        let c = Command {
            vx: -0.15,
            vy: 0.05,
            wz: 0.4,
        };
        // No limit: as commanded. Shares 1 + 0.5 + 0.5 = 2 against a limit of 1: halved.
        assert_eq!(set.combined_limit(c), c);
        set.combined = Some(1.0);
        let half = set.combined_limit(c).to_array();
        for (h, v) in half.iter().zip(c.to_array()) {
            assert!((h - 0.5 * v).abs() < 1e-12, "{half:?}");
        }
        // Within it, and forward speeds against the forward range.
        let small = Command {
            vx: 0.15,
            vy: 0.02,
            wz: 0.0,
        };
        assert_eq!(set.combined_limit(small), small);
        // The player plays the scaled command.
        let mut p = Player::new(OmniWalk {
            settings: set,
            ..walk()
        });
        p.command(c).unwrap();
        for k in 0..2000 {
            p.targets(k as f64 * 0.01);
        }
        let played = p.active().to_array();
        for (h, v) in half.iter().zip(played) {
            assert!((h - v).abs() < 1e-9, "{played:?}");
        }
        set.combined = Some(0.0);
        assert_eq!(
            set.check().unwrap_err(),
            "combined = 0: must be a number in (0, 100]"
        );
    }

    #[test]
    fn commands_outside_the_range_are_refused_naming_the_component() {
        let mut p = Player::new(walk());
        let e = p
            .command(Command {
                vx: 0.5,
                vy: 0.0,
                wz: 0.0,
            })
            .unwrap_err();
        assert_eq!(
            e,
            "vx = 0.5: must be in [-0.15, 0.3] m/s (the walk's range)"
        );
        assert!(
            p.command(Command {
                vx: 0.0,
                vy: f64::NAN,
                wz: 0.0
            })
            .is_err()
        );
        assert!(p.target().is_stop());
        let mut bad = walk().settings;
        bad.range.turn = -0.1;
        assert!(bad.check().unwrap_err().starts_with("range.turn = -0.1"));
        bad.range.turn = 0.8;
        bad.turn_yaw = 0.7;
        assert_eq!(
            bad.check().unwrap_err(),
            "turn_yaw = 0.7: must be a number in [-0.6, 0.6]"
        );
        bad.turn_yaw = 0.2;
        bad.yaw_roll[1][0] = f64::NAN;
        assert!(bad.check().unwrap_err().starts_with("yaw_roll[1][0] = NaN"));
        bad.yaw_roll[1][0] = 0.4;
        bad.turn_stride_zero = Some(1.5);
        assert!(
            bad.check()
                .unwrap_err()
                .starts_with("turn_stride_zero = 1.5")
        );
        bad.turn_stride_zero = None;
        bad.forward_speeds = Some([0.1, f64::INFINITY, 0.2]);
        assert!(
            bad.check()
                .unwrap_err()
                .starts_with("forward_speeds[1] = inf")
        );
        bad.forward_speeds = None;
        bad.range.forward = 0.0;
        assert!(bad.check().unwrap_err().starts_with("range.forward = 0"));
        // A walk without a command (range 0) takes only 0 there, and plays it as no scale.
        let mut none = walk().settings;
        none.range.lateral = 0.0;
        none.check().unwrap();
        assert_eq!(
            none.check_command(Command {
                vx: 0.1,
                vy: 0.05,
                wz: 0.0
            })
            .unwrap_err(),
            "vy = 0.05: must be in [0, 0] m/s (the walk's range)"
        );
        assert_eq!(
            none.scales(Command {
                vx: 0.3,
                vy: 0.0,
                wz: 0.0
            }),
            [1.0, 0.0, 0.0]
        );
    }
}

/// An omni walk file (JSON): the straight walk (a gait file's object, or a preset's name) and
/// the command settings, with optional description and provenance.
///
/// ```json
/// {"walk": "learned:t1",
///  "omni": {"range": {"forward": 0.55, "backward": 0.2, "lateral": 0.1, "turn": 0.5},
///           "backward_stride": 0.6, "lateral_roll": 0.08, "turn_stride": 0.6,
///           "accel": [0.5, 0.5, 1.5]}}
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct OmniFile {
    /// The straight walk.
    pub walk: crate::GaitFile,
    /// The command settings.
    pub omni: OmniSettings,
    /// A learned walk that steps left at the sideways range (`"sideways"`: a preset name or a
    /// gait file's object); absent: the sidestep term steps sideways.
    pub sideways: Option<crate::GaitFile>,
    /// A learned walk that walks backwards at the backward range (`"backward"`: a preset name or
    /// a gait file's object); absent: the backward stride walks backwards.
    pub backward: Option<crate::GaitFile>,
    /// A learned walk that walks forward at the forward range, faster than the straight walk
    /// (`"fast"`: a preset name or a gait file's object; it needs `omni.straight_speed`);
    /// absent: the straight walk is the fastest.
    pub fast: Option<crate::GaitFile>,
    /// Free text.
    pub description: Option<String>,
    /// Where it came from, free-form JSON.
    pub provenance: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OmniWire {
    walk: serde_json::Value,
    omni: OmniSettings,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sideways: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    backward: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fast: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    provenance: Option<serde_json::Value>,
}

impl OmniFile {
    /// Parses an omni walk file's text; the error names the field.
    pub fn from_json(text: &str) -> Result<OmniFile, String> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let wire: OmniWire = serde_path_to_error::deserialize(de).map_err(|e| {
            let at = e.path().to_string();
            let inner = e.into_inner().to_string();
            let inner = inner
                .split(" at line ")
                .next()
                .unwrap_or(&inner)
                .to_string();
            if at.is_empty() || at == "." {
                inner
            } else {
                format!("field '{at}': {inner}")
            }
        })?;
        let walk = walk_of("walk", &wire.walk)?;
        let learned = |field: &str, v: &Option<serde_json::Value>| {
            v.as_ref().map(|v| walk_of(field, v)).transpose()
        };
        let sideways = learned("sideways", &wire.sideways)?;
        let backward = learned("backward", &wire.backward)?;
        let fast = learned("fast", &wire.fast)?;
        wire.omni.check().map_err(|e| format!("omni.{e}"))?;
        match (&fast, wire.omni.straight_speed) {
            (Some(_), None) => {
                return Err(
                    "field 'fast': a fast walk needs omni.straight_speed, the straight \
                     walk's own speed, from which it blends in"
                        .into(),
                );
            }
            (None, Some(v)) => {
                return Err(format!(
                    "omni.straight_speed = {v}: only a walk with a fast walk (field 'fast') has one"
                ));
            }
            _ => {}
        }
        Ok(OmniFile {
            walk,
            omni: wire.omni,
            sideways,
            backward,
            fast,
            description: wire.description,
            provenance: wire.provenance,
        })
    }

    /// The file's JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(OmniWire {
            walk: self.walk.to_json(),
            omni: self.omni,
            sideways: self.sideways.as_ref().map(|w| w.to_json()),
            backward: self.backward.as_ref().map(|w| w.to_json()),
            fast: self.fast.as_ref().map(|w| w.to_json()),
            description: self.description.clone(),
            provenance: self.provenance.clone(),
        })
        .expect("plain data")
    }

    /// The walk to play.
    pub fn omni_walk(&self) -> OmniWalk {
        OmniWalk {
            gait: self.walk.gait(),
            settings: self.omni,
            sideways: self.sideways.as_ref().map(|w| w.gait()),
            backward: self.backward.as_ref().map(|w| w.gait()),
            fast: self.fast.as_ref().map(|w| w.gait()),
        }
    }
}

/// The walk of an omni file's field `field`: a preset's name or a gait file's object, checked.
fn walk_of(field: &str, v: &serde_json::Value) -> Result<crate::GaitFile, String> {
    let walk = match v {
        serde_json::Value::String(name) => crate::preset(name).ok_or_else(|| {
            format!("field '{field}': '{name}' is not a preset (a walk file's object goes inline)")
        })?,
        v => crate::GaitFile::from_json(&v.to_string()).map_err(|e| format!("{field}: {e}"))?,
    };
    walk.check().map_err(|e| format!("{field}: {e}"))?;
    Ok(walk)
}
