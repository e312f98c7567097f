use std::sync::Arc;

use proptest::prelude::*;

use super::*;

fn model(seed: u64) -> CurrentModel {
    CurrentModel::new(&CurrentConfig::default(), 10_000.0, 10_000.0, seed).unwrap()
}

#[test]
fn lamb_vortex_formula_and_centre_limit() {
    let v = Vortex {
        x: 100.0,
        y: 200.0,
        radius_m: 300.0,
        strength: 1500.0,
    };
    let (u, w) = v.velocity(100.0, 200.0);
    assert_eq!((u, w), (0.0, 0.0), "exact zero at the centre");
    let (u, w) = v.velocity(100.0 + 1e-7, 200.0);
    assert!(u.is_finite() && w.is_finite() && w.abs() < 1e-6);
    // Direct evaluation of (4-5) at a generic point.
    let (x, y) = (350.0, -40.0);
    let r2: f64 = (x - 100.0f64).powi(2) + (y - 200.0f64).powi(2);
    let k = 1500.0 / (2.0 * std::f64::consts::PI * r2) * (1.0 - (-r2 / 90_000.0).exp());
    let (u, w) = v.velocity(x, y);
    assert!((u - (-(y - 200.0) * k)).abs() < 1e-12);
    assert!((w - ((x - 100.0) * k)).abs() < 1e-12);
    let full = v.velocity3(x, y, 0.01);
    assert!((full[0] - u).abs() < 1e-12 && (full[1] - w).abs() < 1e-12);
    assert!((full[2] - v.vertical(x, y, 0.01)).abs() < 1e-15);
}

#[test]
fn single_vortex_peak_is_where_the_spec_says() {
    let v = Vortex {
        x: 0.0,
        y: 0.0,
        radius_m: 200.0,
        strength: 2.0 * std::f64::consts::PI * 200.0,
    };
    let (best_r, best) = (1..4000)
        .map(|i| {
            let r = i as f64 * 0.1;
            let (u, w) = v.velocity(r, 0.0);
            (r, (u * u + w * w).sqrt())
        })
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert!((best_r / 200.0 - 1.12).abs() < 0.01, "{best_r}");
    assert!((best - 0.638).abs() < 0.001, "{best}");
}

#[test]
fn strengths_scale_to_the_configured_peak() {
    let m = model(11);
    let s = m.snapshot(0.0);
    let mut max = 0.0f64;
    for k in 0..s.layers.len() {
        for iy in 0..=400 {
            for ix in 0..=400 {
                let (u, v) = s.layer_velocity(k, ix as f64 * 25.0, iy as f64 * 25.0);
                max = max.max((u * u + v * v).sqrt());
            }
        }
    }
    assert!(max <= 1.0 + 1e-6, "{max}");
    assert!(max >= 0.97, "{max}");
}

#[test]
fn snapshots_are_a_pure_function_of_seed_and_time() {
    let a = model(5);
    let b = model(5);
    assert_eq!(a.snapshot(3600.0), b.snapshot(3600.0));
    assert_eq!(a.snapshot(59.0), a.snapshot(0.0));
    assert_ne!(a.snapshot(60.0), a.snapshot(0.0));
    assert_eq!(a.snapshot(125.0).step, 2);
    assert_ne!(model(6).snapshot(0.0), a.snapshot(0.0));
    let frozen = CurrentModel::new(
        &CurrentConfig {
            update_rate: 0.0,
            ..Default::default()
        },
        5000.0,
        5000.0,
        1,
    )
    .unwrap();
    assert_eq!(frozen.snapshot(10_000.0), frozen.snapshot(0.0));
}

#[test]
fn snapshots_do_not_depend_on_what_was_asked_before() {
    // The kept walk states are filled in whatever order the steps are asked for, by clones
    // sharing them too; beyond the kept steps the walk goes on from the last kept one.
    let a = model(8);
    let b = model(8);
    let late = 4100 * 60;
    let (a_late, a_early) = (a.snapshot(f64::from(late)), a.snapshot(3000.0));
    let c = b.clone();
    let (c_early, b_late) = (c.snapshot(3000.0), b.snapshot(f64::from(late)));
    assert_eq!(a_early, c_early);
    assert_eq!(a_late, b_late);
    assert_eq!(a_late.step, 4100);
    assert_eq!(
        model(8).snapshot(f64::from(late)),
        a_late,
        "a fresh model walks the same"
    );
    assert_ne!(a.snapshot(3060.0), a_early);
}

