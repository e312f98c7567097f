//! The error type of the `orpp` crate.

/// Errors of path planning.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OrppError {
    /// The environment could not be built or queried.
    #[error(transparent)]
    Environment(#[from] armsp_environment::EnvError),
    /// An optimiser parameter is invalid.
    #[error(transparent)]
    Solver(#[from] armsp_metaheur::MetaheurError),
    /// A setting is invalid.
    #[error("invalid ORPP setting: {0}")]
    Config(String),
    /// The leg itself is impossible (start or target off the water, unreachable target…).
    #[error("leg: {0}")]
    Leg(String),
}
