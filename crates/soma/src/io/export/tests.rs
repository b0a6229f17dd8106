use super::*;
use crate::anthropometry::load_builtin;

fn male() -> Model {
    load_builtin("huston-male-50").unwrap()
}

#[test]
fn format_names_round_trip() {
    for f in Format::ALL {
        assert_eq!(f.name().parse::<Format>().unwrap(), f);
        assert_eq!(f.to_string(), f.name());
    }
    assert_eq!("MuJoCo".parse::<Format>().unwrap(), Format::Mjcf);
    assert!("sdf".parse::<Format>().is_err());
}

#[test]
fn opensim_axes_are_a_rotation_taking_z_up_to_y_up() {
    let c = Format::Osim.axes();
    assert!((c * c.transpose() - Matrix3::identity()).norm() < 1e-15);
    assert!((c.determinant() - 1.0).abs() < 1e-15);
    assert_eq!(c * Vector3::z(), Vector3::y());
    assert_eq!(c * Vector3::x(), Vector3::x());
    assert_eq!(c * Vector3::y(), -Vector3::z());
}

#[test]
fn ids_are_xml_names() {
    assert_eq!(xml_id("lower torso (pelvis)"), "lower_torso_pelvis");
    assert_eq!(xml_id("3rd  finger"), "_3rd_finger");
    assert_eq!(xml_id("(()"), "unnamed");
    assert_eq!(xml_id("tête"), "t_te");
}

#[test]
fn numbers_read_back_exactly() {
    for x in [
        0.1,
        1.0 / 3.0,
        1e-300,
        -2.5e17,
        0.3375 * 0.3048,
        f64::MIN_POSITIVE,
    ] {
        assert_eq!(num(x).parse::<f64>().unwrap(), x);
        assert!(!num(x).contains('e'));
    }
    assert_eq!(num(-0.0), "0");
}

#[test]
fn comments_never_contain_a_double_dash() {
    let c = xml_comment("a -- b --- c-");
    assert!(!c.contains("--") && !c.ends_with('-'), "{c}");
}

#[test]
fn every_format_names_every_body_and_joint() {
    let m = male();
    for f in Format::ALL {
        let text = export(&m, f);
        for b in m.bodies() {
            assert!(text.contains(&xml_id(&b.name)), "{f}: {}", b.name);
            assert!(text.contains(&b.joint), "{f}: {}", b.joint);
        }
    }
}

#[test]
fn urdf_has_three_revolutes_per_spherical_joint_and_says_the_root_is_free() {
    let m = male();
    let t = export(&m, Format::Urdf);
    let n = m.len();
    assert_eq!(t.matches("type=\"revolute\"").count(), 3 * (n - 1));
    assert_eq!(t.matches("    <inertial>").count(), n);
    assert_eq!(t.matches("<link ").count(), n + 2 * (n - 1));
    assert!(t.contains("JointModelFreeFlyer"));
    assert!(t.contains("no spherical joint"));
}

#[test]
fn mjcf_has_a_freejoint_and_ball_joints() {
    let m = male();
    let t = export(&m, Format::Mjcf);
    assert_eq!(t.matches("<freejoint").count(), 1);
    assert_eq!(t.matches("type=\"ball\"").count(), m.len() - 1);
    assert_eq!(t.matches("<body ").count(), t.matches("</body>").count());
}

#[test]
fn osim_has_a_free_joint_and_ball_joints_in_y_up_axes() {
    let m = male();
    let t = export(&m, Format::Osim);
    assert_eq!(t.matches("<FreeJoint ").count(), 1);
    assert_eq!(t.matches("<BallJoint ").count(), m.len() - 1);
    assert_eq!(t.matches("<Coordinate ").count(), 3 * m.len() + 3);
    assert!(t.contains("<gravity>0 -9.80665 0</gravity>"));
    // The head is above the neck: soma's +Z origin offset appears as +Y.
    let head = m.find_body("head").unwrap();
    let c = Format::Osim.axes() * head.p_OjOk_J;
    assert!(t.contains(&format!("<translation>{}</translation>", vec3(&c))));
}

