//! Actuation models: how a joint target becomes an actuator control each control period.

use serde::Deserialize;
use std::collections::BTreeMap;

/// The servo model of a robot (the `[servo]` table of its description).
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ServoSpec {
    /// A hobby position servo (e.g. the HSR-8498HB): the model's `position` actuators hold the
    /// setpoint with their kp/kv and torque limit; here the setpoint slews towards the target at
    /// most `max_speed` (rad/s), and ignores target changes smaller than `deadband` (rad).
    Position {
        /// Maximum speed (rad/s).
        max_speed: f64,
        /// Deadband (rad); 0 = none.
        #[serde(default)]
        deadband: f64,
        /// Gain (N·m/rad) of the position actuators the loader adds to a model that has no
        /// actuators at all (a URDF): one on every hinge joint, critically damped. Default: 5 × the
        /// robot's mass in kg. Unused when the model has its own actuators.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kp: Option<f64>,
    },
    /// SimSpark's interface: every control period the agent turns the target into a joint velocity
    /// command v = gain·(q* − q), clamped to ±`max_speed`; the model's `velocity` actuators drive
    /// it with their force limit.
    VelocityLoop {
        /// Position-loop gain (1/s).
        gain: f64,
        /// Maximum joint speed (rad/s).
        max_speed: f64,
    },
    /// The RoboCup 3D league server's (`rcssservermj`) joint motors: torque
    /// kp·(q* − q) + kd·(0 − q̇) computed by MuJoCo at every physics step, clamped to the joint's
    /// actuator force range. Each joint has three actuators, `<effector><position_suffix>` (a
    /// `position` actuator whose gains the loader sets to kp), `<effector><velocity_suffix>` (kd)
    /// and a torque motor left at 0; the target is written once per control period.
    Pd {
        /// Suffix of the position actuators (`_pos` in the league's robots).
        #[serde(default = "pos_suffix")]
        position_suffix: String,
        /// Suffix of the velocity actuators (`_vel`).
        #[serde(default = "vel_suffix")]
        velocity_suffix: String,
        /// [kp (N·m/rad), kd (N·m·s/rad)] for every joint not named in `gains`.
        default: [f64; 2],
        /// [kp, kd] by model joint name.
        #[serde(default)]
        gains: BTreeMap<String, [f64; 2]>,
    },
}

fn pos_suffix() -> String {
    "_pos".into()
}

fn vel_suffix() -> String {
    "_vel".into()
}

impl ServoSpec {
    /// The [kp, kd] of a joint under a [`ServoSpec::Pd`] servo (None for other kinds).
    pub fn pd_gains(&self, joint: &str) -> Option<[f64; 2]> {
        match self {
            ServoSpec::Pd { default, gains, .. } => Some(*gains.get(joint).unwrap_or(default)),
            _ => None,
        }
    }

    /// Checks the numbers.
    pub fn check(&self) -> Result<(), String> {
        let ok = match self {
            ServoSpec::Position {
                max_speed,
                deadband,
                kp,
            } => {
                max_speed.is_finite()
                    && *max_speed > 0.0
                    && deadband.is_finite()
                    && *deadband >= 0.0
                    && kp.is_none_or(|k| k.is_finite() && k > 0.0)
            }
            ServoSpec::VelocityLoop { gain, max_speed } => *gain > 0.0 && *max_speed > 0.0,
            ServoSpec::Pd { default, gains, .. } => std::iter::once(default)
                .chain(gains.values())
                .all(|[kp, kd]| *kp >= 0.0 && *kd >= 0.0),
        };
        if ok {
            Ok(())
        } else {
            Err(format!("{self:?}: speeds and gains must be positive"))
        }
    }
}

/// Per-run servo state: the current setpoint of each actuator.
#[derive(Debug, Clone, Default)]
pub struct ServoState {
    setpoint: Vec<f64>,
}

impl ServoState {
    /// Starts every setpoint at `start` (the rest pose).
    pub fn reset(&mut self, start: impl Iterator<Item = f64>) {
        self.setpoint.clear();
        self.setpoint.extend(start);
    }

    /// Computes the controls for one control period of `period` seconds from the targets and the
    /// current joint angles. `speed_scale` scales the speed limit (domain randomization).
    pub fn control(
        &mut self,
        spec: &ServoSpec,
        targets: &[f64],
        q: impl Iterator<Item = f64>,
        period: f64,
        speed_scale: f64,
        ctrl: &mut [f64],
    ) {
        match *spec {
            ServoSpec::Position {
                max_speed,
                deadband,
                ..
            } => {
                let step = max_speed * speed_scale * period;
                for (i, &target) in targets.iter().enumerate() {
                    let sp = &mut self.setpoint[i];
                    let err = target - *sp;
                    if err.abs() > deadband {
                        *sp += err.clamp(-step, step);
                    }
                    ctrl[i] = *sp;
                }
            }
            ServoSpec::VelocityLoop { gain, max_speed } => {
                let vmax = max_speed * speed_scale;
                for ((i, &target), qi) in targets.iter().enumerate().zip(q) {
                    ctrl[i] = (gain * (target - qi)).clamp(-vmax, vmax);
                    self.setpoint[i] = target;
                }
            }
            ServoSpec::Pd { .. } => {
                self.setpoint.copy_from_slice(targets);
                ctrl.copy_from_slice(targets);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_servo_slews_at_max_speed_and_respects_deadband() {
        let spec = ServoSpec::Position {
            max_speed: 5.0,
            deadband: 0.01,
            kp: None,
        };
        let mut s = ServoState::default();
        s.reset([0.0, 0.0].into_iter());
        let mut ctrl = [0.0; 2];
        s.control(
            &spec,
            &[1.0, 0.005],
            [0.0, 0.0].into_iter(),
            0.01,
            1.0,
            &mut ctrl,
        );
        assert!((ctrl[0] - 0.05).abs() < 1e-12, "5 rad/s × 10 ms");
        assert_eq!(ctrl[1], 0.0, "inside the deadband");
    }

    #[test]
    fn velocity_loop_clamps_speed() {
        let spec = ServoSpec::VelocityLoop {
            gain: 25.0,
            max_speed: 6.14,
        };
        let mut s = ServoState::default();
        s.reset([0.0, 0.0].into_iter());
        let mut ctrl = [0.0; 2];
        s.control(
            &spec,
            &[1.0, 0.1],
            [0.0, 0.0].into_iter(),
            0.02,
            1.0,
            &mut ctrl,
        );
        assert_eq!(ctrl, [6.14, 2.5]);
    }
}
