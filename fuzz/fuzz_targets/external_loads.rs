#![no_main]
// The body is soma_fuzz::external_loads (fuzz/src/lib.rs), which the stable replay test also runs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| soma_fuzz::external_loads(data));
