//! Uncertain obstacles (thesis §4.2.2, SPEC §2.3): true state, sensed estimate, uncertainty
//! growth and prediction.
//!
//! **Decisions.** Obstacles are spheres in 3-D. Each has a *true* trajectory (precomputed at
//! `step_s` resolution up to `horizon_s`, linear in between; held at the last state past the
//! horizon) and a constant physical radius; collisions in the simulation use that true state.
//! The planner sees [`ObstacleEstimate`]s from a sonar with Gaussian noise, within sensor range,
//! and avoids their *collision boundary*: radius + 2σ (the ≈ 98 % confidence radius), where σ
//! grows linearly with the time since sensing. The three kinds:
//! 1. **quasi-static** (4-2): fixed centre; σ(t) = σ0 + g·t grows with mission time;
//! 2. **moving** (4-3): a random walk whose steps are bounded by `moving_step_m` per axis;
//! 3. **current-driven** (4-4): self-propelled at a constant random velocity, drifted by the
//!    local current, with Gaussian noise `drift_noise_m` per step.

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::Vec3;
use crate::check;
use crate::current::{CurrentModel, CurrentSampler, CurrentSnapshot};
use crate::error::{ConfigError, EnvError, Result};
use crate::map::TerrainMap;
use crate::seeding::{SimRng, derive_seed, stream};

/// The three kinds of SPEC §2.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleKind {
    /// Fixed centre, uncertainty growing with time (4-2).
    QuasiStatic,
    /// Random walk with bounded steps (4-3).
    Moving,
    /// Self-propelled and drifted by the current (4-4).
    CurrentDriven,
}

/// Settings of the obstacle population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Number of quasi-static uncertain obstacles.
    pub quasi_static: usize,
    /// Number of moving obstacles.
    pub moving: usize,
    /// Number of current-driven obstacles.
    pub current_driven: usize,
    /// Smallest physical radius, metres.
    pub radius_min_m: f64,
    /// Largest physical radius, metres.
    pub radius_max_m: f64,
    /// Initial position uncertainty σ0, metres.
    pub sigma0_m: f64,
    /// Growth of the quasi-static uncertainty, metres per second (4-2).
    pub sigma_growth_mps: f64,
    /// Bound of a moving obstacle's step per axis, metres per `step_s` (4-3).
    pub moving_step_m: f64,
    /// Largest self-propulsion speed of a current-driven obstacle, m/s (4-4).
    pub self_speed_max_mps: f64,
    /// Gaussian position noise of a current-driven obstacle per step, metres (4-4).
    pub drift_noise_m: f64,
    /// Standard deviation of the sonar's position error, metres.
    pub sonar_sigma_m: f64,
    /// Range within which the vehicle senses obstacles, metres (ADCP/sonar range).
    pub sensor_range_m: f64,
    /// Time step of the true trajectories, seconds.
    pub step_s: f64,
    /// Mission time up to which trajectories are computed, seconds.
    pub horizon_s: f64,
    /// Shallowest obstacle centre, metres.
    pub depth_min_m: f64,
    /// Deepest obstacle centre, metres.
    pub depth_max_m: f64,
    /// Distance an obstacle's boundary keeps from the points it must not cover (waypoints,
    /// a leg's start and target), metres.
    pub keep_out_m: f64,
    /// Where a mission world's obstacles start (thesis §5.5.1): on the network's edges
    /// (default) or anywhere on the chart. A scenario world places its obstacles on its one
    /// leg (`scenario.obstacle_spread_m`) and refuses this key.
    pub placement: MissionPlacement,
    /// Sideways spread of an obstacle placed on an edge: the standard deviation of its offset
    /// from the edge, in units of its own radius (thesis §5.5.1, `σ² ≈ Θ_r`, read as a spread
    /// of the order of the obstacle's size).
    pub edge_spread_radii: f64,
}

/// Where a mission world's obstacles start ([`ObstacleConfig::placement`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MissionPlacement {
    /// Between the waypoints of the network's edges, as the thesis places them (§5.5.1):
    /// an edge drawn with probability proportional to its length, a point at `U(0.2, 0.8)` of
    /// it, offset sideways by `N(0, edge_spread_radii · radius)`.
    #[default]
    Edges,
    /// Uniformly over the whole chart (the project's placement before 2026-12).
    Chart,
}

impl Default for ObstacleConfig {
    fn default() -> Self {
        Self {
            quasi_static: 3,
            moving: 2,
            current_driven: 2,
            radius_min_m: 30.0,
            radius_max_m: 100.0,
            sigma0_m: 5.0,
            sigma_growth_mps: 0.005,
            moving_step_m: 10.0,
            self_speed_max_mps: 0.3,
            drift_noise_m: 2.0,
            sonar_sigma_m: 5.0,
            sensor_range_m: 1000.0,
            step_s: 10.0,
            horizon_s: 14_400.0,
            depth_min_m: 0.0,
            depth_max_m: 100.0,
            keep_out_m: 100.0,
            placement: MissionPlacement::Edges,
            edge_spread_radii: 1.0,
        }
    }
}

