//! The constructive ACO framework on a small closed tour over points on a circle, whose optimum
//! (the polygon) is known.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_metaheur::aco::*;
use armsp_metaheur::{Constructive, Executor, StopReason, Termination};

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
    fn finish(&self, s: Vec<usize>) -> Vec<usize> {
        s
    }
    fn evaluate(&self, ant: &mut Ant<Vec<usize>>) -> f64 {
        let s = &ant.solution;
        let len: f64 = s.windows(2).map(|w| self.d(w[0], w[1])).sum::<f64>()
            + self.d(*s.last().unwrap(), s[0]);
        self.finished.lock().unwrap().push(len);
        len
    }
}

fn colony(
    p: &Circle,
    config: AcoConfig,
    t: Termination,
    seed: u64,
) -> Executor<'_, Aco, Constructive<Circle>> {
    Executor::construction(p, Aco::new(config))
        .termination(t)
        .seed(seed)
}

#[test]
fn finds_the_polygon() {
    let p = Circle::new(10);
    let r = colony(
        &p,
        AcoConfig {
            ants: 30,
            ..Default::default()
        },
        Termination::iterations(60),
        1,
    )
    .parallel(false)
    .run()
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
                colony(
                    &p,
                    AcoConfig::default(),
                    Termination::iterations(20).with_max_evals(1000),
                    9,
                )
                .run()
                .unwrap()
            })
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.best_x, b.best_x);
    assert_eq!(a.history, b.history);
    assert_eq!(a.evals, 1000);
    assert_eq!(a.stop, StopReason::Evaluations);
}

#[test]
fn invalid_evaporation_is_rejected() {
    let p = Circle::new(5);
    let e = colony(
        &p,
        AcoConfig {
            evaporation: 1.8,
            ..Default::default()
        },
        Termination::iterations(5),
        0,
    )
    .run()
    .unwrap_err();
    assert!(
        e.to_string().contains("aco.evaporation") && e.to_string().contains("(0, 1]"),
        "{e}"
    );
}

/// The polygon as an ant: the points in angular order, the trail that walked it.
fn polygon(p: &Circle) -> Ant<Vec<usize>> {
    let mut order: Vec<usize> = (0..p.pts.len()).collect();
    order.sort_by(|&a, &b| {
        let ang = |i: usize| {
            p.pts[i]
                .1
                .atan2(p.pts[i].0)
                .rem_euclid(std::f64::consts::TAU)
        };
        ang(a).total_cmp(&ang(b))
    });
    let at = order.iter().position(|&i| i == 0).unwrap();
    order.rotate_left(at);
    Ant {
        trail: order.clone(),
        solution: order,
    }
}

#[test]
fn the_colony_gets_what_the_executor_gives_every_solver() {
    let p = Circle::new(12);
    // Observers see every record of the history; the elite holds distinct ants, cheapest
    // first; the stagnation stop ends the run.
    let mut seen = Vec::new();
    let r = colony(
        &p,
        AcoConfig {
            ants: 20,
            ..Default::default()
        },
        Termination::iterations(500).with_stagnation(armsp_metaheur::Stagnation::new(15, 0.0)),
        4,
    )
    .keep_best(4)
    .observe(|rec: &armsp_metaheur::IterRecord| seen.push(*rec))
    .run()
    .unwrap();
    assert_eq!(r.stop, StopReason::Stagnation);
    assert!(r.iterations < 500);
    assert_eq!(seen, r.history);
    assert_eq!(r.elite.len(), 4);
    assert_eq!(r.elite[0].1, r.best_cost);
    assert!(
        r.elite
            .windows(2)
            .all(|w| w[0].1 <= w[1].1 && w[0].0 != w[1].0)
    );
    assert_eq!(r.solver, "aco");

    // A warm start is evaluated before the first colony: the optimum given, the best after
    // the initial colony is the optimum and the run counted it.
    let opt = polygon(&p);
    let w = colony(&p, AcoConfig::default(), Termination::iterations(3), 4)
        .warm_start(vec![opt.clone()])
        .run()
        .unwrap();
    assert!((w.history[0].best - p.optimum()).abs() < 1e-9);
    assert_eq!(w.history[0].evals, AcoConfig::default().ants + 1);
    // A warm start naming a component the problem does not have is refused.
    let bad = Ant {
        solution: vec![0, 99],
        trail: vec![0, 99],
    };
    let e = colony(&p, AcoConfig::default(), Termination::iterations(3), 4)
        .warm_start(vec![bad])
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("99"), "{e}");
}

/// A constructive solver of one's own on the same executor: each ant picks uniformly among
/// the candidates (no pheromone, no heuristic).
#[derive(Default)]
struct RandomWalks {
    costs: Vec<f64>,
}

