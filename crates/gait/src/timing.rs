//! Step timing from foot contact (this project's, beside the paper's open-loop walk): the pattern's
//! clock is sped up or slowed down so that each foot lands at the phase at which it lands when
//! undisturbed. Stored in a gait file as `"step_timing": {...}`; a walk without it plays bit for
//! bit as before.
//!
//! The paper's walk is a pattern of time. When a push or a trip makes a foot land early or late,
//! the pattern goes on as if nothing had happened and the legs fall out of step with the body.
//! Step timing watches the two soles' heights — what each plant perceives: the in-process
//! simulation's sole bodies, or in the league server the forward kinematics of the perceived joint
//! angles and torso orientation (the league's robots have no foot sensors) — and detects each
//! **touchdown**: a sole that rose more than `clearance` above the other one comes back within
//! half of it. The touchdown's phase is the leg's own phase on the pattern's clock (the left leg's
//! ψ = τ/T mod 1, the right leg's (τ + T/2)/T mod 1, as the right side follows the left half a period
//! later). The first [`REFERENCE_STEPS`] touchdowns of each foot after the start-up ramp and one
//! more period give that foot's reference phase ψ* (their circular mean); every later one gives the
//! error e = ψ* − ψ (wrapped into [−½, ½)): positive when the foot landed early, the body ahead of the
//! pattern; ψ* then moves by [`REFERENCE_RATE`]·e towards ψ, so a lasting drift of the walk's own
//! timing is absorbed instead of changing the cadence for good. The clock gains
//!
//! Δτ = clamp(gain·e, −limit, limit)·T
//!
//! spread evenly over the next half period together with what is left of the previous one (the
//! clock runs at 1 + Δτ/(T/2), that pace kept within 1 ± [`MAX_RATE`]: never backwards): `gain` 1
//! re-synchronises the pattern with the feet within a step, 0 is open loop; no jump in the
//! targets.
//!
//! ```
//! use gait::timing::{StepClock, StepTiming};
//! let timing = StepTiming { gain: 1.0, limit: 0.25, clearance: 0.01 };
//! let mut clock = StepClock::new(timing, 1.0, 0.0);
//! // A left foot that lifts and lands at phase 0.5 four times sets its reference (three) and then
//! // lands on time: no correction.
//! let mut landings = Vec::new();
//! for k in 0..100 {
//!     let t = k as f64 * 0.1;
//!     let up = (t.fract() - 0.2).abs() < 0.15; // lifted over phases 0.1 ..= 0.3, landing at 0.4
//!     if let Some(l) = clock.heard(t, [if up { 0.03 } else { 0.0 }, 0.0], 0.1) {
//!         landings.push(l);
//!     }
//! }
//! assert!(landings.len() >= 8);
//! assert!(landings.iter().all(|l| l.correction.abs() < 1e-9));
//! ```

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Touchdowns of each foot that set its reference phase.
pub const REFERENCE_STEPS: usize = 3;

/// How far each later touchdown moves its foot's reference phase towards itself (fraction of
/// the error).
pub const REFERENCE_RATE: f64 = 0.2;

/// The largest change of the clock's pace while a correction is spread (the clock runs between
/// 0.1 and 1.9 times the walk's time).
pub const MAX_RATE: f64 = 0.9;

/// The per-touchdown correction when a file gives none (fraction of the period).
pub const DEFAULT_LIMIT: f64 = 0.1;

/// The lift that marks a foot as swinging when a file gives none (m).
pub const DEFAULT_CLEARANCE: f64 = 0.005;

/// Step timing's settings (`"step_timing": {"gain": …, "limit": …, "clearance": …}`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepTiming {
    /// The fraction of a touchdown's phase error corrected (0 ..= 1; 0: open loop).
    pub gain: f64,
    /// The largest correction per touchdown (fraction of the period, 0 ..= 0.4; 0 takes
    /// [`DEFAULT_LIMIT`]).
    pub limit: f64,
    /// How far (m) a sole must rise above the other one to count as swinging (0 ..= 0.1; 0 takes
    /// [`DEFAULT_CLEARANCE`]); it has landed when back within half of it.
    pub clearance: f64,
}

impl StepTiming {
    /// Checks every field's range; the message names the field.
    pub fn check(&self) -> Result<(), String> {
        for (name, v, max, what) in [
            ("gain", self.gain, 1.0, "of the phase error"),
            ("limit", self.limit, 0.4, "of a period; 0: 0.1"),
            ("clearance", self.clearance, 0.1, "m; 0: 0.005"),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(format!(
                    "step_timing.{name} = {v}: must be a number in [0, {max}] ({what})"
                ));
            }
        }
        Ok(())
    }

    /// The per-touchdown limit in force (fraction of the period).
    pub fn saturation(&self) -> f64 {
        if self.limit > 0.0 {
            self.limit
        } else {
            DEFAULT_LIMIT
        }
    }

    /// The swing threshold in force (m).
    pub fn lift(&self) -> f64 {
        if self.clearance > 0.0 {
            self.clearance
        } else {
            DEFAULT_CLEARANCE
        }
    }
}