impl ObstacleConfig {
    /// Checks every value; `prefix` is the dotted key of this table.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let k = |n: &str| format!("{prefix}.{n}");
        check::count_in_range(&k("quasi_static"), self.quasi_static, 0, 500)?;
        check::count_in_range(&k("moving"), self.moving, 0, 500)?;
        check::count_in_range(&k("current_driven"), self.current_driven, 0, 500)?;
        check::in_range_open_lo(&k("radius_min_m"), self.radius_min_m, 0.0, 1e4)?;
        check::in_range(
            &k("radius_max_m"),
            self.radius_max_m,
            self.radius_min_m,
            1e4,
        )?;
        check::in_range(&k("sigma0_m"), self.sigma0_m, 0.0, 1e4)?;
        check::in_range(&k("sigma_growth_mps"), self.sigma_growth_mps, 0.0, 10.0)?;
        check::in_range(&k("moving_step_m"), self.moving_step_m, 0.0, 1e4)?;
        check::in_range(&k("self_speed_max_mps"), self.self_speed_max_mps, 0.0, 10.0)?;
        check::in_range(&k("drift_noise_m"), self.drift_noise_m, 0.0, 1e4)?;
        check::in_range(&k("sonar_sigma_m"), self.sonar_sigma_m, 0.0, 1e4)?;
        check::in_range(&k("sensor_range_m"), self.sensor_range_m, 0.0, 1e6)?;
        check::in_range_open_lo(&k("step_s"), self.step_s, 0.0, 3600.0)?;
        check::in_range(&k("horizon_s"), self.horizon_s, 0.0, 1e7)?;
        check::in_range(&k("depth_min_m"), self.depth_min_m, 0.0, 11_000.0)?;
        check::in_range(
            &k("depth_max_m"),
            self.depth_max_m,
            self.depth_min_m,
            11_000.0,
        )?;
        check::in_range(&k("keep_out_m"), self.keep_out_m, 0.0, 1e5)?;
        check::in_range(&k("edge_spread_radii"), self.edge_spread_radii, 0.0, 1e3)?;
        if self.horizon_s / self.step_s > 5e6 {
            return Err(ConfigError::new(
                k("horizon_s"),
                self.horizon_s,
                format!("at most 5e6 × step_s = {}", 5e6 * self.step_s),
            ));
        }
        Ok(())
    }

    /// Total number of obstacles.
    pub fn count(&self) -> usize {
        self.quasi_static + self.moving + self.current_driven
    }
}

/// Where obstacles are placed.
#[derive(Debug, Clone, PartialEq)]
pub enum Placement {
    /// Uniformly over a rectangle `[x_min, y_min, x_max, y_max]` (a mission area).
    Region([f64; 4]),
    /// Between two points, as the thesis places them on an ORPP leg: along the segment at
    /// `U(0.2, 0.8)` of its length, offset sideways by `N(0, spread_m)`.
    Between {
        /// Leg start.
        a: Vec3,
        /// Leg target.
        b: Vec3,
        /// Standard deviation of the sideways offset, metres.
        spread_m: f64,
    },
    /// On one of several segments (a network's edges, thesis §5.5.1): a segment drawn with
    /// probability proportional to its horizontal length, then as [`Placement::Between`] on
    /// it with the sideways offset `N(0, spread_radii · radius)`. At least one segment must
    /// have a positive length.
    Segments {
        /// The segments' ends.
        segments: Vec<(Vec3, Vec3)>,
        /// Standard deviation of the sideways offset, in units of the obstacle's radius.
        spread_radii: f64,
    },
}

/// A point at `U(0.2, 0.8)` of the horizontal segment `a → b`, offset sideways by
/// `N(0, spread_m)`.
fn point_beside(a: Vec3, b: Vec3, spread_m: f64, rng: &mut SimRng) -> (f64, f64) {
    let u = 0.2 + 0.6 * rng.random::<f64>();
    let d = b - a;
    let len = (d.x * d.x + d.y * d.y).sqrt().max(1e-9);
    let side: f64 = StandardNormal.sample(rng);
    let off = side * spread_m;
    (
        a.x + u * d.x - d.y / len * off,
        a.y + u * d.y + d.x / len * off,
    )
}

/// One obstacle's fixed description.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Obstacle {
    /// Index in the field.
    pub id: usize,
    /// Kind.
    pub kind: ObstacleKind,
    /// Physical radius, metres.
    pub radius_m: f64,
    /// Self-propelled velocity (current-driven kind), m/s.
    pub self_velocity: [f64; 3],
}

/// The true state of an obstacle at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObstacleState {
    /// Obstacle index.
    pub id: usize,
    /// Kind.
    pub kind: ObstacleKind,
    /// True centre.
    pub centre: Vec3,
    /// True velocity (finite difference of the trajectory).
    pub velocity: Vec3,
    /// Physical radius, metres.
    pub radius_m: f64,
    /// Position uncertainty σ of the obstacle's description at this time, metres.
    pub sigma_m: f64,
}

impl ObstacleState {
    /// Collision boundary: radius + 2σ.
    pub fn boundary_radius(&self) -> f64 {
        self.radius_m + 2.0 * self.sigma_m
    }
}

/// What the vehicle's sonar reports of an obstacle, and the prediction it supports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleEstimate {
    /// Obstacle index.
    pub id: usize,
    /// Kind.
    pub kind: ObstacleKind,
    /// Sensed centre.
    pub centre: Vec3,
    /// Sensed velocity, m/s.
    pub velocity: Vec3,
    /// Radius, metres.
    pub radius_m: f64,
    /// Position uncertainty at sensing, metres.
    pub sigma_m: f64,
    /// Linear growth of σ per second after sensing, m/s.
    pub sigma_growth_mps: f64,
    /// Diffusive growth of σ after sensing (random-walk spread, σ grows as `d √Δt`), m/√s.
    pub sigma_diffusion: f64,
    /// Mission time of the measurement, seconds.
    pub sensed_at_s: f64,
    /// Mission time up to which the sensed velocity holds; `None`: for ever. A moving
    /// obstacle's velocity is that of its current random-walk step, which ends at the next
    /// step boundary; after it the walk's increments have mean zero.
    #[serde(default)]
    pub velocity_until_s: Option<f64>,
    /// A current-driven obstacle's drift through the current the vehicle knows
    /// ([`drifting_in`](Self::drifting_in)); `None`: the straight line of the sensed velocity.
    #[serde(skip)]
    pub drift: Option<std::sync::Arc<DriftTrack>>,
}

/// Step of a predicted drift, seconds: an Euler step of 60 s predicts the same centres within
/// a metre at the 90th percentile over 3200 predictions of the chapter-5 worlds (10 s: the
/// obstacles' own step), so 30 s is well inside what the current's spatial scale needs.
pub const DRIFT_STEP_S: f64 = 30.0;

/// How far ahead a drift is predicted, seconds; beyond it the centre goes on at the drift's
/// last velocity. It covers a leg (the chapter-5 legs take 200–1300 s) and its re-plans.
pub const DRIFT_HORIZON_S: f64 = 1800.0;

/// A predicted drift: the centres every [`DRIFT_STEP_S`] from the time of sensing, then on at
/// `velocity_after`.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftTrack {
    centres: Vec<Vec3>,
    velocity_after: Vec3,
}

