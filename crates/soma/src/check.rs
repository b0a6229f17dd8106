//! Data-quality checks of a model: what a person should know before trusting its numbers.
//!
//! `check_model` reports, for every body it can judge:
//! - `inertia`: inertias accepted within the rounding of the data (e.g. a triangle inequality
//!   that fails by less than the printed digits);
//! - `left-right`: a left body that is not the mirror image (y → -y) of its right partner;
//! - `radius-of-gyration`: a limb segment whose radii of gyration, as a fraction of its length,
//!   are outside the published range by more than a factor of 1.4 (reference: de Leva 1996,
//!   Table 4, males and females);
//! - `printed-mass`: a printed mass (lb, slug) that disagrees with the mass the model uses by
//!   more than its rounding;
//! - `erratum`: every departure from the printed source that the model file documents, with the
//!   value the model uses;
//! - `totals`: the total mass, and the sum of the printed weights.

use crate::inertia::InertiaWarning;
use crate::model::{Body, Model};
use crate::units::{FOOT, POUND, SLUG};

/// How serious a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// For the record: a documented decision or a summary.
    Note,
    /// Suspect data the model still uses.
    Warning,
}

impl std::fmt::Display for Severity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Severity::Note => "note",
            Severity::Warning => "warning",
        })
    }
}

/// One finding of [`check_model`].
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// How serious.
    pub severity: Severity,
    /// The rule, e.g. `left-right`.
    pub rule: &'static str,
    /// The body, if the finding is about one.
    pub body: Option<usize>,
    /// What was found, with values in SI and the source's US units.
    pub message: String,
    /// What the model uses.
    pub uses: String,
}

/// Published radii of gyration, as fractions of segment length, about the two transverse axes
/// and the longitudinal axis: the range over de Leva (1996), Table 4, males and females.
struct Gyration {
    segment: &'static str,
    transverse: (f64, f64),
    longitudinal: (f64, f64),
}

// de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
// J. Biomech. 29(9):1223-1230, Table 4 (sagittal, transverse and longitudinal r, % of length).
const DE_LEVA: [Gyration; 4] = [
    Gyration {
        segment: "upper arm",
        transverse: (0.260, 0.285),
        longitudinal: (0.148, 0.158),
    },
    Gyration {
        segment: "forearm",
        transverse: (0.257, 0.276),
        longitudinal: (0.094, 0.121),
    },
    Gyration {
        segment: "thigh",
        transverse: (0.329, 0.369),
        longitudinal: (0.149, 0.162),
    },
    Gyration {
        segment: "shank",
        transverse: (0.249, 0.271),
        longitudinal: (0.093, 0.103),
    },
];

/// The factor by which a radius of gyration may differ from the published range before
/// `check_model` warns.
pub const GYRATION_FACTOR: f64 = 1.4;

fn segment_kind(name: &str) -> Option<&'static str> {
    let n = name.to_ascii_lowercase();
    let upper = n.contains("upper");
    let lower = n.contains("lower") || n.contains("fore");
    if n.contains("arm") {
        if upper {
            return Some("upper arm");
        }
        if lower {
            return Some("forearm");
        }
    }
    if n.contains("leg") || n.contains("thigh") || n.contains("shank") {
        if upper || n.contains("thigh") {
            return Some("thigh");
        }
        if lower || n.contains("shank") {
            return Some("shank");
        }
    }
    None
}

fn ft(m: f64) -> String {
    format!("{:.5} m ({} ft)", m, trim(m / FOOT))
}

fn trim(x: f64) -> String {
    let s = format!("{x:.5}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

fn slugft2(i: f64) -> String {
    format!(
        "{:.6} kg m^2 ({} slug ft^2)",
        i,
        trim(i / (SLUG * FOOT * FOOT))
    )
}

fn mirror_partner<'a>(model: &'a Model, b: &Body) -> Option<&'a Body> {
    let n = b.name.to_ascii_lowercase();
    if !n.contains("left") {
        return None;
    }
    let want = n.replace("left", "right");
    model
        .bodies()
        .iter()
        .find(|o| o.name.to_ascii_lowercase() == want)
}

