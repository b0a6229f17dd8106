//! From the assigned plates to the loads applied at the motion's samples: one series per
//! (plate, body) pair, zero outside its loaded intervals, filtered with the kinematics' filter,
//! then resampled to the motion's sample times.
//!
//! What is filtered is the force F and its moment about R's origin, M_O = p_OP × F + T, not the
//! centre of pressure P: P is undefined where the plate is barely loaded (F_z → 0 at heel
//! strike and toe off, where P = M / F_z jumps), while F and M_O go to zero smoothly. The
//! samples outside the loaded intervals are set to zero before filtering, so that an unloaded
//! plate's noise and its meaningless P do not enter. The filter is the zero-lag 4th-order
//! Butterworth of the kinematics ([`crate::signal::butterworth_zero_lag`], same cut-off),
//! applied at the GRF's own rate, as OpenSim recommends (filter the loads as the kinematics,
//! van den Bogert & de Koning 1996; Kristianslund et al. 2012). Then linear interpolation at
//! the motion's times (the GRF is usually sampled faster: 600 Hz against 60 Hz in OpenSim's
//! Gait2392 example); outside the GRF's time range the load is zero, with a warning.

use super::assign::{interpolate, LoadedInterval};
use super::{GroundReactionError, GroundReactions};
use crate::signal::butterworth_zero_lag;
use nalgebra::Vector3;

/// Largest deviation of a GRF's sample times from a uniform grid, as a fraction of the mean
/// interval, that filtering accepts (files print times rounded: 0.0017, 0.0033, 0.005 at
/// 600 Hz deviate by 3 %).
pub const GRF_TIME_TOLERANCE: f64 = 0.2;

/// One body's load from one plate, at the motion's sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadSeries {
    /// The plate (index into the GRF's plates).
    pub plate: usize,
    /// The body loaded (1..=N).
    pub body: usize,
    /// F per motion sample: the force on the body, N, components in R.
    pub force: Vec<Vector3<f64>>,
    /// M_O per motion sample: the load's moment about R's origin O, N m, components in R.
    pub moment_O: Vec<Vector3<f64>>,
}

/// The measured loads of a trial, assigned to bodies and on the motion's time base: what
/// [`crate::inverse_motion::InverseSettings::measured`] applies.
#[derive(Debug, Clone, PartialEq)]
pub struct AssignedLoads {
    /// The motion's sample times, s (the loads are given at these).
    pub time_s: Vec<f64>,
    /// One series per (plate, body) pair.
    pub series: Vec<LoadSeries>,
    /// The loaded intervals and the bodies they went to.
    pub intervals: Vec<LoadedInterval>,
    /// Warnings (motion samples outside the GRF's time range, intervals outside the motion).
    pub warnings: Vec<String>,
}

/// The mean sampling rate (Hz) of `t`, after checking the times lie on a uniform grid within
/// [`GRF_TIME_TOLERANCE`] of an interval.
fn uniform_rate(t: &[f64]) -> Result<f64, GroundReactionError> {
    let n = t.len();
    if n < 3 {
        return Err(GroundReactionError::TooShort(n));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let worst = t
        .iter()
        .enumerate()
        .map(|(i, &ti)| (ti - (t[0] + i as f64 * dt)).abs())
        .fold(0.0, f64::max);
    if dt.is_nan() || dt <= 0.0 || worst > GRF_TIME_TOLERANCE * dt {
        return Err(GroundReactionError::NonUniform {
            interval_s: dt,
            deviation_s: worst,
        });
    }
    Ok(1.0 / dt)
}

/// The six columns (F, M_O) of plate `p` on the GRF's base, zero outside `runs`.
#[allow(clippy::needless_range_loop)] // six columns filled from one sample
fn zeroed_columns(grf: &GroundReactions, p: usize, runs: &[&LoadedInterval]) -> [Vec<f64>; 6] {
    let n = grf.time_s.len();
    let mut cols: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; n]);
    let plate = &grf.plates[p];
    for r in runs {
        for i in r.first..=r.last.min(n - 1) {
            let (f, m) = (plate.force[i], plate.moment_about_origin(i));
            for a in 0..3 {
                cols[a][i] = f[a];
                cols[3 + a][i] = m[a];
            }
        }
    }
    cols
}

