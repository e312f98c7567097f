//! Charts compiled into the crate, so that the default mission needs nothing outside it.
//!
//! Whitsunday Islands (Queensland), drawn from OpenStreetMap land polygons,
//! © OpenStreetMap contributors, ODbL 1.0. See `charts/README.md`.

use crate::error::{EnvError, Result};
use crate::map::chart::Chart;

/// A built-in chart: name, PNG bytes, sidecar JSON.
struct Builtin {
    name: &'static str,
    png: &'static [u8],
    sidecar: &'static str,
}

const CHARTS: &[Builtin] = &[
    Builtin {
        name: "hook-passage-10km",
        png: include_bytes!("../charts/hook-passage-10km.png"),
        sidecar: include_str!("../charts/hook-passage-10km.json"),
    },
    Builtin {
        name: "whitsunday-passage-10km",
        png: include_bytes!("../charts/whitsunday-passage-10km.png"),
        sidecar: include_str!("../charts/whitsunday-passage-10km.json"),
    },
    Builtin {
        name: "whitsundays-40km",
        png: include_bytes!("../charts/whitsundays-40km.png"),
        sidecar: include_str!("../charts/whitsundays-40km.json"),
    },
];

/// Names of the built-in charts.
pub fn names() -> Vec<&'static str> {
    CHARTS.iter().map(|c| c.name).collect()
}

/// Decodes built-in chart `name` (with or without a `builtin:` prefix or `.png` suffix).
pub fn chart(name: &str) -> Result<Chart> {
    let bare = name.strip_prefix("builtin:").unwrap_or(name);
    let bare = bare.strip_suffix(".png").unwrap_or(bare);
    let c = CHARTS
        .iter()
        .find(|c| c.name == bare)
        .ok_or_else(|| EnvError::Image {
            path: name.to_string(),
            message: format!(
                "no built-in chart of that name (built-in: {})",
                names().join(", ")
            ),
        })?;
    Chart::from_bytes(&format!("{}.png", c.name), c.png, Some(c.sidecar))
}

/// Whether `name` names a built-in chart.
pub fn is_builtin(name: &str) -> bool {
    let bare = name.strip_prefix("builtin:").unwrap_or(name);
    let bare = bare.strip_suffix(".png").unwrap_or(bare);
    CHARTS.iter().any(|c| c.name == bare)
}
