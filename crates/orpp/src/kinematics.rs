//! The one motion model of a leg: how the vehicle moves along a straight piece of path in a
//! current (thesis (4-13), (4-14); SPEC §4), and the limit checks on that motion.
//!
//! The planner's evaluation ([`crate::eval`]), the grid reference planner
//! ([`crate::reference`]) and the flight of a leg in the true world ([`crate::execute`]) all
//! move the vehicle with [`SegmentMotion`] and measure turns, pitch and depth with the helpers
//! here, so that the model a path is optimised against and the model it is flown in cannot
//! drift apart. They differ only in what they feed it: the planner a gridded snapshot sensed
//! before the leg and its margin-tightened limits, the flight the field in force and the
//! vehicle's own limits.

use armsp_environment::Vec3;

/// Length that violations measured per segment are scaled to (depth, pitch, obstacle
/// penetration × segment length / 10 m), metres.
pub const REF_LEN_M: f64 = 10.0;

/// The vehicle's motion along one straight segment with unit direction `e` in a current `c`
/// taken as uniform over it.
///
/// The vehicle crabs so that its water-relative velocity (speed |υ|) plus the current points
/// along `e`: ground speed `s = c·e + √(|υ|² − |c × e|²)` (SPEC §4). Where the root is
/// imaginary or `s ≤ 0` the current is stronger than the vehicle: the segment is flagged
/// ([`current_exceeded`](Self::current_exceeded)) and timed at 5 % of |υ|. With a throttle
/// limit, the vehicle slows through the water where a following current would push its surge
/// above that limit ([`throttled_speed`]).
///
/// Body frame: the heading is the horizontal water-relative velocity; surge and sway are the
/// ground velocity's components along and across it, heave its vertical component. They are
/// kept scaled by the heading vector's length so that the limit tests
/// ([`surge_above`](Self::surge_above), [`sway_above`](Self::sway_above)) need no square root
/// or division; [`surge`](Self::surge) and [`sway`](Self::sway) normalise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentMotion {
    /// Ground speed along the segment, m/s (5 % of |υ| where the current is stronger).
    pub speed: f64,
    /// Ground velocity, m/s.
    pub ground: Vec3,
    /// The current was stronger than the vehicle on this segment.
    pub current_exceeded: bool,
    /// Squared length of the horizontal heading vector.
    n2: f64,
    /// Surge × heading length.
    surge_n: f64,
    /// Sway × heading length.
    sway_n: f64,
}

impl SegmentMotion {
    /// The motion along unit direction `e` in current `c` at water speed `speed`; with
    /// `throttle_to = Some(u)`, slowed through the water where surge would exceed `u`.
    #[inline]
    pub fn new(e: &Vec3, c: &Vec3, speed: f64, throttle_to: Option<f64>) -> SegmentMotion {
        let ce = c.dot(e);
        let cross2 = (c.norm_squared() - ce * ce).max(0.0);
        let disc = speed * speed - cross2;
        let mut s = if disc >= 0.0 {
            ce + disc.sqrt()
        } else {
            f64::NEG_INFINITY
        };
        let current_exceeded = s <= 0.0;
        if current_exceeded {
            s = 0.05 * speed;
        }
        let mut m = Self::body(e, c, s, current_exceeded);
        if let Some(u) = throttle_to {
            if !current_exceeded && m.surge_above(u) {
                m = Self::body(e, c, throttled_speed(e, c, s, u), false);
            }
        }
        m
    }

    #[inline]
    fn body(e: &Vec3, c: &Vec3, s: f64, current_exceeded: bool) -> SegmentMotion {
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
        SegmentMotion {
            speed: s,
            ground: g,
            current_exceeded,
            n2,
            surge_n: g.x * hx + g.y * hy,
            sway_n: -g.x * hy + g.y * hx,
        }
    }

    /// Whether surge exceeds `limit` (m/s).
    #[inline]
    pub fn surge_above(&self, limit: f64) -> bool {
        self.surge_n > 0.0 && self.surge_n * self.surge_n > limit * limit * self.n2
    }

    /// Whether |sway| exceeds `limit` (m/s).
    #[inline]
    pub fn sway_above(&self, limit: f64) -> bool {
        self.sway_n * self.sway_n > limit * limit * self.n2
    }

    /// Surge, m/s.
    #[inline]
    pub fn surge(&self) -> f64 {
        self.surge_n * (1.0 / self.n2.sqrt())
    }

    /// Sway, m/s (positive to port).
    #[inline]
    pub fn sway(&self) -> f64 {
        self.sway_n * (1.0 / self.n2.sqrt())
    }

    /// Heave (vertical ground speed, positive down), m/s.
    #[inline]
    pub fn heave(&self) -> f64 {
        self.ground.z
    }

    /// Surge and sway excess over their limits, m/s (0 when within).
    #[inline]
    pub fn body_excess(&self, surge_max: f64, sway_max: f64) -> (f64, f64) {
        let surge = if self.surge_above(surge_max) {
            (self.surge() - surge_max).max(0.0)
        } else {
            0.0
        };
        let sway = if self.sway_above(sway_max) {
            (self.sway().abs() - sway_max).max(0.0)
        } else {
            0.0
        };
        (surge, sway)
    }
}

