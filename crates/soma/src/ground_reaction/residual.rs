//! The root residual of inverse dynamics: the force τ[0..3] and moment τ[3..6] on the root
//! body B1 (at O1, R components) that the motion needs beyond gravity and the applied loads,
//! RMS and peak over a trial, beside the body weight m g (forces) and m g h (moments, h the
//! mean height of the whole-body mass centre above R's origin over the trial), as OpenSim's
//! residual reduction reports them (Hicks et al. 2015: residual forces under 5 % of the peak
//! ground force, moments under 1 % of the mass centre's height times it).
//!
//! Without measured ground reactions the residual is the whole ground load (about m g); with
//! them it is what the measured loads, the model's masses and the kinematics disagree on.

use crate::kinematics::{update_positions, Data};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::Vector3;

/// The mean height (R's z), m, of the whole-body mass centre over the frames of `motion`;
/// `None` if a frame does not fit the model.
pub fn mean_com_height(model: &Model, motion: &Motion) -> Option<f64> {
    let mut data = Data::new(model);
    let m = model.total_mass();
    let mut sum = 0.0;
    for c in &motion.frames {
        update_positions(model, c, &mut data).ok()?;
        let z: f64 = model
            .bodies()
            .iter()
            .zip(&data.p_OGk_0)
            .map(|(b, g)| b.mass * g.z)
            .sum();
        sum += z / m;
    }
    Some(sum / motion.frames.len().max(1) as f64)
}

/// RMS and peak of the root residual over a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootResidual {
    /// RMS over the samples of |τ[0..3]|, N.
    pub force_rms_N: f64,
    /// Largest |τ[0..3]|, N.
    pub force_peak_N: f64,
    /// Its time, s.
    pub force_peak_s: f64,
    /// RMS over the samples of |τ[3..6]| (about O1), N m.
    pub moment_rms_Nm: f64,
    /// Largest |τ[3..6]|, N m.
    pub moment_peak_Nm: f64,
    /// Its time, s.
    pub moment_peak_s: f64,
    /// The body weight m |g|, N.
    pub weight_N: f64,
    /// m |g| h, N m, with h the mean height (R's z) of the whole-body mass centre, m.
    pub weight_moment_Nm: f64,
    /// h, m.
    pub com_height_m: f64,
}

/// The root residual of the generalized forces `tau` (one row per sample at `time_s`) of a
/// model of mass `mass_kg` under gravity `gravity` (m/s^2), whose mass centre was on average
/// `com_height_m` above R's origin.
pub fn root_residual(
    time_s: &[f64],
    tau: &[Vec<f64>],
    mass_kg: f64,
    gravity: Vector3<f64>,
    com_height_m: f64,
) -> RootResidual {
    let mut r = RootResidual {
        force_rms_N: 0.0,
        force_peak_N: 0.0,
        force_peak_s: time_s.first().copied().unwrap_or(0.0),
        moment_rms_Nm: 0.0,
        moment_peak_Nm: 0.0,
        moment_peak_s: time_s.first().copied().unwrap_or(0.0),
        weight_N: mass_kg * gravity.norm(),
        weight_moment_Nm: mass_kg * gravity.norm() * com_height_m,
        com_height_m,
    };
    let (mut sf, mut sm) = (0.0, 0.0);
    for (t, row) in time_s.iter().zip(tau) {
        let f = Vector3::new(row[0], row[1], row[2]).norm();
        let m = Vector3::new(row[3], row[4], row[5]).norm();
        sf += f * f;
        sm += m * m;
        if f > r.force_peak_N {
            (r.force_peak_N, r.force_peak_s) = (f, *t);
        }
        if m > r.moment_peak_Nm {
            (r.moment_peak_Nm, r.moment_peak_s) = (m, *t);
        }
    }
    let n = tau.len().max(1) as f64;
    r.force_rms_N = (sf / n).sqrt();
    r.moment_rms_Nm = (sm / n).sqrt();
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_and_peak_by_hand() {
        let t = [0.0, 0.1, 0.2];
        let tau = vec![
            vec![3.0, 4.0, 0.0, 0.0, 0.0, 1.0],
            vec![0.0, 0.0, 0.0, 0.0, 2.0, 0.0],
            vec![0.0, 0.0, 12.0, 0.0, 0.0, 0.0],
        ];
        let r = root_residual(&t, &tau, 80.0, Vector3::new(0.0, 0.0, -9.81), 1.0);
        // Force norms 5, 0, 12: RMS sqrt(169/3); moment norms 1, 2, 0: RMS sqrt(5/3).
        assert!((r.force_rms_N - (169.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!((r.force_peak_N, r.force_peak_s), (12.0, 0.2));
        assert!((r.moment_rms_Nm - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!((r.moment_peak_Nm, r.moment_peak_s), (2.0, 0.1));
        assert!((r.weight_N - 784.8).abs() < 1e-9);
        assert!((r.weight_moment_Nm - 784.8).abs() < 1e-9);
    }
}
