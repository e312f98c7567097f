//! The reference planner (SPEC §4): a current-aware shortest-time search on a grid over the
//! leg's control-point box, with a 32-neighbour stencil, the same ground-speed formula and
//! limits, the same coast clearance, and obstacles as blocked cells at planning time. It gives
//! a near-optimal reference time for the leg and a seed when the metaheuristics find nothing
//! feasible.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use armsp_environment::Vec3;
use armsp_environment::current::CurrentSampler;

use crate::eval::PathEval;
use crate::kinematics::SegmentMotion;
use crate::leg::LegProblem;

/// The reference path of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePath {
    /// Waypoints of the path, start and target included (depth linear in progress).
    pub polyline: Vec<Vec3>,
    /// The polyline evaluated with the leg's own kinematics and constraints.
    pub eval: PathEval,
    /// Grid nodes settled by the search.
    pub settled: usize,
}

/// A heap entry of a label-setting search: key and state, the least key first (ties by the
/// lower state, so that the order is deterministic).
#[derive(PartialEq)]
pub(crate) struct Item(pub(crate) f64, pub(crate) usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

/// The 32-neighbour stencil: every step `(dx, dy)` with `max(|dx|, |dy|) ≤ 3` and coprime
/// components.
pub fn stencil(radius: i64) -> Vec<(i64, i64)> {
    fn gcd(a: i64, b: i64) -> i64 {
        if b == 0 { a.abs() } else { gcd(b, a % b) }
    }
    let mut s = Vec::new();
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if (dx, dy) != (0, 0) && gcd(dx, dy) == 1 {
                s.push((dx, dy));
            }
        }
    }
    s
}

