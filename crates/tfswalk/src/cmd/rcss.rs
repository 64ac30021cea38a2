//! `tfswalk rcss serve|play|evaluate`: walks inside the RoboCup 3D league's own server.

use super::evaluate::{print_stats, write_outputs};
use super::robot::load_robot;
use super::util::load_gait;
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use rcss::Server;
use rcss::evaluate::{ServerAt, league_film, league_protocol, league_trials};
use rcss::trial::CYCLE;
use sim::Scene;
use sim::experiment::{ExperimentConfig, RunResult, Trajectory};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use study::TrialStats;
use study::replay::{assemble, write_replay};

/// `tfswalk rcss` subcommands.
#[derive(Subcommand)]
pub enum RcssCmd {
    /// Start a league server on loopback (--no-render --no-realtime --sequential, free ports, its
    /// own temporary directory), print its ports, supervise it by its port, stop it on Ctrl-C or
    /// after --seconds.
    Serve(ServeArgs),
    /// Run a walk on the server at its 50 Hz cycle: settle, then walk for --seconds.
    Play(PlayArgs),
    /// The Table 11 protocol inside the server: N trials (re-placed through the monitor, 1.5 s
    /// settling, 20 s, the robot's fall rule), with the statistics and JSON keys of `evaluate`.
    Evaluate(RcssEvaluateArgs),
    /// Play a course (as `tfswalk course` does in process) inside the server: commands with
    /// durations, waypoints or random commands; completion, path and heading error, tracking per
    /// step, falls. Each trial starts at (-4, -2) facing +x, re-placed through the monitor.
    Course(RcssCourseArgs),
    /// Join a server as a player and walk as told by JSON lines on standard input —
    /// {"vx":0.5,"vy":0.0,"wz":0.3} (m/s, m/s, rad/s; absent components 0; all 0 stops and
    /// stands) or {"goto":[x, y, heading]} (field frame, m and rad; stands when there) — printing
    /// its state every 20 ms cycle as a JSON line {"t", "x", "y", "heading", "fallen", "command",
    /// "mode"} (the server's ground truth). A bad line is reported on stderr and ignored. End of
    /// input stops the robot and disconnects. Several agents (different --unum) can play in one
    /// server at once.
    Agent(AgentArgs),
}

/// `tfswalk rcss course` flags.
#[derive(Args)]
pub struct RcssCourseArgs {
    /// The league robot: t1 or k1 (or a robot file whose model is rcsssmj:T1 / rcsssmj:K1).
    #[arg(long, default_value = "t1")]
    robot: String,
    /// The commanded walk: a preset (omni:<robot>) or an omni walk file (tfswalk omni learn).
    #[arg(long)]
    walk: String,
    /// The course file (see courses/).
    #[arg(long)]
    course: PathBuf,
    /// Trials (trial r of seed s from noise stream (s, 0, r), as in process).
    #[arg(long, default_value_t = 1)]
    trials: usize,
    /// Seed of the trials' noise (pose jitter, actuator noise; the server cannot push).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the X-Y chart of the paths over the planned one here (PATH.png and PATH.svg).
    #[arg(long, value_name = "PATH")]
    plot: Option<PathBuf>,
    /// Print the summary as JSON (the keys of `tfswalk course --json`).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    server: ServerArgs,
}

/// `tfswalk rcss agent` flags.
#[derive(Args)]
pub struct AgentArgs {
    /// The league robot: t1 or k1 (or a robot file whose model is rcsssmj:T1 / rcsssmj:K1).
    #[arg(long, default_value = "t1")]
    robot: String,
    /// The commanded walk: a preset (omni:<robot>) or an omni walk file (tfswalk omni learn).
    #[arg(long)]
    walk: String,
    /// Team name for the server's init.
    #[arg(long, default_value = "tfswalk")]
    team: String,
    /// Player number (1 to 11; unique in the team).
    #[arg(long, default_value_t = 7)]
    unum: u32,
    /// Where the player is placed through the monitor before it walks: x,y,heading (m, m, rad,
    /// field frame). Default: x = -10, y = 2·unum - 12, facing +x.
    #[arg(long, value_name = "X,Y,HEADING", allow_hyphen_values = true)]
    start: Option<String>,
    #[command(flatten)]
    server: ServerArgs,
}

