//! The ORPP scenarios of thesis §4.5 on a 3.5 km window of a shipped chart: (1) time-varying
//! current only, (2) plus static obstacles, (3) plus uncertain static and moving obstacles,
//! (4) plus the real coast. Each is a TOML file (`configs/orpp/scenario*.toml`).

use std::sync::Arc;

use armsp_environment::current::{CurrentConfig, CurrentGrid, CurrentModel, CurrentSampler};
use armsp_environment::map::chart::{ClassifyConfig, classify};
use armsp_environment::map::{CellMask, TerrainMap};
use armsp_environment::obstacles::{ObstacleConfig, ObstacleEstimate, ObstacleField, Placement};
use armsp_environment::seeding::derive_seed;
use armsp_environment::{Vec3, builtin};
use serde::{Deserialize, Serialize};

use crate::config::{OrppAlgorithm, OrppConfig};
use crate::error::OrppError;
use crate::execute::{ExecutedLeg, LegRequest, World, execute_leg};
use crate::leg::LegView;

/// The `[scenario]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Title.
    pub name: String,
    /// Built-in chart the window is cut from.
    pub chart: String,
    /// Window `[ix0, iy0, width, height]` in chart cells.
    pub window: [usize; 4],
    /// Whether the chart's coast counts (scenario 4); otherwise the window is open water.
    pub coast: bool,
    /// Leg start in the window's frame `[x, y, z]`, metres.
    pub start: [f64; 3],
    /// Leg target in the window's frame, metres.
    pub target: [f64; 3],
    /// Mission time at the start of the leg, seconds.
    pub t0_s: f64,
    /// The leg's expected time `T_ε` (thesis: 1800 s in scenario 4), seconds; reported beside
    /// the path time.
    pub expected_time_s: Option<f64>,
    /// Standard deviation of the obstacles' sideways offset from the leg, metres.
    pub obstacle_spread_m: f64,
}

impl Default for ScenarioSpec {
    fn default() -> Self {
        ScenarioSpec {
            name: "scenario".into(),
            chart: "hook-passage-10km".into(),
            window: [200, 480, 350, 350],
            coast: false,
            start: [300.0, 300.0, 20.0],
            target: [3200.0, 3200.0, 40.0],
            t0_s: 0.0,
            expected_time_s: None,
            obstacle_spread_m: 150.0,
        }
    }
}

impl ScenarioSpec {
    /// Checks the leg and times against a window of `width_m` × `height_m` metres: finite
    /// ends inside it, a finite start time at or after 0, a positive `T_ε` if given, a finite
    /// non-negative obstacle spread. Errors name the key.
    pub fn validate(&self, width_m: f64, height_m: f64) -> Result<(), OrppError> {
        let err = |m: String| Err(OrppError::Config(format!("scenario.{m}")));
        for (key, p) in [("start", self.start), ("target", self.target)] {
            if !p.iter().all(|c| c.is_finite()) {
                return err(format!("{key} = {p:?} (allowed: finite coordinates)"));
            }
            if !(0.0..=width_m).contains(&p[0]) || !(0.0..=height_m).contains(&p[1]) {
                return err(format!(
                    "{key} = {p:?} is outside the window (x in [0, {width_m}], y in [0, {height_m}] m)"
                ));
            }
        }
        if !(self.t0_s.is_finite() && self.t0_s >= 0.0) {
            return err(format!("t0_s = {} (allowed: finite, ≥ 0)", self.t0_s));
        }
        if let Some(t) = self.expected_time_s
            && !(t.is_finite() && t > 0.0)
        {
            return err(format!("expected_time_s = {t} (allowed: finite, > 0)"));
        }
        if !(self.obstacle_spread_m.is_finite() && self.obstacle_spread_m >= 0.0) {
            return err(format!(
                "obstacle_spread_m = {} (allowed: finite, ≥ 0)",
                self.obstacle_spread_m
            ));
        }
        Ok(())
    }
}

/// A scenario file: the scenario, the world's current and obstacles, the planner.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[scenario]`.
    pub scenario: ScenarioSpec,
    /// `[current]`.
    pub current: CurrentConfig,
    /// `[obstacles]`.
    pub obstacles: ObstacleConfig,
    /// `[orpp]`.
    pub orpp: OrppConfig,
}

/// A scenario's world, built from a seed.
pub struct ScenarioWorld {
    /// The file it came from.
    pub file: ScenarioFile,
    /// The window (open water when the scenario ignores the coast).
    pub map: TerrainMap,
    /// The coast dilated by the planner's clearance.
    pub mask: CellMask,
    /// The current.
    pub current: CurrentModel,
    /// The obstacles.
    pub obstacles: ObstacleField,
    /// Leg start.
    pub start: Vec3,
    /// Leg target.
    pub target: Vec3,
}

