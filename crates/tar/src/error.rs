//! The error type of the `tar` crate.

/// Errors of task-assign/routing.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TarError {
    /// The network cannot support a mission (unreachable destination, budget too small…).
    #[error(transparent)]
    Network(#[from] armsp_environment::EnvError),
    /// An optimiser parameter is invalid.
    #[error(transparent)]
    Solver(#[from] armsp_metaheur::MetaheurError),
    /// A setting of the planner is invalid.
    #[error("invalid TAR setting: {0}")]
    Config(String),
    /// The exact reference is not available or could not prove optimality.
    #[error("exact reference: {0}")]
    Exact(String),
    /// A route does not satisfy the feasibility rules of thesis §3.2.1.
    #[error("invalid route: {0}")]
    Route(String),
}
