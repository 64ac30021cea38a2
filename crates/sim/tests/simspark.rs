//! The Nao against the real SimSpark's measurements (data/simspark/): its actuation reproduces the
//! recorded airborne step responses (actuator and delay alone), and the one-cycle command delay
//! is what makes it do so.

use sim::Robot;
use sim::simspark::{Log, ReplayMode, compare, replay};
use std::path::PathBuf;

fn log(name: &str) -> Log {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/simspark")
        .join(name);
    Log::read(&path).unwrap()
}

/// The bundled Nao with another `command_delay`.
fn nao_with_delay(delay: u32) -> Robot {
    let nao = Robot::load("nao").unwrap();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let text = std::fs::read_to_string(&dir).unwrap();
    assert!(text.contains("command_delay = 1"));
    let text = text.replace("command_delay = 1", &format!("command_delay = {delay}"));
    Robot::from_description(&text, nao.model.clone(), &dir.display().to_string()).unwrap()
}

#[test]
fn airborne_steps_match_simspark_within_two_hundredths_of_a_radian() {
    let nao = Robot::load("nao").unwrap();
    for k in ["K12", "K25"] {
        for joint in ["left_knee", "left_hip_pitch", "left_ankle_pitch"] {
            let l = log(&format!("step_airborne_{k}_{joint}.csv"));
            let r = replay(&nao, &l, ReplayMode::Loop, None).unwrap();
            let c = compare(&l, &r);
            assert!(c.joint_rms < 0.02, "{}: RMS {}", c.log, c.joint_rms);
            let [theirs, ours] = c.step.expect("a step response");
            // K = 25 overshoots by about 20 % there, K = 12 not at all; so here.
            assert!(
                (theirs.overshoot_pct - ours.overshoot_pct).abs() < 5.0,
                "{}: overshoot SimSpark {} %, ours {} %",
                c.log,
                theirs.overshoot_pct,
                ours.overshoot_pct
            );
            let gain: f64 = k[1..].parse().unwrap();
            assert!((c.gain - gain).abs() < 0.5, "the log's gain {}", c.gain);
        }
    }
}

#[test]
fn the_replayed_smooth_knee_walk_stays_up_its_twenty_seconds_with_the_undriven_joints_held() {
    // SimSpark's smooth-knee CM walk (K = 12) walked 20 s there; replayed with our loop on its
    // targets and the joints it leaves at v = 0 held by the loop, ours walks it too, along
    // SimSpark's path; with those joints at v = 0 (`loop`) our motors yield under load and it
    // falls. The printed-knee walk falls in both, as in SimSpark.
    let nao = Robot::load("nao").unwrap();
    let smooth = log("walk_cm_smooth_K12.csv");
    let r = replay(&nao, &smooth, ReplayMode::Hold, None).unwrap();
    let c = compare(&smooth, &r);
    assert!(c.fell_at.is_none(), "fell at {:?}", c.fell_at);
    assert!(r.samples.len() as f64 * 0.02 > 19.0);
    assert!(c.path_rms < 1.0, "path RMS {} m", c.path_rms);
    assert!(c.height_rms < 0.03, "height RMS {} m", c.height_rms);
    assert!(c.joint_rms < 0.05, "joint RMS {}", c.joint_rms);
    let c = compare(
        &smooth,
        &replay(&nao, &smooth, ReplayMode::Loop, None).unwrap(),
    );
    assert!(c.fell_at.is_some());
    let printed = log("walk_cm_paper_K25.csv");
    for mode in [ReplayMode::Loop, ReplayMode::Hold] {
        let c = compare(&printed, &replay(&nao, &printed, mode, None).unwrap());
        let t = c.fell_at.expect("the printed knee falls");
        assert!(t < 3.0, "{mode:?}: fell at {t} s");
    }
}

#[test]
fn the_command_delay_is_the_measured_one_cycle() {
    // The logged velocities, played open loop: with one cycle of delay the knee follows SimSpark's;
    // without it, every move comes a cycle early.
    let l = log("step_airborne_K12_left_knee.csv");
    let rms = |delay| {
        let r = replay(&nao_with_delay(delay), &l, ReplayMode::Open, None).unwrap();
        compare(&l, &r).joint_rms
    };
    let (one, none) = (rms(1), rms(0));
    assert!(one < 0.01, "delay 1: RMS {one}");
    assert!(none > 2.0 * one, "delay 0: RMS {none} (delay 1: {one})");
}

#[test]
fn a_log_that_does_not_fit_gets_a_clear_error() {
    let l = log("step_airborne_K12_left_knee.csv");
    let robonova = Robot::load("robonova").unwrap();
    let e = replay(&robonova, &l, ReplayMode::Loop, None).unwrap_err();
    assert!(e.0.contains("velocity_loop servo"), "{e}");
    let e = Log::parse("cycle,t_sim\n", "x.csv").unwrap_err();
    assert!(e.0.starts_with("x.csv: no column"), "{e}");
}

#[test]
fn a_bad_command_delay_or_motor_force_is_refused_naming_the_field() {
    let nao = Robot::load("nao").unwrap();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, field) in [
        ("command_delay = 1", "command_delay = 11", "command_delay"),
        ("max_force = 10.0", "max_force = -1.0", "servo"),
    ] {
        let bad = text.replace(from, to);
        let e = Robot::from_description(&bad, nao.model.clone(), "nao.toml")
            .err()
            .expect("refused");
        assert!(
            e.to_string().starts_with(&format!("nao.toml: {field}")),
            "{e}"
        );
    }
}
