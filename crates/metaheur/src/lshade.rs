//! L-SHADE: differential evolution with success-history parameter adaptation and linear
//! population size reduction (Tanabe & Fukunaga, "Improving the search performance of SHADE
//! using linear population size reduction", IEEE CEC 2014; SHADE: CEC 2013).
//!
//! Not one of the thesis's algorithms: it is the crate's general-purpose default for users of
//! `metaheur` alone (the family that has won the CEC real-parameter competitions since 2014),
//! with the paper's settings as defaults. The TAR and ORPP keep the thesis's solvers.
//!
//! Per generation, for each member `i`:
//! - a memory slot `r` is drawn from the `H` entries; `CR_i ~ N(M_CR[r], 0.1)` clipped to
//!   `[0, 1]` (0 when the slot holds the terminal value), `F_i ~ Cauchy(M_F[r], 0.1)` drawn
//!   again while `≤ 0`, capped at 1;
//! - mutation current-to-pbest/1, `v = x_i + F_i (x_pbest − x_i) + F_i (x_r1 − x̃_r2)`:
//!   `x_pbest` one of the best `max(2, round(p N))` members, `x_r1` a member, `x̃_r2` a member
//!   or an archived parent (all distinct from each other and from `i`); a coordinate outside
//!   the bounds is set midway between the parent's and the violated bound;
//! - binomial crossover with one forced coordinate; the trial replaces its parent when it is
//!   no worse, and when it is strictly better the parent goes to the archive and `(F_i, CR_i)`
//!   with the improvement `Δf_i` are recorded.
//!
//! After the generation, memory slot `k` (cycling) takes the weighted Lehmer means of the
//! recorded `F` and `CR` (weights `Δf_i / ΣΔf`; `CR`'s slot becomes terminal once every
//! successful `CR` was 0), the population shrinks linearly with the run's progress from its
//! initial size to `population_min` (the worst members leave), and the archive is cut at random
//! to `archive_rate` times the population. Without an evaluation, iteration or time limit the
//! progress stays 0 and the population keeps its size (SHADE).

use rand::RngExt;
use rand_distr::Distribution;
use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, midway_into_bounds, ranking};
use crate::rng::Rng;

/// L-SHADE parameters; `Default` is the paper's (CEC 2014): `N_init = 18 D`, `N_min = 4`,
/// `H = 6`, `p = 0.11`, `r_arc = 2.6`, memories starting at 0.5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LshadeConfig {
    /// Initial population; `None`: 18 × the problem's dimension (at least `population_min`).
    pub population: Option<usize>,
    /// Population at the end of the run (at least 4).
    pub population_min: usize,
    /// Entries `H` of the success-history memories.
    pub memory: usize,
    /// The pbest is one of the best `max(2, round(p_best × N))` members.
    pub p_best: f64,
    /// Archive size relative to the population.
    pub archive_rate: f64,
    /// Initial value of every `M_F` entry.
    pub f_init: f64,
    /// Initial value of every `M_CR` entry.
    pub cr_init: f64,
}

impl Default for LshadeConfig {
    fn default() -> Self {
        LshadeConfig {
            population: None,
            population_min: 4,
            memory: 6,
            p_best: 0.11,
            archive_rate: 2.6,
            f_init: 0.5,
            cr_init: 0.5,
        }
    }
}

/// The L-SHADE solver.
#[derive(Debug, Clone)]
pub struct Lshade {
    config: LshadeConfig,
    n_init: usize,
    x: Vec<Vec<f64>>,
    costs: Vec<f64>,
    trials: Vec<Vec<f64>>,
    trial_costs: Vec<f64>,
    archive: Vec<Vec<f64>>,
    m_f: Vec<f64>,
    /// `None` is the terminal value ⊥ (crossover off).
    m_cr: Vec<Option<f64>>,
    slot: usize,
}

impl Lshade {
    /// An L-SHADE with these parameters.
    pub fn new(config: LshadeConfig) -> Self {
        Lshade {
            config,
            n_init: 0,
            x: vec![],
            costs: vec![],
            trials: vec![],
            trial_costs: vec![],
            archive: vec![],
            m_f: vec![],
            m_cr: vec![],
            slot: 0,
        }
    }

    /// The initial population for a problem of `dim` dimensions.
    pub fn initial_population(&self, dim: usize) -> usize {
        self.config
            .population
            .unwrap_or(18 * dim)
            .max(self.config.population_min)
    }
}

impl Default for Lshade {
    fn default() -> Self {
        Lshade::new(LshadeConfig::default())
    }
}

/// A member index in `0..n` other than those in `not`.
fn other(rng: &mut Rng, n: usize, not: &[usize]) -> usize {
    loop {
        let c = rng.random_range(0..n);
        if !not.contains(&c) {
            return c;
        }
    }
}

/// `F ~ Cauchy(m, 0.1)`, drawn again while `≤ 0`, capped at 1 (non-finite draws count as
/// `≤ 0`).
fn draw_f(rng: &mut Rng, m: f64) -> f64 {
    loop {
        let u: f64 = rng.random();
        let f = m + 0.1 * (std::f64::consts::PI * (u - 0.5)).tan();
        if f.is_finite() && f > 0.0 {
            return f.min(1.0);
        }
    }
}

/// The weighted Lehmer mean `Σ w s² / Σ w s`, `None` when the denominator is 0.
fn lehmer(values: &[f64], weights: &[f64]) -> Option<f64> {
    let num: f64 = values.iter().zip(weights).map(|(s, w)| w * s * s).sum();
    let den: f64 = values.iter().zip(weights).map(|(s, w)| w * s).sum();
    (den > 0.0).then(|| num / den)
}

