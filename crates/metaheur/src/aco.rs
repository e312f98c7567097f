//! Ant colony optimisation as a constructive framework (thesis eqs. (3-6), (3-7), §3.4.1).
//!
//! A [`Construction`] problem supplies the construction steps — the components that may follow
//! a partial solution and their heuristic desirability η, how a component extends the partial
//! solution, how a partial solution becomes a solution, and how that is costed. [`Aco`] is a
//! [`Solver`] over such a problem ([`Executor::construction`](crate::Executor::construction)):
//! it owns the pheromone matrix τ over pairs of components, the exponents α and β (decayed
//! each iteration), evaporation and deposit; the [`Executor`](crate::Executor) owns the run —
//! termination, the evaluation budget, warm starts, observers and the result — as for every
//! other solver.
//!
//! ```
//! use armsp_metaheur::aco::{Aco, AcoConfig, Ant, Candidate, Construction};
//! use armsp_metaheur::{Executor, Termination};
//! /// Pick 3 of the numbers 0..6, each once; the cost is their sum.
//! struct Three;
//! impl Construction for Three {
//!     type State = Vec<usize>;
//!     type Solution = Vec<usize>;
//!     fn components(&self) -> usize { 7 }
//!     fn start(&self) -> (Vec<usize>, usize) { (Vec::new(), 6) }
//!     fn candidates(&self, s: &Vec<usize>, out: &mut Vec<Candidate>) {
//!         out.extend((0..6).filter(|c| !s.contains(c))
//!             .map(|c| Candidate { component: c, heuristic: 1.0 / (1.0 + c as f64) }));
//!     }
//!     fn extend(&self, s: &mut Vec<usize>, c: usize) { s.push(c) }
//!     fn is_complete(&self, s: &Vec<usize>) -> bool { s.len() == 3 }
//!     fn finish(&self, s: Vec<usize>) -> Vec<usize> { s }
//!     fn evaluate(&self, ant: &mut Ant<Vec<usize>>) -> f64 {
//!         ant.solution.iter().sum::<usize>() as f64
//!     }
//! }
//! let run = Executor::construction(&Three, Aco::new(AcoConfig { ants: 10, ..Default::default() }))
//!     .termination(Termination::iterations(20))
//!     .seed(1)
//!     .run()?;
//! assert_eq!(run.best_cost, 3.0); // 0 + 1 + 2
//! # Ok::<(), armsp_metaheur::MetaheurError>(())
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{Constructive, Context, Solver};
use crate::rng::Rng;

/// A component that may extend a partial solution, with its heuristic desirability η > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Component index in `0..components()`.
    pub component: usize,
    /// Heuristic desirability η (non-positive values count as a tiny positive).
    pub heuristic: f64,
}

/// A point of a constructive run: a solution and the trail of components the pheromone
/// reinforces for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Ant<S> {
    /// The solution.
    pub solution: S,
    /// Components to reinforce, in order: the trail the ant walked, unless
    /// [`Construction::evaluate`] changed the solution and rewrote it.
    pub trail: Vec<usize>,
}

/// A problem solved by constructing solutions component by component.
pub trait Construction: Sync {
    /// A partial solution.
    type State: Clone + Send;
    /// A complete solution.
    type Solution: Clone + Send + PartialEq;

    /// Number of components (the pheromone matrix is `components × components`).
    fn components(&self) -> usize;
    /// The empty partial solution and the component it starts at.
    fn start(&self) -> (Self::State, usize);
    /// The components that may come next (empty when stuck or complete).
    fn candidates(&self, state: &Self::State, out: &mut Vec<Candidate>);
    /// Extends the partial solution with `component`.
    fn extend(&self, state: &mut Self::State, component: usize);
    /// Whether the partial solution is complete.
    fn is_complete(&self, state: &Self::State) -> bool;
    /// Turns a partial solution (complete, or stuck without candidates) into a solution.
    fn finish(&self, state: Self::State) -> Self::Solution;
    /// The cost of an ant's solution (lower is better; non-finite counts as worst) — the
    /// run's evaluation, counted and budgeted by the [`Executor`](crate::Executor). It may
    /// improve the solution (a local search, written back as a continuous problem's
    /// [`cost_mut`](crate::Problem::cost_mut) is), and should then set `ant.trail` to the
    /// components of the improved one. It must be deterministic in the ant.
    fn evaluate(&self, ant: &mut Ant<Self::Solution>) -> f64;
    /// Whether τ(a, b) and τ(b, a) are one value (undirected problems).
    fn symmetric(&self) -> bool {
        true
    }

