//! A solver of one's own, plugged into every layer of ARMSP-rs: `metaheur` alone, the TAR, the
//! ORPP and a whole mission.
//!
//! The solver is a (1 + λ) evolution strategy with the 1/5 success rule — not one of the
//! project's algorithms, about forty lines against the [`Solver`] trait. Everything a run
//! needs (bounds, seeded random streams, warm starts, counted and budgeted evaluations,
//! termination, the convergence history) comes from the [`Context`] the `Executor` hands it;
//! the solver may also stop itself (`Solver::converged`) when its step has collapsed.
//!
//! A constructive solver of one's own runs on the same executor: a greedy randomised
//! construction (GRASP's first phase) over any [`Construction`], here the TAR's routes built
//! waypoint by waypoint, beside the built-in ant colony.
//!
//! `cargo run --release -p armsp --example custom_solver`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use armsp::ArmspConfig;
use armsp::mission::{Solvers, run_mission};
use armsp_metaheur::aco::{Construction, walk};
use armsp_metaheur::population::{initial_points, ranking, standard_normal};
use armsp_metaheur::testfns::{TestFn, TestProblem};
use armsp_metaheur::{Constructive, Context, Executor, MetaheurError, Solver, Termination};
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{LegRequest, OrppAlgorithm, execute_leg};
use armsp_tar::{Algorithm, Planner};

/// The smallest step, as a fraction of a bound's width: reaching it ends the run.
const SIGMA_MIN: f64 = 1e-6;

/// (1 + λ) evolution strategy: λ Gaussian offspring around one parent per iteration, the best
/// replacing the parent when no worse; the step grows ×1.5 after a success and shrinks ×0.9
/// after a failure (close to the 1/5 rule's equilibrium).
struct OnePlusLambda {
    lambda: usize,
    /// Step, as a fraction of each bound's width.
    sigma: f64,
    parent: Vec<f64>,
    cost: f64,
    offspring: Vec<Vec<f64>>,
    costs: Vec<f64>,
}

impl OnePlusLambda {
    fn new(lambda: usize) -> Self {
        OnePlusLambda {
            lambda,
            sigma: 0.2,
            parent: Vec::new(),
            cost: f64::INFINITY,
            offspring: Vec::new(),
            costs: Vec::new(),
        }
    }
}

impl Solver for OnePlusLambda {
    fn name(&self) -> &str {
        "es"
    }

    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        if self.lambda == 0 {
            return Err(MetaheurError::param("es.lambda", 0, "at least 1"));
        }
        Ok(())
    }

    fn init(&mut self, ctx: &mut Context<'_>) {
        // The warm starts (the TAR's shortest route, the ORPP's straight line or the path a
        // re-plan refines) and uniform points — or points around the warm starts when the
        // run asks for a local search — make the first generation; its best is the parent.
        let mut pts = initial_points(ctx, self.lambda);
        let mut costs = vec![0.0; pts.len()];
        ctx.evaluate(&mut pts, &mut costs);
        let best = ranking(&costs)[0];
        self.parent = pts[best].clone();
        self.cost = costs[best];
        if let Some(spread) = ctx.initial_spread() {
            self.sigma = spread;
        }
        self.offspring = pts;
        self.costs = costs;
    }

    fn step(&mut self, ctx: &mut Context<'_>) {
        let b = ctx.bounds().clone();
        // One random stream per offspring, forked before evaluation: the same run whatever
        // the thread count.
        let mut streams = ctx.fork(self.lambda);
        for (child, rng) in self.offspring.iter_mut().zip(&mut streams) {
            for (i, v) in child.iter_mut().enumerate() {
                let z = standard_normal(rng);
                *v = b.clamp_one(i, self.parent[i] + z * self.sigma * b.range(i));
            }
        }
        // An offspring only matters if it beats the parent: the problem may stop evaluating
        // it early once its partial cost passes the parent's (the ORPP's paths do).
        let bounds = vec![self.cost; self.lambda];
        ctx.evaluate_below(&mut self.offspring, &bounds, &mut self.costs);
        let best = ranking(&self.costs)[0];
        if self.costs[best] <= self.cost {
            self.parent.clone_from(&self.offspring[best]);
            self.cost = self.costs[best];
            self.sigma = (self.sigma * 1.5).min(0.5);
        } else {
            self.sigma = (self.sigma * 0.9).max(SIGMA_MIN);
        }
    }

    fn population_costs(&self) -> &[f64] {
        std::slice::from_ref(&self.cost)
    }

    /// The solver's own stop: once the step has shrunk to its floor, nothing is left to
    /// search, and the `Executor` ends the run (`StopReason::Converged`).
    fn converged(&self) -> bool {
        self.sigma <= SIGMA_MIN
    }
}

/// Greedy randomised construction: each of `ants` per iteration extends its partial solution
/// with a component drawn uniformly from the `rcl` candidates of highest heuristic (the
/// restricted candidate list), until complete or stuck.
struct Grasp {
    ants: usize,
    rcl: usize,
    costs: Vec<f64>,
}