/// The ground speed on a segment with unit direction `e` in current `c` after slowing through
/// the water so that the horizontal surge stays within `surge_max` (the `throttle` decision,
/// docs/MODEL.md): `s` is the full-speed ground speed of SPEC §4, returned unchanged when its
/// surge is within the limit.
///
/// In the horizontal plane, with `r` the water-relative speed along the track, `ce` and `k`
/// the along-track current and the squared cross-track current, the ground speed is `ce + r`
/// and the surge (ground velocity along the heading) is `r (r + ce) / √(r² + k)`. The result
/// is the largest root `r*` of `f(r) = r²(r + ce)² − u²(r² + k)` below the full-speed `r`
/// (the fastest the vehicle may go). Every root has `r + ce ≥ u`, so `r* ≥ r₁ = u − ce`, and
/// `f` is convex and increasing on `[max(r₁, 0), ∞)` beyond `r*` (its second derivative is
/// at least `2(5u − ce)(u − ce)` there when `ce ≤ u`, and `2(ce² − u²)` when `ce > u`): so
/// Newton's method from any point right of `r*` converges to it monotonically. It starts
/// next to the root, at `r₁ + u k / (2 r₁²)` (the first-order root for a weak cross current),
/// after one Newton step when that is still left of it (convexity puts the step on the
/// right), and from the full-speed `r` when neither applies; bisection covers numerical
/// failure. The target is `surge_max · (1 − 10⁻⁹)` so that rounding never leaves the result
/// above the limit.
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
    let slope = |r: f64| 2.0 * r * ((r + ce) * (r + ce) + r * (r + ce) - u2);
    if poly(r_full) <= 0.0 {
        return s;
    }
    // A start in (r*, r_full]: next to the root where the first-order guess allows.
    let mut r = r_full;
    let r1 = u - ce;
    if r1 > 1e-9 * r_full {
        let guess = r1 + u * k / (2.0 * r1 * r1);
        if guess < r_full {
            let p = poly(guess);
            if p > 0.0 {
                r = guess;
            } else {
                let dp = slope(guess);
                let step = guess - p / dp;
                if dp > 0.0 && step.is_finite() && step < r_full && poly(step) > 0.0 {
                    r = step;
                }
            }
        }
    }
    let mut solved = false;
    for _ in 0..30 {
        let p = poly(r);
        if p <= 0.0 {
            solved = true;
            break;
        }
        let dp = slope(r);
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
pub fn turn_allowance(yaw_rate_max: f64, dt: f64) -> f64 {
    (yaw_rate_max * dt).min(std::f64::consts::PI)
}

/// A turn at the junction of two segments: the horizontal directions `prev` and `next`
/// (unit), the mean of the two segments' times `dt_mean`, and the yaw-rate limit. Returns the
/// yaw rate (rad/s) and the heading change beyond what the limit allows (rad, 0 when within).
///
/// With `exact = false`, a turn that is surely within the limit — an allowance `a` of a half
/// turn, or of a quarter turn with `cos Δ ≥ 0`, or `cos Δ > 0` and
/// `|sin Δ| ≤ a − a³/6 ≤ sin a` — returns `(0, 0)` without any trigonometry (the planner's
/// fast path; the rate is then not needed).
#[inline]
pub fn turn(
    prev: (f64, f64),
    next: (f64, f64),
    dt_mean: f64,
    yaw_rate_max: f64,
    exact: bool,
) -> (f64, f64) {
    let cosd = (prev.0 * next.0 + prev.1 * next.1).clamp(-1.0, 1.0);
    let sind = prev.0 * next.1 - prev.1 * next.0;
    let allowed = turn_allowance(yaw_rate_max, dt_mean);
    if !exact {
        // |Δ| ≤ π always, and ≤ π/2 when cos Δ ≥ 0.
        let surely_within = allowed >= std::f64::consts::PI
            || (cosd >= 0.0 && allowed >= std::f64::consts::FRAC_PI_2)
            || (cosd > 0.0 && sind.abs() <= allowed - allowed * allowed * allowed / 6.0);
        if surely_within {
            return (0.0, 0.0);
        }
    }
    let dpsi = sind.atan2(cosd);
    (dpsi / dt_mean.max(1e-9), (dpsi.abs() - allowed).max(0.0))
}

/// Pitch beyond `tan_pitch_max` of a segment `d` (rad, 0 when within): the path-tangent pitch
/// is `atan(−Δz / horizontal length)` (4-13), compared without a division while within.
#[inline]
pub fn pitch_excess(d: &Vec3, tan_pitch_max: f64) -> f64 {
    let horiz2 = d.x * d.x + d.y * d.y;
    if d.z * d.z <= tan_pitch_max * tan_pitch_max * horiz2 {
        return 0.0;
    }
    let horiz = horiz2.sqrt();
    let tp = if horiz > 1e-12 {
        (d.z / horiz).abs()
    } else {
        f64::INFINITY
    };
    (tp.atan() - tan_pitch_max.atan()).max(0.0)
}

/// Metres outside the depth band `[zmin, zmax]`.
#[inline]
pub fn depth_excess(z: f64, zmin: f64, zmax: f64) -> f64 {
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
