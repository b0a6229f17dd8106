//! `soma generate`: a 17-segment model of a given stature, mass and sex from a published
//! segment table (de Leva 1996, Dumas et al. 2007) or Huston's model scaled, or Yeadon's (1990)
//! geometric model from a measurement file. The numbers come from `soma::anthropometry`; this
//! file parses, reports and writes.

use crate::CliError;
use soma::anthropometry::geometric::load_measurements;
use soma::anthropometry::geometric::yeadon_model;
use soma::anthropometry::scaling::Subject;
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
}

/// A table model (--stature, --mass, --sex, optional --table) or a geometric model
/// (--measurements, optional --mass); anything else is a clear error.
pub fn dispatch(r: Request, output: Option<&str>) -> Result<String, CliError> {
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
