//! The executor owns a run: seeding, evaluation (counted, budgeted, optionally parallel),
//! best-so-far tracking, termination, observers and the convergence history.
//!
//! A [`Solver`] is `init` + `step` over its own explicit state; everything a solver needs from
//! the run comes through the [`Context`]. Swapping PSO for DE is changing the value passed to
//! [`Executor::new`].
//!
//! A run searches a [`Space`]: [`Continuous`] (a [`Problem`]'s box, points `Vec<f64>`: every
//! population solver, and the default of every type here) or [`Constructive`] (a
//! [`Construction`], points [`Ant`]s: the ant colony, [`Executor::construction`]). Both get
//! the same termination, evaluation budget, warm starts, observers, history and result — as
//! does a space of one's own ([`Executor::over`]).

use std::marker::PhantomData;
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::aco::{Ant, Construction};
use crate::error::MetaheurError;
use crate::problem::{Bounds, Problem};
use crate::rng::{self, Rng};

/// The kind of space a run searches: the problem its solvers see ([`Context::problem`]) and
/// the points they evaluate.
pub trait Space {
    /// A point of the space, as solvers hold and the run evaluates it.
    type Point: Clone + Send + PartialEq;
    /// The problem solvers see.
    type Problem<'p>: ?Sized + Sync + 'p
    where
        Self: 'p;
    /// The dimension a solver is checked against ([`Solver::validate`]).
    fn dim(problem: &Self::Problem<'_>) -> usize;
    /// Why `x` cannot seed a run ([`Executor::warm_start`]), if it cannot.
    fn check_start(problem: &Self::Problem<'_>, x: &Self::Point) -> Result<(), String>;
    /// Costs of `xs` into `out`; with `below`, each cost need only be exact when it is at or
    /// below its bound ([`Context::evaluate_below`]). May move points to improved ones.
    fn evaluate(
        problem: &Self::Problem<'_>,
        xs: &mut [Self::Point],
        below: Option<&[f64]>,
        out: &mut [f64],
    );
}

/// Continuous search: points are `Vec<f64>` in a [`Problem`]'s bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Continuous;

impl Space for Continuous {
    type Point = Vec<f64>;
    type Problem<'p> = dyn Problem + 'p;
    fn dim(problem: &(dyn Problem + '_)) -> usize {
        problem.bounds().dim()
    }
    fn check_start(problem: &(dyn Problem + '_), x: &Vec<f64>) -> Result<(), String> {
        let dim = problem.bounds().dim();
        if x.len() != dim {
            return Err(format!("has {} values, the problem {dim}", x.len()));
        }
        if !problem.bounds().contains(x) {
            return Err("lies outside the bounds".into());
        }
        Ok(())
    }
    fn evaluate(
        problem: &(dyn Problem + '_),
        xs: &mut [Vec<f64>],
        below: Option<&[f64]>,
        out: &mut [f64],
    ) {
        match below {
            Some(b) => problem.cost_batch_below(xs, b, out),
            None => problem.cost_batch(xs, out),
        }
    }
}

/// Constructive search over a [`Construction`] `C`: points are [`Ant`]s, solutions built
/// component by component with the trail that built them.
pub struct Constructive<C>(PhantomData<fn() -> C>);

impl<C: Construction> Space for Constructive<C> {
    type Point = Ant<C::Solution>;
    type Problem<'p>
        = C
    where
        Self: 'p;
    fn dim(problem: &C) -> usize {
        problem.components()
    }
    fn check_start(problem: &C, x: &Ant<C::Solution>) -> Result<(), String> {
        let n = problem.components();
        match x.trail.iter().find(|&&c| c >= n) {
            Some(c) => Err(format!("its trail has component {c}, the problem {n}")),
            None => Ok(()),
        }
    }
    fn evaluate(problem: &C, xs: &mut [Ant<C::Solution>], _below: Option<&[f64]>, out: &mut [f64]) {
        for (x, o) in xs.iter_mut().zip(out.iter_mut()) {
            *o = problem.evaluate(x);
        }
    }
}

/// Stop when the best cost has stopped improving: after at least `window` iterations, the run
/// ends when the best cost improved by no more than `rel_tol` (relative to its magnitude, at
/// least `abs_tol`) over the last `window` iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stagnation {
    /// Iterations over which an improvement is looked for.
    pub window: usize,
    /// Smallest relative improvement that counts.
    pub rel_tol: f64,
    /// Smallest absolute improvement that counts (for costs near zero).
    pub abs_tol: f64,
}

impl Stagnation {
    /// A stop after `window` iterations that improved the best cost by at most `rel_tol`.
    pub fn new(window: usize, rel_tol: f64) -> Self {
        Stagnation {
            window,
            rel_tol,
            abs_tol: 0.0,
        }
    }

    /// Whether the best costs recorded so far (`best[i]` after iteration `i`, `best[0]` the
    /// initial population) show stagnation at the last one. An infinite best (nothing finite
    /// evaluated yet) that stays infinite is stagnation too; becoming finite is an improvement.
    pub fn reached(&self, best: &[f64]) -> bool {
        let n = best.len();
        if self.window == 0 || n <= self.window {
            return false;
        }
        let (then, now) = (best[n - 1 - self.window], best[n - 1]);
        if now.is_infinite() {
            return then.is_infinite();
        }
        if then.is_infinite() {
            return false;
        }
        let needed = (self.rel_tol * then.abs()).max(self.abs_tol);
        then - now <= needed
    }

    fn validate(&self) -> Result<(), MetaheurError> {
        if self.window == 0 {
            return Err(MetaheurError::Termination(
                "stagnation window must be at least 1 iteration".into(),
            ));
        }
        for (name, v) in [("rel_tol", self.rel_tol), ("abs_tol", self.abs_tol)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(MetaheurError::Termination(format!(
                    "stagnation {name} = {v} (allowed: finite, ≥ 0)"
                )));
            }
        }
        Ok(())
    }
}

/// When a run stops. Every limit that is set is enforced exactly: no more evaluations than
/// `max_evals` are ever made, and no iteration starts after `max_iterations`.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    /// Iterations after the initial population (thesis: `t_max` = 100).
    pub max_iterations: Option<usize>,
    /// Objective evaluations, the initial population included.
    pub max_evals: Option<usize>,
    /// Stop as soon as the best cost is at or below this.
    pub target_cost: Option<f64>,
    /// Wall-time limit (makes a run depend on machine speed; off by default).
    pub max_time: Option<Duration>,
    /// Stop when the best cost stagnates (off by default).
    pub stagnation: Option<Stagnation>,
}

impl Default for Termination {
    fn default() -> Self {
        Termination {
            max_iterations: Some(100),
            max_evals: None,
            target_cost: None,
            max_time: None,
            stagnation: None,
        }
    }
}

impl Termination {
    /// At most `n` iterations.
    pub fn iterations(n: usize) -> Self {
        Termination {
            max_iterations: Some(n),
            ..Termination::none()
        }
    }
    /// At most `n` evaluations (iterations unbounded).
    pub fn evaluations(n: usize) -> Self {
        Termination {
            max_evals: Some(n),
            ..Termination::none()
        }
    }
    /// No limit at all (invalid on its own; combine with a limit).
    pub fn none() -> Self {
        Termination {
            max_iterations: None,
            max_evals: None,
            target_cost: None,
            max_time: None,
            stagnation: None,
        }
    }
    /// Adds an evaluation limit.
    pub fn with_max_evals(mut self, n: usize) -> Self {
        self.max_evals = Some(n);
        self
    }
    /// Adds a target cost.
    pub fn with_target(mut self, c: f64) -> Self {
        self.target_cost = Some(c);
        self
    }
    /// Adds a wall-time limit.
    pub fn with_time(mut self, d: Duration) -> Self {
        self.max_time = Some(d);
        self
    }
    /// Adds a stop on stagnation (see [`Stagnation`]).
    pub fn with_stagnation(mut self, s: Stagnation) -> Self {
        self.stagnation = Some(s);
        self
    }

    /// Why a run with this termination stops now, if it does: checked before each iteration,
    /// in the order target, evaluations, iterations, time, stagnation. `best` holds the best
    /// cost after the initial population and after each iteration so far.
    pub fn check(
        &self,
        iteration: usize,
        evals: usize,
        exhausted: bool,
        elapsed: Duration,
        best: &[f64],
    ) -> Option<StopReason> {
        let now = best.last().copied().unwrap_or(f64::INFINITY);
        if self.target_cost.is_some_and(|t| now <= t) {
            return Some(StopReason::Target);
        }
        if exhausted || self.max_evals.is_some_and(|m| evals >= m) {
            return Some(StopReason::Evaluations);
        }
        if self.max_iterations.is_some_and(|m| iteration >= m) {
            return Some(StopReason::Iterations);
        }
        if self.max_time.is_some_and(|d| elapsed >= d) {
            return Some(StopReason::Time);
        }
        if self.stagnation.is_some_and(|s| s.reached(best)) {
            return Some(StopReason::Stagnation);
        }
        None
    }

    fn validate(&self) -> Result<(), MetaheurError> {
        if self.max_iterations.is_none() && self.max_evals.is_none() && self.max_time.is_none() {
            return Err(MetaheurError::Termination("set max_iterations, max_evals or max_time: a target cost alone may never be reached".into()));
        }
        if self.max_evals == Some(0) {
            return Err(MetaheurError::Termination(
                "max_evals must be at least 1".into(),
            ));
        }
        if let Some(t) = self.target_cost {
            if t.is_nan() {
                return Err(MetaheurError::Termination("target_cost is NaN".into()));
            }
        }
        if let Some(s) = &self.stagnation {
            s.validate()?;
        }
        Ok(())
    }

    /// Checks the termination (a limit is set, values in range).
    pub fn check_valid(&self) -> Result<(), MetaheurError> {
        self.validate()
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// `max_iterations` reached.
    Iterations,
    /// `max_evals` used up.
    Evaluations,
    /// `target_cost` reached.
    Target,
    /// `max_time` elapsed.
    Time,
    /// The best cost stagnated ([`Termination::stagnation`]).
    Stagnation,
    /// The solver stopped itself ([`Solver::converged`]).
    Converged,
}

/// One entry of the convergence history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IterRecord {
    /// Iteration (0 = initial population).
    pub iteration: usize,
    /// Evaluations used so far.
    pub evals: usize,
    /// Best cost so far.
    pub best: f64,
    /// Mean of the finite population costs after the iteration.
    pub mean: f64,
}

/// Receives the history as the run goes.
pub trait Observer {
    /// Called after the initial population and after every iteration.
    fn observe(&mut self, record: &IterRecord);
}

impl<F: FnMut(&IterRecord)> Observer for F {
    fn observe(&mut self, record: &IterRecord) {
        self(record)
    }
}

/// The outcome of a run, its points of type `X` (`Vec<f64>` for a continuous run, an [`Ant`]
/// for a constructive one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult<X = Vec<f64>> {
    /// Name of the solver.
    pub solver: String,
    /// Best point found.
    pub best_x: X,
    /// Its cost.
    pub best_cost: f64,
    /// Evaluations made.
    pub evals: usize,
    /// Iterations made after the initial population.
    pub iterations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Best and mean cost after the initial population and every iteration.
    pub history: Vec<IterRecord>,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// CPU time of the run's thread, seconds (evaluation threads not included).
    pub cpu_s: f64,
    /// The best distinct points evaluated, cheapest first, with their costs — at most the
    /// number asked for with [`Executor::keep_best`] (empty otherwise). Only exact costs are
    /// ranked: a bounded evaluation that passed its bound is left out.
    pub elite: Vec<(X, f64)>,
}

/// What a solver sees of the run over a space `K` ([`Continuous`] unless said).
pub struct Context<'a, K: Space + 'a = Continuous> {
    problem: &'a K::Problem<'a>,
    rng: Rng,
    warm_start: Vec<K::Point>,
    termination: Termination,
    parallel: bool,
    evals: usize,
    iteration: usize,
    exhausted: bool,
    best: Option<K::Point>,
    best_cost: f64,
    started: Instant,
    elite: Elite<K::Point>,
    spread: Option<f64>,
}

/// The `k` cheapest distinct points evaluated so far, cheapest first.
struct Elite<X> {
    k: usize,
    items: Vec<(X, f64)>,
}

impl<X: Clone + PartialEq> Elite<X> {
    fn offer(&mut self, x: &X, c: f64) {
        if self.k == 0 || !c.is_finite() {
            return;
        }
        if self.items.len() == self.k && c >= self.items[self.k - 1].1 {
            return;
        }
        // Ties keep the earlier point first; an identical point is not entered twice.
        let at = self.items.partition_point(|(_, e)| *e <= c);
        if self.items[..at]
            .iter()
            .rev()
            .take_while(|(_, e)| *e == c)
            .any(|(y, _)| y == x)
        {
            return;
        }
        self.items.insert(at, (x.clone(), c));
        self.items.truncate(self.k);
    }
}

impl Context<'_> {
    /// The problem's bounds.
    pub fn bounds(&self) -> &Bounds {
        self.problem.bounds()
    }
    /// The problem's dimension.
    pub fn dim(&self) -> usize {
        self.problem.bounds().dim()
    }
    /// Best point and cost so far (empty and `INFINITY` before any evaluation).
    pub fn best(&self) -> (&[f64], f64) {
        (self.best.as_deref().unwrap_or(&[]), self.best_cost)
    }
}

