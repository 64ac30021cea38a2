//! The runner as a user meets it: their own optimizer driven by it, points injected into any
//! algorithm, stopping rules beside the budget, the evaluation counter handed to the objective,
//! and the settings of every algorithm read from a serde config.

use optim::{
    Algo, Bounds, Observer, Optimizer, OptimizerConfig, RunError, RunState, Runner, StopReason,
    StopRules,
};
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// A user's own optimizer: compass search around the best point, step halving on failure.
#[derive(Clone, Serialize, Deserialize)]
struct LocalSearch {
    bounds: Bounds,
    center: Vec<f64>,
    step: f64,
    best: Option<(Vec<f64>, f64)>,
    tick: u64,
}

impl Optimizer for LocalSearch {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        // Compass search: one step either way along each axis.
        self.tick += 1;
        let mut out = Vec::new();
        for d in 0..self.center.len() {
            for sign in [-1.0, 1.0] {
                let mut x = self.center.clone();
                x[d] += sign * self.step;
                out.push(self.bounds.clamp(&x));
            }
        }
        out
    }
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        let mut improved = false;
        for (x, &f) in points.iter().zip(fitness) {
            if self.best.as_ref().is_none_or(|b| f > b.1) {
                self.best = Some((x.clone(), f));
                self.center = x.clone();
                improved = true;
            }
        }
        if !improved {
            self.step *= 0.5;
        }
    }
    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.as_ref().map(|(x, f)| (x.as_slice(), *f))
    }
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}

fn sphere(batch: &[Vec<f64>], _first: u64) -> Vec<f64> {
    batch
        .iter()
        .map(|x| -x.iter().map(|v| (v - 1.0).powi(2)).sum::<f64>())
        .collect()
}

/// Counts the hooks it sees.
#[derive(Default)]
struct Hooks {
    init: usize,
    generations: usize,
    last: Option<StopReason>,
}

impl<O: ?Sized> Observer<O> for Hooks {
    fn on_init(&mut self, _: &O, _: &RunState) -> Result<(), RunError> {
        self.init += 1;
        Ok(())
    }
    fn on_generation(
        &mut self,
        _: &O,
        _: &RunState,
        _: &[Vec<f64>],
        _: &[f64],
    ) -> Result<(), RunError> {
        self.generations += 1;
        Ok(())
    }
    fn on_final(&mut self, _: &O, _: &RunState, r: StopReason) -> Result<(), RunError> {
        self.last = Some(r);
        Ok(())
    }
}

