//! The Synchron (thesis §5.4.1, Figure 5.3): the TAR plans a route; the ORPP plans, executes
//! and re-plans each leg while the world evolves in mission time; at each waypoint the leg's
//! actual time is compared with the TAR's expectation and, when larger, the budget is updated,
//! the traversed edges removed and the route planned again from there. A leg the ORPP cannot
//! make feasible is a blocked edge to route around.
//!
//! **Concurrency.** While the vehicle executes a leg, the next leg of the route is planned for
//! the expected arrival time (`rayon::join`); on arrival that plan is re-checked against what
//! the vehicle then senses and kept only if still feasible. Both computations are pure
//! functions of their seeds, so one thread or many give the same mission.

use std::sync::Arc;
use std::time::Instant;

use armsp_environment::Environment;
use armsp_environment::map::CellMask;
use armsp_environment::network::Network;
use armsp_environment::seeding::derive_seed;
use armsp_orpp::{ExecutedLeg, OrppAlgorithm, OrppConfig, World};
use armsp_tar::{Algorithm, Planner, TarConfig, reroute_network};
use serde::{Deserialize, Serialize};

use crate::error::ArmspError;

/// A leg whose actual time is multiplied on purpose (fault injection for tests and studies).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlowLeg {
    /// Index of the leg in the mission (0 = first leg flown).
    pub leg: usize,
    /// Factor applied to its actual time.
    pub factor: f64,
}

/// The `[mission]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionConfig {
    /// TAR algorithm: aco, ga, bbo or pso.
    pub tar: String,
    /// ORPP algorithm: pso, bbo, de or fa.
    pub orpp: String,
    /// Plan the next leg while the current one is executed.
    pub concurrent: bool,
    /// Legs slowed on purpose.
    pub slow_legs: Vec<SlowLeg>,
    /// Edges (pairs of node ids) the ORPP is told it cannot fly, as if blocked.
    pub blocked_edges: Vec<[i64; 2]>,
    /// Fraction of the remaining budget the TAR keeps in reserve when it plans, for legs that
    /// take longer than their straight-line, still-water estimate.
    pub reserve_fraction: f64,
    /// Let the reserve follow the legs flown so far: when re-planning, the route's expected
    /// time must fit the remaining budget divided by the 90th percentile of the flown legs'
    /// actual / expected times, if that is tighter than `reserve_fraction` (issue #9's
    /// measured reserve; on by default, docs/MODEL.md).
    pub reserve_from_overrun: bool,
    /// The least reserve, seconds: when a route is planned with less of the budget left than
    /// this over the reserve fraction, the reserve is this many seconds (issue #9's late
    /// arrivals: a fraction of what is left is smallest at the end, where a single detour
    /// costs a few hundred seconds; docs/MODEL.md "Reserve").
    pub reserve_min_s: f64,
    /// The vehicle's endurance as a multiple of the budget: the battery outlasts the mission's
    /// time budget by this factor. At each waypoint the Synchron checks that the route in
    /// force (else the fastest way home) is expected to end within `endurance_factor ·
    /// T_budget`; when neither is, the vehicle stops at the waypoint, in open water, instead of
    /// setting out on a way it expects to outlast its battery (issue #9's "end safely";
    /// docs/MODEL.md "Endurance").
    pub endurance_factor: f64,
    /// Look before the leap: before it flies a leg, the Synchron reads the leg's first plan
    /// (made at the waypoint, the plan the leg then flies) and, when its planned time would
    /// make the rest of the route overrun what is left of the budget, learns that time for
    /// the edge and routes again from the waypoint (SPEC 5-2's feedback from the ORPP to the
    /// TAR; issue #9's late arrivals; docs/MODEL.md "Looking before the leap").
    pub look_ahead: bool,
    /// A leg turned back from obstacles of which one covered its target waypoint closes that
    /// waypoint (every edge into it), unless it is the destination: the route round the edge
    /// then leaves the waypoint out instead of meeting the obstacle again on another edge into
    /// it (docs/MODEL.md "Holding off an obstacle").
    pub close_covered_target: bool,
    /// A leg that turns back may end at a neighbour of its target, not only at its start:
    /// the Synchron offers the ORPP the leg's start and the target's other neighbours as
    /// refuges, each with the fastest way home from there without the target, and the vehicle
    /// takes the one it reaches and leaves soonest from where it turns (docs/MODEL.md
    /// "Turning back to a neighbour"). Not for a leg into the destination.
    pub retreat_to_neighbours: bool,
    /// A threatened leg keeps a way home: before a leg is flown, when an obstacle the sonar
    /// reports is predicted within `contingency_margin_m` of it while it is flown, the
    /// Synchron asks whether the vehicle would still be home by the end of the budget were
    /// the leg found blocked — flown out and back for `contingency_turn_back` of its expected
    /// time, then the fastest way home without its edge. When it would not, the TAR plans
    /// again from the waypoint without the leg's edge, and the first route that fits the
    /// budget less the reserve and whose first leg keeps a way home (else the fastest way home
    /// without the edge, when it does) replaces the route; when none does, the route stays
    /// (issue #9's late arrivals:
    /// obstacles found across the way near the end; docs/MODEL.md "A way home for a
    /// threatened leg"). Off by default: over 3000 chapter-5 worlds it did not lower the late
    /// arrivals (16 → 18) and cost 1.9 % of the weight.
    pub contingency: bool,
    /// What a threatened leg found blocked costs in the contingency check, as a multiple of
    /// its expected time (2: flown all the way and back; 1: halfway and back).
    pub contingency_turn_back: f64,
    /// How near a sensed obstacle's predicted boundary must come to a leg's straight line
    /// for the contingency check to count the leg threatened, metres.
    pub contingency_margin_m: f64,
    /// Compute each flown leg's oracle (`oracle_time_s` of the leg records): the minimum time
    /// in the true world with perfect foresight, at the oracle's default 40 m grid (a few
    /// seconds of CPU per leg, so off by default).
    pub oracle: bool,
    /// Faults injected into the true world (`[[mission.faults]]` with `kind =
    /// "sensor-silent" | "current-surge" | "speed-drop"`; issue #9, docs/MODEL.md).
    pub faults: Vec<armsp_orpp::Fault>,
    /// Thesis (5-2)'s coupling of the TAR to the ORPP (`[mission.coupling]`, off by default;
    /// docs/MODEL.md "The (5-2) coupling").
    pub coupling: Coupling,
}

/// Thesis (5-2): the TAR's edge time is the ORPP's path cost plus its computation,
/// `t_ij = C_℘ + ℘_CPU`, and the computation is mission time.
///
/// When `enabled`, every leg plan the Synchron sees — the first plan made at a waypoint, the
/// plan made ahead for the next leg while one is flown — teaches its edge the time that leg
/// will cost the mission (planned path time, the edge's task, and the computation the vehicle
/// waits for), kept for every route planned after; and the computation the vehicle waits for
/// is charged to the mission clock: each TAR re-plan, and each leg plan made at a waypoint
/// (a plan made ahead runs beside the flight and costs no mission time). The first route is
/// planned before the mission starts.
///
/// Computation is *modelled* as evaluations × a time per evaluation, not measured, so that
/// the same configuration and seed give the same mission on any machine and thread count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Coupling {
    /// Couple the TAR to the ORPP as above.
    pub enabled: bool,
    /// Modelled time of one TAR evaluation (a route decoded and improved), seconds; the
    /// default is the criterion measure on the 2-core development machine (2.1–2.8 µs,
    /// docs/benchmarks.md), rounded up.
    pub tar_eval_s: f64,
    /// Modelled time of one ORPP evaluation (a candidate path's cost at the search
    /// fidelity), seconds; the default is the criterion measure (36 µs), rounded up.
    pub orpp_eval_s: f64,
}

impl Default for Coupling {
    fn default() -> Self {
        Coupling {
            enabled: false,
            tar_eval_s: 3e-6,
            orpp_eval_s: 4e-5,
        }
    }
}

impl Coupling {
    /// The modelled computation time of `evals` evaluations at `per_eval` seconds, when on.
    fn compute_s(&self, evals: usize, per_eval: f64) -> f64 {
        if self.enabled {
            evals as f64 * per_eval
        } else {
            0.0
        }
    }
}

impl Default for MissionConfig {
    fn default() -> Self {
        MissionConfig {
            tar: "pso".into(),
            orpp: "de".into(),
            concurrent: true,
            slow_legs: Vec::new(),
            blocked_edges: Vec::new(),
            reserve_fraction: 0.1,
            reserve_from_overrun: true,
            reserve_min_s: 300.0,
            endurance_factor: 1.25,
            look_ahead: true,
            close_covered_target: true,
            retreat_to_neighbours: true,
            contingency: false,
            contingency_turn_back: 2.0,
            contingency_margin_m: 100.0,
            oracle: false,
            faults: Vec::new(),
            coupling: Coupling::default(),
        }
    }
}

