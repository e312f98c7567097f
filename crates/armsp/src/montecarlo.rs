//! Monte Carlo over randomised missions (thesis §5.5.3): every requested TAR × ORPP pair on
//! each of N random worlds, in parallel, sharded deterministically across machines.
//!
//! Item `k = run · P + pair` (P pairs) is flown in world `derive_seed(seed, "mc-run", run)`;
//! shard `I/K` flies the items with `k mod K = I`. Each item depends only on its seeds, so the
//! merge of K shards equals the single-machine result (timing columns aside).

use std::fmt::Write as _;

use armsp_environment::seeding::derive_seed;
use armsp_viz::plot::BoxPlot;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::ArmspConfig;
use crate::error::ArmspError;
use crate::progress::Progress;
use crate::runner;

/// NaN (a quantity a mission that did not fly has not got) is written to JSON as `null`;
/// read back, `null` is NaN again, so that shards with such rows merge.
fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A field missing from an older `runs.json`: not measured.
fn nan() -> f64 {
    f64::NAN
}

/// One row: a mission flown by one pair in one world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Item index `run · pairs + pair`.
    pub item: usize,
    /// Run (world) index.
    pub run: usize,
    /// TAR algorithm.
    pub tar: String,
    /// ORPP algorithm.
    pub orpp: String,
    /// World seed.
    pub seed: u64,
    /// Waypoints of the world's network.
    pub waypoints: usize,
    /// Budget, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub budget_s: f64,
    /// Mission success.
    pub success: bool,
    /// Why it failed (empty on success).
    pub failure: String,
    /// The failure's broad cause (`None` on success, or when the mission could not be flown).
    #[serde(default)]
    pub cause: Option<crate::mission::FailureCause>,
    /// Residual time, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub residual_time_s: f64,
    /// Executed route time, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub route_time_s: f64,
    /// Weight collected.
    #[serde(deserialize_with = "f64_or_nan")]
    pub weight: f64,
    /// Tasks completed.
    pub tasks_completed: usize,
    /// Mission re-plans.
    pub mission_replans: usize,
    /// Path re-plans.
    pub path_replans: usize,
    /// Collisions.
    pub collisions: usize,
    /// Sum of integrated violations of the executed legs.
    #[serde(deserialize_with = "f64_or_nan")]
    pub violation: f64,
    /// Cost of the first route, `C_TAR`.
    #[serde(deserialize_with = "f64_or_nan")]
    pub tar_cost: f64,
    /// `C_TAR` of the mission as flown: the mean over legs of their routes' costs.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub tar_cost_flown: f64,
    /// `Viol_TAR` (3-5): the largest violation of any route the TAR planned.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub tar_violation: f64,
    /// `C_℘` (4-17): the mean over legs of the cost of the plan each set off with, seconds.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub path_cost_s: f64,
    /// `Cost_total` (5-3; includes CPU seconds).
    #[serde(deserialize_with = "f64_or_nan")]
    pub cost_total: f64,
    /// CPU of the TAR, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub cpu_tar_s: f64,
    /// CPU of the ORPP, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub cpu_orpp_s: f64,
    /// Wall time of the mission, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub wall_s: f64,
    /// The legs flown, in order (thesis Figure 5.8's per-leg `T_℘` against `T_ε`).
    #[serde(default)]
    pub legs: Vec<LegRow>,
}

/// One leg of a mission flown in a Monte Carlo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegRow {
    /// From node id.
    pub from: i64,
    /// To node id.
    pub to: i64,
    /// Mission time at the start of the leg, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub t_start_s: f64,
    /// The leg's path time as planned when it set off, `T_℘`, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub planned_time_s: f64,
    /// The TAR's expectation `T_ε = t_ij`, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub expected_time_s: f64,
    /// Path time as flown, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub path_time_s: f64,
    /// Leg time as flown, path and task time, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub actual_time_s: f64,
    /// Cost (4-17) of the plan it set off with, seconds; NaN when it had none.
    #[serde(deserialize_with = "f64_or_nan")]
    pub path_cost_s: f64,
    /// Path re-plans during the leg.
    pub replans: usize,
    /// ORPP CPU of the leg, seconds.
    #[serde(deserialize_with = "f64_or_nan")]
    pub cpu_s: f64,
    /// The route it was flown on (0 = the first route).
    pub route: usize,
}

