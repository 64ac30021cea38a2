//! Your own optimizer on the study's objective: a (1+λ) evolution strategy driven by the same
//! runner as the paper's PSO, GA and CMA-ES, with the evaluation counter handed to the objective as
//! the noise index and a start walk injected. `cargo run --release --example custom_optimizer --
//! [EVALS]` (default 200).
use optim::{Bounds, Optimizer, RunState, Runner};
use std::sync::atomic::AtomicBool;
use study::{OptimizeConfig, Study};

/// (1+λ)-ES with a fixed step: λ mutations of the parent, the best of parent and children wins.
struct OnePlusLambda {
    bounds: Bounds,
    parent: Vec<f64>,
    best: Option<(Vec<f64>, f64)>,
    step: f64,
    counter: u64,
}

impl Optimizer for OnePlusLambda {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        (0..8)
            .map(|_| {
                let x: Vec<f64> = (0..self.parent.len())
                    .map(|d| {
                        // A small deterministic generator keeps the example dependency-free.
                        self.counter = self
                            .counter
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1);
                        let u = (self.counter >> 11) as f64 / (1u64 << 53) as f64;
                        self.parent[d] + self.step * self.bounds.width(d) * (2.0 * u - 1.0)
                    })
                    .collect();
                self.bounds.clamp(&x)
            })
            .collect()
    }
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        for (x, &f) in points.iter().zip(fitness) {
            if self.best.as_ref().is_none_or(|b| f > b.1) {
                self.best = Some((x.clone(), f));
                self.parent = x.clone();
            }
        }
    }
    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.as_ref().map(|(x, f)| (x.as_slice(), *f))
    }
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}

fn main() -> anyhow::Result<()> {
    let evals = std::env::args().nth(1).map_or(Ok(200), |a| a.parse())?;
    let config = OptimizeConfig {
        runs: 1,
        init: Some("paper:robonova-am-pso".into()),
        ..OptimizeConfig::default()
    };
    let study = Study::new(&config)?;
    let bounds = study.bounds()?;
    let start = study.init_point()?.expect("an init walk");
    let mut opt = OnePlusLambda {
        parent: start.clone(),
        bounds,
        best: None,
        step: 0.05,
        counter: config.seed,
    };
    let mut runner = Runner::new(evals);
    runner.inject(start); // evaluate the paper's walk first
    let mut state = RunState::default();
    runner
        .run(
            &mut opt,
            &mut state,
            |batch, first| study.objective.fitness(batch, config.seed, first),
            &mut [],
            &AtomicBool::new(false),
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let (x, f) = opt.best().expect("evaluated");
    println!(
        "(1+8)-ES: best fitness {f:.3} after {} evaluations",
        state.evaluations
    );
    let walk = config
        .walk
        .file(gait::Params::from_vector(config.walk.model, x));
    println!("{}", serde_json::to_string_pretty(&walk.to_json())?);
    Ok(())
}
