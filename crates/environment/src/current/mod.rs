//! The ocean current: a sum of Lamb vortices (thesis §4.2.3, SPEC §2.2) in depth layers that
//! evolve in time.
//!
//! - [`Vortex::velocity`] is the Lamb vortex (4-5) with its exact limit at the centre;
//!   [`Vortex::vertical`] the vertical bump (4-7).
//! - [`CurrentModel`] holds the seeded vortex population: layer 0 sampled and scaled so that the
//!   largest speed over the map at `t = 0` is `max_speed_mps`; deeper layers recursively
//!   perturbed and damped. [`CurrentModel::snapshot`] gives the field at a time — a pure function
//!   of `(seed, t)`: the vortices take one Gaussian random-walk step (4-8) every
//!   `update_period_s`, each step drawn from its own seeded stream, and the field is constant
//!   between updates (the vehicle's ADCP reports a new field at each update).
//! - [`CurrentSnapshot`] evaluates the analytic sum; [`CurrentGrid`] is the fast path
//!   (precomputed per-layer grids, bilinear in the plane and linear in depth).
//! - `current.source = "netcdf"` (SPEC §6): an ocean model's forecast read from CF-NetCDF
//!   ([`netcdf`], a [`GriddedCurrent`]) is what the vehicle senses; the true field it flies is
//!   the forecast (or a second file, `current.netcdf.truth_file`) plus the Lamb-vortex field of
//!   this table scaled to `current.netcdf.perturbation_mps` ([`CurrentModel::truth`]).

pub mod cftime;
mod grid;
pub mod gridded;
#[cfg(feature = "netcdf")]
pub mod netcdf;

pub use grid::CurrentGrid;
pub use gridded::{GriddedAt, GriddedCurrent, NoData};

use std::sync::{Arc, Mutex};

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::Vec3;
use crate::check;
use crate::error::{ConfigError, Result};
use crate::map::TerrainMap;
use crate::seeding::stream;

/// `r²/l²` beyond which `exp(−r²/l²)` is below `f64` resolution next to 1 and is skipped.
const FAR_FIELD_R2_OVER_L2: f64 = 36.0;

/// How far (in tile half-diagonals) from a tile's centre a vortex must be for
/// [`CurrentSnapshot::layer_tile_f32`] to take it into the tile's local expansion: the
/// expansion converges like `(1/3)^p` at the tile's corners.
pub const TILE_EXPANSION_SEPARATION: f64 = 3.0;

/// Bound on the truncation error of a tile's local expansion, m/s (the single-precision sums
/// themselves are good to about 1e-6 of the peak speed).
pub const TILE_EXPANSION_TOL: f64 = 1e-7;

/// Most terms of a tile's local expansion.
pub const TILE_EXPANSION_MAX_TERMS: usize = 32;

/// One Lamb vortex: centre, core radius `l` and (signed) strength `Γ` in m²/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vortex {
    /// Centre east, metres.
    pub x: f64,
    /// Centre north, metres.
    pub y: f64,
    /// Core radius `l`, metres.
    pub radius_m: f64,
    /// Strength `Γ`, m²/s (positive: counter-clockwise).
    pub strength: f64,
}

impl Vortex {
    /// Horizontal velocity `(u, v)` at `(x, y)`, thesis eq. (4-5):
    /// `u = −Γ (y − y0)/(2π r²) · (1 − exp(−r²/l²))`, `v = Γ (x − x0)/(2π r²) · (1 − exp(−r²/l²))`.
    /// At the centre the limit is `0` (the bracket vanishes like `r²/l²`).
    #[inline]
    pub fn velocity(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.x, y - self.y);
        let r2 = dx * dx + dy * dy;
        let f = self.radial_factor(r2);
        (-dy * f, dx * f)
    }

    /// `Γ/(2π r²)·(1 − exp(−r²/l²))`, with its limit `Γ/(2π l²)` as `r → 0`.
    #[inline]
    fn radial_factor(&self, r2: f64) -> f64 {
        let l2 = self.radius_m * self.radius_m;
        let q = r2 / l2;
        let bracket_over_r2 = if q > FAR_FIELD_R2_OVER_L2 {
            1.0 / r2
        } else if q < 1e-8 {
            // 1 − e^{−q} = q − q²/2 + …, so the quotient tends to 1/l².
            (1.0 - 0.5 * q) / l2
        } else {
            -(-q).exp_m1() / r2
        };
        self.strength * std::f64::consts::FRAC_1_PI * 0.5 * bracket_over_r2
    }

    /// Vertical velocity at `(x, y)`, SPEC §2.2 form of thesis eq. (4-7):
    /// `w = γ·Γ/(2π l²)·exp(−r²/(2 l²))`.
    #[inline]
    pub fn vertical(&self, x: f64, y: f64, gamma: f64) -> f64 {
        let (dx, dy) = (x - self.x, y - self.y);
        let l2 = self.radius_m * self.radius_m;
        let q = (dx * dx + dy * dy) / l2;
        if q > 2.0 * FAR_FIELD_R2_OVER_L2 {
            return 0.0;
        }
        gamma * self.strength / (2.0 * std::f64::consts::PI * l2) * (-0.5 * q).exp()
    }

    /// `(u, v, w)` at `(x, y)` sharing one exponential between (4-5) and (4-7).
    #[inline]
    pub fn velocity3(&self, x: f64, y: f64, gamma: f64) -> [f64; 3] {
        let (dx, dy) = (x - self.x, y - self.y);
        let r2 = dx * dx + dy * dy;
        let l2 = self.radius_m * self.radius_m;
        let q = r2 / l2;
        if q > FAR_FIELD_R2_OVER_L2 {
            let f = self.strength * 0.5 * std::f64::consts::FRAC_1_PI / r2;
            return [-dy * f, dx * f, 0.0];
        }
        let half = (-0.5 * q).exp(); // exp(−r²/(2l²)); its square is exp(−r²/l²)
        let c = self.strength * 0.5 * std::f64::consts::FRAC_1_PI;
        let f = if q < 1e-8 {
            c * (1.0 - 0.5 * q) / l2
        } else {
            c * (1.0 - half * half) / r2
        };
        [-dy * f, dx * f, gamma * c / l2 * half]
    }
}

/// Where the current comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentSource {
    /// The seeded Lamb-vortex field of this table (thesis §4.2.3).
    #[default]
    Lamb,
    /// An ocean model's forecast in CF-NetCDF (`[current.netcdf]`), with the vortex field as
    /// the truth's departure from it.
    Netcdf,
}