impl<C: Construction> armsp_metaheur::Solver<Constructive<C>> for RandomWalks {
    fn name(&self) -> &str {
        "random-walks"
    }
    fn validate(&self, _dim: usize) -> Result<(), armsp_metaheur::MetaheurError> {
        Ok(())
    }
    fn init(&mut self, ctx: &mut armsp_metaheur::Context<'_, Constructive<C>>) {
        self.step(ctx);
    }
    fn step(&mut self, ctx: &mut armsp_metaheur::Context<'_, Constructive<C>>) {
        let problem = ctx.problem();
        let n = ctx.evals_left().map_or(8, |l| l.min(8));
        let mut ants = Vec::new();
        for rng in &mut ctx.fork(n) {
            ants.push(walk(problem, |_, _, cands| {
                Some(cands[armsp_metaheur::population::index(rng, cands.len())].component)
            }));
        }
        self.costs = vec![0.0; ants.len()];
        ctx.evaluate(&mut ants, &mut self.costs);
    }
    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
}

#[test]
fn a_constructive_solver_of_ones_own_runs_on_the_executor() {
    let p = Circle::new(10);
    let r = Executor::construction(&p, RandomWalks::default())
        .termination(Termination::evaluations(100))
        .seed(2)
        .parallel(false)
        .run()
        .unwrap();
    assert_eq!(r.evals, 100);
    assert_eq!(r.stop, StopReason::Evaluations);
    assert_eq!(p.finished.lock().unwrap().len(), 100);
    // Every tour visits each point once; the colony does better than random walks.
    let mut v = r.best_x.solution.clone();
    v.sort();
    assert_eq!(v, (0..10).collect::<Vec<_>>());
    let aco = colony(&p, AcoConfig::default(), Termination::evaluations(100), 2)
        .run()
        .unwrap();
    assert!(
        aco.best_cost < r.best_cost,
        "{} vs {}",
        aco.best_cost,
        r.best_cost
    );
}

/// The circle with a skewed η, `(1 + b/10) / d(a, b)` from `a` to `b`, listed per pair or
/// not: the colony raises the listed η once per colony, and the run is the one that raises
/// each candidate's η (the same values) — bit for bit.
struct Skewed {
    c: Circle,
    list: bool,
}

impl Skewed {
    fn eta(&self, a: usize, b: usize) -> f64 {
        (1.0 + b as f64 / 10.0) / self.c.d(a, b)
    }
}

impl Construction for Skewed {
    type State = Vec<usize>;
    type Solution = Vec<usize>;
    fn components(&self) -> usize {
        self.c.components()
    }
    fn start(&self) -> (Vec<usize>, usize) {
        self.c.start()
    }
    fn candidates(&self, s: &Vec<usize>, out: &mut Vec<Candidate>) {
        let last = *s.last().unwrap();
        self.c.candidates(s, out);
        for c in out.iter_mut() {
            c.heuristic = self.eta(last, c.component);
        }
    }
    fn extend(&self, s: &mut Vec<usize>, c: usize) {
        self.c.extend(s, c)
    }
    fn is_complete(&self, s: &Vec<usize>) -> bool {
        self.c.is_complete(s)
    }
    fn finish(&self, s: Vec<usize>) -> Vec<usize> {
        s
    }
    fn evaluate(&self, ant: &mut Ant<Vec<usize>>) -> f64 {
        self.c.evaluate(ant)
    }
    fn pair_heuristics(&self) -> Option<Vec<(usize, usize, f64)>> {
        let n = self.c.pts.len();
        // Every pair but those out of 3, which the candidates' own η then covers.
        self.list.then(|| {
            (0..n)
                .flat_map(|a| (0..n).map(move |b| (a, b)))
                .filter(|&(a, b)| a != b && a != 3)
                .map(|(a, b)| (a, b, self.eta(a, b)))
                .collect()
        })
    }
}

#[test]
fn listed_pair_heuristics_give_the_same_run() {
    let run = |list: bool| {
        let p = Skewed {
            c: Circle::new(12),
            list,
        };
        // Serial evaluation, so that the costs are recorded in the ants' order.
        let r = Executor::construction(&p, Aco::new(AcoConfig::default()))
            .termination(Termination::iterations(30))
            .seed(5)
            .parallel(false)
            .run()
            .unwrap();
        let costs = p.c.finished.lock().unwrap().clone();
        (r, costs)
    };
    let ((a, ca), (b, cb)) = (run(false), run(true));
    assert_eq!(a.best_x, b.best_x);
    assert_eq!(a.history, b.history);
    assert!(ca == cb, "every ant's cost the same, in the same order");
}
