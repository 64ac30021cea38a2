//! Against the real league server (rcssservermj from the project's venv): start it, connect, hold
//! a stance, walk, stop it. And the client's behaviour with broken servers (fake ones here).
use rcss::{AgentClient, RcssError, Server, Session, TrialSetup};
use sim::experiment::{ExperimentConfig, Trajectory};
use sim::robot::Robot;
use std::io::Write;
use std::net::TcpListener;
use std::time::{Duration, Instant};

/// The tests that start a real server take turns: several league servers starting at once on a
/// two-core machine made one refuse its agent ("unknown model, duplicate number or full team")
/// now and then.
fn one_server_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static TURN: std::sync::Mutex<()> = std::sync::Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

/// The league robot and server are installed by scripts/setup-rcss.sh; without them this test
/// fails loudly instead of passing silently.
fn t1() -> Robot {
    Robot::load("t1").unwrap_or_else(|e| {
        panic!("LEAGUE SERVER VENV MISSING — run scripts/setup-rcss.sh (./dev test does): {e}")
    })
}

/// A T1 session on `server` with the default trial setup.
fn open_t1<'r>(robot: &'r Robot, server: &Server) -> Session<'r> {
    Session::open(
        robot,
        &server.agent_addr(),
        &server.monitor_addr(),
        TrialSetup::default(),
    )
    .expect("connect and init T1")
}

#[test]
fn real_server_holds_a_stance_then_walks_forward_without_falling() {
    let _turn = one_server_at_a_time();
    let robot = t1();
    let mut server = Server::start(Duration::from_secs(60)).unwrap_or_else(|e| {
        panic!("LEAGUE SERVER COULD NOT START — run scripts/setup-rcss.sh: {e}")
    });
    assert!(server.is_alive());
    let mut session = open_t1(&robot, &server);
    // 2 s holding the initial posture (settling), then 4 s of walking.
    let cfg = ExperimentConfig {
        settle_s: 2.0,
        walk_s: 4.0,
        ..ExperimentConfig::default()
    };
    let gait = gait::preset("learned:t1")
        .expect("the learned:t1 preset")
        .gait();
    let mut rng = sim::noise::stream(1, 0, 0);
    let mut log = Trajectory::default();
    let r = session
        .run_trial(&gait, &cfg, &mut rng, Some(&mut log))
        .expect("a trial in the server");
    assert!(!r.unstable, "held the stance: {r:?}");
    assert!(!r.fell, "stayed up while walking: {r:?}");
    assert!(r.x > 0.03, "moved forward: {r:?}");
    let min_z = log.torso.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    assert!(
        min_z > robot.spec.fall.min_height,
        "torso stayed up: {min_z}"
    );
    // Joint states came back by sensor name for every gait joint.
    assert!(log.joints.iter().flatten().all(|q| q.is_finite()));
    session.close();
    assert!(server.is_alive(), "our disconnect did not crash the server");
    server.stop();
    assert!(!server.is_alive());
}

/// rcsssmj 0.2.1 shuts down when a K1 touches the ball (none of the K1's geoms has a name; the
/// T1's collision geoms do). A first, standing trial puts the ball in the robot's lane; the walking
/// trial after it parks the ball off the lane first, so the walk leaves the server up (with the
/// ball left in the lane, this walk crashes the server). Both placements go through the session's
/// one monitor and take effect in different cycles, so nothing here depends on the order in which
/// the server serves several monitors.
#[test]
fn a_trial_parks_a_ball_lying_in_its_lane() {
    let _turn = one_server_at_a_time();
    let robot = Robot::load("k1").expect("the K1 from the league package");
    let mut server = Server::start(Duration::from_secs(60)).expect("server");
    let setup = TrialSetup::default();
    let lane = [setup.start[0] + 0.6, setup.start[1], 0.11];
    let parked = setup.ball;
    let mut session = Session::open(&robot, &server.agent_addr(), &server.monitor_addr(), setup)
        .expect("connect and init K1");
    let gait = gait::preset("learned:k1").unwrap().gait();
    let mut rng = sim::noise::stream(1, 0, 0);
    let stand = ExperimentConfig {
        settle_s: 0.5,
        walk_s: 0.0,
        ..ExperimentConfig::default()
    };
    session.set_ball(lane);
    let r = session
        .run_trial(&gait, &stand, &mut rng, None)
        .unwrap_or_else(|e| panic!("{e}; server: {}", server.crash_report()));
    assert!(!r.fell && !r.unstable, "stood with the ball ahead: {r:?}");
    session.set_ball(parked);
    let walk = ExperimentConfig {
        walk_s: 4.0,
        ..ExperimentConfig::default()
    };
    let r = session
        .run_trial(&gait, &walk, &mut rng, None)
        .unwrap_or_else(|e| panic!("{e}; server: {}", server.crash_report()));
    assert!(r.x > 1.0, "walked past where the ball was: {r:?}");
    assert!(server.is_alive(), "{}", server.crash_report());
    session.close();
    server.stop();
}

