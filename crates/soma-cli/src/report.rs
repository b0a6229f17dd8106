//! Formatting of the reports: text tables for a person, JSON for a program. The JSON keys are
//! documented in `docs/cli-json.md`.

#![allow(non_snake_case)]

use crate::{CliError, Format};
use nalgebra::{Matrix3, Vector3};
use serde_json::{json, Value};
use soma::anthropometry::{BUILTINS, DEFAULT_MODEL};
use soma::check::{check_model, Severity};
use soma::inertia::{Inertia, Principal, Tolerance};
use soma::model::Model;
use soma::units::UnitSystem;
use soma::whole_body::WholeBody;
use std::fmt::Write;

pub(crate) fn v3(v: &Vector3<f64>, f: f64) -> Value {
    json!([v.x * f, v.y * f, v.z * f])
}

pub(crate) fn m3(m: &Matrix3<f64>, f: f64) -> Value {
    Value::Array(
        (0..3)
            .map(|r| json!([m[(r, 0)] * f, m[(r, 1)] * f, m[(r, 2)] * f]))
            .collect(),
    )
}

/// The principal axes as rows: row i is the unit vector of moment i.
fn axes_rows(p: &Principal) -> Value {
    m3(&p.axes.transpose(), 1.0)
}

fn units_json(u: UnitSystem) -> Value {
    let (m, l, i) = u.names();
    json!({"mass": m, "length": l, "inertia": i})
}

pub(crate) fn pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

