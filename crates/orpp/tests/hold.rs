//! An obstacle that sits on the leg's target (the mechanism behind most collisions of the
//! chapter-5 missions, docs/reliability.md): the vehicle holds station outside its predicted
//! boundary, then turns back to the leg's start; without holds it flies into the obstacle.
#![allow(clippy::unwrap_used)]

use armsp_environment::Vec3;
use armsp_environment::current::{CurrentConfig, CurrentModel};
use armsp_environment::map::TerrainMap;
use armsp_environment::obstacles::{ObstacleConfig, ObstacleField, ObstacleKind};
use armsp_orpp::{
    ExecutedLeg, Faults, LegRequest, OrppAlgorithm, OrppConfig, Refuge, World, execute_leg,
};

fn fly(hold_max_s: f64) -> ExecutedLeg {
    fly_on_target(hold_max_s, false)
}

/// The leg of [`fly`], `way_round` telling it whether the mission could go round its edge.
fn fly_on_target(hold_max_s: f64, way_round: bool) -> ExecutedLeg {
    // A quasi-static obstacle of radius 80 m whose centre is 30 m from the target; the start
    // is out of sonar range, so the first plan is the straight leg.
    let cfg = OrppConfig {
        hold_max_s,
        ..OrppConfig::default()
    };
    fly_past(
        &cfg,
        (
            ObstacleKind::QuasiStatic,
            80.0,
            Vec3::new(2530.0, 1000.0, 20.0),
        ),
        Vec3::new(300.0, 1000.0, 20.0),
        way_round,
    )
}

/// Flies from `start` to (2500, 1000, 20) in still water past one obstacle that stays where
/// it is placed, on open water.
fn fly_past(
    cfg: &OrppConfig,
    obstacle: (ObstacleKind, f64, Vec3),
    start: Vec3,
    way_round: bool,
) -> ExecutedLeg {
    let map = TerrainMap::from_values(300, 200, 10.0, vec![1.0; 300 * 200]).unwrap();
    fly_past_on(&map, cfg, obstacle, start, way_round, Vec::new())
}

/// [`fly_past`] on `map`, a turn back offered `refuges`.
fn fly_past_on(
    map: &TerrainMap,
    cfg: &OrppConfig,
    obstacle: (ObstacleKind, f64, Vec3),
    start: Vec3,
    way_round: bool,
    refuges: Vec<Refuge>,
) -> ExecutedLeg {
    let mask = map.coast_mask(0.0);
    let still = CurrentConfig {
        vortices: 0,
        ..CurrentConfig::default()
    };
    let current = CurrentModel::new(&still, map.width_m(), map.height_m(), 1).unwrap();
    let (kind, radius, centre) = obstacle;
    let obstacles = ObstacleField::scripted(
        &ObstacleConfig::default(),
        1,
        vec![(kind, radius, vec![centre])],
    )
    .unwrap();
    let world = World {
        map,
        mask: &mask,
        current: &current,
        obstacles: &obstacles,
        faults: Faults::NONE,
    };
    execute_leg(
        &world,
        cfg,
        LegRequest {
            start,
            target: Vec3::new(2500.0, 1000.0, 20.0),
            t_start: 0.0,
            seed: 3,
            initial: None,
            deadline_s: None,
            way_round,
            refuges,
        },
        &armsp_orpp::planner::factory(OrppAlgorithm::De, cfg),
    )
    .unwrap()
}

