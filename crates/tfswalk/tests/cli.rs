//! Drives the built `tfswalk` binary end to end.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tfswalk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let o = tfswalk(args);
    assert!(
        o.status.success(),
        "tfswalk {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Fails with exit code ≠ 0 and a one-line message containing `needle`, without panicking.
fn fails(args: &[&str], needle: &str) {
    let o = tfswalk(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "tfswalk {args:?} should fail");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(needle),
        "tfswalk {args:?}: '{err}' lacks '{needle}'"
    );
    // One line of message (clap adds its usual "For more information, try '--help'." hint).
    let lines = err
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information"))
        .count();
    assert_eq!(lines, 1, "one line: {err}");
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tfswalk-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn gait_show_and_sample_write_the_promised_csv() {
    let out = ok(&["gait", "show", "paper:robonova-cm-pso"]);
    assert!(out.contains("CM") && out.contains("tau") && out.contains("bounds check (table1): ok"));
    let dir = tmp("sample");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("s.csv");
    ok(&[
        "gait",
        "sample",
        "paper:nao-cm-pso",
        "--duration",
        "1",
        "--rate",
        "50",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,left_hip_pitch,left_knee,left_ankle_pitch,left_hip_roll,left_ankle_roll,left_shoulder_pitch,\
right_hip_pitch,right_knee,right_ankle_pitch,right_hip_roll,right_ankle_roll,right_shoulder_pitch"
    );
    assert_eq!(text.lines().count(), 1 + 51);
    fails(
        &["gait", "show", "nope.json"],
        "neither a file nor a preset",
    );
}

#[test]
fn optim_bench_reports_the_json_keys() {
    let out = ok(&[
        "optim",
        "bench",
        "--function",
        "sphere",
        "--dim",
        "4",
        "--algo",
        "cmaes",
        "--evals",
        "3000",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["function", "dim", "algo", "evals", "best", "evals_to_1e-8"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v["best"].as_f64().unwrap() <= 1e-8);
    fails(
        &["optim", "bench", "--function", "banana", "--algo", "pso"],
        "banana",
    );
}

#[test]
fn evaluate_prints_the_table_11_keys() {
    let dir = tmp("evaluate");
    let out = ok(&[
        "evaluate",
        "--robot",
        "robonova",
        "--gait",
        "paper:robonova-am-pso",
        "--trials",
        "3",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "trials",
        "x_mean",
        "x_sd",
        "y_abs_mean",
        "y_abs_sd",
        "time_mean",
        "time_sd",
        "falls",
        "fitness_mean",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["trials"], 3);
    assert_eq!(
        std::fs::read_to_string(dir.join("trials.csv"))
            .unwrap()
            .lines()
            .count(),
        4
    );
    assert!(dir.join("trajectories/trial_002.csv").exists());
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn tiny_optimize_writes_every_file_and_resume_matches_an_uninterrupted_run() {
    let whole = tmp("whole");
    let base = [
        "optimize", "--robot", "robonova", "--model", "sm", "--algo", "ga", "--runs", "1",
    ];
    let args = |dir: &Path, evals: &str| {
        let mut a: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        a.extend(["--evals", evals, "--out", dir.to_str().unwrap(), "--json"].map(String::from));
        a
    };
    let run = |a: &[String]| ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let out = run(&args(&whole, "40"));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["best_fitness", "evaluations", "best_gait_file", "seconds"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    for f in [
        "best_gait.json",
        "history.csv",
        "config.json",
        "checkpoint.json",
        "summary.json",
    ] {
        assert!(whole.join(f).exists(), "{f} missing");
    }
    // The best gait file is a valid gait that `gait show` and `evaluate` accept.
    ok(&[
        "gait",
        "show",
        whole.join("best_gait.json").to_str().unwrap(),
    ]);

    // Stop after 20 evaluations, then resume to 40: same result.
    let part = tmp("part");
    run(&args(&part, "20"));
    let mut resumed = args(&part, "40");
    resumed.push("--resume".into());
    let out2 = run(&resumed);
    let v2: serde_json::Value = serde_json::from_str(&out2).unwrap();
    assert_eq!(v["best_fitness"], v2["best_fitness"]);
    assert_eq!(
        read(&whole.join("history.csv")),
        read(&part.join("history.csv"))
    );

    // A second run into the same directory does not overwrite it.
    let before = read(&whole.join("history.csv"));
    let a = args(&whole, "40");
    fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "already holds a run",
    );
    assert_eq!(before, read(&whole.join("history.csv")));
    // A resume with other settings is refused.
    let mut other = args(&whole, "40");
    other[4] = "am".into();
    other.push("--resume".into());
    fails(
        &other.iter().map(String::as_str).collect::<Vec<_>>(),
        "different configuration",
    );
    // A corrupt checkpoint is reported.
    std::fs::write(part.join("checkpoint.json"), "{\"versi").unwrap();
    let mut c = args(&part, "60");
    c.push("--resume".into());
    fails(&c.iter().map(String::as_str).collect::<Vec<_>>(), "corrupt");
}

#[test]
fn bad_input_fails_cleanly() {
    fails(
        &["stand", "--robot", "nosuchbot"],
        "unknown robot 'nosuchbot'",
    );
    fails(
        &["evaluate", "--gait", "paper:none"],
        "neither a file nor a preset",
    );
    fails(&["optimize", "--model", "xm"], "xm");
    fails(&["optimize", "--algo", "sa"], "sa");
    let dir = tmp("resume-missing");
    fails(
        &["optimize", "--resume", "--out", dir.to_str().unwrap()],
        "no checkpoint",
    );
    let file = tmp("notadir");
    std::fs::write(&file, "x").unwrap();
    fails(
        &[
            "optimize",
            "--evals",
            "20",
            "--out",
            file.join("sub").to_str().unwrap(),
        ],
        "cannot create output directory",
    );
    let g = tmp("badgait.json");
    std::fs::write(&g, "{\"model\": \"sm\", \"parameters\": {\"Oh\": 1}}").unwrap();
    fails(
        &["evaluate", "--gait", g.to_str().unwrap()],
        "missing field 'parameters.A'",
    );
}

#[test]
fn robots_and_stand() {
    let out = ok(&["robots"]);
    assert!(out.contains("robonova") && out.contains("16"));
    let out = ok(&["stand", "--robot", "robonova", "--seconds", "3", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["fell"], false);
}
