//! The search-budget study of `docs/budgets.md`: what a first plan and a warm re-plan cost
//! and what they find, under the thesis's fixed 100 × 100 search and under candidate mission
//! budgets (population, stagnation window and tolerance, search fidelity), on the legs of the
//! four §4.5 scenarios.
//!
//! First plans: each scenario, seeds 1–8, each algorithm, planned at the leg's start. Warm
//! re-plans: from the point the first plan reaches after one field update, in the field and
//! obstacles sensed there, warm-started from the rest of the first plan. Reported per budget:
//! plans feasible at the reference fidelity, the median and worst path time relative to the
//! thesis budget's plan of the same leg, and the median evaluations and CPU of a plan.
//!
//! `cargo run --release -p armsp --example budget_study`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::fmt::Write as _;

use armsp_environment::Vec3;
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{Fidelity, LegPlan, LegProblem, OrppAlgorithm, OrppConfig, plan_leg};
use rayon::prelude::*;

mod common;
use armsp::scenarios::ORPP_SCENARIOS as SCENARIOS;
use common::median;

/// One budget under test.
#[derive(Clone)]
struct Budget {
    name: String,
    cfg: fn(&OrppConfig) -> OrppConfig,
}

/// One plan: feasible, time, evaluations, CPU.
#[derive(Clone, Copy)]
struct Outcome {
    feasible: bool,
    time: f64,
    evals: f64,
    cpu: f64,
}

fn outcome(p: &LegPlan) -> Outcome {
    Outcome {
        feasible: p.eval.feasible,
        time: p.eval.time_s,
        evals: p.evals as f64,
        cpu: p.cpu_s,
    }
}