#[test]
fn the_vehicle_holds_off_an_obstacle_on_its_target_then_turns_back() {
    let leg = fly(300.0);
    assert_eq!(leg.collisions, 0, "{:?}", leg.contacts);
    assert!(!leg.holds.is_empty(), "it held station");
    let held: f64 = leg.holds.iter().map(|h| h.to_s - h.from_s).sum();
    assert!(held <= 300.0 + 1e-9, "held {held} s");
    assert!(leg.holds.iter().all(|h| h.obstacles == vec![0]));
    let back = leg.returned.as_ref().expect("it turned back");
    assert_eq!(back.blocking, vec![0]);
    assert!(back.target_covered, "the obstacle sits on the target");
    assert!(!leg.reached);
    assert!(leg.reason.as_deref().unwrap().contains("turned back"));
    // It ended where the leg began, and never came inside the obstacle's sphere.
    let end = leg.samples.last().unwrap();
    assert!((Vec3::new(end.x, end.y, end.z) - Vec3::new(300.0, 1000.0, 20.0)).norm() < 1e-6);
    let closest = leg
        .samples
        .iter()
        .map(|s| (Vec3::new(s.x, s.y, s.z) - Vec3::new(2530.0, 1000.0, 20.0)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 80.0, "closest approach {closest} m");
}

/// A quasi-static obstacle of radius 150 m that fills a 300 m wide channel 600 m before the
/// target (sensed 400 m into the leg): it never leaves. When the mission has a way round, the
/// vehicle turns back as soon as it finds it across the way (no hold, long before the leg's
/// time is overrun) rather than fly on and hold in vain; without one it flies on and holds.
#[test]
fn an_obstacle_that_stays_across_the_way_turns_the_vehicle_back_at_once() {
    let mut v = vec![0.0f32; 300 * 200];
    for row in 85..115 {
        v[row * 300..(row + 1) * 300].fill(1.0);
    }
    let channel = TerrainMap::from_values(300, 200, 10.0, v).unwrap();
    let fly = |way_round| {
        fly_past_on(
            &channel,
            &OrppConfig::default(),
            (
                ObstacleKind::QuasiStatic,
                150.0,
                Vec3::new(1900.0, 1000.0, 20.0),
            ),
            Vec3::new(300.0, 1000.0, 20.0),
            way_round,
            Vec::new(),
        )
    };
    let (held, leg) = (fly(false), fly(true));
    for l in [&held, &leg] {
        assert_eq!(l.collisions, 0, "{:?}", l.contacts);
        assert!(l.plans[0].eval.feasible, "the first plan is clear");
        assert!(l.returned.as_ref().is_some_and(|b| b.blocking == vec![0]));
    }
    assert!(!held.holds.is_empty(), "without a way round it holds");
    assert!(
        !leg.returned.as_ref().unwrap().target_covered,
        "600 m short of the target"
    );
    assert!(leg.holds.is_empty(), "{:?}", leg.holds);
    // It turned back at the first update that found the way blocked.
    let blocked = leg.plans[1..]
        .iter()
        .find(|p| !p.adopted && p.eval.violations.obstacle > 0.0)
        .unwrap();
    let back = leg.returned.as_ref().unwrap();
    assert!(
        (back.at_s - blocked.t_s).abs() < 1e-9,
        "{} {}",
        back.at_s,
        blocked.t_s
    );
    let held_back = held.returned.as_ref().unwrap();
    assert!(
        back.at_s + 300.0 < held_back.at_s,
        "{} {}",
        back.at_s,
        held_back.at_s
    );
    assert!(
        leg.time_s + 300.0 < held.time_s,
        "{} {}",
        leg.time_s,
        held.time_s
    );
}

#[test]
fn without_holds_the_vehicle_flies_into_it_and_the_contact_is_recorded() {
    let leg = fly(0.0);
    assert!(leg.holds.is_empty() && leg.returned.is_none());
    assert!(leg.reached && leg.collisions > 0);
    let c = &leg.contacts[0];
    assert_eq!((c.obstacle, c.kind), (0, ObstacleKind::QuasiStatic));
    assert!(c.depth_m > 0.0 && c.depth_m <= 80.0);
    // As before holds existed: once the obstacle was in sonar range, no feasible path
    // reached the target, and the vehicle took paths that entered the predicted boundary less
    // (escapes) — into the obstacle. The path in force predicted it within the sonar's noise.
    let (pred, boundary) = c.predicted.unwrap();
    let off = (Vec3::from(pred) - Vec3::from(c.true_centre)).norm();
    assert!(off < 30.0 && boundary > 80.0, "{off} {boundary}");
    assert!(c.path_planned_at_s > 0.0 && c.replans_before > 0);
    assert!(leg.plans[1..].iter().any(|p| p.adopted && !p.eval.feasible));
}

/// A moving obstacle 120 m beyond the target, sensed at the start 900 m away: its boundary
/// predicted for the arrival (grown by the random walk over ~6 minutes) covers the target, so
/// no first plan is feasible; predicted two updates ahead it does not.
fn fly_towards_a_distant_conflict(hold_horizon_s: f64) -> ExecutedLeg {
    let cfg = OrppConfig {
        hold_horizon_s,
        ..OrppConfig::default()
    };
    fly_past(
        &cfg,
        (ObstacleKind::Moving, 40.0, Vec3::new(2620.0, 1000.0, 20.0)),
        Vec3::new(1600.0, 1000.0, 20.0),
        true,
    )
}

#[test]
fn a_conflict_predicted_past_the_hold_horizon_is_flown_towards_and_resolved_on_the_way() {
    let leg = fly_towards_a_distant_conflict(120.0);
    let first = &leg.plans[0];
    assert!(!first.eval.feasible && first.eval.violations.obstacle > 0.0);
    assert!(first.adopted, "the first plan is flown");
    assert!(leg.reached && leg.returned.is_none(), "{:?}", leg.reason);
    assert_eq!(leg.collisions, 0, "{:?}", leg.contacts);
    assert!(leg.true_violations.none(), "{:?}", leg.true_violations);
    // The conflict cleared as the vehicle closed in (the boundary predicted for a nearer
    // arrival is smaller): it never had to stop, and no path after the first was needed.
    assert!(leg.holds.is_empty(), "{:?}", leg.holds);
    assert!(leg.plans[1..].iter().all(|p| !p.adopted));
}

#[test]
fn with_every_conflict_counted_at_once_the_same_leg_is_not_flown() {
    let leg = fly_towards_a_distant_conflict(86_400.0);
    assert!(!leg.reached && !leg.feasible && leg.plans.len() == 1);
    assert!(!leg.plans[0].adopted);
}

/// The leg of [`fly`] (an obstacle on the target, held off, then turned back) offered two
/// refuges: its start, 2200 m behind, and a waypoint 400 m past the target, off to the side.
/// The turn back plans a way to each and takes the one whose way there plus what the mission
/// needs from there is least: the waypoint past the target when both need the same, the start
/// when the waypoint's way home is an hour longer.
#[test]
fn a_turn_back_takes_the_refuge_it_reaches_and_leaves_soonest() {
    let map = TerrainMap::from_values(300, 200, 10.0, vec![1.0; 300 * 200]).unwrap();
    let start = Vec3::new(300.0, 1000.0, 20.0);
    let beyond = Vec3::new(2700.0, 1350.0, 20.0);
    let fly = |then_beyond: f64| {
        fly_past_on(
            &map,
            &OrppConfig::default(),
            (
                ObstacleKind::QuasiStatic,
                80.0,
                Vec3::new(2530.0, 1000.0, 20.0),
            ),
            start,
            false,
            vec![
                Refuge {
                    position: start,
                    then_s: 0.0,
                },
                Refuge {
                    position: beyond,
                    then_s: then_beyond,
                },
            ],
        )
    };
    let end = |l: &ExecutedLeg| {
        let e = l.samples.last().unwrap();
        Vec3::new(e.x, e.y, e.z)
    };
    let near = fly(0.0);
    assert_eq!(near.collisions, 0, "{:?}", near.contacts);
    let back = near.returned.as_ref().expect("it turned back");
    assert_eq!(back.refuge, Some(1));
    assert!(!near.reached);
    assert!((end(&near) - beyond).norm() < 1e-6, "{:?}", end(&near));
    // Both refuges were planned for at the turn, one way taken.
    let returns: Vec<_> = near
        .plans
        .iter()
        .filter(|p| p.kind == armsp_orpp::PlanKind::Return)
        .collect();
    assert_eq!(returns.len(), 2);
    assert_eq!(returns.iter().filter(|p| p.adopted).count(), 1);
    // The way home from the waypoint an hour longer: back to the start, as without refuges.
    let far = fly(3600.0);
    assert_eq!(far.returned.as_ref().unwrap().refuge, Some(0));
    assert!((end(&far) - start).norm() < 1e-6, "{:?}", end(&far));
    let alone = fly_on_target(300.0, false);
    assert!((end(&alone) - start).norm() < 1e-6);
    assert_eq!(alone.returned.as_ref().unwrap().refuge, None);
    // Nearer than going back: the leg flown to the waypoint took less time.
    assert!(near.time_s < far.time_s, "{} {}", near.time_s, far.time_s);
}
