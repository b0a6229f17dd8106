//! Writes a built-in model as plain numbers for the Pinocchio benchmark
//! (`benches/peer/pinocchio_bench.cpp`): one line per body, `number lower ξ(3) mass r(3) I_G(9)`,
//! SI units, ξ in the lower body's frame, r and I_G in the body's frame.
//!
//! `cargo run --release --example bench_model [MODEL] > model.txt`

use soma::anthropometry::{load_builtin, DEFAULT_MODEL};
use std::process::ExitCode;

fn main() -> ExitCode {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| DEFAULT_MODEL.to_string());
    let model = match load_builtin(&name) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("bench_model: {e}");
            return ExitCode::FAILURE;
        }
    };
    for b in model.bodies() {
        let mut line = format!("{} {}", b.number, b.lower);
        for v in b.p_OjOk_J.iter() {
            line.push_str(&format!(" {v:e}"));
        }
        line.push_str(&format!(" {:e}", b.mass));
        for v in b.p_OkGk_K.iter() {
            line.push_str(&format!(" {v:e}"));
        }
        for r in 0..3 {
            for c in 0..3 {
                line.push_str(&format!(" {:e}", b.I_Gk_K.matrix[(r, c)]));
            }
        }
        println!("{line}");
    }
    ExitCode::SUCCESS
}
