//! First plans (`orpp.local_first`, docs/MODEL.md "First plans"): a leg whose straight line
//! passes the reference check is planned by a local search around it; any other by the
//! population-wide search. And the warm re-plan's own stagnation window (`orpp.replan_window`).
#![allow(clippy::unwrap_used)]

use armsp_environment::Vec3;
use armsp_environment::current::UniformCurrent;
use armsp_environment::map::TerrainMap;
use armsp_orpp::planner::{factory, first_plan};
use armsp_orpp::{FirstSearch, LegPlan, LegProblem, LegView, OrppAlgorithm, OrppConfig};

/// A 3 km square of water, with a wall of land across its middle (open above y = 1300 m) when
/// `wall` is set.
fn map(wall: bool) -> TerrainMap {
    let n = 300;
    let mut v = vec![1.0f32; n * n];
    if wall {
        for row in 0..130 {
            for col in 140..160 {
                v[row * n + col] = 0.0;
            }
        }
    }
    TerrainMap::from_values(n, n, 10.0, v).unwrap()
}

/// `f` on the leg (500, 1000) → (2500, 1200) of [`map`] in a uniform cross current.
fn on_leg<R>(
    wall: bool,
    cfg: &OrppConfig,
    f: impl FnOnce(&LegProblem<'_, UniformCurrent>) -> R,
) -> R {
    let map = map(wall);
    let mask = map.coast_mask(cfg.clearance_m);
    let current = UniformCurrent(Vec3::new(0.2, 0.4, 0.0));
    let view = LegView {
        map: &map,
        mask: &mask,
        current: &current,
        obstacles: &[],
        t0: 0.0,
        incoming: None,
    };
    let (a, b) = (
        Vec3::new(500.0, 1000.0, 10.0),
        Vec3::new(2500.0, 1200.0, 20.0),
    );
    f(&LegProblem::new(view, cfg, a, b).unwrap())
}

/// The first plan of the leg, and the straight line's cost and feasibility at the reference.
fn plan(wall: bool, local_first: bool, alg: OrppAlgorithm, seed: u64) -> (LegPlan, f64, bool) {
    let cfg = OrppConfig {
        local_first,
        ..OrppConfig::default()
    };
    on_leg(wall, &cfg, |leg| {
        let line = leg.evaluate(&leg.straight_line());
        let make = factory(alg, &cfg);
        let p = first_plan(leg, &make, seed, Vec::new()).unwrap();
        (p, line.cost, line.feasible)
    })
}

#[test]
fn a_feasible_straight_line_is_improved_on_by_a_local_search() {
    for alg in OrppAlgorithm::ALL {
        for seed in [1, 2] {
            let (local, line_cost, line_ok) = plan(false, true, alg, seed);
            let (global, _, _) = plan(false, false, alg, seed);
            assert!(line_ok);
            assert!(
                local.eval.feasible && global.eval.feasible,
                "{alg:?} seed {seed}"
            );
            // In a uniform current the straight line is the fastest track; the local search
            // keeps it or improves on it at the reference fidelity.
            assert!(
                local.eval.cost <= line_cost * (1.0 + 1e-9),
                "{alg:?} seed {seed}: {} against the line's {line_cost}",
                local.eval.cost
            );
            assert!(
                local.eval.cost <= global.eval.cost * (1.0 + 1e-3),
                "{alg:?} seed {seed}: local {} against global {}",
                local.eval.cost,
                global.eval.cost
            );
            // The local search: the re-plan population (20) for at most 100 iterations; the
            // population-wide one at least its 30-iteration stagnation window of 40.
            assert!(local.evals <= 20 + 100 * 20, "{alg:?}: {}", local.evals);
            assert!(global.evals >= 40 + 30 * 40, "{alg:?}: {}", global.evals);
            assert!(local.evals < global.evals, "{alg:?} seed {seed}");
            assert!(!local.from_reference);
            assert_eq!(local.search, FirstSearch::Local);
            assert_eq!(global.search, FirstSearch::Population);
        }
    }
}

#[test]
fn a_straight_line_across_land_gets_the_population_wide_search() {
    for alg in [OrppAlgorithm::De, OrppAlgorithm::Pso] {
        let (with, _, line_ok) = plan(true, true, alg, 3);
        let (without, _, _) = plan(true, false, alg, 3);
        assert!(!line_ok, "the wall cuts the straight line");
        assert!(with.eval.feasible, "{alg:?}");
        assert_eq!(with.x, without.x, "{alg:?}");
        assert_eq!(with.evals, without.evals, "{alg:?}");
        assert_eq!(with.search, FirstSearch::Population);
    }
}

#[test]
fn the_thesis_preset_never_plans_locally() {
    let cfg = OrppConfig::default();
    assert!(cfg.plans_locally_first());
    assert!(!cfg.clone().thesis().plans_locally_first());
    let bad = OrppConfig {
        local_spread: 0.0,
        ..OrppConfig::default()
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("orpp.local_spread"), "{e}");
}

#[test]
fn warm_re_plans_stop_after_their_own_window() {
    let cfg = OrppConfig::default();
    let b = cfg.replan_budget();
    assert_eq!(b.iterations, cfg.replan_iterations);
    assert_eq!(b.stagnation, Some((cfg.replan_window, cfg.stagnation_tol)));
    assert_eq!(cfg.clone().thesis().replan_budget().stagnation, None);
    // From the straight line in a uniform current (already the fastest track) a warm re-plan
    // finds nothing and stops after its window: the population and 15 iterations of it.
    on_leg(false, &cfg, |leg| {
        for alg in OrppAlgorithm::ALL {
            let p = armsp_orpp::plan_leg(
                leg,
                armsp_orpp::planner::solver_with_population(alg, &cfg, cfg.replan_population()),
                &cfg.replan_budget(),
                7,
                vec![leg.straight_line()],
            )
            .unwrap();
            assert!(p.eval.feasible, "{alg:?}");
            assert_eq!(p.stop, armsp_metaheur::StopReason::Stagnation, "{alg:?}");
            assert_eq!(p.evals, 20 + 15 * 20, "{alg:?}");
        }
    });
    let bad = OrppConfig {
        replan_window: 0,
        ..OrppConfig::default()
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("orpp.replan_window"), "{e}");
}