impl<'a, K: Space + 'a> Context<'a, K> {
    /// The problem the run is over.
    pub fn problem(&self) -> &'a K::Problem<'a> {
        self.problem
    }
    /// Whether the run evaluates in parallel ([`Executor::parallel`]); a solver that does
    /// work of its own per individual (an ant's construction) may follow it.
    pub fn parallel(&self) -> bool {
        self.parallel
    }
    /// The master random stream; use [`fork`](Self::fork) for per-individual streams.
    pub fn rng(&mut self) -> &mut Rng {
        &mut self.rng
    }
    /// `n` per-individual streams forked from the master stream.
    pub fn fork(&mut self, n: usize) -> Vec<Rng> {
        rng::fork(&mut self.rng, n)
    }
    /// Solutions to seed the initial population with.
    pub fn warm_start(&self) -> &[K::Point] {
        &self.warm_start
    }
    /// How far around the warm starts the rest of the initial population is drawn, as a
    /// fraction of each bound's width (`None`: uniformly over the bounds).
    pub fn initial_spread(&self) -> Option<f64> {
        self.spread
    }
    /// The current iteration (0 while initialising).
    pub fn iteration(&self) -> usize {
        self.iteration
    }
    /// Evaluations used so far.
    pub fn evals(&self) -> usize {
        self.evals
    }
    /// Best point and its cost so far (`None` before any evaluation).
    pub fn best_point(&self) -> Option<(&K::Point, f64)> {
        self.best.as_ref().map(|x| (x, self.best_cost))
    }
    /// Evaluations left, if limited.
    pub fn evals_left(&self) -> Option<usize> {
        self.termination
            .max_evals
            .map(|m| m.saturating_sub(self.evals))
    }
    /// Fraction of the run done in `[0, 1]`: the largest of iterations, evaluations and time
    /// used relative to their limits. Schedules (inertia, damping) follow it.
    pub fn progress(&self) -> f64 {
        let t = &self.termination;
        let mut p: f64 = 0.0;
        if let Some(m) = t.max_iterations {
            p = p.max(self.iteration as f64 / m.max(1) as f64);
        }
        if let Some(m) = t.max_evals {
            p = p.max(self.evals as f64 / m as f64);
        }
        if let Some(d) = t.max_time {
            p = p.max(self.started.elapsed().as_secs_f64() / d.as_secs_f64().max(1e-9));
        }
        p.clamp(0.0, 1.0)
    }

    /// Evaluates `xs` into `costs` (same length); a problem may move points to improved ones
    /// ([`Problem::cost_mut`]). Non-finite costs become `INFINITY`. When the evaluation budget
    /// runs out part-way, the remaining points get `INFINITY` without being evaluated, and the
    /// run stops after this iteration.
    pub fn evaluate(&mut self, xs: &mut [K::Point], costs: &mut [f64]) {
        self.evaluate_inner(xs, None, costs);
    }

    /// Evaluates `xs` where each point only matters if it does at least as well as its bound
    /// ([`Problem::cost_mut_below`]): `costs[i]` is exact when `≤ bounds[i]`, otherwise some
    /// value `> bounds[i]`. Counted, budgeted and tracked for the best like
    /// [`evaluate`](Self::evaluate); a point beyond its bound costs more than its bound, which
    /// is never below the best so far when the bound is a cost already evaluated.
    pub fn evaluate_below(&mut self, xs: &mut [K::Point], bounds: &[f64], costs: &mut [f64]) {
        assert_eq!(xs.len(), bounds.len(), "one bound per point");
        self.evaluate_inner(xs, Some(bounds), costs);
    }

    fn evaluate_inner(&mut self, xs: &mut [K::Point], bounds: Option<&[f64]>, costs: &mut [f64]) {
        assert_eq!(xs.len(), costs.len(), "one cost slot per point");
        let n = match self.evals_left() {
            Some(left) => left.min(xs.len()),
            None => xs.len(),
        };
        if n < xs.len() {
            self.exhausted = true;
            for c in &mut costs[n..] {
                *c = f64::INFINITY;
            }
        }
        self.batch(&mut xs[..n], bounds.map(|b| &b[..n]), &mut costs[..n]);
        self.evals += n;
        for c in &mut costs[..n] {
            if !c.is_finite() {
                *c = f64::INFINITY;
            }
        }
        for (i, (x, c)) in xs[..n].iter().zip(&costs[..n]).enumerate() {
            if *c < self.best_cost || self.best.is_none() {
                self.best_cost = *c;
                match &mut self.best {
                    Some(b) => b.clone_from(x),
                    None => self.best = Some(x.clone()),
                }
            }
            if bounds.is_none_or(|b| *c <= b[i]) {
                self.elite.offer(x, *c);
            }
        }
        if self.evals_left() == Some(0) {
            self.exhausted = true;
        }
    }

    /// Evaluates one point (counted like any other).
    pub fn evaluate_one(&mut self, x: &mut K::Point) -> f64 {
        let mut c = [0.0];
        self.evaluate(std::slice::from_mut(x), &mut c);
        c[0]
    }

    fn batch(&self, xs: &mut [K::Point], bounds: Option<&[f64]>, out: &mut [f64]) {
        let problem = self.problem;
        let eval =
            |x: &mut [K::Point], b: Option<&[f64]>, o: &mut [f64]| K::evaluate(problem, x, b, o);
        #[cfg(feature = "parallel")]
        if self.parallel && xs.len() > 1 {
            use rayon::prelude::*;
            // Chunks depend on the batch size only, never on the thread count, so that even a
            // problem whose `cost_batch` looks at its whole chunk gives the same results.
            let chunk = xs.len().div_ceil(16).max(1);
            match bounds {
                Some(b) => xs
                    .par_chunks_mut(chunk)
                    .zip(b.par_chunks(chunk))
                    .zip(out.par_chunks_mut(chunk))
                    .for_each(|((x, b), o)| eval(x, Some(b), o)),
                None => xs
                    .par_chunks_mut(chunk)
                    .zip(out.par_chunks_mut(chunk))
                    .for_each(|(x, o)| eval(x, None, o)),
            }
            return;
        }
        let _ = self.parallel;
        eval(xs, bounds, out);
    }
}