/// The loads of `grf`'s plates on the bodies of `intervals`, filtered at `cutoff_hz` (`None`:
/// not filtered) and resampled at the motion's times `motion_time_s` (module doc).
pub fn assigned_loads(
    grf: &GroundReactions,
    intervals: Vec<LoadedInterval>,
    cutoff_hz: Option<f64>,
    motion_time_s: &[f64],
) -> Result<AssignedLoads, GroundReactionError> {
    let t = &grf.time_s;
    let rate = match cutoff_hz {
        Some(_) => Some(uniform_rate(t)?),
        None => None,
    };
    let mut pairs: Vec<(usize, usize)> = intervals.iter().map(|r| (r.plate, r.body)).collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut series = Vec::with_capacity(pairs.len());
    for (p, body) in pairs {
        let runs: Vec<&LoadedInterval> = intervals
            .iter()
            .filter(|r| r.plate == p && r.body == body)
            .collect();
        let mut cols = zeroed_columns(grf, p, &runs);
        if let (Some(fc), Some(hz)) = (cutoff_hz, rate) {
            for c in cols.iter_mut() {
                *c = butterworth_zero_lag(c, hz, fc)?;
            }
        }
        let vec3 = |o: usize| -> Vec<Vector3<f64>> {
            (0..t.len())
                .map(|i| Vector3::new(cols[o][i], cols[o + 1][i], cols[o + 2][i]))
                .collect()
        };
        let (f, m) = (vec3(0), vec3(3));
        let at = |v: &[Vector3<f64>], x: f64| interpolate(t, v, x).unwrap_or_else(Vector3::zeros);
        series.push(LoadSeries {
            plate: p,
            body,
            force: motion_time_s.iter().map(|&x| at(&f, x)).collect(),
            moment_O: motion_time_s.iter().map(|&x| at(&m, x)).collect(),
        });
    }
    let mut warnings = Vec::new();
    let outside = motion_time_s
        .iter()
        .filter(|&&x| t.is_empty() || x < t[0] || x > t[t.len() - 1])
        .count();
    if outside > 0 {
        warnings.push(format!(
            "{}: {outside} of the motion's {} samples lie outside the ground reactions' time range ({} s to {} s): no measured load is applied there",
            grf.source,
            motion_time_s.len(),
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(0.0)
        ));
    }
    Ok(AssignedLoads {
        time_s: motion_time_s.to_vec(),
        series,
        intervals,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_reaction::Plate;

    /// A plate at 1000 Hz for 1 s: F = (0, 0, 500) N from 0.2 s to 0.8 s at P = (1, 2, 0) m,
    /// free moment (0, 0, 3) N m; elsewhere a 5 N vertical force at a wild P (noise).
    fn step_plate() -> GroundReactions {
        let n = 1001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / 1000.0).collect();
        let on = |x: f64| (0.2..=0.8).contains(&x);
        GroundReactions {
            source: "step".into(),
            plates: vec![Plate {
                name: String::new(),
                force: t
                    .iter()
                    .map(|&x| Vector3::new(0.0, 0.0, if on(x) { 500.0 } else { 5.0 }))
                    .collect(),
                cop: t
                    .iter()
                    .map(|&x| {
                        if on(x) {
                            Vector3::new(1.0, 2.0, 0.0)
                        } else {
                            Vector3::new(50.0, -80.0, 0.0)
                        }
                    })
                    .collect(),
                free_moment: vec![Vector3::new(0.0, 0.0, 3.0); n],
            }],
            time_s: t,
        }
    }

    #[test]
    fn zeroed_filtered_and_resampled() {
        let g = step_plate();
        let iv = crate::ground_reaction::assign::assign_explicit(&g, &[Some(14)], 20.0);
        assert_eq!(iv.len(), 1);
        assert_eq!((iv[0].start_s, iv[0].end_s), (0.2, 0.8));
        // Motion samples at 64 Hz from -0.125 s to 1 s (exact in binary).
        let motion_t: Vec<f64> = (0..=72).map(|i| -0.125 + i as f64 / 64.0).collect();
        let raw = assigned_loads(&g, iv.clone(), None, &motion_t).unwrap();
        let s = &raw.series[0];
        // At t = 0.5 s (motion sample 40): F = 500 N up, M_O = P × F + T.
        let i = 40;
        assert_eq!(motion_t[i], 0.5);
        assert_eq!(s.force[i], Vector3::new(0.0, 0.0, 500.0));
        assert!((s.moment_O[i] - Vector3::new(1000.0, -500.0, 3.0)).norm() < 1e-9);
        // Before 0.2 s the 5 N noise at P = (50, -80) is not applied: zero.
        assert_eq!(s.force[10], Vector3::zeros());
        assert_eq!(s.moment_O[10], Vector3::zeros());
        // The 8 motion samples before 0 s: zero, and a warning.
        assert_eq!(s.force[3], Vector3::zeros());
        assert_eq!(raw.warnings.len(), 1, "{:?}", raw.warnings);
        assert!(
            raw.warnings[0].contains(": 8 of the motion's 73"),
            "{:?}",
            raw.warnings
        );
        // Filtered at 6 Hz: mid-stance unchanged (the step's edges are 0.3 s away, ~11 time
        // constants of the filter), the edges rounded.
        let f = assigned_loads(&g, iv, Some(6.0), &motion_t).unwrap();
        let s = &f.series[0];
        assert!((s.force[i].z - 500.0).abs() < 0.5, "{}", s.force[i].z);
        let edge = motion_t
            .iter()
            .position(|&x| (x - 0.2).abs() < 0.01)
            .unwrap();
        assert!(
            s.force[edge].z > 100.0 && s.force[edge].z < 400.0,
            "{}",
            s.force[edge].z
        );
    }

    #[test]
    fn non_uniform_times() {
        let mut g = step_plate();
        g.time_s[500] += 0.0005;
        let iv = crate::ground_reaction::assign::assign_explicit(&g, &[Some(14)], 20.0);
        assert!(matches!(
            assigned_loads(&g, iv.clone(), Some(6.0), &[0.5]),
            Err(GroundReactionError::NonUniform { .. })
        ));
        // Without the filter, any increasing times do.
        assert!(assigned_loads(&g, iv, None, &[0.5]).is_ok());
    }
}
