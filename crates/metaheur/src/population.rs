//! Helpers shared by the population-based solvers, public for solvers of one's own (see
//! `crates/armsp/examples/custom_solver.rs`): the initial population with warm starts and
//! local spreads, rankings, and the random draws the built-in solvers use, so that a solver
//! needs no random-number crate of its own.

use rand::RngExt;
use rand_distr::Distribution;

use crate::executor::Context;
use crate::rng::Rng;

/// `n` initial points: the warm starts first (at most `n`), then uniform samples in the bounds
/// — or, with an initial spread ([`Executor::initial_spread`](crate::Executor::initial_spread))
/// and warm starts, samples around the warm starts in turn: each coordinate Gaussian with a
/// standard deviation of the spread times the bound's width, clamped into the bounds.
pub fn initial_points(ctx: &mut Context<'_>, n: usize) -> Vec<Vec<f64>> {
    let warm: Vec<Vec<f64>> = ctx.warm_start().to_vec();
    let mut pts: Vec<Vec<f64>> = warm.iter().take(n).cloned().collect();
    let b = ctx.bounds().clone();
    let spread = ctx.initial_spread().filter(|_| !warm.is_empty());
    while pts.len() < n {
        let k = pts.len();
        let rng = ctx.rng();
        pts.push(match spread {
            Some(sd) => {
                let centre = &warm[k % warm.len()];
                (0..b.dim())
                    .map(|i| {
                        let z: f64 = rand_distr::StandardNormal.sample(rng);
                        b.clamp_one(i, centre[i] + z * sd * b.range(i))
                    })
                    .collect()
            }
            None => (0..b.dim())
                .map(|i| b.lower()[i] + rng.random::<f64>() * b.range(i))
                .collect(),
        });
    }
    pts
}

/// Indices sorted by cost, ties by index.
pub fn ranking(costs: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..costs.len()).collect();
    idx.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    idx
}

/// A standard normal draw.
#[inline]
pub fn standard_normal(rng: &mut Rng) -> f64 {
    rand_distr::StandardNormal.sample(rng)
}

/// A uniform index in `0..n` (`n ≥ 1`).
#[inline]
pub fn index(rng: &mut Rng, n: usize) -> usize {
    rng.random_range(0..n)
}

/// `v`, or — when outside `[lo, hi]` — the point midway between the parent's coordinate
/// `parent` and the violated bound (DE's and L-SHADE's bound handling).
#[inline]
pub fn midway_into_bounds(v: f64, parent: f64, lo: f64, hi: f64) -> f64 {
    if v < lo {
        0.5 * (parent + lo)
    } else if v > hi {
        0.5 * (parent + hi)
    } else {
        v
    }
}

/// A uniform draw in `[lo, hi)`.
#[inline]
pub fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + rng.random::<f64>() * (hi - lo)
}

/// Roulette-wheel pick of an index with probability proportional to `weights`.
pub fn roulette(rng: &mut Rng, weights: &[f64]) -> usize {
    let total: f64 = weights.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return rng.random_range(0..weights.len());
    }
    let mut r = rng.random::<f64>() * total;
    for (i, w) in weights.iter().enumerate() {
        r -= w;
        if r < 0.0 {
            return i;
        }
    }
    weights
        .iter()
        .rposition(|w| *w > 0.0)
        .unwrap_or(weights.len() - 1)
}