impl Solver for Lshade {
    fn name(&self) -> &str {
        "lshade"
    }

    fn validate(&self, dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("lshade.population_min", c.population_min, 4)?;
        if let Some(n) = c.population {
            check_population("lshade.population", n, 4)?;
        }
        check_population("lshade.population", self.initial_population(dim), 4)?;
        check_population("lshade.memory", c.memory, 1)?;
        check_range("lshade.p_best", c.p_best, 0.0, 1.0)?;
        check_range("lshade.archive_rate", c.archive_rate, 0.0, 100.0)?;
        check_range("lshade.f_init", c.f_init, 0.0, 1.0)?;
        check_range("lshade.cr_init", c.cr_init, 0.0, 1.0)
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.initial_population(ctx.dim());
        self.n_init = n;
        self.x = initial_points(ctx, n);
        self.costs = vec![0.0; n];
        ctx.evaluate(&mut self.x, &mut self.costs);
        self.trials = self.x.clone();
        self.trial_costs = vec![0.0; n];
        self.archive.clear();
        self.m_f = vec![self.config.f_init; self.config.memory];
        self.m_cr = vec![Some(self.config.cr_init); self.config.memory];
        self.slot = 0;
    }

    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = self.config.clone();
        let n = self.x.len();
        let b = ctx.bounds().clone();
        let dim = b.dim();
        let ranks = ranking(&self.costs);
        let p_num = ((c.p_best * n as f64).round() as usize).clamp(2, n);
        let pool = n + self.archive.len();
        let mut params = Vec::with_capacity(n);
        let mut streams = ctx.fork(n);
        for (i, rng) in streams.iter_mut().enumerate() {
            let r = rng.random_range(0..c.memory);
            let cr = match self.m_cr[r] {
                None => 0.0,
                Some(m) => {
                    let z: f64 = rand_distr::StandardNormal.sample(rng);
                    (m + 0.1 * z).clamp(0.0, 1.0)
                }
            };
            let f = draw_f(rng, self.m_f[r]);
            params.push((f, cr));
            let pbest = ranks[rng.random_range(0..p_num)];
            let r1 = other(rng, n, &[i]);
            let r2 = other(rng, pool, &[i, r1]);
            let x2 = if r2 < n {
                &self.x[r2]
            } else {
                &self.archive[r2 - n]
            };
            let forced = rng.random_range(0..dim);
            let (xi, xp, x1) = (&self.x[i], &self.x[pbest], &self.x[r1]);
            let trial = &mut self.trials[i];
            for d in 0..dim {
                let parent = xi[d];
                trial[d] = if d == forced || rng.random::<f64>() < cr {
                    let v = parent + f * (xp[d] - parent) + f * (x1[d] - x2[d]);
                    midway_into_bounds(v, parent, b.lower()[d], b.upper()[d])
                } else {
                    parent
                };
            }
        }
        // A trial only matters if it is as good as its parent.
        ctx.evaluate_below(&mut self.trials, &self.costs, &mut self.trial_costs);
        let (mut s_f, mut s_cr, mut delta) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            let (t, p) = (self.trial_costs[i], self.costs[i]);
            if t <= p {
                if t < p {
                    self.archive.push(self.x[i].clone());
                    s_f.push(params[i].0);
                    s_cr.push(params[i].1);
                    // Infinite parents (outside the budget, or infeasible) weigh as much as
                    // the largest finite improvement.
                    delta.push(p - t);
                }
                self.costs[i] = t;
                self.x[i].clone_from(&self.trials[i]);
            }
        }
        if !delta.is_empty() {
            let finite_max = delta
                .iter()
                .copied()
                .filter(|d| d.is_finite())
                .fold(0.0_f64, f64::max);
            for d in &mut delta {
                if !d.is_finite() {
                    *d = if finite_max > 0.0 { finite_max } else { 1.0 };
                }
            }
            let total: f64 = delta.iter().sum();
            let w: Vec<f64> = if total > 0.0 {
                delta.iter().map(|d| d / total).collect()
            } else {
                vec![1.0 / delta.len() as f64; delta.len()]
            };
            if let Some(mf) = lehmer(&s_f, &w) {
                self.m_f[self.slot] = mf;
            }
            let all_zero = s_cr.iter().all(|&v| v == 0.0);
            self.m_cr[self.slot] = match self.m_cr[self.slot] {
                None => None,
                Some(_) if all_zero => None,
                Some(old) => Some(lehmer(&s_cr, &w).unwrap_or(old)),
            };
            self.slot = (self.slot + 1) % c.memory;
        }
        // Linear population size reduction: the worst members leave.
        let target = (c.population_min as f64
            + (self.n_init as f64 - c.population_min as f64) * (1.0 - ctx.progress()))
        .round() as usize;
        let target = target.clamp(c.population_min.min(n), n);
        if target < n {
            let keep = ranking(&self.costs);
            let mut keep: Vec<usize> = keep[..target].to_vec();
            keep.sort_unstable();
            self.x = keep
                .iter()
                .map(|&i| std::mem::take(&mut self.x[i]))
                .collect();
            self.costs = keep.iter().map(|&i| self.costs[i]).collect();
            self.trials.truncate(target);
            self.trial_costs.truncate(target);
        }
        let cap = (c.archive_rate * self.x.len() as f64).round() as usize;
        let rng = ctx.rng();
        while self.archive.len() > cap {
            let k = rng.random_range(0..self.archive.len());
            self.archive.swap_remove(k);
        }
    }

    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}
