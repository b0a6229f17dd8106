//! Helpers shared by the CLI test files (each includes this module with `mod common;`).

use std::path::Path;
use std::process::Command;

/// Run `soma` in `dir`; returns "exit: N", stdout and stderr, the text of the golden files.
pub fn soma_in(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run soma");
    format!(
        "exit: {}\n--- stdout\n{}--- stderr\n{}",
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}
