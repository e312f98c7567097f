//! A figure is a recorded list of drawing commands in pixel coordinates (origin top-left),
//! rendered either by the crate's own anti-aliased rasteriser to PNG or to SVG.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use crate::font;

/// An sRGB colour with alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
    /// Alpha (255 opaque).
    pub a: u8,
}

impl Color {
    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b, a: 255 }
    }
    /// A colour with alpha.
    pub const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color {
        Color { r, g, b, a }
    }
    /// The same colour with another alpha.
    pub const fn with_alpha(self, a: u8) -> Color {
        Color { a, ..self }
    }
    /// Black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// White.
    pub const WHITE: Color = Color::rgb(255, 255, 255);

    fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
    fn opacity(self) -> f64 {
        f64::from(self.a) / 255.0
    }
}

/// Horizontal alignment of text at its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at the point.
    Start,
    /// Text is centred on the point.
    Middle,
    /// Text ends at the point.
    End,
}

/// A stroke: colour, width in pixels and optional dash length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub color: Color,
    /// Width, pixels.
    pub width: f64,
    /// Dash and gap length, pixels (solid when `None`).
    pub dash: Option<f64>,
}

impl Stroke {
    /// A solid stroke.
    pub fn solid(color: Color, width: f64) -> Stroke {
        Stroke {
            color,
            width,
            dash: None,
        }
    }
    /// A dashed stroke.
    pub fn dashed(color: Color, width: f64, dash: f64) -> Stroke {
        Stroke {
            color,
            width,
            dash: Some(dash),
        }
    }
}

/// An RGBA raster to place in a figure (e.g. a map).
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGBA bytes, row-major from the top.
    pub rgba: Vec<u8>,
}

#[derive(Debug, Clone)]
enum Cmd {
    Rect {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: Option<Color>,
        stroke: Option<Stroke>,
    },
    Path {
        pts: Vec<(f64, f64)>,
        stroke: Stroke,
    },
    Polygon {
        pts: Vec<(f64, f64)>,
        fill: Color,
        stroke: Option<Stroke>,
    },
    Circle {
        cx: f64,
        cy: f64,
        r: f64,
        fill: Option<Color>,
        stroke: Option<Stroke>,
    },
    Text {
        x: f64,
        y: f64,
        text: String,
        size: f64,
        color: Color,
        anchor: Anchor,
        vertical: bool,
    },
    Image {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        raster: Arc<Raster>,
    },
}

/// Errors writing a figure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    /// The file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("PNG encoding: {0}")]
    Png(String),
    /// The extension is neither `.png` nor `.svg`.
    #[error("{0}: figures are written as .png or .svg")]
    Format(String),
}

/// A figure: a canvas size, a background and the drawing commands in order.
#[derive(Debug, Clone)]
pub struct Figure {
    width: usize,
    height: usize,
    background: Color,
    cmds: Vec<Cmd>,
}

