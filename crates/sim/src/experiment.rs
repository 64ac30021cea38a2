//! The experiment protocol of SPEC.md §3 and its fitness (eq. 9).
//!
//! One **run**: place the robot (with pose jitter), settle for 1.5 s into the gait's initial
//! posture, walk for 20 s with the three-step amplitude ramp, stop early when the fall rule fires.
//! Score D = (x − x0) − |y − y0| + 0.1·Δt − ΣP, where (x0, y0) is the torso position when walking
//! starts, (x, y) where it ends, Δt the seconds walked without falling, and the punishments
//! P1 = 50 (fell), P2 = 80 (fell or failed to hold the posture while settling: the torso ended
//! more than `posture_drift` horizontally from where the posture puts it over the planted feet), P3 = 60 (stayed in place: x − x0 below `stayed_threshold`).
//! A run whose simulation diverges (NaN/Inf state or MuJoCo's bad-acceleration warning) is scored as
//! a fall. One **evaluation** is the mean over `runs` runs, each with its own noise stream.

use crate::noise::uniform;
use crate::noise::{DomainRandomization, NoiseConfig};
use crate::robot::Robot;
use crate::servo::ServoState;
use gait::{GAIT_JOINTS, Gait, NUM_GAIT_JOINTS};
use mujoco_rs::prelude::*;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::PI;

/// Durations, punishments and noise of the protocol. The defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentConfig {
    /// Settling time before walking (s).
    pub settle_s: f64,
    /// Walking time (s).
    pub walk_s: f64,
    /// Runs per evaluation.
    pub runs: usize,
    /// P1: fell while walking.
    pub fall_punishment: f64,
    /// P2: unstable initial posture.
    pub unstable_punishment: f64,
    /// P3: stayed in place.
    pub stayed_punishment: f64,
    /// Forward progress (m) below which P3 applies.
    pub stayed_threshold: f64,
    /// Horizontal torso drift (m) during settling, beyond the shift the posture itself causes
    /// ([`Robot::posture_shift`]), above which the posture counts as not held (P2).
    pub posture_drift: f64,
    /// Evaluation noise.
    pub noise: NoiseConfig,
    /// Domain randomization (off when absent).
    pub randomization: Option<DomainRandomization>,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            settle_s: 1.5,
            walk_s: 20.0,
            runs: 3,
            fall_punishment: 50.0,
            unstable_punishment: 80.0,
            stayed_punishment: 60.0,
            stayed_threshold: 0.1,
            posture_drift: 0.05,
            noise: NoiseConfig::default(),
            randomization: None,
        }
    }
}

impl ExperimentConfig {
    /// This protocol with domain randomization on: its own [randomization] ranges when it has
    /// them, else the defaults in [`crate::noise`]. The one rule for `--randomize` and for the
    /// transfer leg of `optimize --transfer-scale`.
    pub fn randomized(&self) -> ExperimentConfig {
        ExperimentConfig {
            randomization: Some(self.randomization.unwrap_or_default()),
            ..self.clone()
        }
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Forward distance x − x0 (m).
    pub x: f64,
    /// Signed lateral deviation y − y0 (m).
    pub y: f64,
    /// Seconds walked without falling.
    pub time: f64,
    /// The fall rule fired while walking (or the simulation diverged).
    pub fell: bool,
    /// P2: the posture was not held while settling.
    pub unstable: bool,
    /// P3: stayed in place.
    pub stayed: bool,
    /// The simulation diverged (counted as a fall).
    pub diverged: bool,
    /// Sum of punishments.
    pub punishment: f64,
    /// Eq. 9.
    pub fitness: f64,
}

/// The mean over runs, with every run's details.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean fitness over the runs.
    pub fitness: f64,
    /// Each run.
    pub runs: Vec<RunResult>,
}

impl Evaluation {
    /// The mean of `runs`' fitness.
    pub fn from_runs(runs: Vec<RunResult>) -> Evaluation {
        let fitness = runs.iter().map(|r| r.fitness).sum::<f64>() / runs.len().max(1) as f64;
        Evaluation { fitness, runs }
    }
}

