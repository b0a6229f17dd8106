//! The built-in models against the printed tables (data/source/*.csv, copies of the shared data).

use super::*;
use crate::units::{FOOT, POUND, SLUG};

struct Row {
    number: usize,
    name: String,
    parent: usize,
    weight_lb: f64,
    mass_slug: f64,
    mass_kg: f64,
    origin: [f64; 3],
    com: [f64; 3],
    inertia: [f64; 3],
}

fn rows(text: &str) -> Vec<Row> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("body,") && !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |i: usize| c[i].trim().parse::<f64>().unwrap();
            Row {
                number: c[0].parse().unwrap(),
                name: c[1].to_string(),
                parent: c[2].parse().unwrap(),
                weight_lb: f(3),
                mass_slug: f(4),
                mass_kg: f(5),
                origin: [f(6), f(7), f(8)],
                com: [f(9), f(10), f(11)],
                inertia: [f(12), f(13), f(14)],
            }
        })
        .collect()
}

const MALE_CSV: &str = include_str!("../../../../data/source/huston17_male50.csv");
const FEMALE_CSV: &str = include_str!("../../../../data/source/huston17_female50.csv");

fn check_against_table(name: &str, csv: &str, corrected: &[(usize, usize, f64)]) {
    let m = load_builtin(name).unwrap();
    let rows = rows(csv);
    assert_eq!(m.len(), 17);
    assert_eq!(rows.len(), 17);
    let slug_ft2 = SLUG * FOOT * FOOT;
    for (b, r) in m.bodies().iter().zip(&rows) {
        assert_eq!(b.number, r.number);
        assert_eq!(b.name, r.name);
        assert_eq!(b.lower, r.parent);
        // Exact SI conversions of the printed values.
        assert_eq!(b.mass, r.mass_kg, "body {}", b.number);
        for i in 0..3 {
            assert_eq!(
                b.p_OjOk_J[i],
                r.origin[i] * FOOT,
                "body {} origin",
                b.number
            );
            assert_eq!(b.p_OkGk_K[i], r.com[i] * FOOT, "body {} com", b.number);
            let printed = corrected
                .iter()
                .find(|(k, axis, _)| *k == b.number && *axis == i)
                .map(|c| c.2)
                .unwrap_or(r.inertia[i]);
            assert_eq!(
                b.I_Gk_K.matrix[(i, i)],
                printed * slug_ft2,
                "body {} I{i}{i}",
                b.number
            );
        }
        // Back in US units, the printed values are reproduced to their printed digits.
        let mut off_diag = b.I_Gk_K.matrix;
        off_diag.fill_diagonal(0.0);
        assert_eq!(off_diag.abs().max(), 0.0);
        assert!(
            (b.mass / POUND - r.weight_lb).abs() <= 0.005 / POUND + 1e-9,
            "body {} lb",
            b.number
        );
        let printed = b.printed.iter().find(|(k, _)| k == "mass_slug").unwrap().1;
        assert_eq!(printed, r.mass_slug);
    }
}

#[test]
fn builtin_models_match_printed_tables() {
    check_against_table("huston-male-50", MALE_CSV, &[]);
    // Female lumbar Izz: printed 0.534, impossible; the model uses 0.0534 (erratum).
    check_against_table("huston-female-50", FEMALE_CSV, &[(2, 2, 0.0534)]);
}

#[test]
fn printed_totals() {
    let male = load_builtin("huston-male-50").unwrap();
    let female = load_builtin("huston-female-50").unwrap();
    // Table 10.4: 80.42 kg, 177.32 lb, 5.51 slug.
    assert!(
        (male.total_mass() - 80.42).abs() < 1e-9,
        "{}",
        male.total_mass()
    );
    assert!((male.total_mass() / SLUG - 5.51).abs() < 0.005);
    let lb: f64 = rows(MALE_CSV).iter().map(|r| r.weight_lb).sum();
    assert!((lb - 177.32).abs() < 1e-9, "{lb}");
    // The kg column is the lb column rounded to 10 g: 17 roundings of at most 5 g.
    assert!((male.total_mass() / POUND - 177.32).abs() < 17.0 * 0.005 / POUND);
    // Table 10.8: 59.84 kg, 131.9 lb, 4.0956 slug.
    assert!(
        (female.total_mass() - 59.84).abs() < 1e-9,
        "{}",
        female.total_mass()
    );
    let lb: f64 = rows(FEMALE_CSV).iter().map(|r| r.weight_lb).sum();
    assert!((lb - 131.9).abs() < 0.05, "{lb}");
    assert!((female.total_mass() / SLUG - 4.0956).abs() < 0.005);
}

#[test]
fn every_erratum_is_recorded() {
    let female = load_builtin("huston-female-50").unwrap();
    let e = female
        .errata()
        .iter()
        .find(|e| e.body == Some(2) && e.cell == "Izz")
        .unwrap();
    assert_eq!(e.decision, "corrected");
    assert_eq!(e.printed, Some(0.534));
    assert_eq!(e.used, Some(0.0534));
    // The hands and feet are accepted with triangle-inequality warnings (within rounding).
    let warned: Vec<usize> = female.warnings().iter().map(|w| w.body).collect();
    assert_eq!(warned, vec![6, 11, 14, 17]);
    let male = load_builtin("huston-male-50").unwrap();
    assert!(male.warnings().is_empty(), "{:?}", male.warnings());
    assert!(male
        .errata()
        .iter()
        .any(|e| e.body == Some(11) && e.cell == "I13"));
}

#[test]
fn printed_female_lumbar_is_rejected() {
    // The value as printed would make the model impossible: the parser says so.
    let text = BUILTINS[1].text.replace(
        "inertia = [0.0546, 0.0334, 0.0534]",
        "inertia = [0.0546, 0.0334, 0.534]",
    );
    let e = crate::io::model_file::parse_model(&text, Syntax::Toml, Some("f.toml")).unwrap_err();
    assert_eq!(e.body, Some(2));
    assert!(e.to_string().contains("triangle inequality"), "{e}");
}
