//! Line charts and box plots drawn into a [`Figure`] region, with axes and "nice" ticks.

use crate::figure::{Anchor, Color, Figure, Stroke};

/// A categorical palette that stays distinguishable in print.
pub const PALETTE: [Color; 8] = [
    Color::rgb(31, 119, 180),
    Color::rgb(214, 39, 40),
    Color::rgb(44, 160, 44),
    Color::rgb(255, 127, 14),
    Color::rgb(148, 103, 189),
    Color::rgb(140, 86, 75),
    Color::rgb(227, 119, 194),
    Color::rgb(23, 190, 207),
];

/// A sequential colour map for magnitudes in `[0, 1]`: viridis (dark purple → blue → green →
/// yellow), perceptually uniform and readable in grey, sampled at nine points.
pub fn colormap(t: f64) -> Color {
    const STOPS: [(f64, [f64; 3]); 9] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.125, [71.0, 44.0, 122.0]),
        (0.25, [59.0, 81.0, 139.0]),
        (0.375, [44.0, 113.0, 142.0]),
        (0.5, [33.0, 144.0, 141.0]),
        (0.625, [39.0, 173.0, 129.0]),
        (0.75, [92.0, 200.0, 99.0]),
        (0.875, [170.0, 220.0, 50.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    for w in STOPS.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let u = (t - t0) / (t1 - t0);
            let m = |i: usize| (c0[i] + u * (c1[i] - c0[i])).round() as u8;
            return Color::rgb(m(0), m(1), m(2));
        }
    }
    Color::rgb(253, 231, 37)
}

/// About `n` round tick values covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() * step;
    let mut t = Vec::new();
    let mut v = first;
    while v <= hi + step * 1e-9 {
        t.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        v += step;
    }
    t
}

/// Formats a tick label compactly.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.1e}")
    } else if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A pixel rectangle of a figure: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl Region {
    /// The plot area inside `self`: room on the left for the y axis's ticks and label, above
    /// for the title, and `bottom` pixels below for the x axis's.
    pub fn plot_area(&self, bottom: f64) -> Region {
        Region {
            x: self.x + 60.0,
            y: self.y + 24.0,
            w: (self.w - 75.0).max(10.0),
            h: (self.h - bottom).max(10.0),
        }
    }

    /// Panel `(col, row)` of a grid of `w` × `h`-pixel panels from the figure's top left.
    pub fn cell(col: usize, row: usize, w: usize, h: usize) -> Region {
        Region {
            x: (col * w) as f64,
            y: (row * h) as f64,
            w: w as f64,
            h: h as f64,
        }
    }

    /// The whole figure.
    pub fn of(fig: &Figure) -> Region {
        Region {
            x: 0.0,
            y: 0.0,
            w: fig.width() as f64,
            h: fig.height() as f64,
        }
    }
}

/// Axes mapping data coordinates into a plot area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    /// The plot area (inside the labels).
    pub area: Region,
    /// Data x range.
    pub x: (f64, f64),
    /// Data y range.
    pub y: (f64, f64),
}

impl Axes {
    /// Axes over one unit per category of `labels` (slot `i` spans `[i, i + 1]`) and `y`,
    /// drawn with the title, the y label and each category's label under its slot.
    pub fn categories(
        fig: &mut Figure,
        area: Region,
        y: (f64, f64),
        title: &str,
        ylabel: &str,
        labels: &[String],
    ) -> Axes {
        let axes = Axes {
            area,
            x: (0.0, labels.len().max(1) as f64),
            y,
        };
        axes.draw(fig, title, "", ylabel, false);
        for (i, label) in labels.iter().enumerate() {
            let (px, _) = axes.map(i as f64 + 0.5, y.0);
            fig.text(
                px,
                area.y + area.h + 14.0,
                label.clone(),
                8.0,
                Color::rgb(40, 40, 40),
                Anchor::Middle,
            );
        }
        axes
    }

    /// Horizontal reference lines at data heights `limits[i].0`, dashed red, each labelled at
    /// its right end inside the plot (below a line near the top, above any other); a line
    /// outside the plot's range is left out.
    pub fn draw_limits(&self, fig: &mut Figure, limits: &[(f64, String)]) {
        let red = Color::rgb(200, 0, 0);
        let area = self.area;
        for (v, label) in limits {
            let (_, py) = self.map(self.x.0, *v);
            if py >= area.y - 0.5 && py <= area.y + area.h + 0.5 {
                fig.line(
                    (area.x, py),
                    (area.x + area.w, py),
                    Stroke::dashed(red, 1.2, 5.0),
                );
                let below = py - area.y < 14.0;
                fig.text(
                    area.x + area.w - 3.0,
                    if below { py + 11.0 } else { py - 3.0 },
                    label.clone(),
                    8.0,
                    red,
                    Anchor::End,
                );
            }
        }
    }

