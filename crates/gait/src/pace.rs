//! The speed servo (this project's, beside the paper's open-loop walk): the stride adapts so that
//! the walk keeps a commanded speed. Stored in a gait file as `"speed_servo": {...}`; a walk
//! without it plays bit for bit as before.
//!
//! A straight walk's speed is what its pattern happens to give — and less on a slippery floor,
//! with a heavier robot or a weaker servo. The servo measures the torso's progress along the
//! heading the walk began with over the last period T (the torso's position: the in-process
//! simulation's, or the league server's perceived one), so the sway within a step averages out,
//! and at every step boundary (each T/2 on the pattern's clock, from [`SETTLE_PERIODS`] periods
//! after the start-up ramp, when the walk has gathered its speed) sets the stride s (the hip pitch
//! swing about Oh times s, the ankle keeping the sole parallel, as the commanded walk's stride,
//! [`crate::omni`]):
//!
//! s ← clamp(s + clamp(gain·(speed − v), ±[`MAX_STEP_CHANGE`]), min, max)
//!
//! an integral controller whose gain is the stride change per m/s of error per step, rate
//! limited so that no step is much longer than the one before. s starts at
//! 1 (the walk as learned), so a walk commanded at its own speed plays as before until it is
//! slowed down or sped up.
//!
//! ```
//! use gait::pace::{Pace, SpeedServo};
//! let servo = SpeedServo { speed: 0.5, gain: 0.4, ..SpeedServo::default() };
//! let mut pace = Pace::new(servo, 1.0, 0.0);
//! // A robot walking 0.3 m/s straight along +x: the stride grows at every step, up to its max.
//! for k in 0..=1000 {
//!     let t = k as f64 * 0.01;
//!     pace.heard(t, [0.3 * t, 0.0], 0.0);
//! }
//! assert_eq!(pace.stride(), 1.2);
//! ```

use crate::tfs::{Gait, JointTargets};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

fn default_min() -> f64 {
    0.5
}

fn default_max() -> f64 {
    1.2
}

/// The largest stride change at one step boundary.
pub const MAX_STEP_CHANGE: f64 = 0.05;

/// Periods after the start-up ramp before the servo acts (the walk is still gathering speed).
pub const SETTLE_PERIODS: f64 = 3.0;

/// The speed servo's settings (`"speed_servo": {"speed": …, "gain": …, "min": …, "max": …}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedServo {
    /// The commanded speed (m/s along the walk's starting heading, in (0, 10]).
    pub speed: f64,
    /// Stride change per m/s of speed error, at each step (0 ..= 10; 0: the stride stays 1).
    pub gain: f64,
    /// The smallest stride (0 ..= max; default 0.5).
    #[serde(default = "default_min")]
    pub min: f64,
    /// The largest stride (min ..= 2; default 1.2).
    #[serde(default = "default_max")]
    pub max: f64,
}

impl Default for SpeedServo {
    fn default() -> SpeedServo {
        SpeedServo {
            speed: 1.0,
            gain: 0.0,
            min: default_min(),
            max: default_max(),
        }
    }
}

impl SpeedServo {
    /// Checks every field's range; the message names the field.
    pub fn check(&self) -> Result<(), String> {
        let field = |name: &str, v: f64, lo: f64, hi: f64, what: &str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "speed_servo.{name} = {v}: must be a number in [{lo}, {hi}] ({what})"
                ))
            }
        };
        if !(self.speed.is_finite() && self.speed > 0.0 && self.speed <= 10.0) {
            return Err(format!(
                "speed_servo.speed = {}: must be a number in (0, 10] (m/s)",
                self.speed
            ));
        }
        field("gain", self.gain, 0.0, 10.0, "stride per m/s")?;
        field("max", self.max, 0.0, 2.0, "stride")?;
        field("min", self.min, 0.0, self.max, "stride, at most max")
    }
}

/// The speed servo during one walk: the stride, the positions of the last period and the heading
/// the walk began with.
#[derive(Debug, Clone)]
pub struct Pace {
    servo: SpeedServo,
    period: f64,
    from: f64,
    stride: f64,
    next: f64,
    heading: Option<[f64; 2]>,
    window: VecDeque<(f64, [f64; 2])>,
}

impl Pace {
    /// The servo of a walk of period `period` (s) whose start-up ramp lasts `ramp` s.
    pub fn new(servo: SpeedServo, period: f64, ramp: f64) -> Pace {
        Pace {
            servo,
            period,
            from: ramp + SETTLE_PERIODS * period,
            stride: 1.0,
            next: 0.0,
            heading: None,
            window: VecDeque::new(),
        }
    }

    /// The servo of `gait`'s speed servo option, if it has one.
    pub fn of(gait: &Gait) -> Option<Pace> {
        gait.pace
            .map(|s| Pace::new(s, gait.period(), gait.ramp_seconds()))
    }

    /// The stride in force.
    pub fn stride(&self) -> f64 {
        self.stride
    }

