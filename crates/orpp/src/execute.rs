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

use environment::Vec3;
use environment::current::{CurrentGrid, CurrentModel, CurrentSampler};
use environment::map::{CellMask, TerrainMap};
use environment::obstacles::{ObstacleField, ObstacleState};
use metaheur::Solver;
use serde::Serialize;

use crate::config::{OrppConfig, ReplanPolicy};
use crate::error::OrppError;
use crate::eval::{
    LegProblem, LegView, PathEval, PathSample, REF_LEN_M, Violations, depth_excess,
    seg_point_distance, turn_allowance,
};
use crate::planner::plan_leg_with_fallback;

/// The true world a leg is executed in.
pub struct World<'a> {
    /// Terrain.
    pub map: &'a TerrainMap,
    /// Coast dilated by the planner's clearance.
    pub mask: &'a CellMask,
    /// The true current.
    pub current: &'a CurrentModel,
    /// The true obstacles (and their sonar).
    pub obstacles: &'a ObstacleField,
}

/// One path planned during a leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanRecord {
    /// Time of planning since the leg's start, seconds.
    pub t_s: f64,
    /// Whether the vehicle switched to it.
    pub adopted: bool,
    /// Its sampled points.
    pub points: Vec<[f64; 3]>,
    /// Its evaluation when planned.
    pub eval: PathEval,
    /// CPU seconds of the planning.
    pub cpu_s: f64,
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
    /// CPU seconds spent planning.
    pub cpu_s: f64,
    /// True obstacle states when the leg started and when it ended.
    pub obstacles_start: Vec<ObstacleState>,
    /// True obstacle states at the end.
    pub obstacles_end: Vec<ObstacleState>,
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

/// The current as sensed at `t`: the snapshot in force, gridded over `region`.
fn sensed_grid(world: &World<'_>, t: f64, region: [f64; 4]) -> CurrentGrid {
    let snap = Arc::new(world.current.snapshot(t));
    CurrentGrid::lazy(snap, region, world.current.config().grid_spacing_m)
}

fn leg_region(cfg: &OrppConfig, map: &TerrainMap, a: Vec3, b: Vec3) -> [f64; 4] {
    let m = (cfg.margin_frac * (b - a).norm()).max(cfg.margin_min_m) + 50.0;
    [
        (a.x.min(b.x) - m).max(0.0),
        (a.y.min(b.y) - m).max(0.0),
        (a.x.max(b.x) + m).min(map.width_m()),
        (a.y.max(b.y) + m).min(map.height_m()),
    ]
}

/// Plans the leg `start → target` as the vehicle would at mission time `t`, from what it
/// senses at `start` then (used to plan the next leg while the current one is flown).
pub fn plan_at(
    world: &World<'_>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t: f64,
    seed: u64,
    make_solver: &dyn Fn() -> Box<dyn Solver + Send>,
) -> Result<crate::planner::LegPlan, OrppError> {
    let region = leg_region(cfg, world.map, start, target);
    let grid = sensed_grid(world, t, region);
    let estimates = world.obstacles.sense(&start, t);
    let view = LegView {
        map: world.map,
        mask: world.mask,
        current: &grid,
        obstacles: &estimates,
        t0: t,
        incoming: None,
    };
    let leg = LegProblem::new(view, cfg, start, target)?;
    plan_leg_with_fallback(
        &leg,
        make_solver(),
        Some(make_solver()),
        cfg.iterations,
        seed,
        Vec::new(),
    )
}