/// One detected touchdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdown {
    /// Which foot (0 left, 1 right).
    pub foot: usize,
    /// Its leg's phase on the pattern's clock (0 ..= 1).
    pub phase: f64,
    /// The clock's correction it asked for (s); 0 while the reference is being taken.
    pub correction: f64,
}

/// The running circular mean of a foot's touchdown phases.
#[derive(Debug, Clone, Copy, Default)]
struct Reference {
    sin: f64,
    cos: f64,
    count: usize,
}

impl Reference {
    fn phase(&self) -> f64 {
        (self.sin.atan2(self.cos) / TAU).rem_euclid(1.0)
    }
}

/// The pattern's clock during one walk: its offset from the walk's time, the correction being
/// spread, each foot's swing state and reference phase.
#[derive(Debug, Clone)]
pub struct StepClock {
    timing: StepTiming,
    period: f64,
    /// Pattern time before which touchdowns are not used (the ramp and one more period).
    from: f64,
    offset: f64,
    rate: f64,
    left: f64,
    lifted: [bool; 2],
    /// Each sole's height above the other at the previous perception.
    above: [f64; 2],
    reference: [Reference; 2],
}

impl StepClock {
    /// A clock for a walk of period `period` (s) whose start-up ramp lasts `ramp` s.
    pub fn new(timing: StepTiming, period: f64, ramp: f64) -> StepClock {
        StepClock {
            timing,
            period,
            from: ramp + period,
            offset: 0.0,
            rate: 0.0,
            left: 0.0,
            lifted: [false; 2],
            above: [f64::NAN; 2],
            reference: [Reference::default(); 2],
        }
    }

    /// The clock of `gait`'s step timing option, if it has one.
    pub fn of(gait: &crate::Gait) -> Option<StepClock> {
        gait.timing
            .map(|t| StepClock::new(t, gait.period(), gait.ramp_seconds()))
    }

    /// The pattern's time (s) at walk time `t`.
    pub fn time(&self, t: f64) -> f64 {
        t + self.offset
    }

