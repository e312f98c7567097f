//! Settings of the path planner: vehicle limits (4-17, 5-1), path shape, penalties and the
//! metaheuristics (thesis §4.5 defaults).

use metaheur::{BboConfig, DeConfig, FaConfig, PsoConfig};
use serde::{Deserialize, Serialize};

use crate::error::OrppError;

/// The vehicle and its limits (thesis §5.5.1: REMUS-class AUV).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleConfig {
    /// Speed through water |υ|, m/s.
    pub speed_mps: f64,
    /// Shallowest allowed depth, m.
    pub depth_min_m: f64,
    /// Deepest allowed depth, m.
    pub depth_max_m: f64,
    /// Largest surge (body-frame speed over ground along the heading), m/s.
    pub surge_max_mps: f64,
    /// Largest sway magnitude (across the heading), m/s.
    pub sway_max_mps: f64,
    /// Largest pitch magnitude, degrees.
    pub pitch_max_deg: f64,
    /// Largest yaw-rate magnitude, degrees per second.
    pub yaw_rate_max_deg_s: f64,
    /// Whether the vehicle slows through the water where a following current would push its
    /// surge above `surge_max_mps` (to the speed at which surge equals the limit), instead of
    /// holding `speed_mps` and violating the limit. See [`throttled_speed`](crate::eval::throttled_speed).
    pub throttle: bool,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        VehicleConfig {
            speed_mps: 2.5,
            depth_min_m: 0.0,
            depth_max_m: 100.0,
            surge_max_mps: 2.7,
            sway_max_mps: 0.5,
            pitch_max_deg: 20.0,
            yaw_rate_max_deg_s: 17.0,
            throttle: true,
        }
    }
}

/// Penalty weights `Q_i` of (4-17), in seconds of cost per unit of violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PenaltyConfig {
    /// Per metre-of-path-length times metres outside the depth band (÷ 10 m).
    pub depth: f64,
    /// Per metre of surge excess (m/s × s).
    pub surge: f64,
    /// Per metre of sway excess (m/s × s).
    pub sway: f64,
    /// Per radian × 10 m of pitch excess.
    pub pitch: f64,
    /// Per radian of yaw-rate excess (rad/s × s).
    pub yaw_rate: f64,
    /// Per metre of path in the dilated coast (or outside the map).
    pub land: f64,
    /// Per metre of penetration of an obstacle's predicted collision boundary.
    pub obstacle: f64,
    /// Per metre of path where the current is stronger than the vehicle.
    pub current: f64,
    /// Per metre of path over uncertain cells, times (1 − cell value): a soft risk cost.
    pub risk: f64,
}

impl Default for PenaltyConfig {
    fn default() -> Self {
        PenaltyConfig {
            depth: 100.0,
            surge: 100.0,
            sway: 100.0,
            pitch: 200.0,
            yaw_rate: 500.0,
            land: 200.0,
            obstacle: 200.0,
            current: 200.0,
            risk: 1.0,
        }
    }
}

/// When a leg is planned again during its execution (thesis Algorithm 4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplanPolicy {
    /// At every field or obstacle update (the thesis).
    EveryUpdate,
    /// When a cheap re-evaluation of the remaining path under the new information shows it
    /// became infeasible or worse by more than `replan_threshold`.
    OnChange,
    /// Never: follow the first plan.
    Never,
}

/// The solvers of the ORPP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrppAlgorithm {
    /// Particle swarm.
    Pso,
    /// Biogeography-based optimisation.
    Bbo,
    /// Differential evolution.
    De,
    /// Firefly algorithm.
    Fa,
}

impl OrppAlgorithm {
    /// The four, in the thesis's order.
    pub const ALL: [OrppAlgorithm; 4] = [
        OrppAlgorithm::Pso,
        OrppAlgorithm::Bbo,
        OrppAlgorithm::De,
        OrppAlgorithm::Fa,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            OrppAlgorithm::Pso => "pso",
            OrppAlgorithm::Bbo => "bbo",
            OrppAlgorithm::De => "de",
            OrppAlgorithm::Fa => "fa",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Result<Self, OrppError> {
        OrppAlgorithm::ALL
            .iter()
            .copied()
            .find(|a| a.name() == s.to_ascii_lowercase())
            .ok_or_else(|| {
                OrppError::Config(format!(
                    "unknown ORPP algorithm `{s}` (allowed: pso, bbo, de, fa)"
                ))
            })
    }
}

/// The `[orpp]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrppConfig {
    /// Vehicle and limits.
    pub vehicle: VehicleConfig,
    /// Penalty weights.
    pub penalty: PenaltyConfig,
    /// B-spline control points, the leg's ends included (thesis: 7).
    pub control_points: usize,
    /// B-spline order K (4 = cubic).
    pub order: usize,
    /// Fewest path samples.
    pub samples_min: usize,
    /// One sample per this many metres of the leg's straight length × 1.3, when more.
    pub sample_spacing_m: f64,
    /// Control-point box margin as a fraction of the leg length.
    pub margin_frac: f64,
    /// Smallest control-point box margin, metres.
    pub margin_min_m: f64,
    /// Distance the path keeps from the coast, metres.
    pub clearance_m: f64,
    /// Fraction by which the planner tightens the surge, sway, pitch and yaw-rate limits.
    pub limit_margin: f64,
    /// Iterations `t_max`.
    pub iterations: usize,
    /// Evaluate populations in parallel.
    pub parallel: bool,
    /// Re-planning trigger.
    pub replan: ReplanPolicy,
    /// `on-change`: re-plan when the remaining path's cost rose by more than this fraction.
    pub replan_threshold: f64,
    /// Iterations of a re-plan (warm-started).
    pub replan_iterations: usize,
    /// Grid spacing of the reference planner, metres.
    pub reference_cell_m: f64,
    /// PSO parameters.
    pub pso: PsoConfig,
    /// BBO parameters.
    pub bbo: BboConfig,
    /// DE parameters.
    pub de: DeConfig,
    /// FA parameters.
    pub fa: FaConfig,
}

