//! Fuzzing of the network file formats (issue #9's fuzzing item, for the readers of
//! `network::formats`): arbitrary text and mutations of valid OPLib (coordinates and an EXPLICIT
//! matrix) and Tsiligirides files
//! never panic; every rejection is an error message, and every accepted file validates into a
//! network with finite distances or is refused by the validation with a message.
//!
//! The case count is `FUZZ_CASES` (default 256, what CI runs); the documented full run is
//! `FUZZ_CASES=10000 cargo test --release -p armsp-environment --test fuzz_formats`.
#![allow(clippy::unwrap_used)]

use armsp_environment::network::formats::{self, Format};
use armsp_environment::network::{Network, NetworkFile};
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

const OPLIB: &str = include_str!("../../tar/tests/data/oplib/eil51-gen2-50.oplib");
const OPLIB_EXPLICIT: &str = include_str!("../../tar/tests/data/oplib/explicit/gr48-gen2-50.oplib");
const TSILIGIRIDES: &str =
    include_str!("../../tar/tests/data/orienteering/original/tsiligirides_problem_2_budget_30.txt");

/// Reads `text` as each format would and checks the outcome: no panic, an error with a
/// message, or a network file that validates (finite distances) or is refused with one.
fn read_all_ways(text: &str) {
    let _ = formats::detect(text, None);
    for parsed in [
        formats::parse_oplib(text),
        formats::parse_tsiligirides(text),
    ] {
        match parsed {
            Err(m) => assert!(!m.is_empty()),
            Ok(i) => validate(&i.file),
        }
    }
}

fn validate(file: &NetworkFile) {
    match Network::from_file(file) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(net) => {
            for e in net.edges() {
                assert!(
                    e.distance_m.is_finite() && e.time_s.is_finite(),
                    "edge {}–{}: {} m",
                    e.a,
                    e.b,
                    e.distance_m
                );
            }
        }
    }
}

/// A token that breaks numbers in interesting ways.
fn odd_token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("99999999999999999999".to_string()),
        Just(":".to_string()),
        Just("".to_string()),
        Just("EOF".to_string()),
        Just("DEPOT_SECTION".to_string()),
        Just("NODE_SCORE_SECTION".to_string()),
        any::<i32>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
        "[ -~]{0,12}",
    ]
}

/// Mutations of a valid file: tokens replaced, lines dropped or repeated.
fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    let lines = base.lines().count();
    prop::collection::vec((0..lines, 0usize..4, 0usize..3, odd_token()), 1..6).prop_map(
        move |edits| {
            let mut ls: Vec<String> = base.lines().map(str::to_string).collect();
            for (line, field, op, token) in edits {
                if ls.is_empty() {
                    break;
                }
                let l = line % ls.len();
                match op {
                    0 => {
                        let mut f: Vec<String> =
                            ls[l].split_whitespace().map(str::to_string).collect();
                        if f.is_empty() {
                            f.push(token);
                        } else {
                            let k = field % f.len();
                            f[k] = token;
                        }
                        ls[l] = f.join(" ");
                    }
                    1 => {
                        ls.remove(l);
                    }
                    _ => {
                        let copy = ls[l].clone();
                        ls.insert(l, copy);
                    }
                }
            }
            ls.join("\n")
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        read_all_ways(&text);
    }

    #[test]
    fn mutated_oplib_files_never_panic(text in mutated(OPLIB)) {
        read_all_ways(&text);
    }

    #[test]
    fn mutated_explicit_oplib_files_never_panic(text in mutated(OPLIB_EXPLICIT)) {
        read_all_ways(&text);
    }

    #[test]
    fn mutated_tsiligirides_files_never_panic(text in mutated(TSILIGIRIDES)) {
        read_all_ways(&text);
    }
}

#[test]
fn the_unmutated_files_read() {
    assert_eq!(formats::detect(OPLIB, None), Format::Oplib);
    assert_eq!(formats::detect(TSILIGIRIDES, None), Format::Tsiligirides);
    validate(&formats::parse_oplib(OPLIB).unwrap().file);
    validate(&formats::parse_oplib(OPLIB_EXPLICIT).unwrap().file);
    validate(&formats::parse_tsiligirides(TSILIGIRIDES).unwrap().file);
}
