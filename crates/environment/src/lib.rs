//! The operating environment of an autonomous underwater vehicle, as modelled in the ARMSP
//! thesis (M. Zadeh 2016, §3.2 and §4.2) and fixed by the project's SPEC §2:
//!
//! - [`map`]: terrain rasters classified from chart images by k-means on colour
//!   ([`map::chart`]), seeded synthetic islands, crops, point and line-of-sight queries, coast
//!   dilated by a clearance;
//! - [`current`]: the Lamb-vortex current field (4-5)–(4-8) in depth layers evolving in time,
//!   analytic and gridded;
//! - [`obstacles`]: quasi-static, moving and current-driven uncertain obstacles with true
//!   states, sonar estimates and predictions;
//! - [`network`]: the waypoint/task network, its file format and its generator;
//! - [`geo`]: the chart georeference (local metres ↔ latitude/longitude);
//! - [`builtin`]: the shipped Whitsunday charts.
//!
//! Everything random is drawn from streams seeded in [`seeding`], so an environment is a pure
//! function of its configuration and seed.
//!
//! ```
//! use armsp_environment::{builtin, map::chart::{classify, ClassifyConfig}};
//! let chart = builtin::chart("hook-passage-10km")?;
//! let map = classify(&chart, &ClassifyConfig::default(), None)?.map;
//! assert_eq!((map.nx(), map.ny(), map.cell_m()), (1000, 1000, 10.0));
//! let window = map.crop(300, 300, 350, 350)?; // the ORPP's 3.5 km window
//! assert!(window.origin_m() == (3000.0, 3000.0));
//! # Ok::<(), armsp_environment::EnvError>(())
//! ```

pub mod builtin;
mod check;
pub mod config;
pub mod current;
pub mod error;
pub mod geo;
pub mod map;
pub mod network;
pub mod obstacles;
pub mod seeding;

pub use config::{Environment, EnvironmentConfig, MapConfig, MapSource};
pub use error::{ConfigError, EnvError, Result};

/// A point or vector in the local frame: `x` east, `y` north, `z` depth (positive down), metres.
pub type Vec3 = nalgebra::Vector3<f64>;
