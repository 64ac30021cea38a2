//! `tfswalk course` and `tfswalk omni learn` end to end: the shipped Nao omni walk through the
//! shipped courses, a walk learned from scratch, and bad course files.
use std::path::{Path, PathBuf};

mod common;
use common::{ok, tfswalk};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn course(name: &str) -> String {
    root().join("courses").join(name).display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tfswalk-course-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text.trim().lines().last().unwrap()).unwrap()
}

#[test]
fn the_nao_omni_walk_plays_the_mixed_course_and_tracks_its_commands() {
    let dir = tmp("mixed");
    let plot = dir.join("xy");
    let mixed = course("mixed.toml");
    let args = [
        "course",
        "--robot",
        "nao",
        "--walk",
        "omni:nao",
        "--course",
        &mixed,
        "--trials",
        "3",
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ];
    let v = json(&ok(&args));
    let s = &v["summary"];
    assert_eq!(s["trials"], 3);
    assert_eq!(s["completed"], 3, "{s}");
    assert_eq!(s["falls"], 0);
    let steps = s["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 7);
    // Forward, then sideways left and right: each moves the way it is told (the right step,
    // 3 s after the left one at a quarter of the sideways range per second, by slowing the
    // leftward step: since 2026-12-18 the Nao sidesteps at 0.39 m/s and accelerates so).
    let achieved = |i: usize, k: usize| steps[i]["achieved"][k].as_f64().unwrap();
    assert!(achieved(0, 0) > 0.2, "{}", steps[0]);
    assert!(
        achieved(1, 1) > 0.05 && achieved(2, 1) < achieved(1, 1) - 0.05,
        "{} {}",
        steps[1],
        steps[2]
    );
    // Backwards, then turning in place.
    assert!(achieved(3, 0) < -0.2, "{}", steps[3]);
    assert!(achieved(4, 2) > 0.5, "{}", steps[4]);
    // Standing still: no motion.
    assert!(achieved(5, 0).abs() < 0.02 && achieved(5, 1).abs() < 0.02);
    assert!(dir.join("xy.png").exists() && dir.join("xy.svg").exists());
    // The same seed gives the same trials.
    let again = json(&ok(&args));
    assert_eq!(v["trials"], again["trials"]);
}

#[test]
fn every_shipped_course_parses_and_plays() {
    for c in [
        "square.toml",
        "slalom.toml",
        "mixed.toml",
        "random.toml",
        "forward.toml",
    ] {
        let v = json(&ok(&[
            "course",
            "--robot",
            "nao",
            "--walk",
            "omni:nao",
            "--course",
            &course(c),
            "--json",
        ]));
        assert_eq!(v["summary"]["trials"], 1, "{c}");
        assert!(v["trials"][0]["time"].as_f64().unwrap() > 0.5, "{c}: {v}");
    }
}

#[test]
fn the_nao_walks_faster_than_its_straight_walk_by_its_fast_walk() {
    // omni:nao's forward range is its fast walk's speed; the full forward command blends the
    // fast walk in above the straight walk's own speed.
    let file: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("robots/nao/omni.json")).unwrap(),
    )
    .unwrap();
    let straight = file["omni"]["straight_speed"].as_f64().unwrap();
    assert!(file["fast"].is_object());
    let v = json(&ok(&[
        "course",
        "--robot",
        "nao",
        "--walk",
        "omni:nao",
        "--course",
        &course("forward.toml"),
        "--trials",
        "2",
        "--json",
    ]));
    assert_eq!(v["summary"]["completed"], 2, "{}", v["summary"]);
    let forward = &v["summary"]["steps"][0];
    assert!(
        forward["achieved"][0].as_f64().unwrap() > straight + 0.03,
        "{forward} (straight walk {straight})"
    );
    // A fast walk that is not faster than the straight walk (this one walks backwards) is
    // refused with its measurement.
    let dir = tmp("fast");
    let out = dir.join("omni.json");
    let backward = root().join("experiments/nao/backward-2026-12-18.json");
    let o = tfswalk(&[
        "omni",
        "learn",
        "--robot",
        "nao",
        "--fast",
        backward.to_str().unwrap(),
        "--trials",
        "1",
        "--seconds",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("backward-2026-12-18.json: it walked -")
            && err.contains("a fast walk must walk faster than the straight walk"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn omni_learn_measures_a_walk_that_course_accepts() {
    let dir = tmp("learn");
    let out = dir.join("omni.json");
    let mut args = vec![
        "omni",
        "learn",
        "--robot",
        "nao",
        "--trials",
        "2",
        "--seconds",
        "4",
        "--out",
        out.to_str().unwrap(),
    ];
    let text = ok(&args);
    assert!(text.contains("forward"), "{text}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let r = &v["omni"]["range"];
    assert!(r["forward"].as_f64().unwrap() > 0.3, "{r}");
    for k in ["backward", "lateral", "turn"] {
        assert!(r[k].as_f64().unwrap() > 0.0, "{k}: {r}");
    }
    assert!(
        v["provenance"]["command"]
            .as_str()
            .unwrap()
            .starts_with("tfswalk omni learn")
    );
    ok(&[
        "course",
        "--robot",
        "nao",
        "--walk",
        out.to_str().unwrap(),
        "--course",
        &course("mixed.toml"),
    ]);
    // Interrupted after five candidates, in the middle of writing the sixth: --resume reads the
    // five back, measures the rest and writes the same file.
    let journal = dir.join("omni.progress.jsonl");
    let whole = std::fs::read_to_string(&journal).unwrap();
    let lines: Vec<&str> = whole.lines().collect();
    assert!(lines.len() > 8, "{whole}");
    let cut = format!("{}\n{}", lines[..6].join("\n"), &lines[6][..10]);
    std::fs::write(&journal, cut).unwrap();
    let first = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    args.push("--resume");
    let o = tfswalk(&args);
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("5 candidates measured before"), "{text}");
    assert_eq!(text.matches("(from the journal)").count(), 5, "{text}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), whole);
    // Another configuration is refused, naming the journal.
    args[5] = "3";
    let o = tfswalk(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("another configuration"),
        "{err}"
    );
}

#[test]
fn bad_courses_and_walks_fail_with_one_clear_line() {
    let dir = tmp("bad");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let fails = |args: &[&str], needle: &str| {
        let o = tfswalk(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !err.contains("panicked"), "{err}");
        assert!(err.contains(needle), "'{err}' lacks '{needle}'");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    };
    // omni learn's heading gain has a range.
    let learn = [
        "omni",
        "learn",
        "--robot",
        "nao",
        "--trials",
        "1",
        "--seconds",
        "2",
    ];
    let out = dir.join("never.json");
    let out = out.to_str().unwrap();
    fails(
        &[&learn[..], &["--heading-gain", "50", "--out", out]].concat(),
        "--heading-gain: 50: must be a number in [0, 20] (rad/s per rad)",
    );
    // The learned walks' accelerations: a share in range, and only with the walk it sets.
    fails(
        &[
            &learn[..],
            &[
                "--sideways",
                "learned:nao",
                "--sideways-accel",
                "0",
                "--out",
                out,
            ],
        ]
        .concat(),
        "--sideways-accel = 0: must be a share of the range per second in (0, 10]",
    );
    fails(
        &[&learn[..], &["--backward-accel", "0.5", "--out", out]].concat(),
        "--backward-accel sets a learned backward walk's acceleration: it needs --backward WALK",
    );
    fails(
        &[&learn[..], &["--turn-accel", "11", "--out", out]].concat(),
        "--turn-accel = 11: must be a share of the range per second in (0, 10]",
    );
    fails(
        &[&learn[..], &["--sidestep-ankle", "3", "--out", out]].concat(),
        "--sidestep-ankle = 3: must be a share of the hip roll in [0, 2]",
    );
    fails(
        &[
            &learn[..],
            &[
                "--sidestep-ankle",
                "0.5",
                "--sideways",
                "learned:nao",
                "--out",
                out,
            ],
        ]
        .concat(),
        "--sidestep-ankle shapes the sidestep term, which a learned sideways walk (--sideways) replaces",
    );
    fails(
        &[&learn[..], &["--combined", "4", "--out", out]].concat(),
        "--combined = 4: must be a sum of the command's shares of its ranges in (0, 3]",
    );
    assert!(
        !dir.join("never.progress.jsonl").exists(),
        "nothing written on bad flags"
    );
    // A learned walk's error comes last, after the progress lines of the stages before it: the
    // sideways walk must step left, the backward walk walk backwards (learned:nao does neither).
    for (flag, needle) in [
        (
            "--sideways",
            "error: --sideways learned:nao: stepping left it moved",
        ),
        (
            "--backward",
            "error: --backward learned:nao: walking backwards it moved +",
        ),
    ] {
        let o = tfswalk(&[&learn[..], &[flag, "learned:nao", "--out", out]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !err.contains("panicked"), "{err}");
        let last = err.trim().lines().last().unwrap();
        assert!(last.starts_with(needle), "{err}");
    }
    let walk = ["course", "--robot", "nao", "--walk", "omni:nao", "--course"];
    let fast = write("fast.toml", "[[step]]\nvx = 9\nseconds = 2\n");
    fails(
        &[&walk[..], &[fast.as_str()]].concat(),
        "fast.toml: step 1: vx = 9: must be in [",
    );
    let typo = write("typo.toml", "[[step]]\nvx = 0.1\nsecond = 2\n");
    fails(
        &[&walk[..], &[typo.as_str()]].concat(),
        "typo.toml:3: unknown field `second`",
    );
    let neg = write("neg.toml", "[[step]]\nwz = 0.1\nseconds = -1\n");
    fails(
        &[&walk[..], &[neg.as_str()]].concat(),
        "step 1: seconds = -1: must be in (0, 3600] s",
    );
    let rel = write(
        "rel.toml",
        "relative = true\n[[step]]\nvy = 1.5\nseconds = 1\n",
    );
    fails(
        &[&walk[..], &[rel.as_str()]].concat(),
        "vy = 1.5: must be in [-1, 1]",
    );
    fails(
        &[
            "course",
            "--robot",
            "nao",
            "--walk",
            "omni:nosuch",
            "--course",
            &course("mixed.toml"),
        ],
        "walk 'omni:nosuch' is neither an omni walk file nor a preset (presets: omni:nao",
    );
    let bad_walk = write(
        "w.json",
        "{\"walk\": \"learned:nao\", \"omni\": {\"range\": {\"forward\": 0.5, \"backward\": 0.1, \"lateral\": 0.1, \"turn\": -1}, \"backward_stride\": 0.1, \"lateral_roll\": 0.1, \"turn_stride\": 0.3, \"accel\": [1, 1, 1]}}",
    );
    fails(
        &[
            "course",
            "--robot",
            "nao",
            "--walk",
            &bad_walk,
            "--course",
            &course("mixed.toml"),
        ],
        "omni.range.turn = -1: must be a number in [0, 100] (0: the walk has no such command)",
    );
}
