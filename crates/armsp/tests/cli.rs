//! `armsp config`, `armsp env …`, `armsp optimize` and `armsp orpp` from the command line: a good
//! run of each and the bad inputs a user meets, each asserting the exit code and the message.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Output;

mod common;
use common::cli;

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The run failed with exit code 1 (an error of ours) or 2 (clap's usage error), and stderr
/// holds every `needle`.
fn fails_with(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        matches!(o.status.code(), Some(1 | 2)),
        "exit {:?}, stderr: {err}",
        o.status.code()
    );
    assert!(!err.contains("panicked"), "a panic: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn config_prints_the_default_that_loads_back() {
    let text = ok(&cli(&["config"]));
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("default.toml");
    std::fs::write(&f, &text).unwrap();
    let (cfg, _) = armsp::ArmspConfig::load(&f).unwrap();
    assert_eq!(cfg, armsp::ArmspConfig::mission_default());
    let v: toml::Value = toml::from_str(&text).unwrap();
    assert_eq!(v["seed"].as_integer(), Some(1));
    assert_eq!(v["current"]["vortices"].as_integer(), Some(50));
    assert!(v["orpp"]["plan_population"].as_integer().is_some());
}

#[test]
fn env_network_writes_a_file_that_validate_accepts_and_a_broken_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("net");
    let out = ok(&cli(&[
        "env",
        "network",
        "--seed",
        "3",
        "--out",
        s(&out_dir),
    ]));
    let net = out_dir.join("network.json");
    assert!(out.contains(s(&net)), "{out}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&net).unwrap()).unwrap();
    let nodes = v["nodes"].as_array().unwrap();
    assert!(
        (30..=50).contains(&nodes.len()),
        "{} waypoints",
        nodes.len()
    );
    ok(&cli(&["env", "validate", "--network", s(&net)]));
    // The same network with a waypoint moved onto Hook Island (land at the chart's centre).
    let mut bad = v.clone();
    bad["nodes"][0]["x"] = serde_json::json!(5000.0);
    bad["nodes"][0]["y"] = serde_json::json!(5000.0);
    let bad_file = dir.path().join("bad.json");
    std::fs::write(&bad_file, serde_json::to_vec(&bad).unwrap()).unwrap();
    let r = cli(&["env", "validate", "--network", s(&bad_file)]);
    let id = bad["nodes"][0]["id"].to_string();
    fails_with(&r, &[&id]);
}

#[test]
fn env_network_draws_the_world_of_armsp_run_by_default() {
    // One default seed and world: `armsp env network` without options writes the network that
    // `armsp run` without options flies.
    let dir = tempfile::tempdir().unwrap();
    ok(&cli(&["env", "network", "--out", s(dir.path())]));
    let written =
        armsp_environment::network::Network::read(&dir.path().join("network.json")).unwrap();
    let p = armsp::runner::prepare(armsp::ArmspConfig::mission_default(), None).unwrap();
    let flown = &p.env.network;
    assert_eq!(written.node_count(), flown.node_count());
    assert_eq!(
        (written.start, written.destination),
        (flown.start, flown.destination)
    );
    for (a, b) in written.nodes().iter().zip(flown.nodes()) {
        assert!(
            (a.position - b.position).norm() < 0.01,
            "{a:?} against {b:?}"
        );
    }
}

#[test]
fn env_current_writes_its_grid_and_refuses_sizes_it_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("cur");
    let out = ok(&cli(&["env", "current", "--step", "500", "--out", s(&f)]));
    assert!(out.contains("21 × 21 samples"), "{out}");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(f.join("current.json")).unwrap()).unwrap();
    assert_eq!(v["u"].as_array().unwrap().len(), 21 * 21);
    assert_eq!(v["vortices"].as_array().unwrap().len(), 50);
    // A step too small for memory, one so small that the count overflows, a negative one, NaN.
    for step in ["0.001", "1e-300"] {
        let g = dir.path().join(format!("g{step}"));
        let r = cli(&["env", "current", "--step", step, "--out", s(&g)]);
        fails_with(
            &r,
            &[
                "--step ",
                "samples over the 10000 × 10000 m map",
                "at most 1000000",
                "10.0 m or more",
            ],
        );
        assert!(!g.exists());
    }
    fails_with(
        &cli(&["env", "current", "--step", "-5", "--out", s(&f)]),
        &["--step -5: must be positive"],
    );
    fails_with(
        &cli(&["env", "current", "--step", "NaN", "--out", s(&f)]),
        &["must be positive"],
    );
    fails_with(
        &cli(&["env", "current", "--time", "-1", "--out", s(&f)]),
        &["--time -1"],
    );
    fails_with(
        &cli(&["env", "current", "--depth", "7", "--out", s(&f)]),
        &["--depth 7 is not a layer depth"],
    );
}

