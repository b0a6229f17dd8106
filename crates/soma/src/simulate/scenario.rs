//! Scenario files (TOML; documented in docs/scenario-format.md, schema in
//! docs/scenario.schema.json) and the built-in scenarios.

use super::contact::{default_spheres, ContactSphere, Ground};
use super::functions::{Spline, TimeFunction};
use super::run::{Method, RunSettings};
use super::system::{Driver, Setup, TimedLoad};
use super::Tolerances;
use crate::anthropometry;
use crate::dynamics::{AngleLimits, ExternalLoad, JointProperties, LoadFrame};
use crate::io::located::line_of;
use crate::io::model_file::ModelSource;
use crate::io::read::{read_text, resolve_source, ReadError, Source, BUILTIN_PREFIX, TEXT_CAP};
use crate::model::{escaped, name_problem, Model, NameKind};
use crate::pose::{parse_pose, resolve_body, Pose};
use crate::units;
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// A scenario that cannot be loaded: the file, the line where known, the key and the rule.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}{}{message}", file.as_ref().map(|f| match line { Some(l) => format!("{f}:{l}: "), None => format!("{f}: ") }).unwrap_or_default(), key.as_ref().map(|k| format!("{k}: ")).unwrap_or_default())]
pub struct ScenarioError {
    /// The scenario file (or `builtin:NAME`).
    pub file: Option<String>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// The key path, e.g. `driver[0].alpha`.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// A loaded scenario: the model, what acts on it, where it starts and how to integrate.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// One paragraph on what it shows.
    pub description: String,
    /// The model.
    pub model: Model,
    /// Where the model came from (a built-in or a file's absolute path) and the content hash
    /// of its text.
    pub model_source: ModelSource,
    /// Forces, drivers, contacts.
    pub setup: Setup,
    /// The initial posture and speeds.
    pub initial: Pose,
    /// Duration, output rate, integrator.
    pub settings: RunSettings,
}

/// A built-in scenario: name, description, file text.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinScenario {
    /// The name a user types.
    pub name: &'static str,
    /// One line.
    pub description: &'static str,
    /// The scenario file.
    pub text: &'static str,
}

/// The built-in scenarios, the default first.
pub const BUILTIN_SCENARIOS: &[BuiltinScenario] = &[
    BuiltinScenario {
        name: "fall",
        description: "a passive body with joint spring-dampers and limits falls from standing onto the ground",
        text: include_str!("../../../../data/scenarios/fall.toml"),
    },
    BuiltinScenario {
        name: "self-rotation",
        description: "a free-floating body in zero gravity turns itself by arm motions; its angular momentum stays zero",
        text: include_str!("../../../../data/scenarios/self-rotation.toml"),
    },
    BuiltinScenario {
        name: "drop",
        description: "a body dropped flat from 1 m lands on the ground",
        text: include_str!("../../../../data/scenarios/drop.toml"),
    },
    BuiltinScenario {
        name: "lift",
        description: "a prescribed lifting motion (inverse dynamics): the lumbar and shoulder moments it takes",
        text: include_str!("../../../../data/scenarios/lift.toml"),
    },
];

