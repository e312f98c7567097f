//! The constructive ACO framework on a small closed tour over points on a circle, whose optimum
//! (the polygon) is known.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_metaheur::aco::*;
use armsp_metaheur::{StopReason, Termination};

struct Circle {
    pts: Vec<(f64, f64)>,
    /// Cost of every ant finished, in order.
    finished: std::sync::Mutex<Vec<f64>>,
}

impl Circle {
    fn new(n: usize) -> Circle {
        // A fixed shuffle of the angles so the index order is not the answer.
        let order = [0usize, 5, 2, 8, 3, 7, 1, 6, 4, 9, 11, 10];
        let pts = (0..n)
            .map(|i| {
                let a = order[i] as f64 / n as f64 * std::f64::consts::TAU;
                (a.cos(), a.sin())
            })
            .collect();
        Circle {
            pts,
            finished: std::sync::Mutex::new(Vec::new()),
        }
    }
    fn d(&self, a: usize, b: usize) -> f64 {
        ((self.pts[a].0 - self.pts[b].0).powi(2) + (self.pts[a].1 - self.pts[b].1).powi(2)).sqrt()
    }
    fn optimum(&self) -> f64 {
        let n = self.pts.len() as f64;
        n * 2.0 * (std::f64::consts::PI / n).sin()
    }
}

impl Construction for Circle {
    type State = Vec<usize>;
    type Solution = Vec<usize>;
    fn components(&self) -> usize {
        self.pts.len()
    }
    fn start(&self) -> (Vec<usize>, usize) {
        (vec![0], 0)
    }
    fn candidates(&self, s: &Vec<usize>, out: &mut Vec<Candidate>) {
        let last = *s.last().unwrap();
        for c in 0..self.pts.len() {
            if !s.contains(&c) {
                out.push(Candidate {
                    component: c,
                    heuristic: 1.0 / self.d(last, c),
                });
            }
        }
    }
    fn extend(&self, s: &mut Vec<usize>, c: usize) {
        s.push(c);
    }
    fn is_complete(&self, s: &Vec<usize>) -> bool {
        s.len() == self.pts.len()
    }
    fn finish(&self, s: Vec<usize>, _trail: &[usize]) -> Finished<Vec<usize>> {
        let len: f64 = s.windows(2).map(|w| self.d(w[0], w[1])).sum::<f64>()
            + self.d(*s.last().unwrap(), s[0]);
        self.finished.lock().unwrap().push(len);
        Finished {
            solution: s,
            cost: len,
            trail: None,
        }
    }
}

#[test]
fn finds_the_polygon() {
    let p = Circle::new(10);
    let r = Aco::new(AcoConfig {
        ants: 30,
        ..Default::default()
    })
    .run(&p, &Termination::iterations(60), 1)
    .unwrap();
    assert!(
        (r.best_cost - p.optimum()).abs() < 1e-9,
        "{} vs {}",
        r.best_cost,
        p.optimum()
    );
    assert_eq!(r.history.len(), 61);
    // Every entry's best is the least cost of the ants finished up to it (serial construction:
    // in order), and the count is theirs.
    let costs = p.finished.lock().unwrap().clone();
    assert_eq!(costs.len(), r.evals);
    for h in &r.history {
        let best = costs[..h.evals]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(h.best, best, "iteration {}", h.iteration);
    }
}

#[test]
fn deterministic_across_thread_counts_and_budget_exact() {
    let p = Circle::new(12);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                Aco::new(AcoConfig::default())
                    .run(&p, &Termination::iterations(20).with_max_evals(1000), 9)
                    .unwrap()
            })
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.best, b.best);
    assert_eq!(a.history, b.history);
    assert_eq!(a.evals, 1000);
    assert_eq!(a.stop, StopReason::Evaluations);
}

#[test]
fn invalid_evaporation_is_rejected() {
    let p = Circle::new(5);
    let e = Aco::new(AcoConfig {
        evaporation: 1.8,
        ..Default::default()
    })
    .run(&p, &Termination::iterations(5), 0)
    .unwrap_err();
    assert!(
        e.to_string().contains("aco.evaporation") && e.to_string().contains("(0, 1]"),
        "{e}"
    );
}
