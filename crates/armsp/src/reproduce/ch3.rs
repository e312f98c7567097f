//! Chapter 3 of the thesis (§3.5): the TAR alone.
//!
//! - **Figure 3.4**: best route cost over the 100 iterations and CPU time, on networks of 30 to
//!   150 waypoints.
//! - **Figures 3.5–3.7 and Table 3.1**: 150 Monte Carlo runs on random networks of 30–50
//!   waypoints with `T_∇ = 3.42 × 10⁴` s — CPU time, route time `T_ℜ`, weight, tasks, route
//!   cost `C_TAR` (3-5) and violation `Viol_TAR` of ACO, GA, BBO and PSO, and the ranking of the
//!   four per measure.
//!
//! Every network is run under two presets: this project's defaults (budget-aware decoder,
//! route improvement, the shortest route seeded) and the thesis as written
//! ([`TarConfig::thesis_as_written`]). Networks: the chapter-3 generator settings of
//! `docs/tar_study.md` (30 edge tasks, the destination within 30 % of the budget from the
//! start, waypoints 100 m apart) on the classified Hook Passage chart, one seed per run derived
//! from the master seed. Runs go in parallel over networks; each plan runs on one thread, so
//! the results (but for CPU times) do not depend on the thread count.

use std::fmt::Write as _;

use armsp_environment::builtin;
use armsp_environment::map::TerrainMap;
use armsp_environment::map::chart::{ClassifyConfig, classify};
use armsp_environment::network::{self, Network, NetworkConfig};
use armsp_environment::seeding::derive_seed;
use armsp_tar::{Algorithm, Planner, TarConfig, TarResult};
use armsp_viz::plot::{BoxPlot, LineChart, PALETTE, Region, Series, quantile};
use armsp_viz::{Color, Figure};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::ArmspError;
use crate::progress::Progress;

/// The time threshold of the chapter-3 Monte Carlo, seconds (§3.5).
pub const BUDGET_S: f64 = 34_200.0;

/// The two presets every network is planned under.
pub const PRESETS: [&str; 2] = ["ours", "thesis"];

/// The TAR configuration of a preset of [`PRESETS`]. Both run every one of the thesis's 100
/// iterations (no stagnation stop: SPEC §4 keeps the fixed budget for any comparison with the
/// thesis, and Figure 3.4 plots the cost over all of them).
pub fn preset(name: &str) -> TarConfig {
    if name == "thesis" {
        TarConfig::thesis_as_written()
    } else {
        TarConfig {
            stagnation_window: 0,
            ..TarConfig::default()
        }
    }
}

/// How much of chapter 3 to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    /// Monte Carlo runs (networks) of Figures 3.5–3.7.
    pub runs: usize,
    /// Network sizes of Figure 3.4.
    pub sizes: Vec<usize>,
    /// Networks per size of Figure 3.4 (means over them).
    pub networks_per_size: usize,
    /// Master seed.
    pub seed: u64,
}

impl Settings {
    /// The thesis's experiment: 150 runs; sizes 30, 50, …, 150 with 3 networks each.
    pub fn full(seed: u64) -> Settings {
        Settings {
            runs: 150,
            sizes: vec![30, 50, 70, 90, 110, 130, 150],
            networks_per_size: 3,
            seed,
        }
    }

    /// A first look in well under a minute: 20 runs; sizes 30, 90 and 150, one network each.
    pub fn quick(seed: u64) -> Settings {
        Settings {
            runs: 20,
            sizes: vec![30, 90, 150],
            networks_per_size: 1,
            seed,
        }
    }
}

/// One plan of the Monte Carlo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Run (network) index.
    pub run: usize,
    /// Network seed.
    pub network_seed: u64,
    /// Waypoints of the network.
    pub waypoints: usize,
    /// Preset of [`PRESETS`].
    pub preset: &'static str,
    /// Algorithm.
    pub algorithm: &'static str,
    /// CPU time of the plan's thread, seconds.
    pub cpu_s: f64,
    /// Route time `T_ℜ`, seconds.
    pub route_time_s: f64,
    /// Route weight `Σw`.
    pub weight: f64,
    /// Tasks completed.
    pub tasks: usize,
    /// Route cost `C_TAR` (3-5).
    pub cost: f64,
    /// Violation `Viol_TAR`.
    pub violation: f64,
    /// The route reaches the destination (the thesis decoder may end in a dead end).
    pub complete: bool,
}

