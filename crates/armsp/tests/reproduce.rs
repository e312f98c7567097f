//! `armsp reproduce`: each chapter on small settings, the report and figures it makes, and
//! bad arguments named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp::progress::Progress;
use armsp::reproduce::ch3::{self, PRESETS, Settings};
use armsp::reproduce::{ch4, ch5};

mod common;
use common::cli;

fn small() -> Settings {
    Settings {
        runs: 3,
        sizes: vec![30, 40],
        networks_per_size: 1,
        seed: 5,
    }
}

#[test]
fn chapter_3_plans_every_network_under_both_presets_and_reports_it() {
    let s = small();
    let c = ch3::run(&s, &Progress::hidden()).unwrap();
    assert_eq!(c.rows.len(), 3 * 2 * 4, "runs × presets × algorithms");
    for r in &c.rows {
        assert!((30..=50).contains(&r.waypoints));
        assert!(r.cpu_s >= 0.0 && r.route_time_s > 0.0 && r.cost.is_finite());
        assert!(r.violation >= 0.0);
    }
    // The presets are different planners: on the same networks they do not all agree.
    let key = |p: &str| -> Vec<(usize, String, u64)> {
        c.rows
            .iter()
            .filter(|r| r.preset == p)
            .map(|r| (r.run, r.algorithm.to_string(), r.weight.to_bits()))
            .collect()
    };
    assert_ne!(key(PRESETS[0]), key(PRESETS[1]));
    // Our preset (budget-aware decoder, route improvement) optimises (3-5) at least as well
    // on average as the thesis as written.
    let mean = |p: &str| {
        let v: Vec<f64> = c
            .rows
            .iter()
            .filter(|r| r.preset == p)
            .map(|r| r.cost)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(
        mean("ours") <= mean("thesis") + 1e-12,
        "{} {}",
        mean("ours"),
        mean("thesis")
    );
    // Figure 3.4: one row per size, preset and algorithm, with the 100 iterations' best costs
    // never rising.
    assert_eq!(c.sizes.len(), 2 * 2 * 4);
    for r in &c.sizes {
        assert_eq!(
            r.best_cost.len(),
            101,
            "initial population + 100 iterations"
        );
        assert!(
            r.best_cost.windows(2).all(|w| w[1] <= w[0] + 1e-12),
            "{r:?}"
        );
    }
    let md = c.markdown();
    for needle in [
        "Table 3.1",
        "ga, pso, bbo, aco",
        "fig-3.5.png",
        "thesis preset",
        "0.57 and 0.62",
    ] {
        assert!(md.contains(needle), "report lacks `{needle}`");
    }
    let figs: Vec<String> = c.figures().into_iter().map(|f| f.0).collect();
    assert_eq!(figs, ["fig-3.4", "fig-3.5", "fig-3.6", "fig-3.7"]);
    assert_eq!(c.csv().lines().count(), 1 + c.rows.len());
    // The same seed gives the same rows (CPU aside), whatever else ran.
    let again = ch3::run(&s, &Progress::hidden()).unwrap();
    let strip = |c: &ch3::Ch3| -> Vec<String> {
        c.rows
            .iter()
            .map(|r| {
                format!(
                    "{} {} {} {} {}",
                    r.run, r.preset, r.algorithm, r.weight, r.route_time_s
                )
            })
            .collect()
    };
    assert_eq!(strip(&c), strip(&again));
}

#[test]
fn bad_reproduce_arguments_are_named_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = cli(&["reproduce", "--only", "ch9", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed: ch3, ch4, ch5"));
    assert!(!out.exists(), "nothing is written");
    let o = cli(&[
        "reproduce",
        "--pictures",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pictures none"));
}

#[test]
fn chapter_4_flies_every_scenario_and_draws_the_thesis_figures() {
    let c = ch4::run(&ch4::Settings { seeds: vec![2] }, &Progress::hidden()).unwrap();
    assert_eq!(c.runs.len(), 4 * 4, "scenarios × algorithms");
    for r in &c.runs {
        assert_eq!(
            r.best_cost.len(),
            101,
            "the thesis's 100 iterations and the start"
        );
        assert_eq!(r.best_collision.len(), 101);
        assert!(r.best_cost.windows(2).all(|w| w[1] <= w[0]), "{r:?}");
        assert!(r.best_collision.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!(r.path_time_s > 0.0 || !r.feasible);
        // Figure 4.17's states are watched on scenario 4 only, after every iteration, and
        // each band holds its mean.
        if r.scenario == 4 {
            assert_eq!(r.best_states.len(), 101);
            for b in r.best_states.iter().flatten() {
                assert!(b.lo <= b.mean && b.mean <= b.hi && b.lo >= 0.0, "{b:?}");
            }
        } else {
            assert!(r.best_states.is_empty());
        }
    }
    // A best path without collision costs less than any with one (the infeasibility offset).
    for r in &c.runs {
        if let (Some(&last), Some(&first)) = (r.best_collision.last(), r.best_collision.first())
            && first > 0.0
        {
            assert!(last <= first);
        }
    }
    let names: Vec<String> = c.figures().unwrap().into_iter().map(|f| f.0).collect();
    for n in [
        "fig-4.7", "fig-4.8", "fig-4.9", "fig-4.10", "fig-4.11", "fig-4.12", "fig-4.13",
        "fig-4.14", "fig-4.15", "fig-4.16", "fig-4.17",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
    let md = c.markdown();
    assert!(md.contains("FA best in cost and violation") && md.contains("fig-4.15.png"));
}

#[test]
fn chapter_5_flies_both_experiments_as_the_monte_carlo_does() {
    let s = ch5::Settings {
        exp1_runs: 1,
        exp2_runs: 1,
        seed: 3,
    };
    let c = ch5::run(&s, &Progress::hidden()).unwrap();
    assert_eq!(c.exp1.rows.len(), 1);
    assert_eq!(
        (c.exp1.rows[0].tar.as_str(), c.exp1.rows[0].orpp.as_str()),
        ("de", "fa")
    );
    assert_eq!(c.exp1.rows[0].budget_s, 7200.0);
    let mut pairs: Vec<(String, String)> = c
        .exp2
        .rows
        .iter()
        .map(|r| (r.tar.clone(), r.orpp.clone()))
        .collect();
    pairs.sort();
    pairs.dedup();
    assert_eq!(pairs.len(), 16, "every TAR × ORPP pair once");
    assert!(c.exp2.rows.iter().all(|r| r.budget_s == 10_800.0));
    let names: Vec<String> = c.figures().into_iter().map(|f| f.0).collect();
    assert_eq!(
        names,
        [
            "fig-5.6", "fig-5.7", "fig-5.8", "fig-5.9", "fig-5.10", "fig-5.11", "fig-5.12",
            "fig-5.13", "fig-5.14", "fig-5.15", "fig-5.16", "fig-5.17"
        ]
    );
    // Figure 5.10's mission is experiment 1's first, flown again: the same mission.
    let (m, row) = (&c.first_mission.1, &c.exp1.rows[0]);
    assert_eq!(
        (m.weight, m.residual_time_s, m.mission_replans),
        (row.weight, row.residual_time_s, row.mission_replans)
    );
    // The same-world missions: as many as experiment 1's, the first of them that mission too.
    assert_eq!(c.same_world.len(), 1);
    let w = &c.same_world[0];
    assert_eq!(
        (w.weight, w.residual_time_s),
        (row.weight, row.residual_time_s)
    );
    let md = c.markdown();
    assert!(md.contains("almost between 4.5 to 7") && md.contains("no failure has occurred"));
}
