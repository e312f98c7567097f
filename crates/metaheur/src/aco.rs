//! Ant colony optimisation as a constructive framework (thesis eqs. (3-6), (3-7), §3.4.1).
//!
//! A [`Construction`] problem supplies the construction steps — the components that may follow
//! a partial solution and their heuristic desirability η, how a component extends the partial
//! solution, and how a complete one is finished and costed. The framework owns the pheromone
//! matrix τ over pairs of components, the exponents α and β (decayed each iteration),
//! evaporation and deposit.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::error::{MetaheurError, check_population, check_range};
use crate::executor::{IterRecord, StopReason, Termination};
use crate::rng::{self, Rng};

/// A component that may extend a partial solution, with its heuristic desirability η > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Component index in `0..components()`.
    pub component: usize,
    /// Heuristic desirability η (non-positive values count as a tiny positive).
    pub heuristic: f64,
}

/// A finished ant: its solution, cost and the component trail to reinforce.
#[derive(Debug, Clone, PartialEq)]
pub struct Finished<S> {
    /// The solution.
    pub solution: S,
    /// Its cost (lower is better; non-finite counts as worst).
    pub cost: f64,
    /// Components to reinforce, in order; `None` reinforces the trail the ant walked (return
    /// `Some` when finishing changed the solution, e.g. after a local improvement).
    pub trail: Option<Vec<usize>>,
}

/// A problem solved by constructing solutions component by component.
pub trait Construction: Sync {
    /// A partial solution.
    type State: Clone + Send;
    /// A complete solution.
    type Solution: Clone + Send;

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
    fn finish(&self, state: Self::State, trail: &[usize]) -> Finished<Self::Solution>;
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

/// The outcome of an ACO run.
#[derive(Debug, Clone, PartialEq)]
pub struct AcoResult<S> {
    /// Best solution found.
    pub best: S,
    /// Its cost.
    pub best_cost: f64,
    /// Ants constructed (each is one evaluation).
    pub evals: usize,
    /// Iterations after the first colony.
    pub iterations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Best and mean cost per iteration.
    pub history: Vec<IterRecord>,
    /// Wall time, seconds.
    pub wall_s: f64,
    /// CPU time of the calling thread, seconds.
    pub cpu_s: f64,
}

/// The ACO framework.
#[derive(Debug, Clone, Default)]
pub struct Aco {
    /// Parameters.
    pub config: AcoConfig,
    /// Construct ants in parallel (results do not depend on the thread count).
    pub parallel: bool,
}

/// The pheromone matrix. Most pairs are never reinforced and share one "background" value,
/// so τ^α is computed once for all of them and separately only for the reinforced pairs.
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

fn construct<P: Construction>(
    problem: &P,
    tau: &Pheromone,
    beta: f64,
    rng: &mut Rng,
) -> (Finished<P::Solution>, Vec<usize>) {
    let (mut state, first) = problem.start();
    let mut trail = vec![first];
    let mut cands = Vec::new();
    let mut weights = Vec::new();
    let guard = 4 * problem.components() + 4;
    while !problem.is_complete(&state) && trail.len() < guard {
        cands.clear();
        problem.candidates(&state, &mut cands);
        if cands.is_empty() {
            break;
        }
        let last = *trail.last().unwrap_or(&first);
        weights.clear();
        // (3-6): p ∝ τ^α η^β over the candidates.
        weights.extend(
            cands
                .iter()
                .map(|c| tau.get_alpha(last, c.component) * c.heuristic.max(1e-12).powf(beta)),
        );
        let mut pick = None;
        while weights.iter().any(|w| *w > 0.0) {
            let k = crate::population::roulette(rng, &weights);
            if problem.accept(&state, cands[k].component) {
                pick = Some(k);
                break;
            }
            weights[k] = 0.0;
        }
        let Some(pick) = pick else { break };
        let c = cands[pick].component;
        problem.extend(&mut state, c);
        trail.push(c);
    }
    let f = problem.finish(state, &trail);
    let mut f = f;
    if !f.cost.is_finite() {
        f.cost = f64::INFINITY;
    }
    (f, trail)
}

impl Aco {
    /// An ACO with these parameters, ants constructed in parallel when the `parallel`
    /// feature is on.
    pub fn new(config: AcoConfig) -> Self {
        Aco {
            config,
            parallel: cfg!(feature = "parallel"),
        }
    }