/// The `[current.netcdf]` table: an ocean-model current file (SPEC §6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetcdfConfig {
    /// The forecast the vehicle senses: a CF-NetCDF file (relative to the config file).
    pub file: String,
    /// The true field's gridded part, e.g. the next day's analysis (default: the forecast).
    pub truth_file: Option<String>,
    /// Mission time 0 in the file's calendar, e.g. `2026-03-01T00:00:00Z`.
    pub start_time: String,
    /// Eastward velocity variable (default: found by `standard_name`, then by usual names).
    pub u: Option<String>,
    /// Northward velocity variable (default: found like `u`).
    pub v: Option<String>,
    /// Upward velocity variable (default: found like `u` if the file has one; `"none"`
    /// ignores it).
    pub w: Option<String>,
    /// Factor on every velocity read.
    pub scale: f64,
    /// Peak speed of the Lamb-vortex perturbation of the truth, m/s (the vortex settings of
    /// `[current]` with this peak instead of `max_speed_mps`); 0 makes the forecast exact.
    pub perturbation_mps: f64,
    /// Grid nodes with no data where the chart has water: `error` or `nearest`.
    pub no_data: NoData,
}

impl Default for NetcdfConfig {
    fn default() -> Self {
        NetcdfConfig {
            file: String::new(),
            truth_file: None,
            start_time: String::new(),
            u: None,
            v: None,
            w: None,
            scale: 1.0,
            perturbation_mps: 0.1,
            no_data: NoData::Error,
        }
    }
}

/// Settings of the current field (SPEC §2.2); defaults follow the thesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurrentConfig {
    /// `lamb` (the vortex field of this table) or `netcdf` (`[current.netcdf]`).
    pub source: CurrentSource,
    /// Number of vortices `N` (thesis: 50); 0 gives still water.
    pub vortices: usize,
    /// Smallest vortex radius `l`, metres.
    pub radius_min_m: f64,
    /// Largest vortex radius `l`, metres.
    pub radius_max_m: f64,
    /// Largest current speed over the map at `t = 0`, m/s (below the vehicle's 2.5 m/s).
    pub max_speed_mps: f64,
    /// Number of depth layers spanning `[0, depth_max_m]`.
    pub layers: usize,
    /// Depth of the deepest layer, metres.
    pub depth_max_m: f64,
    /// Strength damping per layer.
    pub depth_decay: f64,
    /// Relative Gaussian perturbation of centre, radius and strength from one layer to the next.
    pub layer_noise: f64,
    /// Scale `γ` of the vertical component (4-7).
    pub vertical_gamma: f64,
    /// Mission time between field updates, seconds.
    pub update_period_s: f64,
    /// Update rate `U_R` scaling each random-walk step (thesis: noise 0.1–0.8); 0 freezes the field.
    pub update_rate: f64,
    /// Centre step per update as a fraction of the vortex radius (times `U_R`).
    pub drift_centre_frac: f64,
    /// Log-radius step per update (times `U_R`).
    pub drift_radius_frac: f64,
    /// Strength step per update as a fraction of the initial strength (times `U_R`).
    pub drift_strength_frac: f64,
    /// Spacing of the precomputed fast-path grid, metres (at most `radius_min_m / 5`).
    pub grid_spacing_m: f64,
    /// The ocean-model file of `source = "netcdf"`.
    pub netcdf: NetcdfConfig,
}

impl Default for CurrentConfig {
    fn default() -> Self {
        Self {
            vortices: 50,
            radius_min_m: 150.0,
            radius_max_m: 600.0,
            max_speed_mps: 1.0,
            layers: 5,
            depth_max_m: 100.0,
            depth_decay: 0.85,
            layer_noise: 0.1,
            vertical_gamma: 0.01,
            update_period_s: 60.0,
            update_rate: 0.3,
            drift_centre_frac: 0.1,
            drift_radius_frac: 0.05,
            drift_strength_frac: 0.05,
            grid_spacing_m: 20.0,
            source: CurrentSource::Lamb,
            netcdf: NetcdfConfig::default(),
        }
    }
}

impl CurrentConfig {
    /// Checks every value; `prefix` is the dotted key of this table (`current`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let k = |name: &str| format!("{prefix}.{name}");
        check::count_in_range(&k("vortices"), self.vortices, 0, 2000)?;
        check::in_range_open_lo(&k("radius_min_m"), self.radius_min_m, 0.0, 1e5)?;
        check::in_range(
            &k("radius_max_m"),
            self.radius_max_m,
            self.radius_min_m,
            1e5,
        )?;
        check::in_range(&k("max_speed_mps"), self.max_speed_mps, 0.0, 10.0)?;
        check::count_in_range(&k("layers"), self.layers, 1, 64)?;
        check::in_range_open_lo(&k("depth_max_m"), self.depth_max_m, 0.0, 11000.0)?;
        check::in_range_open_lo(&k("depth_decay"), self.depth_decay, 0.0, 1.0)?;
        check::in_range(&k("layer_noise"), self.layer_noise, 0.0, 1.0)?;
        check::in_range(&k("vertical_gamma"), self.vertical_gamma, 0.0, 1.0)?;
        check::in_range_open_lo(&k("update_period_s"), self.update_period_s, 0.0, 1e6)?;
        check::in_range(&k("update_rate"), self.update_rate, 0.0, 1.0)?;
        check::in_range(&k("drift_centre_frac"), self.drift_centre_frac, 0.0, 1.0)?;
        check::in_range(&k("drift_radius_frac"), self.drift_radius_frac, 0.0, 1.0)?;
        check::in_range(
            &k("drift_strength_frac"),
            self.drift_strength_frac,
            0.0,
            1.0,
        )?;
        check::in_range_open_lo(
            &k("grid_spacing_m"),
            self.grid_spacing_m,
            0.0,
            self.radius_min_m / 5.0,
        )?;
        let nc = &self.netcdf;
        match self.source {
            CurrentSource::Lamb => {
                if !nc.file.is_empty() {
                    return Err(ConfigError::new(
                        k("netcdf.file"),
                        &nc.file,
                        format!(
                            "empty while {prefix}.source = \"lamb\" (set source = \"netcdf\" to use it)"
                        ),
                    ));
                }
            }
            CurrentSource::Netcdf => {
                if nc.file.trim().is_empty() {
                    return Err(ConfigError::new(
                        k("netcdf.file"),
                        "\"\"",
                        format!("a CF-NetCDF file when {prefix}.source = \"netcdf\""),
                    ));
                }
                if let Err(e) = cftime::Timestamp::parse(&nc.start_time) {
                    return Err(ConfigError::new(
                        k("netcdf.start_time"),
                        format!("{:?}", nc.start_time),
                        e,
                    ));
                }
                check::in_range_open_lo(&k("netcdf.scale"), nc.scale, 0.0, 10.0)?;
                check::in_range(
                    &k("netcdf.perturbation_mps"),
                    nc.perturbation_mps,
                    0.0,
                    10.0,
                )?;
            }
        }
        Ok(())
    }

    /// Depth of layer `k`, metres.
    pub fn layer_depth(&self, k: usize) -> f64 {
        if self.layers <= 1 {
            0.0
        } else {
            self.depth_max_m * k as f64 / (self.layers - 1) as f64
        }
    }
}

