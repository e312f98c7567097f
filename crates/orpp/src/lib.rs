//! Online real-time path planning (ORPP), the reactive layer of the ARMSP architecture
//! (thesis ch. 4, SPEC §4).
//!
//! - [`leg`]: one leg as an optimisation problem ([`LegProblem`]) over B-spline control points
//!   ([`bspline`]), with its search and reference fidelities;
//! - [`kinematics`]: the one motion model (ground speed, body velocities, limit checks) used
//!   by planning, verification and flight;
//! - [`eval`]: a path's cost (4-17) and its [`violations`];
//! - [`planner`]: a search with any `metaheur` solver, verified at the reference fidelity, with
//!   the grid [`reference`](mod@reference) planner as a fallback;
//! - [`execute`]: flying a leg in the true world with on-line re-planning (Algorithm 4.1);
//! - [`scenario`]: the thesis's four §4.5 scenarios.
pub mod bspline;
pub mod config;
pub mod error;
pub mod eval;
pub mod execute;
pub mod faults;
pub mod kinematics;
pub mod leg;
pub mod oracle;
pub mod planner;
pub mod reference;
pub mod scenario;
pub mod violations;

pub use config::{
    Fidelity, OrppAlgorithm, OrppConfig, Preset, ReplanPolicy, SearchBudget, VehicleConfig,
};
pub use error::OrppError;
pub use eval::{PathEval, PathSample};
pub use execute::{
    ExecutedLeg, LegFailure, LegRequest, PlanKind, Refuge, World, execute_leg, execute_leg_from,
    leg_threats, plan_at,
};
pub use faults::{Fault, Faults};
pub use leg::{LegProblem, LegView};
pub use planner::{FidelityCheck, FirstSearch, LegPlan, SolverFactory, plan_builtin, plan_leg};
pub use violations::Violations;
