//! The configuration file of a mission: one TOML document whose tables configure every layer.
//! Unknown keys are errors; every value is validated before anything runs.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use armsp_environment::current::CurrentConfig;
use armsp_environment::network::NetworkConfig;
use armsp_environment::obstacles::ObstacleConfig;
use armsp_environment::{EnvironmentConfig, MapConfig};

use crate::error::ArmspError;

/// The whole configuration (`configs/default.toml` shows every key with its default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmspConfig {
    /// Seed of every random draw of a run.
    pub seed: u64,
    /// `[map]`: chart or synthetic terrain.
    pub map: MapConfig,
    /// `[current]`: the Lamb-vortex field.
    pub current: CurrentConfig,
    /// `[obstacles]`: uncertain obstacles.
    pub obstacles: ObstacleConfig,
    /// `[network]`: waypoints and tasks.
    pub network: NetworkConfig,
    /// `[tar]`: task-assign/routing.
    pub tar: armsp_tar::TarConfig,
    /// `[orpp]`: online path planning.
    pub orpp: armsp_orpp::OrppConfig,
    /// `[mission]`: algorithms and the Synchron.
    pub mission: crate::mission::MissionConfig,
}

/// Every table's defaults and seed 1, the one default seed of every command (a file without
/// `seed` flies the same world as `armsp run` without `--config`).
impl Default for ArmspConfig {
    fn default() -> Self {
        ArmspConfig {
            seed: 1,
            map: MapConfig::default(),
            current: CurrentConfig::default(),
            obstacles: ObstacleConfig::default(),
            network: NetworkConfig::default(),
            tar: armsp_tar::TarConfig::default(),
            orpp: armsp_orpp::OrppConfig::default(),
            mission: crate::mission::MissionConfig::default(),
        }
    }
}

impl ArmspConfig {
    /// The built-in default mission: the thesis's chapter-5 setting — the 10 × 10 km Hook
    /// Passage chart, 30–50 waypoints, 15 tasks, budget 7200 s — with on-change re-planning
    /// and parallel population evaluation.
    pub fn mission_default() -> ArmspConfig {
        let mut c = ArmspConfig::default();
        c.orpp.parallel = true;
        c.tar.parallel = false;
        c.seed = 1;
        c
    }

    /// Parses TOML text; `origin` names the source in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<ArmspConfig, ArmspError> {
        let cfg: ArmspConfig =
            toml::from_str(text).map_err(|e| ArmspError::Config(format!("{origin}: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads a TOML file; returns the config and the directory relative paths resolve against.
    pub fn load(path: &Path) -> Result<(ArmspConfig, PathBuf), ArmspError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ArmspError::Config(format!("{}: {e}", path.display())))?;
        let cfg = Self::from_toml(&text, &path.display().to_string())?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((cfg, dir))
    }

    /// The built-in default, or the file when one is given.
    pub fn load_or_default(
        path: Option<&Path>,
    ) -> Result<(ArmspConfig, Option<PathBuf>), ArmspError> {
        match path {
            Some(p) => Self::load(p).map(|(c, d)| (c, Some(d))),
            None => Ok((ArmspConfig::mission_default(), None)),
        }
    }

    /// Checks every value of every table.
    pub fn validate(&self) -> Result<(), ArmspError> {
        self.environment()
            .validate()
            .map_err(|e| ArmspError::Config(e.to_string()))?;
        self.tar
            .validate()
            .map_err(|e| ArmspError::Config(e.to_string()))?;
        self.orpp
            .validate()
            .map_err(|e| ArmspError::Config(e.to_string()))?;
        self.mission.validate()
    }

    /// The environment tables.
    pub fn environment(&self) -> EnvironmentConfig {
        EnvironmentConfig {
            map: self.map.clone(),
            current: self.current.clone(),
            obstacles: self.obstacles.clone(),
            network: self.network.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_and_bad_values_are_named() {
        let e = ArmspConfig::from_toml("[current]\nmax_speed = 1.0\n", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.toml") && e.contains("max_speed"), "{e}");
        let e = ArmspConfig::from_toml("[current]\nmax_speed_mps = -2.0\n", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("current.max_speed_mps") && e.contains("-2"),
            "{e}"
        );
        let e = ArmspConfig::from_toml("[network]\ntasks = \"many\"\n", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("tasks"), "{e}");
        let ok =
            ArmspConfig::from_toml("seed = 3\n[map]\nsource = \"synthetic\"\n", "x.toml").unwrap();
        assert_eq!(ok.seed, 3);
    }
}

#[cfg(test)]
mod shipped_configs {
    use super::*;

    /// Every config shipped in `configs/` parses and validates.
    #[test]
    fn every_shipped_config_loads() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                ArmspConfig::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                n += 1;
            }
        }
        assert!(n >= 4);
        // The default file is exactly the built-in default.
        let (file, _) = ArmspConfig::load(&dir.join("default.toml")).unwrap();
        assert_eq!(file, ArmspConfig::mission_default());
    }
}