/// Run every check on a model. The model has already passed the hard rules (it loaded).
pub fn check_model(model: &Model) -> Vec<Finding> {
    let mut out = Vec::new();
    for w in model.warnings() {
        out.push(Finding {
            severity: Severity::Warning,
            rule: "inertia",
            body: Some(w.body),
            message: match &w.warning {
                InertiaWarning::Triangle { sum, largest, excess } => format!(
                    "triangle inequality fails within the rounding of the data: I1 + I2 = {} < I3 = {} by {}",
                    slugft2(*sum),
                    slugft2(*largest),
                    slugft2(*excess)
                ),
                other => other.to_string(),
            },
            uses: "the inertia as given (within the rounding of the data)".into(),
        });
    }
    left_right(model, &mut out);
    gyration(model, &mut out);
    printed_masses(model, &mut out);
    for e in model.errata() {
        let mut message = format!(
            "{}{}: {}",
            e.table
                .as_ref()
                .map(|t| format!("Table {t}, "))
                .unwrap_or_default(),
            e.cell,
            e.reason
        );
        if let Some(p) = e.printed {
            message.push_str(&format!(" (printed {p})"));
        }
        let uses = match (e.decision.as_str(), e.used) {
            ("corrected", Some(u)) => format!("corrected: {u} instead of the printed value"),
            ("dropped", _) => "dropped: 0".to_string(),
            (d, Some(u)) if d != "kept" => format!("{d}: {u}"),
            _ => "the value as printed".to_string(),
        };
        out.push(Finding {
            severity: Severity::Note,
            rule: "erratum",
            body: e.body.filter(|&b| b > 0),
            message,
            uses,
        });
    }
    let total = model.total_mass();
    let printed_lb: Option<f64> = model
        .bodies()
        .iter()
        .map(|b| {
            b.printed
                .iter()
                .find(|(k, _)| k == "weight_lb")
                .map(|(_, v)| *v)
        })
        .sum();
    out.push(Finding {
        severity: Severity::Note,
        rule: "totals",
        body: None,
        message: format!(
            "total mass {:.4} kg = {:.4} lb = {:.4} slug{}",
            total,
            total / POUND,
            total / SLUG,
            printed_lb
                .map(|l| format!("; the printed weights add up to {l:.3} lb"))
                .unwrap_or_default()
        ),
        uses: "the sum of the segment masses".into(),
    });
    out
}

fn left_right(model: &Model, out: &mut Vec<Finding>) {
    for b in model.bodies() {
        let Some(r) = mirror_partner(model, b) else {
            continue;
        };
        let mut diffs = Vec::new();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()));
        if !close(b.mass, r.mass) {
            diffs.push(format!("mass {:.4} kg vs {:.4} kg", b.mass, r.mass));
        }
        let axes = ["x", "y", "z"];
        let mirror = [1.0, -1.0, 1.0];
        for i in 0..3 {
            if !close(b.p_OjOk_J[i], mirror[i] * r.p_OjOk_J[i]) {
                diffs.push(format!(
                    "origin {} {} vs {}",
                    axes[i],
                    ft(b.p_OjOk_J[i]),
                    ft(mirror[i] * r.p_OjOk_J[i])
                ));
            }
            if !close(b.p_OkGk_K[i], mirror[i] * r.p_OkGk_K[i]) {
                diffs.push(format!(
                    "mass centre {} {} vs {}",
                    axes[i],
                    ft(b.p_OkGk_K[i]),
                    ft(mirror[i] * r.p_OkGk_K[i])
                ));
            }
        }
        // The mirror image of an inertia flips the sign of the xy and yz products.
        let sign = nalgebra::Matrix3::new(1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
        let mirrored = r.I_Gk_K.matrix.component_mul(&sign);
        for (i, j, name) in [
            (0, 0, "Ixx"),
            (1, 1, "Iyy"),
            (2, 2, "Izz"),
            (0, 1, "Ixy"),
            (0, 2, "Ixz"),
            (1, 2, "Iyz"),
        ] {
            if !close(b.I_Gk_K.matrix[(i, j)], mirrored[(i, j)]) {
                diffs.push(format!(
                    "{name} {} vs {}",
                    slugft2(b.I_Gk_K.matrix[(i, j)]),
                    slugft2(mirrored[(i, j)])
                ));
            }
        }
        if !diffs.is_empty() {
            out.push(Finding {
                severity: Severity::Warning,
                rule: "left-right",
                body: Some(b.number),
                message: format!(
                    "{} is not the mirror image of body {} ({}): {}",
                    b.name,
                    r.number,
                    r.name,
                    diffs.join("; ")
                ),
                uses: "each side's values as given".into(),
            });
        }
    }
}

fn gyration(model: &Model, out: &mut Vec<Finding>) {
    for b in model.bodies() {
        let Some(kind) = segment_kind(&b.name) else {
            continue;
        };
        let Some(reference) = DE_LEVA.iter().find(|g| g.segment == kind) else {
            continue;
        };
        let children = model.topology().children(b.number);
        if children.len() != 1 {
            continue;
        }
        let length = model
            .body(children[0])
            .map(|c| c.p_OjOk_J.norm())
            .unwrap_or(0.0);
        if length <= 0.0 {
            continue;
        }
        let m = &b.I_Gk_K.matrix;
        let mut bad = Vec::new();
        for (i, axis, range, what) in [
            (0, "x", reference.transverse, "transverse"),
            (1, "y", reference.transverse, "transverse"),
            (2, "z", reference.longitudinal, "longitudinal"),
        ] {
            let k = (m[(i, i)] / b.mass).sqrt();
            let ratio = k / length;
            if ratio < range.0 / GYRATION_FACTOR || ratio > range.1 * GYRATION_FACTOR {
                bad.push(format!(
                    "k{axis} = {} is {:.1}% of the segment length {}; published {what} range {:.1}-{:.1}%",
                    ft(k),
                    100.0 * ratio,
                    ft(length),
                    100.0 * range.0,
                    100.0 * range.1
                ));
            }
        }
        if !bad.is_empty() {
            out.push(Finding {
                severity: Severity::Warning,
                rule: "radius-of-gyration",
                body: Some(b.number),
                message: format!(
                    "{} ({kind}): radius of gyration outside the published range by more than a factor of {GYRATION_FACTOR} (de Leva 1996, Table 4): {}",
                    b.name,
                    bad.join("; ")
                ),
                uses: "the inertia as given".into(),
            });
        }
    }
}

