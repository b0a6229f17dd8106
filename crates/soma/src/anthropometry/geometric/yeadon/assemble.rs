//! Yeadon's 40 solids assembled into soma's 17 bodies: each body's combined mass properties,
//! the body origins and landmarks of the reference posture, and the model's provenance.

use super::{leak, PlacedSolid, YeadonModel, CITATION};
use crate::anthropometry::geometric::Stadium;
use crate::anthropometry::geometric::{MeasurementError, MeasurementRule, Measurements};
use crate::anthropometry::scaling::HEAD_TOP;
use crate::inertia::MassProperties;
use crate::model::{Body, Landmark, Model, ModelInfo, Provenance};
use nalgebra::Vector3;

pub(super) fn assemble(
    m: &Measurements,
    given: &Measurements,
    solids: Vec<PlacedSolid>,
    scale: f64,
    zs: &[f64; 9],
    shoulder_y: f64,
    hip_y: f64,
) -> Result<YeadonModel, MeasurementError> {
    let template =
        crate::anthropometry::load_builtin("huston-male-50").expect("the built-in model loads");
    let g = |n: &str| m.get(n);
    let origin = body_origins(&g, zs, shoulder_y, hip_y);
    let bodies = yeadon_bodies(m, &template, &solids, &origin)?;
    let (landmarks, sole) = yeadon_landmarks(m, zs, &origin)?;
    let info = yeadon_info(m, given, scale, &bodies, landmarks, zs[8] - sole);
    let model = Model::new(info, bodies).map_err(|e| model_error(m, MeasurementRule::Model(e)))?;
    Ok(YeadonModel {
        model,
        solids,
        density_scale: scale,
    })
}

/// The origins in R of bodies 1..=17 (index k; the reference posture, every body frame parallel
/// to R), m: torso levels on the Z axis, shoulders at (0, ±shoulder_y, Ls4), hips at
/// (0, ±hip_y, 0), the limb joints below them.
fn body_origins(
    g: &dyn Fn(&str) -> f64,
    zs: &[f64; 9],
    shoulder_y: f64,
    hip_y: f64,
) -> [Vector3<f64>; 18] {
    let z = |h: f64| Vector3::new(0.0, 0.0, h);
    // Body origins in R (reference posture; every body frame parallel to R).
    let mut origin = [Vector3::zeros(); 18];
    origin[1] = Vector3::zeros();
    origin[2] = z(zs[1]);
    origin[3] = z(zs[2]);
    origin[7] = z(zs[5]);
    origin[8] = z(zs[6]);
    for (side, (p, k)) in [("La", 4), ("Lb", 9)].into_iter().enumerate() {
        let y = if side == 0 { shoulder_y } else { -shoulder_y };
        origin[k] = Vector3::new(0.0, y, zs[4]);
        origin[k + 1] = origin[k] - z(g(&format!("{p}2L")));
        origin[k + 2] = origin[k] - z(g(&format!("{p}4L")));
    }
    for (side, (p, k)) in [("Lj", 15), ("Lk", 12)].into_iter().enumerate() {
        let y = if side == 0 { hip_y } else { -hip_y };
        origin[k] = Vector3::new(0.0, y, 0.0);
        origin[k + 1] = origin[k] - z(g(&format!("{p}3L")));
        origin[k + 2] = origin[k] - z(g(&format!("{p}5L")));
    }
    origin
}

/// The 17 bodies: each the combined mass properties of its solids, named and connected as the
/// built-in `template`.
fn yeadon_bodies(
    m: &Measurements,
    template: &Model,
    solids: &[PlacedSolid],
    origin: &[Vector3<f64>; 18],
) -> Result<Vec<Body>, MeasurementError> {
    let mut bodies = Vec::with_capacity(17);
    for k in 1..=17 {
        let t = template.body(k).expect("17 bodies");
        let parts: Vec<MassProperties> = solids
            .iter()
            .filter(|s| s.body == k)
            .map(|s| s.properties)
            .collect();
        let labels: Vec<&str> = solids
            .iter()
            .filter(|s| s.body == k)
            .map(|s| s.label)
            .collect();
        let whole = MassProperties::combine(&parts)
            .map_err(|source| model_error(m, MeasurementRule::Combine { body: k, source }))?;
        bodies.push(Body {
            number: k,
            name: t.name.clone(),
            lower: t.lower,
            p_OjOk_J: if t.lower == 0 {
                origin[k]
            } else {
                origin[k] - origin[t.lower]
            },
            mass: whole.mass,
            p_OkGk_K: whole.mass_center - origin[k],
            I_Gk_K: whole.inertia_about_mass_center,
            source: Some(format!("Yeadon (1990) solids {}", labels.join(", "))),
            printed: vec![],
            joint: t.joint.clone(),
        });
    }
    Ok(bodies)
}

