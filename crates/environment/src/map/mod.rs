//! The terrain map: a raster of cells holding `0` (coast/land, forbidden), `(0, 0.35]`
//! (uncertain/risky water) or `1` (open water), as in thesis §4.2.1 and SPEC §2.1.

pub mod chart;
pub mod kmeans;
pub mod raster;
pub mod synthetic;

use std::ops::ControlFlow;

use crate::error::{EnvError, Result};
use crate::geo::GeoReference;

/// Largest value an uncertain (risky) cell may hold; open water is exactly `1`.
pub const UNCERTAIN_MAX: f32 = 0.35;

/// What a cell is, from its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellClass {
    /// Coast or land: forbidden.
    Coast,
    /// Uncertain or risky water: allowed with a risk penalty.
    Uncertain,
    /// Open water.
    Water,
}

impl CellClass {
    /// The class of a cell value.
    pub fn of(value: f32) -> CellClass {
        if value <= 0.0 {
            CellClass::Coast
        } else if value < 1.0 {
            CellClass::Uncertain
        } else {
            CellClass::Water
        }
    }
}

/// A terrain raster in a local frame: `x` east and `y` north in metres from the map's
/// south-west corner; cell `(ix, iy)` covers `[ix·c, (ix+1)·c) × [iy·c, (iy+1)·c)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainMap {
    nx: usize,
    ny: usize,
    cell_m: f64,
    /// Row-major values, `iy * nx + ix`, row 0 the southernmost.
    values: Vec<f32>,
    /// South-west corner of this map in the frame of the chart it was cut from, metres.
    origin_m: (f64, f64),
    /// Name of the source (chart file name or `synthetic-<seed>`).
    source: String,
    /// Georeference of this map (already shifted to the window for crops).
    georef: Option<GeoReference>,
}

