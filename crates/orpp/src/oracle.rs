//! The physical limit of a leg: the minimum-time path from start to target in the *true*,
//! time-varying world, as if the vehicle knew the future field and the obstacles' true
//! trajectories (issue #13's oracle; docs/MODEL.md, "The oracle").
//!
//! A time-dependent label-setting search (A* on arrival times) over a 3-D grid: cells of
//! [`OracleSettings::cell_m`] over the leg's flight region, depth levels every
//! [`OracleSettings::depth_step_m`] within the vehicle's depth band, and the 32-neighbour
//! stencil of the reference planner. An edge entered at time `t` is timed with the shared motion
//! model ([`SegmentMotion`]: ground speed `c·e + √(|υ|² − |c × e|²)`, throttled to the vehicle's
//! surge limit where it throttles) in the true field in force at `t`, sampled at the edge's
//! middle; it is refused where the current is stronger than the vehicle, where surge or sway
//! would exceed the vehicle's own limits (not the planner's tightened ones), where it crosses
//! the coast dilated by the clearance, or where it passes within a true obstacle's radius at its
//! start, middle or end time. A depth change of one level is an edge long enough for the pitch
//! limit (the stencil step repeated as often as needed).
//!
//! The field is piecewise constant in time (it changes at each update), so the vehicle may
//! gain by holding station until a later update: a departure at each of the next
//! [`OracleSettings::wait_updates`] updates is tried as well, where the vehicle can hold
//! station (the current at its node weaker than its speed) and no obstacle reaches it. With
//! waiting allowed, leaving later never arrives earlier, so the label-setting search is exact on
//! its graph; the heuristic (straight distance over the vehicle's speed plus the field's peak
//! speed) never overestimates.
//!
//! What it leaves out, so that its time is a lower bound of what a vehicle within the same
//! limits can fly: the yaw-rate limit (turns are free) and the field's change *during* an edge
//! (each edge sees the field it was entered in; edges are at most a few hundred metres).

use std::collections::BinaryHeap;
use std::sync::{Arc, OnceLock};

use armsp_environment::Vec3;

use armsp_environment::current::{CurrentGrid, CurrentModel, CurrentSampler};
use armsp_environment::map::{CellMask, TerrainMap};
use armsp_environment::obstacles::ObstacleField;
use serde::Serialize;

use crate::config::OrppConfig;
use crate::execute::World;
use crate::kinematics::{SegmentMotion, seg_point_distance};
use crate::reference::{Item, stencil, trace_back};

/// Longest piece of an edge flown in one sample of the field, metres (a tenth of the smallest
/// default vortex radius over two; 24 s at 2.5 m/s, well inside an update period).
const PIECE_M: f64 = 60.0;

/// The oracle's resolution and search settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OracleSettings {
    /// Horizontal grid spacing, metres.
    pub cell_m: f64,
    /// Spacing of the depth levels, metres (levels from the vehicle's shallowest depth).
    pub depth_step_m: f64,
    /// Stencil radius in cells (3: the reference planner's 32 neighbours; 1: the 8, which with
    /// [`any_angle`](Self::any_angle) still give paths in any direction).
    pub stencil_radius: i64,
    /// Field updates ahead at which a departure after holding station is tried.
    pub wait_updates: u64,
    /// Also relax each neighbour straight from the settled state's predecessor (Theta*), so
    /// that the path is not bound to the stencil's directions.
    pub any_angle: bool,
}

impl Default for OracleSettings {
    fn default() -> Self {
        OracleSettings {
            cell_m: 40.0,
            depth_step_m: 25.0,
            stencil_radius: 3,
            wait_updates: 3,
            any_angle: true,
        }
    }
}

/// The oracle's answer for one leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OraclePath {
    /// Minimum time from start to target, seconds.
    pub time_s: f64,
    /// The path: positions with their mission times, start and target included.
    pub path: Vec<(Vec3, f64)>,
    /// Seconds spent holding station along it.
    pub wait_s: f64,
    /// Grid states settled by the search.
    pub settled: usize,
    /// The settings it was computed with.
    pub settings: OracleSettings,
}

