//! Analytic cases, invariants of feasible paths, and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_environment::Vec3;
use armsp_environment::current::{CurrentSampler, UniformCurrent};
use armsp_environment::map::synthetic::{self, SyntheticConfig};
use armsp_environment::map::{CellMask, TerrainMap};
use armsp_environment::obstacles::{ObstacleEstimate, ObstacleKind};
use armsp_metaheur::{De, DeConfig, Problem};
use armsp_orpp::{LegProblem, LegView, OrppConfig, SearchBudget, Violations, plan_leg};
use proptest::prelude::*;

/// The view of a leg planned from a waypoint at mission time 0.
fn view_at_start<'a, C: CurrentSampler>(
    map: &'a TerrainMap,
    mask: &'a CellMask,
    current: &'a C,
    obstacles: &'a [ObstacleEstimate],
) -> LegView<'a, C> {
    LegView {
        map,
        mask,
        current,
        obstacles,
        t0: 0.0,
        incoming: None,
    }
}

fn water(n: usize) -> TerrainMap {
    TerrainMap::from_values(n, n, 10.0, vec![1.0; n * n]).unwrap()
}

#[test]
fn straight_leg_in_uniform_current_has_the_closed_form_time() {
    let map = water(300);
    let mask = map.coast_mask(20.0);
    let cfg = OrppConfig {
        limit_margin: 0.0,
        throttle_surge_margin: 0.0,
        ..Default::default()
    };
    let (a, b) = (
        Vec3::new(200.0, 1500.0, 30.0),
        Vec3::new(2800.0, 1500.0, 30.0),
    );
    for (c, speed) in [
        (Vec3::new(0.15, 0.0, 0.0), 2.65), // following
        (Vec3::new(-0.8, 0.0, 0.0), 1.7),  // head-on
        (Vec3::new(0.0, 0.4, 0.0), (2.5f64 * 2.5 - 0.16).sqrt()), // crossing
    ] {
        let cur = UniformCurrent(c);
        let leg = LegProblem::new(view_at_start(&map, &mask, &cur, &[]), &cfg, a, b).unwrap();
        let x = leg.straight_line();
        let mut samples = Vec::new();
        let e = leg.evaluate_with(&x, Some(&mut samples));
        assert!((e.length_m - 2600.0).abs() < 1e-6, "{}", e.length_m);
        assert!(
            (e.time_s - 2600.0 / speed).abs() < 1e-6 * e.time_s,
            "{c:?}: {} vs {}",
            e.time_s,
            2600.0 / speed
        );
        // Body frame: the vehicle heads so that its water velocity plus c is along +x.
        let sin_crab = c.y / 2.5;
        let s0 = samples[1];
        assert!(
            (s0.v.abs() - speed * sin_crab.abs()).abs() < 1e-9,
            "sway {}",
            s0.v
        );
        assert!(
            (s0.u - speed * (1.0 - sin_crab * sin_crab).sqrt()).abs() < 1e-9,
            "surge {}",
            s0.u
        );
        assert!(s0.psi.abs() < 1e-12 && s0.theta.abs() < 1e-12);
        assert_eq!(e.feasible, speed <= 2.7 * 0.999_999 && (s0.v.abs() <= 0.5));
        assert!(samples.last().unwrap().t > 0.0);
        assert!(
            (samples[0].x - a.x).abs() < 1e-9 && (samples.last().unwrap().x - b.x).abs() < 1e-9
        );
    }
}

