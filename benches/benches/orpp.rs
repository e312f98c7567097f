//! ORPP hot paths on scenario 4's leg (3.2 km around the island's northern tip, 324 samples):
//! one path-cost evaluation at the reference and at the search fidelity, a full search as the
//! thesis runs it (population 100, 100 iterations, every candidate at the reference fidelity),
//! a first plan and a warm re-plan as a mission makes them (stagnation stop, search fidelity,
//! verification; serial evaluation).
#![allow(clippy::unwrap_used)]

use std::hint::black_box;
use std::sync::Arc;

use armsp_environment::current::CurrentGrid;
use armsp_metaheur::{Executor, Problem, Termination};
use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{LegProblem, OrppAlgorithm, plan_leg};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let file: ScenarioFile =
        toml::from_str(include_str!("../../configs/orpp/scenario4.toml")).unwrap();
    let w = ScenarioWorld::build(&file, 1).unwrap();
    let snap = Arc::new(w.current.snapshot(0.0));
    let grid = CurrentGrid::build(snap, [0.0, 0.0, w.map.width_m(), w.map.height_m()], 20.0);
    let est = w.world().sense_obstacles(&w.start, 0.0);
    let leg = LegProblem::new(w.view(&grid, &est, 0.0), &file.orpp, w.start, w.target).unwrap();
    let xs: Vec<Vec<f64>> = (0..64)
        .map(|k| {
            let b = leg.bounds();
            (0..b.dim())
                .map(|i| b.lower()[i] + ((i * 31 + k * 17) % 97) as f64 / 96.0 * b.range(i))
                .collect()
        })
        .collect();
    let mut g = c.benchmark_group("orpp, scenario 4 leg");
    g.bench_function(
        format!("reference evaluation ({} samples)", leg.samples()),
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 63;
                black_box(leg.cost_below(black_box(&xs[i]), f64::INFINITY))
            })
        },
    );
    g.bench_function(
        format!("search evaluation (stride {})", leg.search_stride()),
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 63;
                black_box(leg.cost(black_box(&xs[i])))
            })
        },
    );
    // Candidates near a good path (where a converging search spends its evaluations): the
    // reference planner's path with small offsets.
    let seed_x = armsp_orpp::reference::plan(&leg)
        .map(|r| leg.follow_polyline(&r.polyline))
        .unwrap_or_else(|| leg.straight_line());
    let near: Vec<Vec<f64>> = (0..64)
        .map(|k| {
            let mut x = seed_x.clone();
            for (i, v) in x.iter_mut().enumerate() {
                *v += (((i * 31 + k * 17) % 97) as f64 / 96.0 - 0.5) * 20.0;
            }
            leg.bounds().clamp(&mut x);
            x
        })
        .collect();
    for (name, fid) in [("reference", false), ("search", true)] {
        g.bench_function(format!("{name} evaluation near a good path"), |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 63;
                let x = black_box(&near[i]);
                black_box(if fid {
                    leg.cost(x)
                } else {
                    leg.cost_below(x, f64::INFINITY)
                })
            })
        });
    }
    g.sample_size(10);
    let thesis = file.orpp.clone().thesis();
    let leg_thesis = LegProblem::new(w.view(&grid, &est, 0.0), &thesis, w.start, w.target).unwrap();
    for alg in OrppAlgorithm::ALL {
        g.bench_function(
            format!("thesis search {} (pop 100, 100 it, reference)", alg.name()),
            |b| {
                b.iter(|| {
                    black_box(
                        Executor::new(&leg_thesis, armsp_orpp::planner::solver(alg, &thesis))
                            .termination(Termination::iterations(100))
                            .parallel(false)
                            .seed(1)
                            .run()
                            .unwrap(),
                    )
                })
            },
        );
        g.bench_function(
            format!(
                "mission plan {} (stagnation, search fidelity, verified)",
                alg.name()
            ),
            |b| {
                b.iter(|| {
                    black_box(
                        plan_leg(
                            &leg,
                            armsp_orpp::planner::solver(alg, &file.orpp),
                            &file.orpp.plan_budget(),
                            1,
                            vec![],
                        )
                        .unwrap(),
                    )
                })
            },
        );
        g.bench_function(
            format!(
                "mission warm re-plan {} (pop {})",
                alg.name(),
                file.orpp.replan_population
            ),
            |b| {
                b.iter(|| {
                    black_box(
                        plan_leg(
                            &leg,
                            armsp_orpp::planner::solver_with_population(
                                alg,
                                &file.orpp,
                                file.orpp.replan_population(),
                            ),
                            &file.orpp.replan_budget(),
                            1,
                            vec![seed_x.clone()],
                        )
                        .unwrap(),
                    )
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