impl Default for OrppConfig {
    fn default() -> Self {
        OrppConfig {
            vehicle: VehicleConfig::default(),
            penalty: PenaltyConfig::default(),
            control_points: 7,
            order: 4,
            samples_min: 100,
            sample_spacing_m: 10.0,
            margin_frac: 0.3,
            margin_min_m: 300.0,
            clearance_m: 20.0,
            limit_margin: 0.04,
            iterations: 100,
            parallel: false,
            replan: ReplanPolicy::OnChange,
            replan_threshold: 0.02,
            replan_iterations: 40,
            reference_cell_m: 20.0,
            pso: PsoConfig::default(),
            bbo: BboConfig::default(),
            de: DeConfig::default(),
            fa: FaConfig::default(),
        }
    }
}

fn range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), OrppError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(OrppError::Config(format!(
            "orpp.{key} = {v} (allowed: [{lo}, {hi}])"
        )))
    }
}

impl OrppConfig {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), OrppError> {
        let v = &self.vehicle;
        range("vehicle.speed_mps", v.speed_mps, 0.01, 50.0)?;
        range("vehicle.depth_min_m", v.depth_min_m, 0.0, 11_000.0)?;
        range(
            "vehicle.depth_max_m",
            v.depth_max_m,
            v.depth_min_m,
            11_000.0,
        )?;
        range("vehicle.surge_max_mps", v.surge_max_mps, 0.0, 100.0)?;
        range("vehicle.sway_max_mps", v.sway_max_mps, 0.0, 100.0)?;
        range("vehicle.pitch_max_deg", v.pitch_max_deg, 0.0, 90.0)?;
        range(
            "vehicle.yaw_rate_max_deg_s",
            v.yaw_rate_max_deg_s,
            0.0,
            360.0,
        )?;
        let p = &self.penalty;
        for (k, x) in [
            ("depth", p.depth),
            ("surge", p.surge),
            ("sway", p.sway),
            ("pitch", p.pitch),
            ("yaw_rate", p.yaw_rate),
            ("land", p.land),
            ("obstacle", p.obstacle),
            ("current", p.current),
            ("risk", p.risk),
        ] {
            range(&format!("penalty.{k}"), x, 0.0, 1e9)?;
        }
        if self.order < 2 || self.order > 8 {
            return Err(OrppError::Config(format!(
                "orpp.order = {} (allowed: 2..=8)",
                self.order
            )));
        }
        if self.control_points < self.order.max(3) || self.control_points > 64 {
            return Err(OrppError::Config(format!(
                "orpp.control_points = {} (allowed: {}..=64, at least the order)",
                self.control_points,
                self.order.max(3)
            )));
        }
        if self.samples_min < 2 || self.samples_min > 100_000 {
            return Err(OrppError::Config(format!(
                "orpp.samples_min = {} (allowed: 2..=100000)",
                self.samples_min
            )));
        }
        range("sample_spacing_m", self.sample_spacing_m, 0.1, 1e4)?;
        range("margin_frac", self.margin_frac, 0.0, 10.0)?;
        range("margin_min_m", self.margin_min_m, 0.0, 1e5)?;
        range("clearance_m", self.clearance_m, 0.0, 1e4)?;
        range("limit_margin", self.limit_margin, 0.0, 0.5)?;
        range("replan_threshold", self.replan_threshold, 0.0, 10.0)?;
        range("reference_cell_m", self.reference_cell_m, 1.0, 1e3)?;
        if self.iterations == 0 || self.replan_iterations == 0 {
            return Err(OrppError::Config(
                "orpp.iterations and orpp.replan_iterations must be at least 1".into(),
            ));
        }
        Ok(())
    }
}
