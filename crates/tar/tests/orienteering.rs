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

/// Measured with seed 1 (docs/tar_study.md): every algorithm ≥ 98.9 % of the optimum on every
/// instance (the lowest: BBO on eil51-gen2-50, 1656 of 1674), and the best of the four at the
/// optimum on all eight. Runs are deterministic by seed, so the bar sits just below what is
/// measured: 98.5 % leaves room for a small change in an algorithm's internals and catches a
/// one-point regression on the 1674 instance (and any loss of an optimum).
#[test]
fn metaheuristics_reach_98_5_percent_each_and_the_optimum_at_best() {
    for (name, net, optimum) in instances() {
        let planner = Planner::new(&net, max_weight()).unwrap();
        let mut best: f64 = 0.0;
        for alg in Algorithm::METAHEURISTICS {
            let r = planner.plan(alg, 1).unwrap();
            route::check(&net, &r.route, true).unwrap();
            let ratio = r.metrics.weight / optimum;
            assert!(ratio >= 0.985, "{name} {}: {ratio:.4}", alg.name());
            assert!(
                r.metrics.weight <= optimum + 1e-6,
                "{name} {}: above the proven optimum",
                alg.name()
            );
            best = best.max(r.metrics.weight);
        }
        assert!(
            (best - optimum).abs() < 1e-6,
            "{name}: best {best} of {optimum}"
        );
    }
}
