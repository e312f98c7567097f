//! Executing a leg in a changing world with online re-planning (thesis §4.3.2, Algorithm 4.1).
//!
//! The vehicle follows its current plan while the world evolves in mission time. At every
//! update of the field (every `update_period_s`) it senses the current and the obstacles
//! within range. With `every-update` it plans again from where it is to the same target; with
//! `on-change` it first re-evaluates the rest of its path under the new information and plans
//! again only if that became infeasible or costlier by more than `replan_threshold`. A re-plan
//! is warm-started from the rest of the previous path and is followed only if it is feasible
//! and better than the rest of the old path under the new information.
//!
//! Motion itself uses the true world: the field in force when each segment is traversed and
//! the true obstacle states (collisions are counted against their physical spheres).

use std::sync::Arc;

use armsp_environment::Vec3;
use armsp_environment::current::{CurrentGrid, CurrentModel, CurrentSnapshot};
use armsp_environment::map::{CellMask, TerrainMap};
use armsp_environment::obstacles::{ObstacleEstimate, ObstacleField, ObstacleKind, ObstacleState};
use serde::Serialize;

use crate::config::{OrppConfig, ReplanPolicy};
use crate::error::OrppError;
use crate::eval::{PathEval, PathSample};
use crate::faults::Faults;
use crate::kinematics::{
    REF_LEN_M, SegmentMotion, depth_excess, pitch_excess, seg_point_distance, turn,
};
use crate::leg::{LegProblem, LegView};
use crate::planner::{self, LegPlan, SolverFactory, plan_leg};
use crate::violations::Violations;

/// The true world a leg is executed in.
pub struct World<'a> {
    /// Terrain.
    pub map: &'a TerrainMap,
    /// Coast dilated by the planner's clearance.
    pub mask: &'a CellMask,
    /// The current: its sensed snapshots are what the vehicle plans with, its
    /// [`truth`](CurrentModel::truth) what it flies in.
    pub current: &'a CurrentModel,
    /// The true obstacles (and their sonar).
    pub obstacles: &'a ObstacleField,
    /// Faults injected into it ([`Faults::NONE`] for none).
    pub faults: Faults<'a>,
}

/// Why a path was planned during a leg, and with which budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlanKind {
    /// The leg's first plan (or a plan made earlier and reused).
    First,
    /// A warm re-plan refining a path that is still feasible.
    Refine,
    /// A path the new information made infeasible, repaired by the warm re-plan's local
    /// search (`orpp.repair_first`).
    Repair,
    /// A path the new information made infeasible, re-planned in full (the first plan's
    /// budget and the reference fallback), after a repair found nothing feasible or without
    /// one.
    Full,
    /// A way back to the leg's start (turning back).
    Return,
}

/// One path planned during a leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanRecord {
    /// Time of planning since the leg's start, seconds.
    pub t_s: f64,
    /// Why it was planned.
    pub kind: PlanKind,
    /// Whether the vehicle switched to it.
    pub adopted: bool,
    /// Its sampled points.
    pub points: Vec<[f64; 3]>,
    /// Its evaluation when planned.
    pub eval: PathEval,
    /// CPU seconds of the planning.
    pub cpu_s: f64,
    /// Its search and reference costs (SPEC §4 (b)); `None` for a plan that was reused.
    pub fidelity: Option<crate::planner::FidelityCheck>,
    /// Evaluations its searches made.
    pub evals: usize,
    /// The field it was planned on: the update step sensed and the factor on it (a
    /// [`Fault::SensorSilent`](crate::Fault) holds an old step, a surge raises the factor).
    pub sensed: SensedField,
    /// Iterations of its first search.
    pub iterations: usize,
    /// Why its first search stopped; `None` for a plan that was reused.
    pub stop: Option<armsp_metaheur::StopReason>,
}

/// What happened on a leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedLeg {
    /// Whether the first plan was feasible (otherwise the vehicle did not set off).
    pub feasible: bool,
    /// Why not, when infeasible.
    pub reason: Option<String>,
    /// Whether the target was reached.
    pub reached: bool,
    /// Executed samples, `t` from the leg's start.
    pub samples: Vec<PathSample>,
    /// When the vehicle did not set off: the first (infeasible) plan's sampled states, to show
    /// where it breaks its limits; empty for a flown leg.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub planned_samples: Vec<PathSample>,
    /// Actual time of the leg, seconds.
    pub time_s: f64,
    /// Executed length, metres.
    pub length_m: f64,
    /// The first plan's own time estimate, seconds.
    pub planned_time_s: f64,
    /// Re-plans adopted.
    pub replans: usize,
    /// Re-plans computed (adopted or not).
    pub replan_attempts: usize,
    /// Every plan, the first included.
    pub plans: Vec<PlanRecord>,
    /// Constraint violations of the executed path under the true world.
    pub true_violations: Violations,
    /// Segments that entered an obstacle's true sphere.
    pub collisions: usize,
    /// Each contact with an obstacle's true sphere: what it was and what the vehicle knew.
    pub contacts: Vec<Contact>,
    /// Each time the vehicle held station to let an obstacle clear the path ahead.
    pub holds: Vec<Hold>,
    /// The retreat, if the vehicle turned back: the leg then ends at its start, or at the
    /// refuge of [`LegRequest::refuges`] it took ([`Retreat::refuge`]), not reached.
    pub returned: Option<Retreat>,
    /// The leg ended at the request's deadline (the vehicle's endurance), where the vehicle
    /// was then: not reached.
    pub exhausted: bool,
    /// Obstacles that appeared during the leg by a fault (`Fault::ObstacleAhead`).
    pub appeared: Vec<Appeared>,
    /// CPU seconds spent planning.
    pub cpu_s: f64,
    /// True obstacle states when the leg started and when it ended.
    pub obstacles_start: Vec<ObstacleState>,
    /// True obstacle states at the end.
    pub obstacles_end: Vec<ObstacleState>,
}

/// A contact of the flown path with an obstacle's true sphere (consecutive pieces inside the
/// same sphere are one contact): the obstacle, where it truly was, where the path in force
/// expected it, and when that path was planned.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contact {
    /// Mission time of the first piece inside, seconds.
    pub t_s: f64,
    /// Obstacle index.
    pub obstacle: usize,
    /// Its kind.
    pub kind: ObstacleKind,
    /// Pieces flown inside.
    pub pieces: usize,
    /// Deepest penetration into the sphere (radius − closest distance of a piece), metres.
    pub depth_m: f64,
    /// Its physical radius, metres.
    pub radius_m: f64,
    /// Its true centre at the first piece.
    pub true_centre: [f64; 3],
    /// Its centre then as predicted by the estimate the path in force was planned with, and
    /// that estimate's boundary (`r + 2σ`): `None` when the obstacle was not sensed then.
    pub predicted: Option<([f64; 3], f64)>,
    /// When that estimate was measured.
    pub sensed_at_s: Option<f64>,
    /// Mission time the path in force was planned.
    pub path_planned_at_s: f64,
    /// Re-plans of the leg adopted before the contact.
    pub replans_before: usize,
}

/// A stretch of station-keeping: the path ahead entered a sensed obstacle's predicted boundary,
/// no re-plan avoided it, and the vehicle's own position stayed clear of every boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hold {
    /// Mission time the hold began, seconds.
    pub from_s: f64,
    /// Mission time it ended, seconds.
    pub to_s: f64,
    /// The obstacles whose predicted boundaries the path ahead entered when it began.
    pub obstacles: Vec<usize>,
    /// How it ended: `clear` (a path was adopted or the old one became feasible), `limit`
    /// (`orpp.hold_max_s` reached: the vehicle flew on or turned back), `unsafe` (an
    /// obstacle's boundary reached the hold point), `staying` (the obstacles across the way are
    /// expected to outstay the holds left: the vehicle turned back, `orpp.turn_back_early`), or
    /// `leg-end` (the leg ended while holding).
    pub ended: &'static str,
}

/// The vehicle turned back — to the leg's start, or to a refuge the request offered: it held
/// as long as allowed (or the obstacles were expected to stay) and the way ahead stayed
/// blocked by sensed obstacles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Retreat {
    /// The index in [`LegRequest::refuges`] of the refuge it took; `None` when the request
    /// offered none (it went back to the leg's start).
    pub refuge: Option<usize>,
    /// Mission time it turned back, seconds.
    pub at_s: f64,
    /// The obstacles whose predicted boundaries blocked the way.
    pub blocking: Vec<usize>,
    /// Whether one of them covered the leg's target when the vehicle turned back (its boundary
    /// at sensing, `r + 2σ₀`, about its centre predicted for then): going round the edge into
    /// the same waypoint meets it again.
    pub target_covered: bool,
}