impl TerrainMap {
    /// A map from raw values (row 0 south). Values must be finite and in `[0, 1]`.
    pub fn from_values(nx: usize, ny: usize, cell_m: f64, values: Vec<f32>) -> Result<Self> {
        if nx == 0 || ny == 0 || values.len() != nx * ny {
            return Err(EnvError::OutOfMap(format!(
                "a {nx} × {ny} map needs {} values, got {}",
                nx * ny,
                values.len()
            )));
        }
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(crate::error::ConfigError::new("map.cell_m", cell_m, "> 0").into());
        }
        if let Some(v) = values
            .iter()
            .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
        {
            return Err(EnvError::OutOfMap(format!("cell value {v} outside [0, 1]")));
        }
        Ok(Self {
            nx,
            ny,
            cell_m,
            values,
            origin_m: (0.0, 0.0),
            source: "raw".to_string(),
            georef: None,
        })
    }

    /// Sets the source name and georeference (builder style).
    pub fn with_source(mut self, source: impl Into<String>, georef: Option<GeoReference>) -> Self {
        self.source = source.into();
        self.georef = georef;
        self
    }

    /// Sets where this map's south-west corner lies in its source chart's frame (builder).
    pub fn with_origin(mut self, origin_m: (f64, f64)) -> Self {
        self.origin_m = origin_m;
        self
    }

    /// Number of cells east-west.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of cells north-south.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Cell size in metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }
    /// Width in metres.
    pub fn width_m(&self) -> f64 {
        self.nx as f64 * self.cell_m
    }
    /// Height in metres.
    pub fn height_m(&self) -> f64 {
        self.ny as f64 * self.cell_m
    }
    /// All values, row-major from the south.
    pub fn values(&self) -> &[f32] {
        &self.values
    }
    /// South-west corner of this map in its source chart's frame, metres.
    pub fn origin_m(&self) -> (f64, f64) {
        self.origin_m
    }
    /// Name of the source chart (or synthetic generator).
    pub fn source(&self) -> &str {
        &self.source
    }
    /// Georeference of this map, if its source had one.
    pub fn georef(&self) -> Option<&GeoReference> {
        self.georef.as_ref()
    }

    /// Value of cell `(ix, iy)`.
    #[inline]
    pub fn cell_value(&self, ix: usize, iy: usize) -> f32 {
        self.values[iy * self.nx + ix]
    }

    /// The cell containing `(x, y)`, if inside the map.
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        if !(x >= 0.0 && y >= 0.0) {
            return None;
        }
        let ix = (x / self.cell_m) as usize;
        let iy = (y / self.cell_m) as usize;
        (ix < self.nx && iy < self.ny).then_some((ix, iy))
    }

    /// Whether `(x, y)` lies inside the map.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.cell_of(x, y).is_some()
    }

    /// Value of the cell containing `(x, y)` (nearest-cell lookup), `None` outside the map.
    #[inline]
    pub fn value_at(&self, x: f64, y: f64) -> Option<f32> {
        self.cell_of(x, y).map(|(ix, iy)| self.cell_value(ix, iy))
    }

    /// Bilinear interpolation of cell values between cell centres, `None` outside the map.
    pub fn value_bilinear(&self, x: f64, y: f64) -> Option<f64> {
        self.cell_of(x, y)?;
        let fx = (x / self.cell_m - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = (y / self.cell_m - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let ix = (fx as usize).min(self.nx.saturating_sub(2));
        let iy = (fy as usize).min(self.ny.saturating_sub(2));
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let g = |i: usize, j: usize| {
            f64::from(self.cell_value((i).min(self.nx - 1), (j).min(self.ny - 1)))
        };
        Some(
            g(ix, iy) * (1.0 - tx) * (1.0 - ty)
                + g(ix + 1, iy) * tx * (1.0 - ty)
                + g(ix, iy + 1) * (1.0 - tx) * ty
                + g(ix + 1, iy + 1) * tx * ty,
        )
    }

    /// Whether `(x, y)` is inside the map and not coast (uncertain water counts as free).
    #[inline]
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        self.value_at(x, y).is_some_and(|v| v > 0.0)
    }

    /// Whether `(x, y)` is inside the map on open water (value 1).
    pub fn is_open_water(&self, x: f64, y: f64) -> bool {
        self.value_at(x, y).is_some_and(|v| v >= 1.0)
    }

    /// Line of sight over water: every cell the segment `a → b` passes through is inside the
    /// map and not coast.
    pub fn line_of_sight(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        raster::walk_segment(self.nx, self.ny, self.cell_m, a, b, |c, _, _| match c {
            Some((ix, iy)) if self.cell_value(ix, iy) > 0.0 => ControlFlow::Continue(()),
            _ => ControlFlow::Break(()),
        })
    }

    /// Fraction of cells that are coast.
    pub fn coast_fraction(&self) -> f64 {
        self.count(CellClass::Coast) as f64 / self.values.len() as f64
    }

    /// Number of cells of a class.
    pub fn count(&self, class: CellClass) -> usize {
        self.values
            .iter()
            .filter(|&&v| CellClass::of(v) == class)
            .count()
    }

    /// A sub-map of `width` × `height` cells whose south-west cell is `(ix0, iy0)` — the ORPP's
    /// window (thesis: 350 × 350 cells cut from the TAR's 1000 × 1000 map). The crop has its
    /// own local frame; its [`origin_m`](Self::origin_m) records where it lies in the chart.
    pub fn crop(&self, ix0: usize, iy0: usize, width: usize, height: usize) -> Result<TerrainMap> {
        if width == 0 || height == 0 || ix0 + width > self.nx || iy0 + height > self.ny {
            return Err(EnvError::OutOfMap(format!(
                "crop of {width} × {height} cells at ({ix0}, {iy0}) does not fit in a {} × {} map",
                self.nx, self.ny
            )));
        }
        let mut values = Vec::with_capacity(width * height);
        for iy in iy0..iy0 + height {
            values.extend_from_slice(&self.values[iy * self.nx + ix0..iy * self.nx + ix0 + width]);
        }
        let (x0, y0) = (ix0 as f64 * self.cell_m, iy0 as f64 * self.cell_m);
        let (w, h) = (width as f64 * self.cell_m, height as f64 * self.cell_m);
        Ok(TerrainMap {
            nx: width,
            ny: height,
            cell_m: self.cell_m,
            values,
            origin_m: (self.origin_m.0 + x0, self.origin_m.1 + y0),
            source: self.source.clone(),
            georef: self.georef.map(|g| g.window(x0, y0, w, h)),
        })
    }

    /// Distance in metres from every cell centre to the nearest coast-cell centre
    /// (`INFINITY` on a map without coast).
    pub fn coast_distance_m(&self) -> Vec<f64> {
        raster::squared_distance_transform(self.nx, self.ny, |i| self.values[i] <= 0.0)
            .into_iter()
            .map(|d2| d2.sqrt() * self.cell_m)
            .collect()
    }

    /// The coast dilated by a clearance: a cell is blocked when it is coast or its centre lies
    /// closer than `clearance_m + cell/2` to the centre of a coast cell (SPEC §4: the path
    /// keeps `clearance_m` from the coast). Everything outside the map is blocked too.
    pub fn coast_mask(&self, clearance_m: f64) -> CellMask {
        let limit = clearance_m.max(0.0) / self.cell_m + 0.5;
        let limit2 = limit * limit;
        let d2 = raster::squared_distance_transform(self.nx, self.ny, |i| self.values[i] <= 0.0);
        let mut mask = CellMask::empty(self.nx, self.ny, self.cell_m);
        for (i, d) in d2.iter().enumerate() {
            if *d < limit2 {
                mask.set(i);
            }
        }
        mask.with_free_distance()
    }
}

