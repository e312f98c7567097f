//! Mutations of TOML files for the fuzz harnesses of the configuration and scenario files
//! (`crates/armsp/tests/fuzz_configs.rs`, `crates/orpp/tests/fuzz_scenarios.rs`, which include
//! this file by path): one of the given files with a few edits — the value of a
//! `key = value` line replaced by an odd one (most edits), a line dropped, a line repeated.

use proptest::prelude::*;

/// The case count: `FUZZ_CASES`, else `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Values that break TOML files of numbers in interesting ways, common to every harness.
pub fn odd_scalar() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("9223372036854775807".to_string()),
        Just("true".to_string()),
        Just("\"x\"".to_string()),
        Just("[]".to_string()),
        (0u32..100_000).prop_map(|v| v.to_string()),
        (-10.0f64..10_000.0).prop_map(|v| format!("{v:?}")),
    ]
}

/// One of `files` with 1 to `max_edits − 1` edits, the replacing values drawn from `odd`.
pub fn mutated(
    files: &'static [&'static str],
    odd: impl Strategy<Value = String>,
    max_edits: usize,
) -> impl Strategy<Value = String> {
    (
        0..files.len(),
        prop::collection::vec((any::<prop::sample::Index>(), 0usize..4, odd), 1..max_edits),
    )
        .prop_map(move |(which, edits)| {
            let mut ls: Vec<String> = files[which].lines().map(str::to_string).collect();
            for (at, op, value) in edits {
                if ls.is_empty() {
                    break;
                }
                let l = at.index(ls.len());
                match op {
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
