//! The walk task of SPEC.md §3, once, over any plant: place the robot with pose and heading jitter,
//! settle into the gait's initial posture (P2 when the posture is not held), walk with the start-up
//! ramp and, when the walk has it, heading hold from the torso's measured yaw, with actuator noise
//! on every target; stop when the robot's fall rule fires (P1) or the simulation diverges (a fall);
//! score eq. 9 with its punishments (P3 for staying in place).
//!
//! A [`Plant`] is what the walk is played on: the in-process MuJoCo simulation
//! ([`crate::plant::MujocoPlant`]: servo model, latency, backlash, pushes, domain randomization) or
//! the league server (`rcss::Session`). Both draw the same noise in the same order from a run's
//! stream, so a walk meets the same jitter and actuator noise in both.

use crate::experiment::{ExperimentConfig, RunResult, Trajectory};
use crate::noise::uniform;
use crate::robot::Robot;
use gait::{Gait, JointTargets, NUM_GAIT_JOINTS};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// What a plant reports after one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// Torso position (m).
    pub pos: [f64; 3],
    /// Torso orientation quaternion (w, x, y, z).
    pub quat: [f64; 4],
    /// The z component of the torso's up axis (1 upright, 0 lying).
    pub up: f64,
    /// The torso's angular velocity in its own frame (rad/s): what a gyro reads.
    pub gyro: [f64; 3],
    /// The heights (m, world z) of the left and right sole bodies' origins: the simulation's, or
    /// the forward kinematics of the perceived joint angles and torso pose (step timing's input).
    pub soles: [f64; 2],
    /// The simulation diverged (NaN/Inf state or a bad acceleration): scored as a fall.
    pub diverged: bool,
}

/// Something a walk can be played on, one control period at a time.
pub trait Plant {
    /// What can go wrong talking to it (`Infallible` in process).
    type Error;
    /// The control period (s).
    fn period(&self) -> f64;
    /// The horizontal torso shift (robot frame, m) that holding `posture` causes over the planted
    /// feet: the settling check's allowance.
    fn posture_shift(&mut self, posture: &JointTargets) -> [f64; 2];
    /// Puts the robot at its start, moved by (`dx`, `dy`) m and turned by `yaw_deg` degrees, in its
    /// rest pose; returns the torso's position there.
    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], Self::Error>;
    /// The torso's position and orientation quaternion now.
    fn torso(&self) -> Result<([f64; 3], [f64; 4]), Self::Error>;
    /// Per-actuator calibration offsets added to every target (domain randomization), if any.
    fn offsets(&self) -> Option<&[f64]>;
    /// Applies one period's actuator targets (rad, in the robot's actuator order) and advances one
    /// period. `walking` is false while settling; `rng` is the run's stream (a plant that pushes
    /// draws its pushes from it); `ctrl_log`, when given, receives the controls applied.
    fn actuate(
        &mut self,
        targets: &[f64],
        walking: bool,
        rng: &mut ChaCha8Rng,
        ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, Self::Error>;
    /// The gait joints' measured angles (rad, gait conventions), for the trajectory log.
    fn gait_angles(&self) -> [f64; NUM_GAIT_JOINTS];
}

/// A plant borrowed is a plant (so a wrapper such as [`crate::film::Filmed`] can hold a borrowed
/// one).
impl<P: Plant + ?Sized> Plant for &mut P {
    type Error = P::Error;
    fn period(&self) -> f64 {
        (**self).period()
    }
    fn posture_shift(&mut self, posture: &JointTargets) -> [f64; 2] {
        (**self).posture_shift(posture)
    }
    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], Self::Error> {
        (**self).place(dx, dy, yaw_deg)
    }
    fn torso(&self) -> Result<([f64; 3], [f64; 4]), Self::Error> {
        (**self).torso()
    }
    fn offsets(&self) -> Option<&[f64]> {
        (**self).offsets()
    }
    fn actuate(
        &mut self,
        targets: &[f64],
        walking: bool,
        rng: &mut ChaCha8Rng,
        ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, Self::Error> {
        (**self).actuate(targets, walking, rng, ctrl_log)
    }
    fn gait_angles(&self) -> [f64; NUM_GAIT_JOINTS] {
        (**self).gait_angles()
    }
}