/// Text for a number: fixed decimals, no "-0".
pub(crate) fn num(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

pub(crate) fn vec_text(v: &Vector3<f64>, f: f64, d: usize) -> String {
    let w = d + 3;
    format!(
        "[{:>w$}, {:>w$}, {:>w$}]",
        num(v.x * f, d),
        num(v.y * f, d),
        num(v.z * f, d)
    )
}

pub(crate) fn matrix_text(out: &mut String, m: &Matrix3<f64>, f: f64, d: usize, indent: &str) {
    for r in 0..3 {
        let _ = writeln!(
            out,
            "{indent}[{:>w$} {:>w$} {:>w$}]",
            num(m[(r, 0)] * f, d),
            num(m[(r, 1)] * f, d),
            num(m[(r, 2)] * f, d),
            w = d + 5
        );
    }
}

pub fn models(format: Format) -> String {
    let loaded: Vec<_> = BUILTINS
        .iter()
        .map(|b| (b, soma::anthropometry::load_builtin(b.name).ok()))
        .collect();
    if format == Format::Json {
        let list: Vec<Value> = loaded
            .iter()
            .map(|(b, m)| {
                let p = m.as_ref().map(|m| m.provenance().clone()).unwrap_or_default();
                json!({
                    "name": b.name,
                    "default": b.name == DEFAULT_MODEL,
                    "description": b.description,
                    "bodies": m.as_ref().map(|m| m.len()),
                    "total_mass": m.as_ref().map(|m| m.total_mass()),
                    "provenance": {"source": p.source, "tables": p.tables, "pages": p.pages, "notes": p.notes},
                })
            })
            .collect();
        return pretty(&json!({ "models": list }));
    }
    let mut s = String::new();
    for (b, m) in &loaded {
        let default = if b.name == DEFAULT_MODEL {
            " (default)"
        } else {
            ""
        };
        let _ = writeln!(s, "{}{default}", b.name);
        let _ = writeln!(s, "    {}", b.description);
        if let Some(m) = m {
            let p = m.provenance();
            let _ = writeln!(s, "    {} bodies, {} kg", m.len(), num(m.total_mass(), 2));
            if let Some(src) = &p.source {
                let _ = writeln!(s, "    source: {src}");
            }
            if let (Some(t), Some(pg)) = (&p.tables, &p.pages) {
                let _ = writeln!(s, "    tables {t}; pages {pg}");
            }
        }
        s.push('\n');
    }
    s
}

pub fn show(model: &Model, u: UnitSystem, format: Format) -> String {
    let (mu, lu, iu) = u.names();
    if format == Format::Json {
        let bodies: Vec<Value> = model
            .bodies()
            .iter()
            .map(|b| {
                json!({
                    "number": b.number,
                    "name": b.name,
                    "lower_body": b.lower,
                    "mass": b.mass * u.mass(),
                    "origin": v3(&b.p_OjOk_J, u.length()),
                    "mass_center": v3(&b.p_OkGk_K, u.length()),
                    "inertia": m3(&b.I_Gk_K.matrix, u.inertia()),
                    "source": b.source,
                })
            })
            .collect();
        return pretty(&json!({
            "model": model.name(),
            "description": model.description(),
            "units": units_json(u),
            "bodies": bodies,
        }));
    }
    let mut s = String::new();
    let _ = writeln!(s, "{}: {}", model.name(), model.description());
    let _ = writeln!(
        s,
        "origin: joint centre Ok from Oj, in the lower body's frame ({lu}); mass centre: Gk from Ok, in the body's frame ({lu});"
    );
    let _ = writeln!(
        s,
        "inertia: central, in the body's frame ({iu}); mass ({mu}). Axes: X forward, Y left, Z up."
    );
    let _ = writeln!(s);
    let (d, di) = match u {
        UnitSystem::Si => (4, 6),
        UnitSystem::Us => (4, 5),
    };
    let _ = writeln!(
        s,
        "{:>3}  {:<22} {:>4} {:>8}  {:>23}  {:>23}  {:>28}",
        "k", "name", "L(k)", "mass", "origin x y z", "mass centre x y z", "Ixx Iyy Izz"
    );
    for b in model.bodies() {
        let i = &b.I_Gk_K.matrix;
        let f = u.inertia();
        let _ = writeln!(
            s,
            "{:>3}  {:<22} {:>4} {:>8}  {:>23}  {:>23}  {:>28}",
            b.number,
            b.name,
            b.lower,
            num(b.mass * u.mass(), 4),
            vec_text(&b.p_OjOk_J, u.length(), d),
            vec_text(&b.p_OkGk_K, u.length(), d),
            format!(
                "{} {} {}",
                num(i[(0, 0)] * f, di),
                num(i[(1, 1)] * f, di),
                num(i[(2, 2)] * f, di)
            )
        );
        let off = [(0, 1, "Ixy"), (0, 2, "Ixz"), (1, 2, "Iyz")];
        let prods: Vec<String> = off
            .iter()
            .filter(|(r, c, _)| i[(*r, *c)] != 0.0)
            .map(|(r, c, n)| format!("{n} = {}", num(i[(*r, *c)] * f, di)))
            .collect();
        if !prods.is_empty() {
            let _ = writeln!(
                s,
                "{:>40}products (matrix elements): {}",
                "",
                prods.join(", ")
            );
        }
    }
    let _ = writeln!(
        s,
        "\ntotal mass: {} {mu}",
        num(model.total_mass() * u.mass(), 4)
    );
    s
}

pub fn arrays(model: &Model, format: Format) -> String {
    let t = model.topology();
    let rows = t.higher_order_arrays();
    if format == Format::Json {
        let chains: Vec<Value> = (1..=t.len())
            .map(|k| json!({"body": k, "path_from_root": t.path_from_root(k)}))
            .collect();
        return pretty(&json!({
            "model": model.name(),
            "bodies": (1..=t.len()).collect::<Vec<_>>(),
            "lower_body_arrays": rows,
            "chains": chains,
        }));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Higher order lower body arrays of {} (Huston Table 10.3)",
        model.name()
    );
    let w = 4;
    let _ = write!(s, "{:<7}", "K");
    for k in 1..=t.len() {
        let _ = write!(s, "{k:>w$}");
    }
    s.push('\n');
    for (p, row) in rows.iter().enumerate() {
        let label = if p == 0 {
            "L(K)".to_string()
        } else {
            format!("L{}(K)", p + 1)
        };
        let _ = write!(s, "{label:<7}");
        for v in row {
            let _ = write!(s, "{v:>w$}");
        }
        s.push('\n');
    }
    s
}

fn parse_point(
    arg: &str,
    whole: &WholeBody,
    u: UnitSystem,
) -> Result<(String, Vector3<f64>), CliError> {
    match arg.trim() {
        "com" => Ok(("mass centre".into(), whole.properties.mass_center)),
        "origin" => Ok(("origin O of R".into(), Vector3::zeros())),
        other => {
            let parts: Vec<&str> = other.split(',').collect();
            let vals: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
            match vals {
                Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                    let p = Vector3::new(v[0], v[1], v[2]) / u.length();
                    Ok((format!("point {other}"), p))
                }
                _ => Err(CliError(format!(
                    "--about {other}: expected com, origin or three finite numbers X,Y,Z (in {})",
                    u.names().1
                ))),
            }
        }
    }
}

