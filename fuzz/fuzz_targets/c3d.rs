#![no_main]
// The body is soma_fuzz::c3d (fuzz/src/lib.rs), which the stable replay test also runs: the
// whole C3D reader (soma::io::import::parse_c3d_file: header, parameters, points, analogs,
// events, force platforms), the platforms' loads and ground reactions, and what `soma import`
// prints and writes from it. Any panic is a crash.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    soma_fuzz::c3d(data);
});
