//! Filming a trial: the scene, the frames, and rebuilding a pose from the torso and joint angles
//! alone (what the league client perceives).

use sim::film::Scene;
use sim::mujoco_rs::prelude::*;
use sim::{Evaluator, ExperimentConfig, Robot};
use std::sync::Arc;

#[test]
fn a_filmed_trial_is_the_unfilmed_trial() {
    let robot = Arc::new(Robot::load("robonova").unwrap());
    let walk = gait::preset("learned:robonova-open").unwrap().gait();
    let cfg = ExperimentConfig {
        walk_s: 2.0,
        ..ExperimentConfig::default()
    };
    let ev = Evaluator::new(robot.clone(), cfg.randomized(), 1);
    let scene = Scene::of(&robot.model, robot.torso);
    let (filmed, traj, film) = ev.film(
        &scene,
        &walk,
        3,
        0,
        1,
        sim::film::frame_every(robot.spec.control_period, 30.0),
    );
    let plain = ev.trials(&walk, 2, 3, 0);
    assert_eq!(
        filmed, plain[1].0,
        "filming changes nothing, randomized or not"
    );
    assert_eq!(traj.torso, plain[1].1.torso);
    let nb = scene.bodies.len();
    assert_eq!(scene.bodies[0].0, robot.torso);
    assert_eq!(film.poses.len(), film.frames() * nb * 7);
    assert_eq!(
        film.qpos.len(),
        film.frames() * robot.model.ffi().nq as usize
    );
    // The last frame is the trial's end: the trajectory's last torso pose.
    let last = &film.poses[(film.frames() - 1) * nb * 7..][..7];
    let end = traj.torso.last().unwrap();
    for k in 0..7 {
        assert!(
            (f64::from(last[k]) - end[k]).abs() < 1e-6,
            "{k}: {} vs {}",
            last[k],
            end[k]
        );
    }
}

#[test]
fn a_pose_is_rebuilt_from_the_torso_and_the_joint_angles() {
    for name in ["robonova", "nao"] {
        let robot = Robot::load(name).unwrap();
        let model = &robot.model;
        let mut data = MjData::new(model);
        // A walk's pose some way into a trial.
        let walk = gait::preset(&format!("learned:{name}")).unwrap().gait();
        robot.place(&mut data, 0.3, -0.2, 0.4);
        data.forward();
        let mut targets = vec![0.0; robot.actuated.len()];
        for tick in 0..150 {
            robot.model_targets(
                &walk.command(&robot.rest_gait(), 1.5 + tick as f64 * 0.01),
                &mut targets,
            );
            for (a, t) in robot.actuated.iter().zip(&targets) {
                data.ctrl_mut()[a.actuator] = *t;
            }
            data.step();
        }
        data.forward();
        let (pos, quat) = (data.xpos()[robot.torso], data.xquat()[robot.torso]);
        let qpos = data.qpos().to_vec();
        let joints: Vec<(String, usize)> = (0..model.ffi().njnt as usize)
            .filter_map(|j| {
                let n = model.id_to_name(MjtObjBase::mjOBJ_JOINT, j)?;
                Some((n.to_string(), model.jnt_qposadr()[j] as usize))
            })
            .collect();
        let mut rebuilt = MjData::new(model);
        robot.set_pose(&mut rebuilt, pos, quat, |joint| {
            joints
                .iter()
                .find(|(n, _)| n == joint)
                .map(|(_, adr)| qpos[*adr])
        });
        for b in 1..model.ffi().nbody as usize {
            for k in 0..3 {
                let (got, want) = (rebuilt.xpos()[b][k], data.xpos()[b][k]);
                assert!(
                    (got - want).abs() < 1e-9,
                    "{name} body {b}: {got} vs {want}"
                );
            }
        }
    }
}