/// A plant that records the actuator targets it is given and what it sensed after each period:
/// for looking at a walk's perceptions (the soles' heights, the gyro) after the fact, on any
/// plant.
pub struct Recorded<P> {
    /// The plant played on.
    pub inner: P,
    /// Each period's actuator targets.
    pub targets: Vec<Vec<f64>>,
    /// Each period's perception.
    pub sensed: Vec<Sensed>,
}

impl<P> Recorded<P> {
    /// Records `inner`.
    pub fn new(inner: P) -> Recorded<P> {
        Recorded {
            inner,
            targets: Vec::new(),
            sensed: Vec::new(),
        }
    }
}

impl<P: Plant> Plant for Recorded<P> {
    type Error = P::Error;
    fn period(&self) -> f64 {
        self.inner.period()
    }
    fn posture_shift(&mut self, posture: &JointTargets) -> [f64; 2] {
        self.inner.posture_shift(posture)
    }
    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], Self::Error> {
        self.inner.place(dx, dy, yaw_deg)
    }
    fn torso(&self) -> Result<([f64; 3], [f64; 4]), Self::Error> {
        self.inner.torso()
    }
    fn offsets(&self) -> Option<&[f64]> {
        self.inner.offsets()
    }
    fn actuate(
        &mut self,
        targets: &[f64],
        walking: bool,
        rng: &mut ChaCha8Rng,
        ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, Self::Error> {
        self.targets.push(targets.to_vec());
        let s = self.inner.actuate(targets, walking, rng, ctrl_log)?;
        self.sensed.push(s);
        Ok(s)
    }
    fn gait_angles(&self) -> [f64; NUM_GAIT_JOINTS] {
        self.inner.gait_angles()
    }
}

/// The touchdowns (walk time s, and the detection) that step timing `timing` hears in a run's
/// perceptions `sensed` of a walk `gait` (the settling's `settle` perceptions first, one every
/// `period` s): the sequence the walk's own clock heard when it had that option.
pub fn touchdowns(
    gait: &Gait,
    timing: gait::StepTiming,
    sensed: &[Sensed],
    settle: usize,
    period: f64,
) -> Vec<(f64, gait::timing::Touchdown)> {
    let mut clock = gait::StepClock::new(timing, gait.period(), gait.ramp_seconds());
    let mut out = Vec::new();
    for (i, s) in sensed.iter().enumerate().skip(settle) {
        let t = (i + 1 - settle) as f64 * period;
        if let Some(d) = clock.heard(t, s.soles, period) {
            out.push((t, d));
        }
    }
    out
}

