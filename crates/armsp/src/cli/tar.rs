//! `armsp tar`: task-assign/routing on a network file.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::Serialize;

use armsp_environment::network::{Format, Network};
use armsp_tar::{Algorithm, Decoder, ObjectiveKind, Planner, TarConfig, TarResult};
use armsp_viz::{Anchor, Color, Stroke};

use crate::outputs::{OutDir, Pictures};
use crate::progress::Progress;
use crate::render::{self, MapView};

/// Which algorithms to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AlgorithmArg {
    /// Ant colony optimisation.
    Aco,
    /// Genetic algorithm.
    Ga,
    /// Biogeography-based optimisation.
    Bbo,
    /// Particle swarm optimisation.
    Pso,
    /// Differential evolution (the TAR of thesis §5.5.2; not in `all`).
    De,
    /// The exact MILP reference (max-weight; needs a build with the `exact` feature; never
    /// part of `all`, because a proof can take minutes).
    Exact,
    /// The four metaheuristics of the thesis.
    All,
}

/// Objective names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// Thesis eq. (3-5).
    Thesis,
    /// Orienteering: most weight within budget, then least time.
    MaxWeight,
}

/// Decoder names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DecoderArg {
    /// Highest unvisited neighbour (dead ends are infeasible).
    Thesis,
    /// Only moves that keep the destination reachable within budget.
    BudgetAware,
}

/// TAR presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TarPresetArg {
    /// The configuration's settings (by default this project's: budget-aware decoder, route
    /// improvement, the shortest route seeded).
    Ours,
    /// The thesis as written (§3.4–3.5).
    Thesis,
}

/// Arguments of `armsp tar`.
#[derive(Debug, Clone, clap::Args)]
pub struct TarArgs {
    /// Network file (SPEC §6, JSON or TOML).
    #[arg(long, value_name = "FILE")]
    network: PathBuf,
    /// Algorithm(s).
    #[arg(long, value_enum, default_value_t = AlgorithmArg::All)]
    algorithm: AlgorithmArg,
    /// Objective (default: the config's, thesis unless set).
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    /// Decoder (default: the config's, budget-aware unless set).
    #[arg(long, value_enum)]
    decoder: Option<DecoderArg>,
    /// The thesis as written (`TarConfig::thesis_as_written`: its decoder, no route
    /// improvement, random populations, its GA, BBO and ACO settings), replacing the
    /// config's `[tar]` but for its objective and iterations; `--objective` and `--decoder`
    /// still apply after it.
    #[arg(long, value_enum, value_name = "PRESET")]
    preset: Option<TarPresetArg>,
    /// Switch the route-improvement step off (the thesis as written).
    #[arg(long)]
    no_improve: bool,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// TOML config whose `[tar]` table sets the planner (other tables are ignored here).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Print a JSON array of results (SPEC §6).
    #[arg(long)]
    json: bool,
    /// Output directory: tar.json (the results of --json) and the picture tar.png (the
    /// routes drawn on the network).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Pictures in --out: png, svg or none.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

/// One result object, exactly as SPEC §6 shows.
#[derive(Debug, Serialize)]
pub struct ResultJson {
    algorithm: String,
    route: Vec<i64>,
    route_time_s: f64,
    weight: f64,
    tasks_completed: usize,
    cost: f64,
    violation: f64,
    cpu_s: f64,
    seed: u64,
    /// For an OPLib/TSPLIB instance: the route's cost in the instance's own integer metric
    /// (the sum of its TSPLIB distances), to compare with `COST_LIMIT` and published tours.
    #[serde(skip_serializing_if = "Option::is_none")]
    instance_cost: Option<i64>,
}

impl ResultJson {
    /// The SPEC §6 object of a result (route as node ids).
    pub fn of(net: &Network, r: &TarResult) -> ResultJson {
        ResultJson {
            algorithm: r.algorithm.clone(),
            route: r.route.iter().map(|&v| net.node(v).id).collect(),
            route_time_s: r.metrics.time_s,
            weight: r.metrics.weight,
            tasks_completed: r.metrics.tasks_completed,
            cost: r.cost,
            violation: r.violation,
            cpu_s: r.cpu_s,
            seed: r.seed,
            instance_cost: None,
        }
    }