/// The first plan and the warm re-plan of one leg under `cfg`.
fn plans(
    world: &ScenarioWorld,
    t0: f64,
    alg: OrppAlgorithm,
    cfg: &OrppConfig,
    seed: u64,
) -> (Outcome, Option<Outcome>) {
    let g0 = world.sensed_grid(t0);
    let est0 = world.world().sense_obstacles(&world.start, t0);
    let leg0 = LegProblem::new(world.view(&g0, &est0, t0), cfg, world.start, world.target).unwrap();
    let p0 = armsp_orpp::plan_builtin(&leg0, alg, &cfg.plan_budget(), seed, vec![]).unwrap();
    let first = outcome(&p0);
    let t1 = t0 + world.current.config().update_period_s;
    let Some(k) = p0.samples.iter().position(|s| s.t >= t1 - t0) else {
        return (first, None);
    };
    let pos = Vec3::new(p0.samples[k].x, p0.samples[k].y, p0.samples[k].z);
    let g1 = world.sensed_grid(t1);
    let est1 = world.world().sense_obstacles(&pos, t1);
    let Ok(leg1) = LegProblem::new(world.view(&g1, &est1, t1), cfg, pos, world.target) else {
        return (first, None);
    };
    let rest: Vec<Vec3> = p0.samples[k..]
        .iter()
        .map(|s| Vec3::new(s.x, s.y, s.z))
        .collect();
    let p1 = plan_leg(
        &leg1,
        armsp_orpp::planner::solver_with_population(alg, cfg, cfg.replan_population()),
        &cfg.replan_budget(),
        seed + 100,
        vec![leg1.follow_polyline(&rest)],
    )
    .unwrap();
    (first, Some(outcome(&p1)))
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // Populations set through the solvers' tables (what the thesis preset uses) are written
    // out in `pops`; `stagnation_window = 1000` switches the stagnation stop off.
    fn pops(c: &OrppConfig, plan: usize, replan: usize) -> OrppConfig {
        OrppConfig {
            plan_population: plan,
            replan_population: replan,
            ..c.clone()
        }
    }
    let budgets = [
        Budget {
            name: "thesis: pop 100 × 100 it, re-plan 100 × 40, reference fidelity".into(),
            cfg: |c| c.clone().thesis(),
        },
        Budget {
            name: "thesis budget, search fidelity".into(),
            cfg: |c| OrppConfig {
                fidelity: Fidelity::Multi,
                ..c.clone().thesis()
            },
        },
        Budget {
            name: "defaults (`[orpp]`): pop 40 × 100 it, stagnation 30 / 1e-5".into(),
            cfg: |c| c.clone(),
        },
        Budget {
            name: "pop 60 × 100 it, stagnation 15 / 1e-5 (defaults before 2026-12-17)".into(),
            cfg: |c| OrppConfig {
                iterations: 100,
                stagnation_window: 15,
                stagnation_tol: 1e-5,
                ..pops(c, 60, 20)
            },
        },
        Budget {
            name: "pop 60 × 100 it, stagnation 20 / 1e-5".into(),
            cfg: |c| OrppConfig {
                iterations: 100,
                stagnation_window: 20,
                stagnation_tol: 1e-5,
                ..pops(c, 60, 20)
            },
        },
        Budget {
            name: "pop 60 × 100 it, stagnation 30 / 1e-5".into(),
            cfg: |c| OrppConfig {
                iterations: 100,
                stagnation_window: 30,
                stagnation_tol: 1e-5,
                ..pops(c, 60, 20)
            },
        },
        Budget {
            name: "pop 80 × 100 it, stagnation 20 / 1e-5".into(),
            cfg: |c| OrppConfig {
                iterations: 100,
                stagnation_window: 20,
                stagnation_tol: 1e-5,
                ..pops(c, 80, 20)
            },
        },
        Budget {
            name: "pop 100 × 100 it, stagnation 15 / 1e-5".into(),
            cfg: |c| OrppConfig {
                iterations: 100,
                stagnation_window: 15,
                stagnation_tol: 1e-5,
                ..pops(c, 100, 20)
            },
        },
    ];
    let seeds: Vec<u64> = (1..=8).collect();
    let mut md = String::new();
    writeln!(
        md,
        "# Search budgets\n\nGenerated by `cargo run --release -p armsp --example budget_study`. \
         First plans of the four §4.5 scenario legs (seeds 1–8, each algorithm) and warm re-plans one field update \
         later (from where the first plan has taken the vehicle, warm-started from its rest), under each budget. \
         *Time ratio* is the plan's path time over the thesis budget's plan of the same leg, algorithm and seed \
         (both feasible); evaluations and CPU are per plan (one thread).\n"
    )
    .unwrap();
    writeln!(
        md,
        "| budget | scenario | first plans feasible | first: median time ratio | first: worst | first: median evals | first: median CPU s | re-plans feasible | re-plan: median time ratio | re-plan: median evals | re-plan: median CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    )
    .unwrap();
    for (si, text) in SCENARIOS.iter().enumerate() {
        let file: ScenarioFile = toml::from_str(text).unwrap();
        let jobs: Vec<(u64, OrppAlgorithm)> = seeds
            .iter()
            .flat_map(|&s| OrppAlgorithm::ALL.map(|a| (s, a)))
            .collect();
        // Every budget on every job; worlds built once per seed.
        let results: Vec<Vec<(Outcome, Option<Outcome>)>> = jobs
            .par_iter()
            .map(|&(seed, alg)| {
                let world = ScenarioWorld::build(&file, seed).unwrap();
                budgets
                    .iter()
                    .map(|b| plans(&world, file.scenario.t0_s, alg, &(b.cfg)(&file.orpp), seed))
                    .collect()
            })
            .collect();
        for (bi, b) in budgets.iter().enumerate() {
            let (mut ft, mut fe, mut fc, mut rt, mut re, mut rc) =
                (vec![], vec![], vec![], vec![], vec![], vec![]);
            let (mut ffeas, mut rfeas, mut rn) = (0, 0, 0);
            for r in &results {
                let (f, rp) = r[bi];
                let (f0, rp0) = r[0];
                ffeas += usize::from(f.feasible);
                if f.feasible && f0.feasible {
                    ft.push(f.time / f0.time);
                }
                fe.push(f.evals);
                fc.push(f.cpu);
                if let (Some(p), Some(p0)) = (rp, rp0) {
                    rn += 1;
                    rfeas += usize::from(p.feasible);
                    if p.feasible && p0.feasible {
                        rt.push(p.time / p0.time);
                    }
                    re.push(p.evals);
                    rc.push(p.cpu);
                }
            }
            let worst = ft.iter().copied().fold(f64::NAN, f64::max);
            writeln!(
                md,
                "| {} | {} | {ffeas} / {} | {:.4} | {:.4} | {:.0} | {:.3} | {rfeas} / {rn} | {:.4} | {:.0} | {:.3} |",
                b.name,
                si + 1,
                results.len(),
                median(&mut ft),
                worst,
                median(&mut fe),
                median(&mut fc),
                median(&mut rt),
                median(&mut re),
                median(&mut rc),
            )
            .unwrap();
        }
        println!("scenario {} done", si + 1);
    }
    let out = root.join("docs/budgets.md");
    std::fs::write(&out, md).unwrap();
    println!("wrote {}", out.display());
}
