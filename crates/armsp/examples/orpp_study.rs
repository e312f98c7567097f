//! The ORPP quality study of `docs/orpp_study.md`: for each scenario of thesis §4.5 and each
//! algorithm, 20 seeds: feasibility of the executed leg, its time against the reference
//! planner's, re-plans, CPU; and the re-planning speed-up (iterations a warm start needs to
//! reach the cold start's final cost).
//!
//! `cargo run --release -p armsp --example orpp_study [-- OPTIONS]` (a few minutes on two
//! cores). Options: `--preset thesis` (fixed 100 × 100 searches at the reference fidelity, as
//! the thesis and the commits before SPEC §4's fidelity decision ran them), `--set KEY=VALUE`
//! (any key of the scenario files' `[orpp]` table, repeatable, e.g. `--set
//! plan_population=40`), `--seeds N` (1..=N, default 20), `--no-speedup` (skip the re-planning
//! speed-up table), `--no-oracle` (skip the oracle's columns), `--frozen-current` (the
//! current's random walk off, `update_rate = 0`: the field never changes, so the oracle's
//! foresight of it is worth nothing and executed / oracle is the planner's own gap), `--out
//! FILE` (default `docs/orpp_study.md`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::fmt::Write as _;
use std::sync::Arc;

use armsp_environment::current::CurrentGrid;
use armsp_metaheur::{Executor, Termination};
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{LegProblem, LegRequest, OrppAlgorithm, execute_leg};
use rayon::prelude::*;

mod common;
use armsp::scenarios::ORPP_SCENARIOS as SCENARIOS;
use common::median;

struct Row {
    feasible: bool,
    time: f64,
    reference: Option<f64>,
    /// The leg's oracle (time, bias) in the true world.
    oracle: Option<(f64, f64)>,
    replans: usize,
    cpu: f64,
    /// CPU of the first plan.
    first_cpu: f64,
    /// `|search / reference − 1|` of every verified plan.
    fidelity: Vec<f64>,
    /// Why the leg failed (empty when feasible).
    failure: String,
    seed: u64,
}

/// The reason class of a failed leg, for the study's failure column.
fn failure_class(leg: &armsp_orpp::ExecutedLeg) -> String {
    leg.failures()
        .first()
        .map(armsp_orpp::LegFailure::class)
        .unwrap_or_default()
}

/// "2 collision (seeds 4, 9); 1 …" from the rows' failure classes, most frequent first.
fn failure_summary(rows: &[Row]) -> String {
    let mut by_class: std::collections::BTreeMap<&str, Vec<u64>> = Default::default();
    for r in rows.iter().filter(|r| !r.failure.is_empty()) {
        by_class.entry(r.failure.as_str()).or_default().push(r.seed);
    }
    let mut v: Vec<(&str, Vec<u64>)> = by_class.into_iter().collect();
    v.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(b.0)));
    if v.is_empty() {
        "—".into()
    } else {
        v.iter()
            .map(|(k, seeds)| {
                let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
                let word = if seeds.len() == 1 { "seed" } else { "seeds" };
                format!("{} {k} ({word} {})", seeds.len(), list.join(", "))
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The study's options (see the module's documentation).
struct Options {
    thesis: bool,
    sets: Vec<String>,
    seeds: u64,
    speedup: bool,
    oracle: bool,
    /// The current frozen at its first field (`[current] update_rate = 0`).
    frozen: bool,
    out: std::path::PathBuf,
}

fn options(root: &std::path::Path) -> Options {
    let mut o = Options {
        thesis: false,
        sets: Vec::new(),
        seeds: 20,
        speedup: true,
        oracle: true,
        frozen: false,
        out: root.join("docs/orpp_study.md"),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--preset" => {
                let v = args.next().expect("--preset needs a value");
                assert!(v == "thesis" || v == "mission", "--preset thesis|mission");
                o.thesis = v == "thesis";
            }
            "--set" => o.sets.push(args.next().expect("--set KEY=VALUE")),
            "--seeds" => o.seeds = args.next().and_then(|v| v.parse().ok()).expect("--seeds N"),
            "--no-speedup" => o.speedup = false,
            "--no-oracle" => o.oracle = false,
            "--frozen-current" => o.frozen = true,
            "--out" => o.out = args.next().expect("--out FILE").into(),
            other => panic!("unknown option {other}"),
        }
    }
    o
}