/// A set of blocked cells (bitset) over a map's grid, with segment queries. Outside the grid
/// counts as blocked.
#[derive(Debug, Clone, PartialEq)]
pub struct CellMask {
    nx: usize,
    ny: usize,
    cell_m_bits: u64,
    bits: Vec<u64>,
    /// Distance from each cell centre to the nearest blocked cell centre, metres (`f32::MAX`
    /// without blocked cells); empty until [`with_free_distance`](Self::with_free_distance).
    free: Vec<f32>,
}

impl CellMask {
    /// A mask with no blocked cell.
    pub fn empty(nx: usize, ny: usize, cell_m: f64) -> Self {
        Self {
            nx,
            ny,
            cell_m_bits: cell_m.to_bits(),
            bits: vec![0; (nx * ny).div_ceil(64)],
            free: Vec::new(),
        }
    }

    /// Precomputes each cell's distance to the nearest blocked cell, which lets
    /// [`segment_clear`](Self::segment_clear) accept most short segments in O(1).
    pub fn with_free_distance(mut self) -> Self {
        let c = self.cell_m();
        let d2 = raster::squared_distance_transform(self.nx, self.ny, |i| {
            (self.bits[i / 64] >> (i % 64)) & 1 == 1
        });
        self.free = d2
            .into_iter()
            .map(|d| {
                if d.is_finite() {
                    (d.sqrt() * c) as f32
                } else {
                    f32::MAX
                }
            })
            .collect();
        self
    }

    fn set(&mut self, i: usize) {
        self.bits[i / 64] |= 1 << (i % 64);
    }

    /// Blocks cell `(ix, iy)`.
    pub fn block(&mut self, ix: usize, iy: usize) {
        if ix < self.nx && iy < self.ny {
            self.set(iy * self.nx + ix);
        }
    }

    /// Cell size in metres.
    pub fn cell_m(&self) -> f64 {
        f64::from_bits(self.cell_m_bits)
    }
    /// Grid width in cells.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Grid height in cells.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Whether cell `(ix, iy)` is blocked.
    #[inline]
    pub fn is_blocked_cell(&self, ix: usize, iy: usize) -> bool {
        let i = iy * self.nx + ix;
        (self.bits[i / 64] >> (i % 64)) & 1 == 1
    }

    /// Whether the point `(x, y)` is blocked (or outside the grid).
    #[inline]
    pub fn is_blocked(&self, x: f64, y: f64) -> bool {
        let c = self.cell_m();
        if !(x >= 0.0 && y >= 0.0) {
            return true;
        }
        let (ix, iy) = ((x / c) as usize, (y / c) as usize);
        ix >= self.nx || iy >= self.ny || self.is_blocked_cell(ix, iy)
    }

    /// Number of blocked cells.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether the whole segment `a → b` stays in unblocked cells inside the grid.
    #[inline]
    pub fn segment_clear(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        if !self.free.is_empty() {
            let c = self.cell_m();
            if a.0 >= 0.0 && a.1 >= 0.0 && b.0 >= 0.0 && b.1 >= 0.0 {
                let (ix, iy) = ((a.0 / c) as usize, (a.1 / c) as usize);
                let (jx, jy) = ((b.0 / c) as usize, (b.1 / c) as usize);
                if ix < self.nx && iy < self.ny && jx < self.nx && jy < self.ny {
                    // Every point of the segment is within len + half a diagonal of a's cell
                    // centre; blocked squares are at least (free − half a diagonal) away.
                    let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
                    if f64::from(self.free[iy * self.nx + ix]) > len + c * std::f64::consts::SQRT_2
                    {
                        return true;
                    }
                }
            }
        }
        raster::walk_segment(self.nx, self.ny, self.cell_m(), a, b, |c, _, _| match c {
            Some((ix, iy)) if !self.is_blocked_cell(ix, iy) => ControlFlow::Continue(()),
            _ => ControlFlow::Break(()),
        })
    }

