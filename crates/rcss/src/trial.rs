//! The Table 11 protocol inside the league server: re-place the robot through the monitor, settle
//! into the initial posture, walk, apply the robot's fall rule, score with eq. 9 — the same
//! protocol, noise draws and scoring as the in-process evaluator (`sim::experiment`), except that
//! the server's physics cannot be pushed (no random pushes) and has no domain randomization.

use crate::RcssError;
use crate::client::{AgentClient, JointCommand, MonitorClient};
use crate::perception::Perception;
use gait::Gait;
use rand_chacha::ChaCha8Rng;
use sim::episode::{Plant, Sensed};
use sim::experiment::{ExperimentConfig, RunResult, Trajectory};
use sim::film::{Film, Filmable, Scene};
use sim::mujoco_rs::prelude::{MjData, MjModel};
use sim::robot::{LEAGUE_PREFIX, Robot};
use std::time::Duration;

/// The league's agent cycle (s).
pub const CYCLE: f64 = 0.02;

/// Where and as whom trials run.
#[derive(Debug, Clone)]
pub struct TrialSetup {
    /// Team name for `init`.
    pub team: String,
    /// Player number.
    pub unum: u32,
    /// Start position (x, y) of the torso, m (the left team's half; walks go +x).
    pub start: [f64; 2],
    /// Where the ball is parked before every trial (x, y, z), m: off the walking lane. In rcsssmj
    /// 0.2.1 a K1 touching the ball (none of its geoms has a name) raises inside the server
    /// (`decode_agent_prefix(None)`) and shuts it down; a walk of 12 m from x = −12 reaches it.
    pub ball: [f64; 3],
    /// Read/write timeout: a server silent this long is an error.
    pub timeout: Duration,
}

impl Default for TrialSetup {
    fn default() -> Self {
        TrialSetup {
            team: "tfswalk".into(),
            unum: 7,
            start: [-12.0, 0.0],
            ball: [-12.0, -25.0, 0.2],
            timeout: Duration::from_secs(10),
        }
    }
}

/// The z component of the torso's up axis (1 upright, 0 lying) of its orientation quaternion
/// (w, x, y, z).
pub(crate) fn up_z([_, x, y, _]: [f64; 4]) -> f64 {
    1.0 - 2.0 * (x * x + y * y)
}

/// The server's model name of a league robot (`T1` for `model = "rcsssmj:T1"`).
pub fn league_model(robot: &Robot) -> Result<&str, RcssError> {
    robot.spec.model.strip_prefix(LEAGUE_PREFIX).ok_or_else(|| {
        RcssError::Robot(format!(
            "robot '{}' is not a league robot (its model is '{}', not {LEAGUE_PREFIX}T1 or {LEAGUE_PREFIX}K1)",
            robot.name(),
            robot.spec.model
        ))
    })
}

/// Checks, before connecting, that every effector the client will send names a joint motor of the
/// robot (the server shuts down on an unknown effector): each must have the servo's position
/// actuator `<effector>_pos` in the robot's model.
pub fn validate_effectors(robot: &Robot, effectors: &[String]) -> Result<(), RcssError> {
    let known: Vec<&str> = robot.actuated.iter().map(|a| a.effector.as_str()).collect();
    for e in effectors {
        if !known.contains(&e.as_str()) {
            return Err(RcssError::UnknownEffector {
                name: e.clone(),
                robot: robot.name().to_string(),
                known: known.join(", "),
            });
        }
    }
    Ok(())
}

/// A robot connected to a server, ready to run trials.
pub struct Session<'r> {
    robot: &'r Robot,
    agent: AgentClient,
    monitor: MonitorClient,
    setup: TrialSetup,
    gains: Vec<[f64; 2]>,
    last: Perception,
    /// Scratch simulation state for the robot's forward kinematics (the posture's torso shift).
    scratch: MjData<&'r MjModel>,
    /// Perceptions received so far.
    pub cycles: u64,
}

