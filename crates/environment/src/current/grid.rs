//! The fast path of the current field: per-layer grids with bilinear interpolation in the plane
//! and linear interpolation in depth, computed tile by tile.

use std::sync::{Arc, OnceLock};

use super::{CurrentSampler, CurrentSnapshot, Tile, bracket};
use crate::Vec3;

/// Cells per tile side.
const TILE: usize = 16;

/// A snapshot's field precomputed on a regular grid over a rectangular region and a range of
/// layers.
///
/// The grid is split into tiles of 16 × 16 cells (320 m at the default spacing, so that a
/// path's corridor computes little of the field it never queries), one per built layer.
/// [`build`](Self::build) computes every tile up front; [`lazy`](Self::lazy) computes a tile
/// the first time a query needs it — a path planner queries a corridor and a few depths, not
/// the whole region. Either way a tile is a pure function of the snapshot, so answers never
/// depend on the order of queries or threads.
///
/// With the default spacing (20 m, a seventh of the smallest vortex radius) the interpolated
/// field is within 0.3 % of `max_speed_mps` of the analytic sum (see `docs/benchmarks.md`).
/// Queries outside the region or the built layers are answered by the analytic sum of the
/// snapshot the grid was built from, so every answer is the field, never a clamped guess.
#[derive(Debug, Clone)]
pub struct CurrentGrid {
    x0: f64,
    y0: f64,
    spacing: f64,
    inv_spacing: f64,
    /// Nodes east-west and north-south.
    nx: usize,
    ny: usize,
    /// First and last layer built.
    layer_lo: usize,
    layer_hi: usize,
    /// Depth of layer 0 and inverse layer spacing (layers are evenly spaced).
    depth0: f64,
    inv_dz: f64,
    last_layer: usize,
    /// Whether the snapshot's layers are evenly spaced (they are when built by `CurrentModel`).
    uniform: bool,
    tiles_x: usize,
    /// Tile `(ty * tiles_x + tx) * layers + (layer − layer_lo)`, indexed `ly · (TILE+1) + lx`.
    /// Values padded to four lanes so that a bilinear lookup is a few 4-wide operations.
    tiles: Vec<OnceLock<Box<[[f32; 4]]>>>,
    snapshot: Arc<CurrentSnapshot>,
    /// Whether the snapshot has no vortices (an ocean model's field alone: no tiles needed).
    vortex_free: bool,
}

impl CurrentGrid {
    /// Precomputes every layer of `snapshot` over `[x_min, x_max] × [y_min, y_max]` at
    /// `spacing_m`.
    pub fn build(snapshot: Arc<CurrentSnapshot>, region: [f64; 4], spacing_m: f64) -> Self {
        let g = Self::lazy(snapshot, region, spacing_m);
        g.fill_all();
        g
    }

    /// Like [`build`](Self::build), computing each tile on first use.
    pub fn lazy(snapshot: Arc<CurrentSnapshot>, region: [f64; 4], spacing_m: f64) -> Self {
        let last = snapshot.depths.len() - 1;
        Self::new(snapshot, region, spacing_m, 0, last)
    }

    /// Precomputes only the layers needed for depths in `[z_lo, z_hi]`.
    pub fn build_for_depths(
        snapshot: Arc<CurrentSnapshot>,
        region: [f64; 4],
        spacing_m: f64,
        z_lo: f64,
        z_hi: f64,
    ) -> Self {
        let (lo, _, _) = bracket(&snapshot.depths, z_lo.min(z_hi));
        let (a, b, _) = bracket(&snapshot.depths, z_lo.max(z_hi));
        let g = Self::new(snapshot, region, spacing_m, lo, a.max(b));
        g.fill_all();
        g
    }

