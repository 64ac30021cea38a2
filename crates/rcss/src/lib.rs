//! A client for the RoboCup 3D Soccer Simulation League's MuJoCo server, `rcssservermj`
//! (PyPI `rcsssmj` 0.2.1), and the walk trials run inside it.
//!
//! * [`frame`] — the 4-byte big-endian length framing.
//! * [`sexp`] — S-expressions: concatenated, any field order.
//! * [`perception`] — time, game state, torso pose, gyro, accelerometer, joint states.
//! * [`client`] — the agent port (init, beam, joint commands, syn) and the monitor port
//!   (re-placing a robot between trials).
//! * [`server`] — starting a server on loopback in its own directory and stopping it.
//! * [`trial`] — the league plant: a robot connected to the server, playing the walk task.
//! * [`evaluate`] — trials of a walk (and courses of a commanded walk) in a given server or one of
//!   our own.
//! * [`agent`] — a player that walks as it is told (commands, waypoints) and reports its state.
//!
//! ```
//! // A perception as the server sends it: S-expressions, any field order.
//! let msgs = rcss::sexp::parse_all("(time (now 12.5))(GS (t 0.0) (pm BeforeKickOff))").unwrap();
//! assert_eq!(msgs[0].head(), Some("time"));
//! assert_eq!(msgs[0].child("now").and_then(|n| n.value()), Some("12.5"));
//! ```

pub mod agent;
pub mod client;
pub mod evaluate;
pub mod frame;
pub mod perception;
pub mod server;
pub mod sexp;
pub mod trial;

pub use client::{AgentClient, JointCommand, MonitorClient};
pub use perception::Perception;
pub use server::Server;
pub use trial::{Session, TrialSetup};

use thiserror::Error;

/// What went wrong talking to the league server.
#[derive(Debug, Error)]
pub enum RcssError {
    /// The server could not be reached.
    #[error("cannot connect to the league server at {addr}: {msg}")]
    Connect {
        /// host:port.
        addr: String,
        /// The system's message.
        msg: String,
    },
    /// The server closed the connection.
    #[error("the league server closed the connection")]
    Closed,
    /// No message within the timeout.
    #[error("the league server sent nothing within the timeout (stalled?)")]
    Timeout,
    /// A frame or payload that is not the league's protocol.
    #[error("malformed message from the league server: {0}")]
    Frame(String),
    /// Another socket error.
    #[error("socket error: {0}")]
    Io(String),
    /// An effector the robot does not have (sending it would shut the server down).
    #[error("effector '{name}' is not one of robot {robot}'s ({known})")]
    UnknownEffector {
        /// The bad name.
        name: String,
        /// The robot.
        robot: String,
        /// Its effectors.
        known: String,
    },
    /// The robot cannot be used with the server.
    #[error("{0}")]
    Robot(String),
    /// Starting, supervising or using the server failed.
    #[error("{0}")]
    Server(String),
}

impl RcssError {
    /// Maps a socket error, telling timeouts apart.
    pub fn from_io(e: std::io::Error) -> RcssError {
        use std::io::ErrorKind::*;
        match e.kind() {
            WouldBlock | TimedOut => RcssError::Timeout,
            ConnectionReset | ConnectionAborted | BrokenPipe | UnexpectedEof => RcssError::Closed,
            _ => RcssError::Io(e.to_string()),
        }
    }
}
