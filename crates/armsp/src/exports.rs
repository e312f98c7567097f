//! Mission outputs for vehicle software: GeoJSON, a QGroundControl `.plan` for ArduSub, a
//! MOOS-IvP behaviour file with its `.moos` settings and the `WPT_UPDATE`s of the mission's
//! re-plans, an IMC `PlanSpecification` (Neptus, DUNE), and CSV path samples.

use std::fmt::Write as _;

use armsp_environment::geo::GeoReference;
use armsp_environment::network::Network;
use serde_json::{Value, json};

use crate::mission::MissionLog;

/// `MAV_CMD_NAV_WAYPOINT`.
const MAV_CMD_NAV_WAYPOINT: u32 = 16;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`.
const MAV_FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// `MAV_AUTOPILOT_ARDUPILOTMEGA`.
const FIRMWARE_ARDUPILOT: u32 = 3;
/// `MAV_TYPE_SUBMARINE`.
const VEHICLE_SUBMARINE: u32 = 12;

/// The waypoints actually visited, in order (node ids), from the executed legs.
pub fn visited_ids(log: &MissionLog) -> Vec<i64> {
    let mut v: Vec<i64> = log.legs.first().map(|l| vec![l.from]).unwrap_or_default();
    v.extend(log.legs.iter().map(|l| l.to));
    v
}

/// GeoJSON: waypoints (tasks as properties), the executed path (LineString in lon/lat, depth
/// as the third coordinate's negative), and each planned route.
pub fn geojson(log: &MissionLog, net: &Network, geo: &GeoReference) -> Value {
    // 7 decimals (about 1 cm), the precision GeoJSON consumers expect; altitude is −depth.
    let ll = |x: f64, y: f64, z: f64| {
        let p = geo.to_latlon(x, y);
        json!([round_to(p.lon, 7), round_to(p.lat, 7), -z])
    };
    let mut features = Vec::new();
    for (i, n) in net.nodes().iter().enumerate() {
        let role = if i == net.start {
            "start"
        } else if i == net.destination {
            "destination"
        } else {
            "waypoint"
        };
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": ll(n.position.x, n.position.y, n.position.z)},
            "properties": {"id": n.id, "role": role, "depth_m": n.position.z, "task_weight": n.task.as_ref().map(|t| t.weight)}
        }));
    }
    for (_, e) in net.active_edges() {
        if let Some(t) = &e.task {
            let (a, b) = (net.node(e.a).position, net.node(e.b).position);
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": [ll(a.x, a.y, a.z), ll(b.x, b.y, b.z)]},
                "properties": {"kind": "task", "from": net.node(e.a).id, "to": net.node(e.b).id, "weight": t.weight, "duration_s": t.duration_s}
            }));
        }
    }
    let path: Vec<Value> = log
        .legs
        .iter()
        .flat_map(|l| l.execution.samples.iter().map(|s| ll(s.x, s.y, s.z)))
        .collect();
    if path.len() >= 2 {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": path},
            "properties": {"kind": "executed path", "tar": log.tar, "orpp": log.orpp, "success": log.summary.success}
        }));
    }
    for (k, r) in log.routes.iter().enumerate() {
        let coords: Vec<Value> = r
            .route
            .iter()
            .filter_map(|id| net.index_of(*id))
            .map(|i| {
                let p = net.node(i).position;
                ll(p.x, p.y, p.z)
            })
            .collect();
        if coords.len() >= 2 {
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": coords},
                "properties": {"kind": "planned route", "index": k, "t_s": r.t_s, "reason": r.reason}
            }));
        }
    }
    json!({"type": "FeatureCollection", "features": features})
}

/// A QGroundControl plan for ArduSub: the visited waypoints in order, depth as negative
/// relative altitude.
pub fn qgc_plan(log: &MissionLog, net: &Network, geo: &GeoReference, speed_mps: f64) -> Value {
    let points: Vec<(f64, f64, f64)> = visited_ids(log)
        .iter()
        .filter_map(|id| net.index_of(*id))
        .map(|i| {
            let p = net.node(i).position;
            (p.x, p.y, p.z)
        })
        .collect();
    qgc_document(&points, geo, speed_mps)
}

/// A QGroundControl plan of the flown path: the executed samples decimated to about
/// `spacing_m` (every leg's first and last sample kept, so the visited waypoints are items
/// too), so that the `.plan`, the GeoJSON's executed path and the `.bhv` describe the same
/// track.
pub fn qgc_path_plan(
    log: &MissionLog,
    geo: &GeoReference,
    speed_mps: f64,
    spacing_m: f64,
) -> Value {
    qgc_document(&flown_track(log, spacing_m), geo, speed_mps)
}

/// One leg's executed samples decimated to about `spacing_m` in the horizontal: the first
/// sample, every sample at least `spacing_m` from the last kept one, and the last sample.
fn leg_track(samples: &[armsp_orpp::PathSample], spacing_m: f64) -> Vec<(f64, f64, f64)> {
    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
    let n = samples.len();
    for (i, p) in samples.iter().enumerate() {
        let far = pts
            .last()
            .is_none_or(|q| ((p.x - q.0).powi(2) + (p.y - q.1).powi(2)).sqrt() >= spacing_m);
        if far || i + 1 == n {
            pts.push((p.x, p.y, p.z));
        }
    }
    pts
}

/// The flown track of the whole mission (local x, y, depth): every leg's samples decimated to
/// about `spacing_m` (its first and last kept), a leg's first point dropped where it repeats
/// the previous leg's last.
pub fn flown_track(log: &MissionLog, spacing_m: f64) -> Vec<(f64, f64, f64)> {
    let mut points: Vec<(f64, f64, f64)> = Vec::new();
    for l in &log.legs {
        for p in leg_track(&l.execution.samples, spacing_m) {
            let repeat = points.last().is_some_and(|q| {
                (q.0 - p.0).abs() < 1e-9 && (q.1 - p.1).abs() < 1e-9 && (q.2 - p.2).abs() < 1e-9
            });
            if !repeat {
                points.push(p);
            }
        }
    }
    points
}

/// The QGC plan document of `points` (local x, y, depth), home at the first.
fn qgc_document(points: &[(f64, f64, f64)], geo: &GeoReference, speed_mps: f64) -> Value {
    let home_ll = points.first().map(|p| geo.to_latlon(p.0, p.1));
    let items: Vec<Value> = points
        .iter()
        .enumerate()
        .map(|(k, &(x, y, z))| {
            let g = geo.to_latlon(x, y);
            json!({
                "type": "SimpleItem",
                "autoContinue": true,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                "params": [0, 0, 0, null, g.lat, g.lon, -z],
                "AMSLAltAboveTerrain": null,
                "Altitude": -z,
                "AltitudeMode": 1
            })
        })
        .collect();
    json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT,
            "vehicleType": VEHICLE_SUBMARINE,
            "cruiseSpeed": speed_mps,
            "hoverSpeed": speed_mps,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": home_ll.map_or(json!([0.0, 0.0, 0.0]), |g| json!([g.lat, g.lon, 0.0])),
            "items": items
        },
        "geoFence": {"version": 2, "circles": [], "polygons": []},
        "rallyPoints": {"version": 2, "points": []}
    })
}

/// Longest timeout an IMC `Goto` can carry (`uint16_t` seconds).
const IMC_TIMEOUT_MAX_S: f64 = 65_535.0;

/// An IMC `PlanSpecification` of the flown track, in the JSON form of IMC messages (each
/// message an object with its `abbrev` and its fields; inline messages nested, message lists
/// as arrays, enumerations by their IMC names), as LSTS Neptus and DUNE exchange plans.
///
/// One `Goto` per point of [`flown_track`] (latitude and longitude in radians, WGS-84; `z` the
/// depth with `z_units = DEPTH`; `speed` in `METERS_PS`; roll, pitch and yaw −1, not
/// controlled), chained by `ManeuverIsDone` transitions. Each `Goto`'s `timeout` is three
/// times the straight-line time to its point at `speed_mps` plus 60 s, capped at the field's
/// 65 535 s. The message header (source, destination, time stamp) is the sender's to fill.
pub fn imc_plan(log: &MissionLog, geo: &GeoReference, speed_mps: f64, spacing_m: f64) -> Value {
    let points = flown_track(log, spacing_m);
    let width = points.len().max(1).to_string().len();
    let id = |k: usize| format!("goto{:0width$}", k + 1);
    let maneuvers: Vec<Value> = points
        .iter()
        .enumerate()
        .map(|(k, &(x, y, z))| {
            let g = geo.to_latlon(x, y);
            let from = if k == 0 { (x, y, z) } else { points[k - 1] };
            let dist = ((x - from.0).powi(2) + (y - from.1).powi(2) + (z - from.2).powi(2)).sqrt();
            let timeout = (3.0 * dist / speed_mps.max(1e-9) + 60.0)
                .ceil()
                .min(IMC_TIMEOUT_MAX_S);
            json!({
                "abbrev": "PlanManeuver",
                "maneuver_id": id(k),
                "data": {
                    "abbrev": "Goto",
                    "timeout": timeout as u64,
                    "lat": g.lat.to_radians(),
                    "lon": g.lon.to_radians(),
                    "z": round_to(z, 3),
                    "z_units": "DEPTH",
                    "speed": speed_mps,
                    "speed_units": "METERS_PS",
                    "roll": -1.0,
                    "pitch": -1.0,
                    "yaw": -1.0,
                    "custom": ""
                },
                "start_actions": [],
                "end_actions": []
            })
        })
        .collect();
    let transitions: Vec<Value> = (1..points.len())
        .map(|k| {
            json!({
                "abbrev": "PlanTransition",
                "source_man": id(k - 1),
                "dest_man": id(k),
                "conditions": "ManeuverIsDone",
                "actions": []
            })
        })
        .collect();
    json!({
        "abbrev": "PlanSpecification",
        "plan_id": format!("armsp-{}-{}-seed{}", log.tar, log.orpp, log.seed),
        "description": format!(
            "ARMSP-rs mission: TAR {}, ORPP {}, seed {}; the flown track every {spacing_m} m",
            log.tar, log.orpp, log.seed
        ),
        "vnamespace": "",
        "variables": [],
        "start_man_id": if points.is_empty() { String::new() } else { id(0) },
        "maneuvers": maneuvers,
        "transitions": transitions,
        "start_actions": [],
        "end_actions": []
    })
}

/// The MOOS-IvP `WPT_UPDATE` of every mission route the Synchron planned, as a `uTimerScript`
/// block that posts each at its mission time: `points=` the route's waypoints from the one
/// where it was planned to the destination (local x, y, metres; the frame of
/// [`moos_snippet`]), `speed=` the vehicle's. They are meant for a `BHV_Waypoint` with
/// `updates = WPT_UPDATE` (the block's header shows one, starting on the first route).
pub fn moos_wpt_updates(log: &MissionLog, net: &Network, speed_mps: f64) -> String {
    let points = |route: &[i64]| -> String {
        route
            .iter()
            .filter_map(|id| net.index_of(*id))
            .map(|i| {
                let p = net.node(i).position;
                format!("{:.1},{:.1}", p.x, p.y)
            })
            .collect::<Vec<_>>()
            .join(":")
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// ARMSP-rs mission: TAR {} / ORPP {}, seed {}. The WPT_UPDATE of each mission route,\n\
         // posted at its mission time (s from launch). For a waypoint behaviour such as:\n\
         //\n\
         //   Behavior = BHV_Waypoint\n\
         //   {{\n\
         //     name    = route\n\
         //     updates = WPT_UPDATE\n\
         //     speed   = {speed_mps}\n\
         //     points  = {}\n\
         //   }}\n",
        log.tar,
        log.orpp,
        log.seed,
        log.routes
            .first()
            .map(|r| points(&r.route))
            .unwrap_or_default()
    );
    let _ = writeln!(
        s,
        "ProcessConfig = uTimerScript\n{{\n  AppTick = 4\n  CommsTick = 4"
    );
    for r in &log.routes {
        let _ = writeln!(
            s,
            "  // {:.1} s: {} (planned {:.0} s, weight {:.1})\n  event = var=WPT_UPDATE, val=\"points={} # speed={speed_mps}\", time={:.1}",
            r.t_s,
            r.reason,
            r.planned_time_s,
            r.weight,
            points(&r.route),
            r.t_s
        );
    }
    let _ = writeln!(s, "}}");
    s
}

/// A MOOS-IvP behaviour file: one `BHV_Waypoint` per leg (the executed path in local x, y,
/// decimated to about `spacing_m`) chained by the `ARMSP_LEG` variable, with a
/// `BHV_ConstantDepth` holding the leg's target depth.
///
/// Behaviour names carry the leg index zero-padded to the width of the mission's leg count
/// ([`moos_leg_tag`]): the helm (`pHelmIvP`) refuses a behaviour set in which one name begins
/// with another (`depth_1` and `depth_10` put it in MALCONFIG), and names of one width
/// cannot be prefixes of one another.
pub fn moos_bhv(log: &MissionLog, speed_mps: f64, spacing_m: f64) -> String {
    let mut s = String::new();
    let legs = log.legs.len();
    let _ = writeln!(
        s,
        "// ARMSP-rs mission: TAR {} / ORPP {}, seed {}. Local frame: x east, y north (m) from the chart's south-west corner.",
        log.tar, log.orpp, log.seed
    );
    let _ = writeln!(s, "initialize DEPLOY = false\ninitialize ARMSP_LEG = 0\n");
    for (k, l) in log.legs.iter().enumerate() {
        let pts = leg_track(&l.execution.samples, spacing_m);
        let Some(&(_, _, depth)) = pts.last() else {
            continue;
        };
        let points: Vec<String> = pts
            .iter()
            .map(|(x, y, _)| format!("{x:.1},{y:.1}"))
            .collect();
        let tag = moos_leg_tag(k, legs);
        let _ = writeln!(
            s,
            "Behavior = BHV_Waypoint\n{{\n  name      = leg_{tag}_{}_{}\n  pwt       = 100\n  condition = DEPLOY = true\n  condition = ARMSP_LEG = {k}\n  endflag   = ARMSP_LEG = {}\n  speed     = {speed_mps}\n  capture_radius = 5\n  slip_radius    = 15\n  points    = {}\n}}\n",
            l.from,
            l.to,
            k + 1,
            points.join(":")
        );
        let _ = writeln!(
            s,
            "Behavior = BHV_ConstantDepth\n{{\n  name      = depth_{tag}\n  pwt       = 100\n  condition = DEPLOY = true\n  condition = ARMSP_LEG = {k}\n  depth     = {depth:.1}\n}}\n"
        );
    }
    s
}

/// The MOOS mission-file settings that go with [`moos_bhv`]: the community, the local frame's
/// origin (`LatOrigin`/`LongOrigin`: the chart's south-west corner, where the behaviours' x, y
/// are 0, 0; MOOS projects around it, which matches the chart's frame to within its own
/// projection's error over the chart) and a `pHelmIvP` block that loads `bhv_file` with
/// course, speed and depth domains.
pub fn moos_snippet(geo: &GeoReference, bhv_file: &str, max_speed_mps: f64) -> String {
    format!(
        "// ARMSP-rs: MOOS settings for {bhv_file} (local x east, y north in metres from this origin,\n\
         // the chart's south-west corner). Merge into the vehicle's .moos file.\n\
         ServerHost = localhost\nServerPort = 9000\nCommunity  = armsp\n\
         LatOrigin  = {:.7}\nLongOrigin = {:.7}\n\n\
         ProcessConfig = pHelmIvP\n{{\n  AppTick   = 4\n  CommsTick = 4\n  behaviors = {bhv_file}\n  \
         domain    = course:0:359:360\n  domain    = speed:0:{:.1}:{}\n  domain    = depth:0:200:201\n}}\n",
        geo.south_west_lat,
        geo.south_west_lon,
        max_speed_mps,
        (max_speed_mps * 10.0).round() as usize + 1
    )
}

/// Leg `k` of a mission of `legs` legs as it appears in behaviour names: zero-padded to the
/// number of digits of the last index, so that `leg_01_…` and `leg_11_…` (or `depth_01` and
/// `depth_11`) never begin with one another.
pub fn moos_leg_tag(k: usize, legs: usize) -> String {
    let width = legs.saturating_sub(1).max(1).to_string().len();
    format!("{k:0width$}")
}

/// `x` rounded to `decimals` decimal places.
fn round_to(x: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    (x * k).round() / k
}

/// The compass heading, degrees clockwise from north in `[0, 360)`, of a maths angle `psi`
/// (radians, counter-clockwise from east, the local frame's yaw).
pub fn compass_heading_deg(psi: f64) -> f64 {
    (90.0 - psi.to_degrees()).rem_euclid(360.0)
}

/// CSV of every executed sample: mission time, leg, local position (`x_m` east and `y_m` north
/// of the chart's south-west corner, `depth_m` positive down), lat/lon, body velocities,
/// attitude (`psi_deg` the maths yaw, counter-clockwise from east; `theta_deg` pitch) and the
/// compass heading (`heading_deg`, clockwise from north).
pub fn samples_csv(log: &MissionLog, geo: Option<&GeoReference>) -> String {
    let mut s = String::from(
        "t_mission_s,leg,from,to,x_m,y_m,depth_m,lat,lon,u_mps,v_mps,w_mps,psi_deg,theta_deg,heading_deg\n",
    );
    for (k, l) in log.legs.iter().enumerate() {
        for p in &l.execution.samples {
            let (lat, lon) = geo.map_or((f64::NAN, f64::NAN), |g| {
                let q = g.to_latlon(p.x, p.y);
                (q.lat, q.lon)
            });
            let _ = writeln!(
                s,
                "{:.3},{k},{},{},{:.3},{:.3},{:.3},{:.8},{:.8},{:.4},{:.4},{:.4},{:.3},{:.3},{:.3}",
                l.t_start_s + p.t,
                l.from,
                l.to,
                p.x,
                p.y,
                p.z,
                lat,
                lon,
                p.u,
                p.v,
                p.w,
                p.psi.to_degrees(),
                p.theta.to_degrees(),
                compass_heading_deg(p.psi)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{LegRecord, MissionSummary};
    use armsp_orpp::{ExecutedLeg, PathSample};

    fn sample(x: f64, y: f64) -> PathSample {
        PathSample {
            t: 0.0,
            x,
            y,
            z: 10.0,
            u: 2.5,
            v: 0.0,
            w: 0.0,
            psi: 0.0,
            theta: 0.0,
            psi_rate: 0.0,
        }
    }

    /// A mission of `n` legs along a line, each leg 100 m east of the last.
    fn mission(n: usize) -> MissionLog {
        let legs = (0..n)
            .map(|k| {
                let x0 = 100.0 * k as f64;
                LegRecord {
                    from: k as i64,
                    to: k as i64 + 1,
                    t_start_s: 40.0 * k as f64,
                    path_time_s: 40.0,
                    task_time_s: 0.0,
                    actual_time_s: 40.0,
                    expected_time_s: 40.0,
                    preplanned: false,
                    route: 0,
                    oracle_time_s: None,
                    execution: ExecutedLeg {
                        feasible: true,
                        reached: true,
                        samples: vec![sample(x0, 0.0), sample(x0 + 100.0, 0.0)],
                        ..ExecutedLeg::not_flown("")
                    },
                }
            })
            .collect();
        MissionLog {
            summary: MissionSummary::default(),
            tar: "pso".into(),
            orpp: "de".into(),
            seed: 1,
            routes: Vec::new(),
            legs,
            faults: Vec::new(),
        }
    }

    fn behaviour_names(bhv: &str) -> Vec<String> {
        bhv.lines()
            .filter_map(|l| l.trim_start().strip_prefix("name"))
            .map(|rest| rest.trim_start().trim_start_matches('=').trim().to_string())
            .collect()
    }

    #[test]
    fn no_behaviour_name_begins_with_another() {
        for n in [1, 9, 10, 11, 120] {
            let names = behaviour_names(&moos_bhv(&mission(n), 2.5, 50.0));
            assert_eq!(
                names.len(),
                2 * n,
                "a waypoint and a depth behaviour per leg"
            );
            for (i, a) in names.iter().enumerate() {
                for (j, b) in names.iter().enumerate() {
                    assert!(
                        i == j || !b.starts_with(a.as_str()),
                        "{n} legs: `{b}` begins with `{a}` (pHelmIvP refuses the set)"
                    );
                }
            }
        }
    }

    #[test]
    fn leg_tags_are_padded_to_the_last_index() {
        assert_eq!(moos_leg_tag(0, 1), "0");
        assert_eq!(moos_leg_tag(3, 10), "3");
        assert_eq!(moos_leg_tag(3, 11), "03");
        assert_eq!(moos_leg_tag(10, 11), "10");
        assert_eq!(moos_leg_tag(7, 120), "007");
    }
}
