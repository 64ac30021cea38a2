//! CMA-ES after N. Hansen, "The CMA Evolution Strategy: A Tutorial" (2016): weighted recombination
//! of the μ = ⌊λ/2⌋ best, cumulative step-size adaptation, rank-one and rank-μ covariance updates,
//! default population λ = 4 + ⌊3 ln D⌋; optional IPOP restarts (population doubled at each restart).
//!
//! **Covariance update.** The default is *active* CMA-ES, the reference implementation's default
//! (the tutorial's Table 1 and eq. 46–47): all λ offspring get weights, the λ − μ worst negative
//! ones, scaled by min(α_μ⁻, α_μeff⁻, α_posdef⁻) so the covariance stays positive definite, and
//! each negative weight is rescaled by D / ‖C^{−1/2} y‖². `update = "classic"` keeps the rank-μ
//! update with the μ positive weights only, with the constants and bound ranking of tfswalk's CMA-ES
//! before 2026-12-16 (it reproduces the runs of that time bit for bit).
//!
//! **Termination** (active update; reported as the run's stop reason, or an IPOP restart when
//! restarts are on; the classic update never terminates and restarts on its old rule):
//! `tolfun` (the best values of the last 10 + ⌈30 D/λ⌉ generations and the current generation's
//! values span less than 1e−11), `tolx` (σ·max(‖p_c‖∞, max √C_ii) < 1e−11 of the box),
//! `stagnation` (over the last 100 + 100 D^1.5/λ generations, the median of the newest 30 % of
//! generation bests is no better than that of the oldest 30 %), `conditioncov` (cond(C) > 1e14)
//! and `tolflatfitness` (the reference's flat-fitness rule: the best value of a generation ties the
//! value at rank ⌊0.75 λ⌋ — three quarters of the population score alike — in more than
//! `tolflatfitness` generations in a row; the default 1 is the reference's). A walk search whose
//! candidates all fail to hold their posture (eq. 9's punishment P2, the same −80 each) ends or
//! restarts by it instead of spending its budget on a plateau no step can climb. An IPOP restart
//! starts afresh: a new random mean, σ₀, the identity covariance and, with uncertainty handling,
//! one evaluation per candidate and no measured noise (each restart measures its own).
//!
//! **Bound handling** (documented choice): the search runs in the box normalized to [0, 1]^D.
//! Samples are drawn unbounded; each is evaluated at its projection onto the box, and ranked by
//! f(projection) − α·s·‖u − projection‖² with α = 1000 (unit-box distance) and s = 1 + the
//! generation's spread of values (classic: s = 1), so that points outside the box rank below their
//! projections and the mean is pulled back without resampling, on any scale of objective.
//! The initial mean is uniform in the box (seeded), σ₀ = 0.3 of the box width.
//!
//! **Initial design** (`initial_design` = N > 0, off by default; an addition beside the
//! reference, which takes its start point from the user): the first batch of a (re)start is N
//! points uniform in the box, and the search starts at the best of them with σ₀ — the usual
//! remedy when no start point is known and most of the box is infeasible (of 60 random
//! Robonova-I walks, 31 could not hold their posture and all but two of the rest fell within
//! three seconds). The design's evaluations count against the budget; a start given by
//! [`Cmaes::start_at`] skips it.

use crate::{BestSoFar, Bounds, Optimizer, Termination, sane};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// CMA-ES settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// Population λ; `None` = 4 + ⌊3 ln D⌋.
    pub population: Option<usize>,
    /// Initial step size, as a fraction of the box width.
    pub sigma0: f64,
    /// IPOP: restart with doubled population when the search stalls.
    pub restarts: bool,
    /// At most this many restarts.
    pub max_restarts: usize,
    /// Penalty weight α of the bound handling (unit-box distance squared).
    pub bound_penalty: f64,
    /// The covariance update: `active` (the reference's default) or `classic`.
    pub update: CovarianceUpdate,
    /// Uncertainty handling (UH-CMA-ES) for noisy objectives: `off` (default) or `uh`.
    pub noise_handling: NoiseHandling,
    /// UH-CMA-ES: the most evaluations averaged (median) into one candidate's value.
    pub max_evaluations: usize,
    /// Generations in a row with flat fitness tolerated before `tolflatfitness` terminates (or
    /// restarts) the search (active update; the reference's option of the same name).
    pub tolflatfitness: usize,
    /// Points of the uniform initial design each (re)start evaluates first, its best the start
    /// mean; 0 = none (the mean uniform at random).
    pub initial_design: usize,
}

/// Uncertainty handling for noisy objectives.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NoiseHandling {
    /// None: every candidate evaluated once.
    #[default]
    Off,
    /// UH-CMA-ES (Hansen, Niederberger, Guzzella & Koumoutsakos, IEEE TEC 2009), as the
    /// reference implementation's `NoiseHandler` measures it: each generation re-evaluates
    /// λ_reev = 2 + λ/20 candidates (probabilistic rounding; the first ones, a random subset),
    /// measures how far their ranks move among the 2λ values against the θ = 0.5 percentile of
    /// chance moves and smooths it (c = 0.3). When the measure is positive, σ and the number of
    /// evaluations per candidate (their median is its value; at most `max_evaluations`) are
    /// multiplied by 1 + 2/(D + 10); otherwise the evaluations shrink by that factor^(−1/4), down to
    /// one. Re-evaluated candidates are ranked by the mean of their two values. One change from the
    /// reference (2026-12-17): equal values share their mean rank, where the reference ranks ties
    /// by position; a re-evaluation that repeats its value exactly (a walk that fails its posture
    /// check scores −80 every time) is then no rank change instead of one as large as the ties.
    Uh,
}

