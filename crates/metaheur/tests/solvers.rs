//! Behaviour every solver must show: convergence on the sphere, exact budgets, bounds,
//! warm starts, robustness to NaN, bad parameters, and thread-count independence.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Mutex;

use armsp_metaheur::testfns::{TestFn, TestProblem};
use armsp_metaheur::*;
use proptest::prelude::*;

fn solvers() -> Vec<(&'static str, Box<dyn Solver + Send>)> {
    ["pso", "de", "fa", "bbo", "ga", "lshade"]
        .into_iter()
        .map(|n| (n, solver_by_name(n).unwrap()))
        .collect()
}

#[test]
fn every_solver_reaches_1e_3_on_10d_sphere_in_20000_evaluations() {
    let sphere = TestProblem::new(TestFn::Sphere, 10).unwrap();
    for (name, _) in solvers() {
        for seed in 0..5 {
            let r = Executor::new(&sphere, solver_by_name(name).unwrap())
                .termination(Termination::evaluations(20_000))
                .seed(seed)
                .run()
                .unwrap();
            assert!(r.best_cost < 1e-3, "{name} seed {seed}: {}", r.best_cost);
            assert_eq!(r.evals, 20_000, "{name}");
            assert_eq!(r.stop, StopReason::Evaluations);
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let rastrigin = TestProblem::new(TestFn::Rastrigin, 8).unwrap();
    for (name, _) in solvers() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                Executor::new(&rastrigin, solver_by_name(name).unwrap())
                    .termination(Termination::iterations(30))
                    .seed(42)
                    .parallel(true)
                    .run()
                    .unwrap()
            })
        };
        let (a, b) = (run(1), run(4));
        assert_eq!(a.best_x, b.best_x, "{name}");
        assert_eq!(a.best_cost.to_bits(), b.best_cost.to_bits(), "{name}");
        assert_eq!(a.history, b.history, "{name}");
        let serial = Executor::new(&rastrigin, solver_by_name(name).unwrap())
            .termination(Termination::iterations(30))
            .seed(42)
            .parallel(false)
            .run()
            .unwrap();
        assert_eq!(
            serial.best_x, a.best_x,
            "{name}: serial and parallel evaluation agree"
        );
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let p = TestProblem::new(TestFn::Ackley, 6).unwrap();
    for (name, _) in solvers() {
        let go = |s| {
            Executor::new(&p, solver_by_name(name).unwrap())
                .termination(Termination::iterations(10))
                .seed(s)
                .run()
                .unwrap()
        };
        assert_eq!(go(1).best_x, go(1).best_x, "{name}");
        assert_ne!(go(1).best_x, go(2).best_x, "{name}");
    }
}

/// A problem that records every point it is asked to evaluate.
struct Recorder {
    inner: TestProblem,
    seen: Mutex<Vec<Vec<f64>>>,
    nan_half: bool,
}

impl Problem for Recorder {
    fn bounds(&self) -> &Bounds {
        self.inner.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.seen.lock().unwrap().push(x.to_vec());
        if self.nan_half && x[0] > 0.0 {
            f64::NAN
        } else {
            self.inner.cost(x)
        }
    }
}

fn recorder(f: TestFn, dim: usize, nan_half: bool) -> Recorder {
    Recorder {
        inner: TestProblem::new(f, dim).unwrap(),
        seen: Mutex::new(vec![]),
        nan_half,
    }
}

#[test]
fn nan_costs_count_as_worst_and_never_poison_the_search() {
    for (name, _) in solvers() {
        let p = recorder(TestFn::Sphere, 4, true);
        let r = Executor::new(&p, solver_by_name(name).unwrap())
            .termination(Termination::iterations(40))
            .seed(3)
            .run()
            .unwrap();
        assert!(r.best_cost.is_finite(), "{name}");
        assert!(
            r.best_x[0] <= 0.0,
            "{name}: the best never comes from the NaN half"
        );
        assert!(
            r.history
                .iter()
                .all(|h| !h.best.is_nan() && !h.mean.is_nan()),
            "{name}"
        );
    }
}