    /// A final, possibly expensive, check of the component an ant picked. A rejected pick is
    /// removed and the ant picks again among the rest — the same distribution as offering only
    /// accepted components, but the check runs only for the components actually picked.
    fn accept(&self, _state: &Self::State, _component: usize) -> bool {
        true
    }

    /// The heuristic η of every pair `(from, to)` whose η depends on nothing but the pair (a
    /// graph whose edges carry it), as `(from, to, η)`; `None` (the default) when η depends on
    /// the partial solution. With it, the colony raises each pair's η to β once per colony
    /// instead of once per candidate per ant, and [`Candidate::heuristic`] is used only for
    /// a pair the list leaves out — so it must give the same η as the list.
    fn pair_heuristics(&self) -> Option<Vec<(usize, usize, f64)>> {
        None
    }
}

/// ACO parameters. `Default` is the thesis's TAR setting (§3.5): 70 ants, τ0 = 1.5, α = 1.5,
/// β = 0.9, both decayed ×0.99 per iteration.
///
/// **Decision.** The thesis's "evaporation rate 1.8" is not a rate (it must lie in (0, 1]);
/// the default is 0.1. The iteration-best and the best-so-far ant each deposit `deposit` on
/// their trail (a fixed amount, so costs of any sign and scale work), and τ is kept within
/// `[tau_min, tau_max]` so that no component is ever ruled out for good.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AcoConfig {
    /// Number of ants per iteration.
    pub ants: usize,
    /// Initial pheromone τ0.
    pub tau0: f64,
    /// Pheromone exponent α at the start.
    pub alpha: f64,
    /// Heuristic exponent β at the start.
    pub beta: f64,
    /// Factor applied to α and β after every iteration.
    pub exponent_decay: f64,
    /// Evaporation rate ρ in (0, 1]: τ ← (1 − ρ) τ.
    pub evaporation: f64,
    /// Amount deposited by each reinforcing ant.
    pub deposit: f64,
    /// Lower pheromone limit.
    pub tau_min: f64,
    /// Upper pheromone limit.
    pub tau_max: f64,
    /// The best-so-far ant deposits too (elitist ant system).
    pub elitist: bool,
}

impl Default for AcoConfig {
    fn default() -> Self {
        AcoConfig {
            ants: 70,
            tau0: 1.5,
            alpha: 1.5,
            beta: 0.9,
            exponent_decay: 0.99,
            evaporation: 0.1,
            deposit: 1.0,
            tau_min: 0.05,
            tau_max: 15.0,
            elitist: true,
        }
    }
}

impl AcoConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), MetaheurError> {
        check_population("aco.ants", self.ants, 1)?;
        check_range("aco.tau0", self.tau0, 1e-12, 1e12)?;
        check_range("aco.alpha", self.alpha, 0.0, 20.0)?;
        check_range("aco.beta", self.beta, 0.0, 20.0)?;
        check_range("aco.exponent_decay", self.exponent_decay, 0.0, 1.0)?;
        if !(self.evaporation > 0.0 && self.evaporation <= 1.0) {
            return Err(MetaheurError::param(
                "aco.evaporation",
                self.evaporation,
                "(0, 1]",
            ));
        }
        check_range("aco.deposit", self.deposit, 0.0, 1e12)?;
        check_range("aco.tau_min", self.tau_min, 1e-12, 1e12)?;
        check_range("aco.tau_max", self.tau_max, self.tau_min, 1e12)
    }
}