/// An obstacle that appeared during a leg by a fault.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Appeared {
    /// Its id ([`APPEARED_ID0`] plus the fault's index).
    pub id: usize,
    /// Mission time it appeared, seconds.
    pub t_s: f64,
    /// Its centre.
    pub centre: [f64; 3],
    /// Its radius, metres.
    pub radius_m: f64,
}

/// Why an executed leg failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LegFailure {
    /// The first plan was infeasible (or the leg was not planned), so the vehicle did not set
    /// off: what that plan broke, and the leg's reason.
    NoFeasiblePlan {
        /// The first plan's violations.
        violations: Violations,
        /// The leg's reason ([`ExecutedLeg::reason`]).
        reason: String,
    },
    /// The flown path entered an obstacle's true sphere on this many segments.
    Collision(usize),
    /// The vehicle did not reach the target.
    NotReached,
    /// The flown path broke these constraints in the true world.
    Violated(Violations),
}

impl LegFailure {
    /// A short class for grouping failures: `"no feasible plan (sway)"`, `"collision"`,
    /// `"target not reached"`, `"sway+yaw rate violated in the true world"`.
    pub fn class(&self) -> String {
        match self {
            LegFailure::NoFeasiblePlan { violations, .. } => {
                let names = violations.violated();
                if names.is_empty() {
                    "no feasible plan".into()
                } else {
                    format!("no feasible plan ({})", names.join("+"))
                }
            }
            LegFailure::Collision(_) => "collision".into(),
            LegFailure::NotReached => "target not reached".into(),
            LegFailure::Violated(v) => {
                format!("{} violated in the true world", v.violated().join("+"))
            }
        }
    }
}

impl std::fmt::Display for LegFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LegFailure::NoFeasiblePlan { reason, .. } => write!(f, "no feasible plan: {reason}"),
            LegFailure::Collision(n) => {
                write!(f, "entered an obstacle's true sphere on {n} segment(s)")
            }
            LegFailure::NotReached => write!(f, "target not reached"),
            LegFailure::Violated(v) => write!(f, "flown: {}", v.reason()),
        }
    }
}

impl ExecutedLeg {
    /// A leg the vehicle did not fly, for `reason`: not feasible, nothing flown, no plan,
    /// no violation recorded, no time spent (fill in what is known with struct update).
    pub fn not_flown(reason: impl Into<String>) -> ExecutedLeg {
        ExecutedLeg {
            feasible: false,
            reason: Some(reason.into()),
            reached: false,
            samples: Vec::new(),
            planned_samples: Vec::new(),
            time_s: 0.0,
            length_m: 0.0,
            planned_time_s: 0.0,
            replans: 0,
            replan_attempts: 0,
            plans: Vec::new(),
            true_violations: Violations::default(),
            collisions: 0,
            contacts: Vec::new(),
            holds: Vec::new(),
            returned: None,
            exhausted: false,
            appeared: Vec::new(),
            cpu_s: 0.0,
            obstacles_start: Vec::new(),
            obstacles_end: Vec::new(),
        }
    }

    /// Everything that went wrong on the leg, most decisive first: an infeasible first plan
    /// alone (nothing was flown), else collisions, not reaching the target, and constraints
    /// broken on the flown path. Empty for a successful leg.
    pub fn failures(&self) -> Vec<LegFailure> {
        if !self.feasible {
            return vec![LegFailure::NoFeasiblePlan {
                violations: self.true_violations,
                reason: self
                    .reason
                    .clone()
                    .unwrap_or_else(|| self.true_violations.reason()),
            }];
        }
        let mut out = Vec::new();
        if self.collisions > 0 {
            out.push(LegFailure::Collision(self.collisions));
        }
        if !self.reached {
            out.push(LegFailure::NotReached);
        }
        if !self.true_violations.none() {
            out.push(LegFailure::Violated(self.true_violations));
        }
        out
    }

    /// Whether the leg succeeded: planned feasibly, flown to the target without collision or
    /// broken limit.
    pub fn succeeded(&self) -> bool {
        self.failures().is_empty()
    }
}

impl PlanRecord {
    /// The record of a plan searched `t_s` after the leg's start, on `sensed`.
    fn searched(
        t_s: f64,
        kind: PlanKind,
        adopted: bool,
        path: &[Vec3],
        p: &LegPlan,
        sensed: SensedField,
    ) -> Self {
        PlanRecord {
            t_s,
            kind,
            adopted,
            points: pts(path),
            eval: p.eval,
            cpu_s: p.cpu_s,
            fidelity: Some(p.fidelity),
            evals: p.evals,
            iterations: p.iterations,
            stop: Some(p.stop),
            sensed,
        }
    }
}

/// Which field a plan was made on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensedField {
    /// Update step of the snapshot.
    pub step: u64,
    /// Factor on it (1 unless a current surge was sensed).
    pub factor: f64,
}

impl World<'_> {
    /// The current as the vehicle's picture holds it at `t` (the snapshot sensed last, with
    /// any surge in force then) and which field that is.
    fn sensed(&self, t: f64) -> (CurrentSnapshot, SensedField) {
        let ts = self
            .faults
            .sensing_time(t, self.current.config().update_period_s);
        let factor = self.faults.current_factor(ts);
        let snap = self.current.snapshot(ts);
        let field = SensedField {
            step: snap.step,
            factor,
        };
        (snap.scaled(factor), field)
    }

    /// What the sonar reports at `t` from `from`, each current-driven obstacle's drift
    /// predicted through the current as the vehicle holds it then
    /// ([`ObstacleEstimate::drifting_in`]).
    pub fn sense_obstacles(&self, from: &Vec3, t: f64) -> Vec<ObstacleEstimate> {
        let mut estimates = self.obstacles.sense(from, t);
        if estimates
            .iter()
            .any(|e| e.kind == ObstacleKind::CurrentDriven)
        {
            let (snap, _) = self.sensed(t);
            estimates = estimates
                .into_iter()
                .map(|e| e.drifting_in(&snap, self.map))
                .collect();
        }
        estimates
    }

    /// The current the vehicle flies in at `t`: the truth, with any surge in force.
    fn true_current(&self, t: f64) -> CurrentSnapshot {
        self.current.truth(t).scaled(self.faults.current_factor(t))
    }
}

/// Ids of obstacles that appear by a fault: this plus the fault's index.
pub const APPEARED_ID0: usize = 1_000_000;

/// The current as sensed at `t`, gridded over `region`, and which field it is.
fn sensed_grid(world: &World<'_>, t: f64, region: [f64; 4]) -> (CurrentGrid, SensedField) {
    let (snap, field) = world.sensed(t);
    let grid = CurrentGrid::lazy(
        Arc::new(snap),
        region,
        world.current.config().grid_spacing_m,
    );
    (grid, field)
}

/// The region a leg `a → b` is flown and gridded in: its bounding box grown by the planner's
/// margin, within the map.
pub(crate) fn leg_region(cfg: &OrppConfig, map: &TerrainMap, a: Vec3, b: Vec3) -> [f64; 4] {
    let m = (cfg.margin_frac * (b - a).norm()).max(cfg.margin_min_m) + 50.0;
    [
        (a.x.min(b.x) - m).max(0.0),
        (a.y.min(b.y) - m).max(0.0),
        (a.x.max(b.x) + m).min(map.width_m()),
        (a.y.max(b.y) + m).min(map.height_m()),
    ]
}

/// One leg to fly: its ends, when it starts, the seed of its plans, and optionally the
/// interior control points of a plan made earlier (e.g. by [`plan_at`] for the expected
/// arrival time).
#[derive(Debug, Clone, PartialEq)]
pub struct LegRequest {
    /// Where the leg starts.
    pub start: Vec3,
    /// Its target.
    pub target: Vec3,
    /// Mission time at the start, seconds.
    pub t_start: f64,
    /// Seed of the leg's plans (each re-plan derives its own from it).
    pub seed: u64,
    /// A plan made earlier, followed if still feasible under what the vehicle senses at the
    /// start; otherwise it seeds the first plan.
    pub initial: Option<Vec<f64>>,
    /// Mission time at which the vehicle stops wherever it is (its endurance: the battery is
    /// spent), seconds; `None`: no limit. A leg still in flight then ends there, not reached
    /// ([`ExecutedLeg::exhausted`]).
    pub deadline_s: Option<f64>,
    /// Whether the mission has a way round this leg's edge (the Synchron, which knows its
    /// network, says so when the destination can be reached without the edge and the target is
    /// not the destination): only then does a leg blocked by obstacles expected to stay turn
    /// back at once (`OrppConfig::turn_back_early`). `false` (a leg alone): it flies on and
    /// holds as long as allowed.
    pub way_round: bool,
    /// Where the leg may end when the vehicle turns back, each with the time the mission
    /// expects to need from there ([`Refuge`]): the vehicle plans a way to each from where it
    /// turns and takes the feasible one whose path time plus that time is least. Empty (a leg
    /// alone): the leg's start, as a retreat always went. A caller that offers refuges lists
    /// the start among them if it may be taken.
    pub refuges: Vec<Refuge>,
}

