//! Inverse dynamics over a motion (an imported `.mot` / `.bvh`, or a simulation's
//! trajectory): smoothing, differentiation, then the recursive Newton-Euler algorithm at every
//! sample (docs/motion-import.md).
//!
//! 1. For each sample, the position of O1 (m) and, for each body, the unit quaternion of its
//!    orientation S_JK relative to its lower body, made continuous in sign (q and -q are the
//!    same rotation).
//! 2. Each of these 3 + 4N signals low-pass filtered by the zero-lag 4th-order Butterworth
//!    filter ([`crate::signal::butterworth_zero_lag`], default cut-off 6 Hz, Winter's practice
//!    for gross human motion), or not at all; the quaternions renormalized.
//! 3. Their rates by three-point central differences ([`crate::signal::derivatives`]).
//! 4. The generalized speeds y (Huston Table 11.5) and their rates ẏ: for the root,
//!    y1..3 = ṗ_OO1 and ẏ1..3 = p̈_OO1; for body k, the angular velocity of Bk relative to
//!    Bj in Bj's frame, from the quaternion q of S_JK: `y_k = 2 vec(q̇ q*)` and
//!    `ẏ_k = 2 vec(q̈ q*)` (the term q̇ q̇* is a scalar). No Bryant angles are involved, so a
//!    motion may pass through their singularity (an elbow flexed 90°, cos β = 0).
//! 5. τ = RNEA(q, y, ẏ) under gravity, the external loads active at t and the measured ground
//!    reactions ([`InverseSettings::measured`], [`crate::ground_reaction`]), each applied at its
//!    foot's origin in the sample's filtered posture: τ[0..3] the residual
//!    force on B1 at O1 and τ[3..6] the residual moment (R components, what the surroundings
//!    supply), τ[3k..3k+3] the moment of Bj = L(Bk) on Bk at their joint, in Bj's frame, N m.
//!
//! The postures used are the filtered ones. The coordinates reported (`q`) are their Bryant
//! angles, unwrapped (at the singularity, by the lenient decomposition: α = 0).

#![allow(non_snake_case)]
// Index loops over several signal columns at once read closer to the formulas.
#![allow(clippy::needless_range_loop)]

use crate::dynamics::TimedLoad;
use crate::dynamics::{inverse_dynamics, DynamicsError, Forces, Workspace, DEFAULT_GRAVITY};
use crate::ground_reaction::{AssignedLoads, GroundReactionError};
use crate::kinematics::{update_positions, Data};
use crate::kinematics::{Configuration, KinematicsError};
use crate::model::Model;
use crate::motion::{Motion, MotionError};
use crate::rotation::{angles_from_matrix_lenient, Convention, Sequence};
use crate::signal::{butterworth_zero_lag, derivatives, unwrap_angles, FilterError};
use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector6};
use thiserror::Error;

/// The default low-pass cut-off, Hz (Winter 2009: 4-8 Hz for gross human motion).
pub const DEFAULT_CUTOFF_HZ: f64 = 6.0;

/// Largest relative spread of the sampling intervals that filtering accepts.
pub const UNIFORM_SAMPLING_TOLERANCE: f64 = 0.01;

/// How to compute the inverse dynamics of a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseSettings {
    /// Low-pass cut-off, Hz; `None`: no filtering (differences of the raw samples).
    pub cutoff_hz: Option<f64>,
    /// Gravity in R, m/s^2.
    pub gravity: Vector3<f64>,
    /// External loads, each active for start <= t <= end.
    pub loads: Vec<TimedLoad>,
    /// Measured ground reactions assigned to bodies, on the motion's sample times
    /// ([`crate::ground_reaction::assigned_loads`]); `None`: none.
    pub measured: Option<AssignedLoads>,
}

impl Default for InverseSettings {
    fn default() -> Self {
        InverseSettings {
            cutoff_hz: Some(DEFAULT_CUTOFF_HZ),
            gravity: DEFAULT_GRAVITY,
            loads: Vec::new(),
            measured: None,
        }
    }
}

