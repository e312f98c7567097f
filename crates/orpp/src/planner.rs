//! Planning one leg with any `metaheur` solver, with the reference planner as a fallback.

use environment::Vec3;
use environment::current::CurrentSampler;
use metaheur::{Bbo, De, Executor, Fa, IterRecord, Pso, Solver, Termination};
use serde::Serialize;

use crate::config::{OrppAlgorithm, OrppConfig};
use crate::error::OrppError;
use crate::eval::{LegProblem, PathEval, PathSample};
use crate::reference;

/// A planned path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegPlan {
    /// Interior control points, flattened `(x, y, z)`.
    pub x: Vec<f64>,
    /// All control points.
    pub control_points: Vec<[f64; 3]>,
    /// Its evaluation.
    pub eval: PathEval,
    /// The sampled path with kinematics (t from the plan's start).
    pub samples: Vec<PathSample>,
    /// CPU time of the planning thread, seconds.
    pub cpu_s: f64,
    /// Evaluations made.
    pub evals: usize,
    /// Iterations made.
    pub iterations: usize,
    /// Best and mean cost per iteration.
    pub history: Vec<IterRecord>,
    /// Whether the plan came from the reference planner's seed (the solver found nothing
    /// feasible on its own).
    pub from_reference: bool,
}

/// The built-in solver for `alg` with the configuration's parameters.
pub fn solver(alg: OrppAlgorithm, cfg: &OrppConfig) -> Box<dyn Solver + Send> {
    match alg {
        OrppAlgorithm::Pso => Box::new(Pso::new(cfg.pso.clone())),
        OrppAlgorithm::Bbo => Box::new(Bbo::new(cfg.bbo.clone())),
        OrppAlgorithm::De => Box::new(De::new(cfg.de.clone())),
        OrppAlgorithm::Fa => Box::new(Fa::new(cfg.fa.clone())),
    }
}

/// Optimises `leg` with `solver` for `iterations`, the population seeded with `warm` (and the
/// straight line). When the best path is infeasible, the reference planner's path (fitted two
/// ways, see [`LegProblem::follow_polyline`] and [`LegProblem::place_on_polyline`]) seeds a
/// second run of the same length; its result is taken if it is better.
pub fn plan_leg<C: CurrentSampler, S: Solver>(
    leg: &LegProblem<'_, C>,
    solver: S,
    iterations: usize,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    plan_leg_with_fallback(leg, solver, None::<S>, iterations, seed, warm)
}

/// [`plan_leg`] with an explicit second solver for the fallback run (the first is consumed).
pub fn plan_leg_with_fallback<C: CurrentSampler, S: Solver>(
    leg: &LegProblem<'_, C>,
    solver: S,
    fallback: Option<S>,
    iterations: usize,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    let cfg = leg.config();
    let mut seeds = warm;
    seeds.push(leg.straight_line());
    let run = Executor::new(leg, solver)
        .termination(Termination::iterations(iterations))
        .seed(seed)
        .parallel(cfg.parallel)
        .warm_start(seeds)
        .run()?;
    let mut best = (run.best_x.clone(), leg.evaluate(&run.best_x));
    let mut cpu = run.cpu_s;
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
                    best = (x_ref.clone(), e_ref);
                    from_reference = true;
                }
            }
            if let Some(fb) = fallback {
                let rerun = Executor::new(leg, fb)
                    .termination(Termination::iterations(iterations))
                    .seed(seed ^ 0x5EED)
                    .parallel(cfg.parallel)
                    .warm_start(fits.to_vec())
                    .run()?;
                cpu += rerun.cpu_s;
                evals += rerun.evals;
                let e = leg.evaluate(&rerun.best_x);
                if e.cost < best.1.cost {
                    best = (rerun.best_x, e);
                    from_reference = true;
                }
            }
        }
    }
    let mut samples = Vec::new();
    let eval = leg.evaluate_with(&best.0, Some(&mut samples));
    Ok(LegPlan {
        control_points: leg
            .control_points(&best.0)
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect(),
        x: best.0,
        eval,
        samples,
        cpu_s: cpu,
        evals,
        iterations: run.iterations,
        history: run.history,
        from_reference,
    })
}

/// Plans `leg` with built-in algorithm `alg` (fallback run included).
pub fn plan_builtin<C: CurrentSampler>(
    leg: &LegProblem<'_, C>,
    alg: OrppAlgorithm,
    iterations: usize,
    seed: u64,
    warm: Vec<Vec<f64>>,
) -> Result<LegPlan, OrppError> {
    let cfg = leg.config();
    plan_leg_with_fallback(
        leg,
        solver(alg, cfg),
        Some(solver(alg, cfg)),
        iterations,
        seed,
        warm,
    )
}

/// The path points of a plan (start to target).
pub fn plan_points<C: CurrentSampler>(leg: &LegProblem<'_, C>, plan: &LegPlan) -> Vec<Vec3> {
    leg.points(&plan.x)
}
