//! Step timing on the robot: the soles' heights each plant perceives, the touchdowns they give on
//! the walking robots, and the clock's answer to a push — a push from behind makes the feet land
//! early and the clock gain, one from the front late and the clock lose. A gain of 0 plays the
//! walk bit for bit as without the option.
use sim::episode::{Recorded, Sensed, run_episode};
use sim::experiment::ScheduledPush;
use sim::mujoco_rs::prelude::MjData;
use sim::plant::MujocoPlant;
use sim::{ExperimentConfig, NoiseConfig, Robot};

/// One run of `gait` on `robot` (noise off) for `walk_s` s, pushed at 1.5 s of walking with
/// `impulse` N·s from `direction_deg` when given: the targets, the perceptions and whether it
/// fell.
fn run(
    robot: &Robot,
    gait: &gait::Gait,
    walk_s: f64,
    push: Option<(f64, f64)>,
) -> (Vec<Vec<f64>>, Vec<Sensed>, bool) {
    let cfg = ExperimentConfig {
        walk_s,
        noise: NoiseConfig::none(),
        push: push.map(|(impulse, direction_deg)| ScheduledPush {
            at: 1.5,
            impulse,
            direction_deg,
            duration: 0.1,
        }),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut plant = Recorded::new(MujocoPlant::new(robot, &mut data, &cfg, None));
    let mut rng = sim::noise::stream(1, 0, 0);
    let Ok(r) = run_episode(&mut plant, robot, gait, &cfg, &mut rng, None);
    (plant.targets, plant.sensed, r.fell)
}

/// The touchdowns (walk time, correction) a clock for `gait` hears from `sensed` — the same
/// sequence the walk's own clock heard.
fn touchdowns(robot: &Robot, gait: &gait::Gait, sensed: &[Sensed]) -> Vec<(f64, f64)> {
    let period = robot.spec.control_period;
    let settle = (ExperimentConfig::default().settle_s / period).round() as usize;
    let timing = gait.timing.expect("step timing on");
    sim::episode::touchdowns(gait, timing, sensed, settle, period)
        .into_iter()
        .map(|(t, d)| (t, d.correction))
        .collect()
}

fn with_timing(name: &str, gain: f64) -> gait::Gait {
    let mut g = gait::preset(name).unwrap().gait();
    g.timing = Some(gait::StepTiming {
        gain,
        ..Default::default()
    });
    g
}

#[test]
fn each_foot_lands_once_a_period_on_the_walking_robots() {
    for robot in ["robonova", "t1", "nao"] {
        let r = Robot::load(robot).unwrap();
        let g = with_timing(&format!("learned:{robot}"), 0.0);
        let (_, sensed, fell) = run(&r, &g, 4.0, None);
        assert!(!fell);
        let n = touchdowns(&r, &g, &sensed).len() as f64;
        let expected = 2.0 * 4.0 / g.period();
        assert!(
            (n - expected).abs() <= 3.0,
            "{robot}: {n} touchdowns in 4 s, {expected:.1} steps"
        );
    }
}

#[test]
fn the_soles_from_the_perceived_pose_are_the_simulations() {
    // The league session computes the soles from the perceived torso pose and joint angles by
    // forward kinematics; on the same pose that is the simulation's own.
    let r = Robot::load("t1").unwrap();
    let g = gait::preset("learned:t1").unwrap().gait();
    let cfg = ExperimentConfig {
        walk_s: 1.3,
        noise: NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&r.model);
    let mut plant = Recorded::new(MujocoPlant::new(&r, &mut data, &cfg, None));
    let mut rng = sim::noise::stream(1, 0, 0);
    let Ok(_) = run_episode(&mut plant, &r, &g, &cfg, &mut rng, None);
    let all = std::mem::take(&mut plant.sensed);
    drop(plant);
    // The simulation's pose now (its body poses brought up to its joint state).
    data.forward_kinematics();
    let (pos, quat) = (data.xpos()[r.torso], data.xquat()[r.torso]);
    let qpos = data.qpos().to_vec();
    let mut scratch = MjData::new(&r.model);
    r.set_pose(&mut scratch, pos, quat, |joint| {
        r.actuated
            .iter()
            .find(|a| a.joint == joint)
            .map(|a| qpos[a.qpos])
    });
    let last = all.last().unwrap();
    for (k, f) in r.feet.iter().enumerate() {
        let (ours, sim) = (scratch.xpos()[*f][2], data.xpos()[*f][2]);
        assert!((ours - sim).abs() < 1e-9, "sole {k}: {ours} vs {sim}");
        // The plant's last perception: the same, one physics step (2 ms) earlier.
        assert!((last.soles[k] - sim).abs() < 3e-3);
    }
    // Mid-walk one sole is well above the other at some point of a period.
    let lift = all
        .iter()
        .map(|s| (s.soles[0] - s.soles[1]).abs())
        .fold(0.0, f64::max);
    assert!(lift > 0.02, "{lift}");
}

#[test]
fn a_push_from_behind_advances_the_clock_and_one_from_the_front_holds_it_back() {
    let r = Robot::load("robonova").unwrap();
    let g = with_timing("learned:robonova-open", 1.0);
    // The corrections of the four touchdowns from the push on.
    let after = |push: Option<(f64, f64)>| {
        let (_, sensed, fell) = run(&r, &g, 2.5, push);
        assert!(!fell, "{push:?}");
        let t = touchdowns(&r, &g, &sensed);
        t.iter()
            .filter(|(t, _)| *t >= 1.5)
            .take(4)
            .map(|(_, c)| c)
            .sum::<f64>()
    };
    let none = after(None);
    let behind = after(Some((0.3, 0.0)));
    let front = after(Some((0.3, 180.0)));
    assert!(behind > none + 0.005, "behind {behind} none {none}");
    assert!(front < none - 0.005, "front {front} none {none}");
}

#[test]
fn gain_zero_plays_the_walk_bit_for_bit() {
    let r = Robot::load("robonova").unwrap();
    let open = gait::preset("learned:robonova-open").unwrap().gait();
    let (a, _, _) = run(&r, &open, 2.0, None);
    let (b, _, _) = run(&r, &with_timing("learned:robonova-open", 0.0), 2.0, None);
    assert_eq!(a, b);
    let (c, _, _) = run(&r, &with_timing("learned:robonova-open", 1.0), 2.0, None);
    assert_ne!(a, c);
}