#[test]
fn bad_parameters_and_bounds_are_errors() {
    let p = TestProblem::new(TestFn::Sphere, 3).unwrap();
    let e = Executor::new(
        &p,
        De::new(DeConfig {
            population: 3,
            ..Default::default()
        }),
    )
    .run()
    .unwrap_err();
    assert!(
        e.to_string().contains("de.population") && e.to_string().contains("at least 4"),
        "{e}"
    );
    let e = Executor::new(
        &p,
        Pso::new(PsoConfig {
            c1_start: f64::NAN,
            ..Default::default()
        }),
    )
    .run()
    .unwrap_err();
    assert!(e.to_string().contains("pso.c1_start"), "{e}");
    let e = Executor::new(
        &p,
        Fa::new(FaConfig {
            damping: 1.5,
            ..Default::default()
        }),
    )
    .run()
    .unwrap_err();
    assert!(e.to_string().contains("fa.damping"), "{e}");
    let e = Executor::new(
        &p,
        Bbo::new(BboConfig {
            elites: 100,
            ..Default::default()
        }),
    )
    .run()
    .unwrap_err();
    assert!(e.to_string().contains("bbo.elites"), "{e}");
    let e = Executor::new(
        &p,
        Ga::new(GaConfig {
            operators: vec![],
            ..Default::default()
        }),
    )
    .run()
    .unwrap_err();
    assert!(e.to_string().contains("ga.operators"), "{e}");
    let e = Executor::new(&p, Pso::default())
        .termination(Termination::none().with_target(0.0))
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("termination"), "{e}");
    assert!(Bounds::new(vec![1.0, 0.0], vec![0.0, 1.0]).is_err());
    let e = Executor::new(&p, Pso::default())
        .warm_start(vec![vec![0.0; 2]])
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("warm start 0"), "{e}");
    let e = Executor::new(&p, Pso::default())
        .warm_start(vec![vec![99.0; 3]])
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("outside the bounds"), "{e}");
}

#[test]
fn target_cost_and_time_limits_stop_the_run() {
    let p = TestProblem::new(TestFn::Sphere, 3).unwrap();
    let r = Executor::new(&p, De::default())
        .termination(Termination::iterations(1000).with_target(1e-2))
        .seed(1)
        .run()
        .unwrap();
    assert_eq!(r.stop, StopReason::Target);
    assert!(r.best_cost <= 1e-2 && r.iterations < 1000);
    // The target is checked after every iteration: the iteration before the last had not
    // reached it.
    assert!(r.history[r.history.len() - 2].best > 1e-2);
    // A zero time limit stops the run before its first iteration, whatever else is allowed.
    let r = Executor::new(&p, De::default())
        .termination(
            Termination::none()
                .with_time(std::time::Duration::ZERO)
                .with_max_evals(10_000_000),
        )
        .run()
        .unwrap();
    assert_eq!(r.stop, StopReason::Time);
    assert_eq!((r.iterations, r.evals), (0, DeConfig::default().population));
    // The time limit as such, on the clock the executor reads.
    let t = Termination::none().with_time(std::time::Duration::from_millis(5));
    let ms = std::time::Duration::from_millis;
    assert_eq!(t.check(3, 100, false, ms(4), &[1.0]), None);
    assert_eq!(
        t.check(3, 100, false, ms(5), &[1.0]),
        Some(StopReason::Time)
    );
    // An evaluation limit is hit exactly, even part-way through a population.
    let r = Executor::new(&p, De::default())
        .termination(Termination::evaluations(1234))
        .run()
        .unwrap();
    assert_eq!((r.stop, r.evals), (StopReason::Evaluations, 1234));
}

#[test]
fn observers_see_every_iteration() {
    let p = TestProblem::new(TestFn::Sphere, 3).unwrap();
    let mut seen = Vec::new();
    let r = Executor::new(&p, Pso::default())
        .termination(Termination::iterations(7))
        .observe(|r: &IterRecord| seen.push(r.iteration))
        .run()
        .unwrap();
    assert_eq!(seen, (0..=7).collect::<Vec<_>>());
    assert_eq!(r.history.len(), 8);
}

