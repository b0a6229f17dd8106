//! `soma generate`: a 17-segment model of a given stature, mass and sex from a published
//! segment table (de Leva 1996, Dumas et al. 2007) or Huston's model scaled, or Yeadon's (1990)
//! geometric model from a measurement file. The numbers come from `soma::anthropometry`; this
//! file parses, reports and writes.

use crate::CliError;
use soma::anthropometry::geometric::load_measurements;
use soma::anthropometry::geometric::yeadon_model;
use soma::anthropometry::scaling::Subject;
use soma::anthropometry::static_scaling::scale_from_static;
use soma::anthropometry::tables::{generate, generated_toml, Sex, TableKind};
use std::path::Path;

/// The options of `soma generate`.
pub struct Request {
    /// --stature (m).
    pub stature: Option<f64>,
    /// --mass (kg).
    pub mass: Option<f64>,
    /// --sex.
    pub sex: Option<String>,
    /// --table.
    pub table: Option<String>,
    /// --measurements FILE.
    pub measurements: Option<String>,
    /// --static FILE.
    pub static_trial: Option<String>,
    /// --marker-set NAME|FILE.
    pub marker_set: Option<String>,
    /// --start, --end (s), with --static.
    pub window: (Option<f64>, Option<f64>),
    /// --placed-markers FILE, with --static.
    pub placed_markers: Option<String>,
}

/// A table model (--stature, --mass, --sex, optional --table) or a geometric model
/// (--measurements, optional --mass); anything else is a clear error.
pub fn dispatch(r: Request, output: Option<&str>) -> Result<String, CliError> {
    if let Some(file) = &r.static_trial {
        return run_static(&r, file, output);
    }
    if let Some(file) = &r.measurements {
        for (given, flag) in [
            (r.stature.is_some(), "--stature"),
            (r.sex.is_some(), "--sex"),
            (r.table.is_some(), "--table"),
        ] {
            if given {
                return Err(CliError(format!(
                    "{flag} does not apply with --measurements {file}: Yeadon's model takes its lengths and shape from the measurements (--mass may be given: a measured mass that scales the densities)"
                )));
            }
        }
        return run_measurements(file, r.mass, output);
    }
    let missing: Vec<&str> = [
        (r.stature.is_none(), "--stature"),
        (r.mass.is_none(), "--mass"),
        (r.sex.is_none(), "--sex"),
    ]
    .into_iter()
    .filter(|(m, _)| *m)
    .map(|(_, f)| f)
    .collect();
    match (r.stature, r.mass, r.sex) {
        (Some(stature), Some(mass), Some(sex)) => run(
            stature,
            mass,
            &sex,
            r.table.as_deref().unwrap_or("deleva"),
            output,
        ),
        _ => Err(CliError(format!(
            "soma generate needs {} (a table model: --stature M --mass KG --sex male|female [--table deleva|dumas|huston]), or --measurements FILE (Yeadon's geometric model, docs/measurements.md)",
            missing.join(", ")
        ))),
    }
}

/// Huston's model (by --sex, default male) scaled from a static trial (`soma::anthropometry::
/// static_scaling`), with --marker-set and --mass.
fn run_static(r: &Request, file: &str, output: Option<&str>) -> Result<String, CliError> {
    for (given, flag) in [
        (r.stature.is_some(), "--stature"),
        (r.table.is_some(), "--table"),
        (r.measurements.is_some(), "--measurements"),
    ] {
        if given {
            return Err(CliError(format!(
                "{flag} does not apply with --static {file}: the segment lengths come from the static trial's marker distances"
            )));
        }
    }
    let (Some(set_arg), Some(mass)) = (&r.marker_set, r.mass) else {
        return Err(CliError(format!(
            "--static {file} needs --marker-set NAME|FILE and --mass KG"
        )));
    };
    let base = match r.sex.as_deref().map(str::to_ascii_lowercase).as_deref() {
        None | Some("male") | Some("m") => "huston-male-50",
        Some("female") | Some("f") => "huston-female-50",
        Some(other) => return Err(CliError(format!("--sex {other}: must be male or female"))),
    };
    let model = crate::resolve_model(base)?;
    let set = crate::ik::marker_set(&model, set_arg, None)?;
    let markers = crate::ik::load_markers(file)?;
    let name = Path::new(file)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("subject")
        .to_string();
    let s = scale_from_static(&model, &set, &markers, mass, r.window, &name)?;
    for w in &s.warnings {
        eprintln!("soma: warning: {}", crate::printable(w));
    }
    let text = soma::io::model_file::to_toml(&s.model);
    let mut report = format!(
        "scaled {base} from {file} ({} frames averaged) with marker set {}, mass {mass:.3} kg: stature {:.3} m\n",
        s.frames, set.name, s.stature_m
    );
    for f in &s.factors {
        let pairs: Vec<String> = f.pairs.iter().map(|(a, b)| format!("{a}-{b}")).collect();
        report.push_str(&format!(
            "  {:<7} {:.4}  ({}: {:.1} mm in the trial, {:.1} mm on the model)\n",
            f.measurement,
            f.factor,
            pairs.join(", "),
            f.subject_m * 1000.0,
            f.model_m * 1000.0
        ));
    }
    if let Some(out) = &r.placed_markers {
        report.push_str(&place(&s.model, set_arg, &markers, file, r.window, out)?);
    }
    let Some(path) = output else {
        eprint!("{}", crate::printable(&report));
        return Ok(text);
    };
    write_atomic(Path::new(path), &text)?;
    Ok(format!(
        "{report}wrote {path}: {} ({} bodies, {:.3} kg)\n",
        s.model.name(),
        s.model.len(),
        s.model.total_mass()
    ))
}

