//! Differential evolution, thesis eqs. (4-24)–(4-28).

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, midway_into_bounds, ranking, uniform};
use crate::rng::Rng;

/// The base vector of the mutation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DonorScheme {
    /// Classic rand/1: the base is one random member `x_r3` (4-25).
    Rand,
    /// The thesis's weighted donor (4-26): the base is `Σ (λ_i / Σ λ_j) x_ri` over the three
    /// random members, `λ_j ~ U(0, 1)`.
    Weighted,
    /// DE/best/1: the base is the best member so far (greedy, fast on smooth valleys).
    Best,
}

/// DE parameters. `Default` is the thesis's ORPP setting (§4.5): 100 members, F ∈ [0.2, 0.8]
/// drawn per member and generation, crossover rate 0.2, weighted donor (4-26).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeConfig {
    /// Population size (at least 4: the member and three distinct others).
    pub population: usize,
    /// Lower end of the scale factor F.
    pub f_min: f64,
    /// Upper end of the scale factor F.
    pub f_max: f64,
    /// Binomial crossover rate `r_C` (4-27).
    pub crossover: f64,
    /// Base vector of the mutation.
    pub donor: DonorScheme,
}

impl Default for DeConfig {
    fn default() -> Self {
        DeConfig {
            population: 100,
            f_min: 0.2,
            f_max: 0.8,
            crossover: 0.2,
            donor: DonorScheme::Weighted,
        }
    }
}

/// The DE solver (rand/1/bin or weighted-donor/1/bin).
#[derive(Debug, Clone)]
pub struct De {
    config: DeConfig,
    x: Vec<Vec<f64>>,
    costs: Vec<f64>,
    trials: Vec<Vec<f64>>,
    trial_costs: Vec<f64>,
}

impl De {
    /// A DE with these parameters.
    pub fn new(config: DeConfig) -> Self {
        De {
            config,
            x: vec![],
            costs: vec![],
            trials: vec![],
            trial_costs: vec![],
        }
    }
}

impl Default for De {
    fn default() -> Self {
        De::new(DeConfig::default())
    }
}

fn three_others(rng: &mut Rng, n: usize, i: usize) -> [usize; 3] {
    let mut r = [0usize; 3];
    let mut k = 0;
    while k < 3 {
        let c = rng.random_range(0..n);
        if c != i && !r[..k].contains(&c) {
            r[k] = c;
            k += 1;
        }
    }
    r
}

impl Solver for De {
    fn name(&self) -> &str {
        "de"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("de.population", c.population, 4)?;
        check_range("de.f_min", c.f_min, 0.0, 2.0)?;
        check_range("de.f_max", c.f_max, c.f_min, 2.0)?;
        check_range("de.crossover", c.crossover, 0.0, 1.0)
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.config.population;
        self.x = initial_points(ctx, n);
        self.costs = vec![0.0; n];
        ctx.evaluate(&mut self.x, &mut self.costs);
        self.trials = self.x.clone();
        self.trial_costs = vec![0.0; n];
    }

    /// Mutation (4-25/4-26), binomial crossover (4-27) with one forced coordinate, greedy
    /// selection (4-28). A trial coordinate outside the bounds is set midway between the
    /// parent's coordinate and the violated bound.
    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = self.config.clone();
        let n = self.x.len();
        let b = ctx.bounds().clone();
        let dim = b.dim();
        let best = ranking(&self.costs)[0];
        let mut streams = ctx.fork(n);
        for (i, rng) in streams.iter_mut().enumerate() {
            let r = three_others(rng, n, i);
            let f = uniform(rng, c.f_min, c.f_max);
            let base: Vec<f64> = match c.donor {
                DonorScheme::Rand => self.x[r[2]].clone(),
                DonorScheme::Best => self.x[best].clone(),
                DonorScheme::Weighted => {
                    let l = [
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                    ];
                    let s = (l[0] + l[1] + l[2]).max(1e-12);
                    (0..dim)
                        .map(|d| {
                            (l[0] * self.x[r[0]][d]
                                + l[1] * self.x[r[1]][d]
                                + l[2] * self.x[r[2]][d])
                                / s
                        })
                        .collect()
                }
            };
            let forced = rng.random_range(0..dim);
            let trial = &mut self.trials[i];
            for d in 0..dim {
                let parent = self.x[i][d];
                trial[d] = if d == forced || rng.random::<f64>() < c.crossover {
                    let m = base[d] + f * (self.x[r[0]][d] - self.x[r[1]][d]);
                    midway_into_bounds(m, parent, b.lower()[d], b.upper()[d])
                } else {
                    parent
                };
            }
        }
        // A trial only matters if it is as good as its parent (4-28).
        ctx.evaluate_below(&mut self.trials, &self.costs, &mut self.trial_costs);
        for i in 0..n {
            if self.trial_costs[i] <= self.costs[i] {
                self.costs[i] = self.trial_costs[i];
                self.x[i].clone_from(&self.trials[i]);
            }
        }
    }

    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}
