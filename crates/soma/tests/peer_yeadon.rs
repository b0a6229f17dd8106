//! Peer check of soma's Yeadon (1990) model against the `yeadon` package (PyPI, pinned in
//! peers/requirements.txt): the same measurement file, built by both, compared solid by solid,
//! segment by segment (where the two define the same solids) and for the whole body.
//!
//! `peers/yeadon_peer.py` prints yeadon's solids, segments and whole body in its global frame
//! (x left, y backwards, z up, origin at the Ls0 centre); here they are turned into soma's R
//! (X forward, Y left, Z up, the same origin O1). Expected differences, each accounted for
//! exactly rather than by a loose tolerance:
//!
//! - **the feet**: soma turns Yeadon's toes-down foot forward about the ankle's Y axis
//!   (docs/measurements.md); the test applies the same turn to yeadon's foot solids;
//! - **the moment about a stadium's width axis**: yeadon 2.0.1 uses the section moment
//!   4 r t³ / 3 where the integral of the depth coordinate squared over the 2t × 2r rectangle
//!   is 4 t r³ / 3 (soma's value, checked against numerical integration in the unit tests).
//!   The test adds the difference (4/3) ρ h ∫(r t³ − t r³) dζ about each stadium solid's
//!   width axis to soma's inertia before comparing;
//! - **the right arm as measured**: yeadon 2.0.1 builds the right arm's solids from the left
//!   arm's stadia (with the right arm's lengths), so with `symmetric = false` the right arm and
//!   the whole body are not compared; with `symmetric = true` (left and right averaged, the
//!   package's default) everything is.
//!
//! Everything else (masses, mass centres, the other moments) agrees to 1e-12 relative.

use nalgebra::{Matrix3, Vector3};
use serde_json::Value;
use soma::anthropometry::geometric::{foot_turn, yeadon_model, PlacedSolid, YeadonModel};
use soma::anthropometry::geometric::{parse_measurements, MeasurementSyntax};
use soma::inertia::{Inertia, MassProperties};
use soma::whole_body::WholeBody;
use std::path::PathBuf;
use std::process::Command;

mod common;
use common::{peer_python, root};

fn v3(v: &Value) -> Vector3<f64> {
    let a: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Vector3::new(a[0], a[1], a[2])
}

fn m3(v: &Value) -> Matrix3<f64> {
    let rows: Vec<Vector3<f64>> = v.as_array().unwrap().iter().map(v3).collect();
    Matrix3::from_rows(&[
        rows[0].transpose(),
        rows[1].transpose(),
        rows[2].transpose(),
    ])
}

