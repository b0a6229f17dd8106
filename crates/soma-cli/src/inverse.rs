//! `soma inverse --motion FILE` (docs/motion-import.md): inverse dynamics over an imported
//! motion, its moments CSV and its summary. Every number comes from the `soma` library.

use crate::export::write_atomically;
use crate::import::MotionArgs;
use crate::{CliError, Format};
use serde_json::json;
use soma::ground_reaction::{
    mean_com_height, measured_loads, root_residual, AssignedLoads, Assignment, RootResidual,
    DEFAULT_THRESHOLD_N,
};
use soma::inverse_motion::{
    inverse_dynamics_of_motion, InverseMotion, InverseSettings, DEFAULT_CUTOFF_HZ,
};
use soma::io::import::{
    ground_reactions as c3d_ground_reactions, load_c3d_file, load_external_loads, load_grf,
    ExternalLoads, GrfFile,
};
use soma::io::scenario::load_scenario;
use soma::markers::LabAxes;
use soma::model::Model;
use soma::motion::Motion;
use std::fmt::Write as _;
use std::path::Path;

/// The measured ground reactions of `soma inverse --motion` (docs/motion-import.md,
/// "Measured ground reactions").
#[derive(clap::Args, Debug, Clone, Default)]
pub struct GrfArgs {
    /// With --motion: measured ground reactions, an OpenSim GRF .mot/.sto (or a C3D file's
    /// force platforms), applied to the feet.
    #[arg(long)]
    pub grf: Option<String>,
    /// With --motion: an OpenSim ExternalLoads .xml naming the body and the columns of each
    /// plate (its datafile is the GRF file when --grf is not given) [default: each loaded
    /// interval to the foot nearest the centre of pressure].
    #[arg(long = "external-loads")]
    pub external_loads: Option<String>,
    /// A plate is loaded while its vertical force exceeds this, N [default: 20].
    #[arg(long = "grf-threshold", allow_hyphen_values = true)]
    pub grf_threshold: Option<f64>,
    /// With --motion: moments in N m/kg and the root residual force in N/kg (divided by the
    /// model's mass).
    #[arg(long = "per-kg")]
    pub per_kg: bool,
    /// With a C3D --grf: the laboratory's up axis (x, y, z, -x, -y, -z).
    #[arg(long = "lab-up", default_value = "z", allow_hyphen_values = true)]
    pub lab_up: String,
    /// With a C3D --grf: the laboratory's forward axis (the direction of walking).
    #[arg(long = "lab-forward", default_value = "x", allow_hyphen_values = true)]
    pub lab_forward: String,
}

impl GrfArgs {
    /// Whether any option of these is given (they are for --motion).
    pub fn any(&self) -> bool {
        self.grf.is_some()
            || self.external_loads.is_some()
            || self.grf_threshold.is_some()
            || self.per_kg
    }
}

/// `soma inverse MODEL --motion FILE`: filtering, differentiation and RNEA at every sample,
/// with the measured ground reactions of `grf`; the moments CSV to `output` (atomically), the
/// summary as the returned text, warnings on stderr.
#[allow(clippy::too_many_arguments)]
pub fn inverse_motion(
    model: &Model,
    file: &str,
    args: &MotionArgs,
    cutoff: Option<f64>,
    no_filter: bool,
    loads_from: Option<&str>,
    grf: &GrfArgs,
    output: Option<&str>,
    format: Format,
) -> Result<String, CliError> {
    let motion = crate::import::load_motion_warned(model, file, args)?;
    let mut settings = inverse_settings(model, cutoff, no_filter, loads_from)?;
    let measured = measured(model, &motion, grf, settings.cutoff_hz)?;
    if let Some(m) = &measured {
        for w in m.grf.warnings.iter().chain(&m.loads.warnings) {
            eprintln!("soma: warning: {}", crate::printable(w));
        }
        settings.measured = Some(m.loads.clone());
    }
    let r = inverse_dynamics_of_motion(model, &motion, &settings)
        .map_err(|e| CliError(format!("{file}: {e}")))?;
    if let Some(o) = output {
        let csv = if grf.per_kg {
            r.moments_csv_per_kg(model)
        } else {
            r.moments_csv(model)
        };
        write_atomically(Path::new(o), csv.as_bytes())?;
    }
    let residual = root_residual(
        &r.time_s,
        &r.tau,
        model.total_mass(),
        settings.gravity,
        mean_com_height(model, &motion).unwrap_or(0.0),
    );
    let summary = MotionSummary {
        model,
        file,
        motion: &motion,
        peaks: r.peaks(),
        r: &r,
        settings: &settings,
        loads_from,
        output,
        measured: measured.as_ref(),
        residual,
        per_kg: grf.per_kg.then(|| model.total_mass()),
    };
    if format == Format::Json {
        return Ok(summary.json());
    }
    Ok(summary.text())
}

