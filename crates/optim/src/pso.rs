//! The paper's PSO (SPEC.md §4): global-best swarm, eq. 7 velocity update with r_p, r_g drawn per
//! dimension, velocity saturation eq. 8 to ±(u − l), and inelastic collisions with the bounds
//! (position clamped onto the bound, velocity multiplied by −ε).

use crate::{BestSoFar, Bounds, Optimizer, sane};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// PSO settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PsoConfig {
    /// Number of particles P.
    pub particles: usize,
    /// Inertia ω.
    pub omega: f64,
    /// Cognitive coefficient φp.
    pub phi_p: f64,
    /// Social coefficient φg.
    pub phi_g: f64,
    /// Restitution coefficient ε of the boundary collisions.
    pub epsilon: f64,
    /// Initial velocities are uniform in ±scale·(u − l). Default 1 (the standard SPSO choice; the
    /// paper does not say).
    pub init_velocity_scale: f64,
}

impl Default for PsoConfig {
    /// The paper's settings (PsoConfig::table2).
    fn default() -> Self {
        PsoConfig::table2()
    }
}

impl PsoConfig {
    /// Table 2 (Robonova-I): P = 20, ω = 0.9, φp = 0.6, φg = 0.8, ε = 0.7.
    pub fn table2() -> PsoConfig {
        PsoConfig {
            particles: 20,
            omega: 0.9,
            phi_p: 0.6,
            phi_g: 0.8,
            epsilon: 0.7,
            init_velocity_scale: 1.0,
        }
    }

    /// Table 8 (3D soccer): P = 200 (as extracted from the paper; uncertain), ω = 0.7, φp = 1.5,
    /// φg = 1.5, ε = 0.8.
    pub fn table8() -> PsoConfig {
        PsoConfig {
            particles: 200,
            omega: 0.7,
            phi_p: 1.5,
            phi_g: 1.5,
            epsilon: 0.8,
            init_velocity_scale: 1.0,
        }
    }
}

/// One particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Particle {
    /// Position x_i.
    pub x: Vec<f64>,
    /// Velocity v_i.
    pub v: Vec<f64>,
    /// Personal best position p_i.
    pub best_x: Vec<f64>,
    /// Personal best fitness.
    pub best_f: f64,
}

/// The swarm, its generator and its global best.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Pso {
    /// Settings.
    pub config: PsoConfig,
    bounds: Bounds,
    rng: ChaCha8Rng,
    /// The particles.
    pub swarm: Vec<Particle>,
    /// The global best g.
    pub global: BestSoFar,
    /// Whether the initial positions have been evaluated (then each ask moves the swarm).
    evaluated_once: bool,
}

impl Pso {
    /// A swarm with uniform initial positions and velocities.
    pub fn new(config: PsoConfig, bounds: Bounds, seed: u64) -> Pso {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dim = bounds.dim();
        let swarm = (0..config.particles.max(1))
            .map(|_| {
                let x: Vec<f64> = (0..dim)
                    .map(|d| bounds.lo[d] + rng.random::<f64>() * bounds.width(d))
                    .collect();
                let v = (0..dim)
                    .map(|d| {
                        config.init_velocity_scale
                            * bounds.width(d)
                            * (2.0 * rng.random::<f64>() - 1.0)
                    })
                    .collect();
                Particle {
                    best_x: x.clone(),
                    x,
                    v,
                    best_f: f64::NEG_INFINITY,
                }
            })
            .collect();
        Pso {
            config,
            bounds,
            rng,
            swarm,
            global: BestSoFar::new(),
            evaluated_once: false,
        }
    }

    /// Checks a state read from a checkpoint: a non-empty swarm whose every vector has the box's
    /// dimension, finite positions inside the box.
    pub fn validate(&self) -> Result<(), String> {
        let d = self.bounds.dim();
        if self.swarm.is_empty() {
            return Err("the PSO swarm is empty".into());
        }
        for (i, p) in self.swarm.iter().enumerate() {
            if p.x.len() != d || p.v.len() != d || p.best_x.len() != d {
                return Err(format!(
                    "particle {i} does not have the search space's {d} dimensions"
                ));
            }
            if !p.x.iter().chain(&p.v).all(|v| v.is_finite()) || !self.bounds.contains(&p.x) {
                return Err(format!(
                    "particle {i} is not a finite point of the search box"
                ));
            }
        }
        Ok(())
    }

