//! The genetic algorithm of thesis §3.4.2: roulette selection with selection pressure,
//! uniform crossover, insertion / inversion / swap mutation, elitist replacement.

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, ranking, roulette};
use crate::rng::Rng;

/// A mutation operator on a gene vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MutationOp {
    /// Move one gene to another position, shifting those between (thesis).
    Insertion,
    /// Reverse a segment of genes (thesis).
    Inversion,
    /// Exchange two genes (thesis).
    Swap,
    /// Add Gaussian noise to one gene (σ shrinking with run progress).
    Gaussian,
}

/// GA parameters. `Default` is the thesis's TAR setting (§3.5): 70 chromosomes, crossover
/// rate 0.99, mutation rate 0.8, selection pressure 8.
///
/// **Decision.** The thesis's three mutations only reorder gene values, which is what a
/// priority-vector route encoding needs but cannot refine a continuous optimum; a fourth,
/// Gaussian, mutation is in the default set (chosen with equal probability) so that the same
/// GA also optimises continuous problems. Remove it from `operators` to run the thesis's GA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// Population size.
    pub population: usize,
    /// Crossover rate: offspring per generation = rate × population.
    pub crossover_rate: f64,
    /// Mutation rate: mutants per generation = rate × population.
    pub mutation_rate: f64,
    /// Roulette selection pressure β: `P ∝ exp(−β (c − c_best)/(c_worst − c_best))`.
    pub selection_pressure: f64,
    /// Mutation operators, one picked uniformly per mutant.
    pub operators: Vec<MutationOp>,
    /// Gaussian mutation σ as a fraction of the bound width at the start of the run.
    pub gaussian_sigma: f64,
}

impl Default for GaConfig {
    fn default() -> Self {
        GaConfig {
            population: 70,
            crossover_rate: 0.99,
            mutation_rate: 0.8,
            selection_pressure: 8.0,
            operators: vec![
                MutationOp::Insertion,
                MutationOp::Inversion,
                MutationOp::Swap,
                MutationOp::Gaussian,
            ],
            gaussian_sigma: 0.1,
        }
    }
}

/// The GA solver.
#[derive(Debug, Clone)]
pub struct Ga {
    config: GaConfig,
    x: Vec<Vec<f64>>,
    costs: Vec<f64>,
}

impl Ga {
    /// A GA with these parameters.
    pub fn new(config: GaConfig) -> Self {
        Ga {
            config,
            x: vec![],
            costs: vec![],
        }
    }
}

impl Default for Ga {
    fn default() -> Self {
        Ga::new(GaConfig::default())
    }
}

/// Applies one mutation operator to `g` in place.
pub fn mutate(
    op: MutationOp,
    g: &mut [f64],
    rng: &mut Rng,
    sigma: &[f64],
    lower: &[f64],
    upper: &[f64],
) {
    let n = g.len();
    if n == 0 {
        return;
    }
    let (mut i, mut j) = (rng.random_range(0..n), rng.random_range(0..n));
    if i > j {
        std::mem::swap(&mut i, &mut j);
    }
    match op {
        MutationOp::Swap => g.swap(i, j),
        MutationOp::Inversion => g[i..=j].reverse(),
        MutationOp::Insertion => {
            // Move gene i to position j (or j to i), keeping the rest in order.
            if rng.random::<bool>() {
                g[i..=j].rotate_left(1)
            } else {
                g[i..=j].rotate_right(1)
            }
        }
        MutationOp::Gaussian => {
            let z: f64 = StandardNormal.sample(rng);
            g[i] = (g[i] + z * sigma[i]).clamp(lower[i], upper[i]);
        }
    }
}

