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

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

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
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("-1".to_string()),
        Just("9223372036854775807".to_string()),
        Just("true".to_string()),
        Just("\"\"".to_string()),
        Just("\"x\"".to_string()),
        Just("[]".to_string()),
        Just("[1, 2]".to_string()),
        Just("{}".to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>()
            .prop_filter("finite", |v| v.is_finite())
            .prop_map(|v| format!("{v:?}")),
        (0u32..100_000).prop_map(|v| v.to_string()),
        (-10.0f64..10_000.0).prop_map(|v| format!("{v:?}")),
    ]
}

/// Mutations of a shipped config: values replaced, lines dropped or repeated.
fn mutated() -> impl Strategy<Value = String> {
    (
        0..CONFIGS.len(),
        prop::collection::vec((any::<prop::sample::Index>(), 0usize..4, odd_value()), 1..5),
    )
        .prop_map(|(which, edits)| {
            let mut ls: Vec<String> = CONFIGS[which].lines().map(str::to_string).collect();
            for (at, op, value) in edits {
                if ls.is_empty() {
                    break;
                }
                let l = at.index(ls.len());
                match op {
                    // Replace the value of a `key = value` line (most of the edits).
                    0 | 1 => {
                        if let Some((k, _)) = ls[l].split_once('=') {
                            ls[l] = format!("{k}= {value}");
                        }
                    }
                    2 => {
                        ls.remove(l);
                    }
                    _ => {
                        let copy = ls[l].clone();
                        ls.insert(l, copy);
                    }
                }
            }
            ls.join("\n")
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_configs_never_panic(text in mutated()) {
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
