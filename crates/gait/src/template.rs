//! The walk template: everything about a walk but its parameter values — the model, the knee
//! equation, heading hold and the start-up ramp. It travels as one value through an optimization's
//! configuration, its objective, the gait files it writes and their provenance, so a new setting
//! of the walk is added in one place.
//!
//! ```
//! use gait::{Model, Params, WalkTemplate};
//! let t: WalkTemplate = toml::from_str("model = \"am\"\nknee = \"smooth\"\nramp_steps = 6").unwrap();
//! let g = t.gait(Params::from_vector(Model::Am, &[-0.5, 0.3, 0.3, 0.9, 0.4, 0.3, 0.4, 0.2, 0.2]));
//! assert_eq!(g.startup.ramp_steps, 6.0);
//! assert_eq!(g.knee, gait::KneeVariant::Smooth);
//! ```

use crate::file::GaitFile;
use crate::model::{Model, Params};
use crate::steer::HeadingHold;
use crate::tfs::{Gait, KneeVariant, PAPER_RAMP_STEPS};
use serde::{Deserialize, Serialize};

fn paper_ramp() -> f64 {
    PAPER_RAMP_STEPS
}

fn is_paper_ramp(steps: &f64) -> bool {
    *steps == PAPER_RAMP_STEPS
}

fn is_paper_knee(k: &KneeVariant) -> bool {
    *k == KneeVariant::Paper
}

/// A walk without its parameter values. Fields left out of a config are the paper's: the paper's
/// knee, open loop, a 3-step ramp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkTemplate {
    /// The walking model (sm, am, cm or xm).
    pub model: Model,
    /// The knee equation.
    #[serde(default, skip_serializing_if = "is_paper_knee")]
    pub knee: KneeVariant,
    /// Closed-loop heading hold; `None`: open loop, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_hold: Option<HeadingHold>,
    /// Steps (half-periods) of the start-up amplitude ramp (the paper's 3).
    #[serde(default = "paper_ramp", skip_serializing_if = "is_paper_ramp")]
    pub ramp_steps: f64,
    /// Balance feedback ([`crate::balance`]): fixed gains, or with `tune_balance` the start of the
    /// gains tuned; `None`: none, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub balance: Option<crate::balance::Balance>,
    /// The optimizer tunes the balance gains with the pattern: the search vector is the model's
    /// parameters followed by [`crate::balance::TUNED`].
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tune_balance: bool,
    /// Step timing from foot contact ([`crate::timing`]): fixed, or with `tune_timing` the start
    /// of the gain tuned; `None`: none, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_timing: Option<crate::timing::StepTiming>,
    /// The optimizer tunes step timing's gain (in [0, 1]) with the pattern, after the balance
    /// gains in the search vector.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tune_timing: bool,
    /// The speed servo ([`crate::pace`]); `None`: none, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_servo: Option<crate::pace::SpeedServo>,
    /// The optimizer tunes the speed servo's gain (in [`SPEED_GAIN_BOUNDS`]) with the pattern,
    /// last in the search vector.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tune_speed: bool,
    /// The sidestep term ([`crate::sidestep`]): fixed, or with `tune_sidestep` the start of the
    /// term tuned; `None`: none, the paper's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sidestep: Option<crate::sidestep::Sidestep>,
    /// The optimizer tunes the sidestep ([`crate::sidestep::TUNED`], in
    /// [`crate::sidestep::TUNED_BOUNDS`]) with the pattern, last in the search vector.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tune_sidestep: bool,
}

/// One feedback gain that an optimization tunes with the pattern: its name (as gait files and
/// history columns name it) and its search box.
#[derive(Debug, Clone, PartialEq)]
pub struct TunedGain {
    /// The name, e.g. `balance.ankle_pitch.kp` or `step_timing.gain`.
    pub name: String,
    /// The box [lo, hi].
    pub bounds: [f64; 2],
}

/// The box of step timing's tuned gain.
pub const TIMING_GAIN_BOUNDS: [f64; 2] = [0.0, 1.0];

/// The box of the speed servo's tuned gain (stride per m/s of error per step).
pub const SPEED_GAIN_BOUNDS: [f64; 2] = [0.0, 2.0];

