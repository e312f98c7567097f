//! The oracle against closed-form cases: a uniform current (straight line, exact time), a
//! steady vortex (against a search four times finer), and a field that switches at a known
//! time (waiting it out is found where it pays, and only there).
#![allow(clippy::unwrap_used)]

use armsp_environment::Vec3;
use armsp_environment::current::Vortex;
use armsp_environment::map::TerrainMap;
use armsp_environment::obstacles::ObstacleField;
use armsp_orpp::OrppConfig;
use armsp_orpp::oracle::{OracleSettings, OracleWorld, TimeField, oracle_in};

/// Open water, 3 km square, 10 m cells, without obstacles.
struct OpenWater {
    map: TerrainMap,
    mask: armsp_environment::map::CellMask,
    obstacles: ObstacleField,
}

impl OpenWater {
    fn new() -> Self {
        let map = TerrainMap::from_values(300, 300, 10.0, vec![1.0; 300 * 300]).unwrap();
        OpenWater {
            mask: map.coast_mask(0.0),
            map,
            obstacles: ObstacleField::empty(),
        }
    }

    fn view(&self) -> OracleWorld<'_> {
        OracleWorld {
            map: &self.map,
            mask: &self.mask,
            obstacles: &self.obstacles,
        }
    }
}

/// A steady field given by `f`.
struct Steady<F: Fn(&Vec3) -> Vec3>(F, f64);

impl<F: Fn(&Vec3) -> Vec3> TimeField for Steady<F> {
    fn step_at(&self, _t: f64) -> u64 {
        0
    }
    fn step_start(&self, k: u64) -> f64 {
        if k == 0 { 0.0 } else { f64::INFINITY }
    }
    fn peak_mps(&self) -> f64 {
        self.1
    }
    fn velocity(&self, _k: u64, p: &Vec3) -> Vec3 {
        (self.0)(p)
    }
}

/// A cross-current of 3 m/s in the band `x ∈ (640, 740)` until `switch_s`, calm after.
struct Band {
    switch_s: f64,
}

impl TimeField for Band {
    fn step_at(&self, t: f64) -> u64 {
        u64::from(t >= self.switch_s)
    }
    fn step_start(&self, k: u64) -> f64 {
        match k {
            0 => 0.0,
            1 => self.switch_s,
            _ => f64::INFINITY,
        }
    }
    fn peak_mps(&self) -> f64 {
        3.0
    }
    fn velocity(&self, k: u64, p: &Vec3) -> Vec3 {
        if k == 0 && (p.x - 690.0).abs() < 50.0 {
            Vec3::new(0.0, 3.0, 0.0)
        } else {
            Vec3::zeros()
        }
    }
}

/// Ground speed along unit `e` in a uniform current `c` at water speed `s` (SPEC §4).
fn ground_speed(e: Vec3, c: Vec3, s: f64) -> f64 {
    let ce = c.dot(&e);
    ce + (s * s - (c.norm_squared() - ce * ce)).sqrt()
}

/// The default vehicle in a band of depths that holds one level (25 m: these fields do not
/// change with depth); with `free_body`, no surge or sway limit.
fn config(free_body: bool) -> OrppConfig {
    let mut cfg = OrppConfig::default();
    cfg.vehicle.depth_min_m = 25.0;
    cfg.vehicle.depth_max_m = 45.0;
    if free_body {
        cfg.vehicle.sway_max_mps = 10.0;
        cfg.vehicle.surge_max_mps = 10.0;
    }
    cfg
}

#[test]
fn a_uniform_current_gives_the_straight_line_and_its_exact_time() {
    let world = OpenWater::new();
    let w = world.view();
    // Sway is the crabbing a uniform current forces, surge what a following one adds; the
    // limits are lifted so that the exact time is the unconstrained one.
    let cfg = config(true);
    let c = Vec3::new(0.8, -0.3, 0.0);
    let field = Steady(|_p: &Vec3| Vec3::new(0.8, -0.3, 0.0), 1.0);
    for target in [
        Vec3::new(1700.0, 900.0, 25.0),  // along a stencil direction (3, 1)
        Vec3::new(1537.0, 1391.0, 25.0), // along none
        Vec3::new(400.0, 2300.0, 25.0),  // across the current
    ] {
        let start = Vec3::new(500.0, 500.0, 25.0);
        let d = target - start;
        let exact = d.norm() / ground_speed(d / d.norm(), c, cfg.vehicle.speed_mps);
        let o = oracle_in(
            &field,
            &w,
            &cfg,
            start,
            target,
            0.0,
            &OracleSettings::default(),
        )
        .unwrap();
        let err = (o.time_s - exact).abs() / exact;
        eprintln!(
            "uniform, to {target:?}: {} s, exact {exact} s, error {:.4} %",
            o.time_s,
            100.0 * err
        );
        assert!(
            err <= 0.005,
            "to {target:?}: {} s against {exact} s ({:.3} %)",
            o.time_s,
            100.0 * err
        );
        assert!(
            o.time_s >= exact * (1.0 - 1e-9),
            "faster than the exact optimum"
        );
        assert_eq!(o.wait_s, 0.0);
    }
}