/// Executes the leg `start → target` from mission time `t_start`; `make_solver` gives a
/// fresh solver for each (re-)plan. An `initial` plan (interior control points made earlier,
/// e.g. by [`plan_at`] for the expected arrival time) is followed if it is still feasible
/// under what the vehicle senses at `t_start`; otherwise it seeds a new plan.
#[allow(clippy::too_many_arguments)]
pub fn execute_leg(
    world: &World<'_>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t_start: f64,
    seed: u64,
    make_solver: &dyn Fn() -> Box<dyn Solver + Send>,
    initial: Option<Vec<f64>>,
) -> Result<ExecutedLeg, OrppError> {
    let region = leg_region(cfg, world.map, start, target);
    let grid = sensed_grid(world, t_start, region);
    let estimates = world.obstacles.sense(&start, t_start);
    let view = LegView {
        map: world.map,
        mask: world.mask,
        current: &grid,
        obstacles: &estimates,
        t0: t_start,
        incoming: None,
    };
    let leg = LegProblem::new(view, cfg, start, target)?;
    let reuse = initial
        .filter(|x| x.len() == 3 * (cfg.control_points - 2))
        .map(|x| {
            let e = leg.evaluate(&x);
            (x, e)
        });
    let plan = match reuse {
        Some((x, e)) if e.feasible => {
            let mut samples = Vec::new();
            let eval = leg.evaluate_with(&x, Some(&mut samples));
            crate::planner::LegPlan {
                control_points: leg
                    .control_points(&x)
                    .iter()
                    .map(|p| [p.x, p.y, p.z])
                    .collect(),
                x,
                eval,
                samples,
                cpu_s: 0.0,
                evals: 1,
                iterations: 0,
                history: Vec::new(),
                from_reference: false,
            }
        }
        // An infeasible initial plan seeds the new one.
        stale => plan_leg_with_fallback(
            &leg,
            make_solver(),
            Some(make_solver()),
            cfg.iterations,
            seed,
            stale.map(|(x, _)| x).into_iter().collect(),
        )?,
    };
    let mut cpu = plan.cpu_s;
    let mut path = leg.points(&plan.x);
    let mut plans = vec![PlanRecord {
        t_s: 0.0,
        adopted: plan.eval.feasible,
        points: pts(&path),
        eval: plan.eval,
        cpu_s: plan.cpu_s,
    }];
    let obstacles_start = world.obstacles.true_states(t_start);
    if !plan.eval.feasible {
        return Ok(ExecutedLeg {
            planned_samples: plan.samples,
            planned_time_s: plan.eval.time_s,
            plans,
            true_violations: plan.eval.violations,
            cpu_s: cpu,
            obstacles_end: obstacles_start.clone(),
            obstacles_start,
            ..ExecutedLeg::not_flown(plan.eval.violations.reason())
        });
    }
    let period = world.current.config().update_period_s;
    let veh = &cfg.vehicle;
    let surge_hold = veh.surge_max_mps * (1.0 - cfg.limit_margin);
    let mut t = t_start;
    let mut samples: Vec<PathSample> = Vec::new();
    let mut length = 0.0;
    let mut k = 0usize; // index of the path point the vehicle last passed
    let mut pos = start;
    let mut replans = 0;
    let mut attempts = 0;
    let mut true_viol = Violations::default();
    let mut collisions = 0;
    // Heading and duration so far of the segment last flown, and whether the next piece
    // continues it (it was split at an update and the path was kept).
    let mut prev_psi: Option<(f64, f64)> = None;
    let mut continuing = false;
    let mut step = 0u64;
    loop {
        // Follow the path until the next update of the field, or to the end.
        let next_update = ((t / period).floor() + 1.0) * period;
        let snap = world.current.snapshot(t);
        let mut reached_update = false;
        while k + 1 < path.len() {
            let (a, b) = (pos, path[k + 1]);
            let d = b - a;
            let len = d.norm();
            if len < 1e-9 {
                k += 1;
                pos = b;
                continue;
            }
            let e = d / len;
            let c = snap.velocity(&((a + b) * 0.5));
            let ce = c.dot(&e);
            let disc = veh.speed_mps * veh.speed_mps - (c.norm_squared() - ce * ce).max(0.0);
            let mut s = if disc >= 0.0 { ce + disc.sqrt() } else { -1.0 };
            if s <= 0.0 {
                true_viol.current += len;
                s = 0.05 * veh.speed_mps;
            } else if veh.throttle {
                // The controller holds the surge the plan was made for: the tightened limit.
                s = crate::eval::throttled_speed(&e, &c, s, surge_hold);
            }
            let seg_t = len / s;
            let (end, dt, done) = if t + seg_t > next_update {
                let f = (next_update - t) / seg_t;
                (a + d * f, next_update - t, false)
            } else {
                (b, seg_t, true)
            };
            // Sample kinematics on the executed piece.
            let g = e * s;
            let vr = g - c;
            let n = (vr.x * vr.x + vr.y * vr.y).sqrt().max(1e-12);
            let (hx, hy) = (vr.x / n, vr.y / n);
            let surge = g.x * hx + g.y * hy;
            let sway = -g.x * hy + g.y * hx;
            let horiz = (d.x * d.x + d.y * d.y).sqrt();
            let psi = d.y.atan2(d.x);
            let theta = if horiz > 1e-12 {
                (-d.z / horiz).atan()
            } else {
                0.0
            };
            // Yaw rate at the junction with the previous segment, over the mean of the two
            // segments' times, as the planner measures it. A piece that continues a segment
            // split at an update has no junction; it adds to the segment's time.
            let piece_len = (end - a).norm();
            let mut psi_rate = 0.0;
            match prev_psi {
                Some((p, p_dt)) if continuing => prev_psi = Some((p, p_dt + dt)),
                Some((p, p_dt)) => {
                    let dpsi = wrap(psi - p);
                    let dtm = 0.5 * (seg_t + p_dt);
                    if dtm > 1e-9 {
                        psi_rate = dpsi / dtm;
                    }
                    let allowed = turn_allowance(veh.yaw_rate_max_deg_s.to_radians(), dtm);
                    true_viol.yaw_rate += (dpsi.abs() - allowed).max(0.0);
                    prev_psi = Some((psi, dt));
                }
                None => prev_psi = Some((psi, dt)),
            }
            continuing = false;
            true_viol.surge += (surge - veh.surge_max_mps).max(0.0) * dt;
            true_viol.sway += (sway.abs() - veh.sway_max_mps).max(0.0) * dt;
            true_viol.pitch +=
                (theta.abs() - veh.pitch_max_deg.to_radians()).max(0.0) * (piece_len / REF_LEN_M);
            true_viol.depth += depth_excess(end.z, veh.depth_min_m, veh.depth_max_m)
                * (piece_len / REF_LEN_M).max(0.1);
            if !world.mask.segment_clear((a.x, a.y), (end.x, end.y)) {
                true_viol.land += world.mask.blocked_length((a.x, a.y), (end.x, end.y));
            }
            let mid_t = t + 0.5 * dt;
            for s_ in world.obstacles.true_states(mid_t) {
                if seg_point_distance(a, end, s_.centre) < s_.radius_m {
                    collisions += 1;
                }
            }
            if samples.is_empty() {
                samples.push(PathSample {
                    t: 0.0,
                    x: a.x,
                    y: a.y,
                    z: a.z,
                    u: surge,
                    v: sway,
                    w: g.z,
                    psi,
                    theta,
                    psi_rate: 0.0,
                });
            }
            t += dt;
            length += (end - a).norm();
            samples.push(PathSample {
                t: t - t_start,
                x: end.x,
                y: end.y,
                z: end.z,
                u: surge,
                v: sway,
                w: g.z,
                psi,
                theta,
                psi_rate,
            });
            pos = end;
            if done {
                k += 1;
            } else {
                reached_update = true;
                continuing = true;
                break;
            }
        }
        if !reached_update {
            break; // at the target
        }
        step += 1;
        if cfg.replan == ReplanPolicy::Never {
            continue;
        }
        // An update: sense, and decide whether to plan again.
        let mut rest = vec![pos];
        rest.extend_from_slice(&path[k + 1..]);
        if rest.len() < 2 || (target - pos).norm() < 1.0 {
            continue;
        }
        let region = leg_region(cfg, world.map, pos, target);
        let estimates = world.obstacles.sense(&pos, t);
        let heading = path[k + 1] - pos;
        let hn = (heading.x * heading.x + heading.y * heading.y).sqrt();
        let incoming = (hn > 1e-9).then(|| (heading.x / hn, heading.y / hn));
        let new_snap = world.current.snapshot(t);
        let replan = match cfg.replan {
            ReplanPolicy::EveryUpdate => true,
            ReplanPolicy::OnChange => {
                // Cheap: the analytic field on the rest of the path only.
                let view_new = LegView {
                    map: world.map,
                    mask: world.mask,
                    current: &new_snap,
                    obstacles: &estimates,
                    t0: t,
                    incoming,
                };
                let view_old = LegView {
                    map: world.map,
                    mask: world.mask,
                    current: &snap,
                    obstacles: &estimates,
                    t0: t,
                    incoming,
                };
                match (
                    LegProblem::new(view_new, cfg, pos, target),
                    LegProblem::new(view_old, cfg, pos, target),
                ) {
                    (Ok(new), Ok(old)) => {
                        let e_new = new.evaluate_points(&rest, None);
                        let e_old = old.evaluate_points(&rest, None);
                        !e_new.feasible || e_new.cost > e_old.cost * (1.0 + cfg.replan_threshold)
                    }
                    _ => false,
                }
            }
            ReplanPolicy::Never => false,
        };
        if !replan {
            continue;
        }
        let grid = sensed_grid(world, t, region);
        let view = LegView {
            map: world.map,
            mask: world.mask,
            current: &grid,
            obstacles: &estimates,
            t0: t,
            incoming,
        };
        let Ok(leg) = LegProblem::new(view, cfg, pos, target) else {
            continue;
        };
        let e_rest = leg.evaluate_points(&rest, None);
        let warm = vec![leg.follow_polyline(&rest)];
        // A path that is still feasible is only improved on (a short warm run); one that the
        // new information made infeasible gets a full plan with the reference fallback, as a
        // first plan does, because following it means violating a constraint.
        let urgent = !e_rest.feasible;
        let p = plan_leg_with_fallback(
            &leg,
            make_solver(),
            urgent.then(make_solver),
            if urgent {
                cfg.iterations
            } else {
                cfg.replan_iterations
            },
            seed.wrapping_add(step.wrapping_mul(0x9E37_79B9)),
            warm,
        )?;
        cpu += p.cpu_s;
        attempts += 1;
        // Switch to a feasible path that is better, or to any feasible one when the old path
        // became infeasible (Algorithm 4.1). When the vehicle is already within an obstacle's
        // predicted boundary no path from where it is can be feasible; then it takes a path
        // that enters the boundaries less (a lower cost) and breaks nothing else — an escape.
        // Other infeasible paths are never taken: their lower cost may trade an obstacle entry
        // for a kink no vehicle can fly.
        let escape = !e_rest.feasible
            && p.eval.cost < e_rest.cost
            && Violations {
                obstacle: 0.0,
                ..p.eval.violations
            }
            .none();
        let adopt = (p.eval.feasible && (p.eval.cost < e_rest.cost || !e_rest.feasible)) || escape;
        let new_path = leg.points(&p.x);
        plans.push(PlanRecord {
            t_s: t - t_start,
            adopted: adopt,
            points: pts(&new_path),
            eval: p.eval,
            cpu_s: p.cpu_s,
        });
        if adopt {
            continuing = false;
            path = new_path;
            k = 0;
            pos = path[0];
            replans += 1;
        }
    }
    Ok(ExecutedLeg {
        feasible: true,
        reason: None,
        reached: (pos - target).norm() < 1e-6,
        samples,
        planned_samples: Vec::new(),
        time_s: t - t_start,
        length_m: length,
        planned_time_s: plans[0].eval.time_s,
        replans,
        replan_attempts: attempts,
        plans,
        true_violations: true_viol,
        collisions,
        cpu_s: cpu,
        obstacles_start,
        obstacles_end: world.obstacles.true_states(t),
    })
}

fn pts(p: &[Vec3]) -> Vec<[f64; 3]> {
    p.iter().map(|v| [v.x, v.y, v.z]).collect()
}

fn wrap(a: f64) -> f64 {
    let mut a = a;
    while a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    }
    while a < -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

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