/// Cumulative perturbation of one vortex in one deeper layer, relative to layer 0.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LayerOffset {
    dx: f64,
    dy: f64,
    radius_factor: f64,
    strength_factor: f64,
}

/// The seeded vortex population of a map and its evolution in time.
#[derive(Debug, Clone)]
pub struct CurrentModel {
    config: CurrentConfig,
    seed: u64,
    width_m: f64,
    height_m: f64,
    /// Layer-0 vortices at `t = 0`, strengths already scaled.
    base: Vec<Vortex>,
    /// `offsets[k - 1][i]`: vortex `i` in layer `k ≥ 1`.
    offsets: Vec<Vec<LayerOffset>>,
    /// Factor applied to the raw strengths to reach `max_speed_mps`.
    scale: f64,
    /// Layer-0 vortices after each update step computed so far (`walked[s]` after `s` steps),
    /// shared by clones: a snapshot no longer replays the random walk from the start.
    walked: Arc<Mutex<Vec<Arc<Vec<Vortex>>>>>,
    /// An ocean model's forecast (`source = "netcdf"`): what the vehicle senses; the vortices
    /// are then only the truth's departure from it.
    forecast: Option<Arc<GriddedCurrent>>,
    /// The gridded part of the truth when it is not the forecast (`netcdf.truth_file`).
    truth_file: Option<Arc<GriddedCurrent>>,
    /// Largest speed over the nodes of the gridded fields, m/s (0 without).
    gridded_peak_mps: f64,
}

/// Update steps whose vortex states [`CurrentModel`] keeps (68 h of 60 s updates); later steps
/// are walked on from the last kept one.
const WALK_CACHE_STEPS: usize = 4096;

/// The field at one update step: the vortices of every layer.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentSnapshot {
    /// Update step index (`floor(t / update_period_s)`).
    pub step: u64,
    /// Mission time at which this field became valid, seconds.
    pub valid_from_s: f64,
    /// Depth of each layer, metres.
    pub depths: Vec<f64>,
    /// Vortices of each layer (strengths scaled).
    pub layers: Vec<Vec<Vortex>>,
    /// Vertical-component scale `γ`.
    pub gamma: f64,
    /// An ocean model's field at this step, added to the vortices' (`source = "netcdf"`).
    /// Where it has no data the field is the vortices' alone: [`CurrentModel::build`]
    /// makes sure that happens only on land.
    pub gridded: Option<GriddedAt>,
}

/// Anything that gives the current velocity `(u, v, w)` in m/s at a point.
pub trait CurrentSampler: Sync {
    /// Velocity at `p = (x, y, z)` (z depth, positive down).
    fn velocity(&self, p: &Vec3) -> Vec3;
}

/// A spatially uniform current, for analytic checks and simple scenarios.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformCurrent(pub Vec3);

impl CurrentSampler for UniformCurrent {
    fn velocity(&self, _p: &Vec3) -> Vec3 {
        self.0
    }
}

impl CurrentModel {
    /// Samples the vortex population over a `width_m` × `height_m` map (SPEC §2.2).
    ///
    /// Centres are uniform over the map, radii `U(radius_min_m, radius_max_m)`, signs random;
    /// each raw strength gives its vortex alone a peak speed `U(0.5, 1)` m/s, then one factor
    /// scales all strengths so that the largest speed over the map at `t = 0` (over every
    /// layer) is `max_speed_mps`.
    pub fn new(config: &CurrentConfig, width_m: f64, height_m: f64, seed: u64) -> Result<Self> {
        config.validate("current")?;
        check::in_range_open_lo("map width (m)", width_m, 0.0, 1e7)?;
        check::in_range_open_lo("map height (m)", height_m, 0.0, 1e7)?;
        let mut rng = stream(seed, "current-vortices", 0);
        let mut base = Vec::with_capacity(config.vortices);
        for _ in 0..config.vortices {
            let x = rng.random::<f64>() * width_m;
            let y = rng.random::<f64>() * height_m;
            let l = config.radius_min_m
                + rng.random::<f64>() * (config.radius_max_m - config.radius_min_m);
            let peak = 0.5 + 0.5 * rng.random::<f64>();
            let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
            // Peak speed of one vortex ≈ 0.638 Γ/(2π l) at r ≈ 1.12 l.
            let strength = sign * peak * 2.0 * std::f64::consts::PI * l / 0.638_2;
            base.push(Vortex {
                x,
                y,
                radius_m: l,
                strength,
            });
        }
        let mut offsets = Vec::with_capacity(config.layers.saturating_sub(1));
        let mut prev: Vec<LayerOffset> = vec![
            LayerOffset {
                dx: 0.0,
                dy: 0.0,
                radius_factor: 1.0,
                strength_factor: 1.0
            };
            base.len()
        ];
        for k in 1..config.layers {
            let mut rng = stream(seed, "current-layer", k as u64);
            let layer: Vec<LayerOffset> = prev
                .iter()
                .zip(&base)
                .map(|(o, v)| {
                    let n = config.layer_noise;
                    let g = |r: &mut crate::seeding::SimRng| -> f64 { StandardNormal.sample(r) };
                    let l_prev = v.radius_m * o.radius_factor;
                    LayerOffset {
                        dx: o.dx + n * l_prev * g(&mut rng),
                        dy: o.dy + n * l_prev * g(&mut rng),
                        radius_factor: o.radius_factor * (n * g(&mut rng)).exp(),
                        strength_factor: o.strength_factor
                            * config.depth_decay
                            * (1.0 + n * g(&mut rng)).max(0.1),
                    }
                })
                .collect();
            offsets.push(layer.clone());
            prev = layer;
        }
        let mut model = Self {
            config: config.clone(),
            seed,
            width_m,
            height_m,
            base,
            offsets,
            scale: 1.0,
            walked: Arc::default(),
            forecast: None,
            truth_file: None,
            gridded_peak_mps: 0.0,
        };
        if config.vortices > 0 && config.max_speed_mps > 0.0 {
            let peak = model.peak_speed(&model.snapshot(0.0));
            if peak > 0.0 {
                model.scale = config.max_speed_mps / peak;
                for v in &mut model.base {
                    v.strength *= model.scale;
                }
            }
        } else if config.max_speed_mps == 0.0 {
            for v in &mut model.base {
                v.strength = 0.0;
            }
        }
        // The peak search walked the unscaled field.
        model.walked = Arc::default();
        Ok(model)
    }

