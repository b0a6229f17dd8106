//! Peer check of the exporters: each exported file loads in the real tool and gives the same
//! total mass, whole-body mass centre (reference configuration) and joint-space mass matrix at
//! seeded random configurations (to 1e-9 relative).
//!
//! - URDF in Pinocchio (PyPI `pin`), with the free-flyer root added by the loader;
//! - MJCF in MuJoCo (PyPI `mujoco`);
//! - OpenSim `.osim` in OpenSim (PyPI `opensim`);
//! - biorbd `.bioMod` in biorbd (PyPI `biorbd`).
//!
//! The tools run in Python (`peers/export_peer.py`), pinned in `peers/requirements.txt`;
//! `scripts/test.sh` installs them into `.venv` and sets `SOMA_PYTHON` and
//! `SOMA_REQUIRE_PEERS=1`, and then a missing tool is a failure. Run on its own without such a
//! Python, the test says so and passes. The script returns each tool's mass matrix `M_tool` in
//! the tool's own generalized velocities v and the map `T` to soma's speeds (y = T v), computed
//! there from the tool's documented convention; this test checks `M_tool = Tᵀ M_soma T`.

use nalgebra::{DMatrix, Matrix3};
use serde_json::{json, Value};
use soma::anthropometry::load_builtin;
use soma::dynamics::{mass_matrix_crba, Workspace};
use soma::inertia::Inertia;
use soma::io::export::{export, inertia_adjustments, names, Format};
use soma::kinematics::Configuration;
use soma::model::{Model, ModelInfo};
use soma::rotation::bryant_matrix;
use soma::whole_body::WholeBody;
use std::process::Command;

mod common;
use common::{peer_python, root, Lcg};

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap()],
        _ => panic!("not a number array: {v}"),
    }
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("matrix rows").len();
    let data = flat(v);
    let cols = data.len().checked_div(rows).unwrap_or(0);
    DMatrix::from_row_slice(rows, cols, &data)
}

/// The model as the file of `format` states it: the same but for the inertias that the format's
/// reader requires otherwise ([`inertia_adjustments`]: MJCF, where principal moments must satisfy
/// A + B >= C strictly). `None` if the file states the model itself.
fn as_written(model: &Model, format: Format) -> Option<Model> {
    let adj = inertia_adjustments(model, format);
    if adj.is_empty() {
        return None;
    }
    let mut bodies = model.bodies().to_vec();
    for a in &adj {
        bodies[a.body - 1].I_Gk_K = Inertia::from_matrix(a.written);
    }
    let info = ModelInfo {
        name: format!("{} as written to {format}", model.name()),
        tolerance: Some(soma::inertia::Tolerance::printed(1e-4)),
        ..Default::default()
    };
    Some(Model::new(info, bodies).expect("adjusted model"))
}

fn mass_matrices(model: &Model, configs: &[Vec<f64>]) -> Vec<DMatrix<f64>> {
    let mut ws = Workspace::new(model);
    configs
        .iter()
        .map(|q| {
            let cfg = Configuration::from_coordinates(model, q).unwrap();
            mass_matrix_crba(model, &cfg, &mut ws).unwrap().clone()
        })
        .collect()
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

/// The male model with every central inertia turned by a fixed rotation, so that every product
/// of inertia is non-zero and its sign convention is tested.
fn full_inertia_model() -> Model {
    let m = load_builtin("huston-male-50").unwrap();
    let bodies = m
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let mut b = b.clone();
            let r: Matrix3<f64> = bryant_matrix(0.3 + 0.1 * i as f64, -0.4, 0.7 - 0.05 * i as f64);
            b.I_Gk_K = Inertia::from_matrix(r * b.I_Gk_K.matrix * r.transpose());
            // A mass centre off the segment axis, too.
            b.p_OkGk_K += nalgebra::Vector3::new(0.01, -0.02, 0.005);
            b
        })
        .collect();
    let info = ModelInfo {
        name: "full-inertia test model".into(),
        description: "huston-male-50 with rotated inertias".into(),
        tolerance: Some(soma::inertia::Tolerance::printed(1e-4)),
        ..Default::default()
    };
    Model::new(info, bodies).expect("test model")
}