impl WalkTemplate {
    /// The paper's walk of `model`: paper knee, open loop, 3-step ramp.
    pub fn paper(model: Model) -> WalkTemplate {
        WalkTemplate {
            model,
            knee: KneeVariant::Paper,
            heading_hold: None,
            ramp_steps: PAPER_RAMP_STEPS,
            balance: None,
            tune_balance: false,
            step_timing: None,
            tune_timing: false,
            speed_servo: None,
            tune_speed: false,
            sidestep: None,
            tune_sidestep: false,
        }
    }

    /// Checks the ranges: a finite ramp ≥ 0 and a finite heading gain; the message names the field.
    pub fn check(&self) -> Result<(), String> {
        if !(self.ramp_steps.is_finite() && self.ramp_steps >= 0.0) {
            return Err(format!(
                "ramp_steps = {}: must be a number ≥ 0 (the paper's ramp is 3 steps)",
                self.ramp_steps
            ));
        }
        if let Some(h) = self.heading_hold
            && !h.gain.is_finite()
        {
            return Err(format!(
                "heading_hold.gain = {}: must be a number (stride change per radian of heading error)",
                h.gain
            ));
        }
        if let Some(b) = &self.balance {
            b.check()?;
        }
        if let Some(t) = &self.step_timing {
            t.check()?;
        }
        if let Some(p) = &self.speed_servo {
            p.check()?;
        }
        if let Some(s) = &self.sidestep {
            s.check()?;
        }
        Ok(())
    }

    /// The walk to play with parameters `params`.
    pub fn gait(&self, params: Params) -> Gait {
        let mut g = Gait::new(self.model, params);
        g.knee = self.knee;
        g.heading = self.heading_hold;
        g.balance = self.balance;
        g.timing = self.step_timing;
        g.pace = self.speed_servo;
        g.sidestep = self.sidestep;
        g.startup.ramp_steps = self.ramp_steps;
        g
    }

    /// The feedback gains the search vector carries after the model's parameters, in order: the
    /// balance gains ([`crate::balance::TUNED`]) with `tune_balance`, step timing's gain with
    /// `tune_timing`, the speed servo's with `tune_speed`, the sidestep with `tune_sidestep`.
    pub fn tuned(&self) -> Vec<TunedGain> {
        let mut out = Vec::new();
        if self.tune_balance {
            for (g, b) in crate::balance::TUNED
                .iter()
                .zip(crate::balance::TUNED_BOUNDS)
            {
                out.push(TunedGain {
                    name: format!("balance.{g}"),
                    bounds: b,
                });
            }
        }
        if self.tune_timing {
            out.push(TunedGain {
                name: "step_timing.gain".into(),
                bounds: TIMING_GAIN_BOUNDS,
            });
        }
        if self.tune_speed {
            out.push(TunedGain {
                name: "speed_servo.gain".into(),
                bounds: SPEED_GAIN_BOUNDS,
            });
        }
        if self.tune_sidestep {
            for (name, bounds) in crate::sidestep::TUNED
                .iter()
                .zip(crate::sidestep::TUNED_BOUNDS)
            {
                out.push(TunedGain {
                    name: format!("sidestep.{name}"),
                    bounds,
                });
            }
        }
        out
    }

    /// The tuned values of a walk with these settings (the template's own where the walk has
    /// none), in [`WalkTemplate::tuned`]'s order.
    pub fn tuned_values(&self, walk: &Gait) -> Vec<f64> {
        let (balance, timing, pace) = (walk.balance, walk.timing, walk.pace);
        let mut out = Vec::new();
        if self.tune_balance {
            out.extend(balance.or(self.balance).unwrap_or_default().to_vector());
        }
        if self.tune_timing {
            out.push(timing.or(self.step_timing).unwrap_or_default().gain);
        }
        if self.tune_speed {
            out.push(pace.or(self.speed_servo).unwrap_or_default().gain);
        }
        if self.tune_sidestep {
            let step = walk.sidestep.or(self.sidestep).unwrap_or_default();
            out.extend(step.to_vector());
        }
        out
    }

