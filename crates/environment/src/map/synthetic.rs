//! Seeded synthetic island maps (smoothed value noise), for tests and benchmarks.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{TerrainMap, UNCERTAIN_MAX};
use crate::check;
use crate::error::{ConfigError, Result};
use crate::seeding::stream;

/// Settings of a synthetic island map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SyntheticConfig {
    /// Cells east-west (10..=4000).
    pub width_cells: usize,
    /// Cells north-south (10..=4000).
    pub height_cells: usize,
    /// Cell size in metres (1..=100).
    pub cell_m: f64,
    /// Fraction of the map that is land, `[0, 0.7]`.
    pub land_fraction: f64,
    /// Typical island size in metres (the coarsest noise wavelength).
    pub feature_m: f64,
    /// Noise octaves (1..=6): more gives ragged coasts.
    pub octaves: usize,
    /// Width of the uncertain shallow band around land, metres (0 for none).
    pub uncertain_band_m: f64,
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        Self {
            width_cells: 1000,
            height_cells: 1000,
            cell_m: 10.0,
            land_fraction: 0.2,
            feature_m: 2500.0,
            octaves: 3,
            uncertain_band_m: 60.0,
        }
    }
}

impl SyntheticConfig {
    /// Checks every value; `prefix` is the dotted key of this table.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        check::count_in_range(&format!("{prefix}.width_cells"), self.width_cells, 10, 4000)?;
        check::count_in_range(
            &format!("{prefix}.height_cells"),
            self.height_cells,
            10,
            4000,
        )?;
        check::in_range(&format!("{prefix}.cell_m"), self.cell_m, 1.0, 100.0)?;
        check::in_range(
            &format!("{prefix}.land_fraction"),
            self.land_fraction,
            0.0,
            0.7,
        )?;
        let span = self.cell_m * 2.0;
        check::in_range(&format!("{prefix}.feature_m"), self.feature_m, span, 1e6)?;
        check::count_in_range(&format!("{prefix}.octaves"), self.octaves, 1, 6)?;
        check::in_range(
            &format!("{prefix}.uncertain_band_m"),
            self.uncertain_band_m,
            0.0,
            1000.0,
        )
    }
}

/// Generates a synthetic island map: `land_fraction` of the cells (to within one quantile
/// step) become coast where multi-octave value noise is highest; water within
/// `uncertain_band_m` of land is uncertain, with values rising towards open water.
pub fn generate(config: &SyntheticConfig, seed: u64) -> Result<TerrainMap> {
    config.validate("map.synthetic")?;
    let (nx, ny) = (config.width_cells, config.height_cells);
    let mut noise = vec![0.0f64; nx * ny];
    let mut amplitude = 1.0;
    let mut wavelength = config.feature_m / config.cell_m; // in cells
    for octave in 0..config.octaves {
        let mut rng = stream(seed, "synthetic-map", octave as u64);
        let gx = (nx as f64 / wavelength).ceil() as usize + 2;
        let gy = (ny as f64 / wavelength).ceil() as usize + 2;
        let lattice: Vec<f64> = (0..gx * gy).map(|_| rng.random::<f64>()).collect();
        for iy in 0..ny {
            let fy = iy as f64 / wavelength;
            let (jy, ty) = (fy as usize, smooth(fy.fract()));
            for ix in 0..nx {
                let fx = ix as f64 / wavelength;
                let (jx, tx) = (fx as usize, smooth(fx.fract()));
                let l = |a: usize, b: usize| lattice[b * gx + a];
                let v = l(jx, jy) * (1.0 - tx) * (1.0 - ty)
                    + l(jx + 1, jy) * tx * (1.0 - ty)
                    + l(jx, jy + 1) * (1.0 - tx) * ty
                    + l(jx + 1, jy + 1) * tx * ty;
                noise[iy * nx + ix] += amplitude * v;
            }
        }
        amplitude *= 0.5;
        wavelength = (wavelength * 0.5).max(2.0);
    }
    let mut values = vec![1.0f32; nx * ny];
    if config.land_fraction > 0.0 {
        let mut sorted = noise.clone();
        sorted.sort_by(f64::total_cmp);
        let k = ((1.0 - config.land_fraction) * (nx * ny) as f64) as usize;
        let threshold = sorted[k.min(nx * ny - 1)];
        for (v, n) in values.iter_mut().zip(&noise) {
            if *n >= threshold {
                *v = 0.0;
            }
        }
    }
    let mut map = TerrainMap::from_values(nx, ny, config.cell_m, values)?;
    if config.uncertain_band_m > 0.0 && config.land_fraction > 0.0 {
        let dist = map.coast_distance_m();
        let band = config.uncertain_band_m;
        let mut values = map.values().to_vec();
        for (v, d) in values.iter_mut().zip(&dist) {
            if *v > 0.0 && *d <= band {
                *v = (f64::from(UNCERTAIN_MAX) * (d / band)).max(0.05) as f32;
            }
        }
        map = TerrainMap::from_values(nx, ny, config.cell_m, values)?;
    }
    Ok(map.with_source(format!("synthetic-{seed}"), None))
}

fn smooth(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CellClass;

    fn cfg() -> SyntheticConfig {
        SyntheticConfig {
            width_cells: 200,
            height_cells: 150,
            ..SyntheticConfig::default()
        }
    }

    #[test]
    fn land_fraction_and_reproducibility() {
        let a = generate(&cfg(), 3).unwrap();
        let b = generate(&cfg(), 3).unwrap();
        let c = generate(&cfg(), 4).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.values(), c.values());
        assert!(
            (a.coast_fraction() - 0.2).abs() < 0.01,
            "{}",
            a.coast_fraction()
        );
        assert!(a.count(CellClass::Uncertain) > 0);
        assert!(a.source().starts_with("synthetic-"));
    }

    #[test]
    fn no_land_means_all_water() {
        let m = generate(
            &SyntheticConfig {
                land_fraction: 0.0,
                ..cfg()
            },
            1,
        )
        .unwrap();
        assert_eq!(m.count(CellClass::Water), 200 * 150);
    }

    #[test]
    fn out_of_range_values_are_named() {
        let e = generate(
            &SyntheticConfig {
                land_fraction: 0.9,
                ..cfg()
            },
            1,
        )
        .unwrap_err();
        assert!(e.to_string().contains("map.synthetic.land_fraction"), "{e}");
    }
}
