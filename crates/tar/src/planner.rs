//! The TAR planner: configuration, the built-in algorithms, any user solver, re-routing.

use armsp_metaheur::{
    Aco, AcoConfig, Bbo, BboConfig, Constructive, De, DeConfig, Executor, Ga, GaConfig, IterRecord,
    MutationOp, Pso, PsoConfig, RunResult, Solver, Stagnation, Termination,
};
use serde::{Deserialize, Serialize};

use armsp_environment::network::Network;

use crate::context::{Evaluated, TarContext};
use crate::decode::Decoder;
use crate::error::TarError;
use crate::objective::{Objective, violation};
use crate::problem::{AntProblem, PriorityProblem};
use crate::route::{self, RouteMetrics};

/// The built-in TAR algorithms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Ant colony optimisation (constructive).
    Aco,
    /// Genetic algorithm on priority vectors.
    Ga,
    /// Biogeography-based optimisation on priority vectors.
    Bbo,
    /// Particle swarm on priority vectors.
    Pso,
    /// Differential evolution on priority vectors — not one of chapter 3's four, but the TAR
    /// of the thesis's chapter-5 missions (§5.5.2 pairs DE in the TAR with FA in the ORPP).
    De,
    /// The exact MILP reference (max-weight).
    Exact,
}

impl Algorithm {
    /// The four metaheuristics of the thesis.
    pub const METAHEURISTICS: [Algorithm; 4] = [
        Algorithm::Aco,
        Algorithm::Ga,
        Algorithm::Bbo,
        Algorithm::Pso,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Aco => "aco",
            Algorithm::Ga => "ga",
            Algorithm::Bbo => "bbo",
            Algorithm::Pso => "pso",
            Algorithm::De => "de",
            Algorithm::Exact => "exact",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Result<Algorithm, TarError> {
        match s.to_ascii_lowercase().as_str() {
            "aco" => Ok(Algorithm::Aco),
            "ga" => Ok(Algorithm::Ga),
            "bbo" => Ok(Algorithm::Bbo),
            "pso" => Ok(Algorithm::Pso),
            "de" => Ok(Algorithm::De),
            "exact" => Ok(Algorithm::Exact),
            other => Err(TarError::Config(format!(
                "unknown TAR algorithm `{other}` (allowed: aco, ga, bbo, pso, de, exact)"
            ))),
        }
    }
}

/// The default [`TarConfig::stagnation_window`]: iterations without a better route after which
/// a run stops (measured in `docs/benchmarks.md`, "The TAR on dense networks").
pub const STAGNATION_WINDOW: usize = 10;

/// The default rounds of the route polish ([`TarConfig::polish_rounds`]).
pub const POLISH_ROUNDS: usize = 2000;

/// The default idle rounds that end the polish ([`TarConfig::polish_idle`]).
pub const POLISH_IDLE: usize = 400;

/// The `[tar]` table: objective, decoder, improvement step and each algorithm's parameters.
/// Defaults are the thesis's (§3.5: 100 iterations, populations of 70).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TarConfig {
    /// The objective and its factors.
    pub objective: Objective,
    /// The priority-vector decoder (also the ants' feasibility mask).
    pub decoder: Decoder,
    /// Route improvement (insert/drop/swap, 2-opt) in every evaluation; off reproduces the
    /// thesis as written.
    pub improve: bool,
    /// Seed the priority-vector populations with the shortest start→destination route; off
    /// reproduces the thesis as written.
    pub seed_shortest: bool,
    /// Iterations `t_max`.
    pub iterations: usize,
    /// Stop a run of GA, BBO, PSO, DE or a user's solver once this many iterations in a row
    /// found no better route (SPEC §4, termination); 0: never, always `iterations` (the
    /// thesis as written).
    pub stagnation_window: usize,
    /// The same for the ant colony, 0 (never) by default: ants improve after long idle spells
    /// (docs/MODEL.md, "Stopping on stagnation").
    pub aco_stagnation_window: usize,
    /// Rounds of the route polish after a run (an iterated local search from the run's best
    /// route, [`TarContext::polish_route`](crate::context::TarContext::polish_route); docs/MODEL.md
    /// "Route polish"); 0: none. Only with `improve`.
    pub polish_rounds: usize,
    /// The polish stops after this many rounds in a row without a better route.
    pub polish_idle: usize,
    /// Evaluate populations in parallel.
    pub parallel: bool,
    /// PSO parameters.
    pub pso: PsoConfig,
    /// GA parameters.
    pub ga: GaConfig,
    /// BBO parameters.
    pub bbo: BboConfig,
    /// ACO parameters.
    pub aco: AcoConfig,
    /// DE parameters (default: the ORPP's DE with the TAR's population of 70).
    pub de: DeConfig,
    /// The exact reference (read in every build; used with the `exact` feature).
    pub exact: crate::exact::ExactConfig,
}

