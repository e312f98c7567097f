//! Orienteering benchmarks with proven optima: the exact reference reproduces every optimum;
//! with max-weight, each metaheuristic reaches ≥ 98.5 % and the best reaches the optimum.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use armsp_environment::network::Network;
use armsp_tar::{Algorithm, ObjectiveKind, Planner, TarConfig, route};

/// Every instance of the data directory with the proven optimum its file states.
fn instances() -> Vec<(String, Network, f64)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/orienteering");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let out: Vec<_> = paths
        .iter()
        .map(|p| {
            let net = Network::read(p).unwrap();
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            let optimum = net
                .proven_optimum
                .unwrap_or_else(|| panic!("{name}: no proven_optimum in the file"));
            (name, net, optimum)
        })
        .collect();
    assert_eq!(out.len(), 8, "the eight instances of the README");
    out
}

fn max_weight() -> TarConfig {
    let mut c = TarConfig::default();
    c.objective.kind = ObjectiveKind::MaxWeight;
    c
}

#[cfg(feature = "exact")]
#[test]
fn exact_reference_reproduces_every_optimum() {
    for (name, net, optimum) in instances() {
        let r = Planner::new(&net, max_weight())
            .unwrap()
            .plan(Algorithm::Exact, 0)
            .unwrap();
        assert!(
            (r.metrics.weight - optimum).abs() < 1e-6,
            "{name}: {} vs {optimum}",
            r.metrics.weight
        );
        route::check(&net, &r.route, true).unwrap();
    }
}

/// Seeds 1–3 per algorithm and instance: the median run of each algorithm ≥ 98.5 % of the
/// optimum, every run ≥ 97 %, never above the optimum, and the best run of the four at the
/// optimum on all eight. Measured (docs/tar_study.md): every median is ≥ 99.5 % but BBO's on
/// chao_set_66_1_060 and eil51-gen2-50 (98.9 % each), and the lowest run is BBO's seed 1 on
/// chao_set_66_1_060 (97.8 %). Runs are deterministic by seed, so the bars sit just below
/// what is measured and catch the loss of an optimum or a one-point regression of a median.
#[test]
fn metaheuristics_reach_98_5_percent_in_median_and_the_optimum_at_best() {
    for (name, net, optimum) in instances() {
        let planner = Planner::new(&net, max_weight()).unwrap();
        let mut best: f64 = 0.0;
        for alg in Algorithm::METAHEURISTICS {
            let mut ratios: Vec<f64> = (1..=3)
                .map(|seed| {
                    let r = planner.plan(alg, seed).unwrap();
                    route::check(&net, &r.route, true).unwrap();
                    assert!(
                        r.metrics.weight <= optimum + 1e-6,
                        "{name} {} seed {seed}: above the proven optimum",
                        alg.name()
                    );
                    best = best.max(r.metrics.weight);
                    r.metrics.weight / optimum
                })
                .collect();
            ratios.sort_by(f64::total_cmp);
            assert!(
                ratios[0] >= 0.97,
                "{name} {}: a run at {:.4}",
                alg.name(),
                ratios[0]
            );
            assert!(
                ratios[1] >= 0.985,
                "{name} {}: median {:.4}",
                alg.name(),
                ratios[1]
            );
        }
        assert!(
            (best - optimum).abs() < 1e-6,
            "{name}: best {best} of {optimum}"
        );
    }
}