/// How far (m) the torso's settling displacement `moved` (world frame) is from the shift the
/// posture causes (`shift`, robot frame, rotated by the heading `yaw`, rad).
pub fn settle_drift(moved: [f64; 2], shift: [f64; 2], yaw: f64) -> f64 {
    let (s, c) = yaw.sin_cos();
    let expect = [c * shift[0] - s * shift[1], s * shift[0] + c * shift[1]];
    (moved[0] - expect[0]).hypot(moved[1] - expect[1])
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

/// A run's start, shared by the walk task and the course runner: the pose and heading jitter
/// (the run's first draws), the settling check's allowance, the robot placed, and the walk with
/// the protocol's settling time.
pub struct Start {
    /// The walk, its settling (and its move into the posture) the protocol's.
    pub gait: Gait,
    /// The torso's position where the robot was placed.
    pub at: [f64; 3],
    /// The torso shift that holding the initial posture causes (robot frame, m).
    pub shift: [f64; 2],
    /// The heading jitter (degrees).
    pub yaw_deg: f64,
}

impl Start {
    /// Draws the jitter from `rng`, measures the posture's shift and places the robot.
    pub fn new<P: Plant>(
        plant: &mut P,
        gait: &Gait,
        cfg: &ExperimentConfig,
        rng: &mut ChaCha8Rng,
    ) -> Result<Start, P::Error> {
        let noise = &cfg.noise;
        let dx = uniform(rng, [-noise.pose_xy, noise.pose_xy]);
        let dy = uniform(rng, [-noise.pose_xy, noise.pose_xy]);
        let yaw_deg = uniform(rng, [-noise.yaw_deg, noise.yaw_deg]);
        let shift = plant.posture_shift(&gait.initial_posture());
        let at = plant.place(dx, dy, yaw_deg)?;
        let mut gait = *gait;
        gait.startup.settle_s = cfg.settle_s;
        gait.startup.move_s = gait.startup.move_s.min(cfg.settle_s);
        Ok(Start {
            gait,
            at,
            shift,
            yaw_deg,
        })
    }

    /// Whether the torso, at `p` after settling, moved further from where it was placed than
    /// the posture explains (P2).
    pub fn drifted(&self, p: [f64; 3], cfg: &ExperimentConfig) -> bool {
        let moved = [p[0] - self.at[0], p[1] - self.at[1]];
        settle_drift(moved, self.shift, self.yaw_deg.to_radians()) > cfg.posture_drift
    }
}

/// The closed-loop terms of one walk fed the plant's perceptions — balance feedback
/// ([`gait::balance`]), step timing ([`gait::timing`]) and the speed servo ([`gait::pace`]): the
/// walk task, the course runner and the league agent correct their targets and their pattern's
/// clock here, so each plays them identically from what it perceives.
pub struct Feedback {
    gait: Gait,
    period: f64,
    balance: Option<gait::BalanceState>,
    clock: Option<gait::StepClock>,
    pace: Option<gait::Pace>,
    last: Option<Sensed>,
    walked: f64,
}

impl Feedback {
    /// Feedback for `gait`'s closed-loop options (none: corrections are no-ops), perceived every
    /// `period` s.
    pub fn of(gait: &Gait, period: f64) -> Feedback {
        Feedback {
            gait: *gait,
            period,
            balance: gait::BalanceState::of(gait),
            clock: gait::StepClock::of(gait),
            pace: gait::Pace::of(gait),
            last: None,
            walked: 0.0,
        }
    }

    /// Feedback for a commanded walk's straight `gait`: as [`Feedback::of`] without the speed
    /// servo, since the command sets the stride.
    pub fn commanded(gait: &Gait, period: f64) -> Feedback {
        Feedback {
            pace: None,
            ..Feedback::of(gait, period)
        }
    }

    /// The pattern's time for walk time `t` (s): `t` itself unless step timing moved the clock.
    pub fn time(&self, t: f64) -> f64 {
        self.clock.as_ref().map_or(t, |c| c.time(t))
    }

    /// Hears what the plant sensed after a period; `walking`: the period was one of walking (the
    /// walk's clock and speed are measured from those).
    pub fn perceived(&mut self, sensed: Sensed, walking: bool) {
        self.last = Some(sensed);
        if !walking {
            return;
        }
        self.walked += self.period;
        if let Some(c) = self.clock.as_mut() {
            c.heard(self.walked, sensed.soles, self.period);
        }
        let tau = self.time(self.walked);
        if let Some(p) = self.pace.as_mut() {
            let yaw = gait::steer::yaw_of(sensed.quat);
            p.heard(tau, [sensed.pos[0], sensed.pos[1]], yaw);
        }
    }

    /// Adds the corrections for the last perception to `cmd`: the speed servo's stride, then the
    /// balance corrections for the torso's tilt and gyro; nothing before the first perception or
    /// without the options.
    pub fn correct(&mut self, cmd: &mut JointTargets) {
        if let Some(p) = &self.pace {
            p.apply(&self.gait, cmd);
        }
        if let (Some(b), Some(s)) = (self.balance.as_mut(), self.last) {
            b.apply(s.quat, s.gyro, cmd);
        }
    }
}

/// Whole control periods of `period` in `s` seconds, never more than declared (a duration that
/// is a whole number of periods, as every shipped protocol's, counts exactly).
pub fn ticks(s: f64, period: f64) -> usize {
    (s / period + 1e-9).floor() as usize
}

/// One control tick on `plant`: the gait command `cmd` as noisy actuator targets
/// ([`noisy_targets`], written into `targets`), applied for one period. The walk task and the
/// course runner both step their plants here.
#[allow(clippy::too_many_arguments)]
pub fn act<P: Plant>(
    plant: &mut P,
    robot: &Robot,
    cmd: &JointTargets,
    actuator_sd: f64,
    walking: bool,
    rng: &mut ChaCha8Rng,
    targets: &mut [f64],
    ctrl_log: Option<&mut Vec<Vec<f64>>>,
) -> Result<Sensed, P::Error> {
    noisy_targets(robot, cmd, plant.offsets(), actuator_sd, rng, targets);
    plant.actuate(targets, walking, rng, ctrl_log)
}

/// Runs one run of the protocol `cfg` of `gait` on `plant` (the robot `robot`), with the noise
/// of `rng`, logging the torso and joints when `log` is given.
pub fn run_episode<P: Plant>(
    plant: &mut P,
    robot: &Robot,
    gait: &Gait,
    cfg: &ExperimentConfig,
    rng: &mut ChaCha8Rng,
    mut log: Option<&mut Trajectory>,
) -> Result<RunResult, P::Error> {
    let noise = &cfg.noise;
    let period = plant.period();
    let start = Start::new(plant, gait, cfg, rng)?;
    let gait = start.gait;
    let rest_gait = robot.rest_gait();
    let mut targets = vec![0.0; robot.actuated.len()];
    let (settle_ticks, walk_ticks) = (ticks(cfg.settle_s, period), ticks(cfg.walk_s, period));
    let (mut x0, mut y0) = (start.at[0], start.at[1]);
    let mut result = RunResult::empty();
    let mut heading = gait::HeadingFilter::of(&gait);
    let mut feedback = Feedback::of(&gait, period);
    // The tracking fitness's heading: at the start of walking, the last one, the turn so far;
    // and the sum of its squared deviations from the commanded heading, and their number.
    let mut yaw = [0.0f64; 3];
    let mut drift = (0.0f64, 0.0f64);
    for tick in 0..settle_ticks + walk_ticks {
        let t = tick as f64 * period;
        let walking = tick >= settle_ticks;
        if tick == settle_ticks {
            let (p, q) = plant.torso()?;
            (x0, y0) = (p[0], p[1]);
            let y = gait::steer::yaw_of(q);
            yaw = [y, y, 0.0];
            if start.drifted(p, cfg) {
                result.unstable = true;
                break;
            }
        }
        // Step timing moves the pattern's clock while walking (never while settling).
        let mut cmd = gait.command(&rest_gait, feedback.time(t));
        if walking && let Some(h) = heading.as_mut() {
            let (_, q) = plant.torso()?;
            h.apply(&gait, gait::steer::yaw_of(q), period, &mut cmd);
        }
        if walking {
            feedback.correct(&mut cmd);
        }
        let sensed = act(
            plant,
            robot,
            &cmd,
            noise.actuator_sd,
            walking,
            rng,
            &mut targets,
            log.as_deref_mut().map(|l| &mut l.ctrl),
        )?;
        feedback.perceived(sensed, walking);
        let p = sensed.pos;
        if let Some(log) = log.as_deref_mut() {
            let q = sensed.quat;
            log.t.push(t + period);
            log.torso.push([p[0], p[1], p[2], q[0], q[1], q[2], q[3]]);
            log.joints.push(plant.gait_angles());
        }
        if sensed.diverged {
            tracing::warn!(
                robot = robot.name(),
                t,
                "simulation diverged (NaN/Inf or bad acceleration); scored as a fall"
            );
            result.diverged = true;
        }
        if let (true, Some(tr)) = (walking, &cfg.tracking) {
            let y = gait::steer::yaw_of(sensed.quat);
            yaw[2] += gait::steer::wrap(y - yaw[1]);
            yaw[1] = y;
            let walked = (tick + 1 - settle_ticks) as f64 * period;
            drift.0 += (yaw[2] - tr.command[2] * walked).powi(2);
            drift.1 += 1.0;
        }
        let fallen = sensed.diverged || robot.spec.fall.fallen(p[2], sensed.up);
        let walked = (tick + 1).saturating_sub(settle_ticks) as f64 * period;
        if result.after_tick(fallen, walking, walked) {
            break;
        }
    }
    if !result.unstable {
        let (p, _) = plant.torso()?;
        if p.iter().all(|v| v.is_finite()) && !result.diverged {
            result.x = p[0] - x0;
            result.y = p[1] - y0;
            if let Some(t) = &cfg.tracking {
                let (s, c) = yaw[0].sin_cos();
                let moved = [c * result.x + s * result.y, -s * result.x + c * result.y];
                let mut tracked = t.measure(moved, yaw[2], result.time);
                tracked.heading_rms = (drift.0 / drift.1.max(1.0)).sqrt();
                result.tracked = Some(tracked);
            }
        }
    }
    result.score(cfg);
    Ok(result)
}
