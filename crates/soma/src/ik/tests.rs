use super::*;
use crate::io::model_file::load_builtin;
use crate::kinematics::{update_positions, Data};

/// Three markers on every body but the hands (10 cm from the origin in three directions,
/// plus an offset along the segment), weight 1.
fn test_set(model: &Model) -> MarkerSet {
    let mut markers = vec![];
    for b in model.bodies() {
        if b.name.contains("hand") {
            continue;
        }
        let along = b.p_OkGk_K;
        for (j, d) in [
            Vector3::new(0.08, 0.0, 0.0),
            Vector3::new(0.0, 0.07, 0.0),
            Vector3::new(-0.05, -0.06, 0.0),
        ]
        .iter()
        .enumerate()
        {
            markers.push(MarkerDef {
                name: format!("b{}m{j}", b.number),
                aliases: vec![],
                body: b.number,
                p_OkM_K: along * (0.5 + 0.5 * j as f64) + d,
                weight: 1.0,
                note: None,
            });
        }
    }
    MarkerSet {
        name: "test".into(),
        description: String::new(),
        lab_axes: None,
        markers,
    }
}

/// A known motion: a walk-like swing of every joint and a drifting root, 1 s at 50 Hz.
fn known_motion(model: &Model) -> Motion {
    let mut time_s = vec![];
    let mut frames = vec![];
    for f in 0..50 {
        let t = f as f64 / 50.0;
        let mut q = vec![0.0; 3 + 3 * model.len()];
        q[0] = 1.2 * t;
        q[1] = 0.1 * t;
        q[2] = 1.0 + 0.02 * (6.0 * t).sin();
        for k in 0..model.len() {
            let w = 2.0 + 0.3 * k as f64;
            q[3 + 3 * k] = 0.15 * (w * t + k as f64).sin();
            q[4 + 3 * k] = 0.5 * (w * t).sin();
            q[5 + 3 * k] = 0.2 * (w * t + 1.0).cos();
        }
        time_s.push(t);
        frames.push(Configuration::from_coordinates(model, &q).unwrap());
    }
    Motion {
        source: "known".into(),
        time_s,
        frames,
    }
}

/// The set's markers of a motion (forward kinematics), in OpenSim's axes (the TRC default),
/// with deterministic noise of amplitude `noise` m per component and the gaps `gap(f, i)`.
fn synthetic_markers(
    model: &Model,
    set: &MarkerSet,
    motion: &Motion,
    noise: f64,
    gap: impl Fn(usize, usize) -> bool,
) -> Markers {
    let a_inv = LabAxes::OPENSIM.to_soma().transpose();
    let mut data = Data::new(model);
    let mut positions = vec![];
    let mut seed: u64 = 12345;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for (f, c) in motion.frames.iter().enumerate() {
        update_positions(model, c, &mut data).unwrap();
        let row = set
            .markers
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let k = m.body - 1;
                let p = data.p_OOk_0[k] + data.S_0K[k] * m.p_OkM_K;
                let p = p + Vector3::new(rnd(), rnd(), rnd()) * noise;
                (!gap(f, i)).then(|| a_inv * p)
            })
            .collect();
        positions.push(row);
    }
    Markers {
        file: "synthetic.trc".into(),
        labels: set.markers.iter().map(|m| m.name.clone()).collect(),
        rate_hz: 50.0,
        units: "m".into(),
        first_frame: 1,
        start_time_s: 0.0,
        positions,
    }
}

/// The angle of the rotation between two orientations, rad.
fn angle_between(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    jacobian::rotation_vector(&(a.transpose() * b)).norm()
}

#[test]
fn recovers_a_known_motion_exactly_without_noise() {
    let model = load_builtin("huston-male-50").unwrap();
    let set = test_set(&model);
    let truth = known_motion(&model);
    let markers = synthetic_markers(&model, &set, &truth, 0.0, |_, _| false);
    let opts = IkOptions {
        prior_weight: 0.0,
        ..IkOptions::default()
    };
    let r = solve(&model, &set, &markers, &opts).unwrap();
    assert_eq!(r.motion.frames.len(), 50);
    r.motion.validate(&model).unwrap();
    let mut worst: f64 = 0.0;
    for (c, t) in r.motion.frames.iter().zip(&truth.frames) {
        assert!((c.p_OO1_0 - t.p_OO1_0).norm() < 1e-7);
        for (k, (s, st)) in c.S_JK.iter().zip(&t.S_JK).enumerate() {
            let b = model.body(k + 1).unwrap();
            if !b.name.contains("hand") {
                worst = worst.max(angle_between(s, st));
            }
        }
    }
    assert!(worst < 1e-6, "worst joint error {worst} rad");
    for f in &r.frames {
        assert!(f.error.unwrap().rms_m < 1e-8, "{f:?}");
    }
}

#[test]
fn recovers_a_known_motion_with_noise_and_gaps() {
    let model = load_builtin("huston-male-50").unwrap();
    let set = test_set(&model);
    let truth = known_motion(&model);
    // 2 mm noise per component; every 7th marker missing in a frame, by a rotating pattern;
    // frame 20 with no marker at all.
    let markers = synthetic_markers(&model, &set, &truth, 0.002, |f, i| {
        f == 20 || (f + i) % 7 == 0
    });
    let r = solve(&model, &set, &markers, &IkOptions::default()).unwrap();
    assert_eq!(r.frames[20].markers_used, 0);
    assert!(r.frames[20].error.is_none());
    assert_eq!(r.motion.frames[20], r.motion.frames[19]);
    assert!(
        r.warnings.iter().any(|w| w.contains("1 frame(s)")),
        "{:?}",
        r.warnings
    );
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    let mut n = 0;
    for (f, (c, t)) in r.motion.frames.iter().zip(&truth.frames).enumerate() {
        if f == 20 {
            continue;
        }
        for (k, (s, st)) in c.S_JK.iter().zip(&t.S_JK).enumerate() {
            if model.body(k + 1).unwrap().name.contains("hand") {
                continue;
            }
            let e = angle_between(s, st);
            worst = worst.max(e);
            sum += e;
            n += 1;
        }
        let e = r.frames[f].error.unwrap();
        assert!(e.rms_m < 0.004, "frame {f}: {e:?}");
    }
    let mean = sum / n as f64;
    // Measured: mean 0.96°, worst 2.9° (markers 7 to 12 cm from the joint, 2 mm noise).
    assert!(mean.to_degrees() < 1.5, "mean {}°", mean.to_degrees());
    assert!(worst.to_degrees() < 6.0, "worst {}°", worst.to_degrees());
}

#[test]
fn a_file_without_any_set_marker_is_an_error() {
    let model = load_builtin("huston-male-50").unwrap();
    let set = test_set(&model);
    let truth = known_motion(&model);
    let mut markers = synthetic_markers(&model, &set, &truth, 0.0, |_, _| false);
    for l in markers.labels.iter_mut() {
        l.push_str("_other");
    }
    let e = solve(&model, &set, &markers, &IkOptions::default()).unwrap_err();
    assert!(matches!(e, IkError::NoMarkers { .. }), "{e}");
    let markers = synthetic_markers(&model, &set, &truth, 0.0, |_, _| true);
    let r = solve(&model, &set, &markers, &IkOptions::default()).unwrap();
    assert!(r.frames.iter().all(|f| f.error.is_none()));
    let opts = IkOptions {
        start_s: Some(5.0),
        ..IkOptions::default()
    };
    assert!(matches!(
        solve(&model, &set, &markers, &opts),
        Err(IkError::NoFrames { .. })
    ));
}
