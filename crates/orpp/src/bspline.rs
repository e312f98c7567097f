//! Clamped uniform B-splines (thesis eqs. (4-11), (4-12)): the curve passes through its first
//! and last control points; basis functions at fixed parameters are precomputed once per leg.

use armsp_environment::Vec3;

/// Basis of a clamped uniform B-spline of order `k` over `n` control points, sampled at `m`
/// evenly spaced parameters in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct SampledBasis {
    n: usize,
    k: usize,
    /// For each sample: the first control point with a non-zero weight, and the `k` weights.
    span: Vec<usize>,
    weights: Vec<f64>,
}

/// The clamped uniform knot vector of `n` control points and order `k` (degree `k − 1`).
pub fn knots(n: usize, k: usize) -> Vec<f64> {
    let interior = n - k;
    let mut t = vec![0.0; k];
    for j in 1..=interior {
        t.push(j as f64 / (interior + 1) as f64);
    }
    t.extend(std::iter::repeat_n(1.0, k));
    t
}

/// The non-zero basis functions `N_{s..s+k−1, k}(u)` (Cox–de Boor) and `s`.
pub fn basis_at(n: usize, k: usize, t: &[f64], u: f64) -> (usize, Vec<f64>) {
    let p = k - 1;
    // Knot span l with t[l] <= u < t[l+1], clamped for u = 1.
    let mut l = p;
    while l < n - 1 && u >= t[l + 1] {
        l += 1;
    }
    let mut nb = vec![0.0; k];
    nb[0] = 1.0;
    let mut left = vec![0.0; k];
    let mut right = vec![0.0; k];
    for j in 1..=p {
        left[j] = u - t[l + 1 - j];
        right[j] = t[l + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            let denom = right[r + 1] + left[j - r];
            let tmp = if denom.abs() > 0.0 {
                nb[r] / denom
            } else {
                0.0
            };
            nb[r] = saved + right[r + 1] * tmp;
            saved = left[j - r] * tmp;
        }
        nb[j] = saved;
    }
    (l - p, nb)
}

impl SampledBasis {
    /// The basis of `n` control points, order `k`, at `m ≥ 2` samples.
    pub fn new(n: usize, k: usize, m: usize) -> SampledBasis {
        let t = knots(n, k);
        let mut span = Vec::with_capacity(m);
        let mut weights = Vec::with_capacity(m * k);
        for j in 0..m {
            let u = j as f64 / (m - 1) as f64;
            let (s, w) = basis_at(n, k, &t, u);
            span.push(s);
            weights.extend(w);
        }
        SampledBasis {
            n,
            k,
            span,
            weights,
        }
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.span.len()
    }
    /// Number of control points.
    pub fn control_points(&self) -> usize {
        self.n
    }

    /// Evaluates the curve of `cps` at every sample into `out` (4-12).
    #[inline]
    pub fn eval_into(&self, cps: &[Vec3], out: &mut Vec<Vec3>) {
        out.clear();
        out.reserve(self.span.len());
        for (j, &s) in self.span.iter().enumerate() {
            let w = &self.weights[j * self.k..(j + 1) * self.k];
            let mut p = Vec3::zeros();
            for (i, wi) in w.iter().enumerate() {
                p += cps[s + i] * *wi;
            }
            out.push(p);
        }
    }

