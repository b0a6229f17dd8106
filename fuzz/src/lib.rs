//! soma's fuzz targets: one plain function per reader, taking the bytes of a file and reading
//! them as the `soma` CLI reads that kind of file (the text, then the same library entry point
//! and the same checks, then the error's message as the CLI would print it).
//!
//! These functions are the ONE copy shared by the cargo-fuzz binaries in `fuzz/fuzz_targets/`
//! (nightly, libFuzzer) and the corpus replay test `crates/soma/tests/fuzz_replay.rs` (stable,
//! part of `cargo test --workspace`), which includes this file as a module. It may therefore
//! use only `std` and `soma`. See docs/fuzzing.md.
//!
//! A new target is its function here and one entry in [`TARGETS`], plus
//! the three-line binary `fuzz/fuzz_targets/<name>.rs` and its `[[bin]]` in `fuzz/Cargo.toml`;
//! the replay test checks that these agree.

use soma::anthropometry;
use soma::anthropometry::geometric::yeadon_model;
use soma::anthropometry::geometric::{parse_measurements, MeasurementSyntax};
use soma::io::import::parse_trc_bytes;
use soma::io::import::CoordinateMapping;
use soma::io::import::SkeletonMapping;
use soma::io::import::{ground_reactions, parse_c3d_file};
use soma::io::import::{parse_bvh, Bvh};
use soma::io::import::{parse_external_loads, parse_grf};
use soma::io::import::{parse_motion, parse_motion_report, soma_mot, ImportOptions, MotionFormat};
use soma::io::import::{parse_storage, Storage};
use soma::io::model_file::{parse_model, Syntax};
use soma::io::pose_file::parse_pose;
use soma::io::scenario::parse_scenario;
use soma::model::Model;
use std::hint::black_box;
use std::sync::OnceLock;

/// A fuzz target: its name (the cargo-fuzz binary and the folders `fuzz/corpus/<name>/` and
/// `fuzz/regressions/<name>/`) and the function that reads one input.
pub struct Target {
    /// The target's name.
    pub name: &'static str,
    /// Reads one input; must neither panic nor take long on any bytes.
    pub run: fn(&[u8]),
}

/// Every fuzz target, one per reader and syntax.
pub const TARGETS: &[Target] = &[
    Target {
        name: "model_toml",
        run: model_toml,
    },
    Target {
        name: "model_json",
        run: model_json,
    },
    Target {
        name: "pose_toml",
        run: pose_toml,
    },
    Target {
        name: "pose_json",
        run: pose_json,
    },
    Target {
        name: "scenario",
        run: scenario,
    },
    Target {
        name: "measurements_toml",
        run: measurements_toml,
    },
    Target {
        name: "measurements_text",
        run: measurements_text,
    },
    Target {
        name: "bvh",
        run: bvh,
    },
    Target {
        name: "storage",
        run: storage,
    },
    Target {
        name: "storage_mapping",
        run: storage_mapping,
    },
    Target {
        name: "bvh_mapping",
        run: bvh_mapping,
    },
    Target {
        name: "c3d",
        run: c3d,
    },
    Target {
        name: "trc",
        run: trc,
    },
    Target {
        name: "grf",
        run: grf,
    },
    Target {
        name: "external_loads",
        run: external_loads,
    },
    Target {
        name: "marker_set",
        run: marker_set,
    },
];

/// A ground-reaction file as `soma inverse --grf FILE.mot` reads it: the Storage table, every
/// plate found from its labels, in soma's axes.
pub fn grf(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_grf(t, "fuzz.mot", None));
    }
}

/// An OpenSim ExternalLoads file as `soma inverse --external-loads FILE.xml` reads it, for the
/// default model (its datafile is not opened).
pub fn external_loads(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_external_loads(t, "fuzz.xml", default_model()));
    }
}