/// Figure 3.4's measurements for one size, preset and algorithm (means over the networks in
/// [`Ch3::sizes`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SizeRow {
    /// Waypoints.
    pub waypoints: usize,
    /// Preset.
    pub preset: &'static str,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Mean CPU seconds of a plan.
    pub cpu_s: f64,
    /// Mean best cost after each iteration (the initial population first).
    pub best_cost: Vec<f64>,
}

/// Everything chapter 3 measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ch3 {
    /// What was run.
    pub settings: Settings,
    /// The Monte Carlo plans.
    pub rows: Vec<Row>,
    /// Figure 3.4.
    pub sizes: Vec<SizeRow>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

const ALGORITHMS: [Algorithm; 4] = Algorithm::METAHEURISTICS;

/// The classified chart the networks are drawn on.
fn chart_map() -> Result<TerrainMap, ArmspError> {
    let chart = builtin::chart("hook-passage-10km")?;
    Ok(classify(&chart, &ClassifyConfig::default(), None)?.map)
}

/// The chapter-3 network generator settings for `min..=max` waypoints.
fn network_config(min: usize, max: usize) -> NetworkConfig {
    NetworkConfig {
        waypoints_min: min,
        waypoints_max: max,
        tasks: 30,
        budget_s: BUDGET_S,
        destination_max_fraction: 0.3,
        min_separation_m: 100.0,
        ..NetworkConfig::default()
    }
}

fn plan(
    net: &Network,
    preset_name: &str,
    alg: Algorithm,
    seed: u64,
) -> Result<TarResult, ArmspError> {
    let planner = Planner::new(net, preset(preset_name))?;
    Ok(planner.plan(alg, seed)?)
}

