//! The ORPP sees a current-driven obstacle drift through the current it knows
//! (`World::sense_obstacles`, docs/MODEL.md "predicting a drifting obstacle").
#![allow(clippy::unwrap_used)]

use armsp_environment::obstacles::ObstacleKind;
use armsp_orpp::scenario::ScenarioWorld;

mod common;
use common::scenario;

/// In scenario 4's worlds (one current-driven obstacle among quasi-static and moving ones),
/// what the planner senses carries a drift for the current-driven obstacle alone, and that
/// drift predicts its centre ten minutes ahead closer than the straight line of its sensed
/// velocity does.
#[test]
fn the_planner_predicts_a_drifting_obstacle_through_the_current_it_senses() {
    let file = scenario(4);
    let (mut drift_err, mut line_err, mut n) = (0.0, 0.0, 0usize);
    for seed in 1..=12 {
        let world = ScenarioWorld::build(&file, seed).unwrap();
        let w = world.world();
        let drifting: Vec<usize> = world
            .obstacles
            .obstacles()
            .iter()
            .filter(|o| o.kind == ObstacleKind::CurrentDriven)
            .map(|o| o.id)
            .collect();
        assert_eq!(drifting.len(), 1);
        for k in 0..8 {
            let t = 13.0 + 211.0 * f64::from(k);
            let at = world.obstacles.true_state(drifting[0], t).centre;
            let sensed = w.sense_obstacles(&at, t);
            for e in &sensed {
                assert_eq!(
                    e.drift.is_some(),
                    e.kind == ObstacleKind::CurrentDriven,
                    "{e:?}"
                );
            }
            let e = sensed.iter().find(|e| e.id == drifting[0]).unwrap();
            let mut line = e.clone();
            line.drift = None;
            let truth = world.obstacles.true_state(e.id, t + 600.0).centre;
            drift_err += (e.centre_at(t + 600.0) - truth).norm();
            line_err += (line.centre_at(t + 600.0) - truth).norm();
            n += 1;
        }
    }
    assert_eq!(n, 96);
    assert!(
        drift_err < line_err,
        "mean error {} against {} m",
        drift_err / 96.0,
        line_err / 96.0
    );
}
