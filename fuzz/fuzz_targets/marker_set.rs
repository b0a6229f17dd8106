#![no_main]
// The body is soma_fuzz::marker_set (fuzz/src/lib.rs), which the stable replay test also runs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| soma_fuzz::marker_set(data));
