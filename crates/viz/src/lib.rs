//! Figures for ARMSP-rs without system dependencies: drawing commands recorded in a
//! [`Figure`] and rendered by the crate's own anti-aliased rasteriser (with a built-in 5 × 7
//! bitmap font) to PNG, or written as SVG; [`plot`] adds line charts and box plots.
//!
//! ```
//! use armsp_viz::{Color, Figure, Stroke, Anchor};
//! let mut f = Figure::new(120, 60);
//! f.line((10.0, 50.0), (110.0, 10.0), Stroke::solid(Color::rgb(200, 0, 0), 2.0));
//! f.text(10.0, 20.0, "route", 10.0, Color::BLACK, Anchor::Start);
//! let png = f.to_png().unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

mod figure;
pub mod font;
pub mod plot;

pub use figure::{Anchor, Color, Figure, FigureError, Raster, Stroke};
