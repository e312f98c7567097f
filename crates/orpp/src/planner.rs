//! Planning one leg with any `metaheur` solver: a search at the search fidelity, the best
//! candidates verified at the reference fidelity, and the reference planner as a fallback.

use armsp_environment::Vec3;
use armsp_environment::current::CurrentSampler;
use armsp_metaheur::{Bbo, De, Executor, Fa, IterRecord, Pso, RunResult, Solver, StopReason};
use serde::Serialize;

use crate::config::{Fidelity, OrppAlgorithm, OrppConfig, SearchBudget};
use crate::error::OrppError;
use crate::eval::{PathEval, PathSample};
use crate::leg::LegProblem;
use crate::reference;

/// Fewest iterations of the fallback search seeded with the reference path (the thesis's
/// `t_max`).
pub const FALLBACK_ITERATIONS: usize = 100;

/// Makes a fresh solver for one search, with the population asked for (`None`: the solver's
/// own). Executing a leg makes one per (re-)plan; a warm re-plan asks for its own smaller
/// population (`orpp.replan_population`).
pub type SolverFactory<'f> = dyn Fn(Option<usize>) -> Box<dyn Solver + Send> + Sync + 'f;

/// How the adopted path of a plan compares at the two fidelities (SPEC §4 (b)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FidelityCheck {
    /// Samples per path of the search.
    pub search_samples: usize,
    /// Samples per path of the reference.
    pub reference_samples: usize,
    /// Candidates evaluated at the reference fidelity.
    pub verified: usize,
    /// Of them, feasible there.
    pub verified_feasible: usize,
    /// The adopted path's cost at the search fidelity.
    pub search_cost: f64,
    /// Its cost at the reference fidelity.
    pub reference_cost: f64,
    /// The adopted candidate's rank in the search (0 = the search's best).
    pub rank: usize,
}

impl FidelityCheck {
    /// `search_cost / reference_cost − 1`.
    pub fn relative_error(&self) -> f64 {
        self.search_cost / self.reference_cost - 1.0
    }
}

/// A planned path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegPlan {
    /// Interior control points, flattened `(x, y, z)`.
    pub x: Vec<f64>,
    /// All control points.
    pub control_points: Vec<[f64; 3]>,
    /// Its evaluation at the reference fidelity.
    pub eval: PathEval,
    /// The sampled path with kinematics (t from the plan's start).
    pub samples: Vec<PathSample>,
    /// CPU time of the planning thread (search, verification, reference planner), seconds.
    pub cpu_s: f64,
    /// Evaluations made by the searches.
    pub evals: usize,
    /// Iterations made by the first search.
    pub iterations: usize,
    /// Why the first search stopped.
    pub stop: StopReason,
    /// Best and mean cost per iteration of the first search.
    pub history: Vec<IterRecord>,
    /// Whether the plan came from the reference planner's seed (the solver found nothing
    /// feasible on its own).
    pub from_reference: bool,
    /// The adopted path at the two fidelities.
    pub fidelity: FidelityCheck,
    /// Which search made the plan ([`first_plan`]).
    pub search: FirstSearch,
}

/// Which search a plan came from ([`first_plan`]; docs/MODEL.md, "First plans").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FirstSearch {
    /// The population-wide search (or the search a caller of [`plan_leg`] asked for): the
    /// straight line failed the reference check, or no local first plan was asked for.
    Population,
    /// The local search around a feasible straight line.
    Local,
    /// The local search found nothing feasible; the population-wide search followed.
    LocalThenPopulation,
}

/// The built-in solver for `alg` with the configuration's parameters.
pub fn solver(alg: OrppAlgorithm, cfg: &OrppConfig) -> Box<dyn Solver + Send> {
    solver_with_population(alg, cfg, None)
}

/// The built-in solver for `alg` with the configuration's parameters and, if given, another
/// population.
pub fn solver_with_population(
    alg: OrppAlgorithm,
    cfg: &OrppConfig,
    population: Option<usize>,
) -> Box<dyn Solver + Send> {
    match alg {
        OrppAlgorithm::Pso => {
            let mut c = cfg.pso.clone();
            c.population = population.unwrap_or(c.population);
            Box::new(Pso::new(c))
        }
        OrppAlgorithm::Bbo => {
            let mut c = cfg.bbo.clone();
            c.population = population.unwrap_or(c.population);
            Box::new(Bbo::new(c))
        }
        OrppAlgorithm::De => {
            let mut c = cfg.de.clone();
            c.population = population.unwrap_or(c.population);
            Box::new(De::new(c))
        }
        OrppAlgorithm::Fa => {
            let mut c = cfg.fa.clone();
            c.population = population.unwrap_or(c.population);
            Box::new(Fa::new(c))
        }
    }
}

/// The factory of built-in solvers for `alg`.
pub fn factory(
    alg: OrppAlgorithm,
    cfg: &OrppConfig,
) -> impl Fn(Option<usize>) -> Box<dyn Solver + Send> + Sync + '_ {
    move |population| solver_with_population(alg, cfg, population)
}

