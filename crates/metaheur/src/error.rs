//! The error type of `metaheur`.

/// Errors of the optimisers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetaheurError {
    /// A parameter is outside its allowed range (or not finite).
    #[error("invalid parameter `{name}` = {value} (allowed: {allowed})")]
    Param {
        /// Parameter name, e.g. `de.crossover`.
        name: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The problem's bounds are empty, inverted or not finite.
    #[error("invalid bounds: {0}")]
    Bounds(String),
    /// A warm-start solution does not fit the problem.
    #[error("warm start {index}: {message}")]
    WarmStart {
        /// Index of the solution among the warm starts.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// The termination settings can never stop the run, or are invalid.
    #[error("termination: {0}")]
    Termination(String),
}

impl MetaheurError {
    /// The same error with its parameter name under `prefix` (`de.population` →
    /// `orpp.de.population`), for a configuration that holds this solver's table.
    pub fn within(self, prefix: &str) -> Self {
        match self {
            MetaheurError::Param {
                name,
                value,
                allowed,
            } => MetaheurError::Param {
                name: format!("{prefix}.{name}"),
                value,
                allowed,
            },
            other => other,
        }
    }

    /// A parameter error.
    pub fn param(name: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        MetaheurError::Param {
            name: name.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// Checks that a parameter is finite and within `[lo, hi]`.
pub fn check_range(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), MetaheurError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(MetaheurError::param(
            name,
            v,
            &format!("finite, in [{lo}, {hi}]"),
        ))
    }
}

/// Checks a population size.
pub fn check_population(name: &str, n: usize, min: usize) -> Result<(), MetaheurError> {
    if n >= min && n <= 1_000_000 {
        Ok(())
    } else {
        Err(MetaheurError::param(name, n, &format!("at least {min}")))
    }
}