/// A posture for a report: the pose file's name, each S_0K and each origin p_OOk_0 in R (m),
/// index k - 1 for body k.
pub struct Posture<'a> {
    pub file: &'a str,
    pub S_0K: &'a [Matrix3<f64>],
    pub p_OOk_0: &'a [Vector3<f64>],
}

/// The inertia about a point given by `--about`: the point's label and position in R (m),
/// the inertia matrix there and its principal moments and axes.
struct AboutPoint {
    label: String,
    q: Vector3<f64>,
    i: Inertia,
    pr: Principal,
}

/// `soma inertia`: the whole body's mass, mass centre, inertia and principal axes, in the
/// reference configuration or in `posture`, and each segment's mass and positions; with
/// `about`, the inertia about that point too.
pub fn inertia(
    model: &Model,
    about: Option<&str>,
    u: UnitSystem,
    format: Format,
    posture: Option<&Posture>,
) -> Result<String, CliError> {
    let whole = match posture {
        Some(p) => WholeBody::from_placements(model, p.S_0K, p.p_OOk_0)?,
        None => WholeBody::reference(model)?,
    };
    let about = match about {
        Some(a) => {
            let (label, q) = parse_point(a, &whole, u)?;
            let i = whole.inertia_about(&q);
            let pr = i.principal()?;
            Some(AboutPoint { label, q, i, pr })
        }
        None => None,
    };
    if format == Format::Json {
        return Ok(inertia_json(model, &whole, about.as_ref(), u, posture));
    }
    let mut s = String::new();
    inertia_text(&mut s, model, &whole, about.as_ref(), u, posture);
    Ok(s)
}

/// The JSON of `soma inertia` (keys in docs/cli-json.md).
fn inertia_json(
    model: &Model,
    whole: &WholeBody,
    about: Option<&AboutPoint>,
    u: UnitSystem,
    posture: Option<&Posture>,
) -> String {
    let p = &whole.properties;
    let segments: Vec<Value> = whole
        .segments
        .iter()
        .zip(model.bodies())
        .map(|(s, b)| {
            json!({
                "number": b.number,
                "name": b.name,
                "lower_body": b.lower,
                "mass": s.mass * u.mass(),
                "origin": v3(&s.origin, u.length()),
                "mass_center": v3(&s.mass_center, u.length()),
            })
        })
        .collect();
    let mut v = json!({
        "model": model.name(),
        "configuration": if posture.is_some() { "pose" } else { "reference" },
        "units": units_json(u),
        "total_mass": p.mass * u.mass(),
        "mass_center": v3(&p.mass_center, u.length()),
        "inertia_about_mass_center": m3(&p.inertia_about_mass_center.matrix, u.inertia()),
        "principal_moments": whole.principal.moments.iter().map(|x| x * u.inertia()).collect::<Vec<_>>(),
        "principal_axes": axes_rows(&whole.principal),
        "segments": segments,
    });
    if let Some(p) = posture {
        v["pose"] = json!(p.file);
    }
    if let Some(AboutPoint { label, q, i, pr }) = about {
        v["about"] = json!({
            "point": label,
            "position": v3(q, u.length()),
            "inertia": m3(&i.matrix, u.inertia()),
            "principal_moments": pr.moments.iter().map(|x| x * u.inertia()).collect::<Vec<_>>(),
            "principal_axes": axes_rows(pr),
        });
    }
    pretty(&v)
}