/// The ant colony: a [`Solver`] over any [`Construction`]. Each iteration builds
/// [`AcoConfig::ants`] ants (fewer when the evaluation budget runs out; in parallel when the
/// run is), each picking its next component with probability ∝ τ^α η^β (3-6); the run
/// evaluates them, then τ evaporates and the iteration's best ant — and with
/// [`AcoConfig::elitist`] the best so far — deposit on their trails (3-7). Warm starts are
/// evaluated before the first colony and count as ants found earlier: the best of them is the
/// elitist deposit's until an ant does better.
#[derive(Debug, Clone, Default)]
pub struct Aco {
    /// Parameters.
    pub config: AcoConfig,
    state: Option<Colony>,
}

/// What the colony carries from one iteration to the next.
#[derive(Debug, Clone)]
struct Colony {
    tau: Pheromone,
    alpha: f64,
    beta: f64,
    /// The static η of the pairs [`Construction::pair_heuristics`] lists, as
    /// `(from · n + to, η)`, and `eta_beta`, their η^β for the current β (NaN for the pairs
    /// left out).
    eta: Vec<(usize, f64)>,
    eta_beta: Option<Vec<f64>>,
    /// The last colony's costs.
    costs: Vec<f64>,
}

impl Colony {
    /// Raises the listed pairs' η to the current β.
    fn refresh_eta(&mut self) {
        if let Some(t) = &mut self.eta_beta {
            for &(i, eta) in &self.eta {
                t[i] = eta.max(1e-12).powf(self.beta);
            }
        }
    }
}

/// The pheromone matrix. Most pairs are never reinforced and share one "background" value,
/// so τ^α is computed once for all of them and separately only for the reinforced pairs.
#[derive(Debug, Clone)]
struct Pheromone {
    n: usize,
    tau: Vec<f64>,
    /// Whether a pair was ever reinforced (otherwise its τ is `background`).
    touched: Vec<bool>,
    touched_list: Vec<usize>,
    background: f64,
    /// τ^α of touched pairs for the current α, and of the background.
    tau_alpha: Vec<f64>,
    background_alpha: f64,
}

impl Pheromone {
    fn new(n: usize, tau0: f64) -> Self {
        Pheromone {
            n,
            tau: vec![tau0; n * n],
            touched: vec![false; n * n],
            touched_list: Vec::new(),
            background: tau0,
            tau_alpha: vec![0.0; n * n],
            background_alpha: 1.0,
        }
    }

    /// τ(a, b)^α for the α of the last [`refresh`](Self::refresh).
    #[inline]
    fn get_alpha(&self, a: usize, b: usize) -> f64 {
        let i = a * self.n + b;
        if self.touched[i] {
            self.tau_alpha[i]
        } else {
            self.background_alpha
        }
    }

    fn add(&mut self, i: usize, amount: f64) {
        if !self.touched[i] {
            self.touched[i] = true;
            self.touched_list.push(i);
            self.tau[i] = self.background;
        }
        self.tau[i] += amount;
    }

    fn evaporate_and_clamp(&mut self, keep: f64, lo: f64, hi: f64) {
        self.background = (self.background * keep).clamp(lo, hi);
        for &i in &self.touched_list {
            self.tau[i] = (self.tau[i] * keep).clamp(lo, hi);
        }
    }

    fn clamp(&mut self, lo: f64, hi: f64) {
        for &i in &self.touched_list {
            self.tau[i] = self.tau[i].clamp(lo, hi);
        }
    }

    fn refresh(&mut self, alpha: f64) {
        self.background_alpha = self.background.powf(alpha);
        for &i in &self.touched_list {
            self.tau_alpha[i] = self.tau[i].powf(alpha);
        }
    }
}