/// One search: `solver` on `leg` within `budget`, the population seeded with `seeds`, the
/// best distinct candidates kept for verification.
fn search<C: CurrentSampler, S: Solver>(
    leg: &LegProblem<'_, C>,
    solver: S,
    budget: &SearchBudget,
    seed: u64,
    seeds: Vec<Vec<f64>>,
) -> Result<RunResult, OrppError> {
    let cfg = leg.config();
    let mut exec = Executor::new(leg, solver)
        .termination(budget.termination())
        .seed(seed)
        .parallel(cfg.parallel)
        .warm_start(seeds)
        .keep_best(cfg.verify_candidates);
    if let Some(s) = budget.spread {
        exec = exec.initial_spread(s);
    }
    Ok(exec.run()?)
}

/// A candidate after verification: its point, reference evaluation and fidelity record.
type Verified = (Vec<f64>, PathEval, FidelityCheck);

/// The search's candidates verified at the reference fidelity: its best distinct candidates
/// (cheapest first at the search fidelity) are evaluated at the reference fidelity, and the
/// cheapest that is feasible there is taken — or, when none is, the cheapest there. A path
/// that fails the reference check is thus never taken over one that passes it.
///
/// At the reference fidelity (`fidelity = "reference"`) the search's best is the answer and
/// is evaluated once.
fn verify<C: CurrentSampler>(leg: &LegProblem<'_, C>, run: &RunResult) -> Verified {
    let multi = leg.config().fidelity == Fidelity::Multi && leg.search_samples() < leg.samples();
    let mut candidates: Vec<(&[f64], f64)> = if multi {
        run.elite.iter().map(|(x, c)| (x.as_slice(), *c)).collect()
    } else {
        Vec::new()
    };
    if candidates.is_empty() {
        candidates.push((&run.best_x, run.best_cost));
    }
    let mut best: Option<(usize, PathEval)> = None;
    let mut feasible = 0;
    for (i, (x, _)) in candidates.iter().enumerate() {
        let e = leg.evaluate(x);
        feasible += usize::from(e.feasible);
        let better = match &best {
            None => true,
            Some((_, b)) => {
                (e.feasible && !b.feasible) || (e.feasible == b.feasible && e.cost < b.cost)
            }
        };
        if better {
            best = Some((i, e));
        }
    }
    let (rank, eval) = best.unwrap_or_else(|| (0, leg.evaluate(&run.best_x)));
    let x = candidates[rank].0.to_vec();
    let check = FidelityCheck {
        search_samples: leg.search_samples(),
        reference_samples: leg.samples(),
        verified: candidates.len(),
        verified_feasible: feasible,
        search_cost: if multi { candidates[rank].1 } else { eval.cost },
        reference_cost: eval.cost,
        rank,
    };
    (x, eval, check)
}

/// Optimises `leg` with `solver` within `budget`, the population seeded with `warm` (and the
/// straight line), and verifies the best candidates at the reference fidelity (no fallback).
pub fn plan_leg<C: CurrentSampler, S: Solver>(
    leg: &LegProblem<'_, C>,
    solver: S,
    budget: &SearchBudget,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    plan_leg_with_fallback(leg, solver, None::<S>, budget, seed, warm)
}

/// [`plan_leg`] with a second solver for a fallback: when no verified candidate is feasible,
/// the reference planner's path (fitted two ways, see [`LegProblem::follow_polyline`] and
/// [`LegProblem::place_on_polyline`]) competes with the best, and seeds a second search (the
/// budget's, with at least [`FALLBACK_ITERATIONS`] iterations and no local start) whose
/// verified result is taken if it is better. Callers give the fallback the solver's own
/// population.
pub fn plan_leg_with_fallback<C: CurrentSampler, S: Solver>(
    leg: &LegProblem<'_, C>,
    solver: S,
    fallback: Option<S>,
    budget: &SearchBudget,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    let cpu0 = cpu_time::ThreadTime::try_now().ok();
    let mut seeds = warm;
    // A local search (initial spread) starts around the paths it was given; any other also
    // from the straight line.
    if budget.spread.is_none() || seeds.is_empty() {
        seeds.push(leg.straight_line());
    }
    let run = search(leg, solver, budget, seed, seeds)?;
    let mut best = verify(leg, &run);
    let mut evals = run.evals;
    let mut from_reference = false;
    if !best.1.feasible {
        if let Some(r) = reference::plan(leg) {
            // Two seeds from the reference path: the least-squares fit and control points on
            // the polyline itself; the better one competes with the solver's best.
            let fits = [
                leg.follow_polyline(&r.polyline),
                leg.place_on_polyline(&r.polyline),
            ];
            for x_ref in &fits {
                let e_ref = leg.evaluate(x_ref);
                if e_ref.cost < best.1.cost {
                    // The reference path is one more candidate verified at the reference
                    // fidelity, ranked after the search's.
                    let check = FidelityCheck {
                        search_cost: leg.search_cost(x_ref, f64::INFINITY),
                        reference_cost: e_ref.cost,
                        verified: best.2.verified + 1,
                        verified_feasible: best.2.verified_feasible + usize::from(e_ref.feasible),
                        rank: best.2.verified,
                        ..best.2
                    };
                    best = (x_ref.clone(), e_ref, check);
                    from_reference = true;
                }
            }
            if let Some(fb) = fallback {
                // The rescue of a leg the budget could not plan: at least the thesis's 100
                // iterations, from the reference path's fits (never a local start).
                let rescue = SearchBudget {
                    iterations: budget.iterations.max(FALLBACK_ITERATIONS),
                    spread: None,
                    ..*budget
                };
                let rerun = search(leg, fb, &rescue, seed ^ 0x5EED, fits.to_vec())?;
                evals += rerun.evals;
                let v = verify(leg, &rerun);
                if v.1.cost < best.1.cost {
                    best = v;
                    from_reference = true;
                }
            }
        }
    }
    let (x, _, fidelity) = best;
    let (control_points, eval, samples) = adopted_path(leg, &x);
    let cpu_s = match (cpu0, cpu_time::ThreadTime::try_now().ok()) {
        (Some(a), Some(b)) => b.duration_since(a).as_secs_f64(),
        _ => run.cpu_s,
    };
    Ok(LegPlan {
        control_points,
        x,
        eval,
        samples,
        cpu_s,
        evals,
        iterations: run.iterations,
        stop: run.stop,
        history: run.history,
        from_reference,
        fidelity,
        search: FirstSearch::Population,
    })
}

