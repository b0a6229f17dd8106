//! Zero-lag low-pass Butterworth filter: a 2nd-order Butterworth section (bilinear transform
//! with pre-warping) run forward and then backward over the samples, so that the phase lag
//! cancels and the result is a 4th-order zero-lag filter (Winter, *Biomechanics and Motor
//! Control of Human Movement*, 4th ed., 2009, section 3.4).
//!
//! The double pass sharpens the cut-off: run twice, a filter designed for f_c is −6 dB there.
//! So that the zero-lag filter is −3 dB at the requested cut-off, the single pass is designed
//! at `f_c / C` with `C = (2^(1/2) − 1)^(1/4) ≈ 0.802` (Winter's correction for two passes).
//!
//! The ends: the samples are extended at each end by an odd reflection about the end value
//! (`2 x0 − x_k`), as long as the filter's settling time (`3 fs / fc` samples, at least 9 and
//! at most the signal's length − 1), and the filter's state starts at rest on the first value, so
//! that a signal with a slope at its end is not pulled toward zero.

use thiserror::Error;

/// Winter's cut-off correction for a 2nd-order filter run twice: (√2 − 1)^(1/4).
pub const DOUBLE_PASS_CORRECTION: f64 = 0.802_265_769_9;

/// A filter that cannot be applied.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FilterError {
    /// A cut-off that is not positive, or at or above the Nyquist frequency once corrected.
    #[error("cut-off {cutoff_hz} Hz: needs 0 < f_c and f_c / {DOUBLE_PASS_CORRECTION:.3} < fs / 2 = {nyquist_hz} Hz (sampling at {sample_hz} Hz)")]
    Cutoff {
        /// The requested cut-off, Hz.
        cutoff_hz: f64,
        /// The sampling frequency, Hz.
        sample_hz: f64,
        /// Half of it, Hz.
        nyquist_hz: f64,
    },
    /// Too few samples to filter.
    #[error("{0} samples: filtering needs at least 3")]
    TooShort(usize),
}

/// The coefficients (b0, b1, b2, a1, a2) of a 2nd-order low-pass Butterworth section of
/// cut-off `f` Hz at sampling rate `fs` Hz: y[n] = b0 x[n] + b1 x[n−1] + b2 x[n−2]
/// − a1 y[n−1] − a2 y[n−2].
fn section(f: f64, fs: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * f / fs).tan(); // pre-warped analogue cut-off
    let r2 = std::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + r2 * k + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - r2 * k + k * k) * norm,
    ]
}

fn pass(c: &[f64; 5], x: &mut [f64]) {
    let (mut x1, mut x2, mut y1, mut y2) = (x[0], x[0], x[0], x[0]);
    for v in x.iter_mut() {
        let x0 = *v;
        let y0 = c[0] * x0 + c[1] * x1 + c[2] * x2 - c[3] * y1 - c[4] * y2;
        x2 = x1;
        x1 = x0;
        y2 = y1;
        y1 = y0;
        *v = y0;
    }
}

/// Low-pass filter `x`, sampled at `sample_hz` Hz, with the zero-lag (forward and backward)
/// 4th-order Butterworth filter of cut-off `cutoff_hz` (−3 dB there, after the double-pass
/// correction). Returns the filtered samples (same length and unit as `x`).
pub fn butterworth_zero_lag(
    x: &[f64],
    sample_hz: f64,
    cutoff_hz: f64,
) -> Result<Vec<f64>, FilterError> {
    let single = cutoff_hz / DOUBLE_PASS_CORRECTION;
    if !(cutoff_hz > 0.0 && single < sample_hz / 2.0 && sample_hz.is_finite()) {
        return Err(FilterError::Cutoff {
            cutoff_hz,
            sample_hz,
            nyquist_hz: sample_hz / 2.0,
        });
    }
    let n = x.len();
    if n < 3 {
        return Err(FilterError::TooShort(n));
    }
    let pad = ((3.0 * sample_hz / cutoff_hz).ceil() as usize)
        .max(9)
        .min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    let c = section(single, sample_hz);
    pass(&c, &mut ext);
    ext.reverse();
    pass(&c, &mut ext);
    ext.reverse();
    Ok(ext[pad..pad + n].to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gain of the zero-lag filter on a long sinusoid, measured in the middle.
    fn gain(f: f64, fs: f64, fc: f64) -> f64 {
        let n = (20.0 * fs / f) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin())
            .collect();
        let y = butterworth_zero_lag(&x, fs, fc).unwrap();
        let mid = n / 4..3 * n / 4;
        let peak = |v: &[f64]| v[mid.clone()].iter().fold(0.0f64, |m, a| m.max(a.abs()));
        peak(&y) / peak(&x)
    }

    #[test]
    fn minus_3_db_at_the_cutoff_and_no_lag() {
        let (fs, fc) = (100.0, 6.0);
        let g = gain(fc, fs, fc);
        assert!(
            (g - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "gain at fc {g}"
        );
        assert!(gain(1.0, fs, fc) > 0.99);
        assert!(gain(20.0, fs, fc) < 0.02);
        // Zero lag: a 1 Hz sinusoid comes out in phase (peak at the same sample).
        let x: Vec<f64> = (0..500)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / fs).sin())
            .collect();
        let y = butterworth_zero_lag(&x, fs, fc).unwrap();
        let argmax = |v: &[f64]| (200..300).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
        assert_eq!(argmax(&x), argmax(&y));
    }

    #[test]
    fn a_line_passes_unchanged_to_the_ends() {
        let x: Vec<f64> = (0..50).map(|i| 0.3 + 0.02 * i as f64).collect();
        let y = butterworth_zero_lag(&x, 100.0, 6.0).unwrap();
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-8, "{a} {b}"); // measured: 1.1e-9 at the last sample
        }
    }

    #[test]
    fn bad_cutoffs_and_short_signals() {
        assert!(matches!(
            butterworth_zero_lag(&[1.0; 10], 100.0, 45.0),
            Err(FilterError::Cutoff { .. })
        ));
        assert!(matches!(
            butterworth_zero_lag(&[1.0; 10], 100.0, 0.0),
            Err(FilterError::Cutoff { .. })
        ));
        assert_eq!(
            butterworth_zero_lag(&[1.0; 2], 100.0, 6.0),
            Err(FilterError::TooShort(2))
        );
    }
}