    /// The configuration this model was built from.
    pub fn config(&self) -> &CurrentConfig {
        &self.config
    }
    /// The seed of this model.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Map size `(width, height)` in metres.
    pub fn extent(&self) -> (f64, f64) {
        (self.width_m, self.height_m)
    }
    /// The factor that was applied to the raw strengths.
    pub fn strength_scale(&self) -> f64 {
        self.scale
    }

    /// Builds the current of `config` over `map` (SPEC §2.2 and §6): the vortex field of
    /// [`new`](Self::new), or for `source = "netcdf"` the forecast file (relative paths against
    /// `base_dir`) with the vortices scaled to `netcdf.perturbation_mps` as the truth's departure.
    ///
    /// A NetCDF field is checked against the chart here (extent, depths down to `depth_max_m`,
    /// data over water at every time of the file); its time window is checked by
    /// [`check_window`](Self::check_window), which needs the mission's duration.
    pub fn build(
        config: &CurrentConfig,
        map: &TerrainMap,
        seed: u64,
        base_dir: Option<&std::path::Path>,
    ) -> Result<Self> {
        config.validate("current")?;
        match config.source {
            CurrentSource::Lamb => Self::new(config, map.width_m(), map.height_m(), seed),
            CurrentSource::Netcdf => {
                let mut vortices = config.clone();
                vortices.max_speed_mps = config.netcdf.perturbation_mps;
                let model = Self::new(&vortices, map.width_m(), map.height_m(), seed)?;
                Self::with_netcdf(model, config, map, base_dir)
            }
        }
    }

    #[cfg(feature = "netcdf")]
    fn with_netcdf(
        model: Self,
        config: &CurrentConfig,
        map: &TerrainMap,
        base_dir: Option<&std::path::Path>,
    ) -> Result<Self> {
        let nc = &config.netcdf;
        let resolve = |f: &str| {
            let p = std::path::PathBuf::from(f);
            match base_dir {
                Some(d) if p.is_relative() => d.join(p),
                _ => p,
            }
        };
        let req = netcdf::NetcdfRequest {
            u: nc.u.as_deref(),
            v: nc.v.as_deref(),
            w: nc.w.as_deref(),
            start_time: &nc.start_time,
            scale: nc.scale,
            no_data: nc.no_data,
            depth_max_m: config.depth_max_m,
        };
        let load = |f: &str| -> Result<Arc<GriddedCurrent>> {
            let g = netcdf::load(&resolve(f), map, &req)?;
            g.check_covers(map, config.depth_max_m, None)?;
            Ok(Arc::new(g))
        };
        let forecast = load(&nc.file)?;
        let truth = nc.truth_file.as_deref().map(load).transpose()?;
        Ok(model.with_gridded(forecast, truth))
    }

    #[cfg(not(feature = "netcdf"))]
    fn with_netcdf(
        _model: Self,
        _config: &CurrentConfig,
        _map: &TerrainMap,
        _base_dir: Option<&std::path::Path>,
    ) -> Result<Self> {
        Err(crate::error::EnvError::Current(
            "current.source = \"netcdf\" needs the `netcdf` feature of armsp-environment \
             (on by default)"
                .to_string(),
        ))
    }

    /// This model with an ocean model's `forecast` as the sensed field, and `truth` (default:
    /// the forecast) plus the vortices as the true one.
    pub fn with_gridded(
        mut self,
        forecast: Arc<GriddedCurrent>,
        truth: Option<Arc<GriddedCurrent>>,
    ) -> Self {
        self.forecast = Some(forecast);
        self.truth_file = truth;
        self.gridded_peak_mps = self.gridded().map(|g| g.peak_speed()).fold(0.0, f64::max);
        self
    }

    /// The gridded fields: the forecast and the truth file, those there are.
    fn gridded(&self) -> impl Iterator<Item = &Arc<GriddedCurrent>> {
        self.forecast.iter().chain(&self.truth_file)
    }

    /// The ocean model's forecast, when the source is one.
    pub fn forecast(&self) -> Option<&Arc<GriddedCurrent>> {
        self.forecast.as_ref()
    }

    /// The gridded part of the truth: the truth file, else the forecast.
    fn truth_grid(&self) -> Option<&Arc<GriddedCurrent>> {
        self.truth_file.as_ref().or(self.forecast.as_ref())
    }

    /// Checks that the gridded fields' times span the mission times `window_s` (a Lamb field
    /// spans every time). Their extent, depths and data over the chart's water, at all their
    /// times, were checked by [`build`](Self::build).
    pub fn check_window(&self, window_s: (f64, f64)) -> Result<()> {
        for g in self.gridded() {
            g.check_window(window_s)?;
        }
        Ok(())
    }

    /// Whether the field never changes: a frozen random walk and steady gridded fields.
    pub fn is_frozen(&self) -> bool {
        self.config.update_rate == 0.0 && self.gridded().all(|g| g.is_steady())
    }

    /// An upper bound on the current speed anywhere at any time, m/s: the gridded fields' peak
    /// plus 1.25 × the vortices' configured peak (their random walk may exceed it a little).
    pub fn peak_bound_mps(&self) -> f64 {
        self.gridded_peak_mps + 1.25 * self.config.max_speed_mps
    }

    /// The speed a picture's colour scale spans, m/s: `max_speed_mps` for the vortex field; the
    /// gridded fields' peak plus the perturbation's for an ocean model's.
    pub fn nominal_peak_mps(&self) -> f64 {
        self.gridded_peak_mps + self.config.max_speed_mps
    }

    /// Update step in force at mission time `t_s` (negative times count as step 0).
    pub fn step_at(&self, t_s: f64) -> u64 {
        if t_s <= 0.0 || self.is_frozen() {
            0
        } else {
            (t_s / self.config.update_period_s).floor() as u64
        }
    }

    /// The field the vehicle senses at mission time `t_s`, a pure function of `(seed, t)`: the
    /// vortices (`source = "lamb"`), or the forecast (`"netcdf"`).
    pub fn snapshot(&self, t_s: f64) -> CurrentSnapshot {
        self.snapshot_at_step(self.step_at(t_s))
    }

    /// The true field at mission time `t_s` — what the vehicle flies in and the obstacles drift
    /// in: the sensed field (`"lamb"`), or the forecast or truth file plus the vortices
    /// (`"netcdf"`).
    pub fn truth(&self, t_s: f64) -> CurrentSnapshot {
        self.truth_at_step(self.step_at(t_s))
    }

    /// One update of the random walk (4-8): the layer-0 vortices after step `s` from those
    /// after step `s − 1`.
    fn walk_step(&self, vortices: &mut [Vortex], s: u64) {
        let c = &self.config;
        let mut rng = stream(self.seed, "current-step", s);
        for (v, v0) in vortices.iter_mut().zip(&self.base) {
            let n: [f64; 4] = [
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            ];
            let ur = c.update_rate;
            v.x += ur * c.drift_centre_frac * v.radius_m * n[0];
            v.y += ur * c.drift_centre_frac * v.radius_m * n[1];
            v.radius_m = reflect(
                v.radius_m * (ur * c.drift_radius_frac * n[2]).exp(),
                c.radius_min_m,
                c.radius_max_m,
            );
            v.strength += ur * c.drift_strength_frac * v0.strength.abs() * n[3];
        }
    }