/// The report's first two lines: the model, the configuration and the frame R (`d` decimals).
fn inertia_heading(
    s: &mut String,
    model: &Model,
    u: UnitSystem,
    posture: Option<&Posture>,
    d: usize,
) {
    let lu = u.names().1;
    let body1 = model.body(1).map(|b| b.name.as_str()).unwrap_or("body 1");
    match posture {
        None => {
            let _ = writeln!(
                s,
                "Whole-body inertia of {} in the reference (standing) configuration",
                model.name()
            );
            let _ = writeln!(
                s,
                "Frame R: X forward, Y left, Z up; O at O1, the origin of body 1 ({body1})"
            );
        }
        Some(p) => {
            let _ = writeln!(
                s,
                "Whole-body inertia of {} in the posture of {}",
                model.name(),
                p.file
            );
            let o1 = p.p_OOk_0.first().copied().unwrap_or_default();
            let _ = writeln!(
                s,
                "Frame R: X forward, Y left, Z up; O1, the origin of body 1 ({body1}), at {} {lu}",
                vec_text(&o1, u.length(), d)
            );
        }
    }
}

/// The text of `soma inertia`: the heading, the whole body's mass, mass centre and inertia (and
/// about the `--about` point), and the segments' masses and positions.
fn inertia_text(
    s: &mut String,
    model: &Model,
    whole: &WholeBody,
    about: Option<&AboutPoint>,
    u: UnitSystem,
    posture: Option<&Posture>,
) {
    let (d, di) = match u {
        UnitSystem::Si => (4, 4),
        UnitSystem::Us => (4, 4),
    };
    inertia_heading(s, model, u, posture, d);
    let (mu, lu, iu) = u.names();
    let p = &whole.properties;
    let _ = writeln!(s);
    let _ = writeln!(s, "total mass      {} {mu}", num(p.mass * u.mass(), 4));
    let _ = writeln!(
        s,
        "mass centre     {} {lu}",
        vec_text(&p.mass_center, u.length(), d)
    );
    let _ = writeln!(s, "inertia about the mass centre, in R ({iu}):");
    matrix_text(
        s,
        &p.inertia_about_mass_center.matrix,
        u.inertia(),
        di,
        "    ",
    );
    principal_text(s, &whole.principal, u.inertia(), iu);
    if let Some(AboutPoint { label, q, i, pr }) = about {
        let _ = writeln!(
            s,
            "\ninertia about the {label} {} {lu}, in R ({iu}):",
            vec_text(q, u.length(), d)
        );
        matrix_text(s, &i.matrix, u.inertia(), di, "    ");
        principal_text(s, pr, u.inertia(), iu);
    }
    let _ = writeln!(s, "\nsegments (positions in R, {lu}; mass in {mu}):");
    let _ = writeln!(
        s,
        "{:>3}  {:<22} {:>4} {:>8}  {:>23}  {:>23}",
        "k", "name", "L(k)", "mass", "origin Ok", "mass centre Gk"
    );
    for (seg, b) in whole.segments.iter().zip(model.bodies()) {
        let _ = writeln!(
            s,
            "{:>3}  {:<22} {:>4} {:>8}  {:>23}  {:>23}",
            b.number,
            b.name,
            b.lower,
            num(seg.mass * u.mass(), 4),
            vec_text(&seg.origin, u.length(), d),
            vec_text(&seg.mass_center, u.length(), d)
        );
    }
}

fn principal_text(s: &mut String, p: &Principal, f: f64, iu: &str) {
    let _ = writeln!(
        s,
        "principal moments ({iu}) and axes (unit vectors in the same frame):"
    );
    for i in 0..3 {
        let a = p.axis(i);
        let _ = writeln!(
            s,
            "    {:>12}  [{:>8}, {:>8}, {:>8}]",
            num(p.moments[i] * f, 4),
            num(a.x, 5),
            num(a.y, 5),
            num(a.z, 5)
        );
    }
    match p.multiplicity {
        2 => {
            let _ = writeln!(
                s,
                "    (a repeated moment: any orthonormal pair in the plane of its axes is principal)"
            );
        }
        3 => {
            let _ = writeln!(s, "    (all moments equal: every direction is principal)");
        }
        _ => {}
    }
}

