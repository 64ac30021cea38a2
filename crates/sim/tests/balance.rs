//! Balance feedback on the robot: a push from behind leans the walking Robonova forward, and the
//! feedback answers by raising both ankle pitch targets (toes down, the restoring direction of the
//! gait conventions); the open-loop walk's targets do not change with the push. A walk without
//! the option plays as before.
use sim::episode::{Recorded, run_episode};
use sim::experiment::ScheduledPush;
use sim::mujoco_rs::prelude::MjData;
use sim::plant::MujocoPlant;
use sim::{ExperimentConfig, NoiseConfig, Robot};

/// The targets of one run of `gait` (noise off), pushed from behind at 1 s when `push`, and the
/// torso's pitch per tick.
fn run(robot: &Robot, gait: &gait::Gait, push: bool) -> (Vec<Vec<f64>>, Vec<f64>) {
    let cfg = ExperimentConfig {
        walk_s: 1.6,
        noise: NoiseConfig::none(),
        push: push.then_some(ScheduledPush {
            at: 1.0,
            impulse: 0.3,
            direction_deg: 0.0,
            duration: 0.1,
        }),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut plant = Recorded::new(MujocoPlant::new(robot, &mut data, &cfg, None));
    let mut rng = sim::noise::stream(1, 0, 0);
    let mut log = sim::Trajectory::default();
    let Ok(r) = run_episode(&mut plant, robot, gait, &cfg, &mut rng, Some(&mut log));
    assert!(!r.fell && !r.unstable, "{r:?}");
    let pitch = log
        .torso
        .iter()
        .map(|p| gait::balance::tilt([p[3], p[4], p[5], p[6]])[1])
        .collect();
    (plant.targets, pitch)
}

#[test]
fn a_push_from_behind_raises_the_ankle_targets_with_feedback_only() {
    let robot = Robot::load("robonova").unwrap();
    let open = gait::preset("learned:robonova-open").unwrap().gait();
    let mut closed = open;
    closed.balance = Some(gait::Balance {
        ankle_pitch: [1.0, 0.0],
        ..Default::default()
    });
    let ankle = |t: &Vec<f64>, j: usize| {
        let link = robot.gait_map[j].unwrap();
        link.to_gait(t[link.index])
    };
    let settle =
        (ExperimentConfig::default().settle_s / robot.spec.control_period).round() as usize;
    let push_tick = settle + (1.0 / robot.spec.control_period).round() as usize;
    // 60 ms into the push: the torso leans further forward than unpushed.
    let k = push_tick + 3;
    let (a, pa) = run(&robot, &closed, true);
    let (b, pb) = run(&robot, &closed, false);
    assert!(pa[k] > pb[k] + 1e-3, "pushed {} unpushed {}", pa[k], pb[k]);
    for j in [2, 8] {
        let d = ankle(&a[k + 1], j) - ankle(&b[k + 1], j);
        assert!(d > 1e-3, "ankle {j}: the feedback raised its target by {d}");
    }
    // Before the push the two runs are the same.
    assert_eq!(a[..push_tick], b[..push_tick]);
    // The open-loop walk's targets ignore the push.
    let (c, pc) = run(&robot, &open, true);
    let (d, pd) = run(&robot, &open, false);
    assert!(
        pc[k] > pd[k] + 1e-3,
        "the push leans the open-loop walk forward too"
    );
    assert_eq!(c, d);
}
