//! `armsp montecarlo` and `armsp merge`.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};

use crate::config::ArmspConfig;
use crate::montecarlo::{self, McMeta, McResult};
use crate::outputs::OutDir;

/// Arguments of `armsp montecarlo`.
#[derive(Debug, Clone, clap::Args)]
pub struct McArgs {
    /// Number of random worlds.
    #[arg(long)]
    runs: usize,
    /// TAR algorithms, comma-separated (aco,ga,bbo,pso; de too).
    #[arg(long, default_value = "aco,ga,bbo,pso", value_delimiter = ',')]
    tar: Vec<String>,
    /// ORPP algorithms, comma-separated (pso,bbo,de,fa).
    #[arg(long, default_value = "pso,bbo,de,fa", value_delimiter = ',')]
    orpp: Vec<String>,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Base configuration (default: chapter-5 Monte Carlo, budget 10800 s).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Output directory (runs.csv, runs.json, summary.md, box plots).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run one slice `I/K` (I from 0 to K−1).
    #[arg(long, value_name = "I/K", conflicts_with = "shards")]
    shard: Option<String>,
    /// Slice count when the index comes from JOB_COMPLETION_INDEX (Kubernetes indexed jobs).
    #[arg(long, value_name = "K")]
    shards: Option<usize>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

/// Arguments of `armsp merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// Shard output directories.
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Merged output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// The default base of the Monte Carlo: thesis §5.5.3 — 30–50 waypoints, 15 tasks, budget
/// 10 800 s on the Hook Passage chart.
pub fn mc_default() -> ArmspConfig {
    let mut c = ArmspConfig::mission_default();
    c.network.budget_s = 10_800.0;
    c
}

fn parse_shard(a: &McArgs) -> anyhow::Result<Option<(usize, usize)>> {
    let parse = |i: &str, k: &str, what: &str| -> anyhow::Result<(usize, usize)> {
        let i: usize = i
            .trim()
            .parse()
            .with_context(|| format!("{what}: shard index `{i}`"))?;
        let k: usize = k
            .trim()
            .parse()
            .with_context(|| format!("{what}: shard count `{k}`"))?;
        if k == 0 || i >= k {
            bail!("{what}: shard {i}/{k} (allowed: I from 0 to K−1, K ≥ 1)");
        }
        Ok((i, k))
    };
    if let Some(s) = &a.shard {
        let (i, k) = s
            .split_once('/')
            .with_context(|| format!("--shard {s}: expected I/K"))?;
        return parse(i, k, "--shard").map(Some);
    }
    if let (Ok(i), Ok(k)) = (
        std::env::var("SLURM_ARRAY_TASK_ID"),
        std::env::var("SLURM_ARRAY_TASK_COUNT"),
    ) {
        return parse(&i, &k, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT").map(Some);
    }
    if let Ok(i) = std::env::var("JOB_COMPLETION_INDEX") {
        let Some(k) = a.shards else {
            bail!("JOB_COMPLETION_INDEX is set: give the slice count with --shards K")
        };
        return parse(&i, &k.to_string(), "JOB_COMPLETION_INDEX/--shards").map(Some);
    }
    if a.shards.is_some() {
        bail!("--shards needs JOB_COMPLETION_INDEX (or use --shard I/K)");
    }
    Ok(None)
}

fn write(out: &Path, res: &McResult) -> anyhow::Result<PathBuf> {
    let dir = OutDir::prepare(out)?;
    dir.write("runs.csv", res.csv().as_bytes())?;
    dir.write("runs.json", serde_json::to_string_pretty(res)?.as_bytes())?;
    dir.write("summary.md", res.summary_md().as_bytes())?;
    for (name, fig) in res.box_plots() {
        dir.figure(&name, &fig)?;
    }
    Ok(dir.commit()?)
}

pub fn run(a: McArgs) -> anyhow::Result<()> {
    if a.runs == 0 {
        bail!("--runs must be at least 1");
    }
    let shard = parse_shard(&a)?;
    let base = match &a.config {
        Some(p) => ArmspConfig::load(p)?.0,
        None => mc_default(),
    };
    let meta = McMeta {
        runs: a.runs,
        seed: a.seed,
        tar: a.tar.clone(),
        orpp: a.orpp.clone(),
        shard,
    };
    if let Some(o) = &a.out {
        // Fail before hours of work if the output cannot be written.
        drop(OutDir::prepare(o)?);
    }
    let pool = super::run::pool(a.threads)?;
    let res = pool.install(|| montecarlo::run(&base, &meta, std::io::stderr().is_terminal()))?;
    outln!("{}", res.summary_md());
    if let Some(o) = &a.out {
        let d = write(o, &res)?;
        outln!("outputs → {}", d.display());
    }
    Ok(())
}

pub fn merge(a: MergeArgs) -> anyhow::Result<()> {
    let mut parts = Vec::new();
    for d in &a.dirs {
        let p = d.join("runs.json");
        let text = std::fs::read_to_string(&p).with_context(|| p.display().to_string())?;
        parts.push(
            serde_json::from_str::<McResult>(&text).with_context(|| p.display().to_string())?,
        );
    }
    let merged = montecarlo::merge(parts)?;
    let d = write(&a.out, &merged)?;
    outln!("{}", merged.summary_md());
    outln!("merged {} shards → {}", a.dirs.len(), d.display());
    Ok(())
}