/// The oracle at two resolutions: its time, and how much halving the cell changed it (the
/// grid's bias).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OracleEstimate {
    /// The time at the finer resolution, seconds.
    pub time_s: f64,
    /// The time at the coarser resolution, seconds.
    pub coarse_time_s: f64,
    /// `coarse − fine`, seconds: the resolution's bias at the coarse level (the fine level's
    /// own bias is presumably smaller).
    pub bias_s: f64,
    /// The finer path.
    pub path: OraclePath,
}

/// A current that changes only at update times: what the oracle needs of the true field.
pub trait TimeField {
    /// The update step in force at mission time `t`.
    fn step_at(&self, t: f64) -> u64;
    /// The mission time at which update step `k` begins.
    fn step_start(&self, k: u64) -> f64;
    /// An upper bound of the current's speed anywhere, m/s (for the search's heuristic).
    fn peak_mps(&self) -> f64;
    /// The velocity at `p` during update step `k`.
    fn velocity(&self, k: u64, p: &Vec3) -> Vec3;
}

/// The true field of a [`World`] ([`CurrentModel::truth`]), gridded per update step on first use (the grid of
/// the planners, within 0.3 % of the peak speed of the analytic sum).
pub struct ModelField<'a> {
    model: &'a CurrentModel,
    region: [f64; 4],
    /// The grids of the steps from 0 to the horizon, built on first use.
    grids: Vec<OnceLock<CurrentGrid>>,
}

impl<'a> ModelField<'a> {
    /// The field of `model` over `region` (`[x_min, y_min, x_max, y_max]`), gridded for the
    /// updates up to mission time `horizon_s` (later ones are summed analytically, slowly).
    pub fn new(model: &'a CurrentModel, region: [f64; 4], horizon_s: f64) -> Self {
        let steps = model.step_at(horizon_s.max(0.0)) as usize + 2;
        ModelField {
            model,
            region,
            grids: (0..steps).map(|_| OnceLock::new()).collect(),
        }
    }
}

impl TimeField for ModelField<'_> {
    fn step_at(&self, t: f64) -> u64 {
        self.model.step_at(t)
    }
    fn step_start(&self, k: u64) -> f64 {
        let c = self.model.config();
        if self.model.is_frozen() {
            if k == 0 { 0.0 } else { f64::INFINITY }
        } else {
            k as f64 * c.update_period_s
        }
    }
    fn peak_mps(&self) -> f64 {
        self.model.peak_bound_mps()
    }
    fn velocity(&self, k: u64, p: &Vec3) -> Vec3 {
        match self.grids.get(k as usize) {
            Some(cell) => cell
                .get_or_init(|| {
                    CurrentGrid::lazy(
                        Arc::new(self.model.truth_at_step(k)),
                        self.region,
                        self.model.config().grid_spacing_m,
                    )
                })
                .velocity(p),
            None => self.model.truth_at_step(k).velocity(p),
        }
    }
}

/// The static parts of the world the oracle flies in.
#[derive(Clone, Copy)]
pub struct OracleWorld<'a> {
    /// Terrain (its extent bounds the search).
    pub map: &'a TerrainMap,
    /// Coast dilated by the clearance.
    pub mask: &'a CellMask,
    /// The true obstacles.
    pub obstacles: &'a ObstacleField,
}

/// The minimum-time path of the leg `start → target` entered at mission time `t0`, in the
/// true world, at the resolution of `settings`; `None` when the target cannot be reached.
pub fn oracle(
    world: &World<'_>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t0: f64,
    settings: &OracleSettings,
) -> Option<OraclePath> {
    let (field, w) = model_world(world, cfg, start, target, t0);
    oracle_in(&field, &w, cfg, start, target, t0, settings)
}

/// The last mission time the search looks at: ten still-water times of the straight leg.
fn horizon_s(cfg: &OrppConfig, start: Vec3, target: Vec3, t0: f64) -> f64 {
    t0 + 10.0 * (target - start).norm() / cfg.vehicle.speed_mps.max(1e-9)
}

/// The true field of `world` gridded over the leg's region up to the search's horizon, and
/// the static parts of the world.
fn model_world<'a>(
    world: &World<'a>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t0: f64,
) -> (ModelField<'a>, OracleWorld<'a>) {
    let region = crate::execute::leg_region(cfg, world.map, start, target);
    let field = ModelField::new(world.current, region, horizon_s(cfg, start, target, t0));
    let w = OracleWorld {
        map: world.map,
        mask: world.mask,
        obstacles: world.obstacles,
    };
    (field, w)
}

