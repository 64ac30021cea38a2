//! Holding the initial posture: place the robot, move into a gait's initial posture and hold it.

use crate::experiment::{ExperimentConfig, run_once};
use crate::noise::{NoiseConfig, stream};
use crate::robot::Robot;
use gait::Gait;
use mujoco_rs::prelude::*;
use serde::Serialize;

/// What happened while standing.
#[derive(Debug, Clone, Serialize)]
pub struct StandReport {
    /// The robot.
    pub robot: String,
    /// Seconds simulated (settling included).
    pub seconds: f64,
    /// Whether the fall rule fired.
    pub fell: bool,
    /// When it fired (s), if it did.
    pub fall_time: Option<f64>,
    /// Torso height at the start (m).
    pub initial_height: f64,
    /// Torso height at the end (m).
    pub final_height: f64,
    /// Lowest torso height (m).
    pub min_height: f64,
    /// Horizontal drift of the torso (m).
    pub drift: f64,
    /// Whether the evaluation noise was on.
    pub noise: bool,
}

/// Simulates `robot` settling into `gait`'s initial posture and holding it for `seconds` in total.
pub fn stand(robot: &Robot, gait: &Gait, seconds: f64, noise: bool, seed: u64) -> StandReport {
    let mut g = *gait;
    // Zero amplitudes: the walk's initial posture, held.
    g.params = gait.params.scale_amplitudes(0.0);
    let settle = 1.5f64.min(seconds);
    let cfg = ExperimentConfig {
        settle_s: settle,
        walk_s: (seconds - settle).max(0.0),
        runs: 1,
        stayed_threshold: f64::NEG_INFINITY,
        posture_drift: f64::INFINITY,
        noise: if noise {
            NoiseConfig::default()
        } else {
            NoiseConfig::none()
        },
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&robot.model);
    let mut log = crate::Trajectory::default();
    let mut rng = stream(seed, 0, 0);
    let r = run_once(robot, &mut data, &g, &cfg, &mut rng, None, Some(&mut log));
    let heights: Vec<f64> = log.torso.iter().map(|p| p[2]).collect();
    let first = log.torso.first().copied().unwrap_or([0.0; 7]);
    let last = log.torso.last().copied().unwrap_or([0.0; 7]);
    let fell = r.fell || r.unstable;
    StandReport {
        robot: robot.name().to_string(),
        seconds,
        fell,
        fall_time: fell.then(|| log.t.last().copied().unwrap_or(0.0)),
        initial_height: first[2],
        final_height: last[2],
        min_height: heights.iter().copied().fold(f64::INFINITY, f64::min),
        drift: ((last[0] - first[0]).powi(2) + (last[1] - first[1]).powi(2)).sqrt(),
        noise,
    }
}