#[test]
fn env_classify_writes_the_chart_and_names_the_built_in_charts() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("map");
    ok(&cli(&[
        "env",
        "classify",
        "--chart",
        "builtin:hook-passage-10km",
        "--out",
        s(&f),
    ]));
    let png_file = f.join("classified.png");
    let dec = png::Decoder::new(std::io::Cursor::new(std::fs::read(&png_file).unwrap()));
    let info = dec.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (1000, 1000));
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    let nope = dir.path().join("nope");
    let r = cli(&[
        "env",
        "classify",
        "--chart",
        "builtin:nope",
        "--out",
        s(&nope),
    ]);
    fails_with(
        &r,
        &[
            "no built-in chart",
            "hook-passage-10km",
            "whitsunday-passage-10km",
            "whitsundays-40km",
        ],
    );
    assert!(!nope.exists(), "a failed run leaves no directory");
    for bad in ["NaN", "-3", "0"] {
        fails_with(
            &cli(&[
                "env",
                "classify",
                "--chart",
                "builtin:hook-passage-10km",
                "--cell-m",
                bad,
                "--out",
                s(&nope),
            ]),
            &[&format!("--cell-m {bad}: must be a positive number")],
        );
    }
}

#[test]
fn env_render_draws_the_default_world_and_refuses_bad_times_and_formats() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("world");
    let out = ok(&cli(&[
        "env",
        "render",
        "--time",
        "600",
        "--out",
        s(&world),
    ]));
    let f = world.join("render.png");
    assert!(out.contains(s(&f)), "{out}");
    let dec = png::Decoder::new(std::io::Cursor::new(std::fs::read(&f).unwrap()));
    let info = dec.read_info().unwrap().info().clone();
    // A 900-pixel map view plus its margins and legend.
    assert!(
        info.width > 900 && info.height > 900,
        "{} × {}",
        info.width,
        info.height
    );
    let vector = dir.path().join("vector");
    ok(&cli(&[
        "env",
        "render",
        "--pictures",
        "svg",
        "--out",
        s(&vector),
    ]));
    let svg = std::fs::read_to_string(vector.join("render.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    for (flag, value, says) in [
        ("--time", "-1", "--time -1: must be a non-negative"),
        ("--time", "NaN", "--time NaN"),
        ("--depth", "150", "--depth 150: must be within [0, 100]"),
    ] {
        let g = dir.path().join("bad");
        fails_with(
            &cli(&["env", "render", flag, value, "--out", s(&g)]),
            &[says],
        );
        assert!(!g.exists());
    }
    let none = dir.path().join("none");
    fails_with(
        &cli(&["env", "render", "--pictures", "none", "--out", s(&none)]),
        &["--pictures none", "writes only a picture"],
    );
    assert!(!none.exists());
    // `--out` names a directory: an existing file there is refused before any work.
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    fails_with(
        &cli(&["env", "render", "--out", s(&file)]),
        &["a-file", "exists and is not a directory"],
    );
}