#[test]
fn the_history_records_the_best_of_the_points_evaluated() {
    // Every entry's best is the least cost of the points evaluated up to it, recomputed from
    // the points themselves (in evaluation order), and its evaluation count is theirs.
    for (name, _) in solvers() {
        let p = recorder(TestFn::Rastrigin, 3, false);
        let r = Executor::new(&p, solver_by_name(name).unwrap())
            .termination(Termination::iterations(12))
            .seed(5)
            .parallel(false)
            .run()
            .unwrap();
        let costs: Vec<f64> = p
            .seen
            .lock()
            .unwrap()
            .iter()
            .map(|x| p.inner.cost(x))
            .collect();
        assert_eq!(costs.len(), r.evals, "{name}");
        for h in &r.history {
            let best = costs[..h.evals]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert_eq!(h.best, best, "{name}, iteration {}", h.iteration);
        }
        assert_eq!(
            r.best_cost,
            p.inner.cost(&r.best_x),
            "{name}: the best point's own cost"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn every_evaluated_point_is_within_bounds(which in 0usize..6, seed in 0u64..1000, f in 0usize..6) {
        let (name, solver) = solvers().swap_remove(which);
        let p = recorder(TestFn::ALL[f], 5, false);
        Executor::new(&p, solver).termination(Termination::iterations(15)).seed(seed).run().unwrap();
        let seen = p.seen.lock().unwrap();
        prop_assert!(!seen.is_empty());
        for x in seen.iter() {
            prop_assert!(p.bounds().contains(x), "{} evaluated {:?}", name, x);
        }
    }

    #[test]
    fn warm_starts_are_in_the_initial_population(which in 0usize..6, seed in 0u64..1000, k in 1usize..5) {
        let (name, solver) = solvers().swap_remove(which);
        let p = recorder(TestFn::Rastrigin, 4, false);
        let warm: Vec<Vec<f64>> = (0..k).map(|i| vec![0.1 * i as f64 - 0.2; 4]).collect();
        let pop = match name { "ga" => 70, "lshade" => 18 * 4, _ => 100 };
        Executor::new(&p, solver).termination(Termination::iterations(1)).seed(seed).parallel(false).warm_start(warm.clone()).run().unwrap();
        let seen = p.seen.lock().unwrap();
        let initial = &seen[..pop];
        for w in &warm {
            prop_assert!(initial.contains(w), "{}: warm start {:?} missing", name, w);
        }
    }

    #[test]
    fn evaluation_and_iteration_limits_are_exact(which in 0usize..6, seed in 0u64..1000, max_evals in 1usize..700, max_iter in 0usize..12) {
        let (name, solver) = solvers().swap_remove(which);
        let p = recorder(TestFn::Sphere, 3, false);
        let r = Executor::new(&p, solver)
            .termination(Termination::iterations(max_iter).with_max_evals(max_evals))
            .seed(seed)
            .run()
            .unwrap();
        let made = p.seen.lock().unwrap().len();
        prop_assert_eq!(made, r.evals, "{}", name);
        prop_assert!(r.evals <= max_evals);
        prop_assert!(r.iterations <= max_iter);
        match r.stop {
            StopReason::Evaluations => prop_assert_eq!(r.evals, max_evals),
            StopReason::Iterations => prop_assert_eq!(r.iterations, max_iter),
            other => prop_assert!(false, "unexpected stop {:?}", other),
        }
    }
}

/// Rastrigin summed term by term, stopping as soon as the partial sum passes the bound (every
/// term is non-negative), counting the evaluations that stopped early.
struct EarlyExit {
    inner: TestProblem,
    stopped: std::sync::atomic::AtomicUsize,
}

impl Problem for EarlyExit {
    fn bounds(&self) -> &Bounds {
        self.inner.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.inner.cost(x)
    }
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        let mut sum = 0.0;
        for &v in x.iter() {
            sum += 10.0 + v * v - 10.0 * (std::f64::consts::TAU * v).cos();
            // A margin far above rounding keeps "partial > bound ⇒ cost > bound" exact.
            if sum > bound + 1e-9 * (1.0 + bound.abs()) {
                self.stopped
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                return sum;
            }
        }
        self.inner.cost(x)
    }
}

#[test]
fn stopping_evaluations_at_their_bound_changes_nothing_but_the_work() {
    let exact = TestProblem::new(TestFn::Rastrigin, 8).unwrap();
    let early = EarlyExit {
        inner: TestProblem::new(TestFn::Rastrigin, 8).unwrap(),
        stopped: Default::default(),
    };
    for name in ["de", "pso"] {
        let run = |p: &dyn Problem| {
            Executor::new(p, solver_by_name(name).unwrap())
                .termination(Termination::iterations(40))
                .seed(7)
                .run()
                .unwrap()
        };
        let before = early.stopped.load(std::sync::atomic::Ordering::Relaxed);
        let (a, b) = (run(&exact), run(&early));
        let stopped = early.stopped.load(std::sync::atomic::Ordering::Relaxed) - before;
        assert!(
            stopped > 100,
            "{name}: only {stopped} evaluations stopped early"
        );
        assert_eq!(a.best_x, b.best_x, "{name}");
        assert_eq!(a.best_cost.to_bits(), b.best_cost.to_bits(), "{name}");
        assert_eq!(a.history, b.history, "{name}");
        assert_eq!(a.evals, b.evals, "{name}");
    }
}

#[test]
fn stagnation_stops_a_run_that_no_longer_improves() {
    // A flat cost never improves: every solver stops after exactly the window.
    let flat = FnProblem::new(Bounds::uniform(4, -1.0, 1.0).unwrap(), |_| 3.0);
    for (name, _) in solvers() {
        let r = Executor::new(&flat, solver_by_name(name).unwrap())
            .termination(Termination::iterations(100).with_stagnation(Stagnation::new(7, 1e-6)))
            .seed(3)
            .run()
            .unwrap();
        assert_eq!(r.stop, StopReason::Stagnation, "{name}");
        assert_eq!(r.iterations, 7, "{name}");
        assert_eq!(r.history.len(), 8, "{name}");
    }
    // A run that keeps improving by more than the tolerance runs to its iteration limit: DE on
    // the sphere halves its best cost every few generations.
    let sphere = TestProblem::new(TestFn::Sphere, 5).unwrap();
    let r = Executor::new(&sphere, De::default())
        .termination(Termination::iterations(60).with_stagnation(Stagnation::new(10, 1e-3)))
        .seed(3)
        .run()
        .unwrap();
    assert_eq!(r.stop, StopReason::Iterations);
    // And the stop comes at the first iteration whose window shows too little improvement.
    let r = Executor::new(&sphere, De::default())
        .termination(Termination::iterations(400).with_stagnation(Stagnation::new(5, 0.5)))
        .seed(3)
        .run()
        .unwrap();
    assert_eq!(r.stop, StopReason::Stagnation);
    let best: Vec<f64> = r.history.iter().map(|h| h.best).collect();
    let stalled = |i: usize| i >= 5 && best[i - 5] - best[i] <= 0.5 * best[i - 5].abs();
    let first = (0..best.len()).find(|&i| stalled(i)).unwrap();
    assert_eq!(r.iterations, first);
}

#[test]
fn stagnation_rule_on_infinite_and_near_zero_costs() {
    let s = Stagnation::new(2, 0.1);
    assert!(!s.reached(&[5.0, 4.0]), "not a full window yet");
    assert!(s.reached(&[5.0, 4.8, 4.6]), "4 % in two iterations");
    assert!(!s.reached(&[5.0, 4.0, 3.0]), "40 %");
    assert!(
        s.reached(&[f64::INFINITY; 3]),
        "nothing finite for a whole window"
    );
    assert!(
        !s.reached(&[f64::INFINITY, f64::INFINITY, 7.0]),
        "became finite"
    );
    let abs = Stagnation {
        abs_tol: 1e-3,
        ..Stagnation::new(1, 0.0)
    };
    assert!(abs.reached(&[1e-9, 0.0]));
    assert!(!abs.reached(&[1.0, 0.0]));
    let e = Executor::new(&TestProblem::new(TestFn::Sphere, 2).unwrap(), De::default())
        .termination(Termination::iterations(5).with_stagnation(Stagnation::new(0, 0.1)))
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("window"), "{e}");
    let e = Executor::new(&TestProblem::new(TestFn::Sphere, 2).unwrap(), De::default())
        .termination(Termination::iterations(5).with_stagnation(Stagnation::new(3, f64::NAN)))
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("rel_tol"), "{e}");
}

