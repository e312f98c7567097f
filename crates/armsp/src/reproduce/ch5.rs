//! Chapter 5 of the thesis (§5.5): ARMSP missions.
//!
//! - **Experiment 1** (Figures 5.6–5.9): 50 missions at `T_∇ = 7200` s with DE in the TAR and FA
//!   in the ORPP (`configs/chapter5-missions.toml`) — weight and tasks (5.6), the TAR's and the
//!   ORPP's costs and violations (5.7), CPU time and each mission's per-leg `T_℘` against
//!   `T_ε` (5.8), residual and route time (5.9).
//! - **Experiment 2** (Figures 5.14–5.17): 100 Monte Carlo runs at 10 800 s for every TAR ×
//!   ORPP pair (`configs/chapter5-montecarlo.toml`) — CPU (5.14), weight and tasks (5.15),
//!   `Cost_total` (5.16), residual time (5.17).
//!
//! - **Figure 5.10**: experiment 1's first mission (DE / FA) on the chart, its routes before
//!   and after each re-plan and its flown path (the mission `armsp run` draws).
//! - **Figures 5.11–5.13**: experiment 2's first world flown by every pair — CPU of the TAR,
//!   the ORPP and both (5.11), residual and route time against `T_∇` (5.12), the TAR's, the
//!   ORPP's and the whole mission's costs and the violations (5.13).
//!
//! Both are [`crate::montecarlo::run`] on the shipped configurations (compiled in), so a run
//! here equals `armsp montecarlo` with the same configuration, runs and seed.

use std::fmt::Write as _;

use armsp_viz::plot::{BarChart, BoxPlot, PALETTE, Region, quantile};
use armsp_viz::{Color, Figure};
use serde::Serialize;

use crate::config::ArmspConfig;
use crate::error::ArmspError;
use crate::montecarlo::{self, McMeta, McResult, RunRow};
use crate::progress::Progress;
use crate::{render, runner};

const EXPERIMENT_1: &str = include_str!("../../../../configs/chapter5-missions.toml");
const EXPERIMENT_2: &str = include_str!("../../../../configs/chapter5-montecarlo.toml");

/// How much of chapter 5 to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    /// Missions of experiment 1.
    pub exp1_runs: usize,
    /// Runs per pair of experiment 2.
    pub exp2_runs: usize,
    /// Master seed.
    pub seed: u64,
}

impl Settings {
    /// The thesis's counts: 50 missions, 100 runs per pair.
    pub fn full(seed: u64) -> Settings {
        Settings {
            exp1_runs: 50,
            exp2_runs: 100,
            seed,
        }
    }

    /// 10 missions, 3 runs per pair.
    pub fn quick(seed: u64) -> Settings {
        Settings {
            exp1_runs: 10,
            exp2_runs: 3,
            seed,
        }
    }
}

/// The missions [`run`] flies (for the progress total).
pub fn units(s: &Settings) -> u64 {
    (s.exp1_runs + ALGS.len() * ORPPS.len() * s.exp2_runs) as u64
}

