//! The dynamics reports of a state (`soma dynamics`, `soma inverse`). Every number comes from
//! `soma::dynamics`; the JSON keys are documented in `docs/cli-json.md`. SI units.

use crate::report::{num, pretty, v3};
use crate::{CliError, Format};
use nalgebra::DMatrix;
use serde_json::{json, Value};
use soma::dynamics::{
    energy, forward_dynamics_aba, forward_dynamics_crba, inverse_dynamics, mass_matrix_crba,
    nonlinear_effects, power, Forces, Workspace,
};
use soma::kinematics::{coordinate_names, momenta};
use soma::model::Model;
use soma::pose::Pose;
use std::fmt::Write;

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|r| Value::Array((0..m.ncols()).map(|c| json!(m[(r, c)])).collect()))
            .collect(),
    )
}

/// A number as written in a file: `1e308`, `9.81`, `0`.
fn short(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The state's input of largest magnitude (gravity, a speed, a speed rate, a generalized
/// force, an external force or couple), for the message when a result is not finite.
fn largest_input(model: &Model, pose: &Pose) -> String {
    let g = pose.gravity;
    let mut best = (
        g.amax(),
        format!(
            "gravity [{}, {}, {}] m/s^2",
            short(g.x),
            short(g.y),
            short(g.z)
        ),
    );
    let names = coordinate_names(model);
    let mut consider = |v: f64, what: String| {
        if v.is_nan() || v.abs() > best.0 {
            best = (v.abs(), what);
        }
    };
    for (list, what, unit) in [
        (&pose.speeds, "speed", "(m/s or rad/s)"),
        (&pose.speed_rates, "speed rate", "(m/s^2 or rad/s^2)"),
        (&pose.tau, "generalized force", "(N or N m)"),
    ] {
        if let Some(v) = list {
            for (l, x) in v.iter().enumerate() {
                consider(*x, format!("{what} {} = {} {unit}", names[l], short(*x)));
            }
        }
    }
    for (i, l) in pose.external.iter().enumerate() {
        consider(
            l.force.amax(),
            format!(
                "external_forces[{i}] force, up to {} N",
                short(l.force.amax())
            ),
        );
        consider(
            l.moment.amax(),
            format!(
                "external_forces[{i}] moment, up to {} N m",
                short(l.moment.amax())
            ),
        );
    }
    best.1
}

/// An error if any of `values` is not finite: the results overflowed double precision; the
/// message names the state's largest input.
fn ensure_finite(model: &Model, pose: &Pose, what: &str, values: &[f64]) -> Result<(), CliError> {
    let names = coordinate_names(model);
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(l) => Err(CliError(format!(
            "the state gives non-finite {what} ({} = {}): its inputs overflow double precision; the largest is {}",
            names.get(l).map(String::as_str).unwrap_or("?"),
            values[l],
            largest_input(model, pose)
        ))),
    }
}

