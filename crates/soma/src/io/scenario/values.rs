//! The scenario's values and their rules: triples, positive and non-negative numbers, time
//! functions and passive-joint properties. Each returns the rule's message (or a typed error
//! of the reader it calls); the caller adds the key.

use super::raw::{RawFunction, RawJoint};
use super::ScenarioErrorKind;
use crate::dynamics::{AngleLimits, JointProperties};
use crate::simulate::{Spline, TimeFunction};
use nalgebra::Vector3;

/// Three finite numbers (`what` names them in the message).
pub(super) fn triple(v: &[f64], what: &str) -> Result<Vector3<f64>, String> {
    if v.len() != 3 {
        return Err(format!("expected 3 numbers ({what}), found {}", v.len()));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{x} is not a finite number"));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// `v` (or `default`), which must be a positive finite number.
pub(super) fn positive(v: Option<f64>, default: f64, what: &str) -> Result<f64, String> {
    let x = v.unwrap_or(default);
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{what} must be a positive finite number, not {x}"))
    }
}

/// `v` (or 0), which must be a finite number >= 0.
pub(super) fn nonneg(v: Option<f64>, what: &str) -> Result<f64, String> {
    let x = v.unwrap_or(0.0);
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("{what} must be a finite number >= 0, not {x}"))
    }
}

/// A driver's time function; its angles (all but times and frequencies) multiplied by `af`.
pub(super) fn function(f: &RawFunction, af: f64) -> Result<TimeFunction, ScenarioErrorKind> {
    let need = |v: Option<f64>, name: &str| {
        v.ok_or_else(|| ScenarioErrorKind::Rule(format!("a {} function needs `{name}`", f.kind)))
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
            let t = f
                .times
                .as_deref()
                .ok_or_else(|| String::from("a table function needs `times`"))?;
            let v = f
                .values
                .as_deref()
                .ok_or_else(|| String::from("a table function needs `values`"))?;
            let scaled: Vec<f64> = v.iter().map(|x| x * af).collect();
            TimeFunction::Spline(Spline::new(t, &scaled)?)
        }
        other => {
            return Err(format!(
                "unknown function kind '{other}' (expected constant, ramp, sinusoid or table)"
            )
            .into())
        }
    };
    tf.validate()?;
    Ok(tf)
}

/// A passive joint's properties; its angles (neutral posture, limits) multiplied by `af`.
pub(super) fn joint_props(r: &RawJoint, af: f64) -> Result<JointProperties, String> {
    let mut p = JointProperties {
        stiffness: nonneg(r.stiffness, "stiffness")?,
        stiffness_cubic: nonneg(r.stiffness_cubic, "stiffness_cubic")?,
        damping: nonneg(r.damping, "damping")?,
        friction: nonneg(r.friction, "friction")?,
        friction_speed: positive(r.friction_speed, 0.1, "friction_speed")?,
        ..Default::default()
    };
    if let Some(n) = &r.neutral {
        let v = triple(n, "neutral Bryant angles")?;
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