/// Both experiments' missions.
pub struct Ch5 {
    /// What was run.
    pub settings: Settings,
    /// Experiment 1.
    pub exp1: McResult,
    /// Experiment 2.
    pub exp2: McResult,
    /// Experiment 1's first mission, flown again for Figure 5.10: its picture and summary.
    pub first_mission: (Figure, crate::mission::MissionSummary),
    /// Experiment 1 as the thesis words it, "with the same initial condition": as many
    /// missions as experiment 1 in its first world, the planners' seeds drawn per mission
    /// (the first is the world's own mission, Figure 5.10's).
    pub same_world: Vec<crate::mission::MissionSummary>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

const ALGS: [&str; 4] = ["aco", "ga", "bbo", "pso"];
const ORPPS: [&str; 4] = ["pso", "bbo", "de", "fa"];

/// Runs chapter 5; `progress` counts missions.
pub fn run(s: &Settings, progress: &Progress) -> Result<Ch5, ArmspError> {
    let started = std::time::Instant::now();
    let base1 = ArmspConfig::from_toml(EXPERIMENT_1, "configs/chapter5-missions.toml")?;
    let base2 = ArmspConfig::from_toml(EXPERIMENT_2, "configs/chapter5-montecarlo.toml")?;
    let meta1 = McMeta {
        runs: s.exp1_runs,
        seed: s.seed,
        tar: vec!["de".into()],
        orpp: vec!["fa".into()],
        shard: None,
    };
    let meta2 = McMeta {
        runs: s.exp2_runs,
        seed: s.seed,
        tar: ALGS.iter().map(|a| (*a).to_string()).collect(),
        orpp: ORPPS.iter().map(|a| (*a).to_string()).collect(),
        shard: None,
    };
    let exp1 = montecarlo::run(&base1, None, &meta1, progress)?;
    let exp2 = montecarlo::run(&base2, None, &meta2, progress)?;
    let (first_mission, same_world) = first_world_missions(&base1, s.seed, s.exp1_runs)?;
    Ok(Ch5 {
        settings: s.clone(),
        exp1,
        exp2,
        first_mission,
        same_world,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Experiment 1's first world (DE / FA), built once and flown `n` times (at least once), each
/// mission with its own planners' seed: the first the world's own (its seed is the world's:
/// the mission `armsp run` flies, drawn for Figure 5.10), the others derived from it.
/// Returns that figure with its mission's summary, and the `n` missions' summaries.
fn first_world_missions(base: &ArmspConfig, seed: u64, n: usize) -> Result<FirstWorld, ArmspError> {
    use rayon::prelude::*;
    let mut cfg = montecarlo::run_config(base, seed, 0);
    cfg.mission.tar = "de".into();
    cfg.mission.orpp = "fa".into();
    let chart = match cfg.map.source {
        armsp_environment::MapSource::Chart => Some(cfg.map.open_chart(None)?),
        armsp_environment::MapSource::Synthetic => None,
    };
    let p = runner::prepare(cfg, None)?;
    let world_seed = p.config.seed;
    let mut logs: Vec<crate::mission::MissionLog> = (0..n.max(1))
        .into_par_iter()
        .map(|k| {
            let planners = if k == 0 {
                world_seed
            } else {
                armsp_environment::seeding::derive_seed(world_seed, "same-world", k as u64)
            };
            runner::fly_with_seed(&p, planners)
        })
        .collect::<Result<_, _>>()?;
    let fig = render::mission_figure(&p.env, chart.as_ref(), &logs[0]);
    let first = logs[0].summary.clone();
    logs.truncate(n);
    Ok(((fig, first), logs.into_iter().map(|l| l.summary).collect()))
}

/// Figure 5.10 with its mission's summary, and the summaries of the missions in that world.
type FirstWorld = (
    (Figure, crate::mission::MissionSummary),
    Vec<crate::mission::MissionSummary>,
);

/// The rows of experiment 2's first world, pair by pair in [`ALGS`] × [`ORPPS`] order.
fn first_world(res: &McResult) -> Vec<(String, &RunRow)> {
    ALGS.iter()
        .flat_map(|t| ORPPS.iter().map(move |o| (*t, *o)))
        .filter_map(|(t, o)| {
            pair(res, t, o)
                .find(|r| r.run == 0)
                .map(|r| (format!("{}/{}", t.to_uppercase(), o.to_uppercase()), r))
        })
        .collect()
}

/// One bar of each pair: its legend label, its value and its colour.
type Bar = (&'static str, fn(&RunRow) -> f64, Color);

/// A bar chart of experiment 2's first world (`rows`, from [`first_world`]): one group per
/// pair, one bar per column.
fn world_bars(
    rows: &[(String, &RunRow)],
    title: &str,
    ylabel: &str,
    bars: &[Bar],
    limits: Vec<(f64, String)>,
) -> BarChart {
    BarChart {
        title: title.into(),
        ylabel: ylabel.into(),
        categories: rows.iter().map(|(l, _)| l.clone()).collect(),
        series: bars
            .iter()
            .map(|(label, f, c)| {
                (
                    (*label).to_string(),
                    rows.iter().map(|(_, r)| f(r)).collect(),
                    *c,
                )
            })
            .collect(),
        limits,
    }
}

/// Figures 5.11–5.13 of experiment 2's first world.
fn single_run_figures(res: &McResult) -> Vec<(String, Figure)> {
    let (w, h) = (1200usize, 380usize);
    let rows = first_world(res);
    let seed = rows.first().map_or(0, |(_, r)| r.seed);
    let world = format!("Experiment 2, world 0 (seed {seed})");
    let one = |chart: BarChart| {
        let mut fig = Figure::new(w, h);
        chart.draw(&mut fig, Region::cell(0, 0, w, h));
        fig
    };
    let cpu = world_bars(
        &rows,
        &format!("{world}: CPU time of one mission"),
        "CPU s",
        &[
            ("TAR", |r| r.cpu_tar_s, PALETTE[0]),
            ("ORPP", |r| r.cpu_orpp_s, PALETTE[2]),
            ("ARMSP (both)", |r| r.cpu_tar_s + r.cpu_orpp_s, PALETTE[5]),
        ],
        Vec::new(),
    );
    let budget = rows.first().map_or(f64::NAN, |(_, r)| r.budget_s);
    let timing = world_bars(
        &rows,
        &format!("{world}: mission timing"),
        "time, s",
        &[
            (
                "residual time",
                |r| r.residual_time_s,
                Color::rgb(230, 180, 20),
            ),
            ("route time", |r| r.route_time_s, PALETTE[0]),
        ],
        vec![(budget, format!("T_∇ = {budget:.0} s"))],
    );
    let mut costs = Figure::new(w, 3 * h);
    world_bars(
        &rows,
        &format!("{world}: cost of the TAR and of the mission"),
        "cost",
        &[
            (
                "C_TAR (3-5), routes flown",
                |r| r.tar_cost_flown,
                PALETTE[0],
            ),
            ("Cost_total (5-3)", |r| r.cost_total, PALETTE[5]),
        ],
        Vec::new(),
    )
    .draw(&mut costs, Region::cell(0, 0, w, h));
    world_bars(
        &rows,
        &format!("{world}: cost of the ORPP, mean over legs"),
        "C_℘ (4-17), s",
        &[("C_℘ (4-17)", |r| r.path_cost_s, PALETTE[2])],
        Vec::new(),
    )
    .draw(&mut costs, Region::cell(0, 1, w, h));
    world_bars(
        &rows,
        &format!("{world}: violations"),
        "violation",
        &[
            (
                "Viol_TAR (3-5), largest of the routes",
                |r| r.tar_violation,
                PALETTE[0],
            ),
            ("ORPP, flown path (integrated)", |r| r.violation, PALETTE[1]),
        ],
        Vec::new(),
    )
    .draw(&mut costs, Region::cell(0, 2, w, h));
    vec![
        ("fig-5.11".into(), one(cpu)),
        ("fig-5.12".into(), one(timing)),
        ("fig-5.13".into(), costs),
    ]
}

/// A column of the Monte Carlo rows.
struct Column {
    label: &'static str,
    value: fn(&RunRow) -> f64,
}

const WEIGHT: Column = Column {
    label: "weight",
    value: |r| r.weight,
};
const TASKS: Column = Column {
    label: "tasks completed",
    value: |r| r.tasks_completed as f64,
};
const TAR_COST: Column = Column {
    label: "C_TAR (3-5)",
    value: |r| r.tar_cost,
};
const TAR_COST_FLOWN: Column = Column {
    label: "C_TAR (3-5) of the routes flown",
    value: |r| r.tar_cost_flown,
};
const TAR_VIOLATION: Column = Column {
    label: "Viol_TAR (3-5), largest of the routes",
    value: |r| r.tar_violation,
};
const PATH_COST: Column = Column {
    label: "C_℘ (4-17), mean over legs, s",
    value: |r| r.path_cost_s,
};
const VIOLATION: Column = Column {
    label: "violation flown (integrated)",
    value: |r| r.violation,
};
const CPU_TAR: Column = Column {
    label: "CPU TAR, s",
    value: |r| r.cpu_tar_s,
};
const CPU_ORPP: Column = Column {
    label: "CPU ORPP, s",
    value: |r| r.cpu_orpp_s,
};
const RESIDUAL: Column = Column {
    label: "residual time, s",
    value: |r| r.residual_time_s,
};
const ROUTE_TIME: Column = Column {
    label: "route time, s",
    value: |r| r.route_time_s,
};
const COST_TOTAL: Column = Column {
    label: "Cost_total (5-3)",
    value: |r| r.cost_total,
};

fn quartiles(mut v: Vec<f64>) -> String {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return "—".into();
    }
    let f = |x: f64| {
        if x.abs() >= 100.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.3}")
        }
    };
    format!(
        "{} / {} / {}",
        f(quantile(&v, 0.25)),
        f(quantile(&v, 0.5)),
        f(quantile(&v, 0.75))
    )
}

/// Rows of one pair.
fn pair<'r>(res: &'r McResult, tar: &'r str, orpp: &'r str) -> impl Iterator<Item = &'r RunRow> {
    res.rows
        .iter()
        .filter(move |r| r.tar == tar && r.orpp == orpp)
}

