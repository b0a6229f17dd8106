//! What a run will cost, estimated before it starts: the output rows, the bytes of the
//! results files and the integration steps; and the check that refuses an absurd request
//! (`output_rate = 1e12`, a duration of 1e12 s, a fixed step of 1e-12 s, a `min_step` the
//! time cannot resolve) with the estimate in the message, instead of filling a disk or never
//! ending.
//!
//! Counts are floats: the requests being checked may exceed any integer type.

use super::run::{fixed_steps, steps_per_output, Method, RunSettings};
use thiserror::Error;

/// The default limit of the results files' size, bytes (4 GB): a 60 s run of the 17-segment
/// model sampled at 1000 Hz writes about 0.4 GB.
pub const DEFAULT_MAX_OUTPUT_BYTES: f64 = 4e9;

/// The default limit of the integration steps (1e9): a 60 s run with a fixed step of 1e-5 s
/// takes 6e6.
pub const DEFAULT_MAX_STEPS: f64 = 1e9;

/// The size of one output row of the results a run writes, for the estimate: the writer's
/// layout gives it (`crate::results::row_size`), so the engine knows no file format.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowSize {
    /// The numbers in one row of all the streamed files together, times included.
    pub numbers: usize,
    /// The bytes of one number with its separator.
    pub bytes_per_number: f64,
}

/// The estimated cost of a run ([`estimate_work`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkEstimate {
    /// Output samples, the rows of each file: round(duration × output_rate) + 1.
    pub rows: f64,
    /// The numbers in one row of all the files together ([`RowSize::numbers`]).
    pub numbers_per_row: usize,
    /// The size of the streamed results files, bytes: rows × numbers per row ×
    /// [`RowSize::bytes_per_number`] (the plots and summaries add a few hundred kB at most).
    pub bytes: f64,
    /// Integration steps: exact for the fixed-step methods (`rk4`, `semi-implicit-euler`),
    /// a lower bound for the adaptive ones (duration / max_step, and for
    /// `semi-implicit-euler-adaptive`, whose steps end at the output times, at least one per
    /// output interval).
    pub steps: f64,
    /// Whether [`WorkEstimate::steps`] is exact (fixed step) or a lower bound (adaptive).
    pub steps_exact: bool,
}

/// The limits a run is checked against ([`WorkEstimate::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkLimits {
    /// The largest size of the results files, bytes.
    pub max_bytes: f64,
    /// The most integration steps.
    pub max_steps: f64,
}