impl Figure {
    /// An empty figure of `width` × `height` pixels on a white background.
    pub fn new(width: usize, height: usize) -> Figure {
        Figure {
            width: width.max(1),
            height: height.max(1),
            background: Color::WHITE,
            cmds: Vec::new(),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Sets the background colour.
    pub fn background(&mut self, c: Color) -> &mut Self {
        self.background = c;
        self
    }

    /// A rectangle (top-left `(x, y)`).
    pub fn rect(
        &mut self,
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: Option<Color>,
        stroke: Option<Stroke>,
    ) -> &mut Self {
        self.cmds.push(Cmd::Rect {
            x,
            y,
            w,
            h,
            fill,
            stroke,
        });
        self
    }

    /// A polyline.
    pub fn path(&mut self, pts: Vec<(f64, f64)>, stroke: Stroke) -> &mut Self {
        if pts.len() >= 2 {
            self.cmds.push(Cmd::Path { pts, stroke });
        }
        self
    }

    /// A line segment.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), stroke: Stroke) -> &mut Self {
        self.path(vec![a, b], stroke)
    }

    /// A filled polygon.
    pub fn polygon(
        &mut self,
        pts: Vec<(f64, f64)>,
        fill: Color,
        stroke: Option<Stroke>,
    ) -> &mut Self {
        if pts.len() >= 3 {
            self.cmds.push(Cmd::Polygon { pts, fill, stroke });
        }
        self
    }

    /// A circle.
    pub fn circle(
        &mut self,
        cx: f64,
        cy: f64,
        r: f64,
        fill: Option<Color>,
        stroke: Option<Stroke>,
    ) -> &mut Self {
        self.cmds.push(Cmd::Circle {
            cx,
            cy,
            r,
            fill,
            stroke,
        });
        self
    }

    /// An arrow from `a` to `b` with a head of `head` pixels.
    pub fn arrow(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        color: Color,
        width: f64,
        head: f64,
    ) -> &mut Self {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-9 {
            return self;
        }
        let (ux, uy) = (dx / len, dy / len);
        let h = head.min(len);
        let base = (b.0 - ux * h, b.1 - uy * h);
        self.line(a, base, Stroke::solid(color, width));
        self.polygon(
            vec![
                b,
                (base.0 - uy * h * 0.45, base.1 + ux * h * 0.45),
                (base.0 + uy * h * 0.45, base.1 - ux * h * 0.45),
            ],
            color,
            None,
        )
    }

    /// Text with its baseline-left (or middle/end) at `(x, y)`; `size` is about the height of
    /// a capital letter in pixels (the font's em is [`font::EM_PER_SIZE`] × `size`; descenders
    /// reach below `y`).
    pub fn text(
        &mut self,
        x: f64,
        y: f64,
        text: impl Into<String>,
        size: f64,
        color: Color,
        anchor: Anchor,
    ) -> &mut Self {
        self.cmds.push(Cmd::Text {
            x,
            y,
            text: text.into(),
            size,
            color,
            anchor,
            vertical: false,
        });
        self
    }

    /// Text running bottom to top (for y-axis labels), centred on `(x, y)` when `Middle`.
    pub fn vertical_text(
        &mut self,
        x: f64,
        y: f64,
        text: impl Into<String>,
        size: f64,
        color: Color,
        anchor: Anchor,
    ) -> &mut Self {
        self.cmds.push(Cmd::Text {
            x,
            y,
            text: text.into(),
            size,
            color,
            anchor,
            vertical: true,
        });
        self
    }

    /// An RGBA raster scaled into the rectangle at `(x, y)` of size `w` × `h`.
    pub fn image(&mut self, x: f64, y: f64, w: f64, h: f64, raster: Arc<Raster>) -> &mut Self {
        self.cmds.push(Cmd::Image { x, y, w, h, raster });
        self
    }

    /// Width in pixels of `text` drawn at `size`.
    pub fn text_width(text: &str, size: f64) -> f64 {
        font::width(text, size)
    }

    /// Writes the figure as `.png` or `.svg` (by extension).
    pub fn save(&self, path: &Path) -> Result<(), FigureError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let bytes = match ext.as_deref() {
            Some("png") => self.to_png()?,
            Some("svg") => self.to_svg().into_bytes(),
            _ => return Err(FigureError::Format(path.display().to_string())),
        };
        std::fs::write(path, bytes).map_err(|source| FigureError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// The figure rendered to PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, FigureError> {
        let px = self.rasterize();
        encode_png(self.width, self.height, &px.rgba)
    }

    /// The figure rendered to an RGBA raster.
    pub fn rasterize(&self) -> Raster {
        let mut p = Pixmap::new(self.width, self.height, self.background);
        for c in &self.cmds {
            p.draw(c);
        }
        Raster {
            width: self.width,
            height: self.height,
            rgba: p.data,
        }
    }

    /// The figure as SVG text (text names DejaVu Sans at the PNG's em, [`font::SVG_FAMILY`]).
    pub fn to_svg(&self) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#,
            w = self.width,
            h = self.height
        );
        let _ = write!(
            s,
            r#"<rect width="100%" height="100%" fill="{}" fill-opacity="{:.3}"/>"#,
            self.background.hex(),
            self.background.opacity()
        );
        for c in &self.cmds {
            svg_cmd(&mut s, c);
        }
        s.push_str("</svg>\n");
        s
    }
}

