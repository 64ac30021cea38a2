//! The paper's GA (SPEC.md §5): real-valued genes; each generation the population's fitness is
//! shifted by its minimum (so all are ≥ 0), R parents are drawn by roulette wheel, paired for
//! one-point crossover (two children per pair), each child gene is replaced with probability p_m by
//! a uniform draw inside its limits, and only the S_m fittest of parents and children survive.

use crate::{BestSoFar, Bounds, Optimizer, sane};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// GA settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// Initial individuals S_i.
    pub initial: usize,
    /// Maximum population S_m (survivors per generation).
    pub max_population: usize,
    /// Individuals selected for reproduction per generation, R (children per generation).
    pub selected: usize,
    /// Per-gene mutation probability p_m.
    pub mutation: f64,
}

impl Default for GaConfig {
    /// The paper's settings (GaConfig::table3).
    fn default() -> Self {
        GaConfig::table3()
    }
}

impl GaConfig {
    /// Table 3: S_i = 20, S_m = 20, R = 10, p_m = 0.05.
    pub fn table3() -> GaConfig {
        GaConfig {
            initial: 20,
            max_population: 20,
            selected: 10,
            mutation: 0.05,
        }
    }
}

/// One individual: genes and fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// The chromosome.
    pub genes: Vec<f64>,
    /// Its fitness.
    pub fitness: f64,
}

/// The GA's population, generator and pending children.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Ga {
    /// Settings.
    pub config: GaConfig,
    bounds: Bounds,
    rng: ChaCha8Rng,
    /// The current (evaluated) population, fittest first.
    pub population: Vec<Individual>,
    pending: Vec<Vec<f64>>,
    best: BestSoFar,
}

impl Ga {
    /// A GA whose first ask is S_i uniform individuals.
    pub fn new(config: GaConfig, bounds: Bounds, seed: u64) -> Ga {
        Ga {
            config,
            bounds,
            rng: ChaCha8Rng::seed_from_u64(seed),
            population: Vec::new(),
            pending: Vec::new(),
            best: BestSoFar::new(),
        }
    }

    /// Checks a state read from a checkpoint: every individual and pending child has the box's
    /// dimension.
    pub fn validate(&self) -> Result<(), String> {
        let d = self.bounds.dim();
        for (i, ind) in self.population.iter().enumerate() {
            if ind.genes.len() != d || !ind.genes.iter().all(|v| v.is_finite()) {
                return Err(format!(
                    "individual {i} is not a finite point of the {d}-D search box"
                ));
            }
        }
        if self.pending.iter().any(|g| g.len() != d) {
            return Err(format!(
                "a pending child does not have the search space's {d} dimensions"
            ));
        }
        Ok(())
    }

    fn uniform_gene(&mut self, d: usize) -> f64 {
        self.bounds.lo[d] + self.rng.random::<f64>() * self.bounds.width(d)
    }

    /// Roulette-wheel draw of one parent index over fitness shifted by the minimum.
    fn roulette(&mut self, weights: &[f64], total: f64) -> usize {
        if total <= 0.0 || !total.is_finite() {
            return self.rng.random_range(0..weights.len());
        }
        let mut r = self.rng.random::<f64>() * total;
        for (i, w) in weights.iter().enumerate() {
            if r < *w {
                return i;
            }
            r -= w;
        }
        weights.len() - 1
    }

    fn children(&mut self) -> Vec<Vec<f64>> {
        let min = self
            .population
            .iter()
            .map(|i| i.fitness)
            .fold(f64::INFINITY, f64::min);
        let weights: Vec<f64> = self
            .population
            .iter()
            .map(|i| {
                let w = i.fitness - min;
                if w.is_finite() { w } else { 0.0 }
            })
            .collect();
        let total: f64 = weights.iter().sum();
        let parents: Vec<usize> = (0..self.config.selected)
            .map(|_| self.roulette(&weights, total))
            .collect();
        let dim = self.bounds.dim();
        let mut kids = Vec::with_capacity(parents.len());
        for pair in parents.chunks(2) {
            let a = &self.population[pair[0]].genes;
            let b = &self.population[*pair.get(1).unwrap_or(&pair[0])].genes;
            let cut = if dim > 1 {
                self.rng.random_range(1..dim)
            } else {
                0
            };
            let mut c1: Vec<f64> = a[..cut].iter().chain(&b[cut..]).copied().collect();
            let mut c2: Vec<f64> = b[..cut].iter().chain(&a[cut..]).copied().collect();
            for child in [&mut c1, &mut c2] {
                for d in 0..dim {
                    if self.rng.random::<f64>() < self.config.mutation {
                        child[d] = self.uniform_gene(d);
                    }
                }
            }
            kids.push(c1);
            if pair.len() == 2 {
                kids.push(c2);
            }
        }
        kids
    }
}

impl Optimizer for Ga {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        self.pending = if self.population.is_empty() {
            (0..self.config.initial.max(1))
                .map(|_| {
                    (0..self.bounds.dim())
                        .map(|d| self.uniform_gene(d))
                        .collect()
                })
                .collect()
        } else {
            self.children()
        };
        self.pending.clone()
    }

    /// The told points join the population (a caller's injected point replaces the child asked
    /// in its place).
    fn tell(&mut self, points: &[Vec<f64>], fitness: &[f64]) {
        assert_eq!(fitness.len(), self.pending.len(), "one fitness per child");
        assert_eq!(points.len(), fitness.len(), "one point per fitness");
        self.pending.clear();
        for (genes, &f) in points.iter().map(|x| self.bounds.clamp(x)).zip(fitness) {
            let f = sane(f);
            self.best.offer(&genes, f);
            self.population.push(Individual { genes, fitness: f });
        }
        // Survival of the fittest: a stable sort keeps older individuals first among equals.
        self.population
            .sort_by(|a, b| b.fitness.total_cmp(&a.fitness));
        self.population.truncate(self.config.max_population.max(1));
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.get()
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
    fn population_never_exceeds_sm_and_never_loses_its_best() {
        let b = Bounds::cube(5, -5.0, 5.0);
        let mut ga = Ga::new(GaConfig::table3(), b.clone(), 11);
        let mut best = f64::NEG_INFINITY;
        for g in 0..80 {
            let kids = ga.ask();
            assert_eq!(kids.len(), if g == 0 { 20 } else { 10 });
            assert!(kids.iter().all(|k| b.contains(k)));
            let f: Vec<f64> = kids.iter().map(|x| -Function::Rastrigin.eval(x)).collect();
            ga.tell(&kids, &f);
            assert!(ga.population.len() <= 20);
            let pop_best = ga.population[0].fitness;
            assert!(pop_best >= best, "generation {g} lost its best");
            best = pop_best;
            assert_eq!(ga.best().unwrap().1, best);
        }
    }

    #[test]
    fn roulette_handles_all_equal_and_negative_fitness() {
        let mut ga = Ga::new(GaConfig::table3(), Bounds::cube(3, 0.0, 1.0), 2);
        let kids = ga.ask();
        ga.tell(&kids, &vec![-80.0; kids.len()]);
        let kids = ga.ask();
        assert_eq!(kids.len(), 10);
        ga.tell(&kids, &vec![f64::NAN; kids.len()]);
        assert!(ga.population.iter().all(|i| i.fitness == -80.0));
    }
}
