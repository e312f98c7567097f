//! Faults injected into the world a leg or a mission is flown in (issue #9): configurable
//! events, each at a mission time, that the vehicle must survive (reach its destination, or
//! stop where it is safe) and that the logs name.
//!
//! - [`Fault::SensorSilent`]: the current sensor reports nothing for a while; the vehicle plans
//!   with the last field it sensed, and re-plans only on what its sonar sees.
//! - [`Fault::CurrentSurge`]: from a time on, the true current is stronger than the model by a
//!   factor; the vehicle senses the stronger field at the next update (its ADCP measures it).
//! - [`Fault::SpeedDrop`]: from a time on, the vehicle's speed through water (and its surge
//!   limit) drops by a factor, as with a sagging battery; it knows its own speed, so plans
//!   made after the drop use the lower speed.
//!
//! - [`Fault::ObstacleAhead`]: at a time, a quasi-static obstacle appears on the path the vehicle
//!   follows, some distance ahead (for the rest of that leg; the legs after it do not meet it).
//!
//! - [`Fault::TargetBlocked`]: at a time, a quasi-static obstacle appears on the target of the
//!   leg in flight, so that the waypoint becomes unreachable mid-leg: the vehicle holds, turns
//!   back, and (in a mission) the Synchron closes the waypoint for the rest of the mission.
//!
//! Faults compose: two surges multiply, as do two drops.

use serde::{Deserialize, Serialize};

use crate::config::OrppConfig;

/// One injected event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Fault {
    /// No current measurement from `at_s` for `duration_s` seconds.
    SensorSilent {
        /// Mission time the sensor goes silent, seconds.
        at_s: f64,
        /// How long, seconds.
        duration_s: f64,
    },
    /// The true current `factor` times the model's from `at_s` on.
    CurrentSurge {
        /// Mission time of the jump, seconds.
        at_s: f64,
        /// Factor on the field (> 0).
        factor: f64,
    },
    /// A quasi-static obstacle of radius `radius_m` appears on the path `ahead_m` ahead of the
    /// vehicle (along the path) at the first field update from `at_s` on, for the rest of the leg
    /// — when the rest of the leg is at least `ahead_m + radius_m` long then (else it does not
    /// appear: the leg's `appeared` is empty).
    ObstacleAhead {
        /// Mission time it appears, seconds.
        at_s: f64,
        /// Distance along the path ahead of the vehicle, metres.
        ahead_m: f64,
        /// Its radius, metres.
        radius_m: f64,
    },
    /// The target of the leg in flight becomes unreachable: a quasi-static obstacle of radius
    /// `radius_m` appears centred on it at the first field update from `at_s` on (when the
    /// vehicle is then more than twice the radius from the target; else it does not appear).
    /// In a mission the waypoint stays closed: no route visits it again.
    TargetBlocked {
        /// Mission time it appears, seconds.
        at_s: f64,
        /// Its radius, metres.
        radius_m: f64,
    },
    /// The speed through water `factor` times the nominal from `at_s` on.
    SpeedDrop {
        /// Mission time of the drop, seconds.
        at_s: f64,
        /// Factor on the speed and the surge limit, in (0, 1].
        factor: f64,
    },
}

impl Fault {
    /// Checks the values; `key` names the fault in messages (`mission.faults[2]`).
    pub fn validate(&self, key: &str) -> Result<(), String> {
        let bad = |what: &str, v: f64, allowed: &str| {
            Err(format!("{key}.{what} = {v} (allowed: {allowed})"))
        };
        let time = |v: f64| v.is_finite() && v >= 0.0;
        match *self {
            Fault::SensorSilent { at_s, duration_s } => {
                if !time(at_s) {
                    return bad("at_s", at_s, ">= 0");
                }
                if !(duration_s.is_finite() && duration_s > 0.0) {
                    return bad("duration_s", duration_s, "> 0");
                }
            }
            Fault::CurrentSurge { at_s, factor } => {
                if !time(at_s) {
                    return bad("at_s", at_s, ">= 0");
                }
                if !(factor.is_finite() && factor > 0.0 && factor <= 10.0) {
                    return bad("factor", factor, "(0, 10]");
                }
            }
            Fault::ObstacleAhead {
                at_s,
                ahead_m,
                radius_m,
            } => {
                if !time(at_s) {
                    return bad("at_s", at_s, ">= 0");
                }
                if !(ahead_m.is_finite() && ahead_m > 0.0) {
                    return bad("ahead_m", ahead_m, "> 0");
                }
                if !(radius_m.is_finite() && radius_m > 0.0 && radius_m <= 1000.0) {
                    return bad("radius_m", radius_m, "(0, 1000]");
                }
            }
            Fault::TargetBlocked { at_s, radius_m } => {
                if !time(at_s) {
                    return bad("at_s", at_s, ">= 0");
                }
                if !(radius_m.is_finite() && radius_m > 0.0 && radius_m <= 1000.0) {
                    return bad("radius_m", radius_m, "(0, 1000]");
                }
            }
            Fault::SpeedDrop { at_s, factor } => {
                if !time(at_s) {
                    return bad("at_s", at_s, ">= 0");
                }
                if !(factor.is_finite() && factor > 0.0 && factor <= 1.0) {
                    return bad("factor", factor, "(0, 1]");
                }
            }
        }
        Ok(())
    }