#[test]
fn biomod_segments_have_rotations_and_the_root_translations() {
    let m = male();
    let t = export(&m, Format::Biomod);
    assert_eq!(t.matches("\nsegment ").count(), m.len());
    assert_eq!(t.matches("endsegment").count(), m.len());
    assert_eq!(t.matches("\n    rotations xyz").count(), m.len());
    assert_eq!(t.matches("    translations xyz").count(), 1);
    assert_eq!(t.matches("    parent ").count(), m.len() - 1);
}

#[test]
fn export_is_deterministic() {
    let m = male();
    for f in Format::ALL {
        assert_eq!(export(&m, f), export(&m, f));
    }
}

fn pinned(m: &Model) -> Model {
    let info = crate::model::ModelInfo {
        name: "pinned".into(),
        root: crate::model::RootJoint::Pinned,
        tolerance: Some(crate::inertia::Tolerance::printed(1e-4)),
        ..Default::default()
    };
    Model::new(info, m.bodies().to_vec()).unwrap()
}

#[test]
fn a_pinned_root_is_a_spherical_joint_to_the_world() {
    let m = pinned(&male());
    let n = m.len();
    let u = export(&m, Format::Urdf);
    assert_eq!(u.matches("type=\"revolute\"").count(), 3 * n);
    assert!(u.contains("<link name=\"world\"/>"));
    let j = export(&m, Format::Mjcf);
    assert_eq!(j.matches("<freejoint").count(), 0);
    assert_eq!(j.matches("type=\"ball\"").count(), n);
    let o = export(&m, Format::Osim);
    assert_eq!(o.matches("<FreeJoint ").count(), 0);
    assert_eq!(o.matches("<BallJoint ").count(), n);
    assert_eq!(o.matches("<Coordinate ").count(), 3 * n);
    let b = export(&m, Format::Biomod);
    assert_eq!(b.matches("    translations xyz").count(), 0);
}

#[test]
fn strict_triangle_moves_principal_moments_least() {
    // Over the bound by 0.3: each moment moves by 0.1 (and a margin).
    let (i, d) = strict_triangle(&Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.3)));
    assert!((d.unwrap() - 0.3).abs() < 1e-15);
    assert!((i[(2, 2)] - 3.2).abs() < 1e-11 && (i[(0, 0)] - 1.1).abs() < 1e-11);
    assert!(i[(0, 0)] + i[(1, 1)] > i[(2, 2)]);
    // A valid inertia is left alone, exactly.
    let ok = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5));
    assert_eq!(strict_triangle(&ok), (ok, None));
    // A turned lamina: the eigenvalues after the change satisfy A + B > C.
    let r = crate::rotation::bryant_matrix(0.3, -0.2, 1.1);
    let lamina = r * Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)) * r.transpose();
    let (i, d) = strict_triangle(&lamina);
    assert!(d.is_some());
    let l = nalgebra::SymmetricEigen::new(i).eigenvalues;
    let (mx, sum) = (l.max(), l.sum());
    assert!(sum - mx > mx, "{l}");
    assert!((i - lamina).amax() < 1e-11);
}

#[test]
fn only_mjcf_adjusts_inertias_and_only_where_the_triangle_inequality_fails() {
    let f = load_builtin("huston-female-50").unwrap();
    let adj = inertia_adjustments(&f, Format::Mjcf);
    let bodies: Vec<usize> = adj.iter().map(|a| a.body).collect();
    assert_eq!(bodies.len(), 4, "{bodies:?}");
    for a in &adj {
        assert!(a.deficit > 0.0 && a.deficit < 2e-4, "{a:?}");
    }
    for fmt in [Format::Urdf, Format::Osim, Format::Biomod] {
        assert!(inertia_adjustments(&f, fmt).is_empty());
    }
    let t = export(&f, Format::Mjcf);
    assert_eq!(t.matches("A + B >= C; soma's miss it").count(), 4);
}
