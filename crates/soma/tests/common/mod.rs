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

/// A seeded linear congruential generator: reproducible random numbers in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number, uniform in [-1, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// n numbers, uniform in [-scale, scale).
    pub fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}
