//! Standard orienteering formats read as they are (SPEC §6): the files as published
//! (`tests/data/orienteering/original`, `tests/data/oplib`) read into the same networks as the
//! project's JSON conversions, and OPLib instances plan to routes whose cost is the
//! instance's own integer metric.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use armsp_environment::network::{Format, Network};
use armsp_tar::{Algorithm, ObjectiveKind, Planner, TarConfig, route};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

/// Asserts that two networks are the same instance: start, destination, budget, speed, every
/// node's position and value, and every pair's distance.
fn assert_same_instance(name: &str, a: &Network, b: &Network) {
    assert_eq!(a.node_count(), b.node_count(), "{name}: node count");
    assert_eq!((a.start, a.destination), (b.start, b.destination), "{name}");
    assert_eq!(a.budget_s, b.budget_s, "{name}: budget");
    assert_eq!(a.speed_mps, b.speed_mps, "{name}: speed");
    assert_eq!(a.untasked_edge_weight, b.untasked_edge_weight, "{name}");
    for i in 0..a.node_count() {
        let (p, q) = (a.node(i), b.node(i));
        assert_eq!(p.id, q.id, "{name}: node {i} id");
        assert!((p.position - q.position).norm() < 1e-9, "{name}: node {i}");
        let value = |w: &armsp_environment::network::Waypoint| w.task.as_ref().map(|t| t.weight);
        assert_eq!(value(p), value(q), "{name}: node {i} value");
    }
    for i in 0..a.node_count() {
        for j in i + 1..a.node_count() {
            let (ea, eb) = (a.edge_between(i, j), b.edge_between(i, j));
            let (ea, eb) = (ea.expect("complete"), eb.expect("complete"));
            assert!(
                (a.edge(ea).distance_m - b.edge(eb).distance_m).abs() < 1e-9,
                "{name}: edge {i}-{j}: {} vs {}",
                a.edge(ea).distance_m,
                b.edge(eb).distance_m
            );
        }
    }
}

#[test]
fn published_files_read_as_their_json_conversions() {
    let originals = [
        ("tsiligirides_problem_1_budget_20.txt", Format::Tsiligirides),
        ("tsiligirides_problem_1_budget_46.txt", Format::Tsiligirides),
        ("tsiligirides_problem_2_budget_30.txt", Format::Tsiligirides),
        (
            "tsiligirides_problem_3_budget_050.txt",
            Format::Tsiligirides,
        ),
        ("chao_set_64_1_50.txt", Format::Tsiligirides),
        ("chao_set_66_1_060.txt", Format::Tsiligirides),
        ("eil51-gen2-50.oplib", Format::Oplib),
        ("eil51-gen3-50.oplib", Format::Oplib),
    ];
    for (file, format) in originals {
        let (net, found) =
            Network::read_with_format(&data(&format!("orienteering/original/{file}"))).unwrap();
        assert_eq!(found, format, "{file}");
        let stem = file.rsplit_once('.').unwrap().0;
        let json = Network::read(&data(&format!("orienteering/{stem}.json"))).unwrap();
        assert_same_instance(file, &net, &json);
    }
}

#[test]
fn oplib_instances_match_their_published_sizes_and_limits() {
    let published: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("oplib/ea4op_published.json")).unwrap())
            .unwrap();
    let table = published.as_object().unwrap();
    assert_eq!(table.len(), 9);
    for (name, entry) in table {
        let (net, format) =
            Network::read_with_format(&data(&format!("oplib/{name}.oplib"))).unwrap();
        assert_eq!(format, Format::Oplib);
        assert_eq!(
            net.node_count() as u64,
            entry["n"].as_u64().unwrap(),
            "{name}"
        );
        assert_eq!(
            net.budget_s,
            entry["cost_limit"].as_f64().unwrap(),
            "{name}"
        );
        assert_eq!((net.start, net.destination), (0, 0), "{name}: closed tour");
        // EUC_2D: every distance is TSPLIB's nint of the Euclidean one.
        for i in 0..net.node_count() {
            for j in i + 1..net.node_count() {
                let d = net.edge(net.edge_between(i, j).unwrap()).distance_m;
                let e = (net.node(i).position - net.node(j).position).norm();
                assert_eq!(d, (e + 0.5).floor(), "{name}: {i}-{j}");
            }
        }
    }
}

/// A route on an OPLib instance keeps to the instance's integer cost limit in the instance's
/// own metric (the sum of its nint distances), and scores what its visited nodes score.
#[test]
fn oplib_routes_keep_the_integer_cost_limit() {
    let net = Network::read(&data("oplib/eil51-gen1-50.oplib")).unwrap();
    let mut cfg = TarConfig::default();
    cfg.objective.kind = ObjectiveKind::MaxWeight;
    let r = Planner::new(&net, cfg)
        .unwrap()
        .plan(Algorithm::Ga, 1)
        .unwrap();
    route::check(&net, &r.route, true).unwrap();
    let cost: f64 = r
        .route
        .windows(2)
        .map(|w| net.edge(net.edge_between(w[0], w[1]).unwrap()).distance_m)
        .sum();
    assert_eq!(cost.fract(), 0.0);
    assert!(cost <= 213.0, "cost {cost} over the limit 213");
    // Generation 1: every node scores 1, so the score is the number of distinct nodes visited.
    let mut visited = r.route.clone();
    visited.sort_unstable();
    visited.dedup();
    assert_eq!(r.metrics.weight, visited.len() as f64);
    assert!(r.metrics.weight >= 20.0, "score {}", r.metrics.weight);
}

/// An EXPLICIT instance (gr48, a `LOWER_DIAG_ROW` matrix, no coordinates) reads as its matrix
/// says: the route EA4OP published for it (OPLib's `solutions/ea4op`, read by its own reader)
/// costs exactly the `ROUTE_COST` and scores the `ROUTE_SCORE` the solution file states, in the
/// network's distances and values.
#[test]
fn an_explicit_matrix_instance_costs_its_published_route_as_published() {
    let (net, format) =
        Network::read_with_format(&data("oplib/explicit/gr48-gen2-50.oplib")).unwrap();
    assert_eq!(format, Format::Oplib);
    assert_eq!(net.node_count(), 48);
    let sol = std::fs::read_to_string(data("oplib/explicit/gr48-gen2-50.sol")).unwrap();
    let field = |key: &str| -> f64 {
        sol.lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.trim_start_matches([' ', ':']).trim().parse().ok())
            .unwrap_or_else(|| panic!("{key} in the solution file"))
    };
    let ids: Vec<i64> = sol
        .split_once("NODE_SEQUENCE_SECTION")
        .unwrap()
        .1
        .split_whitespace()
        .map_while(|t| t.parse::<i64>().ok().filter(|&v| v != -1))
        .collect();
    assert_eq!(ids.len() as f64, field("ROUTE_NODES"));
    let mut route: Vec<usize> = ids.iter().map(|&i| net.index_of(i).unwrap()).collect();
    route.push(route[0]);
    let cost: f64 = route
        .windows(2)
        .map(|w| net.edge(net.edge_between(w[0], w[1]).unwrap()).distance_m)
        .sum();
    assert_eq!(cost, field("ROUTE_COST"));
    let m = route::check(&net, &route, true).unwrap();
    assert_eq!(m.weight, field("ROUTE_SCORE"));
    assert!(cost <= net.budget_s);
}
