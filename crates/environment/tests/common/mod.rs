//! What several integration tests of the environment crate share.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use armsp_environment::builtin;
use armsp_environment::map::TerrainMap;
use armsp_environment::map::chart::{ClassifyConfig, classify};

/// A file of `tests/data`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The Hook Passage chart, classified once for all tests (its sidecar georeferences the
/// NetCDF fixtures).
pub fn hook() -> &'static TerrainMap {
    static MAP: OnceLock<TerrainMap> = OnceLock::new();
    MAP.get_or_init(|| {
        let chart = builtin::chart("hook-passage-10km").unwrap();
        classify(&chart, &ClassifyConfig::default(), None)
            .unwrap()
            .map
    })
}