impl Default for TarConfig {
    fn default() -> Self {
        TarConfig {
            objective: Objective::default(),
            decoder: Decoder::BudgetAware,
            improve: true,
            seed_shortest: true,
            iterations: 100,
            stagnation_window: STAGNATION_WINDOW,
            aco_stagnation_window: 0,
            polish_rounds: POLISH_ROUNDS,
            polish_idle: POLISH_IDLE,
            parallel: false,
            pso: PsoConfig::tar_thesis(),
            ga: GaConfig::default(),
            bbo: BboConfig::tar_thesis(),
            aco: AcoConfig::default(),
            de: DeConfig {
                population: 70,
                ..DeConfig::default()
            },
            exact: crate::exact::ExactConfig::default(),
        }
    }
}

impl TarConfig {
    /// The thesis as written (§3.4–3.5; issue #10's preset): the thesis decoder (a dead end is
    /// an infeasible route), no route improvement, random initial populations (no shortest
    /// route seeded), the GA's thesis operators only (insertion, inversion, swap: no Gaussian
    /// mutation), BBO with one emigration rate `μ = 0.2` (`λ = 0.8`) and `m(S) = 0.5`, and ACO
    /// as (3-6)/(3-7): evaporation on every trail and a deposit by the iteration's best ant
    /// only, with no pheromone limits (the thesis's evaporation "1.8" is not a rate: the
    /// default 0.1 stays). Populations of 70 and always 100 iterations (no stagnation stop).
    pub fn thesis_as_written() -> Self {
        let d = TarConfig::default();
        TarConfig {
            decoder: Decoder::Thesis,
            improve: false,
            seed_shortest: false,
            stagnation_window: 0,
            aco_stagnation_window: 0,
            polish_rounds: 0,
            ga: GaConfig {
                operators: vec![
                    MutationOp::Insertion,
                    MutationOp::Inversion,
                    MutationOp::Swap,
                ],
                ..d.ga.clone()
            },
            bbo: BboConfig {
                emigration_rate: Some(0.2),
                ..d.bbo.clone()
            },
            aco: AcoConfig {
                elitist: false,
                tau_min: 1e-12,
                tau_max: 1e12,
                ..d.aco.clone()
            },
            ..d
        }
    }

    /// Checks the planner's own settings (solver parameters are checked when a run starts).
    pub fn validate(&self) -> Result<(), TarError> {
        self.objective.validate().map_err(TarError::Config)?;
        for (key, w) in [
            ("stagnation_window", self.stagnation_window),
            ("aco_stagnation_window", self.aco_stagnation_window),
            ("polish_rounds", self.polish_rounds),
            ("polish_idle", self.polish_idle),
        ] {
            if w > 1_000_000 {
                return Err(TarError::Config(format!(
                    "tar.{key} = {w} (allowed: 0 (never) to 1000000)"
                )));
            }
        }
        if self.iterations == 0 || self.iterations > 1_000_000 {
            return Err(TarError::Config(format!(
                "tar.iterations = {} (allowed: 1..=1000000)",
                self.iterations
            )));
        }
        // Every solver's table, with the full key in the message (the dimension, the number
        // of waypoints, is not known yet; no parameter's range depends on it).
        use armsp_metaheur::{Bbo, De, Ga, Pso, Solver};
        let lift = |e: armsp_metaheur::MetaheurError| TarError::Config(e.within("tar").to_string());
        Pso::new(self.pso.clone()).validate(2).map_err(lift)?;
        Ga::new(self.ga.clone()).validate(2).map_err(lift)?;
        Bbo::new(self.bbo.clone()).validate(2).map_err(lift)?;
        De::new(self.de.clone()).validate(2).map_err(lift)?;
        self.aco.validate().map_err(lift)?;
        Ok(())
    }
}