/// A following current stronger than `surge_max − speed`: with `throttle` the vehicle slows
/// through the water to fly at exactly the surge limit (ground speed 2.7 m/s along a pure
/// following current, a closed form); without it, it holds 2.5 m/s and violates the limit.
#[test]
fn a_strong_following_current_is_throttled_to_the_surge_limit() {
    let map = water(300);
    let mask = map.coast_mask(20.0);
    let (a, b) = (
        Vec3::new(200.0, 1500.0, 30.0),
        Vec3::new(2800.0, 1500.0, 30.0),
    );
    let cur = UniformCurrent(Vec3::new(0.6, 0.0, 0.0));
    for throttle in [true, false] {
        let mut cfg = OrppConfig {
            limit_margin: 0.0,
            throttle_surge_margin: 0.0,
            ..Default::default()
        };
        cfg.vehicle.throttle = throttle;
        let leg = LegProblem::new(view_at_start(&map, &mask, &cur, &[]), &cfg, a, b).unwrap();
        let mut samples = Vec::new();
        let e = leg.evaluate_with(&leg.straight_line(), Some(&mut samples));
        if throttle {
            assert!(e.feasible, "{:?}", e.violations);
            assert!((e.time_s - 2600.0 / 2.7).abs() < 1e-4, "{}", e.time_s);
            assert!(samples.iter().all(|s| s.u <= 2.7 && s.u > 2.7 - 1e-6));
        } else {
            assert!(!e.feasible && e.violations.surge > 0.0);
            assert!((e.time_s - 2600.0 / 3.1).abs() < 1e-4, "{}", e.time_s);
        }
    }
}

proptest! {
    /// Slowing down for the surge limit keeps the track, never speeds the vehicle up, leaves
    /// surge within the limit, and keeps the water speed within the vehicle's.
    #[test]
    fn throttled_speed_respects_the_surge_limit(
        cx in -1.5f64..1.5, cy in -1.5f64..1.5, cz in -0.1f64..0.1,
        ang in -3.2f64..3.2, pitch in -0.3f64..0.3, umax in 1.0f64..3.0,
    ) {
        let speed = 2.5;
        let e = Vec3::new(ang.cos() * pitch.cos(), ang.sin() * pitch.cos(), pitch.sin());
        let c = Vec3::new(cx, cy, cz);
        let ce = c.dot(&e);
        let disc = speed * speed - (c.norm_squared() - ce * ce);
        prop_assume!(disc >= 0.0 && ce + disc.sqrt() > 0.0);
        let s_full = ce + disc.sqrt();
        let s = armsp_orpp::kinematics::throttled_speed(&e, &c, s_full, umax);
        prop_assert!(s > 0.0 && s <= s_full);
        let g = e * s;
        let vr = g - c;
        let n = (vr.x * vr.x + vr.y * vr.y).sqrt();
        prop_assume!(n > 1e-9);
        let surge = (g.x * vr.x + g.y * vr.y) / n;
        let surge_full = {
            let g = e * s_full;
            let vr = g - c;
            (g.x * vr.x + g.y * vr.y) / (vr.x * vr.x + vr.y * vr.y).sqrt()
        };
        if surge_full <= umax {
            prop_assert_eq!(s, s_full);
        } else {
            prop_assert!(surge <= umax * (1.0 + 1e-12), "surge {} > {}", surge, umax);
            // The fastest speed within the limit: surge at the limit, not below it.
            prop_assert!(surge >= umax * (1.0 - 1e-6), "surge {} well below {}", surge, umax);
            prop_assert!(vr.norm() <= speed * (1.0 + 1e-9), "water speed {}", vr.norm());
        }
    }
}