#[test]
fn optimize_reports_its_run_and_names_bad_parameters() {
    let out = ok(&cli(&[
        "optimize",
        "--algorithm",
        "de",
        "--function",
        "sphere",
        "--dim",
        "3",
        "--max-evals",
        "2000",
        "--seed",
        "1",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["evals"].as_u64(), Some(2000));
    assert!(
        v["best_value"].as_f64().unwrap() < 0.01,
        "{}",
        v["best_value"]
    );
    let point = v["best_point"].as_array().unwrap();
    let recomputed: f64 = point.iter().map(|x| x.as_f64().unwrap().powi(2)).sum();
    assert!((recomputed - v["best_value"].as_f64().unwrap()).abs() < 1e-12);
    let history = v["history"].as_array().unwrap();
    assert_eq!(
        history.last().unwrap()["best"].as_f64(),
        v["best_value"].as_f64()
    );
    fails_with(
        &cli(&["optimize", "--algorithm", "de", "--function", "nope"]),
        &["`function` = nope", "rastrigin"],
    );
    fails_with(
        &cli(&[
            "optimize",
            "--algorithm",
            "de",
            "--function",
            "sphere",
            "--dim",
            "0",
        ]),
        &["`dim` = 0"],
    );
    fails_with(
        &cli(&["optimize", "--algorithm", "nope", "--function", "sphere"]),
        &["invalid value 'nope'", "pso"],
    );
    fails_with(
        &cli(&[
            "optimize",
            "--algorithm",
            "de",
            "--function",
            "sphere",
            "--seed",
            "-3",
        ]),
        &["invalid value '-3' for '--seed"],
    );
}

#[test]
fn optimize_runs_lshade_with_its_defaults_or_a_parameter_file() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "optimize",
            "--algorithm",
            "lshade",
            "--function",
            "rosenbrock",
            "--max-evals",
            "30000",
            "--json",
        ];
        args.extend_from_slice(extra);
        cli(&args)
    };
    let v: serde_json::Value = serde_json::from_str(&ok(&run(&[]))).unwrap();
    assert_eq!(v["algorithm"], "lshade");
    assert_eq!(v["evals"].as_u64(), Some(30_000));
    // 18 × 10 members at the start, fewer at the end.
    let h = v["history"].as_array().unwrap();
    assert_eq!(h[0]["evals"].as_u64(), Some(180));
    let step = |i: usize| h[i + 1]["evals"].as_u64().unwrap() - h[i]["evals"].as_u64().unwrap();
    assert!(step(h.len() - 3) < step(0) / 4);
    assert!(
        v["best_value"].as_f64().unwrap() < 1e-3,
        "{}",
        v["best_value"]
    );
    let fixed = dir.path().join("fixed.toml");
    std::fs::write(&fixed, "population = 50\npopulation_min = 50\n").unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&ok(&run(&["--params", fixed.to_str().unwrap()]))).unwrap();
    let h = v["history"].as_array().unwrap();
    assert!(
        h.windows(2)
            .all(|w| w[1]["evals"].as_u64().unwrap() - w[0]["evals"].as_u64().unwrap() == 50),
        "a population held at 50"
    );
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "p_best = 2.0\n").unwrap();
    fails_with(
        &run(&["--params", bad.to_str().unwrap()]),
        &["lshade.p_best", "2"],
    );
    std::fs::write(&bad, "memmory = 3\n").unwrap();
    fails_with(
        &run(&["--params", bad.to_str().unwrap()]),
        &["unknown field `memmory`"],
    );
}