#[test]
fn the_elite_is_the_cheapest_distinct_points_evaluated() {
    // Record every evaluated point and its cost, then compare with the run's elite. BBO
    // evaluates exactly (DE and PSO make bounded evaluations, whose costs above the bound are
    // not ranked; tested below).
    let p = recorder(TestFn::Rastrigin, 4, false);
    let k = 6;
    let r = Executor::new(&p, Bbo::default())
        .termination(Termination::iterations(20))
        .seed(9)
        .keep_best(k)
        .run()
        .unwrap();
    let mut seen: Vec<(Vec<f64>, f64)> = p
        .seen
        .lock()
        .unwrap()
        .iter()
        .map(|x| (x.clone(), p.inner.cost(x)))
        .collect();
    seen.sort_by(|a, b| a.1.total_cmp(&b.1));
    seen.dedup_by(|a, b| a.0 == b.0);
    assert_eq!(r.elite.len(), k);
    for (i, (x, c)) in r.elite.iter().enumerate() {
        assert_eq!(*c, seen[i].1, "rank {i}: the {i}-th cheapest cost");
        assert_eq!(p.inner.cost(x), *c, "rank {i}: its own cost");
    }
    assert_eq!(r.elite[0].1, r.best_cost);
    assert_eq!(r.elite[0].0, r.best_x);
    for w in r.elite.windows(2) {
        assert!(w[0].1 <= w[1].1 && w[0].0 != w[1].0);
    }
    // Off by default.
    let r = Executor::new(&p, Pso::default())
        .termination(Termination::iterations(2))
        .run()
        .unwrap();
    assert!(r.elite.is_empty());
    // With bounded evaluations (PSO against personal bests) the elite still holds distinct
    // points at their own costs, cheapest first, the run's best first of all.
    let r = Executor::new(&p, Pso::default())
        .termination(Termination::iterations(20))
        .seed(9)
        .keep_best(k)
        .run()
        .unwrap();
    assert_eq!(r.elite.len(), k);
    assert_eq!((&r.elite[0].0, r.elite[0].1), (&r.best_x, r.best_cost));
    for (x, c) in &r.elite {
        assert_eq!(p.inner.cost(x), *c);
    }
    for w in r.elite.windows(2) {
        assert!(w[0].1 <= w[1].1 && w[0].0 != w[1].0);
    }
}

