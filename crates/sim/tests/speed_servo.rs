//! The speed servo on the robot: a walk commanded slower than its own speed shortens its stride
//! until it walks the commanded speed.
use sim::episode::run_episode;
use sim::mujoco_rs::prelude::MjData;
use sim::plant::MujocoPlant;
use sim::{ExperimentConfig, NoiseConfig, Robot, Trajectory};

/// The torso's speed (m/s) along x between 6 and 10 s of walking, noise off.
fn late_speed(robot: &Robot, gait: &gait::Gait) -> f64 {
    let cfg = ExperimentConfig {
        walk_s: 10.0,
        noise: NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut plant = MujocoPlant::new(robot, &mut data, &cfg, None);
    let mut rng = sim::noise::stream(1, 0, 0);
    let mut log = Trajectory::default();
    let Ok(r) = run_episode(&mut plant, robot, gait, &cfg, &mut rng, Some(&mut log));
    assert!(!r.fell, "{r:?}");
    let at = |s: f64| {
        let i = log.t.iter().position(|t| *t >= cfg.settle_s + s).unwrap();
        log.torso[i][0]
    };
    (at(10.0) - at(6.0)) / 4.0
}

#[test]
fn a_commanded_speed_below_the_walks_own_is_kept() {
    let robot = Robot::load("robonova").unwrap();
    let open = gait::preset("learned:robonova-open").unwrap().gait();
    let own = late_speed(&robot, &open);
    let mut servo = open;
    let speed = 0.75 * own;
    servo.pace = Some(gait::SpeedServo {
        speed,
        gain: 0.5,
        ..Default::default()
    });
    let got = late_speed(&robot, &servo);
    assert!(
        (got - speed).abs() < 0.05 * own,
        "own {own:.3} m/s, commanded {speed:.3}, walked {got:.3}"
    );
}
