//! Trials of a walk inside the league server: in a server the caller names, or in one started for
//! them on loopback and stopped after. Trial r of seed s draws its noise from stream (s, 0, r), as
//! the in-process evaluator's trials do.

use crate::{RcssError, Server, Session, TrialSetup};
use gait::Gait;
use gait::omni::OmniWalk;
use sim::course::{CourseResult, GoTo, Step, run_course};
use sim::experiment::{ExperimentConfig, RunResult, Trajectory};
use sim::film::{Film, Filmed, Scene};
use sim::noise::stream;
use sim::robot::Robot;
use std::time::Duration;

/// Which server the trials run in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServerAt {
    /// A server started for these trials on loopback (free ports, its own directory), stepping
    /// agents in this loop.
    Own(crate::server::Loop),
    /// A running server: its agent and monitor addresses (host:port).
    Addresses {
        /// The agent port's address.
        agent: String,
        /// The monitor port's address.
        monitor: String,
    },
}

impl ServerAt {
    /// The agent and monitor addresses, and for [`ServerAt::Own`] the server started for them on
    /// loopback (the caller stops it).
    pub fn open(&self) -> Result<(String, String, Option<Server>), RcssError> {
        match self {
            ServerAt::Addresses { agent, monitor } => Ok((agent.clone(), monitor.clone(), None)),
            ServerAt::Own(mode) => {
                let s = Server::start_in(*mode, Duration::from_secs(60))?;
                Ok((s.agent_addr(), s.monitor_addr(), Some(s)))
            }
        }
    }
}

/// The evaluation protocol inside the server: the paper's, without pushes (the server cannot push
/// a robot).
pub fn league_protocol() -> ExperimentConfig {
    let mut cfg = ExperimentConfig::default();
    cfg.noise.push_rate = 0.0;
    cfg
}

/// Runs `n` trials of `gait` on the league robot `robot` under `cfg`, each with its trajectory.
/// `timeout` bounds every wait for the server; a server of our own that dies says why.
pub fn league_trials(
    robot: &Robot,
    gait: &Gait,
    n: usize,
    seed: u64,
    cfg: &ExperimentConfig,
    at: &ServerAt,
    timeout: Duration,
) -> Result<Vec<(RunResult, Trajectory)>, RcssError> {
    check_protocol(cfg)?;
    in_session(robot, at, TrialSetup::default(), timeout, |session| {
        let mut results = Vec::with_capacity(n);
        for i in 0..n {
            let mut rng = stream(seed, 0, i as u64);
            let mut log = Trajectory::default();
            let r = session
                .run_trial(gait, cfg, &mut rng, Some(&mut log))
                .map_err(|e| (i, e))?;
            results.push((r, log));
        }
        Ok(results)
    })
}

/// Trial `trial` of seed `seed` (as [`league_trials`] numbers them) of `gait`, filmed every
/// `every` server cycles from the perceptions: the torso's pose and the joint angles, the rest of
/// the body by forward kinematics ([`sim::Robot::set_pose`]).
#[allow(clippy::too_many_arguments)]
pub fn league_film(
    robot: &Robot,
    gait: &Gait,
    seed: u64,
    trial: u64,
    cfg: &ExperimentConfig,
    at: &ServerAt,
    timeout: Duration,
    (scene, every): (&Scene, usize),
) -> Result<(RunResult, Trajectory, Film), RcssError> {
    check_protocol(cfg)?;
    in_session(robot, at, TrialSetup::default(), timeout, |session| {
        let mut rng = stream(seed, 0, trial);
        let mut log = Trajectory::default();
        let mut filmed = Filmed::new(session, scene, every);
        let r = sim::episode::run_episode(&mut filmed, robot, gait, cfg, &mut rng, Some(&mut log))
            .map_err(|e| (trial as usize, e))?;
        Ok((r, log, filmed.finish()))
    })
}

/// Where a course starts in the server (x, y), m: the field's middle third, so that the shipped
/// courses (up to 6 m ahead and 4 m to the left) and a minute of random commands stay on it.
pub const COURSE_START: [f64; 2] = [-4.0, -2.0];

/// Plays `n` trials of the course `steps` with the commanded walk `walk` on the league robot
/// `robot` (the in-process course runner, [`sim::course::run_course`], with the session as its
/// plant), trial r from noise stream (seed, 0, r), starting at [`COURSE_START`].
#[allow(clippy::too_many_arguments)]
pub fn league_course(
    robot: &Robot,
    walk: &OmniWalk,
    steps: &[Step],
    n: usize,
    seed: u64,
    cfg: &ExperimentConfig,
    at: &ServerAt,
    timeout: Duration,
) -> Result<Vec<(CourseResult, Trajectory)>, RcssError> {
    check_protocol(cfg)?;
    let setup = TrialSetup {
        start: COURSE_START,
        ..TrialSetup::default()
    };
    in_session(robot, at, setup, timeout, |session| {
        (0..n)
            .map(|i| {
                let mut rng = stream(seed, 0, i as u64);
                let mut log = Trajectory::default();
                let goto = GoTo::default();
                run_course(
                    session,
                    robot,
                    walk,
                    steps,
                    cfg,
                    &goto,
                    &mut rng,
                    Some(&mut log),
                )
                .map(|r| (r, log))
                .map_err(|e| (i, e))
            })
            .collect()
    })
}

/// Refuses what the server cannot play: a scheduled push (the server cannot push a robot, and a
/// trial that ignored it would report an unpushed walk as pushed).
fn check_protocol(cfg: &ExperimentConfig) -> Result<(), RcssError> {
    if cfg.push.is_some() {
        return Err(RcssError::Server(
            "a protocol with a scheduled push: the league server cannot push a robot (measure \
             pushes in process, `tfswalk push`)"
                .into(),
        ));
    }
    Ok(())
}

/// Opens a session in the server `at` names (or one of our own, stopped after) set up as `setup`
/// says (its timeout replaced by `timeout`) and runs `f` in it; an error of trial i in a server of
/// our own that died says why it died.
fn in_session<T>(
    robot: &Robot,
    at: &ServerAt,
    setup: TrialSetup,
    timeout: Duration,
    f: impl FnOnce(&mut Session) -> Result<T, (usize, RcssError)>,
) -> Result<T, RcssError> {
    crate::trial::league_model(robot)?;
    let (agent, monitor, mut own) = at.open()?;
    let setup = TrialSetup { timeout, ..setup };
    let mut session = Session::open(robot, &agent, &monitor, setup)?;
    let out = match f(&mut session) {
        Ok(v) => v,
        Err((i, e)) => {
            // Our own server that died says why on its stderr.
            if let Some(s) = own.as_mut()
                && !s.is_alive()
            {
                return Err(RcssError::Server(format!(
                    "trial {i}: {e}; the server shut down: {}",
                    s.crash_report()
                )));
            }
            return Err(RcssError::Server(format!("trial {i}: {e}")));
        }
    };
    session.close();
    if let Some(mut s) = own {
        s.stop();
    }
    Ok(out)
}