impl Default for WorkLimits {
    fn default() -> WorkLimits {
        WorkLimits {
            max_bytes: DEFAULT_MAX_OUTPUT_BYTES,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

/// A request refused by [`WorkEstimate::check`]: the keys, the estimate and the limit.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorkError {
    /// The results files would be larger than the limit.
    #[error("duration {} s at output_rate {} Hz gives {rows:.4e} output rows of {numbers} numbers, about {gb:.4e} GB of results files, more than the limit of {limit_gb} GB", num(*.duration), num(*.output_rate), gb = bytes / 1e9, limit_gb = limit / 1e9)]
    Output {
        /// The duration, s.
        duration: f64,
        /// The output rate, Hz.
        output_rate: f64,
        /// The estimated rows.
        rows: f64,
        /// Numbers per row.
        numbers: usize,
        /// The estimated size, bytes.
        bytes: f64,
        /// The limit, bytes.
        limit: f64,
    },
    /// The run would take more integration steps than the limit.
    #[error("duration {} s with {step}: {}{steps:.4e} integration steps, more than the limit of {limit:e}", num(*.duration), if *.exact { "" } else { "at least " })]
    Steps {
        /// The duration, s.
        duration: f64,
        /// The key and value that set the step, e.g. `integrator.step 1e-12 s`.
        step: String,
        /// The estimated steps.
        steps: f64,
        /// Whether the count is exact (else a lower bound).
        exact: bool,
        /// The limit.
        limit: f64,
    },
    /// The smallest step would not advance the time near the end time: the run could
    /// shrink its step to one that never ends.
    #[error("integrator.min_step {} s: too small for the end time {} s (a step shorter than {least:e} s, the spacing of doubles there, does not advance the time), so the run could shrink its step to one that never ends; use at least {least:e} s", num(*.min_step), num(*.duration), least = resolvable_step(*.duration))]
    MinStep {
        /// `integrator.min_step`, s.
        min_step: f64,
        /// The duration, s.
        duration: f64,
    },
}

/// A number as written in a message: plain in [1e-3, 1e6), else in scientific notation.
fn num(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The least step, s, that advances any time up to `t_end`: one unit in the last place of
/// `t_end` (a double's spacing there).
fn resolvable_step(t_end: f64) -> f64 {
    if t_end > 0.0 && t_end.is_finite() {
        f64::from_bits(t_end.to_bits() + 1) - t_end
    } else {
        f64::MIN_POSITIVE
    }
}

/// Estimate the cost of a run with `settings` whose results rows are of size `row` (see
/// [`WorkEstimate`]).
pub fn estimate_work(settings: &RunSettings, row: RowSize) -> WorkEstimate {
    let (duration, rate) = (settings.duration, settings.output_rate);
    let outputs = (duration * rate).round();
    let rows = outputs + 1.0;
    let numbers = row.numbers;
    let bytes = rows * numbers as f64 * row.bytes_per_number;
    let (steps, steps_exact) = match settings.method {
        Method::Rk4 { step } | Method::SemiImplicitEuler { step } => {
            let h = 1.0 / rate / steps_per_output(step, rate);
            (fixed_steps(duration, h), true)
        }
        Method::SemiImplicitEulerAdaptive(t) => ((duration / t.max_step).max(outputs), false),
        Method::Dopri5(t) | Method::Dop853(t) => ((duration / t.max_step).max(1.0), false),
    };
    WorkEstimate {
        rows,
        numbers_per_row: numbers,
        bytes,
        steps,
        steps_exact,
    }
}

impl WorkEstimate {
    /// Refuse a run of `settings` (those estimated) that exceeds `limits`, or whose
    /// `min_step` the time cannot resolve at the end time: the size first, then the steps,
    /// then the smallest step.
    pub fn check(&self, settings: &RunSettings, limits: &WorkLimits) -> Result<(), WorkError> {
        let duration = settings.duration;
        if self.bytes.is_nan() || self.bytes > limits.max_bytes {
            return Err(WorkError::Output {
                duration,
                output_rate: settings.output_rate,
                rows: self.rows,
                numbers: self.numbers_per_row,
                bytes: self.bytes,
                limit: limits.max_bytes,
            });
        }
        if self.steps.is_nan() || self.steps > limits.max_steps {
            let step = match settings.method {
                Method::Rk4 { step } | Method::SemiImplicitEuler { step } => {
                    match settings.fixed_step() {
                        Some((h, _)) if h < step => format!(
                            "integrator.step {} s (fitted to {} s by output_rate {} Hz)",
                            num(step),
                            num(h),
                            num(settings.output_rate)
                        ),
                        _ => format!("integrator.step {} s", num(step)),
                    }
                }
                Method::SemiImplicitEulerAdaptive(t) | Method::Dopri5(t) | Method::Dop853(t) => {
                    format!("integrator.max_step {} s", num(t.max_step))
                }
            };
            return Err(WorkError::Steps {
                duration,
                step,
                steps: self.steps,
                exact: self.steps_exact,
                limit: limits.max_steps,
            });
        }
        if let Method::SemiImplicitEulerAdaptive(t) | Method::Dopri5(t) | Method::Dop853(t) =
            settings.method
        {
            if t.min_step < resolvable_step(duration) {
                return Err(WorkError::MinStep {
                    min_step: t.min_step,
                    duration,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::integrate::Tolerances;
    use crate::test_util::builtin_scenario;

    fn check(name: &str, edit: impl FnOnce(&mut RunSettings)) -> Result<WorkEstimate, WorkError> {
        let (sc, _) = builtin_scenario(name);
        let mut settings = sc.settings;
        edit(&mut settings);
        let row = crate::results::row_size(&sc.model, sc.setup.contacts.len(), None);
        let e = estimate_work(&settings, row);
        e.check(&settings, &WorkLimits::default()).map(|()| e)
    }

    #[test]
    fn a_60_s_fall_at_1000_hz_is_allowed() {
        let e = check("fall", |s| {
            s.duration = 60.0;
            s.output_rate = 1000.0;
        })
        .expect("allowed");
        assert_eq!(e.rows, 60001.0);
        assert!(e.bytes < 1e9, "{} bytes", e.bytes);
        for name in ["fall", "self-rotation", "drop", "lift"] {
            check(name, |_| {}).expect(name);
        }
    }

    #[test]
    fn output_rate_1e12_is_refused_with_the_estimate() {
        let err = check("fall", |s| s.output_rate = 1e12).expect_err("refused");
        let text = err.to_string();
        assert!(matches!(err, WorkError::Output { .. }), "{text}");
        assert!(text.contains("output_rate 1e12 Hz"), "{text}");
        assert!(text.contains("3.0000e12 output rows"), "{text}");
        assert!(text.contains("limit of 4 GB"), "{text}");
    }

    #[test]
    fn duration_1e12_is_refused_with_the_estimate() {
        let err = check("fall", |s| s.duration = 1e12).expect_err("refused");
        assert!(matches!(err, WorkError::Output { .. }), "{err}");
        assert!(err.to_string().contains("1.0000e14 output rows"), "{err}");
    }

    #[test]
    fn rk4_step_1e_12_is_refused_with_the_estimate() {
        let err = check("fall", |s| s.method = Method::Rk4 { step: 1e-12 }).expect_err("refused");
        let text = err.to_string();
        assert!(
            matches!(err, WorkError::Steps { exact: true, .. }),
            "{text}"
        );
        assert!(text.contains("integrator.step 1e-12 s"), "{text}");
        assert!(text.contains(": 3.0000e12 integration steps"), "{text}");
    }

    #[test]
    fn min_step_and_max_step_1e_300_are_refused() {
        let tiny = Tolerances {
            rtol: 1e-6,
            atol: 1e-8,
            max_step: 1e-300,
            min_step: 1e-300,
        };
        for method in [
            Method::Dopri5(tiny),
            Method::Dop853(tiny),
            Method::SemiImplicitEulerAdaptive(tiny),
        ] {
            let err = check("fall", |s| s.method = method).expect_err("refused");
            assert!(
                matches!(err, WorkError::Steps { exact: false, .. }),
                "{err}"
            );
            assert!(err.to_string().contains("at least 3.0000e300"), "{err}");
        }
        // A reasonable largest step but a smallest one the end time cannot resolve.
        let err = check("fall", |s| {
            s.method = Method::Dopri5(Tolerances {
                max_step: 1e-2,
                ..tiny
            })
        })
        .expect_err("refused");
        assert!(matches!(err, WorkError::MinStep { .. }), "{err}");
        assert!(
            err.to_string().contains("integrator.min_step 1e-300 s"),
            "{err}"
        );
        // The defaults resolve.
        check("self-rotation", |s| s.duration = 1e3).expect("the default min_step resolves");
        assert_eq!(resolvable_step(1.0), f64::EPSILON);
        assert_eq!(3.0 + resolvable_step(3.0) / 2.0, 3.0);
        assert!(
            3.0 - resolvable_step(3.0) / 2.0 + resolvable_step(3.0)
                > 3.0 - resolvable_step(3.0) / 2.0
        );
    }
}