impl DriftTrack {
    /// The centre `dt_s` after sensing: linear between the predicted centres.
    #[inline]
    fn centre_after(&self, dt_s: f64) -> Vec3 {
        let f = dt_s.max(0.0) / DRIFT_STEP_S;
        let last = self.centres.len() - 1;
        if f >= last as f64 {
            return self.centres[last] + self.velocity_after * (dt_s - last as f64 * DRIFT_STEP_S);
        }
        let k = f as usize;
        let w = f - k as f64;
        self.centres[k] + (self.centres[k + 1] - self.centres[k]) * w
    }
}

impl ObstacleEstimate {
    /// The estimate with a current-driven obstacle's drift predicted through `current`, the
    /// field as the vehicle knows it (4-4 with its noise's mean, zero): its own velocity is the
    /// sensed velocity less `current` at the sensed centre, and from there the centre moves at
    /// that velocity plus `current` where it is, in Euler steps of [`DRIFT_STEP_S`] for
    /// [`DRIFT_HORIZON_S`], held where a step would end on land of `map` (as the obstacle
    /// itself is). Other kinds are returned as they are.
    ///
    /// *Why*: a vortex field turns a drifting obstacle within minutes; on 3200 predictions of
    /// the chapter-5 worlds, ten minutes ahead, the straight line of the sensed drift was 46 m
    /// off the true centre in the median and 93 m at the 90th percentile, the drift through the
    /// field 38 m and 75 m; with the sonar's velocity error left out, 29 / 65 m against
    /// 72 / 458 m twenty minutes ahead (docs/MODEL.md, "predicting a drifting obstacle").
    pub fn drifting_in(mut self, current: &dyn CurrentSampler, map: &TerrainMap) -> Self {
        if self.kind != ObstacleKind::CurrentDriven {
            return self;
        }
        let c0 = current.velocity(&self.centre);
        let own = self.velocity - Vec3::new(c0.x, c0.y, 0.0);
        let steps = (DRIFT_HORIZON_S / DRIFT_STEP_S).round() as usize;
        let mut centres = Vec::with_capacity(steps + 1);
        let mut p = self.centre;
        let mut v = self.velocity;
        centres.push(p);
        for _ in 0..steps {
            let c = current.velocity(&p);
            v = own + Vec3::new(c.x, c.y, 0.0);
            let next = p + v * DRIFT_STEP_S;
            if map.is_free(next.x, next.y) {
                p = next;
            } else {
                v = Vec3::zeros();
            }
            centres.push(p);
        }
        self.drift = Some(std::sync::Arc::new(DriftTrack {
            centres,
            velocity_after: v,
        }));
        self
    }

    /// Predicted centre at mission time `t_s`: on the predicted drift when there is one
    /// ([`drifting_in`](Self::drifting_in)); else the sensed centre moved at the sensed velocity
    /// from the time of sensing up to `velocity_until_s` (for ever when `None`), held after,
    /// on a straight line, monotonically in `t_s`.
    #[inline]
    pub fn centre_at(&self, t_s: f64) -> Vec3 {
        if let Some(d) = &self.drift {
            return d.centre_after(t_s - self.sensed_at_s);
        }
        let t = match self.velocity_until_s {
            Some(until) => t_s.min(until),
            None => t_s,
        };
        self.centre + self.velocity * (t - self.sensed_at_s).max(0.0)
    }

    /// Predicted centre and collision boundary radius (radius + 2σ) at mission time `t_s`:
    /// the centre of [`centre_at`](Self::centre_at) (constant velocity while it holds), σ
    /// growing after sensing as `g Δt + d √Δt`.
    #[inline]
    pub fn predict(&self, t_s: f64) -> (Vec3, f64) {
        let dt = (t_s - self.sensed_at_s).max(0.0);
        (
            self.centre_at(t_s),
            self.radius_m
                + 2.0
                    * (self.sigma_m
                        + self.sigma_growth_mps * dt
                        + self.sigma_diffusion * dt.sqrt()),
        )
    }
}

/// A seeded population of obstacles with precomputed true trajectories.
#[derive(Debug, Clone)]
pub struct ObstacleField {
    config: ObstacleConfig,
    seed: u64,
    obstacles: Vec<Obstacle>,
    /// `track[id][k]`: true centre at `k · step_s`.
    track: Vec<Vec<Vec3>>,
    /// `drift[id][k]`: a generated current-driven obstacle's mean velocity over step `k → k + 1`
    /// (its own plus the current's, zero where land held it; the step's noise left out);
    /// empty for the other kinds and for scripted tracks.
    drift: Vec<Vec<Vec3>>,
}

impl ObstacleField {
    /// A field with no obstacles.
    pub fn empty() -> Self {
        Self {
            config: ObstacleConfig {
                quasi_static: 0,
                moving: 0,
                current_driven: 0,
                ..Default::default()
            },
            seed: 0,
            obstacles: vec![],
            track: vec![],
            drift: vec![],
        }
    }

    /// A field of obstacles with given true tracks (`(kind, radius, centres every
    /// `config.step_s` from t = 0)`; the last centre holds after the track): scripted worlds
    /// for tests and for replaying obstacles observed elsewhere. Sensing and prediction follow
    /// `config` as for generated fields.
    pub fn scripted(
        config: &ObstacleConfig,
        seed: u64,
        tracks: Vec<(ObstacleKind, f64, Vec<Vec3>)>,
    ) -> Result<Self> {
        config.validate("obstacles")?;
        let mut obstacles = Vec::new();
        let mut track = Vec::new();
        for (id, (kind, radius_m, centres)) in tracks.into_iter().enumerate() {
            if centres.is_empty() || !(radius_m.is_finite() && radius_m > 0.0) {
                return Err(EnvError::Generation(format!(
                    "scripted obstacle {id}: a positive radius and at least one centre are needed"
                )));
            }
            obstacles.push(Obstacle {
                id,
                kind,
                radius_m,
                self_velocity: [0.0; 3],
            });
            track.push(centres);
        }
        Ok(Self {
            config: config.clone(),
            seed,
            obstacles,
            drift: vec![Vec::new(); track.len()],
            track,
        })
    }

