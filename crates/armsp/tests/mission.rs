//! Small missions end to end: success, fault injection, blocked edges, thread-count
//! independence, exports, bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use armsp::config::ArmspConfig;
use armsp::mission::{FailureCause, MissionConfig, MissionFailure, RouteReason, SlowLeg};
use armsp::runner;
use serde_json::Value;

const SMALL: &str = r#"
seed = 3
[map]
chart = "builtin:hook-passage-10km"
window = [600, 600, 300, 300]
[current]
vortices = 12
max_speed_mps = 0.4
[obstacles]
quasi_static = 2
moving = 1
current_driven = 0
[network]
waypoints_min = 8
waypoints_max = 9
tasks = 4
budget_s = 3000.0
min_separation_m = 200.0
[tar]
iterations = 30
[orpp]
iterations = 30
replan_iterations = 10
plan_population = 30
replan_population = 12
[orpp.de]
population = 30
[orpp.pso]
population = 30
[mission]
tar = "ga"
orpp = "de"
"#;

fn small() -> ArmspConfig {
    ArmspConfig::from_toml(SMALL, "test").unwrap()
}

#[test]
fn with_mission_oracle_every_flown_leg_carries_its_physical_limit() {
    let mut c = small();
    c.mission.oracle = true;
    let p = runner::prepare(c, None).unwrap();
    let log = runner::fly(&p).unwrap();
    let mut n = 0;
    for l in log.legs.iter().filter(|l| l.execution.reached) {
        let o = l
            .oracle_time_s
            .unwrap_or_else(|| panic!("leg {} – {}: no oracle", l.from, l.to));
        let straight = (l.execution.samples.last().map_or(0.0, |s| {
            let f = l.execution.samples[0];
            ((s.x - f.x).powi(2) + (s.y - f.y).powi(2) + (s.z - f.z).powi(2)).sqrt()
        })) / (2.5 + 2.0);
        assert!(o > straight, "leg {} – {}: oracle {o} s", l.from, l.to);
        // No flown leg beats the 40 m oracle by more than a grid's bias (1 %, generous).
        assert!(
            l.execution.time_s >= 0.99 * o,
            "leg {} – {}: flown {} s, oracle {o} s",
            l.from,
            l.to,
            l.execution.time_s
        );
        n += 1;
    }
    assert!(n >= 2, "{n} legs flown");
    // Off by default: no oracle.
    let p = runner::prepare(small(), None).unwrap();
    let log = runner::fly(&p).unwrap();
    assert!(log.legs.iter().all(|l| l.oracle_time_s.is_none()));
}

#[test]
fn a_small_mission_reaches_the_destination_in_time() {
    let p = runner::prepare(small(), None).unwrap();
    let log = runner::fly(&p).unwrap();
    let s = &log.summary;
    assert!(s.success, "{:?}", s.failure);
    assert!(s.residual_time_s > 0.0 && s.collisions == 0);
    let net = &p.env.network;
    // Legs chain from the start to the destination over existing edges.
    assert_eq!(net.index_of(log.legs[0].from), Some(net.start));
    assert_eq!(
        net.index_of(log.legs.last().unwrap().to),
        Some(net.destination)
    );
    for w in log.legs.windows(2) {
        assert_eq!(w[0].to, w[1].from);
    }
    for l in &log.legs {
        let (a, b) = (net.index_of(l.from).unwrap(), net.index_of(l.to).unwrap());
        assert!(net.edge_between(a, b).is_some());
        let (first, last) = (
            l.execution.samples.first().unwrap(),
            l.execution.samples.last().unwrap(),
        );
        let (pa, pb) = (net.node(a).position, net.node(b).position);
        for (s, p) in [(first, pa), (last, pb)] {
            assert!(
                (s.x - p.x).abs() < 1e-6 && (s.y - p.y).abs() < 1e-6 && (s.z - p.z).abs() < 1e-6,
                "leg {} → {}: sample ({}, {}, {}) against waypoint {p:?}",
                l.from,
                l.to,
                s.x,
                s.y,
                s.z
            );
        }
        assert!(l.execution.true_violations.none());
    }
    let elapsed: f64 = log.legs.iter().map(|l| l.actual_time_s).sum();
    assert!((s.budget_s - elapsed - s.residual_time_s).abs() < 1e-6);
    // The ORPP's CPU counts the plans made ahead for the next leg too: a preplanned leg's own
    // record holds only the check of the plan it reused.
    let legs_cpu: f64 = log.legs.iter().map(|l| l.execution.cpu_s).sum();
    let preplanned = log.legs.iter().filter(|l| l.preplanned).count();
    assert!(preplanned >= 1, "no leg flew a plan made ahead");
    assert!(
        s.cpu_orpp_s > legs_cpu,
        "ORPP CPU {} s, the legs' own {legs_cpu} s",
        s.cpu_orpp_s
    );
    // Every route planned is a valid route of the network it was planned on.
    for r in &log.routes {
        for w in r.route.windows(2) {
            assert!(
                net.edge_between(net.index_of(w[0]).unwrap(), net.index_of(w[1]).unwrap())
                    .is_some()
            );
        }
    }
}

#[test]
fn a_slowed_leg_triggers_a_mission_replan_within_budget() {
    let mut c = small();
    c.network.budget_s = 4000.0;
    c.mission.slow_legs = vec![SlowLeg {
        leg: 0,
        factor: 1.6,
    }];
    let p = runner::prepare(c, None).unwrap();
    let log = runner::fly(&p).unwrap();
    assert!(log.summary.mission_replans >= 1);
    let (first_leg, cause) = (&log.legs[0], &log.routes[1].cause);
    assert!(
        matches!(cause, RouteReason::SlowLeg { from, to, actual_s, expected_s }
            if (*from, *to) == (first_leg.from, first_leg.to)
                && *actual_s > *expected_s
                && (*actual_s - first_leg.actual_time_s).abs() < 1e-9),
        "{cause:?}"
    );
    assert!(log.legs[0].actual_time_s > log.legs[0].expected_time_s);
    assert!(log.summary.success, "{:?}", log.summary.failure);
    assert!(
        log.routes[1].planned_time_s <= log.routes[1].budget_s + 1e-6,
        "the re-planned route fits the shrunk budget"
    );
}

#[test]
fn a_measured_reserve_follows_the_overrun_of_the_legs_flown() {
    // Leg 0 takes 1.6 times its expectation: with `reserve_from_overrun` the re-planned route
    // must fit the remaining budget over 1.6 (a reserve of 37.5 % instead of 10 %).
    let mut c = small();
    c.network.budget_s = 4000.0;
    c.mission.slow_legs = vec![SlowLeg {
        leg: 0,
        factor: 1.6,
    }];
    c.mission.reserve_from_overrun = false;
    let fixed = runner::fly(&runner::prepare(c.clone(), None).unwrap()).unwrap();
    c.mission.reserve_from_overrun = true;
    let measured = runner::fly(&runner::prepare(c, None).unwrap()).unwrap();
    let rho = measured.legs[0].actual_time_s / measured.legs[0].expected_time_s;
    assert!(rho > 1.5, "leg 0 overran by {rho}");
    let (r_fixed, r_measured) = (&fixed.routes[1], &measured.routes[1]);
    assert!(
        r_measured.planned_time_s <= r_measured.budget_s / rho + 1e-6,
        "planned {} s with {} s left and ρ = {rho}",
        r_measured.planned_time_s,
        r_measured.budget_s
    );
    assert!(r_measured.planned_time_s <= r_fixed.planned_time_s + 1e-6);
    assert!(
        r_fixed.planned_time_s > r_fixed.budget_s / rho,
        "the fixed reserve would have planned the same route: the test shows nothing"
    );
}

