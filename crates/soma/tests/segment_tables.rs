//! Published segment tables (de Leva 1996, Dumas et al. 2007) and scaled Huston models: the
//! data's own checks, the generated models' geometry, and agreement of the whole-body totals
//! with Huston's 50th percentile models within the spread between the two tables.

use soma::anthropometry::scaling::{reference_landmark, reference_stature, sole_height, Subject};
use soma::anthropometry::tables::{generate, load_table, Sex, TableKind};
use soma::model::Model;
use soma::whole_body::WholeBody;

/// Whole-body totals in the standing reference configuration, normalised: mass (kg), mass
/// centre height above the sole / stature, and the central moments / (mass x stature^2).
fn totals(m: &Model) -> [f64; 5] {
    let h = reference_stature(m).unwrap();
    let w = WholeBody::reference(m).unwrap();
    let g = w.properties.mass_center;
    let i = w.properties.inertia_about_mass_center.matrix;
    let k = w.properties.mass * h * h;
    [
        w.properties.mass,
        (g.z - sole_height(m).unwrap()) / h,
        i[(0, 0)] / k,
        i[(1, 1)] / k,
        i[(2, 2)] / k,
    ]
}

fn huston(sex: Sex) -> Model {
    soma::anthropometry::load_builtin(soma::anthropometry::tables::huston_builtin(sex)).unwrap()
}

#[test]
fn mass_fractions_sum_to_one() {
    for kind in [TableKind::DeLeva, TableKind::Dumas] {
        let t = load_table(kind).unwrap();
        for sex in [Sex::Male, Sex::Female] {
            let n = t
                .segments
                .iter()
                .filter(|s| s.row(sex).mass.is_some())
                .count() as f64;
            // Each printed fraction is rounded to half a unit of its last digit.
            let half = if kind == TableKind::DeLeva {
                0.005
            } else {
                0.05
            };
            let sum = t.mass_sum(sex);
            assert!(
                (sum - 100.0).abs() <= 2.0 * n * half,
                "{kind:?} {sex}: {sum}"
            );
            // And the generated model's masses sum to the body mass.
            let g = generate(
                kind,
                sex,
                Subject {
                    stature: 1.7,
                    mass: 70.0,
                },
            )
            .unwrap();
            assert!((g.model.total_mass() - 70.0).abs() < 1e-9);
        }
    }
}

/// Every body's mass centre lies within the span of its own points (its origin, its children's
/// origins, its landmarks) along its long axis (x for the feet, z otherwise).
#[test]
fn mass_centres_inside_segments() {
    for kind in [TableKind::DeLeva, TableKind::Dumas, TableKind::Huston] {
        for sex in [Sex::Male, Sex::Female] {
            let m = generate(
                kind,
                sex,
                Subject {
                    stature: 1.75,
                    mass: 70.0,
                },
            )
            .unwrap()
            .model;
            for b in m.bodies() {
                let mut pts = vec![nalgebra::Vector3::zeros()];
                pts.extend(
                    m.bodies()
                        .iter()
                        .filter(|c| c.lower == b.number)
                        .map(|c| c.p_OjOk_J),
                );
                pts.extend(
                    m.landmarks()
                        .iter()
                        .filter(|l| l.body == b.number)
                        .map(|l| l.p_OkP_K),
                );
                let foot = b.name.contains("foot");
                let axis = |v: &nalgebra::Vector3<f64>| if foot { v.x } else { v.z };
                let lo = pts.iter().map(axis).fold(f64::INFINITY, f64::min);
                let hi = pts.iter().map(axis).fold(f64::NEG_INFINITY, f64::max);
                let g = axis(&b.p_OkGk_K);
                assert!(
                    lo < g && g < hi,
                    "{kind:?} {sex} body {} ({}): {g} not in ({lo}, {hi})",
                    b.number,
                    b.name
                );
                if foot {
                    let sole = m.landmark("left_heel").unwrap().p_OkP_K.z;
                    assert!(sole < b.p_OkGk_K.z && b.p_OkGk_K.z < 0.0);
                }
            }
        }
    }
}

#[test]
fn generated_models_have_the_stature_and_load_back() {
    for kind in [TableKind::DeLeva, TableKind::Dumas, TableKind::Huston] {
        for sex in [Sex::Male, Sex::Female] {
            let s = Subject {
                stature: 1.80,
                mass: 80.0,
            };
            let g = generate(kind, sex, s).unwrap();
            assert!((reference_stature(&g.model).unwrap() - 1.80).abs() < 1e-9);
            let head = reference_landmark(&g.model, "head_top").unwrap();
            assert!(head.y.abs() < 1e-12);
            let text = soma::anthropometry::tables::generated_toml(&g);
            let back =
                soma::io::model_file::parse_model(&text, soma::io::model_file::Syntax::Toml, None)
                    .unwrap_or_else(|e| panic!("{kind:?} {sex}: {e}"));
            assert_eq!(back.len(), 17);
            assert!((back.total_mass() - 80.0).abs() < 1e-9);
            let w = WholeBody::reference(&back).unwrap();
            // Tables: left-right symmetric, the mass centre is on the mid-sagittal plane (the
            // printed Huston data are not quite symmetric).
            if kind != TableKind::Huston {
                assert!(w.properties.mass_center.y.abs() < 1e-12, "{kind:?} {sex}");
            }
            // Same names and joints as Huston's model: poses carry over.
            for (a, b) in back.bodies().iter().zip(huston(sex).bodies()) {
                assert_eq!(
                    (a.name.as_str(), a.joint.as_str()),
                    (b.name.as_str(), b.joint.as_str())
                );
            }
        }
    }
}

