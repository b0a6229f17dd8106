#![no_main]
// The body is soma_fuzz::c3d (fuzz/src/lib.rs), which the stable replay test also runs.
//
// c3dio panics on many malformed files (the known open case "C3D header block 0 (c3dio
// panics)", docs/fuzzing.md); soma::io::import::c3d::parse_c3d catches those panics and returns
// an error. So that fuzzing can look past them, this target does not stop at a panic that
// parse_c3d catches (it counts them, printing the count at each power of two): it stops at a
// panic that escapes the target, anywhere else in soma. The replay test counts both.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

static CAUGHT: AtomicU64 = AtomicU64::new(0);
static LAST: Mutex<String> = Mutex::new(String::new());

libfuzzer_sys::fuzz_target!(
    init: {
        std::panic::set_hook(Box::new(|info| {
            *LAST.lock().unwrap() = info.to_string();
            let n = CAUGHT.fetch_add(1, Ordering::Relaxed) + 1;
            if n.is_power_of_two() {
                eprintln!("c3d: {n} panics inside c3dio caught by parse_c3d so far");
            }
        }));
    },
    |data: &[u8]| {
        if std::panic::catch_unwind(|| soma_fuzz::c3d(data)).is_err() {
            eprintln!("c3d: a panic escaped parse_c3d: {}", LAST.lock().unwrap());
            std::process::abort();
        }
    }
);
