//! The fast path of the current field: per-layer grids with bilinear interpolation in the plane
//! and linear interpolation in depth.

use std::sync::Arc;

use super::{CurrentSampler, CurrentSnapshot, bracket};
use crate::Vec3;

/// A snapshot's field precomputed on a regular grid over a rectangular region and a range of
/// layers.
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
    nx: usize,
    ny: usize,
    /// First and last layer built.
    layer_lo: usize,
    layer_hi: usize,
    /// `(layer - layer_lo) * nx * ny + iy * nx + ix` → `(u, v, w)`.
    data: Vec<[f32; 3]>,
    /// Depth of layer 0 and inverse layer spacing (layers are evenly spaced).
    depth0: f64,
    inv_dz: f64,
    last_layer: usize,
    /// Whether the snapshot's layers are evenly spaced (they are when built by `CurrentModel`).
    uniform: bool,
    snapshot: Arc<CurrentSnapshot>,
}

impl CurrentGrid {
    /// Precomputes every layer of `snapshot` over `[x_min, x_max] × [y_min, y_max]` at
    /// `spacing_m`.
    pub fn build(snapshot: Arc<CurrentSnapshot>, region: [f64; 4], spacing_m: f64) -> Self {
        let last = snapshot.depths.len() - 1;
        Self::build_layers(snapshot, region, spacing_m, 0, last)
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
        Self::build_layers(snapshot, region, spacing_m, lo, a.max(b))
    }

    fn build_layers(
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
        let plane = nx * ny;
        let n_layers = layer_hi - layer_lo + 1;
        let mut data = vec![[0.0f32; 3]; plane * n_layers];
        let fill_row = |(row_index, row): (usize, &mut [[f32; 3]])| {
            let layer = layer_lo + row_index / ny;
            let iy = row_index % ny;
            let y = y_min + iy as f64 * spacing;
            for (ix, cell) in row.iter_mut().enumerate() {
                let x = x_min + ix as f64 * spacing;
                let v = snapshot.layer_velocity3(layer, x, y);
                *cell = [v[0] as f32, v[1] as f32, v[2] as f32];
            }
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            data.par_chunks_mut(nx).enumerate().for_each(fill_row);
        }
        #[cfg(not(feature = "parallel"))]
        data.chunks_mut(nx).enumerate().for_each(fill_row);
        let depths = &snapshot.depths;
        let last_layer = depths.len() - 1;
        let inv_dz = if last_layer == 0 {
            0.0
        } else {
            last_layer as f64 / (depths[last_layer] - depths[0])
        };
        let uniform = depths.iter().enumerate().all(|(k, d)| {
            (d - (depths[0] + k as f64 / inv_dz.max(f64::MIN_POSITIVE))).abs() < 1e-9
                || last_layer == 0
        });
        Self {
            uniform,
            depth0: depths[0],
            inv_dz,
            last_layer,
            x0: x_min,
            y0: y_min,
            spacing,
            inv_spacing: 1.0 / spacing,
            nx,
            ny,
            layer_lo,
            layer_hi,
            data,
            snapshot,
        }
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

    /// Memory held by the grid values, bytes.
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<[f32; 3]>()
    }

    #[inline]
    fn bilinear(&self, layer: usize, ix: usize, iy: usize, tx: f64, ty: f64) -> [f64; 3] {
        let base = (layer - self.layer_lo) * self.nx * self.ny + iy * self.nx + ix;
        let a = self.data[base];
        let b = self.data[base + 1];
        let c = self.data[base + self.nx];
        let d = self.data[base + self.nx + 1];
        let (tx, ty) = (tx as f32, ty as f32);
        let mut out = [0.0; 3];
        for i in 0..3 {
            let lo = a[i] + tx * (b[i] - a[i]);
            let hi = c[i] + tx * (d[i] - c[i]);
            out[i] = f64::from(lo + ty * (hi - lo));
        }
        out
    }
}

impl CurrentSampler for CurrentGrid {
    #[inline]
    fn velocity(&self, p: &Vec3) -> Vec3 {
        let fx = (p.x - self.x0) * self.inv_spacing;
        let fy = (p.y - self.y0) * self.inv_spacing;
        // Evenly spaced layers (CurrentConfig::layer_depth) make the bracket arithmetic.
        let (k0, k1, w) = if self.uniform {
            let fz = ((p.z - self.depth0) * self.inv_dz).clamp(0.0, self.last_layer as f64);
            let k0 = (fz as usize).min(self.last_layer);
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
            return self.snapshot.velocity(p);
        }
        let ix = (fx as usize).min(self.nx - 2);
        let iy = (fy as usize).min(self.ny - 2);
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let a = self.bilinear(k0, ix, iy, tx, ty);
        if k0 == k1 || w == 0.0 {
            return Vec3::new(a[0], a[1], a[2]);
        }
        let b = self.bilinear(k1, ix, iy, tx, ty);
        Vec3::new(
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        )
    }
}