    /// Places and simulates the obstacles. Centres lie on free water of `map`, and every
    /// obstacle's boundary keeps `keep_out_m` from each point of `keep_out` at the start.
    /// Current-driven obstacles drift with `current` (still water without one).
    pub fn generate(
        config: &ObstacleConfig,
        seed: u64,
        placement: &Placement,
        map: &TerrainMap,
        current: Option<&CurrentModel>,
        keep_out: &[Vec3],
    ) -> Result<Self> {
        Self::generate_clear_until(config, seed, placement, map, current, keep_out, 0.0)
    }

    /// [`generate`](Self::generate), with a quasi-static obstacle's boundary kept clear of
    /// `keep_out` up to mission time `until_s`: its σ grows by `sigma_growth_mps` (4-2), so its
    /// boundary at `until_s` is `radius + 2 (σ0 + g · until_s)`. A mission world keeps its
    /// waypoints clear for its whole budget: a waypoint under a boundary that has grown over it
    /// can be reached by no feasible path.
    pub fn generate_clear_until(
        config: &ObstacleConfig,
        seed: u64,
        placement: &Placement,
        map: &TerrainMap,
        current: Option<&CurrentModel>,
        keep_out: &[Vec3],
        until_s: f64,
    ) -> Result<Self> {
        config.validate("obstacles")?;
        // Cumulative horizontal lengths of the segments, to draw one by length.
        let cumulative: Vec<f64> = match placement {
            Placement::Segments { segments, .. } => segments
                .iter()
                .scan(0.0, |acc, (a, b)| {
                    *acc += (b - a).xy().norm();
                    Some(*acc)
                })
                .collect(),
            _ => Vec::new(),
        };
        if matches!(placement, Placement::Segments { .. })
            && config.count() > 0
            && cumulative.last().is_none_or(|&l| l.is_nan() || l <= 0.0)
        {
            return Err(EnvError::Generation(
                "obstacles are placed on the network's edges, but it has no edge of positive length"
                    .into(),
            ));
        }
        let kinds = std::iter::repeat_n(ObstacleKind::QuasiStatic, config.quasi_static)
            .chain(std::iter::repeat_n(ObstacleKind::Moving, config.moving))
            .chain(std::iter::repeat_n(
                ObstacleKind::CurrentDriven,
                config.current_driven,
            ));
        let mut obstacles = Vec::new();
        let mut starts = Vec::new();
        for (id, kind) in kinds.enumerate() {
            let mut rng = stream(seed, "obstacle", id as u64);
            let radius = config.radius_min_m
                + rng.random::<f64>() * (config.radius_max_m - config.radius_min_m);
            let growth = if kind == ObstacleKind::QuasiStatic {
                config.sigma_growth_mps * until_s.max(0.0)
            } else {
                0.0
            };
            let boundary = radius + 2.0 * (config.sigma0_m + growth) + config.keep_out_m;
            let mut placed = None;
            for _ in 0..2000 {
                let (x, y) = match placement {
                    Placement::Region([x0, y0, x1, y1]) => (
                        x0 + rng.random::<f64>() * (x1 - x0),
                        y0 + rng.random::<f64>() * (y1 - y0),
                    ),
                    Placement::Between { a, b, spread_m } => {
                        point_beside(*a, *b, *spread_m, &mut rng)
                    }
                    Placement::Segments {
                        segments,
                        spread_radii,
                    } => {
                        let total = cumulative.last().copied().unwrap_or(0.0);
                        let at = rng.random::<f64>() * total;
                        let k = cumulative
                            .partition_point(|&c| c <= at)
                            .min(segments.len() - 1);
                        let (a, b) = segments[k];
                        point_beside(a, b, spread_radii * radius, &mut rng)
                    }
                };
                let z = config.depth_min_m
                    + rng.random::<f64>() * (config.depth_max_m - config.depth_min_m);
                let p = Vec3::new(x, y, z);
                if map.is_free(x, y) && keep_out.iter().all(|k| (k - p).norm() >= boundary) {
                    placed = Some(p);
                    break;
                }
            }
            let start = placed.ok_or_else(|| {
                EnvError::Generation(format!(
                    "could not place obstacle {id} ({kind:?}, radius {radius:.0} m) on water away from the keep-out points"
                ))
            })?;
            let self_velocity = if kind == ObstacleKind::CurrentDriven {
                let heading = rng.random::<f64>() * std::f64::consts::TAU;
                let speed = rng.random::<f64>() * config.self_speed_max_mps;
                [speed * heading.cos(), speed * heading.sin(), 0.0]
            } else {
                [0.0; 3]
            };
            obstacles.push(Obstacle {
                id,
                kind,
                radius_m: radius,
                self_velocity,
            });
            starts.push(start);
        }
        let n_steps = (config.horizon_s / config.step_s).ceil() as usize + 1;
        let mut track: Vec<Vec<Vec3>> = starts
            .iter()
            .map(|s| {
                let mut v = Vec::with_capacity(n_steps);
                v.push(*s);
                v
            })
            .collect();
        let mut drift: Vec<Vec<Vec3>> = obstacles
            .iter()
            .map(|o| match o.kind {
                ObstacleKind::CurrentDriven => Vec::with_capacity(n_steps),
                _ => Vec::new(),
            })
            .collect();
        let mut snap: Option<CurrentSnapshot> = None;
        for k in 1..n_steps {
            let t = (k - 1) as f64 * config.step_s;
            if let Some(model) = current {
                let step = model.step_at(t);
                if snap.as_ref().is_none_or(|s| s.step != step) {
                    snap = Some(model.truth_at_step(step));
                }
            }
            for ((ob, tr), dr) in obstacles.iter().zip(track.iter_mut()).zip(drift.iter_mut()) {
                let p = tr[k - 1];
                let mut mean = Vec3::zeros();
                let mut rng: SimRng = stream(
                    derive_seed(seed, "obstacle-walk", ob.id as u64),
                    "step",
                    k as u64,
                );
                let next = match ob.kind {
                    ObstacleKind::QuasiStatic => p,
                    ObstacleKind::Moving => {
                        let s = config.moving_step_m;
                        let mut d = || (2.0 * rng.random::<f64>() - 1.0) * s;
                        Vec3::new(p.x + d(), p.y + d(), p.z + d())
                    }
                    ObstacleKind::CurrentDriven => {
                        let c = snap.as_ref().map_or(Vec3::zeros(), |s| s.velocity(&p));
                        let v = Vec3::from(ob.self_velocity) + Vec3::new(c.x, c.y, 0.0);
                        mean = v;
                        let n: [f64; 2] = [
                            StandardNormal.sample(&mut rng),
                            StandardNormal.sample(&mut rng),
                        ];
                        p + v * config.step_s + Vec3::new(n[0], n[1], 0.0) * config.drift_noise_m
                    }
                };
                // Obstacles stay on water, in the map and in their depth band.
                let mut next = next;
                next.z = next.z.clamp(config.depth_min_m, config.depth_max_m);
                let free = map.is_free(next.x, next.y);
                tr.push(if free {
                    next
                } else {
                    Vec3::new(p.x, p.y, next.z)
                });
                if ob.kind == ObstacleKind::CurrentDriven {
                    dr.push(if free { mean } else { Vec3::zeros() });
                }
            }
        }
        Ok(Self {
            config: config.clone(),
            seed,
            obstacles,
            track,
            drift,
        })
    }

