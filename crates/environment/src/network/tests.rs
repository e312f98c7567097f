use proptest::prelude::*;

use super::*;
use crate::map::synthetic::{self, SyntheticConfig};

fn tiny_file() -> NetworkFile {
    serde_json::from_str(
        r#"{"speed_mps": 2.0, "budget_s": 1000.0, "start": 10, "destination": 30,
            "nodes": [{"id": 10, "x": 0, "y": 0, "z": 0},
                      {"id": 20, "x": 300, "y": 400, "z": 0, "task": {"value": 5.0, "duration_s": 10}},
                      {"id": 30, "x": 600, "y": 0, "z": 0}],
            "edges": [{"from": 10, "to": 20},
                      {"from": 20, "to": 30, "task": {"priority": 6.0, "risk": 30.0, "duration_s": 20}},
                      {"from": 10, "to": 30, "distance_m": 700}]}"#,
    )
    .unwrap()
}

#[test]
fn edge_quantities_follow_3_3() {
    let net = Network::from_file(&tiny_file()).unwrap();
    assert_eq!(net.node_count(), 3);
    let e = net.edge(net.edge_between(0, 1).unwrap());
    assert!((e.distance_m - 500.0).abs() < 1e-12);
    assert!((e.time_s - 250.0).abs() < 1e-12);
    assert_eq!(e.weight, 1.0);
    let t = net.edge(net.edge_between(1, 2).unwrap());
    assert!((t.time_s - (250.0 + 20.0)).abs() < 1e-12);
    assert!((t.weight - 20.0).abs() < 1e-12, "6 / 0.3");
    assert_eq!(net.edge(net.edge_between(0, 2).unwrap()).distance_m, 700.0);
    assert_eq!(net.node_weight(1), 5.0);
    assert_eq!(net.node_time(1), 10.0);
    assert_eq!(task_weight(5.0, 80.0), 6.25);
    assert_eq!(task_weight(1.0, 100.0), 1.0, "clamped below at 1");
    assert_eq!(task_weight(5.0, 0.0), 500.0, "risk clamped at 1 %");
}

#[test]
fn learned_edge_times_replace_t_ij_and_steer_the_fastest_route() {
    let net = Network::from_file(&tiny_file()).unwrap();
    let direct = net.edge_between(0, 2).unwrap();
    // 10 → 30 directly: 350 s; via 20: 250 + 10 + 270 s.
    assert!((net.shortest_times_to(2, |_| false)[0] - 350.0).abs() < 1e-9);
    let learned = net.with_edge_times(&[(direct, 900.0), (99, 1.0), (0, f64::NAN), (1, -3.0)]);
    assert_eq!(learned.edge(direct).time_s, 900.0);
    assert!((learned.shortest_times_to(2, |_| false)[0] - 530.0).abs() < 1e-9);
    // Out of range, NaN and negative times are left out; the rest is unchanged.
    for k in 0..net.edges().len() {
        if k != direct {
            assert_eq!(learned.edge(k).time_s, net.edge(k).time_s);
        }
    }
}

#[test]
fn shortest_times_include_node_durations() {
    let net = Network::from_file(&tiny_file()).unwrap();
    // Direct 0–2 is 350 s; through node 1: 250 + 10 + 270 = 530 s.
    assert!((net.shortest_route_time() - 350.0).abs() < 1e-9);
    let blocked = net.shortest_times_to(2, |v| v == 0);
    assert!((blocked[1] - 270.0).abs() < 1e-9);
    net.check_mission().unwrap();
    let mut f = tiny_file();
    f.budget_s = 100.0;
    let e = Network::from_file(&f).unwrap().check_mission().unwrap_err();
    assert!(e.to_string().contains("350.0 s"), "{e}");
}

#[test]
fn fastest_time_between_goes_round_an_unusable_edge() {
    let net = Network::from_file(&tiny_file()).unwrap();
    let direct = net.edge_between(0, 2).unwrap();
    // Direct 350 s; without it through node 1: 250 + 10 + 270 s; from node 1 back to 0 the
    // start's duration (none) counts, node 1's does not.
    assert!((net.fastest_time_between(0, 2, |_| true) - 350.0).abs() < 1e-9);
    assert!((net.fastest_time_between(0, 2, |k| k != direct) - 530.0).abs() < 1e-9);
    assert!((net.fastest_time_between(1, 0, |_| true) - 250.0).abs() < 1e-9);
    assert_eq!(net.fastest_time_between(0, 0, |_| false), 0.0);
    assert!(net.fastest_time_between(0, 2, |_| false).is_infinite());
}

