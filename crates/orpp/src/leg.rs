//! One leg as an optimisation problem over the interior B-spline control points (4-11,
//! 4-12): its bounds, the obstacles that matter, the limits the planner holds, the seeds a
//! search starts from, and the two fidelities its paths are evaluated at (SPEC §4).
//!
//! **Decisions.**
//! - Samples are evenly spaced in the spline parameter; their number is fixed per leg, so that
//!   the basis is precomputed once: SPEC §4's `max(samples_min, straight length /
//!   sample_spacing_m + 1)` (100 or one per 10 m, whichever is more). The *reference* fidelity
//!   walks every segment between them.
//! - The *search* fidelity (`fidelity = "multi"`, the default) walks chords over `stride`
//!   samples (about `search_spacing_m` long, at least `search_samples_min − 1` chords) where
//!   nothing happens, and the reference segments wherever something might: see
//!   [`crate::eval`]. The optimisers rank candidates with it; every path that is adopted,
//!   reported or flown is evaluated again at the reference fidelity
//!   ([`LegProblem::evaluate`]) (docs/MODEL.md, "Evaluation fidelity").
//! - Obstacles are checked at the time each segment is traversed (see [`crate::eval`]).
//! - The planner holds the kinematic limits tightened by `limit_margin` (4 %), because the
//!   field it plans in (a grid, sensed before the leg) differs slightly from the one the
//!   vehicle meets.

use armsp_environment::Vec3;
use armsp_environment::current::CurrentSampler;
use armsp_environment::map::{CellMask, TerrainMap};
use armsp_environment::obstacles::ObstacleEstimate;
use armsp_metaheur::{Bounds, Problem};

use crate::bspline::SampledBasis;
use crate::config::{Fidelity, OrppConfig};
use crate::error::OrppError;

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

/// A leg between two points as a [`Problem`] over the interior control points.
pub struct LegProblem<'a, C: CurrentSampler> {
    pub(crate) view: LegView<'a, C>,
    pub(crate) cfg: OrppConfig,
    pub(crate) start: Vec3,
    pub(crate) target: Vec3,
    /// The reference fidelity's samples (SPEC §4: one per `sample_spacing_m`, at least
    /// `samples_min`): what every adopted, reported or flown path is checked at.
    pub(crate) basis: SampledBasis,
    /// Reference samples per chord of the search fidelity (1: the search walks every
    /// reference segment).
    pub(crate) stride: usize,
    bounds: Bounds,
    /// Obstacles that can come near the control-point box during the leg, with a bound on
    /// their collision boundary over that time.
    pub(crate) relevant: Vec<(usize, f64)>,
    /// Mission time up to which the boundary bounds of `relevant` hold.
    pub(crate) horizon_end: f64,
    pub(crate) tan_pitch_max: f64,
    pub(crate) yaw_rate_max: f64,
    pub(crate) surge_max: f64,
    pub(crate) sway_max: f64,
    pub(crate) infeasible_offset: f64,
    /// A lower bound on the cost per metre of horizontal progress (s/m), for the early stop
    /// of bounded evaluations; 0 when none holds.
    pub(crate) min_cost_per_m: f64,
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
        let stride = match cfg.fidelity {
            Fidelity::Reference => 1,
            Fidelity::Multi => {
                let spacing = straight / (m - 1) as f64;
                let by_spacing = (cfg.search_spacing_m / spacing.max(1e-9)).round() as usize;
                let by_count = (m - 1) / cfg.search_samples_min.saturating_sub(1).max(1);
                by_spacing.min(by_count).max(1)
            }
        };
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
        let relevant: Vec<(usize, f64)> = view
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

        let surge_max = cfg.planned_surge_max();
        let sway_max = cfg.vehicle.sway_max_mps * (1.0 - cfg.limit_margin);
        Ok(LegProblem {
            view,
            cfg: cfg.clone(),
            start,
            target,
            basis,
            stride,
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
    /// Number of samples per path at the reference fidelity.
    pub fn samples(&self) -> usize {
        self.basis.samples()
    }
    /// Reference segments per chord of the search fidelity (1 when the search runs at the
    /// reference fidelity).
    pub fn search_stride(&self) -> usize {
        self.stride
    }
    /// Number of chord ends per path of the search fidelity where nothing calls for the
    /// reference segments (the reference's sample count when the stride is 1).
    pub fn search_samples(&self) -> usize {
        (self.basis.samples() - 1).div_ceil(self.stride) + 1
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

    /// The sampled points of the path of `x` (reference fidelity).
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

impl<C: CurrentSampler> Problem for LegProblem<'_, C> {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    /// The search fidelity's cost ([`LegProblem::search_cost`]).
    fn cost(&self, x: &[f64]) -> f64 {
        self.search_cost(x, f64::INFINITY)
    }
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        self.search_cost(x, bound)
    }
}
