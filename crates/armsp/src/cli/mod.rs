//! The `armsp` command line (clap): parsing, dispatch and error reporting.

#![allow(clippy::print_stderr)]

/// `println!` that ends the program quietly when stdout is a closed pipe (`armsp … | head`).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_out(format_args!($($arg)*))
    };
}

mod env;
mod montecarlo;
mod optimize;
mod orpp;
mod reproduce;
mod run;
mod tar;

pub(crate) use orpp::{plot as orpp_plot, reference_time as orpp_reference_time};

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory as _, FromArgMatches as _, Parser, Subcommand};

/// ARMSP-rs: autonomous reactive mission scheduling and path planning for AUVs.
#[derive(Debug, Parser)]
#[command(name = "armsp", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan and simulate one full mission (default: the thesis's chapter-5 setting).
    Run(run::RunArgs),
    /// Inspect and export the environment model: classified chart, current, network, picture.
    #[command(subcommand)]
    Env(env::EnvCommand),
    /// Run one metaheuristic on a test function (for comparisons with other libraries).
    Optimize(optimize::OptimizeArgs),
    /// Task-assign/routing on a network file.
    Tar(tar::TarArgs),
    /// Online path planning of one leg (thesis §4.5 scenarios).
    Orpp(orpp::OrppArgs),
    /// Monte Carlo over random missions for every TAR × ORPP pair (shardable).
    Montecarlo(montecarlo::McArgs),
    /// Merge Monte Carlo shard outputs.
    Merge(montecarlo::MergeArgs),
    /// Rerun the thesis's experiments: figures under the thesis's numbers and a report with
    /// the thesis's values beside ours (chapters 3, 4 and 5).
    Reproduce(reproduce::ReproduceArgs),
    /// Print the default configuration (every key with its default) as TOML.
    Config,
}

/// Options shared by commands that build an environment.
#[derive(Debug, Clone, clap::Args)]
pub struct ConfigArgs {
    /// TOML configuration (the built-in default when absent).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed overriding the config's `seed`.
    #[arg(long)]
    pub seed: Option<u64>,
}

impl ConfigArgs {
    /// The configuration with the seed override applied, and the base directory for paths.
    pub fn load(&self) -> anyhow::Result<(crate::ArmspConfig, Option<PathBuf>)> {
        let (mut cfg, dir) = crate::ArmspConfig::load_or_default(self.config.as_deref())?;
        if let Some(s) = self.seed {
            cfg.seed = s;
        }
        Ok((cfg, dir))
    }
}

/// Runs the command line; errors print as `error: …` with their causes and exit non-zero.
pub fn main() -> ExitCode {
    let cli = match Cli::from_arg_matches(&command().get_matches()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Command::Run(a) => run::run(a),
        Command::Env(c) => env::run(c),
        Command::Optimize(a) => optimize::run(a),
        Command::Tar(a) => tar::run(a),
        Command::Orpp(a) => orpp::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Merge(a) => montecarlo::merge(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Config => print_default_config(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

/// The command line with negative numbers accepted as values everywhere, so that `--step -5`
/// is answered by the flag's own check ("must be positive") or by clap's message about the
/// value, never by "unexpected argument '-5'".
pub fn command() -> clap::Command {
    fn allow(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true).mut_subcommands(allow)
    }
    allow(Cli::command())
}

/// Writes one line to stdout; a closed pipe ends the process with success, as for `head`.
pub fn write_out(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

fn print_default_config() -> anyhow::Result<()> {
    let text = toml::to_string_pretty(&crate::ArmspConfig::mission_default())?;
    outln!(
        "# ARMSP-rs default configuration (`armsp config`): the built-in mission of `armsp run`.\n{text}"
    );
    Ok(())
}
