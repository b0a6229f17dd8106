#![no_main]
// The body is soma_fuzz::c3d (fuzz/src/lib.rs), which the stable replay test also runs.
//
// c3dio panics on some malformed files; soma::io::import::c3d::parse_c3d validates the layout
// first and catches what still panics as an error (soma::io::import::caught_panics counts
// those). A caught panic is still a malformed input soma did not refuse cleanly, so this
// target aborts on it too: libFuzzer then saves the input as a crash.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let before = soma::io::import::caught_panics();
    soma_fuzz::c3d(data);
    if soma::io::import::caught_panics() > before {
        eprintln!("c3d: a panic inside c3dio, caught by parse_c3d");
        std::process::abort();
    }
});