#[test]
fn the_least_reserve_holds_however_little_budget_is_left() {
    // Every route planned must leave `reserve_min_s` of the budget left unused (unless even
    // the shortest route does not fit that), where the 10 % fraction would leave less.
    let mut c = small();
    c.network.budget_s = 4000.0;
    c.mission.reserve_min_s = 0.0;
    let fraction = runner::fly(&runner::prepare(c.clone(), None).unwrap()).unwrap();
    c.mission.reserve_min_s = 1200.0;
    let floored = runner::fly(&runner::prepare(c.clone(), None).unwrap()).unwrap();
    for r in floored.routes.iter().filter(|r| !r.cost.is_nan()) {
        assert!(r.planned_time_s <= r.within_s + 1e-6, "{r:?}");
        // Within the floor, or (when even the shortest route does not fit that) a shortest
        // route: planned within exactly its own time.
        assert!(
            r.within_s <= r.budget_s - 1200.0 + 1e-6
                || (r.planned_time_s - r.within_s).abs() < 1e-6,
            "planned {} s within {} s with {} s left: {r:?}",
            r.planned_time_s,
            r.within_s,
            r.budget_s
        );
    }
    assert!(
        fraction.routes[0].planned_time_s > fraction.routes[0].budget_s - 1200.0,
        "the 10 % reserve would have planned within the floor too: the test shows nothing"
    );
    c.mission.reserve_min_s = f64::NAN;
    let e = runner::prepare(c, None).map(|_| ()).unwrap_err();
    assert!(e.to_string().contains("mission.reserve_min_s"), "{e}");
}

#[test]
fn a_blocked_edge_is_routed_around() {
    let c = small();
    let p = runner::prepare(c.clone(), None).unwrap();
    let first = runner::fly(&p).unwrap();
    let (a, b) = (first.legs[0].from, first.legs[0].to);
    let mut c2 = c;
    c2.mission.blocked_edges = vec![[a, b]];
    let p2 = runner::prepare(c2, None).unwrap();
    let log = runner::fly(&p2).unwrap();
    assert!(
        log.routes.iter().any(|r| matches!(&r.cause,
            RouteReason::BlockedEdge { from, to, .. } if (*from, *to) == (a, b))),
        "{:?}",
        log.routes.iter().map(|r| &r.cause).collect::<Vec<_>>()
    );
    for l in &log.legs {
        assert!(
            !((l.from == a && l.to == b) || (l.from == b && l.to == a)),
            "flew the blocked edge"
        );
    }
}

#[test]
fn a_waypoint_cut_off_by_blocked_edges_heads_home_over_traversed_ones() {
    let c = small();
    let p = runner::prepare(c.clone(), None).unwrap();
    let first = runner::fly(&p).unwrap();
    assert!(
        first.legs.len() >= 2,
        "the test needs a route of two legs or more"
    );
    let net = &p.env.network;
    let (a, x) = (first.legs[0].from, first.legs[0].to);
    let xi = net.index_of(x).unwrap();
    // Every edge out of the first leg's end is blocked except the one the vehicle came by, so
    // no task route is left from there (traversed edges are out of the TAR's network).
    let blocked: Vec<[i64; 2]> = net
        .neighbours(xi)
        .iter()
        .map(|(w, _)| net.node(*w).id)
        .filter(|&w| w != a)
        .map(|w| [x, w])
        .collect();
    assert!(!blocked.is_empty());
    let mut c2 = c;
    c2.mission.blocked_edges = blocked.clone();
    // The last edge tried out of x has an obstacle near it, and found blocked it would leave
    // the way home late: the contingency check would take the way home before trying it
    // (`Contingency`). Off, the edge is tried and found blocked like the others.
    c2.mission.contingency = false;
    let p2 = runner::prepare(c2, None).unwrap();
    let log = runner::fly(&p2).unwrap();
    let causes: Vec<&RouteReason> = log.routes.iter().map(|r| &r.cause).collect();
    assert!(
        causes
            .iter()
            .any(|c| matches!(c, RouteReason::BlockedNoTaskRoute { from, .. } if *from == x)),
        "{causes:?}"
    );
    assert_eq!(log.routes[0].cause, RouteReason::Initial);
    for l in &log.legs {
        assert!(
            !blocked.contains(&[l.from, l.to]) && !blocked.contains(&[l.to, l.from]),
            "flew blocked edge {} – {}",
            l.from,
            l.to
        );
    }
    // It went back over the edge it came by and reached the destination.
    assert!(log.legs.iter().any(|l| l.from == x && l.to == a));
    assert_eq!(
        net.index_of(log.legs.last().unwrap().to),
        Some(net.destination),
        "{:?}",
        log.summary.failure
    );
}

fn strip_timing(v: &mut Value) {
    match v {
        Value::Object(m) => {
            // Measured times, and Cost_total (5-3), which adds CPU seconds.
            m.retain(|k, _| !(k.contains("cpu") || k.contains("wall") || k == "cost_total"));
            for x in m.values_mut() {
                strip_timing(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(strip_timing),
        _ => {}
    }
}

#[test]
fn one_and_two_threads_give_the_same_mission() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c = small();
            c.orpp.parallel = true;
            let p = runner::prepare(c, None).unwrap();
            let log = runner::fly(&p).unwrap();
            let mut v = runner::mission_json(&p, &log);
            strip_timing(&mut v);
            v
        })
    };
    assert_eq!(run(1), run(2));
}

