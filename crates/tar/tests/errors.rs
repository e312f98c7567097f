//! Bad input gets a clear error, never a panic.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_environment::network::{Network, NetworkFile};
use armsp_tar::{Algorithm, Planner, TarConfig};

fn file(json: &str) -> NetworkFile {
    serde_json::from_str(json).unwrap()
}

const BASE: &str = r#"{"speed_mps": 1, "budget_s": 100, "start": 1, "destination": 3,
  "nodes": [{"id": 1, "x": 0, "y": 0}, {"id": 2, "x": 10, "y": 0}, {"id": 3, "x": 20, "y": 0}, {"id": 4, "x": 90, "y": 90}],
  "edges": [{"from": 1, "to": 2}, {"from": 2, "to": 3}]}"#;

#[test]
fn unknown_and_duplicate_ids_and_missing_endpoints() {
    let mut f = file(BASE);
    f.edges[0].to = 9;
    assert!(
        Network::from_file(&f)
            .unwrap_err()
            .to_string()
            .contains("unknown node id 9")
    );
    let mut f = file(BASE);
    f.nodes[1].id = 1;
    assert!(
        Network::from_file(&f)
            .unwrap_err()
            .to_string()
            .contains("duplicate node id 1")
    );
    let mut f = file(BASE);
    f.destination = 7;
    assert!(
        Network::from_file(&f)
            .unwrap_err()
            .to_string()
            .contains("destination id 7")
    );
}

#[test]
fn disconnected_and_too_small_budget_are_reported_with_the_shortest_time() {
    let mut f = file(BASE);
    f.destination = 4;
    let net = Network::from_file(&f).unwrap();
    let e = Planner::new(&net, TarConfig::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("not connected"), "{e}");
    let mut f = file(BASE);
    f.budget_s = 15.0;
    let net = Network::from_file(&f).unwrap();
    let e = Planner::new(&net, TarConfig::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("shortest start→destination time 20.0 s"), "{e}");
}

#[test]
fn invalid_settings() {
    let net = Network::from_file(&file(BASE)).unwrap();
    let mut c = TarConfig::default();
    c.objective.phi5 = -1.0;
    assert!(
        Planner::new(&net, c)
            .err()
            .unwrap()
            .to_string()
            .contains("phi5")
    );
    // Solver tables are checked when the planner is made, before any run, with the full key.
    let mut c = TarConfig::default();
    c.aco.evaporation = 1.8;
    let e = Planner::new(&net, c).err().unwrap().to_string();
    assert!(
        e.contains("tar.aco.evaporation") && e.contains("(0, 1]"),
        "{e}"
    );
    let mut c = TarConfig::default();
    c.de.population = 2;
    let e = Planner::new(&net, c).err().unwrap().to_string();
    assert!(e.contains("tar.de.population") && e.contains("= 2"), "{e}");
    assert!(
        Algorithm::parse("sa")
            .unwrap_err()
            .to_string()
            .contains("allowed: aco, ga, bbo, pso, de, exact")
    );
}