    /// [`of`](Self::of), with the instance's own cost when the network was read from `format`.
    pub fn of_format(net: &Network, r: &TarResult, format: Format) -> ResultJson {
        let mut j = Self::of(net, r);
        if format == Format::Oplib {
            let cost: f64 = r
                .route
                .windows(2)
                .filter_map(|w| net.edge_between(w[0], w[1]))
                .map(|k| net.edge(k).distance_m)
                .sum();
            j.instance_cost = Some(cost.round() as i64);
        }
        j
    }
}

fn load_tar_config(path: Option<&Path>) -> anyhow::Result<TarConfig> {
    let Some(p) = path else {
        return Ok(TarConfig::default());
    };
    let cfg = crate::ArmspConfig::load(p)?.0;
    Ok(cfg.tar)
}

pub fn run(a: TarArgs) -> anyhow::Result<()> {
    let pool = super::run::pool(a.threads)?;
    pool.install(|| run_in_pool(a))
}

fn run_in_pool(a: TarArgs) -> anyhow::Result<()> {
    let (net, format) = Network::read_with_format(&a.network)?;
    let mut cfg = load_tar_config(a.config.as_deref())?;
    if a.preset == Some(TarPresetArg::Thesis) {
        cfg = TarConfig {
            objective: cfg.objective,
            iterations: cfg.iterations,
            parallel: cfg.parallel,
            exact: cfg.exact.clone(),
            ..TarConfig::thesis_as_written()
        };
    }
    if let Some(o) = a.objective {
        cfg.objective.kind = match o {
            ObjectiveArg::Thesis => ObjectiveKind::Thesis,
            ObjectiveArg::MaxWeight => ObjectiveKind::MaxWeight,
        };
    }
    if let Some(d) = a.decoder {
        cfg.decoder = match d {
            DecoderArg::Thesis => Decoder::Thesis,
            DecoderArg::BudgetAware => Decoder::BudgetAware,
        };
    }
    if a.no_improve {
        cfg.improve = false;
    }
    if a.algorithm == AlgorithmArg::Exact && !armsp_tar::EXACT_AVAILABLE {
        anyhow::bail!(
            "--algorithm exact: this build has no exact reference; rebuild with \
             `cargo build --release -p armsp --features exact` (needs CMake, a C++ compiler and libclang)"
        );
    }
    let planner = Planner::new(&net, cfg).with_context(|| a.network.display().to_string())?;
    let out = a
        .out
        .as_deref()
        .map(|d| OutDir::with_pictures(d, a.pictures))
        .transpose()?;
    let algorithms: Vec<Algorithm> = match a.algorithm {
        AlgorithmArg::Aco => vec![Algorithm::Aco],
        AlgorithmArg::Ga => vec![Algorithm::Ga],
        AlgorithmArg::Bbo => vec![Algorithm::Bbo],
        AlgorithmArg::Pso => vec![Algorithm::Pso],
        AlgorithmArg::De => vec![Algorithm::De],
        AlgorithmArg::Exact => vec![Algorithm::Exact],
        AlgorithmArg::All => Algorithm::METAHEURISTICS.to_vec(),
    };
    let progress = if algorithms.len() > 1 {
        Progress::stderr("tar", algorithms.len() as u64, "algorithms")
    } else {
        Progress::hidden()
    };
    let mut results = Vec::new();
    for alg in algorithms {
        results.push(
            planner
                .plan(alg, a.seed)
                .with_context(|| format!("{} on {}", alg.name(), a.network.display()))?,
        );
        progress.inc();
    }
    progress.finish();
    let json: Vec<ResultJson> = results
        .iter()
        .map(|r| ResultJson::of_format(&net, r, format))
        .collect();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        outln!(
            "{}{}: {} waypoints, {} edges, {} tasks, budget {} s, shortest route {:.1} s",
            a.network.display(),
            match format {
                Format::Oplib | Format::Tsiligirides => format!(" ({})", format.name()),
                Format::Json | Format::Toml => String::new(),
            },
            net.node_count(),
            net.active_edges().count(),
            net.task_count(),
            net.budget_s,
            net.shortest_route_time()
        );
        outln!(
            "{:<6} {:>12} {:>10} {:>6} {:>12} {:>9} {:>9}  route",
            "alg",
            "time s",
            "weight",
            "tasks",
            "cost",
            "viol",
            "cpu s"
        );
        for j in &json {
            let route: Vec<String> = j.route.iter().map(|v| v.to_string()).collect();
            outln!(
                "{:<6} {:>12.2} {:>10.3} {:>6} {:>12.5} {:>9.4} {:>9.4}  {}",
                j.algorithm,
                j.route_time_s,
                j.weight,
                j.tasks_completed,
                j.cost,
                j.violation,
                j.cpu_s,
                route.join(" ")
            );
        }
    }
    if let Some(dir) = out {
        let text = serde_json::to_string_pretty(&json)?;
        dir.write("tar.json", text.as_bytes())?;
        dir.figure("tar", || plot(&net, &results))?;
        let d = dir.commit()?;
        if !a.json {
            outln!("outputs → {}", d.display());
        }
    }
    Ok(())
}

