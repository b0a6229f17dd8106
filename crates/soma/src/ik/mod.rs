//! Inverse kinematics: the model's coordinates fitted to measured markers, frame by frame
//! (docs/ik.md).
//!
//! For each frame, the posture (p_OO1 in R and each body's S_JK) minimises
//!
//! F = Σ_i w_i |p_OMi(q) − x_i|² + μ Σ_k |φ_k|²
//!
//! over the markers i of the [`MarkerSet`] seen in that frame (x_i the measured position
//! turned into soma's R by the laboratory axes, m; w_i the marker's weight), where φ_k is the
//! rotation vector of body k's turn since the previous frame's solution (rad) and μ the
//! prior's weight ([`IkOptions::prior_weight`], m²/rad²): a body no marker constrains (a hand,
//! the neck between the chest and a marked head) keeps the previous frame's orientation, the
//! reference posture at the start. The minimiser is Levenberg–Marquardt
//! ([`levenberg_marquardt`]) on increments that are rotation vectors of each S_JK, so no
//! Bryant angle is ever singular, with the analytical Jacobian of [`jacobian`], started from the
//! previous frame's solution; the first frame starts from the pelvis placed on its markers
//! ([`initial`]). A frame in which no marker is seen keeps the previous posture and is
//! reported. The loop over frames allocates nothing but the output.

#![allow(non_snake_case)]

mod cholesky;
pub mod initial;
pub mod jacobian;
pub mod levenberg_marquardt;
pub mod marker_set;
pub mod placement;
mod workspace;

pub use marker_set::{characteristic_length, MarkerDef, MarkerSet};
pub use placement::place_markers;

use crate::kinematics::Configuration;
use crate::markers::{LabAxes, Markers};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::{Matrix3, Vector3};
use thiserror::Error;
use workspace::{Problem, Workspace};

/// How to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// The marker file's axes (TRC: [`LabAxes::OPENSIM`]; C3D usually [`LabAxes::Z_UP`]).
    pub lab_axes: LabAxes,
    /// μ, the weight of each body's turn since the previous frame, m²/rad² (default 1e-4: a
    /// turn of 1 rad costs as much as a 1 cm error of one marker of weight 1).
    pub prior_weight: f64,
    /// Levenberg–Marquardt iterations per frame at most (default 100; the first frame has five
    /// times as many).
    pub max_iterations: usize,
    /// The step (largest entry, m or rad) below which a frame has converged (default 1e-9).
    pub tolerance: f64,
    /// Fit only the frames at or after this time, s (the marker file's, from its first frame).
    pub start_s: Option<f64>,
    /// Fit only the frames at or before this time, s.
    pub end_s: Option<f64>,
}

impl Default for IkOptions {
    fn default() -> IkOptions {
        IkOptions {
            lab_axes: LabAxes::OPENSIM,
            prior_weight: 1e-4,
            max_iterations: 100,
            tolerance: 1e-9,
            start_s: None,
            end_s: None,
        }
    }
}

/// Why a fit cannot be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IkError {
    /// No marker of the set (with a positive weight) is in the file.
    #[error("none of the {set_markers} markers of marker set '{set}' (with a positive weight) is in {file} (its markers: {})", file_labels.join(", "))]
    NoMarkers {
        /// The set's name.
        set: String,
        /// The number of markers in the set.
        set_markers: usize,
        /// The marker file.
        file: String,
        /// Its labels (the first 20).
        file_labels: Vec<String>,
    },
    /// No frame in the time window.
    #[error("{file}: no frame between {start} s and {end} s (the file has {frames} frames at {rate} Hz)")]
    NoFrames {
        /// The marker file.
        file: String,
        /// The window's start, s.
        start: f64,
        /// Its end, s.
        end: f64,
        /// The frames in the file.
        frames: usize,
        /// The rate, Hz.
        rate: f64,
    },
    /// An option out of range.
    #[error("{0}")]
    Options(String),
}

/// The fit of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameFit {
    /// The frame's time, s.
    pub time_s: f64,
    /// The markers seen and fitted in this frame.
    pub markers_used: usize,
    /// The marker error, `None` when no marker was seen (the posture is the previous one).
    pub error: Option<MarkerError>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
}