/// A local search (a population drawn around a warm start with a small spread) stays local
/// with FA too: its random step starts at the spread's scale, not at α0 = 0.4 of the width
/// (which throws fireflies up to a fifth of the box away on the first move).
#[test]
fn fa_local_search_steps_at_the_spread_scale() {
    let p = recorder(TestFn::Sphere, 5, false);
    let warm = vec![1.0; 5];
    Executor::new(
        &p,
        Fa::new(FaConfig {
            population: 10,
            ..Default::default()
        }),
    )
    .warm_start(vec![warm.clone()])
    .initial_spread(0.01)
    .termination(Termination::iterations(3))
    .seed(4)
    .parallel(false)
    .run()
    .unwrap();
    let seen = p.seen.lock().unwrap();
    assert!(seen.len() >= 30);
    // Width 10.24: the spread's σ is 0.10, the step's half-range √12 · 0.01 / 2 · 10.24 = 0.18;
    // with α0 the half-range would be 2.05.
    let far = seen
        .iter()
        .flat_map(|x| x.iter().map(|v| (v - 1.0).abs()))
        .fold(0.0, f64::max);
    assert!(far < 1.0, "a point {far} from the warm start");
}

/// A PSO local search keeps its particles at the spread's scale: its velocity clamp never
/// exceeds the spread (with the thesis's inertia of 1.4 at the start, velocities otherwise
/// grow to the global clamp, 0.2 of the width, within a few iterations).
#[test]
fn pso_local_search_moves_at_the_spread_scale() {
    let p = recorder(TestFn::Sphere, 5, false);
    Executor::new(
        &p,
        Pso::new(PsoConfig {
            population: 10,
            ..Default::default()
        }),
    )
    .warm_start(vec![vec![0.0; 5]])
    .initial_spread(0.01)
    .termination(Termination::iterations(20))
    .seed(4)
    .parallel(false)
    .run()
    .unwrap();
    let seen = p.seen.lock().unwrap();
    let far = seen
        .iter()
        .flat_map(|x| x.iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    assert!(far < 1.0, "a point {far} from the warm start (the optimum)");
}

#[test]
fn lshade_shrinks_its_population_linearly_with_the_budget() {
    let p = TestProblem::new(TestFn::Rastrigin, 5).unwrap();
    let r = Executor::new(&p, Lshade::default())
        .termination(Termination::evaluations(20_000))
        .seed(3)
        .run()
        .unwrap();
    assert_eq!(r.evals, 20_000);
    // Evaluations per iteration are the population: 18 × 5 at the start, 4 at the end, never
    // growing on the way.
    let sizes: Vec<usize> = r
        .history
        .windows(2)
        .map(|w| w[1].evals - w[0].evals)
        .collect();
    assert_eq!(r.history[0].evals, 90);
    assert_eq!(sizes[0], 90);
    assert!(sizes.windows(2).all(|w| w[1] <= w[0]), "{sizes:?}");
    let last = sizes[sizes.len() - 2];
    assert!(last <= 5, "population near the end: {last}");
    // Half-way through the budget the population is about half-way too.
    let half = r.history.iter().position(|h| h.evals >= 10_000).unwrap();
    let mid = sizes[half.min(sizes.len() - 1)];
    assert!((30..=60).contains(&mid), "population half-way: {mid}");
}

#[test]
fn lshade_defaults_solve_10d_rosenbrock_where_the_thesis_de_does_not() {
    // The crate's general-purpose default against the thesis DE's parameters, 50 000
    // evaluations (docs/benchmarks.md compares both with SciPy's defaults over 25 seeds).
    let p = TestProblem::new(TestFn::Rosenbrock, 10).unwrap();
    let run = |s: Box<dyn Solver + Send>, seed| {
        Executor::new(&p, s)
            .termination(Termination::evaluations(50_000))
            .seed(seed)
            .run()
            .unwrap()
            .best_cost
    };
    for seed in 0..3 {
        let l = run(Box::<Lshade>::default(), seed);
        let d = run(Box::<De>::default(), seed);
        assert!(l < 1e-8, "seed {seed}: L-SHADE {l:e}");
        assert!(l < d, "seed {seed}: L-SHADE {l:e}, thesis DE {d:e}");
    }
}

#[test]
fn lshade_parameters_out_of_range_are_errors() {
    let p = TestProblem::new(TestFn::Sphere, 3).unwrap();
    for (cfg, key) in [
        (
            LshadeConfig {
                population: Some(3),
                ..LshadeConfig::default()
            },
            "lshade.population",
        ),
        (
            LshadeConfig {
                population_min: 2,
                ..LshadeConfig::default()
            },
            "lshade.population_min",
        ),
        (
            LshadeConfig {
                memory: 0,
                ..LshadeConfig::default()
            },
            "lshade.memory",
        ),
        (
            LshadeConfig {
                p_best: 1.5,
                ..LshadeConfig::default()
            },
            "lshade.p_best",
        ),
        (
            LshadeConfig {
                archive_rate: f64::NAN,
                ..LshadeConfig::default()
            },
            "lshade.archive_rate",
        ),
    ] {
        let e = Executor::new(&p, Lshade::new(cfg))
            .run()
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{key}: {e}");
    }
}

/// A solver that stops itself (`Solver::converged`): a random search that declares itself done
/// after `after` iterations — a stand-in for a collapsed step size or population.
struct StopsAfter {
    after: usize,
    steps: usize,
    costs: Vec<f64>,
}

impl Solver for StopsAfter {
    fn name(&self) -> &str {
        "stops-after"
    }
    fn validate(&self, _dim: usize) -> Result<(), MetaheurError> {
        Ok(())
    }
    fn init(&mut self, ctx: &mut Context<'_>) {
        let mut pts = population::initial_points(ctx, 4);
        self.costs = vec![0.0; pts.len()];
        ctx.evaluate(&mut pts, &mut self.costs);
    }
    fn step(&mut self, ctx: &mut Context<'_>) {
        let mut pts = population::initial_points(ctx, 4);
        ctx.evaluate(&mut pts, &mut self.costs);
        self.steps += 1;
    }
    fn population_costs(&self) -> &[f64] {
        &self.costs
    }
    fn converged(&self) -> bool {
        self.steps >= self.after
    }
}

#[test]
fn a_solver_stops_itself_after_the_termination_is_asked() {
    let sphere = TestProblem::new(TestFn::Sphere, 3).unwrap();
    let run = |after: usize, t: Termination| {
        let s = StopsAfter {
            after,
            steps: 0,
            costs: Vec::new(),
        };
        Executor::new(&sphere, s)
            .termination(t)
            .seed(1)
            .run()
            .unwrap()
    };
    let r = run(3, Termination::iterations(50));
    assert_eq!(r.stop, StopReason::Converged);
    assert_eq!((r.iterations, r.history.len(), r.evals), (3, 4, 16));
    // The termination is asked first: at its limit the run stops for it.
    let r = run(3, Termination::iterations(3));
    assert_eq!(r.stop, StopReason::Iterations);
    // Converged before any iteration: the initial population alone.
    let r = run(0, Termination::iterations(50));
    assert_eq!(
        (r.stop, r.iterations, r.evals),
        (StopReason::Converged, 0, 4)
    );
    // The built-in solvers never stop themselves.
    for (name, s) in solvers() {
        assert!(!s.converged(), "{name}");
    }
}

/// A space of one's own on the shared executor: integers, costed by a closure, searched by a
/// solver that tries the neighbours of the best so far. The executor's budget, history and
/// warm-start check hold for it as for the built-in spaces.
mod own_space {
    use armsp_metaheur::{
        Context, Executor, MetaheurError, Solver, Space, StopReason, Termination,
    };

    struct Integers;

    impl Space for Integers {
        type Point = i64;
        type Problem<'p> = dyn Fn(i64) -> f64 + Sync + 'p;
        fn dim(_: &Self::Problem<'_>) -> usize {
            1
        }
        fn check_start(_: &Self::Problem<'_>, x: &i64) -> Result<(), String> {
            if x.abs() > 1000 {
                return Err(format!("{x} is outside ±1000"));
            }
            Ok(())
        }
        fn evaluate(f: &Self::Problem<'_>, xs: &mut [i64], _: Option<&[f64]>, out: &mut [f64]) {
            for (x, o) in xs.iter().zip(out.iter_mut()) {
                *o = f(*x);
            }
        }
    }

    /// Each iteration evaluates the two neighbours of the best point so far.
    #[derive(Default)]
    struct Neighbours {
        costs: Vec<f64>,
    }

    impl Solver<Integers> for Neighbours {
        fn name(&self) -> &str {
            "neighbours"
        }
        fn validate(&self, _: usize) -> Result<(), MetaheurError> {
            Ok(())
        }
        fn init(&mut self, ctx: &mut Context<'_, Integers>) {
            let mut xs: Vec<i64> = ctx.warm_start().to_vec();
            if xs.is_empty() {
                xs.push(0);
            }
            self.costs = vec![0.0; xs.len()];
            ctx.evaluate(&mut xs, &mut self.costs);
        }
        fn step(&mut self, ctx: &mut Context<'_, Integers>) {
            let b = *ctx.best_point().expect("evaluated at init").0;
            let mut xs = vec![b - 1, b + 1];
            self.costs = vec![0.0; 2];
            ctx.evaluate(&mut xs, &mut self.costs);
        }
        fn population_costs(&self) -> &[f64] {
            &self.costs
        }
    }

    #[test]
    fn a_space_of_ones_own_runs_on_the_executor() {
        let f = |x: i64| ((x - 37) as f64).powi(2);
        let r = Executor::<_, Integers>::over(&f, Neighbours::default())
            .termination(Termination::evaluations(61))
            .warm_start(vec![10])
            .run()
            .unwrap();
        assert_eq!(r.best_x, 37);
        assert_eq!(r.evals, 61);
        assert_eq!(r.stop, StopReason::Evaluations);
        assert_eq!(r.history.len(), 31);
        let e = Executor::<_, Integers>::over(&f, Neighbours::default())
            .warm_start(vec![5000])
            .run()
            .unwrap_err();
        assert!(e.to_string().contains("5000 is outside"), "{e}");
    }
}