fn cli(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_armsp"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

#[test]
fn cli_outputs_are_identical_across_thread_settings_and_exports_parse() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("small.toml");
    std::fs::write(&cfg, SMALL.replace("[orpp]\n", "[orpp]\nparallel = true\n")).unwrap();
    let (o1, o2, o3) = (
        dir.path().join("one"),
        dir.path().join("two"),
        dir.path().join("env2"),
    );
    for (out, args, env) in [
        (&o1, vec!["--threads", "1"], vec![]),
        (&o2, vec!["--threads", "2", "--pictures", "svg"], vec![]),
        (
            &o3,
            vec!["--pictures", "none"],
            vec![("RAYON_NUM_THREADS", "2")],
        ),
    ] {
        let mut a = vec![
            "run",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(args);
        let r = cli(&a, &env);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let read = |d: &std::path::Path| {
        let mut v: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("mission.json")).unwrap())
                .unwrap();
        strip_timing(&mut v);
        v
    };
    assert_eq!(read(&o1), read(&o2));
    assert_eq!(read(&o1), read(&o3));
    // `--pictures`: png by default, svg when asked for, none at all.
    let has = |d: &std::path::Path, f: &str| d.join(f).exists();
    assert!(has(&o1, "mission.png") && !has(&o1, "mission.svg"));
    assert!(has(&o2, "mission.svg") && !has(&o2, "mission.png"));
    assert!(!has(&o3, "mission.png") && !has(&o3, "mission.svg") && has(&o3, "samples.csv"));
    let mission = read(&o1);
    assert!(mission["summary"]["success"].is_boolean());
    for k in [
        "residual_time_s",
        "route_time_s",
        "weight",
        "tasks_completed",
        "mission_replans",
        "path_replans",
    ] {
        assert!(!mission["summary"][k].is_null(), "summary.{k}");
    }
    // QGroundControl plan.
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(o1.join("mission.plan")).unwrap()).unwrap();
    assert_eq!(plan["fileType"], "Plan");
    assert_eq!(plan["groundStation"], "QGroundControl");
    assert_eq!(plan["mission"]["vehicleType"], 12);
    let items = plan["mission"]["items"].as_array().unwrap();
    assert!(items.len() >= 2);
    for it in items {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["command"], 16);
        let params = it["params"].as_array().unwrap();
        assert_eq!(params.len(), 7);
        assert!(
            params[6].as_f64().unwrap() <= 0.0,
            "depth as negative relative altitude"
        );
    }
    assert_eq!(
        plan["mission"]["plannedHomePosition"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    // GeoJSON inside the chart window.
    let geo: Value =
        serde_json::from_str(&std::fs::read_to_string(o1.join("mission.geojson")).unwrap())
            .unwrap();
    let g = &mission["map"]["georef"];
    let (lat0, lat1) = (
        g["south_west_lat"].as_f64().unwrap(),
        g["north_east_lat"].as_f64().unwrap(),
    );
    let (lon0, lon1) = (
        g["south_west_lon"].as_f64().unwrap(),
        g["north_east_lon"].as_f64().unwrap(),
    );
    let mut n = 0;
    for f in geo["features"].as_array().unwrap() {
        let c = &f["geometry"]["coordinates"];
        let pts: Vec<&Value> = if f["geometry"]["type"] == "Point" {
            vec![c]
        } else {
            c.as_array().unwrap().iter().collect()
        };
        for p in pts {
            let (lon, lat) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!(
                lon >= lon0 - 1e-9
                    && lon <= lon1 + 1e-9
                    && lat >= lat0 - 1e-9
                    && lat <= lat1 + 1e-9
            );
            n += 1;
        }
    }
    assert!(n > 10);
    // MOOS behaviour points lines.
    let bhv = std::fs::read_to_string(o1.join("mission.bhv")).unwrap();
    let mut lines = 0;
    for l in bhv.lines().filter(|l| l.trim_start().starts_with("points")) {
        let v = l.split('=').nth(1).unwrap().trim();
        for p in v.split(':') {
            let xy: Vec<f64> = p.split(',').map(|s| s.trim().parse().unwrap()).collect();
            assert_eq!(xy.len(), 2);
        }
        lines += 1;
    }
    assert!(lines >= 1);
    let csv = std::fs::read_to_string(o1.join("samples.csv")).unwrap();
    assert!(csv.lines().count() > 10 && csv.starts_with("t_mission_s,"));
    assert!(o1.join("mission.png").exists());
    exports_round_trip(&o1, &mission);
}

/// The exports describe the flown samples of `mission.json`: the CSV's rows are its samples
/// (depth positive down, the compass heading the maths yaw turned clockwise from north), the
/// GeoJSON's executed path maps back to chart metres within a centimetre, and the `.moos`
/// settings put the local origin at the chart's south-west corner.
fn exports_round_trip(out: &std::path::Path, mission: &Value) {
    let geo: armsp_environment::geo::GeoReference =
        serde_json::from_value(mission["map"]["georef"].clone()).unwrap();
    let samples: Vec<&Value> = mission["legs"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|l| l["execution"]["samples"].as_array().unwrap())
        .collect();
    // samples.csv
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cx, cy, cd, cpsi, chead) = (
        col("x_m"),
        col("y_m"),
        col("depth_m"),
        col("psi_deg"),
        col("heading_deg"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), samples.len());
    for (r, s) in rows.iter().zip(&samples) {
        for (c, k) in [(cx, "x"), (cy, "y"), (cd, "z")] {
            assert!(
                (r[c] - s[k].as_f64().unwrap()).abs() < 1e-3,
                "{k}: {} against {}",
                r[c],
                s[k]
            );
        }
        assert!(r[cd] >= 0.0, "depth is positive down");
        let expected = (90.0 - r[cpsi]).rem_euclid(360.0);
        let d = (r[chead] - expected).rem_euclid(360.0);
        assert!(
            d.min(360.0 - d) < 2e-3,
            "heading {} for yaw {}",
            r[chead],
            r[cpsi]
        );
        assert!((0.0..360.0).contains(&r[chead]));
    }
    // mission.geojson: the executed path, 7 decimals, back to metres within a centimetre.
    let gj: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("mission.geojson")).unwrap())
            .unwrap();
    let path = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["kind"] == "executed path")
        .unwrap();
    let coords = path["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!(coords.len(), samples.len());
    for (c, s) in coords.iter().zip(&samples) {
        let (lon, lat) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
        for v in [lon, lat] {
            assert!(
                ((v * 1e7).round() / 1e7 - v).abs() < 1e-12,
                "{v} has more than 7 decimals"
            );
        }
        let (x, y) = geo.to_local(armsp_environment::geo::LatLon { lat, lon });
        let (sx, sy) = (s["x"].as_f64().unwrap(), s["y"].as_f64().unwrap());
        assert!(
            ((x - sx).powi(2) + (y - sy).powi(2)).sqrt() < 0.01,
            "({x}, {y}) against ({sx}, {sy})"
        );
        assert!((c[2].as_f64().unwrap() + s["z"].as_f64().unwrap()).abs() < 1e-9);
    }
    // mission-path.plan: the flown track as QGC items, every item a flown sample in flight
    // order (within a centimetre, depth as negative altitude), every leg's end (a visited
    // waypoint) among them.
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("mission-path.plan")).unwrap())
            .unwrap();
    let items = plan["mission"]["items"].as_array().unwrap();
    assert!(items.len() > mission["legs"].as_array().unwrap().len());
    let mut at = 0;
    let mut matched = Vec::new();
    for it in items {
        let p = it["params"].as_array().unwrap();
        let ll = armsp_environment::geo::LatLon {
            lat: p[4].as_f64().unwrap(),
            lon: p[5].as_f64().unwrap(),
        };
        let (x, y) = geo.to_local(ll);
        // The next sample (from where the previous item was) that this item is.
        let k = (at..samples.len())
            .find(|&k| {
                let s = samples[k];
                ((s["x"].as_f64().unwrap() - x).powi(2) + (s["y"].as_f64().unwrap() - y).powi(2))
                    .sqrt()
                    < 0.01
            })
            .unwrap_or_else(|| panic!("item at ({x}, {y}) is no flown sample after #{at}"));
        assert!((p[6].as_f64().unwrap() + samples[k]["z"].as_f64().unwrap()).abs() < 1e-9);
        matched.push(k);
        at = k;
    }
    assert_eq!(at, samples.len() - 1, "the last item is the last sample");
    let mut end = 0;
    for l in mission["legs"].as_array().unwrap() {
        end += l["execution"]["samples"].as_array().unwrap().len();
        // A leg's last sample, or the same point as the next leg's first.
        let last = &samples[end - 1];
        assert!(
            matched.iter().any(|&k| {
                let s = samples[k];
                (s["x"].as_f64().unwrap() - last["x"].as_f64().unwrap()).abs() < 1e-6
                    && (s["y"].as_f64().unwrap() - last["y"].as_f64().unwrap()).abs() < 1e-6
            }),
            "leg end ({}, {}) is no item",
            last["x"],
            last["y"]
        );
    }
    // mission.imc.json: the same track as mission-path.plan, as chained IMC Gotos.
    let imc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("mission.imc.json")).unwrap())
            .unwrap();
    assert_eq!(imc["abbrev"], "PlanSpecification");
    let mans = imc["maneuvers"].as_array().unwrap();
    assert_eq!(mans.len(), items.len(), "one Goto per QGC item");
    assert_eq!(imc["start_man_id"], mans[0]["maneuver_id"]);
    for (m, it) in mans.iter().zip(items) {
        let g = &m["data"];
        assert_eq!(g["abbrev"], "Goto");
        assert_eq!(
            (&g["z_units"], &g["speed_units"]),
            (&"DEPTH".into(), &"METERS_PS".into())
        );
        let ll = armsp_environment::geo::LatLon {
            lat: g["lat"].as_f64().unwrap().to_degrees(),
            lon: g["lon"].as_f64().unwrap().to_degrees(),
        };
        let p = it["params"].as_array().unwrap();
        let (x, y) = geo.to_local(ll);
        let (qx, qy) = geo.to_local(armsp_environment::geo::LatLon {
            lat: p[4].as_f64().unwrap(),
            lon: p[5].as_f64().unwrap(),
        });
        assert!(
            ((x - qx).powi(2) + (y - qy).powi(2)).sqrt() < 0.01,
            "({x}, {y}) against ({qx}, {qy})"
        );
        assert!((g["z"].as_f64().unwrap() + p[6].as_f64().unwrap()).abs() < 1e-3);
        let timeout = g["timeout"].as_u64().unwrap();
        assert!((60..=65_535).contains(&timeout), "timeout {timeout}");
    }
    let trans = imc["transitions"].as_array().unwrap();
    assert_eq!(trans.len(), mans.len() - 1);
    for (k, t) in trans.iter().enumerate() {
        assert_eq!(t["source_man"], mans[k]["maneuver_id"]);
        assert_eq!(t["dest_man"], mans[k + 1]["maneuver_id"]);
        assert_eq!(t["conditions"], "ManeuverIsDone");
    }
    // mission.wpt: one WPT_UPDATE per mission route, at its time, through its waypoints.
    let wpt = std::fs::read_to_string(out.join("mission.wpt")).unwrap();
    let events: Vec<&str> = wpt
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("event = var=WPT_UPDATE, val=\"points=")
        })
        .collect();
    let routes = mission["routes"].as_array().unwrap();
    assert_eq!(events.len(), routes.len());
    let node_xy = |id: &Value| {
        let n = mission["network"]["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| &n["id"] == id)
            .unwrap();
        (n["x"].as_f64().unwrap(), n["y"].as_f64().unwrap())
    };
    for (e, r) in events.iter().zip(routes) {
        let (pts, rest) = e.split_once(" # speed=").unwrap();
        let time: f64 = rest.split("time=").nth(1).unwrap().parse().unwrap();
        assert!((time - r["t_s"].as_f64().unwrap()).abs() < 0.05 + 1e-9);
        let ids = r["route"].as_array().unwrap();
        let xy: Vec<(f64, f64)> = pts
            .split(':')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        assert_eq!(xy.len(), ids.len());
        for ((x, y), id) in xy.iter().zip(ids) {
            let (nx, ny) = node_xy(id);
            assert!((x - nx).abs() <= 0.05 + 1e-9 && (y - ny).abs() <= 0.05 + 1e-9);
        }
    }
    // mission.moos
    let moos = std::fs::read_to_string(out.join("mission.moos")).unwrap();
    let value = |key: &str| -> String {
        moos.lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix(key)
                    .map(|r| r.trim_start_matches([' ', '=']).trim().to_string())
            })
            .unwrap()
    };
    assert!((value("LatOrigin").parse::<f64>().unwrap() - geo.south_west_lat).abs() < 1e-7);
    assert!((value("LongOrigin").parse::<f64>().unwrap() - geo.south_west_lon).abs() < 1e-7);
    assert_eq!(value("behaviors"), "mission.bhv");
}