/// A first plan of `leg` (and a full re-plan: of a path new information made infeasible, or
/// of the way back), with solvers from `make` (docs/MODEL.md, "First plans"). Under
/// [`OrppConfig::plans_locally_first`], when the straight line passes the reference check,
/// a local search around it and the `warm` paths ([`OrppConfig::local_plan_budget`], the
/// re-plan population) is the plan; otherwise — or when that search adopts nothing feasible,
/// or without `local_first` — the population-wide search of [`plan_leg_with_fallback`]
/// (`plan_population` within [`OrppConfig::plan_budget`], the solver's own population for the
/// fallback), seeded with `warm` and the local search's best. The record counts both searches.
pub fn first_plan<C: CurrentSampler>(
    leg: &LegProblem<'_, C>,
    make: &SolverFactory<'_>,
    seed: u64,
    mut warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    let cfg = leg.config();
    let cpu0 = cpu_time::ThreadTime::try_now().ok();
    let with_cpu = |mut plan: LegPlan| {
        if let (Some(a), Some(b)) = (cpu0, cpu_time::ThreadTime::try_now().ok()) {
            plan.cpu_s = b.duration_since(a).as_secs_f64();
        }
        plan
    };
    // Evaluations of a local search that adopted nothing feasible.
    let mut local_evals = None;
    if cfg.plans_locally_first() {
        let line = leg.straight_line();
        if leg.evaluate(&line).feasible {
            let seeds = std::iter::once(line).chain(warm.iter().cloned()).collect();
            let mut p = plan_leg(
                leg,
                make(cfg.replan_population()),
                &cfg.local_plan_budget(),
                seed,
                seeds,
            )?;
            if p.eval.feasible {
                p.search = FirstSearch::Local;
                return Ok(with_cpu(p));
            }
            local_evals = Some(p.evals);
            warm.push(p.x);
        }
    }
    let mut p = plan_leg_with_fallback(
        leg,
        make(cfg.plan_population()),
        Some(make(None)),
        &cfg.plan_budget(),
        seed,
        warm,
    )?;
    if let Some(e) = local_evals {
        p.evals += e;
        p.search = FirstSearch::LocalThenPopulation;
    }
    Ok(with_cpu(p))
}

/// What a plan of `x` carries of its path: the control points, the reference evaluation and
/// its samples.
pub(crate) fn adopted_path<C: CurrentSampler>(
    leg: &LegProblem<'_, C>,
    x: &[f64],
) -> (Vec<[f64; 3]>, PathEval, Vec<PathSample>) {
    let mut samples = Vec::new();
    let eval = leg.evaluate_with(x, Some(&mut samples));
    let control_points = leg
        .control_points(x)
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .collect();
    (control_points, eval, samples)
}

/// Plans `leg` with built-in algorithm `alg` (fallback run included) within `budget`, with the
/// configuration's first-plan population ([`OrppConfig::plan_population`]).
pub fn plan_builtin<C: CurrentSampler>(
    leg: &LegProblem<'_, C>,
    alg: OrppAlgorithm,
    budget: &SearchBudget,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    let cfg = leg.config();
    plan_leg_with_fallback(
        leg,
        solver_with_population(alg, cfg, cfg.plan_population()),
        Some(solver(alg, cfg)),
        budget,
        seed,
        warm,
    )
}

/// The path points of a plan (start to target).
pub fn plan_points<C: CurrentSampler>(leg: &LegProblem<'_, C>, plan: &LegPlan) -> Vec<Vec3> {
    leg.points(&plan.x)
}
