//! Seeded noise: every random draw of a run comes from a ChaCha8 stream derived from the seed, the
//! candidate's index and the run's index (never from the worker), so results are bit-identical for
//! any thread count and order. Noise makes runs differ as a real simulator's do; domain
//! randomization (optional) varies the robot itself for transfer.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The generator of run `run` of candidate `candidate` under `seed`.
pub fn stream(seed: u64, candidate: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((candidate << 20) | (run & 0xF_FFFF));
    rng
}

/// Evaluation noise (on by default): small, so that a good walk is judged fairly, but enough that
/// a walk which only works from one exact state is found out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseConfig {
    /// Initial position jitter, uniform ±this (m) in x and y.
    pub pose_xy: f64,
    /// Initial heading jitter, uniform ±this (degrees).
    pub yaw_deg: f64,
    /// Gaussian noise added to every joint target each control period, standard deviation (rad).
    pub actuator_sd: f64,
    /// Mean number of random pushes on the torso per second of walking.
    pub push_rate: f64,
    /// Peak push force as a fraction of the robot's weight (random horizontal direction).
    pub push_force: f64,
    /// Push duration (s).
    pub push_duration: f64,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        NoiseConfig {
            pose_xy: 0.01,
            yaw_deg: 2.0,
            actuator_sd: 0.01,
            push_rate: 0.2,
            push_force: 0.1,
            push_duration: 0.1,
        }
    }
}

impl NoiseConfig {
    /// No noise at all (a deterministic run).
    pub fn none() -> NoiseConfig {
        NoiseConfig {
            pose_xy: 0.0,
            yaw_deg: 0.0,
            actuator_sd: 0.0,
            push_rate: 0.0,
            push_force: 0.0,
            push_duration: 0.0,
        }
    }
}

/// Domain randomization for transfer (off by default). Each range is `[lo, hi]`, drawn uniformly
/// once per run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DomainRandomization {
    /// Scale of every geom's sliding friction.
    pub friction: [f64; 2],
    /// Scale of every body's mass (one factor per body).
    pub mass: [f64; 2],
    /// Shift of every body's centre of mass, uniform ±this (m) per axis.
    pub com_shift: f64,
    /// Scale of every actuator's strength (position kp and force limit).
    pub servo_strength: [f64; 2],
    /// Scale of the servo speed limit.
    pub servo_speed: [f64; 2],
    /// Control latency, whole control periods, uniform in [0, this].
    pub latency_periods: u32,
    /// Constant per-joint offset (calibration error), uniform ±this (rad).
    pub joint_offset: f64,
    /// Backlash: a per-joint dead zone, uniform in [0, this] (rad), added to the servo deadband.
    pub backlash: f64,
}

impl Default for DomainRandomization {
    fn default() -> Self {
        DomainRandomization {
            friction: [0.7, 1.3],
            mass: [0.9, 1.1],
            com_shift: 0.003,
            servo_strength: [0.8, 1.2],
            servo_speed: [0.8, 1.1],
            latency_periods: 1,
            joint_offset: 0.02,
            backlash: 0.01,
        }
    }
}

/// A uniform draw from [lo, hi).
pub fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    use rand::RngExt;
    lo + rng.random::<f64>() * (hi - lo)
}