impl<C: Construction> Solver<Constructive<C>> for Grasp {
    fn name(&self) -> &str {
        "grasp"
    }
    fn validate(&self, _components: usize) -> Result<(), MetaheurError> {
        if self.ants == 0 || self.rcl == 0 {
            return Err(MetaheurError::param("grasp", "0", "ants and rcl ≥ 1"));
        }
        Ok(())
    }
    fn init(&mut self, ctx: &mut Context<'_, Constructive<C>>) {
        self.step(ctx);
    }
    fn step(&mut self, ctx: &mut Context<'_, Constructive<C>>) {
        let problem = ctx.problem();
        let n = ctx
            .evals_left()
            .map_or(self.ants, |left| left.min(self.ants));
        let mut ants = Vec::with_capacity(n);
        for rng in &mut ctx.fork(n) {
            // The restricted list, then the first pick of it the problem's final check accepts.
            ants.push(walk(problem, |state, _, cands| {
                let mut rcl = cands.to_vec();
                rcl.sort_by(|a, b| b.heuristic.total_cmp(&a.heuristic));
                rcl.truncate(self.rcl);
                while !rcl.is_empty() {
                    let k = armsp_metaheur::population::index(rng, rcl.len());
                    let c = rcl.swap_remove(k).component;
                    if problem.accept(state, c) {
                        return Some(c);
                    }
                }
                None
            }));
        }
        self.costs = vec![0.0; ants.len()];
        ctx.evaluate(&mut ants, &mut self.costs);
    }
    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}

fn main() {
    // 1. metaheur alone: 10-D Rastrigin, 20 000 evaluations.
    let rastrigin = TestProblem::new(TestFn::Rastrigin, 10).unwrap();
    let run = Executor::new(&rastrigin, OnePlusLambda::new(20))
        .termination(Termination::evaluations(20_000))
        .seed(1)
        .run()
        .unwrap();
    println!(
        "metaheur: (1+20)-ES on 10-D Rastrigin: best {:.3} after {} of 20 000 evaluations \
         (stopped: {:?})",
        run.best_cost, run.evals, run.stop
    );

    // 2. The TAR: the built-in default mission's network, the ES on priority vectors.
    let config = ArmspConfig::default();
    let prepared = armsp::runner::prepare(config.clone(), None).unwrap();
    let net = &prepared.env.network;
    let planner = Planner::new(net, config.tar.clone()).unwrap();
    let ours = planner.plan_with("es", OnePlusLambda::new(70), 1).unwrap();
    let pso = planner.plan(Algorithm::Pso, 1).unwrap();
    println!(
        "TAR: ES route cost {:.4} (weight {:.1} in {:.0} s, {} evaluations); built-in PSO {:.4} (weight {:.1} in {:.0} s); budget {:.0} s",
        ours.cost,
        ours.metrics.weight,
        ours.metrics.time_s,
        ours.evals,
        pso.cost,
        pso.metrics.weight,
        pso.metrics.time_s,
        net.budget_s
    );
    let grasp = Grasp {
        ants: 70,
        rcl: 3,
        costs: Vec::new(),
    };
    let g = planner.plan_constructive("grasp", grasp, 1).unwrap();
    let aco = planner.plan(Algorithm::Aco, 1).unwrap();
    println!(
        "TAR: GRASP route cost {:.4} (weight {:.1}, {} evaluations); built-in ACO {:.4} (weight {:.1}, {} evaluations)",
        g.cost, g.metrics.weight, g.evals, aco.cost, aco.metrics.weight, aco.evals
    );

    // 3. The ORPP: scenario 1's leg planned, flown and re-planned with ES solvers; the factory
    // gets the population each plan asks for (a warm re-plan asks for fewer).
    let file: ScenarioFile = toml::from_str(armsp::scenarios::ORPP_SCENARIOS[0]).unwrap();
    let world = ScenarioWorld::build(&file, 1).unwrap();
    let es = |population: Option<usize>| -> Box<dyn Solver + Send> {
        Box::new(OnePlusLambda::new(population.unwrap_or(40)))
    };
    let request = LegRequest {
        start: world.start,
        target: world.target,
        t_start: file.scenario.t0_s,
        seed: 1,
        initial: None,
        deadline_s: None,
        way_round: false,
        refuges: Vec::new(),
    };
    let leg = execute_leg(&world.world(), &file.orpp, request, &es).unwrap();
    let builtin = world.fly(&file.orpp, OrppAlgorithm::Pso, 1).unwrap();
    println!(
        "ORPP: ES leg {} in {:.1} s with {} re-plans; built-in PSO {} in {:.1} s",
        if leg.feasible {
            "feasible"
        } else {
            "infeasible"
        },
        leg.time_s,
        leg.replans,
        if builtin.feasible {
            "feasible"
        } else {
            "infeasible"
        },
        builtin.time_s
    );

    // 4. A whole mission: the Synchron re-routes with the ES TAR and plans every leg with
    // the ES ORPP.
    let tar_es = || armsp_tar::TarSolver::Priorities(Box::new(OnePlusLambda::new(70)));
    let setup = prepared.setup(Solvers {
        tar: Some(&tar_es),
        orpp: Some(&es),
    });
    let log = run_mission(&setup, prepared.config.seed).unwrap();
    let s = &log.summary;
    println!(
        "mission ({} / {}): {}, weight {:.1}, {} tasks, {} mission re-plans, {:.0} s to spare",
        log.tar,
        log.orpp,
        if s.success { "success" } else { "failed" },
        s.weight,
        s.tasks_completed,
        s.mission_replans,
        s.residual_time_s
    );
}