    /// Length in metres of the part of segment `a → b` that lies in blocked cells or outside
    /// the grid (0 for a clear segment): a continuous measure of how badly a path cuts land.
    pub fn blocked_length(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut blocked = 0.0;
        raster::walk_segment(self.nx, self.ny, self.cell_m(), a, b, |c, t0, t1| {
            let hit = match c {
                Some((ix, iy)) => self.is_blocked_cell(ix, iy),
                None => true,
            };
            if hit {
                blocked += (t1 - t0) * len;
            }
            ControlFlow::Continue(())
        });
        blocked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> TerrainMap {
        // 6 × 4 cells of 10 m; a wall of coast at ix = 3 except the top row.
        let mut v = vec![1.0f32; 24];
        for iy in 0..3 {
            v[iy * 6 + 3] = 0.0;
        }
        v[2] = 0.2;
        TerrainMap::from_values(6, 4, 10.0, v).unwrap()
    }

    #[test]
    fn point_queries() {
        let m = small();
        assert_eq!(m.value_at(35.0, 5.0), Some(0.0));
        assert_eq!(m.value_at(25.0, 5.0), Some(0.2));
        assert!(m.is_free(25.0, 5.0));
        assert!(!m.is_open_water(25.0, 5.0));
        assert!(!m.is_free(35.0, 15.0));
        assert!(!m.is_free(-1.0, 5.0));
        assert!(!m.is_free(60.0, 5.0));
        assert_eq!(CellClass::of(0.2), CellClass::Uncertain);
        let b = m.value_bilinear(15.0, 5.0).unwrap();
        assert!((b - 1.0).abs() < 1e-9);
        let mid = m.value_bilinear(20.0, 5.0).unwrap();
        assert!((mid - 0.6).abs() < 1e-6, "{mid}");
    }

    #[test]
    fn line_of_sight_respects_the_wall() {
        let m = small();
        assert!(!m.line_of_sight((5.0, 5.0), (55.0, 5.0)));
        assert!(m.line_of_sight((5.0, 35.0), (55.0, 35.0)));
        assert!(m.line_of_sight((5.0, 5.0), (25.0, 25.0)));
        assert!(
            !m.line_of_sight((5.0, 5.0), (75.0, 5.0)),
            "leaving the map blocks sight"
        );
    }

    #[test]
    fn crop_keeps_values_and_origin() {
        let m = small();
        let c = m.crop(2, 1, 3, 2).unwrap();
        assert_eq!((c.nx(), c.ny()), (3, 2));
        assert_eq!(c.cell_value(1, 0), 0.0);
        assert_eq!(c.origin_m(), (20.0, 10.0));
        assert!(m.crop(5, 0, 2, 1).is_err());
        assert!(m.crop(0, 0, 0, 1).is_err());
    }

    #[test]
    fn dilated_mask_and_segment_checks() {
        let m = small();
        let bare = m.coast_mask(0.0);
        assert_eq!(bare.count(), 3);
        let wide = m.coast_mask(10.0);
        assert!(wide.is_blocked_cell(2, 0) && wide.is_blocked_cell(4, 1));
        assert!(!wide.is_blocked_cell(0, 0));
        assert!(!bare.segment_clear((5.0, 5.0), (55.0, 5.0)));
        let l = bare.blocked_length((5.0, 5.0), (55.0, 5.0));
        assert!((l - 10.0).abs() < 1e-9, "{l}");
        assert!(bare.segment_clear((5.0, 35.0), (55.0, 35.0)));
        assert!(bare.is_blocked(-1.0, 0.0));
    }

    #[test]
    fn rejects_bad_values() {
        assert!(TerrainMap::from_values(2, 2, 10.0, vec![0.0, 1.0, 2.0, 1.0]).is_err());
        assert!(TerrainMap::from_values(2, 2, 10.0, vec![0.0, 1.0]).is_err());
        assert!(TerrainMap::from_values(1, 1, 0.0, vec![1.0]).is_err());
        assert!(TerrainMap::from_values(1, 1, 1.0, vec![f32::NAN]).is_err());
    }
}