    /// Pixel position of data point `(x, y)`.
    pub fn map(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (
            self.area.x + fx * self.area.w,
            self.area.y + self.area.h - fy * self.area.h,
        )
    }

    /// Draws frame, grid, ticks and labels for this axes.
    pub fn draw(&self, fig: &mut Figure, title: &str, xlabel: &str, ylabel: &str, x_ticks: bool) {
        let a = self.area;
        let grid = Stroke::solid(Color::rgb(225, 225, 225), 1.0);
        let ink = Color::rgb(40, 40, 40);
        for t in nice_ticks(self.y.0, self.y.1, 5) {
            let (_, py) = self.map(self.x.0, t);
            fig.line((a.x, py), (a.x + a.w, py), grid);
            fig.text(a.x - 5.0, py + 4.0, tick_label(t), 9.0, ink, Anchor::End);
        }
        if x_ticks {
            for t in nice_ticks(self.x.0, self.x.1, 6) {
                let (px, _) = self.map(t, self.y.0);
                fig.line((px, a.y), (px, a.y + a.h), grid);
                fig.text(
                    px,
                    a.y + a.h + 14.0,
                    tick_label(t),
                    9.0,
                    ink,
                    Anchor::Middle,
                );
            }
        }
        fig.rect(a.x, a.y, a.w, a.h, None, Some(Stroke::solid(ink, 1.0)));
        if !title.is_empty() {
            fig.text(a.x + a.w / 2.0, a.y - 8.0, title, 11.0, ink, Anchor::Middle);
        }
        if !xlabel.is_empty() {
            fig.text(
                a.x + a.w / 2.0,
                a.y + a.h + 30.0,
                xlabel,
                10.0,
                ink,
                Anchor::Middle,
            );
        }
        if !ylabel.is_empty() {
            fig.vertical_text(
                a.x - 44.0,
                a.y + a.h / 2.0,
                ylabel,
                10.0,
                ink,
                Anchor::Middle,
            );
        }
    }
}

/// One line of a line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Data points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: Color,
    /// Dashed line.
    pub dashed: bool,
    /// Mark each point.
    pub markers: bool,
    /// Error bars `(x, low, high)`, drawn as capped vertical lines in the line's colour.
    pub bars: Vec<(f64, f64, f64)>,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: Color) -> Series {
        Series {
            label: label.into(),
            points,
            color,
            dashed: false,
            markers: false,
            bars: Vec::new(),
        }
    }
}

/// A line chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// X-axis label.
    pub xlabel: String,
    /// Y-axis label.
    pub ylabel: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Horizontal reference lines (limits), drawn dashed red with a label.
    pub limits: Vec<(f64, String)>,
    /// Fixed y range (data range when `None`).
    pub y_range: Option<(f64, f64)>,
}

fn data_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        if lo.abs() <= 1e-12 {
            // All zero (a violation that never happened): zero at the bottom, not mid-axis.
            return (-0.05, 1.0);
        }
        let pad = lo.abs() * 0.1;
        return (lo - pad, hi + pad);
    }
    let pad = (hi - lo) * 0.05;
    (lo - pad, hi + pad)
}

impl LineChart {
    /// Draws the chart into `r` of `fig`.
    pub fn draw(&self, fig: &mut Figure, r: Region) {
        let area = r.plot_area(64.0);
        let x = data_range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        let y = self.y_range.unwrap_or_else(|| {
            data_range(
                self.series
                    .iter()
                    .flat_map(|s| {
                        s.points
                            .iter()
                            .map(|p| p.1)
                            .chain(s.bars.iter().flat_map(|b| [b.1, b.2]))
                    })
                    .chain(self.limits.iter().map(|l| l.0)),
            )
        });
        let axes = Axes { area, x, y };
        axes.draw(fig, &self.title, &self.xlabel, &self.ylabel, true);
        axes.draw_limits(fig, &self.limits);
        for s in &self.series {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|p| axes.map(p.0, p.1))
                .collect();
            let st = if s.dashed {
                Stroke::dashed(s.color, 1.6, 5.0)
            } else {
                Stroke::solid(s.color, 1.6)
            };
            for &(bx, lo, hi) in &s.bars {
                if !(bx.is_finite() && lo.is_finite() && hi.is_finite()) {
                    continue;
                }
                let (a, b) = (axes.map(bx, lo), axes.map(bx, hi));
                let bar = Stroke::solid(s.color.with_alpha(170), 1.0);
                fig.line(a, b, bar);
                fig.line((a.0 - 2.5, a.1), (a.0 + 2.5, a.1), bar);
                fig.line((b.0 - 2.5, b.1), (b.0 + 2.5, b.1), bar);
            }
            fig.path(pts.clone(), st);
            if s.markers || pts.len() == 1 {
                for p in pts {
                    fig.circle(p.0, p.1, 2.5, Some(s.color), None);
                }
            }
        }
        legend(
            fig,
            area,
            self.series.iter().map(|s| (s.label.as_str(), s.color)),
        );
    }

    /// The chart alone in a `w` × `h` figure.
    pub fn figure(&self, w: usize, h: usize) -> Figure {
        let mut f = Figure::new(w, h);
        let r = Region::of(&f);
        self.draw(&mut f, r);
        f
    }
}

