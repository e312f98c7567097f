//! A current given on a grid in space and time (an ocean model's forecast): multilinear
//! sampling, coverage checks against a chart, a mission's depth band and time window, and
//! no-data handling.
//!
//! The grid is in the chart's frame: `x` east and `y` north in metres (a regular
//! longitude/latitude grid is regular here too, as the chart's georeference is linear), depth
//! in metres positive down, time in seconds of mission time. Values are `f32` m/s with `NaN`
//! marking no data (land, or a fill value in the file).

use std::sync::Arc;

use crate::Vec3;
use crate::error::{EnvError, Result};
use crate::geo::GeoReference;
use crate::map::TerrainMap;

/// One coordinate axis: strictly increasing nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    nodes: Vec<f64>,
    /// `(first node, 1 / spacing)` when the nodes are evenly spaced (to 1e-6 of the spacing).
    even: Option<(f64, f64)>,
}

/// Where a coordinate falls on an axis: the two bracketing nodes and the weight of the second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Lower node.
    pub i0: usize,
    /// Upper node (`i0` at and beyond the ends, and on a one-node axis).
    pub i1: usize,
    /// Weight of `i1`, in `[0, 1]`.
    pub w: f64,
}

impl Axis {
    /// An axis from its nodes; `what` names it in errors.
    pub fn new(nodes: Vec<f64>, what: &str) -> Result<Axis> {
        if nodes.is_empty() {
            return Err(EnvError::Current(format!("the {what} axis has no nodes")));
        }
        if let Some(i) = nodes.iter().position(|v| !v.is_finite()) {
            return Err(EnvError::Current(format!(
                "the {what} axis has a non-finite node at index {i}"
            )));
        }
        if let Some(i) = nodes.windows(2).position(|w| w[1] <= w[0]) {
            return Err(EnvError::Current(format!(
                "the {what} axis is not strictly monotonic (nodes {i} and {}: {} then {})",
                i + 1,
                nodes[i],
                nodes[i + 1]
            )));
        }
        let even = if nodes.len() >= 2 {
            let h = (nodes[nodes.len() - 1] - nodes[0]) / (nodes.len() - 1) as f64;
            nodes
                .iter()
                .enumerate()
                .all(|(i, v)| (v - (nodes[0] + i as f64 * h)).abs() <= 1e-6 * h)
                .then_some((nodes[0], 1.0 / h))
        } else {
            None
        };
        Ok(Axis { nodes, even })
    }

    /// The nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// Whether the axis has no nodes (never: [`new`](Self::new) refuses that).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    /// First node.
    pub fn first(&self) -> f64 {
        self.nodes[0]
    }
    /// Last node.
    pub fn last(&self) -> f64 {
        self.nodes[self.nodes.len() - 1]
    }

    /// The bracket of `x`, clamped to the end nodes.
    #[inline]
    pub fn bracket(&self, x: f64) -> Bracket {
        let n = self.nodes.len();
        if n == 1 || x <= self.nodes[0] {
            return Bracket {
                i0: 0,
                i1: 0,
                w: 0.0,
            };
        }
        if x >= self.nodes[n - 1] {
            return Bracket {
                i0: n - 1,
                i1: n - 1,
                w: 0.0,
            };
        }
        let i0 = match self.even {
            Some((x0, inv)) => (((x - x0) * inv) as usize).min(n - 2),
            None => self.nodes.partition_point(|&v| v <= x) - 1,
        };
        let w = (x - self.nodes[i0]) / (self.nodes[i0 + 1] - self.nodes[i0]);
        Bracket {
            i0,
            i1: i0 + 1,
            w: w.clamp(0.0, 1.0),
        }
    }
}

/// What to do with grid nodes that hold no data (land or fill values in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoData {
    /// Refuse a field with no data anywhere the chart has water (the default): the planner never
    /// meets an invented current.
    Error,
    /// Give every no-data node the value of the nearest node with data in the same layer and
    /// time (breadth first over the grid), and a layer without any data that of the layer
    /// above: the usual extension of an ocean model's field to a finer coastline.
    Nearest,
}