/// The result of one TAR run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TarResult {
    /// Algorithm name.
    pub algorithm: String,
    /// Node indices from the start to the destination.
    pub route: Vec<usize>,
    /// The route under the network's own numbers.
    pub metrics: RouteMetrics,
    /// The objective's cost of the route ((3-5), or −Σw for max-weight).
    pub cost: f64,
    /// Violation `max(1 − T_budget/T_R, 0)`.
    pub violation: f64,
    /// CPU time of the run's thread, seconds.
    pub cpu_s: f64,
    /// Wall time, seconds.
    pub wall_s: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Evaluations (routes decoded or constructed).
    pub evals: usize,
    /// Best and mean cost per iteration.
    pub history: Vec<IterRecord>,
}

/// Runs `f`: its result, the CPU time of the thread (0 where it cannot be read) and the wall
/// time it took, seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let cpu0 = cpu_time::ThreadTime::try_now().ok();
    let t0 = std::time::Instant::now();
    let out = f();
    let cpu_s = match (cpu0, cpu_time::ThreadTime::try_now().ok()) {
        (Some(a), Some(b)) => b.duration_since(a).as_secs_f64(),
        _ => 0.0,
    };
    (out, cpu_s, t0.elapsed().as_secs_f64())
}

/// Mixed into a run's seed for the polish's draws (so they are not the run's own).
const POLISH_SEED: u64 = 0x706f_6c69_7368;

/// What a run measured besides its route.
struct RunStats {
    cpu_s: f64,
    wall_s: f64,
    evals: usize,
    history: Vec<IterRecord>,
}

/// Plans routes on one network.
pub struct Planner<'a> {
    net: &'a Network,
    config: TarConfig,
}

impl<'a> Planner<'a> {
    /// A planner for `net`. Errors when the destination cannot be reached within the budget
    /// (the message states the shortest time) or a setting is invalid.
    pub fn new(net: &'a Network, config: TarConfig) -> Result<Self, TarError> {
        config.validate()?;
        net.check_mission()?;
        Ok(Planner { net, config })
    }

    /// The configuration.
    pub fn config(&self) -> &TarConfig {
        &self.config
    }

    /// The termination of a run: `iterations`, and the stagnation stop after `window` idle
    /// iterations when it is not 0.
    fn termination(&self, window: usize) -> Termination {
        let t = Termination::iterations(self.config.iterations);
        match window {
            0 => t,
            w => t.with_stagnation(Stagnation::new(w, 0.0)),
        }
    }

