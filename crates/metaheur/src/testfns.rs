//! Standard test functions on their usual domains, any dimension; all have minimum 0.

use std::f64::consts::{E, PI};

use serde::{Deserialize, Serialize};

use crate::error::MetaheurError;
use crate::problem::{Bounds, Problem};

/// The benchmark functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TestFn {
    /// Σ x², on [−5.12, 5.12].
    Sphere,
    /// 10 d + Σ (x² − 10 cos 2πx), on [−5.12, 5.12].
    Rastrigin,
    /// Σ 100 (x_{i+1} − x_i²)² + (1 − x_i)², on [−5, 5]; minimum at (1, …, 1).
    Rosenbrock,
    /// −20 exp(−0.2 √(Σx²/d)) − exp(Σ cos 2πx / d) + 20 + e, on [−32.768, 32.768].
    Ackley,
    /// 1 + Σ x²/4000 − Π cos(x_i/√i), on [−600, 600].
    Griewank,
    /// 418.9829 d − Σ x sin √|x|, on [−500, 500]; minimum at (420.9687, …).
    Schwefel,
}

impl TestFn {
    /// Every function.
    pub const ALL: [TestFn; 6] = [
        TestFn::Sphere,
        TestFn::Rastrigin,
        TestFn::Rosenbrock,
        TestFn::Ackley,
        TestFn::Griewank,
        TestFn::Schwefel,
    ];

    /// Parses a name (`sphere`, `rastrigin`, …).
    pub fn parse(name: &str) -> Result<TestFn, MetaheurError> {
        TestFn::ALL
            .iter()
            .copied()
            .find(|f| f.name() == name.to_ascii_lowercase())
            .ok_or_else(|| {
                MetaheurError::param(
                    "function",
                    name,
                    "sphere, rastrigin, rosenbrock, ackley, griewank, schwefel",
                )
            })
    }

    /// The function's name.
    pub fn name(self) -> &'static str {
        match self {
            TestFn::Sphere => "sphere",
            TestFn::Rastrigin => "rastrigin",
            TestFn::Rosenbrock => "rosenbrock",
            TestFn::Ackley => "ackley",
            TestFn::Griewank => "griewank",
            TestFn::Schwefel => "schwefel",
        }
    }

    /// The usual domain `[lo, hi]` per dimension.
    pub fn domain(self) -> (f64, f64) {
        match self {
            TestFn::Sphere | TestFn::Rastrigin => (-5.12, 5.12),
            TestFn::Rosenbrock => (-5.0, 5.0),
            TestFn::Ackley => (-32.768, 32.768),
            TestFn::Griewank => (-600.0, 600.0),
            TestFn::Schwefel => (-500.0, 500.0),
        }
    }

    /// The location of the minimum in each coordinate.
    pub fn optimum_coordinate(self) -> f64 {
        match self {
            TestFn::Rosenbrock => 1.0,
            TestFn::Schwefel => 420.968_746_359_982,
            _ => 0.0,
        }
    }

    /// The function's value at `x`.
    pub fn eval(self, x: &[f64]) -> f64 {
        let d = x.len() as f64;
        match self {
            TestFn::Sphere => x.iter().map(|v| v * v).sum(),
            TestFn::Rastrigin => {
                10.0 * d
                    + x.iter()
                        .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
                        .sum::<f64>()
            }
            TestFn::Rosenbrock => x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum(),
            TestFn::Ackley => {
                let s2 = x.iter().map(|v| v * v).sum::<f64>() / d;
                let sc = x.iter().map(|v| (2.0 * PI * v).cos()).sum::<f64>() / d;
                -20.0 * (-0.2 * s2.sqrt()).exp() - sc.exp() + 20.0 + E
            }
            TestFn::Griewank => {
                let s = x.iter().map(|v| v * v).sum::<f64>() / 4000.0;
                let p: f64 = x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (v / ((i + 1) as f64).sqrt()).cos())
                    .product();
                1.0 + s - p
            }
            TestFn::Schwefel => {
                418.982_887_272_433_9 * d - x.iter().map(|v| v * v.abs().sqrt().sin()).sum::<f64>()
            }
        }
    }
}

/// A test function in `dim` dimensions as a [`Problem`].
#[derive(Debug, Clone, PartialEq)]
pub struct TestProblem {
    /// Which function.
    pub function: TestFn,
    bounds: Bounds,
}

impl TestProblem {
    /// `function` in `dim` dimensions on its usual domain (`dim` ≥ 1; Rosenbrock needs 2).
    pub fn new(function: TestFn, dim: usize) -> Result<TestProblem, MetaheurError> {
        let min = if function == TestFn::Rosenbrock { 2 } else { 1 };
        if dim < min || dim > 100_000 {
            return Err(MetaheurError::param("dim", dim, &format!("{min}..=100000")));
        }
        let (lo, hi) = function.domain();
        Ok(TestProblem {
            function,
            bounds: Bounds::uniform(dim, lo, hi)?,
        })
    }
}

impl Problem for TestProblem {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.function.eval(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minima_are_zero_at_the_optimum() {
        for f in TestFn::ALL {
            for dim in [2, 10, 30] {
                let x = vec![f.optimum_coordinate(); dim];
                assert!(
                    f.eval(&x).abs() < 1e-6,
                    "{} {dim}: {}",
                    f.name(),
                    f.eval(&x)
                );
                let off: Vec<f64> = x.iter().map(|v| v + 0.5).collect();
                assert!(f.eval(&off) > 1e-3, "{} is not minimal elsewhere", f.name());
            }
        }
        assert_eq!(TestFn::parse("Ackley").unwrap(), TestFn::Ackley);
        assert!(TestFn::parse("booth").is_err());
        assert!(TestProblem::new(TestFn::Rosenbrock, 1).is_err());
    }
}