/// The stagnation stop (SPEC §4, termination): by default a run of GA, BBO or PSO ends the
/// first time `stagnation_window` iterations in a row found no better route, and the ant
/// colony runs every iteration unless `aco_stagnation_window` is set; the thesis as written
/// (both 0) runs every iteration.
#[test]
fn a_run_stops_on_stagnation_and_the_thesis_preset_runs_every_iteration() {
    let (name, net, _) = instances()
        .into_iter()
        .find(|(n, _, _)| n == "eil51-gen3-50")
        .unwrap();
    let window = armsp_tar::STAGNATION_WINDOW;
    let with_aco_stop = TarConfig {
        aco_stagnation_window: window,
        ..max_weight()
    };
    let aco = Planner::new(&net, max_weight())
        .unwrap()
        .plan(Algorithm::Aco, 1)
        .unwrap();
    assert_eq!(
        aco.history.len(),
        101,
        "the ant colony runs every iteration by default"
    );
    for alg in Algorithm::METAHEURISTICS {
        let r = Planner::new(&net, with_aco_stop.clone())
            .unwrap()
            .plan(alg, 1)
            .unwrap();
        let b: Vec<f64> = r.history.iter().map(|h| h.best).collect();
        let n = b.len();
        assert!(n < 101, "{name} {}: {} iterations", alg.name(), n - 1);
        assert!(
            n > window + 1,
            "{name} {}: stopped before a window",
            alg.name()
        );
        assert_eq!(
            b[n - 1],
            b[n - 1 - window],
            "{name} {}: improved in its last window",
            alg.name()
        );
        assert!(
            b[n - 2 - window] > b[n - 1],
            "{name} {}: should have stopped one iteration earlier",
            alg.name()
        );
        let full = TarConfig {
            stagnation_window: 0,
            ..max_weight()
        };
        let f = Planner::new(&net, full).unwrap().plan(alg, 1).unwrap();
        assert_eq!(f.history.len(), 101, "{name} {}", alg.name());
        assert_eq!(
            f.history[..n].iter().map(|h| h.best).collect::<Vec<_>>(),
            b,
            "{name} {}: the stop changes nothing before it",
            alg.name()
        );
    }
}

/// The route polish (`tar.polish_rounds`) starts from the run's best route with draws of its
/// own: the same run with the polish off ends no better, every polished route keeps the
/// budget, a polished run is repeatable, and on a 100-node OPLib instance the polish finds a
/// better route than some run of the four ended with.
#[test]
fn the_polish_never_loses_and_finds_better_routes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/oplib/kroA100-gen2-50.oplib");
    let net = Network::read(&path).unwrap();
    let off = TarConfig {
        polish_rounds: 0,
        ..max_weight()
    };
    let (on, off) = (
        Planner::new(&net, max_weight()).unwrap(),
        Planner::new(&net, off).unwrap(),
    );
    let mut better = 0;
    for alg in Algorithm::METAHEURISTICS {
        for seed in 1..=2 {
            let (p, q) = (on.plan(alg, seed).unwrap(), off.plan(alg, seed).unwrap());
            assert!(
                p.metrics.weight >= q.metrics.weight,
                "{alg:?} seed {seed}: {} < {}",
                p.metrics.weight,
                q.metrics.weight
            );
            route::check(&net, &p.route, true).unwrap();
            better += usize::from(p.metrics.weight > q.metrics.weight);
            if seed == 1 {
                assert_eq!(on.plan(alg, seed).unwrap().route, p.route);
            }
        }
    }
    assert!(better >= 1, "the polish improved none of the 8 runs");
}

/// The colony runs on the `metaheur` executor like every other solver: `plan_constructive`
/// with the built-in `Aco` and the general stagnation window is `plan_aco` with the colony's
/// window set to it — the same route, history and evaluations — and a run with the window
/// stops on it.
#[test]
fn the_colony_is_a_constructive_solver_on_the_shared_executor() {
    let (_, net, _) = instances()
        .into_iter()
        .find(|(n, _, _)| n == "eil51-gen2-50")
        .unwrap();
    let window = 7;
    let c = TarConfig {
        stagnation_window: window,
        aco_stagnation_window: window,
        ..max_weight()
    };
    let planner = Planner::new(&net, c.clone()).unwrap();
    let builtin = planner.plan(Algorithm::Aco, 3).unwrap();
    let plugged = planner
        .plan_constructive("aco", armsp_metaheur::Aco::new(c.aco.clone()), 3)
        .unwrap();
    assert_eq!(builtin.route, plugged.route);
    assert_eq!(builtin.history, plugged.history);
    assert_eq!(builtin.evals, plugged.evals);
    let b: Vec<f64> = builtin.history.iter().map(|h| h.best).collect();
    assert!(
        b.len() < 101,
        "stopped on its window: {} iterations",
        b.len() - 1
    );
    assert_eq!(b[b.len() - 1], b[b.len() - 1 - window]);
    route::check(&net, &builtin.route, false).unwrap();
}