/// A walk with heading hold steers from the server's torso orientation (`quat` perception):
/// the trial runs, the walk goes forward and stays up.
#[test]
fn a_heading_hold_walk_steers_from_the_servers_orientation() {
    let _turn = one_server_at_a_time();
    let robot = t1();
    let mut server = Server::start(Duration::from_secs(60)).expect("server");
    let mut session = open_t1(&robot, &server);
    let mut gait = gait::preset("learned:t1").unwrap().gait();
    gait.heading = Some(gait::HeadingHold { gain: 1.0 });
    let cfg = ExperimentConfig {
        walk_s: 4.0,
        ..ExperimentConfig::default()
    };
    let mut rng = sim::noise::stream(1, 0, 0);
    let r = session
        .run_trial(&gait, &cfg, &mut rng, None)
        .unwrap_or_else(|e| panic!("{e}; server: {}", server.crash_report()));
    assert!(!r.fell && r.x > 1.0, "walked with heading hold: {r:?}");
    session.close();
    server.stop();
}

/// Step timing in the league: the T1 has no foot sensors, so the session takes the soles'
/// heights from the forward kinematics of the perceived joint angles and torso pose; from those
/// each foot is heard landing once a period, as in process, and a walk with step timing on plays
/// in the server and stays up.
#[test]
fn step_timing_hears_touchdowns_from_the_perceived_kinematics() {
    let _turn = one_server_at_a_time();
    let robot = t1();
    let mut server = Server::start(Duration::from_secs(60)).expect("server");
    let mut session = open_t1(&robot, &server);
    let mut gait = gait::preset("learned:t1").unwrap().gait();
    let timing = gait::StepTiming {
        gain: 0.5,
        ..Default::default()
    };
    gait.timing = Some(timing);
    let cfg = ExperimentConfig {
        walk_s: 4.0,
        noise: sim::NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let mut rng = sim::noise::stream(1, 0, 0);
    let mut plant = sim::episode::Recorded::new(&mut session);
    let r = sim::episode::run_episode(&mut plant, &robot, &gait, &cfg, &mut rng, None)
        .unwrap_or_else(|e| panic!("{e}; server: {}", server.crash_report()));
    assert!(!r.fell && r.x > 1.0, "walked with step timing: {r:?}");
    let settle = (cfg.settle_s / 0.02).round() as usize;
    let heard = sim::episode::touchdowns(&gait, timing, &plant.sensed, settle, 0.02);
    let expected = 2.0 * cfg.walk_s / gait.period();
    assert!(
        (heard.len() as f64 - expected).abs() <= 3.0,
        "{} touchdowns in {} s, {expected:.1} steps",
        heard.len(),
        cfg.walk_s
    );
    drop(plant);
    session.close();
    server.stop();
}

#[test]
fn unreachable_server_is_a_clear_error() {
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let e = AgentClient::connect(&format!("127.0.0.1:{port}"), Duration::from_secs(1))
        .err()
        .unwrap();
    assert!(matches!(e, RcssError::Connect { .. }), "{e}");
    assert!(e.to_string().contains("cannot connect"));
}

/// A fake server that accepts one client and then does `behave` with the socket.
fn fake(behave: fn(std::net::TcpStream)) -> String {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        if let Ok((s, _)) = l.accept() {
            behave(s);
        }
    });
    addr
}

