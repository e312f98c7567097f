//! The evaluation of a sampled path: its kinematics in the current along every segment
//! ([`crate::kinematics`]), its integrated constraint violations ([`Violations`]) and its cost
//! `C_path` (4-17), with an early stop for bounded evaluations.
//!
//! **Decisions.**
//! - Land is checked along every segment between samples cell by cell against the coast
//!   dilated by `clearance_m` (and outside the map counts as land), so the sampling density
//!   cannot hide a cut corner.
//! - The current is sampled at each segment's midpoint.
//! - Obstacles are checked at the time each segment is traversed: the distance from the
//!   obstacle's predicted centre at the segment's mid-time to the segment is compared with its
//!   predicted collision boundary (radius + 2σ).
//! - Violations are integrated (see [`Violations`]), so the penalty grows with how badly and
//!   for how long a constraint is broken; any violation makes the path infeasible.
//!
//! **The two fidelities** (SPEC §4, evaluation fidelity; docs/MODEL.md). The *reference*
//! walks every segment between the path's samples. The *search* walks a chord over `stride`
//! samples (about 40 m) as one piece — one current sample at its middle, one
//! [`SegmentMotion`] — where its motion is plain, and the chord's reference segments wherever
//! it might not be:
//! - its samples bend away from the chord by more than [`SAGITTA_M`];
//! - the turn at either of its ends exceeds half what the yaw-rate limit allows;
//! - its sway is above [`SWAY_NEAR`] of the limit, or its surge above [`SURGE_NEAR`] when the
//!   vehicle does not throttle, or the current is stronger than the vehicle on it.
//!
//! Everything that needs no current comes from the reference segments on every chord: the
//! length (a chord's time is the reference length over its ground speed), depth, pitch, risk,
//! land cell by cell (skipped where the coast mask's distance field proves the chord's corridor
//! clear), and the obstacle pass (at mid-times spread along the chord by its speed). So the
//! land, obstacle, depth and pitch terms are the reference's, and what the search approximates
//! is the current along smooth stretches of path within their limits.

use armsp_environment::Vec3;
use armsp_environment::current::CurrentSampler;
use serde::Serialize;

use crate::kinematics::{
    REF_LEN_M, SegmentMotion, depth_excess, pitch_excess, seg_point_distance, turn, turn_allowance,
};
use crate::leg::LegProblem;
use crate::violations::Violations;

/// The evaluation of one path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathEval {
    /// Path time `T_path`, seconds.
    pub time_s: f64,
    /// Path length, metres.
    pub length_m: f64,
    /// Risk: metres over uncertain cells × (1 − value).
    pub risk_m: f64,
    /// Violations.
    pub violations: Violations,
    /// `C_path = T_path + Σ Q_i violation_i + Q_risk · risk` (+ a constant offset when
    /// infeasible, so that every feasible path costs less than every infeasible one).
    pub cost: f64,
    /// No violation at all.
    pub feasible: bool,
}

/// One sample of a path: time from the start of the path, position, body-frame velocity and
/// attitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathSample {
    /// Time since the path's start, seconds.
    pub t: f64,
    /// East, metres.
    pub x: f64,
    /// North, metres.
    pub y: f64,
    /// Depth, metres.
    pub z: f64,
    /// Surge, m/s.
    pub u: f64,
    /// Sway, m/s.
    pub v: f64,
    /// Heave (vertical ground speed, positive down), m/s.
    pub w: f64,
    /// Yaw of the path tangent, radians (0 east, counter-clockwise).
    pub psi: f64,
    /// Pitch of the path tangent, radians (positive nose up).
    pub theta: f64,
    /// Yaw rate, rad/s.
    pub psi_rate: f64,
}

/// A chord whose samples bend further than this from it is walked by its reference segments,
/// metres.
pub const SAGITTA_M: f64 = 0.5;
/// A chord whose sway is above this fraction of the limit is walked by its reference segments.
pub const SWAY_NEAR: f64 = 0.9;
/// Without throttle, a chord whose surge is above this fraction of the limit is walked by its
/// reference segments.
pub const SURGE_NEAR: f64 = 0.95;

/// The running sums of a walk.
struct Walk {
    viol: Violations,
    time: f64,
    length: f64,
    risk: f64,
    prev_dir_h: Option<(f64, f64)>,
    prev_dt: f64,
    /// Mid-times of the reference segments (NaN for a degenerate one), for the obstacle pass.
    t_mids: Vec<f64>,
}