/// `tfswalk rcss serve` flags.
#[derive(Args)]
pub struct ServeArgs {
    /// Stop after this many seconds (default: run until Ctrl-C).
    #[arg(long)]
    seconds: Option<f64>,
    /// How the server steps agents: sequential (each action applied in the cycle it answers) or
    /// parallel (the server's default: one cycle later).
    #[arg(long = "loop", value_name = "LOOP", default_value = "sequential")]
    loop_mode: rcss::server::Loop,
}

/// Where the server is, shared by play and evaluate.
#[derive(Args, Clone)]
pub struct ServerArgs {
    /// A running server's agent port HOST:PORT (default: start and stop a server of our own).
    #[arg(long)]
    server: Option<String>,
    /// Its monitor port HOST:PORT (default: the agent port + 1 on the same host).
    #[arg(long)]
    monitor: Option<String>,
    /// Seconds without a message from the server before giving up.
    #[arg(long, default_value_t = 10.0)]
    timeout: f64,
    /// How the server of our own steps the agents: sequential (each action applied in the cycle
    /// it answers) or parallel (the server's default: one cycle later). A running server
    /// (--server) has its own.
    #[arg(long = "loop", value_name = "LOOP")]
    loop_mode: Option<rcss::server::Loop>,
}

/// `tfswalk rcss play` flags.
#[derive(Args)]
pub struct PlayArgs {
    /// The league robot: t1 or k1 (or a robot file whose model is rcsssmj:T1 / rcsssmj:K1).
    #[arg(long, default_value = "t1")]
    robot: String,
    /// A gait file or preset (e.g. learned:t1).
    #[arg(long)]
    gait: String,
    /// Walking time after the 1.5 s settling (s).
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Seed of the pose jitter and actuator noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print one JSON object (the trial's result).
    #[arg(long)]
    json: bool,
    /// Also record the walk as a 3D replay page (as `tfswalk replay` writes), rebuilt from the
    /// server's perceptions every cycle: the torso's pose and the joint angles, the rest of the
    /// body by forward kinematics.
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    #[command(flatten)]
    server: ServerArgs,
}

/// `tfswalk rcss evaluate` flags.
#[derive(Args)]
pub struct RcssEvaluateArgs {
    /// The league robot: t1 or k1 (or a robot file whose model is rcsssmj:T1 / rcsssmj:K1).
    #[arg(long, default_value = "t1")]
    robot: String,
    /// A gait file or preset (e.g. learned:t1).
    #[arg(long)]
    gait: String,
    /// Independent trials.
    #[arg(long, default_value_t = 20)]
    trials: usize,
    /// Seed of the noise streams (the same draws as `tfswalk evaluate` with this seed, except
    /// pushes, which the server cannot apply).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print one JSON object with the keys of `tfswalk evaluate --json`.
    #[arg(long)]
    json: bool,
    /// Also write trials.csv and one trajectory CSV per trial into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    server: ServerArgs,
}

/// Runs `tfswalk rcss …`.
pub fn run(c: RcssCmd) -> Result<()> {
    match c {
        RcssCmd::Serve(a) => serve(a),
        RcssCmd::Course(a) => course(a),
        RcssCmd::Agent(a) => agent(a),
        RcssCmd::Play(a) => {
            study::limits::seconds("--seconds", a.seconds, false)?;
            let cfg = ExperimentConfig {
                walk_s: a.seconds,
                ..league_protocol()
            };
            let r = match &a.replay {
                None => trials(&a.robot, &a.gait, 1, a.seed, &cfg, &a.server)?.0[0].0,
                Some(path) => play_filmed(&a, &cfg, path)?,
            };
            let robot = &a.robot;
            if a.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "{} on {robot} in rcssservermj: x {:.3} m, y {:.3} m, walked {:.2} s{}, fitness {:.3}",
                    a.gait,
                    r.x,
                    r.y,
                    r.time,
                    if r.fell {
                        ", FELL"
                    } else if r.unstable {
                        ", fell while settling"
                    } else {
                        ""
                    },
                    r.fitness
                );
            }
            Ok(())
        }
        RcssCmd::Evaluate(a) => {
            let (results, robot) = trials(
                &a.robot,
                &a.gait,
                a.trials,
                a.seed,
                &league_protocol(),
                &a.server,
            )?;
            if let Some(dir) = &a.out {
                let title = format!(
                    "Torso X–Y paths in rcssservermj: {} on {robot}, {} trials",
                    a.gait, a.trials
                );
                write_outputs(dir, &results, &[], &title)?;
            }
            let runs: Vec<RunResult> = results.iter().map(|r| r.0).collect();
            print_stats(
                &TrialStats::of(&runs),
                a.json,
                &format!("{} on {robot} in rcssservermj", a.gait),
                a.seed,
            )
        }
    }
}

