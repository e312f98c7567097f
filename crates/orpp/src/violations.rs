//! Constraint violations of a path (4-17, 5-1): what each limit's violation measures and how
//! it is reported.

use serde::Serialize;

/// Constraint violations of a path, each integrated along it (0 when satisfied).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Violations {
    /// Metres outside the depth band, × segment length / 10 m.
    pub depth: f64,
    /// Surge excess × time (m).
    pub surge: f64,
    /// Sway excess × time (m).
    pub sway: f64,
    /// Pitch excess (rad) × segment length / 10 m.
    pub pitch: f64,
    /// Yaw-rate excess × time (rad).
    pub yaw_rate: f64,
    /// Metres of path in the dilated coast or outside the map.
    pub land: f64,
    /// Penetration of predicted obstacle boundaries, metres × segment length / 10 m.
    pub obstacle: f64,
    /// Metres of path where the current is stronger than the vehicle.
    pub current: f64,
}

impl Violations {
    /// Below this a violation counts as none (rounding in the integrals).
    pub const TOLERANCE: f64 = 1e-9;

    /// Each constraint's short name and integrated violation, coast first.
    pub fn named(&self) -> [(&'static str, f64); 8] {
        [
            ("coast", self.land),
            ("current", self.current),
            ("obstacle", self.obstacle),
            ("depth", self.depth),
            ("surge", self.surge),
            ("sway", self.sway),
            ("pitch", self.pitch),
            ("yaw rate", self.yaw_rate),
        ]
    }

    /// Whether every constraint holds.
    #[inline]
    pub fn none(&self) -> bool {
        self.named().iter().all(|(_, v)| *v <= Self::TOLERANCE)
    }

    /// Whether every constraint but the obstacle term holds (a path that only enters predicted
    /// obstacle boundaries).
    #[inline]
    pub fn none_but_obstacles(&self) -> bool {
        Violations {
            obstacle: 0.0,
            ..*self
        }
        .none()
    }

    /// Short names of the violated constraints, in a fixed order (coast first).
    pub fn violated(&self) -> Vec<&'static str> {
        self.named()
            .into_iter()
            .filter(|(_, v)| *v > Self::TOLERANCE)
            .map(|(n, _)| n)
            .collect()
    }

    /// The sum of the integrated violations (mixed units; a magnitude for summaries).
    pub fn total(&self) -> f64 {
        self.named().iter().map(|(_, v)| v).sum()
    }

    /// The violated constraints, for messages.
    pub fn reason(&self) -> String {
        let v: Vec<String> = self
            .named()
            .into_iter()
            .filter(|(_, v)| *v > Self::TOLERANCE)
            .map(|(name, v)| match name {
                "coast" => format!("{v:.0} m through coast or its clearance"),
                "current" => format!("current stronger than the vehicle on {v:.0} m"),
                "obstacle" => format!("obstacle boundaries entered ({v:.1} m)"),
                "depth" => "outside the depth band".into(),
                other => format!("{other} above its limit"),
            })
            .collect();
        if v.is_empty() {
            "feasible".into()
        } else {
            v.join("; ")
        }
    }
}