impl LegRow {
    /// The row of a leg record.
    pub fn of(l: &crate::mission::LegRecord) -> LegRow {
        LegRow {
            from: l.from,
            to: l.to,
            t_start_s: l.t_start_s,
            planned_time_s: l.execution.planned_time_s,
            expected_time_s: l.expected_time_s,
            path_time_s: l.path_time_s,
            actual_time_s: l.actual_time_s,
            path_cost_s: l.first_plan_cost().unwrap_or(f64::NAN),
            replans: l.execution.replans,
            cpu_s: l.execution.cpu_s,
            route: l.route,
        }
    }
}

/// What a Monte Carlo was asked to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McMeta {
    /// Runs (worlds).
    pub runs: usize,
    /// Master seed.
    pub seed: u64,
    /// TAR algorithms.
    pub tar: Vec<String>,
    /// ORPP algorithms.
    pub orpp: Vec<String>,
    /// `I/K` of a shard, `None` for a complete result.
    pub shard: Option<(usize, usize)>,
}

impl McMeta {
    /// Whether item `k` (run `k / pairs`, pair `k mod pairs`) belongs to this shard.
    pub fn wants(&self, k: usize) -> bool {
        self.shard.is_none_or(|(i, n)| k % n == i)
    }

    /// Number of missions this shard flies.
    pub fn shard_items(&self) -> u64 {
        let items = self.runs * self.tar.len() * self.orpp.len();
        (0..items).filter(|&k| self.wants(k)).count() as u64
    }
}

/// The rows and their description (`runs.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McResult {
    /// The request.
    pub meta: McMeta,
    /// One row per item flown, in item order.
    pub rows: Vec<RunRow>,
}

/// The CSV columns (timing columns last).
pub const CSV_HEADER: &str = "item,run,tar,orpp,seed,waypoints,budget_s,success,failure,cause,residual_time_s,route_time_s,weight,tasks_completed,mission_replans,path_replans,collisions,violation,tar_cost,tar_cost_flown,tar_violation,path_cost_s,cost_total,cpu_tar_s,cpu_orpp_s,wall_s";

/// The columns of [`McResult::legs_csv`].
pub const LEGS_CSV_HEADER: &str = "item,tar,orpp,leg,from,to,t_start_s,planned_time_s,expected_time_s,path_time_s,actual_time_s,path_cost_s,replans,route,cpu_s";

