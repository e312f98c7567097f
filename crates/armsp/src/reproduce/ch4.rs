//! Chapter 4 of the thesis (§4.5): the ORPP on its four scenario legs.
//!
//! - **Figures 4.8, 4.10, 4.12, 4.15**: the best path cost `C_℘` (4-17) and its collision
//!   violation (metres through the dilated coast plus obstacle penetration, integrated) after
//!   each of the 100 iterations of a first plan, for PSO, BBO, DE and FA, the median over the
//!   seeds. These searches run as the thesis runs them (`orpp.preset = "thesis"`: populations
//!   of 100, 100 iterations, the reference fidelity, no stagnation stop), so the curves have the
//!   thesis's length; the planner's own mission budget stops earlier (docs/MODEL.md).
//! - **Figures 4.7, 4.9, 4.11, 4.13**: each scenario's leg planned, flown and re-planned in the
//!   true, time-varying world by the four algorithms (seed 1), drawn over its map and current.
//! - **Figure 4.14**: the flown path time of each algorithm on scenario 4 against `T_ε`, over
//!   the seeds; **Figure 4.16**: surge, sway, pitch and yaw rate along the flown paths of
//!   scenario 4 (seed 1) against their limits; **Figure 4.17**: the same four states of the
//!   best path after each iteration of scenario 4's first plans (its mean along the path, and
//!   error bars from its least to its largest value), the median over the seeds.
//!
//! The flights use the scenario files' own settings (the mission preset), as `armsp orpp
//! --scenario N` flies them.

use std::fmt::Write as _;
use std::sync::Mutex;

use armsp_metaheur::{Bounds, Executor, IterRecord, Problem, Termination};
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{ExecutedLeg, LegProblem, OrppAlgorithm};
use armsp_viz::Figure;
use armsp_viz::plot::{BoxPlot, LineChart, PALETTE, Region, Series, quantile};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::ArmspError;
use crate::progress::Progress;
use crate::scenarios::ORPP_SCENARIOS;

/// How much of chapter 4 to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    /// Seeds of every scenario and algorithm.
    pub seeds: Vec<u64>,
}

impl Settings {
    /// 20 seeds from `seed` (1–20 with the default seed, the ORPP study's, docs/orpp_study.md).
    pub fn full(seed: u64) -> Settings {
        Settings {
            seeds: (seed..seed + 20).collect(),
        }
    }

    /// 3 seeds from `seed`.
    pub fn quick(seed: u64) -> Settings {
        Settings {
            seeds: (seed..seed + 3).collect(),
        }
    }
}

/// One seed of one algorithm on one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// Scenario, 1 to 4.
    pub scenario: usize,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Seed.
    pub seed: u64,
    /// Best cost after the initial population and each iteration of the thesis-budget first
    /// plan.
    pub best_cost: Vec<f64>,
    /// The collision violation of that best path after each iteration.
    pub best_collision: Vec<f64>,
    /// On scenario 4 (Figure 4.17), the surge, |sway|, |pitch| (degrees) and |yaw rate|
    /// (degrees per second) of that best path after each iteration;
    /// empty on the other scenarios.
    pub best_states: Vec<[Band; 4]>,
    /// The flown leg: reached, no collision, no limit broken.
    pub feasible: bool,
    /// Flown path time, seconds.
    pub path_time_s: f64,
    /// Re-plans in flight.
    pub replans: usize,
    /// CPU of the flight's plans, seconds.
    pub cpu_s: f64,
}

/// The spread of one state along a path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Mean over the path's reference samples.
    pub mean: f64,
    /// Least value.
    pub lo: f64,
    /// Largest value.
    pub hi: f64,
}