/// A current on a grid in `x`, `y`, depth and time (see the module documentation).
#[derive(Debug, Clone)]
pub struct GriddedCurrent {
    x: Axis,
    y: Axis,
    depth: Axis,
    time: Axis,
    /// `u`, `v`, `w` (`w` empty when the source has no vertical velocity), indexed
    /// `((it · nz + iz) · ny + iy) · nx + ix`.
    u: Vec<f32>,
    v: Vec<f32>,
    w: Vec<f32>,
    /// The chart's georeference, for messages in latitude/longitude.
    georef: Option<GeoReference>,
    /// What the field is (file and variables), for messages.
    name: String,
    /// How the mission's start is written, for messages about the time window.
    start: String,
}

impl GriddedCurrent {
    /// A field from its axes and values (`w` optional; `NaN` = no data); `name` says what it
    /// is in messages.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        x: Axis,
        y: Axis,
        depth: Axis,
        time: Axis,
        u: Vec<f32>,
        v: Vec<f32>,
        w: Option<Vec<f32>>,
        name: impl Into<String>,
    ) -> Result<GriddedCurrent> {
        let n = x.len() * y.len() * depth.len() * time.len();
        let name = name.into();
        let w = w.unwrap_or_default();
        if u.len() != n || v.len() != n || !(w.is_empty() || w.len() == n) {
            return Err(EnvError::Current(format!(
                "{name}: {} values for a {} × {} × {} × {} grid",
                u.len(),
                time.len(),
                depth.len(),
                y.len(),
                x.len()
            )));
        }
        if x.len() < 2 || y.len() < 2 {
            return Err(EnvError::Current(format!(
                "{name}: {} × {} horizontal nodes; at least 2 × 2 are needed to interpolate",
                x.len(),
                y.len()
            )));
        }
        Ok(GriddedCurrent {
            x,
            y,
            depth,
            time,
            u,
            v,
            w,
            georef: None,
            name,
            start: "mission time 0".to_string(),
        })
    }

    /// Sets the chart georeference (messages give positions in latitude/longitude) and how the
    /// mission's start was written.
    pub fn with_labels(mut self, georef: Option<GeoReference>, start: impl Into<String>) -> Self {
        self.georef = georef;
        self.start = start.into();
        self
    }

    /// Multiplies every velocity by `factor`.
    pub fn scaled(mut self, factor: f64) -> Self {
        let f = factor as f32;
        for a in [&mut self.u, &mut self.v, &mut self.w] {
            a.iter_mut().for_each(|x| *x *= f);
        }
        self
    }

    /// What the field is.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The `x`, `y`, depth and time axes.
    pub fn axes(&self) -> [&Axis; 4] {
        [&self.x, &self.y, &self.depth, &self.time]
    }
    /// Whether the source gives a vertical velocity.
    pub fn has_vertical(&self) -> bool {
        !self.w.is_empty()
    }
    /// Whether the field changes in time (more than one time node).
    pub fn is_steady(&self) -> bool {
        self.time.len() == 1
    }
    /// Number of nodes holding no data.
    pub fn no_data_nodes(&self) -> usize {
        self.u
            .iter()
            .zip(&self.v)
            .filter(|(u, v)| u.is_nan() || v.is_nan())
            .count()
    }

    #[inline]
    fn index(&self, it: usize, iz: usize, iy: usize, ix: usize) -> usize {
        ((it * self.depth.len() + iz) * self.y.len() + iy) * self.x.len() + ix
    }

    /// The bracket of mission time `t_s` (for [`velocity_in`](Self::velocity_in)).
    pub fn time_bracket(&self, t_s: f64) -> Bracket {
        self.time.bracket(t_s)
    }

    /// The velocity at `p` and mission time `t_s`: bilinear in the plane, linear in depth and
    /// in time (clamped to the grid's ends); `None` where a node it needs holds no data.
    pub fn velocity_at(&self, p: &Vec3, t_s: f64) -> Option<Vec3> {
        self.velocity_in(p, self.time.bracket(t_s))
    }

    /// [`velocity_at`](Self::velocity_at) with the time bracket already found.
    #[inline]
    pub fn velocity_in(&self, p: &Vec3, bt: Bracket) -> Option<Vec3> {
        let (bx, by, bz) = (
            self.x.bracket(p.x),
            self.y.bracket(p.y),
            self.depth.bracket(p.z),
        );
        let mut acc = [0.0f64; 3];
        let vertical = self.has_vertical();
        for (it, wt) in [(bt.i0, 1.0 - bt.w), (bt.i1, bt.w)] {
            if wt == 0.0 {
                continue;
            }
            for (iz, wz) in [(bz.i0, 1.0 - bz.w), (bz.i1, bz.w)] {
                if wz == 0.0 {
                    continue;
                }
                for (iy, wy) in [(by.i0, 1.0 - by.w), (by.i1, by.w)] {
                    if wy == 0.0 {
                        continue;
                    }
                    for (ix, wx) in [(bx.i0, 1.0 - bx.w), (bx.i1, bx.w)] {
                        if wx == 0.0 {
                            continue;
                        }
                        let k = self.index(it, iz, iy, ix);
                        let (u, v) = (self.u[k], self.v[k]);
                        if u.is_nan() || v.is_nan() {
                            return None;
                        }
                        let c = wt * wz * wy * wx;
                        acc[0] += c * f64::from(u);
                        acc[1] += c * f64::from(v);
                        if vertical {
                            let w = self.w[k];
                            if w.is_nan() {
                                return None;
                            }
                            acc[2] += c * f64::from(w);
                        }
                    }
                }
            }
        }
        Some(Vec3::new(acc[0], acc[1], acc[2]))
    }

    /// Largest horizontal speed over the nodes with data, m/s.
    pub fn peak_speed(&self) -> f64 {
        self.u
            .iter()
            .zip(&self.v)
            .filter(|(u, v)| !(u.is_nan() || v.is_nan()))
            .map(|(&u, &v)| f64::from(u).hypot(f64::from(v)))
            .fold(0.0, f64::max)
    }

    fn place(&self, x: f64, y: f64) -> String {
        match &self.georef {
            Some(g) => {
                let ll = g.to_latlon(x, y);
                format!(
                    "lat {:.5}, lon {:.5} (x {x:.0} m, y {y:.0} m)",
                    ll.lat, ll.lon
                )
            }
            None => format!("x {x:.0} m, y {y:.0} m"),
        }
    }

    /// Checks that the field covers `map` (its whole extent, and data at every water cell), the
    /// depths from the surface to `depth_max_m` and, given, the mission times `window_s`
    /// (without one, all of the file's times must have data over water); the error names what
    /// is missing.
    ///
    /// A field with one depth level is taken as depth-uniform and one with one time as steady;
    /// above its first depth level the field is that level's.
    pub fn check_covers(
        &self,
        map: &TerrainMap,
        depth_max_m: f64,
        window_s: Option<(f64, f64)>,
    ) -> Result<()> {
        let tol = 1e-6 * map.width_m().max(map.height_m());
        let (w, h) = (map.width_m(), map.height_m());
        // (edge, the field's gap to it, whether the field starts or ends short of it, towards)
        let edges = [
            ("west", self.x.first(), "starts", "east"),
            ("east", w - self.x.last(), "ends", "west"),
            ("south", self.y.first(), "starts", "north"),
            ("north", h - self.y.last(), "ends", "south"),
        ];
        let missing: Vec<String> = edges
            .iter()
            .filter(|e| e.1 > tol)
            .map(|(edge, gap, how, towards)| {
                format!("the {edge} edge (the field {how} {gap:.0} m {towards} of it)")
            })
            .collect();
        if !missing.is_empty() {
            let span = match &self.georef {
                Some(g) => {
                    let (a, b) = (
                        g.to_latlon(self.x.first(), self.y.first()),
                        g.to_latlon(self.x.last(), self.y.last()),
                    );
                    format!(
                        "it spans lat {:.4} to {:.4}, lon {:.4} to {:.4}; the chart lat {:.4} to {:.4}, lon {:.4} to {:.4}",
                        a.lat,
                        b.lat,
                        a.lon,
                        b.lon,
                        g.south_west_lat,
                        g.north_east_lat,
                        g.south_west_lon,
                        g.north_east_lon
                    )
                }
                None => format!(
                    "it spans x {:.0} to {:.0} m, y {:.0} to {:.0} m; the chart 0 to {w:.0} m, 0 to {h:.0} m",
                    self.x.first(),
                    self.x.last(),
                    self.y.first(),
                    self.y.last()
                ),
            };
            return Err(EnvError::Current(format!(
                "{} does not cover the chart: missing {} ({span})",
                self.name,
                missing.join(", ")
            )));
        }
        if self.depth.len() > 1 && self.depth.last() < depth_max_m - 1e-9 {
            return Err(EnvError::Current(format!(
                "{} has depth levels down to {} m; the current must reach current.depth_max_m = {} m \
                 (lower current.depth_max_m, or use a file with deeper levels)",
                self.name,
                cm(self.depth.last()),
                cm(depth_max_m)
            )));
        }
        let window = window_s.unwrap_or((self.time.first(), self.time.last()));
        self.check_window(window)?;
        // Nodes that have data at every depth level and time the mission can use.
        let kz = self.depth.bracket(depth_max_m).i1;
        let (bt0, bt1) = (self.time.bracket(window.0), self.time.bracket(window.1));
        let (t_lo, t_hi) = (bt0.i0, bt1.i1);
        let (nx, ny) = (self.x.len(), self.y.len());
        let mut first_gap = vec![None::<(usize, usize)>; nx * ny];
        for it in t_lo..=t_hi {
            for iz in 0..=kz {
                for iy in 0..ny {
                    for ix in 0..nx {
                        let k = self.index(it, iz, iy, ix);
                        let bad = self.u[k].is_nan()
                            || self.v[k].is_nan()
                            || (self.has_vertical() && self.w[k].is_nan());
                        let g = &mut first_gap[iy * nx + ix];
                        if bad && g.is_none() {
                            *g = Some((iz, it));
                        }
                    }
                }
            }
        }
        let mut count = 0usize;
        let mut first: Option<(f64, f64, usize, usize)> = None;
        for iy in 0..map.ny() {
            for ix in 0..map.nx() {
                if map.cell_value(ix, iy) <= 0.0 {
                    continue;
                }
                let (x, y) = (
                    (ix as f64 + 0.5) * map.cell_m(),
                    (iy as f64 + 0.5) * map.cell_m(),
                );
                let (bx, by) = (self.x.bracket(x), self.y.bracket(y));
                let gap = [
                    (bx.i0, by.i0),
                    (bx.i1, by.i0),
                    (bx.i0, by.i1),
                    (bx.i1, by.i1),
                ]
                .iter()
                .find_map(|&(i, j)| first_gap[j * nx + i]);
                if let Some((iz, it)) = gap {
                    count += 1;
                    first.get_or_insert((x, y, iz, it));
                }
            }
        }
        if let Some((x, y, iz, it)) = first {
            return Err(EnvError::Current(format!(
                "{} has no data (land or fill values) where the chart has water: {count} water cells \
                 of {} m, the first at {} (depth level {} m, time {:+.2} h after {}); \
                 set current.netcdf.no_data = \"nearest\" to extend the field to the chart's coast",
                self.name,
                map.cell_m(),
                self.place(x, y),
                cm(self.depth.nodes()[iz]),
                self.time.nodes()[it] / 3600.0,
                self.start
            )));
        }
        Ok(())
    }

    /// Checks that the field's times span the mission times `window_s` (a steady field spans
    /// every time).
    pub fn check_window(&self, window: (f64, f64)) -> Result<()> {
        if self.time.len() > 1
            && (self.time.first() > window.0 + 1e-9 || self.time.last() < window.1 - 1e-9)
        {
            let hours = |t: f64| format!("{:+.2} h", t / 3600.0);
            return Err(EnvError::Current(format!(
                "{} has times from {} to {} after {}; the mission needs {} to {} \
                 (its budget): a file whose times span the mission, or another start time",
                self.name,
                hours(self.time.first()),
                hours(self.time.last()),
                self.start,
                hours(window.0),
                hours(window.1)
            )));
        }
        Ok(())
    }

    /// Fills every no-data node (see [`NoData::Nearest`]); returns how many were filled. A
    /// field with no data at all at some time is an error.
    pub fn fill_nearest(&mut self) -> Result<usize> {
        let (nx, ny, nz, nt) = (
            self.x.len(),
            self.y.len(),
            self.depth.len(),
            self.time.len(),
        );
        let plane = nx * ny;
        let mut filled = 0;
        for it in 0..nt {
            for iz in 0..nz {
                let base = self.index(it, iz, 0, 0);
                let valid = |k: usize, s: &Self| {
                    !(s.u[k].is_nan() || s.v[k].is_nan() || (s.has_vertical() && s.w[k].is_nan()))
                };
                // Multi-source breadth-first search from every node with data.
                let mut source: Vec<Option<usize>> = (0..plane)
                    .map(|i| valid(base + i, self).then_some(i))
                    .collect();
                let mut queue: std::collections::VecDeque<usize> =
                    (0..plane).filter(|&i| source[i].is_some()).collect();
                if queue.is_empty() {
                    // No data in the layer: the layer above's (after its own filling).
                    if iz == 0 {
                        return Err(EnvError::Current(format!(
                            "{}: no data at all in the top layer at time {:+.2} h",
                            self.name,
                            self.time.nodes()[it] / 3600.0
                        )));
                    }
                    let above = self.index(it, iz - 1, 0, 0);
                    for i in 0..plane {
                        self.u[base + i] = self.u[above + i];
                        self.v[base + i] = self.v[above + i];
                        if self.has_vertical() {
                            self.w[base + i] = self.w[above + i];
                        }
                    }
                    filled += plane;
                    continue;
                }
                while let Some(i) = queue.pop_front() {
                    let (ix, iy) = (i % nx, i / nx);
                    let mut nb = [usize::MAX; 4];
                    if ix > 0 {
                        nb[0] = i - 1;
                    }
                    if ix + 1 < nx {
                        nb[1] = i + 1;
                    }
                    if iy > 0 {
                        nb[2] = i - nx;
                    }
                    if iy + 1 < ny {
                        nb[3] = i + nx;
                    }
                    for j in nb.into_iter().filter(|&j| j != usize::MAX) {
                        if source[j].is_none() {
                            source[j] = source[i];
                            queue.push_back(j);
                        }
                    }
                }
                // Every node is reached: the grid is connected and has a source.
                for (i, s) in source.iter().enumerate() {
                    if let Some(s) = *s
                        && s != i
                    {
                        self.u[base + i] = self.u[base + s];
                        self.v[base + i] = self.v[base + s];
                        if self.has_vertical() {
                            self.w[base + i] = self.w[base + s];
                        }
                        filled += 1;
                    }
                }
            }
        }
        Ok(filled)
    }
}

