//! Pictures of the environment and of plans laid over it: the map (chart colours or the
//! classified raster), the current, obstacles with their uncertainty circles, the network with
//! tasked edges, paths and routes. Shared by `armsp env render` and the pictures
//! of `armsp tar`, `armsp orpp` and `armsp run` (`--out DIR`).

use std::sync::Arc;

use armsp_environment::Vec3;
use armsp_environment::current::CurrentSampler;
use armsp_environment::map::chart::Chart;
use armsp_environment::map::{CellClass, TerrainMap};
use armsp_environment::network::Network;
use armsp_environment::obstacles::{ObstacleEstimate, ObstacleState};
use armsp_viz::plot::colormap;
use armsp_viz::{Anchor, Color, Figure, Raster, Stroke};

/// Colours of the classified map.
pub const COAST: Color = Color::rgb(196, 176, 134);
/// Uncertain water.
pub const UNCERTAIN: Color = Color::rgb(200, 200, 190);
/// Open water.
pub const WATER: Color = Color::rgb(178, 210, 236);
/// Ink for labels (and the first route of a mission).
pub const INK: Color = Color::rgb(30, 30, 30);
/// Obstacles: grey, a colour neither the current's colour map nor a route uses.
pub const OBSTACLE: Color = Color::rgb(85, 85, 85);
/// Every route a mission re-plans to (one colour: the legend has one entry for them).
pub const REPLANNED: Color = Color::rgb(31, 119, 180);
/// Tasks: tasked edges and waypoints.
pub const TASK: Color = Color::rgb(235, 120, 20);
/// The path the vehicle flew.
pub const EXECUTED: Color = Color::rgb(200, 20, 40);

/// Where a map sits in a figure and how metres map to pixels (north up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapView {
    /// Left edge of the map area, pixels.
    pub left: f64,
    /// Top edge of the map area, pixels.
    pub top: f64,
    /// Width of the map area, pixels.
    pub w: f64,
    /// Height of the map area, pixels.
    pub h: f64,
    /// Map width, metres.
    pub width_m: f64,
    /// Map height, metres.
    pub height_m: f64,
}

impl MapView {
    /// A view of `map` whose longer side is `side_px` pixels, at `(left, top)`.
    pub fn new(map: &TerrainMap, side_px: f64, left: f64, top: f64) -> MapView {
        let (wm, hm) = (map.width_m(), map.height_m());
        let s = side_px / wm.max(hm);
        MapView {
            left,
            top,
            w: wm * s,
            h: hm * s,
            width_m: wm,
            height_m: hm,
        }
    }

    /// Pixel position of local point `(x, y)` metres.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + x / self.width_m * self.w,
            self.top + (1.0 - y / self.height_m) * self.h,
        )
    }

    /// Pixels per metre.
    pub fn scale(&self) -> f64 {
        self.w / self.width_m
    }

    /// A figure with room around the map for a title, legend and colour bar.
    pub fn figure(map: &TerrainMap, side_px: f64) -> (Figure, MapView) {
        let view = MapView::new(map, side_px, 20.0, 40.0);
        let fig = Figure::new((view.w + 200.0) as usize, (view.h + 70.0) as usize);
        (fig, view)
    }
}

/// The classified map as a raster (north at the top).
pub fn classified_raster(map: &TerrainMap) -> Raster {
    let (nx, ny) = (map.nx(), map.ny());
    let mut rgba = Vec::with_capacity(nx * ny * 4);
    for row in 0..ny {
        let iy = ny - 1 - row;
        for ix in 0..nx {
            let v = map.cell_value(ix, iy);
            let c = match CellClass::of(v) {
                CellClass::Coast => COAST,
                CellClass::Water => WATER,
                CellClass::Uncertain => UNCERTAIN,
            };
            rgba.extend_from_slice(&[c.r, c.g, c.b, 255]);
        }
    }
    Raster {
        width: nx,
        height: ny,
        rgba,
    }
}

