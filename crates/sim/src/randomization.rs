//! Domain randomization, drawn once per run: friction, masses, centres of mass, servo strength and
//! speed, latency, joint offsets and backlash (ranges in [`crate::noise::DomainRandomization`]).

use crate::noise::{DomainRandomization, uniform};
use crate::robot::Robot;
use mujoco_rs::prelude::*;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// One run's draws of the domain randomization.
#[derive(Debug, Clone, PartialEq)]
pub struct DrDraw {
    friction: f64,
    mass: Vec<f64>,
    com: Vec<[f64; 3]>,
    strength: f64,
    /// Speed-limit scale.
    pub speed: f64,
    /// Latency in control periods.
    pub latency: usize,
    /// Per-actuator offset.
    pub offsets: Vec<f64>,
    /// Per-actuator backlash (extra deadband).
    pub backlash: Vec<f64>,
}

impl DrDraw {
    /// Draws one run's randomization.
    pub fn draw(dr: &DomainRandomization, robot: &Robot, rng: &mut ChaCha8Rng) -> DrDraw {
        let nbody = robot.model.ffi().nbody as usize;
        let nu = robot.actuated.len();
        let s = dr.com_shift;
        DrDraw {
            friction: uniform(rng, dr.friction),
            mass: (0..nbody).map(|_| uniform(rng, dr.mass)).collect(),
            com: (0..nbody)
                .map(|_| std::array::from_fn(|_| uniform(rng, [-s, s])))
                .collect(),
            strength: uniform(rng, dr.servo_strength),
            speed: uniform(rng, dr.servo_speed),
            latency: rng.random_range(0..=dr.latency_periods) as usize,
            offsets: (0..nu)
                .map(|_| uniform(rng, [-dr.joint_offset, dr.joint_offset]))
                .collect(),
            backlash: (0..nu).map(|_| uniform(rng, [0.0, dr.backlash])).collect(),
        }
    }

    /// The draw as named numbers, for a trial table beside each trial's outcome: `friction`,
    /// `servo_strength`, `servo_speed` (scales), `latency` (control periods), `mass` (the robot's
    /// total mass scale), `com_shift` (the largest per-body COM shift, m), then
    /// `offset:<joint>` and `backlash:<joint>` (rad) for each actuated joint.
    pub fn columns(&self, robot: &Robot) -> Vec<(String, f64)> {
        let masses = robot.model.body_mass();
        let total: f64 = masses.iter().sum();
        let scaled: f64 = masses.iter().zip(&self.mass).map(|(m, k)| m * k).sum();
        let com = self
            .com
            .iter()
            .flat_map(|c| c.iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        let mut out = vec![
            ("friction".to_string(), self.friction),
            ("servo_strength".to_string(), self.strength),
            ("servo_speed".to_string(), self.speed),
            ("latency".to_string(), self.latency as f64),
            ("mass".to_string(), scaled / total.max(f64::MIN_POSITIVE)),
            ("com_shift".to_string(), com),
        ];
        for (a, v) in robot.actuated.iter().zip(&self.offsets) {
            out.push((format!("offset:{}", a.joint), *v));
        }
        for (a, v) in robot.actuated.iter().zip(&self.backlash) {
            out.push((format!("backlash:{}", a.joint), *v));
        }
        out
    }

    /// A copy of the robot's model with this draw applied.
    pub fn apply(&self, robot: &Robot) -> MjModel {
        let mut m = robot.model.clone();
        for f in m.geom_friction_mut() {
            f[0] *= self.friction;
        }
        for (b, mass) in m.body_mass_mut().iter_mut().enumerate() {
            *mass *= self.mass[b];
        }
        for (b, inertia) in m.body_inertia_mut().iter_mut().enumerate() {
            for v in inertia.iter_mut() {
                *v *= self.mass[b];
            }
        }
        for (b, ipos) in m.body_ipos_mut().iter_mut().enumerate().skip(1) {
            for k in 0..3 {
                ipos[k] += self.com[b][k];
            }
        }
        for fr in m.actuator_forcerange_mut() {
            fr[0] *= self.strength;
            fr[1] *= self.strength;
        }
        // SAFETY: only the gain and bias values are scaled; sizes and addresses are untouched.
        unsafe {
            for g in m.actuator_gainprm_mut() {
                g[0] *= self.strength;
            }
        }
        for b in m.actuator_biasprm_mut() {
            b[1] *= self.strength;
            b[2] *= self.strength;
        }
        m
    }
}
