//! Per-iteration overhead of each solver: everything but the objective. Population 100 in 15
//! dimensions on a trivial objective, evaluated serially; 100 iterations per sample, so the
//! reported time divided by 100 is the per-iteration overhead (the initial population is
//! included, which makes the figure slightly pessimistic).
#![allow(clippy::unwrap_used)]

use std::hint::black_box;

use armsp_metaheur::*;
use criterion::{Criterion, criterion_group, criterion_main};

fn overhead(c: &mut Criterion) {
    // A linear objective costs ~1 ns (so the time measured is the solver's own work) yet ranks
    // every member differently (so FA really moves each firefly towards the brighter ones).
    let p = FnProblem::new(Bounds::uniform(15, -1.0, 1.0).unwrap(), |x: &[f64]| x[0]);
    let mut g = c.benchmark_group("solver overhead, pop 100, 15-D, 100 iterations");
    g.sample_size(20);
    type Make = Box<dyn Fn() -> Box<dyn Solver + Send>>;
    let solvers: Vec<(&str, Make)> = vec![
        (
            "pso",
            Box::new(|| {
                Box::new(Pso::new(PsoConfig {
                    population: 100,
                    ..Default::default()
                }))
            }),
        ),
        (
            "de",
            Box::new(|| {
                Box::new(De::new(DeConfig {
                    population: 100,
                    ..Default::default()
                }))
            }),
        ),
        (
            "fa",
            Box::new(|| {
                Box::new(Fa::new(FaConfig {
                    population: 100,
                    ..Default::default()
                }))
            }),
        ),
        (
            "bbo",
            Box::new(|| {
                Box::new(Bbo::new(BboConfig {
                    population: 100,
                    ..Default::default()
                }))
            }),
        ),
        (
            "ga",
            Box::new(|| {
                Box::new(Ga::new(GaConfig {
                    population: 100,
                    ..Default::default()
                }))
            }),
        ),
    ];
    for (name, make) in &solvers {
        g.bench_function(*name, |b| {
            b.iter(|| {
                black_box(
                    Executor::new(&p, make())
                        .termination(Termination::iterations(100))
                        .parallel(false)
                        .seed(1)
                        .run()
                        .unwrap(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, overhead);
criterion_main!(benches);