/// A place a leg that turns back may end at ([`LegRequest::refuges`]): its position and the
/// time the caller expects the mission to need from there (e.g. the fastest way home from a
/// waypoint), which the choice between refuges adds to the way there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refuge {
    /// Where it is.
    pub position: Vec3,
    /// What the mission needs from there, seconds.
    pub then_s: f64,
}

/// Plans the leg `start → target` as the vehicle would at mission time `t`, from what it
/// senses at `start` then (used to plan the next leg while the current one is flown).
pub fn plan_at(
    world: &World<'_>,
    cfg: &OrppConfig,
    request: &LegRequest,
    make_solver: &SolverFactory<'_>,
) -> Result<LegPlan, OrppError> {
    let (start, target, t) = (request.start, request.target, request.t_start);
    let cfg = &*world.faults.config_at(cfg, t);
    let (grid, _) = sensed_grid(world, t, leg_region(cfg, world.map, start, target));
    let estimates = world.sense_obstacles(&start, t);
    let leg = LegProblem::new(world.view(&grid, &estimates, t, None), cfg, start, target)?;
    planner::first_plan(&leg, make_solver, request.seed, Vec::new())
}

impl World<'_> {
    fn view<'v>(
        &'v self,
        current: &'v CurrentGrid,
        obstacles: &'v [ObstacleEstimate],
        t0: f64,
        incoming: Option<(f64, f64)>,
    ) -> LegView<'v, CurrentGrid> {
        LegView {
            map: self.map,
            mask: self.mask,
            current,
            obstacles,
            t0,
            incoming,
        }
    }
}

/// Executes a leg in the true world with on-line re-planning (Algorithm 4.1); `make_solver`
/// gives a fresh solver for each (re-)plan.
pub fn execute_leg(
    world: &World<'_>,
    cfg: &OrppConfig,
    request: LegRequest,
    make_solver: &SolverFactory<'_>,
) -> Result<ExecutedLeg, OrppError> {
    execute(world, cfg, request, None, make_solver)
}

/// [`execute_leg`] with its first plan already made: `first` is what [`plan_at`] returned for
/// the same request at its start time, which is what [`execute_leg`] would plan first (the
/// same world, sensing, seed and budget), so the leg flies as it would have. For a caller that
/// looks at the plan before it commits to the leg (the Synchron's look-ahead); the request's
/// `initial` is then ignored.
pub fn execute_leg_from(
    world: &World<'_>,
    cfg: &OrppConfig,
    request: LegRequest,
    first: LegPlan,
    make_solver: &SolverFactory<'_>,
) -> Result<ExecutedLeg, OrppError> {
    execute(world, cfg, request, Some(first), make_solver)
}

fn execute(
    world: &World<'_>,
    cfg: &OrppConfig,
    request: LegRequest,
    first_plan: Option<LegPlan>,
    make_solver: &SolverFactory<'_>,
) -> Result<ExecutedLeg, OrppError> {
    let LegRequest {
        start,
        target,
        t_start,
        seed,
        initial,
        deadline_s,
        way_round,
        refuges,
    } = request;
    // The vehicle's own speed when the leg starts (a speed drop is known to it).
    let planning = world.faults.config_at(cfg, t_start);
    let cfg_start = &*planning;
    let (grid, sensed_field) =
        sensed_grid(world, t_start, leg_region(cfg, world.map, start, target));
    let estimates = world.sense_obstacles(&start, t_start);
    let leg = LegProblem::new(
        world.view(&grid, &estimates, t_start, None),
        cfg_start,
        start,
        target,
    )?;
    let reuse = initial
        .filter(|x| first_plan.is_none() && x.len() == 3 * (cfg.control_points - 2))
        .map(|x| {
            let e = leg.evaluate(&x);
            (x, e)
        });
    let (plan, fidelity) = match (first_plan, reuse) {
        (Some(p), _) => {
            let f = Some(p.fidelity);
            (p, f)
        }
        (None, Some((x, e))) if e.feasible => (reused_plan(&leg, x), None),
        // An infeasible initial plan seeds the new one.
        (None, stale) => {
            let p = planner::first_plan(
                &leg,
                make_solver,
                seed,
                stale.map(|(x, _)| x).into_iter().collect(),
            )?;
            let f = Some(p.fidelity);
            (p, f)
        }
    };
    let path = leg.points(&plan.x);
    // A first plan that breaks nothing but predicted obstacle boundaries the vehicle would
    // reach only past the hold horizon is flown: the boundaries are grown by the prediction
    // horizon, and the conflict is looked at again at every update as the vehicle closes in
    // (it holds, re-plans or turns back as on any leg). Without holds (`hold_max_s = 0`) such
    // a plan leaves the edge blocked, as before.
    let provisional = !plan.eval.feasible
        && cfg.hold_max_s > 0.0
        && plan.eval.violations.obstacle > 0.0
        && plan.eval.violations.none_but_obstacles()
        && threats_ahead(
            &estimates,
            &path,
            t_start,
            plan.eval.time_s,
            cfg.hold_horizon_s,
        )
        .is_empty();
    let first = PlanRecord {
        t_s: 0.0,
        kind: PlanKind::First,
        adopted: plan.eval.feasible || provisional,
        points: pts(&path),
        eval: plan.eval,
        cpu_s: plan.cpu_s,
        evals: plan.evals,
        iterations: plan.iterations,
        stop: fidelity.map(|_| plan.stop),
        fidelity,
        sensed: sensed_field,
    };
    let obstacles_start = world.obstacles.true_states(t_start);
    if !plan.eval.feasible && !provisional {
        return Ok(ExecutedLeg {
            planned_samples: plan.samples,
            planned_time_s: plan.eval.time_s,
            plans: vec![first],
            true_violations: plan.eval.violations,
            cpu_s: plan.cpu_s,
            obstacles_end: obstacles_start.clone(),
            obstacles_start,
            ..ExecutedLeg::not_flown(plan.eval.violations.reason())
        });
    }
    let mut flight = Flight {
        world,
        cfg,
        make_solver,
        target,
        t_start,
        seed,
        cpu: plan.cpu_s,
        plans: vec![first],
        path,
        k: 0,
        pos: start,
        t: t_start,
        samples: Vec::new(),
        length: 0.0,
        true_viol: Violations::default(),
        collisions: 0,
        contacts: Vec::new(),
        holds: Vec::new(),
        offered: !refuges.is_empty(),
        refuges: if refuges.is_empty() {
            vec![Refuge {
                position: start,
                then_s: 0.0,
            }]
        } else {
            refuges
        },
        appeared: Vec::new(),
        retreat: None,
        holding: false,
        deadline: deadline_s.unwrap_or(f64::INFINITY),
        exhausted: false,
        way_round,
        last_contact: None,
        pieces: 0,
        path_estimates: estimates.clone(),
        path_planned_at_s: t_start,
        prev_dir: None,
        continuing: false,
        replans: 0,
        attempts: 0,
        updates: 0,
    };
    while flight.follow() {
        flight.updates += 1;
        // An obstacle due now appears before the vehicle senses (its sonar sees it at once).
        flight.place_appearing();
        match flight.sense() {
            Some(sensed) => flight.replan(sensed)?,
            // Nothing to re-plan for: the path ahead is clear again.
            None => flight.set_hold(false, flight.t, Vec::new(), "clear"),
        }
    }
    Ok(flight.finish(obstacles_start))
}

/// A plan made earlier and still feasible, as a plan of this leg.
fn reused_plan<C: armsp_environment::current::CurrentSampler>(
    leg: &LegProblem<'_, C>,
    x: Vec<f64>,
) -> LegPlan {
    let (control_points, eval, samples) = crate::planner::adopted_path(leg, &x);
    LegPlan {
        control_points,
        x,
        eval,
        samples,
        cpu_s: 0.0,
        evals: 1,
        iterations: 0,
        stop: armsp_metaheur::StopReason::Iterations,
        history: Vec::new(),
        from_reference: false,
        fidelity: crate::planner::FidelityCheck {
            search_samples: leg.search_samples(),
            reference_samples: leg.samples(),
            verified: 1,
            verified_feasible: 1,
            search_cost: eval.cost,
            reference_cost: eval.cost,
            rank: 0,
        },
        search: crate::planner::FirstSearch::Population,
    }
}

/// What the vehicle sensed at an update that made it plan again.
struct Sensed {
    /// The rest of the current path, from the vehicle's position.
    rest: Vec<Vec3>,
    /// The obstacle estimates within sonar range.
    estimates: Vec<ObstacleEstimate>,
    /// The horizontal direction it moves in.
    incoming: Option<(f64, f64)>,
}