#[test]
fn the_row_sums_match_the_point_sums() {
    let m = model(11);
    let snap = m.snapshot(1800.0);
    for k in 0..snap.layers.len() {
        for y in [0.0, 1234.5, 5000.0, 9999.0] {
            let mut row = vec![[0.0; 3]; 57];
            snap.layer_row3(k, -30.0, 3, 17.5, y, &mut row);
            for (i, r) in row.iter().enumerate() {
                let x = -30.0 + (3 + i) as f64 * 17.5;
                let p = snap.layer_velocity3(k, x, y);
                for c in 0..3 {
                    let scale = p[0].abs() + p[1].abs() + 1e-6;
                    assert!(
                        (r[c] - p[c]).abs() <= 1e-12 * scale,
                        "layer {k} ({x}, {y}) component {c}: {} against {}",
                        r[c],
                        p[c]
                    );
                }
            }
        }
    }
    // At a vortex's centre too (the limit of the bracket).
    let v = &snap.layers[0][0];
    let mut row = vec![[0.0; 3]; 1];
    snap.layer_row3(0, v.x, 0, 1.0, v.y, &mut row);
    let p = snap.layer_velocity3(0, v.x, v.y);
    assert!((row[0][0] - p[0]).abs() < 1e-12 && (row[0][1] - p[1]).abs() < 1e-12);
}

#[test]
fn the_single_precision_rows_match_the_point_sums() {
    // The grid's tiles are filled in single precision: each component within 2e-6 m/s of the
    // double-precision sum in a field whose peak is 1 m/s (f32 keeps ~7 digits; 50 terms).
    let m = model(12);
    let snap = m.snapshot(600.0);
    let mut worst: f64 = 0.0;
    for k in 0..snap.layers.len() {
        for y in [0.0, 777.7, 5000.0, 9999.0] {
            let n = 61;
            let (mut u, mut v, mut w) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
            snap.layer_row3_f32(k, 5.0, 2, 163.0, y, &mut u, &mut v, &mut w);
            for i in 0..n {
                let x = 5.0 + (2 + i) as f64 * 163.0;
                let p = snap.layer_velocity3(k, x, y);
                for (a, b) in [(u[i], p[0]), (v[i], p[1]), (w[i], p[2])] {
                    worst = worst.max((f64::from(a) - b).abs());
                }
            }
        }
    }
    assert!(worst < 2e-6, "worst {worst:e} m/s");
    // Through a vortex's centre, where the bracket's series takes over.
    let vx = &snap.layers[0][3];
    let (mut u, mut v, mut w) = (vec![0.0f32; 5], vec![0.0f32; 5], vec![0.0f32; 5]);
    snap.layer_row3_f32(0, vx.x - 2.0, 0, 1.0, vx.y + 0.5, &mut u, &mut v, &mut w);
    for i in 0..5 {
        let p = snap.layer_velocity3(0, vx.x - 2.0 + i as f64, vx.y + 0.5);
        assert!((f64::from(u[i]) - p[0]).abs() < 2e-6 && (f64::from(v[i]) - p[1]).abs() < 2e-6);
        assert!(u[i].is_finite() && w[i].is_finite());
    }
}

