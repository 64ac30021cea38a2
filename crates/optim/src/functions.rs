//! Standard test functions (to be minimized) with their usual domains.

use std::f64::consts::PI;
use std::str::FromStr;

/// A benchmark function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// Σ x².
    Sphere,
    /// Σ 100 (x_{i+1} − x_i²)² + (1 − x_i)².
    Rosenbrock,
    /// 10 D + Σ (x² − 10 cos 2πx).
    Rastrigin,
    /// Σ 10^{6 (i−1)/(D−1)} x_i² (condition number 10⁶).
    Ellipsoid,
    /// The ellipsoid of R·x, R a fixed random rotation per dimension (not separable).
    RotatedEllipsoid,
}

impl FromStr for Function {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "sphere" => Ok(Function::Sphere),
            "rosenbrock" => Ok(Function::Rosenbrock),
            "rastrigin" => Ok(Function::Rastrigin),
            "ellipsoid" => Ok(Function::Ellipsoid),
            "rotated-ellipsoid" => Ok(Function::RotatedEllipsoid),
            _ => Err(format!(
                "unknown function '{s}' (expected sphere, rosenbrock, rastrigin, ellipsoid or \
                 rotated-ellipsoid)"
            )),
        }
    }
}

impl Function {
    /// The function's name.
    pub fn name(self) -> &'static str {
        match self {
            Function::Sphere => "sphere",
            Function::Rosenbrock => "rosenbrock",
            Function::Rastrigin => "rastrigin",
            Function::Ellipsoid => "ellipsoid",
            Function::RotatedEllipsoid => "rotated-ellipsoid",
        }
    }

    /// The usual domain per coordinate: [−5, 5], Rastrigin [−5.12, 5.12].
    pub fn domain(self) -> (f64, f64) {
        match self {
            Function::Rastrigin => (-5.12, 5.12),
            _ => (-5.0, 5.0),
        }
    }

    /// The function's value at `x` (minimum 0).
    pub fn eval(self, x: &[f64]) -> f64 {
        match self {
            Function::Sphere => x.iter().map(|v| v * v).sum(),
            Function::Rosenbrock => x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum(),
            Function::Rastrigin => {
                10.0 * x.len() as f64
                    + x.iter()
                        .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
                        .sum::<f64>()
            }
            Function::Ellipsoid => ellipsoid(x),
            Function::RotatedEllipsoid => {
                let r = rotation(x.len());
                let y: Vec<f64> = r
                    .iter()
                    .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
                    .collect();
                ellipsoid(&y)
            }
        }
    }
}

fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    x.iter()
        .enumerate()
        .map(|(i, v)| {
            let e = if n > 1 {
                6.0 * i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            10f64.powf(e) * v * v
        })
        .sum()
}

/// A fixed orthogonal matrix for dimension `n`: Gram–Schmidt of a Gaussian matrix drawn from a
/// generator seeded by `n`, so every run and machine rotates the same way.
pub fn rotation(n: usize) -> Vec<Vec<f64>> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x726f_7461_7465 ^ n as u64);
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    while rows.len() < n {
        let mut v: Vec<f64> = (0..n)
            .map(|_| rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        for r in &rows {
            let dot: f64 = r.iter().zip(&v).map(|(a, b)| a * b).sum();
            for (vi, ri) in v.iter_mut().zip(r) {
                *vi -= dot * ri;
            }
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-8 {
            rows.push(v.iter().map(|a| a / norm).collect());
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn minima_are_zero() {
        assert_eq!(Function::Sphere.eval(&[0.0; 5]), 0.0);
        assert_eq!(Function::Rosenbrock.eval(&[1.0; 5]), 0.0);
        assert!(Function::Rastrigin.eval(&[0.0; 5]).abs() < 1e-12);
        assert_eq!(Function::Ellipsoid.eval(&[0.0; 5]), 0.0);
        assert!(Function::Ellipsoid.eval(&[0.0, 0.0, 1.0]) == 1e6);
        assert_eq!(Function::RotatedEllipsoid.eval(&[0.0; 5]), 0.0);
    }

    #[test]
    fn the_rotation_is_orthogonal_and_fixed() {
        let r = rotation(6);
        for i in 0..6 {
            for j in 0..6 {
                let dot: f64 = (0..6).map(|k| r[i][k] * r[j][k]).sum();
                assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert_eq!(r, rotation(6));
        // Not separable: the rotated ellipsoid differs from the plain one off the axes.
        let x = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_ne!(
            Function::RotatedEllipsoid.eval(&x),
            Function::Ellipsoid.eval(&x)
        );
    }
}

/// The outcome of [`benchmark`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchResult {
    /// Evaluations spent.
    pub evals: usize,
    /// Best (lowest) function value found.
    pub best: f64,
    /// Evaluations until the best value first reached ≤ 1e−8, if it did.
    pub evals_to_target: Option<usize>,
}

/// Minimizes `f` over its usual domain in `dim` dimensions with `algo`'s default settings for
/// `evals` evaluations (whole generations; the run stops early once 1e−8 is reached).
pub fn benchmark(
    f: Function,
    dim: usize,
    algo: crate::Algo,
    evals: usize,
    seed: u64,
) -> BenchResult {
    benchmark_with(
        f,
        dim,
        &crate::OptimizerConfig::default_for(algo),
        evals,
        seed,
    )
}

/// [`benchmark`] with the optimizer's settings given (e.g. CMA-ES with IPOP restarts). The run
/// also ends when the optimizer terminates.
pub fn benchmark_with(
    f: Function,
    dim: usize,
    config: &crate::OptimizerConfig,
    evals: usize,
    seed: u64,
) -> BenchResult {
    use crate::Optimizer;
    let (lo, hi) = f.domain();
    let mut opt = config.build(crate::Bounds::cube(dim, lo, hi), seed);
    let mut spent = 0;
    let mut best = f64::INFINITY;
    let mut reached = None;
    while spent < evals && reached.is_none() && opt.termination().is_none() {
        let batch = opt.ask();
        let values: Vec<f64> = batch
            .iter()
            .map(|x| {
                let v = f.eval(x);
                spent += 1;
                if v < best {
                    best = v;
                }
                if best <= 1e-8 && reached.is_none() {
                    reached = Some(spent);
                }
                -v
            })
            .collect();
        opt.tell(&batch, &values);
    }
    BenchResult {
        evals: spent,
        best,
        evals_to_target: reached,
    }
}
