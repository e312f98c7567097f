//! ORPP hot paths on scenario 4's leg (3.2 km around the island's northern tip, 324 samples):
//! one path-cost evaluation, and one full plan (population 100, 100 iterations, 7 control
//! points, serial evaluation).
#![allow(clippy::unwrap_used)]

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use environment::current::CurrentGrid;
use metaheur::{Executor, Problem, Termination};
use orpp::scenario::{ScenarioFile, ScenarioWorld};
use orpp::{LegProblem, LegView, OrppAlgorithm};

fn bench(c: &mut Criterion) {
    let file: ScenarioFile =
        toml::from_str(include_str!("../../configs/orpp/scenario4.toml")).unwrap();
    let w = ScenarioWorld::build(&file, 1).unwrap();
    let snap = Arc::new(w.current.snapshot(0.0));
    let grid = CurrentGrid::build(snap, [0.0, 0.0, w.map.width_m(), w.map.height_m()], 20.0);
    let est = w.obstacles.sense(&w.start, 0.0);
    let view = LegView {
        map: &w.map,
        mask: &w.mask,
        current: &grid,
        obstacles: &est,
        t0: 0.0,
        incoming: None,
    };
    let leg = LegProblem::new(view, &file.orpp, w.start, w.target).unwrap();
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
        format!("one path-cost evaluation ({} samples)", leg.samples()),
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 63;
                black_box(leg.cost(black_box(&xs[i])))
            })
        },
    );
    g.sample_size(10);
    for alg in OrppAlgorithm::ALL {
        g.bench_function(format!("full run {} (pop 100, 100 it)", alg.name()), |b| {
            b.iter(|| {
                black_box(
                    Executor::new(&leg, orpp::planner::solver(alg, &file.orpp))
                        .termination(Termination::iterations(100))
                        .parallel(false)
                        .seed(1)
                        .run()
                        .unwrap(),
                )
            })
        });
    }
    // The same leg sampled every 32 m (100 samples, the SPEC's floor): the cost per sample is
    // fixed, so the run time follows the sample count.
    let mut coarse_cfg = file.orpp.clone();
    coarse_cfg.sample_spacing_m = 40.0;
    let coarse = LegProblem::new(
        LegView {
            map: &w.map,
            mask: &w.mask,
            current: &grid,
            obstacles: &est,
            t0: 0.0,
            incoming: None,
        },
        &coarse_cfg,
        w.start,
        w.target,
    )
    .unwrap();
    g.bench_function(
        format!(
            "full run de, {} samples (sample_spacing_m = 40)",
            coarse.samples()
        ),
        |b| {
            b.iter(|| {
                black_box(
                    Executor::new(
                        &coarse,
                        orpp::planner::solver(OrppAlgorithm::De, &coarse_cfg),
                    )
                    .termination(Termination::iterations(100))
                    .parallel(false)
                    .seed(1)
                    .run()
                    .unwrap(),
                )
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
