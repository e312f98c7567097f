//! Problems: bounded continuous objectives to minimise.

use crate::error::MetaheurError;

/// Box bounds of a continuous problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Bounds {
    /// Bounds from per-dimension limits. Errors on empty, mismatched, non-finite or inverted
    /// bounds (`lower == upper` fixes a variable and is allowed).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Bounds, MetaheurError> {
        if lower.is_empty() {
            return Err(MetaheurError::Bounds("no dimensions".into()));
        }
        if lower.len() != upper.len() {
            return Err(MetaheurError::Bounds(format!(
                "{} lower but {} upper bounds",
                lower.len(),
                upper.len()
            )));
        }
        for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
            if !(l.is_finite() && u.is_finite()) {
                return Err(MetaheurError::Bounds(format!(
                    "dimension {i}: [{l}, {u}] is not finite"
                )));
            }
            if l > u {
                return Err(MetaheurError::Bounds(format!(
                    "dimension {i}: lower {l} above upper {u}"
                )));
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// The same interval in every one of `dim` dimensions.
    pub fn uniform(dim: usize, lo: f64, hi: f64) -> Result<Bounds, MetaheurError> {
        Bounds::new(vec![lo; dim], vec![hi; dim])
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }
    /// Lower limits.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Upper limits.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// Width of dimension `i`.
    #[inline]
    pub fn range(&self, i: usize) -> f64 {
        self.upper[i] - self.lower[i]
    }
    /// Whether `x` lies within the bounds.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (l, u))| *v >= *l && *v <= *u)
    }
    /// Clamps `x` into the bounds (NaN goes to the lower bound).
    #[inline]
    pub fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = if v.is_nan() {
                self.lower[i]
            } else {
                v.clamp(self.lower[i], self.upper[i])
            };
        }
    }
    /// Clamps one coordinate.
    #[inline]
    pub fn clamp_one(&self, i: usize, v: f64) -> f64 {
        if v.is_nan() {
            self.lower[i]
        } else {
            v.clamp(self.lower[i], self.upper[i])
        }
    }
}

/// A bounded continuous problem: minimise [`cost`](Problem::cost) over [`bounds`](Problem::bounds).
///
/// Costs that are NaN or infinite are treated as the worst possible by every solver.
pub trait Problem: Sync {
    /// The search box; its dimension is the problem's.
    fn bounds(&self) -> &Bounds;

    /// The cost of `x` (lower is better).
    fn cost(&self, x: &[f64]) -> f64;

    /// The cost of `x`, after optionally moving `x` to a better point within the bounds — a
    /// repair or local improvement written back into the population (Lamarckian learning).
    /// The default evaluates `x` unchanged. It must be deterministic in `x`.
    fn cost_mut(&self, x: &mut [f64]) -> f64 {
        self.cost(x)
    }

    /// Costs of a batch of points into `out` (same length), through
    /// [`cost_mut`](Problem::cost_mut). Override to evaluate a batch more cheaply than point by
    /// point; the executor may call it on chunks from several threads.
    fn cost_batch(&self, xs: &mut [Vec<f64>], out: &mut [f64]) {
        for (x, o) in xs.iter_mut().zip(out.iter_mut()) {
            *o = self.cost_mut(x);
        }
    }

    /// Like [`cost_mut`](Problem::cost_mut) where the caller only needs to know whether `x`
    /// does at least as well as `bound`: the exact cost when it is `≤ bound`, otherwise any
    /// value `> bound`. Solvers call it for a candidate that only replaces a known point when
    /// it is as good (DE's trial against its parent, a PSO particle against its personal
    /// best), so a problem whose cost accumulates term by term can stop as soon as the sum
    /// passes `bound` — with exactly the run it would have had otherwise. The default is exact.
    /// It must be deterministic in `(x, bound)`.
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        let _ = bound;
        self.cost_mut(x)
    }

    /// [`cost_mut_below`](Problem::cost_mut_below) over a batch, one bound per point.
    fn cost_batch_below(&self, xs: &mut [Vec<f64>], bounds: &[f64], out: &mut [f64]) {
        for ((x, b), o) in xs.iter_mut().zip(bounds).zip(out.iter_mut()) {
            *o = self.cost_mut_below(x, *b);
        }
    }
}

impl<P: Problem + ?Sized> Problem for &P {
    fn bounds(&self) -> &Bounds {
        (**self).bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (**self).cost(x)
    }
    fn cost_mut(&self, x: &mut [f64]) -> f64 {
        (**self).cost_mut(x)
    }
    fn cost_batch(&self, xs: &mut [Vec<f64>], out: &mut [f64]) {
        (**self).cost_batch(xs, out)
    }
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        (**self).cost_mut_below(x, bound)
    }
    fn cost_batch_below(&self, xs: &mut [Vec<f64>], bounds: &[f64], out: &mut [f64]) {
        (**self).cost_batch_below(xs, bounds, out)
    }
}

/// A problem made of a closure and bounds.
pub struct FnProblem<F: Fn(&[f64]) -> f64 + Sync> {
    bounds: Bounds,
    f: F,
}

impl<F: Fn(&[f64]) -> f64 + Sync> FnProblem<F> {
    /// Wraps `f` over `bounds`.
    pub fn new(bounds: Bounds, f: F) -> Self {
        FnProblem { bounds, f }
    }
}

impl<F: Fn(&[f64]) -> f64 + Sync> Problem for FnProblem<F> {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (self.f)(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_validation() {
        assert!(
            Bounds::new(vec![], vec![])
                .unwrap_err()
                .to_string()
                .contains("no dimensions")
        );
        assert!(
            Bounds::new(vec![1.0], vec![0.0])
                .unwrap_err()
                .to_string()
                .contains("above upper")
        );
        assert!(
            Bounds::new(vec![0.0], vec![f64::NAN])
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
        assert!(Bounds::new(vec![0.0, 1.0], vec![1.0]).is_err());
        let b = Bounds::uniform(2, -1.0, 1.0).unwrap();
        let mut x = [5.0, f64::NAN];
        b.clamp(&mut x);
        assert_eq!(x, [1.0, -1.0]);
        assert!(b.contains(&x));
        assert!(Bounds::new(vec![2.0], vec![2.0]).is_ok(), "fixed variable");
    }
}