/// The text of a file as the CLI reads it (`std::fs::read_to_string`): bytes that are not
/// UTF-8 are an error there, before any parser sees them.
fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// The CLI prints an error with its `Display`: format it (a message can fail too).
fn report<T, E: std::fmt::Display>(r: Result<T, E>) {
    match r {
        Ok(v) => {
            black_box(v);
        }
        Err(e) => {
            black_box(e.to_string());
        }
    }
}

/// The built-in default model (`huston-male-50`), built once: poses, states and motions are
/// read against it, as `soma` does when no model is given.
fn default_model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        anthropometry::load_builtin(anthropometry::DEFAULT_MODEL)
            .expect("the built-in default model is valid")
    })
}

/// A model file in TOML: parse, build and validate the model (`soma ... MODEL.toml`).
pub fn model_toml(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_model(t, Syntax::Toml, Some("fuzz.toml")));
    }
}

/// A model file in JSON: parse, build and validate the model (`soma ... MODEL.json`).
pub fn model_json(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_model(t, Syntax::Json, Some("fuzz.json")));
    }
}

/// A pose or state file in TOML, against the default model (`--pose`, `--state`).
pub fn pose_toml(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_pose(
            default_model(),
            t,
            Syntax::Toml,
            Some("fuzz.toml"),
        ));
    }
}

/// A pose or state file in JSON, against the default model (`--pose`, `--state`).
pub fn pose_json(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_pose(
            default_model(),
            t,
            Syntax::Json,
            Some("fuzz.json"),
        ));
    }
}

/// A scenario file (`soma simulate FILE`): parse it, resolving its model among the built-ins
/// (a model path is taken relative to the working directory).
pub fn scenario(data: &[u8]) {
    if let Some(t) = text(data) {
        report(parse_scenario(t, Some("fuzz.toml"), None));
    }
}

/// Reads measurements as `soma generate --measurements FILE`: parse, then Yeadon's model.
fn measurements(data: &[u8], syntax: MeasurementSyntax, file: &str) {
    if let Some(t) = text(data) {
        report(parse_measurements(t, syntax, Some(file)).and_then(|m| yeadon_model(&m)));
    }
}

/// A measurement file in soma's TOML, then Yeadon's model.
pub fn measurements_toml(data: &[u8]) {
    measurements(data, MeasurementSyntax::Toml, "fuzz.toml")
}

/// A measurement file in the `yeadon` package's text format, then Yeadon's model.
pub fn measurements_text(data: &[u8]) {
    measurements(data, MeasurementSyntax::YeadonText, "fuzz.txt")
}

/// Reads a motion as `soma import FILE`: import it for the default model with the default
/// options and mapping, then check the motion against the model and write it as soma's
/// `.mot` (`-o F.mot`: the angles in each joint's sequence); then again with the options
/// (a time window, the BVH T-pose drop, root offset and a name prefix that may match nothing).
fn motion(data: &[u8], format: MotionFormat, file: &str) {
    if let Some(t) = text(data) {
        let model = default_model();
        let r = parse_motion(model, t, file, format, None, &ImportOptions::default());
        match r {
            Ok(m) => {
                report(m.validate(model));
                if m.validate(model).is_ok() {
                    report(soma_mot(model, &m).map(|s| black_box(s.len())));
                }
            }
            Err(e) => report::<(), _>(Err(e)),
        }
        let o = ImportOptions {
            start_s: Some(0.01),
            end_s: Some(0.5),
            drop_tpose: true,
            bvh_ignore_root_offset: true,
            bvh_prefix: Some("mixamorig:".into()),
            ..ImportOptions::default()
        };
        let r = parse_motion_report(model, t, file, format, None, &o);
        report(r.map(|i| black_box(i.warnings.len())));
    }
}

/// A BVH file: parse, map the skeleton onto the model (CMU defaults), convert.
pub fn bvh(data: &[u8]) {
    motion(data, MotionFormat::Bvh, "fuzz.bvh")
}

/// An OpenSim `.mot`/`.sto` file: parse, map its coordinates (the defaults), convert.
pub fn storage(data: &[u8]) {
    motion(data, MotionFormat::Storage, "fuzz.mot")
}

