//! `armsp run`: one full mission.

use std::path::PathBuf;

use anyhow::Context as _;

use crate::config::ArmspConfig;
use crate::outputs::{OutDir, Pictures};
use crate::runner;

/// Arguments of `armsp run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// TOML configuration (default: the thesis's chapter-5 setting on the Hook Passage chart).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Seed overriding the config's.
    #[arg(long)]
    seed: Option<u64>,
    /// TAR algorithm (aco, ga, bbo, pso, de).
    #[arg(long)]
    tar: Option<String>,
    /// ORPP algorithm (pso, bbo, de, fa).
    #[arg(long)]
    orpp: Option<String>,
    /// Output directory: mission.json, the picture mission.png, mission.geojson,
    /// mission.plan, mission-path.plan, mission.bhv, mission.moos and samples.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Pictures in --out: png, svg or none.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long)]
    threads: Option<usize>,
}

/// Most worker threads a command accepts.
pub const MAX_THREADS: usize = 1024;

/// A rayon pool of `threads` (or the default) workers.
pub fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        // Found by fuzzing: 100 000 threads were being spawned one by one for minutes.
        if !(1..=MAX_THREADS).contains(&n) {
            anyhow::bail!("--threads {n} (allowed: 1 to {MAX_THREADS})");
        }
        b = b.num_threads(n);
    }
    Ok(b.build()?)
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let (mut cfg, dir) = match &a.config {
        Some(p) => {
            let (c, d) = ArmspConfig::load(p)?;
            (c, Some(d))
        }
        None => (ArmspConfig::mission_default(), None),
    };
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    if let Some(t) = &a.tar {
        cfg.mission.tar = t.clone();
    }
    if let Some(o) = &a.orpp {
        cfg.mission.orpp = o.clone();
    }
    let out = a
        .out
        .as_deref()
        .map(|d| OutDir::with_pictures(d, a.pictures))
        .transpose()?;
    let pool = pool(a.threads)?;
    let (prepared, log) = pool.install(|| -> anyhow::Result<_> {
        let p = runner::prepare(cfg, dir.as_deref())?;
        let log = runner::fly(&p)?;
        Ok((p, log))
    })?;
    let s = &log.summary;
    let net = &prepared.env.network;
    outln!(
        "ARMSP mission on {} — seed {}, TAR {}, ORPP {}",
        prepared.env.map.source(),
        log.seed,
        log.tar,
        log.orpp
    );
    outln!(
        "  network: {} waypoints, {} edges, {} tasks; start {} → destination {}; budget {:.0} s",
        net.node_count(),
        net.edges().len(),
        net.task_count(),
        net.node(net.start).id,
        net.node(net.destination).id,
        s.budget_s
    );
    for r in &log.routes {
        let ids: Vec<String> = r.route.iter().map(|v| v.to_string()).collect();
        outln!(
            "  route at {:>6.0} s ({}): {}  [planned {:.0} s, weight {:.1}]",
            r.t_s,
            r.reason,
            ids.join(" "),
            r.planned_time_s,
            r.weight
        );
    }
    for f in &log.faults {
        outln!(
            "  fault: {} — {}",
            f.description,
            match f.leg {
                Some(k) => format!("began during leg {k}"),
                None => "the mission ended before it".to_string(),
            }
        );
    }
    for (k, l) in log.legs.iter().enumerate() {
        outln!(
            "  leg {:>2} {:>3} → {:<3} start {:>6.0} s  actual {:>6.0} s (path {:>6.0} + tasks {:>4.0})  expected {:>6.0} s  re-plans {}{}",
            k,
            l.from,
            l.to,
            l.t_start_s,
            l.actual_time_s,
            l.path_time_s,
            l.task_time_s,
            l.expected_time_s,
            l.execution.replans,
            if !l.execution.feasible {
                "  BLOCKED"
            } else if l.execution.returned.is_some() && l.to != l.from {
                "  TURNED BACK to a neighbour of its target"
            } else if l.execution.returned.is_some() {
                "  TURNED BACK"
            } else {
                ""
            }
        );
    }
    outln!(
        "  {} — residual {:.0} s, route time {:.0} s, weight {:.1}, {} tasks, {} mission re-plans, {} path re-plans, {} collisions",
        if s.success {
            "SUCCESS".to_string()
        } else {
            format!("FAILED ({})", s.failure_message.clone().unwrap_or_default())
        },
        s.residual_time_s,
        s.route_time_s,
        s.weight,
        s.tasks_completed,
        s.mission_replans,
        s.path_replans,
        s.collisions
    );
    outln!(
        "  CPU: TAR {:.3} s, ORPP {:.3} s; Cost_total {:.3}; wall {:.2} s",
        s.cpu_tar_s,
        s.cpu_orpp_s,
        s.cost_total,
        s.wall_s
    );
    if let Some(o) = out {
        runner::write_outputs(&o, &prepared, &log).context("writing the outputs")?;
        let d = o.commit()?;
        outln!("  outputs → {}", d.display());
    }
    Ok(())
}