impl McResult {
    /// Rows as CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from(CSV_HEADER);
        s.push('\n');
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},\"{}\",{},{:.3},{:.3},{:.4},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.3},{:.6},{:.6},{:.6},{:.6}",
                r.item,
                r.run,
                r.tar,
                r.orpp,
                r.seed,
                r.waypoints,
                r.budget_s,
                r.success,
                r.failure.replace('"', "'"),
                r.cause.map_or(String::new(), |c| {
                    serde_json::to_value(c)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default()
                }),
                r.residual_time_s,
                r.route_time_s,
                r.weight,
                r.tasks_completed,
                r.mission_replans,
                r.path_replans,
                r.collisions,
                r.violation,
                r.tar_cost,
                r.tar_cost_flown,
                r.tar_violation,
                r.path_cost_s,
                r.cost_total,
                r.cpu_tar_s,
                r.cpu_orpp_s,
                r.wall_s
            );
        }
        s
    }

    /// Every leg of every mission as CSV, one row per leg: the mission's `item`, its pair, the
    /// leg's index in the mission, then the [`LegRow`] fields (its CPU last).
    pub fn legs_csv(&self) -> String {
        let mut s = String::from(LEGS_CSV_HEADER);
        s.push('\n');
        for r in &self.rows {
            for (i, l) in r.legs.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{},{},{:.6}",
                    r.item,
                    r.tar,
                    r.orpp,
                    i,
                    l.from,
                    l.to,
                    l.t_start_s,
                    l.planned_time_s,
                    l.expected_time_s,
                    l.path_time_s,
                    l.actual_time_s,
                    l.path_cost_s,
                    l.replans,
                    l.route,
                    l.cpu_s
                );
            }
        }
        s
    }

    /// The pairs in request order.
    pub fn pairs(&self) -> Vec<(String, String)> {
        self.meta
            .tar
            .iter()
            .flat_map(|t| self.meta.orpp.iter().map(move |o| (t.clone(), o.clone())))
            .collect()
    }

    /// A Markdown summary per pair.
    pub fn summary_md(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Monte Carlo summary\n\n{} runs × {} pairs, master seed {}{}.\n",
            self.meta.runs,
            self.pairs().len(),
            self.meta.seed,
            self.meta
                .shard
                .map_or(String::new(), |(i, k)| format!(", shard {i}/{k}"))
        );
        let _ = writeln!(
            s,
            "| TAR | ORPP | missions | success | median residual s | median weight | median tasks | median mission re-plans | median path re-plans | collisions | max violation | median TAR cost | median Cost_total | median CPU TAR s | median CPU ORPP s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for (t, o) in self.pairs() {
            let rows: Vec<&RunRow> = self
                .rows
                .iter()
                .filter(|r| r.tar == t && r.orpp == o)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let med = |f: &dyn Fn(&RunRow) -> f64| {
                let mut v: Vec<f64> = rows.iter().map(|r| f(r)).collect();
                v.sort_by(f64::total_cmp);
                armsp_viz::plot::quantile(&v, 0.5)
            };
            let ok = rows.iter().filter(|r| r.success).count();
            let _ = writeln!(
                s,
                "| {t} | {o} | {} | {ok} ({:.0} %) | {:.0} | {:.1} | {:.0} | {:.0} | {:.0} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                rows.len(),
                100.0 * ok as f64 / rows.len() as f64,
                med(&|r| r.residual_time_s),
                med(&|r| r.weight),
                med(&|r| r.tasks_completed as f64),
                med(&|r| r.mission_replans as f64),
                med(&|r| r.path_replans as f64),
                rows.iter().map(|r| r.collisions).sum::<usize>(),
                rows.iter().map(|r| r.violation).fold(0.0, f64::max),
                med(&|r| r.tar_cost),
                med(&|r| r.cost_total),
                med(&|r| r.cpu_tar_s),
                med(&|r| r.cpu_orpp_s)
            );
        }
        let mut reasons: std::collections::BTreeMap<&str, usize> = Default::default();
        let mut causes: std::collections::BTreeMap<String, usize> = Default::default();
        for r in self.rows.iter().filter(|r| !r.success) {
            *reasons.entry(r.failure.as_str()).or_default() += 1;
            let cause = r
                .cause
                .map_or_else(|| "not flown".to_string(), |c| c.to_string());
            *causes.entry(cause).or_default() += 1;
        }
        if !reasons.is_empty() {
            let mut causes: Vec<(String, usize)> = causes.into_iter().collect();
            causes.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            let _ = writeln!(s, "\nFailures by cause:\n");
            for (cause, n) in causes {
                let _ = writeln!(s, "- {n} × {cause}");
            }
            let _ = writeln!(s, "\nFailures by reason:\n");
            for (reason, n) in reasons {
                let _ = writeln!(s, "- {n} × {reason}");
            }
        }
        s
    }

    /// Box plots per pair (thesis Figures 5.14–5.17): `(file stem, figure)`.
    pub fn box_plots(&self) -> Vec<(String, armsp_viz::Figure)> {
        type Metric = (&'static str, &'static str, fn(&RunRow) -> f64);
        let metrics: [Metric; 7] = [
            ("residual", "residual time s", |r| r.residual_time_s),
            ("weight", "weight", |r| r.weight),
            ("tasks", "tasks completed", |r| r.tasks_completed as f64),
            ("cost_total", "Cost_total (5-3)", |r| r.cost_total),
            ("cpu_tar", "TAR CPU s", |r| r.cpu_tar_s),
            ("cpu_orpp", "ORPP CPU s", |r| r.cpu_orpp_s),
            ("violation", "violation", |r| r.violation),
        ];
        metrics
            .iter()
            .map(|(name, label, f)| {
                let groups = self
                    .pairs()
                    .into_iter()
                    .map(|(t, o)| {
                        (
                            format!("{t}/{o}"),
                            self.rows
                                .iter()
                                .filter(|r| r.tar == t && r.orpp == o)
                                .map(f)
                                .collect(),
                        )
                    })
                    .collect();
                let plot = BoxPlot {
                    title: format!("{label} over {} runs", self.meta.runs),
                    ylabel: (*label).into(),
                    groups,
                    ..BoxPlot::default()
                };
                let w = (120 + 60 * self.pairs().len()).clamp(480, 1400);
                (format!("box_{name}"), plot.figure(w, 420))
            })
            .collect()
    }
}

