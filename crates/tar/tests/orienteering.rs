//! Orienteering benchmarks with proven optima: the exact reference reproduces every optimum;
//! with max-weight, each metaheuristic reaches ≥ 95 % and the best ≥ 99 %.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use environment::network::Network;
use tar::{Algorithm, ObjectiveKind, Planner, TarConfig, route};

const INSTANCES: [(&str, f64); 8] = [
    ("tsiligirides_problem_1_budget_20", 65.0),
    ("tsiligirides_problem_1_budget_46", 175.0),
    ("tsiligirides_problem_2_budget_30", 265.0),
    ("tsiligirides_problem_3_budget_050", 520.0),
    ("chao_set_64_1_50", 900.0),
    ("chao_set_66_1_060", 915.0),
    ("eil51-gen2-50", 1674.0),
    ("eil51-gen3-50", 1399.0),
];

fn load(name: &str) -> Network {
    Network::read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/orienteering")
            .join(format!("{name}.json")),
    )
    .unwrap()
}

fn max_weight() -> TarConfig {
    let mut c = TarConfig::default();
    c.objective.kind = ObjectiveKind::MaxWeight;
    c
}

#[test]
fn exact_reference_reproduces_every_optimum() {
    for (name, optimum) in INSTANCES {
        let net = load(name);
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

#[test]
fn metaheuristics_reach_95_percent_each_and_99_percent_best() {
    for (name, optimum) in INSTANCES {
        let net = load(name);
        let planner = Planner::new(&net, max_weight()).unwrap();
        let mut best: f64 = 0.0;
        for alg in Algorithm::METAHEURISTICS {
            let r = planner.plan(alg, 1).unwrap();
            route::check(&net, &r.route, true).unwrap();
            let ratio = r.metrics.weight / optimum;
            assert!(ratio >= 0.95, "{name} {}: {ratio:.3}", alg.name());
            assert!(
                r.metrics.weight <= optimum + 1e-6,
                "{name} {}: above the proven optimum",
                alg.name()
            );
            best = best.max(ratio);
        }
        assert!(best >= 0.99, "{name}: best {best:.3}");
    }
}