impl MissionConfig {
    /// Checks the names and factors.
    pub fn validate(&self) -> Result<(), ArmspError> {
        let tar = Algorithm::parse(&self.tar)
            .map_err(|e| ArmspError::Config(format!("mission.tar: {e}")))?;
        if tar == Algorithm::Exact {
            return Err(ArmspError::Config(
                "mission.tar = \"exact\" (allowed: aco, ga, bbo, pso, de)".into(),
            ));
        }
        OrppAlgorithm::parse(&self.orpp)
            .map_err(|e| ArmspError::Config(format!("mission.orpp: {e}")))?;
        if !(self.reserve_fraction.is_finite() && (0.0..0.9).contains(&self.reserve_fraction)) {
            return Err(ArmspError::Config(format!(
                "mission.reserve_fraction = {} (allowed: [0, 0.9))",
                self.reserve_fraction
            )));
        }
        if !(self.reserve_min_s.is_finite() && (0.0..=86_400.0).contains(&self.reserve_min_s)) {
            return Err(ArmspError::Config(format!(
                "mission.reserve_min_s = {} (allowed: [0, 86400] s)",
                self.reserve_min_s
            )));
        }
        if !(self.contingency_turn_back.is_finite()
            && (0.0..=10.0).contains(&self.contingency_turn_back))
        {
            return Err(ArmspError::Config(format!(
                "mission.contingency_turn_back = {} (allowed: [0, 10])",
                self.contingency_turn_back
            )));
        }
        if !(self.contingency_margin_m.is_finite()
            && (0.0..=10_000.0).contains(&self.contingency_margin_m))
        {
            return Err(ArmspError::Config(format!(
                "mission.contingency_margin_m = {} (allowed: [0, 10000] m)",
                self.contingency_margin_m
            )));
        }
        if !(self.endurance_factor.is_finite() && (1.0..=10.0).contains(&self.endurance_factor)) {
            return Err(ArmspError::Config(format!(
                "mission.endurance_factor = {} (allowed: [1, 10])",
                self.endurance_factor
            )));
        }
        for (name, v) in [
            ("tar_eval_s", self.coupling.tar_eval_s),
            ("orpp_eval_s", self.coupling.orpp_eval_s),
        ] {
            if !(v.is_finite() && (0.0..=10.0).contains(&v)) {
                return Err(ArmspError::Config(format!(
                    "mission.coupling.{name} = {v} (allowed: [0, 10] s)"
                )));
            }
        }
        for (i, f) in self.faults.iter().enumerate() {
            f.validate(&format!("mission.faults[{i}]"))
                .map_err(ArmspError::Config)?;
        }
        for s in &self.slow_legs {
            if !(s.factor.is_finite() && s.factor > 0.0) {
                return Err(ArmspError::Config(format!(
                    "mission.slow_legs: factor {} (allowed: > 0)",
                    s.factor
                )));
            }
        }
        Ok(())
    }
}

/// One route the TAR produced during the mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteRecord {
    /// Mission time of the plan, seconds.
    pub t_s: f64,
    /// Why it was planned, in words (the `Display` of [`cause`](Self::cause)).
    pub reason: String,
    /// Why it was planned.
    pub cause: RouteReason,
    /// Node ids from the waypoint where it was planned to the destination.
    pub route: Vec<i64>,
    /// Its planned time, seconds.
    pub planned_time_s: f64,
    /// Its weight.
    pub weight: f64,
    /// Budget left when planned, seconds.
    pub budget_s: f64,
    /// The budget the TAR planned within, seconds: what was left less the reserve, or the
    /// shortest route's time when that is more (then the route is a shortest one); NaN for a
    /// fastest route home (no TAR run).
    pub within_s: f64,
    /// TAR cost of the route, `C_TAR` (3-5); NaN for a fastest route home (no TAR run).
    pub cost: f64,
    /// The TAR's violation of the route, `Viol_TAR` (3-5): `max(1 − budget / T_R, 0)` against
    /// the budget it planned within; NaN for a fastest route home (no TAR run).
    pub violation: f64,
    /// CPU of the TAR run, seconds.
    pub cpu_s: f64,
}

/// One leg flown.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegRecord {
    /// From node id.
    pub from: i64,
    /// To node id.
    pub to: i64,
    /// Mission time at the start of the leg, seconds.
    pub t_start_s: f64,
    /// Path time (executed), seconds.
    pub path_time_s: f64,
    /// Task time spent on the edge and at the arrival waypoint, seconds.
    pub task_time_s: f64,
    /// Actual leg time `T_path + δ`, seconds.
    pub actual_time_s: f64,
    /// The TAR's expectation `T_ε = t_ij`, seconds.
    pub expected_time_s: f64,
    /// Whether the leg came from a plan made while the previous leg was flown.
    pub preplanned: bool,
    /// The route it was flown on: an index into [`MissionLog::routes`].
    pub route: usize,
    /// The executed leg (samples, plans, re-plans, violations).
    pub execution: ExecutedLeg,
    /// The leg's oracle time (with `mission.oracle`): the minimum from its start to its end,
    /// entered when it was, in the true world with perfect foresight; `None` otherwise.
    pub oracle_time_s: Option<f64>,
}

impl LegRecord {
    /// The cost (4-17) of the plan the leg set off with, seconds; `None` when it had none.
    pub fn first_plan_cost(&self) -> Option<f64> {
        self.execution.plans.first().map(|p| p.eval.cost)
    }
}

/// The broad cause of a mission's failure, for grouping failures over many missions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FailureCause {
    /// The destination was cut off by legs no path could make feasible, or no route to it
    /// remained.
    DestinationCutOff,
    /// The destination was reached after the budget ran out.
    Late,
    /// The vehicle entered obstacles' true spheres.
    Collision,
    /// A limit was broken on the executed path.
    LimitBroken,
    /// The vehicle stopped in open water: at a waypoint, no way to the destination being
    /// expected to end within its endurance, or in flight, where the endurance ran out.
    Stopped,
    /// The mission ended elsewhere than at the destination, or the Synchron broke down.
    NotReached,
}

impl std::fmt::Display for FailureCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FailureCause::DestinationCutOff => {
                "destination cut off by a leg no path could make feasible"
            }
            FailureCause::Late => "reached the destination late",
            FailureCause::Collision => "collisions with obstacles",
            FailureCause::LimitBroken => "a limit broken on the executed path",
            FailureCause::Stopped => "stopped in open water (endurance)",
            FailureCause::NotReached => "did not reach the destination",
        })
    }
}

/// Why a mission failed. `Display` writes the message; [`cause`](Self::cause) its class.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum MissionFailure {
    /// The Synchron made more steps than the network allows (a guard, not an outcome).
    Looped,
    /// A route used an edge the network does not have.
    MissingEdge {
        /// From node id.
        from: i64,
        /// To node id.
        to: i64,
    },
    /// A leg no path could make feasible left no way to the destination.
    DestinationCutOff {
        /// The blocked leg's node ids.
        edge: [i64; 2],
        /// Why no task route around it fitted, when one was looked for.
        no_route: Option<String>,
    },
    /// After a slower-than-expected leg no route to the destination remained.
    NoRouteLeft,
    /// The vehicle stopped at waypoint `at`, in open water, at mission time `t_s`: the
    /// fastest way to the destination from there (expected `home_s`, `None` when there is
    /// none) would end past the endurance `endurance_s` (`mission.endurance_factor`).
    Stopped {
        /// The waypoint's node id.
        at: i64,
        /// Mission time of the stop, seconds.
        t_s: f64,
        /// The fastest way home's expected time from there, seconds.
        home_s: Option<f64>,
        /// The endurance, seconds of mission time.
        endurance_s: f64,
    },
    /// The endurance ran out in flight on leg `leg` at mission time `t_s`, `to_target_m` from
    /// the leg's target: the vehicle stopped there, in open water.
    Exhausted {
        /// The leg's node ids.
        leg: [i64; 2],
        /// Mission time, seconds.
        t_s: f64,
        /// Distance left to the leg's target, metres.
        to_target_m: f64,
    },
    /// The executed legs did not end at the destination.
    NotReached,
    /// The destination was reached this long after the budget ran out, seconds.
    Late {
        /// Seconds past the budget.
        by_s: f64,
    },
    /// Segments that entered obstacles' true spheres.
    Collisions {
        /// How many.
        count: usize,
    },
    /// Constraints broken on the executed path (sum of the integrated violations).
    LimitsBroken {
        /// The sum.
        total: f64,
    },
}

impl MissionFailure {
    /// Its broad cause.
    pub fn cause(&self) -> FailureCause {
        match self {
            MissionFailure::DestinationCutOff { .. } | MissionFailure::NoRouteLeft => {
                FailureCause::DestinationCutOff
            }
            MissionFailure::Late { .. } => FailureCause::Late,
            MissionFailure::Collisions { .. } => FailureCause::Collision,
            MissionFailure::LimitsBroken { .. } => FailureCause::LimitBroken,
            MissionFailure::Stopped { .. } | MissionFailure::Exhausted { .. } => {
                FailureCause::Stopped
            }
            MissionFailure::Looped
            | MissionFailure::MissingEdge { .. }
            | MissionFailure::NotReached => FailureCause::NotReached,
        }
    }
}

impl std::fmt::Display for MissionFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MissionFailure::Looped => {
                write!(f, "the Synchron looped without reaching the destination")
            }
            MissionFailure::MissingEdge { from, to } => {
                write!(f, "route uses a missing edge {from} – {to}")
            }
            MissionFailure::DestinationCutOff {
                edge: [a, b],
                no_route: None,
            } => write!(
                f,
                "edge {a} – {b} is blocked and the destination cannot be reached otherwise"
            ),
            MissionFailure::DestinationCutOff {
                edge: [a, b],
                no_route: Some(e),
            } => write!(
                f,
                "edge {a} – {b} is blocked and no route around it fits: {e}"
            ),
            MissionFailure::NoRouteLeft => {
                write!(f, "the destination cannot be reached any more")
            }
            MissionFailure::Stopped {
                at,
                t_s,
                home_s: Some(home),
                endurance_s,
            } => write!(
                f,
                "stopped at waypoint {at} at {t_s:.0} s: the fastest way to the destination \
                 takes {home:.0} s, past the endurance of {endurance_s:.0} s"
            ),
            MissionFailure::Stopped {
                at,
                t_s,
                home_s: None,
                ..
            } => write!(
                f,
                "stopped at waypoint {at} at {t_s:.0} s: no way to the destination is left"
            ),
            MissionFailure::Exhausted {
                leg: [a, b],
                t_s,
                to_target_m,
            } => write!(
                f,
                "the endurance ran out at {t_s:.0} s on leg {a} – {b}, {to_target_m:.0} m from \
                 waypoint {b}: stopped there"
            ),
            MissionFailure::NotReached => write!(f, "did not reach the destination"),
            MissionFailure::Late { by_s } => write!(
                f,
                "reached the destination {by_s:.0} s after the budget ran out"
            ),
            MissionFailure::Collisions { count } => {
                write!(f, "{count} collisions with obstacles")
            }
            MissionFailure::LimitsBroken { total } => {
                write!(f, "constraints violated on the executed path ({total:.3})")
            }
        }
    }
}