impl RunRow {
    /// The row of a mission that did not fly (its world or its mission stopped with an
    /// error, `failure`): unsuccessful, no cause, nothing measured.
    fn not_flown(
        item: usize,
        run: usize,
        (tar, orpp): (&String, &String),
        cfg: &ArmspConfig,
        failure: String,
    ) -> RunRow {
        RunRow {
            item,
            run,
            tar: tar.clone(),
            orpp: orpp.clone(),
            seed: cfg.seed,
            waypoints: 0,
            budget_s: cfg.network.budget_s,
            success: false,
            failure,
            cause: None,
            residual_time_s: f64::NAN,
            route_time_s: f64::NAN,
            weight: 0.0,
            tasks_completed: 0,
            mission_replans: 0,
            path_replans: 0,
            collisions: 0,
            violation: 0.0,
            tar_cost: f64::NAN,
            tar_cost_flown: f64::NAN,
            tar_violation: f64::NAN,
            path_cost_s: f64::NAN,
            cost_total: f64::NAN,
            cpu_tar_s: 0.0,
            cpu_orpp_s: 0.0,
            wall_s: 0.0,
            legs: Vec::new(),
        }
    }
}

/// The configuration of Monte Carlo run `run`: the base with its own world seed.
pub fn run_config(base: &ArmspConfig, seed: u64, run: usize) -> ArmspConfig {
    let mut c = base.clone();
    c.seed = derive_seed(seed, "mc-run", run as u64);
    c.orpp.parallel = false;
    c.tar.parallel = false;
    c
}