/// The state of a leg in flight: where the vehicle is on which path, what it has flown, and
/// every plan so far. Its steps are [`follow`](Self::follow) (fly to the next field update),
/// [`sense`](Self::sense) (decide whether to plan again) and [`replan`](Self::replan).
struct Flight<'w, 'f> {
    world: &'w World<'w>,
    cfg: &'w OrppConfig,
    make_solver: &'w SolverFactory<'f>,
    target: Vec3,
    t_start: f64,
    seed: u64,
    cpu: f64,
    plans: Vec<PlanRecord>,
    /// The path being followed.
    path: Vec<Vec3>,
    /// Index of the path point the vehicle last passed.
    k: usize,
    pos: Vec3,
    t: f64,
    samples: Vec<PathSample>,
    length: f64,
    true_viol: Violations,
    collisions: usize,
    contacts: Vec<Contact>,
    holds: Vec<Hold>,
    /// Where a retreat may go ([`LegRequest::refuges`], or the leg's start alone).
    refuges: Vec<Refuge>,
    /// Whether the request offered the refuges (else the one is the leg's start).
    offered: bool,
    /// Obstacles that appeared during the leg (`Fault::ObstacleAhead`): id, centre, radius,
    /// time.
    appeared: Vec<(usize, Vec3, f64, f64)>,
    /// The retreat, once the vehicle turned back.
    retreat: Option<Retreat>,
    /// Whether the vehicle holds station until the next update.
    holding: bool,
    /// Mission time at which the vehicle stops (`LegRequest::deadline_s`; infinite: none).
    deadline: f64,
    /// Whether it stopped there.
    exhausted: bool,
    /// `LegRequest::way_round`.
    way_round: bool,
    /// The obstacle and piece number of the last piece flown inside a sphere.
    last_contact: Option<(usize, u64)>,
    /// Pieces flown so far.
    pieces: u64,
    /// The obstacle estimates the path in force was planned with, and when.
    path_estimates: Vec<ObstacleEstimate>,
    path_planned_at_s: f64,
    /// Horizontal direction and duration so far of the segment last flown.
    prev_dir: Option<((f64, f64), f64)>,
    /// Whether the next piece continues that segment (split at an update, path kept).
    continuing: bool,
    replans: usize,
    attempts: usize,
    /// Field updates met so far.
    updates: u64,
}

impl Flight<'_, '_> {
    /// Follows the path in the true world until the next update of the field (returns `true`)
    /// or to the end of the path or the deadline (returns `false`; `exhausted` says which).
    fn follow(&mut self) -> bool {
        let period = self.world.current.config().update_period_s;
        let next_update = ((self.t / period).floor() + 1.0) * period;
        let until = next_update.min(self.deadline);
        if self.at_deadline() {
            return false;
        }
        if self.holding {
            self.hold_until(until);
            return !self.at_deadline();
        }
        let snap = self.world.true_current(self.t);
        while self.k + 1 < self.path.len() {
            let b = self.path[self.k + 1];
            if (b - self.pos).norm() < 1e-9 {
                self.k += 1;
                self.pos = b;
                continue;
            }
            if !self.fly_piece(&snap, b, until) {
                self.continuing = true;
                return !self.at_deadline();
            }
            self.k += 1;
        }
        false
    }

    /// Seconds held on this leg up to mission time `t`, the hold in progress included.
    fn held_s(&self, t: f64) -> f64 {
        // `0.0 +`: an empty sum is −0.
        0.0 + self.holds.iter().map(|h| h.to_s - h.from_s).sum::<f64>()
            + if self.holding {
                t - self.holds.last().map_or(t, |h| h.from_s)
            } else {
                0.0
            }
    }

    /// Whether the vehicle has reached its deadline, recorded in `exhausted` (the leg then
    /// ends where the vehicle is).
    fn at_deadline(&mut self) -> bool {
        self.exhausted = self.t >= self.deadline;
        self.exhausted
    }

    /// Flies from the vehicle's position towards path point `b` in the field `snap`, up to
    /// `next_update`: records the piece's kinematics and its violations under the vehicle's
    /// own limits, and returns whether `b` was reached.
    fn fly_piece(&mut self, snap: &CurrentSnapshot, b: Vec3, next_update: f64) -> bool {
        let (cfg, veh) = (self.cfg, &self.cfg.vehicle);
        let a = self.pos;
        let d = b - a;
        let len = d.norm();
        let e = d / len;
        let c = armsp_environment::current::CurrentSampler::velocity(snap, &((a + b) * 0.5));
        // The controller holds the surge the plan was made for (`planned_surge_max`); a speed
        // drop lowers both the speed and the surge the vehicle can give.
        let sag = self.world.faults.speed_factor(self.t);
        let surge_hold = sag * cfg.planned_surge_max();
        let m = SegmentMotion::new(
            &e,
            &c,
            sag * veh.speed_mps,
            veh.throttle.then_some(surge_hold),
        );
        if m.current_exceeded {
            self.true_viol.current += len;
        }
        let seg_t = len / m.speed;
        let (end, dt, done) = if self.t + seg_t > next_update {
            let f = (next_update - self.t) / seg_t;
            (a + d * f, next_update - self.t, false)
        } else {
            (b, seg_t, true)
        };
        let (surge, sway) = (m.surge(), m.sway());
        let horiz = (d.x * d.x + d.y * d.y).sqrt();
        let dir = if horiz > 1e-12 {
            (d.x / horiz, d.y / horiz)
        } else {
            self.prev_dir.map_or((1.0, 0.0), |(p, _)| p)
        };
        let psi = dir.1.atan2(dir.0);
        let theta = if horiz > 1e-12 {
            (-d.z / horiz).atan()
        } else {
            0.0
        };
        // Yaw rate at the junction with the previous segment, over the mean of the two
        // segments' times, as the planner measures it. A piece that continues a segment split
        // at an update has no junction; it adds to the segment's time.
        let piece_len = (end - a).norm();
        let mut psi_rate = 0.0;
        match self.prev_dir {
            Some((p, p_dt)) if self.continuing => self.prev_dir = Some((p, p_dt + dt)),
            Some((p, p_dt)) => {
                let yaw_max = veh.yaw_rate_max_deg_s.to_radians();
                let (rate, excess) = turn(p, dir, 0.5 * (seg_t + p_dt), yaw_max, true);
                psi_rate = rate;
                self.true_viol.yaw_rate += excess;
                self.prev_dir = Some((dir, dt));
            }
            None => self.prev_dir = Some((dir, dt)),
        }
        self.continuing = false;
        let v = &mut self.true_viol;
        let (surge_x, sway_x) = m.body_excess(sag * veh.surge_max_mps, veh.sway_max_mps);
        v.surge += surge_x * dt;
        v.sway += sway_x * dt;
        v.pitch += pitch_excess(&d, veh.pitch_max_deg.to_radians().tan()) * (piece_len / REF_LEN_M);
        v.depth += depth_excess(end.z, veh.depth_min_m, veh.depth_max_m)
            * (piece_len / REF_LEN_M).max(0.1);
        let mask = self.world.mask;
        if !mask.segment_clear((a.x, a.y), (end.x, end.y)) {
            v.land += mask.blocked_length((a.x, a.y), (end.x, end.y));
        }
        let mid_t = self.t + 0.5 * dt;
        self.pieces += 1;
        for o in self.true_obstacles(mid_t) {
            let d = seg_point_distance(a, end, o.centre);
            if d < o.radius_m {
                self.collisions += 1;
                self.record_contact(&o, mid_t, o.radius_m - d);
            }
        }
        let sample = |t: f64, p: Vec3, psi_rate: f64| PathSample {
            t,
            x: p.x,
            y: p.y,
            z: p.z,
            u: surge,
            v: sway,
            w: m.heave(),
            psi,
            theta,
            psi_rate,
        };
        if self.samples.is_empty() {
            self.samples.push(sample(0.0, a, 0.0));
        }
        self.t += dt;
        self.length += piece_len;
        self.samples
            .push(sample(self.t - self.t_start, end, psi_rate));
        self.pos = end;
        done
    }

    /// Starts, continues or ends a hold at mission time `t`; `ended` says why one ends.
    fn set_hold(&mut self, hold: bool, t: f64, obstacles: Vec<usize>, ended: &'static str) {
        match (self.holding, hold) {
            (false, true) => {
                self.holds.push(Hold {
                    from_s: t,
                    to_s: t,
                    obstacles,
                    ended: "leg-end",
                });
                self.holding = true;
            }
            (true, false) => {
                if let Some(h) = self.holds.last_mut() {
                    h.to_s = t;
                    h.ended = ended;
                }
                self.holding = false;
            }
            _ => {}
        }
    }