    /// The speed (m/s) along the starting heading over the last period, once a period is heard.
    pub fn speed(&self) -> Option<f64> {
        let (&(t0, p0), &(t1, p1), d) = (self.window.front()?, self.window.back()?, self.heading?);
        (t1 - t0 >= 0.99 * self.period)
            .then(|| ((p1[0] - p0[0]) * d[0] + (p1[1] - p0[1]) * d[1]) / (t1 - t0))
    }

    /// Hears the torso's horizontal position `pos` (m) and heading `yaw` (rad) at pattern time
    /// `tau` (s); at a step boundary from one period after the ramp, updates the stride.
    pub fn heard(&mut self, tau: f64, pos: [f64; 2], yaw: f64) {
        if !(pos.iter().all(|v| v.is_finite()) && yaw.is_finite()) {
            return;
        }
        self.heading.get_or_insert([yaw.cos(), yaw.sin()]);
        self.window.push_back((tau, pos));
        while self
            .window
            .get(1)
            .is_some_and(|&(t, _)| tau - t >= self.period - 1e-9)
        {
            self.window.pop_front();
        }
        if tau + 1e-9 < self.next {
            return;
        }
        let half = self.period / 2.0;
        self.next = ((tau + 1e-9) / half).floor() * half + half;
        if tau < self.from {
            return;
        }
        if let Some(v) = self.speed() {
            let s = &self.servo;
            let change = (s.gain * (s.speed - v)).clamp(-MAX_STEP_CHANGE, MAX_STEP_CHANGE);
            self.stride = (self.stride + change).clamp(s.min, s.max);
        }
    }

    /// Applies the stride to `cmd` (a walking command of `gait`).
    pub fn apply(&self, gait: &Gait, cmd: &mut JointTargets) {
        if self.stride != 1.0 {
            gait.stride(cmd, self.stride, self.stride);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo(gain: f64) -> SpeedServo {
        SpeedServo {
            speed: 0.5,
            gain,
            min: 0.6,
            max: 1.4,
        }
    }

    /// A robot whose speed is `k`·stride m/s along heading `yaw`, for `secs` s of 10 ms steps.
    fn walk(pace: &mut Pace, k: f64, yaw: f64, secs: f64) {
        let mut p = [0.0f64; 2];
        for i in 0..=(secs * 100.0) as usize {
            let t = i as f64 * 0.01;
            pace.heard(t, p, yaw);
            let v = k * pace.stride();
            p[0] += 0.01 * v * yaw.cos();
            p[1] += 0.01 * v * yaw.sin();
        }
    }

    #[test]
    fn the_stride_settles_where_the_speed_is_the_commanded_one() {
        // A robot too fast (0.8 m/s at stride 1) shortens its stride to 0.625; along any heading.
        for yaw in [0.0, 2.0] {
            let mut pace = Pace::new(servo(0.5), 0.5, 0.5);
            walk(&mut pace, 0.8, yaw, 30.0);
            assert!((pace.stride() - 0.625).abs() < 0.01, "{}", pace.stride());
            assert!((pace.speed().unwrap() - 0.5).abs() < 0.01);
        }
        // Too slow: it lengthens, up to its max.
        let mut pace = Pace::new(servo(0.5), 0.5, 0.5);
        walk(&mut pace, 0.2, 0.0, 30.0);
        assert_eq!(pace.stride(), 1.4);
    }

    #[test]
    fn gain_zero_keeps_the_walk_and_bad_settings_are_named() {
        let mut pace = Pace::new(servo(0.0), 0.5, 0.5);
        walk(&mut pace, 0.8, 0.0, 10.0);
        assert_eq!(pace.stride(), 1.0);
        let bad = SpeedServo {
            min: 1.5,
            ..servo(0.1)
        };
        assert!(
            bad.check()
                .unwrap_err()
                .starts_with("speed_servo.min = 1.5")
        );
        let bad = SpeedServo {
            speed: 0.0,
            ..servo(0.1)
        };
        assert!(
            bad.check()
                .unwrap_err()
                .starts_with("speed_servo.speed = 0")
        );
        assert!(servo(0.1).check().is_ok());
    }

    #[test]
    fn the_stride_scales_the_hip_swing_about_oh_with_soles_parallel() {
        let mut g = crate::preset("paper:robonova-cm-pso").unwrap().gait();
        g.pace = Some(servo(0.5));
        let mut pace = Pace::of(&g).unwrap();
        pace.stride = 0.5;
        let straight = g.targets(3.0);
        let mut cmd = straight;
        pace.apply(&g, &mut cmd);
        let oh = g.params.get(crate::Param::Oh);
        for o in [0, 6] {
            assert!(((cmd[o] - oh) - 0.5 * (straight[o] - oh)).abs() < 1e-12);
            let sum = |c: &JointTargets| c[o] + c[o + 1] + c[o + 2];
            assert!((sum(&cmd) - sum(&straight)).abs() < 1e-12);
        }
    }
}
