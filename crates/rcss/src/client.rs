//! Blocking TCP clients for the agent port (one robot) and the monitor port (re-placing robots).

use crate::RcssError;
use crate::frame::{read_frame, write_frame};
use crate::perception::Perception;
use std::fmt::Write as _;
use std::net::{Shutdown, SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

/// One joint command `(<effector> <q_deg> <dq_deg_per_s> <kp> <kd> <tau>)`: the server applies
/// torque kp·(q − q_now) + kd·(dq − dq_now) + tau (kp in N·m/rad, kd in N·m·s/rad).
#[derive(Debug, Clone, PartialEq)]
pub struct JointCommand {
    /// Effector name (`lle1`).
    pub effector: String,
    /// Target angle (deg).
    pub q_deg: f64,
    /// Target velocity (deg/s).
    pub dq_deg: f64,
    /// Proportional gain.
    pub kp: f64,
    /// Derivative gain.
    pub kd: f64,
    /// Feed-forward torque (N·m).
    pub tau: f64,
}

impl JointCommand {
    /// Appends the command's S-expression to `out`.
    pub fn write_to(&self, out: &mut String) {
        let _ = write!(
            out,
            "({} {:.4} {:.4} {} {} {})",
            self.effector, self.q_deg, self.dq_deg, self.kp, self.kd, self.tau
        );
    }
}

fn resolve(addr: &str) -> Result<SocketAddr, RcssError> {
    addr.to_socket_addrs()
        .map_err(|e| RcssError::Connect {
            addr: addr.to_string(),
            msg: e.to_string(),
        })?
        .next()
        .ok_or_else(|| RcssError::Connect {
            addr: addr.to_string(),
            msg: "no address".into(),
        })
}

fn connect(addr: &str, timeout: Duration) -> Result<TcpStream, RcssError> {
    let sa = resolve(addr)?;
    let s = TcpStream::connect_timeout(&sa, timeout).map_err(|e| RcssError::Connect {
        addr: addr.to_string(),
        msg: e.to_string(),
    })?;
    s.set_read_timeout(Some(timeout))
        .map_err(RcssError::from_io)?;
    s.set_write_timeout(Some(timeout))
        .map_err(RcssError::from_io)?;
    s.set_nodelay(true).map_err(RcssError::from_io)?;
    Ok(s)
}

/// A robot's connection to the agent port.
pub struct AgentClient {
    stream: TcpStream,
    buf: String,
}

impl AgentClient {
    /// Connects; `timeout` bounds the connect and every later read and write (a stalled server
    /// is an error, never a hang).
    pub fn connect(addr: &str, timeout: Duration) -> Result<AgentClient, RcssError> {
        Ok(AgentClient {
            stream: connect(addr, timeout)?,
            buf: String::new(),
        })
    }

    /// Sends `(init <model> <team> <number>)` and waits for the first perception (the server
    /// recompiles its model first). The server closes the connection silently on a bad init:
    /// that is reported as such.
    pub fn init(&mut self, model: &str, team: &str, number: u32) -> Result<Perception, RcssError> {
        self.send(&format!("(init {model} {team} {number})"))?;
        self.recv().map_err(|e| match e {
            RcssError::Closed => RcssError::Server(format!(
                "the server closed the connection after (init {model} {team} {number}): unknown \
                 model, duplicate number or full team"
            )),
            e => e,
        })
    }

    /// Sends one raw message.
    pub fn send(&mut self, payload: &str) -> Result<(), RcssError> {
        write_frame(&mut self.stream, payload)
    }

    /// Receives and parses the next perception.
    pub fn recv(&mut self) -> Result<Perception, RcssError> {
        let text = read_frame(&mut self.stream)?;
        Perception::parse(&text)
    }

    /// Sends one cycle's joint commands (and an optional extra expression such as a beam) as a
    /// single message, as sync mode requires.
    pub fn send_joints(&mut self, cmds: &[JointCommand], extra: &str) -> Result<(), RcssError> {
        self.buf.clear();
        self.buf.push_str(extra);
        for c in cmds {
            c.write_to(&mut self.buf);
        }
        if self.buf.is_empty() {
            self.buf.push_str("(syn)");
        }
        write_frame(&mut self.stream, &self.buf)
    }

    /// `(beam x y theta_deg)`: accepted only before kick-off and after goals.
    pub fn beam_expr(x: f64, y: f64, theta_deg: f64) -> String {
        format!("(beam {x:.4} {y:.4} {theta_deg:.3})")
    }

    /// Disconnects the way that does not crash the server: right after a perception has been
    /// received, without answering it.
    pub fn close(self) {
        let _ = self.stream.shutdown(Shutdown::Both);
    }
}

/// A connection to the monitor port. The server streams the scene to every monitor at 25 Hz; a
/// background thread reads and discards it so that the server never blocks on a full socket.
pub struct MonitorClient {
    stream: TcpStream,
    drain: Option<std::thread::JoinHandle<()>>,
}

impl MonitorClient {
    /// Connects to the monitor port.
    pub fn connect(addr: &str, timeout: Duration) -> Result<MonitorClient, RcssError> {
        let stream = connect(addr, timeout)?;
        let mut reader = stream.try_clone().map_err(RcssError::from_io)?;
        reader.set_read_timeout(None).map_err(RcssError::from_io)?;
        let drain = std::thread::spawn(move || while read_frame(&mut reader).is_ok() {});
        Ok(MonitorClient {
            stream,
            drain: Some(drain),
        })
    }

    /// Re-places a robot (torso at `z`, heading `theta_deg`) and zeroes its joints:
    /// `(agent (unum N) (team Left|Right|name) (move x y z theta))`.
    pub fn place_agent(
        &mut self,
        team: &str,
        unum: u32,
        [x, y, z]: [f64; 3],
        theta_deg: f64,
    ) -> Result<(), RcssError> {
        write_frame(
            &mut self.stream,
            &format!(
                "(agent (unum {unum}) (team {team}) (move {x:.4} {y:.4} {z:.4} {theta_deg:.3}))"
            ),
        )
    }

    /// Places the ball at (x, y, z), m, at rest.
    pub fn place_ball(&mut self, [x, y, z]: [f64; 3]) -> Result<(), RcssError> {
        write_frame(
            &mut self.stream,
            &format!("(ball (pos {x:.4} {y:.4} {z:.4}))"),
        )
    }
}

impl Drop for MonitorClient {
    fn drop(&mut self) {
        let _ = self.stream.shutdown(Shutdown::Both);
        if let Some(h) = self.drain.take() {
            let _ = h.join();
        }
    }
}