#[test]
fn round_trips_json_and_toml() {
    let net = Network::from_file(&tiny_file()).unwrap();
    let back: NetworkFile = serde_json::from_str(&net.to_json()).unwrap();
    assert_eq!(Network::from_file(&back).unwrap(), net);
    let toml_text = toml::to_string(&net.to_file()).unwrap();
    let dir = std::env::temp_dir().join(format!("armsp-net-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("n.toml");
    std::fs::write(&p, toml_text).unwrap();
    let read = Network::read(&p);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(read.unwrap(), net);
}

#[test]
fn invalid_files_give_named_errors() {
    type Mutation = Box<dyn Fn(&mut NetworkFile)>;
    let cases: Vec<(Mutation, &str)> = vec![
        (Box::new(|f| f.nodes[1].id = 10), "duplicate node id 10"),
        (Box::new(|f| f.edges[0].to = 77), "unknown node id 77"),
        (Box::new(|f| f.start = 99), "start id 99"),
        (Box::new(|f| f.destination = 98), "destination id 98"),
        (Box::new(|f| f.edges[0].to = 10), "two different nodes"),
        (
            Box::new(|f| {
                f.edges[2] = EdgeRecord {
                    from: 20,
                    to: 10,
                    distance_m: None,
                    task: None,
                }
            }),
            "duplicate edge",
        ),
        (Box::new(|f| f.speed_mps = 0.0), "speed_mps"),
        (Box::new(|f| f.budget_s = f64::NAN), "budget_s"),
        (
            Box::new(|f| f.edges[1].task.as_mut().unwrap().risk = Some(150.0)),
            "risk = 150",
        ),
        (
            Box::new(|f| f.edges[1].task.as_mut().unwrap().value = Some(3.0)),
            "both `value`",
        ),
        (
            Box::new(|f| f.edges[0].distance_m = Some(-1.0)),
            "distance_m = -1",
        ),
        (Box::new(|f| f.nodes[0].x = f64::INFINITY), "non-finite"),
        (Box::new(|f| f.nodes[0].y = -2e9), "beyond ±1e9 m"),
        (Box::new(|f| f.speed_mps = 1e-310), "traversal time inf s"),
        (
            Box::new(|f| f.edges[1].task.as_mut().unwrap().duration_s = Some(f64::MAX)),
            "allowed: 0 to 1e9",
        ),
    ];
    for (mutate, expected) in cases {
        let mut f = tiny_file();
        mutate(&mut f);
        let e = Network::from_file(&f).unwrap_err().to_string();
        assert!(e.contains(expected), "expected `{expected}` in `{e}`");
    }
    let bad: Result<NetworkFile, _> = serde_json::from_str(
        r#"{"speed_mps": 1, "budget_s": 1, "start": 0, "destination": 0, "nodes": [], "bogus": 1}"#,
    );
    assert!(bad.unwrap_err().to_string().contains("bogus"));
}

#[test]
fn disconnected_network_is_reported() {
    let mut f = tiny_file();
    f.edges.retain(|e| e.to != 30);
    let e = Network::from_file(&f).unwrap().check_mission().unwrap_err();
    assert!(e.to_string().contains("not connected"), "{e}");
}

#[test]
fn complete_graph_and_removed_edges() {
    let mut f = tiny_file();
    f.edges = vec![EdgeRecord {
        from: 10,
        to: 20,
        distance_m: None,
        task: Some(TaskRecord {
            value: Some(2.0),
            ..Default::default()
        }),
    }];
    f.complete = true;
    f.untasked_edge_weight = 0.0;
    let net = Network::from_file(&f).unwrap();
    assert_eq!(net.edges().len(), 3);
    assert_eq!(
        net.to_file().edges.len(),
        1,
        "only the tasked edge is written"
    );
    let k = net.edge_between(0, 2).unwrap();
    let cut = net.with_start_budget_removed(1, 500.0, &[k]);
    assert_eq!(cut.edge_between(0, 2), None);
    assert!(cut.is_removed(k));
    assert_eq!(cut.active_edges().count(), 2);
    assert_eq!(cut.start, 1);
    assert!(cut.neighbours(0).iter().all(|&(_, e)| e != k));
}

#[test]
fn network_on_map_checks() {
    let mut v = vec![1.0f32; 100 * 100];
    for iy in 0..100 {
        for ix in 40..60 {
            v[iy * 100 + ix] = 0.0;
        }
    }
    let map = TerrainMap::from_values(100, 100, 10.0, v).unwrap();
    let mask = map.coast_mask(0.0);
    let mut f = tiny_file();
    f.nodes[0].x = 450.0;
    let e = Network::from_file(&f)
        .unwrap()
        .check_on_map(&map, &mask)
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("start waypoint 10 at (450.0, 0.0) is on land"),
        "{e}"
    );
    let f = tiny_file();
    let e = Network::from_file(&f)
        .unwrap()
        .check_on_map(&map, &mask)
        .unwrap_err();
    assert!(e.to_string().contains("crosses land"), "{e}");
}

fn islands(seed: u64) -> TerrainMap {
    synthetic::generate(
        &SyntheticConfig {
            width_cells: 300,
            height_cells: 300,
            land_fraction: 0.2,
            feature_m: 1200.0,
            ..Default::default()
        },
        seed,
    )
    .unwrap()
}

#[test]
fn generated_network_is_reproducible() {
    let map = islands(1);
    let cfg = NetworkConfig {
        budget_s: 3000.0,
        ..Default::default()
    };
    let a = generate(&cfg, &map, 5).unwrap();
    let b = generate(&cfg, &map, 5).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, generate(&cfg, &map, 6).unwrap());
}

