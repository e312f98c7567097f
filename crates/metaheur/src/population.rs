//! Helpers shared by the population-based solvers.

use rand::RngExt;

use crate::executor::Context;
use crate::rng::Rng;

/// `n` initial points: the warm starts first (at most `n`), then uniform samples in the bounds.
pub fn initial_points(ctx: &mut Context<'_>, n: usize) -> Vec<Vec<f64>> {
    let mut pts: Vec<Vec<f64>> = ctx.warm_start().iter().take(n).cloned().collect();
    let b = ctx.bounds().clone();
    while pts.len() < n {
        let rng = ctx.rng();
        pts.push(
            (0..b.dim())
                .map(|i| b.lower()[i] + rng.random::<f64>() * b.range(i))
                .collect(),
        );
    }
    pts
}

/// Indices sorted by cost, ties by index.
pub fn ranking(costs: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..costs.len()).collect();
    idx.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    idx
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
