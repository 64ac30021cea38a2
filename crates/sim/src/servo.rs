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
        /// SimSpark's hinge motor (N·m): when given, the model's actuators are torque `motor`s
        /// and each plays an ODE velocity motor — at every physics step the torque that brings
        /// the joint to the commanded velocity within the step, bounded by this force
        /// ([`VelocityMotors`]). Absent: the model's `velocity` actuators take the velocity.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_force: Option<f64>,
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
            ServoSpec::VelocityLoop {
                gain,
                max_speed,
                max_force,
            } => {
                gain.is_finite()
                    && *gain > 0.0
                    && max_speed.is_finite()
                    && *max_speed > 0.0
                    && max_force.is_none_or(|f| f.is_finite() && f > 0.0)
            }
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

/// ODE's velocity motors (SimSpark's hinges) on a model's torque actuators: before each physics
/// step the driven joints get, together, the torques that would bring them from their velocities
/// to the commanded ones within the step if nothing else acted, τ = B⁻¹·(v − q̇)/Δt with B the
/// driven joints' block of M⁻¹ (the factorized mass matrix of the step's state), each clamped to
/// ±`max_force`. Contacts make the joints respond less than B says, so the motors undershoot and
/// close the rest over the following steps, never overshoot. A MuJoCo `velocity` actuator with a
/// force limit cannot play this part: once its force saturates MuJoCo drops its implicit damping,
/// and at a 2 ms step a stiff one then chatters between the limits.
#[derive(Debug, Clone, Default)]
pub struct VelocityMotors {
    unit: Vec<f64>,
    solved: Vec<f64>,
    block: Vec<f64>,
    torque: Vec<f64>,
}

/// Solves `a·x = b` in place (`b` becomes x) for a symmetric positive definite n×n `a` (row-major,
/// overwritten by its Cholesky factor). False when `a` is not positive definite.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

impl VelocityMotors {
    /// Runs `steps` physics steps with the actuators of `drives` — (actuator, dof) pairs —
    /// given `ctrl` (one per drive): as their controls as they are when `max_force` is `None`,
    /// else as the velocities of ODE motors bounded by `max_force` ([`VelocityMotors::step`]).
    pub fn drive<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &mut self,
        data: &mut mujoco_rs::prelude::MjData<M>,
        drives: &[(usize, usize)],
        ctrl: &[f64],
        max_force: Option<f64>,
        steps: usize,
    ) {
        match max_force {
            Some(f) => self.step(data, drives, ctrl, f, steps),
            None => {
                let data_ctrl = data.ctrl_mut();
                for (&(act, _), c) in drives.iter().zip(ctrl) {
                    data_ctrl[act] = *c;
                }
                for _ in 0..steps {
                    data.step();
                }
            }
        }
    }

    /// Runs `steps` physics steps with the joints `drives` — (actuator, dof) pairs — driven at
    /// `velocity` (rad/s, one per drive), each motor's torque bounded by `max_force` (N·m).
    pub fn step<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &mut self,
        data: &mut mujoco_rs::prelude::MjData<M>,
        drives: &[(usize, usize)],
        velocity: &[f64],
        max_force: f64,
        steps: usize,
    ) {
        let nv = data.model().ffi().nv as usize;
        let n = drives.len();
        self.unit.clear();
        self.unit.resize(n * nv, 0.0);
        for (i, &(_, dof)) in drives.iter().enumerate() {
            self.unit[i * nv + dof] = 1.0;
        }
        self.solved.resize(n * nv, 0.0);
        let dt = data.model().opt().timestep;
        for _ in 0..steps {
            // Positions and velocities: the mass matrix is factorized for this state.
            data.step1();
            let m: *const mujoco_rs::mujoco_c::mjModel = data.model().ffi();
            // SAFETY: `m` and the data are MuJoCo's valid model and data of one simulation (the
            // data borrows its model for its whole life); `unit` and `solved` hold n·nv numbers,
            // as mj_solveM reads and writes for n right-hand sides.
            unsafe {
                mujoco_rs::mujoco_c::mj_solveM(
                    m,
                    data.ffi_mut(),
                    self.solved.as_mut_ptr(),
                    self.unit.as_ptr(),
                    n as i32,
                );
            }
            self.block.clear();
            for i in 0..n {
                for &(_, dof) in drives {
                    self.block.push(self.solved[i * nv + dof]);
                }
            }
            self.torque.clear();
            let qvel = data.qvel();
            self.torque.extend(
                drives
                    .iter()
                    .zip(velocity)
                    .map(|(&(_, dof), v)| (v - qvel[dof]) / dt),
            );
            if !cholesky_solve(&mut self.block, &mut self.torque, n) {
                // Not positive definite (a degenerate model): each joint on its own inertia.
                for (i, &(_, dof)) in drives.iter().enumerate() {
                    self.torque[i] =
                        (velocity[i] - qvel[dof]) / (dt * self.solved[i * nv + dof].max(1e-12));
                }
            }
            let ctrl = data.ctrl_mut();
            for (&(act, _), tau) in drives.iter().zip(&self.torque) {
                ctrl[act] = tau.clamp(-max_force, max_force);
            }
            data.step2();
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
            ServoSpec::VelocityLoop {
                gain, max_speed, ..
            } => {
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
            max_force: None,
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
