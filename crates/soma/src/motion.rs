//! A motion: a time series of postures of one model, the common currency of the motion
//! importers (OpenSim .mot/.sto, BVH, C3D), the results of `soma simulate`, inverse dynamics
//! over time and the viewer.

use crate::kinematics::{Configuration, KinematicsError};
use crate::model::Model;
use thiserror::Error;

/// Postures of one model at increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Where the motion came from (a file name and format, or a scenario), for reports.
    pub source: String,
    /// Sample times, s, strictly increasing; the same length as `frames`.
    pub time_s: Vec<f64>,
    /// The posture at each sample time (p_OO1_0 in R, m; S_JK per body).
    pub frames: Vec<Configuration>,
}

/// Why a motion is not usable with a model.
#[derive(Debug, Error, PartialEq)]
pub enum MotionError {
    /// No samples.
    #[error("the motion has no samples")]
    Empty,
    /// Times and frames of different lengths.
    #[error("the motion has {times} times but {frames} postures")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of postures.
        frames: usize,
    },
    /// A time that is not finite, or not after the one before it.
    #[error("sample {index}: time {time} s is not finite and strictly after the previous sample")]
    NonMonotonicTime {
        /// 0-based sample index.
        index: usize,
        /// The time, s.
        time: f64,
    },
    /// A posture that does not fit the model.
    #[error("sample {index} (t = {time} s): {source}")]
    Posture {
        /// 0-based sample index.
        index: usize,
        /// The time, s.
        time: f64,
        /// Why.
        source: KinematicsError,
    },
    /// A time window whose bounds are not finite, or whose start is not before its end.
    #[error("time window {start} s to {end} s: {}", if start.is_finite() && end.is_finite() { "the start must be before the end" } else { "the bounds must be finite numbers of seconds" })]
    WindowBounds {
        /// The start, s (−∞ if none was given).
        start: f64,
        /// The end, s (+∞ if none was given).
        end: f64,
    },
    /// A time window that holds no sample.
    #[error("no sample from {start} s to {end} s: the motion runs from {first} s to {last} s")]
    EmptyWindow {
        /// The start, s.
        start: f64,
        /// The end, s.
        end: f64,
        /// The first sample's time, s.
        first: f64,
        /// The last sample's time, s.
        last: f64,
    },
}

/// How far outside a time window a sample may lie and still be in it, s: times written with
/// fewer digits than the bound (0.40000001 for 0.4) are kept.
pub const WINDOW_TOLERANCE_S: f64 = 1e-9;

impl Motion {
    /// Check the motion against a model: samples present, times finite and strictly
    /// increasing, every posture valid for the model (finite, rotations, body count).
    pub fn validate(&self, model: &Model) -> Result<(), MotionError> {
        if self.time_s.is_empty() {
            return Err(MotionError::Empty);
        }
        if self.time_s.len() != self.frames.len() {
            return Err(MotionError::LengthMismatch {
                times: self.time_s.len(),
                frames: self.frames.len(),
            });
        }
        for (i, &t) in self.time_s.iter().enumerate() {
            if !t.is_finite() || (i > 0 && t <= self.time_s[i - 1]) {
                return Err(MotionError::NonMonotonicTime { index: i, time: t });
            }
        }
        for (i, c) in self.frames.iter().enumerate() {
            let bad = |source| MotionError::Posture {
                index: i,
                time: self.time_s[i],
                source,
            };
            if !c.p_OO1_0.iter().all(|v| v.is_finite()) {
                return Err(bad(KinematicsError::NotFinite {
                    what: "root position",
                    index: 0,
                    name: "root".into(),
                }));
            }
            c.validate(model).map_err(bad)?;
        }
        Ok(())
    }

