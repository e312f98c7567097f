//! The two evaluation fidelities (SPEC §4): the search fidelity agrees with the reference on
//! the scenario legs, a plan never adopts a path that fails the reference check, and the new
//! evaluation keeps results independent of the thread count.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_environment::current::CurrentGrid;
use armsp_metaheur::Problem;
use armsp_orpp::scenario::ScenarioWorld;
use armsp_orpp::{ExecutedLeg, LegProblem, OrppAlgorithm, SearchBudget, Violations};

mod common;
use common::scenario;

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
}

/// A leg that records (one in `every`) the candidates an optimiser evaluates on it.
struct Recording<'l, 'a> {
    leg: &'l LegProblem<'a, CurrentGrid>,
    every: usize,
    seen: std::sync::Mutex<(usize, Vec<Vec<f64>>)>,
}

impl armsp_metaheur::Problem for Recording<'_, '_> {
    fn bounds(&self) -> &armsp_metaheur::Bounds {
        self.leg.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.cost_mut_below(&mut x.to_vec(), f64::INFINITY)
    }
    fn cost_mut_below(&self, x: &mut [f64], bound: f64) -> f64 {
        let mut s = self.seen.lock().unwrap();
        s.0 += 1;
        if s.0 % self.every == 0 {
            s.1.push(x.to_vec());
        }
        drop(s);
        self.leg.search_cost(x, bound)
    }
}

/// Relative errors `|search / reference − 1|` and feasibility disagreements of the candidates
/// that `alg` visits in a short first-plan search on scenario `n`'s leg (SPEC §4 (b) is about
/// these, not about arbitrary points of the box).
fn agreement(n: usize, seed: u64, alg: OrppAlgorithm) -> (Vec<f64>, usize) {
    let file = scenario(n);
    let world = ScenarioWorld::build(&file, seed).unwrap();
    let t0 = file.scenario.t0_s;
    let grid = world.sensed_grid(t0);
    let est = world.world().sense_obstacles(&world.start, t0);
    let leg = LegProblem::new(
        world.view(&grid, &est, t0),
        &file.orpp,
        world.start,
        world.target,
    )
    .unwrap();
    assert!(
        leg.search_stride() > 1,
        "the default search is coarser than the reference"
    );
    let rec = Recording {
        leg: &leg,
        every: 3,
        seen: std::sync::Mutex::new((0, Vec::new())),
    };
    armsp_metaheur::Executor::new(&rec, armsp_orpp::planner::solver(alg, &file.orpp))
        .termination(armsp_metaheur::Termination::iterations(15))
        .seed(seed)
        .parallel(false)
        .warm_start(vec![leg.straight_line()])
        .run()
        .unwrap();
    let seen = rec.seen.into_inner().unwrap().1;
    let mut errors = Vec::new();
    let mut disagree = 0;
    for x in &seen {
        let r = leg.evaluate(x);
        let c = leg.evaluate_search(x);
        assert_eq!(c.cost, leg.search_cost(x, f64::INFINITY));
        assert_eq!(
            c.cost,
            leg.cost(x),
            "the optimisers see the search fidelity"
        );
        errors.push((c.cost / r.cost - 1.0).abs());
        disagree += usize::from(c.feasible != r.feasible);
    }
    (errors, disagree)
}

#[test]
fn search_cost_agrees_with_the_reference_on_the_candidates_visited() {
    // docs/fidelity.md measures it over whole first plans of every algorithm: p99 of the
    // relative error 1.4e-4 – 4.7e-4 per scenario and no feasibility disagreement. Here, the
    // first 15 iterations of one algorithm per scenario (the wildest candidates of a search):
    // p99 within SPEC §4 (b)'s 0.2 %, and at most 1 % judged feasible by one fidelity only.
    for (n, alg) in [
        (1, OrppAlgorithm::Pso),
        (2, OrppAlgorithm::De),
        (3, OrppAlgorithm::Fa),
        (4, OrppAlgorithm::Bbo),
    ] {
        let (mut err, disagree) = agreement(n, 2, alg);
        let k = err.len();
        assert!(k > 300, "scenario {n}: {k} candidates");
        let p99 = quantile(&mut err, 0.99);
        assert!(
            p99 <= 2e-3,
            "scenario {n} {}: p99 {p99:.2e} (SPEC §4 (b): 0.2 %)",
            alg.name()
        );
        assert!(
            disagree * 100 <= k,
            "scenario {n}: {disagree} of {k} judged feasible by one fidelity only"
        );
    }
}