    /// When it starts, mission seconds.
    pub fn at_s(&self) -> f64 {
        match *self {
            Fault::SensorSilent { at_s, .. }
            | Fault::CurrentSurge { at_s, .. }
            | Fault::ObstacleAhead { at_s, .. }
            | Fault::TargetBlocked { at_s, .. }
            | Fault::SpeedDrop { at_s, .. } => at_s,
        }
    }

    /// What it does, for logs.
    pub fn describe(&self) -> String {
        match *self {
            Fault::SensorSilent { at_s, duration_s } => format!(
                "current sensor silent from {at_s:.0} s to {:.0} s: plans use the field sensed last",
                at_s + duration_s
            ),
            Fault::CurrentSurge { at_s, factor } => format!(
                "true current {factor}× the model from {at_s:.0} s (sensed from the next update)"
            ),
            Fault::ObstacleAhead {
                at_s,
                ahead_m,
                radius_m,
            } => format!(
                "an obstacle of radius {radius_m} m appears {ahead_m} m ahead on the path at the first update from {at_s:.0} s"
            ),
            Fault::TargetBlocked { at_s, radius_m } => format!(
                "an obstacle of radius {radius_m} m appears on the leg's target at the first update from {at_s:.0} s: the waypoint becomes unreachable"
            ),
            Fault::SpeedDrop { at_s, factor } => format!(
                "speed through water {factor}× nominal from {at_s:.0} s (plans after it use the lower speed)"
            ),
        }
    }
}

/// The faults of a world, and what they make of time, current and speed.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faults<'a>(pub &'a [Fault]);

impl Faults<'_> {
    /// No fault.
    pub const NONE: Faults<'static> = Faults(&[]);

    /// The mission time whose field the vehicle's picture of the current holds at `t`: `t`
    /// itself, or during a silence the last update before it began (`period_s` apart).
    pub fn sensing_time(&self, t: f64, period_s: f64) -> f64 {
        let mut ts = t;
        for f in self.0 {
            if let Fault::SensorSilent { at_s, duration_s } = *f
                && (at_s..at_s + duration_s).contains(&t)
            {
                // The last update sensed before the silence.
                let last = ((at_s / period_s).ceil() - 1.0).max(0.0) * period_s;
                ts = ts.min(last);
            }
        }
        ts
    }

    /// Factor on the true current at `t`.
    pub fn current_factor(&self, t: f64) -> f64 {
        self.0
            .iter()
            .filter_map(|f| match *f {
                Fault::CurrentSurge { at_s, factor } if t >= at_s => Some(factor),
                _ => None,
            })
            .product()
    }

    /// Factor on the speed through water at `t`.
    pub fn speed_factor(&self, t: f64) -> f64 {
        self.0
            .iter()
            .filter_map(|f| match *f {
                Fault::SpeedDrop { at_s, factor } if t >= at_s => Some(factor),
                _ => None,
            })
            .product()
    }

    /// The planner's configuration at `t`: `cfg` with the speed and surge limit the vehicle
    /// has then (`cfg` itself without a drop).
    pub fn config_at<'c>(&self, cfg: &'c OrppConfig, t: f64) -> std::borrow::Cow<'c, OrppConfig> {
        let f = self.speed_factor(t);
        if f == 1.0 {
            std::borrow::Cow::Borrowed(cfg)
        } else {
            let mut c = cfg.clone();
            c.vehicle.speed_mps *= f;
            c.vehicle.surge_max_mps *= f;
            std::borrow::Cow::Owned(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silence_holds_the_last_update_and_factors_compose() {
        let list = [
            Fault::SensorSilent {
                at_s: 610.0,
                duration_s: 300.0,
            },
            Fault::CurrentSurge {
                at_s: 100.0,
                factor: 1.5,
            },
            Fault::CurrentSurge {
                at_s: 200.0,
                factor: 2.0,
            },
            Fault::SpeedDrop {
                at_s: 50.0,
                factor: 0.8,
            },
        ];
        let f = Faults(&list);
        assert_eq!(f.sensing_time(600.0, 60.0), 600.0);
        assert_eq!(f.sensing_time(660.0, 60.0), 600.0);
        assert_eq!(f.sensing_time(900.0, 60.0), 600.0);
        assert_eq!(f.sensing_time(910.0, 60.0), 910.0);
        assert_eq!(f.current_factor(99.0), 1.0);
        assert_eq!(f.current_factor(150.0), 1.5);
        assert_eq!(f.current_factor(250.0), 3.0);
        assert_eq!(f.speed_factor(10.0), 1.0);
        assert_eq!(f.speed_factor(60.0), 0.8);
        let cfg = OrppConfig::default();
        let c = f.config_at(&cfg, 60.0);
        assert!((c.vehicle.speed_mps - 0.8 * cfg.vehicle.speed_mps).abs() < 1e-12);
        assert!(matches!(
            f.config_at(&cfg, 10.0),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn bad_values_are_named() {
        let e = Fault::SpeedDrop {
            at_s: 0.0,
            factor: 1.5,
        }
        .validate("mission.faults[0]")
        .unwrap_err()
        .to_string();
        assert!(e.contains("mission.faults[0].factor = 1.5"), "{e}");
        let e = Fault::SensorSilent {
            at_s: -1.0,
            duration_s: 10.0,
        }
        .validate("mission.faults[1]")
        .unwrap_err()
        .to_string();
        assert!(e.contains("mission.faults[1].at_s"), "{e}");
    }
}
