//! A run: integrate from the initial state to the end time by the chosen [`Method`], and hand
//! a sample to the recorder at every output time (the driver loop and its steppers are in the
//! engine's private `stepper` module, the samples in `sampler`).

use super::integrator::{Dop853, Dopri5, EmbeddedPair, Tolerances};
use super::record::Recorder;
use super::sampler::{Sampler, Stop};
use super::stepper::{drive, Clock, Embedded, Ended, Fixed, ImplicitAdaptive, RunState};
use super::system::{Setup, SimError, System};
use crate::kinematics::Configuration;
use crate::model::Model;
use std::sync::atomic::AtomicBool;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical Runge-Kutta 4 with a fixed step, s.
    Rk4 {
        /// The step, s.
        step: f64,
    },
    /// Adaptive Dormand-Prince 5(4), dense output at the output times.
    Dopri5(Tolerances),
    /// Adaptive Dormand-Prince 8(5,3) "DOP853" (Hairer, Nørsett & Wanner II.10), dense output
    /// (order 7) at the output times.
    Dop853(Tolerances),
    /// Semi-implicit Euler with linearly implicit damping and stiffness (MuJoCo's implicit
    /// scheme extended to the springs, limits and contacts), a fixed step, s.
    SemiImplicitEuler {
        /// The step, s.
        step: f64,
    },
    /// Semi-implicit Euler with step control: the step follows an estimate of each step's
    /// local error in the speeds, within [min_step, max_step]; one evaluation per step, no
    /// step redone.
    SemiImplicitEulerAdaptive(Tolerances),
}

/// Time span, output rate and method of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Start with the free speeds that make the free coordinates' generalized momenta zero
    /// (see [`System::zero_momentum_speeds`]) instead of the given ones.
    pub zero_initial_momentum: bool,
    /// Duration, s.
    pub duration: f64,
    /// Output samples per second.
    pub output_rate: f64,
    /// The integrator.
    pub method: Method,
}

impl RunSettings {
    /// The fixed step of `rk4` and `semi-implicit-euler` and the steps per output interval:
    /// the requested step is the largest; it is reduced to (1 / output_rate) / m with m the
    /// least whole number of steps that fit in it, so that every output time ends a step (the
    /// run's last step ends at `duration`). None for the adaptive methods.
    pub fn fixed_step(&self) -> Option<(f64, usize)> {
        match self.method {
            Method::Rk4 { step } | Method::SemiImplicitEuler { step } => {
                Some(fitted_step(step, self.output_rate))
            }
            Method::Dopri5(_) | Method::Dop853(_) | Method::SemiImplicitEulerAdaptive(_) => None,
        }
    }
}

/// [`RunSettings::fixed_step`] for a requested `step` and `output_rate`.
fn fitted_step(step: f64, output_rate: f64) -> (f64, usize) {
    let m = steps_per_output(step, output_rate);
    (1.0 / output_rate / m, m as usize)
}

/// The whole number m of fixed steps per output interval for a requested `step` (s) and
/// `output_rate` (Hz): the least that makes a step of at most `step`. As a float, so that an
/// absurd request does not overflow ([`super::work`] estimates with it).
pub(crate) fn steps_per_output(step: f64, output_rate: f64) -> f64 {
    fixed_steps(1.0 / output_rate, step)
}

/// The number of fixed steps of length `h` (the last one shorter) that end at `duration`, s.
/// The tolerance keeps a step that divides the duration up to rounding whole.
pub(crate) fn fixed_steps(duration: f64, h: f64) -> f64 {
    ((duration / h) * (1.0 - 1e-12)).ceil().max(1.0)
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It reached the end time.
    Completed {
        /// Right-hand-side evaluations.
        evaluations: usize,
        /// Steps taken (accepted).
        steps: usize,
    },
    /// The stop flag was raised (Ctrl-C); the results up to `at` are valid.
    Interrupted {
        /// The last output time.
        at: f64,
    },
    /// The simulation failed; the results up to the last output time are valid.
    Failed {
        /// The last output time recorded.
        at: f64,
        /// Why.
        error: SimError,
    },
}

/// Simulate `model` under `setup` from (cfg0, y0) at t = 0. `stop` ends the run early with a
/// valid result; `progress` is called with the simulated time after each output. Errors of the
/// recorder (e.g. a full disk) end the run at once.
#[allow(clippy::too_many_arguments)]
pub fn run<R: Recorder>(
    model: &Model,
    setup: &Setup,
    cfg0: &Configuration,
    y0: &[f64],
    settings: &RunSettings,
    rec: &mut R,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(f64),
) -> Result<Outcome, R::Error> {
    let mut sys = System::new(model, setup);
    let x = sys.pack(0.0, cfg0, y0);
    let sampler = Sampler::new(&sys, rec);
    let mut run = RunState {
        sys,
        dx: vec![0.0; x.len()],
        x,
        sampler,
        rec,
        progress,
        clock: Clock {
            dt_out: 1.0 / settings.output_rate,
            n_out: (settings.duration * settings.output_rate).round() as usize,
            duration: settings.duration,
        },
        t: 0.0,
        next_out: 1,
        evaluations: 0,
        steps: 0,
    };
    match integrate(&mut run, settings, stop) {
        Ok(Ended::Completed) => Ok(Outcome::Completed {
            evaluations: run.evaluations,
            steps: run.steps,
        }),
        Ok(Ended::Interrupted) => Ok(Outcome::Interrupted {
            at: run.sampler.last,
        }),
        Err(Stop::Sim(error)) => Ok(Outcome::Failed {
            at: run.sampler.last,
            error,
        }),
        Err(Stop::Record(e)) => Err(e),
    }
}

/// The run from its first sample to its end, by the stepper of `settings.method`.
fn integrate<R: Recorder>(
    run: &mut RunState<'_, '_, R>,
    settings: &RunSettings,
    stop: &AtomicBool,
) -> Result<Ended, Stop<R::Error>> {
    run.start(settings.zero_initial_momentum)?;
    let len = run.x.len();
    match settings.method {
        Method::Rk4 { step } | Method::SemiImplicitEuler { step } => {
            let implicit = matches!(settings.method, Method::SemiImplicitEuler { .. });
            let (h0, per_out) = fitted_step(step, settings.output_rate);
            let total = fixed_steps(settings.duration, h0) as usize;
            let mut fixed = Fixed::new(implicit, h0, per_out, total, len);
            drive(run, &mut fixed, stop)
        }
        Method::SemiImplicitEulerAdaptive(tol) => {
            drive(run, &mut ImplicitAdaptive::new(&run.sys, tol), stop)
        }
        Method::Dopri5(tol) => embedded::<Dopri5, R>(run, tol, stop),
        Method::Dop853(tol) => embedded::<Dop853, R>(run, tol, stop),
    }
}

/// The run by the embedded pair `P`.
fn embedded<P: EmbeddedPair, R: Recorder>(
    run: &mut RunState<'_, '_, R>,
    tol: Tolerances,
    stop: &AtomicBool,
) -> Result<Ended, Stop<R::Error>> {
    let mut stepper = Embedded::<P>::start(run, tol)?;
    drive(run, &mut stepper, stop)
}

#[cfg(test)]
mod tests;