/// `tfswalk rcss course`: the course's trials in the server.
fn course(a: RcssCourseArgs) -> Result<()> {
    study::limits::trials("--trials", a.trials)?;
    let (at, timeout) = server_at(&a.server)?;
    let plan = study::course::plan(&a.robot, &a.walk, &a.course)?;
    let results = rcss::evaluate::league_course(
        &plan.robot,
        &plan.omni.omni_walk(),
        &plan.steps,
        a.trials,
        a.seed,
        &league_protocol(),
        &at,
        timeout,
    )?;
    let run = study::course::CourseRun::new(plan.robot.name(), plan.steps, results);
    super::course::print_course(
        &a.walk,
        &a.course,
        &run,
        a.json,
        a.plot.as_deref(),
        " in rcssservermj",
    )
}

/// Parses `x,y,heading` (m, m, rad) after `--start`.
fn parse_start(s: &str) -> Result<[f64; 3]> {
    study::protocol::parse_triple(s)
        .filter(|v| v.iter().all(|x| x.is_finite()))
        .with_context(|| format!("--start {s}: expected x,y,heading (m, m, rad), e.g. -5,0,0"))
}

/// `tfswalk rcss agent`: a player walking as standard input tells it.
fn agent(a: AgentArgs) -> Result<()> {
    use rcss::agent::{Agent, Order};
    use std::io::{BufRead, Write};
    anyhow::ensure!(
        (1..=11).contains(&a.unum),
        "--unum {}: must be a player number in 1..=11",
        a.unum
    );
    let start = match &a.start {
        Some(s) => parse_start(s)?,
        None => [-10.0, 2.0 * a.unum as f64 - 12.0, 0.0],
    };
    let robot = load_robot(&a.robot)?;
    let omni = study::course::load_omni(&a.walk)?;
    let (at, timeout) = server_at(&a.server)?;
    let (agent_addr, monitor_addr, own) = at.open()?;
    if own.is_some() {
        eprintln!("started rcssservermj: agent {agent_addr} monitor {monitor_addr}");
    }
    let setup = rcss::TrialSetup {
        team: a.team.clone(),
        unum: a.unum,
        timeout,
        ..Default::default()
    };
    let mut player = Agent::join(
        &robot,
        &omni.omni_walk(),
        &agent_addr,
        &monitor_addr,
        setup,
        start,
    )?;
    // Standard input on its own thread: the cycle never waits for it.
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut out = std::io::stdout().lock();
    let mut ended = false;
    // The end of input (or of the reader of our output): stop, stand, then leave.
    let end = |player: &mut Agent, ended: &mut bool| {
        if !*ended {
            *ended = true;
            player
                .order(Order::Command(gait::omni::Command::STOP))
                .expect("the zero command is in every range");
        }
    };
    loop {
        loop {
            match rx.try_recv() {
                Ok(line) if line.trim().is_empty() => {}
                Ok(line) => {
                    if let Err(e) = Order::from_json(&line).and_then(|o| player.order(o)) {
                        eprintln!("{}", serde_json::json!({ "error": e, "line": line }));
                    }
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => break,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    end(&mut player, &mut ended);
                    break;
                }
            }
        }
        let state = player.cycle()?;
        // A reader that went away ends the input as its end does.
        if writeln!(out, "{}", state.to_json())
            .and_then(|()| out.flush())
            .is_err()
        {
            end(&mut player, &mut ended);
        }
        if ended && (player.standing() || state.fallen) {
            break;
        }
    }
    player.close();
    if let Some(mut s) = own {
        s.stop();
    }
    Ok(())
}

