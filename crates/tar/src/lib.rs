//! Task-assign/routing (TAR), the deliberative layer of the ARMSP architecture (thesis ch. 3,
//! SPEC §3): choose and order the tasks of a waypoint network so that the vehicle reaches the
//! destination within its time budget with the most value collected.
//!
//! - [`route`]: the feasibility rules of §3.2.1 and a route's time, weight and tasks;
//! - [`decode`]: priority vectors to routes, as the thesis does or budget-aware;
//! - [`objective`]: the thesis's cost (3-5) and max-weight orienteering;
//! - [`Planner`]: ACO, GA, BBO and PSO (and DE) through `metaheur`'s one executor — or any
//!   solver implementing [`armsp_metaheur::Solver`], on priority vectors
//!   ([`Planner::plan_with`]) or on routes built by ants ([`Planner::plan_constructive`]) —
//!   with an optional route-improvement step, and (feature `exact`) a MILP reference that
//!   proves the max-weight optimum;
//! - [`reroute_network`]: the sub-problem the Synchron re-plans.
//!
//! ```
//! use armsp_environment::network::{Network, NetworkFile};
//! use armsp_tar::{Algorithm, Planner, TarConfig};
//! let file: NetworkFile = serde_json::from_str(r#"{"speed_mps": 1, "budget_s": 30, "start": 0,
//!   "destination": 2, "nodes": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 5, "y": 5},
//!   {"id": 2, "x": 10, "y": 0}], "edges": [{"from": 0, "to": 1, "task": {"value": 9}},
//!   {"from": 1, "to": 2}, {"from": 0, "to": 2}]}"#).unwrap();
//! let net = Network::from_file(&file)?;
//! let r = Planner::new(&net, TarConfig::default())?.plan(Algorithm::Ga, 1)?;
//! assert_eq!(r.route, vec![0, 1, 2]); // the detour collects the task within 30 s
//! # Ok::<(), armsp_tar::TarError>(())
//! ```

pub mod context;
pub mod decode;
pub mod error;
pub mod exact;
mod local;
#[cfg(feature = "exact")]
mod maxflow;
pub mod objective;
mod planner;
pub mod problem;
pub mod route;

/// Whether this build has the exact reference (the `exact` feature): without it,
/// [`Planner::plan_exact`] answers with an error saying how to enable it.
pub const EXACT_AVAILABLE: bool = cfg!(feature = "exact");

pub use decode::Decoder;
pub use error::TarError;
pub use objective::{Objective, ObjectiveKind};
pub use planner::{
    Algorithm, Planner, RouteSolver, STAGNATION_WINDOW, TarConfig, TarResult, TarSolver,
    reroute_network,
};
