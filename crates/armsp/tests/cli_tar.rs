//! `armsp tar` from the command line: a good run on an orienteering instance, published OPLib
//! and Tsiligirides files read as they are, the exact
//! reference in and out of this build, and bad input, each asserting the exit code and what is
//! printed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::cli;

fn instance(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tar/tests/data/orienteering")
        .join(format!("{name}.json"))
        .display()
        .to_string()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn all_runs_the_four_metaheuristics_and_reports_what_the_file_says() {
    let net = instance("tsiligirides_problem_2_budget_30");
    let r = json(&cli(&[
        "tar",
        "--network",
        &net,
        "--algorithm",
        "all",
        "--objective",
        "max-weight",
        "--json",
    ]));
    let algs: Vec<&str> = r
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["algorithm"].as_str().unwrap())
        .collect();
    assert_eq!(
        algs,
        ["aco", "ga", "bbo", "pso"],
        "`all` is the thesis's four, never exact"
    );
    // The instance's own proven optimum and budget, from its file.
    let file: serde_json::Value = serde_json::from_slice(&std::fs::read(&net).unwrap()).unwrap();
    let (optimum, budget) = (
        file["proven_optimum"].as_f64().unwrap(),
        file["budget_s"].as_f64().unwrap(),
    );
    for o in r.as_array().unwrap() {
        // Weight and time are the route's under the file's own numbers: never above the
        // proven optimum, within the budget.
        assert!(o["weight"].as_f64().unwrap() <= optimum + 1e-9);
        assert!(o["route_time_s"].as_f64().unwrap() <= budget + 1e-9);
        assert_eq!(o["seed"], 1);
    }
}