#[test]
fn tiles_with_a_local_expansion_match_the_point_sums() {
    // The grid's tiles: near vortices summed point by point, far ones by a local expansion
    // about the tile's centre. Each component within 2e-6 m/s of the double-precision sum
    // (peak 1 m/s), on tiles over the whole chart, including those a vortex sits in, and the
    // expansion in use on most of them.
    let m = model(12);
    let snap = m.snapshot(600.0);
    let (cols, rows, dx) = (33, 33, 20.0);
    let mut worst: f64 = 0.0;
    let (mut expanded, mut tiles) = (0, 0);
    for k in 0..snap.layers.len() {
        for (x0, y0) in [
            (0.0, 0.0),
            (4321.0, 1234.5),
            (9300.0, 9300.0),
            (snap.layers[k][0].x - 300.0, snap.layers[k][0].y - 300.0),
            (snap.layers[k][7].x - 10.0, snap.layers[k][7].y - 630.0),
        ] {
            let n = cols * rows;
            let (mut u, mut v, mut w) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
            let tile = Tile {
                x0,
                y0,
                dx,
                cols,
                rows,
            };
            snap.layer_tile_f32(k, &tile, &mut u, &mut v, &mut w);
            for j in 0..rows {
                for i in 0..cols {
                    let p = snap.layer_velocity3(k, x0 + i as f64 * dx, y0 + j as f64 * dx);
                    let q = j * cols + i;
                    for (a, b) in [(u[q], p[0]), (v[q], p[1]), (w[q], p[2])] {
                        worst = worst.max((f64::from(a) - b).abs());
                    }
                }
            }
            tiles += 1;
            expanded += usize::from(snap.tile_expansion_terms(k, &tile) > 0);
        }
    }
    assert!(worst < 2e-6, "worst {worst:e} m/s");
    assert!(expanded * 2 > tiles, "{expanded} of {tiles} tiles expanded");
}

#[test]
fn exp_neg_matches_exp() {
    let mut x: f32 = 0.0;
    while x > -87.0 {
        let (a, b) = (exp_neg_f32(x), x.exp());
        assert!((a - b).abs() <= 3e-7 * b, "{x}: {a} against {b}");
        x -= 0.0173;
    }
    let mut x: f64 = 0.0;
    while x > -700.0 {
        let (a, b) = (exp_neg(x), x.exp());
        assert!((a - b).abs() <= 4e-15 * b, "{x}: {a} against {b}");
        x -= 0.0137;
    }
    assert_eq!(exp_neg(0.0), 1.0);
}

#[test]
fn field_evolves_gradually() {
    let m = model(2);
    let c = m.config().clone();
    // The centres' steps (4-8): Δx = U_R · drift_centre_frac · l · N(0, 1). Standardised by
    // that scale, 20 steps of 50 vortices (2000 draws) must look standard normal: mean within
    // ±0.07 and standard deviation within ±7 % of 1 (over 3 standard errors, √(1/2000) = 0.022
    // and √(1/4000) = 0.016). A wrong scale by a factor 1.1 or a drift fails.
    let mut z = Vec::new();
    for step in 0..20u64 {
        let (a, b) = (m.snapshot_at_step(step), m.snapshot_at_step(step + 1));
        for (va, vb) in a.layers[0].iter().zip(&b.layers[0]) {
            let sigma = c.update_rate * c.drift_centre_frac * va.radius_m;
            z.push((vb.x - va.x) / sigma);
            z.push((vb.y - va.y) / sigma);
            assert!(vb.radius_m >= c.radius_min_m && vb.radius_m <= c.radius_max_m);
        }
    }
    let n = z.len() as f64;
    let mean = z.iter().sum::<f64>() / n;
    let sd = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        mean.abs() < 0.07 && (sd - 1.0).abs() < 0.07,
        "mean {mean}, sd {sd}"
    );
    // One update moves the field by a few per cent: strengths and radii step by
    // U_R · 0.05 = 1.5 % and centres by U_R · 0.1 = 3 % of a radius, so the RMS change over
    // the map is ≈ √(1.5² + 1.5² + 3²) ≈ 3.7 % of the RMS speed. Between a third and twice
    // that: the field changes, and gradually.
    let (s0, s1) = (m.snapshot(0.0), m.snapshot(60.0));
    let (mut d2, mut v2) = (0.0, 0.0);
    for i in 0..400 {
        let p = Vec3::new(
            125.0 + (i % 20) as f64 * 500.0,
            125.0 + (i / 20) as f64 * 500.0,
            0.0,
        );
        let (v0, v1) = (s0.velocity(&p), s1.velocity(&p));
        d2 += (v1 - v0).norm_squared();
        v2 += v0.norm_squared();
    }
    let rel = (d2 / v2).sqrt();
    assert!((0.012..0.075).contains(&rel), "RMS change {rel}");
}