    fn new(
        snapshot: Arc<CurrentSnapshot>,
        region: [f64; 4],
        spacing_m: f64,
        layer_lo: usize,
        layer_hi: usize,
    ) -> Self {
        let [x_min, y_min, x_max, y_max] = region;
        let spacing = spacing_m.max(1e-3);
        let nx = (((x_max - x_min) / spacing).ceil().max(1.0) as usize) + 1;
        let ny = (((y_max - y_min) / spacing).ceil().max(1.0) as usize) + 1;
        let tiles_x = (nx - 1).div_ceil(TILE);
        let tiles_y = (ny - 1).div_ceil(TILE);
        let depths = &snapshot.depths;
        let last_layer = depths.len() - 1;
        let inv_dz = if last_layer == 0 {
            0.0
        } else {
            last_layer as f64 / (depths[last_layer] - depths[0])
        };
        let uniform = last_layer == 0
            || depths
                .iter()
                .enumerate()
                .all(|(k, d)| (d - (depths[0] + k as f64 / inv_dz)).abs() < 1e-9);
        CurrentGrid {
            x0: x_min,
            y0: y_min,
            spacing,
            inv_spacing: 1.0 / spacing,
            nx,
            ny,
            layer_lo,
            layer_hi,
            depth0: depths[0],
            inv_dz,
            last_layer,
            uniform,
            tiles_x,
            tiles: (0..tiles_x * tiles_y * (layer_hi - layer_lo + 1))
                .map(|_| OnceLock::new())
                .collect(),
            vortex_free: snapshot.vortex_free(),
            snapshot,
        }
    }

    fn fill_all(&self) {
        if self.vortex_free {
            return;
        }
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            (0..self.tiles.len()).into_par_iter().for_each(|t| {
                self.tile(t);
            });
        }
        #[cfg(not(feature = "parallel"))]
        for t in 0..self.tiles.len() {
            self.tile(t);
        }
    }

    /// The values of tile `t` (plane tile × built layer), computed on first use.
    #[inline]
    fn tile(&self, t: usize) -> &[[f32; 4]] {
        self.tiles[t].get_or_init(|| {
            let layers = self.layer_hi - self.layer_lo + 1;
            let (plane, l) = (t / layers, t % layers);
            let (tx, ty) = (plane % self.tiles_x, plane / self.tiles_x);
            let side = TILE + 1;
            let mut v = vec![[0.0f32; 4]; side * side];
            // The tile's columns inside the grid (the last tile repeats its edge node).
            let cols = (self.nx - tx * TILE).min(side);
            // The tile's rows inside the grid (the last tile repeats its edge node too).
            let rows = (self.ny - ty * TILE).min(side);
            let n = cols * rows;
            let (mut u, mut vv, mut w) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
            let tile = Tile {
                x0: self.x0 + (tx * TILE) as f64 * self.spacing,
                y0: self.y0 + (ty * TILE) as f64 * self.spacing,
                dx: self.spacing,
                cols,
                rows,
            };
            self.snapshot
                .layer_tile_f32(self.layer_lo + l, &tile, &mut u, &mut vv, &mut w);
            for ly in 0..side {
                let j0 = ly.min(rows - 1) * cols;
                for lx in 0..side {
                    let j = j0 + lx.min(cols - 1);
                    v[ly * side + lx] = [u[j], vv[j], w[j], 0.0];
                }
            }
            v.into_boxed_slice()
        })
    }

    /// The snapshot this grid was built from.
    pub fn snapshot(&self) -> &Arc<CurrentSnapshot> {
        &self.snapshot
    }

    /// The region covered, `[x_min, y_min, x_max, y_max]`.
    pub fn region(&self) -> [f64; 4] {
        [
            self.x0,
            self.y0,
            self.x0 + (self.nx - 1) as f64 * self.spacing,
            self.y0 + (self.ny - 1) as f64 * self.spacing,
        ]
    }

    /// Grid spacing, metres.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Memory held by the computed tiles, bytes.
    pub fn bytes(&self) -> usize {
        self.tiles
            .iter()
            .filter_map(|t| t.get())
            .map(|t| t.len() * std::mem::size_of::<[f32; 4]>())
            .sum()
    }

    /// Number of tiles computed so far, and in all.
    pub fn tiles_computed(&self) -> (usize, usize) {
        (
            self.tiles.iter().filter(|t| t.get().is_some()).count(),
            self.tiles.len(),
        )
    }

    /// Bilinear interpolation in cell `(lx, ly)` of a tile at fractions `(tx, ty)`, in f32
    /// (the tile's precision); lane 3 is padding.
    #[inline]
    fn bilinear(tile: &[[f32; 4]], lx: usize, ly: usize, tx: f64, ty: f64) -> [f32; 4] {
        let side = TILE + 1;
        let base = ly * side + lx;
        let (lo_row, hi_row) = (&tile[base..base + 2], &tile[base + side..base + side + 2]);
        let (a, b, c, d) = (lo_row[0], lo_row[1], hi_row[0], hi_row[1]);
        let (tx, ty) = (tx as f32, ty as f32);
        let mut out = [0.0f32; 4];
        for i in 0..4 {
            let lo = a[i] + tx * (b[i] - a[i]);
            let hi = c[i] + tx * (d[i] - c[i]);
            out[i] = lo + ty * (hi - lo);
        }
        out
    }
}