/// The chart image cut to `map`'s window (the map's origin and size in the chart's frame).
pub fn chart_raster(chart: &Chart, map: &TerrainMap) -> Raster {
    let c = map.cell_m();
    let (ox, oy) = map.origin_m();
    let col0 = (ox / c).round() as usize;
    let row_bottom = (oy / c).round() as usize;
    let (nx, ny) = (map.nx().min(chart.width), map.ny().min(chart.height));
    let row0 = chart.height.saturating_sub(row_bottom + ny);
    let mut rgba = Vec::with_capacity(nx * ny * 4);
    for row in row0..row0 + ny {
        for col in col0..col0 + nx {
            let p = chart.pixel(col.min(chart.width - 1), row.min(chart.height - 1));
            rgba.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
    }
    Raster {
        width: nx,
        height: ny,
        rgba,
    }
}

/// Draws the map background, washed out by `wash` (0 = as is, 1 = white) so that overlays
/// stand out.
pub fn draw_map(fig: &mut Figure, view: &MapView, raster: Raster, wash: f64) {
    fig.image(view.left, view.top, view.w, view.h, Arc::new(raster));
    if wash > 0.0 {
        let a = (wash.clamp(0.0, 1.0) * 255.0) as u8;
        fig.rect(
            view.left,
            view.top,
            view.w,
            view.h,
            Some(Color::rgba(255, 255, 255, a)),
            None,
        );
    }
    fig.rect(
        view.left,
        view.top,
        view.w,
        view.h,
        None,
        Some(Stroke::solid(INK, 1.0)),
    );
}

/// Draws current arrows on an `n × n` lattice at depth `z` (none over coast cells of `map`),
/// coloured and scaled by speed relative to `max_speed`; returns the largest speed drawn.
pub fn draw_current(
    fig: &mut Figure,
    view: &MapView,
    map: Option<&TerrainMap>,
    field: &dyn CurrentSampler,
    z: f64,
    n: usize,
    max_speed: f64,
) -> f64 {
    let n = n.max(2);
    let spacing_px = view.w.min(view.h) / n as f64;
    let mut top = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            let x = (i as f64 + 0.5) / n as f64 * view.width_m;
            let y = (j as f64 + 0.5) / n as f64 * view.height_m;
            if map.is_some_and(|m| !m.is_free(x, y)) {
                continue;
            }
            let v = field.velocity(&Vec3::new(x, y, z));
            let s = v.x.hypot(v.y);
            top = top.max(s);
            if s < 1e-6 || max_speed <= 0.0 {
                continue;
            }
            let len = (s / max_speed).min(1.0) * spacing_px * 0.9;
            let (px, py) = view.px(x, y);
            let (ux, uy) = (v.x / s, -v.y / s);
            let a = (px - ux * len / 2.0, py - uy * len / 2.0);
            let b = (px + ux * len / 2.0, py + uy * len / 2.0);
            fig.arrow(
                a,
                b,
                colormap(s / max_speed),
                1.3,
                (len * 0.35).clamp(2.0, 7.0),
            );
        }
    }
    top
}

/// A vertical colour bar for speeds `0..max` with a label.
pub fn colour_bar(fig: &mut Figure, x: f64, y: f64, h: f64, max: f64, label: &str) {
    let steps = 40;
    for k in 0..steps {
        let t = 1.0 - k as f64 / steps as f64;
        fig.rect(
            x,
            y + k as f64 * h / steps as f64,
            14.0,
            h / steps as f64 + 0.5,
            Some(colormap(t)),
            None,
        );
    }
    fig.rect(x, y, 14.0, h, None, Some(Stroke::solid(INK, 1.0)));
    for (t, s) in [
        (0.0, "0".to_string()),
        (0.5, format!("{:.2}", max / 2.0)),
        (1.0, format!("{max:.2}")),
    ] {
        fig.text(
            x + 18.0,
            y + (1.0 - t) * h + 3.0,
            s,
            8.0,
            INK,
            Anchor::Start,
        );
    }
    fig.text(x, y - 8.0, label, 9.0, INK, Anchor::Start);
}

/// Draws obstacles' true spheres (filled) and collision boundaries (dashed circles).
pub fn draw_obstacle_states(
    fig: &mut Figure,
    view: &MapView,
    states: &[ObstacleState],
    color: Color,
) {
    for s in states {
        let (px, py) = view.px(s.centre.x, s.centre.y);
        fig.circle(
            px,
            py,
            (s.radius_m * view.scale()).max(1.5),
            Some(color.with_alpha(150)),
            Some(Stroke::solid(color, 1.0)),
        );
        fig.circle(
            px,
            py,
            s.boundary_radius() * view.scale(),
            None,
            Some(Stroke::dashed(color, 1.0, 3.0)),
        );
    }
}