/// [`oracle`] in any piecewise-constant field (e.g. the closed-form cases of its tests).
#[allow(clippy::too_many_arguments)]
pub fn oracle_in<F: TimeField>(
    field: &F,
    world: &OracleWorld<'_>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t0: f64,
    settings: &OracleSettings,
) -> Option<OraclePath> {
    let veh = &cfg.vehicle;
    let h = settings.cell_m.max(1e-3);
    // The grid is anchored at the start (a node), over the leg's flight region.
    let [rx0, ry0, rx1, ry1] = crate::execute::leg_region(cfg, world.map, start, target);
    let x0 = start.x - ((start.x - rx0) / h).floor() * h;
    let y0 = start.y - ((start.y - ry0) / h).floor() * h;
    let nx = ((rx1 - x0) / h).floor().max(0.0) as usize + 1;
    let ny = ((ry1 - y0) / h).floor().max(0.0) as usize + 1;
    let dz = settings.depth_step_m.max(1e-3);
    let nz = ((veh.depth_max_m - veh.depth_min_m) / dz).floor().max(0.0) as usize + 1;
    let level_z = |k: usize| veh.depth_min_m + k as f64 * dz;
    let plane = nx * ny;
    let n = plane * nz;
    let pos = |s: usize| {
        let (c, k) = (s % plane, s / plane);
        Vec3::new(
            x0 + (c % nx) as f64 * h,
            y0 + (c / nx) as f64 * h,
            level_z(k),
        )
    };
    let tan_pitch = veh.pitch_max_deg.to_radians().tan().max(1e-9);
    let surge_max = veh.surge_max_mps;
    let peak = field.peak_mps() + 1e-9;
    let heuristic = |p: Vec3| (target - p).norm() / (veh.speed_mps + peak);
    // Each obstacle's reach over the search's horizon: the box its true sphere sweeps (its
    // track sampled every 5 s, grown by the distance it can move in between), so that pieces
    // far from every track skip the exact test.
    let horizon = horizon_s(cfg, start, target, t0);
    let reach: Vec<[f64; 4]> = (0..world.obstacles.len())
        .map(|i| {
            let mut bx = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            let mut tt = t0.max(0.0);
            let mut grow: f64 = 0.0;
            loop {
                let o = world.obstacles.true_state(i, tt);
                grow = grow.max(o.radius_m + 5.0 * o.velocity.norm() + 1.0);
                bx = [
                    bx[0].min(o.centre.x),
                    bx[1].min(o.centre.y),
                    bx[2].max(o.centre.x),
                    bx[3].max(o.centre.y),
                ];
                if tt >= horizon {
                    break;
                }
                tt = (tt + 5.0).min(horizon);
            }
            [bx[0] - grow, bx[1] - grow, bx[2] + grow, bx[3] + grow]
        })
        .collect();
    let hits_obstacle = |a: Vec3, b: Vec3, t: f64, dt: f64| {
        reach.iter().enumerate().any(|(i, r)| {
            let outside = a.x.max(b.x) < r[0]
                || a.y.max(b.y) < r[1]
                || a.x.min(b.x) > r[2]
                || a.y.min(b.y) > r[3];
            !outside
                && [t, t + 0.5 * dt, t + dt].iter().any(|&tt| {
                    let o = world.obstacles.true_state(i, tt);
                    seg_point_distance(a, b, o.centre) < o.radius_m
                })
        })
    };
    // What does not change with time: the pitch limit and the coast.
    let statically_clear = |a: Vec3, b: Vec3| -> bool {
        let d = b - a;
        let horiz = (d.x * d.x + d.y * d.y).sqrt();
        d.z.abs() <= tan_pitch * horiz + 1e-9 && world.mask.segment_clear((a.x, a.y), (b.x, b.y))
    };
    // The time of the straight edge a → b entered at `t` (statically clear), or `None` where it
    // is refused. The edge is flown in pieces of at most PIECE_M, each in the field in force
    // when it is entered (sampled at its middle), so that long edges and field updates during
    // one are honoured.
    let edge_time = |a: Vec3, b: Vec3, t: f64| -> Option<f64> {
        let d = b - a;
        let len = d.norm();
        if len < 1e-9 {
            return Some(0.0);
        }
        let e = d / len;
        let pieces = (len / PIECE_M).ceil().max(1.0) as usize;
        let mut tt = t;
        for i in 0..pieces {
            let pa = a + d * (i as f64 / pieces as f64);
            let pb = a + d * ((i + 1) as f64 / pieces as f64);
            let c = field.velocity(field.step_at(tt), &((pa + pb) * 0.5));
            let m = SegmentMotion::new(&e, &c, veh.speed_mps, veh.throttle.then_some(surge_max));
            if m.current_exceeded || m.surge_above(surge_max) || m.sway_above(veh.sway_max_mps) {
                return None;
            }
            let dt = (pb - pa).norm() / m.speed;
            if hits_obstacle(pa, pb, tt, dt) {
                return None;
            }
            tt += dt;
        }
        Some(tt - t)
    };
    // Holding station at `p` from `t` to `until`: the current weaker than the vehicle in every
    // update in between, and no obstacle reaching it.
    let can_hold = |p: Vec3, t: f64, until: f64| -> bool {
        let mut k = field.step_at(t);
        loop {
            if field.velocity(k, &p).norm() >= veh.speed_mps {
                return false;
            }
            let t_s = field.step_start(k).max(t);
            let t_e = field.step_start(k + 1).min(until);
            if hits_obstacle(p, p, t_s, (t_e - t_s).max(0.0)) {
                return false;
            }
            if field.step_start(k + 1) >= until {
                return true;
            }
            k += 1;
        }
    };
    // The earliest arrival over a → b for a vehicle at a at time t: leaving at once, or after
    // holding station until one of the next updates. Returns (arrival, departure).
    let arrival = |a: Vec3, b: Vec3, t: f64, best_b: f64| -> Option<(f64, f64)> {
        if !statically_clear(a, b) {
            return None;
        }
        let mut best: Option<(f64, f64)> = edge_time(a, b, t).map(|dt| (t + dt, t));
        let lower = (b - a).norm() / (veh.speed_mps + peak);
        let k = field.step_at(t);
        for j in 1..=settings.wait_updates {
            let dep = field.step_start(k + j);
            if !dep.is_finite() {
                break;
            }
            let bound = best.map_or(best_b, |(arr, _)| arr.min(best_b));
            if dep + lower >= bound {
                break;
            }
            if !can_hold(a, t, dep) {
                break;
            }
            if let Some(dt) = edge_time(a, b, dep) {
                if best.is_none_or(|(arr, _)| dep + dt < arr) {
                    best = Some((dep + dt, dep));
                }
            }
        }
        best
    };
    // Grid states joined to the exact start and target: nodes within reach of a level change.
    let reach_cells = ((dz / tan_pitch) / h).ceil() as i64 + 2;
    let near = |p: Vec3| -> Vec<usize> {
        let (cx, cy) = (
            ((p.x - x0) / h).round() as i64,
            ((p.y - y0) / h).round() as i64,
        );
        let mut v = Vec::new();
        for dy in -reach_cells..=reach_cells {
            for dx in -reach_cells..=reach_cells {
                let (ix, iy) = (cx + dx, cy + dy);
                if ix < 0 || iy < 0 || ix as usize >= nx || iy as usize >= ny {
                    continue;
                }
                for k in 0..nz {
                    let s = k * plane + iy as usize * nx + ix as usize;
                    let q = pos(s);
                    let horiz = ((q.x - p.x).powi(2) + (q.y - p.y).powi(2)).sqrt();
                    if (q.z - p.z).abs() <= tan_pitch * horiz + 1e-9 {
                        v.push(s);
                    }
                }
            }
        }
        v
    };
    let mut label = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut depart = vec![f64::NAN; n];
    let mut heap = BinaryHeap::new();
    for s in near(start) {
        if let Some((arr, dep)) = arrival(start, pos(s), t0, f64::INFINITY) {
            if arr < label[s] {
                label[s] = arr;
                depart[s] = dep;
                heap.push(Item(arr + heuristic(pos(s)), s));
            }
        }
    }
    let is_sink: Vec<bool> = {
        let mut v = vec![false; n];
        for s in near(target) {
            v[s] = true;
        }
        v
    };
    let steps = stencil(settings.stencil_radius);
    let mut best: Option<(f64, usize, f64)> = None; // (arrival at target, last state, departure)
    let mut settled = 0;
    let mut done = vec![false; n];
    while let Some(Item(f, u)) = heap.pop() {
        if done[u] {
            continue;
        }
        if best.is_some_and(|(bt, _, _)| f >= bt) {
            break;
        }
        done[u] = true;
        settled += 1;
        // Where an edge to the next state may start: `u`, and (any angle, as Theta*) straight
        // from `u`'s predecessor, so that the stencil's directions do not bias the path.
        let parent = (settings.any_angle && prev[u] != usize::MAX).then_some(prev[u]);
        let froms = std::iter::once(u).chain(parent);
        if is_sink[u] {
            for from in froms.clone() {
                let bt = best.map_or(f64::INFINITY, |b| b.0);
                if let Some((arr, dep)) = arrival(pos(from), target, label[from], bt) {
                    if arr < bt {
                        best = Some((arr, from, dep));
                    }
                }
            }
        }
        let (c, k) = (u % plane, u / plane);
        let (ix, iy) = ((c % nx) as i64, (c / nx) as i64);
        for &(sx, sy) in &steps {
            let step_len = ((sx * sx + sy * sy) as f64).sqrt() * h;
            // Depth changes along the eight principal directions only (they are long edges,
            // and any direction is reached by the level's own stencil after them).
            let principal = sx.abs() <= 1 && sy.abs() <= 1;
            for dk in [0i64, -1, 1] {
                if dk != 0 && !principal {
                    continue;
                }
                let kk = k as i64 + dk;
                if kk < 0 || kk as usize >= nz {
                    continue;
                }
                // A level change needs a horizontal run the pitch limit allows.
                let reps = if dk == 0 {
                    1
                } else {
                    ((dz / tan_pitch) / step_len).ceil().max(1.0) as i64
                };
                let (jx, jy) = (ix + reps * sx, iy + reps * sy);
                if jx < 0 || jy < 0 || jx as usize >= nx || jy as usize >= ny {
                    continue;
                }
                let v = kk as usize * plane + jy as usize * nx + jx as usize;
                if done[v] {
                    continue;
                }
                let pv = pos(v);
                for from in froms.clone() {
                    if let Some((arr, dep)) = arrival(pos(from), pv, label[from], label[v]) {
                        if arr < label[v] {
                            label[v] = arr;
                            prev[v] = from;
                            depart[v] = dep;
                            heap.push(Item(arr + heuristic(pv), v));
                        }
                    }
                }
            }
        }
    }
    let (time_end, last, dep_last) = best?;
    // The path back from the last state, with the holds.
    let states = trace_back(&prev, last);
    let mut path = vec![(start, t0)];
    let mut wait_s = 0.0;
    let mut t_at = t0;
    for &s in &states {
        if depart[s] > t_at + 1e-9 {
            path.push((path[path.len() - 1].0, depart[s]));
            wait_s += depart[s] - t_at;
        }
        path.push((pos(s), label[s]));
        t_at = label[s];
    }
    if dep_last > t_at + 1e-9 {
        path.push((path[path.len() - 1].0, dep_last));
        wait_s += dep_last - t_at;
    }
    path.push((target, time_end));
    Some(OraclePath {
        time_s: time_end - t0,
        path,
        wait_s,
        settled,
        settings: *settings,
    })
}

/// The oracle at `settings` and at half its cell: the finer time and the change (the statement
/// of the grid's bias). The depth levels stay (the field is linear in depth between its layers,
/// which the default step matches). `None` when either finds no path.
pub fn estimate(
    world: &World<'_>,
    cfg: &OrppConfig,
    start: Vec3,
    target: Vec3,
    t0: f64,
    settings: &OracleSettings,
) -> Option<OracleEstimate> {
    // One gridded field for both: the same snapshots, tiles built once.
    let (field, w) = model_world(world, cfg, start, target, t0);
    let coarse = oracle_in(&field, &w, cfg, start, target, t0, settings)?;
    let fine_settings = OracleSettings {
        cell_m: 0.5 * settings.cell_m,
        ..*settings
    };
    let fine = oracle_in(&field, &w, cfg, start, target, t0, &fine_settings)?;
    Some(OracleEstimate {
        time_s: fine.time_s,
        coarse_time_s: coarse.time_s,
        bias_s: coarse.time_s - fine.time_s,
        path: fine,
    })
}