impl CurrentSampler for CurrentGrid {
    /// The vortices' part from the tiles plus the ocean model's part sampled directly (it is a
    /// grid already).
    #[inline]
    fn velocity(&self, p: &Vec3) -> Vec3 {
        if self.snapshot.gridded.is_none() {
            return self.vortex_velocity(p);
        }
        let g = self.snapshot.gridded_velocity(p);
        if self.vortex_free {
            g
        } else {
            g + self.vortex_velocity(p)
        }
    }
}

impl CurrentGrid {
    /// The vortices' part of the field from the tiles.
    #[inline]
    fn vortex_velocity(&self, p: &Vec3) -> Vec3 {
        let fx = (p.x - self.x0) * self.inv_spacing;
        let fy = (p.y - self.y0) * self.inv_spacing;
        // Evenly spaced layers (CurrentConfig::layer_depth) make the bracket arithmetic.
        let (k0, k1, w) = if self.uniform {
            let fz = ((p.z - self.depth0) * self.inv_dz).clamp(0.0, self.last_layer as f64);
            let k0 = (fz as i64 as usize).min(self.last_layer);
            if k0 == self.last_layer {
                (k0, k0, 0.0)
            } else {
                (k0, k0 + 1, fz - k0 as f64)
            }
        } else {
            bracket(&self.snapshot.depths, p.z)
        };
        let inside = fx >= 0.0
            && fy >= 0.0
            && fx <= (self.nx - 1) as f64
            && fy <= (self.ny - 1) as f64
            && k0 >= self.layer_lo
            && k1 <= self.layer_hi;
        if !inside {
            return self.snapshot.vortex_velocity(p);
        }
        // Non-negative here: a signed conversion is a single instruction.
        let ix = (fx as i64 as usize).min(self.nx - 2);
        let iy = (fy as i64 as usize).min(self.ny - 2);
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let (cx, cy) = (ix / TILE, iy / TILE);
        let layers = self.layer_hi - self.layer_lo + 1;
        let first = (cy * self.tiles_x + cx) * layers;
        let (lx, ly) = (ix - cx * TILE, iy - cy * TILE);
        let a = Self::bilinear(self.tile(first + (k0 - self.layer_lo)), lx, ly, tx, ty);
        let a = [f64::from(a[0]), f64::from(a[1]), f64::from(a[2])];
        if k0 == k1 || w == 0.0 {
            return Vec3::new(a[0], a[1], a[2]);
        }
        let b = Self::bilinear(self.tile(first + (k1 - self.layer_lo)), lx, ly, tx, ty);
        let b = [f64::from(b[0]), f64::from(b[1]), f64::from(b[2])];
        Vec3::new(
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        )
    }
}