fn stroke_attr(st: &Option<Stroke>) -> String {
    match st {
        None => r#" stroke="none""#.to_string(),
        Some(st) => {
            let mut a = format!(
                r#" stroke="{}" stroke-opacity="{:.3}" stroke-width="{:.2}""#,
                st.color.hex(),
                st.color.opacity(),
                st.width
            );
            if let Some(d) = st.dash {
                let _ = write!(a, r#" stroke-dasharray="{d:.1},{d:.1}""#);
            }
            a
        }
    }
}

fn fill_attr(f: &Option<Color>) -> String {
    match f {
        None => r#" fill="none""#.to_string(),
        Some(c) => format!(r#" fill="{}" fill-opacity="{:.3}""#, c.hex(), c.opacity()),
    }
}

fn points_attr(pts: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(pts.len() * 14);
    for (i, (x, y)) in pts.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.2},{y:.2}");
    }
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn svg_cmd(s: &mut String, c: &Cmd) {
    match c {
        Cmd::Rect {
            x,
            y,
            w,
            h,
            fill,
            stroke,
        } => {
            let _ = write!(
                s,
                r#"<rect x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}"{}{}/>"#,
                fill_attr(fill),
                stroke_attr(stroke)
            );
        }
        Cmd::Path { pts, stroke } => {
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke-linejoin="round" stroke-linecap="round"{}/>"#,
                points_attr(pts),
                stroke_attr(&Some(*stroke))
            );
        }
        Cmd::Polygon { pts, fill, stroke } => {
            let _ = write!(
                s,
                r#"<polygon points="{}"{}{}/>"#,
                points_attr(pts),
                fill_attr(&Some(*fill)),
                stroke_attr(stroke)
            );
        }
        Cmd::Circle {
            cx,
            cy,
            r,
            fill,
            stroke,
        } => {
            let _ = write!(
                s,
                r#"<circle cx="{cx:.2}" cy="{cy:.2}" r="{r:.2}"{}{}/>"#,
                fill_attr(fill),
                stroke_attr(stroke)
            );
        }
        Cmd::Text {
            x,
            y,
            text,
            size,
            color,
            anchor,
            vertical,
        } => {
            let a = match anchor {
                Anchor::Start => "start",
                Anchor::Middle => "middle",
                Anchor::End => "end",
            };
            let rot = if *vertical {
                format!(r#" transform="rotate(-90 {x:.2} {y:.2})""#)
            } else {
                String::new()
            };
            let _ = write!(
                s,
                r#"<text x="{x:.2}" y="{y:.2}" font-family="{}" font-size="{:.1}" fill="{}" fill-opacity="{:.3}" text-anchor="{a}"{rot}>{}</text>"#,
                font::SVG_FAMILY,
                size * font::EM_PER_SIZE,
                color.hex(),
                color.opacity(),
                escape(text)
            );
        }
        Cmd::Image { x, y, w, h, raster } => {
            let png = encode_png(raster.width, raster.height, &raster.rgba).unwrap_or_default();
            let _ = write!(
                s,
                r#"<image x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{}"/>"#,
                base64(&png)
            );
        }
    }
}

fn encode_png(width: usize, height: usize, rgba: &[u8]) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width as u32, height as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        // fdeflate's fast mode: a figure of flat colours compresses well with it, in a fraction
        // of the default mode's time.
        enc.set_compression(png::Compression::Fast);
        let mut w = enc
            .write_header()
            .map_err(|e| FigureError::Png(e.to_string()))?;
        w.write_image_data(rgba)
            .map_err(|e| FigureError::Png(e.to_string()))?;
    }
    Ok(out)
}

fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        s.push(T[(n >> 18) as usize & 63] as char);
        s.push(T[(n >> 12) as usize & 63] as char);
        s.push(if chunk.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        s.push(if chunk.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    s
}

/// The software rasteriser: straight RGBA, "over" compositing, analytic coverage for strokes
/// and circles, 4 × 4 supersampling for polygons.
struct Pixmap {
    w: usize,
    h: usize,
    data: Vec<u8>,
}

impl Pixmap {
    fn new(w: usize, h: usize, bg: Color) -> Pixmap {
        let mut data = Vec::with_capacity(w * h * 4);
        for _ in 0..w * h {
            data.extend_from_slice(&[bg.r, bg.g, bg.b, bg.a]);
        }
        Pixmap { w, h, data }
    }

    #[inline]
    fn blend(&mut self, x: usize, y: usize, c: Color, coverage: f64) {
        let a = f64::from(c.a) / 255.0 * coverage.clamp(0.0, 1.0);
        if a <= 0.0 {
            return;
        }
        let i = (y * self.w + x) * 4;
        let d = &mut self.data[i..i + 4];
        if a >= 1.0 {
            // Opaque over anything: the formula below gives the source colour exactly.
            d.copy_from_slice(&[c.r, c.g, c.b, 255]);
            return;
        }
        let da = f64::from(d[3]) / 255.0;
        let oa = a + da * (1.0 - a);
        let mix = |s: u8, t: u8| -> u8 {
            if oa <= 0.0 {
                0
            } else {
                ((f64::from(s) * a + f64::from(t) * da * (1.0 - a)) / oa)
                    .round()
                    .clamp(0.0, 255.0) as u8
            }
        };
        d[0] = mix(c.r, d[0]);
        d[1] = mix(c.g, d[1]);
        d[2] = mix(c.b, d[2]);
        d[3] = (oa * 255.0).round() as u8;
    }

    fn bbox(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<(usize, usize, usize, usize)> {
        let xa = x0.floor().max(0.0);
        let ya = y0.floor().max(0.0);
        let xb = x1.ceil().min(self.w as f64);
        let yb = y1.ceil().min(self.h as f64);
        if !(xa < xb && ya < yb) {
            return None;
        }
        Some((xa as usize, ya as usize, xb as usize, yb as usize))
    }

    /// Blends `c` with a coverage computed per pixel centre inside a box.
    fn cover(&mut self, bb: (f64, f64, f64, f64), c: Color, coverage: impl Fn(f64, f64) -> f64) {
        if let Some((x0, y0, x1, y1)) = self.bbox(bb.0, bb.1, bb.2, bb.3) {
            for y in y0..y1 {
                for x in x0..x1 {
                    let cov = coverage(x as f64 + 0.5, y as f64 + 0.5);
                    if cov > 0.0 {
                        self.blend(x, y, c, cov);
                    }
                }
            }
        }
    }

    fn stroke_path(&mut self, pts: &[(f64, f64)], st: &Stroke) {
        let pieces = match st.dash {
            Some(d) if d > 0.0 => dash(pts, d),
            _ => vec![pts.to_vec()],
        };
        let hw = (st.width * 0.5).max(0.35);
        for piece in pieces {
            if piece.len() < 2 {
                continue;
            }
            let (mut x0, mut y0, mut x1, mut y1) = (
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            );
            for &(x, y) in &piece {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x);
                y1 = y1.max(y);
            }
            let Some((bx0, by0, bx1, by1)) =
                self.bbox(x0 - hw - 1.0, y0 - hw - 1.0, x1 + hw + 1.0, y1 + hw + 1.0)
            else {
                continue;
            };
            // Per-piece coverage buffer so that joints are not blended twice.
            let bw = bx1 - bx0;
            let mut cov = vec![0.0f32; bw * (by1 - by0)];
            for seg in piece.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let Some((sx0, sy0, sx1, sy1)) = self.bbox(
                    a.0.min(b.0) - hw - 1.0,
                    a.1.min(b.1) - hw - 1.0,
                    a.0.max(b.0) + hw + 1.0,
                    a.1.max(b.1) + hw + 1.0,
                ) else {
                    continue;
                };
                for y in sy0..sy1 {
                    for x in sx0..sx1 {
                        let d = seg_dist((x as f64 + 0.5, y as f64 + 0.5), a, b) - hw;
                        let c = (0.5 - d).clamp(0.0, 1.0) as f32;
                        let k = (y - by0) * bw + (x - bx0);
                        if c > cov[k] {
                            cov[k] = c;
                        }
                    }
                }
            }
            for y in by0..by1 {
                for x in bx0..bx1 {
                    let c = cov[(y - by0) * bw + (x - bx0)];
                    if c > 0.0 {
                        self.blend(x, y, st.color, f64::from(c));
                    }
                }
            }
        }
    }

    fn fill_polygon(&mut self, pts: &[(f64, f64)], c: Color) {
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        self.cover((x0, y0, x1, y1), c, |px, py| {
            let mut hits = 0;
            for sy in 0..4 {
                for sx in 0..4 {
                    let (qx, qy) = (
                        px - 0.5 + (sx as f64 + 0.5) / 4.0,
                        py - 0.5 + (sy as f64 + 0.5) / 4.0,
                    );
                    if inside(pts, qx, qy) {
                        hits += 1;
                    }
                }
            }
            f64::from(hits) / 16.0
        });
    }

    /// A laid-out line of text whose origin is `offset` pixels along the line from `(x, y)`
    /// (the anchor's shift), horizontal or reading bottom to top.
    fn text(
        &mut self,
        x: f64,
        y: f64,
        offset: f64,
        line: &font::Line,
        color: Color,
        vertical: bool,
    ) {
        // Along the line the origin keeps its fractional position; across it the baseline
        // snaps to a pixel row (or column), which keeps horizontal strokes sharp.
        let (origin, across) = if vertical {
            (y - offset, x.round())
        } else {
            (x + offset, y.round())
        };
        let whole = if vertical {
            origin.ceil()
        } else {
            origin.floor()
        };
        let Some(cov) = line.rasterize((origin - whole).abs()) else {
            return;
        };
        for r in 0..cov.height {
            for c in 0..cov.width {
                let v = cov.values[r * cov.width + c];
                if v <= 0.0 {
                    continue;
                }
                let along = cov.left + c as i64;
                let down = cov.top + r as i64;
                let (px, py) = if vertical {
                    (across as i64 + down, whole as i64 - along - 1)
                } else {
                    (whole as i64 + along, across as i64 + down)
                };
                if px >= 0 && py >= 0 && (px as usize) < self.w && (py as usize) < self.h {
                    self.blend(px as usize, py as usize, color, f64::from(v));
                }
            }
        }
    }

    fn draw(&mut self, c: &Cmd) {
        match c {
            Cmd::Rect {
                x,
                y,
                w,
                h,
                fill,
                stroke,
            } => {
                if let Some(f) = fill {
                    let (x0, y0, x1, y1) = (*x, *y, x + w, y + h);
                    self.cover((x0, y0, x1, y1), *f, |px, py| {
                        let cx = (px + 0.5).min(x1) - (px - 0.5).max(x0);
                        let cy = (py + 0.5).min(y1) - (py - 0.5).max(y0);
                        cx.max(0.0) * cy.max(0.0)
                    });
                }
                if let Some(st) = stroke {
                    self.stroke_path(
                        &[(*x, *y), (x + w, *y), (x + w, y + h), (*x, y + h), (*x, *y)],
                        st,
                    );
                }
            }
            Cmd::Path { pts, stroke } => self.stroke_path(pts, stroke),
            Cmd::Polygon { pts, fill, stroke } => {
                self.fill_polygon(pts, *fill);
                if let Some(st) = stroke {
                    let mut closed = pts.clone();
                    closed.push(pts[0]);
                    self.stroke_path(&closed, st);
                }
            }
            Cmd::Circle {
                cx,
                cy,
                r,
                fill,
                stroke,
            } => {
                if let Some(f) = fill {
                    self.cover(
                        (cx - r - 1.0, cy - r - 1.0, cx + r + 1.0, cy + r + 1.0),
                        *f,
                        |px, py| {
                            let d = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt() - r;
                            (0.5 - d).clamp(0.0, 1.0)
                        },
                    );
                }
                if let Some(st) = stroke {
                    if st.dash.is_some() {
                        let n = ((r * std::f64::consts::TAU) / 2.0).clamp(24.0, 2000.0) as usize;
                        let ring: Vec<(f64, f64)> = (0..=n)
                            .map(|i| {
                                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                                (cx + r * a.cos(), cy + r * a.sin())
                            })
                            .collect();
                        self.stroke_path(&ring, st);
                    } else {
                        let hw = (st.width * 0.5).max(0.35);
                        self.cover(
                            (
                                cx - r - hw - 1.0,
                                cy - r - hw - 1.0,
                                cx + r + hw + 1.0,
                                cy + r + hw + 1.0,
                            ),
                            st.color,
                            |px, py| {
                                let d =
                                    (((px - cx).powi(2) + (py - cy).powi(2)).sqrt() - r).abs() - hw;
                                (0.5 - d).clamp(0.0, 1.0)
                            },
                        );
                    }
                }
            }
            Cmd::Text {
                x,
                y,
                text,
                size,
                color,
                anchor,
                vertical,
            } => {
                let line = font::line(text, *size);
                let offset = match anchor {
                    Anchor::Start => 0.0,
                    Anchor::Middle => -line.width() / 2.0,
                    Anchor::End => -line.width(),
                };
                self.text(*x, *y, offset, &line, *color, *vertical);
            }
            Cmd::Image { x, y, w, h, raster } => {
                if raster.width == 0 || raster.height == 0 {
                    return;
                }
                if let Some((x0, y0, x1, y1)) = self.bbox(*x, *y, x + w, y + h) {
                    for py in y0..y1 {
                        let v = ((py as f64 + 0.5 - y) / h * raster.height as f64).floor();
                        if v < 0.0 || v >= raster.height as f64 {
                            continue;
                        }
                        for px in x0..x1 {
                            let u = ((px as f64 + 0.5 - x) / w * raster.width as f64).floor();
                            if u < 0.0 || u >= raster.width as f64 {
                                continue;
                            }
                            let i = (v as usize * raster.width + u as usize) * 4;
                            let s = &raster.rgba[i..i + 4];
                            self.blend(px, py, Color::rgba(s[0], s[1], s[2], s[3]), 1.0);
                        }
                    }
                }
            }
        }
    }
}