/// The mission summary (SPEC §5 metrics). The default is an empty mission that did not
/// succeed.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct MissionSummary {
    /// Reached the destination within the budget, with no collision or violation.
    pub success: bool,
    /// Why not, when it failed (`kind` and its fields).
    pub failure: Option<MissionFailure>,
    /// The failure's message.
    pub failure_message: Option<String>,
    /// Budget `T_budget`, seconds.
    pub budget_s: f64,
    /// Residual time `T_budget − elapsed`, seconds.
    pub residual_time_s: f64,
    /// Executed route time (sum of actual leg times), seconds.
    pub route_time_s: f64,
    /// The first route's planned time, seconds.
    pub planned_route_time_s: f64,
    /// Weight collected.
    pub weight: f64,
    /// Tasks completed.
    pub tasks_completed: usize,
    /// Mission re-plans (TAR runs after the first).
    pub mission_replans: usize,
    /// Path re-plans adopted (ORPP).
    pub path_replans: usize,
    /// Collisions with true obstacles.
    pub collisions: usize,
    /// Legs flown.
    pub legs: usize,
    /// Cost of the first route, `C_TAR`.
    pub tar_cost: f64,
    /// `C_TAR` of the mission as flown: the mean over legs of the cost (3-5) of the route each
    /// leg was flown on (a leg on a fastest route home, which no TAR planned, takes the last
    /// TAR route's); the first route's when no leg was flown.
    pub tar_cost_flown: f64,
    /// `Viol_TAR` (3-5): the largest violation of any route the TAR planned.
    pub tar_violation: f64,
    /// `C_℘` (4-17): the mean over legs of the cost of the plan each leg set off with,
    /// seconds (its path time plus the penalties of its violations and risk); NaN when no
    /// leg was flown.
    pub path_cost_s: f64,
    /// Mean path cost over legs relative to their expected times, `f(C_path)`.
    pub path_cost_ratio: f64,
    /// `Cost_total` (5-3): the mean over legs of `C_TAR(route of the leg) · actual / expected
    /// time`, plus `Σ CPU_path + Σ CPU_TAR(re-plans)`; with one route it is
    /// `C_TAR · f(C_path) + …`. It includes measured CPU times, so it varies slightly from run
    /// to run.
    pub cost_total: f64,
    /// Total violations of the executed legs (sum of their integrated violations).
    pub violation: f64,
    /// CPU of the TAR, seconds.
    pub cpu_tar_s: f64,
    /// CPU of the ORPP, seconds: the legs' plans and re-plans and the plans made ahead for
    /// the next leg while one is flown (used or not).
    pub cpu_orpp_s: f64,
    /// Mission time spent computing (with `mission.coupling`): the modelled computation of
    /// the TAR re-plans and of the leg plans made at a waypoint, seconds.
    pub compute_time_s: f64,
    /// Wall time of the whole simulation, seconds.
    pub wall_s: f64,
}

/// Everything that happened in a mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionLog {
    /// Summary.
    pub summary: MissionSummary,
    /// TAR algorithm.
    pub tar: String,
    /// ORPP algorithm.
    pub orpp: String,
    /// Seed.
    pub seed: u64,
    /// Every route planned.
    pub routes: Vec<RouteRecord>,
    /// Every leg flown.
    pub legs: Vec<LegRecord>,
    /// The faults injected, what each did and during which leg it began.
    pub faults: Vec<FaultRecord>,
}

/// An injected fault as the mission met it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRecord {
    /// The fault as configured.
    pub fault: armsp_orpp::Fault,
    /// What it does to the vehicle and its planning.
    pub description: String,
    /// Index of the leg in flight when it began (`None`: the mission ended before it).
    pub leg: Option<usize>,
}

/// Makes a fresh solver for each of the TAR's route plans (a user's own, say): a continuous
/// one on priority vectors or a constructive one on routes built by ants
/// ([`armsp_tar::TarSolver`]).
pub type TarSolverFactory<'f> = dyn Fn() -> armsp_tar::TarSolver + Sync + 'f;

/// Solvers of one's own a mission plans with, in place of the built-in algorithms that
/// `mission.tar` and `mission.orpp` name (`None` keeps the named one). The mission's log and
/// records carry each solver's own name.
#[derive(Clone, Copy, Default)]
pub struct Solvers<'a> {
    /// The TAR's solver, one per route plan: on priority vectors through the decoder or on
    /// routes built by ants ([`armsp_tar::Planner::plan_own`]).
    pub tar: Option<&'a TarSolverFactory<'a>>,
    /// The ORPP's solvers: one per path plan and re-plan, with the population asked for
    /// ([`armsp_orpp::SolverFactory`]).
    pub orpp: Option<&'a armsp_orpp::SolverFactory<'a>>,
}

/// The inputs of a mission.
pub struct MissionSetup<'a> {
    /// The world.
    pub env: &'a Environment,
    /// Coast dilated by the ORPP's clearance.
    pub mask: &'a CellMask,
    /// TAR settings.
    pub tar: &'a TarConfig,
    /// ORPP settings.
    pub orpp: &'a OrppConfig,
    /// Mission settings.
    pub mission: &'a MissionConfig,
    /// Solvers of one's own in place of the named algorithms (default: none).
    pub solvers: Solvers<'a>,
}

fn ids(net: &Network, route: &[usize]) -> Vec<i64> {
    route.iter().map(|&v| net.node(v).id).collect()
}

/// Runs one mission: the Synchron (thesis §5.3) flies the TAR's route leg by leg and re-plans
/// the route when a leg took longer than expected or an edge turned out blocked.
pub fn run_mission(setup: &MissionSetup<'_>, seed: u64) -> Result<MissionLog, ArmspError> {
    let started = Instant::now();
    setup.mission.validate()?;
    let mut synchron = Synchron::new(setup, seed)?;
    synchron.run()?;
    Ok(synchron.finish(started))
}

/// Why the Synchron planned a route.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RouteReason {
    /// The mission's first route.
    Initial,
    /// A leg took longer than the TAR expected (thesis Figure 5.3): the budget shrinks.
    SlowLeg {
        /// The leg's node ids.
        from: i64,
        /// The leg's node ids.
        to: i64,
        /// Its actual time, seconds.
        actual_s: f64,
        /// The TAR's expectation, seconds.
        expected_s: f64,
    },
    /// The leg's first plan, read before the leg was flown, takes so long that the rest of the
    /// route would overrun the budget: its time learned for the edge, the route planned again
    /// from the leg's start (look-ahead).
    ForeseenSlowLeg {
        /// The leg's node ids.
        from: i64,
        /// The leg's node ids.
        to: i64,
        /// The first plan's path time, seconds.
        planned_s: f64,
        /// The path time the route had assumed for the edge, seconds.
        assumed_s: f64,
    },
    /// The ORPP found no feasible path for an edge: routed around it with tasks.
    BlockedEdge {
        /// The edge's node ids.
        from: i64,
        /// The edge's node ids.
        to: i64,
        /// Why the ORPP found no path.
        detail: String,
    },
    /// An edge blocked while already heading home: the fastest way round.
    BlockedHeadingHome {
        /// The edge's node ids.
        from: i64,
        /// The edge's node ids.
        to: i64,
    },
    /// An edge blocked and no task route fits around it: the fastest way to the destination.
    BlockedNoTaskRoute {
        /// The edge's node ids.
        from: i64,
        /// The edge's node ids.
        to: i64,
    },
    /// No task route fits the remaining budget: the fastest route to the destination.
    OverBudget,
    /// Were the next leg, threatened by an obstacle, found blocked, the vehicle would no
    /// longer be home by the end of the budget (`mission.contingency`): a route that keeps a
    /// way home.
    Contingency {
        /// The leg's node ids.
        from: i64,
        /// The leg's node ids.
        to: i64,
        /// By how much the vehicle would then be late, seconds.
        late_s: f64,
    },
    /// The route in force was expected to end past the endurance: a task route within what
    /// is left of the budget, or (none fitting) the fastest route to the destination.
    Endurance {
        /// The route in force's expected end, mission seconds.
        expected_end_s: f64,
        /// The endurance, mission seconds.
        endurance_s: f64,
    },
}

