//! Fuzzing of the numbers the command line reads (issue #9's fuzzing item): every numeric
//! flag of the commands that take one, given odd text — negative, NaN, infinite, huge, empty,
//! hexadecimal, padded, out of range — is either run or refused with an error and a non-zero
//! exit, never a panic, an abort or a hang (a run that outlives its deadline fails the test).
//! The other flags stay small, so an accepted number runs a short job.
//!
//! The case count is `FUZZ_CASES` (default 24 here: each case spawns the binary); the
//! documented full run is `FUZZ_CASES=10000 cargo test --release -p armsp --test fuzz_cli`.
#![allow(clippy::unwrap_used)]

use std::io::Read as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24)
}

fn network() -> String {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tar/tests/data/orienteering/tsiligirides_problem_1_budget_20.json")
        .display()
        .to_string()
}

/// The commands with a numeric flag, `{}` where the fuzzed number goes.
fn commands() -> Vec<Vec<String>> {
    let net = network();
    let opt = |flag: &str| -> Vec<String> {
        let mut v: Vec<String> = [
            "optimize",
            "--algorithm",
            "pso",
            "--function",
            "sphere",
            "--dim",
            "2",
            "--max-evals",
            "200",
            "--seed",
            "1",
        ]
        .iter()
        .map(|s| (*s).to_string())
        .collect();
        let at = v.iter().position(|a| a == flag).unwrap();
        v[at + 1] = "{}".into();
        v
    };
    let own = |args: &[&str]| args.iter().map(|s| (*s).to_string()).collect::<Vec<_>>();
    vec![
        opt("--dim"),
        opt("--max-evals"),
        opt("--seed"),
        own(&[
            "optimize",
            "--algorithm",
            "de",
            "--function",
            "sphere",
            "--dim",
            "2",
            "--max-evals",
            "200",
            "--threads",
            "{}",
        ]),
        own(&[
            "tar",
            "--network",
            &net,
            "--algorithm",
            "pso",
            "--seed",
            "{}",
        ]),
        own(&[
            "tar",
            "--network",
            &net,
            "--algorithm",
            "ga",
            "--threads",
            "{}",
        ]),
        own(&["orpp", "--scenario", "{}", "--algorithm", "pso"]),
        own(&[
            "montecarlo",
            "--runs",
            "{}",
            "--tar",
            "pso",
            "--orpp",
            "pso",
            "--shard",
            "1/1",
        ]),
        own(&[
            "montecarlo",
            "--runs",
            "1",
            "--tar",
            "pso",
            "--orpp",
            "pso",
            "--shard",
            "{}/2",
            "--seed",
            "{}",
        ]),
        own(&["run", "--seed", "{}", "--tar", "nope"]),
        own(&[
            "reproduce",
            "--seed",
            "{}",
            "--only",
            "ch9",
            "--out",
            "/nonexistent/x",
        ]),
    ]
}

/// Text that a number flag might be given.
fn odd_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e3".to_string()),
        Just("0x10".to_string()),
        Just(" 3".to_string()),
        Just("3 ".to_string()),
        Just("+2".to_string()),
        Just("4294967296".to_string()),
        Just("18446744073709551615".to_string()),
        Just("18446744073709551616".to_string()),
        Just("99999999999999999999999999".to_string()),
        Just("1.5".to_string()),
        Just("٣".to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        (0u32..6).prop_map(|v| v.to_string()),
        "[0-9a-z.+-]{1,12}",
    ]
}

/// Runs the binary with `args`, failing on a hang (`limit`), a signal or a panic; returns the
/// exit code and stderr.
fn run(args: &[String], limit: Duration) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armsp"))
        .args(args)
        .env("ARMSP_PROGRESS_INTERVAL_S", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`armsp {}` still runs after {limit:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let code = status
        .code()
        .unwrap_or_else(|| panic!("`armsp {}` killed by a signal: {err}", args.join(" ")));
    assert!(
        !err.contains("panicked"),
        "`armsp {}`: {err}",
        args.join(" ")
    );
    (code, err)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn odd_numbers_are_run_or_refused_clearly(which in any::<prop::sample::Index>(), n in odd_number()) {
        let all = commands();
        let cmd = &all[which.index(all.len())];
        let args: Vec<String> = cmd.iter().map(|a| a.replace("{}", &n)).collect();
        let (code, err) = run(&args, Duration::from_secs(60));
        if code != 0 {
            prop_assert!(!err.trim().is_empty(), "`armsp {}` failed silently", args.join(" "));
        }
    }
}