/// The default scenario's name.
pub const DEFAULT_SCENARIO: &str = "fall";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: String,
    #[serde(default)]
    description: String,
    model: Option<String>,
    duration: f64,
    output_rate: Option<f64>,
    gravity: Option<Vec<f64>>,
    /// Angle unit of the scenario's angles (drivers, neutral postures, limits): deg default.
    units: Option<String>,
    #[serde(default)]
    integrator: RawIntegrator,
    /// The initial state: the keys of a pose/state file (docs/pose-format.md).
    initial: Option<toml::Table>,
    /// "as_given" (default) or "zero_momentum": how the free speeds start.
    initial_speeds: Option<String>,
    /// Hold every joint (and the root) that no driver drives at its initial posture: a fully
    /// prescribed motion, i.e. inverse dynamics along the whole motion.
    hold_undriven: Option<bool>,
    #[serde(default)]
    joints: BTreeMap<String, RawJoint>,
    #[serde(default)]
    driver: Vec<RawDriver>,
    contact: Option<RawContact>,
    #[serde(default)]
    external_force: Vec<RawLoad>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIntegrator {
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    max_step: Option<f64>,
    min_step: Option<f64>,
    step: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJoint {
    stiffness: Option<f64>,
    stiffness_cubic: Option<f64>,
    damping: Option<f64>,
    friction: Option<f64>,
    friction_speed: Option<f64>,
    neutral: Option<Vec<f64>>,
    limits: Option<RawLimits>,
    limit_stiffness: Option<f64>,
    limit_damping: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    sequence: Option<String>,
    alpha: Option<Vec<f64>>,
    beta: Option<Vec<f64>>,
    gamma: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDriver {
    joint: String,
    alpha: Option<RawFunction>,
    beta: Option<RawFunction>,
    gamma: Option<RawFunction>,
    x: Option<RawFunction>,
    y: Option<RawFunction>,
    z: Option<RawFunction>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFunction {
    kind: String,
    value: Option<f64>,
    from: Option<f64>,
    to: Option<f64>,
    start: Option<f64>,
    end: Option<f64>,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    phase: Option<f64>,
    offset: Option<f64>,
    times: Option<Vec<f64>>,
    values: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    spheres: Option<String>,
    stiffness: Option<f64>,
    exponent: Option<f64>,
    damping: Option<f64>,
    friction: Option<f64>,
    slip_speed: Option<f64>,
    #[serde(default)]
    sphere: Vec<RawSphere>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    name: String,
    body: String,
    center: Vec<f64>,
    radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    body: String,
    point: Option<Vec<f64>>,
    force: Option<Vec<f64>>,
    moment: Option<Vec<f64>>,
    frame: Option<String>,
    start: Option<f64>,
    end: Option<f64>,
}

/// The line of a top-level key (or of a `[table]` header) in the text.
fn key_line(text: &str, key: &str) -> Option<usize> {
    let head = key.split(['.', '[']).next().unwrap_or(key);
    for (i, l) in text.lines().enumerate() {
        let t = l.trim_start();
        if t.starts_with(&format!("{head} "))
            || t.starts_with(&format!("{head}="))
            || t.starts_with(&format!("[{head}"))
            || t.starts_with(&format!("[[{head}"))
        {
            return Some(i + 1);
        }
    }
    None
}

/// Load a scenario by the one rule of [`resolve_source`]: `builtin:NAME` is a built-in only; a
/// bare name is a regular file of that name if there is one, else the built-in of that name (a
/// directory, e.g. a results folder `fall`, does not shadow the built-in `fall`).
pub fn load_scenario(arg: &str) -> Result<Scenario, ScenarioError> {
    let builtin = |name: &str| {
        BUILTIN_SCENARIOS
            .iter()
            .find(|b| b.name.eq_ignore_ascii_case(name.trim()))
    };
    let unknown = |file_checked: bool| ScenarioError {
        file: Some(arg.to_string()),
        line: None,
        key: None,
        message: format!(
            "{}not a built-in scenario (built-ins: {})",
            if file_checked {
                "no such file, and "
            } else {
                ""
            },
            BUILTIN_SCENARIOS
                .iter()
                .map(|b| b.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    match resolve_source(arg, None, |n| builtin(n).is_some()) {
        Source::Builtin(name) => match builtin(name) {
            Some(b) => parse_scenario(b.text, Some(&format!("{BUILTIN_PREFIX}{}", b.name)), None),
            None => Err(unknown(false)),
        },
        Source::File(path) => {
            let text = read_text(&path, TEXT_CAP).map_err(|e| match e {
                ReadError::NotFound => unknown(true),
                e => ScenarioError {
                    file: Some(arg.to_string()),
                    line: None,
                    key: None,
                    message: format!("cannot read the file: {e}"),
                },
            })?;
            parse_scenario(&text, Some(arg), path.parent())
        }
    }
}

fn triple(v: &[f64], key: &str, what: &str) -> Result<Vector3<f64>, String> {
    if v.len() != 3 {
        return Err(format!("expected 3 numbers ({what}), found {}", v.len()));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{x} is not a finite number"));
    }
    let _ = key;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn positive(v: Option<f64>, default: f64, what: &str) -> Result<f64, String> {
    let x = v.unwrap_or(default);
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{what} must be a positive finite number, not {x}"))
    }
}

fn nonneg(v: Option<f64>, what: &str) -> Result<f64, String> {
    let x = v.unwrap_or(0.0);
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("{what} must be a finite number >= 0, not {x}"))
    }
}

fn function(f: &RawFunction, af: f64) -> Result<TimeFunction, String> {
    let need = |v: Option<f64>, name: &str| {
        v.ok_or_else(|| format!("a {} function needs `{name}`", f.kind))
    };
    let tf = match f.kind.as_str() {
        "constant" => TimeFunction::Constant(need(f.value, "value")? * af),
        "ramp" => TimeFunction::Ramp {
            from: need(f.from, "from")? * af,
            to: need(f.to, "to")? * af,
            start: need(f.start, "start")?,
            end: need(f.end, "end")?,
        },
        "sinusoid" => TimeFunction::Sinusoid {
            amplitude: need(f.amplitude, "amplitude")? * af,
            frequency: need(f.frequency, "frequency")?,
            phase: f.phase.unwrap_or(0.0) * af,
            offset: f.offset.unwrap_or(0.0) * af,
        },
        "table" => {
            let t = f.times.as_deref().ok_or("a table function needs `times`")?;
            let v = f
                .values
                .as_deref()
                .ok_or("a table function needs `values`")?;
            let scaled: Vec<f64> = v.iter().map(|x| x * af).collect();
            TimeFunction::Spline(Spline::new(t, &scaled).map_err(|e| e.to_string())?)
        }
        other => {
            return Err(format!(
                "unknown function kind '{other}' (expected constant, ramp, sinusoid or table)"
            ))
        }
    };
    tf.validate().map_err(|e| e.to_string())?;
    Ok(tf)
}

/// Parse a scenario's text. `file` names it in errors; `dir` resolves a relative model path.
pub fn parse_scenario(
    text: &str,
    file: Option<&str>,
    dir: Option<&Path>,
) -> Result<Scenario, ScenarioError> {
    let fail = |key: &str, message: String| ScenarioError {
        file: file.map(str::to_string),
        line: key_line(text, key),
        key: Some(key.to_string()),
        message,
    };
    let raw: Raw = toml::from_str(text).map_err(|e| ScenarioError {
        file: file.map(str::to_string),
        line: e.span().map(|s| line_of(text, s.start)),
        key: None,
        message: e.message().to_string(),
    })?;
    // The model.
    let model_arg = raw
        .model
        .clone()
        .unwrap_or_else(|| anthropometry::DEFAULT_MODEL.to_string());
    // A built-in scenario's model is a built-in, whatever files the current folder holds.
    let model_arg = match file {
        Some(f) if f.starts_with(BUILTIN_PREFIX) && !model_arg.starts_with(BUILTIN_PREFIX) => {
            format!("{BUILTIN_PREFIX}{model_arg}")
        }
        _ => model_arg,
    };
    let (model, model_source) = crate::io::model_file::load_named_with_source(&model_arg, dir)
        .map_err(|e| fail("model", e.to_string()))?;
    let af = units::angle_factor(raw.units.as_deref().unwrap_or("deg"))
        .map_err(|e| fail("units", e.to_string()))?;
    let duration =
        positive(Some(raw.duration), 0.0, "duration").map_err(|m| fail("duration", m))?;
    let output_rate =
        positive(raw.output_rate, 100.0, "output_rate").map_err(|m| fail("output_rate", m))?;
    let gravity = match &raw.gravity {
        Some(g) => triple(g, "gravity", "gravity in R, m/s^2").map_err(|m| fail("gravity", m))?,
        None => crate::dynamics::DEFAULT_GRAVITY,
    };
    // Integrator.
    let ri = &raw.integrator;
    // Defaults (rtol, atol, max_step, min_step).
    let tolerances = |d: [f64; 4]| -> Result<Tolerances, ScenarioError> {
        let t = Tolerances {
            rtol: positive(ri.rtol, d[0], "rtol").map_err(|m| fail("integrator.rtol", m))?,
            atol: positive(ri.atol, d[1], "atol").map_err(|m| fail("integrator.atol", m))?,
            max_step: positive(ri.max_step, d[2], "max_step")
                .map_err(|m| fail("integrator.max_step", m))?,
            min_step: positive(ri.min_step, d[3], "min_step")
                .map_err(|m| fail("integrator.min_step", m))?,
        };
        if t.min_step > t.max_step {
            return Err(fail(
                "integrator.min_step",
                format!(
                    "min_step {} s is larger than max_step {} s",
                    t.min_step, t.max_step
                ),
            ));
        }
        Ok(t)
    };
    let runge_kutta = [1e-6, 1e-8, 0.01, 1e-10];
    let method = match ri.method.as_deref().unwrap_or("dopri5") {
        "dopri5" | "dp5" | "adaptive" => Method::Dopri5(tolerances(runge_kutta)?),
        "dop853" => Method::Dop853(tolerances(runge_kutta)?),
        "rk4" => Method::Rk4 {
            step: positive(ri.step, 1e-3, "step").map_err(|m| fail("integrator.step", m))?,
        },
        "semi-implicit-euler" | "implicit" => Method::SemiImplicitEuler {
            step: positive(ri.step, 1e-3, "step").map_err(|m| fail("integrator.step", m))?,
        },
        "semi-implicit-euler-adaptive" => {
            Method::SemiImplicitEulerAdaptive(tolerances([3e-2, 3e-2, 2e-3, 1e-5])?)
        }
        other => {
            return Err(fail(
                "integrator.method",
                format!(
                    "unknown integrator '{other}' (expected dopri5, dop853, rk4, semi-implicit-euler or semi-implicit-euler-adaptive)"
                ),
            ))
        }
    };
    let zero_momentum = match raw.initial_speeds.as_deref().unwrap_or("as_given") {
        "as_given" => false,
        "zero_momentum" => true,
        other => {
            return Err(fail(
                "initial_speeds",
                format!("'{other}': expected \"as_given\" or \"zero_momentum\""),
            ))
        }
    };
    // Initial state: a pose/state table.
    let initial = match &raw.initial {
        Some(t) => {
            let s = toml::to_string(t).map_err(|e| fail("initial", e.to_string()))?;
            parse_pose(&model, &s, crate::io::model_file::Syntax::Toml, None).map_err(|e| {
                // The pose reader's line numbers count within the re-serialized table: name
                // the key instead.
                let key = match &e.key {
                    Some(k) => format!("initial.{k}"),
                    None => "initial".to_string(),
                };
                fail(&key, e.kind.to_string())
            })?
        }
        None => parse_pose(&model, "", crate::io::model_file::Syntax::Toml, None)
            .map_err(|e| fail("initial", e.to_string()))?,
    };
    // Passive joints: [joints.default] for every joint, then per joint.
    let n = model.len();
    let mut joints: Vec<Option<JointProperties>> = vec![None; n];
    let default = raw.joints.get("default").cloned();
    for (k, slot) in joints.iter_mut().enumerate() {
        if k == 0 {
            continue; // body 1's joint with R is not a tissue joint
        }
        if let Some(d) = &default {
            *slot = Some(joint_props(d, af).map_err(|m| fail("joints.default", m))?);
        }
    }
    for (key, rj) in &raw.joints {
        if key == "default" {
            continue;
        }
        let k =
            resolve_body(&model, key).map_err(|e| fail(&format!("joints.{key}"), e.to_string()))?;
        let mut merged = default.clone().unwrap_or_default();
        macro_rules! over {
            ($($f:ident),*) => { $( if rj.$f.is_some() { merged.$f = rj.$f.clone(); } )* };
        }
        over!(
            stiffness,
            stiffness_cubic,
            damping,
            friction,
            friction_speed,
            neutral,
            limits,
            limit_stiffness,
            limit_damping
        );
        joints[k - 1] =
            Some(joint_props(&merged, af).map_err(|m| fail(&format!("joints.{key}"), m))?);
    }
    // Drivers.
    let mut drivers = Vec::new();
    for (i, d) in raw.driver.iter().enumerate() {
        let key = format!("driver[{i}]");
        let (body, fs, names, f) = if d.joint == "root" {
            (0, [&d.x, &d.y, &d.z], ["x", "y", "z"], 1.0)
        } else {
            let k = resolve_body(&model, &d.joint).map_err(|e| fail(&key, e.to_string()))?;
            (
                k,
                [&d.alpha, &d.beta, &d.gamma],
                ["alpha", "beta", "gamma"],
                af,
            )
        };
        if (d.joint == "root" && (d.alpha.is_some() || d.beta.is_some() || d.gamma.is_some()))
            || (d.joint != "root" && (d.x.is_some() || d.y.is_some() || d.z.is_some()))
        {
            return Err(fail(
                &key,
                "the root's translation takes x, y, z; a joint takes alpha, beta, gamma".into(),
            ));
        }
        if drivers.iter().any(|o: &Driver| o.body == body) {
            return Err(fail(&key, format!("joint '{}' is driven twice", d.joint)));
        }
        let mut out = [
            TimeFunction::Constant(0.0),
            TimeFunction::Constant(0.0),
            TimeFunction::Constant(0.0),
        ];
        for m in 0..3 {
            if let Some(rf) = fs[m] {
                out[m] =
                    function(rf, f).map_err(|msg| fail(&format!("{key}.{}", names[m]), msg))?;
            } else {
                // Not given: hold the initial value.
                out[m] = TimeFunction::Constant(initial.q[3 * body + m]);
            }
        }
        drivers.push(Driver {
            body,
            functions: out,
        });
    }
    if raw.hold_undriven.unwrap_or(false) {
        for body in 0..=n {
            if !drivers.iter().any(|d: &Driver| d.body == body) {
                let c = |m: usize| TimeFunction::Constant(initial.q[3 * body + m]);
                drivers.push(Driver {
                    body,
                    functions: [c(0), c(1), c(2)],
                });
            }
        }
        // Body 1's orientation (its joint with R) is the block 3..6: `body` 1 above. The root's
        // translation is `body` 0.
    }
    // Contacts.
    let mut ground = Ground::default();
    let mut contacts: Vec<ContactSphere> = Vec::new();
    if let Some(c) = &raw.contact {
        ground.stiffness = positive(c.stiffness, ground.stiffness, "stiffness")
            .map_err(|m| fail("contact.stiffness", m))?;
        ground.exponent = positive(c.exponent, ground.exponent, "exponent")
            .map_err(|m| fail("contact.exponent", m))?;
        ground.damping = nonneg(Some(c.damping.unwrap_or(ground.damping)), "damping")
            .map_err(|m| fail("contact.damping", m))?;
        ground.friction = nonneg(Some(c.friction.unwrap_or(ground.friction)), "friction")
            .map_err(|m| fail("contact.friction", m))?;
        ground.slip_speed = positive(c.slip_speed, ground.slip_speed, "slip_speed")
            .map_err(|m| fail("contact.slip_speed", m))?;
        match c.spheres.as_deref() {
            Some("default") => contacts = default_spheres(&model),
            Some("none") | None => {}
            Some(other) => return Err(fail("contact.spheres", format!("'{other}': expected \"default\" or \"none\" (add spheres with [[contact.sphere]])"))),
        }
        for (i, s) in c.sphere.iter().enumerate() {
            let key = format!("contact.sphere[{i}]");
            let body = resolve_body(&model, &s.body).map_err(|e| fail(&key, e.to_string()))?;
            let center = triple(&s.center, &key, "centre in the body's frame, m")
                .map_err(|m| fail(&key, m))?;
            let radius = positive(Some(s.radius), 0.0, "radius").map_err(|m| fail(&key, m))?;
            if let Some(problem) = name_problem(&s.name, NameKind::Other) {
                return Err(fail(
                    &key,
                    format!("sphere name {} {problem}", escaped(&s.name)),
                ));
            }
            // The name heads the sphere's columns in contacts.csv: one name, one sphere.
            if let Some(first) = contacts.iter().find(|o| o.name == s.name) {
                return Err(fail(
                    &key,
                    format!(
                        "the sphere name {} is used twice (also by a sphere on body {}{}); rule: contact sphere names are unique",
                        escaped(&s.name),
                        first.body,
                        if c.spheres.as_deref() == Some("default")
                            && default_spheres(&model).iter().any(|d| d.name == s.name)
                        {
                            ", one of the default spheres"
                        } else {
                            ""
                        }
                    ),
                ));
            }
            contacts.push(ContactSphere {
                name: s.name.clone(),
                body,
                center,
                radius,
            });
        }
    }
    // Timed external loads.
    let mut loads = Vec::new();
    for (i, l) in raw.external_force.iter().enumerate() {
        let key = format!("external_force[{i}]");
        let body = resolve_body(&model, &l.body).map_err(|e| fail(&key, e.to_string()))?;
        let get = |v: &Option<Vec<f64>>, what| match v {
            Some(v) => triple(v, &key, what),
            None => Ok(Vector3::zeros()),
        };
        let frame = match l.frame.as_deref().unwrap_or("inertial") {
            "inertial" | "R" | "world" => LoadFrame::Inertial,
            "body" => LoadFrame::Body,
            other => {
                return Err(fail(
                    &key,
                    format!("unknown frame '{other}' (expected \"inertial\" or \"body\")"),
                ))
            }
        };
        let load = ExternalLoad {
            body,
            p_OkP_K: get(&l.point, "point in the body's frame, m").map_err(|m| fail(&key, m))?,
            force: get(&l.force, "force, N").map_err(|m| fail(&key, m))?,
            moment: get(&l.moment, "moment, N m").map_err(|m| fail(&key, m))?,
            frame,
        };
        let (start, end) = (l.start.unwrap_or(0.0), l.end.unwrap_or(f64::INFINITY));
        if start.is_nan() || end.is_nan() || end < start {
            return Err(fail(
                &key,
                format!("the window [{start}, {end}] s is empty"),
            ));
        }
        loads.push(TimedLoad { load, start, end });
    }
    Ok(Scenario {
        name: raw.name,
        description: raw.description,
        model,
        model_source,
        setup: Setup {
            gravity,
            joints,
            drivers,
            contacts,
            ground,
            loads,
        },
        initial,
        settings: RunSettings {
            duration,
            output_rate,
            method,
            zero_initial_momentum: zero_momentum,
        },
    })
}

fn joint_props(r: &RawJoint, af: f64) -> Result<JointProperties, String> {
    let mut p = JointProperties {
        stiffness: nonneg(r.stiffness, "stiffness")?,
        stiffness_cubic: nonneg(r.stiffness_cubic, "stiffness_cubic")?,
        damping: nonneg(r.damping, "damping")?,
        friction: nonneg(r.friction, "friction")?,
        friction_speed: positive(r.friction_speed, 0.1, "friction_speed")?,
        ..Default::default()
    };
    if let Some(n) = &r.neutral {
        let v = triple(n, "neutral", "neutral Bryant angles")?;
        p.neutral = crate::rotation::bryant_matrix(v.x * af, v.y * af, v.z * af);
    }
    if let Some(l) = &r.limits {
        let mut lim = AngleLimits {
            lower: [f64::NEG_INFINITY; 3],
            upper: [f64::INFINITY; 3],
            stiffness: positive(r.limit_stiffness, 200.0, "limit_stiffness")?,
            damping: nonneg(Some(r.limit_damping.unwrap_or(5.0)), "limit_damping")?,
            sequence: crate::rotation::Sequence::XYZ,
        };
        if let Some(text) = &l.sequence {
            match text.parse::<crate::rotation::Sequence>() {
                Ok(s) if s.is_tait_bryan() => lim.sequence = s,
                _ => {
                    return Err(format!(
                        "limits.sequence must be one of xyz, xzy, yxz, yzx, zxy, zyx (the order \
                         of the rotations about X, Y, Z), not \"{text}\""
                    ))
                }
            }
        }
        for (i, (name, v)) in [("alpha", &l.alpha), ("beta", &l.beta), ("gamma", &l.gamma)]
            .into_iter()
            .enumerate()
        {
            if let Some(v) = v {
                if v.len() != 2 || v.iter().any(|x| !x.is_finite()) || v[0] > v[1] {
                    return Err(format!(
                        "limits.{name} must be [lower, upper] with lower <= upper, finite"
                    ));
                }
                lim.lower[i] = v[0] * af;
                lim.upper[i] = v[1] * af;
            }
        }
        p.limits = Some(lim);
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_SPHERES: &str = r#"
name = "spheres"
duration = 0.1
[contact]
[[contact.sphere]]
name = "heel"
body = "1"
center = [0, 0, 0]
radius = 0.05
[[contact.sphere]]
name = "heel"
body = "2"
center = [0, 0, 0]
radius = 0.05
"#;

    #[test]
    fn duplicate_contact_sphere_names_are_an_error() {
        let e = parse_scenario(TWO_SPHERES, Some("s.toml"), None).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("contact.sphere[1]"));
        assert!(e.message.contains("'heel' is used twice"), "{e}");
        let ok = TWO_SPHERES.replacen(
            "name = \"heel\"\nbody = \"2\"",
            "name = \"toe\"\nbody = \"2\"",
            1,
        );
        assert_eq!(
            parse_scenario(&ok, None, None)
                .unwrap()
                .setup
                .contacts
                .len(),
            2
        );
    }

    #[test]
    fn contact_sphere_named_like_a_default_sphere_is_an_error() {
        let m = anthropometry::load_builtin(anthropometry::DEFAULT_MODEL).unwrap();
        let taken = default_spheres(&m)[0].name.clone();
        let text = format!(
            "name = \"x\"\nduration = 0.1\n[contact]\nspheres = \"default\"\n[[contact.sphere]]\nname = \"{taken}\"\nbody = \"1\"\ncenter = [0, 0, 0]\nradius = 0.05\n"
        );
        let e = parse_scenario(&text, None, None).unwrap_err();
        assert!(e.message.contains("one of the default spheres"), "{e}");
    }

    #[test]
    fn control_characters_in_sphere_names_are_an_error() {
        let text = TWO_SPHERES.replacen("name = \"heel\"", "name = \"he\\u001bel\"", 1);
        let e = parse_scenario(&text, None, None).unwrap_err();
        assert!(e.message.contains("control character"), "{e}");
        assert!(!e.message.chars().any(char::is_control), "{e:?}");
    }

    #[test]
    fn builtin_prefix_names_a_builtin_scenario() {
        let s = load_scenario("builtin:fall").unwrap();
        assert_eq!(
            s.name,
            parse_scenario(BUILTIN_SCENARIOS[0].text, None, None)
                .unwrap()
                .name
        );
        let e = load_scenario("builtin:nothing").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("builtin:nothing: not a built-in scenario (built-ins: fall,"),
            "{e}"
        );
        let e = load_scenario("no/such/scenario.toml").unwrap_err();
        assert!(
            e.to_string().contains("no such file, and not a built-in"),
            "{e}"
        );
    }

    #[test]
    fn scenario_model_builtin_prefix_is_accepted() {
        let text = "name = \"x\"\nduration = 0.1\nmodel = \"builtin:huston-female-50\"\n";
        let s = parse_scenario(text, None, None).unwrap();
        assert_eq!(s.model.name(), "huston-female-50");
    }
}
