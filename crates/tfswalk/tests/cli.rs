//! Drives the built `tfswalk` binary end to end.
use std::path::{Path, PathBuf};

mod common;
use common::{ok, tfswalk};
use std::process::Command;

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
        .filter(|l| {
            !l.trim().is_empty()
                && !l.starts_with("For more information")
                && !l.trim_start().starts_with("[possible values")
        })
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
    assert!(out.contains("ramp:   3 steps"), "{out}");
    let learned = ok(&["gait", "show", "learned:robonova-open"]);
    assert!(learned.contains("ramp:   6 steps"), "{learned}");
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

/// A reader that stops early (`| head`) ends the program quietly, never with a panic.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args([
            "gait",
            "sample",
            "learned:nao",
            "--duration",
            "60",
            "--rate",
            "2000",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("t,left_hip_pitch"), "{first}");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141));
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
    let v = json(&out);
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
    let v = json(&out);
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
    assert_eq!(png_size(&dir.join("xy.png")), (1000, 650));
}

/// Writes `text` to the file `name` in a fresh test folder `dir`; its path.
fn protocol_file(dir: &str, name: &str, text: &str) -> PathBuf {
    let dir = tmp(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// The JSON document `text` (a command's `--json` output).
fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// The JSON file at `p`.
fn read_json(p: &Path) -> serde_json::Value {
    json(&read(p))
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
    let v = json(&out);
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
    let v2 = json(&out2);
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
    fails(&["optimize", "--model", "zm"], "zm");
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
    // A walk of another model as the start point.
    fails(
        &[
            "optimize",
            "--model",
            "sm",
            "--algo",
            "cmaes",
            "--init",
            "paper:robonova-cm-pso",
            "--out",
            tmp("init-model").to_str().unwrap(),
        ],
        "a cm walk, but --model is sm",
    );
    // A corrupt checkpoint.
    let corrupt = tmp("corrupt");
    std::fs::create_dir_all(&corrupt).unwrap();
    std::fs::write(corrupt.join("checkpoint.json"), "{not json").unwrap();
    fails(
        &["optimize", "--resume", "--out", corrupt.to_str().unwrap()],
        "checkpoint",
    );
    // The league commands: a robot that is not a league robot, an unreachable server.
    fails(
        &[
            "rcss",
            "play",
            "--robot",
            "robonova",
            "--gait",
            "paper:robonova-am-pso",
        ],
        "not a league robot",
    );
    fails(
        &[
            "rcss",
            "evaluate",
            "--robot",
            "t1",
            "--gait",
            "learned:t1",
            "--server",
            "127.0.0.1:9",
            "--timeout",
            "1",
        ],
        "cannot connect",
    );
}

#[test]
fn robots_and_stand() {
    let out = ok(&["robots"]);
    assert!(out.contains("robonova") && out.contains("16"));
    let out = ok(&["stand", "--robot", "robonova", "--seconds", "3", "--json"]);
    let v = json(&out);
    assert_eq!(v["fell"], false);
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[1..4], b"PNG", "{} is a PNG", p.display());
    (
        u32::from_be_bytes(b[16..20].try_into().unwrap()),
        u32::from_be_bytes(b[20..24].try_into().unwrap()),
    )
}

/// A tiny CMA-ES run of the Robonova-I's SM walk into `dir` (no report), plus `extra` flags; its
/// JSON summary.
fn tiny_cmaes(dir: &Path, evals: &str, extra: &[&str]) -> serde_json::Value {
    tiny_cmaes_of("sm", dir, evals, extra)
}

/// A small CMA-ES run of `model` on the Robonova-I, one run per evaluation, no report trials; its
/// JSON summary.
fn tiny_cmaes_of(model: &str, dir: &Path, evals: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "optimize",
        "--robot",
        "robonova",
        "--model",
        model,
        "--algo",
        "cmaes",
        "--evals",
        evals,
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    json(&ok(&args))
}

#[test]
fn xm_starts_from_a_smaller_models_walk_and_writes_its_extra_terms() {
    let dir = tmp("xm");
    let summary = tiny_cmaes_of(
        "xm",
        &dir,
        "12",
        &["--init", "learned:robonova-open", "--sigma0", "0.02"],
    );
    let best = summary["best_gait_file"].as_str().unwrap();
    let g = read_json(Path::new(best));
    assert_eq!(g["model"], "xm");
    for p in ["Oh", "E", "Hc", "H2s", "H2c", "Ps", "Pc", "Ss", "Sc"] {
        assert!(g["parameters"][p].is_number(), "{p} in {g}");
    }
    let header = read(&dir.join("history.csv"));
    assert!(
        header
            .lines()
            .next()
            .unwrap()
            .ends_with("Hc,H2s,H2c,Ps,Pc,Ss,Sc"),
        "{header}"
    );
    // A larger model's walk cannot start a smaller model.
    fails(
        &[
            "optimize",
            "--robot",
            "robonova",
            "--model",
            "cm",
            "--algo",
            "cmaes",
            "--init",
            best,
            "--evals",
            "6",
            "--out",
            tmp("xm-into-cm").to_str().unwrap(),
        ],
        "a xm walk, but --model is cm",
    );
}

/// `--heading-gain` writes walks that carry heading hold; evaluate plays it closed-loop (the
/// paper's Nao walk drifts sideways open loop, about a third as far held); export says it plays it
/// open-loop.
#[test]
fn heading_hold_from_optimize_to_evaluate_and_export() {
    let dir = tmp("heading");
    let summary = tiny_cmaes_of("sm", &dir, "6", &["--heading-gain", "1.5"]);
    let best = summary["best_gait_file"].as_str().unwrap();
    let g = read_json(Path::new(best));
    assert_eq!(g["heading_hold"]["gain"], 1.5);
    assert!(
        g["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains("--heading-gain 1.5")
    );
    let config = read_json(&dir.join("config.json"));
    assert_eq!(config["walk"]["heading_hold"]["gain"], 1.5);

    // The paper's CM set with the smooth knee, open loop: it drifts sideways on our Nao.
    let open_walk = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/simspark/gaits/nao-cm-smooth-abpos.json"
    );
    let mut nao = read_json(Path::new(open_walk));
    nao["heading_hold"] = serde_json::json!({"gain": 1.0});
    let held = dir.join("nao-held.json");
    std::fs::write(&held, nao.to_string()).unwrap();
    let y = |gait: &str| -> f64 {
        let args = [
            "evaluate", "--robot", "nao", "--gait", gait, "--trials", "10", "--json",
        ];
        let v = json(&ok(&args));
        v["y_abs_mean"].as_f64().unwrap()
    };
    let (open, closed) = (y(open_walk), y(held.to_str().unwrap()));
    assert!(
        closed < 0.5 * open,
        "|y| open-loop {open} m, held {closed} m"
    );

    let o = tfswalk(&[
        "export",
        held.to_str().unwrap(),
        "--format",
        "csv",
        "--seconds",
        "1",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("open-loop"));
    fails(
        &[
            "optimize",
            "--heading-gain",
            "nan",
            "--out",
            tmp("heading-nan").to_str().unwrap(),
        ],
        "--heading-gain must be a number",
    );
}

/// The shipped Robonova-I walk keeps what it ships for (issue 7's goal): it walks without falling at
/// full amplitude and, exported at the paper's 60 %, under domain randomization (10 trials each
/// here; README and docs/learning.md give the 50-trial numbers).
#[test]
fn learned_robonova_walks_at_full_amplitude_and_at_60_percent_under_randomization() {
    let eval = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "evaluate",
            "--robot",
            "robonova",
            "--gait",
            "learned:robonova-open",
            "--trials",
            "10",
            "--json",
        ];
        args.extend_from_slice(extra);
        json(&ok(&args))
    };
    let full = eval(&[]);
    assert_eq!(full["falls"], 0, "{full}");
    assert!(full["x_mean"].as_f64().unwrap() > 7.0, "{full}");
    let transfer = eval(&["--scale", "0.6", "--randomize"]);
    assert_eq!(transfer["falls"], 0, "{transfer}");
    assert!(transfer["x_mean"].as_f64().unwrap() > 4.0, "{transfer}");
}

