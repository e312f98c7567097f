//! The exact reference for the max-weight objective: a mixed-integer programme solved by
//! HiGHS, with generalised subtour-elimination cuts separated by minimum cuts — first on the
//! LP relaxation (a cutting-plane loop), then on each integer solution until none is violated.
//!
//! Model, over the usable edges `e` and waypoints `v` (binary `x_e`, `y_v`):
//! maximise `Σ w_e x_e + Σ p_v y_v` subject to
//! - path (start `S` ≠ destination `D`): `deg(S) = deg(D) = 1`, `y_S = y_D = 1`,
//!   `deg(v) = 2 y_v` otherwise; closed tour: `deg(S) = 2 z`, `y_S = 1`, `y_v ≤ z`,
//!   `deg(v) = 2 y_v` otherwise (`z = 0` is the tour that never leaves);
//! - time: `Σ t_e x_e + Σ δ_v y_v ≤ T_budget`;
//! - `x_e ≤ y_a`, `x_e ≤ y_b` for `e = (a, b)`;
//! - cuts: for a set `Q ∌ S` and `k ∈ Q`: `x(δ(Q)) ≥ 2 y_k` (minus 1 when `D ∈ Q` on a path,
//!   whose virtual `D–S` edge closes it into a tour).
//!
//! An integer programme also carries a single-commodity flow from the start (each visited
//! waypoint consumes one unit, flow only on chosen edges): it excludes every subtour, so one
//! branch and bound suffices, while the cuts keep its relaxation strong. Edges that no route
//! within the budget can use are left out. Optionally a second programme minimises the route
//! time among routes of the optimal weight.
//!
//! The solver needs the `exact` feature (HiGHS is built from source with CMake, a C++
//! compiler and libclang); its settings and result types are always here, so that a
//! configuration with a `[tar.exact]` table reads the same in every build.

use serde::{Deserialize, Serialize};

#[cfg(feature = "exact")]
mod milp;
#[cfg(feature = "exact")]
pub use milp::solve;

/// Settings of the exact reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExactConfig {
    /// Wall-time limit of the whole solve, seconds.
    pub time_limit_s: f64,
    /// Among optimal-weight routes, find one of least time (a second programme; off by
    /// default because it can double the solve time and the optimality gap needs the weight
    /// only).
    pub least_time: bool,
    /// Cutting-plane rounds on the LP relaxation before branching.
    pub lp_cut_rounds: usize,
}

impl Default for ExactConfig {
    fn default() -> Self {
        ExactConfig {
            time_limit_s: 600.0,
            least_time: false,
            lp_cut_rounds: 200,
        }
    }
}

/// A proven optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSolution {
    /// Node indices from the start to the destination.
    pub route: Vec<usize>,
    /// Its weight (the optimum).
    pub weight: f64,
    /// The LP bound after the cutting-plane loop.
    pub lp_bound: f64,
    /// Integer programmes solved.
    pub mip_solves: usize,
    /// Cuts added.
    pub cuts: usize,
    /// Whether the least-time step finished (the route is then of least time too).
    pub least_time_proven: bool,
}