/// Torso pose and gait-joint angles at the control rate, for plots and replay.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Time since the run started (s).
    pub t: Vec<f64>,
    /// Torso position (m) and orientation quaternion (w, x, y, z).
    pub torso: Vec<[f64; 7]>,
    /// Measured gait-joint angles (rad, gait conventions), in `GAIT_JOINTS` order.
    pub joints: Vec<[f64; NUM_GAIT_JOINTS]>,
    /// The actuator controls applied in each period (`data.ctrl`), for replay and benchmarks.
    #[serde(skip)]
    pub ctrl: Vec<Vec<f64>>,
}

impl Trajectory {
    /// CSV with header `t,x,y,z,qw,qx,qy,qz,<gait joints>`.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t,x,y,z,qw,qx,qy,qz");
        for j in GAIT_JOINTS {
            s.push(',');
            s.push_str(j.name());
        }
        s.push('\n');
        for i in 0..self.t.len() {
            write!(s, "{:.4}", self.t[i]).unwrap();
            for v in self.torso[i] {
                write!(s, ",{v:.6}").unwrap();
            }
            for v in self.joints[i] {
                write!(s, ",{v:.6}").unwrap();
            }
            s.push('\n');
        }
        s
    }
}

/// One run's draws of the domain randomization.
#[derive(Debug, Clone, PartialEq)]
pub struct DrDraw {
    friction: f64,
    mass: Vec<f64>,
    com: Vec<[f64; 3]>,
    strength: f64,
    /// Speed-limit scale.
    pub speed: f64,
    /// Latency in control periods.
    pub latency: usize,
    /// Per-actuator offset.
    pub offsets: Vec<f64>,
    /// Per-actuator backlash (extra deadband).
    pub backlash: Vec<f64>,
}

impl DrDraw {
    /// Draws one run's randomization.
    pub fn draw(dr: &DomainRandomization, robot: &Robot, rng: &mut ChaCha8Rng) -> DrDraw {
        let nbody = robot.model.ffi().nbody as usize;
        let nu = robot.actuated.len();
        let s = dr.com_shift;
        DrDraw {
            friction: uniform(rng, dr.friction),
            mass: (0..nbody).map(|_| uniform(rng, dr.mass)).collect(),
            com: (0..nbody)
                .map(|_| std::array::from_fn(|_| uniform(rng, [-s, s])))
                .collect(),
            strength: uniform(rng, dr.servo_strength),
            speed: uniform(rng, dr.servo_speed),
            latency: rng.random_range(0..=dr.latency_periods) as usize,
            offsets: (0..nu)
                .map(|_| uniform(rng, [-dr.joint_offset, dr.joint_offset]))
                .collect(),
            backlash: (0..nu).map(|_| uniform(rng, [0.0, dr.backlash])).collect(),
        }
    }