/// The inverse dynamics of every sample of a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseMotion {
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Filtered generalized coordinates per sample (m, rad), unwrapped.
    pub q: Vec<Vec<f64>>,
    /// Generalized speeds y per sample (m/s, rad/s).
    pub y: Vec<Vec<f64>>,
    /// Their rates ẏ per sample (m/s^2, rad/s^2).
    pub ydot: Vec<Vec<f64>>,
    /// Generalized forces τ per sample (N for 0..3, N m after).
    pub tau: Vec<Vec<f64>>,
    /// The sampling rate, Hz (mean).
    pub sample_hz: f64,
}

/// Why a motion's inverse dynamics cannot be computed.
#[derive(Debug, PartialEq, Error)]
pub enum InverseMotionError {
    /// The motion does not fit the model.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// Fewer than 3 samples: no differences.
    #[error("the motion has {0} samples; speeds and accelerations need at least 3")]
    TooShort(usize),
    /// The sampling is not uniform enough to filter.
    #[error("sample intervals from {min} s to {max} s: the filter needs uniform sampling (spread within {tol}%), or give no cut-off", tol = UNIFORM_SAMPLING_TOLERANCE * 100.0)]
    NonUniform {
        /// Shortest interval, s.
        min: f64,
        /// Longest, s.
        max: f64,
    },
    /// A filter that cannot be applied.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// The measured loads do not fit the motion.
    #[error(transparent)]
    Measured(#[from] GroundReactionError),
    /// The dynamics failed at a sample.
    #[error("t = {time} s: {source}")]
    Dynamics {
        /// Sample time, s.
        time: f64,
        /// Why.
        source: DynamicsError,
    },
}

/// Step 1: the signals, one column per signal with one value per sample: the root position
/// (3), then each body's quaternion (nalgebra's order x, y, z, w), sign-continuous.
fn pose_signals(motion: &Motion, nb: usize) -> Vec<Vec<f64>> {
    let n = motion.time_s.len();
    let mut cols = vec![vec![0.0; n]; 3 + 4 * nb];
    let mut prev = vec![UnitQuaternion::identity(); nb];
    for (i, c) in motion.frames.iter().enumerate() {
        for j in 0..3 {
            cols[j][i] = c.p_OO1_0[j];
        }
        for (k, s_jk) in c.S_JK.iter().enumerate() {
            let mut q = UnitQuaternion::from_rotation_matrix(
                &nalgebra::Rotation3::from_matrix_unchecked(*s_jk),
            )
            .into_inner();
            if i > 0 && q.coords.dot(&prev[k].coords) < 0.0 {
                q = -q;
            }
            prev[k] = UnitQuaternion::new_unchecked(q);
            for (j, v) in q.coords.iter().enumerate() {
                // nalgebra stores (x, y, z, w).
                cols[3 + 4 * k + j][i] = *v;
            }
        }
    }
    cols
}

/// Step 2: the mean sampling rate (Hz) of the times `t`, and each signal low-pass filtered
/// if `cutoff_hz` is given (the sampling then uniform within [`UNIFORM_SAMPLING_TOLERANCE`]),
/// the quaternions renormalized.
fn filter_signals(
    cols: &mut [Vec<f64>],
    t: &[f64],
    nb: usize,
    cutoff_hz: Option<f64>,
) -> Result<f64, InverseMotionError> {
    let n = t.len();
    let dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
    let sample_hz = 1.0 / mean;
    if let Some(fc) = cutoff_hz {
        let (lo, hi) = dts
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
        if (hi - lo) > UNIFORM_SAMPLING_TOLERANCE * mean {
            return Err(InverseMotionError::NonUniform { min: lo, max: hi });
        }
        for col in cols.iter_mut() {
            *col = butterworth_zero_lag(col, sample_hz, fc)?;
        }
    }
    // Unit quaternions again after filtering.
    for i in 0..n {
        for k in 0..nb {
            let o = 3 + 4 * k;
            let norm = (0..4).map(|j| cols[o + j][i].powi(2)).sum::<f64>().sqrt();
            for j in 0..4 {
                cols[o + j][i] /= norm;
            }
        }
    }
    Ok(sample_hz)
}

/// Body k's quaternion (0-based k) from the signal columns read by `col`.
fn quat(col: &dyn Fn(usize) -> f64, k: usize) -> Quaternion<f64> {
    let o = 3 + 4 * k;
    Quaternion::new(col(o + 3), col(o), col(o + 1), col(o + 2))
}

/// The filtered posture, the speeds y and the rates ẏ of every sample.
struct SampleKinematics {
    /// The posture per sample.
    postures: Vec<Configuration>,
    /// (y, ẏ) per sample.
    speeds: Vec<(Vec<f64>, Vec<f64>)>,
    /// The coordinates q (root position, then Bryant angles, unwrapped), a column each.
    angle_cols: Vec<Vec<f64>>,
}

/// Step 4: from the signals `cols` and their rates (first, second derivative per column),
/// each sample's posture, y and ẏ, and the coordinates (Bryant angles unwrapped).
fn sample_kinematics(
    model: &Model,
    t: &[f64],
    cols: &[Vec<f64>],
    rates: &[(Vec<f64>, Vec<f64>)],
) -> Result<SampleKinematics, InverseMotionError> {
    let n = t.len();
    let nb = model.len();
    let m = 3 * nb + 3;
    // Bryant angles of the filtered postures, for the report (unwrapped below).
    let mut angle_cols = vec![vec![0.0; n]; m];
    let mut postures = Vec::with_capacity(n);
    let mut speeds = Vec::with_capacity(n);
    for i in 0..n {
        let mut cfg = Configuration::reference(model);
        let mut y = vec![0.0; m];
        let mut ydot = vec![0.0; m];
        for j in 0..3 {
            cfg.p_OO1_0[j] = cols[j][i];
            angle_cols[j][i] = cols[j][i];
            y[j] = rates[j].0[i];
            ydot[j] = rates[j].1[i];
        }
        for k in 0..nb {
            let q = quat(&|l| cols[l][i], k);
            let qd = quat(&|l| rates[l].0[i], k);
            let qdd = quat(&|l| rates[l].1[i], k);
            let s_jk = *UnitQuaternion::new_unchecked(q)
                .to_rotation_matrix()
                .matrix();
            cfg.S_JK[k] = s_jk;
            let w = (qd * q.conjugate()).vector() * 2.0;
            let wd = (qdd * q.conjugate()).vector() * 2.0;
            let joint = model.layout().joint(k + 1);
            y[joint.clone()].copy_from_slice(w.as_slice());
            ydot[joint.clone()].copy_from_slice(wd.as_slice());
            let (a, _) = angles_from_matrix_lenient(Sequence::XYZ, Convention::BodyFixed, &s_jk)
                .map_err(|e| InverseMotionError::Dynamics {
                    time: t[i],
                    source: DynamicsError::Kinematics(KinematicsError::NotARotation {
                        body: k + 1,
                        source: e,
                    }),
                })?;
            for (col, ac) in angle_cols[joint].iter_mut().zip(a) {
                col[i] = ac;
            }
        }
        postures.push(cfg);
        speeds.push((y, ydot));
    }
    for col in angle_cols.iter_mut().skip(3) {
        unwrap_angles(col);
    }
    Ok(SampleKinematics {
        postures,
        speeds,
        angle_cols,
    })
}

/// Step 5: τ = RNEA(q, y, ẏ) at every sample, under gravity and the loads active then, into
/// `out` (with q, y and ẏ).
fn solve_samples(
    model: &Model,
    t: &[f64],
    settings: &InverseSettings,
    kin: SampleKinematics,
    out: &mut InverseMotion,
) -> Result<(), InverseMotionError> {
    let mut ws = Workspace::new(model);
    let measured = settings.measured.as_ref();
    if let Some(m) = measured {
        m.check_times(t)?;
    }
    let mut loads =
        Vec::with_capacity(settings.loads.len() + measured.map_or(0, |m| m.series.len()));
    let mut positions = Data::new(model);
    let angle_cols = kin.angle_cols;
    for (i, (cfg, (y, ydot))) in kin.postures.into_iter().zip(kin.speeds).enumerate() {
        let q: Vec<f64> = angle_cols.iter().map(|c| c[i]).collect();
        loads.clear();
        loads.extend(
            settings
                .loads
                .iter()
                .filter(|l| t[i] >= l.start && t[i] <= l.end)
                .map(|l| l.load),
        );
        if let Some(m) = measured {
            update_positions(model, &cfg, &mut positions).map_err(|e| {
                InverseMotionError::Dynamics {
                    time: t[i],
                    source: DynamicsError::Kinematics(e),
                }
            })?;
            m.push_loads(i, &positions, &mut loads);
        }
        let forces = Forces {
            gravity: settings.gravity,
            tau: &[],
            external: &loads,
        };
        let tau = inverse_dynamics(model, &cfg, &y, &ydot, &forces, &mut ws)
            .map_err(|e| InverseMotionError::Dynamics {
                time: t[i],
                source: e,
            })?
            .to_vec();
        out.q.push(q);
        out.y.push(y);
        out.ydot.push(ydot);
        out.tau.push(tau);
    }
    Ok(())
}

/// Inverse dynamics of every sample of `motion` (steps in the module doc).
pub fn inverse_dynamics_of_motion(
    model: &Model,
    motion: &Motion,
    settings: &InverseSettings,
) -> Result<InverseMotion, InverseMotionError> {
    motion.validate(model)?;
    let n = motion.time_s.len();
    if n < 3 {
        return Err(InverseMotionError::TooShort(n));
    }
    let t = &motion.time_s;
    let nb = model.len();
    let mut cols = pose_signals(motion, nb);
    let sample_hz = filter_signals(&mut cols, t, nb, settings.cutoff_hz)?;
    // Step 3: the rates.
    let rates: Vec<(Vec<f64>, Vec<f64>)> = cols.iter().map(|c| derivatives(t, c)).collect();
    let kin = sample_kinematics(model, t, &cols, &rates)?;
    let mut out = InverseMotion {
        time_s: t.clone(),
        q: Vec::with_capacity(n),
        y: Vec::with_capacity(n),
        ydot: Vec::with_capacity(n),
        tau: Vec::with_capacity(n),
        sample_hz,
    };
    solve_samples(model, t, settings, kin, &mut out)?;
    Ok(out)
}

impl InverseMotion {
    /// The joint moments as CSV: `time_s`, `root.fx_N`..`root.fz_N` (the residual force on B1
    /// at O1, R components), then `<joint>.mx_Nm`, `.my_Nm`, `.mz_Nm` per body (for the
    /// pelvis joint the residual moment about O1 in R; for the others the moment of the lower
    /// body on the body, in the lower body's frame): the columns of `soma simulate`'s
    /// `joint_moments.csv`.
    pub fn moments_csv(&self, model: &Model) -> String {
        let names = crate::model::moment_names(
            &model
                .bodies()
                .iter()
                .map(|b| b.joint.clone())
                .collect::<Vec<_>>(),
        );
        let mut s = String::from("time_s");
        for n in &names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for (t, tau) in self.time_s.iter().zip(&self.tau) {
            s.push_str(&format!("{t:.9}"));
            for v in tau {
                s.push_str(&format!(",{v:.9e}"));
            }
            s.push('\n');
        }
        s
    }