/// Plans the reference path of `leg`, or `None` when the target cannot be reached by water.
pub fn plan<C: CurrentSampler>(leg: &LegProblem<'_, C>) -> Option<ReferencePath> {
    let cfg = leg.config();
    let view = leg.view();
    let (start, target) = (leg.start(), leg.target());
    let h = cfg.reference_cell_m;
    let b = armsp_metaheur::Problem::bounds(leg);
    let (x0, y0, x1, y1) = (b.lower()[0], b.lower()[1], b.upper()[0], b.upper()[1]);
    let nx = ((x1 - x0) / h).ceil().max(1.0) as usize + 1;
    let ny = ((y1 - y0) / h).ceil().max(1.0) as usize + 1;
    let pos = |i: usize| (x0 + (i % nx) as f64 * h, y0 + (i / nx) as f64 * h);
    let axis = target - start;
    let axis_len2 = axis.x * axis.x + axis.y * axis.y;
    let depth_at = |x: f64, y: f64| {
        let f = if axis_len2 > 0.0 {
            (((x - start.x) * axis.x + (y - start.y) * axis.y) / axis_len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        start.z + f * (target.z - start.z)
    };
    let blocked_obstacle = |x: f64, y: f64, z: f64| {
        view.obstacles.iter().any(|o| {
            let (c, r) = o.predict(view.t0);
            (Vec3::new(x, y, z) - c).norm() < r
        })
    };
    let free: Vec<bool> = (0..nx * ny)
        .map(|i| {
            let (x, y) = pos(i);
            !view.mask.is_blocked(x, y) && !blocked_obstacle(x, y, depth_at(x, y))
        })
        .collect();
    // Grid nodes joined to the exact start and target by a clear straight segment.
    let nearest = |p: Vec3| -> Vec<usize> {
        let (cx, cy) = (
            ((p.x - x0) / h).round() as i64,
            ((p.y - y0) / h).round() as i64,
        );
        let mut v = Vec::new();
        for dy in -2..=2 {
            for dx in -2..=2 {
                let (ix, iy) = (cx + dx, cy + dy);
                if ix >= 0 && iy >= 0 && (ix as usize) < nx && (iy as usize) < ny {
                    let i = iy as usize * nx + ix as usize;
                    let (x, y) = pos(i);
                    if free[i] && view.mask.segment_clear((p.x, p.y), (x, y)) {
                        v.push(i);
                    }
                }
            }
        }
        v
    };
    let sources = nearest(start);
    let sinks = nearest(target);
    if sources.is_empty() || sinks.is_empty() {
        return None;
    }
    let veh = &cfg.vehicle;
    // The planner's own (margin-tightened) limits, so that a reference path is feasible for it.
    let (surge_max, sway_max) = leg.body_limits();
    let edge_time = |a: (f64, f64), bpt: (f64, f64)| -> Option<f64> {
        let (za, zb) = (depth_at(a.0, a.1), depth_at(bpt.0, bpt.1));
        let d = Vec3::new(bpt.0 - a.0, bpt.1 - a.1, zb - za);
        let len = d.norm();
        if len < 1e-9 {
            return Some(0.0);
        }
        let e = d / len;
        let c = view.current.velocity(&Vec3::new(
            0.5 * (a.0 + bpt.0),
            0.5 * (a.1 + bpt.1),
            0.5 * (za + zb),
        ));
        let m = SegmentMotion::new(&e, &c, veh.speed_mps, veh.throttle.then_some(surge_max));
        // The same surge and sway limits as the planner's; no edge against the current.
        if m.current_exceeded || m.surge_above(surge_max) || m.sway_above(sway_max) {
            return None;
        }
        Some(len / m.speed)
    };
    let n = nx * ny;
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    for &s in &sources {
        let (x, y) = pos(s);
        if let Some(t) = edge_time((start.x, start.y), (x, y)) {
            if t < dist[s] {
                dist[s] = t;
                heap.push(Item(t, s));
            }
        }
    }
    let is_sink: Vec<bool> = {
        let mut v = vec![false; n];
        for &s in &sinks {
            v[s] = true;
        }
        v
    };
    let steps = stencil(3);
    let mut settled = 0;
    let mut best: Option<(f64, usize)> = None;
    while let Some(Item(d, u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if best.is_some_and(|(bt, _)| d >= bt) {
            break;
        }
        settled += 1;
        let (ux, uy) = pos(u);
        if is_sink[u] {
            if let Some(t) = edge_time((ux, uy), (target.x, target.y)) {
                if best.is_none_or(|(bt, _)| d + t < bt) {
                    best = Some((d + t, u));
                }
            }
        }
        let (ix, iy) = ((u % nx) as i64, (u / nx) as i64);
        for &(dx, dy) in &steps {
            let (jx, jy) = (ix + dx, iy + dy);
            if jx < 0 || jy < 0 || jx as usize >= nx || jy as usize >= ny {
                continue;
            }
            let v = jy as usize * nx + jx as usize;
            if !free[v] {
                continue;
            }
            let (vx, vy) = pos(v);
            if !view.mask.segment_clear((ux, uy), (vx, vy)) {
                continue;
            }
            let Some(t) = edge_time((ux, uy), (vx, vy)) else {
                continue;
            };
            let nd = d + t;
            if nd < dist[v] {
                dist[v] = nd;
                prev[v] = u;
                heap.push(Item(nd, v));
            }
        }
    }
    let (_, last) = best?;
    let cells = trace_back(&prev, last);
    let mut poly = vec![start];
    for c in cells {
        let (x, y) = pos(c);
        poly.push(Vec3::new(x, y, depth_at(x, y)));
    }
    poly.push(target);
    // Densify to the leg's sample spacing and evaluate with the planner's own model.
    let dense = densify(&poly, cfg.sample_spacing_m);
    let eval = leg.evaluate_points(&dense, None);
    Some(ReferencePath {
        polyline: poly,
        eval,
        settled,
    })
}

/// The states from the search's first to `last`, following the predecessors `prev`
/// (`usize::MAX`: none).
pub(crate) fn trace_back(prev: &[usize], last: usize) -> Vec<usize> {
    let mut states = vec![last];
    while let Some(&s) = states.last() {
        let p = prev[s];
        if p == usize::MAX {
            break;
        }
        states.push(p);
    }
    states.reverse();
    states
}

/// Splits every segment of a polyline into pieces of at most `step` metres.
pub fn densify(poly: &[Vec3], step: f64) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(poly.len() * 2);
    for w in poly.windows(2) {
        let (a, b) = (w[0], w[1]);
        let k = ((b - a).norm() / step).ceil().max(1.0) as usize;
        for i in 0..k {
            out.push(a + (b - a) * (i as f64 / k as f64));
        }
    }
    if let Some(&l) = poly.last() {
        out.push(l);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stencil_sizes() {
        assert_eq!(stencil(1).len(), 8);
        assert_eq!(stencil(2).len(), 16);
        assert_eq!(stencil(3).len(), 32);
    }
}
