//! `tfswalk replay`: what a replay page holds (frames, bodies, the evaluator's own trial), lanes,
//! falls, bad input, and a real browser drawing it (headless Chromium from Debian's packages,
//! installed by scripts/setup-browser.sh).

mod common;
use common::{ok, tfswalk};
use report::replay::{ReplayDoc, read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tfswalk-replay-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn doc(path: &Path) -> ReplayDoc {
    read(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn csv_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

#[test]
fn a_replay_holds_every_frame_and_ends_where_the_evaluator_does() {
    let dir = tmp("frames");
    let protocol = dir.join("short.toml");
    std::fs::write(&protocol, "walk_s = 3.0\n").unwrap();
    let (p, html) = (protocol.to_str().unwrap(), dir.join("w.html"));
    let h = html.to_str().unwrap();
    let out = ok(&[
        "replay",
        "learned:robonova-open",
        "--protocol",
        p,
        "--seed",
        "4",
        "--trial",
        "2",
        "--out",
        h,
        "--json",
    ]);
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    let d = doc(&html);
    assert_eq!(summary["bytes"], std::fs::metadata(&html).unwrap().len());
    // The Robonova-I's control period is 10 ms: 30 fps asked, every 3rd period filmed (33.3 fps);
    // frames at 0, 0.03, ..., 4.5 s (placing, 1.5 s settling, 3 s walking): 151 frames.
    assert!((d.fps - 100.0 / 3.0).abs() < 1e-9, "{}", d.fps);
    let lane = &d.lanes[0];
    let times = &lane.times.0;
    assert_eq!(times.len(), 151);
    assert_eq!(summary["lanes"][0]["frames"], 151);
    assert_eq!(times[0], 0.0);
    assert!((times[150] - 4.5).abs() < 1e-5);
    assert!(times.windows(2).all(|w| (w[1] - w[0] - 0.03).abs() < 1e-5));
    assert_eq!(d.bodies[d.torso], "torso");
    assert_eq!(lane.poses.0.len(), 151 * d.bodies.len() * 7);
    assert!(d.bodies.len() >= 15, "{:?}", d.bodies);
    assert!(d.geoms.len() >= d.bodies.len() && d.geoms.iter().all(|g| g.body < d.bodies.len()));
    // The same trial as `evaluate --seed 4`'s trial 2: same outcome, same final torso pose.
    let ev = dir.join("ev");
    ok(&[
        "evaluate",
        "--gait",
        "learned:robonova-open",
        "--protocol",
        p,
        "--seed",
        "4",
        "--trials",
        "3",
        "--out",
        ev.to_str().unwrap(),
    ]);
    let trials = csv_rows(&ev.join("trials.csv"));
    assert!((lane.outcome.x - trials[2][1]).abs() < 2e-6);
    assert!((lane.outcome.fitness - trials[2][9]).abs() < 2e-6);
    let path = csv_rows(&ev.join("trajectories/trial_002.csv"));
    let last = path.last().unwrap();
    let end = lane.pose(d.bodies.len(), 150, d.torso);
    for k in 0..7 {
        assert!(
            (f64::from(end[k]) - last[1 + k]).abs() < 1e-5,
            "pose[{k}]: {} vs {}",
            end[k],
            last[1 + k]
        );
    }
    // The lane's start is where walking began: the evaluator's x is measured from it.
    assert!((f64::from(end[0]) - lane.start[0] - lane.outcome.x).abs() < 1e-5);
}

#[test]
fn walks_side_by_side_and_a_fall_is_shown_up_to_the_fall() {
    let dir = tmp("lanes");
    let html = dir.join("nao.html");
    // The Table 10 CM set with eq. 2 as printed (the paper presets play the smooth knee).
    let printed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/simspark/gaits/nao-cm-paper-abpos.json");
    let out = ok(&[
        "replay",
        "learned:nao",
        "--robot",
        "nao",
        "--gait",
        printed.to_str().unwrap(),
        "--seconds",
        "4",
        "--out",
        html.to_str().unwrap(),
    ]);
    assert!(
        out.contains("learned:nao") && out.contains("nao-cm-paper-abpos.json"),
        "{out}"
    );
    let d = doc(&html);
    assert_eq!(d.lanes.len(), 2);
    assert_eq!(d.lanes[0].label, "learned:nao");
    assert!(d.lanes[1].offset[1] - d.lanes[0].offset[1] >= 0.6);
    for lane in &d.lanes {
        let frames = lane.times.0.len();
        let end = f64::from(lane.times.0[frames - 1]);
        if lane.outcome.fell {
            // The film stops where the fall rule fired.
            assert!(
                (end - (lane.walk_start + lane.outcome.time)).abs() < 0.021,
                "{end}"
            );
            assert!(out.contains("fell after"), "{out}");
        } else {
            assert!((end - 5.5).abs() < 1e-4, "{end}");
        }
    }
    assert!(
        d.lanes.iter().any(|l| l.outcome.fell),
        "the paper's Nao CM walk with eq. 2 as printed falls on our Nao, as in SimSpark"
    );
}

#[test]
fn bad_replays_get_clear_errors() {
    let dir = tmp("bad");
    let out = dir.join("w.html");
    let o = out.to_str().unwrap();
    let fails = |args: &[&str], needle: &str| {
        let r = tfswalk(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
    };
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--robot",
            "wall-e",
            "--out",
            o,
        ],
        "unknown robot 'wall-e'",
    );
    fails(&["replay", "--out", o], "no walk given");
    fails(
        &["replay", "no-such-walk", "--out", o],
        "neither a file nor a preset",
    );
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--fps",
            "1000",
            "--out",
            o,
        ],
        "--fps = 1000.0",
    );
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--seconds",
            "nan",
            "--out",
            o,
        ],
        "--seconds = NaN",
    );
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--out",
            "/no/such/dir/w.html",
        ],
        "/no/such/dir/w.html",
    );
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--out",
            dir.to_str().unwrap(),
        ],
        "is a directory",
    );
    assert!(!out.exists());
    // A walk that cannot hold its posture while settling: an error, and the page shows it.
    let strict = dir.join("strict.toml");
    std::fs::write(&strict, "posture_drift = 0.0\n").unwrap();
    fails(
        &[
            "replay",
            "learned:robonova-open",
            "--protocol",
            strict.to_str().unwrap(),
            "--out",
            o,
        ],
        "did not hold the initial posture while settling",
    );
    assert!(doc(&out).lanes[0].outcome.unstable);
}