fn legend<'a>(fig: &mut Figure, area: Region, items: impl Iterator<Item = (&'a str, Color)>) {
    let items: Vec<_> = items.filter(|(l, _)| !l.is_empty()).collect();
    if items.is_empty() {
        return;
    }
    let w = items
        .iter()
        .map(|(l, _)| Figure::text_width(l, 9.0))
        .fold(0.0, f64::max)
        + 26.0;
    let (x, y) = (area.x + area.w - w - 6.0, area.y + 6.0);
    fig.rect(
        x,
        y,
        w,
        items.len() as f64 * 14.0 + 6.0,
        Some(Color::rgba(255, 255, 255, 220)),
        Some(Stroke::solid(Color::rgb(180, 180, 180), 1.0)),
    );
    for (i, (label, c)) in items.iter().enumerate() {
        let yy = y + 11.0 + i as f64 * 14.0;
        fig.line(
            (x + 4.0, yy - 3.0),
            (x + 18.0, yy - 3.0),
            Stroke::solid(*c, 2.5),
        );
        fig.text(
            x + 22.0,
            yy,
            label.to_string(),
            9.0,
            Color::rgb(30, 30, 30),
            Anchor::Start,
        );
    }
}

/// Five-number summary of a sample (with Tukey whiskers at 1.5 IQR).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxStats {
    /// Lower whisker.
    pub lo: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Upper whisker.
    pub hi: f64,
}

/// Quantile `q` of sorted data (linear interpolation).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (pos - i as f64) * (sorted[j] - sorted[i])
}

impl BoxStats {
    /// Summary of `values` (non-finite values ignored); `None` when nothing is left.
    pub fn of(values: &[f64]) -> Option<BoxStats> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let (q1, median, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
        let iqr = q3 - q1;
        let lo = v
            .iter()
            .copied()
            .find(|x| *x >= q1 - 1.5 * iqr)
            .unwrap_or(v[0]);
        let hi = v
            .iter()
            .rev()
            .copied()
            .find(|x| *x <= q3 + 1.5 * iqr)
            .unwrap_or(v[v.len() - 1]);
        Some(BoxStats {
            lo,
            q1,
            median,
            q3,
            hi,
        })
    }
}

/// A grouped bar chart: one group of bars per category, one bar per series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarChart {
    /// Title.
    pub title: String,
    /// Y-axis label.
    pub ylabel: String,
    /// The categories along the x axis.
    pub categories: Vec<String>,
    /// `(label, value per category, colour)`; the legend lists the labels once.
    pub series: Vec<(String, Vec<f64>, Color)>,
    /// Horizontal reference lines (limits), drawn dashed red with a label.
    pub limits: Vec<(f64, String)>,
}

