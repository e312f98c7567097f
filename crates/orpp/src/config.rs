//! Settings of the path planner: vehicle limits (4-17, 5-1), path shape, penalties and the
//! metaheuristics (thesis §4.5 defaults).

use armsp_metaheur::{BboConfig, DeConfig, FaConfig, PsoConfig};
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
    /// holding `speed_mps` and violating the limit. See [`throttled_speed`](crate::kinematics::throttled_speed).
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

/// What the optimisers rank candidate paths with (SPEC §4, evaluation fidelity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fidelity {
    /// A cheaper sampling for the search (`search_spacing_m`, `search_samples_min`); the best
    /// candidates are re-verified at the reference fidelity before anything is adopted.
    Multi,
    /// The reference fidelity throughout (SPEC §4's sampling for every candidate).
    Reference,
}

/// How searches are stopped (SPEC §4, termination).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Missions: a first plan (`plan_population`) stops on stagnation (`stagnation_window`,
    /// `stagnation_tol`) within `iterations`; a warm re-plan has its own smaller budget
    /// (`replan_population`, `replan_iterations`, the same stagnation rule).
    Mission,
    /// The thesis as written (§4.5): every search runs the solvers' own populations (100) for
    /// `iterations` (100) with no stagnation stop, re-plans included (`replan_iterations` for
    /// a warm re-plan). Any comparison with the thesis uses it.
    Thesis,
}

/// The budget of one search: iterations and stagnation stop (the population is the solver's,
/// see [`crate::planner::SolverFactory`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchBudget {
    /// Most iterations after the initial population.
    pub iterations: usize,
    /// Stop after this many iterations without a relative improvement above `stagnation_tol`
    /// (`None`: never).
    pub stagnation: Option<(usize, f64)>,
    /// Draw the initial population around the warm starts with this standard deviation, as a
    /// fraction of each bound's width (`None`: uniformly over the bounds).
    pub spread: Option<f64>,
}

impl SearchBudget {
    /// Exactly `iterations` iterations, the solver's own population, no stagnation stop.
    pub fn fixed(iterations: usize) -> Self {
        SearchBudget {
            iterations,
            stagnation: None,
            spread: None,
        }
    }

