//! Generic metaheuristic optimisation for ARMSP-rs — it knows nothing of maps, routes or paths.
//!
//! - [`Problem`]: a bounded continuous objective (with hooks for batch evaluation, Lamarckian
//!   repair, and evaluations that may stop once they pass a bound — DE and PSO use it);
//! - [`Solver`]: `init` + `step` over the solver's explicit state: [`Pso`], [`De`], [`Fa`],
//!   [`Bbo`], [`Ga`] (the thesis's, with its parameters as defaults), [`Lshade`] (the
//!   general-purpose default for a problem of your own: self-adaptive DE with the paper's
//!   settings), or any solver a user writes;
//! - [`Executor`]: owns a run — termination (iterations, evaluations, target cost, wall time),
//!   evaluation (budgeted exactly, parallel behind the `parallel` feature), warm starts,
//!   observers and the convergence history;
//! - [`aco`]: ant colony optimisation as a constructive framework over a [`Construction`].
//!
//! Every run is a pure function of its seed: random draws come from per-individual streams
//! forked from the master stream before any parallel work, and evaluations never consume
//! randomness, so one thread or many give bit-identical results.
//!
//! ```
//! use armsp_metaheur::{De, Executor, Termination, testfns::{TestFn, TestProblem}};
//! let sphere = TestProblem::new(TestFn::Sphere, 5)?;
//! let run = Executor::new(&sphere, De::default())
//!     .termination(Termination::evaluations(10_000))
//!     .seed(7)
//!     .run()?;
//! assert!(run.best_cost < 1e-3 && run.evals == 10_000);
//! # Ok::<(), armsp_metaheur::MetaheurError>(())
//! ```

pub mod aco;
pub mod bbo;
pub mod de;
pub mod error;
pub mod executor;
pub mod fa;
pub mod ga;
pub mod lshade;
pub mod population;
pub mod problem;
pub mod pso;
pub mod rng;
pub mod testfns;

pub use aco::{Aco, AcoConfig, Ant, Candidate, Construction, walk};
pub use bbo::{Bbo, BboConfig};
pub use de::{De, DeConfig, DonorScheme};
pub use error::MetaheurError;
pub use executor::{
    Constructive, Context, Continuous, Executor, IterRecord, Observer, RunResult, Solver, Space,
    Stagnation, StopReason, Termination,
};
pub use fa::{Fa, FaConfig};
pub use ga::{Ga, GaConfig, MutationOp};
pub use lshade::{Lshade, LshadeConfig};
pub use problem::{Bounds, FnProblem, Problem};
pub use pso::{Pso, PsoConfig};

/// The built-in continuous solvers by name, with their default parameters: the thesis's for
/// `pso`, `de`, `fa`, `bbo`, `ga`; the paper's for `lshade` (the crate's general-purpose
/// default, see [`lshade`]).
pub fn solver_by_name(name: &str) -> Result<Box<dyn Solver + Send>, MetaheurError> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "pso" => Box::new(Pso::default()),
        "de" => Box::new(De::default()),
        "fa" => Box::new(Fa::default()),
        "bbo" => Box::new(Bbo::default()),
        "ga" => Box::new(Ga::default()),
        "lshade" => Box::new(Lshade::default()),
        other => {
            return Err(MetaheurError::param(
                "algorithm",
                other,
                "pso, de, fa, bbo, ga, lshade",
            ));
        }
    })
}