/// Draws obstacle estimates predicted at time `t_s`: centre dot and predicted boundary.
pub fn draw_obstacle_estimates(
    fig: &mut Figure,
    view: &MapView,
    estimates: &[ObstacleEstimate],
    t_s: f64,
    color: Color,
) {
    for e in estimates {
        let (c, r) = e.predict(t_s);
        let (px, py) = view.px(c.x, c.y);
        fig.circle(px, py, 2.0, Some(color), None);
        fig.circle(
            px,
            py,
            r * view.scale(),
            None,
            Some(Stroke::dashed(color, 1.2, 4.0)),
        );
    }
}

/// Draws the network: edges (tasked ones thick orange, width by weight), waypoints with their
/// ids (the ids routes are written in), start and destination.
pub fn draw_network(fig: &mut Figure, view: &MapView, net: &Network) {
    let wmax = net
        .active_edges()
        .filter_map(|(_, e)| e.task.as_ref().map(|t| t.weight))
        .fold(1.0, f64::max);
    // A dense network (an orienteering instance is a complete graph) is drawn faintly, so that
    // routes stay readable over its thousands of edges.
    let edges = net.active_edges().count().max(1) as f64;
    let plain_alpha = (150.0 * (300.0 / edges).min(1.0)).max(14.0) as u8;
    for (_, e) in net.active_edges() {
        let (a, b) = (net.node(e.a).position, net.node(e.b).position);
        let (pa, pb) = (view.px(a.x, a.y), view.px(b.x, b.y));
        match &e.task {
            Some(t) => {
                let w = 1.5 + 3.5 * (t.weight / wmax).sqrt();
                fig.line(pa, pb, Stroke::solid(TASK.with_alpha(230), w));
            }
            None => {
                fig.line(
                    pa,
                    pb,
                    Stroke::solid(Color::rgba(90, 90, 110, plain_alpha), 1.0),
                );
            }
        }
    }
    for n in net.nodes() {
        let (px, py) = view.px(n.position.x, n.position.y);
        let fill = if n.task.is_some() {
            TASK
        } else {
            Color::rgb(60, 60, 80)
        };
        fig.circle(
            px,
            py,
            2.6,
            Some(fill),
            Some(Stroke::solid(Color::WHITE, 0.8)),
        );
        fig.text(
            px + 3.5,
            py - 3.5,
            n.id.to_string(),
            6.0,
            Color::rgba(30, 30, 60, 200),
            Anchor::Start,
        );
    }
    mark_start_destination(
        fig,
        view,
        net.node(net.start).position,
        net.node(net.destination).position,
    );
}

/// Start (green circle) and destination (red square) markers.
pub fn mark_start_destination(fig: &mut Figure, view: &MapView, s: Vec3, d: Vec3) {
    let (sx, sy) = view.px(s.x, s.y);
    let (dx, dy) = view.px(d.x, d.y);
    fig.rect(
        dx - 6.0,
        dy - 6.0,
        12.0,
        12.0,
        Some(Color::rgb(200, 30, 30)),
        Some(Stroke::solid(Color::WHITE, 1.5)),
    );
    fig.circle(
        sx,
        sy,
        6.5,
        Some(Color::rgb(30, 160, 60)),
        Some(Stroke::solid(Color::WHITE, 1.5)),
    );
    fig.text(sx + 9.0, sy + 4.0, "S", 11.0, INK, Anchor::Start);
    fig.text(dx + 9.0, dy + 4.0, "D", 11.0, INK, Anchor::Start);
}

/// A polyline of local points.
pub fn draw_path(fig: &mut Figure, view: &MapView, pts: &[Vec3], stroke: Stroke) {
    fig.path(pts.iter().map(|p| view.px(p.x, p.y)).collect(), stroke);
}

/// A scale bar in the map's lower-left corner.
pub fn scale_bar(fig: &mut Figure, view: &MapView) {
    let target = view.width_m / 5.0;
    let mag = 10f64.powf(target.log10().floor());
    let len = [1.0, 2.0, 5.0]
        .iter()
        .map(|m| m * mag)
        .filter(|l| *l <= target)
        .fold(mag, f64::max);
    let (x0, y0) = (view.left + 12.0, view.top + view.h - 14.0);
    let px = len * view.scale();
    fig.rect(
        x0 - 4.0,
        y0 - 14.0,
        px + 8.0,
        20.0,
        Some(Color::rgba(255, 255, 255, 200)),
        None,
    );
    fig.line((x0, y0), (x0 + px, y0), Stroke::solid(INK, 2.0));
    let label = if len >= 1000.0 {
        format!("{} km", len / 1000.0)
    } else {
        format!("{len} m")
    };
    fig.text(x0 + px / 2.0, y0 - 4.0, label, 9.0, INK, Anchor::Middle);
}

