//! The library core as a user meets it through the command line: the shipped walks evaluate to
//! the same digits as before the study moved into its library crate (pinned below, measured with
//! the binary built from commit ca2de43), a run's config.json reproduces the run bit for bit, a
//! hand-written TOML config does the same as the flags, search-space files, and a start walk for
//! PSO.
use std::path::{Path, PathBuf};

mod common;
use common::{ok, tfswalk};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tfswalk-core-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `tfswalk evaluate --robot R --gait learned:R --trials 4 --seed 1 --json` before the move (the
/// Nao's since its SimSpark calibration of 2026-12-16; the Robonova-I's, the T1's and the K1's
/// since their closed-loop walks of 2026-12-17 — the T1's since its fourth round, that day's
/// last, with the paper's pushes one trial of four falls — the open-loop ones they replaced as
/// `learned:robonova-open`, `learned:t1-open` and `learned:k1-open`), and
/// the Robonova-I's walk at 60 % under randomization (`--seed 2 --scale 0.6 --randomize`).
const PINNED: [(&str, &str); 8] = [
    (
        "robonova",
        r#"{"trials":4,"x_mean":12.08649809106706,"x_sd":0.06346753076245287,"y_abs_mean":0.33261043768279086,"y_abs_sd":0.18112264649143575,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":13.753887653384272}"#,
    ),
    (
        "robonova-open",
        r#"{"trials":4,"x_mean":8.099986173379072,"x_sd":0.02921869666016914,"y_abs_mean":0.4412337839726102,"y_abs_sd":0.29699857079410796,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":9.65875238940646}"#,
    ),
    (
        "nao",
        r#"{"trials":4,"x_mean":15.970395204525852,"x_sd":0.025723530432220566,"y_abs_mean":0.2891859193775648,"y_abs_sd":0.16385084053026305,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":17.681209285148284}"#,
    ),
    (
        "t1",
        r#"{"trials":4,"x_mean":18.98259529048386,"x_sd":0.5832726733699247,"y_abs_mean":0.7256458046797283,"y_abs_sd":0.3409496030572926,"time_mean":19.64,"time_sd":0.7200000000000006,"falls":1,"fitness_mean":7.720949485804132}"#,
    ),
    (
        "t1-open",
        r#"{"trials":4,"x_mean":9.290493090432994,"x_sd":3.1801587334580055,"y_abs_mean":1.0424507652703687,"y_abs_sd":0.8550379723625071,"time_mean":17.025,"time_sd":5.95,"falls":1,"fitness_mean":-2.5494576748373747}"#,
    ),
    (
        "k1",
        r#"{"trials":4,"x_mean":15.482201037740298,"x_sd":0.09721172144169675,"y_abs_mean":0.6797017580353188,"y_abs_sd":0.4823227183939588,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":16.80249927970498}"#,
    ),
    (
        "k1-open",
        r#"{"trials":4,"x_mean":12.793892364901957,"x_sd":0.17618197590497736,"y_abs_mean":1.3587794129762791,"y_abs_sd":1.0262526553379052,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":13.43511295192568}"#,
    ),
    (
        "robonova-60",
        r#"{"trials":4,"x_mean":4.4913968998593,"x_sd":0.5065508831921002,"y_abs_mean":1.217927667977356,"y_abs_sd":1.015083178250822,"time_mean":20.0,"time_sd":0.0,"falls":0,"fitness_mean":5.273469231881943}"#,
    ),
];

#[test]
fn the_learned_walks_evaluate_to_the_pinned_digits() {
    for (name, want) in PINNED {
        let (robot, extra): (&str, &[&str]) = match name {
            "robonova-60" => (
                "robonova",
                &["--seed", "2", "--scale", "0.6", "--randomize"],
            ),
            "robonova-open" => ("robonova", &["--seed", "1"]),
            "t1-open" => ("t1", &["--seed", "1"]),
            "k1-open" => ("k1", &["--seed", "1"]),
            r => (r, &["--seed", "1"]),
        };
        let gait = if name == "robonova-60" {
            "learned:robonova-open".to_string()
        } else {
            format!("learned:{name}")
        };
        let mut args = vec![
            "evaluate", "--robot", robot, "--gait", &gait, "--trials", "4", "--json",
        ];
        args.extend_from_slice(extra);
        let got = ok(&args);
        assert_eq!(got.trim(), want, "{name}");
    }
}

const TINY: [&str; 12] = [
    "--evals",
    "20",
    "--runs",
    "1",
    "--report-trials",
    "0",
    "--seed",
    "3",
    "--algo",
    "cmaes",
    "--model",
    "am",
];

#[test]
fn a_runs_config_json_reproduces_it_bit_for_bit_and_so_does_a_toml_config() {
    let dir = tmp("roundtrip");
    let first = dir.join("flags");
    let mut args = vec![
        "optimize",
        "--out",
        first.to_str().unwrap(),
        "--ramp-steps",
        "4",
    ];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(&["--no-push", "--select", "2", "--select-trials", "2"]);
    ok(&args);
    let again = dir.join("again");
    ok(&[
        "optimize",
        "--config",
        first.join("config.json").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    for f in ["history.csv", "selection.csv"] {
        assert_eq!(read(&first.join(f)), read(&again.join(f)), "{f}");
    }
    let params = |d: &Path| {
        let g: serde_json::Value =
            serde_json::from_str(&read(&d.join("selected_gait.json"))).unwrap();
        g["parameters"].clone()
    };
    assert_eq!(params(&first), params(&again));

    // The same run written by hand as TOML.
    let toml = dir.join("run.toml");
    std::fs::write(
        &toml,
        "robot = \"robonova\"\nevals = 20\nruns = 1\nseed = 3\nreport_trials = 0\n\
         [walk]\nmodel = \"am\"\nramp_steps = 4\n[optimizer]\nalgo = \"cmaes\"\n\
         [protocol]\nno_push = true\n[selection]\ncandidates = 2\ntrials = 2\n",
    )
    .unwrap();
    let by_hand = dir.join("toml");
    ok(&[
        "optimize",
        "--config",
        toml.to_str().unwrap(),
        "--out",
        by_hand.to_str().unwrap(),
    ]);
    assert_eq!(
        read(&first.join("history.csv")),
        read(&by_hand.join("history.csv"))
    );

    // A config file with a misspelt field: one line naming the file and the field's path.
    std::fs::write(&toml, "[walk]\nmodel = \"am\"\nkne = \"smooth\"\n").unwrap();
    let o = tfswalk(&["optimize", "--config", toml.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !err.contains("panicked"), "{err}");
    assert!(
        err.contains("run.toml") && err.contains("walk") && err.contains("kne"),
        "{err}"
    );
    // Flags that describe the run cannot be mixed with --config.
    let o = tfswalk(&[
        "optimize",
        "--config",
        toml.to_str().unwrap(),
        "--evals",
        "5",
    ]);
    assert!(!o.status.success());
}

#[test]
fn a_search_space_file_bounds_the_search_and_bad_ones_are_named() {
    let dir = tmp("space");
    let space = dir.join("slow.toml");
    std::fs::write(&space, "T = [0.5, 0.6]\n").unwrap();
    let run = dir.join("run");
    let mut args = vec![
        "optimize",
        "--space",
        space.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ];
    args.extend_from_slice(&TINY);
    ok(&args);
    let history = read(&run.join("history.csv"));
    let header: Vec<&str> = history.lines().next().unwrap().split(',').collect();
    let t = header.iter().position(|h| *h == "T").unwrap();
    for row in history.lines().skip(1) {
        let v: f64 = row.split(',').nth(t).unwrap().parse().unwrap();
        assert!((0.5..=0.6).contains(&v), "{row}");
    }
    let protocol: serde_json::Value =
        serde_json::from_str(&read(&run.join("protocol.json"))).unwrap();
    assert_eq!(protocol["search_space"]["name"], "slow");
    std::fs::write(&space, "T = [0.6, 0.5]\n").unwrap();
    let o = tfswalk(&[
        "optimize",
        "--space",
        space.to_str().unwrap(),
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("slow.toml") && err.contains("'T'"),
        "{err}"
    );
}

#[test]
fn pso_evaluates_a_start_walk_first() {
    let dir = tmp("pso-init");
    let run = dir.join("run");
    ok(&[
        "optimize",
        "--algo",
        "pso",
        "--model",
        "am",
        "--evals",
        "20",
        "--runs",
        "1",
        "--report-trials",
        "0",
        "--init",
        "learned:robonova-open",
        "--knee",
        "smooth",
        "--ramp-steps",
        "6",
        "--out",
        run.to_str().unwrap(),
    ]);
    let best: serde_json::Value = serde_json::from_str(&read(&run.join("best_gait.json"))).unwrap();
    let learned: serde_json::Value = serde_json::from_str(&read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/robonova/learned-open.json"),
    ))
    .unwrap();
    // One generation of 19 random particles beside it finds no walk as good as the learned one:
    // the best after it is the injected start walk, parameter for parameter.
    assert_eq!(best["parameters"], learned["parameters"]);
    assert!(
        best["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains("--init learned:robonova-open")
    );
}

#[test]
fn a_stopping_rule_ends_a_run_before_its_budget() {
    let dir = tmp("stop");
    let run = dir.join("run");
    let mut args = vec!["optimize", "--out", run.to_str().unwrap(), "--json"];
    args.extend_from_slice(&TINY[2..]);
    args.extend_from_slice(&["--evals", "1000", "--max-generations", "2"]);
    let out = ok(&args);
    let summary: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(summary["stop_reason"], "max_generations");
    assert_eq!(summary["interrupted"], false);
    // CMA-ES on the AM walk: λ = 4 + ⌊3 ln 9⌋ = 10 per generation.
    assert_eq!(summary["evaluations"], 20);
}

#[test]
fn classic_cmaes_reproduces_the_runs_before_active_cmaes_became_the_default() {
    // `tfswalk optimize --robot robonova --model am --algo cmaes --evals 60 --runs 1 --seed 5`
    // with the binary of commit ca2de43 (before active CMA-ES): best fitness -49.85042211835873.
    let dir = tmp("classic");
    let run = dir.join("run");
    let out = ok(&[
        "optimize",
        "--algo",
        "cmaes",
        "--cmaes-update",
        "classic",
        "--model",
        "am",
        "--evals",
        "60",
        "--runs",
        "1",
        "--seed",
        "5",
        "--report-trials",
        "0",
        "--json",
        "--out",
        run.to_str().unwrap(),
    ]);
    let summary: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(summary["best_fitness"], -49.85042211835873);
    let g: serde_json::Value = serde_json::from_str(&read(&run.join("best_gait.json"))).unwrap();
    assert!(
        g["provenance"]["command"]
            .as_str()
            .unwrap()
            .contains("--cmaes-update classic")
    );
}

#[test]
fn optim_bench_reports_medians_over_seeds() {
    let out = ok(&[
        "optim",
        "bench",
        "--function",
        "rotated-ellipsoid",
        "--dim",
        "4",
        "--algo",
        "cmaes",
        "--seeds",
        "3",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["seeds"], 3);
    assert_eq!(v["per_seed_evals_to_1e-8"].as_array().unwrap().len(), 3);
    assert_eq!(v["reached"], 3);
    let o = tfswalk(&[
        "optim",
        "bench",
        "--function",
        "sphere",
        "--algo",
        "pso",
        "--ipop",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--ipop"), "{err}");
}

#[test]
fn uh_cmaes_and_a_racing_selection_run_from_the_command_line_and_are_recorded() {
    let dir = tmp("uh");
    let run = dir.join("run");
    let out = ok(&[
        "optimize",
        "--algo",
        "cmaes",
        "--noise-handling",
        "uh",
        "--max-evaluations",
        "3",
        "--ipop",
        "--initial-design",
        "8",
        "--model",
        "am",
        "--evals",
        "40",
        "--runs",
        "1",
        "--seed",
        "2",
        "--report-trials",
        "0",
        "--select",
        "3",
        "--select-trials",
        "12",
        "--json",
        "--out",
        run.to_str().unwrap(),
    ]);
    let summary: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    // 10 samples + 2 or 3 re-evaluations a generation: the budget is spent in whole generations.
    assert!(summary["evaluations"].as_u64().unwrap() >= 40);
    let config: serde_json::Value = serde_json::from_str(&read(&run.join("config.json"))).unwrap();
    assert_eq!(config["optimizer"]["noise_handling"], "uh");
    assert_eq!(config["optimizer"]["max_evaluations"], 3);
    assert_eq!(config["optimizer"]["initial_design"], 8);
    assert_eq!(config["selection"]["method"], "racing");
    // The initial design is the first generation: 8 walks, once each.
    let history = read(&run.join("history.csv"));
    let first = history.lines().nth(1).unwrap();
    assert!(first.starts_with("1,8,"), "{first}");
    let g: serde_json::Value =
        serde_json::from_str(&read(&run.join("selected_gait.json"))).unwrap();
    assert_eq!(g["provenance"]["selection"]["method"], "racing");
    let command = g["provenance"]["command"].as_str().unwrap();
    assert!(
        command.contains("--ipop --initial-design 8 --noise-handling uh --max-evaluations 3"),
        "{command}"
    );
    // Racing: every candidate ran between 10 and 12 trials.
    for row in read(&run.join("selection.csv")).lines().skip(1) {
        let trials: usize = row.split(',').nth(1).unwrap().parse().unwrap();
        assert!((10..=12).contains(&trials), "{row}");
    }
    // The race of 2026-12-16 by name, recorded in the pick's provenance command.
    let se = dir.join("se");
    let mut args: Vec<&str> = "optimize --algo cmaes --model am --evals 10 --runs 1 \
        --report-trials 0 --select 2 --select-trials 10 --select-method racing-se --json --out"
        .split_whitespace()
        .collect();
    args.push(se.to_str().unwrap());
    ok(&args);
    let g: serde_json::Value = serde_json::from_str(&read(&se.join("selected_gait.json"))).unwrap();
    assert_eq!(g["provenance"]["selection"]["method"], "racing-se");
    let command = g["provenance"]["command"].as_str().unwrap();
    assert!(command.ends_with("--select-method racing-se"), "{command}");
    let o = tfswalk(&["optimize", "--select", "2", "--select-method", "fastest"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected racing, racing-se or fixed"));
    let o = tfswalk(&[
        "optimize",
        "--algo",
        "cmaes",
        "--initial-design",
        "8",
        "--init",
        "learned:robonova",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("give one"));
    for flags in [["--noise-handling", "uh"], ["--initial-design", "8"]] {
        let o = tfswalk(&["optimize", "--algo", "pso", flags[0], flags[1]]);
        assert!(!o.status.success());
        assert!(String::from_utf8_lossy(&o.stderr).contains("CMA-ES"));
    }
}