impl std::fmt::Display for RouteReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RouteReason::Initial => write!(f, "initial"),
            RouteReason::SlowLeg {
                from,
                to,
                actual_s,
                expected_s,
            } => write!(
                f,
                "leg {from} – {to} took {actual_s:.0} s, expected {expected_s:.0} s"
            ),
            RouteReason::ForeseenSlowLeg {
                from,
                to,
                planned_s,
                assumed_s,
            } => write!(
                f,
                "leg {from} – {to} planned at {planned_s:.0} s, the route assumed {assumed_s:.0} s"
            ),
            RouteReason::BlockedEdge { from, to, detail } => {
                write!(f, "blocked edge {from} – {to} ({detail})")
            }
            RouteReason::BlockedHeadingHome { from, to } => write!(
                f,
                "blocked edge {from} – {to} while over budget: fastest way round"
            ),
            RouteReason::BlockedNoTaskRoute { from, to } => write!(
                f,
                "blocked edge {from} – {to} and no task route fits: fastest way to the destination"
            ),
            RouteReason::OverBudget => write!(f, "over budget: fastest route to the destination"),
            RouteReason::Contingency { from, to, late_s } => write!(
                f,
                "were edge {from} – {to} found blocked, the way home would be {late_s:.0} s late"
            ),
            RouteReason::Endurance {
                expected_end_s,
                endurance_s,
            } => write!(
                f,
                "the route would end at {expected_end_s:.0} s, past the endurance of \
                 {endurance_s:.0} s"
            ),
        }
    }
}

/// What the Synchron does after a step.
enum Flow {
    /// Fly the next leg of the route.
    Continue,
    /// The mission is over (reached, or failed: see `Synchron::failure`).
    Stop,
}

/// The Synchron: the mission's route state, and the steps that change it — fly a leg,
/// re-plan the route with a reason, head home.
struct Synchron<'a> {
    setup: &'a MissionSetup<'a>,
    /// The network with the edge times `t_ij` at the vehicle's present speed (the nominal one
    /// until a speed drop).
    net0: Arc<Network>,
    /// The speed factor `net0`'s times are for.
    speed_factor: f64,
    world: World<'a>,
    tar_alg: Algorithm,
    orpp_alg: OrppAlgorithm,
    seed: u64,
    /// Edges the ORPP is told it cannot fly.
    blocked: Vec<usize>,
    /// The route being flown (node indices) and the position of the vehicle on it.
    route: Vec<usize>,
    pos_in_route: usize,
    /// Mission time, seconds.
    elapsed: f64,
    /// Edges flown, and edges found blocked.
    traversed: Vec<usize>,
    removed: Vec<usize>,
    visited: Vec<usize>,
    /// Heading for the destination by the fastest route: no task route fits any more.
    heading_home: bool,
    /// The next leg's plan made while the current one was flown: `(from, to, x, path time)`.
    preplan: Option<(usize, usize, Vec<f64>, f64)>,
    /// Edge times learned from first plans (`(edge, t_ij)`, the path time plus the edge's
    /// task), used by every route planned after (look-ahead); cleared when the speed changes.
    learned: Vec<(usize, f64)>,
    /// Look-ahead re-routes at the waypoint the vehicle stands at: `(legs flown, count)`.
    look_aheads: (usize, usize),
    /// The legs flown when the last contingency check re-planned (one per waypoint).
    contingency_at: Option<usize>,
    routes: Vec<RouteRecord>,
    legs: Vec<LegRecord>,
    weight: f64,
    tasks: usize,
    mission_replans: usize,
    tar_cost: f64,
    planned_route_time: f64,
    cpu_tar: f64,
    cpu_tar_replans: f64,
    /// CPU of the plans that are not in a flown leg's record: plans made ahead for the next
    /// leg, and look-ahead plans of legs the route then left.
    cpu_preplans: f64,
    /// Mission time spent computing (`mission.coupling`).
    compute_time: f64,
    failure: Option<MissionFailure>,
}

impl<'a> Synchron<'a> {
    /// The Synchron with the mission's first route planned.
    fn new(setup: &'a MissionSetup<'a>, seed: u64) -> Result<Self, ArmspError> {
        let env = setup.env;
        let net0 = &env.network;
        let tar_alg =
            Algorithm::parse(&setup.mission.tar).map_err(|e| ArmspError::Config(e.to_string()))?;
        let orpp_alg = OrppAlgorithm::parse(&setup.mission.orpp)
            .map_err(|e| ArmspError::Config(e.to_string()))?;
        let blocked: Vec<usize> = setup
            .mission
            .blocked_edges
            .iter()
            .filter_map(|[a, b]| Some((net0.index_of(*a)?, net0.index_of(*b)?)))
            .filter_map(|(a, b)| net0.edge_between(a, b))
            .collect();
        let mut s = Synchron {
            setup,
            net0: Arc::new(net0.clone()),
            speed_factor: 1.0,
            world: World {
                map: &env.map,
                mask: setup.mask,
                current: &env.current,
                obstacles: &env.obstacles,
                faults: armsp_orpp::Faults(&setup.mission.faults),
            },
            tar_alg,
            orpp_alg,
            seed,
            blocked,
            route: Vec::new(),
            pos_in_route: 0,
            elapsed: 0.0,
            traversed: Vec::new(),
            removed: Vec::new(),
            visited: vec![net0.start],
            heading_home: false,
            preplan: None,
            learned: Vec::new(),
            look_aheads: (0, 0),
            contingency_at: None,
            routes: Vec::new(),
            legs: Vec::new(),
            weight: net0.node_weight(net0.start),
            tasks: usize::from(net0.node(net0.start).task.is_some()),
            mission_replans: 0,
            tar_cost: 0.0,
            planned_route_time: 0.0,
            cpu_tar: 0.0,
            cpu_tar_replans: 0.0,
            cpu_preplans: 0.0,
            compute_time: 0.0,
            failure: None,
        };
        let (first, within) = s
            .plan_route(net0, 0)
            .map_err(|e| ArmspError::Mission(format!("no route at all: {e}")))?;
        s.routes.push(task_record(
            net0,
            0.0,
            RouteReason::Initial,
            (&first, within),
            net0.budget_s,
        ));
        s.tar_cost = first.cost;
        s.planned_route_time = first.metrics.time_s;
        s.cpu_tar = first.cpu_s;
        s.route = first.route;
        Ok(s)
    }

    /// The TAR's route on `net` (run `k` of the mission), within the budget less the reserve;
    /// when even the shortest route does not fit that, it may use the reserve. Returns the
    /// route and the budget it was planned within.
    fn plan_route(&self, net: &Network, k: u64) -> Result<(armsp_tar::TarResult, f64), ArmspError> {
        let reserve = self.reserve_of(net.budget_s);
        let shortest = net.shortest_route_time();
        let b = (net.budget_s * (1.0 - reserve)).max(shortest.min(net.budget_s));
        let planning = net.with_start_budget_removed(net.start, b, &[]);
        let planner = Planner::new(&planning, self.setup.tar.clone())
            .map_err(|e| ArmspError::Mission(e.to_string()))?;
        let seed = derive_seed(self.seed, "tar", k);
        match self.setup.solvers.tar {
            Some(make) => planner.plan_own(make(), seed),
            None => planner.plan(self.tar_alg, seed),
        }
        .map(|r| (r, b))
        .map_err(|e| ArmspError::Mission(e.to_string()))
    }

    /// A task route from waypoint `from` within what is left of the budget, over the edges
    /// neither flown nor found blocked (its CPU booked as a re-plan's), with the budget it
    /// was planned within.
    fn task_route_from(&mut self, from: usize) -> Result<(armsp_tar::TarResult, f64), ArmspError> {
        let net = self.routing_net();
        let remaining = net.budget_s - self.elapsed;
        let sub = reroute_network(
            &net,
            from,
            remaining.max(1e-3),
            &[self.traversed.clone(), self.removed.clone()].concat(),
            &self.visited,
        );
        let (r, within) = self.plan_route(&sub, self.mission_replans as u64)?;
        self.cpu_tar += r.cpu_s;
        self.cpu_tar_replans += r.cpu_s;
        let c = &self.setup.mission.coupling;
        self.wait(c.compute_s(r.evals, c.tar_eval_s));
        Ok((r, within))
    }

    /// The vehicle waits `s` seconds of computation at its waypoint (`mission.coupling`).
    fn wait(&mut self, s: f64) {
        self.elapsed += s;
        self.compute_time += s;
    }

    /// Learns `t` seconds as edge `k`'s time for every route planned after.
    fn learn(&mut self, k: usize, t: f64) {
        self.learned.retain(|&(e, _)| e != k);
        self.learned.push((k, t));
    }

    /// The network routes are planned on: the edge times `t_ij` with the learned ones in place.
    fn routing_net(&self) -> Network {
        self.net0.with_edge_times(&self.learned)
    }

    /// The fastest way home from `from` on the routing network (see [`route_home`]).
    fn home_from(&self, from: usize) -> Option<Vec<usize>> {
        route_home(
            &self.routing_net(),
            from,
            &self.traversed,
            &self.removed,
            &self.visited,
        )
    }

    /// Whether leg `from → to` over edge `k` has a way round: `to` is not the destination
    /// (a way round leads into it again, past whatever sits on it) and the destination can be
    /// reached from `from` without `k` (nor the edges found blocked). Only then may the leg turn
    /// back at once from obstacles expected to stay across it (`LegRequest::way_round`).
    fn way_round(&self, from: usize, to: usize, k: usize) -> bool {
        let net0 = &*self.net0;
        if to == net0.destination {
            return false;
        }
        // Reachability is all that is asked (the way home of `home_from` may use traversed
        // edges too).
        self.home_time_without(net0, from, k).is_finite()
    }

    /// The fastest time home from `from` on `net` over the edges neither `k` nor found
    /// blocked (traversed ones allowed), `INFINITY` when there is none.
    fn home_time_without(&self, net: &Network, from: usize, k: usize) -> f64 {
        net.fastest_time_between(from, net.destination, |e| {
            e != k && !self.removed.contains(&e)
        })
    }