    /// Holds station at the vehicle's position until `until`: the controller keeps the vehicle
    /// where it is against the current (well within its surge for currents below its speed),
    /// and the true obstacles are checked against the held position.
    fn hold_until(&mut self, until: f64) {
        let dt = until - self.t;
        if dt <= 0.0 {
            return;
        }
        let c = armsp_environment::current::CurrentSampler::velocity(
            &self.world.true_current(self.t),
            &self.pos,
        );
        let psi = self.prev_dir.map_or(0.0, |((dx, dy), _)| dy.atan2(dx));
        let sample = move |t: f64, p: Vec3| PathSample {
            t,
            x: p.x,
            y: p.y,
            z: p.z,
            // Station-keeping: the surge cancels the current along the heading held.
            u: c.xy().norm(),
            v: 0.0,
            w: 0.0,
            psi,
            theta: 0.0,
            psi_rate: 0.0,
        };
        if self.samples.is_empty() {
            self.samples.push(sample(0.0, self.pos));
        }
        let mid_t = self.t + 0.5 * dt;
        self.pieces += 1;
        for o in self.true_obstacles(mid_t) {
            let d = (self.pos - o.centre).norm();
            if d < o.radius_m {
                self.collisions += 1;
                self.record_contact(&o, mid_t, o.radius_m - d);
            }
        }
        self.t = until;
        self.samples.push(sample(self.t - self.t_start, self.pos));
        self.continuing = false;
    }

    /// Places the obstacles of `Fault::ObstacleAhead` and `Fault::TargetBlocked` that are due
    /// (once each, at the first update of the leg at or after the fault's time): on the path,
    /// the fault's distance ahead of the vehicle, or on the leg's target.
    fn place_appearing(&mut self) {
        use crate::faults::Fault;
        for (i, f) in self.world.faults.0.iter().enumerate() {
            let id = APPEARED_ID0 + i;
            let due = (self.t_start..=self.t).contains(&f.at_s())
                && !self.appeared.iter().any(|a| a.0 == id);
            if !due {
                continue;
            }
            // Each appears only beyond the vehicle's reach now (an obstacle around the vehicle
            // is a collision no vehicle could avoid, not a test of one).
            let placed = match *f {
                Fault::TargetBlocked { radius_m, .. } => ((self.target - self.pos).norm()
                    > 2.0 * radius_m)
                    .then_some((self.target, radius_m)),
                Fault::ObstacleAhead {
                    ahead_m, radius_m, ..
                } => self.point_ahead(ahead_m, radius_m).map(|p| (p, radius_m)),
                _ => None,
            };
            if let Some((centre, radius_m)) = placed {
                self.appeared.push((id, centre, radius_m, self.t));
            }
        }
    }

    /// The point `ahead_m` ahead of the vehicle along the rest of its path, when the rest has
    /// room for an obstacle of `radius_m` there.
    fn point_ahead(&self, ahead_m: f64, radius_m: f64) -> Option<Vec3> {
        let rest: f64 = std::iter::once(&self.pos)
            .chain(&self.path[self.k + 1..])
            .zip(&self.path[self.k + 1..])
            .map(|(a, b)| (b - a).norm())
            .sum();
        if rest < ahead_m + radius_m {
            return None;
        }
        let mut left = ahead_m;
        let mut p = self.pos;
        for q in &self.path[self.k + 1..] {
            let d = (q - p).norm();
            if d >= left {
                p += (q - p) * (left / d);
                break;
            }
            left -= d;
            p = *q;
        }
        Some(p)
    }

    /// The true obstacles at `t`: the world's and those that appeared.
    fn true_obstacles(&self, t: f64) -> Vec<ObstacleState> {
        let mut v = self.world.obstacles.true_states(t);
        v.extend(
            self.appeared
                .iter()
                .map(|&(id, centre, radius_m, _)| ObstacleState {
                    id,
                    kind: ObstacleKind::QuasiStatic,
                    centre,
                    velocity: Vec3::zeros(),
                    radius_m,
                    sigma_m: 0.0,
                }),
        );
        v
    }

    /// What the sonar reports now: the world's obstacles and those that appeared, within range
    /// (an appeared one seen exactly, with the sonar's σ).
    fn sensed_obstacles(&self) -> Vec<ObstacleEstimate> {
        let mut v = self.world.sense_obstacles(&self.pos, self.t);
        let cfg = self.world.obstacles.config();
        v.extend(
            self.appeared
                .iter()
                .filter(|(_, c, r, _)| (c - self.pos).norm() - r <= cfg.sensor_range_m)
                .map(|&(id, centre, radius_m, _)| ObstacleEstimate {
                    id,
                    kind: ObstacleKind::QuasiStatic,
                    centre,
                    velocity: Vec3::zeros(),
                    radius_m,
                    sigma_m: cfg.sonar_sigma_m,
                    sigma_growth_mps: 0.0,
                    sigma_diffusion: 0.0,
                    sensed_at_s: self.t,
                    velocity_until_s: None,
                    drift: None,
                }),
        );
        v
    }

    /// Books a piece inside obstacle `o`'s sphere, `depth` metres deep, at mission time `t`.
    fn record_contact(&mut self, o: &ObstacleState, t: f64, depth: f64) {
        if let Some((id, piece)) = self.last_contact
            && id == o.id
            && piece + 1 == self.pieces
            && let Some(c) = self.contacts.iter_mut().rev().find(|c| c.obstacle == id)
        {
            c.pieces += 1;
            c.depth_m = c.depth_m.max(depth);
            self.last_contact = Some((id, self.pieces));
            return;
        }
        let est = self.path_estimates.iter().find(|e| e.id == o.id);
        self.contacts.push(Contact {
            t_s: t,
            obstacle: o.id,
            kind: o.kind,
            pieces: 1,
            depth_m: depth,
            radius_m: o.radius_m,
            true_centre: [o.centre.x, o.centre.y, o.centre.z],
            predicted: est.map(|e| {
                let (c, boundary) = e.predict(t);
                ([c.x, c.y, c.z], boundary)
            }),
            sensed_at_s: est.map(|e| e.sensed_at_s),
            path_planned_at_s: self.path_planned_at_s,
            replans_before: self.replans,
        });
        self.last_contact = Some((o.id, self.pieces));
    }

    /// At a field update: senses the obstacles and the current and decides, by the re-plan
    /// policy, whether to plan again; `None` when not.
    fn sense(&self) -> Option<Sensed> {
        let (cfg, world) = (self.cfg, self.world);
        if cfg.replan == ReplanPolicy::Never {
            return None;
        }
        let mut rest = vec![self.pos];
        rest.extend_from_slice(&self.path[self.k + 1..]);
        if rest.len() < 2 || (self.target - self.pos).norm() < 1.0 {
            return None;
        }
        let estimates = self.sensed_obstacles();
        let heading = self.path[self.k + 1] - self.pos;
        let hn = (heading.x * heading.x + heading.y * heading.y).sqrt();
        let incoming = (hn > 1e-9).then(|| (heading.x / hn, heading.y / hn));
        let replan = match cfg.replan {
            ReplanPolicy::EveryUpdate => true,
            // Cheap: the analytic fields before and after the update, on the rest of the path at
            // the search fidelity (the trigger only; a re-plan verifies what it adopts).
            ReplanPolicy::OnChange => {
                let period = world.current.config().update_period_s;
                let (old, _) = world.sensed(self.t - 0.5 * period);
                let (new, _) = world.sensed(self.t);
                let cost = |snap: &CurrentSnapshot| {
                    let view = LegView {
                        map: world.map,
                        mask: world.mask,
                        current: snap,
                        obstacles: &estimates,
                        t0: self.t,
                        incoming,
                    };
                    LegProblem::new(
                        view,
                        &world.faults.config_at(cfg, self.t),
                        self.pos,
                        self.target,
                    )
                    .ok()
                    .map(|l| l.evaluate_points_search(&rest))
                };
                match (cost(&new), cost(&old)) {
                    (Some(n), Some(o)) => {
                        !n.feasible || n.cost > o.cost * (1.0 + cfg.replan_threshold)
                    }
                    _ => false,
                }
            }
            ReplanPolicy::Never => false,
        };
        replan.then_some(Sensed {
            rest,
            estimates,
            incoming,
        })
    }