/// Flies every item of the shard (`None`: all items); the configuration's relative paths
/// (chart, network, current files) resolve against `base_dir`.
/// `progress` counts the missions as they finish ([`Progress::hidden`] for none).
pub fn run(
    base: &ArmspConfig,
    base_dir: Option<&std::path::Path>,
    meta: &McMeta,
    progress: &Progress,
) -> Result<McResult, ArmspError> {
    for t in &meta.tar {
        armsp_tar::Algorithm::parse(t).map_err(|e| ArmspError::Config(e.to_string()))?;
    }
    for o in &meta.orpp {
        armsp_orpp::OrppAlgorithm::parse(o).map_err(|e| ArmspError::Config(e.to_string()))?;
    }
    let pairs: Vec<(String, String)> = meta
        .tar
        .iter()
        .flat_map(|t| meta.orpp.iter().map(move |o| (t.clone(), o.clone())))
        .collect();
    let p = pairs.len();
    let wanted = |k: usize| meta.wants(k);
    let runs: Vec<usize> = (0..meta.runs)
        .filter(|r| (0..p).any(|j| wanted(r * p + j)))
        .collect();
    let maps = runner::MapCache::default();
    // Each world's rows, and the error that kept it from being built.
    type WorldRows = (Vec<RunRow>, Option<ArmspError>);
    let results: Vec<Result<WorldRows, ArmspError>> = runs
        .par_iter()
        .map(|&r| {
            let cfg = run_config(base, meta.seed, r);
            let mut rows = Vec::new();
            let prepared = match runner::prepare_cached(cfg.clone(), base_dir, &maps) {
                Ok(p) => p,
                // A world that cannot be built fails its missions, named, and the others fly
                // on: the rest of a long run is not lost to one world.
                Err(e) => {
                    for (j, (t, o)) in pairs.iter().enumerate() {
                        let k = r * p + j;
                        if wanted(k) {
                            rows.push(RunRow::not_flown(
                                k,
                                r,
                                (t, o),
                                &cfg,
                                format!("world {} (seed {}) not built: {e}", r, cfg.seed),
                            ));
                            progress.inc();
                        }
                    }
                    return Ok((rows, Some(e)));
                }
            };
            for (j, (t, o)) in pairs.iter().enumerate() {
                let k = r * p + j;
                if !wanted(k) {
                    continue;
                }
                let mut pc = prepared.config.clone();
                pc.mission.tar = t.clone();
                pc.mission.orpp = o.clone();
                let pr = runner::Prepared {
                    config: pc,
                    env: prepared.env.clone(),
                    mask: prepared.mask.clone(),
                };
                let row = match runner::fly(&pr) {
                    Ok(log) => {
                        let s = log.summary;
                        let legs = log.legs.iter().map(LegRow::of).collect();
                        RunRow {
                            item: k,
                            run: r,
                            tar: t.clone(),
                            orpp: o.clone(),
                            seed: cfg.seed,
                            waypoints: pr.env.network.node_count(),
                            budget_s: s.budget_s,
                            success: s.success,
                            failure: s.failure_message.unwrap_or_default(),
                            cause: s
                                .failure
                                .as_ref()
                                .map(crate::mission::MissionFailure::cause),
                            residual_time_s: s.residual_time_s,
                            route_time_s: s.route_time_s,
                            weight: s.weight,
                            tasks_completed: s.tasks_completed,
                            mission_replans: s.mission_replans,
                            path_replans: s.path_replans,
                            collisions: s.collisions,
                            violation: s.violation,
                            tar_cost: s.tar_cost,
                            tar_cost_flown: s.tar_cost_flown,
                            tar_violation: s.tar_violation,
                            path_cost_s: s.path_cost_s,
                            cost_total: s.cost_total,
                            cpu_tar_s: s.cpu_tar_s,
                            cpu_orpp_s: s.cpu_orpp_s,
                            wall_s: s.wall_s,
                            legs,
                        }
                    }
                    Err(e) => RunRow {
                        waypoints: pr.env.network.node_count(),
                        ..RunRow::not_flown(k, r, (t, o), &cfg, e.to_string())
                    },
                };
                rows.push(row);
                progress.inc();
            }
            Ok((rows, None))
        })
        .collect();
    progress.finish();
    let mut rows = Vec::new();
    let (mut built, mut first_error) = (0, None);
    for r in results {
        let (r, e) = r?;
        rows.extend(r);
        match e {
            None => built += 1,
            Some(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    // No world at all: the configuration, not the luck of the draw (a clear error, as for a
    // single mission).
    if built == 0
        && let Some(e) = first_error
    {
        return Err(e);
    }
    rows.sort_by_key(|r| r.item);
    Ok(McResult {
        meta: meta.clone(),
        rows,
    })
}

/// Combines shard results: they must describe the same Monte Carlo; the union must hold each
/// item once.
pub fn merge(parts: Vec<McResult>) -> Result<McResult, ArmspError> {
    let Some(first) = parts.first() else {
        return Err(ArmspError::Config("merge: no inputs".into()));
    };
    let mut meta = first.meta.clone();
    meta.shard = None;
    let mut rows = Vec::new();
    for p in &parts {
        let mut m = p.meta.clone();
        m.shard = None;
        if m != meta {
            return Err(ArmspError::Config(format!(
                "merge: shard {:?} describes another Monte Carlo ({} runs, seed {}) than the first ({} runs, seed {})",
                p.meta.shard, p.meta.runs, p.meta.seed, meta.runs, meta.seed
            )));
        }
        rows.extend(p.rows.iter().cloned());
    }
    rows.sort_by_key(|r| r.item);
    for w in rows.windows(2) {
        if w[0].item == w[1].item {
            return Err(ArmspError::Config(format!(
                "merge: item {} appears twice (overlapping shards)",
                w[0].item
            )));
        }
    }
    let expected = meta.runs * meta.tar.len() * meta.orpp.len();
    if rows.len() != expected {
        return Err(ArmspError::Config(format!(
            "merge: {} of {expected} items present (a shard is missing)",
            rows.len()
        )));
    }
    Ok(McResult { meta, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{FailureCause, MissionFailure};

    fn row(item: usize, failure: Option<MissionFailure>) -> RunRow {
        RunRow {
            item,
            run: item,
            tar: "pso".into(),
            orpp: "de".into(),
            seed: 1,
            waypoints: 30,
            budget_s: 10_800.0,
            success: failure.is_none(),
            failure: failure
                .as_ref()
                .map(ToString::to_string)
                .unwrap_or_default(),
            cause: failure.as_ref().map(MissionFailure::cause),
            residual_time_s: 100.0,
            route_time_s: 10_700.0,
            weight: 50.0,
            tasks_completed: 5,
            mission_replans: 1,
            path_replans: 2,
            collisions: 0,
            violation: 0.0,
            tar_cost: 0.6,
            tar_cost_flown: 0.6,
            tar_violation: 0.0,
            path_cost_s: 900.0,
            cost_total: 0.7,
            cpu_tar_s: 0.1,
            cpu_orpp_s: 0.2,
            wall_s: 0.3,
            legs: Vec::new(),
        }
    }

    #[test]
    fn a_row_that_did_not_fly_survives_its_json_round_trip() {
        // NaN is written as null; a shard holding such a row must still merge.
        let mut r = row(0, None);
        r.residual_time_s = f64::NAN;
        r.legs.push(LegRow {
            from: 1,
            to: 2,
            t_start_s: 0.0,
            planned_time_s: 10.0,
            expected_time_s: 11.0,
            path_time_s: 10.0,
            actual_time_s: 10.0,
            path_cost_s: f64::NAN,
            replans: 0,
            cpu_s: 0.1,
            route: 0,
        });
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains("null"), "{text}");
        let back: RunRow = serde_json::from_str(&text).unwrap();
        assert!(back.residual_time_s.is_nan() && back.legs[0].path_cost_s.is_nan());
        assert_eq!(back.weight, r.weight);
        // A row written before a column existed reads it as not measured.
        let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
        old.as_object_mut().unwrap().remove("path_cost_s");
        let back: RunRow = serde_json::from_value(old).unwrap();
        assert!(back.path_cost_s.is_nan());
    }

    #[test]
    fn failures_are_grouped_by_their_typed_cause() {
        let rows = vec![
            row(0, None),
            row(1, Some(MissionFailure::Late { by_s: 39.0 })),
            row(2, Some(MissionFailure::Late { by_s: 1246.0 })),
            row(3, Some(MissionFailure::Collisions { count: 3 })),
            row(
                4,
                Some(MissionFailure::DestinationCutOff {
                    edge: [23, 1],
                    no_route: None,
                }),
            ),
            row(5, Some(MissionFailure::NoRouteLeft)),
        ];
        let r = McResult {
            meta: McMeta {
                runs: 6,
                seed: 1,
                tar: vec!["pso".into()],
                orpp: vec!["de".into()],
                shard: None,
            },
            rows,
        };
        let md = r.summary_md();
        let causes = md.split("Failures by cause:").nth(1).unwrap();
        let causes = causes.split("Failures by reason:").next().unwrap();
        assert!(
            causes.contains(&format!("- 2 × {}", FailureCause::Late)),
            "{causes}"
        );
        assert!(
            causes.contains(&format!("- 2 × {}", FailureCause::DestinationCutOff)),
            "{causes}"
        );
        assert!(
            causes.contains(&format!("- 1 × {}", FailureCause::Collision)),
            "{causes}"
        );
        // The CSV carries the cause by name; the JSON round trip keeps it.
        let csv = r.csv();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "cause").unwrap();
        let line = csv.lines().nth(2).unwrap();
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[col], "late", "{line}");
        let back: McResult = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
    }
}