impl Band {
    /// The band of `f` over `samples`; NaN fields when there are none.
    fn of(samples: &[armsp_orpp::PathSample], f: State) -> Band {
        if samples.is_empty() {
            return Band {
                mean: f64::NAN,
                lo: f64::NAN,
                hi: f64::NAN,
            };
        }
        let (mut sum, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for v in samples.iter().map(f) {
            sum += v;
            lo = lo.min(v);
            hi = hi.max(v);
        }
        Band {
            mean: sum / samples.len() as f64,
            lo,
            hi,
        }
    }
}

/// The vehicle states of Figures 4.16 and 4.17: name, unit, value along a path.
const STATES: [(&str, &str, State); 4] = [
    ("surge", "m/s", |s| s.u),
    ("sway", "m/s", |s| s.v.abs()),
    ("pitch", "deg", |s| s.theta.abs().to_degrees()),
    ("yaw rate", "deg/s", |s| s.psi_rate.abs().to_degrees()),
];

/// The vehicle's limits on [`STATES`], in their units.
fn state_limits(veh: &armsp_orpp::VehicleConfig) -> [f64; 4] {
    [
        veh.surge_max_mps,
        veh.sway_max_mps,
        veh.pitch_max_deg,
        veh.yaw_rate_max_deg_s,
    ]
}

/// The four algorithms' flights of one leg.
type Flights = Vec<(OrppAlgorithm, ExecutedLeg)>;
/// A scenario's world and its flights, for the pictures.
type Picture = (ScenarioWorld, Flights);
/// A curve of a run, and the scale it is drawn in.
type Curve = fn(&Run) -> &Vec<f64>;
type Scale = fn(f64) -> f64;
/// A state along a flown path.
type State = fn(&armsp_orpp::PathSample) -> f64;

/// Everything chapter 4 measured.
pub struct Ch4 {
    /// What was run.
    pub settings: Settings,
    /// Every run, scenario by scenario.
    pub runs: Vec<Run>,
    /// Seed 1's flights of each scenario (for the pictures), by algorithm.
    pictures: Vec<Option<Picture>>,
    /// `T_ε` of each scenario (seconds), when the scenario states it.
    expected: Vec<Option<f64>>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// The best of a watched search: cost, collision violation and decision vector.
struct Best {
    cost: f64,
    collision: f64,
    x: Vec<f64>,
}

/// The leg with its evaluations watched: the best cost seen, its collision violation and
/// (when the states are asked for) its decision vector.
struct Watched<'l, 'a> {
    leg: &'l LegProblem<'a, armsp_environment::current::CurrentGrid>,
    keep_x: bool,
    best: Mutex<Best>,
}

impl Problem for Watched<'_, '_> {
    fn bounds(&self) -> &Bounds {
        self.leg.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        let e = self.leg.evaluate_search(x);
        if let Ok(mut b) = self.best.lock()
            && e.cost < b.cost
        {
            b.cost = e.cost;
            b.collision = e.violations.land + e.violations.obstacle;
            if self.keep_x {
                b.x.clear();
                b.x.extend_from_slice(x);
            }
        }
        e.cost
    }
}

fn scenario_file(k: usize) -> Result<ScenarioFile, ArmspError> {
    toml::from_str(ORPP_SCENARIOS[k])
        .map_err(|e| ArmspError::Config(format!("built-in scenario {}: {e}", k + 1)))
}

fn orpp_error(what: String) -> impl Fn(armsp_orpp::OrppError) -> ArmspError {
    move |e| ArmspError::Mission(format!("{what}: {e}"))
}

/// What a watched first plan recorded after each iteration.
struct History {
    best_cost: Vec<f64>,
    best_collision: Vec<f64>,
    best_states: Vec<[Band; 4]>,
}

/// The thesis-budget first plan of one seed, watched iteration by iteration; with `states`,
/// the [`STATES`] of the best path too (evaluated at the reference fidelity whenever the best
/// changes).
fn convergence(
    file: &ScenarioFile,
    world: &ScenarioWorld,
    alg: OrppAlgorithm,
    seed: u64,
    states: bool,
) -> Result<History, ArmspError> {
    let cfg = file.orpp.clone().thesis();
    let t0 = file.scenario.t0_s;
    let grid = world.sensed_grid(t0);
    let est = world.world().sense_obstacles(&world.start, t0);
    let leg = LegProblem::new(world.view(&grid, &est, t0), &cfg, world.start, world.target)
        .map_err(orpp_error(format!("scenario {}", file.scenario.name)))?;
    let watched = Watched {
        leg: &leg,
        keep_x: states,
        best: Mutex::new(Best {
            cost: f64::INFINITY,
            collision: f64::NAN,
            x: Vec::new(),
        }),
    };
    let history = Mutex::new(History {
        best_cost: Vec::new(),
        best_collision: Vec::new(),
        best_states: Vec::new(),
    });
    let mut samples = Vec::new();
    let mut banded_cost = f64::NAN;
    let observer = |r: &IterRecord| {
        let Ok(best) = watched.best.lock() else {
            return;
        };
        let Ok(mut h) = history.lock() else {
            return;
        };
        h.best_cost.push(r.best);
        h.best_collision.push(best.collision);
        if states {
            // `banded_cost` starts NaN, so the first iteration is always banded.
            if best.cost != banded_cost {
                samples.clear();
                leg.evaluate_with(&best.x, Some(&mut samples));
                banded_cost = best.cost;
                h.best_states
                    .push(STATES.map(|(_, _, f)| Band::of(&samples, f)));
            } else if let Some(&last) = h.best_states.last() {
                h.best_states.push(last);
            }
        }
    };
    Executor::new(&watched, armsp_orpp::planner::solver(alg, &cfg))
        .termination(Termination::iterations(cfg.iterations))
        .seed(seed)
        .parallel(false)
        .warm_start(vec![leg.straight_line()])
        .observe(observer)
        .run()
        .map_err(|e| ArmspError::Mission(format!("{}: {e}", alg.name())))?;
    history
        .into_inner()
        .map_err(|_| ArmspError::Mission(format!("{}: a watcher panicked", alg.name())))
}

/// Runs chapter 4; `progress` counts (scenario, seed) pairs.
pub fn run(settings: &Settings, progress: &Progress) -> Result<Ch4, ArmspError> {
    let started = std::time::Instant::now();
    let files: Vec<ScenarioFile> = (0..ORPP_SCENARIOS.len())
        .map(scenario_file)
        .collect::<Result<_, _>>()?;
    let jobs: Vec<(usize, u64)> = (0..files.len())
        .flat_map(|k| settings.seeds.iter().map(move |&s| (k, s)))
        .collect();
    type Job = (Vec<Run>, Option<Picture>);
    let done: Vec<Job> = jobs
        .par_iter()
        .map(|&(k, seed)| {
            let file = &files[k];
            let world = ScenarioWorld::build(file, seed)
                .map_err(orpp_error(format!("scenario {}", k + 1)))?;
            let mut runs = Vec::new();
            let mut flights = Vec::new();
            for alg in OrppAlgorithm::ALL {
                let h = convergence(file, &world, alg, seed, k == 3)?;
                let leg = world
                    .fly(&file.orpp, alg, seed)
                    .map_err(orpp_error(format!("{} on scenario {}", alg.name(), k + 1)))?;
                runs.push(Run {
                    scenario: k + 1,
                    algorithm: alg.name(),
                    seed,
                    best_cost: h.best_cost,
                    best_collision: h.best_collision,
                    best_states: h.best_states,
                    feasible: leg.feasible && leg.true_violations.none() && leg.collisions == 0,
                    path_time_s: leg.time_s,
                    replans: leg.replans,
                    cpu_s: leg.cpu_s,
                });
                flights.push((alg, leg));
            }
            progress.inc();
            let picture = (seed == settings.seeds[0]).then_some((world, flights));
            Ok((runs, picture))
        })
        .collect::<Result<_, ArmspError>>()?;
    let mut pictures: Vec<Option<_>> = (0..files.len()).map(|_| None).collect();
    let mut runs = Vec::new();
    for ((k, _), (r, p)) in jobs.iter().zip(done) {
        runs.extend(r);
        if p.is_some() {
            pictures[*k] = p;
        }
    }
    Ok(Ch4 {
        settings: settings.clone(),
        runs,
        pictures,
        expected: files.iter().map(|f| f.scenario.expected_time_s).collect(),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The (scenario, seed) pairs [`run`] flies (for the progress total).
pub fn units(settings: &Settings) -> u64 {
    (ORPP_SCENARIOS.len() * settings.seeds.len()) as u64
}

/// The thesis's figure numbers: convergence and picture of each scenario.
const CONVERGENCE_FIG: [&str; 4] = ["fig-4.8", "fig-4.10", "fig-4.12", "fig-4.15"];
const PICTURE_FIG: [&str; 4] = ["fig-4.7", "fig-4.9", "fig-4.11", "fig-4.13"];

/// What the thesis says of each scenario's four algorithms (§4.5).
const THESIS: [&str; 4] = [
    "FA uses favourable currents best, then BBO; PSO converges moderately, the other three alike (Figures 4.7, 4.8)",
    "FA adapts best and takes the shortest path; violations vanish after about 20 iterations (Figures 4.9, 4.10)",
    "all four find collision-free paths with an expedient convergence (Figures 4.11, 4.12)",
    "FA best in cost and violation, DE and PSO alike, BBO worst (from C ≈ 1.2); every path within T_ε = 1800 s (Figures 4.13–4.15)",
];

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        quantile(&v, 0.5)
    }
}

impl Ch4 {
    fn of(&self, scenario: usize, alg: &str) -> impl Iterator<Item = &Run> {
        self.runs
            .iter()
            .filter(move |r| r.scenario == scenario && r.algorithm == alg)
    }

    /// Median over the seeds of `f` at each iteration.
    fn median_curve(&self, scenario: usize, alg: &str, f: Curve) -> Vec<f64> {
        let runs: Vec<&Run> = self.of(scenario, alg).collect();
        let len = runs.iter().map(|r| f(r).len()).min().unwrap_or(0);
        (0..len)
            .map(|i| median(runs.iter().map(|r| f(r)[i]).collect()))
            .collect()
    }

    /// The algorithms best to worst by their median final first-plan cost on `scenario`.
    fn ranking(&self, scenario: usize) -> String {
        let mut v: Vec<(&str, f64)> = OrppAlgorithm::ALL
            .iter()
            .map(|a| {
                let c = self.median_curve(scenario, a.name(), |r| &r.best_cost);
                (a.name(), c.last().copied().unwrap_or(f64::NAN))
            })
            .collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v.iter()
            .map(|(n, c)| format!("{n} ({c:.1})"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The chapter's section of the report.
    pub fn markdown(&self) -> String {
        let n = self.settings.seeds.len();
        let mut md = String::new();
        let _ = writeln!(
            md,
            "## Chapter 4: the ORPP (§4.5)\n\nThe four scenario legs (`configs/orpp/scenarioN.toml`), \
             PSO, BBO, DE and FA, seeds {}–{}; {:.0} s wall for the chapter. The convergence \
             curves are first plans searched as the thesis searches (populations of 100, 100 \
             iterations, the reference fidelity); the flights use the scenarios' own settings \
             (the mission preset, re-planning at every field update) in the true world.\n",
            self.settings.seeds.first().copied().unwrap_or(0),
            self.settings.seeds.last().copied().unwrap_or(0),
            self.wall_s
        );
        let _ = writeln!(
            md,
            "| scenario | thesis | ours: best to worst by the median final cost (4-17) of the 100-iteration first plan | flown legs feasible, PSO / BBO / DE / FA | median flown path time s, PSO / BBO / DE / FA | figures |\n|---|---|---|---|---|---|"
        );
        for s in 1..=4 {
            let feasible: Vec<String> = OrppAlgorithm::ALL
                .iter()
                .map(|a| {
                    let f = self.of(s, a.name()).filter(|r| r.feasible).count();
                    format!("{f}/{n}")
                })
                .collect();
            let times: Vec<String> = OrppAlgorithm::ALL
                .iter()
                .map(|a| {
                    let t = median(
                        self.of(s, a.name())
                            .filter(|r| r.feasible)
                            .map(|r| r.path_time_s)
                            .collect(),
                    );
                    format!("{t:.0}")
                })
                .collect();
            let _ = writeln!(
                md,
                "| {s} | {} | {} | {} | {} | [{p}]({p}.png), [{c}]({c}.png) |",
                THESIS[s - 1],
                self.ranking(s),
                feasible.join(" / "),
                times.join(" / "),
                p = PICTURE_FIG[s - 1],
                c = CONVERGENCE_FIG[s - 1],
            );
        }
        let _ = writeln!(
            md,
            "\nThe collision violation of the best path after the last iteration, median over the \
             seeds, PSO / BBO / DE / FA: {}.\n",
            (1..=4)
                .map(|s| {
                    let v: Vec<String> = OrppAlgorithm::ALL
                        .iter()
                        .map(|a| {
                            let c = self.median_curve(s, a.name(), |r| &r.best_collision);
                            format!("{:.3}", c.last().copied().unwrap_or(f64::NAN))
                        })
                        .collect();
                    format!("scenario {s} {}", v.join(" / "))
                })
                .collect::<Vec<_>>()
                .join("; ")
        );
        let _ = writeln!(
            md,
            "![Figure 4.14](fig-4.14.png)\n\n![Figure 4.15](fig-4.15.png)\n\n![Figure 4.16](fig-4.16.png)\n\n![Figure 4.17](fig-4.17.png)\n"
        );
        md
    }

    /// The figures, by the thesis's numbers.
    pub fn figures(&self) -> Result<Vec<(String, Figure)>, ArmspError> {
        let mut out = Vec::new();
        for s in 1..=4 {
            out.push((
                CONVERGENCE_FIG[s - 1].to_string(),
                self.convergence_figure(s),
            ));
            if let Some((world, flights)) = &self.pictures[s - 1] {
                let reference = crate::cli::orpp_reference_time(world);
                let fig = crate::cli::orpp_plot(world, flights, reference, None).map_err(|e| {
                    ArmspError::Output {
                        path: format!("{}.png", PICTURE_FIG[s - 1]),
                        message: e.to_string(),
                    }
                })?;
                out.push((PICTURE_FIG[s - 1].to_string(), fig));
            }
        }
        out.push(("fig-4.14".into(), self.time_figure()));
        if let Some((world, flights)) = &self.pictures[3] {
            out.push((
                "fig-4.16".into(),
                states_figure(&world.file.orpp.vehicle, flights),
            ));
            out.push((
                "fig-4.17".into(),
                self.state_history_figure(&world.file.orpp.vehicle),
            ));
        }
        Ok(out)
    }

    fn convergence_figure(&self, s: usize) -> Figure {
        let (w, h) = (560usize, 380usize);
        let mut fig = Figure::new(2 * w, h);
        // The cost spans the penalties of infeasible paths (10⁵) down to the path time
        // (10³): drawn on a log scale.
        let panels: [(&str, &str, Curve, Scale); 2] = [
            (
                "(a) best cost (4-17)",
                "log10 cost",
                |r| &r.best_cost,
                |c| c.max(1e-12).log10(),
            ),
            (
                "(b) collision violation of the best",
                "violation, m",
                |r| &r.best_collision,
                |c| c,
            ),
        ];
        for (j, (title, ylabel, f, scale)) in panels.into_iter().enumerate() {
            let series = OrppAlgorithm::ALL
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    let pts = self
                        .median_curve(s, a.name(), f)
                        .into_iter()
                        .enumerate()
                        .map(|(t, c)| (t as f64, scale(c)))
                        .collect();
                    Series::new(a.name().to_uppercase(), pts, PALETTE[i])
                })
                .collect();
            LineChart {
                title: format!("Scenario {s} {title}"),
                xlabel: "iteration".into(),
                ylabel: ylabel.into(),
                series,
                ..LineChart::default()
            }
            .draw(&mut fig, Region::cell(j, 0, w, h));
        }
        fig
    }

    fn time_figure(&self) -> Figure {
        let groups = OrppAlgorithm::ALL
            .iter()
            .map(|a| {
                (
                    a.name().to_uppercase(),
                    self.of(4, a.name())
                        .filter(|r| r.feasible)
                        .map(|r| r.path_time_s)
                        .collect(),
                )
            })
            .collect();
        BoxPlot {
            title: format!(
                "Scenario 4: flown path time over {} seeds (feasible legs)",
                self.settings.seeds.len()
            ),
            ylabel: "path time, s".into(),
            groups,
            colors: PALETTE[..4].to_vec(),
            limits: self.expected[3]
                .map(|t| vec![(t, format!("T_eps = {t:.0} s"))])
                .unwrap_or_default(),
        }
        .figure(640, 420)
    }
}

/// Surge, sway, pitch and yaw rate along the flown paths against the vehicle's limits.
fn states_figure(veh: &armsp_orpp::VehicleConfig, flights: &Flights) -> Figure {
    let (w, h) = (560usize, 330usize);
    let mut fig = Figure::new(2 * w, 2 * h);
    for (k, ((name, unit, f), limit)) in STATES.into_iter().zip(state_limits(veh)).enumerate() {
        let series = flights
            .iter()
            .enumerate()
            .map(|(i, (alg, leg))| {
                let pts = leg.samples.iter().map(|s| (s.t, f(s))).collect();
                Series::new(alg.name().to_uppercase(), pts, PALETTE[i])
            })
            .collect();
        LineChart {
            title: format!("Scenario 4, seed 1: {name} along the flown path"),
            xlabel: "time, s".into(),
            ylabel: format!("|{name}|, {unit}"),
            series,
            limits: vec![(limit, "limit".into())],
            ..LineChart::default()
        }
        .draw(&mut fig, Region::cell(k % 2, k / 2, w, h));
    }
    fig
}

impl Ch4 {
    /// Figure 4.17: the states of the best path of scenario 4 after each iteration of the
    /// first plan, one row per state and one column per algorithm: the mean along the path
    /// (black) with error bars from its least to its largest value every tenth iteration, the
    /// median of each over the seeds, against the limit.
    fn state_history_figure(&self, veh: &armsp_orpp::VehicleConfig) -> Figure {
        let (w, h) = (300usize, 230usize);
        let mut fig = Figure::new(4 * w, 4 * h);
        let limits = state_limits(veh);
        for (row, (name, unit, _)) in STATES.iter().enumerate() {
            let curves: Vec<Vec<Band>> = OrppAlgorithm::ALL
                .iter()
                .map(|a| self.median_bands(4, a.name(), row))
                .collect();
            // One y range per row, so that the algorithms compare at a glance.
            let hi = curves
                .iter()
                .flat_map(|c| c.iter().step_by(10))
                .map(|b| b.hi)
                .chain(curves.iter().flatten().map(|b| b.mean))
                .chain([limits[row]])
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            for (col, (alg, bands)) in OrppAlgorithm::ALL.iter().zip(&curves).enumerate() {
                let mean = bands
                    .iter()
                    .enumerate()
                    .map(|(t, b)| (t as f64, b.mean))
                    .collect();
                let bars = bands
                    .iter()
                    .enumerate()
                    .step_by(10)
                    .map(|(t, b)| (t as f64, b.lo, b.hi))
                    .collect();
                LineChart {
                    title: format!("{}: {name}", alg.name().to_uppercase()),
                    xlabel: if row == 3 {
                        "iteration".into()
                    } else {
                        String::new()
                    },
                    ylabel: if col == 0 {
                        format!("|{name}|, {unit}")
                    } else {
                        String::new()
                    },
                    series: vec![Series {
                        bars,
                        ..Series::new("", mean, armsp_viz::Color::rgb(20, 20, 20))
                    }],
                    limits: vec![(limits[row], "limit".into())],
                    y_range: Some((0.0, hi * 1.08)),
                }
                .draw(&mut fig, Region::cell(col, row, w, h));
            }
        }
        fig
    }

    /// The median over the seeds of scenario `scenario`'s state `k` bands, iteration by
    /// iteration (as long as every seed's history).
    fn median_bands(&self, scenario: usize, alg: &str, k: usize) -> Vec<Band> {
        let runs: Vec<&Run> = self
            .of(scenario, alg)
            .filter(|r| !r.best_states.is_empty())
            .collect();
        let n = runs.iter().map(|r| r.best_states.len()).min().unwrap_or(0);
        (0..n)
            .map(|t| {
                let field = |f: fn(&Band) -> f64| {
                    median(runs.iter().map(|r| f(&r.best_states[t][k])).collect())
                };
                Band {
                    mean: field(|b| b.mean),
                    lo: field(|b| b.lo),
                    hi: field(|b| b.hi),
                }
            })
            .collect()
    }
}
