//! The firefly algorithm, thesis eq. (4-23) and §4.4.1.

use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, ranking, uniform};

/// FA parameters. `Default` is the thesis's ORPP setting (§4.5): 100 fireflies, β0 = 2,
/// γ = 1, α0 = 0.4 damped by δ = 0.97 per iteration.
///
/// **Decision.** Distances are measured in coordinates scaled by the bound widths (so that
/// γ = 1 means the same on any domain), and the random step is `α (rand − ½)` times the bound
/// width. Each firefly moves towards every brighter one in turn (brightness from the start of
/// the iteration), takes its random step and is evaluated once: one evaluation per firefly per
/// iteration, which keeps budgets comparable with the other solvers. With β0 = 2 a move
/// `x_i + β (x_j − x_i)` overshoots the brighter firefly and the swarm never settles
/// (measured: median 2.2 on 10-D sphere after 20 000 evaluations), so the attractiveness of
/// one move is capped at `beta_max` = 1, and a move that makes a firefly dimmer is undone
/// (`greedy`); with both, the median is 9e-5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaConfig {
    /// Number of fireflies.
    pub population: usize,
    /// Attractiveness at distance 0, β0.
    pub beta0: f64,
    /// Light absorption γ.
    pub gamma: f64,
    /// Initial randomisation α0 (a local search, [`Executor::initial_spread`](crate::Executor::initial_spread),
    /// starts at `min(α0, √12 · spread)`).
    pub alpha0: f64,
    /// Damping δ of α per iteration (α_t = α0 δ^t).
    pub damping: f64,
    /// Keep a firefly's old position when its move made it dimmer.
    pub greedy: bool,
    /// Largest attractiveness applied in one move (1 = a firefly moves at most onto the
    /// brighter one; `beta0` itself when larger than this only matters at long range).
    pub beta_max: f64,
}

impl Default for FaConfig {
    fn default() -> Self {
        FaConfig {
            population: 100,
            beta0: 2.0,
            gamma: 1.0,
            alpha0: 0.4,
            damping: 0.97,
            greedy: true,
            beta_max: 1.0,
        }
    }
}

/// The firefly solver.
#[derive(Debug, Clone)]
pub struct Fa {
    config: FaConfig,
    x: Vec<Vec<f64>>,
    costs: Vec<f64>,
    alpha: f64,
}

impl Fa {
    /// An FA with these parameters.
    pub fn new(config: FaConfig) -> Self {
        let alpha = config.alpha0;
        Fa {
            config,
            x: vec![],
            costs: vec![],
            alpha,
        }
    }
}

impl Default for Fa {
    fn default() -> Self {
        Fa::new(FaConfig::default())
    }
}

impl Solver for Fa {
    fn name(&self) -> &str {
        "fa"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("fa.population", c.population, 2)?;
        check_range("fa.beta0", c.beta0, 0.0, 10.0)?;
        check_range("fa.gamma", c.gamma, 0.0, 1e6)?;
        check_range("fa.alpha0", c.alpha0, 0.0, 10.0)?;
        check_range("fa.damping", c.damping, 0.0, 1.0)?;
        check_range("fa.beta_max", c.beta_max, 0.0, 10.0)
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.config.population;
        self.x = initial_points(ctx, n);
        self.costs = vec![0.0; n];
        // A local search (a population drawn around given points with a spread) starts its
        // random step at the same scale: uniform steps of α × width have the standard
        // deviation α/√12 × width, the spread's is spread × width.
        self.alpha = match ctx.initial_spread() {
            Some(spread) => self.config.alpha0.min(12f64.sqrt() * spread),
            None => self.config.alpha0,
        };
        ctx.evaluate(&mut self.x, &mut self.costs);
    }

    /// `x_i ← x_i + β0 e^{−γ r²} (x_j − x_i) + α (rand − ½)` for every brighter `j` (4-23),
    /// then `α ← δ α`.
    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = &self.config;
        let b = ctx.bounds().clone();
        let dim = b.dim();
        let n = self.x.len();
        let inv_range: Vec<f64> = (0..dim)
            .map(|d| {
                if b.range(d) > 0.0 {
                    1.0 / b.range(d)
                } else {
                    0.0
                }
            })
            .collect();
        let order = ranking(&self.costs);
        let start = self.x.clone();
        let mut streams = ctx.fork(n);
        for (i, rng) in streams.iter_mut().enumerate() {
            let xi = &mut self.x[i];
            for &j in &order {
                if self.costs[j] >= self.costs[i] {
                    break; // the rest are no brighter
                }
                let xj = &start[j];
                let mut r2 = 0.0;
                for d in 0..dim {
                    let s = (xj[d] - xi[d]) * inv_range[d];
                    r2 += s * s;
                }
                let beta = (c.beta0 * (-c.gamma * r2).exp()).min(c.beta_max);
                for d in 0..dim {
                    xi[d] += beta * (xj[d] - xi[d]);
                }
            }
            for d in 0..dim {
                xi[d] = b.clamp_one(d, xi[d] + self.alpha * uniform(rng, -0.5, 0.5) * b.range(d));
            }
        }
        if c.greedy {
            // A move is kept only if the firefly is no dimmer than before, so its new cost
            // only matters when it is at most the old one: a bounded evaluation
            // ([`Context::evaluate_below`]) gives the same decisions for less work.
            let mut new_costs = vec![0.0; n];
            ctx.evaluate_below(&mut self.x, &self.costs, &mut new_costs);
            for i in 0..n {
                if new_costs[i] <= self.costs[i] {
                    self.costs[i] = new_costs[i];
                } else {
                    self.x[i].clone_from(&start[i]);
                }
            }
        } else {
            ctx.evaluate(&mut self.x, &mut self.costs);
        }
        self.alpha *= c.damping;
    }

    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}
