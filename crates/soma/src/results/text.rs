//! The summary of a run as text (`summary.txt`, and what `soma simulate` prints).

use super::summary::{Peak, RunStatus, Summary};
use nalgebra::Vector3;
use std::fmt::Write as _;

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.6} {unit}"))
}

/// `unit` with its leading space, e.g. " N", or "" for a ratio.
fn peak(p: &Peak, unit: &str) -> String {
    match p.at_s {
        Some(t) => format!("{:.6e}{unit} at t = {t:.6} s", p.value),
        None => format!("0{unit}"),
    }
}

fn vec3(v: Option<Vector3<f64>>) -> String {
    v.map_or_else(
        || "-".to_string(),
        |v| format!("({:.6}, {:.6}, {:.6}) m", v.x + 0.0, v.y + 0.0, v.z + 0.0),
    )
}

/// The summary as text.
pub fn summary_text(s: &Summary) -> String {
    let mut o = String::new();
    let r = &s.run;
    let _ = writeln!(o, "soma simulation: {}", r.scenario);
    let _ = writeln!(o, "model:       {}", r.model);
    if !r.model_source.is_empty() {
        let _ = writeln!(o, "model from:  {} ({})", r.model_source, r.model_hash);
    }
    if !r.description.is_empty() {
        let _ = writeln!(o, "description: {}", r.description);
    }
    let _ = writeln!(
        o,
        "gravity:     ({}, {}, {}) m/s^2",
        r.gravity.x, r.gravity.y, r.gravity.z
    );
    let _ = writeln!(o, "integrator:  {}", r.integrator);
    let _ = writeln!(o, "output rate: {} Hz", r.output_rate);
    let _ = writeln!(o, "duration:    {} s requested", r.duration);
    let status = match &s.status {
        RunStatus::Completed => "completed".to_string(),
        RunStatus::Interrupted { at } => format!("interrupted (Ctrl-C) at t = {at} s"),
        RunStatus::Failed { at, message } => format!("failed at t = {at} s: {message}"),
    };
    let _ = writeln!(o, "status:      {status}");
    let _ = writeln!(o, "samples:     {}", s.samples);
    let _ = writeln!(
        o,
        "time:        {} to {}",
        opt(s.start_time_s, "s"),
        opt(s.final_time_s, "s")
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "energy:      total {} at the start, {} at the end",
        opt(s.energy.initial_total, "J"),
        opt(s.energy.final_total, "J")
    );
    let _ = writeln!(
        o,
        "             max relative drift {} (relative to {})",
        peak(&s.energy.drift_max_rel, ""),
        opt(s.energy.drift_reference, "J")
    );
    let _ = writeln!(
        o,
        "             max |energy balance| {} (energy.csv's balance_rel: stored + dissipated against the start)",
        peak(&s.energy.balance_max_rel, "")
    );
    let _ = writeln!(
        o,
        "momentum:    max |H| {}; max |p| {}",
        peak(&s.momentum.angular_max, " kg m^2/s"),
        peak(&s.momentum.linear_max, " kg m/s")
    );
    let _ = writeln!(
        o,
        "mass centre: {} at the start, {} at the end",
        vec3(s.mass_center_start),
        vec3(s.mass_center_end)
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "contacts:    peak total force {}",
        peak(&s.contacts.peak_total_force, " N")
    );
    for c in &s.contacts.each {
        let _ = writeln!(
            o,
            "  {:<20} (body {:>2}) peak {}",
            c.name,
            c.body,
            peak(&c.peak_force, " N")
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "root force:  peak {}", peak(&s.root_force_peak, " N"));
    let _ = writeln!(o, "joint moments (peak |M| total; drivers):");
    for j in &s.joints {
        let _ = writeln!(
            o,
            "  {:<20} (body {:>2}) {}; {}",
            j.joint,
            j.body,
            peak(&j.peak_moment, " N m"),
            peak(&j.peak_driver_moment, " N m")
        );
    }
    if !s.singular.is_empty() {
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "Bryant angles reported at their singularity (cos beta = 0):"
        );
        for b in &s.singular {
            let _ = writeln!(
                o,
                "  body {:>2} ({}): in {} samples, first at t = {:.6} s",
                b.body, b.joint, b.samples, b.first_at_s
            );
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "files:");
    for f in &s.files {
        let _ = writeln!(o, "  {:<18} {}", f.name, f.contents);
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "axes: X forward, Y left, Z up (trajectory.mot: OpenSim's X forward, Y up, Z right); \
         joint moments in each lower body's frame, the root force and the pelvis moment in R."
    );
    o
}
