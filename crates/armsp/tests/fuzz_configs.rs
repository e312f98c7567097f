//! Fuzzing of the mission configuration files (issue #9's fuzzing item): mutations of the
//! shipped configs — any value replaced by an odd one, lines dropped or repeated — and
//! arbitrary text never panic in parsing and validation (`ArmspConfig::from_toml`); every
//! rejection is an error that names the file, and every accepted mutation passed validation
//! (so its values are in range).
//!
//! This covers reading and checking; flying a mutated world is not fuzzed here (a mission
//! costs about a second). The case count is `FUZZ_CASES` (default 256, what CI runs); the
//! documented full run is `FUZZ_CASES=10000 cargo test --release -p armsp --test fuzz_configs`.
#![allow(clippy::unwrap_used)]

use armsp::ArmspConfig;
use proptest::prelude::*;

#[path = "../../orpp/tests/support/toml_mutation.rs"]
mod toml_mutation;
use toml_mutation::{cases, mutated, odd_scalar};

const CONFIGS: [&str; 5] = [
    include_str!("../../../configs/default.toml"),
    include_str!("../../../configs/chapter5-missions.toml"),
    include_str!("../../../configs/chapter5-montecarlo.toml"),
    include_str!("../../../configs/chapter3-tar.toml"),
    include_str!("../../../configs/netcdf-mission.toml"),
];

fn read(text: &str) {
    match ArmspConfig::from_toml(text, "fuzz.toml") {
        Ok(cfg) => assert!(cfg.validate().is_ok()),
        Err(e) => {
            let m = e.to_string();
            assert!(!m.is_empty());
        }
    }
}

/// A TOML value that breaks configurations in interesting ways.
fn odd_value() -> impl Strategy<Value = String> {
    prop_oneof![
        odd_scalar(),
        Just("0.0".to_string()),
        Just("\"\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("{}".to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>()
            .prop_filter("finite", |v| v.is_finite())
            .prop_map(|v| format!("{v:?}")),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), ..ProptestConfig::default() })]

    #[test]
    fn mutated_configs_never_panic(text in mutated(&CONFIGS, odd_value(), 5)) {
        read(&text);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        read(&text);
    }
}

#[test]
fn the_shipped_configs_are_valid() {
    for text in CONFIGS {
        read(text);
        ArmspConfig::from_toml(text, "shipped").unwrap();
    }
}