/// yeadon's global frame to R: X = −y, Y = x, Z = z.
fn q() -> Matrix3<f64> {
    Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// yeadon's solid or segment in R (and turned forward about the ankle if a foot).
fn in_r(v: &Value, turn: Option<(Matrix3<f64>, Vector3<f64>)>) -> MassProperties {
    let q = q();
    let mut c = q * v3(&v["center_of_mass"]);
    let mut i = q * m3(&v["inertia"]) * q.transpose();
    if let Some((r, pivot)) = turn {
        c = pivot + r * (c - pivot);
        i = r * i * r.transpose();
    }
    MassProperties {
        mass: v["mass"].as_f64().unwrap(),
        mass_center: c,
        inertia_about_mass_center: Inertia::from_matrix(i),
    }
}

/// yeadon's extra moment about the width axis u: (4/3) ρ h ∫(r t³ − t r³) dζ, in R.
fn yeadon_extra(s: &PlacedSolid) -> Matrix3<f64> {
    let Some([a, b]) = s.stadia else {
        return Matrix3::zeros();
    };
    // Three-point Gauss-Legendre on [0, 1]: exact for the quartic integrand.
    let nodes = [
        (0.5 - 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
    ];
    let mut sum = 0.0;
    for (z, w) in nodes {
        let r = a.radius + (b.radius - a.radius) * z;
        let t = a.thickness + (b.thickness - a.thickness) * z;
        sum += w * (r * t.powi(3) - t * r.powi(3));
    }
    let di = 4.0 / 3.0 * s.density * s.height * sum;
    let u = s.axes.column(0).into_owned();
    u * u.transpose() * di
}

struct Diff {
    worst: f64,
    what: String,
}

impl Diff {
    fn check(&mut self, what: &str, soma: f64, peer: f64, scale: f64) {
        let d = (soma - peer).abs() / scale;
        if d > 1e-9 && std::env::var_os("SOMA_PEER_VERBOSE").is_some() {
            eprintln!("    {what}: soma {soma:.9e}, yeadon {peer:.9e}");
        }
        if d > self.worst {
            self.worst = d;
            self.what = format!("{what}: soma {soma:.15e}, yeadon {peer:.15e}");
        }
    }
    fn props(
        &mut self,
        what: &str,
        s: &MassProperties,
        extra: &Matrix3<f64>,
        p: &MassProperties,
        length: f64,
    ) {
        self.check(&format!("{what} mass"), s.mass, p.mass, p.mass);
        for k in 0..3 {
            self.check(
                &format!("{what} mass centre {k}"),
                s.mass_center[k],
                p.mass_center[k],
                length,
            );
        }
        let si = s.inertia_about_mass_center.matrix + extra;
        let pi = p.inertia_about_mass_center.matrix;
        let scale = pi.abs().max();
        for k in 0..9 {
            self.check(&format!("{what} inertia {k}"), si[k], pi[k], scale);
        }
    }
}

fn run_peer(py: &PathBuf, text: &str, tag: &str) -> Value {
    let dir = std::env::temp_dir().join(format!("soma-peer-yeadon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = Command::new(py)
        .arg(root().join("peers/yeadon_peer.py"))
        .arg(&path)
        .output()
        .expect("run the peer");
    assert!(
        out.status.success(),
        "yeadon_peer.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("peer JSON")
}

/// Whether yeadon 2.0.1 puts this solid's mass centre at h − z̄ from its bottom: a truncated
/// cone (both stadia circles), whose stadia it swaps and does not swap back.
fn yeadon_mirrors(s: &PlacedSolid) -> bool {
    matches!(s.stadia, Some([a, b]) if a.thickness == 0.0 && b.thickness == 0.0)
}

/// soma's solid as yeadon 2.0.1 computes it: the two accounted differences applied.
fn as_yeadon_computes(s: &PlacedSolid) -> MassProperties {
    let mut p = s.properties;
    if yeadon_mirrors(s) {
        p.mass_center = s.bottom + s.axes.column(2) * (s.height - s.own.mass_center_height);
    }
    p.inertia_about_mass_center =
        Inertia::from_matrix(p.inertia_about_mass_center.matrix + yeadon_extra(s));
    p
}

/// What the comparison measured.
struct Measured {
    /// Worst relative difference after the accounted differences.
    worst: f64,
    /// yeadon's extra width-axis moment, largest relative to its solid's largest moment.
    extra: f64,
    /// The largest shift of a solid's mass centre by yeadon's cone mirroring (m).
    mirror: f64,
    /// The whole body's mass centre, soma's model against yeadon's with its feet turned (m).
    whole_com: f64,
    /// The whole body's central inertia, soma's against yeadon's feet turned, largest element
    /// difference relative to the largest element.
    whole_inertia: f64,
}

/// Compare one case (the right arm skipped unless the limbs were averaged).
fn compare(y: &YeadonModel, peer: &Value, symmetric: bool) -> Measured {
    let origins = y.model.reference_origins();
    let ankle = |label: &str| match &label[..1] {
        "j" => origins[16],
        _ => origins[13],
    };
    let is_foot = |label: &str| {
        (label.starts_with('j') || label.starts_with('k'))
            && label[1..].parse::<u32>().unwrap() >= 5
    };
    let turn_of = |label: &str| is_foot(label).then(|| (foot_turn(), ankle(label)));
    let length = 1.0; // positions compared to 1e-12 m
    let mut diff = Diff {
        worst: 0.0,
        what: String::new(),
    };
    let mut extra = 0.0f64;
    let mut mirror = 0.0f64;
    let peer_solids = peer["solids"].as_array().unwrap();
    assert_eq!(peer_solids.len(), 40);
    let none = Matrix3::zeros();
    for ps in peer_solids {
        let label = ps["label"].as_str().unwrap();
        let s = y
            .solids
            .iter()
            .find(|s| s.label == label)
            .unwrap_or_else(|| panic!("no solid {label}"));
        if label.starts_with('b') && !symmetric {
            continue;
        }
        let p = in_r(ps, turn_of(label));
        extra =
            extra.max(yeadon_extra(s).abs().max() / p.inertia_about_mass_center.matrix.abs().max());
        if yeadon_mirrors(s) {
            mirror = mirror.max((s.height - 2.0 * s.own.mass_center_height).abs());
        }
        diff.props(
            &format!("solid {label}"),
            &as_yeadon_computes(s),
            &none,
            &p,
            length,
        );
    }
    // yeadon's 11 segments (P, T, C, A1, A2, B1, B2, J1, J2, K1, K2) from the same solids.
    for ps in peer["segments"].as_array().unwrap() {
        let seg = ps["label"].as_str().unwrap();
        if seg.starts_with('B') && !symmetric {
            continue;
        }
        let labels: Vec<&str> = peer_solids
            .iter()
            .filter(|s| s["segment"] == seg)
            .map(|s| s["label"].as_str().unwrap())
            .collect();
        let soma: Vec<MassProperties> = y
            .solids
            .iter()
            .filter(|s| labels.contains(&s.label))
            .map(as_yeadon_computes)
            .collect();
        let soma = MassProperties::combine(&soma).unwrap();
        let peer_seg = if labels.iter().any(|l| is_foot(l)) {
            // Turn yeadon's feet: rebuild the segment from its solids in R.
            diff.check(
                &format!("segment {seg} mass"),
                soma.mass,
                ps["mass"].as_f64().unwrap(),
                soma.mass,
            );
            let parts: Vec<MassProperties> = peer_solids
                .iter()
                .filter(|s| s["segment"] == seg)
                .map(|s| in_r(s, turn_of(s["label"].as_str().unwrap())))
                .collect();
            MassProperties::combine(&parts).unwrap()
        } else {
            in_r(ps, None)
        };
        diff.props(&format!("segment {seg}"), &soma, &none, &peer_seg, length);
    }
    let mut whole_com = f64::NAN;
    let mut whole_inertia = f64::NAN;
    if symmetric {
        // The whole body: yeadon's own, with its feet turned as soma's.
        let total = peer["whole"]["mass"].as_f64().unwrap();
        let model = WholeBody::reference(&y.model).unwrap().properties;
        diff.check("whole mass", model.mass, total, total);
        let turned: Vec<MassProperties> = peer_solids
            .iter()
            .map(|s| in_r(s, turn_of(s["label"].as_str().unwrap())))
            .collect();
        let turned = MassProperties::combine(&turned).unwrap();
        let untouched: Vec<MassProperties> = peer_solids.iter().map(|s| in_r(s, None)).collect();
        let untouched = MassProperties::combine(&untouched).unwrap();
        let direct = in_r(&peer["whole"], None);
        diff.props(
            "yeadon's whole body from its solids",
            &untouched,
            &none,
            &direct,
            length,
        );
        let soma: Vec<MassProperties> = y.solids.iter().map(as_yeadon_computes).collect();
        let soma = MassProperties::combine(&soma).unwrap();
        diff.props("whole body", &soma, &none, &turned, length);
        whole_com = (model.mass_center - turned.mass_center).norm();
        let d = model.inertia_about_mass_center.matrix - turned.inertia_about_mass_center.matrix;
        whole_inertia = d.abs().max() / turned.inertia_about_mass_center.matrix.abs().max();
    }
    let whole = if symmetric {
        format!(
            "mass centre {:.2} mm, inertia {:.2} %",
            1000.0 * whole_com,
            100.0 * whole_inertia
        )
    } else {
        "not compared (yeadon's right arm as measured)".to_string()
    };
    eprintln!(
        "  worst relative difference {:.2e} ({}); accounted: yeadon's extra width-axis moment up to {:.1} % of a solid's largest moment, cone mass centres moved up to {:.2} mm; whole body soma - yeadon (feet turned): {whole}",
        diff.worst, diff.what, 100.0 * extra, 1000.0 * mirror
    );
    Measured {
        worst: diff.worst,
        extra,
        mirror,
        whole_com,
        whole_inertia,
    }
}

#[test]
fn yeadon_package_agrees() {
    let Some(py) = peer_python("yeadon", "the yeadon package") else {
        return;
    };
    let example =
        std::fs::read_to_string(root().join("examples/measurements/example-male.toml")).unwrap();
    let cases = [
        ("as-measured", example.clone(), false),
        (
            "symmetric",
            example.replace("# symmetric = true", "symmetric = true"),
            true,
        ),
        (
            "chandler-75kg",
            example
                .replace("# symmetric = true", "symmetric = true")
                .replace("density = \"dempster\"", "density = \"chandler\"")
                .replace("# mass = 70.0", "mass = 75.0"),
            true,
        ),
        (
            "clauser-mm",
            {
                // The same body in mm, Clauser's densities.
                let mut s = String::new();
                for line in example
                    .replace("# symmetric = true", "symmetric = true")
                    .replace("density = \"dempster\"", "density = \"clauser\"")
                    .replace("units = \"cm\"", "units = \"mm\"")
                    .lines()
                {
                    match line.split_once(" = ") {
                        Some((k, v)) if k.starts_with('L') => {
                            let x: f64 = v.split('#').next().unwrap().trim().parse().unwrap();
                            s.push_str(&format!("{k} = {}\n", x * 10.0));
                        }
                        _ => {
                            s.push_str(line);
                            s.push('\n');
                        }
                    }
                }
                s
            },
            true,
        ),
    ];
    for (tag, text, symmetric) in cases {
        eprintln!("case {tag}:");
        let m = parse_measurements(&text, MeasurementSyntax::Toml, Some(tag)).unwrap();
        let y = yeadon_model(&m).unwrap();
        let peer = run_peer(&py, &text, tag);
        assert_eq!(peer["yeadon"], "2.0.1");
        let r = compare(&y, &peer, symmetric);
        assert!(
            r.worst < 1e-12,
            "{tag}: worst relative difference {:e}",
            r.worst
        );
        // The accounted differences are real (the test would see them missing).
        assert!(
            r.extra > 1e-3 && r.mirror > 1e-4,
            "{tag}: {} {}",
            r.extra,
            r.mirror
        );
        if symmetric {
            assert!(r.whole_com > 1e-4 && r.whole_inertia > 1e-4);
        }
    }
}
