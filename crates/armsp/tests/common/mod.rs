//! Helpers shared by the command-line tests.
#![allow(clippy::unwrap_used, dead_code)]

use std::process::{Command, Output};

/// Runs the `armsp` binary of this build with `args`.
pub fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armsp"))
        .args(args)
        .output()
        .unwrap()
}
