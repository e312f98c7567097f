//! One leg as an optimisation problem: interior B-spline control points → a sampled path,
//! its kinematics in the current (4-13, 4-14; SPEC §4), constraint violations and cost (4-17).
//!
//! **Decisions.**
//! - Samples are evenly spaced in the spline parameter; their number is fixed per leg:
//!   `max(samples_min, straight length / sample_spacing_m + 1)` (SPEC §4: 100 or one per
//!   10 m, whichever is more), so that the basis is precomputed once. Land is checked along every segment between samples cell by cell
//!   against the coast dilated by `clearance_m` (and outside the map counts as land), so the
//!   sampling density cannot hide a cut corner.
//! - On each segment the vehicle crabs so that its water-relative velocity (speed |υ|) plus
//!   the current `c` (sampled at the segment's midpoint) points along the segment direction
//!   `e`: ground speed `s = c·e + √(|υ|² − |c × e|²)`; a segment where the root is imaginary or
//!   `s ≤ 0` is infeasible (counted as a current violation and timed at 5 % of |υ|).
//! - Yaw ψ and pitch θ follow the path tangent (4-13); the vehicle's heading is its
//!   water-relative velocity, and surge `u`, sway `v` (heave `w`) are the ground velocity's
//!   components along and across that heading (and vertical).
//! - Obstacles are checked at the time each segment is traversed: the distance from the
//!   obstacle's predicted centre at the segment's mid-time to the segment is compared with its
//!   predicted collision boundary (radius + 2σ).
//! - Violations are integrated (see [`Violations`]), so the penalty grows with how badly and
//!   for how long a constraint is broken; any violation makes the path infeasible.
//! - The planner holds the kinematic limits tightened by `limit_margin` (4 %), because the
//!   field it plans in (a grid, sensed before the leg) differs slightly from the one the
//!   vehicle meets.

use environment::Vec3;
use environment::current::CurrentSampler;
use environment::map::{CellMask, TerrainMap};
use environment::obstacles::ObstacleEstimate;
use metaheur::{Bounds, Problem};
use serde::Serialize;

use crate::bspline::SampledBasis;
use crate::config::OrppConfig;
use crate::error::OrppError;

/// Length that violations measured per segment are scaled to (depth, pitch, obstacle
/// penetration × segment length / 10 m), metres; also used by the executed path's checks.
pub(crate) const REF_LEN_M: f64 = 10.0;

/// What the planner knows of the world for one leg.
pub struct LegView<'a, C: CurrentSampler> {
    /// The terrain (its local frame).
    pub map: &'a TerrainMap,
    /// The coast dilated by the clearance.
    pub mask: &'a CellMask,
    /// The current as sensed at planning time.
    pub current: &'a C,
    /// Obstacle estimates as sensed at planning time.
    pub obstacles: &'a [ObstacleEstimate],
    /// Mission time at the start of the leg (or of the re-plan), seconds.
    pub t0: f64,
    /// Horizontal direction the vehicle already moves in at the start (a re-plan), so that the
    /// yaw rate at the junction counts; `None` at a waypoint.
    pub incoming: Option<(f64, f64)>,
}

/// Constraint violations of a path, each integrated along it (0 when satisfied).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Violations {
    /// Metres outside the depth band, × segment length / 10 m.
    pub depth: f64,
    /// Surge excess × time (m).
    pub surge: f64,
    /// Sway excess × time (m).
    pub sway: f64,
    /// Pitch excess (rad) × segment length / 10 m.
    pub pitch: f64,
    /// Yaw-rate excess × time (rad).
    pub yaw_rate: f64,
    /// Metres of path in the dilated coast or outside the map.
    pub land: f64,
    /// Penetration of predicted obstacle boundaries, metres × segment length / 10 m.
    pub obstacle: f64,
    /// Metres of path where the current is stronger than the vehicle.
    pub current: f64,
}

impl Violations {
    /// Whether every constraint holds.
    pub fn none(&self) -> bool {
        let e = 1e-9;
        self.depth <= e
            && self.surge <= e
            && self.sway <= e
            && self.pitch <= e
            && self.yaw_rate <= e
            && self.land <= e
            && self.obstacle <= e
            && self.current <= e
    }

