//! Each optimizer reaches documented thresholds on standard functions within documented budgets,
//! judged by the median over 5 seeds (minimizing; the optimizers maximize −f).
//!
//! | algo  | function   | D  | budget | median best ≤ |
//! |-------|------------|----|--------|---------------|
//! | pso   | sphere     | 2  | 5 000  | 1e-8          |
//! | pso   | sphere     | 10 | 10 000 | 1e-8          |
//! | pso   | rosenbrock | 2  | 10 000 | 1e-6          |
//! | pso   | rastrigin  | 2  | 10 000 | 1e-6          |
//! | ga    | sphere     | 2  | 10 000 | 1e-3          |
//! | ga    | sphere     | 10 | 20 000 | 0.05          |
//! | ga    | rosenbrock | 2  | 20 000 | 1.0 (replacement mutation has no fine local step) |
//! | ga    | rastrigin  | 2  | 20 000 | 0.05          |
//! | cmaes | sphere     | 2  | 1 000  | 1e-8          |
//! | cmaes | sphere     | 10 | 10 000 | 1e-8 (and ≤ 2 500 evaluations to reach it) |
//! | cmaes | rosenbrock | 10 | 10 000 | 1e-8          |
//! | cmaes | rastrigin  | 2  | 5 000  | 2.0 (one local basin away; GA/PSO do better here) |
use optim::Algo;
use optim::functions::{Function, benchmark};

fn median_best(algo: Algo, f: Function, dim: usize, budget: usize) -> (f64, usize) {
    let mut runs: Vec<_> = (1..=5)
        .map(|s| benchmark(f, dim, algo, budget, s))
        .collect();
    runs.sort_by(|a, b| a.best.total_cmp(&b.best));
    let mut to: Vec<usize> = runs
        .iter()
        .map(|r| r.evals_to_target.unwrap_or(usize::MAX))
        .collect();
    to.sort();
    (runs[2].best, to[2])
}

fn check(algo: Algo, f: Function, dim: usize, budget: usize, threshold: f64) -> usize {
    let (best, to) = median_best(algo, f, dim, budget);
    assert!(
        best <= threshold,
        "{} {}-D {}: median best {best:e} > {threshold:e} within {budget}",
        algo.name(),
        dim,
        f.name()
    );
    to
}

#[test]
fn pso_thresholds() {
    check(Algo::Pso, Function::Sphere, 2, 5_000, 1e-8);
    check(Algo::Pso, Function::Sphere, 10, 10_000, 1e-8);
    check(Algo::Pso, Function::Rosenbrock, 2, 10_000, 1e-6);
    check(Algo::Pso, Function::Rastrigin, 2, 10_000, 1e-6);
}

#[test]
fn ga_thresholds() {
    check(Algo::Ga, Function::Sphere, 2, 10_000, 1e-3);
    check(Algo::Ga, Function::Sphere, 10, 20_000, 0.05);
    check(Algo::Ga, Function::Rosenbrock, 2, 20_000, 1.0);
    check(Algo::Ga, Function::Rastrigin, 2, 20_000, 0.05);
}

#[test]
fn cmaes_thresholds() {
    check(Algo::Cmaes, Function::Sphere, 2, 1_000, 1e-8);
    let to = check(Algo::Cmaes, Function::Sphere, 10, 10_000, 1e-8);
    // Hansen's published figure for the standard settings is about 1.5e3 f-evaluations.
    assert!(to <= 2_500, "10-D sphere took {to} evaluations to 1e-8");
    check(Algo::Cmaes, Function::Rosenbrock, 10, 10_000, 1e-8);
    check(Algo::Cmaes, Function::Rastrigin, 2, 5_000, 2.0);
}
