//! `tfswalk rcss agent` against the real league server: two players of one team, each driven by a
//! script on its standard input (walk and turn, stop, end of input), obey it; a bad line is
//! reported and ignored.
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

/// One agent's script: at each time (s, the agent's own clock) the line to send; `None` closes
/// its standard input. Returns every state line it printed and its stderr.
fn drive(
    server: &rcss::Server,
    unum: u32,
    script: Vec<(f64, Option<String>)>,
) -> (Vec<serde_json::Value>, String) {
    let walk = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/t1-omni.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args([
            "rcss", "agent", "--robot", "t1", "--walk", walk, "--team", "tfstest",
        ])
        .args([
            "--unum",
            &unum.to_string(),
            "--server",
            &server.agent_addr(),
        ])
        .args(["--monitor", &server.monitor_addr()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take();
    let out = BufReader::new(child.stdout.take().unwrap());
    let mut script = script.into_iter().peekable();
    let mut states = Vec::new();
    for line in out.lines() {
        let s: serde_json::Value = serde_json::from_str(&line.unwrap()).expect("a JSON line");
        let t = s["t"].as_f64().unwrap();
        states.push(s);
        while let Some((at, _)) = script.peek()
            && t >= *at
        {
            match script.next().unwrap().1 {
                Some(l) => writeln!(stdin.as_mut().unwrap(), "{l}").unwrap(),
                None => stdin = None,
            }
        }
    }
    let o = child.wait_with_output().unwrap();
    assert!(
        o.status.success(),
        "agent {unum}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (states, String::from_utf8_lossy(&o.stderr).into_owned())
}

fn at(states: &[serde_json::Value], t: f64) -> &serde_json::Value {
    states
        .iter()
        .min_by(|a, b| {
            let d = |s: &serde_json::Value| (s["t"].as_f64().unwrap() - t).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap()
}

#[test]
fn two_agents_turn_when_told_stop_when_told_and_leave_at_the_end_of_input() {
    let mut server = rcss::Server::start(Duration::from_secs(60)).unwrap_or_else(|e| {
        panic!("LEAGUE SERVER COULD NOT START — run scripts/setup-rcss.sh: {e}")
    });
    let script = |wz: f64| {
        vec![
            (0.5, Some(r#"{"vx": 9}"#.to_string())),
            (2.0, Some(format!(r#"{{"vx": 0.45, "wz": {wz}}}"#))),
            (7.0, Some(r#"{"vx": 0, "vy": 0, "wz": 0}"#.to_string())),
            (10.0, None),
        ]
    };
    // learned:t1-open drifts left by about 0.03 rad/s walking straight (omni learn's forward
    // measurement), so the right turn is asked a little harder than the left.
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| drive(&server, 2, script(0.05)));
        let b = s.spawn(|| drive(&server, 3, script(-0.06)));
        (a.join().unwrap(), b.join().unwrap())
    });
    for (name, (states, stderr), sign) in [("left", &a, 1.0), ("right", &b, -1.0)] {
        let keys = ["t", "x", "y", "heading", "fallen", "command", "mode"];
        assert!(
            keys.iter().all(|k| states[0].get(k).is_some()),
            "{}",
            states[0]
        );
        assert!(stderr.contains("vx = 9: must be in"), "{stderr}");
        assert!(states.iter().all(|s| s["fallen"] == false), "{name}: fell");
        // Walked forward and turned its way while told to.
        let (s2, s7) = (at(states, 2.0), at(states, 7.0));
        let turned = s7["heading"].as_f64().unwrap() - s2["heading"].as_f64().unwrap();
        assert!(sign * turned > 0.1, "{name}: turned {turned} rad");
        let dx = s7["x"].as_f64().unwrap() - s2["x"].as_f64().unwrap();
        assert!(dx > 0.2, "{name}: walked {dx} m");
        // Stopped when told: standing still by t = 9, and it left after the end of input.
        let (s9, last) = (at(states, 9.0), states.last().unwrap());
        let moved = (last["x"].as_f64().unwrap() - s9["x"].as_f64().unwrap())
            .hypot(last["y"].as_f64().unwrap() - s9["y"].as_f64().unwrap());
        assert!(moved < 0.05, "{name}: moved {moved} m while stopped");
        assert_eq!(last["command"], serde_json::json!([0.0, 0.0, 0.0]));
        let end = last["t"].as_f64().unwrap();
        assert!((10.0..12.0).contains(&end), "{name}: left at {end} s");
    }
    assert!(
        server.is_alive(),
        "the agents' disconnects left the server up"
    );
    server.stop();
}

#[test]
fn a_course_plays_inside_the_server_walking_stopping_and_walking_again() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let o = Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args(["rcss", "course", "--robot", "t1", "--json"])
        .args(["--walk", &format!("{data}/t1-omni.json")])
        .args(["--course", &format!("{data}/go-stop.toml")])
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["summary"];
    assert_eq!(s["completed"], 1, "{s}");
    assert_eq!(s["falls"], 0, "{s}");
    let achieved = |i: usize| s["steps"][i]["achieved"][0].as_f64().unwrap();
    assert!(achieved(0) > 0.15, "walked: {s}");
    assert!(achieved(1).abs() < 0.05, "stood: {s}");
    assert!(achieved(2) > 0.1, "walked again: {s}");
}
