//! The four ORPP scenarios of thesis §4.5 (`configs/orpp/scenarioN.toml`), compiled in: what
//! `armsp orpp --scenario N` flies and what the ORPP studies run.

/// The scenario files' TOML text, scenario 1 first.
pub const ORPP_SCENARIOS: [&str; 4] = [
    include_str!("../../../configs/orpp/scenario1.toml"),
    include_str!("../../../configs/orpp/scenario2.toml"),
    include_str!("../../../configs/orpp/scenario3.toml"),
    include_str!("../../../configs/orpp/scenario4.toml"),
];

/// Where an ORPP scenario comes from.
#[derive(Debug, Clone, Copy)]
pub enum ScenarioSource<'a> {
    /// A built-in scenario, 1 to 4.
    Builtin(usize),
    /// A scenario file (TOML with `[scenario]`, `[current]`, `[obstacles]`, `[orpp]`).
    File(&'a std::path::Path),
}

impl ScenarioSource<'_> {
    /// Whether it is a built-in scenario.
    pub fn is_builtin(&self) -> bool {
        matches!(self, ScenarioSource::Builtin(_))
    }
}

/// The scenario of `src`, and what to call it in messages (`built-in scenario N`, or the
/// file's path).
pub fn load(
    src: ScenarioSource<'_>,
) -> anyhow::Result<(armsp_orpp::scenario::ScenarioFile, String)> {
    let (text, origin) = match src {
        ScenarioSource::Builtin(n) => {
            let Some(text) = n.checked_sub(1).and_then(|k| ORPP_SCENARIOS.get(k)) else {
                anyhow::bail!(
                    "--scenario {n}: the built-in scenarios are 1 to {} (or give a scenario file)",
                    ORPP_SCENARIOS.len()
                );
            };
            (text.to_string(), format!("built-in scenario {n}"))
        }
        ScenarioSource::File(p) => (
            std::fs::read_to_string(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?,
            p.display().to_string(),
        ),
    };
    let mut file: armsp_orpp::scenario::ScenarioFile =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
    // A scenario file's NetCDF currents are relative to the file, as a configuration's are.
    if let ScenarioSource::File(p) = src {
        let dir = p.parent().unwrap_or(std::path::Path::new(""));
        let nc = &mut file.current.netcdf;
        for f in std::iter::once(&mut nc.file).chain(nc.truth_file.as_mut()) {
            if !f.is_empty() && std::path::Path::new(f.as_str()).is_relative() {
                *f = dir.join(&*f).display().to_string();
            }
        }
    }
    Ok((file, origin))
}