impl<'r> Session<'r> {
    /// Validates the robot's effectors, connects the agent (init) and the monitor.
    pub fn open(
        robot: &'r Robot,
        agent_addr: &str,
        monitor_addr: &str,
        setup: TrialSetup,
    ) -> Result<Session<'r>, RcssError> {
        let model = league_model(robot)?;
        let effectors: Vec<String> = robot.actuated.iter().map(|a| a.effector.clone()).collect();
        validate_effectors(robot, &effectors)?;
        let gains = robot
            .actuated
            .iter()
            .map(|a| robot.spec.servo.pd_gains(&a.joint).unwrap_or([0.0, 0.0]))
            .collect();
        let monitor = MonitorClient::connect(monitor_addr, setup.timeout)?;
        let mut agent = AgentClient::connect(agent_addr, setup.timeout)?;
        let last = agent.init(model, &setup.team, setup.unum)?;
        Ok(Session {
            robot,
            agent,
            monitor,
            setup,
            gains,
            last,
            scratch: MjData::new(&robot.model),
            cycles: 1,
        })
    }

    /// Sends one cycle's targets (rad, per actuated joint) and waits for the next perception.
    pub(crate) fn cycle(&mut self, targets: &[f64]) -> Result<&Perception, RcssError> {
        let cmds: Vec<JointCommand> = self
            .robot
            .actuated
            .iter()
            .zip(targets)
            .zip(&self.gains)
            .map(|((a, q), [kp, kd])| JointCommand {
                effector: a.effector.clone(),
                q_deg: q.to_degrees(),
                dq_deg: 0.0,
                kp: *kp,
                kd: *kd,
                tau: 0.0,
            })
            .collect();
        self.agent.send_joints(&cmds, "")?;
        self.last = self.agent.recv()?;
        self.cycles += 1;
        Ok(&self.last)
    }

    /// The torso's position and orientation quaternion (w, x, y, z) from the last perception.
    pub(crate) fn torso(&self) -> Result<([f64; 3], [f64; 4]), RcssError> {
        match (self.last.torso_pos, self.last.torso_quat) {
            (Some(p), Some(q)) => Ok((p, q)),
            _ => Err(RcssError::Frame(
                "perception without torso_pos / torso_quat".into(),
            )),
        }
    }

    /// Puts the scratch state in the perceived pose — the torso's perceived position and
    /// orientation, the joints' perceived angles (the spawn pose before any perception) — by
    /// forward kinematics: what filming and the soles' heights are computed from.
    fn pose_scratch(&mut self) {
        let robot = self.robot;
        let last = &self.last;
        let (pos, quat) = match (last.torso_pos, last.torso_quat) {
            (Some(p), Some(q)) => (p, q),
            // No pose perceived (never so after `place`): the spawn pose.
            _ => ([0.0, 0.0, robot.spec.spawn_height], [1.0, 0.0, 0.0, 0.0]),
        };
        robot.set_pose(&mut self.scratch, pos, quat, |joint| {
            let sensor = robot.joint_sensor(joint)?;
            last.joints.get(sensor).map(|(deg, _)| deg.to_radians())
        });
    }

    /// Runs one trial of `gait` with noise from `rng` (pose and heading jitter, actuator noise),
    /// logging the torso and joints when `log` is given: the walk task of
    /// [`sim::episode::run_episode`] with this session as its plant.
    pub fn run_trial(
        &mut self,
        gait: &Gait,
        cfg: &ExperimentConfig,
        rng: &mut ChaCha8Rng,
        log: Option<&mut Trajectory>,
    ) -> Result<RunResult, RcssError> {
        let robot = self.robot;
        sim::episode::run_episode(self, robot, gait, cfg, rng, log)
    }

    /// The gait joints' angles (rad, gait conventions) from the last perception's joint sensors.
    fn joint_angles(&self) -> [f64; gait::NUM_GAIT_JOINTS] {
        std::array::from_fn(|j| {
            let Some(link) = self.robot.gait_map[j] else {
                return 0.0;
            };
            let a = &self.robot.actuated[link.index];
            let deg = self
                .robot
                .joint_sensor(&a.joint)
                .and_then(|s| self.last.joints.get(s))
                .map_or(f64::NAN, |(ax, _)| *ax);
            link.to_gait(deg.to_radians())
        })
    }

    /// Where the next trials put the ball before they start (x, y, z), m; [`TrialSetup::ball`] is
    /// the default, off the lane. The placement goes through this session's own monitor, ahead of
    /// the robot's, so it takes effect in the trial's first cycle.
    pub fn set_ball(&mut self, at: [f64; 3]) {
        self.setup.ball = at;
    }

    /// Re-places the robot of `team` (a name, `Left` or `Right`) through the monitor with its
    /// torso over `at` (x, y), m, heading `yaw_deg`, and holds the rest pose until it is there;
    /// returns the torso's position.
    pub(crate) fn put(
        &mut self,
        team: &str,
        at: [f64; 2],
        yaw_deg: f64,
    ) -> Result<[f64; 3], RcssError> {
        let robot = self.robot;
        let place = [at[0], at[1], robot.spec.spawn_height];
        let mut targets = vec![0.0; robot.actuated.len()];
        robot.model_targets(&robot.rest_gait(), &mut targets);
        self.monitor
            .place_agent(team, self.setup.unum, place, yaw_deg)?;
        for _ in 0..100 {
            self.cycle(&targets)?;
            let (p, _) = self.torso()?;
            if (p[0] - place[0]).abs() < 0.02
                && (p[1] - place[1]).abs() < 0.02
                && (p[2] - place[2]).abs() < 0.05
            {
                return Ok(p);
            }
        }
        Err(RcssError::Server(format!(
            "the monitor did not re-place player {} within 2 s",
            self.setup.unum
        )))
    }

    /// The robot.
    pub fn robot(&self) -> &'r Robot {
        self.robot
    }

    /// Disconnects without crashing the server (right after a perception, unanswered).
    pub fn close(self) {
        self.agent.close();
    }
}