#[test]
fn deeper_layers_are_weaker_and_interpolated_linearly() {
    let m = model(3);
    let s = m.snapshot(0.0);
    let mean_speed = |k: usize| {
        let mut acc = 0.0;
        for i in 0..400 {
            let (u, v) = s.layer_velocity(
                k,
                (i % 20) as f64 * 500.0 + 3.0,
                (i / 20) as f64 * 500.0 + 7.0,
            );
            acc += (u * u + v * v).sqrt();
        }
        acc / 400.0
    };
    assert!(mean_speed(4) < mean_speed(0));
    let p = Vec3::new(4321.0, 1234.0, 37.5); // between layers 1 (25 m) and 2 (50 m)
    let a = s.velocity(&Vec3::new(p.x, p.y, 25.0));
    let b = s.velocity(&Vec3::new(p.x, p.y, 50.0));
    let mid = s.velocity(&p);
    assert!((mid - (a + b) * 0.5).norm() < 1e-12);
    let below = s.velocity(&Vec3::new(p.x, p.y, 150.0));
    assert_eq!(
        below,
        s.velocity(&Vec3::new(p.x, p.y, 100.0)),
        "clamped below the last layer"
    );
}

#[test]
fn grid_matches_analytic_within_one_percent_everywhere() {
    let m = model(21);
    let snap = Arc::new(m.snapshot(0.0));
    let grid = CurrentGrid::build(snap.clone(), [0.0, 0.0, 10_000.0, 10_000.0], 20.0);
    let mut worst = 0.0f64;
    // A dense lattice offset from the grid nodes (worst case for bilinear interpolation).
    for iy in 0..300 {
        for ix in 0..300 {
            let p = Vec3::new(
                ix as f64 * 33.3 + 7.1,
                iy as f64 * 33.3 + 3.7,
                (ix % 11) as f64 * 10.0,
            );
            let d = (grid.velocity(&p) - snap.velocity(&p)).norm();
            worst = worst.max(d);
        }
    }
    assert!(worst < 0.01 * m.config().max_speed_mps, "{worst}");
    // Outside the region the analytic sum answers.
    let outside = Vec3::new(-50.0, 20.0, 0.0);
    assert_eq!(grid.velocity(&outside), snap.velocity(&outside));
}

#[test]
fn grid_for_a_depth_range_builds_fewer_layers() {
    let m = model(4);
    let snap = Arc::new(m.snapshot(0.0));
    let full = CurrentGrid::build(snap.clone(), [0.0, 0.0, 2000.0, 2000.0], 20.0);
    let part =
        CurrentGrid::build_for_depths(snap.clone(), [0.0, 0.0, 2000.0, 2000.0], 20.0, 30.0, 45.0);
    assert!(part.bytes() * 2 < full.bytes());
    let p = Vec3::new(1000.0, 1000.0, 37.0);
    assert!((part.velocity(&p) - full.velocity(&p)).norm() < 1e-6);
    let deep = Vec3::new(1000.0, 1000.0, 90.0);
    assert_eq!(part.velocity(&deep), snap.velocity(&deep));
}

