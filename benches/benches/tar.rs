//! TAR hot paths on a thesis-style network: 50 waypoints on the Hook Passage chart, 15 tasks,
//! budget 7200 s. Decoding one route, and full runs (population 70, 100 iterations, serial).
#![allow(clippy::unwrap_used)]

use std::hint::black_box;

use armsp_environment::builtin;
use armsp_environment::map::chart::{ClassifyConfig, classify};
use armsp_environment::network::{self, NetworkConfig};
use armsp_tar::context::TarContext;
use armsp_tar::decode::{Decoder, Scratch};
use armsp_tar::{Algorithm, Objective, Planner, TarConfig};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let map = classify(
        &builtin::chart("hook-passage-10km").unwrap(),
        &ClassifyConfig::default(),
        None,
    )
    .unwrap()
    .map;
    let cfg = NetworkConfig {
        waypoints_min: 50,
        waypoints_max: 50,
        ..Default::default()
    };
    let net = network::generate(&cfg, &map, 7).unwrap();
    let ctx = TarContext::new(&net, Objective::default(), Decoder::BudgetAware, false);
    let xs: Vec<Vec<f64>> = (0..64)
        .map(|k| {
            (0..50)
                .map(|i| ((i * 37 + k * 11) % 300) as f64 - 200.0)
                .collect()
        })
        .collect();
    let mut g = c.benchmark_group("tar, 50 waypoints");
    g.bench_function("decode one route (budget-aware)", |b| {
        let mut s = Scratch::default();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(ctx.decode(black_box(&xs[i]), Decoder::BudgetAware, &mut s))
        })
    });
    g.bench_function("decode one route (thesis)", |b| {
        let mut s = Scratch::default();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(ctx.decode(black_box(&xs[i]), Decoder::Thesis, &mut s))
        })
    });
    let improving = TarContext::new(&net, Objective::default(), Decoder::BudgetAware, true);
    g.bench_function("decode + improve one route (no memo hits)", |b| {
        let mut s = Scratch::default();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            let d = improving.decode(&xs[i], Decoder::BudgetAware, &mut s);
            black_box(improving.improve_route(d.route))
        })
    });
    g.sample_size(10);
    for improve in [true, false] {
        for alg in Algorithm::METAHEURISTICS {
            let planner = Planner::new(
                &net,
                TarConfig {
                    improve,
                    parallel: false,
                    ..Default::default()
                },
            )
            .unwrap();
            let label = format!(
                "full run {} (pop 70, 100 it){}",
                alg.name(),
                if improve { "" } else { ", no improvement" }
            );
            g.bench_function(label, |b| {
                b.iter(|| black_box(planner.plan(alg, 3).unwrap()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