    /// Moves every particle one step: eq. 7, eq. 8, then the inelastic boundary collision.
    fn step(&mut self) {
        let c = self.config;
        let g = self
            .global
            .x
            .clone()
            .expect("a global best after the first tell");
        for p in &mut self.swarm {
            for d in 0..self.bounds.dim() {
                let (lo, hi) = (self.bounds.lo[d], self.bounds.hi[d]);
                let rp: f64 = self.rng.random();
                let rg: f64 = self.rng.random();
                let mut v = c.omega * p.v[d]
                    + c.phi_p * rp * (p.best_x[d] - p.x[d])
                    + c.phi_g * rg * (g[d] - p.x[d]);
                let vmax = hi - lo;
                v = v.clamp(-vmax, vmax);
                let mut x = p.x[d] + v;
                if x > hi {
                    x = hi;
                    v *= -c.epsilon;
                } else if x < lo {
                    x = lo;
                    v *= -c.epsilon;
                }
                p.x[d] = x;
                p.v[d] = v;
            }
        }
    }
}

impl Optimizer for Pso {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.evaluated_once {
            self.step();
        }
        self.swarm.iter().map(|p| p.x.clone()).collect()
    }

    /// A told point that is not the particle's position (a caller's injected point) moves the
    /// particle there, keeping its velocity.
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        assert_eq!(fitness.len(), self.swarm.len(), "one fitness per particle");
        assert_eq!(points.len(), fitness.len(), "one point per fitness");
        for ((p, &f), x) in self.swarm.iter_mut().zip(fitness).zip(points) {
            if p.x != *x {
                p.x = self.bounds.clamp(x);
            }
            let f = sane(f);
            if f > p.best_f || p.best_f == f64::NEG_INFINITY {
                p.best_f = f;
                p.best_x.clone_from(&p.x);
            }
            self.global.offer(&p.x, f);
        }
        self.evaluated_once = true;
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.global.get()
    }

    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::functions::Function;

    #[test]
    fn positions_stay_in_the_box_and_velocities_saturate() {
        let b = Bounds::new(vec![-1.0, 0.0, 10.0], vec![1.0, 0.5, 10.5]).unwrap();
        let mut pso = Pso::new(PsoConfig::table8(), b.clone(), 7);
        for _ in 0..60 {
            let xs = pso.ask();
            for (x, p) in xs.iter().zip(&pso.swarm) {
                assert!(b.contains(x));
                for d in 0..3 {
                    assert!(p.v[d].abs() <= b.width(d) + 1e-15);
                }
            }
            // A deceptive fitness that pulls particles against the walls.
            let f: Vec<f64> = xs.iter().map(|x| x[0] * 3.0 - x[1] + x[2]).collect();
            pso.tell(&xs, &f);
        }
    }

    #[test]
    fn a_particle_crossing_a_bound_lands_on_it_with_velocity_times_minus_epsilon() {
        let b = Bounds::cube(1, 0.0, 1.0);
        let mut cfg = PsoConfig::table2();
        cfg.particles = 1;
        cfg.phi_p = 0.0;
        cfg.phi_g = 0.0;
        let mut pso = Pso::new(cfg, b, 1);
        pso.swarm[0].x = vec![0.9];
        pso.swarm[0].v = vec![0.5];
        pso.tell(&[vec![0.9]], &[0.0]);
        pso.ask();
        // v = ω·0.5 = 0.45 → x would be 1.35 > 1: clamped to 1, v = −0.7·0.45.
        assert_eq!(pso.swarm[0].x, vec![1.0]);
        assert!((pso.swarm[0].v[0] + 0.7 * 0.45).abs() < 1e-15);
        // And at the lower bound.
        pso.swarm[0].x = vec![0.1];
        pso.swarm[0].v = vec![-0.9];
        pso.ask();
        assert_eq!(pso.swarm[0].x, vec![0.0]);
        assert!((pso.swarm[0].v[0] - 0.7 * 0.9 * 0.9).abs() < 1e-15);
    }

    #[test]
    fn same_seed_same_candidates() {
        let run = |seed| {
            let mut pso = Pso::new(PsoConfig::table2(), Bounds::cube(4, -5.0, 5.0), seed);
            let mut all = vec![];
            for _ in 0..5 {
                let xs = pso.ask();
                let f: Vec<f64> = xs.iter().map(|x| -Function::Sphere.eval(x)).collect();
                pso.tell(&xs, &f);
                all.extend(xs);
            }
            all
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
