//! `armsp env …`: the environment model made checkable by others.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use clap::Subcommand;
use serde::Serialize;

use armsp_environment::current::{CurrentModel, CurrentSampler, Vortex};
use armsp_environment::map::CellClass;
use armsp_environment::map::chart::{Chart, ClassifyConfig, classify};
use armsp_environment::network::{self, Network};
use armsp_environment::seeding::derive_seed;
use armsp_environment::{Environment, MapSource, builtin};
use armsp_viz::{Anchor, Color};

use super::ConfigArgs;
use crate::outputs::gray_png;
use crate::outputs::{OutDir, Pictures};
use crate::render::{self, MapView};
use crate::scenarios::ScenarioSource;

#[derive(Debug, Subcommand)]
pub enum EnvCommand {
    /// Classify a chart by k-means on colour: an 8-bit greyscale PNG of the chart's size
    /// (0 coast, 255 open water, uncertain round(value × 255)).
    Classify {
        /// Chart image (PNG/JPEG with an optional JSON sidecar), or a built-in chart name.
        #[arg(long, value_name = "FILE")]
        chart: String,
        /// Output directory: classified.png.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Number of colour clusters.
        #[arg(long, default_value_t = ClassifyConfig::default().clusters)]
        clusters: usize,
        /// Metres per pixel when the chart has no sidecar.
        #[arg(long)]
        cell_m: Option<f64>,
    },
    /// The analytic current at a time and layer depth, as JSON on a regular grid.
    Current {
        #[command(flatten)]
        world: WorldArgs,
        /// Mission time, seconds.
        #[arg(long, default_value_t = 0.0)]
        time: f64,
        /// Depth, metres: a layer's for the vortex field (layers are evenly spaced over
        /// [0, current.depth_max_m]), any in that range for an ocean model's.
        #[arg(long, default_value_t = 0.0)]
        depth: f64,
        /// Grid spacing of the samples, metres.
        #[arg(long, default_value_t = 100.0)]
        step: f64,
        /// The true field (an ocean model's forecast plus its perturbation, or the truth file)
        /// instead of the sensed one; the same field for the vortex source.
        #[arg(long)]
        truth: bool,
        /// Output directory: current.json.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Generate a waypoint/task network file (SPEC §6).
    Network {
        #[command(flatten)]
        config: ConfigArgs,
        /// Output directory: network.json.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Draw the map, current, obstacles and network.
    Render {
        #[command(flatten)]
        world: WorldArgs,
        /// Draw this network file instead of a generated one.
        #[arg(long, value_name = "FILE")]
        network: Option<PathBuf>,
        /// Mission time of the current and obstacles, seconds.
        #[arg(long, default_value_t = 0.0)]
        time: f64,
        /// Depth of the current drawn, metres.
        #[arg(long, default_value_t = 0.0)]
        depth: f64,
        /// Draw the true current instead of the sensed one (they differ for an ocean model's).
        #[arg(long)]
        truth: bool,
        /// Background: the chart's own colours or the classified map.
        #[arg(long, value_enum, default_value_t = Background::Chart)]
        background: Background,
        /// Output directory: the picture render.png.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Picture format: png or svg.
        #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
        pictures: Pictures,
    },
    /// The obstacles' true tracks (centre, radius and uncertainty over time), as JSON.
    Obstacles {
        #[command(flatten)]
        world: WorldArgs,
        /// Sampling interval of the tracks, seconds.
        #[arg(long, default_value_t = 10.0)]
        step: f64,
        /// Last time sampled, seconds (default: the obstacles' horizon).
        #[arg(long)]
        until: Option<f64>,
        /// Output directory: obstacles.json.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Check a network file, against the configured map too.
    Validate {
        #[command(flatten)]
        config: ConfigArgs,
        /// The network file (JSON or TOML).
        #[arg(long, value_name = "FILE")]
        network: PathBuf,
    },
}

/// The world an `env` command exports: a mission configuration (the default) or an ORPP
/// scenario of `armsp orpp`, so that a leg's world can be checked with other tools.
#[derive(Debug, Clone, clap::Args)]
pub struct WorldArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// An ORPP scenario instead of a mission configuration: 1–4 (the built-in ones of
    /// `armsp orpp --scenario`) or a scenario file; with `--seed` as `armsp orpp`'s (default 1).
    #[arg(long, value_name = "N|FILE", conflicts_with = "config")]
    scenario: Option<String>,
}

/// A loaded world: its map, true current and obstacles, and what else its source has.
struct EnvWorld {
    map: armsp_environment::map::TerrainMap,
    current: CurrentModel,
    obstacles: armsp_environment::obstacles::ObstacleField,
    seed: u64,
    /// The network (mission worlds).
    network: Option<Network>,
    /// The chart backdrop of the map, when it has one.
    chart: Option<Chart>,
    /// A scenario's leg, start and target.
    leg: Option<(armsp_environment::Vec3, armsp_environment::Vec3)>,
    /// Peak current speed of the world (colour scale), m/s.
    max_speed: f64,
    /// Depth of the deepest layer, metres.
    depth_max: f64,
    /// What the world is, for titles and messages.
    source: String,
}

impl WorldArgs {
    /// The map and the true current only, with the world's seed: what `env current` needs (a
    /// mission configuration's network and obstacles are not built, nor can they fail it).
    fn load_current(
        &self,
    ) -> anyhow::Result<(armsp_environment::map::TerrainMap, CurrentModel, u64)> {
        if self.scenario.is_some() {
            let w = self.load(false)?;
            return Ok((w.map, w.current, w.seed));
        }
        let (cfg, dir) = self.config.load()?;
        let map = cfg.map.load(cfg.seed, dir.as_deref())?;
        let current = CurrentModel::build(
            &cfg.current,
            &map,
            derive_seed(cfg.seed, "current", 0),
            dir.as_deref(),
        )?;
        Ok((map, current, cfg.seed))
    }

    /// The whole world; `want_chart` opens the chart image for a backdrop.
    fn load(&self, want_chart: bool) -> anyhow::Result<EnvWorld> {
        let Some(sc) = &self.scenario else {
            let (cfg, dir) = self.config.load()?;
            let env = Environment::build(&cfg.environment(), cfg.seed, dir.as_deref())?;
            let chart = match (want_chart, cfg.map.source) {
                (true, MapSource::Chart) => Some(cfg.map.open_chart(dir.as_deref())?),
                _ => None,
            };
            let max_speed = env.current.nominal_peak_mps();
            return Ok(EnvWorld {
                source: env.map.source().to_string(),
                map: env.map,
                current: env.current,
                obstacles: env.obstacles,
                seed: cfg.seed,
                network: Some(env.network),
                chart,
                leg: None,
                max_speed,
                depth_max: cfg.current.depth_max_m,
            });
        };
        let src = match sc.parse::<usize>() {
            Ok(n) => ScenarioSource::Builtin(n),
            Err(_) => ScenarioSource::File(Path::new(sc)),
        };
        let (file, origin) = crate::scenarios::load(src)?;
        let seed = self.config.seed.unwrap_or(1);
        let w = armsp_orpp::scenario::ScenarioWorld::build(&file, seed)
            .with_context(|| origin.clone())?;
        let chart = if want_chart && file.scenario.coast {
            Some(builtin::chart(&file.scenario.chart)?)
        } else {
            None
        };
        Ok(EnvWorld {
            source: if src.is_builtin() {
                file.scenario.name.clone()
            } else {
                format!("{origin}: {}", file.scenario.name)
            },
            max_speed: w.current.nominal_peak_mps(),
            depth_max: file.current.depth_max_m,
            map: w.map,
            current: w.current,
            obstacles: w.obstacles,
            seed,
            network: None,
            chart,
            leg: Some((w.start, w.target)),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Background {
    /// The chart image (classified map for synthetic sources).
    Chart,
    /// The classified map.
    Classified,
}

pub fn run(cmd: EnvCommand) -> anyhow::Result<()> {
    match cmd {
        EnvCommand::Classify {
            chart,
            out,
            clusters,
            cell_m,
        } => classify_cmd(&chart, &out, clusters, cell_m),
        EnvCommand::Current {
            world,
            time,
            depth,
            step,
            truth,
            out,
        } => current_cmd(
            &world,
            RenderAt {
                t: time,
                depth,
                truth,
            },
            step,
            &out,
        ),
        EnvCommand::Obstacles {
            world,
            step,
            until,
            out,
        } => obstacles_cmd(&world, step, until, &out),
        EnvCommand::Network { config, out } => network_cmd(&config, &out),
        EnvCommand::Render {
            world,
            network,
            time,
            depth,
            truth,
            background,
            out,
            pictures,
        } => render_cmd(
            &world,
            network.as_deref(),
            RenderAt {
                t: time,
                depth,
                truth,
            },
            background,
            &out,
            pictures,
        ),
        EnvCommand::Validate { config, network } => validate_cmd(&config, &network),
    }
}

fn open_chart(name: &str) -> anyhow::Result<Chart> {
    // `builtin:` always means a built-in chart: an unknown name lists the built-in ones.
    if name.starts_with("builtin:") || (builtin::is_builtin(name) && !Path::new(name).exists()) {
        Ok(builtin::chart(name)?)
    } else {
        Ok(Chart::open(Path::new(name))?)
    }
}

fn classify_cmd(
    chart: &str,
    out: &Path,
    clusters: usize,
    cell_m: Option<f64>,
) -> anyhow::Result<()> {
    if let Some(c) = cell_m {
        if !(c.is_finite() && c > 0.0) {
            bail!("--cell-m {c}: must be a positive number of metres per pixel");
        }
    }
    let dir = OutDir::prepare(out)?;
    let chart = open_chart(chart)?;
    let cfg = ClassifyConfig {
        clusters,
        ..ClassifyConfig::default()
    };
    let c = classify(
        &chart,
        &cfg,
        cell_m.or(chart.metres_per_pixel()).or(Some(1.0)),
    )?;
    let (w, h) = (c.map.nx(), c.map.ny());
    let mut grey = vec![0u8; w * h];
    for row in 0..h {
        for col in 0..w {
            let v = c.map.cell_value(col, h - 1 - row);
            grey[row * w + col] = (f64::from(v) * 255.0).round().clamp(0.0, 255.0) as u8;
        }
    }
    dir.write("classified.png", &gray_png(w, h, &grey)?)?;
    let d = dir.commit()?;
    outln!(
        "{}: {w} × {h} px → {}",
        chart.name,
        d.join("classified.png").display()
    );
    for k in &c.clusters {
        outln!(
            "  cluster ({:>3.0}, {:>3.0}, {:>3.0})  {:>6.2} %  {:<9} value {:.3}",
            k.centroid[0],
            k.centroid[1],
            k.centroid[2],
            k.fraction * 100.0,
            k.class,
            k.value
        );
    }
    let n = (w * h) as f64;
    outln!(
        "  coast {:.2} %, uncertain {:.2} %, water {:.2} %",
        100.0 * c.map.count(CellClass::Coast) as f64 / n,
        100.0 * c.map.count(CellClass::Uncertain) as f64 / n,
        100.0 * c.map.count(CellClass::Water) as f64 / n
    );
    Ok(())
}

#[derive(Serialize)]
struct GridSpec {
    x0: f64,
    y0: f64,
    dx: f64,
    dy: f64,
    nx: usize,
    ny: usize,
}

#[derive(Serialize)]
struct CurrentExport<'a> {
    t_s: f64,
    depth_m: f64,
    seed: u64,
    update_step: u64,
    /// `lamb` or `netcdf`.
    source: &'static str,
    /// `sensed` or `true`.
    field: &'static str,
    /// The ocean model's file and variables, if any.
    gridded: Option<&'a str>,
    vertical_gamma: f64,
    formula: &'static str,
    vortices: &'a [Vortex],
    grid: GridSpec,
    u: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
}

/// `x` as a person would write it: plain between 1e-4 and 1e9, in exponent notation outside.
fn readable(x: f64) -> String {
    if x == 0.0 || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

/// Most samples `armsp env current` writes (three numbers each; about 60 MB of JSON).
const MAX_CURRENT_SAMPLES: usize = 1_000_000;

fn current_cmd(args: &WorldArgs, at: RenderAt, step: f64, out: &Path) -> anyhow::Result<()> {
    let RenderAt { t, depth, truth } = at;
    if !(t.is_finite() && t >= 0.0) {
        bail!("--time {t}: must be a non-negative number of seconds");
    }
    if !(step.is_finite() && step > 0.0) {
        bail!("--step {step}: must be positive");
    }
    let outdir = OutDir::prepare(out)?;
    let (map, model, seed) = args.load_current()?;
    let (map, model) = (&map, &model);
    let snap = if truth {
        model.truth(t)
    } else {
        model.snapshot(t)
    };
    let gridded = model.forecast().is_some();
    // The vortex field is exported per layer (exactly the analytic sum); an ocean model's at
    // any depth of the current's range.
    let layer = if gridded {
        let depth_max = model.config().depth_max_m;
        if !(depth.is_finite() && (0.0..=depth_max).contains(&depth)) {
            bail!("--depth {depth}: must be within [0, {depth_max}] m (current.depth_max_m)");
        }
        None
    } else {
        let Some(layer) = snap.layer_index(depth) else {
            let depths: Vec<String> = snap.depths.iter().map(|d| format!("{d}")).collect();
            bail!(
                "--depth {depth} is not a layer depth (layers at {} m)",
                depths.join(", ")
            );
        };
        Some(layer)
    };
    // Bounded before anything is allocated (a tiny step would ask for petabytes).
    let (nxf, nyf) = (
        (map.width_m() / step).floor() + 1.0,
        (map.height_m() / step).floor() + 1.0,
    );
    if nxf * nyf > MAX_CURRENT_SAMPLES as f64 {
        let least = (map.width_m() * map.height_m() / MAX_CURRENT_SAMPLES as f64).sqrt();
        bail!(
            "--step {}: {} × {} samples over the {:.0} × {:.0} m map; at most \
             {MAX_CURRENT_SAMPLES} (a step of about {:.1} m or more)",
            readable(step),
            readable(nxf),
            readable(nyf),
            map.width_m(),
            map.height_m(),
            (least * 10.0).ceil() / 10.0
        );
    }
    let (nx, ny) = (nxf as usize, nyf as usize);
    let (mut u, mut v, mut w) = (
        Vec::with_capacity(nx * ny),
        Vec::with_capacity(nx * ny),
        Vec::with_capacity(nx * ny),
    );
    for iy in 0..ny {
        for ix in 0..nx {
            let (x, y) = (ix as f64 * step, iy as f64 * step);
            let s = match layer {
                Some(k) => snap.layer_velocity3(k, x, y),
                None => {
                    let c = snap.velocity(&armsp_environment::Vec3::new(x, y, depth));
                    [c.x, c.y, c.z]
                }
            };
            u.push(s[0]);
            v.push(s[1]);
            w.push(s[2]);
        }
    }
    let vortices: &[Vortex] = match layer {
        Some(k) => &snap.layers[k],
        // Depth-interpolated vortices have no single list: the bracketing layer above's.
        None => &snap.layers[snap.depth_bracket(depth).0],
    };
    let export = CurrentExport {
        t_s: t,
        depth_m: depth,
        seed,
        update_step: snap.step,
        source: if gridded { "netcdf" } else { "lamb" },
        field: if truth { "true" } else { "sensed" },
        gridded: snap.gridded.as_ref().map(|g| g.field.name()),
        vertical_gamma: snap.gamma,
        formula: if gridded {
            "the ocean model's field (bilinear in the plane, linear in depth, frozen at the update's time, linearly interpolated between the file's times) plus, for the true field, the vortices: u = -S (y - y0) / (2 pi r^2) (1 - exp(-r^2/l^2)); v = S (x - x0) / (2 pi r^2) (1 - exp(-r^2/l^2)); w = gamma S / (2 pi l^2) exp(-r^2 / (2 l^2)), linear in depth between the layers"
        } else {
            "u = -S (y - y0) / (2 pi r^2) (1 - exp(-r^2/l^2)); v = S (x - x0) / (2 pi r^2) (1 - exp(-r^2/l^2)); w = gamma S / (2 pi l^2) exp(-r^2 / (2 l^2)); summed over vortices (S = strength, l = radius_m)"
        },
        vortices,
        grid: GridSpec {
            x0: 0.0,
            y0: 0.0,
            dx: step,
            dy: step,
            nx,
            ny,
        },
        u,
        v,
        w,
    };
    outdir.write(
        "current.json",
        serde_json::to_string_pretty(&export)?.as_bytes(),
    )?;
    let d = outdir.commit()?;
    let what = match &snap.gridded {
        Some(g) if vortices.is_empty() => g.field.name().to_string(),
        Some(g) => format!("{} plus {} vortices", g.field.name(), vortices.len()),
        None => format!("{} vortices", vortices.len()),
    };
    outln!(
        "{} current at t = {t} s (update step {}), depth {depth} m: {what}, {nx} × {ny} samples → {}",
        if truth { "true" } else { "sensed" },
        snap.step,
        d.join("current.json").display()
    );
    Ok(())
}

fn network_cmd(args: &ConfigArgs, out: &Path) -> anyhow::Result<()> {
    let (cfg, dir) = args.load()?;
    let outdir = OutDir::prepare(out)?;
    let map = cfg.map.load(cfg.seed, dir.as_deref())?;
    let net = network::generate(&cfg.network, &map, derive_seed(cfg.seed, "network", 0))?;
    outdir.write("network.json", net.to_json().as_bytes())?;
    let d = outdir.commit()?;
    outln!(
        "network: {} waypoints, {} edges, {} tasks, start {} → destination {}, budget {} s, shortest route {:.0} s → {}",
        net.node_count(),
        net.edges().len(),
        net.task_count(),
        net.node(net.start).id,
        net.node(net.destination).id,
        net.budget_s,
        net.shortest_route_time(),
        d.join("network.json").display()
    );
    Ok(())
}

/// The moment and layer `armsp env render` draws.
struct RenderAt {
    t: f64,
    depth: f64,
    /// The true field rather than the sensed one.
    truth: bool,
}

fn render_cmd(
    args: &WorldArgs,
    network_file: Option<&Path>,
    at: RenderAt,
    bg: Background,
    out: &Path,
    pictures: Pictures,
) -> anyhow::Result<()> {
    let RenderAt { t, depth, truth } = at;
    if !(t.is_finite() && t >= 0.0) {
        bail!("--time {t}: must be a non-negative number of seconds");
    }
    if pictures == Pictures::None {
        bail!("--pictures none: `armsp env render` writes only a picture (png or svg)");
    }
    let outdir = OutDir::with_pictures(out, pictures)?;
    let world = args.load(bg == Background::Chart)?;
    let depth_max = world.depth_max;
    if !(depth.is_finite() && (0.0..=depth_max).contains(&depth)) {
        bail!("--depth {depth}: must be within [0, {depth_max}] m (current.depth_max_m)");
    }
    let net = match network_file {
        Some(p) => {
            let n = Network::read(p)?;
            n.check_on_map(&world.map, &world.map.coast_mask(0.0))
                .with_context(|| format!("{} on the configured map", p.display()))?;
            Some(n)
        }
        None => world.network.clone(),
    };
    let (mut fig, view) = MapView::figure(&world.map, 900.0);
    let raster = match &world.chart {
        Some(chart) => render::chart_raster(chart, &world.map),
        None => render::classified_raster(&world.map),
    };
    render::draw_map(&mut fig, &view, raster, 0.35);
    let snap = Arc::new(if truth {
        world.current.truth(t)
    } else {
        world.current.snapshot(t)
    });
    let max = world.max_speed.max(1e-9);
    render::draw_current(
        &mut fig,
        &view,
        Some(&world.map),
        snap.as_ref() as &dyn CurrentSampler,
        depth,
        30,
        max,
    );
    if let Some(net) = &net {
        render::draw_network(&mut fig, &view, net);
    }
    if let Some((a, b)) = world.leg {
        render::mark_start_destination(&mut fig, &view, a, b);
    }
    let states = world.obstacles.true_states(t);
    render::draw_obstacle_states(&mut fig, &view, &states, render::OBSTACLE);
    render::scale_bar(&mut fig, &view);
    let what = match &net {
        Some(n) => format!("{} waypoints, {} tasks", n.node_count(), n.task_count()),
        None => "one leg".to_string(),
    };
    // An ocean model's field is sensed (the forecast) or true (forecast plus perturbation).
    let field = match (world.current.forecast().is_some(), truth) {
        (false, _) => "",
        (true, false) => ", forecast (sensed)",
        (true, true) => ", true current",
    };
    let title = format!(
        "{}  |  seed {}  |  t = {t:.0} s, depth {depth:.0} m{field}  |  {what}, {} obstacles",
        world.source,
        world.seed,
        states.len()
    );
    fig.text(view.left, 24.0, title, 11.0, render::INK, Anchor::Start);
    render::colour_bar(
        &mut fig,
        view.left + view.w + 20.0,
        view.top + 20.0,
        200.0,
        max,
        "current m/s",
    );
    let network_items: &[(&str, Color, bool)] = if net.is_some() {
        &[
            ("edge", Color::rgb(90, 90, 110), false),
            ("tasked edge", render::TASK, false),
        ]
    } else {
        &[]
    };
    let mut items = network_items.to_vec();
    items.extend([
        ("obstacle", render::OBSTACLE, false),
        ("boundary r + 2σ", render::OBSTACLE, true),
    ]);
    render::legend(&mut fig, &view, view.top + 270.0, &items);

    let name = outdir.figure("render", || fig)?.unwrap_or_default();
    let d = outdir.commit()?;
    outln!("picture → {}", d.join(name).display());
    Ok(())
}

#[derive(Serialize)]
struct TrackPoint {
    t_s: f64,
    x: f64,
    y: f64,
    z: f64,
    sigma_m: f64,
}

#[derive(Serialize)]
struct ObstacleTrack {
    id: usize,
    kind: armsp_environment::obstacles::ObstacleKind,
    radius_m: f64,
    track: Vec<TrackPoint>,
}

#[derive(Serialize)]
struct ObstaclesExport {
    world: String,
    seed: u64,
    /// Positions are true centres in the map's frame (metres, `z` depth positive down),
    /// linear between the samples' times as the model's own tracks are between their steps.
    step_s: f64,
    obstacles: Vec<ObstacleTrack>,
}

/// Most track points `armsp env obstacles` writes.
const MAX_TRACK_POINTS: f64 = 2_000_000.0;

fn obstacles_cmd(
    args: &WorldArgs,
    step: f64,
    until: Option<f64>,
    out: &Path,
) -> anyhow::Result<()> {
    if !(step.is_finite() && step > 0.0) {
        bail!("--step {step}: must be a positive number of seconds");
    }
    if let Some(u) = until {
        if !(u.is_finite() && u >= 0.0) {
            bail!("--until {u}: must be a non-negative number of seconds");
        }
    }
    let outdir = OutDir::prepare(out)?;
    let world = args.load(false)?;
    let field = &world.obstacles;
    let until = until.unwrap_or(field.config().horizon_s);
    let n = (until / step).floor() + 1.0;
    if n * field.len() as f64 > MAX_TRACK_POINTS {
        bail!(
            "--step {step} over {until} s: {} track points for {} obstacles; at most {MAX_TRACK_POINTS} (a longer --step or a shorter --until)",
            readable(n),
            field.len()
        );
    }
    let n = n as usize;
    let obstacles = field
        .obstacles()
        .iter()
        .map(|o| ObstacleTrack {
            id: o.id,
            kind: o.kind,
            radius_m: o.radius_m,
            track: (0..n)
                .map(|k| {
                    let t = k as f64 * step;
                    let s = field.true_state(o.id, t);
                    TrackPoint {
                        t_s: t,
                        x: s.centre.x,
                        y: s.centre.y,
                        z: s.centre.z,
                        sigma_m: s.sigma_m,
                    }
                })
                .collect(),
        })
        .collect();
    let export = ObstaclesExport {
        world: world.source.clone(),
        seed: world.seed,
        step_s: step,
        obstacles,
    };
    outdir.write(
        "obstacles.json",
        serde_json::to_string_pretty(&export)?.as_bytes(),
    )?;
    let d = outdir.commit()?;
    outln!(
        "{}: {} obstacles, tracks every {step} s to {until} s → {}",
        world.source,
        field.len(),
        d.join("obstacles.json").display()
    );
    Ok(())
}

fn validate_cmd(args: &ConfigArgs, path: &Path) -> anyhow::Result<()> {
    let (cfg, dir) = args.load()?;
    let net = Network::read(path)?;
    let map = cfg.map.load(cfg.seed, dir.as_deref())?;
    net.check_on_map(&map, &map.coast_mask(0.0))
        .with_context(|| format!("{} on map {}", path.display(), map.source()))?;
    net.check_mission()
        .with_context(|| path.display().to_string())?;
    outln!(
        "{}: valid — {} waypoints, {} edges, {} tasks; on water of {}; shortest start→destination {:.1} s within budget {} s",
        path.display(),
        net.node_count(),
        net.active_edges().count(),
        net.task_count(),
        map.source(),
        net.shortest_route_time(),
        net.budget_s
    );
    Ok(())
}