thread_local! {
    /// Reused buffers of the walks on this thread: the candidates of a step, and the colony's
    /// roulette weights.
    static CANDIDATES: std::cell::RefCell<Vec<Candidate>> = const { std::cell::RefCell::new(Vec::new()) };
    static WEIGHTS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// One walk of a constructive solver: from the problem's start, `pick` chooses the next
/// component from the candidates (given the partial solution and the last component; `None`
/// ends the walk), until the partial solution is complete, stuck without candidates, or
/// `4 × components + 4` long; then finished into an [`Ant`] (not yet evaluated), its trail the
/// components walked. The colony picks by its roulette (3-6); a solver of one's own passes its
/// own rule (`crates/armsp/examples/custom_solver.rs`). A `pick` that wants the problem's final
/// check calls [`Construction::accept`] itself.
pub fn walk<P: Construction>(
    problem: &P,
    mut pick: impl FnMut(&P::State, usize, &[Candidate]) -> Option<usize>,
) -> Ant<P::Solution> {
    let (mut state, first) = problem.start();
    let mut trail = Vec::with_capacity(problem.components() + 2);
    trail.push(first);
    // The candidate buffer is this thread's, taken for the walk (a walk inside a pick gets
    // an empty one).
    let mut cands = CANDIDATES.with(|c| std::mem::take(&mut *c.borrow_mut()));
    let guard = 4 * problem.components() + 4;
    while !problem.is_complete(&state) && trail.len() < guard {
        cands.clear();
        problem.candidates(&state, &mut cands);
        if cands.is_empty() {
            break;
        }
        let last = *trail.last().unwrap_or(&first);
        let Some(c) = pick(&state, last, &cands) else {
            break;
        };
        problem.extend(&mut state, c);
        trail.push(c);
    }
    cands.clear();
    CANDIDATES.with(|c| *c.borrow_mut() = cands);
    Ant {
        solution: problem.finish(state),
        trail,
    }
}

/// One ant's walk (3-6): each pick drawn with probability ∝ τ^α η^β, a pick the problem's
/// [`accept`](Construction::accept) rejects drawn again among the rest. `eta_beta` holds η^β
/// of the pairs with a static η (NaN for the others, whose candidates' η is raised here).
fn construct<P: Construction>(
    problem: &P,
    tau: &Pheromone,
    beta: f64,
    eta_beta: Option<&[f64]>,
    rng: &mut Rng,
) -> Ant<P::Solution> {
    let mut weights = WEIGHTS.with(|w| std::mem::take(&mut *w.borrow_mut()));
    let n = tau.n;
    let ant = walk(problem, |state, last, cands| {
        weights.clear();
        weights.extend(cands.iter().map(|c| {
            let listed = eta_beta
                .and_then(|t| t.get(last * n + c.component))
                .copied()
                .filter(|v| !v.is_nan());
            let eta_b = listed.unwrap_or_else(|| c.heuristic.max(1e-12).powf(beta));
            tau.get_alpha(last, c.component) * eta_b
        }));
        while weights.iter().any(|w| *w > 0.0) {
            let k = crate::population::roulette(rng, &weights);
            if problem.accept(state, cands[k].component) {
                return Some(cands[k].component);
            }
            weights[k] = 0.0;
        }
        None
    });
    WEIGHTS.with(|w| *w.borrow_mut() = weights);
    ant
}

impl Aco {
    /// An ACO with these parameters.
    pub fn new(config: AcoConfig) -> Self {
        Aco {
            config,
            state: None,
        }
    }

    /// Builds one colony from `ctx`'s streams, lets the run evaluate it, and updates τ (3-7).
    fn colony<C: Construction>(&mut self, ctx: &mut Context<'_, Constructive<C>>) {
        let Some(col) = self.state.as_mut() else {
            return;
        };
        let c = &self.config;
        let problem = ctx.problem();
        let ants = ctx.evals_left().map_or(c.ants, |left| c.ants.min(left));
        let mut streams = ctx.fork(ants);
        col.tau.refresh(col.alpha);
        col.refresh_eta();
        let mut built = build(
            problem,
            &col.tau,
            col.beta,
            col.eta_beta.as_deref(),
            &mut streams,
            ctx.parallel(),
        );
        let mut costs = vec![0.0; built.len()];
        ctx.evaluate(&mut built, &mut costs);
        // The iteration's best: the first of the least cost.
        let mut it_best: Option<usize> = None;
        for (k, cost) in costs.iter().enumerate() {
            if it_best.is_none_or(|b| *cost < costs[b]) {
                it_best = Some(k);
            }
        }
        if let Some(k) = it_best {
            col.tau
                .evaporate_and_clamp(1.0 - c.evaporation, c.tau_min, c.tau_max);
            deposit(
                &mut col.tau,
                &built[k].trail,
                c.deposit,
                problem.symmetric(),
            );
            if c.elitist {
                if let Some((b, _)) = ctx.best_point() {
                    deposit(&mut col.tau, &b.trail, c.deposit, problem.symmetric());
                }
            }
            col.tau.clamp(c.tau_min, c.tau_max);
        }
        col.alpha *= c.exponent_decay;
        col.beta *= c.exponent_decay;
        col.costs = costs;
    }
}

impl<C: Construction> Solver<Constructive<C>> for Aco {
    fn name(&self) -> &str {
        "aco"
    }

    fn validate(&self, _components: usize) -> Result<(), MetaheurError> {
        self.config.validate()
    }

    /// The warm starts (evaluated), then the first colony.
    fn init(&mut self, ctx: &mut Context<'_, Constructive<C>>) {
        let c = &self.config;
        let n = ctx.problem().components();
        let eta: Option<Vec<(usize, f64)>> = ctx.problem().pair_heuristics().map(|pairs| {
            pairs
                .into_iter()
                .filter(|&(a, b, _)| a < n && b < n)
                .map(|(a, b, eta)| (a * n + b, eta))
                .collect()
        });
        self.state = Some(Colony {
            tau: Pheromone::new(n, c.tau0),
            alpha: c.alpha,
            beta: c.beta,
            eta_beta: eta.as_ref().map(|_| vec![f64::NAN; n * n]),
            eta: eta.unwrap_or_default(),
            costs: Vec::new(),
        });
        let mut warm = ctx.warm_start().to_vec();
        if !warm.is_empty() {
            let mut costs = vec![0.0; warm.len()];
            ctx.evaluate(&mut warm, &mut costs);
        }
        if ctx.evals_left() != Some(0) {
            self.colony(ctx);
        }
    }

    fn step(&mut self, ctx: &mut Context<'_, Constructive<C>>) {
        self.colony(ctx);
    }

    fn population_costs(&self) -> &[f64] {
        self.state.as_ref().map_or(&[], |c| &c.costs)
    }
}

/// The ants of one colony, one per stream, built in parallel when `parallel` (and the
/// `parallel` feature) is on; the result does not depend on the thread count.
fn build<P: Construction>(
    problem: &P,
    tau: &Pheromone,
    beta: f64,
    eta_beta: Option<&[f64]>,
    streams: &mut [Rng],
    parallel: bool,
) -> Vec<Ant<P::Solution>> {
    #[cfg(feature = "parallel")]
    if parallel && streams.len() > 1 {
        use rayon::prelude::*;
        return streams
            .par_iter_mut()
            .map(|r| construct(problem, tau, beta, eta_beta, r))
            .collect();
    }
    let _ = parallel;
    streams
        .iter_mut()
        .map(|r| construct(problem, tau, beta, eta_beta, r))
        .collect()
}

/// Adds `amount` on every pair of consecutive components of `trail` (both ways when
/// `symmetric`).
fn deposit(tau: &mut Pheromone, trail: &[usize], amount: f64, symmetric: bool) {
    let n = tau.n;
    for w in trail.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a < n && b < n {
            tau.add(a * n + b, amount);
            if symmetric && a != b {
                tau.add(b * n + a, amount);
            }
        }
    }
}
