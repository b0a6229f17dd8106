//! Peer check: the same model in Pinocchio gives the same mass matrix, inverse dynamics and
//! forward-dynamics body accelerations, on seeded random states, each to 1e-9 relative.
//!
//! Pinocchio runs in Python (`peers/pinocchio_peer.py`, PyPI `pin`, pinned in
//! `peers/requirements.txt`). `scripts/test.sh` installs it into `.venv` and sets
//! `SOMA_PYTHON` and `SOMA_REQUIRE_PEERS=1`; then a missing peer is a failure. Run on its own
//! (plain `cargo test`) without a Python that has `pinocchio`, the test says so and passes.

use serde_json::{json, Value};
use soma::anthropometry::load_builtin;
use soma::dynamics::{
    forward_dynamics_aba, inverse_dynamics, mass_matrix_crba, Forces, Workspace, DEFAULT_GRAVITY,
};
use soma::kinematics::Configuration;
use std::process::Command;

mod common;
use common::{peer_python, root, Lcg};

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap()],
        _ => panic!("not a number array: {v}"),
    }
}

#[test]
fn pinocchio_agrees_on_random_states() {
    let Some(py) = peer_python("pinocchio", "pinocchio") else {
        return;
    };
    for name in ["huston-male-50", "huston-female-50"] {
        let model = load_builtin(name).unwrap();
        let n = model.len();
        let dof = 3 * n + 3;
        let bodies: Vec<Value> = model
            .bodies()
            .iter()
            .map(|b| {
                let i = &b.I_Gk_K.matrix;
                json!({
                    "number": b.number, "lower": b.lower,
                    "xi": [b.p_OjOk_J.x, b.p_OjOk_J.y, b.p_OjOk_J.z],
                    "mass": b.mass,
                    "com": [b.p_OkGk_K.x, b.p_OkGk_K.y, b.p_OkGk_K.z],
                    "inertia": [[i[(0,0)], i[(0,1)], i[(0,2)]], [i[(1,0)], i[(1,1)], i[(1,2)]], [i[(2,0)], i[(2,1)], i[(2,2)]]],
                })
            })
            .collect();
        let mut rng = Lcg(20261213);
        let mut ws = Workspace::new(&model);
        let mut states = Vec::new();
        let mut ours = Vec::new();
        for _ in 0..100 {
            let q = rng.vec(dof, 1.5);
            let y = rng.vec(dof, 2.0);
            let ydot = rng.vec(dof, 5.0);
            let tau = rng.vec(dof, 30.0);
            let cfg = Configuration::from_coordinates(&model, &q).unwrap();
            let m = mass_matrix_crba(&model, &cfg, &mut ws).unwrap().clone();
            let id = inverse_dynamics(&model, &cfg, &y, &ydot, &Forces::default(), &mut ws)
                .unwrap()
                .to_vec();
            let forces = Forces {
                gravity: DEFAULT_GRAVITY,
                tau: &tau,
                external: &[],
            };
            let fd = forward_dynamics_aba(&model, &cfg, &y, &forces, &mut ws)
                .unwrap()
                .to_vec();
            let alpha: Vec<f64> = ws
                .kin
                .alpha_0K_0
                .iter()
                .flat_map(|v| v.iter().copied())
                .collect();
            let a_g: Vec<f64> = ws
                .kin
                .a_OGk_0
                .iter()
                .flat_map(|v| v.iter().copied())
                .collect();
            ours.push((m, id, fd, alpha, a_g));
            states.push(json!({"q": q, "y": y, "ydot": ydot, "tau": tau}));
        }
        let dir = std::env::temp_dir().join(format!("soma-peer-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("cases.json");
        let output = dir.join("pinocchio.json");
        let g = DEFAULT_GRAVITY;
        std::fs::write(
            &input,
            json!({"model": {"bodies": bodies}, "gravity": [g.x, g.y, g.z], "states": states})
                .to_string(),
        )
        .unwrap();
        let run = Command::new(&py)
            .arg(root().join("peers/pinocchio_peer.py"))
            .arg(&input)
            .arg(&output)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "pinocchio_peer.py failed:\n{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let theirs: Value =
            serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
        let mut worst = [0.0f64; 5];
        for (i, (m, id, fd, alpha, a_g)) in ours.iter().enumerate() {
            let t = &theirs["states"][i];
            let mm: Vec<f64> = m.transpose().iter().copied().collect(); // row-major
            let errs = [
                rel(&mm, &flat(&t["mass_matrix"])),
                rel(id, &flat(&t["inverse_dynamics"])),
                rel(fd, &flat(&t["forward_dynamics"])),
                rel(alpha, &flat(&t["angular_acceleration"])),
                rel(a_g, &flat(&t["mass_center_acceleration"])),
            ];
            for (w, e) in worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
        }
        let names = [
            "mass matrix",
            "inverse dynamics",
            "forward dynamics ẏ",
            "angular accelerations",
            "mass-centre accelerations",
        ];
        for (w, what) in worst.iter().zip(names) {
            eprintln!(
                "{name}: {what}: worst relative difference from Pinocchio {} = {w:.2e}",
                theirs["pinocchio"]
            );
            assert!(
                *w <= 1e-9,
                "{name}: {what} differs from Pinocchio by {w:e} relative"
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