/// Height of one panel.
const PANEL_H: usize = 380;

/// The width of a figure of panels with one box per pair of `res`.
fn panels_width(res: &McResult) -> usize {
    (160 + 62 * res.meta.tar.len() * res.meta.orpp.len()).clamp(520, 1200)
}

/// A figure of box-plot panels, one per column, the groups being the pairs of `res`: one
/// panel under another, or two side by side when `res` has a single pair (one box a panel).
fn panels(res: &McResult, title: &str, cols: &[(&Column, Option<f64>)]) -> Figure {
    let w = panels_width(res);
    let across = if res.pairs().len() == 1 { 2 } else { 1 };
    let rows = cols.len().div_ceil(across);
    let mut fig = Figure::new(w * across.min(cols.len()).max(1), PANEL_H * rows);
    for (k, (col, limit)) in cols.iter().enumerate() {
        column_box(res, title, col, *limit)
            .draw(&mut fig, Region::cell(k % across, k / across, w, PANEL_H));
    }
    fig
}

/// The box plot of one column, one box per pair of `res`, with an optional limit line.
fn column_box(res: &McResult, title: &str, col: &Column, limit: Option<f64>) -> BoxPlot {
    let pairs = res.pairs();
    let groups = pairs
        .iter()
        .map(|(t, o)| {
            (
                format!("{}/{}", t.to_uppercase(), o.to_uppercase()),
                pair(res, t, o).map(col.value).collect(),
            )
        })
        .collect();
    // One colour per TAR algorithm.
    let colors = pairs
        .iter()
        .map(|(t, _)| PALETTE[ALGS.iter().position(|a| a == t).unwrap_or(4) % PALETTE.len()])
        .collect();
    BoxPlot {
        title: format!("{title}: {}", col.label),
        ylabel: col.label.into(),
        groups,
        colors,
        limits: limit
            .map(|l| vec![(l, format!("{l:.0}"))])
            .unwrap_or_default(),
    }
}