/// A scenario file with the study's `[orpp]` overrides and preset applied.
fn scenario_file(text: &str, o: &Options) -> ScenarioFile {
    let mut table: toml::Table = toml::from_str(text).unwrap();
    let orpp = table
        .entry("orpp")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .unwrap();
    for kv in &o.sets {
        let one: toml::Table = toml::from_str(kv).unwrap_or_else(|e| panic!("--set {kv}: {e}"));
        orpp.extend(one);
    }
    let mut file: ScenarioFile = toml::Value::Table(table).try_into().unwrap();
    if o.thesis {
        file.orpp = file.orpp.thesis();
    }
    if o.frozen {
        file.current.update_rate = 0.0;
    }
    file
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = options(&root);
    let seeds: Vec<u64> = (1..=opts.seeds).collect();
    let mut md = String::new();
    let cmd: Vec<String> = std::env::args().skip(1).collect();
    let settings = if opts.thesis {
        "the thesis preset (population 100, 100 iterations, every candidate at the reference fidelity; re-plans 40 warm-started iterations)".to_string()
    } else {
        "the scenario files' `[orpp]` settings (the defaults: stagnation stops, first-plan and re-plan populations of their own, search fidelity verified at the reference)".to_string()
    };
    writeln!(md, "# ORPP study\n\nGenerated by `cargo run --release -p armsp --example orpp_study{}` (2-core machine, runs in parallel over seeds). \
        Each scenario file in `configs/orpp/` is run with seeds 1–{} for each algorithm under {settings}{}; 7 control points, \
        re-planning at every field update. *Feasible* means the executed leg reached the target with no \
        constraint violated under the true world and no collision; the reference time is the grid planner's (32-neighbour stencil, 20 m) \
        at the start of the leg. *CPU* is the planning thread's, for the whole leg and for its first plan; *fidelity p99* the 99th percentile \
        of |search cost / reference cost − 1| over every verified plan of the leg's seeds. *Failures* names each failed leg's cause: no feasible first plan (with the constraints the best \
        path still broke; the vehicle does not set off), a collision with an obstacle's true sphere, or a limit broken while flying in the true world.\n",
        if cmd.is_empty() { String::new() } else { format!(" -- {}", cmd.join(" ")) },
        opts.seeds,
        if opts.sets.is_empty() { String::new() } else { format!(", with {}", opts.sets.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")) },
    ).unwrap();
    writeln!(md, "*Oracle*: the leg's minimum time in the true, time-varying world with perfect foresight (`armsp_orpp::oracle`: any-angle label setting on \
        a 20 m grid with depth levels every 25 m, the field of each update, the obstacles' true tracks, holding station allowed; docs/MODEL.md). *Bias* is how much its time \
        changed from the 40 m grid to the 20 m one, relative; *below oracle* lists the seeds whose executed leg was faster than the oracle by more than that.\n").unwrap();
    writeln!(md, "| scenario | algorithm | feasible | median time / reference | worst time / reference | median time / oracle | best time / oracle | median oracle bias | below oracle | median re-plans | median CPU s | median first-plan CPU s | fidelity p99 | failures |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|").unwrap();
    for (si, text) in SCENARIOS.iter().enumerate() {
        let file = scenario_file(text, &opts);
        // The oracle of each seed's leg: one true world per seed, whichever algorithm flies it.
        let oracles: Vec<Option<(f64, f64)>> = if opts.oracle {
            seeds
                .par_iter()
                .map(|&seed| {
                    let world = ScenarioWorld::build(&file, seed).unwrap();
                    armsp_orpp::oracle::estimate(
                        &world.world(),
                        &file.orpp,
                        world.start,
                        world.target,
                        file.scenario.t0_s,
                        &armsp_orpp::oracle::OracleSettings::default(),
                    )
                    .map(|o| (o.time_s, o.bias_s))
                })
                .collect()
        } else {
            vec![None; seeds.len()]
        };
        for alg in OrppAlgorithm::ALL {
            let rows: Vec<Row> = seeds
                .par_iter()
                .zip(&oracles)
                .map(|(&seed, &oracle)| {
                    let world = ScenarioWorld::build(&file, seed).unwrap();
                    let t0 = file.scenario.t0_s;
                    let snap = world.current.snapshot(t0);
                    let est = world.world().sense_obstacles(&world.start, t0);
                    let view = world.view(&snap, &est, t0);
                    let reference = LegProblem::new(view, &file.orpp, world.start, world.target)
                        .ok()
                        .and_then(|l| armsp_orpp::reference::plan(&l))
                        .map(|r| r.eval.time_s);
                    let leg = execute_leg(
                        &world.world(),
                        &file.orpp,
                        LegRequest {
                            start: world.start,
                            target: world.target,
                            t_start: t0,
                            seed,
                            initial: None,
                            deadline_s: None,
                            way_round: false,
                            refuges: Vec::new(),
                        },
                        &armsp_orpp::planner::factory(alg, &file.orpp),
                    )
                    .unwrap();
                    let failure = failure_class(&leg);
                    Row {
                        feasible: failure.is_empty(),
                        failure,
                        seed,
                        time: leg.time_s,
                        reference,
                        oracle,
                        replans: leg.replans,
                        cpu: leg.cpu_s,
                        first_cpu: leg.plans.first().map_or(0.0, |p| p.cpu_s),
                        fidelity: leg
                            .plans
                            .iter()
                            .filter_map(|p| p.fidelity.map(|f| f.relative_error().abs()))
                            .collect(),
                    }
                })
                .collect();
            let ok = rows.iter().filter(|r| r.feasible).count();
            let mut ratios: Vec<f64> = rows
                .iter()
                .filter(|r| r.feasible)
                .filter_map(|r| r.reference.map(|t| r.time / t))
                .collect();
            let worst = ratios.iter().copied().fold(f64::NAN, f64::max);
            let mut over_oracle: Vec<f64> = rows
                .iter()
                .filter(|r| r.feasible)
                .filter_map(|r| r.oracle.map(|(t, _)| r.time / t))
                .collect();
            let best_over_oracle = over_oracle.iter().copied().fold(f64::NAN, f64::min);
            // Legs flown faster than the oracle by more than its stated bias (a bug in one of
            // the two, were there any).
            let below: Vec<String> = rows
                .iter()
                .filter(|r| r.feasible)
                .filter_map(|r| r.oracle.map(|(t, b)| (r, t, b)))
                .filter(|(r, t, b)| r.time < t - b.abs() - 1e-6)
                .map(|(r, _, _)| r.seed.to_string())
                .collect();
            let mut bias: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.oracle.map(|(t, b)| b / t))
                .collect();
            let mut replans: Vec<f64> = rows.iter().map(|r| r.replans as f64).collect();
            let mut cpu: Vec<f64> = rows.iter().map(|r| r.cpu).collect();
            let mut first: Vec<f64> = rows.iter().map(|r| r.first_cpu).collect();
            let mut fid: Vec<f64> = rows
                .iter()
                .flat_map(|r| r.fidelity.iter().copied())
                .collect();
            fid.sort_by(f64::total_cmp);
            let p99 = fid
                .get(((0.99 * fid.len().saturating_sub(1) as f64).round()) as usize)
                .copied()
                .unwrap_or(f64::NAN);
            writeln!(
                md,
                "| {} | {} | {ok} / {} | {:.3} | {:.3} | {} | {:.0} | {:.2} | {:.3} | {:.1e} | {} |",
                si + 1,
                alg.name(),
                rows.len(),
                median(&mut ratios),
                worst,
                if opts.oracle {
                    format!(
                        "{:.3} | {:.3} | {:.2} % | {}",
                        median(&mut over_oracle),
                        best_over_oracle,
                        100.0 * median(&mut bias),
                        if below.is_empty() { "none".to_string() } else { below.join(", ") }
                    )
                } else {
                    "— | — | — | —".to_string()
                },
                median(&mut replans),
                median(&mut cpu),
                median(&mut first),
                p99,
                failure_summary(&rows)
            )
            .unwrap();
            println!(
                "scenario {} {}: {ok}/{} feasible",
                si + 1,
                alg.name(),
                rows.len()
            );
        }
    }
    if !opts.speedup {
        std::fs::write(&opts.out, md).unwrap();
        println!("wrote {}", opts.out.display());
        return;
    }
    // Re-planning speed-up: plan at t0, then at the first update plan again from the same
    // point cold (random start, 100 iterations) and warm (seeded with the first plan).
    writeln!(md, "\n## Re-planning speed-up\n\nAt the first field update (t0 + 60 s), from the point the vehicle has reached on its first plan: a cold start \
        (random population, 100 iterations) against a warm start (the rest of the first plan in the population). *Iterations to match* is how many \
        iterations the warm start needed for its best cost to reach the cold start's final best (0: its seed already did); median over seeds 1–10.\n").unwrap();
    writeln!(md, "| scenario | algorithm | median iterations to match | matched within 100 |\n|---|---|---|---|").unwrap();
    for (si, text) in SCENARIOS.iter().enumerate() {
        let file = scenario_file(text, &opts);
        for alg in OrppAlgorithm::ALL {
            let res: Vec<Option<usize>> = (1..=10u64)
                .into_par_iter()
                .map(|seed| {
                    let world = ScenarioWorld::build(&file, seed).unwrap();
                    let cfg = &file.orpp;
                    let t0 = file.scenario.t0_s;
                    let region = [0.0, 0.0, world.map.width_m(), world.map.height_m()];
                    let g0 = CurrentGrid::build(Arc::new(world.current.snapshot(t0)), region, 20.0);
                    let est0 = world.world().sense_obstacles(&world.start, t0);
                    let leg0 =
                        LegProblem::new(world.view(&g0, &est0, t0), cfg, world.start, world.target)
                            .unwrap();
                    let p0 = armsp_orpp::plan_builtin(&leg0, alg, &cfg.plan_budget(), seed, vec![])
                        .unwrap();
                    // Where the vehicle is at the first update.
                    let t1 = t0 + world.current.config().update_period_s;
                    let k = p0.samples.iter().position(|s| s.t >= t1 - t0)?;
                    let pos = armsp_environment::Vec3::new(
                        p0.samples[k].x,
                        p0.samples[k].y,
                        p0.samples[k].z,
                    );
                    let g1 = CurrentGrid::build(Arc::new(world.current.snapshot(t1)), region, 20.0);
                    let est1 = world.world().sense_obstacles(&pos, t1);
                    let leg1 =
                        LegProblem::new(world.view(&g1, &est1, t1), cfg, pos, world.target).ok()?;
                    let cold = Executor::new(&leg1, armsp_orpp::planner::solver(alg, cfg))
                        .termination(Termination::iterations(100))
                        .seed(seed + 100)
                        .run()
                        .unwrap();
                    let rest: Vec<armsp_environment::Vec3> = p0.samples[k..]
                        .iter()
                        .map(|s| armsp_environment::Vec3::new(s.x, s.y, s.z))
                        .collect();
                    let warm = Executor::new(&leg1, armsp_orpp::planner::solver(alg, cfg))
                        .termination(Termination::iterations(100))
                        .seed(seed + 100)
                        .warm_start(vec![leg1.follow_polyline(&rest)])
                        .run()
                        .unwrap();
                    warm.history
                        .iter()
                        .find(|h| h.best <= cold.best_cost)
                        .map(|h| h.iteration)
                })
                .collect();
            let matched = res.iter().filter(|r| r.is_some()).count();
            let mut its: Vec<f64> = res.iter().map(|r| r.map_or(101.0, |i| i as f64)).collect();
            writeln!(
                md,
                "| {} | {} | {:.0} | {matched} / {} |",
                si + 1,
                alg.name(),
                median(&mut its),
                res.len()
            )
            .unwrap();
            println!("speed-up scenario {} {}: done", si + 1, alg.name());
        }
    }
    std::fs::write(&opts.out, md).unwrap();
    println!("wrote {}", opts.out.display());
}