#[test]
fn generation_failures_are_explained() {
    let land = TerrainMap::from_values(50, 50, 10.0, vec![0.0; 2500]).unwrap();
    let e = generate(&NetworkConfig::default(), &land, 1).unwrap_err();
    assert!(e.to_string().contains("no open-water cell"), "{e}");
    let water = TerrainMap::from_values(50, 50, 10.0, vec![1.0; 2500]).unwrap();
    let e = generate(
        &NetworkConfig {
            min_separation_m: 400.0,
            ..Default::default()
        },
        &water,
        1,
    )
    .unwrap_err();
    assert!(e.to_string().contains("placed only"), "{e}");
    let e = generate(
        &NetworkConfig {
            waypoints_min: 5,
            waypoints_max: 5,
            tasks: 500,
            min_separation_m: 10.0,
            ..Default::default()
        },
        &water,
        1,
    )
    .unwrap_err();
    assert!(e.to_string().contains("tasks asked for"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn generated_networks_are_connected_on_water_with_sight(map_seed in 0u64..50, seed in 0u64..1000, complete in any::<bool>(), closed in any::<bool>()) {
        let map = islands(map_seed);
        let cfg = NetworkConfig { complete, closed_tour: closed, budget_s: 3000.0, node_tasks: 3, ..Default::default() };
        let net = generate(&cfg, &map, seed).unwrap();
        prop_assert!((30..=50).contains(&net.node_count()));
        prop_assert!(net.is_connected());
        let mask = map.coast_mask(cfg.edge_clearance_m);
        net.check_on_map(&map, &mask).unwrap();
        for n in net.nodes() {
            prop_assert!(map.is_open_water(n.position.x, n.position.y));
            prop_assert!((0.0..=100.0).contains(&n.position.z));
        }
        prop_assert_eq!(net.task_count(), 15 + 3);
        prop_assert_eq!(net.is_closed_tour(), closed);
        prop_assert!(net.node(net.start).task.is_none() && net.node(net.destination).task.is_none());
        net.check_mission().unwrap();
        if !complete {
            // k-NN: every node keeps at least one neighbour, and few exceed 2k.
            prop_assert!((0..net.node_count()).all(|v| !net.neighbours(v).is_empty()));
        }
    }
}

#[test]
fn bridges_are_the_edges_whose_loss_splits_the_graph() {
    use super::generate::bridges;
    // A path: every edge.
    assert_eq!(
        bridges(4, &[(0, 1), (1, 2), (2, 3)]),
        vec![(0, 1), (1, 2), (2, 3)]
    );
    // A cycle: none.
    assert!(bridges(4, &[(0, 1), (1, 2), (2, 3), (0, 3)]).is_empty());
    // Two triangles joined by one edge, and a pendant node: the joint and the pendant edge.
    let e = [
        (0, 1),
        (1, 2),
        (0, 2),
        (2, 3),
        (3, 4),
        (4, 5),
        (3, 5),
        (5, 6),
    ];
    assert_eq!(bridges(7, &e), vec![(2, 3), (5, 6)]);
    // Two components, one a path.
    assert_eq!(bridges(5, &[(0, 1), (2, 3), (3, 4), (2, 4)]), vec![(0, 1)]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// A waypoint drawn in a cell is written (to the centimetre) in that cell: Monte Carlo
    /// world 6420 of master seed 2 had a waypoint drawn 4 mm inside the map's last row and
    /// written on its edge, outside the map.
    #[test]
    fn a_drawn_waypoint_stays_in_its_cell_on_the_centimetre_grid(
        i in 0usize..5000,
        u in prop_oneof![0.0f64..1.0, (1.0 - 1e-6)..1.0, Just(0.0), Just(1.0 - f64::EPSILON)],
        c in prop_oneof![Just(10.0f64), Just(20.0), Just(2.5), 0.02f64..100.0],
    ) {
        let v = super::generate::in_cell_cm(i, u, c);
        prop_assert!(v >= i as f64 * c && v < (i + 1) as f64 * c, "{v} outside cell {i} of {c} m");
        prop_assert_eq!((v * 100.0).round() / 100.0, v);
    }
}

#[test]
fn the_last_row_of_the_map_keeps_its_waypoints_inside() {
    // The draw of world 6420: u within half a centimetre of the cell's far edge.
    let v = super::generate::in_cell_cm(999, 0.9996, 10.0);
    assert!(v < 10_000.0, "{v}");
    assert_eq!(v, 9999.99);
}
