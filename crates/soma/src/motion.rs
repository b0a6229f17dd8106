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
}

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
        let mut e = ok;
        e.frames[0].S_JK[3] *= 2.0;
        assert!(matches!(
            e.validate(&m),
            Err(MotionError::Posture { index: 0, .. })
        ));
    }
}