/// The measured loads of a run: the files, the plates read and their assignment.
struct Measured {
    /// The GRF file.
    file: String,
    /// The ExternalLoads file, if one assigned the plates.
    xml: Option<ExternalLoads>,
    /// The plates read.
    grf: GrfFile,
    /// The threshold, N.
    threshold_n: f64,
    /// The loads on the motion's times.
    loads: AssignedLoads,
}

/// The GRF file of `--grf` (or the ExternalLoads file's datafile), read and assigned to the
/// model's bodies for `motion`, filtered at `cutoff_hz`; `None` without `--grf` and
/// `--external-loads`.
fn measured(
    model: &Model,
    motion: &Motion,
    args: &GrfArgs,
    cutoff_hz: Option<f64>,
) -> Result<Option<Measured>, CliError> {
    let threshold_n = args.grf_threshold.unwrap_or(DEFAULT_THRESHOLD_N);
    if !(threshold_n.is_finite() && threshold_n >= 0.0) {
        return Err(CliError(format!(
            "--grf-threshold {threshold_n}: must be a force in N, zero or more"
        )));
    }
    let xml = match &args.external_loads {
        Some(x) => Some(load_external_loads(Path::new(x), model)?),
        None => None,
    };
    let file = match (&args.grf, &xml) {
        (Some(f), _) => f.clone(),
        (None, Some(x)) => match &x.datafile {
            Some(d) => d.display().to_string(),
            None => {
                return Err(CliError(format!(
                    "--external-loads {}: it names no datafile; give the GRF file with --grf",
                    x.file
                )))
            }
        },
        (None, None) => return Ok(None),
    };
    let path = Path::new(&file);
    let is_c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if is_c3d {
        if let Some(x) = &xml {
            return Err(CliError(format!(
                "--external-loads {}: names OpenSim GRF columns; a C3D file's platforms are assigned to the feet automatically (leave out --external-loads)",
                x.file
            )));
        }
    }
    let grf = if is_c3d {
        c3d_plates(&file, args)?
    } else {
        let columns: Option<Vec<_>> = xml
            .as_ref()
            .map(|x| x.forces.iter().map(|f| f.columns.clone()).collect());
        load_grf(path, columns.as_deref())?
    };
    let bodies: Option<Vec<Option<usize>>> = xml
        .as_ref()
        .map(|x| x.forces.iter().map(|f| Some(f.body)).collect());
    let assignment = match &bodies {
        Some(b) => Assignment::Bodies(b),
        None => Assignment::NearestFoot,
    };
    let loads = measured_loads(
        model,
        motion,
        &grf.reactions,
        assignment,
        threshold_n,
        cutoff_hz,
    )
    .map_err(|e| CliError(format!("--grf {file}: {e}")))?;
    Ok(Some(Measured {
        file,
        xml,
        grf,
        threshold_n,
        loads,
    }))
}

