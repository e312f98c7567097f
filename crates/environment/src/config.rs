//! The environment's configuration (TOML tables `[map]`, `[current]`, `[obstacles]`,
//! `[network]`) and the bundle it builds.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::current::{CurrentConfig, CurrentModel};
use crate::error::{ConfigError, Result};
use crate::map::TerrainMap;
use crate::map::chart::{Chart, ClassifyConfig, classify};
use crate::map::synthetic::{self, SyntheticConfig};
use crate::network::{self, Network, NetworkConfig};
use crate::obstacles::{MissionPlacement, ObstacleConfig, ObstacleField, Placement};
use crate::seeding::derive_seed;
use crate::{builtin, check};

/// Where the map comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapSource {
    /// A chart image classified by k-means (thesis §4.2.1).
    Chart,
    /// Seeded synthetic islands.
    Synthetic,
}

/// The `[map]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// `chart` or `synthetic`.
    pub source: MapSource,
    /// A built-in chart name (`hook-passage-10km`, `whitsunday-passage-10km`,
    /// `whitsundays-40km`, optionally prefixed `builtin:`) or a PNG/JPEG path, relative to the
    /// config file; its JSON sidecar sits next to it.
    pub chart: String,
    /// Metres per pixel, overriding (or standing in for) the sidecar's.
    pub cell_m: Option<f64>,
    /// A crop `[ix0, iy0, width, height]` in cells (thesis: a 350 × 350 ORPP window).
    pub window: Option<[usize; 4]>,
    /// k-means settings.
    pub classify: ClassifyConfig,
    /// Synthetic-map settings.
    pub synthetic: SyntheticConfig,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            source: MapSource::Chart,
            chart: "builtin:hook-passage-10km".to_string(),
            cell_m: None,
            window: None,
            classify: ClassifyConfig::default(),
            synthetic: SyntheticConfig::default(),
        }
    }
}

impl MapConfig {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(c) = self.cell_m {
            check::in_range("map.cell_m", c, 0.01, 1000.0)?;
        }
        if let Some([_, _, w, h]) = self.window {
            if w == 0 || h == 0 {
                return Err(ConfigError::new(
                    "map.window",
                    format!("{:?}", self.window),
                    "[ix0, iy0, width, height] with width, height ≥ 1",
                ));
            }
        }
        self.classify.validate("map.classify")?;
        self.synthetic.validate("map.synthetic")
    }

    /// The chart this config names (built-in or a file resolved against `base_dir`).
    pub fn open_chart(&self, base_dir: Option<&Path>) -> Result<Chart> {
        // `builtin:` always means a built-in chart: an unknown name lists the built-in ones.
        if self.chart.starts_with("builtin:") || builtin::is_builtin(&self.chart) {
            builtin::chart(&self.chart)
        } else {
            let p = PathBuf::from(&self.chart);
            let p = match base_dir {
                Some(d) if p.is_relative() => d.join(p),
                _ => p,
            };
            Chart::open(&p)
        }
    }

    /// Loads (and crops) the map. `seed` only matters for synthetic maps.
    pub fn load(&self, seed: u64, base_dir: Option<&Path>) -> Result<TerrainMap> {
        self.validate()?;
        let map = match self.source {
            MapSource::Chart => {
                classify(&self.open_chart(base_dir)?, &self.classify, self.cell_m)?.map
            }
            MapSource::Synthetic => {
                synthetic::generate(&self.synthetic, derive_seed(seed, "map", 0))?
            }
        };
        let map = match self.window {
            Some([x, y, w, h]) => map.crop(x, y, w, h)?,
            None => map,
        };
        if map.count(crate::map::CellClass::Coast) == map.nx() * map.ny() {
            return Err(crate::error::EnvError::NoWater(format!(
                "every cell of map {} is coast",
                map.source()
            )));
        }
        Ok(map)
    }
}

/// The environment tables of a configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentConfig {
    /// `[map]`.
    pub map: MapConfig,
    /// `[current]`.
    pub current: CurrentConfig,
    /// `[obstacles]`.
    pub obstacles: ObstacleConfig,
    /// `[network]`.
    pub network: NetworkConfig,
}

impl EnvironmentConfig {
    /// Checks every value of every table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.map.validate()?;
        self.current.validate("current")?;
        self.obstacles.validate("obstacles")?;
        self.network.validate("network")
    }
}

/// A complete environment built from one seed: map, current, network and obstacles. Each
/// part draws from its own stream derived from the seed.
#[derive(Debug, Clone)]
pub struct Environment {
    /// The terrain.
    pub map: TerrainMap,
    /// The current field.
    pub current: CurrentModel,
    /// The waypoint network.
    pub network: Network,
    /// The obstacles (placed over the map, clear of the waypoints).
    pub obstacles: ObstacleField,
}

impl Environment {
    /// Builds every part; relative chart paths resolve against `base_dir`.
    pub fn build(
        config: &EnvironmentConfig,
        seed: u64,
        base_dir: Option<&Path>,
    ) -> Result<Environment> {
        config.validate()?;
        let map = config.map.load(seed, base_dir)?;
        Self::build_on(config, seed, base_dir, map)
    }

    /// [`build`](Self::build) on a map already loaded from `config.map` (a Monte Carlo over
    /// one chart loads and classifies it once).
    pub fn build_on(
        config: &EnvironmentConfig,
        seed: u64,
        base_dir: Option<&Path>,
        map: TerrainMap,
    ) -> Result<Environment> {
        config.validate()?;
        // The current (whose peak search dominates) and the network depend only on the map:
        // built side by side where threads are available, with the same result.
        let build_current = || {
            CurrentModel::build(
                &config.current,
                &map,
                derive_seed(seed, "current", 0),
                base_dir,
            )
        };
        let build_network = || -> Result<Network> {
            match &config.network.file {
                Some(f) => {
                    let p = PathBuf::from(f);
                    let p = match base_dir {
                        Some(d) if p.is_relative() => d.join(p),
                        _ => p,
                    };
                    let net = Network::read(&p)?;
                    net.check_on_map(&map, &map.coast_mask(0.0))?;
                    Ok(net)
                }
                None => network::generate(&config.network, &map, derive_seed(seed, "network", 0)),
            }
        };
        #[cfg(feature = "parallel")]
        let (current, network) = rayon::join(build_current, build_network);
        #[cfg(not(feature = "parallel"))]
        let (current, network) = (build_current(), build_network());
        let (current, network) = (current?, network?);
        // An ocean model's file must span the mission's time (its budget).
        current.check_window((0.0, network.budget_s))?;
        let keep_out: Vec<_> = network.nodes().iter().map(|n| n.position).collect();
        let placement = match config.obstacles.placement {
            MissionPlacement::Edges => Placement::Segments {
                segments: network
                    .edges()
                    .iter()
                    .map(|e| (network.node(e.a).position, network.node(e.b).position))
                    .collect(),
                spread_radii: config.obstacles.edge_spread_radii,
            },
            MissionPlacement::Chart => Placement::Region([0.0, 0.0, map.width_m(), map.height_m()]),
        };
        // Waypoints stay clear of every quasi-static boundary for the whole budget.
        let obstacles = ObstacleField::generate_clear_until(
            &config.obstacles,
            derive_seed(seed, "obstacles", 0),
            &placement,
            &map,
            Some(&current),
            &keep_out,
            network.budget_s,
        )?;
        Ok(Environment {
            map,
            current,
            network,
            obstacles,
        })
    }
}