/// The distances between the fitted model's markers and the measured ones in one frame, m,
/// unweighted (as OpenSim's IK reports them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerError {
    /// √(mean of the squared distances).
    pub rms_m: f64,
    /// The largest distance.
    pub max_m: f64,
    /// The marker with the largest distance (an index into [`IkResult::markers`]).
    pub worst: usize,
}

/// A fitted motion and how well it fits.
#[derive(Debug, Clone, PartialEq)]
pub struct IkResult {
    /// The motion: one posture per frame fitted.
    pub motion: Motion,
    /// Per frame, the fit.
    pub frames: Vec<FrameFit>,
    /// The markers fitted (set names), in set order.
    pub markers: Vec<String>,
    /// Per marker, the RMS distance over the frames it was seen in, m (`None`: never seen).
    pub marker_rms_m: Vec<Option<f64>>,
    /// The set's markers not in the file (names).
    pub unmatched: Vec<String>,
    /// Things a user should know (frames without markers).
    pub warnings: Vec<String>,
}

/// The frames of `markers` inside the options' time window.
fn window(markers: &Markers, opts: &IkOptions) -> Result<std::ops::Range<usize>, IkError> {
    let (start, end) = (
        opts.start_s.unwrap_or(f64::NEG_INFINITY),
        opts.end_s.unwrap_or(f64::INFINITY),
    );
    if start.is_nan() || end.is_nan() || start > end {
        return Err(IkError::Options(format!(
            "the time window {start} s to {end} s is empty or not a number"
        )));
    }
    let n = markers.positions.len();
    let first = (0..n).find(|&f| markers.time(f) >= start - 1e-9);
    let last = (0..n).rev().find(|&f| markers.time(f) <= end + 1e-9);
    match (first, last) {
        (Some(a), Some(b)) if a <= b => Ok(a..b + 1),
        _ => Err(IkError::NoFrames {
            file: markers.file.clone(),
            start,
            end,
            frames: n,
            rate: markers.rate_hz,
        }),
    }
}

/// Fit `model`'s coordinates to `markers` with marker set `set`, frame by frame (see the
/// module documentation).
pub fn solve(
    model: &Model,
    set: &MarkerSet,
    markers: &Markers,
    opts: &IkOptions,
) -> Result<IkResult, IkError> {
    if !(opts.prior_weight >= 0.0 && opts.prior_weight.is_finite() && opts.tolerance > 0.0) {
        return Err(IkError::Options(format!(
            "the prior weight {} must be finite and ≥ 0, the tolerance {} > 0",
            opts.prior_weight, opts.tolerance
        )));
    }
    let matched = set.match_labels(markers);
    let unmatched = set
        .markers
        .iter()
        .zip(&matched)
        .filter(|(_, c)| c.is_none())
        .map(|(m, _)| m.name.clone())
        .collect();
    let picked: Vec<(usize, MarkerDef)> = set
        .markers
        .iter()
        .zip(&matched)
        .filter_map(|(m, c)| c.filter(|_| m.weight > 0.0).map(|c| (c, m.clone())))
        .collect();
    if picked.is_empty() {
        return Err(IkError::NoMarkers {
            set: set.name.clone(),
            set_markers: set.markers.len(),
            file: markers.file.clone(),
            file_labels: markers.labels.iter().take(20).cloned().collect(),
        });
    }
    let frames = window(markers, opts)?;
    let problem = Problem::from_pairs(model, picked, opts);
    let mut ws = Workspace::new(&problem);
    let a = opts.lab_axes.to_soma();
    let nm = problem.markers.len();
    let mut sum_sq = vec![0.0; nm];
    let mut seen = vec![0usize; nm];
    let mut out = IkResult {
        motion: Motion {
            source: format!("{} (soma ik, marker set {})", markers.file, set.name),
            time_s: Vec::with_capacity(frames.len()),
            frames: Vec::with_capacity(frames.len()),
        },
        frames: Vec::with_capacity(frames.len()),
        markers: problem.markers.iter().map(|m| m.name.clone()).collect(),
        marker_rms_m: vec![],
        unmatched,
        warnings: vec![],
    };
    let mut cfg = Configuration::reference(model);
    let mut started = false;
    let mut empty = Vec::new();
    for f in frames {
        let t = markers.time(f);
        let fit = fit_one(
            &problem,
            &mut ws,
            &mut cfg,
            &mut started,
            &markers.positions[f],
            &a,
            opts,
            t,
        );
        if let Some(e) = &fit.error {
            accumulate_errors(&problem, &ws, &mut sum_sq, &mut seen);
            debug_assert!(e.worst < nm);
        } else {
            empty.push(t);
        }
        out.frames.push(fit);
        out.motion.time_s.push(t);
        out.motion.frames.push(cfg.clone());
    }
    out.marker_rms_m = sum_sq
        .iter()
        .zip(&seen)
        .map(|(s, &c)| (c > 0).then(|| (s / c as f64).sqrt()))
        .collect();
    if !empty.is_empty() {
        out.warnings.push(format!(
            "{} frame(s) with none of the set's markers seen (the posture is held from the frame before), the first at t = {:.6} s",
            empty.len(),
            empty[0]
        ));
    }
    Ok(out)
}

