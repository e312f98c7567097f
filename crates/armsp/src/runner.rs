//! Building a mission from a configuration and writing its outputs — shared by `armsp run`,
//! the Monte Carlo and the tests.

use std::path::Path;

use armsp_environment::Environment;
use serde_json::json;

use crate::config::ArmspConfig;
use crate::error::ArmspError;
use crate::mission::{MissionLog, MissionSetup, Solvers, run_mission};
use crate::outputs::OutDir;
use crate::{exports, render};

/// A built world plus the settings to fly it.
pub struct Prepared {
    /// The configuration (seed applied).
    pub config: ArmspConfig,
    /// The world.
    pub env: Environment,
    /// The coast dilated by the ORPP's clearance.
    pub mask: armsp_environment::map::CellMask,
}

impl Prepared {
    /// The mission's inputs: this world and its configuration, planned with `solvers` (the
    /// default: the algorithms the configuration names).
    pub fn setup<'a>(&'a self, solvers: Solvers<'a>) -> MissionSetup<'a> {
        MissionSetup {
            env: &self.env,
            mask: &self.mask,
            tar: &self.config.tar,
            orpp: &self.config.orpp,
            mission: &self.config.mission,
            solvers,
        }
    }
}

/// Maps loaded from charts, kept for the next world on the same chart: a chart's classified
/// map (and the distance transforms and masks it derives) does not depend on the seed.
#[derive(Default)]
pub struct MapCache {
    charts: std::sync::Mutex<Vec<ChartEntry>>,
}

/// A chart's map config, the directory its relative paths resolve against, and its map.
type ChartEntry = (
    armsp_environment::MapConfig,
    Option<std::path::PathBuf>,
    armsp_environment::map::TerrainMap,
);

impl MapCache {
    /// The map of `config` for `seed`: a chart's from the cache when it was loaded before.
    fn map(
        &self,
        config: &armsp_environment::MapConfig,
        seed: u64,
        base_dir: Option<&Path>,
    ) -> Result<armsp_environment::map::TerrainMap, ArmspError> {
        if config.source != armsp_environment::MapSource::Chart {
            return Ok(config.load(seed, base_dir)?);
        }
        let mut charts = self
            .charts
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let dir = base_dir.map(Path::to_path_buf);
        if let Some((_, _, m)) = charts.iter().find(|(c, d, _)| c == config && *d == dir) {
            return Ok(m.clone());
        }
        let map = config.load(seed, base_dir)?;
        charts.push((config.clone(), dir, map.clone()));
        Ok(map)
    }
}

/// Builds the world of `config` (obstacle trajectories long enough for the budget).
pub fn prepare(config: ArmspConfig, base_dir: Option<&Path>) -> Result<Prepared, ArmspError> {
    prepare_cached(config, base_dir, &MapCache::default())
}

/// [`prepare`] with the maps of `cache` (a chart is loaded and classified once).
pub fn prepare_cached(
    mut config: ArmspConfig,
    base_dir: Option<&Path>,
    cache: &MapCache,
) -> Result<Prepared, ArmspError> {
    config.validate()?;
    config.obstacles.horizon_s = config
        .obstacles
        .horizon_s
        .max(1.5 * config.network.budget_s + 600.0);
    let env_config = config.environment();
    let map = cache.map(&env_config.map, config.seed, base_dir)?;
    let env = Environment::build_on(&env_config, config.seed, base_dir, map)?;
    let mask = env.map.coast_mask(config.orpp.clearance_m);
    env.network
        .check_on_map(&env.map, &env.map.coast_mask(0.0))?;
    Ok(Prepared { config, env, mask })
}

/// Flies the mission of a prepared world.
pub fn fly(p: &Prepared) -> Result<MissionLog, ArmspError> {
    fly_with_seed(p, p.config.seed)
}