/// The landmarks (head top, fingertips, heels, toes) and the lowest point of the soles (the
/// height in R of the lower heel, m).
fn yeadon_landmarks(
    m: &Measurements,
    zs: &[f64; 9],
    origin: &[Vector3<f64>; 18],
) -> Result<(Vec<Landmark>, f64), MeasurementError> {
    let g = |n: &str| m.get(n);
    let z = |h: f64| Vector3::new(0.0, 0.0, h);
    let lm = |name: &str, body: usize, p: Vector3<f64>, note: &str| Landmark {
        name: name.to_string(),
        body,
        p_OkP_K: p,
        note: Some(note.to_string()),
    };
    let mut landmarks = vec![lm(
        HEAD_TOP,
        8,
        z(zs[8] - zs[6]),
        "vertex: the top of Yeadon's semi-ellipsoid (Ls8)",
    )];
    for (side, (p, k)) in [("left", ("La", 6)), ("right", ("Lb", 11))] {
        landmarks.push(lm(
            &format!("{side}_fingertip"),
            k,
            z(-g(&format!("{p}7L"))),
            "fingernail level La7/Lb7 on the hand's axis",
        ));
    }
    let mut sole = 0.0f64;
    for (side, (p, k)) in [("right", ("Lk", 14)), ("left", ("Lj", 17))] {
        let heel = Stadium::from_perimeter_width(g(&format!("{p}6p")), g(&format!("{p}6d")))
            .map_err(|e| m.error(leak(format!("{p}6p")), MeasurementRule::Stadium(e)))?;
        let toe = Stadium::from_perimeter_width(g(&format!("{p}9p")), g(&format!("{p}9w")))
            .map_err(|e| m.error(leak(format!("{p}9p")), MeasurementRule::Stadium(e)))?;
        let heel_p = Vector3::new(g(&format!("{p}6L")), 0.0, -heel.width() / 2.0);
        sole = sole.min(origin[k].z + heel_p.z);
        landmarks.push(lm(
            &format!("{side}_heel"),
            k,
            heel_p,
            "underside of the heel stadium (Lj6/Lk6), the foot turned forward",
        ));
        landmarks.push(lm(
            &format!("{side}_toe"),
            k,
            Vector3::new(g(&format!("{p}9L")), 0.0, -toe.radius),
            "underside of the toenail level (Lj9/Lk9), the foot turned forward",
        ));
    }
    Ok((landmarks, sole))
}

/// The model's name, description and provenance; `stature` is vertex to heel, m.
fn yeadon_info(
    m: &Measurements,
    given: &Measurements,
    scale: f64,
    bodies: &[Body],
    landmarks: Vec<Landmark>,
    stature: f64,
) -> ModelInfo {
    let name = given.name.clone().unwrap_or_else(|| "yeadon".to_string());
    let notes = [
        format!("Yeadon's 40 solids (39 stadium solids and a semi-ellipsoid) from {} measurements{}", crate::anthropometry::geometric::NAMES.len(), m.file.as_ref().map(|f| format!(" in {f}")).unwrap_or_default()),
        format!("densities: the {} set of Yeadon (1990), as in the yeadon package 2.0.1{}", m.density, if given.mass.is_some() { format!(", times {scale:.6} to give the measured mass {:.3} kg", given.mass.unwrap_or_default()) } else { String::new() }),
        if m.symmetric { "left and right limb measurements averaged".to_string() } else { "left and right limbs as measured".to_string() },
        "bodies: pelvis s0, lumbar s1, chest s2-s4, neck s5, head s6-s7, upper arms a0-a1/b0-b1, forearms a2-a3/b2-b3, hands a4-a6/b4-b6, thighs j0-j2/k0-k2, shanks j3-j4/k3-k4, feet j5-j8/k5-k8".to_string(),
        "joints: lumbar Ls1, thoracic Ls2, lower neck Ls5, upper neck Ls6, shoulders at Ls4 and +-w(Ls4)/2, hips at Ls0 and +-w(Ls0)/4, the limb joints at their levels; O1 at the centre of Ls0".to_string(),
        "the feet are Yeadon's toes-down feet turned forward about the ankle (docs/measurements.md)".to_string(),
        "I about a stadium's width axis uses the section moment 4 t r^3 / 3 (Yeadon's printed formula and the yeadon package have 4 r t^3 / 3)".to_string(),
    ];
    ModelInfo {
        name: name.clone(),
        description: format!(
            "Yeadon (1990) geometric model of {name} ({} density set), {:.1} kg, vertex to heel {:.3} m",
            m.density,
            bodies.iter().map(|b| b.mass).sum::<f64>(),
            stature
        ),
        provenance: Provenance {
            source: Some(CITATION.to_string()),
            tables: Some("95 anthropometric measurements (Fig. 1); densities (Table 1 of the yeadon package's sets: Dempster, Chandler, Clauser)".to_string()),
            pages: None,
            notes: Some(notes.join("; ")),
        },
        errata: vec![],
        tolerance: None,
        landmarks,
        root: Default::default(),
    }
}

fn model_error(m: &Measurements, rule: MeasurementRule) -> MeasurementError {
    MeasurementError::new(rule).in_file(m.file.as_deref())
}
