//! Running the league server (`rcssservermj` from the `rcsssmj==0.2.1` venv) on loopback: its own
//! temporary working directory (it writes `console.log` and `MUJOCO_LOG.TXT` there), free ports,
//! `--no-render --no-realtime` (and `--sequential` unless the parallel loop is asked for), ready
//! when it says it listens, stopped by PID.
//! A crashed server exits 0, so it is supervised by its port, not its exit code.

use crate::RcssError;
use std::io::{BufRead, BufReader};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Where the `rcssservermj` program is: `bin/` of the venvs of [`sim::robot::venv_candidates`]
/// (`$TFSWALK_VENV`, the nearest `.venv` above the current directory, then above the program),
/// else the PATH.
pub fn find_server() -> Result<PathBuf, RcssError> {
    for v in &sim::robot::venv_candidates() {
        let p = v.join("bin/rcssservermj");
        if p.is_file() {
            // Absolute: the server runs in a directory of its own.
            return Ok(std::path::absolute(&p).unwrap_or(p));
        }
    }
    if let Some(path) = std::env::var_os("PATH") {
        for dir in std::env::split_paths(&path) {
            let p = dir.join("rcssservermj");
            if p.is_file() {
                return Ok(p);
            }
        }
    }
    Err(RcssError::Server(
        "rcssservermj not found (run scripts/setup-rcss.sh, or set TFSWALK_VENV to a venv with \
         rcsssmj==0.2.1)"
            .into(),
    ))
}

/// The ports handed to this process's servers and not yet released. A port the system reports
/// free is free only until a server binds it: two servers started at once (parallel tests, a
/// program evaluating on several servers) could otherwise be handed the same port, and the second
/// client would then join the first one's server.
static RESERVED: Mutex<Vec<u16>> = Mutex::new(Vec::new());

/// A free loopback port that no other server of this process holds, reserved until
/// [`release_port`].
fn free_port() -> Result<u16, RcssError> {
    for _ in 0..1000 {
        let l = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).map_err(RcssError::from_io)?;
        let port = l.local_addr().map_err(RcssError::from_io)?.port();
        let mut reserved = RESERVED.lock().unwrap_or_else(|e| e.into_inner());
        if !reserved.contains(&port) {
            reserved.push(port);
            return Ok(port);
        }
    }
    Err(RcssError::Server(
        "no free loopback port that this process does not hold already".into(),
    ))
}

fn release_port(port: u16) {
    RESERVED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|p| *p != port);
}

/// How the server steps agents' actions (rcssservermj's `--sequential` flag).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Loop {
    /// `--sequential`: each cycle waits for the agents' actions and applies them in that cycle.
    #[default]
    Sequential,
    /// The server's default: agents think while the world steps, so an action is applied one
    /// cycle after the perception it answers (in process: a robot's `command_delay = 1`).
    Parallel,
}

impl std::str::FromStr for Loop {
    type Err = String;
    fn from_str(s: &str) -> Result<Loop, String> {
        match s {
            "sequential" => Ok(Loop::Sequential),
            "parallel" => Ok(Loop::Parallel),
            _ => Err(format!(
                "unknown loop '{s}' (expected sequential or parallel)"
            )),
        }
    }
}

/// A running league server, stopped on drop.
pub struct Server {
    child: Option<Child>,
    /// The agent port.
    pub agent_port: u16,
    /// The monitor port.
    pub monitor_port: u16,
    dir: PathBuf,
    log: Arc<Mutex<Vec<String>>>,
}

impl Server {
    /// Starts a server in the sequential loop and waits (up to `ready_timeout`) until it listens
    /// for agents.
    pub fn start(ready_timeout: Duration) -> Result<Server, RcssError> {
        Server::start_in(Loop::Sequential, ready_timeout)
    }

