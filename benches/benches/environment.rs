//! Hot paths of the environment: current sampling (grid and analytic), an obstacle's predicted
//! drift, line of sight across the 10 km chart, chart classification, grid construction.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::sync::Arc;

use armsp_environment::current::{CurrentConfig, CurrentGrid, CurrentModel, CurrentSampler};
use armsp_environment::map::TerrainMap;
use armsp_environment::map::chart::{ClassifyConfig, classify};
use armsp_environment::obstacles::{ObstacleEstimate, ObstacleKind};
use armsp_environment::{Vec3, builtin};
use criterion::{Criterion, criterion_group, criterion_main};

fn points(n: usize) -> Vec<Vec3> {
    // A deterministic scatter over the map and the depth band.
    (0..n)
        .map(|i| {
            let f = i as f64;
            Vec3::new(
                (f * 137.508).rem_euclid(10_000.0),
                (f * 271.828).rem_euclid(10_000.0),
                (f * 7.3).rem_euclid(100.0),
            )
        })
        .collect()
}

fn current(c: &mut Criterion) {
    let model = CurrentModel::new(&CurrentConfig::default(), 10_000.0, 10_000.0, 1).unwrap();
    let snap = Arc::new(model.snapshot(0.0));
    let grid = CurrentGrid::build(snap.clone(), [0.0, 0.0, 10_000.0, 10_000.0], 20.0);
    let pts = points(4096);
    let mut g = c.benchmark_group("current");
    // Along a path: consecutive samples 10 m apart, as the planners query the field.
    let path: Vec<Vec3> = (0..4096)
        .map(|i| {
            Vec3::new(
                2000.0 + i as f64 * 1.5,
                3000.0 + i as f64 * 1.0,
                10.0 + (i % 800) as f64 * 0.1,
            )
        })
        .collect();
    g.bench_function("grid sample along a path (trilinear)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 4095;
            black_box(grid.velocity(black_box(&path[i])))
        })
    });
    g.bench_function("grid sample, random points over the map (trilinear)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 4095;
            black_box(grid.velocity(black_box(&pts[i])))
        })
    });
    g.bench_function("analytic sample (50 vortices, 2 layers)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 4095;
            black_box(snap.velocity(black_box(&pts[i])))
        })
    });
    g.sample_size(10);
    g.bench_function("grid build 2.5 km window, 5 layers", |b| {
        b.iter(|| {
            black_box(CurrentGrid::build(
                snap.clone(),
                [3000.0, 3000.0, 5500.0, 5500.0],
                20.0,
            ))
        })
    });
    g.bench_function("snapshot at t = 7200 s (120 update steps)", |b| {
        b.iter(|| black_box(model.snapshot(7200.0)))
    });
    g.finish();
}

/// A current-driven obstacle's predicted drift (docs/MODEL.md "predicting a drifting
/// obstacle"): built once per sensing, read at every sample of every evaluated path.
fn drift(c: &mut Criterion) {
    let model = CurrentModel::new(&CurrentConfig::default(), 10_000.0, 10_000.0, 1).unwrap();
    let snap = model.snapshot(0.0);
    let map = TerrainMap::from_values(1000, 1000, 10.0, vec![1.0; 1000 * 1000]).unwrap();
    let line = ObstacleEstimate {
        id: 0,
        kind: ObstacleKind::CurrentDriven,
        centre: Vec3::new(4000.0, 5000.0, 30.0),
        velocity: Vec3::new(0.2, -0.1, 0.0),
        radius_m: 50.0,
        sigma_m: 10.0,
        sigma_growth_mps: 0.02,
        sigma_diffusion: 0.63,
        sensed_at_s: 0.0,
        velocity_until_s: None,
        drift: None,
    };
    let drifting = line.clone().drifting_in(&snap, &map);
    let mut g = c.benchmark_group("obstacles");
    g.bench_function(
        "predict a drift (1800 s in 30 s steps, analytic current)",
        |b| b.iter(|| black_box(black_box(line.clone()).drifting_in(&snap, &map))),
    );
    let mut t = 0.0;
    g.bench_function("predicted centre and boundary, straight line", |b| {
        b.iter(|| {
            t = (t + 7.3) % 2000.0;
            black_box(line.predict(black_box(t)))
        })
    });
    g.bench_function("predicted centre and boundary, on a drift", |b| {
        b.iter(|| {
            t = (t + 7.3) % 2000.0;
            black_box(drifting.predict(black_box(t)))
        })
    });
    g.finish();
}