    /// [`InverseMotion::moments_csv`] per kilogram of `model`'s mass: every value divided by
    /// it, the columns `root.fx_N_per_kg`.., `<joint>.mx_Nm_per_kg`.. (N/kg, N m/kg).
    pub fn moments_csv_per_kg(&self, model: &Model) -> String {
        let per = InverseMotion {
            tau: self
                .tau
                .iter()
                .map(|r| r.iter().map(|v| v / model.total_mass()).collect())
                .collect(),
            ..self.clone()
        };
        let csv = per.moments_csv(model);
        let (head, rest) = csv.split_once('\n').unwrap_or((&csv, ""));
        let head: Vec<String> = head
            .split(',')
            .map(|c| match c {
                "time_s" => c.to_string(),
                _ => format!("{c}_per_kg"),
            })
            .collect();
        format!("{}\n{rest}", head.join(","))
    }

    /// The largest norm of each triple of τ and its time, `(peak, t s)`: index 0 the root
    /// residual force (N), index k the moment at body k's joint (N m; for k = 1 the root
    /// residual moment).
    pub fn peaks(&self) -> Vec<(f64, f64)> {
        let m = self.tau.first().map_or(0, Vec::len);
        (0..m / 3)
            .map(|j| {
                let mut best = (0.0, self.time_s.first().copied().unwrap_or(0.0));
                for (t, tau) in self.time_s.iter().zip(&self.tau) {
                    let v = Vector3::new(tau[3 * j], tau[3 * j + 1], tau[3 * j + 2]).norm();
                    if v > best.0 {
                        best = (v, *t);
                    }
                }
                best
            })
            .collect()
    }