    /// The fraction of the budget the TAR keeps in reserve: `mission.reserve_fraction`, or,
    /// with `mission.reserve_from_overrun`, `1 − 1/ρ` when larger, `ρ` the 90th percentile
    /// (nearest rank) of the flown legs' actual / expected times.
    fn reserve(&self) -> f64 {
        let fixed = self.setup.mission.reserve_fraction;
        if !self.setup.mission.reserve_from_overrun || self.legs.is_empty() {
            return fixed;
        }
        let mut ratios: Vec<f64> = self
            .legs
            .iter()
            .map(|l| l.actual_time_s / l.expected_time_s.max(1e-9))
            .collect();
        ratios.sort_by(f64::total_cmp);
        let rank = ((0.9 * ratios.len() as f64).ceil() as usize).clamp(1, ratios.len());
        let rho = ratios[rank - 1];
        fixed.max(1.0 - 1.0 / rho.max(1.0)).min(0.9)
    }

    /// The reserve's fraction of `left` seconds of budget: [`reserve`](Self::reserve), or
    /// `mission.reserve_min_s` of `left` when that is more (at most 0.9).
    fn reserve_of(&self, left: f64) -> f64 {
        let floor = self.setup.mission.reserve_min_s / left.max(1e-9);
        self.reserve().max(floor).min(0.9)
    }

    /// After a speed drop the vehicle knows its speed: the expectations `t_ij` of the legs to
    /// come are for it (a fault of `mission.faults`).
    fn sync_speed(&mut self) {
        let f = self.world.faults.speed_factor(self.elapsed);
        if f != self.speed_factor {
            self.speed_factor = f;
            let nominal = &self.setup.env.network;
            self.net0 = Arc::new(nominal.with_speed(nominal.speed_mps * f));
            self.learned.clear();
        }
    }

    /// Adopts a new route from the vehicle's waypoint.
    fn adopt(&mut self, record: RouteRecord, route: Vec<usize>) {
        self.routes.push(record);
        self.route = route;
        self.pos_in_route = 0;
    }

    /// Flies legs until the mission is over.
    fn run(&mut self) -> Result<(), ArmspError> {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        let dest = net0.destination;
        let mut guard = 0;
        while self.route[self.pos_in_route] != dest
            || (net0.is_closed_tour() && self.pos_in_route == 0 && self.route.len() > 1)
        {
            guard += 1;
            if guard > (4 + LOOK_AHEADS_MAX) * net0.node_count() + 8 {
                self.failure = Some(MissionFailure::Looped);
                return Ok(());
            }
            let (i, j) = (
                self.route[self.pos_in_route],
                self.route[self.pos_in_route + 1],
            );
            self.sync_speed();
            let Some(k) = net0.edge_between(i, j) else {
                self.failure = Some(MissionFailure::MissingEdge {
                    from: net0.node(i).id,
                    to: net0.node(j).id,
                });
                return Ok(());
            };
            match self.check_endurance(i) {
                Some(Flow::Stop) => return Ok(()),
                Some(Flow::Continue) => continue,
                None => {}
            }
            if let Some(Flow::Continue) = self.check_contingency(i) {
                continue;
            }
            if let Flow::Stop = self.fly_leg(i, j, k)? {
                return Ok(());
            }
        }
        Ok(())
    }

    /// The endurance check at waypoint `i`, before the next leg: when the rest of the route
    /// in force is expected to end past `mission.endurance_factor · T_budget`, a task route is
    /// planned from here within what is left of the budget; when none fits (or the vehicle is
    /// heading home already) the fastest way home is taken if it is expected to end within
    /// the endurance, else the vehicle stops here ([`MissionFailure::Stopped`]). `None`: fly
    /// on.
    fn check_endurance(&mut self, i: usize) -> Option<Flow> {
        let net0 = Arc::clone(&self.net0);
        let endurance = self.endurance_s();
        // Expected times on the routing network (`t_ij` learned where learned), the waypoints
        // visited already without their durations.
        let net = self.routing_net();
        let todo = net.clone().with_node_tasks_done(&self.visited);
        let rest = route_expected_s(&todo, &self.route[self.pos_in_route..]);
        if self.elapsed + rest <= endurance {
            return None;
        }
        let why = RouteReason::Endurance {
            expected_end_s: self.elapsed + rest,
            endurance_s: endurance,
        };
        if !self.heading_home {
            // A task route within what is left of the budget ends within the endurance.
            self.mission_replans += 1;
            let remaining = net0.budget_s - self.elapsed;
            match self.task_route_from(i) {
                Ok((r, within)) => {
                    let rec = task_record(&net0, self.elapsed, why, (&r, within), remaining);
                    self.adopt(rec, r.route);
                    return Some(Flow::Continue);
                }
                Err(_) => self.heading_home = true,
            }
        }
        let home = self.home_from(i);
        let home_s = home.as_ref().map(|r| route_expected_s(&todo, r));
        match (home, home_s) {
            (Some(r), Some(t))
                if self.elapsed + t <= endurance && r[..] != self.route[self.pos_in_route..] =>
            {
                self.mission_replans += 1;
                let rec = home_record(&net, self.elapsed, why, &r, net0.budget_s - self.elapsed);
                self.adopt(rec, r);
                Some(Flow::Continue)
            }
            _ => {
                self.failure = Some(MissionFailure::Stopped {
                    at: net0.node(i).id,
                    t_s: self.elapsed,
                    home_s,
                    endurance_s: endurance,
                });
                Some(Flow::Stop)
            }
        }
    }

    /// How late the vehicle would be home were `route`'s first leg found blocked, when an
    /// obstacle the sonar reports from here is predicted within `mission.contingency_margin_m`
    /// of the leg while it is flown ([`armsp_orpp::leg_threats`]): the leg flown out and back
    /// for `mission.contingency_turn_back` of its expected time, then the fastest way home over
    /// the edges neither it nor found blocked (negative: the margin). `None` when the leg is
    /// not threatened, or has no way home without its edge (a bridge: no route keeps one).
    /// Times are `net`'s expectations: the routing network with the tasks done left out.
    fn commit_late(&self, net: &Network, route: &[usize]) -> Option<f64> {
        let [i, j, ..] = route[..] else { return None };
        let k = net.edge_between(i, j)?;
        let leg = expected_leg_s(net, k, j);
        let from = net.node(i).position;
        let threats = armsp_orpp::leg_threats(
            &self.world.sense_obstacles(&from, self.elapsed),
            from,
            net.node(j).position,
            self.elapsed,
            leg,
            self.setup.mission.contingency_margin_m,
        );
        if threats.is_empty() {
            return None;
        }
        let home = self.home_time_without(net, i, k);
        let left = net.budget_s - self.elapsed;
        home.is_finite()
            .then_some(self.setup.mission.contingency_turn_back * leg + home - left)
    }

    /// The contingency check at waypoint `i` (`mission.contingency`): when the route's first
    /// leg is threatened and, found blocked, would leave the vehicle late home
    /// ([`commit_late`](Self::commit_late)), a task route is planned from `i` without that
    /// leg's edge (and without the next one's when it is threatened too, at most
    /// [`CONTINGENCY_TRIES`] edges), then the fastest way home without them is tried; the
    /// first that is expected to end within the budget less the reserve and whose first leg
    /// keeps a way home replaces the route, and when none does the route stays. The edges are
    /// left out of that re-plan only. `Some(Continue)` when the route was replaced, `None`
    /// when the leg is to be flown (checked once per waypoint).
    fn check_contingency(&mut self, i: usize) -> Option<Flow> {
        if !self.setup.mission.contingency
            || self.heading_home
            || self.contingency_at == Some(self.legs.len())
        {
            return None;
        }
        let net = self.routing_net();
        let todo = net.clone().with_node_tasks_done(&self.visited);
        let late = self.commit_late(&todo, &self.route[self.pos_in_route..])?;
        if late <= 0.0 {
            return None;
        }
        self.contingency_at = Some(self.legs.len());
        let net0 = Arc::clone(&self.net0);
        let j = self.route[self.pos_in_route + 1];
        let why = RouteReason::Contingency {
            from: net0.node(i).id,
            to: net0.node(j).id,
            late_s: late,
        };
        let remaining = net0.budget_s - self.elapsed;
        // A way without the leg must keep the reserve: it is taken for a block that may not
        // come, at the price of a way that is surely longer.
        let fits = remaining * (1.0 - self.reserve_of(remaining));
        let kept = self.removed.len();
        let mut avoid = net0.edge_between(i, j);
        let mut found = None;
        for _ in 0..CONTINGENCY_TRIES {
            let Some(k) = avoid else { break };
            self.removed.push(k);
            self.mission_replans += 1;
            let Ok((r, within)) = self.task_route_from(i) else {
                break;
            };
            if r.metrics.time_s > fits {
                break;
            }
            match self.commit_late(&todo, &r.route) {
                Some(l) if l > 0.0 => avoid = net0.edge_between(r.route[0], r.route[1]),
                _ => {
                    let rec =
                        task_record(&net0, self.elapsed, why.clone(), (&r, within), remaining);
                    found = Some((rec, r.route, false));
                    break;
                }
            }
        }
        if found.is_none() {
            found = self
                .home_from(i)
                .filter(|home| {
                    route_expected_s(&todo, home) <= fits
                        && !self.commit_late(&todo, home).is_some_and(|l| l > 0.0)
                })
                .map(|home| {
                    let rec = home_record(&net, self.elapsed, why, &home, remaining);
                    (rec, home, true)
                });
        }
        self.removed.truncate(kept);
        let (rec, route, home) = found?;
        if home {
            self.mission_replans += 1;
            self.heading_home = true;
        }
        self.adopt(rec, route);
        Some(Flow::Continue)
    }