/// Legend entries at the right of the map.
pub fn legend(fig: &mut Figure, view: &MapView, y: f64, items: &[(&str, Color, bool)]) {
    let x = view.left + view.w + 16.0;
    for (i, (label, c, dashed)) in items.iter().enumerate() {
        let yy = y + i as f64 * 16.0;
        let st = if *dashed {
            Stroke::dashed(*c, 2.0, 3.0)
        } else {
            Stroke::solid(*c, 3.0)
        };
        fig.line((x, yy - 3.0), (x + 18.0, yy - 3.0), st);
        fig.text(x + 24.0, yy, label.to_string(), 9.0, INK, Anchor::Start);
    }
}

/// The mission on the chart (thesis Figure 5.10): routes before and after re-planning, the
/// executed paths, tasks, obstacles and the current at the start.
pub fn mission_figure(
    env: &armsp_environment::Environment,
    chart: Option<&Chart>,
    log: &crate::mission::MissionLog,
) -> Figure {
    let (mut fig, view) = MapView::figure(&env.map, 880.0);
    let raster = match chart {
        Some(c) => chart_raster(c, &env.map),
        None => classified_raster(&env.map),
    };
    draw_map(&mut fig, &view, raster, 0.45);
    let snap = env.current.snapshot(0.0);
    let max = env.current.nominal_peak_mps().max(1e-9);
    draw_current(&mut fig, &view, Some(&env.map), &snap, 0.0, 28, max);
    draw_network(&mut fig, &view, &env.network);
    draw_obstacle_states(&mut fig, &view, &env.obstacles.true_states(0.0), OBSTACLE);
    let net = &env.network;
    for (k, r) in log.routes.iter().enumerate() {
        let pts: Vec<Vec3> = r
            .route
            .iter()
            .filter_map(|id| net.index_of(*id))
            .map(|i| net.node(i).position)
            .collect();
        let c = if k == 0 { INK } else { REPLANNED };
        draw_path(&mut fig, &view, &pts, Stroke::dashed(c, 1.6, 6.0));
    }
    for l in &log.legs {
        let pts: Vec<Vec3> = l
            .execution
            .samples
            .iter()
            .map(|s| Vec3::new(s.x, s.y, s.z))
            .collect();
        draw_path(&mut fig, &view, &pts, Stroke::solid(EXECUTED, 2.4));
    }
    mark_start_destination(
        &mut fig,
        &view,
        net.node(net.start).position,
        net.node(net.destination).position,
    );
    scale_bar(&mut fig, &view);
    let s = &log.summary;
    let title = format!(
        "Mission {} / {}  seed {}  |  {}  |  residual {:.0} s of {:.0} s, weight {:.1}, {} tasks, {} mission / {} path re-plans",
        log.tar,
        log.orpp,
        log.seed,
        if s.success { "success" } else { "FAILED" },
        s.residual_time_s,
        s.budget_s,
        s.weight,
        s.tasks_completed,
        s.mission_replans,
        s.path_replans
    );
    fig.text(view.left, 24.0, title, 10.0, INK, Anchor::Start);
    // Why it failed, under the map (a failure's message can be longer than the title's room).
    if let Some(m) = &s.failure_message {
        fig.text(
            view.left,
            view.top + view.h + 20.0,
            format!("FAILED: {m}"),
            10.0,
            Color::rgb(180, 0, 0),
            Anchor::Start,
        );
    }
    colour_bar(
        &mut fig,
        view.left + view.w + 20.0,
        view.top + 20.0,
        200.0,
        max,
        "current m/s",
    );
    legend(
        &mut fig,
        &view,
        view.top + 270.0,
        &[
            ("first route", INK, true),
            ("re-planned route", REPLANNED, true),
            ("executed path", EXECUTED, false),
            ("tasked edge", TASK, false),
            ("obstacle (t = 0)", OBSTACLE, false),
        ],
    );
    fig
}
