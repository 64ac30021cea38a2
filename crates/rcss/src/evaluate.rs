//! Trials of a walk inside the league server: in a server the caller names, or in one started for
//! them on loopback and stopped after. Trial r of seed s draws its noise from stream (s, 0, r), as
//! the in-process evaluator's trials do.

use crate::{RcssError, Server, Session, TrialSetup};
use gait::Gait;
use sim::experiment::{ExperimentConfig, RunResult, Trajectory};
use sim::noise::stream;
use sim::robot::Robot;
use std::time::Duration;

/// Which server the trials run in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServerAt {
    /// A server started for these trials on loopback (free ports, its own directory).
    Own,
    /// A running server: its agent and monitor addresses (host:port).
    Addresses {
        /// The agent port's address.
        agent: String,
        /// The monitor port's address.
        monitor: String,
    },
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
    crate::trial::league_model(robot)?;
    let mut own = None;
    let (agent, monitor) = match at {
        ServerAt::Addresses { agent, monitor } => (agent.clone(), monitor.clone()),
        ServerAt::Own => {
            let s = Server::start(Duration::from_secs(60))?;
            let addrs = (s.agent_addr(), s.monitor_addr());
            own = Some(s);
            addrs
        }
    };
    let setup = TrialSetup {
        timeout,
        ..TrialSetup::default()
    };
    let mut session = Session::open(robot, &agent, &monitor, setup)?;
    let mut results = Vec::with_capacity(n);
    for i in 0..n {
        let mut rng = stream(seed, 0, i as u64);
        let mut log = Trajectory::default();
        let r = match session.run_trial(gait, cfg, &mut rng, Some(&mut log)) {
            Ok(r) => r,
            Err(e) => {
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
        results.push((r, log));
    }
    session.close();
    if let Some(mut s) = own {
        s.stop();
    }
    Ok(results)
}