    /// Short names of the violated constraints, in a fixed order (coast first).
    pub fn violated(&self) -> Vec<&'static str> {
        let e = 1e-9;
        [
            ("coast", self.land),
            ("current", self.current),
            ("obstacle", self.obstacle),
            ("depth", self.depth),
            ("surge", self.surge),
            ("sway", self.sway),
            ("pitch", self.pitch),
            ("yaw rate", self.yaw_rate),
        ]
        .into_iter()
        .filter(|(_, v)| *v > e)
        .map(|(n, _)| n)
        .collect()
    }

    /// The violated constraints, for messages.
    pub fn reason(&self) -> String {
        let mut v = Vec::new();
        let e = 1e-9;
        if self.land > e {
            v.push(format!("{:.0} m through coast or its clearance", self.land));
        }
        if self.current > e {
            v.push(format!(
                "current stronger than the vehicle on {:.0} m",
                self.current
            ));
        }
        if self.obstacle > e {
            v.push(format!(
                "obstacle boundaries entered ({:.1} m)",
                self.obstacle
            ));
        }
        if self.depth > e {
            v.push("outside the depth band".into());
        }
        if self.surge > e {
            v.push("surge above its limit".into());
        }
        if self.sway > e {
            v.push("sway above its limit".into());
        }
        if self.pitch > e {
            v.push("pitch above its limit".into());
        }
        if self.yaw_rate > e {
            v.push("yaw rate above its limit".into());
        }
        if v.is_empty() {
            "feasible".into()
        } else {
            v.join("; ")
        }
    }
}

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

/// A leg between two points as a [`Problem`] over the interior control points.
pub struct LegProblem<'a, C: CurrentSampler> {
    view: LegView<'a, C>,
    cfg: OrppConfig,
    start: Vec3,
    target: Vec3,
    basis: SampledBasis,
    bounds: Bounds,
    /// Obstacles that can come near the control-point box during the leg, with a bound on
    /// their collision boundary over that time.
    relevant: Vec<(usize, f64)>,
    /// Mission time up to which the boundary bounds of `relevant` hold.
    horizon_end: f64,
    tan_pitch_max: f64,
    yaw_rate_max: f64,
    surge_max: f64,
    sway_max: f64,
    infeasible_offset: f64,
    /// A lower bound on the cost per metre of horizontal progress (s/m), for the early stop
    /// of bounded evaluations; 0 when none holds.
    min_cost_per_m: f64,
}