/// Runs chapter 3; `progress` counts networks.
pub fn run(settings: &Settings, progress: &Progress) -> Result<Ch3, ArmspError> {
    let started = std::time::Instant::now();
    let map = chart_map()?;
    let mc: Vec<Vec<Row>> = (0..settings.runs)
        .into_par_iter()
        .map(|r| {
            let seed = derive_seed(settings.seed, "ch3-network", r as u64);
            let net = network::generate(&network_config(30, 50), &map, seed)?;
            let mut rows = Vec::with_capacity(8);
            for preset_name in PRESETS {
                for alg in ALGORITHMS {
                    let res = plan(&net, preset_name, alg, derive_seed(seed, "tar", 0))?;
                    rows.push(Row {
                        run: r,
                        network_seed: seed,
                        waypoints: net.node_count(),
                        preset: preset_name,
                        algorithm: alg.name(),
                        cpu_s: res.cpu_s,
                        route_time_s: res.metrics.time_s,
                        weight: res.metrics.weight,
                        tasks: res.metrics.tasks_completed,
                        cost: res.cost,
                        violation: res.violation,
                        complete: res.route.last() == Some(&net.destination),
                    });
                }
            }
            progress.inc();
            Ok(rows)
        })
        .collect::<Result<_, ArmspError>>()?;
    let jobs: Vec<(usize, usize)> = settings
        .sizes
        .iter()
        .flat_map(|&n| (0..settings.networks_per_size).map(move |k| (n, k)))
        .collect();
    // One row per network, size, preset and algorithm; averaged over the networks below.
    let per_network: Vec<SizeRow> = jobs
        .par_iter()
        .map(|&(n, k)| {
            let seed = derive_seed(settings.seed, "ch3-size", (n * 1000 + k) as u64);
            let net = network::generate(&network_config(n, n), &map, seed)?;
            let mut out = Vec::new();
            for preset_name in PRESETS {
                for alg in ALGORITHMS {
                    let res = plan(&net, preset_name, alg, derive_seed(seed, "tar", 0))?;
                    out.push(SizeRow {
                        waypoints: n,
                        preset: preset_name,
                        algorithm: alg.name(),
                        cpu_s: res.cpu_s,
                        best_cost: res.history.iter().map(|h| h.best).collect(),
                    });
                }
            }
            progress.inc();
            Ok(out)
        })
        .collect::<Result<Vec<Vec<SizeRow>>, ArmspError>>()?
        .into_iter()
        .flatten()
        .collect();
    let mut sizes = Vec::new();
    for &n in &settings.sizes {
        for preset_name in PRESETS {
            for alg in ALGORITHMS {
                let runs: Vec<&SizeRow> = per_network
                    .iter()
                    .filter(|r| {
                        r.waypoints == n && r.preset == preset_name && r.algorithm == alg.name()
                    })
                    .collect();
                let m = runs.len().max(1) as f64;
                let len = runs.iter().map(|r| r.best_cost.len()).min().unwrap_or(0);
                let best_cost = (0..len)
                    .map(|i| runs.iter().map(|r| r.best_cost[i]).sum::<f64>() / m)
                    .collect();
                sizes.push(SizeRow {
                    waypoints: n,
                    preset: preset_name,
                    algorithm: alg.name(),
                    cpu_s: runs.iter().map(|r| r.cpu_s).sum::<f64>() / m,
                    best_cost,
                });
            }
        }
    }
    Ok(Ch3 {
        settings: settings.clone(),
        rows: mc.into_iter().flatten().collect(),
        sizes,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The networks [`run`] generates (for the progress total).
pub fn units(settings: &Settings) -> u64 {
    (settings.runs + settings.sizes.len() * settings.networks_per_size) as u64
}

/// A measure of the Monte Carlo: name, unit, how a row gives it, and whether less is better
/// when ranking (route time ranks by closeness to the threshold, as (3-5) asks).
struct Measure {
    name: &'static str,
    label: &'static str,
    value: fn(&Row) -> f64,
    rank_key: fn(f64) -> f64,
    /// What the thesis reports for it (§3.5, Figures 3.5–3.7, Table 3.1).
    thesis: &'static str,
    /// The thesis's ranking, best to worst (Table 3.1).
    thesis_rank: [&'static str; 4],
}

const MEASURES: [Measure; 6] = [
    Measure {
        name: "CPU time",
        label: "CPU time, s",
        value: |r| r.cpu_s,
        rank_key: |v| v,
        thesis: "\"in range of seconds\" (MATLAB, i7 3.4 GHz); fastest GA, then PSO, BBO, ACO",
        thesis_rank: ["ga", "pso", "bbo", "aco"],
    },
    Measure {
        name: "Route time T_R",
        label: "route time T_R, s",
        value: |r| r.route_time_s,
        rank_key: |v| (BUDGET_S - v).abs(),
        thesis: "approaches T_∇ = 3.42 × 10⁴ s; GA's kept far below it; PSO without outliers",
        thesis_rank: ["bbo", "pso", "aco", "ga"],
    },
    Measure {
        name: "Route weight",
        label: "route weight",
        value: |r| r.weight,
        rank_key: |v| -v,
        thesis: "GA in the narrowest range; BBO dominates ACO and PSO",
        thesis_rank: ["bbo", "aco", "pso", "ga"],
    },
    Measure {
        name: "Tasks completed",
        label: "tasks completed",
        value: |r| r.tasks as f64,
        rank_key: |v| -v,
        thesis: "as the weight",
        thesis_rank: ["bbo", "aco", "pso", "ga"],
    },
    Measure {
        name: "Route cost C_TAR (3-5)",
        label: "route cost C_TAR (3-5)",
        value: |r| r.cost,
        rank_key: |v| v,
        thesis: "between 0.57 and 0.62 for all four",
        thesis_rank: ["pso", "bbo", "aco", "ga"],
    },
    Measure {
        name: "Violation Viol_TAR",
        label: "violation Viol_TAR",
        value: |r| r.violation,
        rank_key: |v| v,
        thesis: "approaches zero; GA best",
        thesis_rank: ["ga", "bbo", "aco", "pso"],
    },
];

/// Quartiles and mean of `v`.
fn stats(mut v: Vec<f64>) -> (f64, f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
    (
        quantile(&v, 0.25),
        quantile(&v, 0.5),
        quantile(&v, 0.75),
        mean,
    )
}

/// A number for a table: 3 significant figures, or scientific below 0.001.
fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else if v.abs() >= 1000.0 {
        format!("{v:.0}")
    } else {
        let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

impl Ch3 {
    fn values(&self, preset_name: &str, alg: &str, m: &Measure) -> Vec<f64> {
        self.rows
            .iter()
            .filter(|r| r.preset == preset_name && r.algorithm == alg)
            .map(m.value)
            .collect()
    }

    /// The four algorithms best to worst by the mean of `m` under `preset_name` (equal means,
    /// to 1e-9 relatively, share a place and are joined by `=`).
    fn ranking(&self, preset_name: &str, m: &Measure) -> String {
        let mut means: Vec<(&str, f64)> = ALGORITHMS
            .iter()
            .map(|a| {
                let v = self.values(preset_name, a.name(), m);
                let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
                (a.name(), (m.rank_key)(mean))
            })
            .collect();
        means.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut out = String::new();
        for (i, (name, v)) in means.iter().enumerate() {
            if i > 0 {
                let prev = means[i - 1].1;
                let tie = (v - prev).abs() <= 1e-9 * prev.abs().max(v.abs()).max(1e-12);
                out.push_str(if tie { " = " } else { ", " });
            }
            out.push_str(name);
        }
        out
    }

    /// The chapter's section of the report.
    pub fn markdown(&self) -> String {
        let s = &self.settings;
        let mut md = String::new();
        let _ = writeln!(
            md,
            "## Chapter 3: the TAR (§3.5)\n\n{} random networks of 30–50 waypoints (30 edge tasks) \
             on the Hook Passage chart, `T_∇` = 3.42 × 10⁴ s, objective (3-5); each planned by ACO, \
             GA, BBO and PSO (population 70, 100 iterations) under two presets: **ours** (the \
             budget-aware decoder, route improvement, the shortest route seeded) and **thesis** \
             (the thesis as written: its decoder, no improvement, random populations, the GA's \
             three permutation mutations, BBO with μ = 0.2, ACO's deposit by the best ant \
             alone). Master seed {}; {:.0} s wall for the chapter. CPU is the planning \
             thread's; the thesis's is MATLAB on an i7 at 3.4 GHz.\n",
            s.runs, s.seed, self.wall_s
        );
        let _ = writeln!(
            md,
            "### Figures 3.5–3.7: the Monte Carlo\n\nq1 / median / q3 (mean) over the runs.\n"
        );
        let _ = writeln!(
            md,
            "| measure | thesis | preset | aco | ga | bbo | pso |\n|---|---|---|---|---|---|---|"
        );
        for m in &MEASURES {
            for preset_name in PRESETS {
                let _ = write!(
                    md,
                    "| {} | {} | {preset_name} |",
                    m.label,
                    if preset_name == "ours" { m.thesis } else { "" }
                );
                for a in ALGORITHMS {
                    let (q1, q2, q3, mean) = stats(self.values(preset_name, a.name(), m));
                    let _ = write!(
                        md,
                        " {} / {} / {} ({}) |",
                        num(q1),
                        num(q2),
                        num(q3),
                        num(mean)
                    );
                }
                let _ = writeln!(md);
            }
        }
        let incomplete: Vec<String> = PRESETS
            .iter()
            .flat_map(|p| {
                ALGORITHMS.iter().filter_map(move |a| {
                    let n = self
                        .rows
                        .iter()
                        .filter(|r| r.preset == *p && r.algorithm == a.name() && !r.complete)
                        .count();
                    (n > 0).then(|| format!("{} ({p}) {n}", a.name()))
                })
            })
            .collect();
        let _ = writeln!(
            md,
            "\nRoutes that end in a dead end before the destination (the thesis decoder's \
             infeasible routes, penalised in their cost): {}.\n",
            if incomplete.is_empty() {
                "none".to_string()
            } else {
                incomplete.join(", ")
            }
        );
        let _ = writeln!(
            md,
            "![Figure 3.5](fig-3.5.png)\n\n![Figure 3.6](fig-3.6.png)\n\n![Figure 3.7](fig-3.7.png)\n"
        );
        let _ = writeln!(
            md,
            "### Table 3.1: best to worst\n\nBy the mean over the runs (route time: by closeness \
             to `T_∇`, as (3-5) rewards; `=` joins equal means).\n"
        );
        let _ = writeln!(
            md,
            "| measure | thesis (Table 3.1) | ours | thesis preset |\n|---|---|---|---|"
        );
        for m in &MEASURES {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} |",
                m.label,
                m.thesis_rank.join(", "),
                self.ranking("ours", m),
                self.ranking("thesis", m)
            );
        }
        let _ = writeln!(
            md,
            "\n### Figure 3.4: cost over the iterations and CPU time against size\n\n{} network(s) \
             per size, means; the best cost after the initial population and each of the 100 \
             iterations, and the CPU time of a plan.\n",
            s.networks_per_size
        );
        let _ = writeln!(
            md,
            "| waypoints | preset | aco CPU s | ga CPU s | bbo CPU s | pso CPU s | aco cost | ga cost | bbo cost | pso cost |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for &n in &s.sizes {
            for preset_name in PRESETS {
                let rows: Vec<&SizeRow> = self
                    .sizes
                    .iter()
                    .filter(|r| r.waypoints == n && r.preset == preset_name)
                    .collect();
                let _ = write!(md, "| {n} | {preset_name} |");
                for r in &rows {
                    let _ = write!(md, " {} |", num(r.cpu_s));
                }
                for r in &rows {
                    let _ = write!(
                        md,
                        " {} |",
                        num(r.best_cost.last().copied().unwrap_or(f64::NAN))
                    );
                }
                let _ = writeln!(md);
            }
        }
        let _ = writeln!(md, "\n![Figure 3.4](fig-3.4.png)\n");
        md
    }

    /// The figures, by the thesis's numbers.
    pub fn figures(&self) -> Vec<(String, Figure)> {
        let mut out = vec![("fig-3.4".to_string(), self.figure_3_4())];
        let pairs: [(&str, [usize; 2]); 3] = [
            ("fig-3.5", [0, 1]),
            ("fig-3.6", [2, 3]),
            ("fig-3.7", [4, 5]),
        ];
        for (name, measures) in pairs {
            let (w, h) = (1100usize, 430usize);
            let mut fig = Figure::new(w, 2 * h);
            for (row, &mi) in measures.iter().enumerate() {
                let m = &MEASURES[mi];
                let groups = PRESETS
                    .iter()
                    .flat_map(|p| {
                        ALGORITHMS.iter().map(move |a| {
                            let label = if *p == "ours" {
                                a.name().to_uppercase()
                            } else {
                                format!("{} (thesis)", a.name().to_uppercase())
                            };
                            (label, self.values(p, a.name(), m))
                        })
                    })
                    .collect();
                let limits = if mi == 1 {
                    vec![(BUDGET_S, "budget 34 200 s".to_string())]
                } else {
                    Vec::new()
                };
                let plot = BoxPlot {
                    title: format!(
                        "{} over {} runs (left: ours; right: the thesis as written)",
                        m.name, self.settings.runs
                    ),
                    ylabel: m.label.into(),
                    groups,
                    colors: PALETTE[..4].to_vec(),
                    limits,
                };
                plot.draw(&mut fig, Region::cell(0, row, w, h));
            }
            out.push((name.to_string(), fig));
        }
        out
    }

    /// Figure 3.4: one panel per algorithm with the best cost over the iterations for each
    /// size (our preset), and the CPU time against size under each preset.
    fn figure_3_4(&self) -> Figure {
        let (pw, ph) = (440usize, 330usize);
        let mut fig = Figure::new(3 * pw, 2 * ph);
        let colour = |i: usize| -> Color { PALETTE[i % PALETTE.len()] };
        for (k, alg) in ALGORITHMS.iter().enumerate() {
            let series = self
                .settings
                .sizes
                .iter()
                .enumerate()
                .filter_map(|(i, &n)| {
                    let r = self.sizes.iter().find(|r| {
                        r.waypoints == n && r.preset == "ours" && r.algorithm == alg.name()
                    })?;
                    let pts = r
                        .best_cost
                        .iter()
                        .enumerate()
                        .map(|(t, &c)| (t as f64, c))
                        .collect();
                    Some(Series::new(format!("{n} waypoints"), pts, colour(i)))
                })
                .collect();
            let chart = LineChart {
                title: format!("{}: best cost (3-5), ours", alg.name().to_uppercase()),
                xlabel: "iteration".into(),
                ylabel: "cost".into(),
                series,
                ..LineChart::default()
            };
            let (col, row) = (k % 3, k / 3);
            chart.draw(&mut fig, Region::cell(col, row, pw, ph));
        }
        for (j, preset_name) in PRESETS.iter().enumerate() {
            let series = ALGORITHMS
                .iter()
                .enumerate()
                .map(|(i, alg)| {
                    let pts = self
                        .sizes
                        .iter()
                        .filter(|r| r.preset == *preset_name && r.algorithm == alg.name())
                        .map(|r| (r.waypoints as f64, r.cpu_s))
                        .collect();
                    Series {
                        markers: true,
                        ..Series::new(alg.name(), pts, colour(i))
                    }
                })
                .collect();
            let chart = LineChart {
                title: format!("CPU time of a plan, {preset_name} preset"),
                xlabel: "waypoints".into(),
                ylabel: "CPU s".into(),
                series,
                ..LineChart::default()
            };
            // Panels 5 and 6 of the 3 × 2 grid.
            let slot = 4 + j;
            chart.draw(&mut fig, Region::cell(slot % 3, slot / 3, pw, ph));
        }
        fig
    }

    /// The Monte Carlo rows as CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "run,network_seed,waypoints,preset,algorithm,cpu_s,route_time_s,weight,tasks,cost,violation,complete\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.run,
                r.network_seed,
                r.waypoints,
                r.preset,
                r.algorithm,
                r.cpu_s,
                r.route_time_s,
                r.weight,
                r.tasks,
                r.cost,
                r.violation,
                r.complete
            );
        }
        s
    }
}
