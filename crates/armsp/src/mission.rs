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
    /// Compute each flown leg's oracle (`oracle_time_s` of the leg records): the minimum time
    /// in the true world with perfect foresight, at the oracle's default 40 m grid (a few
    /// seconds of CPU per leg, so off by default).
    pub oracle: bool,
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
            oracle: false,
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
    /// Why it was planned: `initial`, `slower than expected`, `blocked edge`, `over budget`.
    pub reason: String,
    /// Node ids from the waypoint where it was planned to the destination.
    pub route: Vec<i64>,
    /// Its planned time, seconds.
    pub planned_time_s: f64,
    /// Its weight.
    pub weight: f64,
    /// Budget left when planned, seconds.
    pub budget_s: f64,
    /// TAR cost of the route.
    pub cost: f64,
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
    /// The executed leg (samples, plans, re-plans, violations).
    pub execution: ExecutedLeg,
    /// The leg's oracle time (with `mission.oracle`): the minimum from its start to its end,
    /// entered when it was, in the true world with perfect foresight; `None` otherwise.
    pub oracle_time_s: Option<f64>,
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
    /// Mean path cost over legs relative to their expected times, `f(C_path)`.
    pub path_cost_ratio: f64,
    /// `Cost_total = C_TAR · f(C_path) + Σ CPU_path + Σ CPU_TAR(re-plans)` (5-3); it includes
    /// measured CPU times, so it varies slightly from run to run.
    pub cost_total: f64,
    /// Total violations of the executed legs (sum of their integrated violations).
    pub violation: f64,
    /// CPU of the TAR, seconds.
    pub cpu_tar_s: f64,
    /// CPU of the ORPP, seconds.
    pub cpu_orpp_s: f64,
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
}

fn ids(net: &Network, route: &[usize]) -> Vec<i64> {
    route.iter().map(|&v| net.node(v).id).collect()
}