fn seg_dist(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

fn inside(pts: &[(f64, f64)], x: f64, y: f64) -> bool {
    let mut c = false;
    let n = pts.len();
    let mut j = n - 1;
    for i in 0..n {
        let (xi, yi) = pts[i];
        let (xj, yj) = pts[j];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            c = !c;
        }
        j = i;
    }
    c
}

/// Splits a polyline into dashes of length `d` separated by gaps of `d`.
fn dash(pts: &[(f64, f64)], d: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = vec![pts[0]];
    let mut on = true;
    let mut left = d;
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut seg = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while seg > left {
            let t = left / seg;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if on {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            on = !on;
            seg -= left;
            a = p;
            left = d;
        }
        left -= seg;
        if on {
            cur.push(b);
        } else {
            cur.clear();
            cur.push(b);
        }
    }
    if on && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn px(r: &Raster, x: usize, y: usize) -> [u8; 4] {
        let i = (y * r.width + x) * 4;
        [r.rgba[i], r.rgba[i + 1], r.rgba[i + 2], r.rgba[i + 3]]
    }

    #[test]
    fn shapes_land_where_drawn() {
        let mut f = Figure::new(40, 30);
        f.rect(0.0, 0.0, 10.0, 10.0, Some(Color::rgb(255, 0, 0)), None);
        f.line(
            (20.0, 5.0),
            (39.0, 5.0),
            Stroke::solid(Color::rgb(0, 0, 255), 2.0),
        );
        f.circle(30.0, 20.0, 5.0, Some(Color::rgb(0, 255, 0)), None);
        let r = f.rasterize();
        assert_eq!(px(&r, 5, 5), [255, 0, 0, 255]);
        assert_eq!(px(&r, 30, 5)[2], 255);
        assert_eq!(px(&r, 30, 20), [0, 255, 0, 255]);
        assert_eq!(px(&r, 15, 25), [255, 255, 255, 255]);
    }

    #[test]
    fn text_draws_pixels_and_svg_is_well_formed() {
        let mut f = Figure::new(80, 20);
        f.text(2.0, 16.0, "Hi 42", 14.0, Color::BLACK, Anchor::Start);
        let r = f.rasterize();
        let dark = r.rgba.chunks(4).filter(|p| p[0] < 128).count();
        assert!(dark > 20, "{dark}");
        let svg = f.to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(">Hi 42</text>"));
        let png = f.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn dashes_split_lines() {
        let d = dash(&[(0.0, 0.0), (10.0, 0.0)], 2.0);
        assert_eq!(d.len(), 3);
        assert!((d[0][1].0 - 2.0).abs() < 1e-12);
        assert!((d[1][0].0 - 4.0).abs() < 1e-12);
    }

    #[test]
    fn base64_matches_known_values() {
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
    }

    #[test]
    fn unknown_extension_is_an_error() {
        let e = Figure::new(2, 2).save(Path::new("x.bmp")).unwrap_err();
        assert!(e.to_string().contains(".png or .svg"));
    }
}