/// A depth to the centimetre, without trailing zeros.
fn cm(d: f64) -> f64 {
    (d * 100.0).round() / 100.0
}

/// A gridded field frozen at one mission time: the part of a
/// [`CurrentSnapshot`](super::CurrentSnapshot) that comes from an ocean model.
#[derive(Debug, Clone)]
pub struct GriddedAt {
    /// The field.
    pub field: Arc<GriddedCurrent>,
    /// The mission time it is frozen at, seconds.
    pub t_s: f64,
    /// Factor on the field (1 as read; see [`CurrentSnapshot::scaled`](super::CurrentSnapshot::scaled)).
    pub scale: f64,
    bracket: Bracket,
}

impl GriddedAt {
    /// `field` at mission time `t_s`.
    pub fn new(field: Arc<GriddedCurrent>, t_s: f64) -> GriddedAt {
        let bracket = field.time_bracket(t_s);
        GriddedAt {
            field,
            t_s,
            scale: 1.0,
            bracket,
        }
    }

    /// The velocity at `p` (`None` where there is no data).
    #[inline]
    pub fn velocity(&self, p: &Vec3) -> Option<Vec3> {
        let v = self.field.velocity_in(p, self.bracket)?;
        Some(if self.scale == 1.0 { v } else { v * self.scale })
    }
}

