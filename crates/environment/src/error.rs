//! The error type of the `environment` crate.

use std::path::PathBuf;

/// A configuration value outside its allowed range, or otherwise invalid.
///
/// The message always names the key (dotted path, as in the TOML file), the value found and
/// what is allowed, so that a user can fix the file without reading the source.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid value for `{key}`: {value} (allowed: {allowed})")]
pub struct ConfigError {
    /// Dotted key, e.g. `current.max_speed_mps`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// The allowed range or set.
    pub allowed: String,
}

impl ConfigError {
    /// Builds an error for `key` holding `value`, with `allowed` describing the valid values.
    pub fn new(key: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Errors of the `environment` crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// A configuration value is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A chart image could not be decoded.
    #[error("chart image {path}: {message}")]
    Image {
        /// The image file (or built-in name).
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A chart's JSON sidecar is missing fields or inconsistent with the image.
    #[error("chart sidecar {path}: {message}")]
    Sidecar {
        /// The sidecar file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The map has no water (or too little to place what was asked for).
    #[error("map has no usable water: {0}")]
    NoWater(String),
    /// A query or crop fell outside the map.
    #[error("outside the map: {0}")]
    OutOfMap(String),
    /// A network file is malformed or inconsistent.
    #[error("network: {0}")]
    Network(String),
    /// A network could not be generated with the requested settings.
    #[error("network generation: {0}")]
    Generation(String),
    /// An ocean-model current (a NetCDF file) cannot be read or does not cover the mission.
    #[error("current: {0}")]
    Current(String),
    /// JSON or TOML could not be parsed.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (with line and column where known).
        message: String,
    },
}

/// Result alias of the crate.
pub type Result<T, E = EnvError> = std::result::Result<T, E>;