impl std::str::FromStr for NoiseHandling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "off" | "none" => Ok(NoiseHandling::Off),
            "uh" => Ok(NoiseHandling::Uh),
            _ => Err(format!("unknown noise handling '{s}' (expected off or uh)")),
        }
    }
}

/// Which covariance update CMA-ES makes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CovarianceUpdate {
    /// Active CMA-ES: negative weights for the worst offspring (the reference's default).
    #[default]
    Active,
    /// The rank-μ update with the μ best only.
    Classic,
}

impl std::str::FromStr for CovarianceUpdate {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "active" => Ok(CovarianceUpdate::Active),
            "classic" => Ok(CovarianceUpdate::Classic),
            _ => Err(format!(
                "unknown covariance update '{s}' (expected active or classic)"
            )),
        }
    }
}

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            population: None,
            sigma0: 0.3,
            restarts: false,
            max_restarts: 9,
            bound_penalty: 1000.0,
            update: CovarianceUpdate::Active,
            noise_handling: NoiseHandling::Off,
            max_evaluations: 10,
            tolflatfitness: 1,
            initial_design: 0,
        }
    }
}

/// Strategy constants derived from D and λ.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Constants {
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    /// Active CMA-ES: the λ − μ negative weights of the worst offspring, best first (empty for
    /// the classic update).
    #[serde(default)]
    negative: Vec<f64>,
    /// The reference implementation's constants and h_σ rule (active update) or the tutorial's.
    #[serde(default)]
    reference: bool,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chi_n: f64,
}

impl Constants {
    fn new(n: usize, lambda: usize, update: CovarianceUpdate) -> Constants {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let reference = update == CovarianceUpdate::Active;
        // The classic update keeps the tutorial's constants as tfswalk had them; the active one
        // takes the reference implementation's (pycma 4) c_1 × min(1, λ/6), c_μ with its rank-μ
        // offset 0.25 and its h_σ rule. c_σ stays the tutorial's (μ_eff + 2)/(D + μ_eff + 5):
        // pycma's +3 measured 2 % more evaluations on the 10-D ellipsoid (docs/performance.md).
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let ds = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let c1 = if reference {
            (lambda as f64 / 6.0).min(1.0)
        } else {
            1.0
        } * 2.0
            / ((nf + 1.3).powi(2) + mueff);
        let offset = if reference { 0.25 } else { 0.0 };
        let cmu = (1.0 - c1)
            .min(2.0 * (offset + mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let negative = match update {
            CovarianceUpdate::Classic => Vec::new(),
            CovarianceUpdate::Active => {
                // w'_i for i = μ+1..λ (negative), scaled as in the tutorial's eq. 53.
                let raw_neg: Vec<f64> = (mu + 1..=lambda)
                    .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
                    .collect();
                let sum_neg: f64 = raw_neg.iter().map(|w| w.abs()).sum();
                if sum_neg > 0.0 {
                    let sq: f64 = raw_neg.iter().map(|w| w * w).sum();
                    let mueff_neg = sum_neg * sum_neg / sq;
                    let alpha_mu = 1.0 + c1 / cmu;
                    let alpha_mueff = 1.0 + 2.0 * mueff_neg / (mueff + 2.0);
                    let alpha_posdef = (1.0 - c1 - cmu) / (nf * cmu);
                    let scale = alpha_mu.min(alpha_mueff).min(alpha_posdef) / sum_neg;
                    raw_neg.iter().map(|w| w * scale).collect()
                } else {
                    Vec::new()
                }
            }
        };
        Constants {
            lambda,
            mu,
            weights,
            negative,
            reference,
            mueff,
            cs,
            ds,
            cc,
            c1,
            cmu,
            chi_n,
        }
    }
}

/// The CMA-ES state (everything, generator included, serializes).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Cmaes {
    /// Settings.
    pub config: CmaesConfig,
    bounds: Bounds,
    rng: ChaCha8Rng,
    k: Constants,
    mean: DVector<f64>,
    /// Step size σ (unit box).
    pub sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    ps: DVector<f64>,
    pc: DVector<f64>,
    generation: u64,
    /// Generations since the last (re)start.
    gen_since_restart: u64,
    /// Restarts done so far.
    pub restarts: usize,
    recent_best: Vec<f64>,
    /// The current generation's fitness values (for `tolfun`).
    #[serde(default)]
    last_values: Vec<f64>,
    /// Why the search ended (without restarts), once it has.
    #[serde(default)]
    terminated: Option<Termination>,
    /// Generations in a row whose fitness was flat (for `tolflatfitness`).
    #[serde(default)]
    flat_generations: usize,
    /// The (re)start's initial design is still to be asked or told.
    #[serde(default)]
    designing: bool,
    /// UH-CMA-ES: how many of this generation's candidates were asked twice (the first ones).
    #[serde(default)]
    reevaluated: usize,
    /// UH-CMA-ES: the smoothed rank-change measure (positive: the noise dominates the ranking).
    #[serde(default)]
    pub noise_level: f64,
    /// UH-CMA-ES: evaluations per candidate (its integer part is used), adapted.
    #[serde(default = "one_evaluation")]
    pub evaluations: f64,
    /// UH-CMA-ES: the evaluations per candidate of the batch in flight.
    #[serde(default)]
    repeats: usize,
    pending_u: Vec<DVector<f64>>,
    best: BestSoFar,
}

impl Cmaes {
    /// A CMA-ES with a seeded random initial mean.
    pub fn new(config: CmaesConfig, bounds: Bounds, seed: u64) -> Cmaes {
        let n = bounds.dim();
        let lambda = config
            .population
            .unwrap_or(4 + (3.0 * (n as f64).ln()).floor() as usize)
            .max(2);
        let mut s = Cmaes {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            k: Constants::new(n, lambda, config.update),
            mean: DVector::zeros(n),
            sigma: config.sigma0,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            ps: DVector::zeros(n),
            pc: DVector::zeros(n),
            generation: 0,
            gen_since_restart: 0,
            restarts: 0,
            recent_best: Vec::new(),
            last_values: Vec::new(),
            terminated: None,
            flat_generations: 0,
            designing: false,
            reevaluated: 0,
            noise_level: 0.0,
            evaluations: 1.0,
            repeats: 1,
            pending_u: Vec::new(),
            best: BestSoFar::new(),
            bounds,
        };
        s.restart(lambda);
        s
    }