#[test]
fn orpp_flies_a_scenario_leg_and_refuses_an_unknown_one() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("leg");
    let out = ok(&cli(&[
        "orpp",
        "--scenario",
        "1",
        "--algorithm",
        "de",
        "--seed",
        "2",
        "--json",
        "--out",
        s(&o),
        "--pictures",
        "svg",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // `--out DIR` holds what `--json` printed, and the picture in the form asked for.
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(o.join("orpp.json")).unwrap()).unwrap();
    assert_eq!(written, v);
    assert!(
        std::fs::read_to_string(o.join("orpp.svg"))
            .unwrap()
            .starts_with("<svg")
    );
    assert!(!o.join("orpp.png").exists());
    let r = &v[0];
    assert_eq!(r["algorithm"], "de");
    assert_eq!(r["feasible"], true, "{}", r["reason"]);
    assert!(r["path_time_s"].as_f64().unwrap() > 0.0);
    // The leg ends where the scenario says, and its samples go there.
    let samples = r["samples"].as_array().unwrap();
    let last = samples.last().unwrap();
    for k in ["x", "y", "z"] {
        let d = last[k].as_f64().unwrap() - r["target"][k].as_f64().unwrap();
        assert!(d.abs() < 1.0, "{k} off by {d}");
    }
    // The first plan is verified at the reference fidelity and was adopted.
    assert_eq!(r["plans"][0]["adopted"], true);
    fails_with(&cli(&["orpp", "--scenario", "5"]), &["5 is not in 1..=4"]);
    // Without a scenario it says which one it runs.
    let r = cli(&["orpp", "--algorithm", "pso", "--seed", "1", "--json"]);
    ok(&r);
    assert!(String::from_utf8_lossy(&r.stderr).contains("running built-in scenario 4"));
    fails_with(
        &cli(&["orpp", "--scenario", "1", "--algorithm", "ga"]),
        &["invalid value 'ga'"],
    );
}

#[test]
fn env_exports_the_world_of_an_orpp_scenario() {
    // `--scenario N --seed S` is the world `armsp orpp --scenario N --seed S` flies: its
    // current on the window, its obstacles' true tracks, its picture.
    let dir = tempfile::tempdir().unwrap();
    let file: armsp_orpp::scenario::ScenarioFile =
        toml::from_str(armsp::scenarios::ORPP_SCENARIOS[3]).unwrap();
    let world = armsp_orpp::scenario::ScenarioWorld::build(&file, 2).unwrap();
    let c = dir.path().join("c");
    ok(&cli(&[
        "env",
        "current",
        "--scenario",
        "4",
        "--seed",
        "2",
        "--time",
        "120",
        "--step",
        "100",
        "--out",
        s(&c),
    ]));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(c.join("current.json")).unwrap()).unwrap();
    let nx = v["grid"]["nx"].as_u64().unwrap() as usize;
    assert_eq!(nx, (world.map.width_m() / 100.0).floor() as usize + 1);
    let snap = world.current.snapshot(120.0);
    for (ix, iy) in [(0, 0), (7, 11), (nx - 1, 20)] {
        let p = snap.layer_velocity3(0, ix as f64 * 100.0, iy as f64 * 100.0);
        let k = iy * nx + ix;
        assert!((v["u"][k].as_f64().unwrap() - p[0]).abs() < 1e-12);
        assert!((v["v"][k].as_f64().unwrap() - p[1]).abs() < 1e-12);
    }
    let o = dir.path().join("o");
    ok(&cli(&[
        "env",
        "obstacles",
        "--scenario",
        "4",
        "--seed",
        "2",
        "--step",
        "30",
        "--until",
        "900",
        "--out",
        s(&o),
    ]));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(o.join("obstacles.json")).unwrap()).unwrap();
    let obs = v["obstacles"].as_array().unwrap();
    assert_eq!(obs.len(), world.obstacles.len());
    for ob in obs {
        let id = ob["id"].as_u64().unwrap() as usize;
        let track = ob["track"].as_array().unwrap();
        assert_eq!(track.len(), 31);
        let p = &track[17];
        let s = world.obstacles.true_state(id, p["t_s"].as_f64().unwrap());
        assert!((p["x"].as_f64().unwrap() - s.centre.x).abs() < 1e-9);
        assert!((p["y"].as_f64().unwrap() - s.centre.y).abs() < 1e-9);
        assert!((ob["radius_m"].as_f64().unwrap() - s.radius_m).abs() < 1e-9);
    }
    let r = dir.path().join("r");
    ok(&cli(&["env", "render", "--scenario", "4", "--out", s(&r)]));
    assert!(r.join("render.png").exists());
    // A scenario file works as well as a number; a bad number and a mixed request do not.
    let f = dir.path().join("s.toml");
    std::fs::write(&f, armsp::scenarios::ORPP_SCENARIOS[0]).unwrap();
    ok(&cli(&[
        "env",
        "obstacles",
        "--scenario",
        s(&f),
        "--out",
        s(&dir.path().join("f")),
    ]));
    fails_with(
        &cli(&[
            "env",
            "current",
            "--scenario",
            "7",
            "--out",
            s(&dir.path().join("x")),
        ]),
        &["--scenario 7", "1 to 4"],
    );
    fails_with(
        &cli(&[
            "env",
            "current",
            "--scenario",
            "4",
            "--config",
            s(&f),
            "--out",
            s(&dir.path().join("x")),
        ]),
        &["cannot be used with"],
    );
    fails_with(
        &cli(&[
            "env",
            "obstacles",
            "--step",
            "0.0001",
            "--out",
            s(&dir.path().join("x")),
        ]),
        &["track points", "at most"],
    );
}

