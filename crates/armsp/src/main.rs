//! The `armsp` command: see `armsp --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    armsp::cli::main()
}