    /// Sets the initial step size of a search that has not started.
    pub fn sigma_override(&mut self, sigma: f64) {
        self.config.sigma0 = sigma;
        self.sigma = sigma;
    }

    /// Starts the search at `x` (a point in the box) with step size `sigma` (a fraction of the box
    /// width) instead of at a random mean with `sigma0` (or an initial design's best); IPOP
    /// restarts still start at random. Use it to refine a known walk.
    pub fn start_at(&mut self, x: &[f64], sigma: f64) {
        let n = self.bounds.dim();
        self.designing = false;
        assert_eq!(x.len(), n, "start point dimension");
        self.mean = DVector::from_fn(n, |i, _| {
            ((x[i] - self.bounds.lo[i]) / self.bounds.width(i)).clamp(0.0, 1.0)
        });
        self.sigma = sigma;
    }

    /// The distribution's mean in the box: the point CMA-ES itself believes best. Under noisy
    /// fitness it is a steadier pick than the best single sample, which may owe its score to a
    /// lucky noise draw.
    pub fn mean(&self) -> Vec<f64> {
        self.to_box(&self.mean)
    }

    /// Checks a state read from a checkpoint: the mean, paths and matrices have the box's
    /// dimension and finite values, σ is positive and λ matches the weights.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.bounds.dim();
        let dims_ok = self.mean.len() == n
            && self.ps.len() == n
            && self.pc.len() == n
            && self.d.len() == n
            && self.c.shape() == (n, n)
            && self.b.shape() == (n, n);
        if !dims_ok {
            return Err(format!(
                "the CMA-ES state does not have the search space's {n} dimensions"
            ));
        }
        let finite = self
            .mean
            .iter()
            .chain(self.ps.iter())
            .chain(self.pc.iter())
            .chain(self.c.iter())
            .all(|v| v.is_finite());
        if !(finite && self.sigma.is_finite() && self.sigma > 0.0) {
            return Err("the CMA-ES state holds a non-finite value or a step size ≤ 0".into());
        }
        if self.k.lambda < 2 || self.k.weights.len() != self.k.mu || self.k.mu == 0 {
            return Err(format!(
                "the CMA-ES population λ = {} does not match its weights",
                self.k.lambda
            ));
        }
        if self.pending_u.iter().any(|u| u.len() != n) {
            return Err("a pending CMA-ES sample has the wrong dimension".into());
        }
        Ok(())
    }

    /// The current population size λ.
    pub fn population(&self) -> usize {
        self.k.lambda
    }

    fn restart(&mut self, lambda: usize) {
        let n = self.bounds.dim();
        self.k = Constants::new(n, lambda, self.config.update);
        self.mean = DVector::from_fn(n, |_, _| self.rng.random::<f64>());
        self.sigma = self.config.sigma0;
        self.c = DMatrix::identity(n, n);
        self.b = DMatrix::identity(n, n);
        self.d = DVector::from_element(n, 1.0);
        self.ps = DVector::zeros(n);
        self.pc = DVector::zeros(n);
        self.gen_since_restart = 0;
        self.recent_best.clear();
        self.flat_generations = 0;
        self.designing = self.config.initial_design > 0;
        self.evaluations = 1.0;
        self.noise_level = 0.0;
    }

    fn to_box(&self, u: &DVector<f64>) -> Vec<f64> {
        (0..self.bounds.dim())
            .map(|i| self.bounds.lo[i] + u[i].clamp(0.0, 1.0) * self.bounds.width(i))
            .collect()
    }

    /// The classic update's restart rule (tfswalk before 2026-12-16): a tiny step, an
    /// ill-conditioned covariance or flat generation bests.
    fn stalled(&self) -> bool {
        let window = self.history_window();
        let flat = self.recent_best.len() >= window && {
            let tail = &self.recent_best[self.recent_best.len() - window..];
            let hi = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = tail.iter().copied().fold(f64::INFINITY, f64::min);
            hi - lo < 1e-12
        };
        self.sigma * self.max_coordinate_sd() < 1e-12 || self.condition() > 1e14 || flat
    }

    /// The largest coordinate standard deviation of C (before σ): max √C_ii.
    fn max_coordinate_sd(&self) -> f64 {
        (0..self.c.nrows())
            .map(|i| self.c[(i, i)].sqrt())
            .fold(0.0, f64::max)
    }

