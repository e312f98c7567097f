//! The first-plan study of docs/MODEL.md ("First plans"): on the legs a chapter-5 mission
//! flies, how a local first plan around a feasible straight line (`orpp.local_first`)
//! compares with the population-wide search it replaces, in path cost at the reference
//! fidelity and in planning CPU.
//!
//! Worlds of `configs/chapter5-montecarlo.toml` with seeds `1..=WORLDS`; in each, every
//! `STRIDE`-th network edge is planned from its first end to its other at mission time
//! `600 s × its index` (so the legs meet different field updates), with each ORPP algorithm,
//! once with `local_first = true` and once with `false`, the same seed for both. Legs whose
//! straight line fails the reference check are planned identically both ways and only
//! counted.
//!
//! `cargo run --release -p armsp --example first_plan_study [-- WORLDS [STRIDE]]` (defaults
//! 10 and 6: about 150 legs, a minute and a half on two cores)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use armsp::config::ArmspConfig;
use armsp_orpp::{LegRequest, OrppAlgorithm, World};
use rayon::prelude::*;

const CONFIG: &str = include_str!("../../../configs/chapter5-montecarlo.toml");

/// One leg planned both ways: (line feasible, local cost, global cost, local CPU, global CPU,
/// local evals, global evals).
type Row = (bool, f64, f64, f64, f64, usize, usize);

fn percentile(v: &[f64], p: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a count"))
        .collect();
    let worlds = args.first().copied().unwrap_or(10) as u64;
    let stride = args.get(1).copied().unwrap_or(6).max(1);
    let base = ArmspConfig::from_toml(CONFIG, "configs/chapter5-montecarlo.toml").unwrap();
    let cache = armsp::runner::MapCache::default();
    let prepared: Vec<_> = (1..=worlds)
        .map(|seed| {
            let mut c = base.clone();
            c.seed = seed;
            armsp::runner::prepare_cached(c, None, &cache).unwrap()
        })
        .collect();
    println!(
        "# First plans on mission legs\n\n`cargo run --release -p armsp --example first_plan_study -- {worlds} {stride}`: \
         {worlds} chapter-5 worlds, every {stride}th edge, each algorithm; *local* is the first plan with \
         `local_first = true`, *global* with `false` (same seed). Cost ratios over the legs whose straight \
         line passes the reference check; CPU is the planning thread's, summed over those legs.\n"
    );
    println!(
        "| algorithm | legs | straight line feasible | local / global − 1: mean | median | p90 | max | min | CPU global s | CPU local s | CPU ratio | evals median global / local |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for alg in OrppAlgorithm::ALL {
        let jobs: Vec<(usize, usize)> = prepared
            .iter()
            .enumerate()
            .flat_map(|(w, p)| {
                (0..p.env.network.edges().len())
                    .step_by(stride)
                    .map(move |k| (w, k))
            })
            .collect();
        let rows: Vec<Row> = jobs
            .par_iter()
            .map(|&(w, k)| {
                let p = &prepared[w];
                let env = &p.env;
                let world = World {
                    map: &env.map,
                    mask: &p.mask,
                    current: &env.current,
                    obstacles: &env.obstacles,
                    faults: armsp_orpp::Faults::NONE,
                };
                let e = env.network.edge(k);
                let request = LegRequest {
                    start: env.network.node(e.a).position,
                    target: env.network.node(e.b).position,
                    t_start: 600.0 * k as f64,
                    seed: 1000 * w as u64 + k as u64,
                    initial: None,
                    deadline_s: None,
                    way_round: false,
                    refuges: Vec::new(),
                };
                let plan = |local_first: bool| {
                    let cfg = armsp_orpp::OrppConfig {
                        local_first,
                        ..p.config.orpp.clone()
                    };
                    let make = armsp_orpp::planner::factory(alg, &cfg);
                    armsp_orpp::plan_at(&world, &cfg, &request, &make).unwrap()
                };
                let (l, g) = (plan(true), plan(false));
                let line_feasible = l.search != armsp_orpp::FirstSearch::Population;
                (
                    line_feasible,
                    l.eval.cost,
                    g.eval.cost,
                    l.cpu_s,
                    g.cpu_s,
                    l.evals,
                    g.evals,
                )
            })
            .collect();
        let local: Vec<&Row> = rows.iter().filter(|r| r.0).collect();
        let rel: Vec<f64> = local.iter().map(|r| r.1 / r.2 - 1.0).collect();
        let cpu = |f: fn(&Row) -> f64| local.iter().map(|r| f(r)).sum::<f64>();
        let (cg, cl) = (cpu(|r| r.4), cpu(|r| r.3));
        let evals = |f: fn(&Row) -> usize| {
            percentile(&local.iter().map(|r| f(r) as f64).collect::<Vec<_>>(), 0.5)
        };
        let pct = |x: f64| format!("{:+.3} %", 100.0 * x);
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.1} | {:.0} / {:.0} |",
            alg.name(),
            rows.len(),
            local.len(),
            pct(rel.iter().sum::<f64>() / rel.len() as f64),
            pct(percentile(&rel, 0.5)),
            pct(percentile(&rel, 0.9)),
            pct(percentile(&rel, 1.0)),
            pct(percentile(&rel, 0.0)),
            cg,
            cl,
            cg / cl,
            evals(|r| r.6),
            evals(|r| r.5),
        );
    }
}