impl<C: CurrentSampler> LegProblem<'_, C> {
    /// Evaluates the path of `x` at the reference fidelity; with `samples`, also records every
    /// sample.
    pub fn evaluate_with(&self, x: &[f64], samples: Option<&mut Vec<PathSample>>) -> PathEval {
        let pts = self.points(x);
        self.evaluate_points(&pts, samples)
    }

    /// The reference fidelity's cost of the path of `x` if it is `≤ bound`; otherwise a
    /// value `> bound` ([`Problem::cost_mut_below`](armsp_metaheur::Problem::cost_mut_below)).
    /// Every term of (4-17) adds up along the path (time, integrated violations, risk; the
    /// infeasibility offset once anything is violated), so the walk stops as soon as the
    /// partial cost passes `bound`.
    pub fn cost_below(&self, x: &[f64], bound: f64) -> f64 {
        self.walk(&self.points(x), 1, None, bound).cost
    }

    /// The search fidelity's cost of the path of `x` if it is `≤ bound`, otherwise a value
    /// `> bound`: the cost the optimisers rank candidates with
    /// ([`Problem::cost`](armsp_metaheur::Problem::cost)). The same as
    /// [`cost_below`](Self::cost_below) when the search runs at the reference fidelity.
    pub fn search_cost(&self, x: &[f64], bound: f64) -> f64 {
        self.walk(&self.points(x), self.stride, None, bound).cost
    }

    /// The search fidelity's full evaluation of the path of `x` (for measuring its agreement
    /// with [`evaluate`](Self::evaluate)).
    pub fn evaluate_search(&self, x: &[f64]) -> PathEval {
        self.walk(&self.points(x), self.stride, None, f64::INFINITY)
    }

    /// Evaluates a sampled path (its points in order) at the search fidelity: chords of the
    /// leg's stride over its points where nothing calls for the segments (a cheap check, e.g.
    /// whether a path became worse after a field update; never what is adopted).
    pub fn evaluate_points_search(&self, pts: &[Vec3]) -> PathEval {
        self.walk(pts, self.stride, None, f64::INFINITY)
    }

    /// Evaluates a sampled path (its points in order) at the reference fidelity.
    pub fn evaluate_points(&self, pts: &[Vec3], samples: Option<&mut Vec<PathSample>>) -> PathEval {
        self.walk(pts, 1, samples, f64::INFINITY)
    }

    /// (4-17) with the penalty weights over violations and risk accumulated so far, plus the
    /// infeasibility offset when anything is violated.
    #[inline]
    fn penalised(&self, time: f64, viol: &Violations, risk: f64) -> f64 {
        let p = &self.cfg.penalty;
        let cost = time
            + p.depth * viol.depth
            + p.surge * viol.surge
            + p.sway * viol.sway
            + p.pitch * viol.pitch
            + p.yaw_rate * viol.yaw_rate
            + p.land * viol.land
            + p.obstacle * viol.obstacle
            + p.current * viol.current
            + p.risk * risk;
        // Any feasible path beats any infeasible one: infeasible costs carry an offset of twice
        // the straight leg's still-water time on top of their penalties.
        if viol.none() {
            cost
        } else {
            cost + self.infeasible_offset
        }
    }

    /// The walk along the samples behind every evaluation, in pieces of `stride` samples where
    /// nothing calls for the reference segments (see the module's documentation; `stride = 1`
    /// is the reference fidelity). When the partial cost plus a lower bound on the rest (the
    /// horizontal distance left to the target times the least cost per metre) passes `bound`
    /// — checked every 8 samples; the partial cost never decreases along the path and rounding
    /// is monotone, so this is a lower bound of the full cost — the walk stops and returns that
    /// lower bound in a partial evaluation, which is then only good for its cost.
    fn walk(
        &self,
        pts: &[Vec3],
        stride: usize,
        mut samples: Option<&mut Vec<PathSample>>,
        bound: f64,
    ) -> PathEval {
        let veh = &self.cfg.vehicle;
        let mut w = Walk {
            viol: Violations::default(),
            time: 0.0,
            length: 0.0,
            risk: 0.0,
            prev_dir_h: self.view.incoming,
            prev_dt: 0.0,
            t_mids: Vec::new(),
        };
        if let Some(s) = samples.as_deref_mut() {
            s.clear();
        }
        let obstacles = !self.relevant.is_empty();
        if obstacles {
            w.t_mids.reserve(pts.len());
        }
        if let Some(p) = pts.first() {
            w.viol.depth += depth_excess(p.z, veh.depth_min_m, veh.depth_max_m);
        }
        let stride = if samples.is_some() { 1 } else { stride.max(1) };
        let n = pts.len().saturating_sub(1);
        let mut i = 0;
        let mut checked = 0;
        while i < n {
            let j = (i + stride).min(n);
            if j == i + 1 || !self.chord(pts, i, j, &mut w) {
                for s in i..j {
                    self.segment(pts[s], pts[s + 1], &mut w, samples.as_deref_mut());
                }
            }
            i = j;
            if i >= checked + 8 && bound < f64::INFINITY {
                checked = i;
                // Partial cost plus a lower bound on the rest: the horizontal distance left to
                // the target at the least cost per metre.
                let b = pts[i];
                let rest = self.min_cost_per_m
                    * ((self.target.x - b.x).powi(2) + (self.target.y - b.y).powi(2)).sqrt();
                let partial = self.penalised(w.time, &w.viol, w.risk) + rest;
                if partial > bound {
                    return PathEval {
                        time_s: w.time,
                        length_m: w.length,
                        risk_m: w.risk,
                        feasible: false,
                        violations: w.viol,
                        cost: partial,
                    };
                }
            }
        }
        if obstacles {
            w.viol.obstacle = self.obstacle_violation(pts, &w.t_mids);
        }
        let cost = self.penalised(w.time, &w.viol, w.risk);
        PathEval {
            time_s: w.time,
            length_m: w.length,
            risk_m: w.risk,
            feasible: w.viol.none(),
            violations: w.viol,
            cost,
        }
    }

    /// One reference segment `a → b` of the walk (recording its sample when asked).
    #[inline]
    fn segment(&self, a: Vec3, b: Vec3, w: &mut Walk, samples: Option<&mut Vec<PathSample>>) {
        let veh = &self.cfg.vehicle;
        let d = b - a;
        let len = d.norm();
        w.viol.depth +=
            depth_excess(b.z, veh.depth_min_m, veh.depth_max_m) * (len / REF_LEN_M).max(0.1);
        if len < 1e-9 {
            if !self.relevant.is_empty() {
                w.t_mids.push(f64::NAN);
            }
            return;
        }
        w.length += len;
        let e = d * (1.0 / len);
        let mid = (a + b) * 0.5;
        let c = self.view.current.velocity(&mid);
        let m = SegmentMotion::new(
            &e,
            &c,
            veh.speed_mps,
            veh.throttle.then_some(self.surge_max),
        );
        if m.current_exceeded {
            w.viol.current += len;
        }
        let dt = len / m.speed;
        let (surge_x, sway_x) = m.body_excess(self.surge_max, self.sway_max);
        w.viol.surge += surge_x * dt;
        w.viol.sway += sway_x * dt;
        w.viol.pitch += pitch_excess(&d, self.tan_pitch_max) * (len / REF_LEN_M);
        // Yaw rate between this segment's and the previous one's horizontal directions.
        let horiz = (d.x * d.x + d.y * d.y).sqrt();
        let dir_h = if horiz > 1e-12 {
            let ih = 1.0 / horiz;
            (d.x * ih, d.y * ih)
        } else {
            w.prev_dir_h.unwrap_or((1.0, 0.0))
        };
        let mut psi_rate = 0.0;
        if let Some(prev) = w.prev_dir_h {
            let (rate, excess) = turn(
                prev,
                dir_h,
                0.5 * (dt + w.prev_dt),
                self.yaw_rate_max,
                samples.is_some(),
            );
            psi_rate = rate;
            w.viol.yaw_rate += excess;
        }
        // Land along the whole segment, cell by cell.
        if !self.view.mask.segment_clear((a.x, a.y), (b.x, b.y)) {
            w.viol.land += self.view.mask.blocked_length((a.x, a.y), (b.x, b.y));
        }
        w.risk += self.risk_of(mid, len);
        if !self.relevant.is_empty() {
            w.t_mids.push(self.view.t0 + w.time + 0.5 * dt);
        }
        if let Some(out) = samples {
            let (surge, sway, g) = (m.surge(), m.sway(), m.ground);
            let tan_pitch = if horiz > 1e-12 { -d.z / horiz } else { 0.0 };
            let sample = |t: f64, p: Vec3, psi_rate: f64| PathSample {
                t,
                x: p.x,
                y: p.y,
                z: p.z,
                u: surge,
                v: sway,
                w: g.z,
                psi: dir_h.1.atan2(dir_h.0),
                theta: tan_pitch.atan(),
                psi_rate,
            };
            if out.is_empty() {
                out.push(sample(0.0, a, 0.0));
            }
            out.push(sample(w.time + dt, b, psi_rate));
        }
        w.time += dt;
        w.prev_dir_h = Some(dir_h);
        w.prev_dt = dt;
    }

    /// Risk of a piece of `len` metres around `mid`: metres over uncertain cells × (1 − value).
    #[inline]
    fn risk_of(&self, mid: Vec3, len: f64) -> f64 {
        match self.view.map.value_at(mid.x, mid.y) {
            Some(v) if v > 0.0 && v < 1.0 => f64::from(1.0 - v) * len,
            _ => 0.0,
        }
    }

    /// Walks samples `i..=j` as one chord when nothing on it calls for its reference segments
    /// (see the module's documentation) and returns `true`; returns `false`, with nothing
    /// added, when the caller must walk the reference segments.
    fn chord(&self, pts: &[Vec3], i: usize, j: usize, w: &mut Walk) -> bool {
        let veh = &self.cfg.vehicle;
        let (a, b) = (pts[i], pts[j]);
        let d = b - a;
        let chord_len = d.norm();
        let horiz = (d.x * d.x + d.y * d.y).sqrt();
        if chord_len < 1e-9 || horiz < 1e-9 {
            return false;
        }
        let e = d * (1.0 / chord_len);
        let dir_h = (d.x / horiz, d.y / horiz);
        let mut bend2: f64 = 0.0;
        for p in &pts[i + 1..j] {
            bend2 = bend2.max((p - a).cross(&e).norm_squared());
        }
        if bend2 > SAGITTA_M * SAGITTA_M {
            return false;
        }
        // Turns at both ends, against half the allowance over a chord flown at twice the water
        // speed (a ground speed the current cannot give).
        let half = 0.5 * turn_allowance(self.yaw_rate_max, chord_len / (2.0 * veh.speed_mps));
        // sin a ≥ a − a³/6: a turn with |sin Δ| above that bound may exceed `half`.
        let sin_half = half - half * half * half / 6.0;
        let sharp = |p: (f64, f64), q: (f64, f64)| {
            let cosd = p.0 * q.0 + p.1 * q.1;
            let sind = p.0 * q.1 - p.1 * q.0;
            cosd <= 0.0 || sind.abs() > sin_half
        };
        if w.prev_dir_h.is_some_and(|p| sharp(p, dir_h)) {
            return false;
        }
        if let Some(next) = pts.get(j + 1) {
            let dn = next - b;
            let hn = (dn.x * dn.x + dn.y * dn.y).sqrt();
            if hn > 1e-9 && sharp(dir_h, (dn.x / hn, dn.y / hn)) {
                return false;
            }
        }
        // Kinematics: one current sample at the chord's middle.
        let c = self.view.current.velocity(&((a + b) * 0.5));
        let m = SegmentMotion::new(
            &e,
            &c,
            veh.speed_mps,
            veh.throttle.then_some(self.surge_max),
        );
        if m.current_exceeded
            || m.sway_above(SWAY_NEAR * self.sway_max)
            || (!veh.throttle && m.surge_above(SURGE_NEAR * self.surge_max))
        {
            return false;
        }
        // Walked as one piece at the chord's ground speed; everything that needs no current
        // comes from the reference segments: length, depth, pitch, risk, land, and the mid-times
        // of the obstacle pass (at the chord's speed).
        let per_m = 1.0 / m.speed;
        let t_start = self.view.t0 + w.time;
        let mut along = 0.0;
        let mask = self.view.mask;
        // The chord and the samples' bend around it proved clear of the coast, every reference
        // segment is clear; open water around it, every risk term is zero.
        let land = !mask.corridor_clear((a.x, a.y), (b.x, b.y), SAGITTA_M);
        let grow = SAGITTA_M;
        let risky = self.view.map.may_hold_uncertain(
            (a.x.min(b.x) - grow, a.y.min(b.y) - grow),
            (a.x.max(b.x) + grow, a.y.max(b.y) + grow),
        );
        let inside_band = a.z.min(b.z) - SAGITTA_M >= veh.depth_min_m
            && a.z.max(b.z) + SAGITTA_M <= veh.depth_max_m;
        const PER_REF: f64 = 1.0 / REF_LEN_M;
        let obstacles = !self.relevant.is_empty();
        for s in i..j {
            let (p, q) = (pts[s], pts[s + 1]);
            let dq = q - p;
            let l = dq.norm();
            if !inside_band {
                let depth = depth_excess(q.z, veh.depth_min_m, veh.depth_max_m);
                w.viol.depth += depth * (l * PER_REF).max(0.1);
            }
            let pitch = pitch_excess(&dq, self.tan_pitch_max);
            if pitch > 0.0 {
                w.viol.pitch += pitch * (l * PER_REF);
            }
            if risky {
                w.risk += self.risk_of((p + q) * 0.5, l);
            }
            if land && !mask.segment_clear((p.x, p.y), (q.x, q.y)) {
                w.viol.land += mask.blocked_length((p.x, p.y), (q.x, q.y));
            }
            if obstacles {
                w.t_mids.push(if l < 1e-9 {
                    f64::NAN
                } else {
                    t_start + (along + 0.5 * l) * per_m
                });
            }
            along += l;
        }
        let len = along;
        let dt = len * per_m;
        if let Some(prev) = w.prev_dir_h {
            let (_, excess) = turn(
                prev,
                dir_h,
                0.5 * (dt + w.prev_dt),
                self.yaw_rate_max,
                false,
            );
            w.viol.yaw_rate += excess;
        }
        w.length += len;
        w.time += dt;
        w.prev_dir_h = Some(dir_h);
        w.prev_dt = dt;
        true
    }

    /// Penetration of predicted obstacle boundaries along the path (see [`Violations`]):
    /// each segment `i` (points `i`, `i + 1`) is checked against every relevant obstacle's
    /// prediction at its mid-time `t_mids[i]` (NaN for a degenerate segment, skipped).
    ///
    /// Segments are taken in chunks: a chunk is skipped for an obstacle when the box its
    /// points span and the box swept by the obstacle's boundary over the chunk's times (its
    /// centre moves on a straight line; `r_max` bounds its boundary up to `horizon_end`) are
    /// apart, which proves every segment of the chunk clear of it. The sum runs segment by
    /// segment as without chunks, so the result is the same to the bit.
    fn obstacle_violation(&self, pts: &[Vec3], t_mids: &[f64]) -> f64 {
        const CHUNK: usize = 16;
        let mut total = 0.0;
        let mut live: Vec<(usize, f64)> = Vec::with_capacity(self.relevant.len());
        let n = t_mids.len();
        let mut s0 = 0;
        while s0 < n {
            let s1 = (s0 + CHUNK).min(n);
            // Times of the chunk (degenerate segments carry NaN and are ignored by min/max).
            let (mut ta, mut tb) = (f64::INFINITY, f64::NEG_INFINITY);
            for &t in &t_mids[s0..s1] {
                ta = ta.min(t);
                tb = tb.max(t);
            }
            let (mut lo, mut hi) = (pts[s0], pts[s0]);
            for p in &pts[s0 + 1..=s1] {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            live.clear();
            for &(k, r_max) in &self.relevant {
                let o = &self.view.obstacles[k];
                if ta <= tb && tb <= self.horizon_end {
                    let ca = o.centre_at(ta);
                    let cb = o.centre_at(tb);
                    let (olo, ohi) = (ca.inf(&cb), ca.sup(&cb));
                    let apart = olo.x - r_max > hi.x
                        || ohi.x + r_max < lo.x
                        || olo.y - r_max > hi.y
                        || ohi.y + r_max < lo.y
                        || olo.z - r_max > hi.z
                        || ohi.z + r_max < lo.z;
                    if apart {
                        continue;
                    }
                }
                live.push((k, r_max));
            }
            if !live.is_empty() {
                for i in s0..s1 {
                    let t_mid = t_mids[i];
                    if t_mid.is_nan() {
                        continue;
                    }
                    let (a, b) = (pts[i], pts[i + 1]);
                    let len = (b - a).norm();
                    let mid = (a + b) * 0.5;
                    // A cheap bound on the largest boundary over the leg rejects the distant
                    // obstacles first.
                    for &(k, r_max) in &live {
                        let o = &self.view.obstacles[k];
                        let oc = o.centre_at(t_mid);
                        let reach = r_max + 0.5 * len;
                        if t_mid <= self.horizon_end && (oc - mid).norm_squared() > reach * reach {
                            continue;
                        }
                        let (oc, r) = o.predict(t_mid);
                        let dist = seg_point_distance(a, b, oc);
                        if dist < r {
                            total += (r - dist) * (len / REF_LEN_M).max(0.1);
                        }
                    }
                }
            }
            s0 = s1;
        }
        total
    }

    /// Evaluates the path of `x` at the reference fidelity.
    pub fn evaluate(&self, x: &[f64]) -> PathEval {
        self.evaluate_with(x, None)
    }
}