/// Whether a recorded plan is an escape: infeasible for obstacles alone (Algorithm 4.1's
/// exception when the vehicle is already inside a predicted boundary).
fn escape(v: &Violations) -> bool {
    Violations {
        obstacle: 0.0,
        ..*v
    }
    .none()
}

fn fly(n: usize, seed: u64, alg: OrppAlgorithm, parallel: bool) -> ExecutedLeg {
    let mut file = scenario(n);
    file.orpp.parallel = parallel;
    common::fly(&file, seed, alg)
}

#[test]
fn every_adopted_path_passes_the_reference_check() {
    let mut adopted = 0;
    let mut verified = 0;
    for (n, seed, alg) in [
        (2, 3, OrppAlgorithm::De),
        (3, 5, OrppAlgorithm::Pso),
        (4, 1, OrppAlgorithm::Bbo),
        (4, 2, OrppAlgorithm::Fa),
    ] {
        let leg = fly(n, seed, alg, false);
        for p in leg.plans.iter().filter(|p| p.adopted) {
            adopted += 1;
            // Every adopted path was evaluated at the reference fidelity and passed there (an
            // escape breaks nothing but obstacle boundaries the vehicle is already inside).
            assert!(
                p.eval.feasible || escape(&p.eval.violations),
                "scenario {n} seed {seed} {}: adopted at {} s: {}",
                alg.name(),
                p.t_s,
                p.eval.violations.reason()
            );
            if let Some(f) = p.fidelity {
                verified += 1;
                assert_eq!(
                    f.reference_cost, p.eval.cost,
                    "the record is the reference's"
                );
                assert!(f.verified >= 1 && f.rank < f.verified);
                assert!(
                    !p.eval.feasible || f.verified_feasible >= 1,
                    "a feasible adoption was verified feasible"
                );
            }
        }
    }
    assert!(
        adopted >= 8 && verified >= 8,
        "{adopted} adopted, {verified} verified"
    );
}

#[test]
fn a_plan_takes_a_verified_candidate_that_passes_when_one_does() {
    // A first plan on each scenario's leg: its adopted path is the best of the verified
    // candidates at the reference fidelity, and it is feasible whenever any of them is.
    for n in 1..=4 {
        let file = scenario(n);
        let world = ScenarioWorld::build(&file, 4).unwrap();
        let grid = world.sensed_grid(0.0);
        let est = world.world().sense_obstacles(&world.start, 0.0);
        let leg = LegProblem::new(
            world.view(&grid, &est, 0.0),
            &file.orpp,
            world.start,
            world.target,
        )
        .unwrap();
        let plan =
            armsp_orpp::plan_builtin(&leg, OrppAlgorithm::De, &SearchBudget::fixed(15), 4, vec![])
                .unwrap();
        let f = plan.fidelity;
        assert_eq!(
            plan.eval,
            leg.evaluate(&plan.x),
            "scenario {n}: reported at the reference"
        );
        assert_eq!(f.verified, file.orpp.verify_candidates, "scenario {n}");
        if f.verified_feasible > 0 {
            assert!(plan.eval.feasible, "scenario {n}");
        }
        assert!(
            (f.search_cost / f.reference_cost - 1.0).abs() < 1e-2,
            "scenario {n}: {} against {}",
            f.search_cost,
            f.reference_cost
        );
    }
}

#[test]
fn an_executed_leg_is_the_same_on_one_thread_and_two() {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| fly(3, 2, OrppAlgorithm::De, true))
    };
    let (a, b) = (on(1), on(2));
    let strip = |l: &ExecutedLeg| {
        let mut l = l.clone();
        l.cpu_s = 0.0;
        for p in &mut l.plans {
            p.cpu_s = 0.0;
        }
        l
    };
    assert_eq!(strip(&a), strip(&b));
    assert!(a.replan_attempts > 0, "the leg re-planned");
}
