//! Helpers shared by the integration tests (each test file includes this module with
//! `mod common;` and uses what it needs).

// Not every test file uses every helper.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The project's root folder.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The peer checks' Python: `SOMA_PYTHON`, else the project's `.venv`, the first that can
/// `import module`; or why there is none (`what` names it in the message).
pub fn python_with(module: &str, what: &str) -> Result<PathBuf, String> {
    let candidates: Vec<PathBuf> = std::env::var_os("SOMA_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([root().join(".venv/bin/python")])
        .collect();
    for p in candidates {
        let ok = Command::new(&p)
            .args(["-c", &format!("import {module}")])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if ok {
            return Ok(p);
        }
    }
    Err(format!(
        "no Python with {what} (run scripts/test.sh, which installs peers/requirements.txt into .venv)"
    ))
}

mod lcg;
#[allow(unused_imports)] // Not every test file uses it.
pub use lcg::Lcg;
