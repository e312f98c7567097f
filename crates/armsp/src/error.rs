//! The error type of the `armsp` crate.

/// Errors of the architecture layer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ArmspError {
    /// A configuration file is malformed or holds an invalid value.
    #[error("config: {0}")]
    Config(String),
    /// The environment could not be built.
    #[error(transparent)]
    Environment(#[from] armsp_environment::EnvError),
    /// The TAR could not plan.
    #[error(transparent)]
    Tar(#[from] armsp_tar::TarError),
    /// A figure could not be written.
    #[error(transparent)]
    Figure(#[from] armsp_viz::FigureError),
    /// The mission could not be simulated.
    #[error("mission: {0}")]
    Mission(String),
    /// An output could not be written.
    #[error("{path}: {message}")]
    Output {
        /// The file or directory.
        path: String,
        /// What went wrong.
        message: String,
    },
}
