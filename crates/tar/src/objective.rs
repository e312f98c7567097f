//! Route objectives: the thesis's hybrid cost (3-5) and max-weight orienteering.

use serde::{Deserialize, Serialize};

/// Which objective the TAR minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveKind {
    /// Thesis eq. (3-5): use the budget fully and collect weight.
    #[default]
    Thesis,
    /// Orienteering: most weight within the budget, then least time.
    MaxWeight,
}

/// The objective with its factors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Objective {
    /// Which objective.
    pub kind: ObjectiveKind,
    /// Φ1: weight of the time term of (3-5).
    pub phi1: f64,
    /// Φ2: weight of the `1/Σw` term of (3-5).
    pub phi2: f64,
    /// Φ5: penalty factor of the violation of (3-5).
    pub phi5: f64,
}

impl Default for Objective {
    fn default() -> Self {
        Objective {
            kind: ObjectiveKind::Thesis,
            phi1: 1.0,
            phi2: 1.0,
            phi5: 10.0,
        }
    }
}

/// Violation of (3-5): `max(1 − T_budget / T_R, 0)`.
pub fn violation(time_s: f64, budget_s: f64) -> f64 {
    if time_s <= 0.0 {
        0.0
    } else {
        (1.0 - budget_s / time_s).max(0.0)
    }
}

/// The scales a max-weight cost needs from its network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightScale {
    /// Sum of every positive weight in the network, plus 1: above any route's weight.
    pub total: f64,
    /// A time tie-break factor far below any weight difference that matters.
    pub time_epsilon: f64,
}

impl Objective {
    /// Thesis cost (3-5), normalised by the budget (SPEC §3):
    /// `C = {Φ1 |T_R − T_budget| / T_budget + Φ2 / Σw} · (1 + Φ5 · Viol)`.
    #[inline]
    pub fn thesis_cost(&self, time_s: f64, weight: f64, budget_s: f64) -> f64 {
        let w_term = if weight > 0.0 {
            self.phi2 / weight
        } else {
            self.phi2 * 1e6
        };
        (self.phi1 * (time_s - budget_s).abs() / budget_s + w_term)
            * (1.0 + self.phi5 * violation(time_s, budget_s))
    }

    /// The cost a solver minimises for a route of `time_s` and `weight`. For max-weight:
    /// `−Σw + ε·T/T_budget` when within budget (ties go to the faster route), and
    /// `W_total · Viol` (worse than any feasible route) over it.
    #[inline]
    pub fn cost(&self, time_s: f64, weight: f64, budget_s: f64, scale: &WeightScale) -> f64 {
        match self.kind {
            ObjectiveKind::Thesis => self.thesis_cost(time_s, weight, budget_s),
            ObjectiveKind::MaxWeight => {
                let v = violation(time_s, budget_s);
                if v > 1e-12 {
                    scale.total * (1.0 + v)
                } else {
                    -weight + scale.time_epsilon * time_s / budget_s
                }
            }
        }
    }

    /// The cost of a construction that never reached the destination (thesis decoder's dead
    /// end): worse than any route.
    pub fn dead_end_cost(&self, scale: &WeightScale) -> f64 {
        match self.kind {
            ObjectiveKind::Thesis => 10.0 * (self.phi1 + self.phi2 * 1e6) * (1.0 + self.phi5),
            ObjectiveKind::MaxWeight => scale.total * 10.0,
        }
    }

    /// The cost reported for a route: (3-5) for the thesis objective, `−Σw` for max-weight.
    pub fn reported_cost(&self, time_s: f64, weight: f64, budget_s: f64) -> f64 {
        match self.kind {
            ObjectiveKind::Thesis => self.thesis_cost(time_s, weight, budget_s),
            ObjectiveKind::MaxWeight => -weight,
        }
    }

    /// Checks the factors.
    pub fn validate(&self) -> Result<(), String> {
        for (n, v) in [
            ("phi1", self.phi1),
            ("phi2", self.phi2),
            ("phi5", self.phi5),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("tar.objective.{n} = {v} (allowed: finite, ≥ 0)"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_cost_matches_3_5() {
        let o = Objective::default();
        // T = 0.9 B, Σw = 20: 0.1 + 0.05.
        assert!((o.thesis_cost(900.0, 20.0, 1000.0) - 0.15).abs() < 1e-12);
        // Over budget: T = 1.25 B, Viol = 0.2, factor 1 + 10·0.2 = 3.
        assert!((o.thesis_cost(1250.0, 20.0, 1000.0) - (0.25 + 0.05) * 3.0).abs() < 1e-12);
        assert_eq!(violation(800.0, 1000.0), 0.0);
    }

    #[test]
    fn max_weight_orders_by_weight_then_time() {
        let o = Objective {
            kind: ObjectiveKind::MaxWeight,
            ..Default::default()
        };
        let s = WeightScale {
            total: 101.0,
            time_epsilon: 1e-6,
        };
        let heavy = o.cost(990.0, 50.0, 1000.0, &s);
        let light = o.cost(100.0, 49.0, 1000.0, &s);
        let heavy_fast = o.cost(500.0, 50.0, 1000.0, &s);
        assert!(heavy < light && heavy_fast < heavy);
        assert!(
            o.cost(1001.0, 100.0, 1000.0, &s) > light,
            "infeasible loses"
        );
        assert!(o.dead_end_cost(&s) > o.cost(2000.0, 0.0, 1000.0, &s));
    }
}