fn map(c: &mut Criterion) {
    let chart = builtin::chart("hook-passage-10km").unwrap();
    let m = classify(&chart, &ClassifyConfig::default(), None)
        .unwrap()
        .map;
    let mask = m.coast_mask(20.0);
    let mut g = c.benchmark_group("map");
    g.bench_function(
        "line of sight across 10 km (open water, full length)",
        |b| {
            b.iter(|| {
                black_box(m.line_of_sight(black_box((9500.0, 100.0)), black_box((9900.0, 9900.0))))
            })
        },
    );
    g.bench_function(
        "blocked length along a 10 km diagonal (dilated mask)",
        |b| {
            b.iter(|| {
                black_box(mask.blocked_length(black_box((10.0, 10.0)), black_box((9990.0, 9990.0))))
            })
        },
    );
    g.sample_size(10);
    g.bench_function("classify 1000x1000 chart (k-means, 12 clusters)", |b| {
        b.iter(|| black_box(classify(&chart, &ClassifyConfig::default(), None).unwrap()))
    });
    // A fresh map each time: the transform is computed once per map and shared by its clones.
    let (nx, ny, cell, values) = (m.nx(), m.ny(), m.cell_m(), m.values().to_vec());
    g.bench_function(
        "coast distance transform and 20 m mask, 1000x1000 chart",
        |b| {
            b.iter_batched(
                || TerrainMap::from_values(nx, ny, cell, values.clone()).unwrap(),
                |fresh| black_box(fresh.coast_mask(20.0)),
                criterion::BatchSize::LargeInput,
            )
        },
    );
    g.bench_function("decode 1000x1000 chart PNG", |b| {
        b.iter(|| black_box(builtin::chart("hook-passage-10km").unwrap()))
    });
    g.finish();
}

/// The ocean-model source: the Hook Passage forecast (CMEMS layout, 13 × 12 nodes, 23 depth
/// levels, 9 hours) as the planner queries it, beside the vortex grid above.
fn netcdf(c: &mut Criterion) {
    use armsp_environment::current::netcdf::{NetcdfRequest, load};
    use armsp_environment::current::{CurrentSource, NetcdfConfig};
    let chart = builtin::chart("hook-passage-10km").unwrap();
    let map = classify(&chart, &ClassifyConfig::default(), None)
        .unwrap()
        .map;
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/netcdf/hook-passage-forecast.nc");
    let config = CurrentConfig {
        source: CurrentSource::Netcdf,
        vortices: 20,
        netcdf: NetcdfConfig {
            file: file.display().to_string(),
            start_time: "2026-03-01T00:00:00Z".to_string(),
            ..NetcdfConfig::default()
        },
        ..CurrentConfig::default()
    };
    let model = CurrentModel::build(&config, &map, 1, None).unwrap();
    let region = [0.0, 0.0, 10_000.0, 10_000.0];
    let sensed = CurrentGrid::lazy(Arc::new(model.snapshot(1800.0)), region, 20.0);
    let truth = CurrentGrid::lazy(Arc::new(model.truth(1800.0)), region, 20.0);
    let pts = points(4096);
    let mut g = c.benchmark_group("current (netcdf)");
    g.bench_function(
        "forecast sample, random points (bilinear, depth, time)",
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 4095;
                black_box(sensed.velocity(black_box(&pts[i])))
            })
        },
    );
    g.bench_function(
        "truth sample, random points (forecast + 20-vortex grid)",
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 4095;
                black_box(truth.velocity(black_box(&pts[i])))
            })
        },
    );
    g.sample_size(10);
    let req = NetcdfRequest::new("2026-03-01T00:00:00Z", 100.0);
    g.bench_function("read the 220 kB NetCDF-4 forecast over the chart", |b| {
        b.iter(|| black_box(load(&file, &map, &req).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, current, drift, map, netcdf);
criterion_main!(benches);
