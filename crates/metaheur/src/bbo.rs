//! Biogeography-based optimisation, thesis eqs. (3-8)–(3-10) and §4.4.4.

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, ranking};

/// BBO parameters. `Default` is the thesis's ORPP setting (§4.5): 100 habitats, emigration
/// rates μ spread over (0, 1) by rank, λ = 1 − μ, m_max = 0.1, two elites.
/// [`BboConfig::tar_thesis`] is the TAR setting (§3.5: 70 habitats, m_max = 0.5).
///
/// **Decision.** Migration blends rather than copies (`x_i[s] += α (x_j[s] − x_i[s])`, α = 0.9
/// by default, α = 1 is Simon's copy), and mutation adds a Gaussian step of
/// `mutation_scale` × the bound width, so that the algorithm can refine continuous optima.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BboConfig {
    /// Number of habitats.
    pub population: usize,
    /// Largest mutation rate m_max (3-10).
    pub mutation_max: f64,
    /// Standard deviation of a mutation step as a fraction of the bound width.
    pub mutation_scale: f64,
    /// Migration blend α (1 copies the emigrant's variable).
    pub migration_alpha: f64,
    /// Habitats kept unchanged from one generation to the next.
    pub elites: usize,
    /// One emigration rate `μ` for every habitat (immigration `λ = 1 − μ`), as thesis §3.5
    /// sets it (`μ = 0.2`), instead of the rank-based rates of (3-8); the mutation rates
    /// (3-10) stay those of the rank-based species probabilities (with equal rates every
    /// habitat would have the same probability and (3-10) would never mutate). `None`
    /// (default): rank-based.
    pub emigration_rate: Option<f64>,
}

impl Default for BboConfig {
    fn default() -> Self {
        BboConfig {
            population: 100,
            mutation_max: 0.1,
            mutation_scale: 0.02,
            migration_alpha: 0.9,
            elites: 2,
            emigration_rate: None,
        }
    }
}

impl BboConfig {
    /// The TAR setting of thesis §3.5.
    pub fn tar_thesis() -> Self {
        BboConfig {
            population: 70,
            mutation_max: 0.5,
            ..BboConfig::default()
        }
    }
}

/// The BBO solver.
#[derive(Debug, Clone)]
pub struct Bbo {
    config: BboConfig,
    x: Vec<Vec<f64>>,
    costs: Vec<f64>,
    next: Vec<Vec<f64>>,
    next_costs: Vec<f64>,
    /// Emigration, immigration and mutation rate of each rank.
    mu: Vec<f64>,
    lambda: Vec<f64>,
    mutation: Vec<f64>,
    /// Cumulative emigration rates, for roulette picks by binary search.
    mu_cumulative: Vec<f64>,
}

impl Bbo {
    /// A BBO with these parameters.
    pub fn new(config: BboConfig) -> Self {
        Bbo {
            config,
            x: vec![],
            costs: vec![],
            next: vec![],
            next_costs: vec![],
            mu: vec![],
            lambda: vec![],
            mutation: vec![],
            mu_cumulative: vec![],
        }
    }
}

impl Default for Bbo {
    fn default() -> Self {
        Bbo::new(BboConfig::default())
    }
}

/// Rank-based rates for `n` habitats, best first: species count `S = n − k` for rank `k`,
/// `λ_S = 1 − S/(n+1)`, `μ_S = S/(n+1)` (3-8) so both lie in (0, 1); the species
/// probabilities `P_S` are the steady state of the birth–death process (3-8)
/// (`P_{S+1} μ_{S+1} = P_S λ_S`), and the mutation rate is `m_max (1 − P_S / P_max)` (3-10).
pub fn rates(n: usize, m_max: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let s_max = n as f64 + 1.0;
    // Index by species count S = 1..=n (S = n is the best habitat).
    let lam = |s: f64| 1.0 - s / s_max;
    let mu = |s: f64| s / s_max;
    let mut p = vec![0.0; n + 1];
    p[0] = 1.0;
    for s in 0..n {
        p[s + 1] = p[s] * lam(s as f64) / mu((s + 1) as f64);
    }
    let total: f64 = p.iter().sum();
    let pmax = p.iter().copied().fold(0.0, f64::max) / total;
    let (mut mus, mut lams, mut muts) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for k in 0..n {
        let s = (n - k) as f64;
        mus.push(mu(s));
        lams.push(lam(s));
        muts.push(m_max * (1.0 - (p[n - k] / total) / pmax));
    }
    (mus, lams, muts)
}

/// The emigration, immigration and mutation rates of `n` habitats under `config`, best first:
/// [`rates`], with the emigration and immigration rates replaced by `config.emigration_rate`
/// and its complement when it is set.
pub fn habitat_rates(config: &BboConfig, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut mu, mut lambda, mutation) = rates(n, config.mutation_max);
    if let Some(m) = config.emigration_rate {
        mu = vec![m; n];
        lambda = vec![1.0 - m; n];
    }
    (mu, lambda, mutation)
}