#[test]
fn exported_files_agree_with_their_tools() {
    let Some(py) = peer_python("numpy", "numpy") else {
        return;
    };
    let require = std::env::var_os("SOMA_REQUIRE_PEERS").is_some();
    let models = [
        load_builtin("huston-male-50").unwrap(),
        load_builtin("huston-female-50").unwrap(),
        full_inertia_model(),
    ];
    let dir = std::env::temp_dir().join(format!("soma-peer-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (mi, model) in models.iter().enumerate() {
        let n = model.len();
        let dof = 3 * n + 3;
        let mut rng = Lcg(20261214 + mi as u64);
        let configs: Vec<Vec<f64>> = (0..10).map(|_| rng.vec(dof, 1.5)).collect();
        let original = mass_matrices(model, &configs);
        let mut reference = vec![0.0; dof];
        let xi1 = model.bodies()[0].p_OjOk_J;
        reference[..3].copy_from_slice(&[xi1.x, xi1.y, xi1.z]);
        let whole = WholeBody::reference(model).unwrap();
        let com = whole.properties.mass_center;
        let mass = model.total_mass();

        let mut files = serde_json::Map::new();
        for f in Format::ALL {
            let path = dir.join(format!("model{mi}.{}", f.extension()));
            std::fs::write(&path, export(model, f)).unwrap();
            files.insert(f.name().into(), json!(path.to_str().unwrap()));
        }
        // Names are the same in every format (all XML ids); the script looks joints up by them.
        let ids: Vec<Value> = names(model, Format::Urdf)
            .iter()
            .zip(model.bodies())
            .map(
                |(nm, b)| json!({"body_id": nm.body_id, "joint_id": nm.joint_id, "lower": b.lower}),
            )
            .collect();
        let input = dir.join(format!("cases{mi}.json"));
        let output = dir.join(format!("tools{mi}.json"));
        std::fs::write(
            &input,
            json!({"files": files, "names": ids, "configurations": configs, "reference": reference})
                .to_string(),
        )
        .unwrap();
        let run = Command::new(&py)
            .arg(root().join("peers/export_peer.py"))
            .arg(&input)
            .arg(&output)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "export_peer.py failed:\n{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let theirs: Value =
            serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
        for f in Format::ALL {
            let t = &theirs[f.name()];
            if let Some(why) = t.get("skipped") {
                assert!(!require, "{}: {f}: peer required: {why}", model.name());
                eprintln!("{}: {f}: skipped: {why}", model.name());
                continue;
            }
            if let Some(err) = t.get("error") {
                panic!(
                    "{}: {f}: the tool failed on the exported file:\n{}",
                    model.name(),
                    err.as_str().unwrap_or_default()
                );
            }
            let tool = t["tool"].as_str().unwrap_or("?");
            // Compare with the model as the file states it; say how far that is from the model.
            let ours = match as_written(model, f) {
                None => original.clone(),
                Some(w) => {
                    let m = mass_matrices(&w, &configs);
                    let d = m
                        .iter()
                        .zip(&original)
                        .fold(0.0f64, |acc, (a, b)| acc.max(rel(a, b)));
                    eprintln!(
                        "{}: {f}: the file adjusts {} inertias (A + B >= C); its mass matrix \
                         differs from the model's by {d:.1e} relative",
                        model.name(),
                        inertia_adjustments(model, f).len()
                    );
                    m
                }
            };
            let dm = (t["total_mass"].as_f64().unwrap() - mass).abs() / mass;
            let c = flat(&t["mass_center"]);
            let dc =
                ((c[0] - com.x).powi(2) + (c[1] - com.y).powi(2) + (c[2] - com.z).powi(2)).sqrt();
            let mut worst = 0.0f64;
            for (i, m_soma) in ours.iter().enumerate() {
                let s = &t["states"][i];
                let m_tool = matrix(&s["mass_matrix"]);
                let tm = matrix(&s["speed_map"]);
                assert_eq!(tm.nrows(), dof, "{f}: speed map rows");
                assert_eq!(m_tool.nrows(), tm.ncols(), "{f}: speed map columns");
                let expected = tm.transpose() * m_soma * &tm;
                worst = worst.max(rel(&m_tool, &expected));
            }
            eprintln!(
                "{}: {f} in {tool}: total mass {dm:.1e} relative, mass centre {dc:.1e} m, \
                 mass matrix {worst:.1e} relative (worst of {} configurations)",
                model.name(),
                ours.len()
            );
            assert!(
                dm <= 1e-12,
                "{}: {f}: total mass off by {dm:e}",
                model.name()
            );
            assert!(
                dc <= 1e-9,
                "{}: {f}: mass centre off by {dc:e} m",
                model.name()
            );
            assert!(
                worst <= 1e-9,
                "{}: {f}: mass matrix off by {worst:e} relative in {tool}",
                model.name()
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