    /// The layer-0 vortices after `step` updates, from the kept steps (a pure function of the
    /// seed and the step, whatever was asked before).
    fn base_at_step(&self, step: u64) -> Arc<Vec<Vortex>> {
        let mut walked = self
            .walked
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if walked.is_empty() {
            walked.push(Arc::new(self.base.clone()));
        }
        let kept = walked.len() as u64;
        if step < kept {
            return Arc::clone(&walked[step as usize]);
        }
        let mut v = (*walked[walked.len() - 1]).clone();
        for s in kept..=step {
            self.walk_step(&mut v, s);
            if walked.len() < WALK_CACHE_STEPS {
                walked.push(Arc::new(v.clone()));
            }
        }
        Arc::new(v)
    }

    /// The sensed field after `step` updates (see [`snapshot`](Self::snapshot)).
    pub fn snapshot_at_step(&self, step: u64) -> CurrentSnapshot {
        match &self.forecast {
            None => self.vortices_at_step(step),
            Some(f) => {
                let c = &self.config;
                let valid_from_s = step as f64 * c.update_period_s;
                CurrentSnapshot {
                    step,
                    valid_from_s,
                    depths: (0..c.layers).map(|k| c.layer_depth(k)).collect(),
                    layers: vec![Vec::new(); c.layers],
                    gamma: c.vertical_gamma,
                    gridded: Some(GriddedAt::new(Arc::clone(f), valid_from_s)),
                }
            }
        }
    }

    /// The true field after `step` updates (see [`truth`](Self::truth)).
    pub fn truth_at_step(&self, step: u64) -> CurrentSnapshot {
        let mut s = self.vortices_at_step(step);
        s.gridded = self
            .truth_grid()
            .map(|g| GriddedAt::new(Arc::clone(g), s.valid_from_s));
        s
    }

    /// The vortices after `step` updates.
    fn vortices_at_step(&self, step: u64) -> CurrentSnapshot {
        let c = &self.config;
        let base = self.base_at_step(step);
        let mut layers = Vec::with_capacity(c.layers);
        layers.push(base.to_vec());
        for offs in &self.offsets {
            layers.push(
                base.iter()
                    .zip(offs)
                    .map(|(v, o)| Vortex {
                        x: v.x + o.dx,
                        y: v.y + o.dy,
                        radius_m: (v.radius_m * o.radius_factor)
                            .clamp(0.5 * c.radius_min_m, 2.0 * c.radius_max_m),
                        strength: v.strength * o.strength_factor,
                    })
                    .collect(),
            );
        }
        CurrentSnapshot {
            step,
            valid_from_s: step as f64 * c.update_period_s,
            depths: (0..c.layers).map(|k| c.layer_depth(k)).collect(),
            layers,
            gamma: c.vertical_gamma,
            gridded: None,
        }
    }

    /// Largest horizontal speed of a snapshot over the map (all layers): a coarse grid search
    /// followed by a pattern-search refinement of the best local maxima.
    pub fn peak_speed(&self, snap: &CurrentSnapshot) -> f64 {
        let h = (self.config.radius_min_m / 3.0).max(1.0);
        let nx = (self.width_m / h).ceil() as usize + 1;
        let ny = (self.height_m / h).ceil() as usize + 1;
        let clamp = |x: f64, y: f64| (x.clamp(0.0, self.width_m), y.clamp(0.0, self.height_m));
        let mut best = 0.0f64;
        for k in 0..snap.layers.len() {
            let speed = |x: f64, y: f64| {
                let (u, v) = snap.layer_velocity(k, x, y);
                (u * u + v * v).sqrt()
            };
            let mut grid = vec![0.0; nx * ny];
            // Rows of the coarse grid by the row sums (the last column clamped to the map).
            let fill_row = |iy: usize, row: &mut [f64]| {
                let y = (iy as f64 * h).clamp(0.0, self.height_m);
                let inside = ((self.width_m / h).floor() as usize + 1).min(nx);
                // Single-precision row sums locate the maxima (relative error ~1e-6); the
                // refinement below evaluates the field in double precision.
                let (mut u, mut v, mut w) = (
                    vec![0.0f32; inside],
                    vec![0.0f32; inside],
                    vec![0.0f32; inside],
                );
                snap.layer_row3_f32(k, 0.0, 0, h, y, &mut u, &mut v, &mut w);
                for (ix, g) in row.iter_mut().enumerate() {
                    *g = if ix < inside {
                        let (u, v) = (f64::from(u[ix]), f64::from(v[ix]));
                        (u * u + v * v).sqrt()
                    } else {
                        let (x, y) = clamp(ix as f64 * h, y);
                        speed(x, y)
                    };
                }
            };
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                grid.par_chunks_mut(nx)
                    .enumerate()
                    .for_each(|(iy, row)| fill_row(iy, row));
            }
            #[cfg(not(feature = "parallel"))]
            for (iy, row) in grid.chunks_mut(nx).enumerate() {
                fill_row(iy, row);
            }
            // Local maxima of the coarse grid, best first.
            let mut cands: Vec<(f64, usize)> = Vec::new();
            for iy in 0..ny {
                for ix in 0..nx {
                    let g = grid[iy * nx + ix];
                    let mut is_max = true;
                    for (ddx, ddy) in [
                        (-1i64, 0i64),
                        (1, 0),
                        (0, -1),
                        (0, 1),
                        (-1, -1),
                        (1, 1),
                        (-1, 1),
                        (1, -1),
                    ] {
                        let (jx, jy) = (ix as i64 + ddx, iy as i64 + ddy);
                        if jx >= 0
                            && jy >= 0
                            && (jx as usize) < nx
                            && (jy as usize) < ny
                            && grid[jy as usize * nx + jx as usize] > g
                        {
                            is_max = false;
                            break;
                        }
                    }
                    if is_max {
                        cands.push((g, iy * nx + ix));
                    }
                }
            }
            cands.sort_by(|a, b| b.0.total_cmp(&a.0));
            for &(_, i) in cands.iter().take(64) {
                let (mut x, mut y) = clamp((i % nx) as f64 * h, (i / nx) as f64 * h);
                let mut f = speed(x, y);
                let mut step = h;
                while step > 0.01 {
                    let mut moved = false;
                    for (ddx, ddy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                        let (nxp, nyp) = clamp(x + ddx * step, y + ddy * step);
                        let fn_ = speed(nxp, nyp);
                        if fn_ > f {
                            (x, y, f) = (nxp, nyp, fn_);
                            moved = true;
                        }
                    }
                    if !moved {
                        step *= 0.5;
                    }
                }
                best = best.max(f);
            }
        }
        best
    }
}