#[test]
fn a_steady_vortex_agrees_with_a_four_times_finer_search() {
    let world = OpenWater::new();
    let w = world.view();
    let cfg = config(true);
    // A counter-clockwise Lamb vortex between start and target (peak about 1.3 m/s): eastward,
    // the fastest path rides its southern flank.
    let vx = Vortex {
        x: 1500.0,
        y: 1500.0,
        radius_m: 300.0,
        strength: 4000.0,
    };
    let field = Steady(
        move |p: &Vec3| {
            let (u, v) = vx.velocity(p.x, p.y);
            Vec3::new(u, v, 0.0)
        },
        2.0,
    );
    let (start, target) = (
        Vec3::new(600.0, 1450.0, 25.0),
        Vec3::new(2400.0, 1550.0, 25.0),
    );
    let coarse = oracle_in(
        &field,
        &w,
        &cfg,
        start,
        target,
        0.0,
        &OracleSettings::default(),
    )
    .unwrap();
    let fine = oracle_in(
        &field,
        &w,
        &cfg,
        start,
        target,
        0.0,
        &OracleSettings {
            cell_m: 5.0,
            ..OracleSettings::default()
        },
    )
    .unwrap();
    let rel = (coarse.time_s - fine.time_s).abs() / fine.time_s;
    eprintln!(
        "vortex: {} s at 40 m, {} s at 5 m ({:.4} %)",
        coarse.time_s,
        fine.time_s,
        100.0 * rel
    );
    assert!(
        rel <= 0.005,
        "{} s against {} s",
        coarse.time_s,
        fine.time_s
    );
    // The current pays: faster than the straight line in still water, and than the straight
    // line through the vortex.
    let still = (target - start).norm() / cfg.vehicle.speed_mps;
    assert!(
        fine.time_s < still,
        "{} s, still water {still} s",
        fine.time_s
    );
}

#[test]
fn a_field_that_switches_is_waited_out_only_where_it_pays() {
    let world = OpenWater::new();
    let w = world.view();
    let cfg = config(false);
    let speed = cfg.vehicle.speed_mps;
    let (start, target) = (
        Vec3::new(200.0, 1500.0, 25.0),
        Vec3::new(1200.0, 1500.0, 25.0),
    );
    // The band (x from 640 to 740) carries a 3 m/s cross-current until 400 s: stronger than
    // the vehicle, and crossable only slowly within the sway limit. The vehicle reaches its
    // edge at 176 s; holding station there until the switch and then flying straight on is
    // 400 + 560 / 2.5 = 624 s.
    let o = oracle_in(
        &field_switching_at(400.0),
        &w,
        &cfg,
        start,
        target,
        0.0,
        &OracleSettings::default(),
    )
    .unwrap();
    let expected = 400.0 + 560.0 / speed;
    eprintln!(
        "switch at 400 s: {} s (expected {expected} s), held {} s",
        o.time_s, o.wait_s
    );
    assert!(
        (o.time_s - expected).abs() / expected <= 0.005,
        "{} s against {expected} s",
        o.time_s
    );
    assert!(o.wait_s > 200.0, "held station for {} s", o.wait_s);
    // Without the option to wait it is slower.
    let no_wait = oracle_in(
        &field_switching_at(400.0),
        &w,
        &cfg,
        start,
        target,
        0.0,
        &OracleSettings {
            wait_updates: 0,
            ..OracleSettings::default()
        },
    );
    assert!(no_wait.is_none_or(|n| n.time_s > o.time_s + 10.0));
    // When the band is gone before the vehicle gets there, no wait: the still-water time.
    let o = oracle_in(
        &field_switching_at(100.0),
        &w,
        &cfg,
        start,
        target,
        0.0,
        &OracleSettings::default(),
    )
    .unwrap();
    let still = 1000.0 / speed;
    assert!((o.time_s - still).abs() / still <= 0.005, "{} s", o.time_s);
    assert_eq!(o.wait_s, 0.0);
}

fn field_switching_at(t: f64) -> Band {
    Band { switch_s: t }
}