fn printed_masses(model: &Model, out: &mut Vec<Finding>) {
    for b in model.bodies() {
        for (key, value) in &b.printed {
            // Tolerance: the rounding of the printed cell (up to 3 decimals) plus the rounding
            // of the kg value the model uses (10 g).
            let (factor, unit, tol) = match key.as_str() {
                "weight_lb" => (POUND, "lb", 0.0051 / POUND),
                "mass_slug" => (SLUG, "slug", 0.0005 + 0.0051 / SLUG),
                _ => continue,
            };
            let model_value = b.mass / factor;
            if (model_value - value).abs() > tol {
                out.push(Finding {
                    severity: Severity::Warning,
                    rule: "printed-mass",
                    body: Some(b.number),
                    message: format!(
                        "printed {key} {value} {unit} disagrees with the mass {:.4} kg = {:.4} {unit}",
                        b.mass, model_value
                    ),
                    uses: format!("{:.4} kg", b.mass),
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    fn findings(name: &str) -> Vec<Finding> {
        check_model(&load_builtin(name).unwrap())
    }

    fn bodies(f: &[Finding], rule: &str) -> Vec<usize> {
        f.iter()
            .filter(|x| x.rule == rule)
            .filter_map(|x| x.body)
            .collect()
    }

    #[test]
    fn female_findings_cover_the_errata() {
        let f = findings("huston-female-50");
        assert_eq!(bodies(&f, "inertia"), vec![6, 11, 14, 17]);
        // Left/right asymmetries as printed: 4 vs 9 (origin z), 5/6 vs 10/11 (origin z),
        // 15 vs 12 (origin y), 17 vs 14 (origin z).
        assert_eq!(bodies(&f, "left-right"), vec![4, 5, 6, 15, 17]);
        // Forearms, thighs and shanks, on both sides.
        assert_eq!(
            bodies(&f, "radius-of-gyration"),
            vec![5, 10, 12, 13, 15, 16]
        );
        // The printed slug column disagrees with the lb column beyond rounding for bodies 2 and
        // 3 (0.457 vs 0.4516, 0.636 vs 0.6373) and body 4 (0.1117 vs 0.1172, ERRATA.md).
        assert_eq!(bodies(&f, "printed-mass"), vec![2, 3, 4]);
        let lumbar = f
            .iter()
            .find(|x| x.rule == "erratum" && x.body == Some(2) && x.message.contains("Izz"))
            .unwrap();
        assert!(lumbar.uses.contains("0.0534"), "{}", lumbar.uses);
        assert!(f
            .iter()
            .any(|x| x.rule == "totals" && x.message.contains("59.84")));
    }

    #[test]
    fn male_findings_cover_the_errata() {
        let f = findings("huston-male-50");
        assert!(bodies(&f, "inertia").is_empty());
        // 15 vs 12 (com z), 16 vs 13 (origin z, Ixx), 17 vs 14 (Izz).
        assert_eq!(bodies(&f, "left-right"), vec![15, 16, 17]);
        assert_eq!(
            bodies(&f, "radius-of-gyration"),
            vec![5, 10, 12, 13, 15, 16]
        );
        // Printed slug 1.270 (chest) and 0.578 (thighs) vs 1.2731 and 0.5790 from the kg.
        assert_eq!(bodies(&f, "printed-mass"), vec![3, 12, 15]);
        let t = f.iter().find(|x| x.rule == "totals").unwrap();
        assert!(t.message.contains("80.4200 kg"), "{}", t.message);
        assert!(t.message.contains("177.320 lb"), "{}", t.message);
    }

    #[test]
    fn segment_kinds() {
        assert_eq!(segment_kind("upper left arm"), Some("upper arm"));
        assert_eq!(segment_kind("lower right arm"), Some("forearm"));
        assert_eq!(segment_kind("upper right leg"), Some("thigh"));
        assert_eq!(segment_kind("lower left leg"), Some("shank"));
        assert_eq!(segment_kind("head"), None);
    }
}