    /// The condition number of C, (max D / min D)².
    fn condition(&self) -> f64 {
        (self.d.max() / self.d.min().max(1e-300)).powi(2)
    }

    /// The generations of recent bests that `tolfun` (and the classic flat rule) look back on:
    /// 10 + ⌈30 D/λ⌉.
    fn history_window(&self) -> usize {
        10 + (30.0 * self.bounds.dim() as f64 / self.k.lambda as f64).ceil() as usize
    }

    /// The termination criterion that holds now, if any (see the module docs).
    fn criterion(&self) -> Option<Termination> {
        let n = self.bounds.dim() as f64;
        let lambda = self.k.lambda as f64;
        if self.condition() > 1e14 {
            return Some(Termination::ConditionCov);
        }
        let max_pc = self.pc.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        if self.sigma * self.max_coordinate_sd().max(max_pc) < 1e-11 {
            return Some(Termination::TolX);
        }
        let window = self.history_window();
        if self.recent_best.len() >= window {
            let tail = &self.recent_best[self.recent_best.len() - window..];
            let values = tail
                .iter()
                .chain(&self.last_values)
                .filter(|v| v.is_finite());
            let hi = values.clone().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = values.copied().fold(f64::INFINITY, f64::min);
            if hi - lo < 1e-11 {
                return Some(Termination::TolFun);
            }
        }
        if self.flat_generations > self.config.tolflatfitness {
            return Some(Termination::TolFlatFitness);
        }
        let stag = (100.0 + 100.0 * n.powf(1.5) / lambda).ceil() as usize;
        if self.gen_since_restart as usize >= stag && self.recent_best.len() >= stag {
            let h = &self.recent_best[self.recent_best.len() - stag..];
            let part = (0.3 * stag as f64).ceil() as usize;
            let median = |v: &[f64]| {
                let mut v = v.to_vec();
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            // Maximizing: the newest bests' median no higher than the oldest ones'.
            if median(&h[h.len() - part..]) <= median(&h[..part]) {
                return Some(Termination::Stagnation);
            }
        }
        None
    }

    /// The reference's rank-change measure of UH-CMA-ES: `fitness` the λ first values (maximized),
    /// `pairs` the re-evaluated candidates with their second value.
    ///
    /// One change from the reference: equal values share their mean rank. The reference ranks ties
    /// by position, so a re-evaluation that returns exactly its first value (a walk that fails its
    /// posture check scores the same constant every time) moves behind every other copy of that
    /// value and reads as a rank change of the number of ties: noise where there is none.
    fn measure_noise(&mut self, fitness: &[f64], pairs: &[(usize, f64)]) {
        if pairs.is_empty() {
            return;
        }
        let lam = fitness.len();
        // Ranks (0 = best) of the 2λ values: the λ first ones, then the re-evaluated ones' second
        // values in their places (the others repeat their first value).
        let mut second: Vec<f64> = fitness.iter().map(|f| sane(*f)).collect();
        for (j, v) in pairs {
            second[*j] = *v;
        }
        let all: Vec<f64> = fitness.iter().map(|f| sane(*f)).chain(second).collect();
        let rank = mean_ranks(&all);
        let theta = 0.5;
        let mut s = 0.0;
        for (j, _) in pairs {
            let (r0, r1) = (rank[*j], rank[lam + *j]);
            // |Δ| less the one move a pair always may make (none when they tie).
            let delta = ((r0 - r1).abs() - 1.0).max(0.0);
            // The θ-percentile of the rank moves chance alone makes, from each of the two ranks.
            let limit = |own: f64, other: f64| {
                let at = own + 1.0 - if own > other { 1.0 } else { 0.0 };
                let moves: Vec<f64> = (1..2 * lam).map(|r| (r as f64 - at).abs()).collect();
                percentile(moves, theta * 50.0)
            };
            let limits = 0.5 * (limit(r0, r1) + limit(r1, r0));
            s += delta - limits.max(1.0);
        }
        s /= pairs.len() as f64;
        self.noise_level += 0.3 * (s - self.noise_level);
    }

    fn update(&mut self, fitness: &[f64]) {
        let n = self.bounds.dim();
        let k = self.k.clone();
        // Rank by penalized fitness, best first.
        let finite: Vec<f64> = fitness
            .iter()
            .map(|f| sane(*f))
            .filter(|f| f.is_finite())
            .collect();
        let spread = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - finite.iter().copied().fold(f64::INFINITY, f64::min);
        // The reference constants scale the penalty by the generation's spread of values, so that
        // it weighs the same whatever the objective's scale (an absolute α lets a mean outside the
        // box drift on a badly scaled, rotated function); classic keeps the absolute α.
        let scale = if k.reference && spread.is_finite() {
            1.0 + spread
        } else {
            1.0
        };
        let scored: Vec<f64> = self
            .pending_u
            .iter()
            .zip(fitness)
            .map(|(u, f)| {
                let dist2: f64 = u.iter().map(|v| (v - v.clamp(0.0, 1.0)).powi(2)).sum();
                sane(*f) - self.config.bound_penalty * dist2 * scale
            })
            .collect();
        let mut order: Vec<usize> = (0..scored.len()).collect();
        order.sort_by(|a, b| scored[*b].total_cmp(&scored[*a]));
        let ys: Vec<DVector<f64>> = order[..k.mu]
            .iter()
            .map(|&i| (&self.pending_u[i] - &self.mean) / self.sigma)
            .collect();
        // Active CMA-ES: the worst λ − μ steps, worst last, for the negative weights.
        let ys_neg: Vec<DVector<f64>> = order[k.mu..]
            .iter()
            .take(k.negative.len())
            .map(|&i| (&self.pending_u[i] - &self.mean) / self.sigma)
            .collect();
        let mut yw = DVector::zeros(n);
        for (w, y) in k.weights.iter().zip(&ys) {
            yw += y * *w;
        }
        self.mean += &yw * self.sigma;
        // C^{-1/2} y_w = B D^{-1} Bᵀ y_w
        let dinv = self.d.map(|v| 1.0 / v);
        let c_inv_sqrt_yw = &self.b * dinv.component_mul(&(self.b.transpose() * &yw));
        self.ps = &self.ps * (1.0 - k.cs) + c_inv_sqrt_yw * (k.cs * (2.0 - k.cs) * k.mueff).sqrt();
        self.gen_since_restart += 1;
        let ps_norm = self.ps.norm();
        let correction = 1.0 - (1.0 - k.cs).powi(2 * self.gen_since_restart as i32);
        let hsig = if k.reference {
            // pycma: ‖p_σ‖² / correction / n − 1 < 1 + 4 / (n + 1).
            ps_norm * ps_norm / correction / n as f64 - 1.0 < 1.0 + 4.0 / (n as f64 + 1.0)
        } else {
            ps_norm / correction.sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * k.chi_n
        };
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc = &self.pc * (1.0 - k.cc) + &yw * (h * (k.cc * (2.0 - k.cc) * k.mueff).sqrt());
        let delta = (1.0 - h) * k.cc * (2.0 - k.cc);
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, y) in k.weights.iter().zip(&ys) {
            rank_mu += (y * y.transpose()) * *w;
        }
        // Negative weights, each rescaled by n / ‖C^{-1/2} y‖² (the tutorial's w°).
        let mut weight_sum = 1.0;
        for (w, y) in k.negative.iter().zip(&ys_neg) {
            let z = dinv.component_mul(&(self.b.transpose() * y));
            let norm2 = z.norm_squared().max(1e-300);
            let w0 = *w * n as f64 / norm2;
            rank_mu += (y * y.transpose()) * w0;
            weight_sum += *w;
        }
        self.c = &self.c * (1.0 + k.c1 * delta - k.c1 - k.cmu * weight_sum)
            + (&self.pc * self.pc.transpose()) * k.c1
            + rank_mu * k.cmu;
        self.sigma *= ((k.cs / k.ds) * (ps_norm / k.chi_n - 1.0)).exp();
        // Eigendecomposition (symmetrized to absorb rounding).
        let sym = (&self.c + self.c.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym.clone());
        self.c = sym;
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
        self.recent_best.push(scored[order[0]]);
        if self.recent_best.len() > 1000 {
            self.recent_best.remove(0);
        }
        self.generation += 1;
        self.last_values = fitness.iter().map(|f| sane(*f)).collect();
        if flat(&self.last_values) {
            self.flat_generations += 1;
        } else {
            self.flat_generations = 0;
        }
        if !k.reference {
            // Classic: restarts as before 2026-12-16, and no termination.
            if self.config.restarts && self.restarts < self.config.max_restarts && self.stalled() {
                self.restarts += 1;
                let lambda = self.k.lambda * 2;
                self.restart(lambda);
            }
        } else if let Some(why) = self.criterion() {
            if self.config.restarts && self.restarts < self.config.max_restarts {
                self.restarts += 1;
                let lambda = self.k.lambda * 2;
                self.restart(lambda);
            } else {
                self.terminated = Some(why);
            }
        }
    }
}