impl BarChart {
    /// Draws the chart into `r` of `fig`; bars start at zero (a non-finite value draws none).
    pub fn draw(&self, fig: &mut Figure, r: Region) {
        let area = r.plot_area(70.0);
        // From zero (or the least negative value) to the largest, with a quarter of headroom
        // above for the legend and the limits' labels.
        let (mut lo, mut hi) = (0.0f64, f64::NEG_INFINITY);
        for v in self
            .series
            .iter()
            .flat_map(|s| s.1.iter().copied())
            .chain(self.limits.iter().map(|l| l.0))
            .filter(|v| v.is_finite())
        {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if hi <= lo {
            hi = lo + 1.0;
        }
        let y = (lo, hi + 0.25 * (hi - lo));
        let n = self.categories.len().max(1) as f64;
        let axes = Axes::categories(fig, area, y, &self.title, &self.ylabel, &self.categories);
        let k = self.series.len().max(1) as f64;
        let group_w = area.w / n * 0.8;
        let bar_w = group_w / k;
        let (_, p0) = axes.map(0.0, 0.0);
        for i in 0..self.categories.len() {
            let (px, _) = axes.map(i as f64 + 0.5, y.0);
            for (j, (_, values, c)) in self.series.iter().enumerate() {
                let Some(v) = values.get(i).copied().filter(|v| v.is_finite()) else {
                    continue;
                };
                let x0 = px - group_w / 2.0 + j as f64 * bar_w;
                let (_, pv) = axes.map(0.0, v);
                fig.rect(
                    x0,
                    pv.min(p0),
                    (bar_w - 1.0).max(1.0),
                    (p0 - pv).abs().max(0.5),
                    Some(c.with_alpha(200)),
                    Some(Stroke::solid(*c, 0.8)),
                );
            }
        }
        axes.draw_limits(fig, &self.limits);
        legend(fig, area, self.series.iter().map(|s| (s.0.as_str(), s.2)));
    }
}

/// A box plot of several groups.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoxPlot {
    /// Title.
    pub title: String,
    /// Y-axis label.
    pub ylabel: String,
    /// `(label, values)` per box.
    pub groups: Vec<(String, Vec<f64>)>,
    /// A colour per box (`colors[i % len]`, so one colour can mean one thing across groups);
    /// empty: [`PALETTE`] in order.
    pub colors: Vec<Color>,
    /// Horizontal reference lines (limits), drawn dashed red with a label.
    pub limits: Vec<(f64, String)>,
}

impl BoxPlot {
    /// Draws the plot into `r` of `fig`.
    pub fn draw(&self, fig: &mut Figure, r: Region) {
        let area = r.plot_area(70.0);
        let y = data_range(
            self.groups
                .iter()
                .flat_map(|g| g.1.iter().copied())
                .chain(self.limits.iter().map(|l| l.0)),
        );
        let n = self.groups.len().max(1) as f64;
        let labels: Vec<String> = self.groups.iter().map(|g| g.0.clone()).collect();
        let axes = Axes::categories(fig, area, y, &self.title, &self.ylabel, &labels);
        let ink = Color::rgb(40, 40, 40);
        axes.draw_limits(fig, &self.limits);
        let palette: &[Color] = if self.colors.is_empty() {
            &PALETTE
        } else {
            &self.colors
        };
        for (i, (_, values)) in self.groups.iter().enumerate() {
            let c = palette[i % palette.len()];
            let xc = i as f64 + 0.5;
            let (px, _) = axes.map(xc, y.0);
            let bw = (area.w / n * 0.5).min(40.0);
            let Some(s) = BoxStats::of(values) else {
                continue;
            };
            let (_, plo) = axes.map(xc, s.lo);
            let (_, pq1) = axes.map(xc, s.q1);
            let (_, pmed) = axes.map(xc, s.median);
            let (_, pq3) = axes.map(xc, s.q3);
            let (_, phi) = axes.map(xc, s.hi);
            fig.line((px, plo), (px, pq1), Stroke::solid(ink, 1.0));
            fig.line((px, pq3), (px, phi), Stroke::solid(ink, 1.0));
            fig.line(
                (px - bw / 4.0, plo),
                (px + bw / 4.0, plo),
                Stroke::solid(ink, 1.0),
            );
            fig.line(
                (px - bw / 4.0, phi),
                (px + bw / 4.0, phi),
                Stroke::solid(ink, 1.0),
            );
            fig.rect(
                px - bw / 2.0,
                pq3,
                bw,
                (pq1 - pq3).max(1.0),
                Some(c.with_alpha(110)),
                Some(Stroke::solid(c, 1.2)),
            );
            fig.line(
                (px - bw / 2.0, pmed),
                (px + bw / 2.0, pmed),
                Stroke::solid(ink, 2.0),
            );
            for v in values
                .iter()
                .filter(|v| v.is_finite() && (**v < s.lo || **v > s.hi))
            {
                let (_, pv) = axes.map(xc, *v);
                fig.circle(px, pv, 2.0, None, Some(Stroke::solid(c, 1.0)));
            }
        }
    }