    /// How far (s) the pattern's clock is ahead of the walk's.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Hears the soles' heights `soles` (left, right; m, any common origin) perceived at walk time
    /// `t`, `dt` s after the previous perception: advances the clock by the correction being
    /// spread and returns the touchdown detected, if any.
    pub fn heard(&mut self, t: f64, soles: [f64; 2], dt: f64) -> Option<Touchdown> {
        let step = dt.min(self.left).max(0.0);
        self.offset += self.rate * step;
        self.left -= step;
        if !soles.iter().all(|z| z.is_finite()) {
            return None;
        }
        let lift = self.timing.lift();
        let mut landed = None;
        for foot in 0..2 {
            let above = soles[foot] - soles[1 - foot];
            let before = std::mem::replace(&mut self.above[foot], above);
            if above > lift {
                self.lifted[foot] = true;
            } else if self.lifted[foot] && above < 0.5 * lift {
                self.lifted[foot] = false;
                // When, between the two perceptions, the sole came down through half the lift
                // (linearly interpolated: touchdowns are timed finer than the control period).
                let late = if before.is_finite() && before > above {
                    ((0.5 * lift - above) / (before - above)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                landed = Some((foot, late * dt));
            }
        }
        let (foot, late) = landed?;
        let tau = self.time(t) - late;
        let own = tau + foot as f64 * self.period / 2.0;
        let phase = (own / self.period).rem_euclid(1.0);
        let mut touchdown = Touchdown {
            foot,
            phase,
            correction: 0.0,
        };
        if tau < self.from {
            return Some(touchdown);
        }
        let r = &mut self.reference[foot];
        if r.count < REFERENCE_STEPS {
            r.sin += (TAU * phase).sin();
            r.cos += (TAU * phase).cos();
            r.count += 1;
            return Some(touchdown);
        }
        let e = (r.phase() - phase + 0.5).rem_euclid(1.0) - 0.5;
        // The reference follows the touchdowns slowly: a lasting change of the walk's own timing
        // (it speeds up after the ramp) is not taken for a disturbance, which would change the
        // cadence for good.
        let follow = (TAU * REFERENCE_RATE * -e).sin_cos();
        let (s0, c0) = (r.sin, r.cos);
        r.sin = s0 * follow.1 + c0 * follow.0;
        r.cos = c0 * follow.1 - s0 * follow.0;
        let limit = self.timing.saturation();
        let c = (self.timing.gain * e).clamp(-limit, limit) * self.period;
        // The correction still to spread joins the new one, over the next half period; the clock
        // never runs slower than a tenth of its pace (nor backwards), however they add up.
        let half = self.period / 2.0;
        let most = MAX_RATE * half;
        let pending = (self.rate * self.left.max(0.0) + c).clamp(-most, most);
        self.rate = pending / half;
        self.left = half;
        touchdown.correction = c;
        Some(touchdown)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sole heights of a walk of period 1 s whose left foot swings over phases [a, a + 0.3) and the
    /// right half a period later, 3 cm high.
    fn soles(tau: f64, a: f64) -> [f64; 2] {
        let up = |own: f64| {
            let p = (own - a).rem_euclid(1.0);
            if p < 0.3 { 0.03 } else { 0.0 }
        };
        [up(tau), up(tau + 0.5)]
    }

    /// Plays `n` perceptions of 10 ms where the feet follow the body's own time shifted by
    /// `shift(t)` s, returning the touchdowns and the clock.
    fn play(gain: f64, n: usize, shift: impl Fn(f64) -> f64) -> (Vec<Touchdown>, StepClock) {
        let timing = StepTiming {
            gain,
            limit: 0.2,
            clearance: 0.01,
        };
        let mut clock = StepClock::new(timing, 1.0, 0.5);
        let mut out = Vec::new();
        for k in 1..=n {
            let t = k as f64 * 0.01;
            if let Some(d) = clock.heard(t, soles(t + shift(t), 0.1), 0.01) {
                out.push(d);
            }
        }
        (out, clock)
    }

    #[test]
    fn on_time_touchdowns_set_the_reference_and_ask_for_nothing() {
        let (landings, clock) = play(1.0, 1000, |_| 0.0);
        assert!(landings.len() >= 18);
        // Within one sample (10 ms) of the reference.
        assert!(landings.iter().all(|l| l.correction.abs() < 0.011));
        assert!(clock.offset().abs() < 0.011);
        // The left leg lands at its phase 0.4, the right at its own 0.4 too.
        assert!(landings.iter().all(|l| (l.phase - 0.4).abs() < 0.011));
    }

    #[test]
    fn a_body_that_gets_ahead_speeds_the_clock_up_and_resynchronises() {
        // At 5 s the body jumps 0.1 s ahead of the pattern (a push forward): its feet land early.
        let (landings, clock) = play(1.0, 1500, |t| if t >= 5.0 { 0.1 } else { 0.0 });
        let first = landings.iter().find(|l| l.correction != 0.0).unwrap();
        assert!(first.correction > 0.0, "{first:?}");
        assert!((clock.offset() - 0.1).abs() < 0.015, "{}", clock.offset());
        // And behind: the clock slows down.
        let (_, clock) = play(0.5, 1500, |t| if t >= 5.0 { -0.1 } else { 0.0 });
        assert!(
            clock.offset() < -0.05 && clock.offset() > -0.115,
            "{}",
            clock.offset()
        );
    }

    #[test]
    fn gain_zero_and_the_limit() {
        let (_, clock) = play(0.0, 1500, |t| if t >= 5.0 { 0.1 } else { 0.0 });
        assert_eq!(clock.offset(), 0.0);
        // One touchdown corrects at most limit · T.
        let timing = StepTiming {
            gain: 1.0,
            limit: 0.02,
            clearance: 0.01,
        };
        let mut clock = StepClock::new(timing, 1.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 1..=1500 {
            let t = k as f64 * 0.01;
            let shift = if t >= 6.0 { 0.2 } else { 0.0 };
            if let Some(d) = clock.heard(t, soles(t + shift, 0.1), 0.01) {
                worst = worst.max(d.correction.abs());
            }
        }
        assert!(worst > 0.0 && worst <= 0.02 + 1e-12, "{worst}");
    }

    #[test]
    fn the_clock_never_runs_backwards() {
        // The largest limit, and a body that falls ever further behind: every touchdown asks for
        // −0.4 T while the one before is still being spread.
        let timing = StepTiming {
            gain: 1.0,
            limit: 0.4,
            clearance: 0.01,
        };
        let mut clock = StepClock::new(timing, 1.0, 0.0);
        let mut last = f64::NEG_INFINITY;
        for k in 1..=3000 {
            let t = k as f64 * 0.01;
            let lag = if t > 5.0 { 0.45 * (t - 5.0) } else { 0.0 };
            clock.heard(t, soles(t - lag, 0.1), 0.01);
            assert!(
                clock.time(t) > last,
                "t {t}: {} after {last}",
                clock.time(t)
            );
            last = clock.time(t);
        }
        assert!(clock.offset() < -1.0);
    }

    #[test]
    fn touchdowns_during_the_ramp_are_not_used_and_bad_settings_are_named() {
        let timing = StepTiming {
            gain: 1.0,
            ..StepTiming::default()
        };
        let mut clock = StepClock::new(timing, 1.0, 10.0);
        for k in 1..=800 {
            let t = k as f64 * 0.01;
            clock.heard(t, soles(t + if t > 4.0 { 0.2 } else { 0.0 }, 0.1), 0.01);
        }
        assert_eq!(clock.offset(), 0.0);
        let bad = StepTiming {
            gain: 1.5,
            ..timing
        };
        assert!(
            bad.check()
                .unwrap_err()
                .starts_with("step_timing.gain = 1.5")
        );
        let bad = StepTiming {
            clearance: f64::NAN,
            ..timing
        };
        assert!(bad.check().unwrap_err().contains("step_timing.clearance"));
        assert!(timing.check().is_ok());
    }
}
