//! Shared by the integration tests: flying a scenario file's leg.
#![allow(clippy::unwrap_used, dead_code)]

use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use armsp_orpp::{ExecutedLeg, OrppAlgorithm};

/// Built-in scenario `n` (1–4) as its file in `configs/orpp/`.
pub fn scenario(n: usize) -> ScenarioFile {
    let text = match n {
        1 => include_str!("../../../../configs/orpp/scenario1.toml"),
        2 => include_str!("../../../../configs/orpp/scenario2.toml"),
        3 => include_str!("../../../../configs/orpp/scenario3.toml"),
        4 => include_str!("../../../../configs/orpp/scenario4.toml"),
        _ => panic!("no built-in scenario {n}"),
    };
    toml::from_str(text).unwrap()
}

/// Flies `file`'s leg in its world of `seed` with `alg`, from the scenario's start time.
pub fn fly(file: &ScenarioFile, seed: u64, alg: OrppAlgorithm) -> ExecutedLeg {
    let world = ScenarioWorld::build(file, seed).unwrap();
    world.fly(&file.orpp, alg, seed).unwrap()
}