#[test]
fn bad_input_is_a_clear_error_and_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    // A generated network whose budget no destination fits: the generator says why.
    std::fs::write(&cfg, SMALL.replace("budget_s = 3000.0", "budget_s = 30.0")).unwrap();
    let out = dir.path().join("out");
    // `armsp run` on the config as it stands: it must fail; its stderr.
    let run_fails = || {
        let r = cli(
            &[
                "run",
                "--config",
                cfg.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(!r.status.success());
        String::from_utf8_lossy(&r.stderr).into_owned()
    };
    let err = run_fails();
    // Half the budget (destination_max_fraction 0.5) is 15 s.
    assert!(
        err.contains("no destination within 15 s of the start") && err.contains("network.budget_s"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    // A network file whose budget is below the shortest route to its destination.
    let net_file = dir.path().join("net.json");
    std::fs::write(
        &net_file,
        r#"{"speed_mps": 2.5, "budget_s": 10.0, "start": 0, "destination": 1,
        "nodes": [{"id": 0, "x": 500, "y": 500, "z": 10}, {"id": 1, "x": 2500, "y": 2500, "z": 10}],
        "edges": [{"from": 0, "to": 1}]}"#,
    )
    .unwrap();
    std::fs::write(
        &cfg,
        SMALL.replace(
            "[network]\n",
            &format!("[network]\nfile = \"{}\"\n", net_file.display()),
        ),
    )
    .unwrap();
    let err = run_fails();
    assert!(
        err.contains("budget 10.0 s is below the shortest start→destination time"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        2,
        "no temporary left"
    );
    // A start on land.
    std::fs::write(
        &net_file,
        r#"{"speed_mps": 2.5, "budget_s": 9000.0, "start": 0, "destination": 1,
        "nodes": [{"id": 0, "x": 5, "y": 5, "z": 10}, {"id": 1, "x": 2500, "y": 2500, "z": 10}],
        "edges": [{"from": 0, "to": 1}]}"#,
    )
    .unwrap();
    let land_cfg = SMALL
        .replace(
            "window = [600, 600, 300, 300]",
            "window = [0, 600, 300, 300]",
        )
        .replace(
            "[network]\n",
            &format!("[network]\nfile = \"{}\"\n", net_file.display()),
        );
    std::fs::write(&cfg, land_cfg).unwrap();
    let r = cli(&["run", "--config", cfg.to_str().unwrap()], &[]);
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("start waypoint 0"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Unknown algorithm.
    std::fs::write(&cfg, SMALL).unwrap();
    let r = cli(
        &["run", "--config", cfg.to_str().unwrap(), "--orpp", "sa"],
        &[],
    );
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("unknown ORPP algorithm `sa`"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Unwritable output.
    let r = cli(
        &[
            "run",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            "/proc/armsp-cannot-write/here",
        ],
        &[],
    );
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("/proc/armsp-cannot-write"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Malformed config.
    std::fs::write(&cfg, "[mission]\nbogus = 1\n").unwrap();
    let r = cli(&["run", "--config", cfg.to_str().unwrap()], &[]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("bogus"));
}

#[test]
fn a_leg_slowed_past_the_budget_fails_with_a_typed_outcome() {
    let mut c = small();
    c.mission.slow_legs = vec![SlowLeg {
        leg: 0,
        factor: 10.0,
    }];
    // A battery long enough to fly on to the destination (with the default 1.25 budgets the
    // vehicle would stop at the leg's end instead).
    c.mission.endurance_factor = 10.0;
    let p = runner::prepare(c, None).unwrap();
    let log = runner::fly(&p).unwrap();
    let s = &log.summary;
    assert!(!s.success);
    let f = s.failure.clone().unwrap();
    assert_eq!(f.cause(), FailureCause::Late, "{f:?}");
    assert_eq!(s.failure_message.as_deref(), Some(f.to_string().as_str()));
    match f {
        MissionFailure::Late { by_s } => {
            assert!(
                (by_s + s.residual_time_s).abs() < 1e-6,
                "late by the negative residual"
            );
        }
        other => panic!("not late: {other:?}"),
    }
}

/// With an ocean model's forecast the vehicle plans in the forecast and flies the truth: a
/// perfect forecast makes the flown legs match their plans far more closely than a perturbed
/// one (a stronger, later tide plus vortices).
#[test]
fn netcdf_missions_fly_the_truth_and_plan_with_the_forecast() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/netcdf-mission.toml");
    let (perturbed, dir) = ArmspConfig::load(&path).unwrap();
    let mut perfect = perturbed.clone();
    perfect.current.netcdf.truth_file = None;
    perfect.current.netcdf.perturbation_mps = 0.0;
    let mismatch = |c: ArmspConfig| {
        let p = runner::prepare(c, Some(&dir)).unwrap();
        let log = runner::fly(&p).unwrap();
        assert!(log.summary.success, "{:?}", log.summary);
        let legs: Vec<f64> = log
            .legs
            .iter()
            .filter(|l| l.execution.reached && l.execution.replans == 0)
            .map(|l| (l.execution.time_s / l.execution.planned_time_s - 1.0).abs())
            .collect();
        assert!(legs.len() >= 5, "{} legs", legs.len());
        legs.iter().sum::<f64>() / legs.len() as f64
    };
    let (exact, off) = (mismatch(perfect), mismatch(perturbed));
    eprintln!("mean |flown / planned - 1|: perfect forecast {exact:.4}, perturbed {off:.4}");
    assert!(exact < 0.01, "{exact}");
    assert!(off > 3.0 * exact, "{off} against {exact}");
}

fn with_faults(faults: &str) -> ArmspConfig {
    ArmspConfig::from_toml(&format!("{SMALL}\n{faults}"), "test").unwrap()
}

fn fly_config(c: ArmspConfig) -> armsp::mission::MissionLog {
    runner::fly(&runner::prepare(c, None).unwrap()).unwrap()
}

/// Every plan of a mission with its mission time.
fn plans(log: &armsp::mission::MissionLog) -> Vec<(f64, &armsp_orpp::execute::PlanRecord)> {
    log.legs
        .iter()
        .flat_map(|l| {
            l.execution
                .plans
                .iter()
                .map(move |p| (l.t_start_s + p.t_s, p))
        })
        .collect()
}

/// The vehicle ends safely: no collision, and at the destination (in time or late) or stopped
/// at a waypoint because the destination was cut off or out of its endurance.
fn ended_safely(log: &armsp::mission::MissionLog) {
    assert_eq!(log.summary.collisions, 0, "{:?}", log.summary);
    let cause = log.summary.failure.as_ref().map(MissionFailure::cause);
    assert!(
        matches!(
            cause,
            None | Some(
                FailureCause::Late | FailureCause::DestinationCutOff | FailureCause::Stopped
            )
        ),
        "{:?}",
        log.summary
    );
}

#[test]
fn a_vehicle_that_cannot_get_home_within_its_endurance_stops_at_a_waypoint() {
    // At a fifth of its speed from 600 s on, the small mission's way home outlasts the battery
    // (1.25 budgets by default).
    let drop = "[[mission.faults]]\nkind = \"speed-drop\"\nat_s = 600.0\nfactor = 0.2\n";
    let log = fly_config(with_faults(drop));
    ended_safely(&log);
    let Some(MissionFailure::Stopped {
        at,
        t_s,
        home_s,
        endurance_s,
    }) = log.summary.failure.clone()
    else {
        panic!("{:?}", log.summary);
    };
    assert_eq!(endurance_s, 1.25 * log.summary.budget_s);
    // It stopped where its last leg ended, when that leg ended, short of the endurance.
    let last = log.legs.last().expect("legs were flown");
    assert_eq!(last.to, at);
    assert!((last.t_start_s + last.actual_time_s - t_s).abs() < 1e-6);
    assert!(t_s <= endurance_s, "{t_s}");
    // And it stopped because the way home would have ended past it.
    let home = home_s.expect("a way home exists");
    assert!(t_s + home > endurance_s, "{t_s} + {home}");
    assert!(
        log.summary
            .failure_message
            .as_ref()
            .unwrap()
            .contains(&format!("waypoint {at}"))
    );
    // With a battery ten budgets long the same vehicle flies on and arrives, late.
    let mut long = with_faults(drop);
    long.mission.endurance_factor = 10.0;
    let flown = fly_config(long);
    assert!(
        matches!(flown.summary.failure, Some(MissionFailure::Late { .. })),
        "{:?}",
        flown.summary
    );
    assert!(flown.summary.route_time_s > endurance_s);
    assert!(flown.legs.len() > log.legs.len());
}

#[test]
fn a_vehicle_whose_battery_runs_out_in_flight_stops_where_it_is() {
    // At a twentieth of its speed from 600 s on, the leg in flight outlasts the battery: the
    // vehicle stops in the water at the endurance, not on at a speed it no longer has.
    let drop = "[[mission.faults]]\nkind = \"speed-drop\"\nat_s = 600.0\nfactor = 0.05\n";
    let log = fly_config(with_faults(drop));
    ended_safely(&log);
    let Some(MissionFailure::Exhausted {
        leg,
        t_s,
        to_target_m,
    }) = log.summary.failure.clone()
    else {
        panic!("{:?}", log.summary);
    };
    let endurance = 1.25 * log.summary.budget_s;
    assert!((t_s - endurance).abs() < 1e-6, "{t_s}");
    assert!((log.summary.route_time_s - endurance).abs() < 1e-6);
    let last = log.legs.last().expect("legs were flown");
    assert!(last.execution.exhausted && !last.execution.reached);
    assert_eq!([last.from, last.to], leg);
    // Its track ends at the endurance, short of the target by the distance reported.
    let end = last.execution.samples.last().unwrap();
    assert!((last.t_start_s + end.t - endurance).abs() < 1e-6);
    assert!(to_target_m > 1.0, "{to_target_m}");
    let message = log.summary.failure_message.clone().unwrap();
    assert!(message.contains("the endurance ran out"), "{message}");
}

#[test]
fn an_endurance_below_the_budget_is_refused() {
    let e = ArmspConfig::from_toml(&format!("{SMALL}\nendurance_factor = 0.9\n"), "test")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("mission.endurance_factor = 0.9 (allowed: [1, 10])"),
        "{e}"
    );
}

#[test]
fn a_silent_current_sensor_leaves_plans_on_the_field_sensed_last() {
    let log = fly_config(with_faults(
        "[[mission.faults]]\nkind = \"sensor-silent\"\nat_s = 300.0\nduration_s = 600.0\n",
    ));
    ended_safely(&log);
    assert_eq!(log.faults.len(), 1);
    assert!(
        log.faults[0]
            .description
            .contains("silent from 300 s to 900 s")
    );
    let all = plans(&log);
    let (mut inside, mut after) = (0, 0);
    for (t, p) in &all {
        if (300.0..900.0).contains(t) {
            // The last update before the silence: step 4 (240 s).
            assert_eq!(p.sensed.step, 4, "plan at {t} s");
            inside += 1;
        } else if *t >= 960.0 {
            assert_eq!(p.sensed.step, (*t / 60.0).floor() as u64, "plan at {t} s");
            after += 1;
        }
    }
    assert!(
        inside > 0 && after > 0,
        "{inside} plans in the silence, {after} after"
    );
    // Without the fault the plans in that window see fresh updates.
    let plain = fly_config(small());
    assert!(
        plans(&plain)
            .iter()
            .any(|(t, p)| (360.0..900.0).contains(t) && p.sensed.step > 4)
    );
}

#[test]
fn a_current_surge_is_flown_at_once_and_sensed_at_the_next_update() {
    let plain = fly_config(small());
    let log = fly_config(with_faults(
        "[[mission.faults]]\nkind = \"current-surge\"\nat_s = 0.0\nfactor = 1.5\n",
    ));
    ended_safely(&log);
    assert!(plans(&log).iter().all(|(_, p)| p.sensed.factor == 1.5));
    assert!(plans(&plain).iter().all(|(_, p)| p.sensed.factor == 1.0));
    // The first leg is flown in a stronger current: a different time.
    let (a, b) = (&plain.legs[0], &log.legs[0]);
    assert_eq!((a.from, a.to), (b.from, b.to));
    assert!(
        (a.path_time_s - b.path_time_s).abs() > 1.0,
        "{} {}",
        a.path_time_s,
        b.path_time_s
    );
    // Planned and flown in the same (surged) field, the leg keeps to its plan as closely as
    // the plain mission's does.
    let off = |l: &armsp::mission::LegRecord| {
        (l.execution.time_s / l.execution.planned_time_s - 1.0).abs()
    };
    assert!(off(b) < off(a) + 0.01, "{} against {}", off(b), off(a));
}

#[test]
fn after_a_speed_drop_the_vehicle_is_slower_and_expects_it() {
    let plain = fly_config(small());
    let log = fly_config(with_faults(
        "[[mission.faults]]\nkind = \"speed-drop\"\nat_s = 0.0\nfactor = 0.6\n",
    ));
    ended_safely(&log);
    assert_eq!(log.faults[0].leg, Some(0));
    let (a, b) = (&plain.legs[0], &log.legs[0]);
    assert_eq!((a.from, a.to), (b.from, b.to));
    // The expectation and the flight of the first leg are both about 1 / 0.6 longer (the
    // current adds or takes a little either way).
    let expect = (b.expected_time_s - b.task_time_s) / (a.expected_time_s - a.task_time_s);
    assert!((expect - 1.0 / 0.6).abs() < 1e-6, "{expect}");
    let flown = b.path_time_s / a.path_time_s;
    assert!((1.35..2.0).contains(&flown), "{flown}");
    // So the Synchron's legs keep close to their expectations.
    let ratio: f64 = log
        .legs
        .iter()
        .map(|l| l.actual_time_s / l.expected_time_s)
        .sum::<f64>()
        / log.legs.len() as f64;
    assert!((0.85..1.25).contains(&ratio), "{ratio}");
}

#[test]
fn bad_faults_are_named() {
    let e = ArmspConfig::from_toml(
        &format!("{SMALL}\n[[mission.faults]]\nkind = \"speed-drop\"\nat_s = 10.0\nfactor = 2.0\n"),
        "test",
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("mission.faults[0].factor = 2 (allowed: (0, 1])"),
        "{e}"
    );
    let e = ArmspConfig::from_toml(
        &format!("{SMALL}\n[[mission.faults]]\nkind = \"meteor\"\nat_s = 1.0\n"),
        "test",
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("meteor"), "{e}");
}

#[test]
fn an_obstacle_appearing_on_the_path_is_avoided() {
    let log = fly_config(with_faults(
        "[[mission.faults]]\nkind = \"obstacle-ahead\"\nat_s = 300.0\nahead_m = 150.0\nradius_m = 40.0\n",
    ));
    ended_safely(&log);
    let k = log.faults[0].leg.expect("it appeared during a leg");
    let leg = &log.legs[k];
    assert!(log.faults[0].description.contains("150 m ahead"));
    // The vehicle reacted at once: a path adopted from 300 s on, a hold, or a turn back.
    let reacted = leg
        .execution
        .plans
        .iter()
        .any(|p| p.adopted && leg.t_start_s + p.t_s >= 300.0)
        || !leg.execution.holds.is_empty()
        || leg.execution.returned.is_some();
    assert!(
        reacted,
        "{:?}",
        leg.execution
            .plans
            .iter()
            .map(|p| (p.t_s, p.adopted))
            .collect::<Vec<_>>()
    );
    assert!(leg.execution.contacts.is_empty());
    // It lay on the path being flown: the same leg without the fault passes through it.
    let a = &leg.execution.appeared[0];
    let centre = armsp_environment::Vec3::from(a.centre);
    let plain = fly_config(small());
    assert_eq!((plain.legs[k].from, plain.legs[k].to), (leg.from, leg.to));
    let closest = |s: &[armsp_orpp::PathSample]| {
        s.iter()
            .map(|p| (armsp_environment::Vec3::new(p.x, p.y, p.z) - centre).norm())
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        closest(&plain.legs[k].execution.samples) < a.radius_m,
        "on the old path"
    );
    assert!(
        closest(&leg.execution.samples) > a.radius_m,
        "clear of it when it appeared"
    );
}

/// The small world with a current of 1.2 m/s and a budget the routes barely fit, each leg
/// planned when it starts (no plan made ahead).
fn strong_current(seed: u64, look_ahead: bool) -> ArmspConfig {
    let mut c = small();
    c.seed = seed;
    c.current.max_speed_mps = 1.2;
    c.network.budget_s = 2200.0;
    c.mission.concurrent = false;
    c.mission.look_ahead = look_ahead;
    // Throttled legs as slow as under the full 4 % margin, so that these worlds have legs the
    // look-ahead foresees as too slow (with the 2 % surge margin none of seeds 1–6 has one).
    c.orpp.throttle_surge_margin = 0.04;
    c
}

#[test]
fn a_leg_planned_too_slow_for_the_route_is_routed_round_before_it_is_flown() {
    let mut foreseen = 0;
    // Worlds with legs foreseen slow (at least one, asserted below); since obstacles start on
    // the network's edges, seeds 1–3 have none.
    for seed in 5..=7 {
        let log = fly_config(strong_current(seed, true));
        for (r, route) in log.routes.iter().enumerate() {
            let RouteReason::ForeseenSlowLeg {
                from,
                to,
                planned_s,
                assumed_s,
            } = route.cause
            else {
                continue;
            };
            foreseen += 1;
            assert!(planned_s > assumed_s, "seed {seed}: {:?}", route.cause);
            assert_eq!(
                route.route[0], from,
                "the new route starts where the vehicle is"
            );
            // A TAR route fits its budget; a fastest route home (no TAR, cost NaN) is taken
            // when none does, and may not.
            assert!(
                route.cost.is_nan() || route.planned_time_s <= route.budget_s + 1e-6,
                "{route:?}"
            );
            // The next leg flown starts at that waypoint then (after the last route planned
            // there); when it is the same edge, it flies the very plan that was read.
            if log.routes.get(r + 1).is_some_and(|n| n.t_s == route.t_s) {
                continue;
            }
            let leg = log
                .legs
                .iter()
                .find(|l| l.t_start_s >= route.t_s - 1e-9)
                .unwrap_or_else(|| panic!("seed {seed}: no leg after route {r}"));
            assert_eq!(leg.from, from);
            if leg.to == to {
                let first = &leg.execution.plans[0];
                assert!((first.eval.time_s - planned_s).abs() < 1e-9, "{first:?}");
            } else {
                assert_eq!(route.route[1], leg.to);
            }
        }
        // Without the look-ahead the same world never routes on a plan's time.
        let off = fly_config(strong_current(seed, false));
        assert!(
            off.routes
                .iter()
                .all(|r| !matches!(r.cause, RouteReason::ForeseenSlowLeg { .. }))
        );
    }
    assert!(
        foreseen > 0,
        "no leg of the three worlds was foreseen slow: the test shows nothing"
    );
}

#[test]
fn a_leg_flown_from_the_plan_read_ahead_is_the_leg_planned_at_its_start() {
    // Where the look-ahead never re-routes, reading each first plan before the leg changes
    // nothing: the missions are the same but for CPU times.
    let run = |look_ahead| {
        let mut c = small();
        c.mission.concurrent = false;
        c.mission.look_ahead = look_ahead;
        let p = runner::prepare(c, None).unwrap();
        let log = runner::fly(&p).unwrap();
        assert!(
            log.routes
                .iter()
                .all(|r| !matches!(r.cause, RouteReason::ForeseenSlowLeg { .. }))
        );
        let mut v = runner::mission_json(&p, &log);
        strip_timing(&mut v);
        v
    };
    let (on, off) = (run(true), run(false));
    assert_eq!(on["legs"], off["legs"]);
    assert_eq!(on["summary"], off["summary"]);
}

#[test]
fn a_mission_flies_with_solvers_of_ones_own() {
    // Factories that hand out the very solvers the configuration names (GA for the TAR, DE
    // for the ORPP), counting their calls: the mission is the built-in one to the bit, and
    // every route plan and path plan went through the factories.
    use armsp::mission::{Solvers, run_mission};
    use std::sync::atomic::{AtomicUsize, Ordering};
    let p = runner::prepare(small(), None).unwrap();
    let builtin = runner::fly(&p).unwrap();
    let (tar_calls, orpp_calls) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let tar = || {
        tar_calls.fetch_add(1, Ordering::Relaxed);
        armsp_tar::TarSolver::Priorities(Box::new(armsp_metaheur::Ga::new(p.config.tar.ga.clone())))
    };
    let orpp = |population: Option<usize>| {
        orpp_calls.fetch_add(1, Ordering::Relaxed);
        armsp_orpp::planner::solver_with_population(
            armsp_orpp::OrppAlgorithm::De,
            &p.config.orpp,
            population,
        )
    };
    let setup = p.setup(Solvers {
        tar: Some(&tar),
        orpp: Some(&orpp),
    });
    let own = run_mission(&setup, p.config.seed).unwrap();
    let json = |log| {
        let mut v = runner::mission_json(&p, log);
        strip_timing(&mut v);
        v
    };
    assert_eq!(json(&own), json(&builtin));
    assert_eq!((own.tar.as_str(), own.orpp.as_str()), ("ga", "de"));
    let path_plans: usize = own.legs.iter().map(|l| l.execution.plans.len()).sum();
    assert!(
        tar_calls.load(Ordering::Relaxed) > own.routes.len(),
        "one per route plan, and the name"
    );
    assert!(
        orpp_calls.load(Ordering::Relaxed) >= path_plans,
        "one per path plan at least"
    );
}

#[test]
fn a_mission_flies_with_a_constructive_tar_solver_of_ones_own() {
    // A factory handing out the built-in colony as a constructive solver of one's own: the
    // mission is the one the configuration's ACO flies, to the bit (the colony's own
    // stagnation window set to the general one, which a solver of one's own gets).
    use armsp::mission::{Solvers, run_mission};
    let mut config = small();
    config.mission.tar = "aco".into();
    config.tar.aco_stagnation_window = config.tar.stagnation_window;
    let p = runner::prepare(config, None).unwrap();
    let builtin = runner::fly(&p).unwrap();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let tar = || {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        armsp_tar::TarSolver::Routes(Box::new(armsp_metaheur::Aco::new(p.config.tar.aco.clone())))
    };
    let setup = p.setup(Solvers {
        tar: Some(&tar),
        orpp: None,
    });
    let own = run_mission(&setup, p.config.seed).unwrap();
    let json = |log| {
        let mut v = runner::mission_json(&p, log);
        strip_timing(&mut v);
        v
    };
    assert_eq!(own.tar, "aco");
    assert!(
        calls.load(std::sync::atomic::Ordering::Relaxed) > own.routes.len(),
        "one per route plan, and the name"
    );
    assert_eq!(json(&own), json(&builtin));
}

#[test]
fn a_waypoint_made_unreachable_mid_leg_is_left_and_never_visited_again() {
    let plain = fly_config(small());
    let first = &plain.legs[0];
    assert!(
        first.execution.time_s > 200.0,
        "a first leg long enough to block mid-way"
    );
    let log = fly_config(with_faults(
        "[[mission.faults]]\nkind = \"target-blocked\"\nat_s = 90.0\nradius_m = 40.0\n",
    ));
    ended_safely(&log);
    assert!(
        log.faults[0].description.contains("unreachable"),
        "{}",
        log.faults[0].description
    );
    assert_eq!(log.faults[0].leg, Some(0));
    // The obstacle appeared on the first leg's target at the update after 90 s, and the
    // vehicle did not reach it: it turned back, and the leg is booked as the way back to its
    // start. A quasi-static obstacle on the way stays there, and the mission has a way round
    // (the target is not the destination), so it turned back at the first update that found
    // the way blocked (once the obstacle was in sonar range), without a hold (docs/MODEL.md
    // "Holding off an obstacle").
    let leg = &log.legs[0];
    assert_eq!((leg.from, leg.to), (first.from, first.from));
    let a = &leg.execution.appeared;
    assert_eq!(a.len(), 1, "{a:?}");
    assert_eq!(a[0].t_s, 120.0);
    let end = first.execution.samples.last().unwrap();
    let d = ((a[0].centre[0] - end.x).powi(2) + (a[0].centre[1] - end.y).powi(2)).sqrt();
    assert!(d < 1.0, "on the target: {d} m from it");
    assert!(!leg.execution.reached);
    assert!(
        leg.execution.returned.is_some(),
        "{:?}",
        leg.execution.reason
    );
    assert_eq!(leg.execution.collisions, 0);
    assert!(leg.execution.holds.is_empty(), "{:?}", leg.execution.holds);
    let blocked = leg
        .execution
        .plans
        .iter()
        .find(|p| !p.adopted && p.eval.violations.obstacle > 0.0)
        .expect("a blocked update");
    assert_eq!(
        leg.execution.returned.as_ref().unwrap().at_s,
        leg.t_start_s + blocked.t_s
    );
    // The waypoint is closed: no later leg goes there, and the mission re-routed.
    assert!(
        log.legs[1..].iter().all(|l| l.to != first.to),
        "{:?}",
        log.legs.iter().map(|l| (l.from, l.to)).collect::<Vec<_>>()
    );
    assert!(log.summary.mission_replans > 0);
    // Without the fault the first leg reaches it.
    assert!(first.execution.reached);
}

#[test]
fn the_5_2_coupling_makes_computation_mission_time() {
    // Each plan the vehicle waits for costs 0.01 s per path evaluation (about 20 s a plan):
    // the legs' time line has gaps where it waited, and they add up to the computation
    // booked; the mission clock ends at the last leg's end.
    let mut c = small();
    c.mission.coupling.enabled = true;
    c.mission.coupling.orpp_eval_s = 0.01;
    c.mission.coupling.tar_eval_s = 1e-4;
    let on = fly_config(c.clone());
    let gaps = |log: &armsp::mission::MissionLog| {
        let (mut t, mut waited) = (0.0, 0.0);
        for l in &log.legs {
            assert!(
                l.t_start_s >= t - 1e-9,
                "legs overlap: {} < {t}",
                l.t_start_s
            );
            waited += l.t_start_s - t;
            t = l.t_start_s + l.actual_time_s;
        }
        (waited, t)
    };
    let (waited, end) = gaps(&on);
    let s = &on.summary;
    assert!(
        s.compute_time_s > 1.0,
        "the first leg's plan alone is waited for: {}",
        s.compute_time_s
    );
    assert!(
        (waited - s.compute_time_s).abs() < 1e-6,
        "{waited} against {}",
        s.compute_time_s
    );
    assert!((end - s.route_time_s).abs() < 1e-6);
    // Off (the default), nothing is waited for and the legs follow one another.
    let off = fly_config(small());
    assert_eq!(off.summary.compute_time_s, 0.0);
    assert!(gaps(&off).0.abs() < 1e-9);
    // Bad values are refused by name.
    c.mission.coupling.orpp_eval_s = f64::NAN;
    let e = runner::prepare(c, None)
        .err()
        .expect("NaN refused")
        .to_string();
    assert!(e.contains("mission.coupling.orpp_eval_s"), "{e}");
}

/// Chapter-5 world `seed` flown by TAR PSO and ORPP DE, with or without the contingency check.
/// A world of the chapter-5 Monte Carlo with the default pair, its mission settings changed by
/// `set`.
fn chapter5_world(seed: u64, set: impl FnOnce(&mut MissionConfig)) -> armsp::mission::MissionLog {
    let mut c = ArmspConfig::from_toml(
        include_str!("../../../configs/chapter5-montecarlo.toml"),
        "chapter5",
    )
    .unwrap();
    c.seed = seed;
    c.mission.tar = "pso".into();
    c.mission.orpp = "de".into();
    set(&mut c.mission);
    fly_config(c)
}

/// The contingency check on or off, a turn back going to the leg's start (as when the check
/// was measured).
fn contingency_world(seed: u64, contingency: bool) -> armsp::mission::MissionLog {
    chapter5_world(seed, |m| {
        m.contingency = contingency;
        m.retreat_to_neighbours = false;
    })
}

#[test]
fn a_leg_turned_back_near_its_target_ends_at_a_neighbour_of_it() {
    // World 1746 of the 10 000-mission hunt (docs/reliability.md): at 5789 s the vehicle sets
    // out on 41 → 31, finds an obstacle sitting on waypoint 31 451 s in, turns back to 41 and
    // arrives 125 s late.
    let seed = 11_465_034_457_253_895_730;
    let back = chapter5_world(seed, |m| m.retreat_to_neighbours = false);
    assert_eq!(
        back.summary.failure.as_ref().map(MissionFailure::cause),
        Some(FailureCause::Late),
        "{:?}",
        back.summary
    );
    let turned = |log: &armsp::mission::MissionLog| {
        log.legs
            .iter()
            .position(|l| l.from == 41 && l.execution.returned.is_some())
            .expect("a leg from 41 turned back")
    };
    let k = turned(&back);
    assert_eq!(back.legs[k].to, 41);
    assert!(
        back.legs[k]
            .execution
            .returned
            .as_ref()
            .unwrap()
            .target_covered
    );
    // Offered the neighbours of 31 as refuges, the vehicle goes on from where it turned to one
    // of them (21), whose way home is short, instead of back to 41: it arrives in time with
    // the same weight.
    let on = chapter5_world(seed, |_| {});
    let k = turned(&on);
    let leg = &on.legs[k];
    assert_eq!(leg.to, 21, "{:?}", leg.execution.returned);
    assert!(leg.execution.returned.as_ref().unwrap().refuge.is_some());
    assert!(!leg.execution.reached);
    // The route goes on from the refuge, and never into the covered waypoint.
    assert_eq!(on.legs[k + 1].from, 21);
    assert!(on.legs[k..].iter().all(|l| l.to != 31));
    assert!(on.summary.failure.is_none(), "{:?}", on.summary);
    assert!(on.summary.residual_time_s > 0.0);
    assert!((on.summary.weight - back.summary.weight).abs() < 1.0);
}

#[test]
fn a_threatened_leg_whose_blocking_would_make_the_mission_late_is_left_out() {
    // World 8722 of the 10 000-mission hunt (docs/reliability.md): at 8973 s the route in
    // force goes 25 → 37 → 22 → 2 with 1827 s left. Without the check the vehicle sets out on
    // 25 → 37, finds it blocked by the obstacle sonar had reported near it, turns back and
    // arrives 181 s late.
    let seed = 1_737_667_860_284_837_549;
    let off = contingency_world(seed, false);
    assert_eq!(
        off.summary.failure.as_ref().map(MissionFailure::cause),
        Some(FailureCause::Late),
        "{:?}",
        off.summary
    );
    let turned = off
        .legs
        .iter()
        .find(|l| l.from == 25 && l.to == 25)
        .expect("a leg turned back at waypoint 25");
    assert!(turned.execution.returned.is_some());
    // With it, the threatened leg 25 → 37, found blocked, would leave the way home late: the
    // route leaves it out, and the mission arrives in time.
    let on = contingency_world(seed, true);
    assert!(on.summary.failure.is_none(), "{:?}", on.summary);
    let at = on
        .routes
        .iter()
        .position(|r| {
            matches!(r.cause, RouteReason::Contingency { from: 25, to: 37, late_s } if late_s > 0.0)
        })
        .expect("a contingency route at waypoint 25");
    assert_eq!(on.routes[at].route.first(), Some(&25));
    assert_ne!(on.routes[at].route.get(1), Some(&37));
    let t = on.routes[at].t_s;
    assert!(
        on.legs
            .iter()
            .filter(|l| l.t_start_s >= t)
            .all(|l| (l.from, l.to) != (25, 37)),
        "{:?}",
        on.legs.iter().map(|l| (l.from, l.to)).collect::<Vec<_>>()
    );
    assert!(on.summary.residual_time_s > 0.0);
    // The route the check kept collects no less.
    assert!(on.summary.weight >= off.summary.weight - 1e-6);
}
