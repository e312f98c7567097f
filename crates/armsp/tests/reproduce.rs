//! `armsp reproduce`: chapter 3 on a few networks, the report and figures it writes, and the
//! chapters it does not run yet named as such.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use armsp::progress::Progress;
use armsp::reproduce::ch3::{self, PRESETS, Settings};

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

fn armsp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_armsp"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn chapters_not_reproduced_yet_are_named_not_faked() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = armsp(&["reproduce", "--only", "ch4", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not reproduced by `armsp reproduce` yet") && err.contains("orpp_study"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is written");
    let o = armsp(&["reproduce", "--only", "ch9", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed: ch3, ch4, ch5"));
    let o = armsp(&[
        "reproduce",
        "--pictures",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pictures none"));
}
