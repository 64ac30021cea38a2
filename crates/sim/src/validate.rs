//! The valid range of every field of a protocol (SPEC.md §3's settings, the noise and the domain
//! randomization), checked before anything is simulated or allocated. A value outside its range is
//! an error naming the field, the value and the range — never a wrapped step count, a silent
//! "noise off" or a panic deep in a run.

use crate::experiment::ExperimentConfig;

/// The longest settling or walking phase a protocol may ask for (s): an hour, 180 000 control
/// periods of 20 ms; longer ones are typing mistakes, not experiments.
pub const MAX_PHASE_S: f64 = 3600.0;
/// The most runs one evaluation may average.
pub const MAX_RUNS: usize = 10_000;
/// The most control periods of latency a randomization may draw.
pub const MAX_LATENCY_PERIODS: u32 = 100;

/// A value outside its range: `field = value: must be …`.
fn bad(field: &str, value: impl std::fmt::Display, range: &str) -> String {
    format!("{field} = {value}: must be {range}")
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, range: &str) -> Result<(), String> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(field, format!("{v:?}"), range))
    }
}

/// A `[lo, hi]` pair of scale factors: finite, lo ≤ hi, both within `[min, max]`.
fn pair(field: &str, p: [f64; 2], min: f64, max: f64) -> Result<(), String> {
    let [lo, hi] = p;
    if lo.is_finite() && hi.is_finite() && min <= lo && lo <= hi && hi <= max {
        Ok(())
    } else {
        Err(format!(
            "{field} = [{lo:?}, {hi:?}]: must be [lo, hi] with {min} ≤ lo ≤ hi ≤ {max}"
        ))
    }
}