/// The motions a mapping file is applied to: the repository's own fixtures (a `.mot` with
/// OpenSim's gait2392 coordinates, a BVH of the CMU skeleton), parsed once.
fn fixed_motions() -> &'static (Storage, Bvh) {
    static MOTIONS: OnceLock<(Storage, Bvh)> = OnceLock::new();
    MOTIONS.get_or_init(|| {
        let mot = include_str!("../../crates/soma-cli/tests/fixtures/motion/gait2392.mot");
        let bvh = include_str!("../../crates/soma-cli/tests/fixtures/motion/cmu-like.bvh");
        (
            parse_storage(mot, "gait2392.mot").expect("the fixture parses"),
            parse_bvh(bvh, "cmu-like.bvh").expect("the fixture parses"),
        )
    })
}

/// A `.mot` coordinate mapping file (`--mapping FILE`): parse it and apply it to a fixed
/// `.mot` (what [`parse_motion`] does with a mapping, without re-reading the motion).
pub fn storage_mapping(data: &[u8]) {
    if let Some(t) = text(data) {
        let (model, (table, _)) = (default_model(), fixed_motions());
        let r =
            CoordinateMapping::parse(t, "fuzz-mapping.toml").and_then(|m| m.apply(model, table));
        report(r.map(|m| m.validate(model).map_err(|e| e.to_string())));
    }
}

/// A BVH skeleton mapping file (`--mapping FILE`): parse it and apply it to a fixed BVH
/// (CLI default scale and axes).
pub fn bvh_mapping(data: &[u8]) {
    if let Some(t) = text(data) {
        let (model, (_, bvh)) = (default_model(), fixed_motions());
        let o = ImportOptions::default();
        let r = SkeletonMapping::parse(t, "fuzz-mapping.toml")
            .and_then(|m| m.apply(model, bvh, o.scale, o.bvh_axes));
        report(r.map(|m| m.validate(model).map_err(|e| e.to_string())));
    }
}

/// A C3D file (`soma import FILE.c3d`): the whole reader (markers, analogs, events, force
/// platforms), every platform's loads and the ground reactions, then what `soma import`
/// prints and writes from the markers.
pub fn c3d(data: &[u8]) {
    match parse_c3d_file(data, "fuzz.c3d") {
        Ok(c) => {
            for i in 0..c.platforms.len() {
                black_box(c.platform_loads(i));
            }
            black_box(ground_reactions(&c, &soma::markers::LabAxes::Z_UP).ok());
            let m = &c.markers;
            black_box(m.visible_counts());
            black_box(m.to_csv());
            black_box(m.to_trc("fuzz.trc"));
        }
        Err(e) => report::<(), _>(Err(e)),
    }
}

/// A TRC marker file (`soma import FILE.trc`): read the markers, then what `soma import`
/// prints and writes from them.
pub fn trc(data: &[u8]) {
    match parse_trc_bytes(data, "fuzz.trc") {
        Ok(m) => {
            black_box(m.visible_counts());
            black_box(m.to_csv());
            black_box(m.to_trc("fuzz.trc"));
        }
        Err(e) => report::<(), _>(Err(e)),
    }
}

/// A marker-set file in TOML against the default model (`soma ik --marker-set FILE`), and the
/// same text as a weights file (`--weights FILE`) applied to the built-in gait2392 set.
pub fn marker_set(data: &[u8]) {
    use soma::io::marker_set::{
        apply_weights, builtin_marker_set, parse_marker_set, parse_weights,
    };
    if let Some(t) = text(data) {
        report(parse_marker_set(
            default_model(),
            t,
            Syntax::Toml,
            "fuzz.toml",
        ));
        if let Ok(w) = parse_weights(t, Syntax::Toml, "fuzz.toml") {
            if let Some(Ok(mut set)) =
                builtin_marker_set("gait2392").map(|b| b.load(default_model()))
            {
                report(apply_weights(&mut set, &w, "fuzz.toml"));
            }
        }
    }
}