/// An optimiser over a [`Context`] of a space `K` ([`Continuous`] unless said: the population
/// solvers; the ant colony is a `Solver<Constructive<C>>`).
pub trait Solver<K: Space = Continuous> {
    /// Short name, e.g. `"pso"`.
    fn name(&self) -> &str;
    /// Checks the solver's parameters for a problem of dimension `dim`.
    fn validate(&self, dim: usize) -> Result<(), MetaheurError>;
    /// Creates and evaluates the initial population (warm starts included).
    fn init(&mut self, ctx: &mut Context<'_, K>);
    /// One iteration.
    fn step(&mut self, ctx: &mut Context<'_, K>);
    /// Costs of the current population (for the mean in the history).
    fn population_costs(&self) -> &[f64];
    /// Whether the solver has nothing left to search (its step size collapsed, its population
    /// became one point, …): the `Executor` asks after the initial population and after every
    /// iteration, once the termination has not stopped the run, and stops with
    /// [`StopReason::Converged`]. The default: never.
    fn converged(&self) -> bool {
        false
    }
}

impl<K: Space, S: Solver<K> + ?Sized> Solver<K> for Box<S> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn validate(&self, dim: usize) -> Result<(), MetaheurError> {
        (**self).validate(dim)
    }
    fn init(&mut self, ctx: &mut Context<'_, K>) {
        (**self).init(ctx)
    }
    fn step(&mut self, ctx: &mut Context<'_, K>) {
        (**self).step(ctx)
    }
    fn population_costs(&self) -> &[f64] {
        (**self).population_costs()
    }
    fn converged(&self) -> bool {
        (**self).converged()
    }
}

/// Runs a solver on a problem: [`new`](Executor::new) for a continuous one,
/// [`construction`](Executor::construction) for a constructive one.
pub struct Executor<'a, S, K: Space + 'a = Continuous> {
    problem: &'a K::Problem<'a>,
    solver: S,
    termination: Termination,
    seed: u64,
    warm_start: Vec<K::Point>,
    parallel: bool,
    observers: Vec<Box<dyn Observer + 'a>>,
    keep_best: usize,
    spread: Option<f64>,
}

impl<'a, S: Solver> Executor<'a, S> {
    /// A run of `solver` on the continuous `problem` with the default termination (100
    /// iterations), seed 0, parallel evaluation when the `parallel` feature is on.
    pub fn new(problem: &'a dyn Problem, solver: S) -> Self {
        Executor::over(problem, solver)
    }
}

impl<'a, C: Construction + 'a, S: Solver<Constructive<C>>> Executor<'a, S, Constructive<C>> {
    /// A run of `solver` (the ant colony, [`Aco`](crate::Aco), or one of a user's own) on the
    /// construction `problem`, with the defaults of [`new`](Executor::new).
    pub fn construction(problem: &'a C, solver: S) -> Self {
        Executor::over(problem, solver)
    }
}