impl Optimizer for Cmaes {
    /// With uncertainty handling, the batch is the λ samples followed by a second copy of the
    /// first λ_reev of them (evaluated with their own noise).
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let n = self.bounds.dim();
        self.reevaluated = 0;
        self.repeats = 1;
        if self.designing {
            self.pending_u = (0..self.config.initial_design)
                .map(|_| DVector::from_fn(n, |_, _| self.rng.random::<f64>()))
                .collect();
            return self.pending_u.iter().map(|u| self.to_box(u)).collect();
        }
        self.pending_u = (0..self.k.lambda)
            .map(|_| {
                let z = DVector::from_fn(n, |_, _| self.rng.sample::<f64, _>(StandardNormal));
                &self.mean + (&self.b * self.d.component_mul(&z)) * self.sigma
            })
            .collect();
        let points: Vec<Vec<f64>> = self.pending_u.iter().map(|u| self.to_box(u)).collect();
        if self.config.noise_handling != NoiseHandling::Uh {
            return points;
        }
        let want = 2.0 + self.k.lambda as f64 / 20.0;
        let extra = usize::from(want.fract() > self.rng.random::<f64>());
        self.reevaluated = (want as usize + extra).min(self.k.lambda);
        self.repeats = (self.evaluations as usize).max(1);
        // Each candidate `repeats` times in a row, then the re-evaluated ones as often again.
        let mut batch = Vec::with_capacity((self.k.lambda + self.reevaluated) * self.repeats);
        for x in points.iter().chain(&points[..self.reevaluated]) {
            for _ in 0..self.repeats {
                batch.push(x.clone());
            }
        }
        batch
    }

    /// A told point that is not the sample asked in its place (a caller's injected point) enters
    /// the update as that point, normalized to the unit box.
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        let lambda = self.pending_u.len();
        let k = self.repeats.max(1);
        assert_eq!(
            fitness.len(),
            (lambda + self.reevaluated) * k,
            "one fitness per sample"
        );
        assert_eq!(points.len(), fitness.len(), "one point per fitness");
        // Repeated evaluations (UH-CMA-ES): each block of `k` is one value, its median; a block
        // whose points differ (a caller's injected point) is told as its first point.
        let (points, fitness): (Vec<Vec<f64>>, Vec<f64>) = if k == 1 {
            (points.to_vec(), fitness.to_vec())
        } else {
            points
                .chunks(k)
                .zip(fitness.chunks(k))
                .map(|(p, f)| {
                    let same: Vec<f64> = p
                        .iter()
                        .zip(f)
                        .filter(|(x, _)| **x == p[0])
                        .map(|(_, v)| sane(*v))
                        .collect();
                    (p[0].clone(), percentile(same, 50.0))
                })
                .unzip()
        };
        let (points, fitness) = (points.as_slice(), fitness.as_slice());
        // UH-CMA-ES: the pairs whose two points are still the same (a caller may have injected
        // a point in place of a sample) measure the noise; their mean ranks them.
        let told = fitness;
        let mut fitness = told[..lambda].to_vec();
        if self.reevaluated > 0 {
            let pairs: Vec<(usize, f64)> = (0..self.reevaluated)
                .filter(|&j| points[lambda + j] == points[j])
                .map(|j| (j, sane(told[lambda + j])))
                .collect();
            self.measure_noise(&fitness, &pairs);
            for (j, again) in &pairs {
                fitness[*j] = 0.5 * (sane(fitness[*j]) + again);
            }
        }
        let points = &points[..lambda];
        for i in 0..points.len() {
            let x = self.to_box(&self.pending_u[i]);
            if x != points[i] {
                let n = self.bounds.dim();
                let b = &self.bounds;
                self.pending_u[i] = DVector::from_fn(n, |d, _| {
                    ((points[i][d] - b.lo[d]) / b.width(d)).clamp(0.0, 1.0)
                });
            }
            let x = self.to_box(&self.pending_u[i]);
            self.best.offer(&x, sane(fitness[i]));
        }
        if self.designing {
            // The initial design: the search starts at its best point.
            let best = (0..lambda)
                .max_by(|a, b| sane(fitness[*a]).total_cmp(&sane(fitness[*b])))
                .expect("a design of at least one point");
            self.mean = self.pending_u[best].map(|v| v.clamp(0.0, 1.0));
            self.designing = false;
            self.pending_u.clear();
            return;
        }
        let restarts = self.restarts;
        self.update(&fitness);
        // A restart measures its noise afresh: the old population's measure does not adapt it.
        if self.reevaluated > 0 && self.restarts == restarts {
            let alpha = 1.0 + 2.0 / (self.bounds.dim() as f64 + 10.0);
            let most = self.config.max_evaluations.max(1) as f64;
            if self.noise_level > 0.0 {
                self.sigma *= alpha;
                self.evaluations = (self.evaluations * alpha).min(most);
            } else {
                self.evaluations = (self.evaluations * alpha.powf(-0.25)).max(1.0);
            }
        }
        self.pending_u.clear();
        self.reevaluated = 0;
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.get()
    }

    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn termination(&self) -> Option<Termination> {
        self.terminated
    }
}

