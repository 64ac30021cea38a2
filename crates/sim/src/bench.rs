//! Throughput measurements for `tfswalk bench`: a bare `mj_step` loop against the full evaluator on
//! the same model, and evaluations per second with one and with all threads.

use crate::batch::Evaluator;
use crate::experiment::ExperimentConfig;
use crate::robot::Robot;
use gait::Gait;
use mujoco_rs::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Simulated seconds per wall second of a bare `mj_step` loop (one thread), the robot holding
/// `gait`'s initial posture with constant controls, for `sim_seconds` of simulated time.
pub fn bare_step_rate(robot: &Robot, gait: &Gait, sim_seconds: f64) -> f64 {
    let mut data = MjData::new(&robot.model);
    robot.place(&mut data, 0.0, 0.0, 0.0);
    let mut ctrl = vec![0.0; robot.actuated.len()];
    robot.model_targets(&gait.initial_posture(), &mut ctrl);
    let data_ctrl = data.ctrl_mut();
    for (a, c) in robot.actuated.iter().zip(&ctrl) {
        data_ctrl[a.actuator] = *c;
    }
    let dt = robot.model.opt().timestep;
    let steps = (sim_seconds / dt) as usize;
    let t0 = Instant::now();
    for _ in 0..steps {
        data.step();
    }
    steps as f64 * dt / t0.elapsed().as_secs_f64()
}

/// Simulated seconds per wall second of the full evaluator (one thread, noise off so that it
/// simulates the same motion as the bare loop) running `gait` for `runs` whole runs.
pub fn evaluator_rate(robot: Arc<Robot>, gait: &Gait, runs: usize) -> f64 {
    let cfg = ExperimentConfig {
        runs,
        noise: crate::NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let per_run = cfg.settle_s + cfg.walk_s;
    let ev = Evaluator::new(robot, cfg, 1);
    let t0 = Instant::now();
    let e = ev.evaluate_batch(std::slice::from_ref(gait), 1, 0);
    let wall = t0.elapsed().as_secs_f64();
    let simulated: f64 = e[0]
        .runs
        .iter()
        .map(|r| {
            if r.unstable || r.fell {
                r.time
            } else {
                per_run
            }
        })
        .sum();
    simulated / wall
}

/// Evaluations (of `runs` runs each) per wall second over a batch of `batch` copies of `gait`.
pub fn evals_per_second(robot: Arc<Robot>, gait: &Gait, batch: usize, threads: usize) -> f64 {
    let ev = Evaluator::new(robot, ExperimentConfig::default(), threads);
    let gaits = vec![*gait; batch];
    let t0 = Instant::now();
    ev.evaluate_batch(&gaits, 1, 0);
    batch as f64 / t0.elapsed().as_secs_f64()
}
