//! `armsp optimize`: one metaheuristic on one test function, for comparisons with other
//! libraries on equal evaluation budgets.

use clap::ValueEnum;
use serde::Serialize;

use armsp_metaheur::testfns::{TestFn, TestProblem};
use armsp_metaheur::{
    Bbo, De, Executor, Fa, Ga, IterRecord, Lshade, Pso, Solver, Termination, solver_by_name,
};

/// The continuous solvers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Algorithm {
    /// Particle swarm.
    Pso,
    /// Differential evolution.
    De,
    /// Firefly algorithm.
    Fa,
    /// Biogeography-based optimisation.
    Bbo,
    /// Genetic algorithm.
    Ga,
    /// L-SHADE: self-adaptive differential evolution (not a thesis algorithm; the paper's
    /// settings).
    Lshade,
}

/// Arguments of `armsp optimize`.
#[derive(Debug, Clone, clap::Args)]
pub struct OptimizeArgs {
    /// The solver (thesis default parameters; L-SHADE the paper's).
    #[arg(long, value_enum)]
    algorithm: Algorithm,
    /// sphere, rastrigin, rosenbrock, ackley, griewank or schwefel.
    #[arg(long)]
    function: String,
    /// Dimension.
    #[arg(long, default_value_t = 10)]
    dim: usize,
    /// Evaluation budget (never exceeded).
    #[arg(long, default_value_t = 20_000)]
    max_evals: usize,
    /// Seed (1, as every other command).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// TOML file of the solver's parameters (keys of its config; omitted keys keep the
    /// thesis defaults), e.g. `configs/optimize/de-best.toml`.
    #[arg(long, value_name = "FILE")]
    params: Option<std::path::PathBuf>,
    /// Evaluate populations on N threads (default 1: serial, so that `cpu_s` is the whole
    /// run's; with more, it counts the calling thread only).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    algorithm: &'a str,
    function: &'a str,
    dim: usize,
    best_value: f64,
    best_point: &'a [f64],
    evals: usize,
    cpu_s: f64,
    history: &'a [IterRecord],
    seed: u64,
}

pub fn run(a: OptimizeArgs) -> anyhow::Result<()> {
    let function = TestFn::parse(&a.function)?;
    let problem = TestProblem::new(function, a.dim)?;
    let name = format!("{:?}", a.algorithm).to_ascii_lowercase();
    // Found by fuzzing: 9223372036854775807 evaluations were accepted and run.
    const MAX_EVALS: usize = 1_000_000_000;
    if !(1..=MAX_EVALS).contains(&a.max_evals) {
        anyhow::bail!("--max-evals {} (allowed: 1 to {MAX_EVALS})", a.max_evals);
    }
    let solver = match &a.params {
        None => solver_by_name(&name)?,
        Some(path) => solver_from_params(a.algorithm, path)?,
    };
    let threads = a.threads.unwrap_or(1);
    let pool = super::run::pool(Some(threads))?;
    let r = pool.install(|| {
        Executor::new(&problem, solver)
            .termination(Termination::evaluations(a.max_evals))
            .seed(a.seed)
            .parallel(threads > 1)
            .run()
    })?;
    if a.json {
        let rep = Report {
            algorithm: &name,
            function: function.name(),
            dim: a.dim,
            best_value: r.best_cost,
            best_point: &r.best_x,
            evals: r.evals,
            cpu_s: r.cpu_s,
            history: &r.history,
            seed: a.seed,
        };
        outln!("{}", serde_json::to_string(&rep)?);
    } else {
        outln!(
            "{name} on {}-D {}: best {:.6e} after {} evaluations ({} iterations), cpu {:.4} s, seed {}",
            a.dim,
            function.name(),
            r.best_cost,
            r.evals,
            r.iterations,
            r.cpu_s,
            a.seed
        );
        let pt: Vec<String> = r.best_x.iter().map(|v| format!("{v:.6}")).collect();
        outln!("best point: [{}]", pt.join(", "));
        outln!(
            "{:>9} {:>9} {:>14} {:>14}",
            "iteration",
            "evals",
            "best",
            "mean"
        );
        let step = (r.history.len() / 20).max(1);
        for (i, h) in r.history.iter().enumerate() {
            if i % step == 0 || i + 1 == r.history.len() {
                outln!(
                    "{:>9} {:>9} {:>14.6e} {:>14.6e}",
                    h.iteration,
                    h.evals,
                    h.best,
                    h.mean
                );
            }
        }
    }
    Ok(())
}

/// A solver whose parameters come from a TOML file (unknown keys are errors).
fn solver_from_params(
    alg: Algorithm,
    path: &std::path::Path,
) -> anyhow::Result<Box<dyn Solver + Send>> {
    let text =
        std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let err = |e: toml::de::Error| anyhow::anyhow!("{}: {e}", path.display());
    Ok(match alg {
        Algorithm::Pso => Box::new(Pso::new(toml::from_str(&text).map_err(err)?)),
        Algorithm::De => Box::new(De::new(toml::from_str(&text).map_err(err)?)),
        Algorithm::Fa => Box::new(Fa::new(toml::from_str(&text).map_err(err)?)),
        Algorithm::Bbo => Box::new(Bbo::new(toml::from_str(&text).map_err(err)?)),
        Algorithm::Ga => Box::new(Ga::new(toml::from_str(&text).map_err(err)?)),
        Algorithm::Lshade => Box::new(Lshade::new(toml::from_str(&text).map_err(err)?)),
    })
}
