//! The dynamics reports of a state (`soma dynamics`, `soma inverse`). Every number comes from
//! `soma::dynamics`; the JSON keys are documented in `docs/cli-json.md`. SI units.

use crate::report::{num, pretty, v3};
use crate::{CliError, Format};
use nalgebra::DMatrix;
use serde_json::{json, Value};
use soma::dynamics::{
    energy, forward_dynamics_aba, forward_dynamics_crba, inverse_dynamics, mass_matrix_crba,
    nonlinear_effects, power, Energy, Forces, Power, Workspace,
};
use soma::kinematics::{momenta, Momenta};
use soma::model::coordinate_names;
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

/// The equations of motion M ẏ = f at a state, and the energy, power and momenta there (SI).
struct Solved {
    /// The speeds' names, length dof.
    names: Vec<String>,
    /// M, dof x dof (CRBA).
    mass: DMatrix<f64>,
    /// f = τ - C(q, y), length dof.
    f: Vec<f64>,
    /// ẏ by the articulated body algorithm, length dof.
    ydot: Vec<f64>,
    /// The largest |ẏ_ABA - ẏ_CRBA|.
    agreement: f64,
    energy: Energy,
    power: Power,
    momenta: Momenta,
    /// The workspace of the last evaluation: its kinematics has each body's accelerations.
    ws: Workspace,
}

/// M, f and ẏ at the state (f and ẏ checked finite), then the energy, power and momenta.
fn solve(model: &Model, pose: &Pose) -> Result<Solved, CliError> {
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
    let energy = energy(model, &pose.gravity, &ws)?;
    let power = power(model, y, &forces, &ws)?;
    let momenta = momenta(model, &ws.kin);
    Ok(Solved {
        names: coordinate_names(model),
        mass,
        f,
        ydot,
        agreement,
        energy,
        power,
        momenta,
        ws,
    })
}

/// `soma dynamics`: M, f and ẏ (the equations of motion M ẏ = f at the state), and each body's
/// accelerations.
pub fn dynamics(
    model: &Model,
    pose: &Pose,
    file: &str,
    format: Format,
) -> Result<String, CliError> {
    let d = solve(model, pose)?;
    if format == Format::Json {
        return Ok(dynamics_json(model, pose, file, &d));
    }
    Ok(dynamics_text(model, pose, file, &d))
}

/// The JSON of `soma dynamics` (keys in docs/cli-json.md).
fn dynamics_json(model: &Model, pose: &Pose, file: &str, d: &Solved) -> String {
    let kin = &d.ws.kin;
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
    pretty(&json!({
        "model": model.name(),
        "state": file,
        "coordinates": d.names,
        "mass_matrix": rows(&d.mass),
        "forces": d.f,
        "accelerations": d.ydot,
        "aba_crba_max_difference": d.agreement,
        "bodies": bodies,
        "kinetic_energy": d.energy.kinetic,
        "potential_energy": d.energy.potential,
        "power": {"gravity": d.power.gravity, "applied": d.power.applied, "external": d.power.external},
        "linear_momentum": v3(&d.momenta.linear, 1.0),
        "angular_momentum": v3(&d.momenta.angular_about_mass_center, 1.0),
        "gravity": v3(&pose.gravity, 1.0),
    }))
}

/// The text of `soma dynamics`: the speeds' f and ẏ, the bodies' accelerations, the energy and
/// power, and M.
fn dynamics_text(model: &Model, pose: &Pose, file: &str, d: &Solved) -> String {
    let Solved {
        names,
        mass,
        f,
        ydot,
        agreement,
        energy: e,
        power: p,
        ..
    } = d;
    let dof = model.layout().dof();
    let kin = &d.ws.kin;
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
    s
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
