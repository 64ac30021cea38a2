//! Throughput measurements for `tfswalk bench`: a bare `mj_step` loop against the full evaluator on
//! the same model, and evaluations per second with one and with all threads.

use crate::batch::Evaluator;
use crate::experiment::ExperimentConfig;
use crate::robot::Robot;
use gait::Gait;
use mujoco_rs::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Simulated seconds per second of (a) a bare `mj_step` loop and (b) the full evaluator, one
/// thread, on exactly the same motion.
#[derive(Debug, Clone, Copy)]
pub struct Throughput {
    /// Bare loop: the controls the evaluator applied, replayed through `mj_step` alone.
    pub bare: f64,
    /// The evaluator (servo model, targets, fall rule, logging off, noise off).
    pub evaluator: f64,
}

/// Measures [`Throughput`]: records the controls of one evaluator run of `gait` (noise off), then
/// times `runs` evaluator runs and `runs` bare replays of those controls (each placed the same
/// way and stepped the same number of times), `repeats` times alternately, keeping the fastest of
/// each — so the two loops simulate identical states and differ only in the evaluator's own work.
pub fn throughput(robot: Arc<Robot>, gait: &Gait, runs: usize, repeats: usize) -> Throughput {
    let cfg = ExperimentConfig {
        runs,
        noise: crate::NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut log = crate::Trajectory::default();
    let mut rng = crate::noise::stream(1, 0, 0);
    crate::experiment::run_once(
        &robot,
        &mut data,
        gait,
        &cfg,
        &mut rng,
        None,
        Some(&mut log),
    );
    let ticks = log.ctrl.len();
    let simulated = (runs * ticks * robot.control_steps) as f64 * robot.model.opt().timestep;
    let ev = Evaluator::new(robot.clone(), cfg, 1);
    let (mut best_bare, mut best_eval) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        for _ in 0..runs {
            robot.place(&mut data, 0.0, 0.0, 0.0);
            data.forward();
            for ctrl in &log.ctrl {
                data.ctrl_mut().copy_from_slice(ctrl);
                for _ in 0..robot.control_steps {
                    data.step();
                }
            }
        }
        best_bare = best_bare.min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        ev.evaluate_batch(std::slice::from_ref(gait), 1, 0);
        best_eval = best_eval.min(t0.elapsed().as_secs_f64());
    }
    Throughput {
        bare: simulated / best_bare,
        evaluator: simulated / best_eval,
    }
}

/// Evaluations (of `runs` runs each) per wall second over a batch of `batch` copies of `gait`.
pub fn evals_per_second(robot: Arc<Robot>, gait: &Gait, batch: usize, threads: usize) -> f64 {
    let ev = Evaluator::new(robot, ExperimentConfig::default(), threads);
    let gaits = vec![*gait; batch];
    let t0 = Instant::now();
    ev.evaluate_batch(&gaits, 1, 0);
    batch as f64 / t0.elapsed().as_secs_f64()
}
