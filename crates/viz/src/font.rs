//! Text for figures: DejaVu Sans (embedded, `fonts/LICENSE-DejaVu.txt`), laid out with its
//! advances and kerning and rasterised from its outlines by `ab_glyph`, so that PNG figures
//! need no system fonts and print every character the font has (descenders, dashes, Greek,
//! `≤`, `×`, sub- and superscripts).
//!
//! A text's `size` is its cap height in pixels, roughly: the font's em is
//! [`EM_PER_SIZE`] × `size`. SVG output names the same font and em.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, Glyph, GlyphId, PxScale, ScaleFont, point};

/// DejaVu Sans 2.37, unmodified.
static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The font's em in pixels per unit of text size (DejaVu Sans's cap height is 0.729 em, so a
/// capital letter is 0.98 × `size` tall).
pub const EM_PER_SIZE: f64 = 1.35;

/// The SVG `font-family` that matches the PNG output.
pub const SVG_FAMILY: &str = "'DejaVu Sans', Verdana, sans-serif";

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        // The embedded file is checked by `the_embedded_font_parses` below; a failure here is
        // a build defect, never an input error.
        #[allow(clippy::expect_used)]
        FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses")
    })
}

/// The `ab_glyph` scale for a text size (its em, converted to ascent − descent).
fn scale(size: f64) -> PxScale {
    let f = font();
    let em = (size.max(0.0) * EM_PER_SIZE) as f32;
    let units_per_em = f.units_per_em().unwrap_or(2048.0);
    PxScale::from(em * f.height_unscaled() / units_per_em)
}

/// A line of text laid out once: its glyphs with the baseline at y = 0 and the origin at
/// x = 0, and its advance.
#[derive(Debug, Clone)]
pub struct Line {
    glyphs: Vec<Glyph>,
    width: f32,
}

/// `text` at `size`, laid out with the font's advances and kerning.
pub fn line(text: &str, size: f64) -> Line {
    let f = font();
    let sf = f.as_scaled(scale(size));
    let mut glyphs = Vec::with_capacity(text.len());
    let mut x = 0.0;
    let mut prev: Option<GlyphId> = None;
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            x += sf.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(sf.scale(), point(x, 0.0)));
        x += sf.h_advance(id);
        prev = Some(id);
    }
    Line { glyphs, width: x }
}

/// Width in pixels of `text` drawn at `size`.
pub fn width(text: &str, size: f64) -> f64 {
    line(text, size).width()
}

/// Ascent of the font above the baseline at `size`, in pixels.
pub fn ascent(size: f64) -> f64 {
    f64::from(font().as_scaled(scale(size)).ascent())
}

/// Descent of the font below the baseline at `size`, in pixels (positive).
pub fn descent(size: f64) -> f64 {
    -f64::from(font().as_scaled(scale(size)).descent())
}

/// A line of text rasterised to coverage: `width` × `height` values in 0–1, row by row, whose
/// pixel (0, 0) lies `left` pixels right of the text's origin and `top` pixels below its
/// baseline (so `top` is negative).
#[derive(Debug, Clone, PartialEq)]
pub struct Coverage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Offset of column 0 from the origin, in whole pixels.
    pub left: i64,
    /// Offset of row 0 from the baseline, in whole pixels.
    pub top: i64,
    /// Coverage, `height` rows of `width`.
    pub values: Vec<f32>,
}

/// Rasterises `text` at `size`, its origin at the fractional pixel offset `frac` (0–1);
/// `None` when nothing would be drawn ([`Line::rasterize`]).
pub fn rasterize(text: &str, size: f64, frac: f64) -> Option<Coverage> {
    line(text, size).rasterize(frac)
}

impl Line {
    /// Its advance, pixels.
    pub fn width(&self) -> f64 {
        f64::from(self.width)
    }

    /// The line rasterised with its origin at the fractional pixel offset `frac` (0–1), so
    /// that glyphs keep sub-pixel positions; `None` when nothing would be drawn (empty text,
    /// spaces).
    pub fn rasterize(&self, frac: f64) -> Option<Coverage> {
        let f = font();
        let outlined: Vec<_> = self
            .glyphs
            .iter()
            .filter_map(|g| {
                let mut g = g.clone();
                g.position.x += frac as f32;
                f.outline_glyph(g)
            })
            .collect();
        let (mut x0, mut y0, mut x1, mut y1) = (i64::MAX, i64::MAX, i64::MIN, i64::MIN);
        for g in &outlined {
            let b = g.px_bounds();
            x0 = x0.min(b.min.x.floor() as i64);
            y0 = y0.min(b.min.y.floor() as i64);
            x1 = x1.max(b.max.x.ceil() as i64);
            y1 = y1.max(b.max.y.ceil() as i64);
        }
        if outlined.is_empty() || x1 <= x0 || y1 <= y0 {
            return None;
        }
        let (w, h) = ((x1 - x0) as usize, (y1 - y0) as usize);
        let mut values = vec![0.0f32; w * h];
        for g in &outlined {
            let b = g.px_bounds();
            let (gx, gy) = (b.min.x.floor() as i64 - x0, b.min.y.floor() as i64 - y0);
            g.draw(|x, y, c| {
                let (px, py) = (gx + i64::from(x), gy + i64::from(y));
                if px >= 0 && py >= 0 && (px as usize) < w && (py as usize) < h {
                    let v = &mut values[py as usize * w + px as usize];
                    // Glyphs of a line rarely overlap; where they do (kerning), the darker
                    // wins.
                    *v = v.max(c.clamp(0.0, 1.0));
                }
            });
        }
        Some(Coverage {
            width: w,
            height: h,
            left: x0,
            top: y0,
            values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses() {
        assert!(FontRef::try_from_slice(DEJAVU_SANS).is_ok());
    }

    #[test]
    fn widths_grow_with_text_and_size() {
        assert_eq!(width("", 10.0), 0.0);
        let a = width("ab", 10.0);
        assert!(a > 0.0);
        assert!(width("abc", 10.0) > a);
        assert!((width("ab", 20.0) - 2.0 * a).abs() < 0.01 * a);
    }

    #[test]
    fn capitals_are_about_size_tall_and_descenders_go_below_the_baseline() {
        let cap = rasterize("H", 20.0, 0.0).expect("H draws");
        // Cap height 0.729 em at 1.35 em per size: 19.7 px, plus anti-aliased edges.
        assert!((19..=21).contains(&cap.height), "{}", cap.height);
        assert!(cap.top + cap.height as i64 <= 1, "H sits on the baseline");
        let g = rasterize("g", 20.0, 0.0).expect("g draws");
        assert!(
            g.top + g.height as i64 >= 4,
            "g descends below the baseline"
        );
    }

    #[test]
    fn the_characters_a_figure_needs_have_glyphs() {
        for ch in ['—', '–', '×', '≤', '≥', 'σ', 'Θ', '₀', '²', '°', 'µ'] {
            assert_ne!(font().glyph_id(ch).0, 0, "{ch} has no glyph");
        }
    }

    #[test]
    fn spaces_draw_nothing_but_advance() {
        assert!(rasterize("   ", 12.0, 0.0).is_none());
        assert!(width("   ", 12.0) > 0.0);
    }
}