    /// The spatial residual (force, moment) on the root at sample i, R components.
    pub fn root_residual(&self, i: usize) -> Vector6<f64> {
        Vector6::from_column_slice(&self.tau[i][0..6])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use std::f64::consts::TAU;

    /// The left elbow on β(t) = A sin(2π f t), 100 Hz for 3 s, everything else still.
    fn sinusoid(m: &Model, amp: f64, f: f64) -> Motion {
        let mut time_s = Vec::new();
        let mut frames = Vec::new();
        for i in 0..=300 {
            let t = i as f64 * 0.01;
            let mut c = Configuration::reference(m);
            c.p_OO1_0.z = 1.0;
            c.S_JK[4] = crate::rotation::bryant_matrix(0.0, amp * (TAU * f * t).sin(), 0.0);
            time_s.push(t);
            frames.push(c);
        }
        Motion {
            source: "sinusoid".into(),
            time_s,
            frames,
        }
    }

    /// Largest error of the elbow's speed y (β̇) and rate ẏ (β̈) against the exact values,
    /// relative to their amplitudes, over samples 50..=250 (0.5 s to 2.5 s).
    fn errors(r: &InverseMotion, amp: f64, f: f64) -> (f64, f64) {
        let w = TAU * f;
        let (mut ev, mut ea) = (0.0f64, 0.0f64);
        for i in 50..=250 {
            let t = r.time_s[i];
            let v = amp * w * (w * t).cos();
            let a = -amp * w * w * (w * t).sin();
            // Body 5 is index 4: speeds 3*4+3 .. +6; β is the second component.
            ev = ev.max((r.y[i][16] - v).abs() / (amp * w));
            ea = ea.max((r.ydot[i][16] - a).abs() / (amp * w * w));
            assert!(r.y[i][15].abs() < 1e-12 && r.y[i][17].abs() < 1e-12);
        }
        (ev, ea)
    }

    /// Raw and filtered inverse dynamics of the elbow motion; their speeds and rates against
    /// the exact ones. Returns the filtered result.
    fn check_speeds(m: &Model, motion: &Motion, amp: f64, f: f64) -> InverseMotion {
        let raw = inverse_dynamics_of_motion(
            m,
            motion,
            &InverseSettings {
                cutoff_hz: None,
                ..InverseSettings::default()
            },
        )
        .unwrap();
        let (ev, ea) = errors(&raw, amp, f);
        // Central differences of the quaternion's components: for an angle the relative error
        // is (ωh)²/6 = 6.6e-4 for β̇ and (ωh)²/12 for β̈; the components, sines and cosines
        // of β/2, add their own curvature (measured: 7.6e-4 and 3.5e-4).
        assert!(ev < 8e-4 && ea < 4e-4, "raw: {ev:e} {ea:e}");
        let filtered = inverse_dynamics_of_motion(m, motion, &InverseSettings::default()).unwrap();
        let (fv, fa) = errors(&filtered, amp, f);
        // 1 Hz is far below the 6 Hz cut-off: the 4th-order filter passes it within 0.1 %.
        assert!(fv < 2e-3 && fa < 2e-3, "filtered: {fv:e} {fa:e}");
        filtered
    }

    #[test]
    fn sinusoid_speeds_and_accelerations_match_the_exact_ones() {
        let m = load_builtin("huston-male-50").unwrap();
        let (amp, f) = (0.8, 1.0);
        let motion = sinusoid(&m, amp, f);
        let filtered = check_speeds(&m, &motion, amp, f);
        // The elbow moment against RNEA on the exact speeds and rates.
        let mut ws = Workspace::new(&m);
        let mut worst = 0.0f64;
        let mut peak = 0.0f64;
        for i in 50..=250 {
            let t = motion.time_s[i];
            let w = TAU * f;
            let mut y = vec![0.0; 3 * m.len() + 3];
            let mut yd = y.clone();
            y[16] = amp * w * (w * t).cos();
            yd[16] = -amp * w * w * (w * t).sin();
            let tau = inverse_dynamics(&m, &motion.frames[i], &y, &yd, &Forces::default(), &mut ws)
                .unwrap();
            worst = worst.max((tau[16] - filtered.tau[i][16]).abs());
            peak = peak.max(tau[16].abs());
        }
        // Measured 3.05e-3 of the peak (2.4e-3 when the angles themselves were filtered).
        assert!(
            worst < 4e-3 * peak,
            "elbow moment error {worst} of {peak} N m"
        );
    }

    #[test]
    fn faults() {
        let m = load_builtin("huston-male-50").unwrap();
        let mut motion = sinusoid(&m, 0.5, 1.0);
        motion.time_s[100] += 0.003;
        assert!(matches!(
            inverse_dynamics_of_motion(&m, &motion, &InverseSettings::default()),
            Err(InverseMotionError::NonUniform { .. })
        ));
        let s = InverseSettings {
            cutoff_hz: Some(60.0),
            ..InverseSettings::default()
        };
        let motion = sinusoid(&m, 0.5, 1.0);
        assert!(matches!(
            inverse_dynamics_of_motion(&m, &motion, &s),
            Err(InverseMotionError::Filter(_))
        ));
        let mut short = motion.clone();
        short.time_s.truncate(2);
        short.frames.truncate(2);
        assert_eq!(
            inverse_dynamics_of_motion(&m, &short, &InverseSettings::default()),
            Err(InverseMotionError::TooShort(2))
        );
        // A posture at the Bryant singularity is no fault any more (quaternions).
        let mut singular = motion;
        singular.frames[10].S_JK[4] =
            crate::rotation::bryant_matrix(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        assert!(inverse_dynamics_of_motion(&m, &singular, &InverseSettings::default()).is_ok());
    }
    #[test]
    fn a_motion_through_the_bryant_singularity() {
        // The elbow flexes through 90 degrees (β = π/2 + 0.5 sin 2πt, cos β = 0 twice a
        // second): the speeds and rates still match the exact ones.
        let m = load_builtin("huston-male-50").unwrap();
        let (amp, f) = (0.5, 1.0);
        let mut motion = sinusoid(&m, amp, f);
        for (i, c) in motion.frames.iter_mut().enumerate() {
            let t = i as f64 * 0.01;
            c.S_JK[4] = crate::rotation::bryant_matrix(
                0.0,
                std::f64::consts::FRAC_PI_2 + amp * (TAU * f * t).sin(),
                0.0,
            );
        }
        let filtered = check_speeds(&m, &motion, amp, f);
        assert!(filtered.tau.iter().flatten().all(|v| v.is_finite()));
    }
}