    /// Runs the colony on `problem`.
    pub fn run<P: Construction>(
        &self,
        problem: &P,
        termination: &Termination,
        seed: u64,
    ) -> Result<AcoResult<P::Solution>, MetaheurError> {
        let c = &self.config;
        c.validate()?;
        if termination.max_iterations.is_none()
            && termination.max_evals.is_none()
            && termination.max_time.is_none()
        {
            return Err(MetaheurError::Termination(
                "set max_iterations, max_evals or max_time".into(),
            ));
        }
        let n = problem.components();
        let started = Instant::now();
        let cpu0 = cpu_time::ThreadTime::try_now().ok();
        let mut master = rng::seeded(seed);
        let mut tau = Pheromone::new(n, c.tau0);
        let (mut alpha, mut beta) = (c.alpha, c.beta);
        let mut best: Option<(P::Solution, f64, Vec<usize>)> = None;
        let mut evals = 0usize;
        let mut history = Vec::new();
        let mut iteration = 0usize;
        let stop = loop {
            // Ants of this colony (fewer when the evaluation budget runs out).
            let ants = match termination.max_evals {
                Some(m) => c.ants.min(m.saturating_sub(evals)),
                None => c.ants,
            };
            let mut streams = rng::fork(&mut master, ants);
            tau.refresh(alpha);
            let colony: Vec<(Finished<P::Solution>, Vec<usize>)> =
                self.build(problem, &tau, beta, &mut streams);
            evals += colony.len();
            let mut it_best: Option<usize> = None;
            for (k, (f, _)) in colony.iter().enumerate() {
                if it_best.is_none_or(|b| f.cost < colony[b].0.cost) {
                    it_best = Some(k);
                }
            }
            if let Some(k) = it_best {
                let (f, walked) = &colony[k];
                if best.as_ref().is_none_or(|b| f.cost < b.1) {
                    best = Some((
                        f.solution.clone(),
                        f.cost,
                        f.trail.clone().unwrap_or_else(|| walked.clone()),
                    ));
                }
                // (3-7): evaporate, then the best ants deposit.
                tau.evaporate_and_clamp(1.0 - c.evaporation, c.tau_min, c.tau_max);
                let trail = f.trail.clone().unwrap_or_else(|| walked.clone());
                self.deposit(&mut tau, &trail, problem.symmetric());
                if c.elitist {
                    if let Some((_, _, bt)) = &best {
                        self.deposit(&mut tau, bt, problem.symmetric());
                    }
                }
                tau.clamp(c.tau_min, c.tau_max);
            }
            let finite: Vec<f64> = colony
                .iter()
                .map(|(f, _)| f.cost)
                .filter(|v| v.is_finite())
                .collect();
            let mean = if finite.is_empty() {
                f64::INFINITY
            } else {
                finite.iter().sum::<f64>() / finite.len() as f64
            };
            history.push(IterRecord {
                iteration,
                evals,
                best: best.as_ref().map_or(f64::INFINITY, |b| b.1),
                mean,
            });
            alpha *= c.exponent_decay;
            beta *= c.exponent_decay;
            let bests: Vec<f64> = history.iter().map(|r| r.best).collect();
            if let Some(stop) =
                termination.check(iteration, evals, ants == 0, started.elapsed(), &bests)
            {
                break stop;
            }
            iteration += 1;
        };
        let Some((solution, cost, _)) = best else {
            return Err(MetaheurError::Termination(
                "the budget allowed no ant at all".into(),
            ));
        };
        let cpu_s = match (cpu0, cpu_time::ThreadTime::try_now().ok()) {
            (Some(a), Some(b)) => b.duration_since(a).as_secs_f64(),
            _ => 0.0,
        };
        Ok(AcoResult {
            best: solution,
            best_cost: cost,
            evals,
            iterations: iteration,
            stop,
            history,
            wall_s: started.elapsed().as_secs_f64(),
            cpu_s,
        })
    }

    fn build<P: Construction>(
        &self,
        problem: &P,
        tau: &Pheromone,
        beta: f64,
        streams: &mut [Rng],
    ) -> Vec<(Finished<P::Solution>, Vec<usize>)> {
        #[cfg(feature = "parallel")]
        if self.parallel && streams.len() > 1 {
            use rayon::prelude::*;
            return streams
                .par_iter_mut()
                .map(|r| construct(problem, tau, beta, r))
                .collect();
        }
        streams
            .iter_mut()
            .map(|r| construct(problem, tau, beta, r))
            .collect()
    }

    fn deposit(&self, tau: &mut Pheromone, trail: &[usize], symmetric: bool) {
        let n = tau.n;
        for w in trail.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a < n && b < n {
                tau.add(a * n + b, self.config.deposit);
                if symmetric && a != b {
                    tau.add(b * n + a, self.config.deposit);
                }
            }
        }
    }
}