    /// Flies leg `i → j` (edge `k`) while planning the next one for the expected arrival time,
    /// then re-plans the route if the edge was blocked or the leg slower than expected.
    fn fly_leg(&mut self, i: usize, j: usize, k: usize) -> Result<Flow, ArmspError> {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        let setup = self.setup;
        let leg_index = self.legs.len();
        let leg_seed = derive_seed(self.seed, "leg", leg_index as u64);
        let (a, b) = (net0.node(i).position, net0.node(j).position);
        let expected = expected_leg_s(net0, k, j);
        let preplan = self.preplan.take().filter(|p| (p.0, p.1) == (i, j));
        let builtin = armsp_orpp::planner::factory(self.orpp_alg, setup.orpp);
        let make: &armsp_orpp::SolverFactory<'_> = setup.solvers.orpp.unwrap_or(&builtin);
        let leg_error = |e: armsp_orpp::OrppError| {
            ArmspError::Mission(format!(
                "leg {} – {}: {e}",
                net0.node(i).id,
                net0.node(j).id
            ))
        };
        let (refuges, refuge_nodes) = self.refuges(i, j, k);
        let mut request = armsp_orpp::LegRequest {
            start: a,
            target: b,
            t_start: self.elapsed,
            seed: leg_seed,
            initial: preplan.as_ref().map(|p| p.2.clone()),
            deadline_s: Some(self.endurance_s()),
            way_round: self.way_round(i, j, k),
            refuges,
        };
        let coupling = &setup.mission.coupling;
        // Look before the leap: the leg's planned path time (its first plan, made here, or the
        // plan made ahead) against what the route assumed. Under the (5-2) coupling the plan
        // is made here too, its computation waited for, and its time taught to the edge.
        let mut first = None;
        if (setup.mission.look_ahead || coupling.enabled) && !self.blocked.contains(&k) {
            // `waited`: the computation of a plan made here (none for one made ahead).
            let (planned, waited) = match &preplan {
                Some(p) => (Some(p.3), 0.0),
                None => {
                    let p = armsp_orpp::plan_at(&self.world, setup.orpp, &request, make)
                        .map_err(leg_error)?;
                    let waited = coupling.compute_s(p.evals, coupling.orpp_eval_s);
                    self.wait(waited);
                    request.t_start = self.elapsed;
                    let t = p.eval.feasible.then_some(p.eval.time_s);
                    first = Some(p);
                    (t, waited)
                }
            };
            if let Some(t) = planned
                && setup.mission.look_ahead
                && let Some(flow) = self.look_ahead(i, j, k, t + waited)
            {
                self.cpu_preplans += first.map_or(0.0, |p| p.cpu_s);
                return Ok(flow);
            }
            if let Some(t) = planned
                && coupling.enabled
            {
                self.learn(k, t + waited + net0.edge_task_time(k));
            }
        }
        let preplanned = preplan.is_some();
        let next = self.route.get(self.pos_in_route + 2).map(|&n| (j, n));
        let (world, blocked) = (&self.world, &self.blocked);
        let exec_now = || -> Result<ExecutedLeg, ArmspError> {
            if blocked.contains(&k) {
                return Ok(blocked_leg());
            }
            match first {
                Some(p) => armsp_orpp::execute_leg_from(world, setup.orpp, request, p, make),
                None => armsp_orpp::execute_leg(world, setup.orpp, request, make),
            }
            .map_err(leg_error)
        };
        // The next leg, planned for the expected arrival time while this one is flown.
        let t_next = self.elapsed + expected;
        let seed = self.seed;
        // `(from, to, the plan and its path time if feasible, its CPU)`.
        type Ahead = (usize, usize, Option<(Vec<f64>, f64)>, f64);
        let plan_next = || -> Option<Ahead> {
            let (ni, nj) = next?;
            let nk = net0.edge_between(ni, nj)?;
            if !setup.mission.concurrent || blocked.contains(&nk) {
                return None;
            }
            let (na, nb) = (net0.node(ni).position, net0.node(nj).position);
            let s = derive_seed(seed, "preplan", (leg_index + 1) as u64);
            let request = armsp_orpp::LegRequest {
                start: na,
                target: nb,
                t_start: t_next,
                seed: s,
                initial: None,
                deadline_s: None,
                way_round: false,
                refuges: Vec::new(),
            };
            armsp_orpp::plan_at(world, setup.orpp, &request, make)
                .ok()
                .map(|p| {
                    let t = p.eval.time_s;
                    (ni, nj, p.eval.feasible.then_some((p.x, t)), p.cpu_s)
                })
        };
        let (exec, pre) = rayon::join(exec_now, plan_next);
        self.cpu_preplans += pre.as_ref().map_or(0.0, |p| p.3);
        let pre = pre.and_then(|(ni, nj, x, _)| x.map(|(x, t)| (ni, nj, x, t)));
        // (5-2): the plan made ahead teaches the next edge its time (made beside the flight,
        // its computation costs no mission time).
        if coupling.enabled
            && let Some((ni, nj, _, t)) = &pre
            && let Some(nk) = net0.edge_between(*ni, *nj)
        {
            self.learn(nk, t + net0.edge_task_time(nk));
        }
        let exec = exec?;
        if exec.exhausted {
            // The battery ran out in flight: the vehicle stopped where it was.
            let (t_s, to_target_m) = (self.elapsed + exec.time_s, (b - exec_end(&exec, a)).norm());
            self.book_leg_flown_part(i, j, exec, expected, preplanned);
            self.failure = Some(MissionFailure::Exhausted {
                leg: [net0.node(i).id, net0.node(j).id],
                t_s,
                to_target_m,
            });
            return Ok(Flow::Stop);
        }
        // A waypoint made unreachable mid-leg (`Fault::TargetBlocked`), or one a leg turned back
        // from with an obstacle on it (`mission.close_covered_target`), stays closed: every
        // other edge into it goes with the one this leg flew.
        let closed = exec.appeared.iter().any(|a| {
            a.id.checked_sub(armsp_orpp::execute::APPEARED_ID0)
                .and_then(|f| setup.mission.faults.get(f))
                .is_some_and(|f| matches!(f, armsp_orpp::Fault::TargetBlocked { .. }))
        });
        let covered = setup.mission.close_covered_target
            && j != net0.destination
            && exec.returned.as_ref().is_some_and(|r| r.target_covered);
        if closed || covered {
            for &(_, e) in net0.neighbours(j) {
                if e != k && !self.removed.contains(&e) {
                    self.removed.push(e);
                }
            }
        }
        if !exec.feasible {
            return Ok(self.route_around_blocked(i, (i, j), k, &exec));
        }
        if let Some(r) = &exec.returned {
            // The vehicle turned back to `i`, or to the refuge it took: its time is spent, the
            // edge is blocked.
            let at = r
                .refuge
                .and_then(|n| refuge_nodes.get(n).copied())
                .unwrap_or(i);
            let why = ExecutedLeg {
                reason: exec.reason.clone(),
                ..ExecutedLeg::not_flown("")
            };
            if at == i {
                self.book_return(i, exec, expected, preplanned);
            } else {
                self.book_refuge(i, at, exec, expected, preplanned);
                if at == net0.destination && !net0.is_closed_tour() {
                    return Ok(Flow::Stop);
                }
            }
            return Ok(self.route_around_blocked(at, (i, j), k, &why));
        }
        let actual = self.record_leg(i, j, k, exec, expected, preplanned);
        // A speed drop during the leg: the re-plan below already knows the new speed.
        self.sync_speed();
        self.pos_in_route += 1;
        self.preplan = pre;
        if j == net0.destination && (!net0.is_closed_tour() || self.pos_in_route > 0) {
            return Ok(Flow::Stop);
        }
        if self.heading_home || actual <= expected * (1.0 + 1e-9) {
            return Ok(Flow::Continue);
        }
        Ok(self.replan_slow_leg(i, j, actual, expected))
    }

    /// The look-ahead at waypoint `i` before leg `i → j` (edge `k`) whose first plan takes
    /// `path_s`: when that is longer than the route assumed for the edge and the rest of the
    /// route (its expectations stretched by the reserve, `1 / (1 − reserve)`) would then
    /// overrun the budget left, the edge's time is learned and the route planned again from
    /// `i` (heading home: the fastest way home on the learned times). Returns the flow when the
    /// route no longer starts with `k`, `None` when the leg is to be flown (it still fits, or
    /// the new route starts with it, or [`LOOK_AHEADS_MAX`] re-routes were made at `i`).
    fn look_ahead(&mut self, i: usize, j: usize, k: usize, path_s: f64) -> Option<Flow> {
        let edge = self.net0.edge(k);
        let edge_task = self.net0.edge_task_time(k);
        let learned = path_s + edge_task;
        let assumed = self
            .learned
            .iter()
            .find(|l| l.0 == k)
            .map_or(edge.time_s, |l| l.1);
        if learned <= assumed * (1.0 + 1e-9) {
            return None;
        }
        if self.look_aheads.0 != self.legs.len() {
            self.look_aheads = (self.legs.len(), 0);
        }
        if self.look_aheads.1 >= LOOK_AHEADS_MAX {
            return None;
        }
        let net = self.routing_net();
        let remaining = net.budget_s - self.elapsed;
        if !self.heading_home {
            // The route's expectations after the leg: its edges and the node tasks not done
            // yet, but `j`'s, which the leg ends with; a route that cannot be timed does not
            // fit.
            let todo = net.clone().with_node_tasks_done(&self.visited);
            let task_j = todo.node_time(j);
            let rest = armsp_tar::route::metrics(&todo, &self.route[self.pos_in_route + 1..])
                .map_or(f64::INFINITY, |m| m.time_s - task_j);
            let stretch = 1.0 / (1.0 - self.reserve_of(remaining));
            if learned + task_j + rest * stretch <= remaining {
                return None;
            }
        }
        self.look_aheads.1 += 1;
        self.learn(k, learned);
        let why = RouteReason::ForeseenSlowLeg {
            from: net.node(i).id,
            to: net.node(j).id,
            planned_s: path_s,
            assumed_s: assumed - edge_task,
        };
        let starts_with_k = |route: &[usize]| route.get(1) == Some(&j);
        if !self.heading_home {
            self.mission_replans += 1;
            match self.task_route_from(i) {
                Ok((r, within)) => {
                    let same = starts_with_k(&r.route);
                    let rec = task_record(&net, self.elapsed, why, (&r, within), remaining);
                    self.adopt(rec, r.route);
                    return (!same).then_some(Flow::Continue);
                }
                Err(_) => self.heading_home = true,
            }
        }
        match self.home_from(i) {
            Some(r) if starts_with_k(&r) => None,
            Some(r) => {
                self.mission_replans += 1;
                let rec = home_record(&net, self.elapsed, why, &r, remaining);
                self.adopt(rec, r);
                Some(Flow::Continue)
            }
            None => {
                self.failure = Some(MissionFailure::NoRouteLeft);
                Some(Flow::Stop)
            }
        }
    }