fn serve(a: ServeArgs) -> Result<()> {
    let mut server = Server::start_in(a.loop_mode, Duration::from_secs(60))?;
    println!(
        "rcssservermj listening: agent {} monitor {} (pid {})",
        server.agent_addr(),
        server.monitor_addr(),
        server.pid().unwrap_or(0)
    );
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst));
    let start = Instant::now();
    while !stop.load(std::sync::atomic::Ordering::SeqCst) {
        if a.seconds
            .is_some_and(|s| start.elapsed().as_secs_f64() >= s)
        {
            break;
        }
        if !server.is_alive() {
            anyhow::bail!(
                "the server stopped answering on its ports: {}",
                server.log_tail(5)
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    server.stop();
    println!("server stopped");
    Ok(())
}

/// Plays `a`'s walk once in the server, filmed from its perceptions into the replay page `path`.
fn play_filmed(a: &PlayArgs, cfg: &ExperimentConfig, path: &std::path::Path) -> Result<RunResult> {
    let robot = Arc::new(load_robot(&a.robot)?);
    let gait = load_gait(&a.gait)?.gait();
    let (at, timeout) = server_at(&a.server)?;
    let scene = Scene::of(&robot.model, robot.torso);
    // Every server cycle (20 ms): 50 frames a second.
    let (r, traj, film) = league_film(&robot, &gait, a.seed, 0, cfg, &at, timeout, (&scene, 1))?;
    let label = format!("{} (rcssservermj)", a.gait);
    let replay = assemble(
        robot,
        &scene,
        cfg.settle_s,
        CYCLE,
        vec![(label, r, traj, film)],
        None,
    )?;
    write_replay(path, &replay)?;
    eprintln!("replay written to {}", path.display());
    Ok(r)
}

/// Where `--server` (and `--monitor`) say the server is, and the wait limit of `--timeout`.
fn server_at(server: &ServerArgs) -> Result<(ServerAt, Duration)> {
    anyhow::ensure!(
        server.timeout.is_finite() && server.timeout > 0.0,
        "--timeout must be positive"
    );
    let at = match &server.server {
        None => ServerAt::Own(server.loop_mode.unwrap_or_default()),
        Some(addr) if server.loop_mode.is_some() => anyhow::bail!(
            "--loop with --server {addr}: a running server steps agents in its own loop (it was \
             started with or without --sequential)"
        ),
        Some(addr) => {
            let monitor = match &server.monitor {
                Some(m) => m.clone(),
                None => {
                    let (host, port) = addr
                        .rsplit_once(':')
                        .and_then(|(h, p)| Some((h, p.parse::<u16>().ok()?)))
                        .with_context(|| format!("--server {addr}: expected HOST:PORT"))?;
                    format!("{host}:{}", port + 1)
                }
            };
            ServerAt::Addresses {
                agent: addr.clone(),
                monitor,
            }
        }
    };
    Ok((at, Duration::from_secs_f64(server.timeout)))
}

/// Runs `n` trials of a gait on a league robot, in the server `--server` names or one of our own
/// ([`rcss::evaluate::league_trials`]).
pub fn trials(
    robot: &str,
    gait: &str,
    n: usize,
    seed: u64,
    cfg: &ExperimentConfig,
    server: &ServerArgs,
) -> Result<(Vec<(RunResult, Trajectory)>, String)> {
    study::limits::trials("--trials", n)?;
    let (at, timeout) = server_at(server)?;
    let robot = load_robot(robot)?;
    let gait = load_gait(gait)?.gait();
    let results = league_trials(&robot, &gait, n, seed, cfg, &at, timeout)?;
    Ok((results, robot.name().to_string()))
}