    /// The draw as named numbers, for a trial table beside each trial's outcome: `friction`,
    /// `servo_strength`, `servo_speed` (scales), `latency` (control periods), `mass` (the robot's
    /// total mass scale), `com_shift` (the largest per-body COM shift, m), then
    /// `offset:<joint>` and `backlash:<joint>` (rad) for each actuated joint.
    pub fn columns(&self, robot: &Robot) -> Vec<(String, f64)> {
        let masses = robot.model.body_mass();
        let total: f64 = masses.iter().sum();
        let scaled: f64 = masses.iter().zip(&self.mass).map(|(m, k)| m * k).sum();
        let com = self
            .com
            .iter()
            .flat_map(|c| c.iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        let mut out = vec![
            ("friction".to_string(), self.friction),
            ("servo_strength".to_string(), self.strength),
            ("servo_speed".to_string(), self.speed),
            ("latency".to_string(), self.latency as f64),
            ("mass".to_string(), scaled / total.max(f64::MIN_POSITIVE)),
            ("com_shift".to_string(), com),
        ];
        for (a, v) in robot.actuated.iter().zip(&self.offsets) {
            out.push((format!("offset:{}", a.joint), *v));
        }
        for (a, v) in robot.actuated.iter().zip(&self.backlash) {
            out.push((format!("backlash:{}", a.joint), *v));
        }
        out
    }

    /// A copy of the robot's model with this draw applied.
    pub fn apply(&self, robot: &Robot) -> MjModel {
        let mut m = robot.model.clone();
        for f in m.geom_friction_mut() {
            f[0] *= self.friction;
        }
        for (b, mass) in m.body_mass_mut().iter_mut().enumerate() {
            *mass *= self.mass[b];
        }
        for (b, inertia) in m.body_inertia_mut().iter_mut().enumerate() {
            for v in inertia.iter_mut() {
                *v *= self.mass[b];
            }
        }
        for (b, ipos) in m.body_ipos_mut().iter_mut().enumerate().skip(1) {
            for k in 0..3 {
                ipos[k] += self.com[b][k];
            }
        }
        for fr in m.actuator_forcerange_mut() {
            fr[0] *= self.strength;
            fr[1] *= self.strength;
        }
        // SAFETY: only the gain and bias values are scaled; sizes and addresses are untouched.
        unsafe {
            for g in m.actuator_gainprm_mut() {
                g[0] *= self.strength;
            }
        }
        for b in m.actuator_biasprm_mut() {
            b[1] *= self.strength;
            b[2] *= self.strength;
        }
        m
    }
}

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

/// How far (m) the torso's settling displacement `moved` (world frame) is from the shift the
/// posture causes (`shift`, robot frame, rotated by the heading `yaw`, rad).
pub fn settle_drift(moved: [f64; 2], shift: [f64; 2], yaw: f64) -> f64 {
    let (s, c) = yaw.sin_cos();
    let expect = [c * shift[0] - s * shift[1], s * shift[0] + c * shift[1]];
    (moved[0] - expect[0]).hypot(moved[1] - expect[1])
}

impl RunResult {
    /// Books one control period: a fall while walking is P1, while settling P2; otherwise the
    /// time walked so far is `walked_s`. Returns true when the run must stop.
    pub fn after_tick(&mut self, fallen: bool, walking: bool, walked_s: f64) -> bool {
        if fallen {
            if walking {
                self.fell = true;
            } else {
                self.unstable = true;
            }
            return true;
        }
        if walking {
            self.time = walked_s;
        }
        false
    }

    /// A run that has not started: nothing walked, nothing punished.
    pub fn empty() -> RunResult {
        RunResult {
            x: 0.0,
            y: 0.0,
            time: 0.0,
            fell: false,
            unstable: false,
            stayed: false,
            diverged: false,
            punishment: 0.0,
            fitness: 0.0,
        }
    }