impl<'a, C: CurrentSampler> LegProblem<'a, C> {
    /// The leg from `start` to `target`. Errors when either end is outside the map, on coast,
    /// within the coast clearance, or outside the depth band.
    pub fn new(
        view: LegView<'a, C>,
        cfg: &OrppConfig,
        start: Vec3,
        target: Vec3,
    ) -> Result<Self, OrppError> {
        cfg.validate()?;
        for (name, p) in [("start", start), ("target", target)] {
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(OrppError::Leg(format!("{name} has non-finite coordinates")));
            }
            if !view.map.contains(p.x, p.y) {
                return Err(OrppError::Leg(format!(
                    "{name} ({:.1}, {:.1}) is outside the map ({:.0} × {:.0} m)",
                    p.x,
                    p.y,
                    view.map.width_m(),
                    view.map.height_m()
                )));
            }
            if !view.map.is_free(p.x, p.y) {
                return Err(OrppError::Leg(format!(
                    "{name} ({:.1}, {:.1}) is on land",
                    p.x, p.y
                )));
            }
            if view.mask.is_blocked(p.x, p.y) {
                return Err(OrppError::Leg(format!(
                    "{name} ({:.1}, {:.1}) is within the {} m coast clearance",
                    p.x, p.y, cfg.clearance_m
                )));
            }
            let v = &cfg.vehicle;
            if p.z < v.depth_min_m - 1e-9 || p.z > v.depth_max_m + 1e-9 {
                return Err(OrppError::Leg(format!(
                    "{name} depth {:.1} m is outside [{}, {}] m",
                    p.z, v.depth_min_m, v.depth_max_m
                )));
            }
        }
        let straight = (target - start).norm();
        let m = cfg
            .samples_min
            .max((straight / cfg.sample_spacing_m).ceil() as usize + 1)
            .max(2);
        let basis = SampledBasis::new(cfg.control_points, cfg.order, m);
        // SPEC §4: the box spanned by start and target, grown by the margin, clipped to the map
        // and the depth band.
        let margin = (cfg.margin_frac * straight).max(cfg.margin_min_m);
        let (w, h) = (view.map.width_m(), view.map.height_m());
        let lo = [
            (start.x.min(target.x) - margin).max(0.0),
            (start.y.min(target.y) - margin).max(0.0),
            cfg.vehicle.depth_min_m,
        ];
        let hi = [
            (start.x.max(target.x) + margin).min(w),
            (start.y.max(target.y) + margin).min(h),
            cfg.vehicle.depth_max_m,
        ];
        let inner = cfg.control_points - 2;
        let lower: Vec<f64> = (0..inner).flat_map(|_| lo).collect();
        let upper: Vec<f64> = (0..inner).flat_map(|_| hi).collect();
        let bounds = Bounds::new(lower, upper)?;
        // Obstacles that can reach the box within three straight-leg times.
        let horizon = 3.0 * straight / cfg.vehicle.speed_mps + 600.0;
        let relevant = view
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| {
                let (c0, r0) = o.predict(view.t0);
                let (c1, r1) = o.predict(view.t0 + horizon);
                let r = r0.max(r1);
                let near = |c: Vec3| {
                    c.x + r >= lo[0] && c.x - r <= hi[0] && c.y + r >= lo[1] && c.y - r <= hi[1]
                };
                near(c0) || near(c1) || near((c0 + c1) * 0.5)
            })
            .map(|(i, o)| (i, o.predict(view.t0 + horizon).1.max(o.predict(view.t0).1)))
            .collect();
        let horizon_end = view.t0 + horizon;
        let surge_max = cfg.vehicle.surge_max_mps * (1.0 - cfg.limit_margin);
        let sway_max = cfg.vehicle.sway_max_mps * (1.0 - cfg.limit_margin);
        Ok(LegProblem {
            view,
            cfg: cfg.clone(),
            start,
            target,
            basis,
            bounds,
            horizon_end,
            relevant,
            tan_pitch_max: (cfg.vehicle.pitch_max_deg.to_radians() * (1.0 - cfg.limit_margin))
                .tan(),
            yaw_rate_max: cfg.vehicle.yaw_rate_max_deg_s.to_radians() * (1.0 - cfg.limit_margin),
            surge_max,
            sway_max,
            infeasible_offset: 2.0 * straight.max(1.0) / cfg.vehicle.speed_mps,
            min_cost_per_m: {
                // Throttled, surge stays within its (tightened) limit U wherever it can; the
                // horizontal ground speed is √(surge² + sway²) ≤ √(U² + S²) = G while sway is
                // within S, and every m/s above the limits costs at least 1 s per second
                // (penalty weights ≥ 1), which more than pays for the extra speed. So every
                // horizontal metre costs at least 1/G. Without throttle (or with weaker
                // penalties) no such bound holds.
                let p = &cfg.penalty;
                let g = (surge_max * surge_max + sway_max * sway_max).sqrt();
                if cfg.vehicle.throttle && p.surge >= 1.0 && p.sway >= 1.0 && g > 0.0 {
                    (1.0 - 1e-9) / g
                } else {
                    0.0
                }
            },
        })
    }

    /// The leg's start.
    pub fn start(&self) -> Vec3 {
        self.start
    }
    /// The leg's target.
    pub fn target(&self) -> Vec3 {
        self.target
    }
    /// Number of samples per path.
    pub fn samples(&self) -> usize {
        self.basis.samples()
    }
    /// The configuration.
    pub fn config(&self) -> &OrppConfig {
        &self.cfg
    }
    /// The surge and sway limits the planner holds (the vehicle's, tightened by
    /// `limit_margin`), m/s.
    pub fn body_limits(&self) -> (f64, f64) {
        (self.surge_max, self.sway_max)
    }
    /// The view of the world this leg is planned in.
    pub fn view(&self) -> &LegView<'a, C> {
        &self.view
    }

    /// All control points of decision vector `x`: start, the interior ones, target.
    pub fn control_points(&self, x: &[f64]) -> Vec<Vec3> {
        let mut c = Vec::with_capacity(self.cfg.control_points);
        c.push(self.start);
        c.extend(x.chunks_exact(3).map(|v| Vec3::new(v[0], v[1], v[2])));
        c.push(self.target);
        c
    }

    /// The decision vector of given interior control points, clamped into the bounds.
    pub fn encode(&self, interior: &[Vec3]) -> Vec<f64> {
        let mut x: Vec<f64> = interior.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        self.bounds.clamp(&mut x);
        x
    }

    /// Interior control points evenly spaced on the straight segment (a warm start).
    pub fn straight_line(&self) -> Vec<f64> {
        let n = self.cfg.control_points;
        let pts: Vec<Vec3> = (1..n - 1)
            .map(|i| self.start + (self.target - self.start) * (i as f64 / (n - 1) as f64))
            .collect();
        self.encode(&pts)
    }

    /// Interior control points whose curve follows a polyline from the start to the target
    /// (the reference planner's path, or the rest of a path being re-planned): the least-squares
    /// fit of the spline's samples to the points at the same arc-length fractions of the
    /// polyline ([`SampledBasis::fit_interior`]), clamped into the bounds. Falls back to
    /// [`place_on_polyline`](Self::place_on_polyline) when the fit is singular.
    pub fn follow_polyline(&self, poly: &[Vec3]) -> Vec<f64> {
        let m = self.basis.samples();
        let (at, total) = polyline_walker(poly, self.start, self.target);
        let targets: Vec<Vec3> = (0..m)
            .map(|j| at(total * j as f64 / (m - 1) as f64))
            .collect();
        match self.basis.fit_interior(&targets, self.start, self.target) {
            Some(pts) => self.encode(&pts),
            None => self.place_on_polyline(poly),
        }
    }

    /// Interior control points placed on a polyline at even arc-length fractions, clamped
    /// into the bounds (a cruder seed than [`follow_polyline`](Self::follow_polyline): the
    /// curve cuts the polyline's bends).
    pub fn place_on_polyline(&self, poly: &[Vec3]) -> Vec<f64> {
        let n = self.cfg.control_points;
        let (at, total) = polyline_walker(poly, self.start, self.target);
        let pts: Vec<Vec3> = (1..n - 1)
            .map(|i| at(total * i as f64 / (n - 1) as f64))
            .collect();
        self.encode(&pts)
    }

    /// Evaluates the path of `x`; with `samples`, also records every sample.
    pub fn evaluate_with(&self, x: &[f64], samples: Option<&mut Vec<PathSample>>) -> PathEval {
        let cps = self.control_points(x);
        let mut pts = Vec::with_capacity(self.basis.samples());
        self.basis.eval_into(&cps, &mut pts);
        self.evaluate_points(&pts, samples)
    }

    /// The cost of the path of `x` if it is `≤ bound`; otherwise a value `> bound`
    /// ([`Problem::cost_mut_below`]). Every term of (4-17) adds up along the path (time,
    /// integrated violations, risk; the infeasibility offset once anything is violated), so
    /// the walk stops as soon as the partial cost passes `bound`.
    pub fn cost_below(&self, x: &[f64], bound: f64) -> f64 {
        let cps = self.control_points(x);
        let mut pts = Vec::with_capacity(self.basis.samples());
        self.basis.eval_into(&cps, &mut pts);
        self.walk(&pts, None, bound).cost
    }

    /// Evaluates a sampled path (its points in order).
    pub fn evaluate_points(&self, pts: &[Vec3], samples: Option<&mut Vec<PathSample>>) -> PathEval {
        self.walk(pts, samples, f64::INFINITY)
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

    /// The walk along the samples behind [`evaluate_points`](Self::evaluate_points) and
    /// [`cost_below`](Self::cost_below). When the partial cost plus a lower bound on the rest
    /// (the horizontal distance left to the target times the least cost per metre) passes
    /// `bound` — checked every 8 segments; the partial cost never decreases along the path
    /// and rounding is monotone, so this is a lower bound of the full cost — the walk stops
    /// and returns that lower bound in a partial evaluation, which is then only good for its
    /// cost.
    fn walk(
        &self,
        pts: &[Vec3],
        mut samples: Option<&mut Vec<PathSample>>,
        bound: f64,
    ) -> PathEval {
        let cfg = &self.cfg;
        let veh = &cfg.vehicle;
        let speed = veh.speed_mps;
        let (zmin, zmax) = (veh.depth_min_m, veh.depth_max_m);
        let mut viol = Violations::default();
        let mut time = 0.0;
        let mut length = 0.0;
        let mut risk = 0.0;
        let mut prev_dir_h: Option<(f64, f64)> = self.view.incoming;
        let mut prev_dt = 0.0;
        if let Some(s) = samples.as_deref_mut() {
            s.clear();
        }
        // Mid-segment mission times, for the obstacle pass (only when obstacles matter).
        let mut t_mids: Vec<f64> = Vec::new();
        if !self.relevant.is_empty() {
            t_mids.reserve(pts.len());
        }
        for (i, w) in pts.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let d = b - a;
            let len = d.norm();
            if i == 0 {
                viol.depth += depth_excess(a.z, zmin, zmax);
            }
            viol.depth += depth_excess(b.z, zmin, zmax) * (len / REF_LEN_M).max(0.1);
            if len < 1e-9 {
                if !self.relevant.is_empty() {
                    t_mids.push(f64::NAN);
                }
                continue;
            }
            length += len;
            let inv_len = 1.0 / len;
            let e = d * inv_len;
            let mid = (a + b) * 0.5;
            let c = self.view.current.velocity(&mid);
            let ce = c.dot(&e);
            let cross2 = (c.norm_squared() - ce * ce).max(0.0);
            let disc = speed * speed - cross2;
            let mut s = if disc >= 0.0 {
                ce + disc.sqrt()
            } else {
                f64::NEG_INFINITY
            };
            if s <= 0.0 {
                viol.current += len;
                s = 0.05 * speed;
            }
            // Body frame: heading along the horizontal water-relative velocity `vr`. Surge and
            // sway are the ground velocity's components along and across it; they are compared
            // with their limits on squares scaled by |vr_h|², so the normalisation (a square
            // root and two divisions) is paid only when a limit is exceeded or samples are
            // recorded.
            let body = |s: f64| {
                let g = e * s;
                let vr = g - c;
                let mut n2 = vr.x * vr.x + vr.y * vr.y;
                let (mut hx, mut hy) = (vr.x, vr.y);
                if n2 <= 1e-18 {
                    // Drifting with the current: heading along the track.
                    hx = e.x;
                    hy = e.y;
                    n2 = (hx * hx + hy * hy).max(1e-24);
                }
                let surge_n = g.x * hx + g.y * hy; // surge · |h|
                let sway_n = -g.x * hy + g.y * hx; // sway · |h|
                (g, n2, surge_n, sway_n)
            };
            let (mut g, mut n2, mut surge_n, mut sway_n) = body(s);
            let mut over_surge =
                surge_n > 0.0 && surge_n * surge_n > self.surge_max * self.surge_max * n2;
            if over_surge && veh.throttle {
                s = throttled_speed(&e, &c, s, self.surge_max);
                (g, n2, surge_n, sway_n) = body(s);
                over_surge =
                    surge_n > 0.0 && surge_n * surge_n > self.surge_max * self.surge_max * n2;
            }
            let dt = len / s;
            let over_sway = sway_n * sway_n > self.sway_max * self.sway_max * n2;
            let (surge, sway) = if over_surge || over_sway || samples.is_some() {
                let inv = 1.0 / n2.sqrt();
                (surge_n * inv, sway_n * inv)
            } else {
                (0.0, 0.0)
            };
            if over_surge {
                viol.surge += (surge - self.surge_max).max(0.0) * dt;
            }
            if over_sway {
                viol.sway += (sway.abs() - self.sway_max).max(0.0) * dt;
            }
            // Pitch from the tangent: tan θ = −Δz / horizontal length (tested without division).
            let horiz2 = d.x * d.x + d.y * d.y;
            let horiz = horiz2.sqrt();
            if d.z * d.z > self.tan_pitch_max * self.tan_pitch_max * horiz2 {
                let tp = if horiz > 1e-12 {
                    (d.z / horiz).abs()
                } else {
                    f64::INFINITY
                };
                viol.pitch += (tp.atan() - self.tan_pitch_max.atan()).max(0.0) * (len / REF_LEN_M);
            }
            // Yaw rate between this segment's and the previous one's horizontal directions.
            let dir_h = if horiz > 1e-12 {
                let ih = 1.0 / horiz;
                (d.x * ih, d.y * ih)
            } else {
                prev_dir_h.unwrap_or((1.0, 0.0))
            };
            let mut psi_rate = 0.0;
            if let Some((px, py)) = prev_dir_h {
                let dtm = 0.5 * (dt + prev_dt);
                let cosd = (px * dir_h.0 + py * dir_h.1).clamp(-1.0, 1.0);
                let sind = px * dir_h.1 - py * dir_h.0;
                let allowed = turn_allowance(self.yaw_rate_max, dtm);
                // sin a ≥ a − a³/6: a turn with |sin Δ| below that bound (and cos Δ > 0) is
                // within the limit, without any trigonometry.
                let surely_ok =
                    cosd > 0.0 && sind.abs() <= allowed - allowed * allowed * allowed / 6.0;
                if !surely_ok || samples.is_some() {
                    let dpsi = sind.atan2(cosd);
                    psi_rate = dpsi / dtm.max(1e-9);
                    viol.yaw_rate += (dpsi.abs() - allowed).max(0.0);
                }
            }
            // Land along the whole segment, cell by cell.
            if !self.view.mask.segment_clear((a.x, a.y), (b.x, b.y)) {
                viol.land += self.view.mask.blocked_length((a.x, a.y), (b.x, b.y));
            }
            if let Some(v) = self.view.map.value_at(mid.x, mid.y) {
                if v > 0.0 && v < 1.0 {
                    risk += f64::from(1.0 - v) * len;
                }
            }
            if !self.relevant.is_empty() {
                t_mids.push(self.view.t0 + time + 0.5 * dt);
            }
            if let Some(out) = samples.as_deref_mut() {
                let tan_pitch = if horiz > 1e-12 { -d.z / horiz } else { 0.0 };
                if out.is_empty() {
                    out.push(PathSample {
                        t: 0.0,
                        x: a.x,
                        y: a.y,
                        z: a.z,
                        u: surge,
                        v: sway,
                        w: g.z,
                        psi: dir_h.1.atan2(dir_h.0),
                        theta: tan_pitch.atan(),
                        psi_rate: 0.0,
                    });
                }
                out.push(PathSample {
                    t: time + dt,
                    x: b.x,
                    y: b.y,
                    z: b.z,
                    u: surge,
                    v: sway,
                    w: g.z,
                    psi: dir_h.1.atan2(dir_h.0),
                    theta: tan_pitch.atan(),
                    psi_rate,
                });
            }
            time += dt;
            prev_dir_h = Some(dir_h);
            prev_dt = dt;
            if i % 8 == 7 && bound < f64::INFINITY {
                // Partial cost plus a lower bound on the rest: the horizontal distance left to
                // the target at the least cost per metre.
                let rest = self.min_cost_per_m
                    * ((self.target.x - b.x).powi(2) + (self.target.y - b.y).powi(2)).sqrt();
                let partial = self.penalised(time, &viol, risk) + rest;
                if partial > bound {
                    return PathEval {
                        time_s: time,
                        length_m: length,
                        risk_m: risk,
                        feasible: false,
                        violations: viol,
                        cost: partial,
                    };
                }
            }
        }
        if !self.relevant.is_empty() {
            viol.obstacle = self.obstacle_violation(pts, &t_mids);
        }
        let cost = self.penalised(time, &viol, risk);
        let feasible = viol.none();
        PathEval {
            time_s: time,
            length_m: length,
            risk_m: risk,
            feasible,
            violations: viol,
            cost,
        }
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

    /// Evaluates the path of `x`.
    pub fn evaluate(&self, x: &[f64]) -> PathEval {
        self.evaluate_with(x, None)
    }

    /// The sampled points of the path of `x`.
    pub fn points(&self, x: &[f64]) -> Vec<Vec3> {
        let mut pts = Vec::new();
        self.basis.eval_into(&self.control_points(x), &mut pts);
        pts
    }
}