/// Flies the mission of a prepared world with the planners seeded by `seed` instead of the
/// world's seed (the world, its sensing and its obstacles stay those of the world's seed).
pub fn fly_with_seed(p: &Prepared, seed: u64) -> Result<MissionLog, ArmspError> {
    run_mission(&p.setup(Solvers::default()), seed)
}

/// The full `mission.json`: summary, settings, network, routes and legs.
pub fn mission_json(p: &Prepared, log: &MissionLog) -> serde_json::Value {
    let map = &p.env.map;
    json!({
        "summary": log.summary,
        "tar": log.tar,
        "orpp": log.orpp,
        "seed": log.seed,
        "map": {"source": map.source(), "x0": map.origin_m().0, "y0": map.origin_m().1, "cell_m": map.cell_m(), "width_m": map.width_m(), "height_m": map.height_m(), "georef": map.georef()},
        "config": p.config,
        "network": p.env.network.to_file(),
        "routes": log.routes,
        "legs": log.legs,
    })
}

/// Spacing of the flown path's items in `mission-path.plan` (and of the `.bhv`'s points).
pub const QGC_PATH_SPACING_M: f64 = 50.0;

/// Writes every output of a mission into `dir` (see [`OutDir`] for the no-half-written rule).
/// The figure (chart backdrop, rendering, PNG encoding) is made beside the text outputs; when
/// both fail, the text outputs' error is the one reported.
pub fn write_outputs(dir: &OutDir, p: &Prepared, log: &MissionLog) -> Result<(), ArmspError> {
    let figure = || -> Result<(), ArmspError> {
        dir.figure("mission", || {
            let chart = match p.config.map.source {
                armsp_environment::MapSource::Chart => p.config.map.open_chart(None).ok(),
                armsp_environment::MapSource::Synthetic => None,
            };
            render::mission_figure(&p.env, chart.as_ref(), log)
        })
        .map(drop)
    };
    let (texts, figure) = rayon::join(|| write_texts(dir, p, log), figure);
    texts.and(figure)
}

/// The text outputs of [`write_outputs`]: mission JSON, samples, MOOS behaviours and their
/// `.moos` settings, GeoJSON and QGC plan.
fn write_texts(dir: &OutDir, p: &Prepared, log: &MissionLog) -> Result<(), ArmspError> {
    let text =
        serde_json::to_string_pretty(&mission_json(p, log)).map_err(|e| ArmspError::Output {
            path: "mission.json".into(),
            message: e.to_string(),
        })?;
    dir.write("mission.json", text.as_bytes())?;
    dir.write(
        "samples.csv",
        exports::samples_csv(log, p.env.map.georef()).as_bytes(),
    )?;
    dir.write(
        "mission.bhv",
        exports::moos_bhv(log, p.config.orpp.vehicle.speed_mps, QGC_PATH_SPACING_M).as_bytes(),
    )?;
    if let Some(geo) = p.env.map.georef() {
        dir.write(
            "mission.moos",
            exports::moos_snippet(geo, "mission.bhv", p.config.orpp.vehicle.speed_mps).as_bytes(),
        )?;
        let g = exports::geojson(log, &p.env.network, geo);
        dir.write(
            "mission.geojson",
            serde_json::to_string_pretty(&g)
                .unwrap_or_default()
                .as_bytes(),
        )?;
        let speed = p.config.orpp.vehicle.speed_mps;
        dir.write(
            "mission.wpt",
            exports::moos_wpt_updates(log, &p.env.network, speed).as_bytes(),
        )?;
        for (name, plan) in [
            (
                "mission.imc.json",
                exports::imc_plan(log, geo, speed, QGC_PATH_SPACING_M),
            ),
            (
                "mission.plan",
                exports::qgc_plan(log, &p.env.network, geo, speed),
            ),
            (
                "mission-path.plan",
                exports::qgc_path_plan(log, geo, speed, QGC_PATH_SPACING_M),
            ),
        ] {
            dir.write(
                name,
                serde_json::to_string_pretty(&plan)
                    .unwrap_or_default()
                    .as_bytes(),
            )?;
        }
    }
    Ok(())
}