    /// Starts a server stepping agents as `mode` says and waits (up to `ready_timeout`) until it
    /// listens for agents.
    pub fn start_in(mode: Loop, ready_timeout: Duration) -> Result<Server, RcssError> {
        let program = find_server()?;
        let agent_port = free_port()?;
        let monitor_port = free_port().inspect_err(|_| release_port(agent_port))?;
        let dir =
            std::env::temp_dir().join(format!("tfswalk-rcss-{}-{agent_port}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(RcssError::from_io)?;
        let mut child = Command::new(&program)
            .args(["--host", "127.0.0.1", "--aport"])
            .arg(agent_port.to_string())
            .arg("--mport")
            .arg(monitor_port.to_string())
            .args(["--no-render", "--no-realtime"])
            .args(if mode == Loop::Sequential {
                &["--sequential"][..]
            } else {
                &[][..]
            })
            .current_dir(&dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                release_port(agent_port);
                release_port(monitor_port);
                RcssError::Server(format!("cannot start {}: {e}", program.display()))
            })?;
        let log = Arc::new(Mutex::new(Vec::new()));
        for pipe in [
            child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
            child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
        ]
        .into_iter()
        .flatten()
        {
            let log = log.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    tracing::debug!(target: "rcssservermj", "{line}");
                    let mut l = log.lock().expect("log lock");
                    l.push(line);
                    if l.len() > 200 {
                        l.remove(0);
                    }
                }
            });
        }
        let mut server = Server {
            child: Some(child),
            agent_port,
            monitor_port,
            dir,
            log,
        };
        let start = Instant::now();
        loop {
            // Listening, and its simulation loop running: an agent that connects before the loop
            // has started is dropped (measured in the parallel loop).
            let listening = {
                let log = server.log.lock().expect("log lock");
                log.iter()
                    .any(|l| l.contains("Listening for agent connections"))
                    && log.iter().any(|l| l.contains("simulation update loop"))
            };
            if listening && server.monitor_reachable() {
                return Ok(server);
            }
            if let Some(status) = server
                .child
                .as_mut()
                .and_then(|c| c.try_wait().ok().flatten())
            {
                return Err(RcssError::Server(format!(
                    "rcssservermj exited ({status}) before listening: {}",
                    server.log_tail(5)
                )));
            }
            if start.elapsed() > ready_timeout {
                let tail = server.log_tail(5);
                server.stop();
                return Err(RcssError::Server(format!(
                    "rcssservermj did not listen within {:.0} s: {tail}",
                    ready_timeout.as_secs_f64()
                )));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn monitor_reachable(&self) -> bool {
        TcpStream::connect_timeout(
            &SocketAddr::from((Ipv4Addr::LOCALHOST, self.monitor_port)),
            Duration::from_millis(200),
        )
        .is_ok()
    }

    /// `127.0.0.1:<agent port>`.
    pub fn agent_addr(&self) -> String {
        format!("127.0.0.1:{}", self.agent_port)
    }

    /// `127.0.0.1:<monitor port>`.
    pub fn monitor_addr(&self) -> String {
        format!("127.0.0.1:{}", self.monitor_port)
    }

    /// The process id.
    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    /// Whether the server still runs and accepts monitor connections (its exit code means
    /// nothing: it exits 0 when it crashes).
    pub fn is_alive(&mut self) -> bool {
        let running = self
            .child
            .as_mut()
            .is_some_and(|c| matches!(c.try_wait(), Ok(None)));
        running && self.monitor_reachable()
    }

    /// Why the server stopped, from what it printed: the last Python exception line (e.g.
    /// `AttributeError: ...` — it crashes with exit code 0 and a traceback on stderr), else its last
    /// three lines.
    pub fn crash_report(&self) -> String {
        let is_exception = |line: &&String| {
            let head = line.split(':').next().unwrap_or("");
            !head.contains(' ') && (head.ends_with("Error") || head.ends_with("Exception"))
        };
        let exception = self
            .log
            .lock()
            .expect("log lock")
            .iter()
            .rev()
            .find(is_exception)
            .cloned();
        exception.unwrap_or_else(|| self.log_tail(3))
    }

    /// The last `n` lines the server printed.
    pub fn log_tail(&self, n: usize) -> String {
        let l = self.log.lock().expect("log lock");
        l[l.len().saturating_sub(n)..].join(" | ")
    }

    /// Stops the server: SIGINT (it stops in 1–2 s), then SIGKILL after 5 s; removes its
    /// working directory.
    pub fn stop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status();
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(5) {
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            if !matches!(child.try_wait(), Ok(Some(_))) {
                let _ = child.kill();
                let _ = child.wait();
            }
            release_port(self.agent_port);
            release_port(self.monitor_port);
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop();
    }
}