impl ExperimentConfig {
    /// Checks every field's range; the message names the field (as in a protocol file), the
    /// value and the range.
    pub fn check(&self) -> Result<(), String> {
        let phase = format!("a number of seconds in [0, {MAX_PHASE_S}]");
        in_range("settle_s", self.settle_s, 0.0, MAX_PHASE_S, &phase)?;
        let walk = format!("a number of seconds in (0, {MAX_PHASE_S}]");
        if self.walk_s.is_nan() || self.walk_s <= 0.0 {
            return Err(bad("walk_s", format!("{:?}", self.walk_s), &walk));
        }
        in_range("walk_s", self.walk_s, 0.0, MAX_PHASE_S, &walk)?;
        if self.runs == 0 || self.runs > MAX_RUNS {
            return Err(bad("runs", self.runs, &format!("in 1..={MAX_RUNS}")));
        }
        let points = "a number ≥ 0 (points of eq. 9)";
        for (f, v) in [
            ("fall_punishment", self.fall_punishment),
            ("unstable_punishment", self.unstable_punishment),
            ("stayed_punishment", self.stayed_punishment),
        ] {
            in_range(f, v, 0.0, 1e9, points)?;
        }
        in_range(
            "stayed_threshold",
            self.stayed_threshold,
            0.0,
            1e3,
            "a distance in [0, 1000] m",
        )?;
        in_range(
            "posture_drift",
            self.posture_drift,
            0.0,
            1e3,
            "a distance in [0, 1000] m",
        )?;
        let n = &self.noise;
        in_range(
            "noise.pose_xy",
            n.pose_xy,
            0.0,
            10.0,
            "a distance in [0, 10] m",
        )?;
        in_range(
            "noise.yaw_deg",
            n.yaw_deg,
            0.0,
            180.0,
            "an angle in [0, 180] degrees",
        )?;
        in_range(
            "noise.actuator_sd",
            n.actuator_sd,
            0.0,
            1.0,
            "a standard deviation in [0, 1] rad",
        )?;
        in_range(
            "noise.push_rate",
            n.push_rate,
            0.0,
            1e3,
            "a rate in [0, 1000] pushes/s",
        )?;
        in_range(
            "noise.push_force",
            n.push_force,
            0.0,
            100.0,
            "a fraction of body weight in [0, 100]",
        )?;
        in_range(
            "noise.push_duration",
            n.push_duration,
            0.0,
            60.0,
            "a duration in [0, 60] s",
        )?;
        if let Some(t) = &self.tracking {
            t.check()?;
        }
        if let Some(p) = &self.push {
            p.check()?;
        }
        if let Some(r) = &self.randomization {
            pair("randomization.friction", r.friction, 0.0, 100.0)?;
            pair("randomization.mass", r.mass, 1e-3, 100.0)?;
            in_range(
                "randomization.com_shift",
                r.com_shift,
                0.0,
                1.0,
                "a distance in [0, 1] m",
            )?;
            pair(
                "randomization.servo_strength",
                r.servo_strength,
                1e-3,
                100.0,
            )?;
            pair("randomization.servo_speed", r.servo_speed, 1e-3, 100.0)?;
            if r.latency_periods > MAX_LATENCY_PERIODS {
                return Err(bad(
                    "randomization.latency_periods",
                    r.latency_periods,
                    &format!("in 0..={MAX_LATENCY_PERIODS} control periods"),
                ));
            }
            in_range(
                "randomization.joint_offset",
                r.joint_offset,
                0.0,
                1.0,
                "an angle in [0, 1] rad",
            )?;
            in_range(
                "randomization.backlash",
                r.backlash,
                0.0,
                1.0,
                "an angle in [0, 1] rad",
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::DomainRandomization;

    #[test]
    fn the_paper_protocol_and_its_randomization_are_valid() {
        assert_eq!(ExperimentConfig::default().check(), Ok(()));
        assert_eq!(ExperimentConfig::default().randomized().check(), Ok(()));
    }

    #[test]
    fn every_out_of_range_field_is_named_with_its_value() {
        let base = ExperimentConfig::default;
        let cases: Vec<(ExperimentConfig, &str)> = vec![
            (
                ExperimentConfig {
                    walk_s: 1e300,
                    ..base()
                },
                "walk_s = 1e300",
            ),
            (
                ExperimentConfig {
                    walk_s: 0.0,
                    ..base()
                },
                "walk_s = 0",
            ),
            (
                ExperimentConfig {
                    walk_s: f64::NAN,
                    ..base()
                },
                "walk_s = NaN",
            ),
            (
                ExperimentConfig {
                    settle_s: -1.0,
                    ..base()
                },
                "settle_s = -1",
            ),
            (ExperimentConfig { runs: 0, ..base() }, "runs = 0"),
            (
                ExperimentConfig {
                    fall_punishment: -5.0,
                    ..base()
                },
                "fall_punishment = -5",
            ),
            (
                ExperimentConfig {
                    noise: crate::NoiseConfig {
                        actuator_sd: f64::INFINITY,
                        ..Default::default()
                    },
                    ..base()
                },
                "noise.actuator_sd = inf",
            ),
            (
                ExperimentConfig {
                    noise: crate::NoiseConfig {
                        push_rate: -0.1,
                        ..Default::default()
                    },
                    ..base()
                },
                "noise.push_rate = -0.1",
            ),
            (
                ExperimentConfig {
                    randomization: Some(DomainRandomization {
                        friction: [1.3, 0.7],
                        ..Default::default()
                    }),
                    ..base()
                },
                "randomization.friction = [1.3, 0.7]",
            ),
            (
                ExperimentConfig {
                    randomization: Some(DomainRandomization {
                        mass: [-1.0, 1.0],
                        ..Default::default()
                    }),
                    ..base()
                },
                "randomization.mass",
            ),
            (
                ExperimentConfig {
                    randomization: Some(DomainRandomization {
                        servo_strength: [0.0, 0.0],
                        ..Default::default()
                    }),
                    ..base()
                },
                "randomization.servo_strength",
            ),
            (
                ExperimentConfig {
                    randomization: Some(DomainRandomization {
                        latency_periods: u32::MAX,
                        ..Default::default()
                    }),
                    ..base()
                },
                "randomization.latency_periods = 4294967295",
            ),
        ];
        for (c, want) in cases {
            let e = c.check().unwrap_err();
            assert!(e.starts_with(want), "{e} (want {want})");
        }
    }
}