#[test]
fn a_server_that_closes_stalls_or_sends_garbage_gives_an_error_not_a_hang() {
    let closes = fake(drop);
    let mut c = AgentClient::connect(&closes, Duration::from_secs(2)).unwrap();
    let e = c.init("T1", "A", 1).err().unwrap();
    assert!(e.to_string().contains("closed the connection"), "{e}");

    let stalls = fake(|s| {
        std::thread::sleep(Duration::from_secs(3));
        drop(s)
    });
    let mut c = AgentClient::connect(&stalls, Duration::from_millis(300)).unwrap();
    let t = Instant::now();
    let e = c.init("T1", "A", 1).err().unwrap();
    assert!(matches!(e, RcssError::Timeout), "{e}");
    assert!(t.elapsed() < Duration::from_secs(2));

    let garbage = fake(|mut s| {
        let _ = s.write_all(&[0xff, 0xff, 0xff, 0xff, b'x']);
        std::thread::sleep(Duration::from_millis(500));
    });
    let mut c = AgentClient::connect(&garbage, Duration::from_secs(2)).unwrap();
    let e = c.recv().err().unwrap();
    assert!(matches!(e, RcssError::Frame(_)), "{e}");

    let unbalanced = fake(|mut s| {
        let msg = b"(time (now 1.0)(GS";
        let _ = s.write_all(&(msg.len() as u32).to_be_bytes());
        let _ = s.write_all(msg);
        std::thread::sleep(Duration::from_millis(500));
    });
    let mut c = AgentClient::connect(&unbalanced, Duration::from_secs(2)).unwrap();
    assert!(matches!(c.recv(), Err(RcssError::Frame(_))));
}

#[test]
fn effectors_are_validated_against_the_robot_before_connecting() {
    let robot = t1();
    let ok: Vec<String> = robot.actuated.iter().map(|a| a.effector.clone()).collect();
    assert!(ok.contains(&"lle1".to_string()) && ok.contains(&"te1".to_string()));
    rcss::trial::validate_effectors(&robot, &ok).unwrap();
    let e = rcss::trial::validate_effectors(&robot, &["lle9".into()]).unwrap_err();
    assert!(
        e.to_string().contains("lle9") && e.to_string().contains("lle1"),
        "{e}"
    );
    // The K1 has no waist: sending te1 to it would shut the server down.
    let k1 = Robot::load("k1").unwrap();
    assert!(rcss::trial::validate_effectors(&k1, &["te1".into()]).is_err());
}

#[test]
fn a_server_killed_mid_trial_is_a_clear_error_within_the_timeout_and_no_result() {
    let _turn = one_server_at_a_time();
    let robot = t1();
    let mut server = Server::start(Duration::from_secs(60)).expect("server");
    let (agent, monitor) = (server.agent_addr(), server.monitor_addr());
    let pid = server.pid().expect("a pid").to_string();
    // Kill it (SIGKILL: no goodbye) half a second into the trials.
    let killer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(1500));
        let _ = std::process::Command::new("kill")
            .args(["-9", &pid])
            .status();
    });
    let walk = gait::preset("learned:t1").unwrap().gait();
    let at = rcss::evaluate::ServerAt::Addresses { agent, monitor };
    let t = Instant::now();
    let r = rcss::evaluate::league_trials(
        &robot,
        &walk,
        3,
        1,
        &rcss::evaluate::league_protocol(),
        &at,
        Duration::from_secs(5),
    );
    killer.join().unwrap();
    let e = r.expect_err("no trials reported from a killed server");
    let msg = e.to_string();
    assert!(msg.starts_with("trial 0:"), "{msg}");
    assert!(
        msg.contains("closed the connection") || msg.contains("timed out") || msg.contains("reset"),
        "{msg}"
    );
    // After the kill, within the wait limit of the cycle that was cut off, not the trials' 65 s.
    assert!(
        t.elapsed() >= Duration::from_millis(1400),
        "failed before the kill: {msg}"
    );
    assert!(t.elapsed() < Duration::from_secs(15), "{:?}", t.elapsed());
    // The killed server is gone (SIGKILL is delivered asynchronously: give it a moment).
    let gone = Instant::now();
    while server.is_alive() && gone.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(!server.is_alive());
    server.stop();
}