#[test]
fn bad_config_names_the_key() {
    let e = CurrentModel::new(
        &CurrentConfig {
            max_speed_mps: -1.0,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("current.max_speed_mps"), "{e}");
    let e = CurrentModel::new(
        &CurrentConfig {
            radius_max_m: 100.0,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("current.radius_max_m"), "{e}");
    let e = CurrentModel::new(
        &CurrentConfig {
            grid_spacing_m: 100.0,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("current.grid_spacing_m"), "{e}");
    let e = CurrentModel::new(
        &CurrentConfig {
            depth_decay: f64::NAN,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
}

#[test]
fn still_water() {
    let m = CurrentModel::new(
        &CurrentConfig {
            vortices: 0,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap();
    assert_eq!(
        m.snapshot(100.0).velocity(&Vec3::new(1.0, 2.0, 3.0)),
        Vec3::zeros()
    );
    let m = CurrentModel::new(
        &CurrentConfig {
            max_speed_mps: 0.0,
            ..Default::default()
        },
        1e4,
        1e4,
        0,
    )
    .unwrap();
    assert_eq!(
        m.snapshot(100.0).velocity(&Vec3::new(1.0, 2.0, 3.0)),
        Vec3::zeros()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn field_is_finite_everywhere_including_vortex_centres(seed in 0u64..1000, pick in 0usize..50, t in 0.0f64..7200.0, z in -10.0f64..120.0) {
        let m = CurrentModel::new(&CurrentConfig::default(), 10_000.0, 10_000.0, seed).unwrap();
        let s = m.snapshot(t);
        let c = s.layers[0][pick];
        for p in [Vec3::new(c.x, c.y, z), Vec3::new(c.x + 1e-9, c.y, z), Vec3::new(c.x, c.y, 0.0)] {
            let v = s.velocity(&p);
            prop_assert!(v.iter().all(|x| x.is_finite()));
            // Bounded by the vortices' own peaks (triangle inequality): horizontally each
            // Lamb vortex is at most 0.6382 |Γ|/(2π l) (SPEC §2.2), vertically γ |Γ|/(2π l²);
            // between layers the field is a convex combination of two layers' values.
            let bound = s
                .layers
                .iter()
                .map(|layer| {
                    layer
                        .iter()
                        .map(|v| {
                            let g = v.strength.abs() / (2.0 * std::f64::consts::PI * v.radius_m);
                            0.6382 * g + s.gamma * g / v.radius_m
                        })
                        .sum::<f64>()
                })
                .fold(0.0, f64::max);
            prop_assert!(v.norm() <= bound * (1.0 + 1e-9), "{} above {bound}", v.norm());
        }
    }

    #[test]
    fn grid_and_analytic_agree_at_random_points(seed in 0u64..200, x in 0.0f64..3000.0, y in 0.0f64..3000.0, z in 0.0f64..100.0) {
        let m = CurrentModel::new(&CurrentConfig::default(), 3000.0, 3000.0, seed).unwrap();
        let snap = Arc::new(m.snapshot(0.0));
        let g = CurrentGrid::build(snap.clone(), [x - 200.0, y - 200.0, x + 200.0, y + 200.0], 20.0);
        let p = Vec3::new(x, y, z);
        prop_assert!((g.velocity(&p) - snap.velocity(&p)).norm() < 0.01 * m.config().max_speed_mps);
    }
}

#[test]
fn grid_handles_unevenly_spaced_layers() {
    let v = Vortex {
        x: 500.0,
        y: 500.0,
        radius_m: 200.0,
        strength: 2000.0,
    };
    let snap = Arc::new(CurrentSnapshot {
        step: 0,
        valid_from_s: 0.0,
        depths: vec![0.0, 10.0, 100.0],
        layers: vec![
            vec![v],
            vec![Vortex {
                strength: 1000.0,
                ..v
            }],
            vec![Vortex {
                strength: 100.0,
                ..v
            }],
        ],
        gamma: 0.01,
        gridded: None,
    });
    let g = CurrentGrid::build(snap.clone(), [0.0, 0.0, 1000.0, 1000.0], 10.0);
    for z in [0.0, 5.0, 10.0, 40.0, 99.0] {
        let p = Vec3::new(640.0, 455.0, z);
        assert!(
            (g.velocity(&p) - snap.velocity(&p)).norm() < 1e-3,
            "z = {z}"
        );
    }
}

#[test]
fn lazy_grid_equals_the_built_one_and_computes_only_what_is_queried() {
    let m = model(8);
    let snap = Arc::new(m.snapshot(0.0));
    let built = CurrentGrid::build(snap.clone(), [0.0, 0.0, 5000.0, 5000.0], 20.0);
    let lazy = CurrentGrid::lazy(snap.clone(), [0.0, 0.0, 5000.0, 5000.0], 20.0);
    for i in 0..200 {
        let p = Vec3::new(
            1000.0 + i as f64 * 7.3,
            2000.0 + i as f64 * 3.1,
            (i % 100) as f64,
        );
        assert_eq!(lazy.velocity(&p), built.velocity(&p));
    }
    let (done, all) = lazy.tiles_computed();
    assert!(done < all / 10, "{done} of {all} tiles");
    assert_eq!(built.tiles_computed().0, built.tiles_computed().1);
}
