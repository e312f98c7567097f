//! Monte Carlo shards merge to the single-machine result; cluster environment variables pick
//! the slice.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use armsp::config::ArmspConfig;
use armsp::montecarlo::{self, McMeta, McResult, RunRow};
use armsp::progress::Progress;

const SMALL: &str = r#"
[map]
chart = "builtin:hook-passage-10km"
window = [600, 600, 300, 300]
[current]
vortices = 12
max_speed_mps = 0.4
[obstacles]
quasi_static = 1
moving = 1
current_driven = 0
[network]
waypoints_min = 7
waypoints_max = 8
tasks = 3
budget_s = 3000.0
min_separation_m = 200.0
[tar]
iterations = 20
[orpp]
iterations = 20
replan_iterations = 8
plan_population = 24
replan_population = 12
[orpp.de]
population = 24
[orpp.pso]
population = 24
[mission]
concurrent = false
"#;

fn untimed(r: &McResult) -> Vec<RunRow> {
    r.rows
        .iter()
        .map(|x| RunRow {
            cost_total: 0.0,
            cpu_tar_s: 0.0,
            cpu_orpp_s: 0.0,
            wall_s: 0.0,
            legs: x
                .legs
                .iter()
                .map(|l| montecarlo::LegRow {
                    cpu_s: 0.0,
                    ..l.clone()
                })
                .collect(),
            ..x.clone()
        })
        .collect()
}

#[test]
fn merged_shards_equal_the_single_machine_result() {
    let base = ArmspConfig::from_toml(SMALL, "test").unwrap();
    let meta = |shard| McMeta {
        runs: 3,
        seed: 11,
        tar: vec!["ga".into(), "pso".into()],
        orpp: vec!["de".into()],
        shard,
    };
    let full = montecarlo::run(&base, None, &meta(None), &Progress::hidden()).unwrap();
    assert_eq!(full.rows.len(), 6);
    let parts: Vec<McResult> = (0..3)
        .map(|i| montecarlo::run(&base, None, &meta(Some((i, 3))), &Progress::hidden()).unwrap())
        .collect();
    assert!(parts.iter().all(|p| p.rows.len() == 2));
    let merged = montecarlo::merge(parts.clone()).unwrap();
    assert_eq!(untimed(&merged), untimed(&full));
    assert_eq!(merged.meta, full.meta);
    // Missing or repeated shards are refused.
    assert!(
        montecarlo::merge(parts[..2].to_vec())
            .unwrap_err()
            .to_string()
            .contains("a shard is missing")
    );
    let twice = vec![
        parts[0].clone(),
        parts[0].clone(),
        parts[1].clone(),
        parts[2].clone(),
    ];
    assert!(
        montecarlo::merge(twice)
            .unwrap_err()
            .to_string()
            .contains("appears twice")
    );
    let mut other = parts[1].clone();
    other.meta.seed = 12;
    assert!(
        montecarlo::merge(vec![parts[0].clone(), other, parts[2].clone()])
            .unwrap_err()
            .to_string()
            .contains("another Monte Carlo")
    );
    // CSV: a header and one row per mission.
    assert_eq!(full.csv().lines().count(), 7);
}