impl Solver for Ga {
    fn name(&self) -> &str {
        "ga"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("ga.population", c.population, 2)?;
        check_range("ga.crossover_rate", c.crossover_rate, 0.0, 10.0)?;
        check_range("ga.mutation_rate", c.mutation_rate, 0.0, 10.0)?;
        check_range("ga.selection_pressure", c.selection_pressure, 0.0, 100.0)?;
        check_range("ga.gaussian_sigma", c.gaussian_sigma, 0.0, 10.0)?;
        if c.operators.is_empty() && c.mutation_rate > 0.0 {
            return Err(MetaheurError::param(
                "ga.operators",
                "[]",
                "at least one operator when mutation_rate > 0",
            ));
        }
        if c.crossover_rate == 0.0 && c.mutation_rate == 0.0 {
            return Err(MetaheurError::param(
                "ga.mutation_rate",
                0,
                "> 0 when crossover_rate is 0 (no offspring otherwise)",
            ));
        }
        Ok(())
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.config.population;
        self.x = initial_points(ctx, n);
        self.costs = vec![0.0; n];
        ctx.evaluate(&mut self.x, &mut self.costs);
    }

    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = self.config.clone();
        let n = self.x.len();
        let b = ctx.bounds().clone();
        let progress = ctx.progress();
        let shrink = (1.0 - progress).powi(2).max(1e-3);
        let sigma: Vec<f64> = (0..b.dim())
            .map(|d| c.gaussian_sigma * b.range(d) * shrink)
            .collect();
        // Selection probabilities from normalised costs.
        let (lo, hi) = self
            .costs
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), v| {
                (a.min(*v), z.max(*v))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        let weights: Vec<f64> = self
            .costs
            .iter()
            .map(|v| {
                if v.is_finite() {
                    (-c.selection_pressure * (v - lo) / span).exp()
                } else {
                    0.0
                }
            })
            .collect();
        let pairs = ((c.crossover_rate * n as f64) / 2.0).round() as usize;
        let mutants = (c.mutation_rate * n as f64).round() as usize;
        let mut streams = ctx.fork(pairs + mutants);
        let mut children: Vec<Vec<f64>> = Vec::with_capacity(2 * pairs + mutants);
        for rng in streams.iter_mut().take(pairs) {
            let (p1, p2) = (roulette(rng, &weights), roulette(rng, &weights));
            let (mut a, mut bb) = (self.x[p1].clone(), self.x[p2].clone());
            for d in 0..a.len() {
                if rng.random::<bool>() {
                    std::mem::swap(&mut a[d], &mut bb[d]);
                }
            }
            children.push(a);
            children.push(bb);
        }
        for rng in streams.iter_mut().skip(pairs) {
            let mut g = self.x[rng.random_range(0..n)].clone();
            if !c.operators.is_empty() {
                let op = c.operators[rng.random_range(0..c.operators.len())];
                mutate(op, &mut g, rng, &sigma, b.lower(), b.upper());
            }
            children.push(g);
        }
        let mut child_costs = vec![0.0; children.len()];
        ctx.evaluate(&mut children, &mut child_costs);
        self.x.extend(children);
        self.costs.extend(child_costs);
        let order = ranking(&self.costs);
        self.x = order
            .iter()
            .take(n)
            .map(|&i| std::mem::take(&mut self.x[i]))
            .collect();
        self.costs = order.iter().take(n).map(|&i| self.costs[i]).collect();
    }

    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::seeded;

    #[test]
    fn permutation_mutations_keep_the_gene_values() {
        let mut rng = seeded(1);
        for op in [
            MutationOp::Insertion,
            MutationOp::Inversion,
            MutationOp::Swap,
        ] {
            for _ in 0..50 {
                let mut g: Vec<f64> = (0..9).map(f64::from).collect();
                mutate(op, &mut g, &mut rng, &[1.0; 9], &[0.0; 9], &[8.0; 9]);
                let mut s = g.clone();
                s.sort_by(f64::total_cmp);
                assert_eq!(s, (0..9).map(f64::from).collect::<Vec<_>>(), "{op:?}");
            }
        }
        let mut g = vec![4.0; 9];
        mutate(
            MutationOp::Gaussian,
            &mut g,
            &mut rng,
            &[100.0; 9],
            &[0.0; 9],
            &[8.0; 9],
        );
        assert!(g.iter().all(|v| (0.0..=8.0).contains(v)));
    }
}