    /// Interior control points (all but the first and last, which are `first` and `last`)
    /// whose curve is closest to `targets` — one point per sample — in least squares over the
    /// samples: the normal equations `AᵀA P = Aᵀ(Q − a₀ first − a_last last)` with `A` the
    /// interior basis weights, solved per coordinate by Gaussian elimination with partial
    /// pivoting. `None` when `targets` does not hold one point per sample or the system is
    /// singular (fewer distinct samples than interior control points).
    pub fn fit_interior(&self, targets: &[Vec3], first: Vec3, last: Vec3) -> Option<Vec<Vec3>> {
        let (n, k) = (self.n, self.k);
        if n < 3 || targets.len() != self.samples() {
            return None;
        }
        let ni = n - 2;
        // Normal matrix (ni × ni) and right-hand sides (ni × 3).
        let mut a = vec![0.0; ni * ni];
        let mut rhs = vec![Vec3::zeros(); ni];
        for (j, &s) in self.span.iter().enumerate() {
            let w = &self.weights[j * k..(j + 1) * k];
            let mut r = targets[j];
            for (i, wi) in w.iter().enumerate() {
                let c = s + i;
                if c == 0 {
                    r -= first * *wi;
                } else if c == n - 1 {
                    r -= last * *wi;
                }
            }
            for (i1, w1) in w.iter().enumerate() {
                let c1 = s + i1;
                if c1 == 0 || c1 == n - 1 {
                    continue;
                }
                rhs[c1 - 1] += r * *w1;
                for (i2, w2) in w.iter().enumerate() {
                    let c2 = s + i2;
                    if c2 == 0 || c2 == n - 1 {
                        continue;
                    }
                    a[(c1 - 1) * ni + (c2 - 1)] += w1 * w2;
                }
            }
        }
        // Gaussian elimination with partial pivoting.
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for col in 0..ni {
            let piv = (col..ni)
                .max_by(|&x, &y| a[x * ni + col].abs().total_cmp(&a[y * ni + col].abs()))?;
            if a[piv * ni + col].abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
                return None;
            }
            if piv != col {
                for c in 0..ni {
                    a.swap(piv * ni + c, col * ni + c);
                }
                rhs.swap(piv, col);
            }
            for row in col + 1..ni {
                let f = a[row * ni + col] / a[col * ni + col];
                if f != 0.0 {
                    for c in col..ni {
                        a[row * ni + c] -= f * a[col * ni + c];
                    }
                    let rc = rhs[col];
                    rhs[row] -= rc * f;
                }
            }
        }
        let mut x = vec![Vec3::zeros(); ni];
        for row in (0..ni).rev() {
            let mut r = rhs[row];
            for c in row + 1..ni {
                r -= x[c] * a[row * ni + c];
            }
            x[row] = r / a[row * ni + row];
        }
        x.iter()
            .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite())
            .then_some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cps() -> Vec<Vec3> {
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(100.0, 300.0, 10.0),
            Vec3::new(250.0, -80.0, 40.0),
            Vec3::new(400.0, 90.0, 20.0),
            Vec3::new(420.0, 500.0, 5.0),
            Vec3::new(700.0, 420.0, 60.0),
            Vec3::new(1000.0, 0.0, 30.0),
        ]
    }

    #[test]
    fn passes_through_its_end_points_and_partitions_unity() {
        let b = SampledBasis::new(7, 4, 101);
        let mut pts = Vec::new();
        b.eval_into(&cps(), &mut pts);
        assert!((pts[0] - cps()[0]).norm() < 1e-9);
        assert!((pts[100] - cps()[6]).norm() < 1e-9);
        for j in 0..101 {
            let s: f64 = b.weights[j * 4..j * 4 + 4].iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
            assert!(b.weights[j * 4..j * 4 + 4].iter().all(|w| *w >= -1e-12));
        }
    }

    #[test]
    fn collinear_control_points_give_a_straight_line() {
        let line: Vec<Vec3> = (0..7)
            .map(|i| Vec3::new(i as f64 * 10.0, i as f64 * 5.0, 2.0))
            .collect();
        let b = SampledBasis::new(7, 4, 50);
        let mut pts = Vec::new();
        b.eval_into(&line, &mut pts);
        for p in pts {
            assert!((p.y - p.x / 2.0).abs() < 1e-9 && (p.z - 2.0).abs() < 1e-12);
        }
        // Evenly spaced control points give uniform parameter speed for a cubic clamped spline
        // only approximately; monotone progress is what matters.
    }

    #[test]
    fn least_squares_fit_recovers_the_control_points_of_its_own_curve() {
        let b = SampledBasis::new(7, 4, 120);
        let mut pts = Vec::new();
        b.eval_into(&cps(), &mut pts);
        let fit = b.fit_interior(&pts, cps()[0], cps()[6]).unwrap();
        for (p, q) in fit.iter().zip(&cps()[1..6]) {
            assert!((p - q).norm() < 1e-6, "{p:?} vs {q:?}");
        }
        // Too few samples to determine five interior points, or the wrong number of targets.
        let few = SampledBasis::new(7, 4, 3);
        let mut three = Vec::new();
        few.eval_into(&cps(), &mut three);
        assert!(few.fit_interior(&three, cps()[0], cps()[6]).is_none());
        assert!(b.fit_interior(&three, cps()[0], cps()[6]).is_none());
    }

    #[test]
    fn order_two_is_the_control_polygon() {
        let b = SampledBasis::new(3, 2, 5);
        let poly = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(10.0, 10.0, 0.0),
        ];
        let mut pts = Vec::new();
        b.eval_into(&poly, &mut pts);
        assert!((pts[2] - poly[1]).norm() < 1e-12);
        assert!((pts[1] - Vec3::new(5.0, 0.0, 0.0)).norm() < 1e-12);
    }
}