/// Headless Chromium: `TFSWALK_CHROMIUM`, else `chromium` or `chromium-browser` on PATH.
fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("TFSWALK_CHROMIUM") {
        return p.into();
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            if dir.join(name).is_file() {
                return dir.join(name);
            }
        }
    }
    panic!(
        "no headless Chromium: run scripts/setup-browser.sh (Debian's chromium) or set TFSWALK_CHROMIUM"
    );
}

/// Runs Chromium headless on `url` with `extra` flags (a screenshot or a DOM dump), killed after
/// two minutes; returns its standard output (through a file: a DOM dump is larger than a pipe).
fn browse(profile: &Path, url: &str, extra: &[&str]) -> String {
    let stdout = profile.with_extension("stdout");
    let mut child = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--window-size=800,600",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdout(std::fs::File::create(&stdout).unwrap())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("chromium did not finish within 2 minutes on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    String::from_utf8_lossy(&std::fs::read(&stdout).unwrap()).into_owned()
}

fn screenshot(profile: &Path, url: &str, png: &Path) -> (usize, usize, Vec<u8>) {
    browse(profile, url, &[&format!("--screenshot={}", png.display())]);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgb = buf[..info.buffer_size()]
        .chunks(channels)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width as usize, info.height as usize, rgb)
}

/// The share of pixels in the square of half-side `r` around (`x`, `y`) that differ between `a`
/// and `b` (by more than a little, in any channel).
fn differing(a: &[u8], b: &[u8], w: usize, h: usize, (x, y): (usize, usize), r: usize) -> f64 {
    let (mut n, mut diff) = (0, 0);
    for py in y.saturating_sub(r)..(y + r).min(h) {
        for px in x.saturating_sub(r)..(x + r).min(w) {
            let k = (py * w + px) * 3;
            n += 1;
            if (0..3).any(|c| a[k + c].abs_diff(b[k + c]) > 12) {
                diff += 1;
            }
        }
    }
    diff as f64 / n.max(1) as f64
}

#[test]
fn a_real_browser_draws_the_robot() {
    let dir = tmp("browser");
    let html = dir.join("walk.html");
    ok(&[
        "replay",
        "learned:robonova-open",
        "--seconds",
        "2",
        "--out",
        html.to_str().unwrap(),
    ]);
    let url = format!("file://{}", html.display());
    let profile = dir.join("profile");
    // Where the player put the torso on screen, from the page itself.
    let dom = browse(&profile, &format!("{url}#t=2"), &["--dump-dom"]);
    let probe = dom
        .split("id=\"probe\"")
        .nth(1)
        .unwrap_or_else(|| panic!("no probe in the page: {}", &dom[..dom.len().min(2000)]));
    let attr = |name: &str| -> f64 {
        let key = format!("data-{name}=\"");
        let at = probe
            .find(&key)
            .unwrap_or_else(|| panic!("no {key} in {}", &probe[..200]))
            + key.len();
        probe[at..].split('"').next().unwrap().parse().unwrap()
    };
    // Normalized device coordinates: the dump's viewport need not be the screenshot's.
    let (nx, ny) = (attr("ndc-x"), attr("ndc-y"));
    assert!(
        nx.abs() < 1.0 && ny.abs() < 1.0,
        "torso off screen at ({nx}, {ny})"
    );
    let (w, h, robot) = screenshot(&profile, &format!("{url}#t=2"), &dir.join("robot.png"));
    let (w2, h2, empty) = screenshot(
        &profile,
        &format!("{url}#t=2&empty"),
        &dir.join("empty.png"),
    );
    assert_eq!((w, h), (800, 600));
    assert_eq!((w2, h2), (w, h));
    let at = (
        ((nx + 1.0) / 2.0 * w as f64) as usize,
        ((1.0 - ny) / 2.0 * h as f64) as usize,
    );
    let near = differing(&robot, &empty, w, h, at, 25);
    assert!(
        near > 0.5,
        "only {near:.2} of the pixels around the torso at {at:?} show the robot"
    );
    // Far from the robot the two scenes are the same.
    let corner = (if at.0 > 400 { 100 } else { 700 }, 300);
    let far = differing(&robot, &empty, w, h, corner, 40);
    assert!(
        far < 0.01,
        "{far:.3} of the pixels far from the robot differ"
    );
    // And the scene is not blank: the floor and its grid are drawn.
    let distinct: std::collections::HashSet<_> = empty.chunks(3).collect();
    assert!(
        distinct.len() > 20,
        "{} colours in the empty scene",
        distinct.len()
    );
}