pub fn principal(e: [f64; 6], format: Format) -> Result<String, CliError> {
    if let Some(x) = e.iter().find(|x| !x.is_finite()) {
        return Err(CliError(format!(
            "matrix element {x} is not a finite number"
        )));
    }
    let i = Inertia::from_elements(e[0], e[1], e[2], e[3], e[4], e[5]);
    let input = || {
        format!(
            "matrix elements I11 {:?}, I22 {:?}, I33 {:?}, I12 {:?}, I13 {:?}, I23 {:?}",
            e[0], e[1], e[2], e[3], e[4], e[5]
        )
    };
    let p = i
        .principal()
        .map_err(|err| CliError(format!("{}: {err}", input())))?;
    let inv = i.invariants();
    if let Some(k) = inv.iter().position(|x| !x.is_finite()) {
        return Err(CliError(format!(
            "{}: the invariant {} is not finite: the entries overflow double precision",
            input(),
            ["I_I", "I_II", "I_III"][k]
        )));
    }
    let validity = match i.check(Tolerance::EXACT) {
        Ok(w) if w.is_empty() => "a physical inertia".to_string(),
        Ok(w) => w
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join("; "),
        Err(err) => format!("not a rigid body's inertia: {err}"),
    };
    if format == Format::Json {
        return Ok(pretty(&json!({
            "matrix": m3(&i.matrix, 1.0),
            "invariants": inv,
            "principal_moments": p.moments,
            "principal_axes": axes_rows(&p),
            "multiplicity": p.multiplicity,
            "validity": validity,
        })));
    }
    let mut s = String::new();
    let _ = writeln!(s, "inertia matrix I_ij:");
    matrix_text(&mut s, &i.matrix, 1.0, 6, "    ");
    let _ = writeln!(
        s,
        "invariants (Huston 10.63-10.65): I_I = {}, I_II = {}, I_III = {}",
        num(inv[0], 6),
        num(inv[1], 6),
        num(inv[2], 6)
    );
    principal_text(&mut s, &p, 1.0, "same units");
    let _ = writeln!(
        s,
        "the axes are the columns of S in n_i = S n_a (Huston 10.79); na x nb = nc"
    );
    let _ = writeln!(s, "validity: {validity}");
    Ok(s)
}

pub fn check(model: &Model, format: Format) -> String {
    let findings = check_model(model);
    if format == Format::Json {
        let list: Vec<Value> = findings
            .iter()
            .map(|f| {
                json!({
                    "severity": f.severity.to_string(),
                    "rule": f.rule,
                    "body": f.body,
                    "name": f.body.and_then(|b| model.body(b)).map(|b| b.name.clone()),
                    "message": f.message,
                    "uses": f.uses,
                })
            })
            .collect();
        return pretty(&json!({
            "model": model.name(),
            "warnings": findings.iter().filter(|f| f.severity == Severity::Warning).count(),
            "findings": list,
        }));
    }
    let mut s = String::new();
    let warnings = findings
        .iter()
        .filter(|f| f.severity == Severity::Warning)
        .count();
    let _ = writeln!(
        s,
        "Data-quality report for {}: {} warnings, {} notes",
        model.name(),
        warnings,
        findings.len() - warnings
    );
    for sev in [Severity::Warning, Severity::Note] {
        for f in findings.iter().filter(|f| f.severity == sev) {
            let who = match f.body.and_then(|b| model.body(b)) {
                Some(b) => format!("body {} ({})", b.number, b.name),
                None => "model".to_string(),
            };
            let _ = writeln!(s, "\n{sev} [{}] {who}", f.rule);
            let _ = writeln!(s, "    {}", f.message);
            let _ = writeln!(s, "    uses: {}", f.uses);
        }
    }
    s
}