/// The league server as the walk task's plant: the server's physics at its 20 ms cycle, the robot
/// re-placed through the monitor, no pushes and no domain randomization (the server has neither).
impl Plant for Session<'_> {
    type Error = RcssError;

    fn period(&self) -> f64 {
        CYCLE
    }

    fn posture_shift(&mut self, posture: &gait::JointTargets) -> [f64; 2] {
        self.robot.posture_shift(&mut self.scratch, posture)
    }

    /// Parks the ball off the lane, re-places the robot through the monitor and holds the rest
    /// pose until it is there.
    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], RcssError> {
        self.monitor.place_ball(self.setup.ball)?;
        let at = [self.setup.start[0] + dx, self.setup.start[1] + dy];
        self.put("Left", at, yaw_deg)
    }

    fn torso(&self) -> Result<([f64; 3], [f64; 4]), RcssError> {
        Session::torso(self)
    }

    fn offsets(&self) -> Option<&[f64]> {
        None
    }

    fn actuate(
        &mut self,
        targets: &[f64],
        _walking: bool,
        _rng: &mut ChaCha8Rng,
        _ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, RcssError> {
        self.cycle(targets)?;
        let (pos, quat) = self.torso()?;
        // The robot has no foot sensors: the soles' heights from the perceived pose.
        self.pose_scratch();
        let feet = self.robot.feet;
        Ok(Sensed {
            pos,
            quat,
            up: up_z(quat),
            // The perceived gyro is in deg/s, torso frame.
            gyro: self.last.gyro.unwrap_or_default().map(f64::to_radians),
            soles: feet.map(|f| self.scratch.xpos()[f][2]),
            diverged: false,
        })
    }

    fn gait_angles(&self) -> [f64; gait::NUM_GAIT_JOINTS] {
        self.joint_angles()
    }
}

/// The league session filmed from its perceptions: the torso's perceived pose and the joints'
/// perceived angles, the rest by forward kinematics on the session's scratch state.
impl Filmable for Session<'_> {
    fn shoot(&mut self, scene: &Scene, film: &mut Film) {
        self.pose_scratch();
        scene.poses(&self.scratch, &mut film.poses);
        film.qpos.extend_from_slice(self.scratch.qpos());
    }
}

#[cfg(test)]
mod tests {
    use super::up_z;

    #[test]
    fn up_z_of_upright_tilted_and_lying_torsos() {
        assert_eq!(up_z([1.0, 0.0, 0.0, 0.0]), 1.0);
        // 60° about x: the up axis' z component is cos 60°.
        let h = 30f64.to_radians();
        assert!((up_z([h.cos(), h.sin(), 0.0, 0.0]) - 0.5).abs() < 1e-12);
        // 90° about y: lying.
        let h = 45f64.to_radians();
        assert!(up_z([h.cos(), 0.0, h.sin(), 0.0]).abs() < 1e-12);
    }
}