    /// Plans again from where the vehicle is to the target, warm-started from the rest of the
    /// path, and switches to the new path when Algorithm 4.1 says so.
    fn replan(&mut self, sensed: Sensed) -> Result<(), OrppError> {
        let (cfg, world) = (self.cfg, self.world);
        let (pos, t) = (self.pos, self.t);
        let (grid, sensed_field) =
            sensed_grid(world, t, leg_region(cfg, world.map, pos, self.target));
        let view = world.view(&grid, &sensed.estimates, t, sensed.incoming);
        let planning = world.faults.config_at(cfg, t);
        let Ok(leg) = LegProblem::new(view, &planning, pos, self.target) else {
            return Ok(());
        };
        let e_rest = leg.evaluate_points(&sensed.rest, None);
        let warm = vec![leg.follow_polyline(&sensed.rest)];
        // A path that is still feasible is only improved on (a warm re-plan with its own
        // budget). One that the new information made infeasible is first repaired by that
        // same local search (`repair_first`); when the repair finds nothing feasible (or
        // without it) it gets a full plan with the reference fallback, as a first plan does,
        // because following it means violating a constraint (docs/MODEL.md, "Execution and
        // re-planning").
        let urgent = !e_rest.feasible;
        let seed = self
            .seed
            .wrapping_add(self.updates.wrapping_mul(0x9E37_79B9));
        let warm_plan = |warm: Vec<Vec<f64>>| {
            plan_leg(
                &leg,
                (self.make_solver)(cfg.replan_population()),
                &cfg.replan_budget(),
                seed,
                warm,
            )
        };
        let (p, kind) = if !urgent {
            (warm_plan(warm)?, PlanKind::Refine)
        } else {
            let repair = if cfg.repairs_first() {
                Some(warm_plan(warm.clone())?)
            } else {
                None
            };
            match repair {
                Some(r) if r.eval.feasible => (r, PlanKind::Repair),
                repair => {
                    let mut p = planner::first_plan(&leg, self.make_solver, seed, warm)?;
                    // The record accounts for both searches.
                    if let Some(r) = repair {
                        p.evals += r.evals;
                        p.cpu_s += r.cpu_s;
                    }
                    (p, PlanKind::Full)
                }
            }
        };
        self.cpu += p.cpu_s;
        self.attempts += 1;
        // Switch to a feasible path that is better, or to any feasible one when the old path
        // became infeasible (Algorithm 4.1). When the vehicle is already within an obstacle's
        // predicted boundary no path from where it is can be feasible; then it takes a path
        // that enters the boundaries less (a lower cost) and breaks nothing else — an escape.
        // Other infeasible paths are never taken: their lower cost may trade an obstacle entry
        // for a kink no vehicle can fly. Every cost compared here is at the reference fidelity.
        //
        // An escape is for a vehicle inside a boundary. From outside, a path that enters one
        // less still enters it: the vehicle holds station instead (while its own position stays
        // clear and for at most `hold_max_s`), re-planning at each update until a path avoids
        // the obstacles or the old one is clear again.
        let period = world.current.config().update_period_s;
        let inside_now = sensed.estimates.iter().any(|e| {
            let (c, b) = e.predict(t);
            (pos - c).norm() < b
        });
        let better_feasible = p.eval.feasible && (p.eval.cost < e_rest.cost || !e_rest.feasible);
        let threatened: Vec<usize> =
            if !better_feasible && e_rest.violations.obstacle > 0.0 && !inside_now {
                threats_ahead(
                    &sensed.estimates,
                    &sensed.rest,
                    t,
                    e_rest.time_s,
                    cfg.hold_horizon_s,
                )
            } else {
                Vec::new()
            };
        let hold_point_safe = sensed.estimates.iter().all(|e| {
            [t, t + 0.5 * period, t + period].iter().all(|&tau| {
                let (c, b) = e.predict(tau);
                (pos - c).norm() >= b
            })
        });
        // Cornered: the path ahead enters a boundary within the horizon, and a predicted
        // boundary reaches the vehicle's own position before the next update, so holding is no
        // refuge. Then, as from inside a boundary, an escape may be taken; failing that the
        // vehicle turns back at once (below) rather than fly on into the conflict.
        let cornered = !threatened.is_empty() && !hold_point_safe && cfg.hold_max_s > 0.0;
        // (`hold_max_s = 0` restores the escape from outside as well: flying on, as before.)
        let escape = (inside_now || cornered || cfg.hold_max_s == 0.0)
            && !e_rest.feasible
            && p.eval.cost < e_rest.cost
            && p.eval.violations.none_but_obstacles();
        let adopt = better_feasible || escape;
        let threatened = if adopt { Vec::new() } else { threatened };
        // The way ahead is blocked at this update: the rest of the path enters a predicted
        // boundary and nothing was adopted. A leg gives up (turns back) when it is blocked and
        // either its holds have reached `hold_max_s` or it has overrun its first plan's time
        // by `hold_max_s` (flying on towards conflicts past the horizon, adopting paths that
        // the next update finds blocked again), so it cannot wander round an obstacle for
        // longer than a hold would last.
        let blocked_now =
            cfg.hold_max_s > 0.0 && !adopt && e_rest.violations.obstacle > 0.0 && !inside_now;
        let held_s = self.held_s(t);
        let overrun_s = t - self.t_start - self.plans[0].eval.time_s;
        let within_limit =
            held_s + period <= cfg.hold_max_s && overrun_s + period <= cfg.hold_max_s;
        let want_hold = !threatened.is_empty() && cfg.hold_max_s > 0.0;
        let new_path = leg.points(&p.x);
        // Blocked by obstacles that sit across the way and are expected to stay there past the
        // holds left (quasi-static ones, or a random walk that must wander further than it
        // spreads in that time): neither flying on nor holding will get through, so the vehicle
        // turns back at once when the Synchron has a way round the edge (docs/MODEL.md
        // "Holding off an obstacle").
        let staying =
            if blocked_now && within_limit && !cornered && self.way_round && cfg.turn_back_early {
                let allowance = cfg.hold_max_s - held_s.max(overrun_s);
                let stay = |path: &[Vec3], time_s: f64| {
                    expected_stay(&sensed.estimates, path, t, time_s, allowance, period)
                };
                match stay(&sensed.rest, e_rest.time_s) {
                    Stay::Beyond(across)
                        if matches!(stay(&new_path, p.eval.time_s), Stay::Beyond(_)) =>
                    {
                        Some(across)
                    }
                    _ => None,
                }
            } else {
                None
            };
        // Blocked as long as allowed, cornered, or by obstacles that stay: turn back to the
        // leg's start (the Synchron then routes round the edge), if a path there is clear.
        let give_up = blocked_now
            && (!within_limit || cornered || staying.is_some())
            && self.retreat.is_none();
        self.plans.push(PlanRecord::searched(
            t - self.t_start,
            kind,
            adopt,
            &new_path,
            &p,
            sensed_field,
        ));
        if adopt {
            self.adopt(new_path, &sensed.estimates, t);
        } else if give_up {
            // The obstacles it gives way to: those threatening within the horizon, else those
            // expected to stay across the path, else every one the rest of the path meets.
            let blocking = match (&staying, threatened.is_empty()) {
                (_, false) => threatened.clone(),
                (Some(across), true) => across.clone(),
                (None, true) => threats_ahead(
                    &sensed.estimates,
                    &sensed.rest,
                    t,
                    e_rest.time_s,
                    f64::INFINITY,
                ),
            };
            self.turn_back(&sensed, sensed_field, blocking)?;
        }
        // A vehicle that could not turn back holds where it may.
        let hold = want_hold && hold_point_safe && within_limit && self.retreat.is_none();
        self.set_hold(
            hold,
            t,
            threatened,
            if !want_hold {
                "clear"
            } else if !hold_point_safe {
                "unsafe"
            } else if staying.is_some() {
                "staying"
            } else {
                "limit"
            },
        );
        Ok(())
    }

    /// Switches to `path`, planned at `t` with `estimates`.
    fn adopt(&mut self, path: Vec<Vec3>, estimates: &[ObstacleEstimate], t: f64) {
        self.continuing = false;
        self.path_estimates = estimates.to_vec();
        self.path_planned_at_s = t;
        self.path = path;
        self.k = 0;
        self.pos = self.path[0];
        self.replans += 1;
    }