/// Reflects `x` into `[lo, hi]`.
fn reflect(x: f64, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return lo;
    }
    let span = hi - lo;
    let mut t = (x - lo).rem_euclid(2.0 * span);
    if t > span {
        t = 2.0 * span - t;
    }
    lo + t
}

impl CurrentSnapshot {
    /// Horizontal velocity of layer `k` at `(x, y)`: the analytic sum of (4-5).
    pub fn layer_velocity(&self, k: usize, x: f64, y: f64) -> (f64, f64) {
        let mut u = 0.0;
        let mut v = 0.0;
        for vx in &self.layers[k] {
            let (du, dv) = vx.velocity(x, y);
            u += du;
            v += dv;
        }
        (u, v)
    }

    /// `(u, v, w)` of layer `k` at `(x, y)`: (4-5) and (4-7) summed over the layer's vortices.
    pub fn layer_velocity3(&self, k: usize, x: f64, y: f64) -> [f64; 3] {
        let mut acc = [0.0; 3];
        for vx in &self.layers[k] {
            let d = vx.velocity3(x, y, self.gamma);
            acc[0] += d[0];
            acc[1] += d[1];
            acc[2] += d[2];
        }
        acc
    }

    /// `(u, v, w)` of layer `k` at the `out.len()` points `(x0 + (i0 + i)·dx, y)`: the same sums as
    /// [`layer_velocity3`](Self::layer_velocity3) (to about 1e-13 relative), computed a row at
    /// a time with the vortices in the outer loop so that the inner loop over the points has no
    /// branch or library call (the exponential is [`exp_neg`]) and vectorises. This is how the
    /// gridded field's tiles are filled.
    pub fn layer_row3(&self, k: usize, x0: f64, i0: usize, dx: f64, y: f64, out: &mut [[f64; 3]]) {
        for o in out.iter_mut() {
            *o = [0.0; 3];
        }
        let c0 = 0.5 * std::f64::consts::FRAC_1_PI;
        for vx in &self.layers[k] {
            let l2 = vx.radius_m * vx.radius_m;
            let inv_l2 = 1.0 / l2;
            let c = vx.strength * c0;
            let cw = self.gamma * c * inv_l2;
            let ddy = y - vx.y;
            let ddy2 = ddy * ddy;
            // The points within the near field (q ≤ FAR_FIELD_R2_OVER_L2) form one run of the
            // row; outside it the field is Γ/(2π r²)·(−dy, dx) and no exponential is needed.
            let reach2 = FAR_FIELD_R2_OVER_L2 * l2 - ddy2;
            let (near_lo, near_hi) = if reach2 < 0.0 {
                (out.len(), out.len())
            } else {
                let reach = reach2.sqrt();
                let at = |x: f64| (x - x0) / dx - i0 as f64;
                let lo = at(vx.x - reach).ceil().max(0.0);
                let hi = (at(vx.x + reach).floor() + 1.0).max(lo);
                let n = out.len() as f64;
                (lo.min(n) as usize, hi.min(n) as usize)
            };
            let far = |o: &mut [f64; 3], i: usize| {
                let ddx = x0 + (i0 + i) as f64 * dx - vx.x;
                let f = c / (ddx * ddx + ddy2);
                o[0] -= ddy * f;
                o[1] += ddx * f;
            };
            for (i, o) in out.iter_mut().enumerate().take(near_lo) {
                far(o, i);
            }
            for (i, o) in out.iter_mut().enumerate().skip(near_hi) {
                far(o, i);
            }
            for (i, o) in out.iter_mut().enumerate().take(near_hi).skip(near_lo) {
                let ddx = x0 + (i0 + i) as f64 * dx - vx.x;
                let r2 = ddx * ddx + ddy2;
                let q = r2 * inv_l2;
                let half = exp_neg(-0.5 * q);
                // (1 − e^{−q}) / r², with its limit 1/l² at the centre; a point at the run's
                // edge may lie just beyond the near field, where this is the far field's value
                // to within e^{−36}.
                let bracket = if q < 1e-8 {
                    (1.0 - 0.5 * q) * inv_l2
                } else {
                    (1.0 - half * half) / r2
                };
                let f = c * bracket;
                o[0] -= ddy * f;
                o[1] += ddx * f;
                o[2] += if q > 2.0 * FAR_FIELD_R2_OVER_L2 {
                    0.0
                } else {
                    cw * half
                };
            }
        }
    }

    /// [`layer_row3`](Self::layer_row3) in single precision into separate `u`, `v`, `w` rows
    /// (equal lengths), for the gridded field whose tiles hold single precision anyway: the
    /// inner loops over the points vectorise four wide. Within about 1e-6 of the largest
    /// contribution of the double-precision sums (tested).
    #[allow(clippy::too_many_arguments)]
    pub fn layer_row3_f32(
        &self,
        k: usize,
        x0: f64,
        i0: usize,
        dx: f64,
        y: f64,
        u: &mut [f32],
        v: &mut [f32],
        w: &mut [f32],
    ) {
        u.fill(0.0);
        v.fill(0.0);
        w.fill(0.0);
        let row = Row { x0, i0, dx, y };
        add_row3_f32(&self.layers[k], self.gamma, &row, u, v, w);
    }