impl<'a, K: Space + 'a, S: Solver<K>> Executor<'a, S, K> {
    /// A run of `solver` over a space of one's own `K` (name it:
    /// `Executor::<_, MySpace>::over(&problem, solver)`), with the defaults of
    /// [`new`](Executor::new); [`new`](Executor::new) and
    /// [`construction`](Executor::construction) are this for the two built-in spaces.
    pub fn over(problem: &'a K::Problem<'a>, solver: S) -> Self {
        Executor {
            problem,
            solver,
            termination: Termination::default(),
            seed: 0,
            warm_start: Vec::new(),
            parallel: cfg!(feature = "parallel"),
            observers: Vec::new(),
            keep_best: 0,
            spread: None,
        }
    }
    /// Draws the initial population (beyond the warm starts) around the warm starts, with a
    /// standard deviation of `frac` of each bound's width, instead of uniformly over the
    /// bounds: a local search from known good points (a re-plan refining the path it
    /// follows). Solvers that draw initial velocities or steps scale them by it too.
    pub fn initial_spread(mut self, frac: f64) -> Self {
        self.spread = Some(frac);
        self
    }
    /// Keeps the `k` cheapest distinct points evaluated in [`RunResult::elite`] (for a caller
    /// that re-checks the best candidates with another evaluation and falls back to the next).
    pub fn keep_best(mut self, k: usize) -> Self {
        self.keep_best = k;
        self
    }
    /// Sets the termination.
    pub fn termination(mut self, t: Termination) -> Self {
        self.termination = t;
        self
    }
    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Seeds the initial population with these solutions.
    pub fn warm_start(mut self, xs: Vec<K::Point>) -> Self {
        self.warm_start = xs;
        self
    }
    /// Evaluates populations in parallel (needs the `parallel` feature) or not.
    pub fn parallel(mut self, on: bool) -> Self {
        self.parallel = on;
        self
    }
    /// Adds an observer of the history.
    pub fn observe(mut self, o: impl Observer + 'a) -> Self {
        self.observers.push(Box::new(o));
        self
    }

    /// Runs to termination.
    pub fn run(mut self) -> Result<RunResult<K::Point>, MetaheurError> {
        let dim = K::dim(self.problem);
        self.termination.validate()?;
        self.solver.validate(dim)?;
        if let Some(f) = self.spread {
            if !(f.is_finite() && f > 0.0) {
                return Err(MetaheurError::param("initial_spread", f, "> 0"));
            }
        }
        for (i, w) in self.warm_start.iter().enumerate() {
            K::check_start(self.problem, w)
                .map_err(|message| MetaheurError::WarmStart { index: i, message })?;
        }
        let cpu0 = cpu_time::ThreadTime::try_now().ok();
        let mut ctx = Context {
            problem: self.problem,
            rng: rng::seeded(self.seed),
            warm_start: std::mem::take(&mut self.warm_start),
            termination: self.termination.clone(),
            parallel: self.parallel,
            evals: 0,
            iteration: 0,
            exhausted: false,
            best: None,
            best_cost: f64::INFINITY,
            started: Instant::now(),
            elite: Elite {
                k: self.keep_best,
                items: Vec::new(),
            },
            spread: self.spread,
        };
        let mut history = Vec::new();
        self.solver.init(&mut ctx);
        let record = |ctx: &Context<'_, K>, costs: &[f64]| {
            let finite: Vec<f64> = costs.iter().copied().filter(|c| c.is_finite()).collect();
            let mean = if finite.is_empty() {
                f64::INFINITY
            } else {
                finite.iter().sum::<f64>() / finite.len() as f64
            };
            IterRecord {
                iteration: ctx.iteration,
                evals: ctx.evals,
                best: ctx.best_cost,
                mean,
            }
        };
        let r = record(&ctx, self.solver.population_costs());
        for o in &mut self.observers {
            o.observe(&r);
        }
        history.push(r);
        let mut bests = vec![ctx.best_cost];
        let stop = loop {
            if let Some(stop) = self.termination.check(
                ctx.iteration,
                ctx.evals,
                ctx.exhausted,
                ctx.started.elapsed(),
                &bests,
            ) {
                break stop;
            }
            if self.solver.converged() {
                break StopReason::Converged;
            }
            ctx.iteration += 1;
            self.solver.step(&mut ctx);
            let r = record(&ctx, self.solver.population_costs());
            for o in &mut self.observers {
                o.observe(&r);
            }
            bests.push(r.best);
            history.push(r);
        };
        let cpu_s = match (cpu0, cpu_time::ThreadTime::try_now().ok()) {
            (Some(a), Some(b)) => b.duration_since(a).as_secs_f64(),
            _ => 0.0,
        };
        let Some(best_x) = ctx.best else {
            return Err(MetaheurError::Termination(format!(
                "{} evaluated nothing before it stopped ({stop:?})",
                self.solver.name()
            )));
        };
        Ok(RunResult {
            solver: self.solver.name().to_string(),
            best_x,
            best_cost: ctx.best_cost,
            evals: ctx.evals,
            iterations: ctx.iteration,
            stop,
            history,
            wall_s: ctx.started.elapsed().as_secs_f64(),
            cpu_s,
            elite: ctx.elite.items,
        })
    }
}