    /// Eq. 9 from the run's outcome (x, y, time, fell, unstable): sets `stayed` (P3: forward
    /// progress below the threshold, unless the posture already failed), the punishments and
    /// D = x − |y| + 0.1·Δt − ΣP.
    pub fn score(&mut self, cfg: &ExperimentConfig) {
        self.stayed = !self.unstable && self.x < cfg.stayed_threshold;
        let p = |on: bool, v: f64| if on { v } else { 0.0 };
        self.punishment = p(self.fell, cfg.fall_punishment)
            + p(self.unstable, cfg.unstable_punishment)
            + p(self.stayed, cfg.stayed_punishment);
        self.fitness = self.x - self.y.abs() + 0.1 * self.time - self.punishment;
    }
}

/// One control tick's actuator targets: the gait command `cmd` mapped to the model (the other
/// joints at rest), plus each joint's calibration offset (`offsets`, from domain randomization)
/// and Gaussian actuator noise of standard deviation `actuator_sd` (drawn from `rng` in actuator
/// order, none when it is 0), clamped to each actuator's range. The in-process evaluator and the
/// league trial both build their targets here, so a walk meets the same noise in both.
pub fn noisy_targets(
    robot: &Robot,
    cmd: &gait::JointTargets,
    offsets: Option<&[f64]>,
    actuator_sd: f64,
    rng: &mut ChaCha8Rng,
    targets: &mut [f64],
) {
    robot.model_targets(cmd, targets);
    let noise = (actuator_sd > 0.0).then(|| Normal::new(0.0, actuator_sd).expect("finite sd"));
    for (i, a) in robot.actuated.iter().enumerate() {
        let mut v = targets[i];
        if let Some(o) = offsets {
            v += o[i];
        }
        if let Some(n) = &noise {
            v += n.sample(rng);
        }
        targets[i] = v.clamp(a.range.0, a.range.1);
    }
}

/// Runs one experiment on `data` (which belongs to the robot's model or a randomized copy).
#[allow(clippy::too_many_arguments)]
pub fn run_once<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
    robot: &Robot,
    data: &mut MjData<M>,
    gait: &Gait,
    cfg: &ExperimentConfig,
    rng: &mut ChaCha8Rng,
    dr: Option<&DrDraw>,
    mut log: Option<&mut Trajectory>,
) -> RunResult {
    let noise = &cfg.noise;
    let nu = robot.actuated.len();
    let period = robot.spec.control_period;
    let x_init = uniform(rng, [-noise.pose_xy, noise.pose_xy]);
    let y_init = uniform(rng, [-noise.pose_xy, noise.pose_xy]);
    let yaw = uniform(rng, [-noise.yaw_deg, noise.yaw_deg]).to_radians();
    // The run's own data serves as scratch for the posture's forward kinematics, before placing.
    let shift = robot.posture_shift(data, &gait.initial_posture());
    robot.place(data, x_init, y_init, yaw);
    data.forward();
    let mut gait = *gait;
    gait.startup.settle_s = cfg.settle_s;
    gait.startup.move_s = gait.startup.move_s.min(cfg.settle_s);
    let rest_gait = robot.rest_gait();
    let mut servo = ServoState::default();
    servo.reset(robot.actuated.iter().map(|a| a.rest));
    let mut targets = vec![0.0; nu];
    let mut ctrl = vec![0.0; nu];
    let latency = dr.map_or(0, |d| d.latency);
    let speed_scale = dr.map_or(1.0, |d| d.speed);
    let mut delay = Delay::new(latency);
    let weight = robot.mass() * 9.81;
    let mut push_left = 0usize;
    let mut push = [0.0; 3];
    let settle_ticks = (cfg.settle_s / period).round() as usize;
    let walk_ticks = (cfg.walk_s / period).round() as usize;
    let torso = robot.torso;
    let start_xy = [data.xpos()[torso][0], data.xpos()[torso][1]];
    let (mut x0, mut y0) = (start_xy[0], start_xy[1]);
    let mut result = RunResult::empty();
    let bad_qacc = MjtWarning::mjWARN_BADQACC as usize;
    let warnings_before = data.warning()[bad_qacc].number;
    let mut heading = gait::HeadingFilter::of(&gait);
    for tick in 0..settle_ticks + walk_ticks {
        let t = tick as f64 * period;
        let walking = tick >= settle_ticks;
        if tick == settle_ticks {
            let p = data.xpos()[torso];
            (x0, y0) = (p[0], p[1]);
            if settle_drift([x0 - start_xy[0], y0 - start_xy[1]], shift, yaw) > cfg.posture_drift {
                result.unstable = true;
                break;
            }
        }
        let mut cmd = gait.command(&rest_gait, t);
        if walking && let Some(h) = heading.as_mut() {
            h.apply(
                &gait,
                gait::steer::yaw_of(data.xquat()[torso]),
                period,
                &mut cmd,
            );
        }
        noisy_targets(
            robot,
            &cmd,
            dr.map(|d| d.offsets.as_slice()),
            noise.actuator_sd,
            rng,
            &mut targets,
        );
        let applied = delay.push(&targets);
        let qpos = data.qpos();
        servo.control(
            &robot.spec.servo,
            applied,
            robot.actuated.iter().map(|a| qpos[a.qpos]),
            period,
            speed_scale,
            &mut ctrl,
        );
        if let Some(d) = dr
            && let crate::servo::ServoSpec::Position { .. } = robot.spec.servo
        {
            // Backlash: while the setpoint is within the joint's dead zone of its angle, the servo
            // exerts no correction (the command is the joint's own angle).
            let qpos = data.qpos();
            for i in 0..nu {
                let qi = qpos[robot.actuated[i].qpos];
                if (ctrl[i] - qi).abs() < d.backlash[i] {
                    ctrl[i] = qi;
                }
            }
        }
        let data_ctrl = data.ctrl_mut();
        for (a, c) in robot.actuated.iter().zip(&ctrl) {
            data_ctrl[a.actuator] = *c;
        }
        // Random pushes while walking.
        if walking
            && push_left == 0
            && noise.push_rate > 0.0
            && rng.random::<f64>() < noise.push_rate * period
        {
            let dir = rng.random::<f64>() * 2.0 * PI;
            let f = noise.push_force * weight * rng.random::<f64>();
            push = [f * dir.cos(), f * dir.sin(), 0.0];
            push_left = (noise.push_duration / period).round().max(1.0) as usize;
        }
        {
            let xfrc = &mut data.xfrc_applied_mut()[torso];
            if push_left > 0 {
                xfrc[..3].copy_from_slice(&push);
                push_left -= 1;
            } else {
                xfrc[..3].copy_from_slice(&[0.0; 3]);
            }
        }
        if let Some(log) = log.as_deref_mut() {
            log.ctrl.push(data.ctrl().to_vec());
        }
        for _ in 0..robot.control_steps {
            data.step();
        }
        let diverged = data.warning()[bad_qacc].number > warnings_before
            || data.qpos().iter().any(|v| !v.is_finite());
        let p = data.xpos()[torso];
        let up = data.xmat()[torso][8];
        let fallen = diverged || robot.spec.fall.fallen(p[2], up);
        if let Some(log) = log.as_deref_mut() {
            let quat = data.xquat()[torso];
            log.t.push(t + period);
            log.torso
                .push([p[0], p[1], p[2], quat[0], quat[1], quat[2], quat[3]]);
            log.joints.push(robot.gait_angles(data.qpos()));
        }
        if diverged {
            tracing::warn!(
                robot = robot.name(),
                t,
                "simulation diverged (NaN/Inf or bad acceleration); scored as a fall"
            );
            result.diverged = true;
        }
        if result.after_tick(
            fallen,
            walking,
            (tick + 1).saturating_sub(settle_ticks) as f64 * period,
        ) {
            break;
        }
    }
    if !result.unstable {
        let p = data.xpos()[torso];
        if p.iter().all(|v| v.is_finite()) && !result.diverged {
            result.x = p[0] - x0;
            result.y = p[1] - y0;
        }
    }
    result.score(cfg);
    result
}

#[cfg(test)]
mod tests {
    use super::{Delay, DomainRandomization, ExperimentConfig};

    #[test]
    fn randomized_keeps_a_protocols_own_ranges() {
        let plain = ExperimentConfig::default();
        assert_eq!(plain.randomized().randomization, Some(Default::default()));
        let dr = DomainRandomization {
            friction: [0.95, 1.05],
            ..Default::default()
        };
        let own = ExperimentConfig {
            randomization: Some(dr),
            ..Default::default()
        };
        assert_eq!(own.randomized().randomization, Some(dr));
        assert_eq!(own.randomized().noise, own.noise);
    }

    #[test]
    fn delay_returns_the_targets_of_n_periods_ago() {
        let mut d = Delay::new(2);
        let got: Vec<f64> = (0..6).map(|i| d.push(&[i as f64])[0]).collect();
        assert_eq!(got, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        let mut none = Delay::new(0);
        assert_eq!(none.push(&[7.0]), &[7.0]);
    }
}