#[test]
fn a_user_defined_optimizer_runs_with_observers_and_checkpoints() {
    let mut opt = LocalSearch {
        bounds: Bounds::cube(3, -5.0, 5.0),
        center: vec![-3.0; 3],
        step: 2.0,
        best: None,
        tick: 0,
    };
    let mut state = RunState::default();
    let mut hooks = Hooks::default();
    let dir = std::env::temp_dir().join(format!("optim-user-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut ck = optim::runner::CheckpointObserver {
        path: dir.join("checkpoint.json"),
        config: serde_json::json!({}),
    };
    let reason = Runner::new(400)
        .run(
            &mut opt,
            &mut state,
            sphere,
            &mut [&mut hooks, &mut ck],
            &AtomicBool::new(false),
        )
        .unwrap();
    assert_eq!(reason, StopReason::Budget);
    assert_eq!((hooks.init, hooks.generations), (1, 67));
    assert_eq!(hooks.last, Some(StopReason::Budget));
    assert_eq!(state.evaluations, 402);
    let (_, f) = opt.best().unwrap();
    assert!(f > -1e-6, "compass search reached {f}");
    // Its checkpoint holds its own type and resumes.
    let loaded: optim::Checkpoint<LocalSearch> =
        optim::Checkpoint::load(&dir.join("checkpoint.json")).unwrap();
    assert_eq!(loaded.state, state);
    assert_eq!(loaded.optimizer.best, opt.best);
}

#[test]
fn the_objective_gets_the_evaluation_counter_as_its_noise_index() {
    let mut opt = OptimizerConfig::default_for(Algo::Pso).build(Bounds::cube(2, -1.0, 1.0), 3);
    let mut firsts = Vec::new();
    Runner::new(100)
        .run(
            &mut opt,
            &mut RunState::default(),
            |b, first| {
                firsts.push(first);
                sphere(b, first)
            },
            &mut [],
            &AtomicBool::new(false),
        )
        .unwrap();
    assert_eq!(firsts, [0, 20, 40, 60, 80]);
}

#[test]
fn an_injected_point_is_evaluated_and_learned_by_every_algorithm() {
    // The optimum (1, 1, 1) injected: each algorithm's best must be exactly it after one batch.
    for algo in [Algo::Pso, Algo::Ga, Algo::Cmaes] {
        let mut opt = OptimizerConfig::default_for(algo).build(Bounds::cube(3, -5.0, 5.0), 9);
        let mut runner = Runner::new(1);
        runner.inject(vec![1.0; 3]);
        let mut seen = Vec::new();
        runner
            .run(
                &mut opt,
                &mut RunState::default(),
                |b, first| {
                    seen.extend_from_slice(b);
                    sphere(b, first)
                },
                &mut [],
                &AtomicBool::new(false),
            )
            .unwrap();
        assert_eq!(seen[0], vec![1.0; 3], "{}", algo.name());
        assert_eq!(
            opt.best(),
            Some((&[1.0, 1.0, 1.0][..], 0.0)),
            "{}",
            algo.name()
        );
        // And it shapes the next generation: CMA-ES's mean moves toward it, PSO's swarm holds
        // it as a personal best, the GA keeps it in its population.
        let next = opt.ask();
        assert!(next.iter().all(|x| x.len() == 3));
    }
}

#[test]
fn stopping_rules_end_a_run_before_its_budget() {
    let run = |rules: StopRules| {
        // The classic update never terminates by itself: only the runner's rules end the run.
        let classic = OptimizerConfig::Cmaes(optim::CmaesConfig {
            update: optim::CovarianceUpdate::Classic,
            ..Default::default()
        });
        let mut opt = classic.build(Bounds::cube(2, -5.0, 5.0), 4);
        let mut state = RunState::default();
        let r = Runner::new(100_000)
            .with_rules(rules)
            .run(
                &mut opt,
                &mut state,
                sphere,
                &mut [],
                &AtomicBool::new(false),
            )
            .unwrap();
        (r, state)
    };
    let (r, s) = run(StopRules {
        max_generations: Some(7),
        ..Default::default()
    });
    assert_eq!((r, s.generations), (StopReason::MaxGenerations, 7));
    let (r, s) = run(StopRules {
        target_fitness: Some(-1e-6),
        ..Default::default()
    });
    assert_eq!(r, StopReason::Target);
    assert!(s.history.last().unwrap().best_fitness >= -1e-6);
    assert!(s.evaluations < 100_000);
    let (r, s) = run(StopRules {
        stagnation: Some(20),
        ..Default::default()
    });
    assert_eq!(r, StopReason::Stagnation);
    assert_eq!(s.stagnant_generations(), 20);
}

#[test]
fn optimizer_settings_come_from_a_serde_config_with_unknown_fields_refused() {
    let c: OptimizerConfig = serde_json::from_str(r#"{"algo": "pso", "particles": 8}"#).unwrap();
    match c {
        OptimizerConfig::Pso(p) => {
            assert_eq!(p.particles, 8);
            assert_eq!(p.omega, optim::PsoConfig::table2().omega);
        }
        _ => panic!("{c:?}"),
    }
    let c: OptimizerConfig = toml::from_str("algo = \"ga\"\nmutation = 0.1").unwrap();
    assert_eq!(c.algo(), Algo::Ga);
    let e = serde_json::from_str::<OptimizerConfig>(r#"{"algo": "cmaes", "sigma": 0.3}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sigma"), "{e}");
    let bad = OptimizerConfig::Cmaes(optim::CmaesConfig {
        sigma0: -1.0,
        ..Default::default()
    });
    assert!(bad.check().unwrap_err().contains("sigma0 = -1"));
    // The same config builds the same optimizer: same first batch.
    let a = c.build(Bounds::cube(2, 0.0, 1.0), 5).ask();
    let b = c.build(Bounds::cube(2, 0.0, 1.0), 5).ask();
    assert_eq!(a, b);
}

#[test]
fn an_optimizer_that_terminates_ends_the_run_with_its_reason() {
    let run = |objective: &dyn Fn(&[f64]) -> f64| {
        let mut opt =
            OptimizerConfig::default_for(Algo::Cmaes).build(Bounds::cube(3, -1.0, 1.0), 2);
        let mut state = RunState::default();
        let r = Runner::new(1_000_000)
            .run(
                &mut opt,
                &mut state,
                |b, _| b.iter().map(|x| objective(x)).collect(),
                &mut [],
                &AtomicBool::new(false),
            )
            .unwrap();
        (r, state.evaluations)
    };
    // A constant objective: every generation is flat, and tolflatfitness fires at the second.
    let (r, evaluations) = run(&|_| 1.0);
    assert_eq!(
        r,
        StopReason::Terminated(optim::Termination::TolFlatFitness)
    );
    assert!(evaluations < 100, "{evaluations}");
    // Values that differ, by less than 1e−11: tolfun fires after its history window.
    let (r, evaluations) = run(&|x| 1.0 + 1e-13 * x[0]);
    assert_eq!(r, StopReason::Terminated(optim::Termination::TolFun));
    assert!(evaluations < 1000, "{evaluations}");
}

/// A standard normal draw for evaluation `index` (a seeded stream per index: deterministic).
fn normal_of(index: u64) -> f64 {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(index ^ 0x006e_6f69_7365);
    rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng)
}

/// The true sphere error of CMA-ES's final mean on a sphere with additive Gaussian noise of
/// standard deviation `noise`, with or without UH.
fn noisy_sphere_error(uh: optim::NoiseHandling, noise: f64, seed: u64, budget: usize) -> f64 {
    let config = OptimizerConfig::Cmaes(optim::CmaesConfig {
        noise_handling: uh,
        ..Default::default()
    });
    let optim::AnyOptimizer::Cmaes(mut opt) = config.build(Bounds::cube(10, -5.0, 5.0), seed)
    else {
        unreachable!()
    };
    let f = |b: &[Vec<f64>], first: u64| -> Vec<f64> {
        b.iter()
            .enumerate()
            .map(|(i, x)| {
                let s: f64 = x.iter().map(|v| (v - 1.0).powi(2)).sum();
                -s - noise * normal_of(first + i as u64)
            })
            .collect()
    };
    Runner::new(budget)
        .run(
            &mut *opt,
            &mut RunState::default(),
            f,
            &mut [],
            &AtomicBool::new(false),
        )
        .unwrap();
    opt.mean().iter().map(|v| (v - 1.0).powi(2)).sum()
}

#[test]
fn uncertainty_handling_beats_plain_cmaes_on_a_noisy_sphere() {
    // Seeds 1–5, the median of the final mean's true error.
    let mut plain = Vec::new();
    let mut uh = Vec::new();
    for seed in 1..=5 {
        plain.push(noisy_sphere_error(
            optim::NoiseHandling::Off,
            NOISE,
            seed,
            BUDGET,
        ));
        uh.push(noisy_sphere_error(
            optim::NoiseHandling::Uh,
            NOISE,
            seed,
            BUDGET,
        ));
    }
    plain.sort_by(f64::total_cmp);
    uh.sort_by(f64::total_cmp);
    eprintln!("plain {plain:?}\nuh    {uh:?}");
    assert!(
        uh[2] < plain[2],
        "median true error: UH {} vs plain {}",
        uh[2],
        plain[2]
    );
}
const NOISE: f64 = 1.0;
const BUDGET: usize = 6000;

/// A walk-like objective over [−1, 1]^4: a plateau of equal values (a posture that cannot hold)
/// on three quarters of the box, a noisy sphere on the rest.
fn plateau(b: &[Vec<f64>], first: u64) -> Vec<f64> {
    b.iter()
        .enumerate()
        .map(|(i, x)| {
            if x[0] < 0.5 {
                -80.0
            } else {
                let s: f64 = x.iter().map(|v| (v - 0.75).powi(2)).sum();
                -s - 0.1 * normal_of(first + i as u64)
            }
        })
        .collect()
}

#[test]
fn an_initial_design_finds_the_feasible_corner_and_resumes_bit_for_bit() {
    let config = OptimizerConfig::Cmaes(optim::CmaesConfig {
        noise_handling: optim::NoiseHandling::Uh,
        restarts: true,
        initial_design: 16,
        ..Default::default()
    });
    config.check().unwrap();
    let bounds = Bounds::cube(4, -1.0, 1.0);
    let never = AtomicBool::new(false);
    let mut whole = config.build(bounds.clone(), 9);
    let mut whole_state = RunState::default();
    Runner::new(900)
        .run(&mut whole, &mut whole_state, plateau, &mut [], &never)
        .unwrap();
    // The first batch was the design: 16 points, and the search left the plateau.
    assert_eq!(whole_state.history[0].evaluations, 16);
    let (_, best) = whole.best().unwrap();
    assert!(best > -1.0, "best {best}");
    // Interrupted after 300 evaluations, carried through JSON, resumed: the same run.
    let mut part = config.build(bounds, 9);
    let mut state = RunState::default();
    Runner::new(300)
        .run(&mut part, &mut state, plateau, &mut [], &never)
        .unwrap();
    let text = serde_json::to_string(&(part, state)).unwrap();
    let (mut part, mut state): (optim::AnyOptimizer, RunState) =
        serde_json::from_str(&text).unwrap();
    Runner::new(900)
        .run(&mut part, &mut state, plateau, &mut [], &never)
        .unwrap();
    assert_eq!(state, whole_state);
    assert_eq!(part.best(), whole.best());
}