/// Figure 5.8: the CPU of the TAR and of the ORPP per mission side by side, and below them each mission's
/// legs, the ORPP's planned path time `T_℘` (yellow) beside the TAR's expectation `T_ε`
/// (blue), one pair of boxes per mission.
fn figure_5_8(res: &McResult, title: &str) -> Figure {
    let (yellow, blue) = (Color::rgb(230, 180, 20), PALETTE[0]);
    let mut groups = Vec::new();
    for r in &res.rows {
        groups.push((
            format!("{}", r.run + 1),
            r.legs.iter().map(|l| l.planned_time_s).collect(),
        ));
        groups.push((
            String::new(),
            r.legs.iter().map(|l| l.expected_time_s).collect(),
        ));
    }
    let w = (200 + 22 * res.rows.len()).clamp(panels_width(res).max(640), 1600);
    let mut fig = Figure::new(w, 2 * PANEL_H);
    for (k, col) in [&CPU_TAR, &CPU_ORPP].into_iter().enumerate() {
        column_box(res, title, col, None).draw(&mut fig, Region::cell(k, 0, w / 2, PANEL_H));
    }
    BoxPlot {
        title: format!("{title}: per leg, T_℘ planned (yellow), T_ε of the TAR (blue)"),
        ylabel: "leg path time, s".into(),
        groups,
        colors: vec![yellow, blue],
        limits: Vec::new(),
    }
    .draw(&mut fig, Region::cell(0, 1, w, PANEL_H));
    fig
}

