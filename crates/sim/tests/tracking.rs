//! The tracking fitness on the robot: the heading's RMS drift is measured over the walk and
//! costs `drift_weight` metres per radian, beside the end-of-walk heading error.
use sim::episode::run_episode;
use sim::mujoco_rs::prelude::MjData;
use sim::plant::MujocoPlant;
use sim::tracking::Tracking;
use sim::{ExperimentConfig, NoiseConfig, Robot};

/// One noiseless 6 s run of `gait` on `robot` under `tracking`.
fn run(robot: &Robot, gait: &gait::Gait, tracking: Tracking) -> sim::RunResult {
    let cfg = ExperimentConfig {
        walk_s: 6.0,
        noise: NoiseConfig::none(),
        tracking: Some(tracking),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut plant = MujocoPlant::new(robot, &mut data, &cfg, None);
    let mut rng = sim::noise::stream(1, 0, 0);
    let Ok(r) = run_episode(&mut plant, robot, gait, &cfg, &mut rng, None);
    r
}

#[test]
fn the_heading_drift_is_measured_over_the_walk_and_costs_its_weight() {
    let robot = Robot::load("nao").unwrap();
    let walk = gait::preset("learned:nao").unwrap().gait();
    // Commanded to turn in place, a straight walk's heading falls behind the plan all the way.
    let plain = Tracking::new([0.0, 0.0, 0.3]);
    let weighted = Tracking {
        drift_weight: 2.0,
        ..plain
    };
    let (a, b) = (run(&robot, &walk, plain), run(&robot, &walk, weighted));
    assert!(!a.fell, "{a:?}");
    let (ta, tb) = (a.tracked.unwrap(), b.tracked.unwrap());
    assert_eq!(ta.heading_rms, tb.heading_rms);
    // Its heading falls behind the plan (1.8 rad in 6 s) about linearly, so the RMS is below the
    // end's error (a linear lag's is the end's over √3).
    assert!(
        ta.heading_rms > 0.3 && ta.heading_rms < ta.heading_error,
        "{ta:?}"
    );
    let cost = a.fitness - b.fitness;
    assert!((cost - 2.0 * ta.heading_rms).abs() < 1e-9, "{cost} {ta:?}");
}
