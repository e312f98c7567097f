//! Fuzzing of the ORPP scenario files (issue #9's fuzzing item): mutations of the four shipped
//! scenarios — any value replaced by an odd one, lines dropped or repeated — and arbitrary
//! text never panic in parsing or in building their world (`ScenarioWorld::build`: validation,
//! chart window, current, obstacles); every rejection is an error with a message, and every
//! accepted world has its leg's ends on finite coordinates inside its map.
//!
//! Flying a mutated leg is not fuzzed (a leg costs a tenth of a second to seconds). The case
//! count is `FUZZ_CASES` (default 64 here, since a world classifies its chart);
//! the documented full run is `FUZZ_CASES=10000 cargo test --release -p armsp-orpp --test
//! fuzz_scenarios`.
#![allow(clippy::unwrap_used)]

use armsp_orpp::scenario::{ScenarioFile, ScenarioWorld};
use proptest::prelude::*;

#[path = "support/toml_mutation.rs"]
mod toml_mutation;
use toml_mutation::{cases, mutated, odd_scalar};

const SCENARIOS: [&str; 4] = [
    include_str!("../../../configs/orpp/scenario1.toml"),
    include_str!("../../../configs/orpp/scenario2.toml"),
    include_str!("../../../configs/orpp/scenario3.toml"),
    include_str!("../../../configs/orpp/scenario4.toml"),
];

fn read(text: &str) {
    let Ok(file) = toml::from_str::<ScenarioFile>(text) else {
        return;
    };
    match ScenarioWorld::build(&file, 1) {
        Ok(w) => {
            let (x0, y0) = w.map.origin_m();
            for p in [w.start, w.target] {
                assert!(p.iter().all(|c| c.is_finite()), "{p:?}");
                assert!(
                    p.x >= 0.0 && p.y >= 0.0 && p.x <= w.map.width_m() && p.y <= w.map.height_m(),
                    "leg end {p:?} outside the {}×{} m window at ({x0}, {y0})",
                    w.map.width_m(),
                    w.map.height_m()
                );
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// A TOML value that breaks scenario files in interesting ways.
fn odd_value() -> impl Strategy<Value = String> {
    prop_oneof![
        odd_scalar(),
        Just("[0, 0, 0, 0]".to_string()),
        Just("[1e9, 1e9, 1e9, 1e9]".to_string()),
        Just("[nan, 0, 0]".to_string()),
        Just("[-5000.0, 300.0, 20.0]".to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(64), ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_never_panic(text in mutated(&SCENARIOS, odd_value(), 4)) {
        read(&text);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        read(&text);
    }
}

#[test]
fn the_shipped_scenarios_build() {
    for text in SCENARIOS {
        let file: ScenarioFile = toml::from_str(text).unwrap();
        ScenarioWorld::build(&file, 1).unwrap();
    }
}

#[test]
fn what_the_fuzzing_found_is_named() {
    // A NaN start time was flown as a leg of NaN seconds reported feasible; a start outside
    // the window was accepted until the leg was planned.
    for (edit, key) in [
        ("t0_s = nan", "scenario.t0_s"),
        ("start = [-5000.0, 300.0, 20.0]", "scenario.start"),
        ("target = [300.0, inf, 20.0]", "scenario.target"),
        ("expected_time_s = -1.0", "scenario.expected_time_s"),
    ] {
        let text = SCENARIOS[2].replace("[scenario]", &format!("[scenario]\n{edit}"));
        let text = text
            .lines()
            .filter(|l| {
                let k = edit.split('=').next().unwrap_or_default().trim();
                !l.starts_with(k) || l.contains(edit)
            })
            .collect::<Vec<_>>()
            .join("\n");
        let file: ScenarioFile = toml::from_str(&text).unwrap();
        let err = ScenarioWorld::build(&file, 1).err().unwrap().to_string();
        assert!(err.contains(key), "{edit}: {err}");
    }
}

#[test]
fn mission_placement_keys_are_refused_in_a_scenario() {
    // A scenario's obstacles are placed on its leg; the mission world's placement keys would be
    // ignored there, so they are refused with the key to use instead.
    for edit in ["placement = \"chart\"", "edge_spread_radii = 2.0"] {
        let text = SCENARIOS[2].replace("[obstacles]", &format!("[obstacles]\n{edit}"));
        let file: ScenarioFile = toml::from_str(&text).unwrap();
        let err = ScenarioWorld::build(&file, 1).err().unwrap().to_string();
        assert!(err.contains("scenario.obstacle_spread_m"), "{edit}: {err}");
    }
}