/// The force platforms of a C3D file, in soma's R by `--lab-up`/`--lab-forward` (the file's
/// laboratory axes, Z up and X forward by default, as `soma ik` takes its markers).
fn c3d_plates(file: &str, args: &GrfArgs) -> Result<GrfFile, CliError> {
    let axes = LabAxes::parse(&args.lab_up, &args.lab_forward).ok_or_else(|| {
        CliError(format!(
            "--lab-up {} --lab-forward {}: each must be one of x, y, z, -x, -y, -z, and they must be different axes",
            args.lab_up, args.lab_forward
        ))
    })?;
    let c3d = load_c3d_file(Path::new(file))?;
    let reactions = c3d_ground_reactions(&c3d, &axes)?;
    Ok(GrfFile {
        reactions,
        columns: Vec::new(),
        warnings: c3d.warnings,
    })
}

/// The filter of `--cutoff` / `--no-filter`, and the gravity and loads of `--loads-from`.
fn inverse_settings(
    model: &Model,
    cutoff: Option<f64>,
    no_filter: bool,
    loads_from: Option<&str>,
) -> Result<InverseSettings, CliError> {
    let mut settings = InverseSettings {
        cutoff_hz: if no_filter {
            None
        } else {
            Some(cutoff.unwrap_or(DEFAULT_CUTOFF_HZ))
        },
        ..InverseSettings::default()
    };
    if let Some(c) = cutoff {
        if no_filter {
            return Err(CliError(format!(
                "--cutoff {c} and --no-filter: give one or the other"
            )));
        }
    }
    if let Some(sc) = loads_from {
        settings = load_scenario(sc)?
            .inverse_settings(model, settings.cutoff_hz)
            .map_err(|e| CliError(format!("--loads-from {sc}: {e}")))?;
    }
    Ok(settings)
}

/// What the summary of `soma inverse --motion` shows.
struct MotionSummary<'a> {
    model: &'a Model,
    file: &'a str,
    motion: &'a Motion,
    r: &'a InverseMotion,
    /// (peak magnitude, its time s) of the root force and of each joint's moment, index the
    /// body number.
    peaks: Vec<(f64, f64)>,
    settings: &'a InverseSettings,
    loads_from: Option<&'a str>,
    output: Option<&'a str>,
    measured: Option<&'a Measured>,
    residual: RootResidual,
    /// The model's mass with --per-kg, kg.
    per_kg: Option<f64>,
}