#[test]
fn a_gif_has_one_frame_per_film_frame_and_the_asked_size() {
    let dir = tmp("gif");
    let gif = dir.join("walk.gif");
    let out = ok(&[
        "replay",
        "learned:robonova-open",
        "--gait",
        "paper:robonova-am-pso",
        "--seconds",
        "0.5",
        "--width",
        "64",
        "--height",
        "48",
        "--out",
        gif.to_str().unwrap(),
        "--json",
    ]);
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["format"], "gif");
    // 2 s at 33.3 fps: frames at 0, 0.03, ..., 1.98 and the last one at 2.0 s.
    assert_eq!(summary["video_frames"], 68);
    let mut d = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    // Two walks side by side.
    assert_eq!((d.width(), d.height()), (128, 48));
    let mut frames = 0;
    let mut total_cs = 0u32;
    while let Some(f) = d.read_next_frame().unwrap() {
        frames += 1;
        total_cs += u32::from(f.delay);
    }
    assert_eq!(frames, 68);
    // The frames' delays add up to the film's duration (68 frames of 3/100 s).
    assert_eq!(total_cs, 204);
    // Bad sizes and an MP4 without ffmpeg are refused with the reason.
    let r = tfswalk(&[
        "replay",
        "learned:robonova-open",
        "--width",
        "15",
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("even numbers in [16, 4096]"));
    let mp4 = dir.join("walk.mp4");
    let r = tfswalk(&[
        "replay",
        "learned:robonova-open",
        "--seconds",
        "0.5",
        "--width",
        "64",
        "--height",
        "48",
        "--out",
        mp4.to_str().unwrap(),
    ]);
    if report::video::ffmpeg().is_some() {
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let bytes = std::fs::read(&mp4).unwrap();
        assert!(bytes.len() > 1000 && &bytes[4..8] == b"ftyp", "an MP4 file");
    } else {
        assert!(!r.status.success());
        assert!(String::from_utf8_lossy(&r.stderr).contains("needs ffmpeg"));
        assert!(!mp4.exists());
    }
}

#[test]
fn a_walk_in_the_league_server_is_recorded_from_its_perceptions() {
    let dir = tmp("rcss");
    let html = dir.join("t1.html");
    let out = ok(&[
        "rcss",
        "play",
        "--robot",
        "t1",
        "--gait",
        "learned:t1",
        "--seconds",
        "1",
        "--json",
        "--replay",
        html.to_str().unwrap(),
    ]);
    let result: serde_json::Value = serde_json::from_str(&out).unwrap();
    let d = doc(&html);
    let lane = &d.lanes[0];
    assert!((lane.outcome.x - result["x"].as_f64().unwrap()).abs() < 1e-9);
    // Every 20 ms server cycle from the placing: 1.5 s settling + 1 s walking, and the start.
    assert_eq!(lane.times.0.len(), 126);
    assert!((d.fps - 50.0).abs() < 1e-9);
    // The body rebuilt by forward kinematics stands on the pitch: its lowest body origin (an
    // ankle or foot link) a few centimetres above the ground, the torso well above it.
    let nb = d.bodies.len();
    let lowest = (0..nb)
        .map(|b| lane.pose(nb, 0, b)[2])
        .fold(f32::INFINITY, f32::min);
    assert!((0.0..0.15).contains(&lowest), "lowest body at z = {lowest}");
    assert!(lane.pose(nb, 0, d.torso)[2] > 0.5);
    // The torso walked as much as the server says.
    let end = lane.pose(nb, 125, d.torso);
    assert!((f64::from(end[0]) - lane.start[0] - lane.outcome.x).abs() < 1e-4);
}
