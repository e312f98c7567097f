//! `armsp montecarlo` and `armsp merge`.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};

use crate::config::ArmspConfig;
use crate::montecarlo::{self, McMeta, McResult};
use crate::outputs::{OutDir, Pictures};
use crate::progress::Progress;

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
    /// Output directory: runs.csv, runs.json, summary.md and the box plots box_*.png.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Pictures in --out: png, svg or none.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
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
    /// Merged output directory (the files of `armsp montecarlo --out`).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Pictures in --out: png, svg or none.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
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
    if let Ok(id) = std::env::var("SLURM_ARRAY_TASK_ID") {
        let var = |name: &str| std::env::var(name).ok();
        return slurm_shard(
            &id,
            var("SLURM_ARRAY_TASK_MIN").as_deref(),
            var("SLURM_ARRAY_TASK_STEP").as_deref(),
            var("SLURM_ARRAY_TASK_COUNT").as_deref(),
        )
        .map(Some);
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

/// The shard `I/K` of a Slurm array task. Slurm numbers tasks as the user wrote the range
/// (`--array=1-4` gives IDs 1…4, `--array=0-9:3` gives 0, 3, 6, 9), so the 0-based index is
/// `(ID − MIN) / STEP` and the count is `SLURM_ARRAY_TASK_COUNT`. A list that is not one
/// arithmetic range (`--array=1,2,7`) has no such index: the error says to pass `--shard`.
fn slurm_shard(
    id: &str,
    min: Option<&str>,
    step: Option<&str>,
    count: Option<&str>,
) -> anyhow::Result<(usize, usize)> {
    let num = |name: &str, v: &str| -> anyhow::Result<usize> {
        v.trim()
            .parse()
            .with_context(|| format!("{name}=`{v}` is not a non-negative integer"))
    };
    let id_n = num("SLURM_ARRAY_TASK_ID", id)?;
    let Some(count) = count else {
        bail!("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not; pass --shard I/K")
    };
    let k = num("SLURM_ARRAY_TASK_COUNT", count)?;
    let min_n = match min {
        Some(m) => num("SLURM_ARRAY_TASK_MIN", m)?,
        None => 0,
    };
    let step_n = match step {
        Some(s) => num("SLURM_ARRAY_TASK_STEP", s)?.max(1),
        None => 1,
    };
    let off = id_n.checked_sub(min_n).with_context(|| {
        format!("SLURM_ARRAY_TASK_ID {id_n} is below SLURM_ARRAY_TASK_MIN {min_n}")
    })?;
    let i = off / step_n;
    if k == 0 || off % step_n != 0 || i >= k {
        bail!(
            "Slurm array task {id_n} (min {min_n}, step {step_n}, count {k}) is not the \
             index of an evenly spaced range; submit with --array=A-B[:S] or pass --shard I/K"
        );
    }
    Ok((i, k))
}

fn write(out: &Path, pictures: Pictures, res: &McResult) -> anyhow::Result<PathBuf> {
    let dir = OutDir::with_pictures(out, pictures)?;
    dir.write("runs.csv", res.csv().as_bytes())?;
    dir.write("legs.csv", res.legs_csv().as_bytes())?;
    dir.write("runs.json", serde_json::to_string_pretty(res)?.as_bytes())?;
    dir.write("summary.md", res.summary_md().as_bytes())?;
    if pictures != Pictures::None {
        for (stem, fig) in res.box_plots() {
            dir.figure(&stem, || fig)?;
        }
    }
    Ok(dir.commit()?)
}

pub fn run(a: McArgs) -> anyhow::Result<()> {
    if a.runs == 0 {
        bail!("--runs must be at least 1");
    }
    let shard = parse_shard(&a)?;
    let (base, base_dir) = match &a.config {
        Some(p) => {
            let (c, d) = ArmspConfig::load(p)?;
            (c, Some(d))
        }
        None => (mc_default(), None),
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
    let progress = Progress::stderr("montecarlo", meta.shard_items(), "missions");
    let res = pool.install(|| montecarlo::run(&base, base_dir.as_deref(), &meta, &progress))?;
    outln!("{}", res.summary_md());
    if let Some(o) = &a.out {
        let d = write(o, a.pictures, &res)?;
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
    let d = write(&a.out, a.pictures, &merged)?;
    outln!("{}", merged.summary_md());
    outln!("merged {} shards → {}", a.dirs.len(), d.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::slurm_shard;

    #[test]
    fn slurm_indices_are_taken_from_the_range_start() {
        // --array=1-4: IDs 1..=4 are shards 0..=3 of 4.
        for id in 1..=4 {
            let s = slurm_shard(&id.to_string(), Some("1"), Some("1"), Some("4")).unwrap();
            assert_eq!(s, (id - 1, 4));
        }
        // --array=0-9:3: IDs 0, 3, 6, 9 are shards 0..=3 of 4.
        for (k, id) in [0, 3, 6, 9].into_iter().enumerate() {
            let s = slurm_shard(&id.to_string(), Some("0"), Some("3"), Some("4")).unwrap();
            assert_eq!(s, (k, 4));
        }
        // Without MIN and STEP (older Slurm or a hand-set environment): 0-based IDs.
        assert_eq!(slurm_shard("2", None, None, Some("3")).unwrap(), (2, 3));
    }

    #[test]
    fn slurm_indices_outside_one_range_are_refused() {
        let msg = |r: anyhow::Result<(usize, usize)>| format!("{:#}", r.unwrap_err());
        // --array=1,2,7: count 3, min 1; ID 7 is no shard index.
        assert!(msg(slurm_shard("7", Some("1"), Some("1"), Some("3"))).contains("--shard I/K"));
        assert!(msg(slurm_shard("4", Some("0"), Some("3"), Some("4"))).contains("evenly spaced"));
        assert!(msg(slurm_shard("0", Some("1"), None, Some("4"))).contains("below"));
        assert!(msg(slurm_shard("x", None, None, Some("4"))).contains("SLURM_ARRAY_TASK_ID"));
        assert!(msg(slurm_shard("1", None, None, None)).contains("SLURM_ARRAY_TASK_COUNT"));
    }
}