impl PartialEq for GriddedAt {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.field, &other.field) && self.t_s == other.t_s && self.scale == other.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field multilinear in x, y, depth and time: interpolation reproduces it exactly.
    fn affine(x: f64, y: f64, z: f64, t: f64) -> [f64; 2] {
        [
            0.2 + 1e-4 * x - 2e-5 * y + 1e-3 * z + 1e-5 * t + 1e-9 * x * y,
            -0.1 + 3e-5 * x + 5e-5 * y - 2e-3 * z - 2e-5 * t,
        ]
    }

    fn field(nan_at: Option<(usize, usize)>) -> GriddedCurrent {
        let xs: Vec<f64> = (0..6).map(|i| -100.0 + 250.0 * i as f64).collect();
        let ys: Vec<f64> = (0..5).map(|i| -50.0 + 300.0 * i as f64).collect();
        let zs = vec![0.5, 5.0, 20.0, 60.0];
        let ts = vec![-3600.0, 0.0, 3600.0, 7200.0];
        let (mut u, mut v) = (Vec::new(), Vec::new());
        for &t in &ts {
            for &z in &zs {
                for (iy, &y) in ys.iter().enumerate() {
                    for (ix, &x) in xs.iter().enumerate() {
                        let a = affine(x, y, z, t);
                        let nan = nan_at == Some((ix, iy));
                        u.push(if nan { f32::NAN } else { a[0] as f32 });
                        v.push(if nan { f32::NAN } else { a[1] as f32 });
                    }
                }
            }
        }
        GriddedCurrent::new(
            Axis::new(xs, "x").unwrap(),
            Axis::new(ys, "y").unwrap(),
            Axis::new(zs, "depth").unwrap(),
            Axis::new(ts, "time").unwrap(),
            u,
            v,
            None,
            "test field",
        )
        .unwrap()
    }

    #[test]
    fn multilinear_fields_are_reproduced_between_nodes() {
        let f = field(None);
        let mut worst = 0.0f64;
        for k in 0..500 {
            let s = k as f64 * 0.618_033_988_75;
            let p = Vec3::new(
                1100.0 * s.fract(),
                1100.0 * (s * 1.7).fract(),
                0.5 + 59.0 * (s * 2.3).fract(),
            );
            let t = -3600.0 + 10800.0 * (s * 3.1).fract();
            let got = f.velocity_at(&p, t).unwrap();
            let want = affine(p.x, p.y, p.z, t);
            worst = worst
                .max((got.x - want[0]).abs())
                .max((got.y - want[1]).abs());
        }
        // Only the f32 storage of the nodes (about 1e-7 relative) separates them.
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    fn ends_clamp_and_no_data_is_reported() {
        let f = field(Some((2, 2)));
        // Above the first level: the first level's value.
        let a = f.velocity_at(&Vec3::new(10.0, 10.0, 0.0), 0.0).unwrap();
        let b = f.velocity_at(&Vec3::new(10.0, 10.0, 0.5), 0.0).unwrap();
        assert_eq!(a, b);
        // A cell with the no-data node as a corner has no value; one beside it has.
        assert!(f.velocity_at(&Vec3::new(500.0, 600.0, 10.0), 0.0).is_none());
        assert!(
            f.velocity_at(&Vec3::new(1000.0, 100.0, 10.0), 0.0)
                .is_some()
        );
        // On the node's neighbour exactly, the no-data node has weight 0 and is not needed.
        assert!(f.velocity_at(&Vec3::new(650.0, 550.0, 10.0), 0.0).is_some());
    }

    #[test]
    fn nearest_fill_takes_a_neighbour() {
        let mut f = field(Some((2, 2)));
        assert_eq!(f.no_data_nodes(), 16);
        assert_eq!(f.fill_nearest().unwrap(), 16);
        assert_eq!(f.no_data_nodes(), 0);
        let p = Vec3::new(400.0, 550.0, 5.0);
        let got = f.velocity_at(&p, 0.0).unwrap();
        // Node (2, 2) took the value of the neighbour the search reached it from first, (2, 1).
        let want = affine(400.0, 250.0, 5.0, 0.0);
        assert!(
            (got.x - want[0]).abs() < 1e-6 && (got.y - want[1]).abs() < 1e-6,
            "{got:?}"
        );
    }

    #[test]
    fn axes_refuse_disorder() {
        assert!(Axis::new(vec![], "x").is_err());
        assert!(Axis::new(vec![0.0, 1.0, 1.0], "x").is_err());
        let e = Axis::new(vec![0.0, 2.0, 1.0], "depth")
            .unwrap_err()
            .to_string();
        assert!(e.contains("depth") && e.contains("monotonic"), "{e}");
        let a = Axis::new(vec![0.0, 1.0, 3.0, 7.0], "depth").unwrap();
        let b = a.bracket(2.0);
        assert_eq!((b.i0, b.i1), (1, 2));
        assert!((b.w - 0.5).abs() < 1e-12);
    }
}