impl MotionSummary<'_> {
    /// The unit suffix of forces and moments: `("N", "N m")`, or per kg.
    fn units(&self) -> (&'static str, &'static str) {
        match self.per_kg {
            Some(_) => ("N/kg", "N m/kg"),
            None => ("N", "N m"),
        }
    }

    /// A force or moment in the summary's unit (divided by the mass with --per-kg).
    fn scaled(&self, v: f64) -> f64 {
        self.per_kg.map_or(v, |m| v / m)
    }

    /// The measured loads as JSON (`null` without them).
    fn measured_json(&self) -> serde_json::Value {
        let Some(m) = self.measured else {
            return serde_json::Value::Null;
        };
        let plates: Vec<_> = m
            .grf
            .reactions
            .plates
            .iter()
            .zip(&m.grf.columns)
            .map(|(p, c)| {
                json!({"name": p.name, "force": c.force, "point": c.point, "torque": c.torque})
            })
            .collect();
        let intervals: Vec<_> = m
            .loads
            .intervals
            .iter()
            .map(|iv| {
                json!({
                    "plate": m.grf.reactions.plates[iv.plate].name,
                    "start_s": iv.start_s,
                    "end_s": iv.end_s,
                    "body": self.model.body(iv.body).map(|b| b.name.clone()),
                    "distance_m": iv.distances_m.map(|d| d.0),
                    "other_foot_distance_m": iv.distances_m.map(|d| d.1),
                })
            })
            .collect();
        let t = &m.grf.reactions.time_s;
        json!({
            "file": m.file,
            "external_loads": m.xml.as_ref().map(|x| x.file.clone()),
            "assignment": if m.xml.is_some() { "external_loads" } else { "nearest_foot" },
            "threshold_N": m.threshold_n,
            "samples": t.len(),
            "start_s": t.first(),
            "end_s": t.last(),
            "plates": plates,
            "intervals": intervals,
            "warnings": m.grf.warnings.iter().chain(&m.loads.warnings).collect::<Vec<_>>(),
        })
    }

    /// The JSON summary (keys in docs/cli-json.md).
    fn json(&self) -> String {
        let MotionSummary {
            model,
            file,
            motion,
            r,
            peaks,
            settings,
            output,
            residual: res,
            ..
        } = self;
        let (t0, t1) = (r.time_s[0], r.time_s[r.time_s.len() - 1]);
        let joints: Vec<_> = model
            .bodies()
            .iter()
            .map(|b| {
                json!({"number": b.number, "joint": b.joint, "peak_moment_Nm": peaks[b.number].0, "at_s": peaks[b.number].1})
            })
            .collect();
        let mut v = json!({
            "model": model.name(),
            "motion": file,
            "source": motion.source,
            "samples": r.time_s.len(),
            "start_s": t0,
            "end_s": t1,
            "sample_hz": r.sample_hz,
            "cutoff_hz": settings.cutoff_hz,
            "loads": settings.loads.len(),
            "output": output,
            "root_force_peak_N": peaks[0].0,
            "root_force_peak_at_s": peaks[0].1,
            "joints": joints,
            "mass_kg": model.total_mass(),
            "per_kg": self.per_kg.is_some(),
            "measured": self.measured_json(),
            "residual": {
                "force_rms_N": res.force_rms_N,
                "force_peak_N": res.force_peak_N,
                "force_peak_at_s": res.force_peak_s,
                "moment_rms_Nm": res.moment_rms_Nm,
                "moment_peak_Nm": res.moment_peak_Nm,
                "moment_peak_at_s": res.moment_peak_s,
                "weight_N": res.weight_N,
                "com_height_m": res.com_height_m,
                "weight_moment_Nm": res.weight_moment_Nm,
            },
        });
        if let (Some(m), Some(o)) = (self.per_kg, v.as_object_mut()) {
            let per: Vec<_> = model
                .bodies()
                .iter()
                .map(|b| json!({"joint": b.joint, "peak_moment_Nm_per_kg": peaks[b.number].0 / m}))
                .collect();
            o.insert("joints_per_kg".into(), json!(per));
        }
        serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
    }

    /// The text lines of the measured loads: the file, the plates, each loaded interval and
    /// its body.
    fn measured_text(&self, s: &mut String) {
        let Some(m) = self.measured else {
            let _ = writeln!(
                s,
                "ground:   no measured ground reactions (--grf FILE applies them)"
            );
            return;
        };
        let t = &m.grf.reactions.time_s;
        let _ = writeln!(
            s,
            "ground:   {} ({} plate(s), {} samples from {:.6} s to {:.6} s), loaded above {} N; {}",
            m.file,
            m.grf.reactions.plates.len(),
            t.len(),
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(0.0),
            m.threshold_n,
            match &m.xml {
                Some(x) => format!("bodies from the ExternalLoads file {}", x.file),
                None => "each loaded interval to the foot whose mass centre is nearest the centre of pressure (horizontally, mean over the interval)".into(),
            }
        );
        let _ = writeln!(
            s,
            "          loads filtered as the kinematics (F and the moment about O), resampled at the motion's times"
        );
        for (p, c) in m.grf.reactions.plates.iter().zip(&m.grf.columns) {
            let _ = writeln!(
                s,
                "  plate `{}`: {}x.. at {}x.., torque {}",
                crate::printable(&p.name),
                crate::printable(&c.force),
                crate::printable(&c.point),
                c.torque
                    .as_deref()
                    .map_or("none".into(), |t| format!("{}x..", crate::printable(t)))
            );
        }
        for iv in &m.loads.intervals {
            let body = self.model.body(iv.body).map_or("?", |b| b.name.as_str());
            let why = iv.distances_m.map_or(String::new(), |(d, o)| {
                format!(" (centre of pressure {d:.3} m from its mass centre, {o:.3} m from the other foot's)")
            });
            let _ = writeln!(
                s,
                "  {:.4} s to {:.4} s: plate `{}` -> {body}{why}",
                iv.start_s,
                iv.end_s,
                crate::printable(&m.grf.reactions.plates[iv.plate].name)
            );
        }
    }

    /// The text lines of the root residual beside the body weight.
    fn residual_text(&self, s: &mut String) {
        let res = &self.residual;
        let (fu, mu) = self.units();
        let pct = |v: f64, of: f64| if of > 0.0 { 100.0 * v / of } else { 0.0 };
        let _ = writeln!(
            s,
            "\nroot residual force ({fu}):  RMS {:.4}, peak {:.4} at t = {:.6} s; body weight m g = {:.4} (RMS {:.1} %, peak {:.1} %)",
            self.scaled(res.force_rms_N),
            self.scaled(res.force_peak_N),
            res.force_peak_s,
            self.scaled(res.weight_N),
            pct(res.force_rms_N, res.weight_N),
            pct(res.force_peak_N, res.weight_N)
        );
        let _ = writeln!(
            s,
            "root residual moment ({mu}, about O1): RMS {:.4}, peak {:.4} at t = {:.6} s; m g h = {:.4} (h = {:.3} m, the mean height of the mass centre; RMS {:.1} %, peak {:.1} %)",
            self.scaled(res.moment_rms_Nm),
            self.scaled(res.moment_peak_Nm),
            res.moment_peak_s,
            self.scaled(res.weight_moment_Nm),
            res.com_height_m,
            pct(res.moment_rms_Nm, res.weight_moment_Nm),
            pct(res.moment_peak_Nm, res.weight_moment_Nm)
        );
    }

    /// The text summary.
    fn text(&self) -> String {
        let MotionSummary {
            model,
            file,
            motion,
            r,
            peaks,
            settings,
            loads_from,
            output,
            ..
        } = self;
        let filter = match settings.cutoff_hz {
            Some(fc) => format!(
                "zero-lag 4th-order Butterworth low-pass, cut-off {fc} Hz (2nd order forward and back, Winter's correction); rates by central differences"
            ),
            None => "none; rates by central differences of the raw samples".to_string(),
        };
        let (t0, t1) = (r.time_s[0], r.time_s[r.time_s.len() - 1]);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Inverse dynamics of {} over the motion {file}",
            model.name()
        );
        let _ = writeln!(s, "source:   {}", motion.source);
        let _ = writeln!(
            s,
            "samples:  {} from {t0:.6} s to {t1:.6} s ({:.3} Hz)",
            r.time_s.len(),
            r.sample_hz
        );
        let _ = writeln!(s, "filter:   {filter}");
        let _ = writeln!(
            s,
            "loads:    gravity ({}, {}, {}) m/s^2; {} external load(s){}",
            settings.gravity.x,
            settings.gravity.y,
            settings.gravity.z,
            settings.loads.len(),
            loads_from
                .map(|l| format!(" from scenario {l}"))
                .unwrap_or_default()
        );
        self.measured_text(&mut s);
        let cols = if self.per_kg.is_some() {
            "time_s, root.fx_N_per_kg.., <joint>.mx_Nm_per_kg..: per kg of the model's mass"
        } else {
            "time_s, root.fx_N.., <joint>.mx_Nm.."
        };
        let _ = writeln!(
            s,
            "moments:  {}",
            match output {
                Some(o) => format!("{o} ({cols}: docs/motion-import.md)"),
                None => "not written (-o FILE writes the CSV)".into(),
            }
        );
        self.residual_text(&mut s);
        let (_, mu) = self.units();
        let _ = writeln!(
            s,
            "peak |moment| per joint ({mu}; the pelvis joint: the root residual moment):"
        );
        for b in model.bodies() {
            let (p, t) = peaks[b.number];
            let _ = writeln!(
                s,
                "  {:>2}  {:<16} {:>12.4} at t = {:.6} s",
                b.number,
                b.joint,
                self.scaled(p),
                t
            );
        }
        s
    }
}