impl ScenarioWorld {
    /// Builds the world of `file` for `seed`.
    pub fn build(file: &ScenarioFile, seed: u64) -> Result<ScenarioWorld, OrppError> {
        let s = &file.scenario;
        file.orpp.validate()?;
        let mission_keys = ObstacleConfig::default();
        if file.obstacles.placement != mission_keys.placement
            || file.obstacles.edge_spread_radii != mission_keys.edge_spread_radii
        {
            return Err(OrppError::Config(
                "obstacles.placement and obstacles.edge_spread_radii place a mission world's \
                 obstacles on its network; a scenario places them on its leg: set \
                 scenario.obstacle_spread_m instead"
                    .into(),
            ));
        }
        let chart = builtin::chart(&s.chart)?;
        let full = classify(&chart, &ClassifyConfig::default(), None)?.map;
        let [x, y, w, h] = s.window;
        let window = full.crop(x, y, w, h)?;
        let map = if s.coast {
            window
        } else {
            TerrainMap::from_values(w, h, window.cell_m(), vec![1.0; w * h])?
                .with_source(window.source().to_string(), window.georef().copied())
                .with_origin(window.origin_m())
        };
        s.validate(map.width_m(), map.height_m())?;
        let mask = map.coast_mask(file.orpp.clearance_m);
        // Relative NetCDF paths were resolved against the scenario file by its loader.
        let current =
            CurrentModel::build(&file.current, &map, derive_seed(seed, "current", 0), None)?;
        let start = Vec3::from(s.start);
        let target = Vec3::from(s.target);
        // The leg's time: four times its straight run at the vehicle's speed.
        let leg_end_s = s.t0_s + 4.0 * (target - start).norm() / file.orpp.vehicle.speed_mps;
        current.check_window((s.t0_s, leg_end_s))?;
        let mut ocfg = file.obstacles.clone();
        ocfg.horizon_s = ocfg.horizon_s.max(leg_end_s);
        let obstacles = ObstacleField::generate(
            &ocfg,
            derive_seed(seed, "obstacles", 0),
            &Placement::Between {
                a: start,
                b: target,
                spread_m: s.obstacle_spread_m,
            },
            &map,
            Some(&current),
            &[start, target],
        )?;
        Ok(ScenarioWorld {
            file: file.clone(),
            map,
            mask,
            current,
            obstacles,
            start,
            target,
        })
    }

    /// The current as sensed at mission time `t`: the snapshot in force, gridded lazily over
    /// the whole window at the field's grid spacing.
    pub fn sensed_grid(&self, t: f64) -> CurrentGrid {
        CurrentGrid::lazy(
            Arc::new(self.current.snapshot(t)),
            [0.0, 0.0, self.map.width_m(), self.map.height_m()],
            self.current.config().grid_spacing_m,
        )
    }

    /// A leg's view of this world at mission time `t0`, with the current and obstacles as
    /// sensed then (the vehicle at a waypoint: no incoming direction).
    pub fn view<'a, C: CurrentSampler>(
        &'a self,
        current: &'a C,
        obstacles: &'a [ObstacleEstimate],
        t0: f64,
    ) -> LegView<'a, C> {
        LegView {
            map: &self.map,
            mask: &self.mask,
            current,
            obstacles,
            t0,
            incoming: None,
        }
    }

    /// Plans, flies and re-plans the leg with `alg` under `cfg` from the scenario's start time
    /// (Algorithm 4.1), each plan's solver a built-in one: what `armsp orpp` flies.
    pub fn fly(
        &self,
        cfg: &OrppConfig,
        alg: OrppAlgorithm,
        seed: u64,
    ) -> Result<ExecutedLeg, OrppError> {
        execute_leg(
            &self.world(),
            cfg,
            LegRequest {
                start: self.start,
                target: self.target,
                t_start: self.file.scenario.t0_s,
                seed,
                initial: None,
                deadline_s: None,
                way_round: false,
                refuges: Vec::new(),
            },
            &crate::planner::factory(alg, cfg),
        )
    }

    /// The world as the executor sees it.
    pub fn world(&self) -> World<'_> {
        World {
            map: &self.map,
            mask: &self.mask,
            current: &self.current,
            obstacles: &self.obstacles,
            faults: crate::Faults::NONE,
        }
    }
}