#[test]
fn out_is_a_directory_with_the_results_and_the_picture() {
    let net = instance("tsiligirides_problem_2_budget_30");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("routes");
    let out_s = out.to_str().unwrap();
    let r = json(&cli(&[
        "tar",
        "--network",
        &net,
        "--algorithm",
        "pso",
        "--json",
        "--out",
        out_s,
    ]));
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("tar.json")).unwrap()).unwrap();
    assert_eq!(written, r);
    assert!(
        std::fs::read(out.join("tar.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    // No pictures: the results alone.
    let bare = dir.path().join("bare");
    json(&cli(&[
        "tar",
        "--network",
        &net,
        "--algorithm",
        "pso",
        "--json",
        "--out",
        bare.to_str().unwrap(),
        "--pictures",
        "none",
    ]));
    let names: Vec<String> = std::fs::read_dir(&bare)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["tar.json"]);
    // A missing parent is refused before any work, and names the directory.
    let o = cli(&["tar", "--network", &net, "--out", "/nonexistent/dir/x"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/nonexistent/dir/x") && err.contains("does not exist"),
        "{err}"
    );
}

#[cfg(not(feature = "exact"))]
#[test]
fn exact_says_it_is_not_in_this_build_and_how_to_enable_it() {
    let o = cli(&[
        "tar",
        "--network",
        &instance("tsiligirides_problem_1_budget_20"),
        "--algorithm",
        "exact",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("this build has no exact reference") && err.contains("--features exact"),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "nothing printed before the error");
}

#[cfg(feature = "exact")]
#[test]
fn exact_proves_the_instances_optimum() {
    let net = instance("tsiligirides_problem_1_budget_20");
    let r = json(&cli(&[
        "tar",
        "--network",
        &net,
        "--algorithm",
        "exact",
        "--objective",
        "max-weight",
        "--json",
    ]));
    let o = &r.as_array().unwrap()[0];
    assert_eq!(o["algorithm"], "exact");
    let file: serde_json::Value = serde_json::from_slice(&std::fs::read(&net).unwrap()).unwrap();
    let optimum = file["proven_optimum"].as_f64().unwrap();
    assert!(
        (o["weight"].as_f64().unwrap() - optimum).abs() < 1e-9,
        "{o} against {optimum}"
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.json");
    let o = cli(&["tar", "--network", missing.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.json"));
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{"speed_mps": -1, "budget_s": 10, "start": 0, "destination": 1,
            "nodes": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 1, "y": 0}]}"#,
    )
    .unwrap();
    let o = cli(&["tar", "--network", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("speed_mps = -1") && err.contains("> 0"),
        "{err}"
    );
    let o = cli(&[
        "tar",
        "--network",
        &instance("tsiligirides_problem_1_budget_20"),
        "--algorithm",
        "simplex",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("simplex") && err.contains("aco"), "{err}");
}

/// A published OPLib file is read as it is: the route keeps the integer cost limit in the
/// instance's own metric, which `--json` reports as `instance_cost`; a Tsiligirides file as
/// published gives the same results as its JSON conversion; a broken OPLib file is an error
/// naming the line.
#[test]
fn published_orienteering_files_are_read_as_they_are() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tar/tests/data");
    let oplib = data.join("oplib/eil51-gen1-50.oplib");
    let r = json(&cli(&[
        "tar",
        "--network",
        oplib.to_str().unwrap(),
        "--algorithm",
        "ga",
        "--objective",
        "max-weight",
        "--json",
    ]));
    let r = &r[0];
    let cost = r["instance_cost"]
        .as_i64()
        .expect("instance_cost for OPLib");
    assert!(cost > 0 && cost <= 213, "cost {cost}, limit 213");
    assert_eq!(cost as f64, r["route_time_s"].as_f64().unwrap());
    assert_eq!(r["route"][0], 1, "the depot, OPLib node 1");
    let text = cli(&[
        "tar",
        "--network",
        oplib.to_str().unwrap(),
        "--algorithm",
        "ga",
    ]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("(OPLib/TSPLIB file)"));

    let run = |path: &str| {
        json(&cli(&[
            "tar",
            "--network",
            path,
            "--algorithm",
            "pso",
            "--objective",
            "max-weight",
            "--json",
        ]))
    };
    let strip = |mut v: serde_json::Value| {
        v[0].as_object_mut().unwrap().remove("cpu_s");
        v
    };
    let published = data.join("orienteering/original/tsiligirides_problem_2_budget_30.txt");
    let a = strip(run(published.to_str().unwrap()));
    let b = strip(run(&instance("tsiligirides_problem_2_budget_30")));
    assert!(a[0].get("instance_cost").is_none());
    assert_eq!(a, b);

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.oplib");
    let text = std::fs::read_to_string(&oplib)
        .unwrap()
        .replace("COST_LIMIT : 213", "COST_LIMIT : lots");
    std::fs::write(&bad, text).unwrap();
    let o = cli(&["tar", "--network", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("OPLib/TSPLIB file") && err.contains("line 5") && err.contains("COST_LIMIT"),
        "{err}"
    );
}

#[test]
fn the_thesis_as_written_is_a_preset_and_plans_worse_routes_than_ours() {
    // Tsiligirides' problem 2 at 30: this project's defaults reach its proven optimum (265);
    // the thesis's decoder without route improvement falls short of it.
    let net = instance("tsiligirides_problem_2_budget_30");
    let run = |preset: &str| {
        let r = json(&cli(&[
            "tar",
            "--network",
            &net,
            "--objective",
            "max-weight",
            "--preset",
            preset,
            "--json",
        ]));
        r.as_array()
            .unwrap()
            .iter()
            .map(|o| o["weight"].as_f64().unwrap())
            .collect::<Vec<f64>>()
    };
    let (ours, thesis) = (run("ours"), run("thesis"));
    let best = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
    assert!(best(&ours) >= 265.0 - 1e-9, "{ours:?}");
    assert!(best(&thesis) < best(&ours), "{thesis:?} against {ours:?}");
    let o = cli(&["tar", "--network", &net, "--preset", "matlab"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("possible values: ours, thesis"));
}