/// Runs one mission.
pub fn run_mission(setup: &MissionSetup<'_>, seed: u64) -> Result<MissionLog, ArmspError> {
    let started = Instant::now();
    setup.mission.validate()?;
    let env = setup.env;
    let net0 = &env.network;
    let tar_alg =
        Algorithm::parse(&setup.mission.tar).map_err(|e| ArmspError::Config(e.to_string()))?;
    let orpp_alg =
        OrppAlgorithm::parse(&setup.mission.orpp).map_err(|e| ArmspError::Config(e.to_string()))?;
    let budget = net0.budget_s;
    let world = World {
        map: &env.map,
        mask: setup.mask,
        current: &env.current,
        obstacles: &env.obstacles,
    };
    let make = armsp_orpp::planner::factory(orpp_alg, setup.orpp);
    let blocked: Vec<usize> = setup
        .mission
        .blocked_edges
        .iter()
        .filter_map(|[a, b]| Some((net0.index_of(*a)?, net0.index_of(*b)?)))
        .filter_map(|(a, b)| net0.edge_between(a, b))
        .collect();

    // The TAR plans within the budget less the reserve; when even the shortest route does
    // not fit that, it may use the reserve.
    let reserve = setup.mission.reserve_fraction;
    let plan_route = |net: &Network, k: u64| -> Result<armsp_tar::TarResult, ArmspError> {
        let shortest = net.shortest_route_time();
        let b = (net.budget_s * (1.0 - reserve)).max(shortest.min(net.budget_s));
        let planning = net.with_start_budget_removed(net.start, b, &[]);
        let planner = Planner::new(&planning, setup.tar.clone())
            .map_err(|e| ArmspError::Mission(e.to_string()))?;
        planner
            .plan(tar_alg, derive_seed(seed, "tar", k))
            .map_err(|e| ArmspError::Mission(e.to_string()))
    };
    let first =
        plan_route(net0, 0).map_err(|e| ArmspError::Mission(format!("no route at all: {e}")))?;
    let mut routes = vec![task_record(net0, 0.0, "initial".into(), &first, budget)];
    let tar_cost = first.cost;
    let planned_route_time = first.metrics.time_s;
    let mut cpu_tar = first.cpu_s;
    let mut cpu_tar_replans = 0.0;
    let mut route = first.route;
    let mut pos_in_route = 0usize;
    let mut elapsed = 0.0;
    let mut traversed: Vec<usize> = Vec::new();
    let mut removed: Vec<usize> = Vec::new();
    let mut visited: Vec<usize> = vec![net0.start];
    let mut legs: Vec<LegRecord> = Vec::new();
    let mut failure: Option<MissionFailure> = None;
    // Heading for the destination by the fastest route: no task route fits any more.
    let mut heading_home = false;
    let mut weight = net0.node_weight(net0.start);
    let mut tasks = usize::from(net0.node(net0.start).task.is_some());
    let mut mission_replans = 0;
    let mut preplan: Option<(usize, usize, Vec<f64>)> = None;
    let dest = net0.destination;
    let mut guard = 0;
    while route[pos_in_route] != dest
        || (net0.is_closed_tour() && pos_in_route == 0 && route.len() > 1)
    {
        guard += 1;
        if guard > 4 * net0.node_count() + 8 {
            failure = Some(MissionFailure::Looped);
            break;
        }
        let (i, j) = (route[pos_in_route], route[pos_in_route + 1]);
        let Some(k) = net0.edge_between(i, j) else {
            failure = Some(MissionFailure::MissingEdge {
                from: net0.node(i).id,
                to: net0.node(j).id,
            });
            break;
        };
        let leg_index = legs.len();
        let leg_seed = derive_seed(seed, "leg", leg_index as u64);
        let (a, b) = (net0.node(i).position, net0.node(j).position);
        // Execute this leg; concurrently plan the next one for the expected arrival time.
        let next = route.get(pos_in_route + 2).map(|&n| (j, n));
        let expected = net0.edge(k).time_s + net0.node_time(j);
        let reuse = preplan
            .take()
            .filter(|(pi, pj, _)| (*pi, *pj) == (i, j))
            .map(|(_, _, x)| x);
        let preplanned = reuse.is_some();
        let exec_now = || -> Result<ExecutedLeg, ArmspError> {
            if blocked.contains(&k) {
                return Ok(blocked_leg());
            }
            let request = armsp_orpp::LegRequest {
                start: a,
                target: b,
                t_start: elapsed,
                seed: leg_seed,
                initial: reuse,
            };
            armsp_orpp::execute_leg(&world, setup.orpp, request, &make).map_err(|e| {
                ArmspError::Mission(format!(
                    "leg {} – {}: {e}",
                    net0.node(i).id,
                    net0.node(j).id
                ))
            })
        };
        // The next leg, planned for the expected arrival time while this one is flown.
        let t_next = elapsed + expected;
        let plan_next = || -> Option<(usize, usize, Vec<f64>)> {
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
            };
            armsp_orpp::plan_at(&world, setup.orpp, &request, &make)
                .ok()
                .filter(|p| p.eval.feasible)
                .map(|p| (ni, nj, p.x))
        };
        let (exec, pre) = rayon::join(exec_now, plan_next);
        let exec = exec?;
        if !exec.feasible {
            // A blocked edge: route around it from here.
            removed.push(k);
            mission_replans += 1;
            let edge = format!("{} – {}", net0.node(i).id, net0.node(j).id);
            // Re-route with tasks around the blocked edge, unless already heading home late;
            // `no_task_route` says why none was planned.
            let no_task_route = if heading_home {
                None
            } else {
                let cut = [traversed.clone(), removed.clone()].concat();
                let sub = reroute_network(net0, i, budget - elapsed, &cut, &visited);
                match plan_route(&sub, mission_replans as u64) {
                    Ok(r) => {
                        cpu_tar += r.cpu_s;
                        cpu_tar_replans += r.cpu_s;
                        let why = format!(
                            "blocked edge {edge} ({})",
                            exec.reason.clone().unwrap_or_default()
                        );
                        routes.push(task_record(net0, elapsed, why, &r, budget - elapsed));
                        route = r.route;
                        pos_in_route = 0;
                        continue;
                    }
                    Err(e) => Some(e.to_string()),
                }
            };
            // No task route fits around the blocked edge (often the destination is cut off once
            // the traversed edges are gone), or the vehicle is already heading home late: head
            // for the destination by the fastest way round, over traversed edges if it must.
            let Some(r) = route_home(net0, i, &traversed, &removed, &visited) else {
                failure = Some(MissionFailure::DestinationCutOff {
                    edge: [net0.node(i).id, net0.node(j).id],
                    no_route: no_task_route.clone(),
                });
                break;
            };
            let why = match &no_task_route {
                None => format!("blocked edge {edge} while over budget: fastest way round"),
                Some(_) => format!(
                    "blocked edge {edge} and no task route fits: fastest way to the destination"
                ),
            };
            heading_home = true;
            routes.push(home_record(net0, elapsed, why, &r, budget - elapsed));
            route = r;
            pos_in_route = 0;
            continue;
        }
        // The leg was flown.
        let slow = setup
            .mission
            .slow_legs
            .iter()
            .filter(|s| s.leg == leg_index)
            .map(|s| s.factor)
            .product::<f64>();
        let task_time = net0.edge(k).task.as_ref().map_or(0.0, |t| t.duration_s)
            + if visited.contains(&j) {
                0.0
            } else {
                net0.node_time(j)
            };
        let path_time = exec.time_s * slow;
        let actual = path_time + task_time;
        elapsed += actual;
        traversed.push(k);
        if !traversed[..traversed.len() - 1].contains(&k) {
            weight += net0.edge(k).weight;
            tasks += usize::from(net0.edge(k).task.is_some());
        }
        if !visited.contains(&j) {
            weight += net0.node_weight(j);
            tasks += usize::from(net0.node(j).task.is_some());
            visited.push(j);
        }
        let oracle_time_s = (setup.mission.oracle && exec.reached)
            .then(|| {
                armsp_orpp::oracle::oracle(
                    &world,
                    setup.orpp,
                    a,
                    b,
                    elapsed - actual,
                    &armsp_orpp::oracle::OracleSettings::default(),
                )
                .map(|o| o.time_s)
            })
            .flatten();
        legs.push(LegRecord {
            oracle_time_s,
            from: net0.node(i).id,
            to: net0.node(j).id,
            t_start_s: elapsed - actual,
            path_time_s: path_time,
            task_time_s: task_time,
            actual_time_s: actual,
            expected_time_s: expected,
            preplanned,
            execution: exec,
        });
        pos_in_route += 1;
        preplan = pre;
        if j == dest && (!net0.is_closed_tour() || pos_in_route > 0) {
            break;
        }
        if heading_home {
            continue; // heading home by the fastest route already
        }
        if actual > expected * (1.0 + 1e-9) {
            // Slower than the TAR expected: shrink the budget, drop the traversed edges and
            // plan again from here (thesis Figure 5.3).
            mission_replans += 1;
            let remaining = budget - elapsed;
            let sub = reroute_network(
                net0,
                j,
                remaining.max(1e-3),
                &[traversed.clone(), removed.clone()].concat(),
                &visited,
            );
            match plan_route(&sub, mission_replans as u64) {
                Ok(r) => {
                    cpu_tar += r.cpu_s;
                    cpu_tar_replans += r.cpu_s;
                    let why = format!(
                        "leg {} – {} took {:.0} s, expected {:.0} s",
                        net0.node(i).id,
                        net0.node(j).id,
                        actual,
                        expected
                    );
                    routes.push(task_record(net0, elapsed, why, &r, remaining));
                    route = r.route;
                    pos_in_route = 0;
                }
                Err(_) => {
                    // Nothing fits the budget any more: head for the destination by the fastest
                    // route (the mission will be reported late).
                    heading_home = true;
                    match route_home(net0, j, &traversed, &removed, &visited) {
                        Some(r) => {
                            routes.push(home_record(
                                net0,
                                elapsed,
                                "over budget: fastest route to the destination".into(),
                                &r,
                                remaining,
                            ));
                            route = r;
                            pos_in_route = 0;
                        }
                        None => {
                            failure = Some(MissionFailure::NoRouteLeft);
                            break;
                        }
                    }
                }
            }
        }
    }
    let residual = budget - elapsed;
    let collisions: usize = legs.iter().map(|l| l.execution.collisions).sum();
    let violation: f64 = legs
        .iter()
        .map(|l| l.execution.true_violations.total())
        .sum();
    let path_replans: usize = legs.iter().map(|l| l.execution.replans).sum();
    let cpu_orpp: f64 = legs.iter().map(|l| l.execution.cpu_s).sum();
    let reached = failure.is_none()
        && legs
            .last()
            .is_some_and(|l| net0.index_of(l.to) == Some(dest))
        || (net0.is_closed_tour() && legs.is_empty() && failure.is_none());
    if failure.is_none() {
        if !reached {
            failure = Some(MissionFailure::NotReached);
        } else if residual <= 0.0 {
            failure = Some(MissionFailure::Late { by_s: -residual });
        } else if collisions > 0 {
            failure = Some(MissionFailure::Collisions { count: collisions });
        } else if violation > 1e-9 {
            failure = Some(MissionFailure::LimitsBroken { total: violation });
        }
    }
    let path_cost_ratio = if legs.is_empty() {
        1.0
    } else {
        legs.iter()
            .map(|l| l.actual_time_s / l.expected_time_s.max(1e-9))
            .sum::<f64>()
            / legs.len() as f64
    };
    let summary = MissionSummary {
        success: failure.is_none(),
        failure_message: failure.as_ref().map(ToString::to_string),
        failure,
        budget_s: budget,
        residual_time_s: residual,
        route_time_s: elapsed,
        planned_route_time_s: planned_route_time,
        weight,
        tasks_completed: tasks,
        mission_replans,
        path_replans,
        collisions,
        legs: legs.len(),
        tar_cost,
        path_cost_ratio,
        cost_total: tar_cost * path_cost_ratio + cpu_orpp + cpu_tar_replans,
        violation,
        cpu_tar_s: cpu_tar,
        cpu_orpp_s: cpu_orpp,
        wall_s: started.elapsed().as_secs_f64(),
    };
    Ok(MissionLog {
        summary,
        tar: tar_alg.name().into(),
        orpp: orpp_alg.name().into(),
        seed,
        routes,
        legs,
    })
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

/// The record of a task route the TAR planned at mission time `t_s` within `budget_s`.
fn task_record(
    net0: &Network,
    t_s: f64,
    reason: String,
    plan: &armsp_tar::TarResult,
    budget_s: f64,
) -> RouteRecord {
    RouteRecord {
        t_s,
        reason,
        route: ids(net0, &plan.route),
        planned_time_s: plan.metrics.time_s,
        weight: plan.metrics.weight,
        budget_s,
        cost: plan.cost,
        cpu_s: plan.cpu_s,
    }
}

/// The record of a fastest route home (no TAR run: no planned time, weight, cost or CPU).
fn home_record(
    net0: &Network,
    t_s: f64,
    reason: String,
    route: &[usize],
    budget_s: f64,
) -> RouteRecord {
    RouteRecord {
        t_s,
        reason,
        route: ids(net0, route),
        planned_time_s: 0.0,
        weight: 0.0,
        budget_s,
        cost: f64::NAN,
        cpu_s: 0.0,
    }
}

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
