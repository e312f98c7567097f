//! The terrain map: a raster of cells holding `0` (coast/land, forbidden), `(0, 0.35]`
//! (uncertain/risky water) or `1` (open water), as in thesis §4.2.1 and SPEC §2.1.

pub mod chart;
pub mod kmeans;
pub mod raster;
pub mod synthetic;

use std::ops::ControlFlow;
use std::sync::{Arc, Mutex, OnceLock};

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
    /// `1 / cell_m`, for the point lookups on the planner's hot path.
    inv_cell: f64,
    /// Per block of `UNCERTAIN_BLOCK` × `UNCERTAIN_BLOCK` cells: whether it holds an uncertain
    /// cell (value strictly between 0 and 1), so that a planner can skip the risk lookups of a
    /// stretch of open water.
    uncertain_blocks: Vec<bool>,
    /// Distance transforms and coast masks computed from the values, kept for the next caller.
    derived: Derived,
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
        let (bx, by) = (nx.div_ceil(UNCERTAIN_BLOCK), ny.div_ceil(UNCERTAIN_BLOCK));
        let mut uncertain_blocks = vec![false; bx * by];
        for (i, v) in values.iter().enumerate() {
            if *v > 0.0 && *v < 1.0 {
                let (ix, iy) = (i % nx, i / nx);
                uncertain_blocks[(iy / UNCERTAIN_BLOCK) * bx + ix / UNCERTAIN_BLOCK] = true;
            }
        }
        Ok(Self {
            nx,
            ny,
            cell_m,
            inv_cell: 1.0 / cell_m,
            uncertain_blocks,
            derived: Derived::default(),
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
        // Non-negative here: a signed conversion is a single instruction.
        let ix = (x * self.inv_cell) as i64 as usize;
        let iy = (y * self.inv_cell) as i64 as usize;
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
        let mut crop = TerrainMap::from_values(width, height, self.cell_m, values)?;
        crop.origin_m = (self.origin_m.0 + x0, self.origin_m.1 + y0);
        crop.source = self.source.clone();
        crop.georef = self.georef.map(|g| g.window(x0, y0, w, h));
        Ok(crop)
    }

    /// Whether the rectangle `[lo, hi]` (metres) may hold an uncertain cell (value strictly
    /// between 0 and 1): `false` proves it holds none. Answered per block of
    /// [`UNCERTAIN_BLOCK`] cells, so `true` does not prove that it holds one.
    #[inline]
    pub fn may_hold_uncertain(&self, lo: (f64, f64), hi: (f64, f64)) -> bool {
        let span = self.cell_m * UNCERTAIN_BLOCK as f64;
        let bx = self.nx.div_ceil(UNCERTAIN_BLOCK);
        let by = self.ny.div_ceil(UNCERTAIN_BLOCK);
        // Truncation is the floor for the non-negative values that matter; below 0 is block 0.
        let block = |v: f64, n: usize| ((v / span).max(0.0) as i64 as usize).min(n - 1);
        let (x0, x1) = (block(lo.0, bx), block(hi.0, bx));
        let (y0, y1) = (block(lo.1, by), block(hi.1, by));
        (y0..=y1).any(|y| self.uncertain_blocks[y * bx + x0..=y * bx + x1].contains(&true))
    }

    /// Squared distance, in cells, from every cell centre to the nearest coast-cell centre
    /// (computed once per map and shared by its clones).
    fn coast_d2(&self) -> Arc<Vec<f64>> {
        Arc::clone(self.derived.0.coast_d2.get_or_init(|| {
            Arc::new(raster::squared_distance_transform(self.nx, self.ny, |i| {
                self.values[i] <= 0.0
            }))
        }))
    }

    /// Distance in metres from every cell centre to the nearest coast-cell centre
    /// (`INFINITY` on a map without coast).
    pub fn coast_distance_m(&self) -> Vec<f64> {
        self.coast_d2()
            .iter()
            .map(|d2| d2.sqrt() * self.cell_m)
            .collect()
    }

    /// The coast dilated by a clearance: a cell is blocked when it is coast or its centre lies
    /// closer than `clearance_m + cell/2` to the centre of a coast cell (SPEC §4: the path
    /// keeps `clearance_m` from the coast). Everything outside the map is blocked too. Each
    /// clearance's mask is computed once per map (and shared by its clones).
    pub fn coast_mask(&self, clearance_m: f64) -> CellMask {
        let key = clearance_m.max(0.0).to_bits();
        let mut masks = self
            .derived
            .0
            .masks
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((_, m)) = masks.iter().find(|(k, _)| *k == key) {
            return (**m).clone();
        }
        let limit = clearance_m.max(0.0) / self.cell_m + 0.5;
        let limit2 = limit * limit;
        let d2 = self.coast_d2();
        let mut mask = CellMask::empty(self.nx, self.ny, self.cell_m);
        for (i, d) in d2.iter().enumerate() {
            if *d < limit2 {
                mask.set(i);
            }
        }
        // The distance to the nearest blocked centre from the coast distance, without a second
        // transform: a blocked cell b lies within `limit` of a coast cell s, so for any cell c
        // |c − b| ≥ |c − s| − |b − s| > d_coast(c) − limit. The bound is within about a cell of
        // the exact distance, and every use of the field (proofs that a segment is clear) only
        // needs a lower bound.
        let c = self.cell_m;
        mask.free = d2
            .iter()
            .map(|&d2| {
                if d2 < limit2 {
                    0.0
                } else if d2.is_finite() {
                    ((d2.sqrt() - limit).max(0.0) * c) as f32
                } else {
                    f32::MAX
                }
            })
            .collect();
        masks.push((key, Arc::new(mask.clone())));
        mask
    }
}