#[test]
fn yaw_and_pitch_of_known_lines() {
    let map = water(300);
    let mask = map.coast_mask(0.0);
    let cfg = OrppConfig::default();
    let still = UniformCurrent(Vec3::zeros());
    // North-east and descending 1 m per 10 m of horizontal run.
    let (a, b) = (
        Vec3::new(500.0, 500.0, 10.0),
        Vec3::new(1500.0, 1500.0, 10.0 + 100.0 * std::f64::consts::SQRT_2),
    );
    let cfg_deep = OrppConfig {
        vehicle: armsp_orpp::VehicleConfig {
            depth_max_m: 200.0,
            ..Default::default()
        },
        ..cfg
    };
    let leg = LegProblem::new(view_at_start(&map, &mask, &still, &[]), &cfg_deep, a, b).unwrap();
    let mut samples = Vec::new();
    let e = leg.evaluate_with(&leg.straight_line(), Some(&mut samples));
    for s in &samples[1..] {
        assert!((s.psi - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        assert!(
            (s.theta - (-0.1f64).atan()).abs() < 1e-9,
            "{}",
            s.theta.to_degrees()
        );
    }
    assert!(e.feasible);
}

#[test]
fn bad_legs_are_errors_or_explained_infeasibility() {
    let mut v = vec![1.0f32; 200 * 200];
    // A coast ring enclosing the target at (1500, 1500).
    for iy in 0..200 {
        for ix in 0..200 {
            let (x, y) = (ix as f64 * 10.0 + 5.0, iy as f64 * 10.0 + 5.0);
            let r = ((x - 1500.0).powi(2) + (y - 1500.0).powi(2)).sqrt();
            if (200.0..260.0).contains(&r) {
                v[iy * 200 + ix] = 0.0;
            }
        }
    }
    let map = TerrainMap::from_values(200, 200, 10.0, v).unwrap();
    let mask = map.coast_mask(20.0);
    let cfg = OrppConfig::default();
    let still = UniformCurrent(Vec3::zeros());
    let view = || view_at_start(&map, &mask, &still, &[]);
    let e = LegProblem::new(
        view(),
        &cfg,
        Vec3::new(1500.0, 1730.0, 10.0),
        Vec3::new(100.0, 100.0, 10.0),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("on land"), "{e}");
    let e = LegProblem::new(
        view(),
        &cfg,
        Vec3::new(-5.0, 100.0, 10.0),
        Vec3::new(100.0, 100.0, 10.0),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("outside the map"), "{e}");
    let e = LegProblem::new(
        view(),
        &cfg,
        Vec3::new(100.0, 100.0, 150.0),
        Vec3::new(300.0, 100.0, 10.0),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("depth"), "{e}");
    // Enclosed target: no path is feasible and the planner says why; the reference finds none.
    let leg = LegProblem::new(
        view(),
        &cfg,
        Vec3::new(300.0, 300.0, 10.0),
        Vec3::new(1500.0, 1500.0, 10.0),
    )
    .unwrap();
    assert!(armsp_orpp::reference::plan(&leg).is_none());
    let plan = plan_leg(
        &leg,
        De::new(DeConfig {
            population: 30,
            ..Default::default()
        }),
        &SearchBudget::fixed(20),
        1,
        vec![],
    )
    .unwrap();
    assert!(!plan.eval.feasible);
    assert!(
        plan.eval.violations.reason().contains("coast"),
        "{}",
        plan.eval.violations.reason()
    );
    // A current stronger than the vehicle everywhere against the leg.
    let strong = UniformCurrent(Vec3::new(-3.0, 0.0, 0.0));
    let leg = LegProblem::new(
        view_at_start(&map, &mask, &strong, &[]),
        &cfg,
        Vec3::new(100.0, 100.0, 10.0),
        Vec3::new(900.0, 100.0, 10.0),
    )
    .unwrap();
    let plan = plan_leg(
        &leg,
        De::new(DeConfig {
            population: 30,
            ..Default::default()
        }),
        &SearchBudget::fixed(20),
        1,
        vec![],
    )
    .unwrap();
    assert!(!plan.eval.feasible);
    assert!(
        plan.eval
            .violations
            .reason()
            .contains("current stronger than the vehicle"),
        "{}",
        plan.eval.violations.reason()
    );
}

/// Two of `free`'s cell centres picked by `pick` (a leg's start and target) and their
/// distance.
fn pick_ends(free: &[(f64, f64)], pick: usize) -> ((f64, f64), (f64, f64), f64) {
    let a = free[(pick * 7919) % free.len()];
    let b = free[(pick * 104_729 + 13) % free.len()];
    (a, b, ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
}

/// Centres of the unblocked cells of a mask over the 150 × 150-cell island maps.
fn free_cell_centres(mask: &armsp_environment::map::CellMask) -> Vec<(f64, f64)> {
    (0..150 * 150)
        .filter(|i| !mask.is_blocked_cell(i % 150, i / 150))
        .map(|i| ((i % 150) as f64 * 10.0 + 5.0, (i / 150) as f64 * 10.0 + 5.0))
        .collect()
}

fn islands(seed: u64) -> TerrainMap {
    synthetic::generate(
        &SyntheticConfig {
            width_cells: 150,
            height_cells: 150,
            land_fraction: 0.2,
            feature_m: 500.0,
            ..Default::default()
        },
        seed,
    )
    .unwrap()
}

/// Random legs between free cells of random island maps, with a moving obstacle near the leg
/// and a current: every plan reported feasible keeps clear of the dilated coast (checked
/// densely between samples), of the obstacle's predicted boundary at the time it is passed and
/// of the depth band, and ends where the leg does; every plan reported infeasible is so under
/// an independent re-evaluation and costs more than any feasible path of the leg could. Both
/// branches are counted: most legs must get a feasible plan (the property is not vacuous).
#[test]
fn feasible_paths_keep_clear_of_coast_obstacles_and_depth_limits() {
    use proptest::test_runner::{Config, TestRunner};
    let (feasible, infeasible) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let strategy = (0u64..40, 0u64..1000, 0.3f64..0.7, 0.3f64..0.7);
    let mut runner = TestRunner::new(Config::with_cases(24));
    runner
        .run(&strategy, |(map_seed, seed, ox, oy)| {
            let map = islands(map_seed);
            let cfg = OrppConfig::default();
            let mask = map.coast_mask(cfg.clearance_m);
            let free = free_cell_centres(&mask);
            prop_assume!(free.len() > 100);
            let (a, b, dist) = pick_ends(&free, seed as usize);
            prop_assume!(dist > 200.0);
            let (a, b) = (Vec3::new(a.0, a.1, 10.0), Vec3::new(b.0, b.1, 30.0));
            let obstacle = ObstacleEstimate {
                id: 0,
                kind: ObstacleKind::Moving,
                centre: Vec3::new(ox * 1500.0, oy * 1500.0, 20.0),
                velocity: Vec3::new(0.3, -0.2, 0.0),
                radius_m: 40.0,
                sigma_m: 5.0,
                sigma_growth_mps: 0.01,
                sigma_diffusion: 0.5,
                sensed_at_s: 0.0,
                velocity_until_s: None,
                drift: None,
            };
            let obs = [obstacle];
            let cur = UniformCurrent(Vec3::new(0.2, -0.1, 0.0));
            let leg = LegProblem::new(view_at_start(&map, &mask, &cur, &obs), &cfg, a, b).unwrap();
            let plan = armsp_orpp::plan_builtin(
                &leg,
                armsp_orpp::OrppAlgorithm::De,
                &SearchBudget::fixed(30),
                seed,
                vec![],
            )
            .unwrap();
            if plan.eval.feasible {
                feasible.set(feasible.get() + 1);
                let s = &plan.samples;
                prop_assert!(
                    (s[0].x - a.x).abs() < 1e-6
                        && (s[0].y - a.y).abs() < 1e-6
                        && (s[0].z - a.z).abs() < 1e-6
                );
                let l = s.last().unwrap();
                prop_assert!(
                    (l.x - b.x).abs() < 1e-6
                        && (l.y - b.y).abs() < 1e-6
                        && (l.z - b.z).abs() < 1e-6
                );
                for w in s.windows(2) {
                    let (p, q) = (
                        Vec3::new(w[0].x, w[0].y, w[0].z),
                        Vec3::new(w[1].x, w[1].y, w[1].z),
                    );
                    prop_assert!((0.0..=100.0).contains(&q.z));
                    // Dense check between samples against the dilated coast.
                    for k in 0..=20 {
                        let r = p + (q - p) * (k as f64 / 20.0);
                        prop_assert!(
                            !mask.is_blocked(r.x, r.y),
                            "sample segment touches the coast at {r:?}"
                        );
                    }
                    // The obstacle's predicted boundary at the time the vehicle is there.
                    let (c, rad) = obs[0].predict(0.5 * (w[0].t + w[1].t));
                    prop_assert!(armsp_orpp::kinematics::seg_point_distance(p, q, c) >= rad - 1e-6);
                }
            } else {
                infeasible.set(infeasible.get() + 1);
                // Infeasible under a fresh evaluation too, with the same constraints named, and
                // dearer than the leg's infeasibility offset (twice the straight still-water
                // time), which every feasible path of the leg stays below.
                let again = leg.evaluate(&plan.x);
                prop_assert!(!again.feasible && !again.violations.violated().is_empty());
                prop_assert_eq!(again.violations.violated(), plan.eval.violations.violated());
                let offset = 2.0 * (b - a).norm() / cfg.vehicle.speed_mps;
                prop_assert!(plan.eval.cost > offset, "{} ≤ {offset}", plan.eval.cost);
            }
            prop_assert!(leg.cost(&plan.x).is_finite());
            Ok(())
        })
        .unwrap();
    let (f, i) = (feasible.get(), infeasible.get());
    assert!(
        f >= 16,
        "only {f} of {} random legs got a feasible plan",
        f + i
    );
    // The random legs above are almost always feasible (24 of 24 when this was written), so
    // the infeasible branch is exercised on legs that cannot be feasible: a quasi-static
    // obstacle sits on the target.
    let mut forced = 0;
    for map_seed in 0..4u64 {
        let map = islands(map_seed);
        let cfg = OrppConfig::default();
        let mask = map.coast_mask(cfg.clearance_m);
        let free = free_cell_centres(&mask);
        let (a, b, dist) = pick_ends(&free, map_seed as usize);
        if dist < 300.0 {
            continue;
        }
        let (a, b) = (Vec3::new(a.0, a.1, 10.0), Vec3::new(b.0, b.1, 30.0));
        let obs = [ObstacleEstimate {
            id: 0,
            kind: ObstacleKind::QuasiStatic,
            centre: b,
            velocity: Vec3::zeros(),
            radius_m: 80.0,
            sigma_m: 5.0,
            sigma_growth_mps: 0.0,
            sigma_diffusion: 0.0,
            sensed_at_s: 0.0,
            velocity_until_s: None,
            drift: None,
        }];
        let cur = UniformCurrent(Vec3::new(0.2, -0.1, 0.0));
        let leg = LegProblem::new(view_at_start(&map, &mask, &cur, &obs), &cfg, a, b).unwrap();
        let plan = armsp_orpp::plan_builtin(
            &leg,
            armsp_orpp::OrppAlgorithm::De,
            &SearchBudget::fixed(10),
            map_seed,
            vec![],
        )
        .unwrap();
        assert!(
            !plan.eval.feasible,
            "map {map_seed}: a path into an obstacle is feasible"
        );
        assert!(
            plan.eval.violations.violated().contains(&"obstacle"),
            "map {map_seed}: {:?}",
            plan.eval.violations.violated()
        );
        let again = leg.evaluate(&plan.x);
        assert!(!again.feasible);
        assert_eq!(again.violations.violated(), plan.eval.violations.violated());
        // (4-17) recomputed from the plan's own terms, with the offset that puts every
        // infeasible path behind every feasible one (twice the straight still-water time).
        let (e, q) = (&plan.eval, &cfg.penalty);
        let v = &e.violations;
        let offset = 2.0 * (b - a).norm() / cfg.vehicle.speed_mps;
        let expected = e.time_s
            + q.depth * v.depth
            + q.surge * v.surge
            + q.sway * v.sway
            + q.pitch * v.pitch
            + q.yaw_rate * v.yaw_rate
            + q.land * v.land
            + q.obstacle * v.obstacle
            + q.current * v.current
            + q.risk * e.risk_m
            + offset;
        assert!(
            (e.cost - expected).abs() <= 1e-9 * expected,
            "map {map_seed}: cost {} against (4-17) + offset {expected}",
            e.cost
        );
        forced += 1;
    }
    assert!(forced >= 3, "only {forced} forced-infeasible legs ran");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The bounded cost is the cost when it is within the bound, and above the bound otherwise
    /// (what DE and PSO rely on to stop an evaluation early).
    #[test]
    fn cost_below_is_the_cost_or_above_the_bound(map_seed in 0u64..10, pick in 0usize..10_000, frac in 0.5f64..1.5, coords in proptest::collection::vec(0.0f64..1.0, 15)) {
        let map = islands(map_seed);
        let cfg = OrppConfig::default();
        let mask = map.coast_mask(cfg.clearance_m);
        let free = free_cell_centres(&mask);
        prop_assume!(free.len() > 100);
        let (a, b, dist) = pick_ends(&free, pick);
        prop_assume!(dist > 200.0);
        let obstacle = ObstacleEstimate { id: 0, kind: ObstacleKind::Moving, centre: Vec3::new(750.0, 750.0, 20.0), velocity: Vec3::new(0.3, -0.2, 0.0), radius_m: 60.0, sigma_m: 5.0, sigma_growth_mps: 0.01, sigma_diffusion: 0.5, sensed_at_s: 0.0, velocity_until_s: None, drift: None };
        let obs = [obstacle];
        let cur = UniformCurrent(Vec3::new(0.5, -0.1, 0.0));
        let leg = LegProblem::new(view_at_start(&map, &mask, &cur, &obs), &cfg, Vec3::new(a.0, a.1, 10.0), Vec3::new(b.0, b.1, 30.0)).unwrap();
        let bnd = leg.bounds();
        let x: Vec<f64> = coords.iter().enumerate().map(|(i, f)| bnd.lower()[i] + f * bnd.range(i)).collect();
        let full = leg.evaluate(&x).cost;
        let bound = full * frac;
        let c = leg.cost_below(&x, bound);
        if full <= bound {
            prop_assert_eq!(c.to_bits(), full.to_bits());
        } else {
            prop_assert!(c > bound && c <= full, "{} vs bound {} (full {})", c, bound, full);
        }
    }
}

/// Without obstacles, the grid reference's path keeps every constraint the planner holds
/// except the yaw rate at its corners (the grid search has no turn limit; its path only seeds
/// the spline and gives the reference time): same coast clearance, same tightened and
/// throttled surge and sway limits, in a current strong enough for them to bind. The cases
/// where the reference finds a path are counted: most must.
#[test]
fn reference_paths_keep_the_planners_limits_but_the_turn_rate() {
    use proptest::test_runner::{Config, TestRunner};
    let (found, none) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let strategy = (0u64..20, 0usize..10_000, -0.7f64..0.7, -0.7f64..0.7);
    let mut runner = TestRunner::new(Config::with_cases(64));
    runner
        .run(&strategy, |(map_seed, pick, cx, cy)| {
            let map = islands(map_seed);
            let cfg = OrppConfig::default();
            let mask = map.coast_mask(cfg.clearance_m);
            let free = free_cell_centres(&mask);
            prop_assume!(free.len() > 100);
            let (a, b, dist) = pick_ends(&free, pick);
            prop_assume!(dist > 200.0);
            let cur = UniformCurrent(Vec3::new(cx, cy, 0.0));
            let leg = LegProblem::new(
                view_at_start(&map, &mask, &cur, &[]),
                &cfg,
                Vec3::new(a.0, a.1, 10.0),
                Vec3::new(b.0, b.1, 30.0),
            )
            .unwrap();
            match armsp_orpp::reference::plan(&leg) {
                Some(r) => {
                    found.set(found.get() + 1);
                    let v = Violations {
                        yaw_rate: 0.0,
                        ..r.eval.violations
                    };
                    prop_assert!(v.none(), "reference path breaks {}", v.reason());
                }
                None => none.set(none.get() + 1),
            }
            Ok(())
        })
        .unwrap();
    let (f, n) = (found.get(), none.get());
    assert!(
        f >= 40,
        "the reference found a path on only {f} of {} legs",
        f + n
    );
}