    fn context(&self) -> TarContext<'a> {
        TarContext::new(
            self.net,
            self.config.objective,
            self.config.decoder,
            self.config.improve,
        )
    }

    /// The polish of a run's best route (`tar.polish_rounds`, with `improve`), its CPU and
    /// wall time added to the run's.
    fn polish(
        &self,
        ctx: &TarContext<'_>,
        e: Evaluated,
        seed: u64,
        run: &mut RunStats,
    ) -> Evaluated {
        let c = &self.config;
        if !(c.improve && c.polish_rounds > 0 && e.complete) {
            return e;
        }
        let (route, cpu_s, wall_s) =
            timed(|| ctx.polish_route(e.route, c.polish_rounds, c.polish_idle, seed ^ POLISH_SEED));
        run.cpu_s += cpu_s;
        run.wall_s += wall_s;
        let (time_s, weight) = ctx.time_weight(&route);
        Evaluated {
            cost: ctx.cost_of(time_s, weight),
            route,
            time_s,
            weight,
            complete: true,
            improved: true,
        }
    }

    fn finish(
        &self,
        name: &str,
        e: Evaluated,
        seed: u64,
        run: RunStats,
    ) -> Result<TarResult, TarError> {
        let RunStats {
            cpu_s,
            wall_s,
            evals,
            history,
        } = run;
        let metrics = route::check(self.net, &e.route, false)?;
        Ok(TarResult {
            algorithm: name.to_string(),
            violation: violation(metrics.time_s, self.net.budget_s),
            cost: self.config.objective.reported_cost(
                metrics.time_s,
                metrics.weight,
                self.net.budget_s,
            ),
            route: e.route,
            metrics,
            cpu_s,
            wall_s,
            seed,
            evals,
            history,
        })
    }

    /// Runs a built-in algorithm.
    pub fn plan(&self, algorithm: Algorithm, seed: u64) -> Result<TarResult, TarError> {
        let c = &self.config;
        match algorithm {
            Algorithm::Aco => self.plan_aco(seed),
            Algorithm::Ga => self.plan_with("ga", Ga::new(c.ga.clone()), seed),
            Algorithm::Bbo => self.plan_with("bbo", Bbo::new(c.bbo.clone()), seed),
            Algorithm::Pso => self.plan_with("pso", Pso::new(c.pso.clone()), seed),
            Algorithm::De => self.plan_with("de", De::new(c.de.clone()), seed),
            Algorithm::Exact => self.plan_exact(),
        }
    }

    /// Runs any continuous `metaheur` solver — a user's own included — on priority vectors
    /// (one per waypoint, in [−200, 100]) through the decoder. The population is seeded with
    /// the shortest start→destination route (unless `seed_shortest` is off).
    pub fn plan_with<S: Solver>(
        &self,
        name: &str,
        solver: S,
        seed: u64,
    ) -> Result<TarResult, TarError> {
        let ctx = self.context();
        let problem = PriorityProblem::new(&ctx)?;
        let warm = if self.config.seed_shortest {
            vec![self.shortest_route_priorities(&ctx)]
        } else {
            Vec::new()
        };
        let run = Executor::new(&problem, solver)
            .termination(self.termination(self.config.stagnation_window))
            .seed(seed)
            .parallel(self.config.parallel)
            .warm_start(warm)
            .run()?;
        let best = ctx.evaluate_priorities(&run.best_x);
        self.conclude(&ctx, name, best, run, seed)
    }

    /// Runs the ant colony (on the same [`Executor`] as every other solver, with the
    /// colony's own stagnation window `tar.aco_stagnation_window`).
    pub fn plan_aco(&self, seed: u64) -> Result<TarResult, TarError> {
        self.plan_constructive_with(
            "aco",
            Aco::new(self.config.aco.clone()),
            seed,
            self.config.aco_stagnation_window,
        )
    }

    /// Runs any constructive `metaheur` solver — a user's own included — on routes built
    /// waypoint by waypoint by [`AntProblem`] (the decoder's feasibility mask, the route
    /// improvement as its evaluation), then the polish, as [`plan_with`](Self::plan_with)
    /// does for continuous solvers; the termination is the same (`tar.stagnation_window`).
    pub fn plan_constructive<S>(
        &self,
        name: &str,
        solver: S,
        seed: u64,
    ) -> Result<TarResult, TarError>
    where
        S: for<'c, 'n> Solver<Constructive<AntProblem<'c, 'n>>>,
    {
        self.plan_constructive_with(name, solver, seed, self.config.stagnation_window)
    }

    fn plan_constructive_with<S>(
        &self,
        name: &str,
        solver: S,
        seed: u64,
        window: usize,
    ) -> Result<TarResult, TarError>
    where
        S: for<'c, 'n> Solver<Constructive<AntProblem<'c, 'n>>>,
    {
        let ctx = self.context();
        let problem = AntProblem::new(&ctx);
        let run = Executor::construction(&problem, solver)
            .termination(self.termination(window))
            .seed(seed)
            .parallel(self.config.parallel)
            .run()?;
        // The best ant's route is already improved: its cost as it is.
        let best = ctx.costed(run.best_x.solution.clone());
        self.conclude(&ctx, name, best, run, seed)
    }

    /// A run's end, whatever its solver: the polish of its best route, then the result.
    fn conclude<X>(
        &self,
        ctx: &TarContext<'_>,
        name: &str,
        best: Evaluated,
        run: RunResult<X>,
        seed: u64,
    ) -> Result<TarResult, TarError> {
        let mut stats = RunStats {
            cpu_s: run.cpu_s,
            wall_s: run.wall_s,
            evals: run.evals,
            history: run.history,
        };
        let best = self.polish(ctx, best, seed, &mut stats);
        self.finish(name, best, seed, stats)
    }

    /// Proves the max-weight optimum (needs the `exact` feature).
    pub fn plan_exact(&self) -> Result<TarResult, TarError> {
        #[cfg(feature = "exact")]
        {
            let (sol, cpu_s, wall_s) = timed(|| crate::exact::solve(self.net, &self.config.exact));
            let sol = sol?;
            let ctx = self.context();
            let (t, w) = ctx.time_weight(&sol.route);
            let e = Evaluated {
                cost: ctx.cost_of(t, w),
                route: sol.route,
                time_s: t,
                weight: w,
                complete: true,
                improved: false,
            };
            self.finish(
                "exact",
                e,
                0,
                RunStats {
                    cpu_s,
                    wall_s,
                    evals: sol.mip_solves,
                    history: Vec::new(),
                },
            )
        }
        #[cfg(not(feature = "exact"))]
        Err(TarError::Exact(
            "this build has no exact reference: it needs the `exact` feature (`cargo build --release -p armsp --features exact`, which needs CMake, a C++ compiler and libclang)".into(),
        ))
    }

    /// Priorities that decode to the shortest start→destination route.
    fn shortest_route_priorities(&self, ctx: &TarContext<'_>) -> Vec<f64> {
        let n = ctx.node_count();
        let mut route = vec![self.net.start];
        if !self.net.is_closed_tour() {
            let mut cur = self.net.start;
            while cur != self.net.destination && route.len() <= n {
                cur = ctx.next_hop[cur].0;
                route.push(cur);
            }
        }
        let background: Vec<f64> = (0..n).map(|i| -(i as f64)).collect();
        ctx.encode(&route, &background)
    }
}