/// `--ramp-steps` writes walks that carry their start-up ramp; export plays it (the commands
/// differ from the paper's 3-step ramp only while the longer ramp lasts); bad values fail cleanly.
#[test]
fn ramp_steps_from_optimize_to_export() {
    let dir = tmp("ramp");
    let summary = tiny_cmaes_of("sm", &dir, "6", &["--ramp-steps", "6"]);
    let best = summary["best_gait_file"].as_str().unwrap();
    let g = read_json(Path::new(best));
    assert_eq!(g["startup"]["ramp_steps"], 6.0);
    let command = g["provenance"]["command"].as_str().unwrap();
    assert!(command.contains("--ramp-steps 6"), "{command}");
    assert_eq!(
        read_json(&dir.join("config.json"))["walk"]["ramp_steps"],
        6.0
    );

    let period = g["parameters"]["T"].as_f64().unwrap();
    let rows = |ramp: &str| -> Vec<Vec<f64>> {
        let out = dir.join(format!("ramp{ramp}.csv"));
        ok(&[
            "export",
            best,
            "--format",
            "csv",
            "--seconds",
            "3",
            "--ramp-steps",
            ramp,
            "--out",
            out.to_str().unwrap(),
        ]);
        read(&out)
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let (own, paper) = (rows("6"), rows("3"));
    assert_eq!(own.len(), paper.len());
    let settle = 1.5;
    let mut differ_in_ramp = false;
    for (a, b) in own.iter().zip(&paper) {
        let t = a[0];
        let same = a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
        if t < settle || t > settle + 3.0 * period + 1e-6 {
            assert!(same, "t = {t}: the ramps agree outside the longer one");
        } else if !same {
            differ_in_ramp = true;
        }
    }
    assert!(differ_in_ramp, "a 6-step ramp commands less swing early on");

    fails(
        &["evaluate", "--gait", best, "--ramp-steps=-1"],
        "--ramp-steps = -1: must be a number ≥ 0",
    );
    fails(
        &[
            "optimize",
            "--ramp-steps",
            "nan",
            "--out",
            tmp("ramp-nan").to_str().unwrap(),
        ],
        "--ramp-steps = NaN: must be a number ≥ 0",
    );
}

#[test]
fn no_push_and_select_stage_re_evaluate_the_bests_and_the_cmaes_mean() {
    let dir = tmp("select");
    let d = dir.to_str().unwrap();
    let summary = tiny_cmaes(
        &dir,
        "40",
        &[
            "--seed",
            "3",
            "--select",
            "3",
            "--select-trials",
            "4",
            "--no-push",
        ],
    );
    let config = read_json(&dir.join("protocol.json"));
    assert_eq!(
        config["experiment"]["noise"]["push_rate"], 0.0,
        "--no-push is in the protocol"
    );
    let picked = summary["selected_gait_file"]
        .as_str()
        .expect("selected_gait_file");
    assert!(picked.ends_with("selected_gait.json"));
    let csv = read(&dir.join("selection.csv"));
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows[0].starts_with(
        "candidate,trials,x_mean,x_sd,y_abs_mean,time_mean,falls,fitness_mean,Oh,A,B,Ok,C,tau,T"
    ));
    // Up to 3 distinct best-so-far walks, plus the CMA-ES mean, each over 4 trials.
    assert!(rows.len() >= 3 && rows.len() <= 5, "{csv}");
    assert!(rows.last().unwrap().starts_with("cmaes-mean,4,"));
    // The pick has the fewest falls of the table.
    let falls: Vec<usize> = rows[1..]
        .iter()
        .map(|r| r.split(',').nth(6).unwrap().parse().unwrap())
        .collect();
    let g = read_json(Path::new(picked));
    let sel = &g["provenance"]["selection"];
    assert_eq!(
        sel["stats"]["falls"].as_u64().unwrap() as usize,
        *falls.iter().min().unwrap()
    );
    assert!(
        g["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains("--select 3 --select-trials 4")
    );
    // The report shows the pick beside the best walk (Tables 6 and 11).
    ok(&["report", d, "--trials", "2"]);
    let md = read(&dir.join("report.md"));
    assert_eq!(md.matches("| selected (").count(), 2, "{md}");
    // The selected walk is a gait file like any other.
    ok(&[
        "evaluate", "--robot", "robonova", "--gait", picked, "--trials", "2", "--json",
    ]);
}

#[test]
fn transfer_scale_adds_a_randomized_scaled_leg_to_every_evaluation() {
    let dir = tmp("transfer");
    let d = dir.to_str().unwrap();
    tiny_cmaes(
        &dir,
        "20",
        &[
            "--select",
            "2",
            "--select-trials",
            "3",
            "--transfer-scale",
            "0.6",
        ],
    );
    let config = read_json(&dir.join("config.json"));
    assert_eq!(config["transfer"]["scale"], 0.6);
    // The selection stage runs every candidate in both legs: 3 + 3 trials.
    let csv = read(&dir.join("selection.csv"));
    for row in csv.lines().skip(1) {
        assert_eq!(row.split(',').nth(1), Some("6"), "{row}");
    }
    let g = read_json(&dir.join("selected_gait.json"));
    assert!(
        g["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains("--transfer-scale 0.6")
    );
    // A run without the leg is a different configuration: it does not resume this one.
    fails(
        &[
            "optimize", "--robot", "robonova", "--model", "sm", "--algo", "cmaes", "--evals", "30",
            "--runs", "1", "--out", d, "--resume",
        ],
        "different configuration",
    );
    fails(
        &[
            "optimize",
            "--transfer-scale",
            "0",
            "--out",
            tmp("transfer0").to_str().unwrap(),
        ],
        "--transfer-scale",
    );
    // The transfer leg's own protocol file: recorded, randomized, with the run's --runs.
    let file = protocol_file(
        "transfer-own",
        "leg.toml",
        "walk_s = 2.0\nruns = 7\n[randomization]\nservo_speed = [1.0, 1.1]\n",
    );
    let own = file.parent().unwrap().to_path_buf();
    let f = file.to_str().unwrap();
    let run = own.join("run");
    tiny_cmaes(
        &run,
        "10",
        &["--transfer-scale", "0.6", "--transfer-protocol", f],
    );
    let config = read_json(&run.join("protocol.json"));
    assert_eq!(config["transfer"][1], 0.6);
    let leg = &config["transfer"][0];
    assert_eq!(leg["walk_s"], 2.0);
    assert_eq!(leg["runs"], 1);
    assert_eq!(leg["randomization"]["servo_speed"][0], 1.0);
    assert_eq!(config["experiment"]["walk_s"], 20.0);
    assert!(config["experiment"]["randomization"].is_null());
    let g = read_json(&run.join("best_gait.json"));
    assert!(
        g["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains(&format!("--transfer-protocol {f}"))
    );
    let o = tmp("transfer-own-bad");
    fails(
        &[
            "optimize",
            "--transfer-protocol",
            f,
            "--out",
            o.to_str().unwrap(),
        ],
        "--transfer-scale",
    );
    fails(
        &[
            "optimize",
            "--transfer-scale",
            "0.6",
            "--transfer-protocol",
            "/no/leg.toml",
            "--out",
            o.to_str().unwrap(),
        ],
        "/no/leg.toml",
    );
}

#[test]
fn evaluate_under_randomization_lists_each_trials_draw() {
    let file = protocol_file(
        "draws",
        "dr.toml",
        "walk_s = 2.0\n[randomization]\nfriction = [0.9, 0.95]\nservo_speed = [1.0, 1.1]\n",
    );
    let dir = file.parent().unwrap().to_path_buf();
    let out = |name: &str, protocol: &[&str]| {
        let o = dir.join(name);
        let mut args = vec![
            "evaluate",
            "--gait",
            "learned:robonova-open",
            "--trials",
            "3",
            "--out",
            o.to_str().unwrap(),
        ];
        args.extend_from_slice(protocol);
        ok(&args);
        read(&o.join("trials.csv"))
    };
    let csv = out("dr", &["--protocol", file.to_str().unwrap()]);
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let col = |name: &str| rows[0].iter().position(|c| *c == name).expect(name);
    for row in &rows[1..] {
        assert_eq!(row.len(), rows[0].len());
        let f: f64 = row[col("dr_friction")].parse().unwrap();
        assert!((0.9..=0.95).contains(&f), "{f}");
        let v: f64 = row[col("dr_servo_speed")].parse().unwrap();
        assert!((1.0..=1.1).contains(&v), "{v}");
        let o: f64 = row[col("dr_offset:l_knee")].parse().unwrap();
        assert!(o.abs() <= 0.02, "{o}");
    }
    // The draws differ between trials and repeat with the seed.
    assert_ne!(rows[1][col("dr_friction")], rows[2][col("dr_friction")]);
    assert_eq!(csv, out("again", &["--protocol", file.to_str().unwrap()]));
    // Without randomization there is nothing to list.
    assert!(!out("plain", &[]).lines().next().unwrap().contains("dr_"));
}

#[test]
fn a_protocol_file_sets_the_experiment_and_a_bad_one_names_its_field() {
    let file = protocol_file(
        "protocol",
        "short.toml",
        "walk_s = 4.0\n[noise]\npush_rate = 0.0\n[randomization]\njoint_offset = 0.01\n",
    );
    let dir = file.parent().unwrap().to_path_buf();
    let f = file.to_str().unwrap();
    let out = ok(&[
        "evaluate",
        "--gait",
        "learned:robonova-open",
        "--trials",
        "3",
        "--protocol",
        f,
        "--json",
    ]);
    let v = json(&out);
    let t = v["time_mean"].as_f64().unwrap();
    assert!(t > 0.0 && t <= 4.0 + 1e-9, "walk_s = 4 s: {t}");
    // optimize records the file's protocol in config.json (randomization on, pushes off).
    let run = dir.join("run");
    ok(&[
        "optimize",
        "--algo",
        "cmaes",
        "--evals",
        "10",
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--protocol",
        f,
        "--out",
        run.to_str().unwrap(),
    ]);
    let config = read_json(&run.join("protocol.json"));
    assert_eq!(config["experiment"]["walk_s"], 4.0);
    assert_eq!(config["experiment"]["noise"]["push_rate"], 0.0);
    assert_eq!(config["experiment"]["randomization"]["joint_offset"], 0.01);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[noise]\npush_rat = 0.0\n").unwrap();
    fails(
        &[
            "evaluate",
            "--gait",
            "learned:robonova-open",
            "--protocol",
            bad.to_str().unwrap(),
        ],
        "line 2: field 'noise.push_rat': unknown field `push_rat`",
    );
    fails(
        &[
            "evaluate",
            "--gait",
            "learned:robonova-open",
            "--protocol",
            "/no/such.toml",
        ],
        "/no/such.toml",
    );
}

#[test]
fn optimize_writes_its_report_and_report_rewrites_it() {
    let dir = tmp("report");
    let d = dir.to_str().unwrap();
    ok(&[
        "optimize",
        "--robot",
        "robonova",
        "--model",
        "cm",
        "--algo",
        "pso",
        "--evals",
        "20",
        "--runs",
        "1",
        "--report-trials",
        "3",
        "--out",
        d,
        "--json",
    ]);
    for f in ["convergence", "joints", "xy"] {
        let png = dir.join(format!("{f}.png"));
        assert_eq!(png_size(&png), (1000, 650), "{f}");
        assert!(
            std::fs::metadata(&png).unwrap().len() > 5000,
            "{f}.png has content"
        );
        assert!(read(&dir.join(format!("{f}.svg"))).contains("<svg"));
    }
    let md = read(&dir.join("report.md"));
    assert!(md.contains("Table 5") && md.contains("Table 6") && md.contains("Table 11"));
    assert!(md.contains("[replay.html](replay.html)"));
    // The best walk's replay plays trial 0 of the report's evaluation.
    let doc = report::replay::read(&read(&dir.join("replay.html"))).unwrap();
    let first = std::fs::read_to_string(dir.join("evaluation_trials.csv")).unwrap();
    let x0: f64 = first
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(doc.lanes.len(), 1);
    assert!(
        (doc.lanes[0].outcome.x - x0).abs() < 1e-5,
        "{} vs {x0}",
        doc.lanes[0].outcome.x
    );
    let out = ok(&["report", d, "--trials", "2"]);
    assert!(out.contains("replay.html"));
    assert!(out.contains("report.md"));
    let ev = read_json(&dir.join("evaluation.json"));
    assert_eq!(ev["trials"], 2);
    fails(&["report", "/no/such/run"], "config.json");
}

#[test]
fn export_writes_csv_json_and_robobasic_within_servo_range() {
    let dir = tmp("export");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("w.csv");
    ok(&[
        "export",
        "paper:robonova-am-pso",
        "--format",
        "csv",
        "--rate",
        "20",
        "--seconds",
        "2",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let text = read(&csv);
    let header = text.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 13);
    assert!(header.starts_with("t,left_hip_pitch,left_knee,left_ankle_pitch"));
    // 1.5 s settling + 2 s walking at 20 Hz, both ends included.
    assert_eq!(text.lines().count(), 1 + 71);
    let exported = ok(&[
        "export",
        "paper:nao-cm-pso",
        "--format",
        "json",
        "--seconds",
        "1",
    ]);
    let v = json(&exported);
    assert_eq!(v["joints"].as_array().unwrap().len(), 12);
    assert_eq!(
        v["t"].as_array().unwrap().len(),
        v["targets"].as_array().unwrap().len()
    );
    for scale in ["1.0", "0.6"] {
        let bas = ok(&[
            "export",
            "paper:robonova-cm-pso",
            "--format",
            "robobasic",
            "--scale",
            scale,
        ]);
        assert!(bas.contains("GOTO WALK_LOOP") && bas.contains("PTP ALLON"));
        let mut n = 0;
        for line in bas.lines().filter(|l| l.starts_with("MOVE G6")) {
            for v in line.split(',').skip(1) {
                let u: f64 = v.trim().parse().unwrap();
                assert!((10.0..=190.0).contains(&u), "{line}");
                n += 1;
            }
        }
        assert!(n > 100, "many servo values");
    }
    fails(
        &["export", "paper:robonova-cm-pso", "--format", "gif"],
        "gif",
    );
    fails(
        &["export", "paper:robonova-cm-pso", "--rate", "0"],
        "--rate",
    );
    fails(&["export", "no-such-gait"], "neither a file nor a preset");
}

#[test]
fn reproduce_quick_writes_the_comparison() {
    let dir = tmp("reproduce");
    ok(&["reproduce", "--quick", "--out", dir.to_str().unwrap()]);
    let md = read(&dir.join("reproduction.md"));
    for needle in [
        "Table 5",
        "Table 6",
        "Table 10",
        "Table 11",
        "Arm swing",
        "sideways",
    ] {
        assert!(md.contains(needle), "{needle}");
    }
    assert_eq!(
        png_size(&dir.join("convergence-robonova-pso.png")),
        (1000, 650)
    );
    // Restartable: a second call reuses the finished optimizations.
    ok(&["reproduce", "--quick", "--out", dir.to_str().unwrap()]);
}

#[test]
fn reproduce_over_seeds_reports_each_seed_and_the_median() {
    let dir = tmp("reproduce-seeds");
    let out = dir.to_str().unwrap();
    let args = [
        "reproduce",
        "--quick",
        "--robot",
        "nao",
        "--seeds",
        "2",
        "--pso-particles",
        "20",
        "--out",
        out,
    ];
    ok(&args);
    let md = read(&dir.join("reproduction.md"));
    for needle in [
        "--seeds 2 --robot nao --pso-particles 20",
        "nao CM+PSO (ours, seed 1)",
        "nao CM+PSO (ours, seed 2)",
        "nao CM+PSO (ours, median of 2)",
        "*CM deviates sideways less than SM*",
    ] {
        assert!(md.contains(needle), "{needle}\n{md}");
    }
    // The Robonova-I's rows are left out, and so are their tables and claims.
    assert!(!md.contains("Table 5") && !md.contains("Arm swing"), "{md}");
    for seed in [1, 2] {
        assert!(
            dir.join(format!("nao-cm-pso-s{seed}/best_gait.json"))
                .is_file()
        );
    }
    fails(
        &["reproduce", "--quick", "--robot", "t1", "--out", out],
        "--robot t1: the study has robonova and nao rows",
    );
    fails(
        &["reproduce", "--quick", "--seeds", "101", "--out", out],
        "--seeds = 101",
    );
}

/// The silent nonsense found by trying extreme values: each is now a one-line error naming the
/// flag or field, its value and its range, before anything is simulated or allocated.
#[test]
fn extreme_values_are_clear_errors_not_wrong_answers_panics_or_hangs() {
    let dir = "extreme";
    fails(&["stand", "--seconds", "1e300"], "--seconds = 1e300");
    fails(
        &["gait", "sample", "paper:nao-cm-pso", "--duration", "1e300"],
        "--duration = 1e300",
    );
    fails(
        &["export", "learned:robonova-open", "--rate", "1e300"],
        "--rate = 1e300",
    );
    fails(
        &["export", "learned:robonova-open", "--seconds", "1e20"],
        "--seconds = 1e20",
    );
    fails(
        &[
            "evaluate",
            "--gait",
            "learned:robonova-open",
            "--threads",
            "100000",
        ],
        "--threads = 100000",
    );
    let out = tmp("extreme-run");
    fails(
        &[
            "optimize",
            "--sigma0",
            "nan",
            "--out",
            out.to_str().unwrap(),
        ],
        "--sigma0 = NaN",
    );
    fails(
        &[
            "optimize",
            "--threads",
            "100000",
            "--out",
            out.to_str().unwrap(),
        ],
        "threads = 100000",
    );
    for (name, text, field) in [
        ("long.toml", "walk_s = 1e300\n", "walk_s = 1e300"),
        ("zero.toml", "walk_s = 0.0\n", "walk_s = 0.0"),
        ("runs.toml", "runs = 0\n", "runs = 0"),
        (
            "noise.toml",
            "[noise]\nactuator_sd = -0.1\n",
            "noise.actuator_sd = -0.1",
        ),
        (
            "friction.toml",
            "[randomization]\nfriction = [1.3, 0.7]\n",
            "randomization.friction = [1.3, 0.7]",
        ),
        (
            "latency.toml",
            "[randomization]\nlatency_periods = 4294967295\n",
            "randomization.latency_periods = 4294967295",
        ),
    ] {
        let f = protocol_file(dir, name, text);
        fails(
            &[
                "evaluate",
                "--gait",
                "learned:robonova-open",
                "--protocol",
                f.to_str().unwrap(),
            ],
            field,
        );
    }
    assert!(!out.join("best_gait.json").exists(), "nothing was written");
}

/// A checkpoint edited by hand into valid JSON with inconsistent contents is refused on resume
/// with a message saying what is wrong — never a panic, a hang, or a resumed run.
#[test]
fn an_inconsistent_checkpoint_is_refused_on_resume() {
    let dir = tmp("bad-checkpoint");
    let d = dir.to_str().unwrap();
    let base = [
        "optimize",
        "--algo",
        "pso",
        "--evals",
        "20",
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--out",
        d,
    ];
    ok(&base);
    let ck = dir.join("checkpoint.json");
    let good = read(&ck);
    let resume = |edit: &dyn Fn(&mut serde_json::Value), needle: &str| {
        let mut v = json(&good);
        edit(&mut v);
        std::fs::write(&ck, v.to_string()).unwrap();
        let mut args = base.to_vec();
        args[4] = "40";
        args.push("--resume");
        fails(&args, needle);
    };
    resume(&|v| v["version"] = 2.into(), "version = 2");
    resume(
        &|v| {
            v["optimizer"]["pso"]["swarm"][0]["x"]
                .as_array_mut()
                .unwrap()
                .pop();
        },
        "particle 0",
    );
    resume(
        &|v| v["optimizer"]["pso"]["swarm"] = serde_json::json!([]),
        "swarm is empty",
    );
    resume(
        &|v| v["state"]["evaluations"] = 7.into(),
        "evaluation count",
    );
}

#[test]
fn a_walk_outside_the_robots_search_space_is_played_with_a_warning_naming_it() {
    let dir = tmp("out-of-bounds");
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = json(&read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/robonova/learned-open.json"
    ))));
    g["parameters"]["A"] = 5.0.into();
    // A file naming its space is refused outright on load; without one it plays, with a warning.
    g.as_object_mut().unwrap().remove("space");
    let path = dir.join("big.json");
    std::fs::write(&path, g.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let o = tfswalk(&["evaluate", "--gait", p, "--trials", "1", "--json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("A = 5 outside [0.01, 1]"), "{err}");
    let o = tfswalk(&[
        "evaluate",
        "--gait",
        p,
        "--trials",
        "1",
        "--json",
        "--allow-out-of-bounds",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).trim().is_empty());
    let o = tfswalk(&[
        "export",
        p,
        "--format",
        "csv",
        "--out",
        dir.join("x.csv").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("A = 5 outside"));
    // optimize --init refuses it.
    fails(
        &[
            "optimize",
            "--algo",
            "cmaes",
            "--init",
            p,
            "--out",
            dir.join("run").to_str().unwrap(),
        ],
        "outside the search space",
    );
}

#[test]
fn a_kill_9_at_a_random_point_then_resume_is_bit_identical() {
    let base = |dir: &Path| -> Vec<String> {
        [
            "optimize",
            "--robot",
            "robonova",
            "--model",
            "am",
            "--algo",
            "cmaes",
            "--runs",
            "1",
            "--evals",
            "240",
            "--report-trials",
            "0",
            "--json",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.to_str().unwrap().to_string()])
        .collect()
    };
    let whole = tmp("kill-whole");
    let reference = json(&ok(&base(&whole)
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()));
    // A point of the run drawn from the clock: 0.3–1.3 s in, after the first checkpoint.
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos();
    let at = std::time::Duration::from_millis(300 + u64::from(nanos % 1000));
    let cut = tmp("kill-cut");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args(base(&cut))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(at);
    let killed = child.try_wait().unwrap().is_none();
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let mut resume = base(&cut);
    resume.push("--resume".into());
    let resume: Vec<&str> = resume.iter().map(String::as_str).collect();
    let resumed = if cut.join("checkpoint.json").exists() {
        json(&ok(&resume))
    } else {
        // Killed before the first generation was written: nothing to resume, start afresh.
        let _ = std::fs::remove_dir_all(&cut);
        json(&ok(&base(&cut)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()))
    };
    assert_eq!(
        resumed["best_fitness"], reference["best_fitness"],
        "killed after {at:?} (still running: {killed})"
    );
    assert_eq!(
        read(&whole.join("history.csv")),
        read(&cut.join("history.csv"))
    );
    assert_eq!(
        read_json(&whole.join("best_gait.json"))["parameters"],
        read_json(&cut.join("best_gait.json"))["parameters"]
    );
}

#[test]
fn push_brackets_the_largest_push_survived_from_each_side() {
    let out = ok(&[
        "push",
        "--robot",
        "robonova",
        "--gait",
        "learned:robonova-open",
        "--trials",
        "2",
        "--steps",
        "2",
        "--after",
        "1.5",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = v["results"].as_array().unwrap();
    let from: Vec<&str> = r.iter().map(|p| p["from"].as_str().unwrap()).collect();
    assert_eq!(from, ["front", "back", "left", "right"]);
    for p in r {
        let (lo, hi) = (
            p["impulse"].as_f64().unwrap(),
            p["failed_at"].as_f64().unwrap(),
        );
        assert!(lo > 0.0 && hi > lo && hi <= 2.0 * lo + 1e-9, "{p}");
    }
    let e = tfswalk(&["push", "--gait", "learned:robonova-open", "--duration", "0"]);
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("--duration 0: must be in (0, 10] s"));
}

#[test]
fn optimize_tunes_balance_gains_with_the_pattern() {
    let dir = tmp("tune");
    let d = dir.to_str().unwrap();
    ok(&[
        "optimize",
        "--robot",
        "robonova",
        "--model",
        "am",
        "--knee",
        "smooth",
        "--algo",
        "cmaes",
        "--init",
        "learned:robonova-open",
        "--sigma0",
        "0.05",
        "--balance",
        r#"{"ankle_pitch":[0.1,0.02]}"#,
        "--tune-balance",
        "--evals",
        "24",
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--threads",
        "2",
        "--out",
        d,
    ]);
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(header.ends_with(",Dm,balance.ankle_pitch.kp,balance.ankle_pitch.kd,balance.hip_pitch.kp,balance.hip_pitch.kd,balance.ankle_roll.kp,balance.ankle_roll.kd,balance.hip_roll.kp,balance.hip_roll.kd"), "{header}");
    let row = history.lines().nth(1).unwrap();
    assert_eq!(row.split(',').count(), header.split(',').count());
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("best_gait.json")).unwrap())
            .unwrap();
    let b = &best["balance"];
    for (joint, hi) in [("ankle_pitch", [1.0, 0.1]), ("hip_roll", [1.0, 0.1])] {
        for i in 0..2 {
            let g = b[joint][i].as_f64().unwrap();
            assert!((0.0..=hi[i]).contains(&g), "{joint}[{i}] = {g}");
        }
    }
    let cmd = best["provenance"]["command"].as_str().unwrap();
    assert!(cmd.contains(" --tune-balance"), "{cmd}");
    // The walk it wrote plays (its gains) and evaluates like any gait file.
    ok(&[
        "evaluate",
        "--robot",
        "robonova",
        "--gait",
        &format!("{d}/best_gait.json"),
        "--trials",
        "2",
    ]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn optimize_tunes_step_timing_and_the_speed_servo_with_the_pattern() {
    let dir = tmp("tune-timing");
    let d = dir.to_str().unwrap();
    ok(&[
        "optimize",
        "--robot",
        "robonova",
        "--model",
        "am",
        "--knee",
        "smooth",
        "--algo",
        "cmaes",
        "--init",
        "learned:robonova-open",
        "--sigma0",
        "0.05",
        "--step-timing",
        r#"{"gain":0.3,"limit":0.05}"#,
        "--tune-timing",
        "--speed-servo",
        r#"{"speed":0.3,"gain":0.5}"#,
        "--tune-speed",
        "--evals",
        "12",
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--threads",
        "2",
        "--out",
        d,
    ]);
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(
        header.ends_with(",Dm,step_timing.gain,speed_servo.gain"),
        "{header}"
    );
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("best_gait.json")).unwrap())
            .unwrap();
    let g = best["step_timing"]["gain"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&g), "{g}");
    // The tuned gain, the limit kept.
    assert_eq!(best["step_timing"]["limit"], 0.05);
    assert_eq!(best["speed_servo"]["speed"], 0.3);
    let k = best["speed_servo"]["gain"].as_f64().unwrap();
    assert!((0.0..=2.0).contains(&k), "{k}");
    let shown = ok(&["gait", "show", &format!("{d}/best_gait.json")]);
    assert!(
        shown.contains("timing: step timing, gain") && shown.contains("servo:  speed 0.3 m/s"),
        "{shown}"
    );
    let cmd = best["provenance"]["command"].as_str().unwrap();
    assert!(
        cmd.contains(" --tune-timing")
            && cmd.contains(" --speed-servo '{")
            && cmd.contains(" --tune-speed"),
        "{cmd}"
    );
    ok(&[
        "evaluate",
        "--robot",
        "robonova",
        "--gait",
        &format!("{d}/best_gait.json"),
        "--trials",
        "2",
    ]);
    fails(
        &["optimize", "--step-timing", r#"{"gain":2}"#],
        "step_timing.gain = 2: must be a number in [0, 1]",
    );
    fails(
        &["optimize", "--speed-servo", r#"{"speed":0.3}"#],
        "missing field `gain`",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