impl Solver for Bbo {
    fn name(&self) -> &str {
        "bbo"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("bbo.population", c.population, 2)?;
        check_range("bbo.mutation_max", c.mutation_max, 0.0, 1.0)?;
        check_range("bbo.mutation_scale", c.mutation_scale, 0.0, 10.0)?;
        check_range("bbo.migration_alpha", c.migration_alpha, 0.0, 1.0)?;
        if let Some(m) = c.emigration_rate {
            check_range("bbo.emigration_rate", m, 1e-9, 1.0 - 1e-9)?;
        }
        if c.elites >= c.population {
            return Err(MetaheurError::param(
                "bbo.elites",
                c.elites,
                &format!("below the population ({})", c.population),
            ));
        }
        Ok(())
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.config.population;
        self.x = initial_points(ctx, n);
        self.costs = vec![0.0; n];
        ctx.evaluate(&mut self.x, &mut self.costs);
        self.sort();
        (self.mu, self.lambda, self.mutation) = habitat_rates(&self.config, n);
        self.mu_cumulative = self
            .mu
            .iter()
            .scan(0.0, |acc, m| {
                *acc += m;
                Some(*acc)
            })
            .collect();
        self.next = self.x.clone();
        self.next_costs = vec![0.0; n];
    }

    /// Migration by λ (immigration) and μ (emigration, roulette), mutation by m(S), then the
    /// previous elites replace the worst of the new habitats.
    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = self.config.clone();
        let n = self.x.len();
        let b = ctx.bounds().clone();
        let mut streams = ctx.fork(n);
        for (k, rng) in streams.iter_mut().enumerate() {
            let new = &mut self.next[k];
            new.clone_from(&self.x[k]);
            for d in 0..b.dim() {
                if rng.random::<f64>() < self.lambda[k] {
                    // Roulette on μ (3-8) by binary search of the cumulative rates.
                    let total = self.mu_cumulative[n - 1];
                    let r = rng.random::<f64>() * total;
                    let j = self.mu_cumulative.partition_point(|&c| c <= r).min(n - 1);
                    new[d] += c.migration_alpha * (self.x[j][d] - new[d]);
                }
                if rng.random::<f64>() < self.mutation[k] {
                    let z: f64 = StandardNormal.sample(rng);
                    new[d] = b.clamp_one(d, new[d] + z * c.mutation_scale * b.range(d));
                }
            }
        }
        ctx.evaluate(&mut self.next, &mut self.next_costs);
        let elites: Vec<(Vec<f64>, f64)> = (0..c.elites)
            .map(|k| (self.x[k].clone(), self.costs[k]))
            .collect();
        std::mem::swap(&mut self.x, &mut self.next);
        std::mem::swap(&mut self.costs, &mut self.next_costs);
        self.sort();
        for (i, (ex, ec)) in elites.into_iter().enumerate() {
            let w = n - 1 - i;
            if ec < self.costs[w] {
                self.x[w] = ex;
                self.costs[w] = ec;
            }
        }
        self.sort();
    }

    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}

impl Bbo {
    fn sort(&mut self) {
        let order = ranking(&self.costs);
        self.x = order
            .iter()
            .map(|&i| std::mem::take(&mut self.x[i]))
            .collect();
        self.costs = order.iter().map(|&i| self.costs[i]).collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fixed_emigration_rate_replaces_the_rank_based_migration_only() {
        let c = BboConfig {
            emigration_rate: Some(0.2),
            mutation_max: 0.5,
            ..BboConfig::default()
        };
        let (mu, lam, m) = habitat_rates(&c, 8);
        assert!(mu.iter().all(|&x| x == 0.2) && lam.iter().all(|&x| x == 0.8));
        let (_, _, m_ranked) = rates(8, 0.5);
        assert_eq!(m, m_ranked);
        assert!(m.iter().any(|&x| x > 0.0), "the habitats still mutate");
        let bad = BboConfig {
            emigration_rate: Some(1.0),
            ..BboConfig::default()
        };
        assert!(Bbo::new(bad).validate(3).is_err());
    }

    #[test]
    fn rates_are_rank_ordered() {
        let (mu, lam, m) = rates(10, 0.1);
        assert!(mu.windows(2).all(|w| w[0] > w[1]), "best emigrates most");
        assert!(lam.windows(2).all(|w| w[0] < w[1]));
        for k in 0..10 {
            assert!((mu[k] + lam[k] - 1.0).abs() < 1e-12);
            assert!(mu[k] > 0.0 && mu[k] < 1.0);
            assert!((0.0..=0.1).contains(&m[k]));
        }
        // Middle ranks are the most probable and mutate least.
        assert!(m[5] < m[0] && m[5] < m[9]);
    }
}
