//! Weighted k-means (Lloyd's algorithm with k-means++ seeding), thesis eq. (4-1).

use rand::RngExt;

use crate::seeding::SimRng;

/// The result of a k-means clustering.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    /// Cluster centres.
    pub centroids: Vec<[f64; 3]>,
    /// Cluster of each input point.
    pub assignment: Vec<usize>,
    /// Total weight in each cluster.
    pub weights: Vec<f64>,
    /// Lloyd iterations run.
    pub iterations: usize,
}

fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// Clusters `points` (with `weights`, e.g. pixel counts of each colour) into at most `k`
/// clusters, minimising the weighted within-cluster sum of squared distances (4-1).
///
/// Seeding is k-means++ from `rng`; Lloyd iterations stop when no assignment changes or after
/// `max_iter`. Fewer than `k` distinct points give fewer clusters.
pub fn kmeans(
    points: &[[f64; 3]],
    weights: &[f64],
    k: usize,
    max_iter: usize,
    rng: &mut SimRng,
) -> Clustering {
    assert_eq!(points.len(), weights.len(), "one weight per point");
    let k = k.min(points.len()).max(1);
    if points.is_empty() {
        return Clustering {
            centroids: vec![],
            assignment: vec![],
            weights: vec![],
            iterations: 0,
        };
    }
    // k-means++: first centre weighted by mass, next ones by mass × squared distance.
    let mut centroids: Vec<[f64; 3]> = Vec::with_capacity(k);
    let total: f64 = weights.iter().sum();
    centroids.push(points[pick(weights, total, rng)]);
    let mut d2: Vec<f64> = points.iter().map(|p| dist2(p, &centroids[0])).collect();
    while centroids.len() < k {
        let scores: Vec<f64> = d2.iter().zip(weights).map(|(d, w)| d * w).collect();
        let s: f64 = scores.iter().sum();
        if s <= 0.0 {
            break; // fewer distinct points than clusters
        }
        let c = points[pick(&scores, s, rng)];
        for (d, p) in d2.iter_mut().zip(points) {
            *d = d.min(dist2(p, &c));
        }
        centroids.push(c);
    }
    let mut assignment = vec![usize::MAX; points.len()];
    let mut iterations = 0;
    loop {
        let mut changed = false;
        for (a, p) in assignment.iter_mut().zip(points) {
            let best = nearest(&centroids, p);
            if *a != best {
                *a = best;
                changed = true;
            }
        }
        iterations += 1;
        if !changed || iterations >= max_iter {
            break;
        }
        let mut sums = vec![[0.0; 3]; centroids.len()];
        let mut mass = vec![0.0; centroids.len()];
        for ((p, w), &a) in points.iter().zip(weights).zip(&assignment) {
            for c in 0..3 {
                sums[a][c] += p[c] * w;
            }
            mass[a] += w;
        }
        for (j, c) in centroids.iter_mut().enumerate() {
            if mass[j] > 0.0 {
                *c = [
                    sums[j][0] / mass[j],
                    sums[j][1] / mass[j],
                    sums[j][2] / mass[j],
                ];
            }
        }
    }
    let mut cw = vec![0.0; centroids.len()];
    for (w, &a) in weights.iter().zip(&assignment) {
        cw[a] += w;
    }
    Clustering {
        centroids,
        assignment,
        weights: cw,
        iterations,
    }
}

/// Index of the centroid nearest to `p`.
pub fn nearest(centroids: &[[f64; 3]], p: &[f64; 3]) -> usize {
    let mut best = 0;
    let mut bd = f64::INFINITY;
    for (j, c) in centroids.iter().enumerate() {
        let d = dist2(p, c);
        if d < bd {
            bd = d;
            best = j;
        }
    }
    best
}

fn pick(scores: &[f64], total: f64, rng: &mut SimRng) -> usize {
    let mut r = rng.random::<f64>() * total;
    for (i, s) in scores.iter().enumerate() {
        r -= s;
        if r <= 0.0 && *s > 0.0 {
            return i;
        }
    }
    // Rounding left a sliver: take the last point with positive score.
    scores.iter().rposition(|s| *s > 0.0).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeding::stream;

    #[test]
    fn separates_obvious_clusters() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [100.0, 100.0, 100.0],
            [101.0, 100.0, 100.0],
        ];
        let w = vec![1.0, 1.0, 1.0, 3.0];
        let c = kmeans(&pts, &w, 2, 50, &mut stream(0, "t", 0));
        assert_eq!(c.centroids.len(), 2);
        assert_eq!(c.assignment[0], c.assignment[1]);
        assert_eq!(c.assignment[2], c.assignment[3]);
        assert_ne!(c.assignment[0], c.assignment[2]);
        let heavy = c.assignment[3];
        assert!((c.centroids[heavy][0] - 100.75).abs() < 1e-9);
        assert!((c.weights[heavy] - 4.0).abs() < 1e-12);
    }

    #[test]
    fn fewer_points_than_clusters() {
        let pts = vec![[5.0, 5.0, 5.0], [5.0, 5.0, 5.0]];
        let c = kmeans(&pts, &[1.0, 1.0], 4, 10, &mut stream(0, "t", 0));
        assert_eq!(c.centroids.len(), 1);
    }
}