    /// The plot alone in a `w` × `h` figure.
    pub fn figure(&self, w: usize, h: usize) -> Figure {
        let mut f = Figure::new(w, h);
        let r = Region::of(&f);
        self.draw(&mut f, r);
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = nice_ticks(0.0, 7200.0, 6);
        assert_eq!(t.first(), Some(&0.0));
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 1000.0).abs() < 1e-9 || (w[1] - w[0] - 2000.0).abs() < 1e-9));
        assert_eq!(tick_label(2500.0), "2500");
        assert_eq!(tick_label(0.25), "0.25");
    }

    #[test]
    fn box_stats_of_known_sample() {
        let s = BoxStats::of(&[1.0, 2.0, 3.0, 4.0, 5.0, 100.0, f64::NAN]).unwrap();
        assert_eq!(s.median, 3.5);
        assert_eq!(s.lo, 1.0);
        assert_eq!(s.hi, 5.0, "100 is an outlier");
        assert!(BoxStats::of(&[]).is_none());
    }

    #[test]
    fn charts_render() {
        let c = LineChart {
            title: "t".into(),
            series: vec![Series::new("a", vec![(0.0, 1.0), (1.0, 2.0)], PALETTE[0])],
            limits: vec![(1.5, "limit".into())],
            ..Default::default()
        };
        let fig = c.figure(300, 200);
        let r = fig.rasterize();
        // The series is drawn in its colour, rising from the lower left of the plot area to
        // the upper right (the data go from (0, 1) to (1, 2)); the corners are background.
        let px = |x: usize, y: usize| {
            let i = 4 * (y * r.width + x);
            (r.rgba[i], r.rgba[i + 1], r.rgba[i + 2])
        };
        let blue = (PALETTE[0].r, PALETTE[0].g, PALETTE[0].b);
        let lit: Vec<(usize, usize)> = (0..r.height)
            .flat_map(|y| (0..r.width).map(move |x| (x, y)))
            .filter(|&(x, y)| px(x, y) == blue)
            .collect();
        assert!(lit.len() > 50, "{} pixels of the series colour", lit.len());
        let (left, right) = (
            lit.iter().min_by_key(|p| p.0).unwrap(),
            lit.iter().max_by_key(|p| p.0).unwrap(),
        );
        assert!(right.0 > left.0 + 100, "the line spans the plot");
        assert!(
            right.1 < left.1,
            "and rises to the right (image y grows downwards)"
        );
        assert_eq!(px(0, 0), (255, 255, 255));
        assert_eq!(px(r.width - 1, r.height - 1), (255, 255, 255));
        // The PNG is that raster.
        let png = fig.to_png().unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(png));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width as usize, info.height as usize), (300, 200));
        assert_eq!(&buf[..info.buffer_size()], &r.rgba[..]);
        let b = BoxPlot {
            title: "b".into(),
            ylabel: "y".into(),
            groups: vec![("g".into(), vec![1.0, 2.0, 3.0])],
            ..BoxPlot::default()
        };
        assert!(b.figure(300, 200).to_svg().contains("<rect"));
        assert_eq!(colormap(0.0), Color::rgb(68, 1, 84));
        assert_eq!(colormap(2.0), Color::rgb(253, 231, 37));
        assert_eq!(colormap(f64::NAN), colormap(0.0));
    }

    #[test]
    fn bars_start_at_zero_and_scale_with_their_values() {
        let c = PALETTE[2];
        let chart = BarChart {
            title: "bars".into(),
            ylabel: "v".into(),
            categories: vec!["a".into(), "b".into()],
            // No label: no legend, whose key would share the bars' colour.
            series: vec![(String::new(), vec![1.0, 2.0], c)],
            limits: Vec::new(),
        };
        let mut fig = Figure::new(400, 300);
        let whole = Region::of(&fig);
        chart.draw(&mut fig, whole);
        let r = fig.rasterize();
        // Green: the bars (fill and outline); nothing else in the chart is.
        let is_c = |x: usize, y: usize| {
            let i = 4 * (y * r.width + x);
            let (red, g, b) = (r.rgba[i], r.rgba[i + 1], r.rgba[i + 2]);
            g > red.saturating_add(40) && g > b.saturating_add(40)
        };
        // Vertical extent of the bars' colour in the left and right halves of the plot.
        let extent = |x0: usize, x1: usize| {
            let rows: Vec<usize> = (0..r.height)
                .filter(|&y| (x0..x1).any(|x| is_c(x, y)))
                .collect();
            (rows[0], rows[rows.len() - 1])
        };
        let (a_top, a_bottom) = extent(60, 230);
        let (b_top, b_bottom) = extent(230, 390);
        assert!(a_bottom.abs_diff(b_bottom) <= 1, "both bars stand on zero");
        let (ha, hb) = ((a_bottom - a_top) as f64, (b_bottom - b_top) as f64);
        assert!((hb / ha - 2.0).abs() < 0.1, "heights {ha} and {hb}");
    }
}