#[test]
fn cluster_indices_select_the_slice() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("mc.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    let run = |env: &[(&str, &str)], extra: &[&str], out: &str| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_armsp"));
        c.args([
            "montecarlo",
            "--runs",
            "2",
            "--tar",
            "ga",
            "--orpp",
            "de",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.path().join(out).to_str().unwrap(),
        ]);
        c.args(extra);
        for (k, v) in env {
            c.env(k, v);
        }
        c.output().unwrap()
    };
    let r = run(
        &[
            // `--array=1-2`: the second task is shard 1 of 2.
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
        &[],
        "slurm",
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s: McResult =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("slurm/runs.json")).unwrap())
            .unwrap();
    assert_eq!(s.meta.shard, Some((1, 2)));
    assert_eq!(s.rows.iter().map(|r| r.item).collect::<Vec<_>>(), vec![1]);
    let r = run(&[("JOB_COMPLETION_INDEX", "0")], &["--shards", "2"], "k8s");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let k: McResult =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("k8s/runs.json")).unwrap())
            .unwrap();
    assert_eq!(k.rows.iter().map(|r| r.item).collect::<Vec<_>>(), vec![0]);
    // A non-terminal stderr (a cluster log) gets progress lines, never stdout.
    let r = run(&[("ARMSP_PROGRESS_INTERVAL_S", "0")], &[], "progress");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("montecarlo: 1/2 missions after"), "{err}");
    assert!(err.contains("montecarlo: 2/2 missions done in"), "{err}");
    assert!(!String::from_utf8_lossy(&r.stdout).contains("missions after"));
    let r = run(&[("JOB_COMPLETION_INDEX", "0")], &[], "bad");
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--shards K"));
    let r = run(&[], &["--shard", "2/2"], "bad2");
    assert!(String::from_utf8_lossy(&r.stderr).contains("shard 2/2"));
    // Merge through the command line.
    let m = Command::new(env!("CARGO_BIN_EXE_armsp"))
        .args([
            "merge",
            dir.path().join("k8s").to_str().unwrap(),
            dir.path().join("slurm").to_str().unwrap(),
            "--out",
            dir.path().join("merged").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    assert!(dir.path().join("merged/box_residual.png").exists());
    assert!(
        std::fs::read_to_string(dir.path().join("merged/summary.md"))
            .unwrap()
            .contains("| ga | de | 2 |")
    );
}

#[test]
fn a_world_that_cannot_be_built_fails_its_missions_and_the_rest_fly() {
    // Networks of 4–12 waypoints asked for 12 tasks: the smaller ones have too few edges.
    let text = SMALL
        .replace("waypoints_min = 7", "waypoints_min = 4")
        .replace("waypoints_max = 8", "waypoints_max = 12")
        .replace("tasks = 3", "tasks = 12");
    let base = ArmspConfig::from_toml(&text, "test").unwrap();
    let meta = McMeta {
        runs: 8,
        seed: 1,
        tar: vec!["pso".into()],
        orpp: vec!["de".into()],
        shard: None,
    };
    let r = montecarlo::run(&base, None, &meta, &Progress::hidden()).unwrap();
    assert_eq!(r.rows.len(), 8);
    let unbuilt: Vec<&RunRow> = r.rows.iter().filter(|x| x.waypoints == 0).collect();
    assert!(
        !unbuilt.is_empty() && unbuilt.len() < 8,
        "{} of 8 not built",
        unbuilt.len()
    );
    for x in &unbuilt {
        assert!(!x.success && x.cause.is_none());
        assert!(
            x.failure.contains(&format!("(seed {})", x.seed)),
            "{}",
            x.failure
        );
        assert!(x.failure.contains("tasks asked for"), "{}", x.failure);
    }
    assert!(
        r.rows
            .iter()
            .any(|x| x.waypoints > 0 && x.residual_time_s.is_finite())
    );
    // When no world at all can be built, the configuration is wrong: an error.
    let none = ArmspConfig::from_toml(
        &text.replace("waypoints_max = 12", "waypoints_max = 5"),
        "test",
    )
    .unwrap();
    let e = montecarlo::run(
        &none,
        None,
        &McMeta { runs: 3, ..meta },
        &Progress::hidden(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("tasks asked for"), "{e}");
}

#[test]
fn monte_carlo_world_6420_of_seed_2_keeps_its_waypoints_on_the_map() {
    // Found by the 10 000-mission hunt: a waypoint drawn 4 mm inside the map's last row was
    // written on its edge, and the world was refused ("outside the map"), stopping the run.
    let base = ArmspConfig::from_toml(
        include_str!("../../../configs/chapter5-montecarlo.toml"),
        "chapter5",
    )
    .unwrap();
    let p = armsp::runner::prepare(montecarlo::run_config(&base, 2, 6420), None).unwrap();
    let h = p.env.map.height_m();
    let ys: Vec<f64> = p.env.network.nodes().iter().map(|n| n.position.y).collect();
    assert!(ys.iter().all(|&y| y < h), "{ys:?}");
    assert!(
        ys.iter().any(|&y| y > h - 0.02),
        "the waypoint by the edge is still drawn there"
    );
}