/// The cycles between a joint command and the first perception that shows the joint moving: 1 in
/// the sequential loop (the action is applied in the cycle it answers), 2 in the server's default
/// parallel loop — exactly one cycle more, the latency `command_delay = 1` gives in process.
#[test]
fn the_parallel_loop_adds_exactly_one_cycle_of_latency() {
    let _turn = one_server_at_a_time();
    let robot = t1();
    // The left shoulder pitch: it swings freely (no contact) in any posture.
    let a = &robot.actuated[robot.gait_map[gait::GaitJoint::LeftShoulderPitch.index()]
        .unwrap()
        .index];
    let sensor = robot
        .joint_sensor(&a.joint)
        .expect("the league robots report every joint")
        .to_string();
    let mut lags = Vec::new();
    for mode in [rcss::server::Loop::Sequential, rcss::server::Loop::Parallel] {
        let mut server = Server::start_in(mode, Duration::from_secs(60)).expect("server");
        let mut c = AgentClient::connect(&server.agent_addr(), Duration::from_secs(10)).unwrap();
        let mut p = c.init("T1", "lag", 9).unwrap();
        let angle = |p: &rcss::Perception| p.joints.get(&sensor).map(|j| j.0);
        // Every joint held at rest with its gains (a limp robot collapses onto its arms), the
        // stepped one at `deg`.
        let command = |deg: f64| {
            robot
                .actuated
                .iter()
                .map(|j| {
                    let [kp, kd] = robot.spec.servo.pd_gains(&j.joint).unwrap_or([40.0, 1.0]);
                    let q = if j.effector == a.effector {
                        deg
                    } else {
                        j.rest.to_degrees()
                    };
                    format!("({} {q} 0 {kp} {kd} 0)", j.effector)
                })
                .collect::<String>()
        };
        // Hold the joint at rest for 25 cycles, then step it by 30° and count the cycles until
        // the perceived angle moves.
        let rest = a.rest.to_degrees();
        for _ in 0..25 {
            c.send(&command(rest)).unwrap();
            p = c.recv().unwrap();
        }
        let held = angle(&p).unwrap_or_else(|| panic!("no {sensor} in the perception"));
        let mut lag = None;
        for k in 1..=6 {
            c.send(&command(rest + 30.0)).unwrap();
            p = c.recv().unwrap();
            if (angle(&p).unwrap() - held).abs() > 1.0 {
                lag = Some(k);
                break;
            }
        }
        c.close();
        server.stop();
        lags.push(lag.unwrap_or_else(|| panic!("{} did not move within 6 cycles", a.effector)));
    }
    assert_eq!(
        lags,
        [1, 2],
        "cycles until the joint moved: sequential, parallel"
    );
}

#[test]
fn a_scheduled_push_is_refused_before_connecting() {
    let robot = t1();
    let cfg = ExperimentConfig {
        push: Some(sim::experiment::ScheduledPush {
            at: 1.0,
            impulse: 5.0,
            direction_deg: 0.0,
            duration: 0.1,
        }),
        ..rcss::evaluate::league_protocol()
    };
    let walk = gait::preset("learned:t1").unwrap().gait();
    // Nothing listens there: the refusal comes first.
    let at = rcss::evaluate::ServerAt::Addresses {
        agent: "127.0.0.1:9".into(),
        monitor: "127.0.0.1:10".into(),
    };
    let e = rcss::evaluate::league_trials(&robot, &walk, 1, 1, &cfg, &at, Duration::from_secs(1))
        .expect_err("refused");
    assert!(e.to_string().contains("cannot push a robot"), "{e}");
}