    /// The samples with `start_s` ≤ t ≤ `end_s` (s, on the motion's own time base, within
    /// [`WINDOW_TOLERANCE_S`]; `None`: unbounded on that side), times kept as they are (not
    /// restarted at 0).
    ///
    /// # Errors
    /// [`MotionError::WindowBounds`] if a bound is not finite or the start is not before the
    /// end; [`MotionError::EmptyWindow`] if no sample falls in the window.
    pub fn window(&self, start_s: Option<f64>, end_s: Option<f64>) -> Result<Motion, MotionError> {
        let (start, end) = (
            start_s.unwrap_or(f64::NEG_INFINITY),
            end_s.unwrap_or(f64::INFINITY),
        );
        let finite = start_s.is_none_or(f64::is_finite) && end_s.is_none_or(f64::is_finite);
        if !finite || start >= end {
            return Err(MotionError::WindowBounds { start, end });
        }
        let keep = |t: f64| t >= start - WINDOW_TOLERANCE_S && t <= end + WINDOW_TOLERANCE_S;
        let (time_s, frames): (Vec<f64>, Vec<Configuration>) = self
            .time_s
            .iter()
            .zip(&self.frames)
            .filter(|(t, _)| keep(**t))
            .map(|(t, c)| (*t, c.clone()))
            .unzip();
        if time_s.is_empty() {
            return Err(MotionError::EmptyWindow {
                start,
                end,
                first: self.time_s.first().copied().unwrap_or(f64::NAN),
                last: self.time_s.last().copied().unwrap_or(f64::NAN),
            });
        }
        Ok(Motion {
            source: self.source.clone(),
            time_s,
            frames,
        })
    }

    /// Duration from the first to the last sample, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    #[test]
    fn validate_catches_each_fault() {
        let m = load_builtin("huston-male-50").unwrap();
        let c = Configuration::reference(&m);
        let ok = Motion {
            source: "test".into(),
            time_s: vec![0.0, 0.1],
            frames: vec![c.clone(), c.clone()],
        };
        assert_eq!(ok.validate(&m), Ok(()));
        assert!((ok.duration_s() - 0.1).abs() < 1e-15);
        let mut e = ok.clone();
        e.time_s = vec![];
        e.frames = vec![];
        assert_eq!(e.validate(&m), Err(MotionError::Empty));
        let mut e = ok.clone();
        e.time_s.push(0.2);
        assert!(matches!(
            e.validate(&m),
            Err(MotionError::LengthMismatch { .. })
        ));
        let mut e = ok.clone();
        e.time_s[1] = 0.0;
        assert!(matches!(
            e.validate(&m),
            Err(MotionError::NonMonotonicTime { index: 1, .. })
        ));
        let mut e = ok.clone();
        e.frames[1].p_OO1_0.x = f64::NAN;
        assert!(matches!(
            e.validate(&m),
            Err(MotionError::Posture { index: 1, .. })
        ));
        let mut e = ok.clone();
        e.frames[0].S_JK[3] *= 2.0;
        assert!(matches!(
            e.validate(&m),
            Err(MotionError::Posture { index: 0, .. })
        ));
    }

    #[test]
    fn window_keeps_the_samples_in_it_and_refuses_bad_bounds() {
        let m = load_builtin("huston-male-50").unwrap();
        let c = Configuration::reference(&m);
        let motion = Motion {
            source: "test".into(),
            time_s: (0..11).map(|i| 0.4 + 0.1 * i as f64).collect(),
            frames: vec![c; 11],
        };
        // 0.4 + 0.1 * 2 is 0.6000000000000001: within the tolerance of 0.6.
        let w = motion.window(Some(0.6), Some(0.9)).unwrap();
        assert_eq!(w.time_s.len(), 4);
        assert!((w.time_s[0] - 0.6).abs() < 1e-12 && (w.time_s[3] - 0.9).abs() < 1e-12);
        assert_eq!(motion.window(None, Some(0.45)).unwrap().time_s.len(), 1);
        assert_eq!(motion.window(Some(1.35), None).unwrap().time_s.len(), 1);
        assert_eq!(motion.window(None, None).unwrap(), motion);
        assert!(matches!(
            motion.window(Some(0.8), Some(0.8)),
            Err(MotionError::WindowBounds { .. })
        ));
        assert!(matches!(
            motion.window(Some(0.9), Some(0.5)),
            Err(MotionError::WindowBounds { .. })
        ));
        assert!(matches!(
            motion.window(Some(f64::NAN), None),
            Err(MotionError::WindowBounds { .. })
        ));
        let e = motion.window(Some(0.41), Some(0.49)).unwrap_err();
        assert!(matches!(e, MotionError::EmptyWindow { .. }));
        assert_eq!(
            e.to_string(),
            "no sample from 0.41 s to 0.49 s: the motion runs from 0.4 s to 1.4 s"
        );
        assert!(motion.window(Some(2.0), None).is_err());
    }
}