/// Set the targets from one frame's markers and fit it; the fit's report.
#[allow(clippy::too_many_arguments)]
fn fit_one(
    problem: &Problem,
    ws: &mut Workspace,
    cfg: &mut Configuration,
    started: &mut bool,
    row: &[Option<Vector3<f64>>],
    a: &Matrix3<f64>,
    opts: &IkOptions,
    t: f64,
) -> FrameFit {
    let mut used = 0;
    for (i, &c) in problem.columns.iter().enumerate() {
        ws.targets[i] = row
            .get(c)
            .copied()
            .flatten()
            .filter(|x| x.iter().all(|v| v.is_finite()))
            .map(|x| a * x);
        used += usize::from(ws.targets[i].is_some());
    }
    if used == 0 {
        return FrameFit {
            time_s: t,
            markers_used: 0,
            error: None,
            iterations: 0,
        };
    }
    let mut max_it = opts.max_iterations;
    if !*started {
        initial::initial_guess(problem, ws, cfg);
        *started = true;
        max_it *= 5;
    }
    ws.previous.p_OO1_0 = cfg.p_OO1_0;
    ws.previous.S_JK.copy_from_slice(&cfg.S_JK);
    let iterations = levenberg_marquardt::fit_frame(problem, cfg, ws, max_it, opts.tolerance);
    for s in cfg.S_JK.iter_mut() {
        *s = orthonormalized(s);
    }
    crate::kinematics::update_positions_unchecked(problem.model, cfg, &mut ws.data);
    FrameFit {
        time_s: t,
        markers_used: used,
        error: Some(frame_error(problem, ws)),
        iterations,
    }
}

/// The marker error of the current frame (positions in `ws.data` current).
fn frame_error(problem: &Problem, ws: &Workspace) -> MarkerError {
    let (mut ss, mut n, mut max, mut worst) = (0.0, 0usize, 0.0, 0);
    for (i, x) in ws.targets.iter().enumerate() {
        if let Some(x) = x {
            let e = (jacobian::marker_position(problem, &ws.data, i) - x).norm();
            ss += e * e;
            n += 1;
            if e >= max {
                max = e;
                worst = i;
            }
        }
    }
    MarkerError {
        rms_m: (ss / n.max(1) as f64).sqrt(),
        max_m: max,
        worst,
    }
}

/// Add the current frame's squared distances to the per-marker sums.
fn accumulate_errors(problem: &Problem, ws: &Workspace, sum_sq: &mut [f64], seen: &mut [usize]) {
    for (i, x) in ws.targets.iter().enumerate() {
        if let Some(x) = x {
            sum_sq[i] += (jacobian::marker_position(problem, &ws.data, i) - x).norm_squared();
            seen[i] += 1;
        }
    }
}

/// The rotation nearest a matrix that has drifted from one by rounding: its columns made
/// orthonormal (Gram–Schmidt on x, then y; z = x × y).
fn orthonormalized(s: &Matrix3<f64>) -> Matrix3<f64> {
    let x = s.column(0).normalize();
    let y = (s.column(1) - x * x.dot(&s.column(1))).normalize();
    let z = x.cross(&y);
    Matrix3::from_columns(&[x, y, z])
}

#[cfg(test)]
mod tests;