/// The reference's flat fitness: the generation's best value (maximized) no better than the value
/// at rank ⌊0.75 λ⌋ of the values sorted best first.
fn flat(values: &[f64]) -> bool {
    let mut v = values.to_vec();
    v.sort_by(|a, b| b.total_cmp(a));
    !v.is_empty() && v[0] <= v[(0.75 * v.len() as f64) as usize]
}

/// Ranks of `values` (0 = the highest), equal values sharing the mean of their positions.
fn mean_ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|a, b| values[*b].total_cmp(&values[*a]));
    let mut rank = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let mean = 0.5 * (start + end - 1) as f64;
        for &i in &order[start..end] {
            rank[i] = mean;
        }
        start = end;
    }
    rank
}

fn one_evaluation() -> f64 {
    1.0
}

/// The `p`-th percentile (0..100) of `data`, interpolated as the reference implementation's
/// `prctile`: position p·n/100 − 0.5 between the sorted values.
fn percentile(mut data: Vec<f64>, p: f64) -> f64 {
    data.sort_by(f64::total_cmp);
    let n = data.len();
    let fi = p * n as f64 / 100.0 - 0.5;
    if fi <= 0.0 {
        data[0]
    } else if fi >= (n - 1) as f64 {
        data[n - 1]
    } else {
        let i = fi as usize;
        (i as f64 + 1.0 - fi) * data[i] + (fi - i as f64) * data[i + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::functions::Function;

    #[test]
    fn default_population_is_4_plus_3_ln_d() {
        let c = Cmaes::new(CmaesConfig::default(), Bounds::cube(10, -5.0, 5.0), 0);
        assert_eq!(c.population(), 10);
        let c = Cmaes::new(CmaesConfig::default(), Bounds::cube(2, -5.0, 5.0), 0);
        assert_eq!(c.population(), 6);
    }

    #[test]
    fn candidates_lie_in_the_box_even_when_the_optimum_is_on_a_bound() {
        let b = Bounds::cube(3, 1.0, 2.0);
        let mut c = Cmaes::new(CmaesConfig::default(), b.clone(), 5);
        for _ in 0..200 {
            let xs = c.ask();
            assert!(xs.iter().all(|x| b.contains(x)));
            // Optimum at the lower corner (1, 1, 1): outside the interior.
            let f: Vec<f64> = xs.iter().map(|x| -x.iter().sum::<f64>()).collect();
            c.tell(&xs, &f);
        }
        let (x, _) = c.best().unwrap();
        assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-6), "{x:?}");
    }

    #[test]
    fn ipop_restarts_double_the_population() {
        let cfg = CmaesConfig {
            restarts: true,
            ..Default::default()
        };
        let mut c = Cmaes::new(cfg, Bounds::cube(2, -5.12, 5.12), 3);
        let lambda0 = c.population();
        for _ in 0..3000 {
            let xs = c.ask();
            let f: Vec<f64> = xs.iter().map(|x| -Function::Rastrigin.eval(x)).collect();
            c.tell(&xs, &f);
            if c.restarts > 0 {
                break;
            }
        }
        assert!(c.restarts > 0);
        assert_eq!(c.population(), 2 * lambda0);
    }

    fn constants(n: usize) -> Constants {
        let lambda = 4 + (3.0 * (n as f64).ln()).floor() as usize;
        Constants::new(n, lambda, CovarianceUpdate::Active)
    }

    #[test]
    fn active_strategy_parameters_follow_the_published_formulas() {
        for n in [2usize, 5, 10, 40] {
            let k = constants(n);
            let nf = n as f64;
            let lambda = k.lambda as f64;
            assert_eq!(k.lambda, 4 + (3.0 * nf.ln()).floor() as usize);
            assert_eq!(k.mu, k.lambda / 2);
            // Positive weights sum to one; μ_eff from them.
            let sum: f64 = k.weights.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "n = {n}");
            let mueff = 1.0 / k.weights.iter().map(|w| w * w).sum::<f64>();
            assert!((k.mueff - mueff).abs() < 1e-12);
            let c1 = (lambda / 6.0).min(1.0) * 2.0 / ((nf + 1.3).powi(2) + mueff);
            let cmu = (1.0 - c1)
                .min(2.0 * (0.25 + mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
            assert!(
                (k.c1 - c1).abs() < 1e-15 && (k.cmu - cmu).abs() < 1e-15,
                "n = {n}"
            );
            let cs = (mueff + 2.0) / (nf + mueff + 5.0);
            assert!((k.cs - cs).abs() < 1e-15);
            assert!(
                (k.ds - (1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs))
                    .abs()
                    < 1e-15
            );
            assert!((k.cc - (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf)).abs() < 1e-15);
            // Negative weights: λ − μ of them (one may be zero for odd λ), summing to
            // −min(1 + c1/cμ, 1 + 2 μ_eff⁻/(μ_eff + 2), (1 − c1 − cμ)/(n cμ)).
            assert_eq!(k.negative.len(), k.lambda - k.mu);
            assert!(k.negative.iter().all(|w| *w <= 0.0));
            let raw: Vec<f64> = (k.mu + 1..=k.lambda)
                .map(|i| ((lambda + 1.0) / 2.0).ln() - (i as f64).ln())
                .collect();
            let sneg: f64 = raw.iter().map(|w| w.abs()).sum();
            let mueff_neg = sneg * sneg / raw.iter().map(|w| w * w).sum::<f64>();
            let want = (1.0 + c1 / cmu)
                .min(1.0 + 2.0 * mueff_neg / (mueff + 2.0))
                .min((1.0 - c1 - cmu) / (nf * cmu));
            let got: f64 = -k.negative.iter().sum::<f64>();
            assert!((got - want).abs() < 1e-12, "n = {n}: {got} vs {want}");
        }
        // The classic update has no negative weights.
        assert!(
            Constants::new(10, 10, CovarianceUpdate::Classic)
                .negative
                .is_empty()
        );
    }

    #[test]
    fn active_updates_keep_the_covariance_positive_definite() {
        let mut c = Cmaes::new(CmaesConfig::default(), Bounds::cube(10, -5.0, 5.0), 8);
        for _ in 0..400 {
            let xs = c.ask();
            let f: Vec<f64> = xs
                .iter()
                .map(|x| -Function::RotatedEllipsoid.eval(x))
                .collect();
            c.tell(&xs, &f);
            let eig = SymmetricEigen::new(c.c.clone());
            assert!(eig.eigenvalues.min() > 0.0, "{}", eig.eigenvalues);
            if c.termination().is_some() {
                break;
            }
        }
    }

    #[test]
    fn each_termination_criterion_fires_on_its_case() {
        let fresh = || Cmaes::new(CmaesConfig::default(), Bounds::cube(4, -1.0, 1.0), 1);
        assert_eq!(fresh().criterion(), None);
        let mut c = fresh();
        c.d[0] = 1e-8;
        assert_eq!(c.criterion(), Some(Termination::ConditionCov));
        let mut c = fresh();
        c.sigma = 1e-13;
        assert_eq!(c.criterion(), Some(Termination::TolX));
        let mut c = fresh();
        c.recent_best = vec![2.5; 100];
        c.last_values = vec![2.5; c.population()];
        assert_eq!(c.criterion(), Some(Termination::TolFun));
        let mut c = fresh();
        // Generation bests that get worse over the stagnation window.
        c.recent_best = (0..1000).map(|i| -(i as f64)).collect();
        c.gen_since_restart = 1000;
        assert_eq!(c.criterion(), Some(Termination::Stagnation));
        // Improving bests are not stagnation.
        c.recent_best = (0..1000).map(|i| i as f64).collect();
        assert_eq!(c.criterion(), None);
    }

    #[test]
    fn flat_fitness_terminates_after_two_flat_generations() {
        let lambda = 8;
        let config = CmaesConfig {
            population: Some(lambda),
            ..CmaesConfig::default()
        };
        let mut c = Cmaes::new(config, Bounds::cube(4, -1.0, 1.0), 3);
        // Six of eight tie at the top (ranks 0..=6 would need seven): not flat.
        let mut values = vec![-80.0; lambda];
        values[7] = -90.0;
        values[6] = -85.0;
        let tell = |c: &mut Cmaes, v: &[f64]| {
            let xs = c.ask();
            c.tell(&xs, v);
        };
        tell(&mut c, &values);
        assert_eq!(c.termination(), None);
        assert_eq!(c.flat_generations, 0);
        // Seven tie (rank ⌊0.75·8⌋ = 6 is among them): flat; a second flat generation ends it.
        values[6] = -80.0;
        tell(&mut c, &values);
        assert_eq!(c.flat_generations, 1);
        assert_eq!(c.termination(), None);
        tell(&mut c, &values);
        assert_eq!(c.termination(), Some(Termination::TolFlatFitness));
        assert!(flat(&[3.0; 5]) && !flat(&[3.0, 2.0, 1.0, 0.0]) && !flat(&[]));
    }

    #[test]
    fn an_initial_design_starts_the_search_at_its_best_point() {
        let config = CmaesConfig {
            initial_design: 20,
            ..CmaesConfig::default()
        };
        let bounds = Bounds::cube(3, -2.0, 2.0);
        let mut c = Cmaes::new(config, bounds.clone(), 4);
        let design = c.ask();
        assert_eq!(design.len(), 20);
        assert!(design.iter().flatten().all(|v| (-2.0..=2.0).contains(v)));
        let f: Vec<f64> = design.iter().map(|x| -x[0].abs()).collect();
        c.tell(&design, &f);
        let best = (0..20).max_by(|a, b| f[*a].total_cmp(&f[*b])).unwrap();
        let mean = c.mean();
        for (m, d) in mean.iter().zip(&design[best]) {
            assert!((m - d).abs() < 1e-12, "{mean:?} vs {:?}", design[best]);
        }
        assert_eq!(c.best().unwrap().1, f[best]);
        // Then CMA-ES proper: λ samples around it.
        assert_eq!(c.ask().len(), c.population());
        // A given start skips the design.
        let mut c = Cmaes::new(config, bounds, 4);
        c.start_at(&[0.5, 0.5, 0.5], 0.1);
        assert_eq!(c.ask().len(), c.population());
    }

    #[test]
    fn equal_values_share_their_mean_rank() {
        assert_eq!(
            mean_ranks(&[1.0, 5.0, 1.0, 3.0, 1.0]),
            vec![3.0, 0.0, 3.0, 1.0, 3.0]
        );
        assert_eq!(mean_ranks(&[2.0, 1.0]), vec![0.0, 1.0]);
    }

    #[test]
    fn re_evaluations_that_repeat_their_values_measure_no_noise() {
        let config = CmaesConfig {
            noise_handling: NoiseHandling::Uh,
            ..CmaesConfig::default()
        };
        let mut c = Cmaes::new(config, Bounds::cube(6, -1.0, 1.0), 3);
        let lambda = c.population();
        // Most of the generation fails alike (a constant score) and the re-evaluated candidates,
        // among them, score exactly what they scored first.
        let mut first = vec![-80.0; lambda];
        first[lambda - 1] = 3.0;
        first[lambda - 2] = 1.0;
        let pairs: Vec<(usize, f64)> = (0..3).map(|j| (j, -80.0)).collect();
        c.measure_noise(&first, &pairs);
        assert!(c.noise_level < 0.0, "{}", c.noise_level);
        // Re-evaluations that swap the top and the bottom are noise.
        let mut c = Cmaes::new(config, Bounds::cube(6, -1.0, 1.0), 3);
        let first: Vec<f64> = (0..lambda).map(|i| -(i as f64)).collect();
        let pairs = vec![(0, -(lambda as f64)), (lambda - 1, 1.0)];
        c.measure_noise(&first, &pairs);
        assert!(c.noise_level > 0.0, "{}", c.noise_level);
    }

    #[test]
    fn an_ipop_restart_starts_its_noise_handling_afresh() {
        let config = CmaesConfig {
            restarts: true,
            noise_handling: NoiseHandling::Uh,
            ..CmaesConfig::default()
        };
        let mut c = Cmaes::new(config, Bounds::cube(4, -1.0, 1.0), 5);
        c.evaluations = 7.0;
        c.noise_level = 0.4;
        let lambda = c.population();
        for _ in 0..2 {
            let xs = c.ask();
            let f = vec![-80.0; xs.len()];
            c.tell(&xs, &f);
        }
        assert_eq!((c.restarts, c.population()), (1, 2 * lambda));
        assert_eq!((c.evaluations, c.noise_level), (1.0, 0.0));
        assert_eq!(c.sigma, c.config.sigma0);
        assert_eq!(c.termination(), None);
    }
}
