//! The ARMSP architecture (thesis ch. 5): configuration, rendering, outputs and the `armsp`
//! command-line tool. The `environment` crate supplies the model of the world.

pub mod cli;
pub mod config;
pub mod error;
pub mod exports;
pub mod mission;
pub mod montecarlo;
pub mod outputs;
pub mod progress;
pub mod render;
pub mod reproduce;
pub mod runner;
pub mod scenarios;

pub use config::ArmspConfig;
pub use error::ArmspError;