    /// The field of layer `k` on `tile`, in single precision, row-major into `u`, `v`, `w`
    /// (each `cols · rows`).
    ///
    /// Vortices near the tile are summed point by point as in
    /// [`layer_row3_f32`](Self::layer_row3_f32). The others — every tile node beyond their
    /// near field (`r² > 36 l²`, where the Lamb vortex is a point vortex to within `e^{−36}`)
    /// and at least [`TILE_EXPANSION_SEPARATION`] tile half-diagonals from the tile's centre —
    /// are summed once into a local (Taylor) expansion about the centre: with `z = x + i y`,
    /// their `u − i v = Σ_k −i c_k / (z − z_k) = Σ_n a_n (z − z_c)^n`,
    /// `a_n = Σ_k i c_k / (z_k − z_c)^{n+1}` (`c_k = Γ_k / 2π`), truncated where the remainder
    /// bound `Σ_k |c_k| / R_k · (ρ/R_k)^p / (1 − ρ/R_k)` (ρ the half-diagonal, `R_k` the
    /// vortex's distance from the centre) falls below [`TILE_EXPANSION_TOL`] m/s. Each node
    /// then costs `p` complex multiply-adds instead of a division per far vortex.
    pub fn layer_tile_f32(
        &self,
        k: usize,
        tile: &Tile,
        u: &mut [f32],
        v: &mut [f32],
        w: &mut [f32],
    ) {
        let Tile {
            x0,
            y0,
            dx,
            cols,
            rows,
        } = *tile;
        let n = cols * rows;
        u[..n].fill(0.0);
        v[..n].fill(0.0);
        w[..n].fill(0.0);
        let TileExpansion {
            near,
            b,
            terms,
            xc,
            yc,
            rho,
        } = self.tile_expansion(k, tile);
        let bf: Vec<(f32, f32)> = b[..terms]
            .iter()
            .map(|&(r, i)| (r as f32, i as f32))
            .collect();
        let inv_rho = 1.0 / rho;
        for j in 0..rows {
            let y = y0 + j as f64 * dx;
            let (ur, vr, wr) = (
                &mut u[j * cols..(j + 1) * cols],
                &mut v[j * cols..(j + 1) * cols],
                &mut w[j * cols..(j + 1) * cols],
            );
            if !near.is_empty() {
                let row = Row { x0, i0: 0, dx, y };
                add_row3_f32(&near, self.gamma, &row, ur, vr, wr);
            }
            if terms > 0 {
                let si = ((y - yc) * inv_rho) as f32;
                let s0 = ((x0 - xc) * inv_rho) as f32;
                let ds = (dx * inv_rho) as f32;
                for i in 0..cols {
                    let sr = s0 + i as f32 * ds;
                    // Horner: W = Σ b_n s^n.
                    let (mut wr_, mut wi_) = bf[terms - 1];
                    for &(br, bi) in bf[..terms - 1].iter().rev() {
                        let nr = wr_ * sr - wi_ * si + br;
                        let ni = wr_ * si + wi_ * sr + bi;
                        wr_ = nr;
                        wi_ = ni;
                    }
                    // W = u − i v.
                    ur[i] += wr_;
                    vr[i] -= wi_;
                }
            }
        }
    }

    /// The number of terms of the local expansion [`layer_tile_f32`](Self::layer_tile_f32)
    /// uses on this tile (0: every vortex is summed point by point).
    pub fn tile_expansion_terms(&self, k: usize, tile: &Tile) -> usize {
        self.tile_expansion(k, tile).terms
    }

    /// Splits layer `k`'s vortices for a tile into those summed point by point and the local
    /// expansion of the others (see [`layer_tile_f32`](Self::layer_tile_f32)).
    fn tile_expansion(&self, k: usize, tile: &Tile) -> TileExpansion {
        let Tile {
            x0,
            y0,
            dx,
            cols,
            rows,
        } = *tile;
        let half_w = 0.5 * (cols.max(1) - 1) as f64 * dx;
        let half_h = 0.5 * (rows.max(1) - 1) as f64 * dx;
        let (xc, yc) = (x0 + half_w, y0 + half_h);
        let rho = half_w.hypot(half_h).max(1e-9);
        let c0 = 0.5 * std::f64::consts::FRAC_1_PI;
        let mut near: Vec<Vortex> = Vec::new();
        let mut far: Vec<(f64, f64, f64)> = Vec::new(); // (x, y) of z_k − z_c, and c_k
        let (mut bound_scale, mut ratio_max) = (0.0f64, 0.0f64);
        for vx in &self.layers[k] {
            let (ex, ey) = (vx.x - xc, vx.y - yc);
            let r = ex.hypot(ey);
            let reach = FAR_FIELD_R2_OVER_L2.sqrt() * vx.radius_m;
            if r >= TILE_EXPANSION_SEPARATION * rho && r - rho > reach {
                let c = vx.strength * c0;
                far.push((ex, ey, c));
                let ratio = rho / r;
                bound_scale += c.abs() / r / (1.0 - ratio);
                ratio_max = ratio_max.max(ratio);
            } else {
                near.push(*vx);
            }
        }
        // The smallest p with bound_scale · ratio_max^p ≤ tol.
        let terms = if far.is_empty() {
            0
        } else if bound_scale <= TILE_EXPANSION_TOL {
            1
        } else {
            let p = (TILE_EXPANSION_TOL / bound_scale).ln() / ratio_max.ln();
            (p.ceil() as usize).clamp(1, TILE_EXPANSION_MAX_TERMS)
        };
        // b_n = a_n ρ^n: the polynomial is in s = (z − z_c)/ρ, |s| ≤ 1 on the tile.
        let mut b = [(0.0f64, 0.0f64); TILE_EXPANSION_MAX_TERMS];
        for &(ex, ey, c) in &far {
            // 1/(z_k − z_c).
            let d2 = ex * ex + ey * ey;
            let (ir, ii) = (ex / d2, -ey / d2);
            // i c / (z_k − z_c) = (0 + i c)(ir + i ii) = (−c ii, c ir), then × ρ/(z_k − z_c).
            let (mut tr, mut ti) = (-c * ii, c * ir);
            for bn in b.iter_mut().take(terms) {
                bn.0 += tr;
                bn.1 += ti;
                let (nr, ni) = (tr * ir - ti * ii, tr * ii + ti * ir);
                tr = nr * rho;
                ti = ni * rho;
            }
        }
        TileExpansion {
            near,
            b,
            terms,
            xc,
            yc,
            rho,
        }
    }

    /// The two layers bracketing depth `z` and the weight of the deeper one (depth clamped to
    /// the layer range).
    #[inline]
    pub fn depth_bracket(&self, z: f64) -> (usize, usize, f64) {
        bracket(&self.depths, z)
    }

    /// The index of the layer at exactly depth `z`, if there is one.
    pub fn layer_index(&self, z: f64) -> Option<usize> {
        self.depths.iter().position(|d| (d - z).abs() < 1e-9)
    }
}

/// A rectangle of grid nodes: `cols × rows` nodes spaced `dx` from `(x0, y0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tile {
    /// West edge, metres.
    pub x0: f64,
    /// South edge, metres.
    pub y0: f64,
    /// Node spacing, metres.
    pub dx: f64,
    /// Nodes east-west.
    pub cols: usize,
    /// Nodes north-south.
    pub rows: usize,
}

/// A tile's split of a layer's vortices: those summed point by point, and the coefficients
/// `b_n` (`n < terms`) of the others' local expansion about `(xc, yc)` in `s = (z − z_c)/ρ`.
struct TileExpansion {
    near: Vec<Vortex>,
    b: [(f64, f64); TILE_EXPANSION_MAX_TERMS],
    terms: usize,
    xc: f64,
    yc: f64,
    rho: f64,
}

/// A row of grid nodes: `x0 + (i0 + i)·dx` for `i` in the row, at north `y`.
struct Row {
    x0: f64,
    i0: usize,
    dx: f64,
    y: f64,
}