/// The point at arc length `s` along `poly` (clamped to its ends), and its length; a
/// polyline of fewer than two points or no length stands for the straight segment from
/// `start` to `target`.
fn polyline_walker<'p>(
    poly: &'p [Vec3],
    start: Vec3,
    target: Vec3,
) -> (impl Fn(f64) -> Vec3 + 'p, f64) {
    let mut cum = vec![0.0];
    for w in poly.windows(2) {
        cum.push(cum[cum.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = *cum.last().unwrap_or(&0.0);
    let degenerate = poly.len() < 2 || total <= 0.0;
    let len = if degenerate {
        (target - start).norm()
    } else {
        total
    };
    let at = move |s: f64| -> Vec3 {
        if degenerate {
            return start + (target - start) * (s / len.max(1e-9)).clamp(0.0, 1.0);
        }
        let k = cum.partition_point(|c| *c < s).clamp(1, poly.len() - 1);
        let seg = cum[k] - cum[k - 1];
        let f = if seg > 0.0 {
            ((s - cum[k - 1]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        poly[k - 1] + (poly[k] - poly[k - 1]) * f
    };
    (at, len)
}

/// The ground speed on a segment with unit direction `e` in current `c` after slowing through
/// the water so that the horizontal surge stays within `surge_max` (the `throttle` decision,
/// docs/MODEL.md): `s` is the full-speed ground speed of SPEC §4, returned unchanged when its
/// surge is within the limit.
///
/// In the horizontal plane, with `r` the water-relative speed along the track, `ce` and `k`
/// the along-track current and the squared cross-track current, the ground speed is `ce + r`
/// and the surge (ground velocity along the heading) is `r (r + ce) / √(r² + k)`, increasing
/// in `r` when `ce ≥ 0` (a following current, the only case in which surge can exceed a
/// limit above the water speed). The root of `r²(r + ce)² = u²(r² + k)` below the full-speed
/// `r` is found by Newton's method from the right, which converges monotonically there (the
/// polynomial is increasing and convex beyond the root); bisection covers the other cases.
/// The target is `surge_max · (1 − 10⁻⁹)` so that rounding never leaves the result above the
/// limit.
pub fn throttled_speed(e: &Vec3, c: &Vec3, s: f64, surge_max: f64) -> f64 {
    let eh2 = e.x * e.x + e.y * e.y;
    if eh2 < 1e-12 || s.is_nan() || s <= 0.0 {
        return s;
    }
    let eh = eh2.sqrt();
    let ce = (c.x * e.x + c.y * e.y) / eh;
    let k = (c.x * c.x + c.y * c.y - ce * ce).max(0.0);
    let r_full = s * eh - ce;
    if r_full <= 0.0 {
        return s;
    }
    let u = surge_max * (1.0 - 1e-9);
    let u2 = u * u;
    let poly = |r: f64| r * r * (r + ce) * (r + ce) - u2 * (r * r + k);
    if poly(r_full) <= 0.0 {
        return s;
    }
    let mut r = r_full;
    let mut solved = false;
    if ce >= 0.0 {
        for _ in 0..30 {
            let p = poly(r);
            if p <= 0.0 {
                solved = true;
                break;
            }
            let dp = 2.0 * r * ((r + ce) * (r + ce) + r * (r + ce) - u2);
            if dp.is_nan() || dp <= 0.0 {
                break;
            }
            let next = r - p / dp;
            if next.is_nan() || next >= r || next <= 0.0 {
                break;
            }
            if r - next < 1e-12 * r_full {
                // Converged from the right: step once more past the root's rounding.
                r = next - 1e-12 * r_full;
                solved = poly(r) <= 0.0;
                break;
            }
            r = next;
        }
    }
    if !solved {
        // Bisection on [0, r_full]: poly(0) = −u² k ≤ 0 < poly(r_full).
        let (mut lo, mut hi) = (0.0, r_full);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if poly(m) <= 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        r = lo;
    }
    let slowed = (ce + r) / eh;
    // Slowing down only helps while the vehicle still moves forward along the track.
    if slowed > 0.0 { slowed } else { s }
}

/// The largest heading change (rad) a yaw-rate limit allows over `dt` seconds (at most a
/// half turn).
#[inline]
pub(crate) fn turn_allowance(yaw_rate_max: f64, dt: f64) -> f64 {
    (yaw_rate_max * dt).min(std::f64::consts::PI)
}

/// Metres outside the depth band `[zmin, zmax]`.
#[inline]
pub(crate) fn depth_excess(z: f64, zmin: f64, zmax: f64) -> f64 {
    (zmin - z).max(0.0) + (z - zmax).max(0.0)
}

/// Distance from point `p` to segment `a → b`.
#[inline]
pub fn seg_point_distance(a: Vec3, b: Vec3, p: Vec3) -> f64 {
    let d = b - a;
    let l2 = d.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm()
}

impl<C: CurrentSampler> Problem for LegProblem<'_, C> {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.evaluate(x).cost
    }
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        self.cost_below(x, bound)
    }
}