/// A constructive solver of one's own for the TAR, boxed: it runs on routes built waypoint by
/// waypoint ([`Planner::plan_constructive`]).
pub type RouteSolver = Box<dyn for<'c, 'n> Solver<Constructive<AntProblem<'c, 'n>>> + Send>;

/// A solver of one's own for the TAR, of either kind (what a mission's TAR factory hands out).
pub enum TarSolver {
    /// A continuous solver on priority vectors through the decoder ([`Planner::plan_with`]).
    Priorities(Box<dyn Solver + Send>),
    /// A constructive solver on routes built by ants ([`Planner::plan_constructive`]).
    Routes(RouteSolver),
}

impl TarSolver {
    /// The solver's own name.
    pub fn name(&self) -> &str {
        match self {
            TarSolver::Priorities(s) => s.name(),
            TarSolver::Routes(s) => s.name(),
        }
    }
}

impl Planner<'_> {
    /// Runs a solver of one's own of either kind, under its own name.
    pub fn plan_own(&self, solver: TarSolver, seed: u64) -> Result<TarResult, TarError> {
        let name = solver.name().to_string();
        match solver {
            TarSolver::Priorities(s) => self.plan_with(&name, s, seed),
            TarSolver::Routes(s) => self.plan_constructive(&name, s, seed),
        }
    }
}

/// The network the Synchron re-plans on (thesis §5.4.1): start at `at`, `remaining_budget_s`
/// left, the `traversed` edges removed and the tasks of the `visited` waypoints done (their
/// node tasks no longer count).
pub fn reroute_network(
    net: &Network,
    at: usize,
    remaining_budget_s: f64,
    traversed: &[usize],
    visited: &[usize],
) -> Network {
    net.with_start_budget_removed(at, remaining_budget_s, traversed)
        .with_node_tasks_done(visited)
}