/// What a map derives from its values (distance transforms, masks), computed on first use and
/// shared by the map's clones; not part of the map's identity.
#[derive(Clone, Default)]
struct Derived(Arc<DerivedData>);

#[derive(Default)]
struct DerivedData {
    coast_d2: OnceLock<Arc<Vec<f64>>>,
    masks: Mutex<Vec<(u64, Arc<CellMask>)>>,
}

impl PartialEq for Derived {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Derived")
    }
}

/// Side, in cells, of the blocks of [`TerrainMap::may_hold_uncertain`].
pub const UNCERTAIN_BLOCK: usize = 8;

/// A set of blocked cells (bitset) over a map's grid, with segment queries. Outside the grid
/// counts as blocked.
#[derive(Debug, Clone, PartialEq)]
pub struct CellMask {
    nx: usize,
    ny: usize,
    cell_m_bits: u64,
    /// `1 / cell_m`.
    inv_cell: f64,
    bits: Vec<u64>,
    /// Distance from each cell centre to the nearest blocked cell centre, metres, or a lower
    /// bound of it (`f32::MAX` without blocked cells); empty until
    /// [`with_free_distance`](Self::with_free_distance) or when made by
    /// [`TerrainMap::coast_mask`].
    free: Vec<f32>,
}

impl CellMask {
    /// A mask with no blocked cell.
    pub fn empty(nx: usize, ny: usize, cell_m: f64) -> Self {
        Self {
            nx,
            ny,
            cell_m_bits: cell_m.to_bits(),
            inv_cell: 1.0 / cell_m,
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
        if !(x >= 0.0 && y >= 0.0) {
            return true;
        }
        let (ix, iy) = (
            (x * self.inv_cell) as i64 as usize,
            (y * self.inv_cell) as i64 as usize,
        );
        ix >= self.nx || iy >= self.ny || self.is_blocked_cell(ix, iy)
    }

    /// Number of blocked cells.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether the distance field proves, in O(1), that every point within `margin` metres of
    /// the segment `a → b` lies in an unblocked cell; `false` means "not proved", not
    /// "blocked" (and always without [`with_free_distance`](Self::with_free_distance)).
    #[inline]
    pub fn surely_clear(&self, a: (f64, f64), b: (f64, f64), margin: f64) -> bool {
        if self.free.is_empty() || !(a.0 >= 0.0 && a.1 >= 0.0) {
            return false;
        }
        let k = self.inv_cell;
        // Non-negative here: signed conversions are single instructions.
        let (ix, iy) = ((a.0 * k) as i64 as usize, (a.1 * k) as i64 as usize);
        if ix >= self.nx || iy >= self.ny {
            return false;
        }
        // Every such point is within len + margin + half a diagonal of a's cell centre; blocked
        // squares (and the outside of the grid, at least as far as the nearest edge cell's
        // distance... which the field does not hold) are at least (free − half a diagonal)
        // away: clear when free − diagonal > len + margin and the grid's edge is further.
        let c = self.cell_m();
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let reach = len + margin;
        let (w, h) = (self.nx as f64 * c, self.ny as f64 * c);
        let inside = a.0 - reach >= 0.0 && a.1 - reach >= 0.0 && a.0 + reach < w && a.1 + reach < h;
        inside && f64::from(self.free[iy * self.nx + ix]) - c * std::f64::consts::SQRT_2 > reach
    }

    /// Whether the distance field proves that every point within `margin` metres of the
    /// segment `a → b` lies in an unblocked cell: [`surely_clear`](Self::surely_clear) where
    /// that proves it in O(1), else a walk along the segment's cells, each of which must be
    /// unblocked with its distance to the nearest blocked cell centre above a diagonal plus the
    /// margin. `false` means "not proved".
    pub fn corridor_clear(&self, a: (f64, f64), b: (f64, f64), margin: f64) -> bool {
        if self.surely_clear(a, b, margin) {
            return true;
        }
        if self.free.is_empty() {
            return false;
        }
        // A point within `margin` of the segment is within half a diagonal + margin of the
        // centre of a cell the segment crosses; blocked squares are at least
        // (free − half a diagonal) from that centre.
        let need = (self.cell_m() * std::f64::consts::SQRT_2 + margin) as f32;
        raster::walk_segment(self.nx, self.ny, self.cell_m(), a, b, |c, _, _| match c {
            Some((ix, iy)) if self.free[iy * self.nx + ix] > need => ControlFlow::Continue(()),
            _ => ControlFlow::Break(()),
        })
    }

    /// Whether the whole segment `a → b` stays in unblocked cells inside the grid.
    #[inline]
    pub fn segment_clear(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        if !self.free.is_empty() && a.0 >= 0.0 && a.1 >= 0.0 && b.0 >= 0.0 && b.1 >= 0.0 {
            let k = self.inv_cell;
            // Non-negative here: signed conversions are single instructions.
            let (ix, iy) = ((a.0 * k) as i64 as usize, (a.1 * k) as i64 as usize);
            let (jx, jy) = ((b.0 * k) as i64 as usize, (b.1 * k) as i64 as usize);
            if ix < self.nx && iy < self.ny && jx < self.nx && jy < self.ny {
                // Every point of the segment is within len + half a diagonal of a's cell
                // centre; blocked squares are at least (free − half a diagonal) away: clear
                // when free − diagonal > len, compared on squares.
                let reach = f64::from(self.free[iy * self.nx + ix])
                    - self.cell_m() * std::f64::consts::SQRT_2;
                let len2 = (b.0 - a.0).powi(2) + (b.1 - a.1).powi(2);
                if reach > 0.0 && reach * reach > len2 {
                    return true;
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
    fn coast_mask_distance_bounds_the_exact_transform() {
        // Irregular islands: the bound must never exceed the exact distance to a blocked
        // centre (the proofs of clearance rely on it) and stay within about a cell of it.
        let (nx, ny) = (90, 70);
        let values: Vec<f32> = (0..nx * ny)
            .map(|i| {
                let (x, y) = ((i % nx) as f32, (i / nx) as f32);
                let h = (x * 0.21).sin() * (y * 0.17).cos() + 0.4 * (x * 0.05 + y * 0.09).sin();
                if h > 0.55 { 0.0 } else { 0.5 + 0.2 * h }
            })
            .collect();
        let m = TerrainMap::from_values(nx, ny, 10.0, values).unwrap();
        for clearance in [0.0, 10.0, 25.0, 40.0] {
            let mask = m.coast_mask(clearance);
            assert!(mask.count() > 0 && mask.count() < nx * ny);
            let mut exact = mask.clone();
            exact.free.clear();
            let exact = exact.with_free_distance();
            for (b, e) in mask.free.iter().zip(&exact.free) {
                assert!(b <= e, "clearance {clearance}: bound {b} > exact {e}");
                assert!(
                    e - b <= 1.5 * 10.0,
                    "clearance {clearance}: bound {b}, exact {e}"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_values() {
        assert!(TerrainMap::from_values(2, 2, 10.0, vec![0.0, 1.0, 2.0, 1.0]).is_err());
        assert!(TerrainMap::from_values(2, 2, 10.0, vec![0.0, 1.0]).is_err());
        assert!(TerrainMap::from_values(1, 1, 0.0, vec![1.0]).is_err());
        assert!(TerrainMap::from_values(1, 1, 1.0, vec![f32::NAN]).is_err());
    }
}
