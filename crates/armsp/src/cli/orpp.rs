//! `armsp orpp`: one leg of thesis §4.5's scenarios (or a scenario file) planned, executed and
//! re-planned by each algorithm.

use std::path::PathBuf;

use anyhow::Context as _;
use serde::Serialize;

use armsp_environment::builtin;
use armsp_orpp::oracle::OraclePath;
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{ExecutedLeg, OrppAlgorithm, PathSample, Violations};
use armsp_viz::plot::{LineChart, PALETTE, Region, Series};
use armsp_viz::{Anchor, Color, Figure, Stroke};

use crate::outputs::{OutDir, Pictures};
use crate::render::{self, MapView};
use crate::scenarios::{self, ScenarioSource};

/// Algorithm choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AlgArg {
    /// Particle swarm.
    Pso,
    /// Biogeography-based optimisation.
    Bbo,
    /// Differential evolution.
    De,
    /// Firefly algorithm.
    Fa,
    /// All four.
    All,
}

/// Search presets (SPEC §4, termination).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// The configuration's settings (by default: stagnation stops, multi-fidelity search).
    Mission,
    /// Fixed 100 × 100 searches at the reference fidelity (thesis §4.5).
    Thesis,
}

/// Arguments of `armsp orpp`.
#[derive(Debug, Clone, clap::Args)]
pub struct OrppArgs {
    /// A built-in scenario of thesis §4.5 (configs/orpp/scenarioN.toml).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=4), conflicts_with = "config")]
    scenario: Option<u8>,
    /// A scenario file (TOML with [scenario], [current], [obstacles], [orpp]).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Algorithm(s).
    #[arg(long, value_enum, default_value_t = AlgArg::All)]
    algorithm: AlgArg,
    /// Seed of the world (current, obstacles) and of the planners.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How searches are run: `mission` (the configuration's: stagnation stops, cheap search
    /// fidelity verified at the reference) or `thesis` (fixed 100 × 100 searches, every
    /// candidate at the reference fidelity, as thesis §4.5).
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// Also compute the leg's oracle: the minimum time in the true, time-varying world with
    /// perfect foresight (`oracle_time_s`, and `oracle_bias_s`, its change when the grid is
    /// halved). Seconds of CPU per leg.
    #[arg(long)]
    oracle: bool,
    /// Print a JSON array of results.
    #[arg(long)]
    json: bool,
    /// Output directory: orpp.json (the results of --json) and the picture orpp.png (map,
    /// current, obstacles, paths and the state histories).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Pictures in --out: png, svg or none.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Serialize)]
struct P3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct MapRef {
    chart: String,
    x0: f64,
    y0: f64,
    cell_m: f64,
}

#[derive(Serialize)]
struct SampleOut {
    t: f64,
    x: f64,
    y: f64,
    z: f64,
    u: f64,
    v: f64,
    psi: f64,
    theta: f64,
}

/// A point of the oracle's path.
#[derive(Clone, Copy, Serialize)]
struct OraclePointOut {
    t: f64,
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct ResultOut {
    algorithm: String,
    feasible: bool,
    reached: bool,
    reason: Option<String>,
    path_time_s: f64,
    path_length_m: f64,
    planned_time_s: f64,
    expected_time_s: Option<f64>,
    violations: Violations,
    collisions: usize,
    replans: usize,
    replan_attempts: usize,
    cpu_s: f64,
    reference_time_s: Option<f64>,
    /// The oracle's time (with `--oracle`; `null` without, or where it finds no path).
    oracle_time_s: Option<f64>,
    /// How much the oracle's time changed when its grid was halved.
    oracle_bias_s: Option<f64>,
    /// The oracle's path (positions with their mission times `t`), the same for every
    /// algorithm; empty without `--oracle`.
    oracle_path: Vec<OraclePointOut>,
    seed: u64,
    start: P3,
    target: P3,
    map: MapRef,
    plans: Vec<PlanOut>,
    samples: Vec<SampleOut>,
}

/// One (re-)plan of the leg: when, whether adopted, its cost at both fidelities and its work.
#[derive(Serialize)]
struct PlanOut {
    t_s: f64,
    kind: armsp_orpp::PlanKind,
    adopted: bool,
    feasible: bool,
    time_s: f64,
    cost: f64,
    search_cost: Option<f64>,
    candidates_verified: Option<usize>,
    evals: usize,
    iterations: usize,
    stop: Option<armsp_metaheur::StopReason>,
    cpu_s: f64,
}

fn load(a: &OrppArgs) -> anyhow::Result<ScenarioFile> {
    let src = match (&a.scenario, &a.config) {
        (Some(n), _) => ScenarioSource::Builtin(usize::from(*n)),
        (None, Some(p)) => ScenarioSource::File(p),
        (None, None) => {
            eprintln!("armsp orpp: no --scenario or --config given: running built-in scenario 4");
            ScenarioSource::Builtin(4)
        }
    };
    Ok(scenarios::load(src)?.0)
}

pub fn run(a: OrppArgs) -> anyhow::Result<()> {
    let pool = super::run::pool(a.threads)?;
    pool.install(|| run_in_pool(a))
}

fn run_in_pool(a: OrppArgs) -> anyhow::Result<()> {
    let mut file = load(&a)?;
    if a.preset == Some(PresetArg::Thesis) {
        file.orpp = file.orpp.thesis();
    }
    let world = ScenarioWorld::build(&file, a.seed)?;
    let outdir = a
        .out
        .as_deref()
        .map(|d| OutDir::with_pictures(d, a.pictures))
        .transpose()?;
    let algs: Vec<OrppAlgorithm> = match a.algorithm {
        AlgArg::Pso => vec![OrppAlgorithm::Pso],
        AlgArg::Bbo => vec![OrppAlgorithm::Bbo],
        AlgArg::De => vec![OrppAlgorithm::De],
        AlgArg::Fa => vec![OrppAlgorithm::Fa],
        AlgArg::All => OrppAlgorithm::ALL.to_vec(),
    };
    let reference = reference_time(&world);
    let spec = &file.scenario;
    let oracle = if a.oracle {
        armsp_orpp::oracle::estimate(
            &world.world(),
            &file.orpp,
            world.start,
            world.target,
            spec.t0_s,
            &armsp_orpp::oracle::OracleSettings::default(),
        )
    } else {
        None
    };
    // The oracle's path as written for every algorithm's result.
    let oracle_path: Vec<OraclePointOut> = oracle.as_ref().map_or_else(Vec::new, |o| {
        o.path
            .path
            .iter()
            .map(|(p, t)| OraclePointOut {
                t: *t,
                x: p.x,
                y: p.y,
                z: p.z,
            })
            .collect()
    });
    let mut results = Vec::new();
    for alg in &algs {
        let leg = world
            .fly(&file.orpp, *alg, a.seed)
            .with_context(|| format!("{} on {}", alg.name(), spec.name))?;
        results.push((*alg, leg));
    }
    let out: Vec<ResultOut> = results
        .iter()
        .map(|(alg, l)| ResultOut {
            algorithm: alg.name().into(),
            feasible: l.feasible && l.true_violations.none() && l.collisions == 0,
            reached: l.reached,
            reason: flown_reason(l),
            path_time_s: l.time_s,
            path_length_m: l.length_m,
            planned_time_s: l.planned_time_s,
            expected_time_s: spec.expected_time_s,
            violations: l.true_violations,
            collisions: l.collisions,
            replans: l.replans,
            replan_attempts: l.replan_attempts,
            cpu_s: l.cpu_s,
            reference_time_s: reference,
            oracle_time_s: oracle.as_ref().map(|o| o.time_s),
            oracle_bias_s: oracle.as_ref().map(|o| o.bias_s),
            oracle_path: oracle_path.clone(),
            seed: a.seed,
            plans: l
                .plans
                .iter()
                .map(|p| PlanOut {
                    t_s: p.t_s,
                    kind: p.kind,
                    adopted: p.adopted,
                    feasible: p.eval.feasible,
                    time_s: p.eval.time_s,
                    cost: p.eval.cost,
                    search_cost: p.fidelity.map(|f| f.search_cost),
                    candidates_verified: p.fidelity.map(|f| f.verified),
                    evals: p.evals,
                    iterations: p.iterations,
                    stop: p.stop,
                    cpu_s: p.cpu_s,
                })
                .collect(),
            start: P3 {
                x: world.start.x,
                y: world.start.y,
                z: world.start.z,
            },
            target: P3 {
                x: world.target.x,
                y: world.target.y,
                z: world.target.z,
            },
            map: MapRef {
                chart: format!("{}.png", spec.chart.trim_start_matches("builtin:")),
                x0: world.map.origin_m().0,
                y0: world.map.origin_m().1,
                cell_m: world.map.cell_m(),
            },
            samples: l
                .samples
                .iter()
                .map(|s| SampleOut {
                    t: s.t,
                    x: s.x,
                    y: s.y,
                    z: s.z,
                    u: s.u,
                    v: s.v,
                    psi: s.psi,
                    theta: s.theta,
                })
                .collect(),
        })
        .collect();
    // The JSON of every sample, made only when printed or written.
    let json = if a.json || outdir.is_some() {
        serde_json::to_string(&out)?
    } else {
        String::new()
    };
    if a.json {
        outln!("{json}");
    } else {
        outln!(
            "{} — seed {}, leg {:.0} m straight, reference time {}",
            spec.name,
            a.seed,
            (world.target - world.start).norm(),
            reference.map_or("none".into(), |t| format!("{t:.1} s"))
        );
        outln!(
            "{:<5} {:>9} {:>8} {:>10} {:>10} {:>8} {:>8} {:>8}  note",
            "alg",
            "feasible",
            "reached",
            "time s",
            "length m",
            "replans",
            "collide",
            "cpu s"
        );
        for o in &out {
            outln!(
                "{:<5} {:>9} {:>8} {:>10.1} {:>10.1} {:>8} {:>8} {:>8.3}  {}",
                o.algorithm,
                o.feasible,
                o.reached,
                o.path_time_s,
                o.path_length_m,
                o.replans,
                o.collisions,
                o.cpu_s,
                o.reason.clone().unwrap_or_default()
            );
        }
        if let Some(t) = spec.expected_time_s {
            outln!("expected time of the leg T_ε = {t} s");
        }
        if a.oracle {
            match &oracle {
                Some(o) => outln!(
                    "oracle (true world, perfect foresight): {:.1} s ({:.1} s on the grid twice as coarse; held station {:.0} s)",
                    o.time_s,
                    o.coarse_time_s,
                    o.path.wait_s
                ),
                None => outln!("oracle: no path to the target in the true world"),
            }
        }
    }
    if let Some(dir) = outdir {
        dir.write("orpp.json", json.as_bytes())?;
        if dir.pictures() != Pictures::None {
            let fig = plot(
                &world,
                &results,
                reference,
                oracle.as_ref().map(|o| &o.path),
            )?;
            dir.figure("orpp", || fig)?;
        }
        let d = dir.commit()?;
        if !a.json {
            outln!("outputs → {}", d.display());
        }
    }
    Ok(())
}

/// Why a leg failed: the planner's reason when it found no feasible path, otherwise what went
/// wrong when it was flown in the true world (collisions, violated limits); `None` for a
/// successful leg.
fn flown_reason(l: &armsp_orpp::ExecutedLeg) -> Option<String> {
    let f = l.failures();
    (!f.is_empty()).then(|| {
        f.iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("; ")
    })
}

/// The grid reference planner's time for the scenario's leg at its start.
pub(crate) fn reference_time(world: &ScenarioWorld) -> Option<f64> {
    let snap = world.current.snapshot(world.file.scenario.t0_s);
    let est = world
        .world()
        .sense_obstacles(&world.start, world.file.scenario.t0_s);
    let view = armsp_orpp::LegView {
        map: &world.map,
        mask: &world.mask,
        current: &snap,
        obstacles: &est,
        t0: world.file.scenario.t0_s,
        incoming: None,
    };
    let leg =
        armsp_orpp::LegProblem::new(view, &world.file.orpp, world.start, world.target).ok()?;
    armsp_orpp::reference::plan(&leg).map(|r| r.eval.time_s)
}

/// Obstacles where they stand when the leg ends (those at its start are [`render::OBSTACLE`]).
const OBSTACLE_END: Color = Color::rgb(140, 86, 75);

/// One row of the leg picture's legend at `(x, y)`: a stroke's sample and its text.
fn legend_row(fig: &mut Figure, (x, y): (f64, f64), stroke: Stroke, text: String) {
    fig.rect(
        x - 4.0,
        y - 11.0,
        230.0,
        15.0,
        Some(Color::rgba(255, 255, 255, 200)),
        None,
    );
    fig.line((x, y - 3.0), (x + 16.0, y - 3.0), stroke);
    fig.text(x + 20.0, y, text, 9.0, render::INK, Anchor::Start);
}

/// The oracle's line in the leg picture.
const ORACLE_INK: Color = Color::rgb(20, 20, 20);

/// The leg picture (thesis Figures 4.7, 4.9, 4.11 and 4.13), with the oracle's path dotted in
/// black when it was computed.
pub(crate) fn plot(
    world: &ScenarioWorld,
    results: &[(OrppAlgorithm, ExecutedLeg)],
    reference: Option<f64>,
    oracle: Option<&OraclePath>,
) -> anyhow::Result<Figure> {
    let oracle_stroke = Stroke::dashed(ORACLE_INK, 1.6, 2.0);
    let spec = &world.file.scenario;
    let side = 640.0;
    let view = MapView::new(&world.map, side, 20.0, 40.0);
    let mut fig = Figure::new(
        (view.w + 100.0 + 520.0) as usize,
        (view.h + 70.0).max(640.0) as usize,
    );
    let chart = builtin::chart(&spec.chart)?;
    let raster = if spec.coast {
        render::chart_raster(&chart, &world.map)
    } else {
        render::classified_raster(&world.map)
    };
    render::draw_map(&mut fig, &view, raster, 0.35);
    let snap = world.current.snapshot(spec.t0_s);
    let peak = world.current.nominal_peak_mps().max(1e-9);
    render::draw_current(
        &mut fig,
        &view,
        Some(&world.map),
        &snap,
        world.start.z,
        22,
        peak,
    );
    render::colour_bar(
        &mut fig,
        view.left + view.w + 14.0,
        view.top + 20.0,
        200.0,
        peak,
        "current m/s",
    );
    if let Some((_, first)) = results.first() {
        render::draw_obstacle_states(&mut fig, &view, &first.obstacles_start, render::OBSTACLE);
        render::draw_obstacle_states(&mut fig, &view, &first.obstacles_end, OBSTACLE_END);
    }
    for (i, (_, leg)) in results.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        for (j, plan) in leg.plans.iter().enumerate() {
            let pts: Vec<armsp_environment::Vec3> = plan
                .points
                .iter()
                .map(|p| armsp_environment::Vec3::new(p[0], p[1], p[2]))
                .collect();
            let st = if j == 0 {
                Stroke::dashed(c.with_alpha(200), 1.2, 5.0)
            } else {
                Stroke::solid(c.with_alpha(if plan.adopted { 110 } else { 40 }), 1.0)
            };
            render::draw_path(&mut fig, &view, &pts, st);
        }
        let exec: Vec<armsp_environment::Vec3> = leg
            .samples
            .iter()
            .map(|s| armsp_environment::Vec3::new(s.x, s.y, s.z))
            .collect();
        render::draw_path(&mut fig, &view, &exec, Stroke::solid(c, 2.4));
    }
    if let Some(o) = oracle {
        let pts: Vec<armsp_environment::Vec3> = o.path.iter().map(|(p, _)| *p).collect();
        render::draw_path(&mut fig, &view, &pts, oracle_stroke);
    }
    render::mark_start_destination(&mut fig, &view, world.start, world.target);
    render::scale_bar(&mut fig, &view);
    fig.text(
        view.left,
        24.0,
        format!(
            "{}  (reference time {})",
            spec.name,
            reference.map_or("—".into(), |t| format!("{t:.0} s"))
        ),
        11.0,
        render::INK,
        Anchor::Start,
    );
    // Legend.
    let lx = view.left + 8.0;
    let mut ly = view.top + 16.0;
    for (i, (alg, leg)) in results.iter().enumerate() {
        let text = if leg.feasible {
            format!(
                "{}: {:.0} s, {} re-plans",
                alg.name(),
                leg.time_s,
                leg.replans
            )
        } else {
            format!(
                "{}: not flown (no feasible plan; panels: its plan)",
                alg.name()
            )
        };
        let c = PALETTE[i % PALETTE.len()];
        legend_row(&mut fig, (lx, ly), Stroke::solid(c, 3.0), text);
        ly += 15.0;
    }
    if let Some(o) = oracle {
        let text = format!("oracle (perfect foresight): {:.0} s", o.time_s);
        legend_row(&mut fig, (lx, ly), oracle_stroke, text);
        ly += 15.0;
    }
    fig.rect(
        lx - 4.0,
        ly - 11.0,
        230.0,
        30.0,
        Some(Color::rgba(255, 255, 255, 200)),
        None,
    );
    fig.text(
        lx,
        ly,
        "dashed: first plan; thin: re-plans",
        8.0,
        render::INK,
        Anchor::Start,
    );
    fig.text(
        lx,
        ly + 13.0,
        "obstacles: grey at start, brown at end",
        8.0,
        render::INK,
        Anchor::Start,
    );
    // State histories against their limits (thesis Figure 4.16).
    let veh = &world.file.orpp.vehicle;
    type Panel = (
        &'static str,
        &'static str,
        fn(&PathSample) -> f64,
        Vec<(f64, String)>,
    );
    let panels: [Panel; 4] = [
        (
            "surge u",
            "m/s",
            |s| s.u,
            vec![(veh.surge_max_mps, "u max".into())],
        ),
        (
            "sway v",
            "m/s",
            |s| s.v,
            vec![
                (veh.sway_max_mps, "v max".into()),
                (-veh.sway_max_mps, "v min".into()),
            ],
        ),
        (
            "pitch theta",
            "deg",
            |s| s.theta.to_degrees(),
            vec![
                (veh.pitch_max_deg, "max".into()),
                (-veh.pitch_max_deg, "min".into()),
            ],
        ),
        (
            "yaw rate",
            "deg/s",
            |s| s.psi_rate.to_degrees(),
            vec![
                (veh.yaw_rate_max_deg_s, "max".into()),
                (-veh.yaw_rate_max_deg_s, "min".into()),
            ],
        ),
    ];
    let px = view.left + view.w + 80.0;
    let ph = (fig.height() as f64 - 40.0) / 4.0;
    for (k, (title, unit, f, limits)) in panels.into_iter().enumerate() {
        let series = results
            .iter()
            .enumerate()
            .map(|(i, (_, leg))| {
                // A leg that never set off shows its infeasible first plan's states (the map's
                // legend says so; the panels share that legend).
                let states = if leg.samples.is_empty() && !leg.planned_samples.is_empty() {
                    &leg.planned_samples
                } else {
                    &leg.samples
                };
                Series::new(
                    "",
                    states.iter().map(|s| (s.t, f(s))).collect(),
                    PALETTE[i % PALETTE.len()],
                )
            })
            .collect();
        let chart = LineChart {
            title: title.into(),
            xlabel: if k == 3 {
                "time s".into()
            } else {
                String::new()
            },
            ylabel: unit.into(),
            series,
            limits,
            y_range: None,
        };
        chart.draw(
            &mut fig,
            Region {
                x: px,
                y: 20.0 + k as f64 * ph,
                w: 500.0,
                h: ph,
            },
        );
    }
    Ok(fig)
}