/// `soma dynamics`: M, f and ẏ (the equations of motion M ẏ = f at the state), and each body's
/// accelerations.
pub fn dynamics(
    model: &Model,
    pose: &Pose,
    file: &str,
    format: Format,
) -> Result<String, CliError> {
    let dof = model.layout().dof();
    let zeros = vec![0.0; dof];
    let y = pose.speeds.as_deref().unwrap_or(&zeros);
    let tau = pose.tau.as_deref().unwrap_or(&[]);
    let forces = Forces {
        gravity: pose.gravity,
        tau,
        external: &pose.external,
    };
    let cfg = &pose.configuration;
    let mut ws = Workspace::new(model);
    // f = τ - C(q, y) (gravity and external loads included in C with their sign).
    let c = nonlinear_effects(model, cfg, y, &forces, &mut ws)?.to_vec();
    let f: Vec<f64> = (0..dof)
        .map(|l| tau.get(l).copied().unwrap_or(0.0) - c[l])
        .collect();
    // Before the factorization: a NaN there would read as a singular mass matrix.
    ensure_finite(model, pose, "forces f", &f)?;
    let mass = mass_matrix_crba(model, cfg, &mut ws)?.clone();
    let ydot_crba = forward_dynamics_crba(model, cfg, y, &forces, &mut ws)?.to_vec();
    let ydot = forward_dynamics_aba(model, cfg, y, &forces, &mut ws)?.to_vec();
    ensure_finite(model, pose, "accelerations", &ydot)?;
    let agreement = ydot
        .iter()
        .zip(&ydot_crba)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let e = energy(model, &pose.gravity, &ws)?;
    let p = power(model, y, &forces, &ws)?;
    let mo = momenta(model, &ws.kin);
    let names = coordinate_names(model);
    let kin = &ws.kin;
    if format == Format::Json {
        let bodies: Vec<Value> = model
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| {
                json!({
                    "number": b.number,
                    "name": b.name,
                    "angular_velocity": v3(&kin.w_0K_0[i], 1.0),
                    "angular_acceleration": v3(&kin.alpha_0K_0[i], 1.0),
                    "mass_center_acceleration": v3(&kin.a_OGk_0[i], 1.0),
                })
            })
            .collect();
        return Ok(pretty(&json!({
            "model": model.name(),
            "state": file,
            "coordinates": names,
            "mass_matrix": rows(&mass),
            "forces": f,
            "accelerations": ydot,
            "aba_crba_max_difference": agreement,
            "bodies": bodies,
            "kinetic_energy": e.kinetic,
            "potential_energy": e.potential,
            "power": {"gravity": p.gravity, "applied": p.applied, "external": p.external},
            "linear_momentum": v3(&mo.linear, 1.0),
            "angular_momentum": v3(&mo.angular_about_mass_center, 1.0),
            "gravity": v3(&pose.gravity, 1.0),
        })));
    }
    let mut s = String::new();
    let _ = writeln!(s, "Dynamics of {} in the state of {file}", model.name());
    let _ = writeln!(
        s,
        "Equations of motion M(q) ẏ = f(q, y, t), speeds of Huston Table 11.5 (SI units)"
    );
    let _ = writeln!(
        s,
        "gravity {} m/s^2; {} external load(s); {}",
        crate::report::vec_text(&pose.gravity, 1.0, 5),
        pose.external.len(),
        if pose.tau.is_some() {
            "joint moments as given"
        } else {
            "free joints (no moments)"
        }
    );
    let _ = writeln!(
        s,
        "\n{:>4}  {:<24} {:>14} {:>14}",
        "l", "speed", "f_l", "ẏ_l"
    );
    for l in 0..dof {
        let _ = writeln!(
            s,
            "{:>4}  {:<24} {:>14} {:>14}",
            l + 1,
            names[l],
            num(f[l], 6),
            num(ydot[l], 6)
        );
    }
    let _ = writeln!(
        s,
        "(ẏ by the articulated body algorithm; by CRBA + Cholesky it differs by at most {agreement:.1e})"
    );
    let _ = writeln!(
        s,
        "\nbodies: angular acceleration (rad/s^2) and mass-centre acceleration (m/s^2), in R"
    );
    for (i, b) in model.bodies().iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>3}  {:<22} {}  {}",
            b.number,
            b.name,
            crate::report::vec_text(&kin.alpha_0K_0[i], 1.0, 4),
            crate::report::vec_text(&kin.a_OGk_0[i], 1.0, 4)
        );
    }
    let _ = writeln!(
        s,
        "\nkinetic energy {} J, potential energy {} J; power of gravity {} W, of the applied moments {} W, of the external loads {} W",
        num(e.kinetic, 6),
        num(e.potential, 6),
        num(p.gravity, 6),
        num(p.applied, 6),
        num(p.external, 6)
    );
    let _ = writeln!(
        s,
        "\nmass matrix M ({dof} x {dof}, rows in the order above):"
    );
    for r in 0..dof {
        // Entries that print as zero are printed without a sign (rounding leaves some at -1e-18).
        let row: Vec<String> = (0..dof)
            .map(|c| {
                let v = mass[(r, c)];
                format!("{:>9.4}", if v.abs() < 5e-5 { 0.0 } else { v })
            })
            .collect();
        let _ = writeln!(s, "{}", row.join(" "));
    }
    Ok(s)
}

/// `soma inverse`: the joint moments (and the root's residual force and moment) that produce the
/// state's speed rates.
pub fn inverse(model: &Model, pose: &Pose, file: &str, format: Format) -> Result<String, CliError> {
    let dof = model.layout().dof();
    let zeros = vec![0.0; dof];
    let y = pose.speeds.as_deref().unwrap_or(&zeros);
    let ydot = pose.speed_rates.as_deref().unwrap_or(&zeros);
    let forces = Forces {
        gravity: pose.gravity,
        tau: &[],
        external: &pose.external,
    };
    let mut ws = Workspace::new(model);
    let tau = inverse_dynamics(model, &pose.configuration, y, ydot, &forces, &mut ws)?.to_vec();
    ensure_finite(model, pose, "joint moments", &tau)?;
    let t3 = |k: usize| nalgebra::Vector3::from_column_slice(&tau[model.layout().joint(k)]);
    if format == Format::Json {
        let joints: Vec<Value> = model
            .bodies()
            .iter()
            .filter(|b| b.lower != 0)
            .map(|b| {
                json!({
                    "number": b.number,
                    "name": b.name,
                    "joint": b.joint,
                    "lower_body": b.lower,
                    "moment": v3(&t3(b.number), 1.0),
                    "magnitude": t3(b.number).norm(),
                })
            })
            .collect();
        return Ok(pretty(&json!({
            "model": model.name(),
            "state": file,
            "frame": "each joint moment is applied by the lower body on the body, components in the lower body's frame (N m)",
            "root_force": v3(&t3(0), 1.0),
            "root_moment": v3(&t3(1), 1.0),
            "joints": joints,
            "tau": tau,
        })));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Inverse dynamics of {} in the state of {file}",
        model.name()
    );
    let _ = writeln!(
        s,
        "joint moments applied by the lower body on each body, components in the lower body's frame (N m)"
    );
    let _ = writeln!(
        s,
        "\nroot residual force on B1 at O1, in R (N):     {}",
        crate::report::vec_text(&t3(0), 1.0, 4)
    );
    let _ = writeln!(
        s,
        "root residual moment on B1 about O1, in R (N m): {}",
        crate::report::vec_text(&t3(1), 1.0, 4)
    );
    let _ = writeln!(
        s,
        "\n{:>3}  {:<22} {:<16} {:>30} {:>10}",
        "k", "body", "joint", "moment", "|moment|"
    );
    for b in model.bodies().iter().filter(|b| b.lower != 0) {
        let m = t3(b.number);
        let _ = writeln!(
            s,
            "{:>3}  {:<22} {:<16} {:>30} {:>10}",
            b.number,
            b.name,
            b.joint,
            crate::report::vec_text(&m, 1.0, 4),
            num(m.norm(), 4)
        );
    }
    Ok(s)
}