#[test]
fn orpp_reports_the_oracle_of_its_leg_when_asked() {
    // Scenario 1's world with a short leg (1 km), so that the oracle takes a moment.
    let dir = tempfile::tempdir().unwrap();
    let mut t: toml::Table = toml::from_str(armsp::scenarios::ORPP_SCENARIOS[0]).unwrap();
    let sc = t.get_mut("scenario").unwrap().as_table_mut().unwrap();
    sc.insert(
        "start".into(),
        toml::Value::try_from([1000.0, 1000.0, 20.0]).unwrap(),
    );
    sc.insert(
        "target".into(),
        toml::Value::try_from([1900.0, 1400.0, 30.0]).unwrap(),
    );
    let f = dir.path().join("short.toml");
    std::fs::write(&f, toml::to_string(&t).unwrap()).unwrap();
    let out = ok(&cli(&[
        "orpp",
        "--config",
        s(&f),
        "--algorithm",
        "de",
        "--oracle",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v[0];
    let oracle = r["oracle_time_s"].as_f64().unwrap();
    let bias = r["oracle_bias_s"].as_f64().unwrap();
    let flown = r["path_time_s"].as_f64().unwrap();
    let straight = (900.0f64.powi(2) + 400.0f64.powi(2) + 100.0).sqrt();
    // Above what the fastest conceivable vehicle would need (speed plus twice the peak
    // current straight along), and no flown leg beats it by more than its stated bias.
    assert!(oracle > straight / (2.5 + 2.0), "oracle {oracle} s");
    assert!(
        flown >= oracle - bias.abs() - 1e-6,
        "flown {flown} s, oracle {oracle} ± {bias} s"
    );
    // Its path runs from the start to the target, in time, and ends at the oracle's time.
    let path = r["oracle_path"].as_array().unwrap();
    assert!(path.len() >= 2, "{} points", path.len());
    let at = |p: &serde_json::Value| ["x", "y", "z", "t"].map(|k| p[k].as_f64().unwrap());
    let (first, last) = (at(&path[0]), at(&path[path.len() - 1]));
    assert!((first[0] - 1000.0).abs() < 1e-6 && (first[1] - 1000.0).abs() < 1e-6);
    assert!((last[0] - 1900.0).abs() < 1e-6 && (last[1] - 1400.0).abs() < 1e-6);
    assert!(
        (last[3] - first[3] - oracle).abs() < 1e-6,
        "{first:?} → {last:?}"
    );
    assert!(path.windows(2).all(|w| at(&w[1])[3] >= at(&w[0])[3]));
    // Without --oracle the fields are there, null and empty.
    let out = ok(&cli(&[
        "orpp",
        "--config",
        s(&f),
        "--algorithm",
        "de",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v[0]["oracle_time_s"].is_null());
    assert_eq!(v[0]["oracle_path"].as_array().map(Vec::len), Some(0));
    let text = ok(&cli(&[
        "orpp",
        "--config",
        s(&f),
        "--algorithm",
        "de",
        "--oracle",
    ]));
    assert!(
        text.contains("oracle (true world, perfect foresight)"),
        "{text}"
    );
}

/// The shipped ocean-model mission, and a copy of it whose files do not fit.
#[test]
fn netcdf_currents_from_the_command_line_and_files_that_do_not_fit() {
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let cfg = configs.join("netcdf-mission.toml");
    let dir = tempfile::tempdir().unwrap();
    // The sensed (forecast) and true fields export on the same grid, at any depth.
    let (a, b) = (dir.path().join("sensed"), dir.path().join("true"));
    let export = |out: &Path, truth: bool| {
        let mut args = vec![
            "env",
            "current",
            "--config",
            s(&cfg),
            "--depth",
            "12.5",
            "--time",
            "1800",
            "--step",
            "500",
            "--out",
            s(out),
        ];
        if truth {
            args.push("--truth");
        }
        ok(&cli(&args))
    };
    let out = export(&a, false);
    assert!(
        out.contains("sensed current") && out.contains("hook-passage-forecast.nc"),
        "{out}"
    );
    let out = export(&b, true);
    assert!(
        out.contains("true current") && out.contains("20 vortices"),
        "{out}"
    );
    let read = |d: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d.join("current.json")).unwrap()).unwrap()
    };
    let (va, vb) = (read(&a), read(&b));
    assert_eq!(va["source"], "netcdf");
    assert_eq!(
        (va["field"].as_str(), vb["field"].as_str()),
        (Some("sensed"), Some("true"))
    );
    let (ua, ub) = (va["u"].as_array().unwrap(), vb["u"].as_array().unwrap());
    assert_eq!(ua.len(), 21 * 21);
    let differ = ua.iter().zip(ub).filter(|(x, y)| x != y).count();
    assert!(
        differ > 400,
        "the truth is the forecast perturbed: {differ} of 441 differ"
    );
    // A mission on it.
    let m = dir.path().join("mission");
    let out = ok(&cli(&[
        "run",
        "--config",
        s(&cfg),
        "--pictures",
        "none",
        "--out",
        s(&m),
    ]));
    assert!(out.contains("SUCCESS"), "{out}");
    // A budget longer than the file's times, a depth below its levels, a missing file.
    // Copies of it in the temporary directory, its files named by absolute paths.
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("\"netcdf/", &format!("\"{}/netcdf/", configs.display()));
    let write = |name: &str, body: String| {
        let p = dir.path().join(format!("{name}.toml"));
        std::fs::write(&p, body).unwrap();
        p
    };
    let long = write(
        "long",
        text.replace("budget_s = 7200.0", "budget_s = 36000.0"),
    );
    let r = cli(&[
        "run",
        "--config",
        s(&long),
        "--out",
        s(&dir.path().join("x")),
    ]);
    fails_with(
        &r,
        &[
            "hook-passage-forecast.nc",
            "+6.00 h",
            "+10.00 h",
            "start_time",
        ],
    );
    let deep = write(
        "deep",
        text.replace("vortices = 20", "vortices = 20\ndepth_max_m = 300.0"),
    );
    let r = cli(&[
        "env",
        "current",
        "--config",
        s(&deep),
        "--out",
        s(&dir.path().join("y")),
    ]);
    fails_with(&r, &["depth levels down to", "current.depth_max_m = 300 m"]);
    let gone = write(
        "gone",
        text.replace("hook-passage-forecast.nc", "no-such-forecast.nc"),
    );
    let r = cli(&[
        "env",
        "render",
        "--config",
        s(&gone),
        "--out",
        s(&dir.path().join("z")),
    ]);
    fails_with(&r, &["no-such-forecast.nc"]);
    assert!(!dir.path().join("x").exists() && !dir.path().join("z").exists());
}
