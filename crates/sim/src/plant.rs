//! The in-process plant: the robot in MuJoCo, with its servo model, control latency, backlash,
//! random pushes while walking and a run's domain-randomization draw.

use crate::episode::{Plant, Sensed, run_episode};
use crate::experiment::{ExperimentConfig, RunResult, Trajectory};
use crate::randomization::DrDraw;
use crate::robot::Robot;
use crate::servo::{ServoSpec, ServoState, VelocityMotors};
use gait::{Gait, JointTargets, NUM_GAIT_JOINTS};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::convert::Infallible;
use std::f64::consts::PI;

/// Control latency of a whole number of periods: [`Delay::push`] returns the targets pushed
/// `periods` calls earlier (the oldest ones until the queue has filled). Buffers are recycled, so
/// it allocates nothing once full.
struct Delay {
    periods: usize,
    queue: VecDeque<Vec<f64>>,
}

impl Delay {
    fn new(periods: usize) -> Delay {
        Delay {
            periods,
            queue: VecDeque::with_capacity(periods + 1),
        }
    }

    fn push<'a>(&'a mut self, targets: &'a [f64]) -> &'a [f64] {
        if self.periods == 0 {
            return targets;
        }
        let mut buf = if self.queue.len() > self.periods {
            self.queue.pop_front().expect("non-empty")
        } else {
            Vec::with_capacity(targets.len())
        };
        buf.clear();
        buf.extend_from_slice(targets);
        self.queue.push_back(buf);
        self.queue.front().expect("non-empty")
    }
}

/// The robot in MuJoCo, on `data` (of the robot's model or a randomized copy).
pub struct MujocoPlant<'a, M: ModelType> {
    robot: &'a Robot,
    data: &'a mut MjData<M>,
    dr: Option<&'a DrDraw>,
    push_rate: f64,
    push_force: f64,
    push_duration: f64,
    servo: ServoState,
    delay: Delay,
    command_delay: Delay,
    motors: VelocityMotors,
    drives: Vec<(usize, usize)>,
    ctrl: Vec<f64>,
    weight: f64,
    push_left: usize,
    push: [f64; 3],
    /// The scheduled push: its first and last control period of walking (counted from 0) and its
    /// force in the robot's frame (N).
    scheduled: Option<(usize, usize, [f64; 2])>,
    walked: usize,
    warnings_before: i32,
}

const BAD_QACC: usize = MjtWarning::mjWARN_BADQACC as usize;

impl<'a, M: ModelType> MujocoPlant<'a, M> {
    /// The robot on `data`, pushed as `cfg`'s noise says, with the draw `dr` (if randomized).
    pub fn new(
        robot: &'a Robot,
        data: &'a mut MjData<M>,
        cfg: &ExperimentConfig,
        dr: Option<&'a DrDraw>,
    ) -> MujocoPlant<'a, M> {
        let mut servo = ServoState::default();
        servo.reset(robot.actuated.iter().map(|a| a.rest));
        let warnings_before = data.warning()[BAD_QACC].number;
        MujocoPlant {
            robot,
            data,
            dr,
            push_rate: cfg.noise.push_rate,
            push_force: cfg.noise.push_force,
            push_duration: cfg.noise.push_duration,
            servo,
            delay: Delay::new(dr.map_or(0, |d| d.latency)),
            command_delay: Delay::new(robot.spec.command_delay as usize),
            motors: VelocityMotors::default(),
            drives: robot.drives(),
            ctrl: vec![0.0; robot.actuated.len()],
            weight: robot.mass() * 9.81,
            push_left: 0,
            push: [0.0; 3],
            scheduled: cfg.push.map(|p| {
                let period = robot.spec.control_period;
                let first = (p.at / period).round() as usize;
                let n = (p.duration / period).round().max(1.0) as usize;
                let f = p.impulse / (n as f64 * period);
                let (s, c) = p.direction_deg.to_radians().sin_cos();
                (first, first + n - 1, [f * c, f * s])
            }),
            walked: 0,
            warnings_before,
        }
    }

    /// The simulation state it plays on.
    pub fn data(&self) -> &MjData<M> {
        self.data
    }
}