/// The marker set placed on the scaled model from the static trial, written to `out`; the
/// report's line.
fn place(
    model: &soma::model::Model,
    set_arg: &str,
    markers: &soma::markers::Markers,
    file: &str,
    window: (Option<f64>, Option<f64>),
    out: &str,
) -> Result<String, CliError> {
    let set = crate::ik::marker_set(model, set_arg, None)?;
    let opts = soma::ik::IkOptions {
        lab_axes: crate::ik::lab_axes(file, &set, (None, None))?,
        start_s: window.0,
        end_s: window.1,
        ..soma::ik::IkOptions::default()
    };
    let (placed, fit) = soma::ik::place_markers(model, &set, markers, &opts)
        .map_err(|e| CliError(e.to_string()))?;
    write_atomic(
        Path::new(out),
        &soma::io::marker_set::marker_set_toml(model, &placed),
    )?;
    let fitted: Vec<f64> = fit
        .frames
        .iter()
        .filter_map(|f| f.error.map(|e| e.rms_m))
        .collect();
    let mean = fitted.iter().sum::<f64>() / fitted.len().max(1) as f64;
    Ok(format!(
        "wrote {out}: marker set {} placed on the subject (static fit before placement: RMS {:.2} cm)\n",
        set.name,
        mean * 100.0
    ))
}

/// Yeadon's model from a measurement file, optionally scaled to a measured mass (kg).
pub fn run_measurements(
    file: &str,
    mass: Option<f64>,
    output: Option<&str>,
) -> Result<String, CliError> {
    let mut m = load_measurements(Path::new(file))?;
    if let Some(kg) = mass {
        if !(kg.is_finite() && kg > 0.0) {
            return Err(CliError(format!(
                "--mass {kg} is not a positive finite number (kg)"
            )));
        }
        m.mass = Some(kg);
    }
    let y = yeadon_model(&m)?;
    let text = soma::io::model_file::to_toml(&y.model);
    let Some(path) = output else {
        return Ok(text);
    };
    write_atomic(Path::new(path), &text)?;
    let md = &y.model;
    Ok(format!(
        "wrote {path}: {} ({} bodies from {} solids, {:.3} kg)\n  {}\n  source: {}\n",
        md.name(),
        md.len(),
        y.solids.len(),
        md.total_mass(),
        md.description(),
        md.provenance().source.as_deref().unwrap_or("-")
    ))
}

/// Generate the model; write it to `output` atomically (a temporary file in the same folder,
/// then a rename), or return its text for stdout. Warnings (e.g. a stature outside the range
/// the table was fitted on) go to stderr.
pub fn run(
    stature: f64,
    mass: f64,
    sex: &str,
    table: &str,
    output: Option<&str>,
) -> Result<String, CliError> {
    let sex: Sex = sex.parse()?;
    let kind: TableKind = table.parse()?;
    let g = generate(kind, sex, Subject { stature, mass })?;
    for w in &g.warnings {
        eprintln!("soma: warning: {}", crate::printable(&w.to_string()));
    }
    let text = generated_toml(&g);
    let Some(path) = output else {
        return Ok(text);
    };
    write_atomic(Path::new(path), &text)?;
    let m = &g.model;
    Ok(format!(
        "wrote {path}: {} ({} bodies, {:.3} kg, stature {:.3} m)\n  {}\n  source: {}\n",
        m.name(),
        m.len(),
        m.total_mass(),
        stature,
        m.description(),
        m.provenance().source.as_deref().unwrap_or("-")
    ))
}

/// Write `text` to `path` so that a reader sees the old file or the whole new one, never a
/// part (`soma::io::atomic`: a temporary file in the same folder, synced, then renamed over
/// `path`).
fn write_atomic(path: &Path, text: &str) -> Result<(), CliError> {
    soma::io::atomic::write_atomic(path, text.as_bytes()).map_err(CliError::from)
}