    /// Plans a way from here to each refuge — the leg's start unless the request offered
    /// others — and takes the feasible one whose path time plus the refuge's `then_s` is least
    /// (the leg then ends there, [`ExecutedLeg::returned`]); when none is feasible the vehicle
    /// flies on as it was. A refuge within a metre is no retreat: the vehicle is there.
    fn turn_back(
        &mut self,
        sensed: &Sensed,
        sensed_field: SensedField,
        blocking: Vec<usize>,
    ) -> Result<(), OrppError> {
        let (cfg, world) = (self.cfg, self.world);
        let (pos, t) = (self.pos, self.t);
        let planning = world.faults.config_at(cfg, t);
        // `(path time + then, refuge, path, plan record)` of the best feasible way.
        let mut best: Option<(f64, usize, Vec<Vec3>, usize)> = None;
        for n in 0..self.refuges.len() {
            let refuge = self.refuges[n];
            let to = refuge.position;
            if (to - pos).norm() < 1.0 {
                continue;
            }
            let (grid, _) = sensed_grid(world, t, leg_region(cfg, world.map, pos, to));
            let view = world.view(&grid, &sensed.estimates, t, sensed.incoming);
            let Ok(leg) = LegProblem::new(view, &planning, pos, to) else {
                continue;
            };
            let seed = (self.seed ^ 0xB4C4_0000_u64.wrapping_add(self.updates))
                .wrapping_add((n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let p = planner::first_plan(&leg, self.make_solver, seed, Vec::new())?;
            self.cpu += p.cpu_s;
            self.attempts += 1;
            let path = leg.points(&p.x);
            self.plans.push(PlanRecord::searched(
                t - self.t_start,
                PlanKind::Return,
                false,
                &path,
                &p,
                sensed_field,
            ));
            let value = p.eval.time_s + refuge.then_s;
            if p.eval.feasible && best.as_ref().is_none_or(|b| value < b.0) {
                best = Some((value, n, path, self.plans.len() - 1));
            }
        }
        if let Some((_, n, path, record)) = best {
            self.plans[record].adopted = true;
            let target = self.target;
            let target_covered = sensed.estimates.iter().any(|e| {
                blocking.contains(&e.id)
                    && (target - e.centre_at(t)).norm() < e.radius_m + 2.0 * e.sigma_m
            });
            self.retreat = Some(Retreat {
                refuge: self.offered.then_some(n),
                at_s: t,
                blocking,
                target_covered,
            });
            self.target = self.refuges[n].position;
            self.adopt(path, &sensed.estimates, t);
        }
        Ok(())
    }

    fn finish(mut self, obstacles_start: Vec<ObstacleState>) -> ExecutedLeg {
        let t = self.t;
        self.set_hold(false, t, Vec::new(), "leg-end");
        let exhausted = self.exhausted.then(|| {
            format!(
                "the endurance ran out at {:.0} s, {:.0} m from the target",
                self.t,
                (self.target - self.pos).norm()
            )
        });
        ExecutedLeg {
            feasible: true,
            reason: exhausted.or_else(|| {
                self.retreat.as_ref().map(|r| {
                    format!(
                        "turned back at {:.0} s: obstacle(s) {:?} blocked the way ({:.0} s held, \
                     {:.0} s into a leg planned for {:.0} s)",
                        r.at_s,
                        r.blocking,
                        // `0.0 +`: an empty sum is −0.
                        0.0 + self.holds.iter().map(|h| h.to_s - h.from_s).sum::<f64>(),
                        r.at_s - self.t_start,
                        self.plans[0].eval.time_s
                    )
                })
            }),
            // A retreat ends at the leg's start: the target was not reached.
            reached: self.retreat.is_none()
                && !self.exhausted
                && (self.pos - self.target).norm() < 1e-6,
            samples: self.samples,
            planned_samples: Vec::new(),
            time_s: self.t - self.t_start,
            length_m: self.length,
            planned_time_s: self.plans[0].eval.time_s,
            replans: self.replans,
            replan_attempts: self.attempts,
            plans: self.plans,
            true_violations: self.true_viol,
            collisions: self.collisions,
            contacts: self.contacts,
            holds: self.holds,
            returned: self.retreat,
            exhausted: self.exhausted,
            appeared: self
                .appeared
                .iter()
                .map(|&(id, c, radius_m, t_s)| Appeared {
                    id,
                    t_s,
                    centre: [c.x, c.y, c.z],
                    radius_m,
                })
                .collect(),
            cpu_s: self.cpu,
            obstacles_start,
            obstacles_end: self.world.obstacles.true_states(self.t),
        }
    }
}

fn pts(p: &[Vec3]) -> Vec<[f64; 3]> {
    p.iter().map(|v| [v.x, v.y, v.z]).collect()
}

/// The sensed obstacles whose predicted boundary the rest of the path `rest` enters within its
/// first `horizon_s` of flight, each checked at the time the vehicle would reach the segment
/// (the path's time `rest_time_s` spread along it by length; docs/MODEL.md, "Holding off an
/// obstacle"). A conflict predicted further ahead is left to the re-plans of the updates to
/// come: its boundary, grown by the prediction horizon, shrinks as the vehicle closes in and
/// senses again.
fn threats_ahead(
    estimates: &[ObstacleEstimate],
    rest: &[Vec3],
    t: f64,
    rest_time_s: f64,
    horizon_s: f64,
) -> Vec<usize> {
    let ahead: Vec<(Vec3, Vec3, f64)> = timed_segments(rest, t, rest_time_s)
        .into_iter()
        .take_while(|&(_, _, mid_t)| mid_t - t <= horizon_s)
        .collect();
    estimates
        .iter()
        .filter(|e| {
            ahead.iter().any(|&(a, b, tau)| {
                let (c, r) = e.predict(tau);
                seg_point_distance(a, b, c) < r
            })
        })
        .map(|e| e.id)
        .collect()
}

/// The sensed obstacles (`estimates`, e.g. what the sonar reports from `from` at `t_s`) whose
/// predicted boundary (`r + 2σ`, σ grown after sensing) comes within `margin_m` of the
/// straight leg `from → to` at some time of the window `[t_s, t_s + duration_s]` (predicted at
/// most every 30 s): the obstacles that may block the leg before it is flown (the Synchron's
/// contingency check, docs/MODEL.md "A way home for a threatened leg").
pub fn leg_threats(
    estimates: &[ObstacleEstimate],
    from: Vec3,
    to: Vec3,
    t_s: f64,
    duration_s: f64,
    margin_m: f64,
) -> Vec<usize> {
    let duration = if duration_s.is_finite() {
        duration_s.max(0.0)
    } else {
        0.0
    };
    let steps = (duration / 30.0).ceil().clamp(1.0, 1000.0) as u32;
    estimates
        .iter()
        .filter(|e| {
            (0..=steps).any(|q| {
                let (c, r) = e.predict(t_s + duration * f64::from(q) / f64::from(steps));
                seg_point_distance(from, to, c) - r < margin_m
            })
        })
        .map(|e| e.id)
        .collect()
}

/// The segments of `rest`, flown from `t` in `rest_time_s` (spread along it by length), each
/// with the mission time at its middle; none when the path has no length or no finite time.
fn timed_segments(rest: &[Vec3], t: f64, rest_time_s: f64) -> Vec<(Vec3, Vec3, f64)> {
    let length: f64 = rest.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    if length <= 0.0 || !rest_time_s.is_finite() {
        return Vec::new();
    }
    let s_per_m = rest_time_s / length;
    let mut at = 0.0;
    rest.windows(2)
        .map(|w| {
            let len = (w[1] - w[0]).norm();
            let mid_t = t + (at + 0.5 * len) * s_per_m;
            at += len;
            (w[0], w[1], mid_t)
        })
        .collect()
}

/// How long sensed obstacles are expected to stay across a path: the answer of
/// [`expected_stay`].
#[derive(Debug, Clone, PartialEq)]
enum Stay {
    /// No obstacle's boundary at its sensing uncertainty (`r + 2σ`, σ not grown) reaches the
    /// path at the time of passage: the conflict comes from the prediction's growing
    /// uncertainty alone, and may vanish as the vehicle closes in.
    Uncertain,
    /// The obstacles across the path are expected to have left it after a hold of this many
    /// seconds.
    Clears(f64),
    /// Not within the allowance examined: the obstacles across the path, by id.
    Beyond(Vec<usize>),
}

/// How long the obstacles that sit across `rest` (flown from `t` at its evaluated pace
/// `rest_time_s`, spread along it by length) are expected to stay there, looked at for holds
/// of 0, `step_s`, 2 `step_s`, … up to `allowance_s` (issue #9, docs/MODEL.md "Holding off an
/// obstacle"). An obstacle sits across the path by its penetration `p`: the most its boundary at
/// sensing (`r + 2σ₀`, about the centre predicted for the moment of passage) reaches over the
/// path. After a hold `D` it has left when its predicted motion has taken it off (`p ≤ 0`), or
/// when its random walk (diffusion `d`, m/√s per axis) spreads as far as it must move,
/// `d √D ≥ p`. A quasi-static obstacle (no drift, no diffusion) never leaves.
fn expected_stay(
    estimates: &[ObstacleEstimate],
    rest: &[Vec3],
    t: f64,
    rest_time_s: f64,
    allowance_s: f64,
    step_s: f64,
) -> Stay {
    let segments = timed_segments(rest, t, rest_time_s);
    if segments.is_empty() || step_s <= 0.0 {
        return Stay::Uncertain;
    }
    let penetration = |e: &ObstacleEstimate, delay: f64| {
        segments
            .iter()
            .map(|&(a, b, tau)| {
                e.radius_m + 2.0 * e.sigma_m - seg_point_distance(a, b, e.centre_at(tau + delay))
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let across: Vec<&ObstacleEstimate> = estimates
        .iter()
        .filter(|e| penetration(e, 0.0) > 0.0)
        .collect();
    if across.is_empty() {
        return Stay::Uncertain;
    }
    let mut delay = 0.0;
    while delay <= allowance_s {
        let left = across.iter().all(|e| {
            let p = penetration(e, delay);
            p <= 0.0 || e.sigma_diffusion * delay.sqrt() >= p
        });
        if left {
            return Stay::Clears(delay);
        }
        delay += step_s;
    }
    Stay::Beyond(across.iter().map(|e| e.id).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An obstacle crossing a straight 1000 m path 600 m ahead, at the time the vehicle gets
    /// there (it moves 1 m/s towards the path, from 300 m off it): a threat within a 300 s
    /// horizon of a 500 s flight, none within 120 s; one on the path now but gone by then
    /// threatens nothing.
    #[test]
    fn a_threat_is_a_predicted_conflict_within_the_horizon_at_the_time_of_passage() {
        let rest: Vec<Vec3> = (0..=100)
            .map(|i| Vec3::new(10.0 * f64::from(i), 0.0, 20.0))
            .collect();
        let estimate = |id, centre: Vec3, velocity: Vec3| ObstacleEstimate {
            id,
            kind: armsp_environment::obstacles::ObstacleKind::QuasiStatic,
            centre,
            velocity,
            radius_m: 20.0,
            sigma_m: 5.0,
            sigma_growth_mps: 0.0,
            sigma_diffusion: 0.0,
            sensed_at_s: 100.0,
            velocity_until_s: None,
            drift: None,
        };
        // Reaches (600, 0) at 100 + 300 s, when the vehicle (2 m/s) is there.
        let crossing = estimate(0, Vec3::new(600.0, -300.0, 20.0), Vec3::new(0.0, 1.0, 0.0));
        // On the path at 100 s, 60 m off it 30 s later, while the vehicle is 940 m away from it.
        let leaving = estimate(1, Vec3::new(950.0, 0.0, 20.0), Vec3::new(0.0, 2.0, 0.0));
        let both = [crossing, leaving];
        assert_eq!(threats_ahead(&both, &rest, 100.0, 500.0, 320.0), vec![0]);
        assert!(threats_ahead(&both, &rest, 100.0, 500.0, 120.0).is_empty());
        assert!(threats_ahead(&both, &rest, 100.0, f64::NAN, 1e4).is_empty());
    }

    /// Obstacles near a straight 1000 m leg flown in 500 s from t = 100 s: one whose boundary
    /// is 100 m off the leg threatens it within a 120 m margin, not within 80 m; one 300 m off
    /// moving towards the leg at 1 m/s reaches it within the window; one 400 m behind the
    /// leg's start, still, does not.
    #[test]
    fn a_leg_is_threatened_by_an_obstacle_predicted_near_it_while_it_is_flown() {
        use armsp_environment::obstacles::ObstacleKind;
        let estimate = |id, centre: Vec3, velocity: Vec3| ObstacleEstimate {
            id,
            kind: ObstacleKind::CurrentDriven,
            centre,
            velocity,
            radius_m: 40.0,
            sigma_m: 5.0,
            sigma_growth_mps: 0.0,
            sigma_diffusion: 0.0,
            sensed_at_s: 100.0,
            velocity_until_s: None,
            drift: None,
        };
        let (a, b) = (Vec3::new(0.0, 0.0, 20.0), Vec3::new(1000.0, 0.0, 20.0));
        let still = Vec3::zeros();
        let near = estimate(1, Vec3::new(500.0, 150.0, 20.0), still);
        let closing = estimate(2, Vec3::new(700.0, -300.0, 20.0), Vec3::new(0.0, 1.0, 0.0));
        let behind = estimate(3, Vec3::new(-450.0, 0.0, 20.0), still);
        let all = [near.clone(), closing, behind];
        assert_eq!(leg_threats(&all, a, b, 100.0, 500.0, 120.0), vec![1, 2]);
        assert_eq!(leg_threats(&all, a, b, 100.0, 500.0, 80.0), vec![2]);
        // Over a 100 s window the closing one is still 200 m off the leg.
        assert!(leg_threats(&all, a, b, 100.0, 100.0, 80.0).is_empty());
        assert_eq!(leg_threats(&[near], a, b, 100.0, f64::NAN, 120.0), vec![1]);
    }

    /// How long obstacles stay across a straight 1000 m path flown in 500 s from t = 100 s:
    /// a quasi-static one for ever; a random walk (1.83 m/√s) that reaches 10 m over the path
    /// leaves after (10 / 1.83)² ≈ 30 s, held 60 s at the update step; one that reaches 40 m
    /// over it needs ≈ 478 s, past a 300 s allowance; one 55 m off the path conflicts only
    /// through its growing uncertainty; one crossing at 1 m/s has moved off after 60 s.
    #[test]
    fn an_obstacle_stays_until_its_motion_or_its_walk_takes_it_off_the_path() {
        use armsp_environment::obstacles::ObstacleKind;
        let rest: Vec<Vec3> = (0..=100)
            .map(|i| Vec3::new(10.0 * f64::from(i), 0.0, 20.0))
            .collect();
        let estimate = |kind, off_m: f64, velocity: Vec3, diffusion: f64| ObstacleEstimate {
            id: 7,
            kind,
            centre: Vec3::new(800.0, off_m, 20.0),
            velocity,
            radius_m: 40.0,
            sigma_m: 5.0,
            sigma_growth_mps: 0.0,
            sigma_diffusion: diffusion,
            sensed_at_s: 100.0,
            velocity_until_s: None,
            drift: None,
        };
        let stay = |e: ObstacleEstimate| expected_stay(&[e], &rest, 100.0, 500.0, 300.0, 60.0);
        let still = Vec3::zeros();
        assert_eq!(
            stay(estimate(ObstacleKind::QuasiStatic, 0.0, still, 0.0)),
            Stay::Beyond(vec![7])
        );
        // Boundary 50 m: 40 m off reaches 10 m over the path, 10 m off reaches 40 m over it.
        let walk = |off| estimate(ObstacleKind::Moving, off, still, 1.83);
        assert_eq!(stay(walk(40.0)), Stay::Clears(60.0));
        assert_eq!(stay(walk(-10.0)), Stay::Beyond(vec![7]));
        assert_eq!(stay(walk(55.0)), Stay::Uncertain);
        // Crossing at 1 m/s: 27 m from the path at its closest to the vehicle's passage, 80 m
        // after a 60 s hold.
        let crossing = estimate(
            ObstacleKind::CurrentDriven,
            -370.0,
            Vec3::new(0.0, 1.0, 0.0),
            0.0,
        );
        assert_eq!(stay(crossing), Stay::Clears(60.0));
        // No allowance left: only an obstacle off the path already counts as gone.
        assert_eq!(
            expected_stay(&[walk(40.0)], &rest, 100.0, 500.0, 0.0, 60.0),
            Stay::Beyond(vec![7])
        );
    }

    fn leg(feasible: bool, collisions: usize, reached: bool, v: Violations) -> ExecutedLeg {
        ExecutedLeg {
            feasible,
            reason: (!feasible).then(|| v.reason()),
            reached,
            true_violations: v,
            collisions,
            ..ExecutedLeg::not_flown("")
        }
    }

    #[test]
    fn failures_name_what_went_wrong_most_decisive_first() {
        let ok = leg(true, 0, true, Violations::default());
        assert!(ok.succeeded() && ok.failures().is_empty());

        let sway = Violations {
            sway: 2.0,
            yaw_rate: 0.1,
            ..Default::default()
        };
        let unflown = leg(false, 0, false, sway);
        assert_eq!(
            unflown.failures(),
            vec![LegFailure::NoFeasiblePlan {
                violations: sway,
                reason: sway.reason()
            }]
        );
        assert_eq!(
            unflown.failures()[0].to_string(),
            "no feasible plan: sway above its limit; yaw rate above its limit"
        );
        assert_eq!(
            unflown.failures()[0].class(),
            "no feasible plan (sway+yaw rate)"
        );
        assert!(!unflown.succeeded());

        let crash = leg(true, 3, false, sway);
        let f = crash.failures();
        assert_eq!(
            f,
            vec![
                LegFailure::Collision(3),
                LegFailure::NotReached,
                LegFailure::Violated(sway)
            ]
        );
        assert_eq!(f[0].class(), "collision");
        assert_eq!(
            f[0].to_string(),
            "entered an obstacle's true sphere on 3 segment(s)"
        );
        assert_eq!(f[2].class(), "sway+yaw rate violated in the true world");
        assert!(f[2].to_string().starts_with("flown: sway above its limit"));
    }
}