    /// The `metaheur` termination of this budget.
    pub fn termination(&self) -> armsp_metaheur::Termination {
        let t = armsp_metaheur::Termination::iterations(self.iterations);
        match self.stagnation {
            Some((w, tol)) => t.with_stagnation(armsp_metaheur::Stagnation::new(w, tol)),
            None => t,
        }
    }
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
    /// With `vehicle.throttle`, the fraction by which the surge limit is tightened instead of
    /// `limit_margin` (the planner and the vehicle's controller both hold it;
    /// [`OrppConfig::planned_surge_max`]).
    pub throttle_surge_margin: f64,
    /// Iterations `t_max`.
    pub iterations: usize,
    /// Evaluate populations in parallel.
    pub parallel: bool,
    /// Re-planning trigger.
    pub replan: ReplanPolicy,
    /// `on-change`: re-plan when the remaining path's cost rose by more than this fraction.
    pub replan_threshold: f64,
    /// Longest the vehicle holds station, seconds, when the path ahead enters a sensed
    /// obstacle's predicted boundary and no re-plan avoids it (issue #9; docs/MODEL.md
    /// "Holding off an obstacle"); 0 never holds (it flies on, as before).
    pub hold_max_s: f64,
    /// How far ahead, in seconds of flight, a conflict with a predicted obstacle boundary
    /// makes the vehicle hold (docs/MODEL.md "Holding off an obstacle"): one further ahead is
    /// flown towards and looked at again at the next updates.
    pub hold_horizon_s: f64,
    /// A leg whose way is blocked by obstacles expected to stay across it past the holds left
    /// (docs/MODEL.md "Holding off an obstacle") turns back at once, when the Synchron has a
    /// way round its edge ([`LegRequest::way_round`](crate::LegRequest::way_round)); `false`:
    /// it flies on and holds until `hold_max_s`, as before.
    pub turn_back_early: bool,
    /// Iterations of a re-plan (warm-started).
    pub replan_iterations: usize,
    /// `preset = "mission"`: a path that new information made infeasible is first repaired by
    /// a warm re-plan's local search around it; the full plan (with the reference fallback)
    /// runs only if the repair finds no feasible path. `false`: always the full plan.
    pub repair_first: bool,
    /// Grid spacing of the reference planner, metres.
    pub reference_cell_m: f64,
    /// What the optimisers rank candidates with.
    pub fidelity: Fidelity,
    /// `fidelity = "multi"`: one search sample per this many metres of the leg's straight
    /// length.
    pub search_spacing_m: f64,
    /// `fidelity = "multi"`: fewest search samples.
    pub search_samples_min: usize,
    /// How many of a search's best distinct candidates are evaluated at the reference
    /// fidelity; the best of them that passes is adopted.
    pub verify_candidates: usize,
    /// How searches are stopped.
    pub preset: Preset,
    /// `preset = "mission"`: iterations without improvement after which a search stops.
    pub stagnation_window: usize,
    /// `preset = "mission"`: the relative improvement of the best cost over the window below
    /// which a search counts as stagnating.
    pub stagnation_tol: f64,
    /// `preset = "mission"`: population of a first plan (and of a full re-plan of a path that
    /// became infeasible); the thesis preset uses each solver's own (`[orpp.de] population`, …).
    pub plan_population: usize,
    /// `preset = "mission"`: population of a warm re-plan of a path that is still feasible.
    pub replan_population: usize,
    /// `preset = "mission"`: iterations without a relative improvement of `stagnation_tol`
    /// after which a warm re-plan (or a repair) stops.
    pub replan_window: usize,
    /// `preset = "mission"`: a warm re-plan draws its initial population around the path it
    /// refines, with this standard deviation as a fraction of each control-point bound's width
    /// (0: uniformly over the bounds, as a first plan).
    pub replan_spread: f64,
    /// `preset = "mission"`: a first plan whose straight line passes the reference check is a
    /// local search around it (`replan_population`, drawn with `local_spread`, stopped after
    /// `local_window` idle iterations, at most `iterations`); the population-wide search runs
    /// only when the straight line fails, or the local search finds nothing feasible
    /// (docs/MODEL.md, "First plans").
    pub local_first: bool,
    /// `preset = "mission"`, `local_first`: the local first plan's spread around the straight
    /// line, a fraction of each control-point bound's width.
    pub local_spread: f64,
    /// `preset = "mission"`, `local_first`: iterations without a relative improvement of
    /// `stagnation_tol` after which the local first plan stops.
    pub local_window: usize,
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
            throttle_surge_margin: 0.02,
            iterations: 100,
            parallel: false,
            replan: ReplanPolicy::OnChange,
            replan_threshold: 0.02,
            hold_max_s: 300.0,
            hold_horizon_s: 120.0,
            turn_back_early: true,
            repair_first: true,
            replan_iterations: 20,
            reference_cell_m: 20.0,
            fidelity: Fidelity::Multi,
            search_spacing_m: 40.0,
            search_samples_min: 30,
            verify_candidates: 8,
            preset: Preset::Mission,
            stagnation_window: 30,
            stagnation_tol: 1e-5,
            plan_population: 40,
            replan_population: 20,
            replan_window: 15,
            replan_spread: 0.05,
            local_first: true,
            local_spread: 0.1,
            local_window: 20,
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

fn count(key: &str, v: usize, lo: usize, hi: usize) -> Result<(), OrppError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(OrppError::Config(format!(
            "orpp.{key} = {v} (allowed: {lo}..={hi})"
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
        range(
            "throttle_surge_margin",
            self.throttle_surge_margin,
            0.0,
            0.5,
        )?;
        range("replan_threshold", self.replan_threshold, 0.0, 10.0)?;
        range("hold_max_s", self.hold_max_s, 0.0, 86_400.0)?;
        range("hold_horizon_s", self.hold_horizon_s, 0.0, 86_400.0)?;
        range("reference_cell_m", self.reference_cell_m, 1.0, 1e3)?;
        if self.iterations == 0 || self.replan_iterations == 0 {
            return Err(OrppError::Config(
                "orpp.iterations and orpp.replan_iterations must be at least 1".into(),
            ));
        }
        range("search_spacing_m", self.search_spacing_m, 0.1, 1e4)?;
        count("search_samples_min", self.search_samples_min, 2, 100_000)?;
        count("verify_candidates", self.verify_candidates, 1, 1000)?;
        count("stagnation_window", self.stagnation_window, 1, 100_000)?;
        range("stagnation_tol", self.stagnation_tol, 0.0, 1.0)?;
        count("plan_population", self.plan_population, 4, 100_000)?;
        count("replan_population", self.replan_population, 4, 100_000)?;
        count("replan_window", self.replan_window, 1, 100_000)?;
        range("replan_spread", self.replan_spread, 0.0, 1.0)?;
        if !(self.local_spread > 0.0 && self.local_spread <= 1.0) {
            return Err(OrppError::Config(format!(
                "orpp.local_spread = {} (allowed: above 0 and at most 1)",
                self.local_spread
            )));
        }
        count("local_window", self.local_window, 1, 100_000)?;
        // Every solver's table, with the full key in the message.
        let dim = 3 * (self.control_points - 2);
        for alg in OrppAlgorithm::ALL {
            for pop in [None, self.plan_population(), self.replan_population()] {
                crate::planner::solver_with_population(alg, self, pop)
                    .validate(dim)
                    .map_err(|e| OrppError::Config(e.within("orpp").to_string()))?;
            }
        }
        Ok(())
    }

    /// The budget of a first plan (and of a full re-plan of a path that became infeasible).
    pub fn plan_budget(&self) -> SearchBudget {
        SearchBudget {
            iterations: self.iterations,
            stagnation: self.stagnation(),
            spread: None,
        }
    }

    /// The population of a first plan: `plan_population` for missions, the solver's own under
    /// the thesis preset.
    pub fn plan_population(&self) -> Option<usize> {
        (self.preset == Preset::Mission).then_some(self.plan_population)
    }

    /// The population of a warm re-plan: `replan_population` for missions, the solver's own
    /// under the thesis preset.
    pub fn replan_population(&self) -> Option<usize> {
        (self.preset == Preset::Mission).then_some(self.replan_population)
    }

    /// Whether an infeasible path is repaired by a local search before a full plan is made
    /// (`repair_first`, under the mission preset only: the thesis re-plans in full).
    pub fn repairs_first(&self) -> bool {
        self.repair_first && self.preset == Preset::Mission
    }

    /// The surge the planner plans to and the vehicle's controller holds, m/s: with throttle,
    /// the limit tightened by `throttle_surge_margin` (2 %) — the controller slows through the
    /// water in the field it meets, so its surge cannot pass the limit whatever the field; the
    /// smaller margin keeps some of the heading's headroom for sway (docs/MODEL.md
    /// "Throttle"); without throttle the limit tightened by `limit_margin`, like sway, pitch
    /// and yaw rate.
    pub fn planned_surge_max(&self) -> f64 {
        let margin = if self.vehicle.throttle {
            self.throttle_surge_margin
        } else {
            self.limit_margin
        };
        self.vehicle.surge_max_mps * (1.0 - margin)
    }

    /// Whether a first plan whose straight line passes the reference check is a local search
    /// around it (`local_first`, under the mission preset only).
    pub fn plans_locally_first(&self) -> bool {
        self.local_first && self.preset == Preset::Mission
    }

    /// The budget of a local first plan ([`Self::plans_locally_first`]): at most `iterations`,
    /// stopped after `local_window` idle iterations, drawn with `local_spread` around the
    /// straight line (its population is `replan_population`).
    pub fn local_plan_budget(&self) -> SearchBudget {
        SearchBudget {
            iterations: self.iterations,
            stagnation: Some((self.local_window, self.stagnation_tol)),
            spread: Some(self.local_spread),
        }
    }

    /// The budget of a warm re-plan of a path that is still feasible (and of a repair): at
    /// most `replan_iterations`, stopped after `replan_window` idle iterations.
    pub fn replan_budget(&self) -> SearchBudget {
        SearchBudget {
            iterations: self.replan_iterations,
            stagnation: self.stagnation().map(|(_, tol)| (self.replan_window, tol)),
            spread: (self.preset == Preset::Mission && self.replan_spread > 0.0)
                .then_some(self.replan_spread),
        }
    }

    fn stagnation(&self) -> Option<(usize, f64)> {
        match self.preset {
            Preset::Mission => Some((self.stagnation_window, self.stagnation_tol)),
            Preset::Thesis => None,
        }
    }

    /// This configuration as the thesis runs it (§4.5) and as it was before the evaluation
    /// fidelity and termination decisions of SPEC §4: fixed 100 × 100 searches with the
    /// solvers' populations, every candidate at the reference fidelity, warm re-plans of 40
    /// iterations.
    pub fn thesis(mut self) -> Self {
        self.preset = Preset::Thesis;
        self.fidelity = Fidelity::Reference;
        self.iterations = 100;
        self.replan_iterations = 40;
        self
    }
}