    /// The model's parameters of a search point `x`, and the template with the point's gains when
    /// it tunes them.
    pub fn split(&self, x: &[f64]) -> (Params, WalkTemplate) {
        let n = self.model.params().len();
        let mut t = *self;
        let mut rest = x.get(n..).unwrap_or_default();
        let k = crate::balance::TUNED.len();
        if self.tune_balance && rest.len() >= k {
            t.balance = Some(self.balance.unwrap_or_default().with_vector(&rest[..k]));
            rest = &rest[k..];
        }
        if self.tune_timing && !rest.is_empty() {
            let timing = self.step_timing.unwrap_or_default();
            t.step_timing = Some(crate::timing::StepTiming {
                gain: rest[0],
                ..timing
            });
            rest = &rest[1..];
        }
        if self.tune_speed && !rest.is_empty() {
            let servo = self.speed_servo.unwrap_or_default();
            t.speed_servo = Some(crate::pace::SpeedServo {
                gain: rest[0],
                ..servo
            });
            rest = &rest[1..];
        }
        let k = crate::sidestep::TUNED.len();
        if self.tune_sidestep && rest.len() >= k {
            t.sidestep = Some(self.sidestep.unwrap_or_default().with_vector(&rest[..k]));
        }
        (Params::from_vector(self.model, &x[..n.min(x.len())]), t)
    }

    /// A gait file of this walk with parameters `params` (nothing else set).
    pub fn file(&self, params: Params) -> GaitFile {
        let mut g = GaitFile::new(self.model, params);
        g.knee = self.knee;
        g.heading = self.heading_hold;
        g.balance = self.balance;
        g.timing = self.step_timing;
        g.pace = self.speed_servo;
        g.sidestep = self.sidestep;
        g.ramp_steps = self.ramp_steps;
        g
    }

    /// The template of a gait file.
    pub fn of(file: &GaitFile) -> WalkTemplate {
        WalkTemplate {
            model: file.model,
            knee: file.knee,
            heading_hold: file.heading,
            ramp_steps: file.ramp_steps,
            balance: file.balance,
            tune_balance: false,
            step_timing: file.timing,
            tune_timing: false,
            speed_servo: file.pace,
            tune_speed: false,
            sidestep: file.sidestep,
            tune_sidestep: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tuned_gains_follow_the_models_parameters_in_order() {
        let mut t = WalkTemplate::paper(Model::Am);
        t.tune_balance = true;
        t.tune_timing = true;
        t.tune_speed = true;
        t.step_timing = Some(crate::StepTiming {
            gain: 0.1,
            limit: 0.05,
            clearance: 0.0,
        });
        t.speed_servo = Some(crate::SpeedServo {
            speed: 0.4,
            gain: 0.2,
            ..Default::default()
        });
        let names: Vec<String> = t.tuned().into_iter().map(|g| g.name).collect();
        assert_eq!(names.len(), 10);
        assert_eq!(names[0], "balance.ankle_pitch.kp");
        assert_eq!(names[8..], ["step_timing.gain", "speed_servo.gain"]);
        let plain = Gait::new(Model::Am, Params::default());
        assert_eq!(t.tuned_values(&plain)[8..], [0.1, 0.2]);
        let n = Model::Am.params().len();
        let mut x = vec![0.3; n];
        x.extend((0..8).map(|i| i as f64 / 100.0));
        x.extend([0.7, 1.5]);
        let (_, got) = t.split(&x);
        assert_eq!(got.balance.unwrap().hip_roll, [0.06, 0.07]);
        assert_eq!(got.step_timing.unwrap().gain, 0.7);
        assert_eq!(got.step_timing.unwrap().limit, 0.05);
        assert_eq!(got.speed_servo.unwrap().gain, 1.5);
        assert_eq!(got.speed_servo.unwrap().speed, 0.4);
        // The sidestep comes last: roll, phase, ankle, yaw.
        t.tune_sidestep = true;
        let names: Vec<String> = t.tuned().into_iter().map(|g| g.name).collect();
        assert_eq!(
            names[10..],
            [
                "sidestep.roll",
                "sidestep.phase",
                "sidestep.ankle",
                "sidestep.yaw"
            ]
        );
        x.extend([0.1, -0.2, 0.9, 0.05]);
        let (_, got) = t.split(&x);
        let step = got.sidestep.unwrap();
        assert_eq!(
            (step.roll, step.phase, step.ankle, step.yaw),
            (0.1, -0.2, 0.9, 0.05)
        );
        assert_eq!(got.gait(Params::default()).sidestep, Some(step));
        assert_eq!(
            t.tuned_values(&got.gait(Params::default()))[10..],
            [0.1, -0.2, 0.9, 0.05]
        );
        // Without tuning the search vector is the model's parameters alone.
        assert!(WalkTemplate::paper(Model::Am).tuned().is_empty());
    }
}
