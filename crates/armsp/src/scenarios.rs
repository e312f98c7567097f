//! The four ORPP scenarios of thesis §4.5 (`configs/orpp/scenarioN.toml`), compiled in: what
//! `armsp orpp --scenario N` flies and what the ORPP studies run.

/// The scenario files' TOML text, scenario 1 first.
pub const ORPP_SCENARIOS: [&str; 4] = [
    include_str!("../../../configs/orpp/scenario1.toml"),
    include_str!("../../../configs/orpp/scenario2.toml"),
    include_str!("../../../configs/orpp/scenario3.toml"),
    include_str!("../../../configs/orpp/scenario4.toml"),
];
