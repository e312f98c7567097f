//! Online real-time path planning (ORPP), the reactive layer of the ARMSP architecture
//! (thesis ch. 4, SPEC §4).
pub mod bspline;
pub mod config;
pub mod error;
pub mod eval;

pub use config::{OrppAlgorithm, OrppConfig, ReplanPolicy, VehicleConfig};
pub use error::OrppError;
pub use eval::{LegProblem, LegView, PathEval, PathSample, Violations};
pub mod execute;
pub mod planner;
pub mod reference;

pub use execute::{ExecutedLeg, LegFailure, World, execute_leg, plan_at};
pub use planner::{LegPlan, plan_builtin, plan_leg};
pub mod scenario;