impl<M: ModelType> Plant for MujocoPlant<'_, M> {
    type Error = Infallible;

    fn period(&self) -> f64 {
        self.robot.spec.control_period
    }

    fn posture_shift(&mut self, posture: &JointTargets) -> [f64; 2] {
        // The run's own data serves as scratch for the forward kinematics, before placing.
        self.robot.posture_shift(self.data, posture)
    }

    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], Infallible> {
        self.robot.place(self.data, dx, dy, yaw_deg.to_radians());
        self.data.forward();
        Ok(self.data.xpos()[self.robot.torso])
    }

    fn torso(&self) -> Result<([f64; 3], [f64; 4]), Infallible> {
        let t = self.robot.torso;
        Ok((self.data.xpos()[t], self.data.xquat()[t]))
    }

    fn offsets(&self) -> Option<&[f64]> {
        self.dr.map(|d| d.offsets.as_slice())
    }

    fn actuate(
        &mut self,
        targets: &[f64],
        walking: bool,
        rng: &mut ChaCha8Rng,
        ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, Infallible> {
        let robot = self.robot;
        let period = robot.spec.control_period;
        let applied = self.delay.push(targets);
        let qpos = self.data.qpos();
        self.servo.control(
            &robot.spec.servo,
            applied,
            robot.actuated.iter().map(|a| qpos[a.qpos]),
            period,
            self.dr.map_or(1.0, |d| d.speed),
            &mut self.ctrl,
        );
        if let Some(d) = self.dr
            && let ServoSpec::Position { .. } = robot.spec.servo
        {
            // Backlash: while the setpoint is within the joint's dead zone of its angle, the servo
            // exerts no correction (the command is the joint's own angle).
            for (i, a) in robot.actuated.iter().enumerate() {
                let qi = qpos[a.qpos];
                if (self.ctrl[i] - qi).abs() < d.backlash[i] {
                    self.ctrl[i] = qi;
                }
            }
        }
        let acting = self.command_delay.push(&self.ctrl);
        let motor_force = match robot.spec.servo {
            ServoSpec::VelocityLoop { max_force, .. } => max_force,
            _ => None,
        };

        // Random pushes while walking.
        if walking
            && self.push_left == 0
            && self.push_rate > 0.0
            && rng.random::<f64>() < self.push_rate * period
        {
            let dir = rng.random::<f64>() * 2.0 * PI;
            let f = self.push_force * self.weight * rng.random::<f64>();
            self.push = [f * dir.cos(), f * dir.sin(), 0.0];
            self.push_left = (self.push_duration / period).round().max(1.0) as usize;
        }
        // The scheduled push, in the robot's frame at this moment.
        let mut scheduled = [0.0; 3];
        if walking {
            if let Some((first, last, [fx, fy])) = self.scheduled
                && (first..=last).contains(&self.walked)
            {
                let yaw = gait::steer::yaw_of(self.data.xquat()[robot.torso]);
                let (s, c) = yaw.sin_cos();
                scheduled = [c * fx - s * fy, s * fx + c * fy, 0.0];
            }
            self.walked += 1;
        }
        {
            let xfrc = &mut self.data.xfrc_applied_mut()[robot.torso];
            let random = if self.push_left > 0 {
                self.push_left -= 1;
                self.push
            } else {
                [0.0; 3]
            };
            for i in 0..3 {
                xfrc[i] = random[i] + scheduled[i];
            }
        }
        self.motors.drive(
            self.data,
            &self.drives,
            acting,
            motor_force,
            robot.control_steps,
        );
        if let Some(log) = ctrl_log {
            log.push(match motor_force {
                // The commanded velocities: the motors' torques change at every physics step.
                Some(_) => acting.to_vec(),
                None => self.data.ctrl().to_vec(),
            });
        }
        let diverged = self.data.warning()[BAD_QACC].number > self.warnings_before
            || self.data.qpos().iter().any(|v| !v.is_finite());
        let t = robot.torso;
        // cvel's rotational part is the world frame's; the torso frame's is Rᵀω.
        let (w, r) = (&self.data.cvel()[t], &self.data.xmat()[t]);
        let gyro = std::array::from_fn(|i| r[i] * w[0] + r[3 + i] * w[1] + r[6 + i] * w[2]);
        Ok(Sensed {
            pos: self.data.xpos()[t],
            quat: self.data.xquat()[t],
            up: self.data.xmat()[t][8],
            gyro,
            soles: robot.feet.map(|f| self.data.xpos()[f][2]),
            diverged,
        })
    }

    fn gait_angles(&self) -> [f64; NUM_GAIT_JOINTS] {
        self.robot.gait_angles(self.data.qpos())
    }
}

/// Runs one experiment in process on `data` (which belongs to the robot's model or to the
/// randomized copy of draw `dr`).
pub fn run_once<M: ModelType>(
    robot: &Robot,
    data: &mut MjData<M>,
    gait: &Gait,
    cfg: &ExperimentConfig,
    rng: &mut ChaCha8Rng,
    dr: Option<&DrDraw>,
    log: Option<&mut Trajectory>,
) -> RunResult {
    let mut plant = MujocoPlant::new(robot, data, cfg, dr);
    let Ok(r) = run_episode(&mut plant, robot, gait, cfg, rng, log);
    r
}

#[cfg(test)]
mod tests {
    use super::Delay;

    #[test]
    fn delay_returns_the_targets_of_n_periods_ago() {
        let mut d = Delay::new(2);
        let got: Vec<f64> = (0..6).map(|i| d.push(&[i as f64])[0]).collect();
        assert_eq!(got, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        let mut none = Delay::new(0);
        assert_eq!(none.push(&[7.0]), &[7.0]);
    }
}