#[test]
fn mean_subjects_are_inside_the_fitted_ranges() {
    for (sex, h, m) in [(Sex::Male, 1.741, 73.0), (Sex::Female, 1.735, 61.9)] {
        let g = generate(
            TableKind::DeLeva,
            sex,
            Subject {
                stature: h,
                mass: m,
            },
        )
        .unwrap();
        assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    }
    // Huston's 80.42 kg male at its own stature: inside both tables' ranges.
    let hm = huston(Sex::Male);
    let s = Subject {
        stature: reference_stature(&hm).unwrap(),
        mass: hm.total_mass(),
    };
    for kind in [TableKind::DeLeva, TableKind::Dumas, TableKind::Huston] {
        assert!(generate(kind, Sex::Male, s).unwrap().warnings.is_empty());
    }
    let g = generate(
        TableKind::DeLeva,
        Sex::Male,
        Subject {
            stature: 2.05,
            mass: 120.0,
        },
    )
    .unwrap();
    let w: Vec<String> = g.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 2);
    assert!(w[0].starts_with("stature 2.05 m is outside the range the 'deleva' male data were fitted on (1.59 to 1.9 m"), "{}", w[0]);
}

/// The 50th percentile: de Leva and Dumas at Huston's own stature and mass, against Huston's
/// model. Normalised totals (see `totals`) do not depend on the subject's size for any of the
/// three, so this is the comparison at every size.
///
/// The spread is |de Leva - Dumas| (relative to de Leva in brackets). Measured (male / female):
/// - mass centre height / stature: 0.5638 vs 0.5671 (spread 0.0033, 0.6 %) / 0.5553 vs 0.5601 (0.0047, 0.9 %)
/// - I_xx / (m H^2): 0.05414 vs 0.05207 (0.0021, 3.8 %) / 0.05357 vs 0.05004 (0.0035, 6.6 %)
/// - I_yy / (m H^2): 0.05144 vs 0.05028 (0.0012, 2.3 %) / 0.05116 vs 0.04826 (0.0029, 5.7 %)
/// - I_zz / (m H^2): 0.004067 vs 0.004608 (0.00054, 13 %) / 0.003671 vs 0.004924 (0.00125, 34 %)
///
/// Huston (male / female): 0.5800 / 0.5553; 0.05423 / 0.05477; 0.05186 / 0.05256; 0.003801 /
/// 0.004275. Every one lies within one spread of the interval between the two tables except the
/// male mass-centre height, 0.0129 above de Leva (3.9 spreads). About half of that is Huston's
/// estimated sole: the built-in heel landmarks put the sole 0.055 H below the ankle, where
/// Winter's 0.039 H (used for the tables) would lower the whole-body fraction to 0.573.
#[test]
fn totals_agree_with_huston_within_the_tables_spread() {
    for sex in [Sex::Male, Sex::Female] {
        let hm = huston(sex);
        let s = Subject {
            stature: reference_stature(&hm).unwrap(),
            mass: hm.total_mass(),
        };
        let a = totals(&generate(TableKind::DeLeva, sex, s).unwrap().model);
        let b = totals(&generate(TableKind::Dumas, sex, s).unwrap().model);
        let c = totals(&generate(TableKind::Huston, sex, s).unwrap().model);
        let h = totals(&hm);
        for i in 0..5 {
            // The scaled Huston model at its own size is the built-in.
            assert!((c[i] - h[i]).abs() <= 1e-12 * h[i].abs().max(1.0));
        }
        assert!((a[0] - s.mass).abs() < 1e-9 && (b[0] - s.mass).abs() < 1e-9);
        let names = [
            "",
            "mass-centre height / stature",
            "Ixx/(mH^2)",
            "Iyy/(mH^2)",
            "Izz/(mH^2)",
        ];
        for i in 1..5 {
            let spread = (a[i] - b[i]).abs();
            let (lo, hi) = (a[i].min(b[i]) - spread, a[i].max(b[i]) + spread);
            let inside = lo <= h[i] && h[i] <= hi;
            if sex == Sex::Male && i == 1 {
                // The documented exception (see above): Huston's male mass centre is high.
                assert!(!inside && h[i] - a[i].max(b[i]) < 0.015, "{}", h[i]);
                continue;
            }
            assert!(
                inside,
                "{sex} {}: huston {} not in [{lo}, {hi}] (tables {} {})",
                names[i], h[i], a[i], b[i]
            );
            // The spread itself: the tables agree to 1 % in the height, 7 % in the transverse
            // moments and 35 % in the longitudinal one.
            let bound = [0.0, 0.01, 0.07, 0.07, 0.35][i];
            assert!(
                spread / a[i] < bound,
                "{sex} {}: {}",
                names[i],
                spread / a[i]
            );
        }
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let e = |h: f64, m: f64| {
        generate(
            TableKind::DeLeva,
            Sex::Male,
            Subject {
                stature: h,
                mass: m,
            },
        )
        .unwrap_err()
        .to_string()
    };
    assert_eq!(
        e(-1.8, 80.0),
        "stature -1.8 is not a positive finite number"
    );
    assert_eq!(e(1.8, 0.0), "mass 0 is not a positive finite number");
    assert!(e(3.5, 80.0).contains("not a possible human stature"));
    assert!(e(1.8, 1.0).contains("not a possible human mass (soma accepts 2 to 650 kg)"));
    assert!("x"
        .parse::<TableKind>()
        .unwrap_err()
        .to_string()
        .contains("known: deleva, dumas, huston"));
}