impl Ch5 {
    /// The chapter's section of the report.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let s = &self.settings;
        let e1 = &self.exp1;
        let ok1 = e1.rows.iter().filter(|r| r.success).count();
        let _ = writeln!(
            md,
            "## Chapter 5: ARMSP missions (§5.5)\n\n{:.0} s wall for the chapter; the same \
             missions as `armsp montecarlo --config configs/chapter5-missions.toml --tar de \
             --orpp fa --runs {} --seed {}` and `armsp montecarlo --config \
             configs/chapter5-montecarlo.toml --runs {} --seed {}`.\n",
            self.wall_s, s.exp1_runs, s.seed, s.exp2_runs, s.seed
        );
        let _ = writeln!(
            md,
            "### Experiment 1: {} missions at 7200 s, DE / FA (Figures 5.6–5.9)\n\n| quantity | thesis | ours (q1 / median / q3) |\n|---|---|---|",
            s.exp1_runs
        );
        let rows1: [(&Column, &str); 11] = [
            (&RESIDUAL, "small and positive in every mission (5.9)"),
            (&ROUTE_TIME, "approaches T_∇ = 7200 s (5.9)"),
            (&WEIGHT, "box plot, no numbers (5.6)"),
            (&TASKS, "box plot, no numbers (5.6)"),
            (&TAR_COST, "box plot (5.7)"),
            (&TAR_COST_FLOWN, "box plot (5.7)"),
            (&TAR_VIOLATION, "\"considerably approach zero\" (5.7)"),
            (&PATH_COST, "box plot (5.7)"),
            (&VIOLATION, "\"considerably approach zero\" (5.7)"),
            (&CPU_TAR, "\"in range of seconds\" (5.8, MATLAB)"),
            (&CPU_ORPP, "\"in range of seconds\" (5.8, MATLAB)"),
        ];
        let _ = writeln!(
            md,
            "| missions reaching the destination in time, without collision or broken limit | all (\"no failure has occurred\") | {ok1} of {} |",
            e1.rows.len()
        );
        for (col, thesis) in rows1 {
            let _ = writeln!(
                md,
                "| {} | {thesis} | {} |",
                col.label,
                quartiles(e1.rows.iter().map(col.value).collect())
            );
        }
        let legs: Vec<&montecarlo::LegRow> = e1.rows.iter().flat_map(|r| &r.legs).collect();
        let _ = writeln!(
            md,
            "| per leg: T_℘ planned, s ({} legs) | \"in a similar range\" as T_ε (5.8) | {} |\n| per leg: T_ε expected by the TAR, s | (5.8) | {} |\n| per leg: T_℘ / T_ε | \"very close to each other\" (5.8) | {} |",
            legs.len(),
            quartiles(legs.iter().map(|l| l.planned_time_s).collect()),
            quartiles(legs.iter().map(|l| l.expected_time_s).collect()),
            quartiles(
                legs.iter()
                    .map(|l| l.planned_time_s / l.expected_time_s)
                    .collect()
            ),
        );
        let _ = writeln!(
            md,
            "\n![Figure 5.6](fig-5.6.png)\n\n![Figure 5.7](fig-5.7.png)\n\n![Figure 5.8](fig-5.8.png)\n\n![Figure 5.9](fig-5.9.png)\n"
        );
        let sw = &self.same_world;
        let q =
            |f: fn(&crate::mission::MissionSummary) -> f64| quartiles(sw.iter().map(f).collect());
        let _ = writeln!(
            md,
            "The thesis flies its 50 missions \"with the same initial condition\"; the runs above are {} random worlds. The same number of missions in the first of those worlds, only the planners' seeds differing (the first mission is the world's own, Figure 5.10's): {} of {} reach the destination in time without collision or broken limit; residual {} s, weight {}, tasks {}, route re-plans {} (q1 / median / q3).\n",
            e1.rows.len(),
            sw.iter().filter(|m| m.success).count(),
            sw.len(),
            q(|m| m.residual_time_s),
            q(|m| m.weight),
            q(|m| m.tasks_completed as f64),
            q(|m| m.mission_replans as f64),
        );
        let e2 = &self.exp2;
        let _ = writeln!(
            md,
            "### Experiment 2: {} runs at 10 800 s for every TAR × ORPP pair (Figures 5.14–5.17)\n\nThesis: CPU \"in a very narrow boundary in range of seconds\" (5.14); weight and tasks \"almost in a same range for all applied algorithms\" (5.15); `Cost_total` \"almost between 4.5 to 7\" for all pairs (5.16; ours adds this machine's CPU seconds to our `C_TAR`, so its scale is not the thesis's); residual time positive \"except some outliers\" (5.17).\n",
            s.exp2_runs
        );
        let _ = writeln!(
            md,
            "| TAR / ORPP | success | residual s | weight | tasks | Cost_total | C_℘ s | Viol_TAR | CPU TAR s | CPU ORPP s |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for t in ALGS {
            for o in ORPPS {
                let rows: Vec<&RunRow> = pair(e2, t, o).collect();
                let q = |c: &Column| quartiles(rows.iter().map(|r| (c.value)(r)).collect());
                let _ = writeln!(
                    md,
                    "| {t} / {o} | {} of {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    rows.iter().filter(|r| r.success).count(),
                    rows.len(),
                    q(&RESIDUAL),
                    q(&WEIGHT),
                    q(&TASKS),
                    q(&COST_TOTAL),
                    q(&PATH_COST),
                    q(&TAR_VIOLATION),
                    q(&CPU_TAR),
                    q(&CPU_ORPP)
                );
            }
        }
        let failures: Vec<String> = e2
            .rows
            .iter()
            .filter(|r| !r.success)
            .map(|r| format!("run {} {}/{}: {}", r.run, r.tar, r.orpp, r.failure))
            .collect();
        let _ = writeln!(
            md,
            "\nFailures ({} of {}): {}.\n\n![Figure 5.14](fig-5.14.png)\n\n![Figure 5.15](fig-5.15.png)\n\n![Figure 5.16](fig-5.16.png)\n\n![Figure 5.17](fig-5.17.png)\n",
            failures.len(),
            e2.rows.len(),
            if failures.is_empty() {
                "none".to_string()
            } else {
                failures.join("; ")
            }
        );
        let m = &self.first_mission.1;
        let _ = writeln!(
            md,
            "### One mission and one world (Figures 5.10–5.13)\n\nFigure 5.10 is experiment 1's first mission (DE / FA, `armsp run --config configs/chapter5-missions.toml --seed {seed} --tar de --orpp fa`). The thesis's mission (its own world): 17 tasks on 17 paths, weight 47, 3 re-plans. Ours: {} tasks on {} legs, weight {:.1}, route re-plans {}, residual {:.0} s of {:.0} s ({}). Figures 5.11–5.13 are experiment 2's first world flown by every pair: the thesis finds CPU \"in range of seconds\" for every pair (5.11), every mission ending with a small positive residual time, ACO/DE, BBO/DE, BBO/BBO and BBO/FA the closest to the budget (5.12), and costs in one interval and violations near zero for every pair (5.13).\n\n![Figure 5.10](fig-5.10.png)\n\n![Figure 5.11](fig-5.11.png)\n\n![Figure 5.12](fig-5.12.png)\n\n![Figure 5.13](fig-5.13.png)\n",
            m.tasks_completed,
            m.legs,
            m.weight,
            m.mission_replans,
            m.residual_time_s,
            m.budget_s,
            if m.success { "success" } else { "failed" },
            seed = self.exp1.rows.first().map_or(0, |r| r.seed),
        );
        md
    }

    /// The figures, by the thesis's numbers.
    pub fn figures(&self) -> Vec<(String, Figure)> {
        let e1 = &self.exp1;
        let e2 = &self.exp2;
        let t1 = "Experiment 1";
        let t2 = "Experiment 2";
        let mut figs = vec![
            (
                "fig-5.6".into(),
                panels(e1, t1, &[(&WEIGHT, None), (&TASKS, None)]),
            ),
            (
                "fig-5.7".into(),
                panels(
                    e1,
                    t1,
                    &[
                        (&TAR_COST_FLOWN, None),
                        (&TAR_VIOLATION, None),
                        (&PATH_COST, None),
                        (&VIOLATION, None),
                    ],
                ),
            ),
            ("fig-5.8".into(), figure_5_8(e1, t1)),
            (
                "fig-5.9".into(),
                panels(
                    e1,
                    t1,
                    &[(&RESIDUAL, Some(0.0)), (&ROUTE_TIME, Some(7200.0))],
                ),
            ),
            ("fig-5.10".into(), self.first_mission.0.clone()),
        ];
        figs.extend(single_run_figures(e2));
        figs.extend([
            (
                "fig-5.14".into(),
                panels(e2, t2, &[(&CPU_TAR, None), (&CPU_ORPP, None)]),
            ),
            (
                "fig-5.15".into(),
                panels(e2, t2, &[(&WEIGHT, None), (&TASKS, None)]),
            ),
            ("fig-5.16".into(), panels(e2, t2, &[(&COST_TOTAL, None)])),
            ("fig-5.17".into(), panels(e2, t2, &[(&RESIDUAL, Some(0.0))])),
        ]);
        figs
    }
}
