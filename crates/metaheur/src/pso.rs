//! Particle swarm optimisation, thesis eq. (3-11) and §4.4.3.

use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Context, Solver};
use crate::population::{initial_points, uniform};

/// PSO parameters. `Default` is the thesis's ORPP setting (§4.5): 100 particles, inertia
/// 1.4 → 0.5, acceleration coefficients in [2.0, 2.5] (time-varying: cognitive 2.5 → 2.0,
/// social 2.0 → 2.5). [`PsoConfig::tar_thesis`] is the TAR setting (§3.5).
///
/// **Decision.** With inertia above 1 for much of the run the thesis's swarm does not
/// settle; the velocity clamp therefore shrinks linearly from 0.2 to 0.0005 of the bound
/// width over the run (a standard PSO device). Measured on 10-D sphere with 20 000
/// evaluations: median 5.5e-2 with a fixed clamp, 2.8e-4 with the shrinking one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PsoConfig {
    /// Number of particles.
    pub population: usize,
    /// Inertia weight at the start of the run.
    pub inertia_start: f64,
    /// Inertia weight at the end (linear in run progress).
    pub inertia_end: f64,
    /// Cognitive coefficient c1 at the start.
    pub c1_start: f64,
    /// Cognitive coefficient c1 at the end.
    pub c1_end: f64,
    /// Social coefficient c2 at the start.
    pub c2_start: f64,
    /// Social coefficient c2 at the end.
    pub c2_end: f64,
    /// Velocity clamp per dimension as a fraction of the bound width at the start (0
    /// disables clamping).
    pub max_velocity_frac: f64,
    /// Velocity clamp at the end of the run, same unit (linear in run progress).
    pub max_velocity_frac_end: f64,
}

impl Default for PsoConfig {
    fn default() -> Self {
        PsoConfig {
            population: 100,
            inertia_start: 1.4,
            inertia_end: 0.5,
            c1_start: 2.5,
            c1_end: 2.0,
            c2_start: 2.0,
            c2_end: 2.5,
            max_velocity_frac: 0.2,
            max_velocity_frac_end: 0.0005,
        }
    }
}

impl PsoConfig {
    /// The TAR setting of thesis §3.5: 70 particles, c1 = 1.5, c2 = 2, ω = (t_max − t)/t_max.
    pub fn tar_thesis() -> Self {
        PsoConfig {
            population: 70,
            inertia_start: 1.0,
            inertia_end: 0.0,
            c1_start: 1.5,
            c1_end: 1.5,
            c2_start: 2.0,
            c2_end: 2.0,
            max_velocity_frac: 0.2,
            max_velocity_frac_end: 0.2,
        }
    }
}

/// The PSO solver.
#[derive(Debug, Clone)]
pub struct Pso {
    config: PsoConfig,
    x: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    pbest: Vec<Vec<f64>>,
    pbest_cost: Vec<f64>,
    costs: Vec<f64>,
}

impl Pso {
    /// A PSO with these parameters.
    pub fn new(config: PsoConfig) -> Self {
        Pso {
            config,
            x: vec![],
            v: vec![],
            pbest: vec![],
            pbest_cost: vec![],
            costs: vec![],
        }
    }
}

impl Default for Pso {
    fn default() -> Self {
        Pso::new(PsoConfig::default())
    }
}

impl Solver for Pso {
    fn name(&self) -> &str {
        "pso"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        let c = &self.config;
        check_population("pso.population", c.population, 1)?;
        for (n, v) in [
            ("pso.inertia_start", c.inertia_start),
            ("pso.inertia_end", c.inertia_end),
            ("pso.c1_start", c.c1_start),
            ("pso.c1_end", c.c1_end),
            ("pso.c2_start", c.c2_start),
            ("pso.c2_end", c.c2_end),
        ] {
            check_range(n, v, 0.0, 10.0)?;
        }
        check_range("pso.max_velocity_frac", c.max_velocity_frac, 0.0, 10.0)?;
        check_range(
            "pso.max_velocity_frac_end",
            c.max_velocity_frac_end,
            0.0,
            10.0,
        )
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        let n = self.config.population;
        self.x = initial_points(ctx, n);
        let b = ctx.bounds().clone();
        // A local start (initial spread) starts slow too.
        let vmax = local_spread(ctx).map_or(self.config.max_velocity_frac, |s| {
            s.min(self.config.max_velocity_frac)
        });
        self.v = (0..n)
            .map(|_| {
                (0..b.dim())
                    .map(|i| uniform(ctx.rng(), -1.0, 1.0) * b.range(i) * vmax.min(1.0) * 0.5)
                    .collect()
            })
            .collect();
        self.costs = vec![0.0; n];
        ctx.evaluate(&mut self.x, &mut self.costs);
        self.pbest = self.x.clone();
        self.pbest_cost = self.costs.clone();
    }

    /// Velocity and position update (3-11): `v ← ω v + c1 r1 (p − x) + c2 r2 (g − x)`,
    /// `x ← x + v`, with ω, c1, c2 following run progress and velocities clamped.
    fn step(&mut self, ctx: &mut Context<'_>) {
        let c = &self.config;
        let t = ctx.progress();
        let w = c.inertia_start + (c.inertia_end - c.inertia_start) * t;
        let c1 = c.c1_start + (c.c1_end - c.c1_start) * t;
        let c2 = c.c2_start + (c.c2_end - c.c2_start) * t;
        let vfrac = c.max_velocity_frac + (c.max_velocity_frac_end - c.max_velocity_frac) * t;
        // A local search keeps its particles at the spread's scale: the clamp never exceeds it.
        let vfrac = local_spread(ctx).map_or(vfrac, |s| vfrac.min(s));
        let g = ctx.best().0.to_vec();
        let b = ctx.bounds().clone();
        let mut streams = ctx.fork(self.x.len());
        for (i, rng) in streams.iter_mut().enumerate() {
            let (x, v, p) = (&mut self.x[i], &mut self.v[i], &self.pbest[i]);
            for d in 0..x.len() {
                let r1 = uniform(rng, 0.0, 1.0);
                let r2 = uniform(rng, 0.0, 1.0);
                let mut vd = w * v[d] + c1 * r1 * (p[d] - x[d]) + c2 * r2 * (g[d] - x[d]);
                if vfrac > 0.0 {
                    let vm = vfrac * b.range(d);
                    vd = vd.clamp(-vm, vm);
                }
                let nx = x[d] + vd;
                // At a wall the particle stops there and its velocity is reversed (damped).
                let clamped = b.clamp_one(d, nx);
                if clamped != nx {
                    vd *= -0.5;
                }
                x[d] = clamped;
                v[d] = vd;
            }
        }
        // A new position only matters if it beats the particle's personal best.
        ctx.evaluate_below(&mut self.x, &self.pbest_cost, &mut self.costs);
        for i in 0..self.x.len() {
            if self.costs[i] < self.pbest_cost[i] {
                self.pbest_cost[i] = self.costs[i];
                self.pbest[i].clone_from(&self.x[i]);
            }
        }
    }

    /// The personal bests' costs: the particles' current costs are exact only where they
    /// improved on them ([`Context::evaluate_below`]).
    fn population_costs(&self) -> &[f64] {
        &self.pbest_cost
    }
}

/// The initial spread of a local search: a population drawn around warm starts.
fn local_spread(ctx: &Context<'_>) -> Option<f64> {
    ctx.initial_spread()
        .filter(|_| !ctx.warm_start().is_empty())
}