    /// The refuges a turn back on leg `i → j` (edge `k`) may take
    /// (`mission.retreat_to_neighbours`): `i` and every other neighbour of `j` that is not
    /// closed, each with the fastest way home from there over the edges neither `k`, found
    /// blocked nor into `j` (the neighbour's own task included when not done), and the
    /// waypoints they are. None for a leg into the destination, whose way round leads into it
    /// again; the destination itself only when heading home (a refuge there ends the mission).
    fn refuges(&self, i: usize, j: usize, k: usize) -> (Vec<armsp_orpp::Refuge>, Vec<usize>) {
        let net0 = &*self.net0;
        let dest = net0.destination;
        if !self.setup.mission.retreat_to_neighbours || j == dest || net0.is_closed_tour() {
            return (Vec::new(), Vec::new());
        }
        let todo = self.routing_net().with_node_tasks_done(&self.visited);
        let into_j: Vec<usize> = net0.neighbours(j).iter().map(|&(_, e)| e).collect();
        let usable = |e: usize| e != k && !self.removed.contains(&e) && !into_j.contains(&e);
        let open = |c: usize| {
            net0.neighbours(c)
                .iter()
                .any(|&(_, e)| !self.removed.contains(&e))
        };
        let mut nodes = vec![i];
        nodes.extend(
            net0.neighbours(j)
                .iter()
                .map(|&(c, _)| c)
                .filter(|&c| c != i && c != j && open(c) && (c != dest || self.heading_home)),
        );
        let home = todo.fastest_times_to(dest, usable);
        let refuges = nodes
            .iter()
            .map(|&c| armsp_orpp::Refuge {
                position: net0.node(c).position,
                then_s: if c == dest {
                    todo.node_time(c)
                } else if c == i {
                    home[c]
                } else {
                    todo.node_time(c) + home[c]
                },
            })
            .collect();
        (refuges, nodes)
    }

    /// Books a leg the vehicle turned back from to a refuge `c` other than its start: the
    /// time flown, then `c`'s task when not done yet (as at any arrival), and its record.
    fn book_refuge(&mut self, i: usize, c: usize, exec: ExecutedLeg, expected: f64, pre: bool) {
        self.book_leg_flown_part(i, c, exec, expected, pre);
        if self.visited.contains(&c) {
            return;
        }
        let net0 = Arc::clone(&self.net0);
        let task = net0.node_time(c);
        self.elapsed += task;
        if let Some(leg) = self.legs.last_mut() {
            leg.task_time_s = task;
            leg.actual_time_s += task;
        }
        self.weight += net0.node_weight(c);
        self.tasks += usize::from(net0.node(c).task.is_some());
        self.visited.push(c);
    }

    /// The endurance, seconds of mission time: `mission.endurance_factor · T_budget`.
    fn endurance_s(&self) -> f64 {
        self.net0.budget_s * self.setup.mission.endurance_factor
    }

    /// Books a leg the vehicle turned back from: its time, and its record (to = from).
    fn book_return(&mut self, i: usize, exec: ExecutedLeg, expected: f64, preplanned: bool) {
        self.book_leg_flown_part(i, i, exec, expected, preplanned);
    }

    /// Books the part of leg `i → j` that was flown, ending elsewhere than at `j` (back at `i`
    /// after turning back, or where the endurance ran out): its time, no tasks.
    fn book_leg_flown_part(
        &mut self,
        i: usize,
        j: usize,
        exec: ExecutedLeg,
        expected: f64,
        preplanned: bool,
    ) {
        let t_start = self.elapsed;
        self.elapsed += exec.time_s;
        self.legs.push(LegRecord {
            from: self.net0.node(i).id,
            to: self.net0.node(j).id,
            t_start_s: t_start,
            path_time_s: exec.time_s,
            task_time_s: 0.0,
            actual_time_s: exec.time_s,
            expected_time_s: expected,
            preplanned,
            route: self.routes.len().saturating_sub(1),
            execution: exec,
            oracle_time_s: None,
        });
    }

    /// Books a flown leg: time, weight and tasks, its record; returns its actual time.
    fn record_leg(
        &mut self,
        i: usize,
        j: usize,
        k: usize,
        exec: ExecutedLeg,
        expected: f64,
        preplanned: bool,
    ) -> f64 {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        let slow = self
            .setup
            .mission
            .slow_legs
            .iter()
            .filter(|s| s.leg == self.legs.len())
            .map(|s| s.factor)
            .product::<f64>();
        let task_time = net0.edge_task_time(k)
            + if self.visited.contains(&j) {
                0.0
            } else {
                net0.node_time(j)
            };
        let path_time = exec.time_s * slow;
        let actual = path_time + task_time;
        let t_start = self.elapsed;
        self.elapsed += actual;
        self.traversed.push(k);
        if !self.traversed[..self.traversed.len() - 1].contains(&k) {
            self.weight += net0.edge(k).weight;
            self.tasks += usize::from(net0.edge(k).task.is_some());
        }
        if !self.visited.contains(&j) {
            self.weight += net0.node_weight(j);
            self.tasks += usize::from(net0.node(j).task.is_some());
            self.visited.push(j);
        }
        let (a, b) = (net0.node(i).position, net0.node(j).position);
        let oracle_time_s = (self.setup.mission.oracle && exec.reached)
            .then(|| {
                armsp_orpp::oracle::oracle(
                    &self.world,
                    self.setup.orpp,
                    a,
                    b,
                    t_start,
                    &armsp_orpp::oracle::OracleSettings::default(),
                )
                .map(|o| o.time_s)
            })
            .flatten();
        self.legs.push(LegRecord {
            from: net0.node(i).id,
            to: net0.node(j).id,
            t_start_s: t_start,
            path_time_s: path_time,
            task_time_s: task_time,
            actual_time_s: actual,
            expected_time_s: expected,
            preplanned,
            route: self.routes.len().saturating_sub(1),
            execution: exec,
            oracle_time_s,
        });
        actual
    }

    /// Edge `k` (`i → j`) has no feasible path: route around it with tasks from waypoint `at`,
    /// where the vehicle is (`i`, or the refuge it turned back to), or, when none fits (often
    /// the destination is cut off once the traversed edges are gone) or the vehicle is already
    /// heading home, by the fastest way to the destination, over traversed edges if it must.
    fn route_around_blocked(
        &mut self,
        at: usize,
        (i, j): (usize, usize),
        k: usize,
        exec: &ExecutedLeg,
    ) -> Flow {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        self.removed.push(k);
        self.mission_replans += 1;
        let (from, to) = (net0.node(i).id, net0.node(j).id);
        // `no_task_route` says why no task route was planned.
        let no_task_route = if self.heading_home {
            None
        } else {
            let remaining = net0.budget_s - self.elapsed;
            match self.task_route_from(at) {
                Ok((r, within)) => {
                    let why = RouteReason::BlockedEdge {
                        from,
                        to,
                        detail: exec.reason.clone().unwrap_or_default(),
                    };
                    let rec = task_record(net0, self.elapsed, why, (&r, within), remaining);
                    self.adopt(rec, r.route);
                    return Flow::Continue;
                }
                Err(e) => Some(e.to_string()),
            }
        };
        let Some(r) = self.home_from(at) else {
            self.failure = Some(MissionFailure::DestinationCutOff {
                edge: [from, to],
                no_route: no_task_route,
            });
            return Flow::Stop;
        };
        let why = match &no_task_route {
            None => RouteReason::BlockedHeadingHome { from, to },
            Some(_) => RouteReason::BlockedNoTaskRoute { from, to },
        };
        self.heading_home = true;
        let rec = home_record(net0, self.elapsed, why, &r, net0.budget_s - self.elapsed);
        self.adopt(rec, r);
        Flow::Continue
    }

