//! The search box [lo, hi]^D.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A malformed box.
#[derive(Debug, Error, PartialEq)]
pub enum BoundsError {
    /// Lower and upper limits of different lengths, or none.
    #[error("bounds need equal, non-zero numbers of lower and upper limits (got {0} and {1})")]
    Length(usize, usize),
    /// lo > hi or a limit that is not finite.
    #[error("bound {index}: [{lo}, {hi}] is not a finite interval with lo <= hi")]
    Interval {
        /// Dimension.
        index: usize,
        /// Lower limit.
        lo: f64,
        /// Upper limit.
        hi: f64,
    },
}

/// A box: lower and upper limits per dimension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Lower limits.
    pub lo: Vec<f64>,
    /// Upper limits.
    pub hi: Vec<f64>,
}

impl Bounds {
    /// A checked box.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Bounds, BoundsError> {
        if lo.len() != hi.len() || lo.is_empty() {
            return Err(BoundsError::Length(lo.len(), hi.len()));
        }
        for (index, (&l, &h)) in lo.iter().zip(&hi).enumerate() {
            if !(l.is_finite() && h.is_finite() && l <= h) {
                return Err(BoundsError::Interval {
                    index,
                    lo: l,
                    hi: h,
                });
            }
        }
        Ok(Bounds { lo, hi })
    }

    /// The same interval in every one of `dim` dimensions.
    pub fn cube(dim: usize, lo: f64, hi: f64) -> Bounds {
        Bounds::new(vec![lo; dim], vec![hi; dim]).expect("a valid cube")
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// Width u − l of dimension `d`.
    pub fn width(&self, d: usize) -> f64 {
        self.hi[d] - self.lo[d]
    }

    /// Whether `x` lies inside the box.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .enumerate()
                .all(|(d, v)| *v >= self.lo[d] && *v <= self.hi[d])
    }

    /// `x` clamped into the box.
    pub fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(d, v)| v.clamp(self.lo[d], self.hi[d]))
            .collect()
    }
}