/// Adds the single-precision field of `vortices` (vertical factor `gamma`) on `row` to `u`,
/// `v`, `w` (equal lengths): the body of [`CurrentSnapshot::layer_row3_f32`].
fn add_row3_f32(
    vortices: &[Vortex],
    gamma: f64,
    row: &Row,
    u: &mut [f32],
    v: &mut [f32],
    w: &mut [f32],
) {
    let Row { x0, i0, dx, y } = *row;
    let n = u.len().min(v.len()).min(w.len());
    let c0 = 0.5 * std::f64::consts::FRAC_1_PI;
    let dxf = dx as f32;
    for vx in vortices {
        let l2 = vx.radius_m * vx.radius_m;
        let c = (vx.strength * c0) as f32;
        let inv_l2 = (1.0 / l2) as f32;
        let cw = (gamma * vx.strength * c0 / l2) as f32;
        let ddy = (y - vx.y) as f32;
        let ddy2 = ddy * ddy;
        // Offset of point 0 from the vortex, in single precision from here on.
        let base = (x0 + i0 as f64 * dx - vx.x) as f32;
        let reach2 = FAR_FIELD_R2_OVER_L2 * l2 - f64::from(ddy2);
        let (near_lo, near_hi) = if reach2 < 0.0 {
            (n, n)
        } else {
            let reach = reach2.sqrt();
            let at = |x: f64| (x - x0) / dx - i0 as f64;
            let lo = at(vx.x - reach).ceil().max(0.0);
            let hi = (at(vx.x + reach).floor() + 1.0).max(lo);
            (lo.min(n as f64) as usize, hi.min(n as f64) as usize)
        };
        for range in [0..near_lo, near_hi..n] {
            for i in range {
                let ddx = base + i as f32 * dxf;
                let f = c / (ddx * ddx + ddy2);
                u[i] -= ddy * f;
                v[i] += ddx * f;
            }
        }
        for i in near_lo..near_hi {
            let ddx = base + i as f32 * dxf;
            let r2 = ddx * ddx + ddy2;
            let q = r2 * inv_l2;
            let half = exp_neg_f32(-0.5 * q);
            // (1 − e^{−q}) / r² = (1/l²)(1 − e^{−q})/q, with its series for small q (no
            // cancellation, and the limit 1/l² at the centre).
            let one_minus = if q < 0.05 {
                q * (1.0 - q * (0.5 - q * (1.0 / 6.0 - q * (1.0 / 24.0))))
            } else {
                1.0 - half * half
            };
            let f = if q < 0.05 {
                c * inv_l2 * (one_minus / q.max(f32::MIN_POSITIVE))
            } else {
                c * one_minus / r2
            };
            let f = if q < 1e-12 { c * inv_l2 } else { f };
            u[i] -= ddy * f;
            v[i] += ddx * f;
            w[i] += cw * half;
        }
    }
}

/// `e^x` for `x ≤ 0` (down to about −700) without a library call or a branch: `x = k ln 2 + r`
/// with `|r| ≤ ln 2 / 2` (`k` rounded by the 1.5·2⁵² trick), `e^r` by its Taylor series to
/// degree 12 (truncation below 1e-15 relative), scaled by `2^k` built from its exponent bits.
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    const LN2_HI: f64 = 0.693_147_180_369_123_8;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let x = x.max(-700.0);
    let k = (x * std::f64::consts::LOG2_E + ROUND) - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Horner form of Σ r^n / n!, n ≤ 12.
    let mut p = 1.0 / 479_001_600.0;
    for d in [
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5_040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
        1.0,
    ] {
        p = p * r + 1.0 / d;
    }
    let scale = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    p * scale
}

/// `e^x` for `x ≤ 0` in single precision without a library call or a branch (as [`exp_neg`],
/// Taylor series to degree 7: below 1e-7 relative).
#[inline(always)]
pub fn exp_neg_f32(x: f32) -> f32 {
    const ROUND: f32 = 12_582_912.0; // 1.5 · 2^23
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = x.max(-87.0);
    let k = (x * std::f32::consts::LOG2_E + ROUND) - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 5040.0;
    for d in [720.0, 120.0, 24.0, 6.0, 2.0, 1.0, 1.0] {
        p = p * r + 1.0 / d;
    }
    let scale = f32::from_bits(((k as i32 + 127) as u32) << 23);
    p * scale
}

/// Bracketing layers of depth `z` in ascending `depths`, and the weight of the deeper one.
#[inline]
pub(crate) fn bracket(depths: &[f64], z: f64) -> (usize, usize, f64) {
    let n = depths.len();
    if n == 1 || z <= depths[0] {
        return (0, 0, 0.0);
    }
    if z >= depths[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let span = depths[n - 1] - depths[0];
    let mut k = (((z - depths[0]) / span) * (n - 1) as f64) as usize;
    k = k.min(n - 2);
    while k > 0 && depths[k] > z {
        k -= 1;
    }
    while k + 1 < n - 1 && depths[k + 1] <= z {
        k += 1;
    }
    let w = (z - depths[k]) / (depths[k + 1] - depths[k]);
    (k, k + 1, w)
}

impl CurrentSnapshot {
    /// The vortices' part of the field: (4-5)/(4-7) in the bracketing layers, linear in depth.
    pub fn vortex_velocity(&self, p: &Vec3) -> Vec3 {
        let (k0, k1, w) = self.depth_bracket(p.z);
        let a = self.layer_velocity3(k0, p.x, p.y);
        if k0 == k1 || w == 0.0 {
            return Vec3::new(a[0], a[1], a[2]);
        }
        let b = self.layer_velocity3(k1, p.x, p.y);
        Vec3::new(
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        )
    }

    /// The ocean model's part of the field (zero without one, and where it has no data).
    #[inline]
    pub fn gridded_velocity(&self, p: &Vec3) -> Vec3 {
        match &self.gridded {
            Some(g) => g.velocity(p).unwrap_or_else(Vec3::zeros),
            None => Vec3::zeros(),
        }
    }

    /// This field `factor` times as strong (vortex strengths and the ocean model's field):
    /// a current stronger than the model, for fault injection.
    pub fn scaled(mut self, factor: f64) -> Self {
        if factor != 1.0 {
            for layer in &mut self.layers {
                for v in layer {
                    v.strength *= factor;
                }
            }
            if let Some(g) = &mut self.gridded {
                g.scale *= factor;
            }
        }
        self
    }

    /// Whether no layer holds a vortex (the field is the ocean model's alone).
    pub fn vortex_free(&self) -> bool {
        self.layers.iter().all(Vec::is_empty)
    }
}

impl CurrentSampler for CurrentSnapshot {
    /// The vortices' field plus the ocean model's (no data counts as none).
    fn velocity(&self, p: &Vec3) -> Vec3 {
        let v = self.vortex_velocity(p);
        if self.gridded.is_some() {
            v + self.gridded_velocity(p)
        } else {
            v
        }
    }
}

#[cfg(test)]
mod tests;