/// Route colours: the palette without its orange, which marks tasks.
const ROUTE_COLOURS: [Color; 7] = {
    let p = armsp_viz::plot::PALETTE;
    [p[0], p[1], p[2], p[4], p[5], p[6], p[7]]
};

/// Draws the network and each result's route.
pub fn plot(net: &Network, results: &[TarResult]) -> armsp_viz::Figure {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for n in net.nodes() {
        x0 = x0.min(n.position.x);
        y0 = y0.min(n.position.y);
        x1 = x1.max(n.position.x);
        y1 = y1.max(n.position.y);
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(1e-9);
    let (wm, hm) = ((x1 - x0) + 2.0 * pad, (y1 - y0) + 2.0 * pad);
    let side = 800.0;
    let s = side / wm.max(hm);
    let view = MapView {
        left: 20.0,
        top: 40.0,
        w: wm * s,
        h: hm * s,
        width_m: wm,
        height_m: hm,
    };
    let mut fig = armsp_viz::Figure::new((view.w + 220.0) as usize, (view.h + 60.0) as usize);
    fig.rect(
        view.left,
        view.top,
        view.w,
        view.h,
        Some(Color::rgb(246, 248, 252)),
        Some(Stroke::solid(render::INK, 1.0)),
    );
    // Shift the network into the view's frame.
    let shifted = shift(net, x0 - pad, y0 - pad);
    render::draw_network(&mut fig, &view, &shifted);
    let mut legend = Vec::new();
    for (i, r) in results.iter().enumerate() {
        let c = ROUTE_COLOURS[i % ROUTE_COLOURS.len()];
        let pts: Vec<_> = r.route.iter().map(|&v| shifted.node(v).position).collect();
        let offset = (i as f64 - results.len() as f64 / 2.0) * 1.5;
        let st = Stroke::solid(c.with_alpha(200), 2.5);
        fig.path(
            pts.iter()
                .map(|p| {
                    let (x, y) = view.px(p.x, p.y);
                    (x + offset, y + offset)
                })
                .collect(),
            st,
        );
        legend.push((
            format!(
                "{} w={:.1} T={:.0}s",
                r.algorithm, r.metrics.weight, r.metrics.time_s
            ),
            c,
        ));
    }
    for (i, (label, c)) in legend.iter().enumerate() {
        let y = view.top + 20.0 + i as f64 * 16.0;
        let x = view.left + view.w + 14.0;
        fig.line((x, y - 3.0), (x + 18.0, y - 3.0), Stroke::solid(*c, 3.0));
        fig.text(x + 24.0, y, label.clone(), 9.0, render::INK, Anchor::Start);
    }
    fig.text(
        view.left,
        24.0,
        format!(
            "TAR routes — {} waypoints, {} tasks, budget {} s",
            net.node_count(),
            net.task_count(),
            net.budget_s
        ),
        11.0,
        render::INK,
        Anchor::Start,
    );
    fig
}

fn shift(net: &Network, dx: f64, dy: f64) -> Network {
    let mut f = net.to_file();
    for n in &mut f.nodes {
        n.x -= dx;
        n.y -= dy;
    }
    // Edge lengths were written only where the source gave them, so a shift keeps them.
    Network::from_file(&f).unwrap_or_else(|_| net.clone())
}