    /// The configuration of the field.
    pub fn config(&self) -> &ObstacleConfig {
        &self.config
    }
    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }
    /// Whether the field has no obstacle.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    fn sigma_at(&self, kind: ObstacleKind, t_s: f64) -> f64 {
        match kind {
            ObstacleKind::QuasiStatic => {
                self.config.sigma0_m + self.config.sigma_growth_mps * t_s.max(0.0)
            }
            ObstacleKind::Moving | ObstacleKind::CurrentDriven => self.config.sigma0_m,
        }
    }

    /// Growth of σ that a planner should assume after sensing an obstacle of this kind:
    /// `(linear m/s, diffusive m/√s)`.
    fn prediction_growth(&self, kind: ObstacleKind) -> (f64, f64) {
        let c = &self.config;
        match kind {
            ObstacleKind::QuasiStatic => (c.sigma_growth_mps, 0.0),
            // A random walk with steps U(−s, s) per axis spreads as s/√3 per √step.
            ObstacleKind::Moving => (0.0, c.moving_step_m / 3f64.sqrt() / c.step_s.sqrt()),
            // Gaussian drift noise per step, plus an allowance for the velocity estimate. The
            // sonar's velocity error alone (0.05 m/s per axis with the defaults) would ask for
            // more; measured, the wider boundary made missions later and no safer
            // (docs/MODEL.md "predicting a drifting obstacle").
            ObstacleKind::CurrentDriven => (0.02, c.drift_noise_m / c.step_s.sqrt()),
        }
    }

    /// True state of obstacle `id` at mission time `t_s`.
    pub fn true_state(&self, id: usize, t_s: f64) -> ObstacleState {
        let ob = &self.obstacles[id];
        let tr = &self.track[id];
        let f = (t_s.max(0.0) / self.config.step_s).min((tr.len() - 1) as f64);
        let k = (f as usize).min(tr.len().saturating_sub(2));
        let (centre, velocity) = if tr.len() < 2 {
            (tr[0], Vec3::zeros())
        } else {
            let w = f - k as f64;
            let d = tr[k + 1] - tr[k];
            let v = if t_s / self.config.step_s > (tr.len() - 1) as f64 {
                Vec3::zeros()
            } else {
                d / self.config.step_s
            };
            (tr[k] + d * w, v)
        };
        ObstacleState {
            id,
            kind: ob.kind,
            centre,
            velocity,
            radius_m: ob.radius_m,
            sigma_m: self.sigma_at(ob.kind, t_s),
        }
    }

    /// True states of every obstacle at `t_s`.
    pub fn true_states(&self, t_s: f64) -> Vec<ObstacleState> {
        (0..self.obstacles.len())
            .map(|i| self.true_state(i, t_s))
            .collect()
    }

    /// The velocity a tracker reports of obstacle state `s` at `t_s`: a generated
    /// current-driven obstacle's mean drift (its own velocity plus the current where it is),
    /// else the true velocity. The drift's Gaussian step (4-4) has mean zero and lasts one
    /// `step_s`: with the defaults (2 m per 10 s) its finite difference is 0.2 m/s per axis of
    /// noise, which a straight line held for minutes turns into hundreds of metres.
    fn tracked_velocity(&self, s: &ObstacleState, t_s: f64) -> Vec3 {
        let dr = &self.drift[s.id];
        if dr.is_empty() {
            return s.velocity;
        }
        let k = (t_s.max(0.0) / self.config.step_s) as usize;
        dr.get(k).copied().unwrap_or_else(Vec3::zeros)
    }

    /// What the sonar reports at `t_s` from a vehicle at `vehicle`: every obstacle whose
    /// surface is within `sensor_range_m`, with Gaussian position and velocity errors drawn
    /// from a stream of `(seed, obstacle, trajectory step)`.
    pub fn sense(&self, vehicle: &Vec3, t_s: f64) -> Vec<ObstacleEstimate> {
        let step = (t_s.max(0.0) / self.config.step_s) as u64;
        let sigma = self.config.sonar_sigma_m;
        self.true_states(t_s)
            .into_iter()
            .filter(|s| (s.centre - vehicle).norm() - s.radius_m <= self.config.sensor_range_m)
            .map(|s| {
                let mut rng = stream(derive_seed(self.seed, "sonar", s.id as u64), "step", step);
                let mut g = || -> f64 { StandardNormal.sample(&mut rng) };
                let noise = Vec3::new(g(), g(), g()) * sigma;
                let vnoise = Vec3::new(g(), g(), 0.0) * (sigma / self.config.step_s) * 0.1;
                ObstacleEstimate {
                    id: s.id,
                    kind: s.kind,
                    centre: s.centre + noise,
                    velocity: self.tracked_velocity(&s, t_s) + vnoise,
                    radius_m: s.radius_m,
                    sigma_m: s.sigma_m + sigma,
                    sigma_growth_mps: self.prediction_growth(s.kind).0,
                    sigma_diffusion: self.prediction_growth(s.kind).1,
                    sensed_at_s: t_s,
                    velocity_until_s: match s.kind {
                        // The current random-walk step ends at the next step boundary.
                        ObstacleKind::Moving => Some((step + 1) as f64 * self.config.step_s),
                        ObstacleKind::QuasiStatic | ObstacleKind::CurrentDriven => None,
                    },
                    drift: None,
                }
            })
            .collect()
    }

    /// The first obstacle whose true physical sphere contains `p` at `t_s`, if any.
    pub fn collision(&self, p: &Vec3, t_s: f64) -> Option<usize> {
        (0..self.obstacles.len()).find(|&i| {
            let s = self.true_state(i, t_s);
            (s.centre - p).norm() < s.radius_m
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::{CurrentConfig, UniformCurrent};

    /// `n` quasi-static obstacles and no other, the rest default.
    fn quasi_static_only(n: usize) -> ObstacleConfig {
        ObstacleConfig {
            quasi_static: n,
            moving: 0,
            current_driven: 0,
            ..Default::default()
        }
    }

    fn water(n: usize) -> TerrainMap {
        TerrainMap::from_values(n, n, 10.0, vec![1.0; n * n]).unwrap()
    }

    /// The default current over the 3 km test map.
    fn current() -> CurrentModel {
        CurrentModel::new(&CurrentConfig::default(), 3000.0, 3000.0, 1).unwrap()
    }

    fn field(seed: u64) -> ObstacleField {
        field_with(
            &ObstacleConfig {
                horizon_s: 3600.0,
                ..Default::default()
            },
            seed,
        )
    }

    /// The obstacles of `cfg` over the 3 km water map, drifting in [`current`].
    fn field_with(cfg: &ObstacleConfig, seed: u64) -> ObstacleField {
        ObstacleField::generate(
            cfg,
            seed,
            &Placement::Region([0.0, 0.0, 3000.0, 3000.0]),
            &water(300),
            Some(&current()),
            &[Vec3::new(100.0, 100.0, 10.0)],
        )
        .unwrap()
    }

    /// What the sonar at the map's centre reports of the obstacles of `kind` at each of `times`,
    /// with the time of sensing.
    fn sensed_of_kind(
        f: &ObstacleField,
        kind: ObstacleKind,
        times: impl Iterator<Item = f64>,
    ) -> Vec<(f64, ObstacleEstimate)> {
        times
            .flat_map(|t| {
                f.sense(&Vec3::new(1500.0, 1500.0, 50.0), t)
                    .into_iter()
                    .filter(|e| e.kind == kind)
                    .map(move |e| (t, e))
            })
            .collect()
    }

    #[test]
    fn kinds_behave_as_modelled() {
        let f = field(3);
        assert_eq!(f.len(), 7);
        for ob in f.obstacles() {
            let s0 = f.true_state(ob.id, 0.0);
            let s1 = f.true_state(ob.id, 1800.0);
            match ob.kind {
                ObstacleKind::QuasiStatic => {
                    assert_eq!(s0.centre, s1.centre);
                    assert!((s1.sigma_m - (5.0 + 0.005 * 1800.0)).abs() < 1e-9);
                    assert!(s1.boundary_radius() > s0.boundary_radius());
                }
                ObstacleKind::Moving => {
                    assert_ne!(s0.centre, s1.centre);
                    let step = (f.true_state(ob.id, 10.0).centre - s0.centre).abs();
                    assert!(step.iter().all(|d| *d <= 10.0 + 1e-9));
                }
                ObstacleKind::CurrentDriven => assert!((s0.centre - s1.centre).norm() > 1.0),
            }
        }
    }

    #[test]
    fn reproducible_and_keeps_out() {
        let a = field(9);
        let b = field(9);
        assert_eq!(a.true_states(1234.0), b.true_states(1234.0));
        assert_ne!(a.true_states(0.0), field(10).true_states(0.0));
        for s in a.true_states(0.0) {
            assert!((s.centre - Vec3::new(100.0, 100.0, 10.0)).norm() >= s.radius_m + 100.0);
        }
        assert_eq!(
            a.sense(&Vec3::new(0.0, 0.0, 0.0), 50.0),
            b.sense(&Vec3::new(0.0, 0.0, 0.0), 50.0)
        );
    }

    #[test]
    fn sensing_is_range_limited_and_noisy() {
        let f = field(4);
        let all = f.sense(&Vec3::new(1500.0, 1500.0, 50.0), 100.0);
        let near = f.sense(&Vec3::new(-5000.0, -5000.0, 0.0), 100.0);
        assert!(near.is_empty());
        assert!(!all.is_empty());
        for e in &all {
            let s = f.true_state(e.id, 100.0);
            assert!((e.centre - s.centre).norm() < 60.0);
            let (c, r) = e.predict(400.0);
            assert!(r > e.radius_m + 2.0 * e.sigma_m);
            // Moving obstacles: the step's velocity holds to the step's end (t = 110 s).
            let held = if e.kind == ObstacleKind::Moving {
                10.0
            } else {
                300.0
            };
            assert!((c - (e.centre + e.velocity * held)).norm() < 1e-9);
        }
    }

    /// The prediction of a moving (random-walk) obstacle a minute ahead: its true centre lies
    /// within the predicted collision boundary's 2σ allowance nearly always, and the error is
    /// smaller than extrapolating the step's velocity for the whole minute would make it.
    #[test]
    fn moving_obstacles_are_predicted_within_their_boundary() {
        let (mut inside, mut total) = (0usize, 0usize);
        let (mut err_held, mut err_linear) = (0.0, 0.0);
        for seed in 0..20 {
            let f = field(seed);
            let times = (0..30).map(|k| 37.0 + 97.0 * f64::from(k));
            for (t, e) in sensed_of_kind(&f, ObstacleKind::Moving, times) {
                let ahead = t + 60.0;
                let truth = f.true_state(e.id, ahead).centre;
                let (c, r) = e.predict(ahead);
                total += 1;
                if (truth - c).norm() <= r - e.radius_m {
                    inside += 1;
                }
                err_held += (truth - c).norm();
                err_linear += (truth - (e.centre + e.velocity * 60.0)).norm();
            }
        }
        assert!(total >= 500, "{total} predictions");
        assert!(
            inside as f64 >= 0.95 * total as f64,
            "{inside} of {total} inside"
        );
        assert!(err_held < 0.7 * err_linear, "{err_held} vs {err_linear}");
    }

    /// A current-driven obstacle drifted through the field the vehicle senses is closer to its
    /// true centre ten minutes ahead, and inside its boundary more often, than on the straight
    /// line of its sensed velocity; with a sharper sonar (its velocity error then small beside
    /// the field's turns) the drift is much the closer of the two.
    #[test]
    fn drifting_obstacles_are_predicted_within_their_boundary() {
        let map = water(300);
        let cur = current();
        let run = |sonar_sigma_m: f64| {
            let cfg = ObstacleConfig {
                horizon_s: 3600.0,
                sonar_sigma_m,
                ..Default::default()
            };
            let (mut inside, mut inside_line, mut total) = (0usize, 0usize, 0usize);
            let (mut err_drift, mut err_line) = (0.0, 0.0);
            for seed in 0..20 {
                let f = field_with(&cfg, seed);
                let times = (0..40).map(|k| 37.0 + 71.0 * f64::from(k));
                for (t, e) in sensed_of_kind(&f, ObstacleKind::CurrentDriven, times) {
                    let ahead = t + 600.0;
                    let truth = f.true_state(e.id, ahead).centre;
                    let (cl, _) = e.predict(ahead);
                    let drift = e.drifting_in(&cur.snapshot(t), &map);
                    let (c, r) = drift.predict(ahead);
                    let within = r - drift.radius_m;
                    total += 1;
                    inside += usize::from((truth - c).norm() <= within);
                    inside_line += usize::from((truth - cl).norm() <= within);
                    err_drift += (truth - c).norm();
                    err_line += (truth - cl).norm();
                }
            }
            assert!(total >= 250, "{total} predictions");
            (inside, inside_line, total, err_drift / err_line)
        };
        let (inside, inside_line, total, ratio) = run(5.0);
        assert!(
            inside > inside_line,
            "{inside} against {inside_line} of {total}"
        );
        assert!(ratio < 0.9, "drift error / line error {ratio}");
        let (.., ratio) = run(0.5);
        assert!(
            ratio < 0.65,
            "drift error / line error {ratio} with a sharp sonar"
        );
    }

    /// With the sonar exact, a drifting obstacle's sensed velocity is its own plus the current
    /// where it is: the tracker leaves out the drift's random step, whose finite difference is
    /// `drift_noise_m / step_s` = 0.2 m/s per axis.
    #[test]
    fn a_tracked_drift_leaves_out_the_steps_noise() {
        let map = water(300);
        let cur = current();
        let cfg = ObstacleConfig {
            quasi_static: 0,
            moving: 0,
            current_driven: 3,
            sonar_sigma_m: 0.0,
            sensor_range_m: 1e6,
            horizon_s: 3600.0,
            ..Default::default()
        };
        let f = ObstacleField::generate(
            &cfg,
            4,
            &Placement::Region([500.0, 500.0, 2500.0, 2500.0]),
            &map,
            Some(&cur),
            &[],
        )
        .unwrap();
        let mut noisy = 0.0f64;
        for t in [0.0, 55.0, 1234.5, 3000.0] {
            let truth = cur.truth(t);
            for e in f.sense(&Vec3::zeros(), t) {
                let ob = &f.obstacles()[e.id];
                let k = (t / cfg.step_s) as usize;
                let p = f.track[e.id][k];
                let c = truth.velocity(&p);
                let mean = Vec3::from(ob.self_velocity) + Vec3::new(c.x, c.y, 0.0);
                // Zero where land (here the map's edge) held it over the step.
                let held = f.track[e.id][k + 1].xy() == p.xy();
                let expected = if held { Vec3::zeros() } else { mean };
                assert!(
                    (e.velocity - expected).norm() < 1e-9,
                    "{} vs {expected}",
                    e.velocity
                );
                noisy = noisy.max((f.true_state(e.id, t).velocity - mean).norm());
            }
        }
        assert!(
            noisy > 0.05,
            "the true step differs from its mean by {noisy} m/s"
        );
    }

    /// The predicted drift: a straight line in a uniform current (and on at its last velocity
    /// past the horizon), round the centre in a rotating field, and held at the coast.
    #[test]
    fn a_drift_follows_the_known_current_and_stops_at_land() {
        struct Rotation;
        impl CurrentSampler for Rotation {
            fn velocity(&self, p: &Vec3) -> Vec3 {
                // Solid-body rotation about (1500, 1500), 1 turn per ~2 h.
                Vec3::new(-(p.y - 1500.0), p.x - 1500.0, 0.0) * 8.7e-4
            }
        }
        let estimate = |centre: Vec3, velocity: Vec3| ObstacleEstimate {
            id: 0,
            kind: ObstacleKind::CurrentDriven,
            centre,
            velocity,
            radius_m: 20.0,
            sigma_m: 5.0,
            sigma_growth_mps: 0.0,
            sigma_diffusion: 0.0,
            sensed_at_s: 100.0,
            velocity_until_s: None,
            drift: None,
        };
        let map = water(300);
        let c0 = Vec3::new(1000.0, 1000.0, 30.0);
        let v = Vec3::new(0.3, -0.1, 0.0);
        let d = estimate(c0, v).drifting_in(&UniformCurrent(Vec3::new(0.2, 0.1, 0.0)), &map);
        for t in [100.0, 415.0, 1900.0, 2500.0] {
            assert!(
                (d.centre_at(t) - (c0 + v * (t - 100.0))).norm() < 1e-9,
                "t = {t}"
            );
        }
        // Sensed at rest relative to the water, 500 m from the axis: it circles.
        let p = Vec3::new(2000.0, 1500.0, 30.0);
        let d = estimate(p, Rotation.velocity(&p)).drifting_in(&Rotation, &map);
        let r = |q: Vec3| (q - Vec3::new(1500.0, 1500.0, 30.0)).norm();
        let (q, line) = (d.centre_at(1900.0), p + Rotation.velocity(&p) * 1800.0);
        assert!((r(q) - 500.0).abs() < 40.0, "radius {}", r(q));
        assert!(r(line) > r(q) + 200.0, "{}", r(line));
        // A quarter turn anticlockwise: near (1500, 2000).
        assert!(q.y > 1900.0 && q.x < 1600.0, "{q}");
        // A drift towards land (x ≥ 1500 m) stops short of it.
        let mut cells = vec![1.0; 300 * 300];
        for (i, c) in cells.iter_mut().enumerate() {
            if i % 300 >= 150 {
                *c = 0.0;
            }
        }
        let coast = TerrainMap::from_values(300, 300, 10.0, cells).unwrap();
        let d = estimate(c0, Vec3::new(0.5, 0.0, 0.0))
            .drifting_in(&UniformCurrent(Vec3::zeros()), &coast);
        let end = d.centre_at(1900.0);
        assert!(coast.is_free(end.x, end.y) && end.x > 1400.0, "{end}");
        assert_eq!(d.centre_at(5000.0), end);
    }

    #[test]
    fn collision_uses_the_true_sphere() {
        let f = field(5);
        let s = f.true_state(0, 10.0);
        assert_eq!(f.collision(&s.centre, 10.0), Some(0));
        assert_eq!(
            f.collision(&(s.centre + Vec3::new(s.radius_m + 1.0, 0.0, 0.0)), 10.0)
                .filter(|&i| i == 0),
            None
        );
    }

    #[test]
    fn placement_between_points_and_failures() {
        let map = water(200);
        let a = Vec3::new(100.0, 1000.0, 20.0);
        let b = Vec3::new(1900.0, 1000.0, 20.0);
        let cfg = ObstacleConfig {
            current_driven: 0,
            ..Default::default()
        };
        let f = ObstacleField::generate(
            &cfg,
            1,
            &Placement::Between {
                a,
                b,
                spread_m: 100.0,
            },
            &map,
            None,
            &[a, b],
        )
        .unwrap();
        for s in f.true_states(0.0) {
            assert!(s.centre.x > 300.0 && s.centre.x < 1700.0);
        }
        let land = TerrainMap::from_values(10, 10, 10.0, vec![0.0; 100]).unwrap();
        let e = ObstacleField::generate(
            &cfg,
            1,
            &Placement::Region([0.0, 0.0, 100.0, 100.0]),
            &land,
            None,
            &[],
        )
        .unwrap_err();
        assert!(e.to_string().contains("could not place obstacle"), "{e}");
    }

    #[test]
    fn placement_on_segments_follows_their_lengths_and_spread() {
        let map = water(200);
        // A long horizontal edge and a short vertical one, far apart.
        let long = (Vec3::new(100.0, 500.0, 0.0), Vec3::new(1900.0, 500.0, 0.0));
        let short = (
            Vec3::new(1000.0, 1500.0, 0.0),
            Vec3::new(1000.0, 1700.0, 0.0),
        );
        let cfg = ObstacleConfig {
            keep_out_m: 0.0,
            ..quasi_static_only(300)
        };
        let f = ObstacleField::generate(
            &cfg,
            3,
            &Placement::Segments {
                segments: vec![long, short],
                spread_radii: 1.0,
            },
            &map,
            None,
            &[],
        )
        .unwrap();
        let (mut on_long, mut on_short) = (0, 0);
        for (s, o) in f.true_states(0.0).iter().zip(f.obstacles()) {
            let (dl, ds) = ((s.centre.y - 500.0).abs(), (s.centre.x - 1000.0).abs());
            if s.centre.y < 1000.0 {
                on_long += 1;
                // Within the middle 60 % of the edge, and within 5 radii of it.
                assert!(s.centre.x >= 460.0 - 1e-9 && s.centre.x <= 1540.0 + 1e-9);
                assert!(
                    dl <= 5.0 * o.radius_m,
                    "{dl} from the edge, radius {}",
                    o.radius_m
                );
            } else {
                on_short += 1;
                assert!(s.centre.y >= 1540.0 - 1e-9 && s.centre.y <= 1660.0 + 1e-9);
                assert!(ds <= 5.0 * o.radius_m);
            }
        }
        // The long edge is 9 × the short one: 270 of 300 expected on it.
        assert!(
            (240..=295).contains(&on_long),
            "{on_long} on the long edge, {on_short} on the short"
        );
        // No edge of positive length: a clear error, not a panic.
        let point = Vec3::new(500.0, 500.0, 0.0);
        let e = ObstacleField::generate(
            &cfg,
            3,
            &Placement::Segments {
                segments: vec![(point, point)],
                spread_radii: 1.0,
            },
            &map,
            None,
            &[],
        )
        .unwrap_err();
        assert!(e.to_string().contains("no edge of positive length"), "{e}");
        let bad = ObstacleConfig {
            edge_spread_radii: f64::NAN,
            ..Default::default()
        };
        assert!(
            bad.validate("obstacles")
                .unwrap_err()
                .to_string()
                .contains("edge_spread_radii")
        );
    }

    #[test]
    fn waypoints_stay_clear_of_quasi_static_boundaries_for_the_whole_budget() {
        let map = water(200);
        let (a, b) = (
            Vec3::new(100.0, 1000.0, 20.0),
            Vec3::new(1900.0, 1000.0, 20.0),
        );
        let cfg = ObstacleConfig {
            sigma_growth_mps: 0.01,
            ..quasi_static_only(40)
        };
        let until = 10_800.0;
        let placement = Placement::Between {
            a,
            b,
            spread_m: 100.0,
        };
        // The leg's ends and a waypoint in its middle, where the obstacles are placed.
        let points = [a, (a + b) / 2.0, b];
        let f =
            ObstacleField::generate_clear_until(&cfg, 5, &placement, &map, None, &points, until)
                .unwrap();
        let grown = 2.0 * (cfg.sigma0_m + cfg.sigma_growth_mps * until) + cfg.keep_out_m;
        for (s, o) in f.true_states(0.0).iter().zip(f.obstacles()) {
            for p in &points {
                assert!((s.centre - p).norm() >= o.radius_m + grown - 1e-9);
            }
        }
        // Without the budget, some start closer than their grown boundary.
        let g = ObstacleField::generate(&cfg, 5, &placement, &map, None, &points).unwrap();
        assert!(g.true_states(0.0).iter().zip(g.obstacles()).any(|(s, o)| {
            points
                .iter()
                .any(|p| (s.centre - p).norm() < o.radius_m + grown)
        }));
    }
}