    /// Leg `i → j` was slower than the TAR expected: shrink the budget, drop the traversed
    /// edges and plan again from `j` (thesis Figure 5.3); when nothing fits the budget any
    /// more, head for the destination by the fastest route (the mission will be late).
    fn replan_slow_leg(&mut self, i: usize, j: usize, actual: f64, expected: f64) -> Flow {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        self.mission_replans += 1;
        let remaining = net0.budget_s - self.elapsed;
        match self.task_route_from(j) {
            Ok((r, within)) => {
                let why = RouteReason::SlowLeg {
                    from: net0.node(i).id,
                    to: net0.node(j).id,
                    actual_s: actual,
                    expected_s: expected,
                };
                let rec = task_record(net0, self.elapsed, why, (&r, within), remaining);
                self.adopt(rec, r.route);
                Flow::Continue
            }
            Err(_) => {
                self.heading_home = true;
                match self.home_from(j) {
                    Some(r) => {
                        let rec =
                            home_record(net0, self.elapsed, RouteReason::OverBudget, &r, remaining);
                        self.adopt(rec, r);
                        Flow::Continue
                    }
                    None => {
                        self.failure = Some(MissionFailure::NoRouteLeft);
                        Flow::Stop
                    }
                }
            }
        }
    }

    /// The mission's log: its outcome from what happened, and the summary.
    fn finish(self, started: Instant) -> MissionLog {
        let net0 = Arc::clone(&self.net0);
        let net0 = &*net0;
        let legs = self.legs;
        let budget = net0.budget_s;
        let mut failure = self.failure;
        let residual = budget - self.elapsed;
        let collisions: usize = legs.iter().map(|l| l.execution.collisions).sum();
        let violation: f64 = legs
            .iter()
            .map(|l| l.execution.true_violations.total())
            .sum();
        let path_replans: usize = legs.iter().map(|l| l.execution.replans).sum();
        let cpu_orpp: f64 = legs.iter().map(|l| l.execution.cpu_s).sum::<f64>() + self.cpu_preplans;
        let reached = failure.is_none()
            && legs
                .last()
                .is_some_and(|l| net0.index_of(l.to) == Some(net0.destination))
            || (net0.is_closed_tour() && legs.is_empty() && failure.is_none());
        // A collision is the gravest outcome: it names the mission whatever else went wrong
        // (a late or cut-off mission that also collided counts as a collision).
        let guard = matches!(
            failure,
            Some(MissionFailure::Looped | MissionFailure::MissingEdge { .. })
        );
        if collisions > 0 && !guard {
            failure = Some(MissionFailure::Collisions { count: collisions });
        } else if failure.is_none() {
            if !reached {
                failure = Some(MissionFailure::NotReached);
            } else if residual <= 0.0 {
                failure = Some(MissionFailure::Late { by_s: -residual });
            } else if violation > 1e-9 {
                failure = Some(MissionFailure::LimitsBroken { total: violation });
            }
        }
        let ratio = |l: &LegRecord| l.actual_time_s / l.expected_time_s.max(1e-9);
        let mean = |v: &mut dyn Iterator<Item = f64>| {
            let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
            if n == 0 { f64::NAN } else { sum / n as f64 }
        };
        let path_cost_ratio = if legs.is_empty() {
            1.0
        } else {
            mean(&mut legs.iter().map(ratio))
        };
        // Each leg's C_TAR: its route's, or the last TAR route's before a route home.
        let leg_tar_cost = |l: &LegRecord| {
            self.routes[..=l.route.min(self.routes.len().saturating_sub(1))]
                .iter()
                .rev()
                .map(|r| r.cost)
                .find(|c| c.is_finite())
                .unwrap_or(self.tar_cost)
        };
        let (tar_cost_flown, tar_cost_term) = if legs.is_empty() {
            (self.tar_cost, self.tar_cost * path_cost_ratio)
        } else {
            (
                mean(&mut legs.iter().map(leg_tar_cost)),
                mean(&mut legs.iter().map(|l| leg_tar_cost(l) * ratio(l))),
            )
        };
        let tar_violation = self
            .routes
            .iter()
            .map(|r| r.violation)
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let path_cost_s = mean(&mut legs.iter().filter_map(LegRecord::first_plan_cost));
        let summary = MissionSummary {
            success: failure.is_none(),
            failure_message: failure.as_ref().map(ToString::to_string),
            failure,
            budget_s: budget,
            residual_time_s: residual,
            route_time_s: self.elapsed,
            planned_route_time_s: self.planned_route_time,
            weight: self.weight,
            tasks_completed: self.tasks,
            mission_replans: self.mission_replans,
            path_replans,
            collisions,
            legs: legs.len(),
            tar_cost: self.tar_cost,
            tar_cost_flown,
            tar_violation,
            path_cost_s,
            path_cost_ratio,
            cost_total: tar_cost_term + cpu_orpp + self.cpu_tar_replans,
            violation,
            cpu_tar_s: self.cpu_tar,
            cpu_orpp_s: cpu_orpp,
            compute_time_s: self.compute_time,
            wall_s: started.elapsed().as_secs_f64(),
        };
        MissionLog {
            summary,
            tar: match self.setup.solvers.tar {
                Some(make) => make().name().into(),
                None => self.tar_alg.name().into(),
            },
            orpp: match self.setup.solvers.orpp {
                Some(make) => make(None).name().into(),
                None => self.orpp_alg.name().into(),
            },
            seed: self.seed,
            routes: self.routes,
            faults: self
                .setup
                .mission
                .faults
                .iter()
                .map(|f| FaultRecord {
                    fault: *f,
                    description: f.describe(),
                    leg: legs
                        .iter()
                        .position(|l| f.at_s() < l.t_start_s + l.actual_time_s),
                })
                .collect(),
            legs,
        }
    }
}

/// The fastest way from `from` to the destination without budget: over untraversed edges if
/// there is one, else over traversed edges too; blocked (`removed`) edges never.
fn route_home(
    net0: &Network,
    from: usize,
    traversed: &[usize],
    removed: &[usize],
    visited: &[usize],
) -> Option<Vec<usize>> {
    let cut = [traversed, removed].concat();
    fastest_route(
        &reroute_network(net0, from, f64::MAX / 4.0, &cut, visited),
        from,
    )
    .or_else(|| {
        fastest_route(
            &reroute_network(net0, from, f64::MAX / 4.0, removed, visited),
            from,
        )
    })
}

/// The record of a task route the TAR planned at mission time `t_s` with `budget_s` left,
/// within `within_s` of it.
fn task_record(
    net0: &Network,
    t_s: f64,
    cause: RouteReason,
    (plan, within_s): (&armsp_tar::TarResult, f64),
    budget_s: f64,
) -> RouteRecord {
    RouteRecord {
        t_s,
        reason: cause.to_string(),
        cause,
        route: ids(net0, &plan.route),
        planned_time_s: plan.metrics.time_s,
        weight: plan.metrics.weight,
        budget_s,
        within_s,
        cost: plan.cost,
        violation: plan.violation,
        cpu_s: plan.cpu_s,
    }
}

/// The record of a fastest route home (no TAR run: no weight, cost, violation or CPU; its
/// planned time the sum of its legs' expected times `t_ij` and waypoint durations).
fn home_record(
    net0: &Network,
    t_s: f64,
    cause: RouteReason,
    route: &[usize],
    budget_s: f64,
) -> RouteRecord {
    RouteRecord {
        t_s,
        reason: cause.to_string(),
        cause,
        route: ids(net0, route),
        planned_time_s: route_expected_s(net0, route),
        weight: 0.0,
        budget_s,
        within_s: f64::NAN,
        cost: f64::NAN,
        violation: f64::NAN,
        cpu_s: 0.0,
    }
}

/// The expected time of `route` on `net`: the sum of its legs' [`expected_leg_s`]
/// (infinite when it uses an edge `net` does not have).
fn route_expected_s(net: &Network, route: &[usize]) -> f64 {
    route
        .windows(2)
        .map(|w| {
            net.edge_between(w[0], w[1])
                .map_or(f64::INFINITY, |k| expected_leg_s(net, k, w[1]))
        })
        .sum()
}

/// The TAR's expectation of leg edge `k` into waypoint `j`: `T_ε = t_ij` plus `j`'s duration.
fn expected_leg_s(net: &Network, k: usize, j: usize) -> f64 {
    net.edge(k).time_s + net.node_time(j)
}

/// At most this many edges left out at one waypoint for a route whose first leg keeps a way
/// home ([`Synchron::check_contingency`]).
const CONTINGENCY_TRIES: usize = 3;

/// At most this many look-ahead re-routes at one waypoint ([`Synchron::look_ahead`]); the
/// leg is then flown.
const LOOK_AHEADS_MAX: usize = 3;

/// The fastest route from `from` to the network's destination (no budget).
fn fastest_route(net: &Network, from: usize) -> Option<Vec<usize>> {
    let dist = net.shortest_times_to(net.destination, |_| false);
    if !dist[from].is_finite() {
        return None;
    }
    let mut route = vec![from];
    let mut cur = from;
    while cur != net.destination && route.len() <= net.node_count() {
        let next = net
            .neighbours(cur)
            .iter()
            .filter(|(w, _)| !route.contains(w) || *w == net.destination)
            .min_by(|(w1, k1), (w2, k2)| {
                (net.edge(*k1).time_s + net.node_time(*w1) + dist[*w1])
                    .total_cmp(&(net.edge(*k2).time_s + net.node_time(*w2) + dist[*w2]))
            })?;
        cur = next.0;
        route.push(cur);
    }
    (cur == net.destination).then_some(route)
}

fn blocked_leg() -> ExecutedLeg {
    ExecutedLeg::not_flown("edge marked blocked (mission.blocked_edges)")
}

/// Where an executed leg that began at `start` ended: its last sample (`start` when nothing
/// was flown).
fn exec_end(exec: &ExecutedLeg, start: armsp_environment::Vec3) -> armsp_environment::Vec3 {
    exec.samples
        .last()
        .map_or(start, |s| armsp_environment::Vec3::new(s.x, s.y, s.z))
}
