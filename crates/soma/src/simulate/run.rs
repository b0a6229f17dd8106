//! The run loop: integrate from the initial state to the end time, and hand a sample to the
//! recorder at every output time.

use super::dop853;
use super::integrate::{
    dense, dopri5_attempt, fsal, rk4_step, Attempt, Stages, Tolerances, DOPRI5_B,
};
use super::output::DRIFT_FLOOR_J;
use super::record::{Recorder, Sample};
use super::semi_implicit::{advance, StepControl};
use super::system::{state_len, Setup, SimError, System};
use crate::kinematics::Configuration;
use crate::model::Model;
use crate::rotation::{body_fixed_angles_unchecked, Sequence, SINGULARITY_TOLERANCE};
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// Adaptive Dormand-Prince 8(5,3) ([`super::dop853`]), dense output (order 7) at the output
    /// times.
    Dop853(Tolerances),
    /// Semi-implicit Euler with linearly implicit damping ([`super::semi_implicit`]), a fixed
    /// step, s.
    SemiImplicitEuler {
        /// The step, s.
        step: f64,
    },
    /// Semi-implicit Euler with step control ([`super::semi_implicit::StepControl`]): the
    /// step follows an estimate of each step's local error in the speeds, within
    /// [min_step, max_step]; one evaluation per step, no step redone.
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

/// The scratch space of an adaptive embedded pair; both share the run loop's step control,
/// output and driver handling.
enum Adaptive {
    Dopri5(Box<Stages>),
    Dop853(Box<dop853::Stages>),
}

/// The right-hand side F(t, x) into ẋ.
trait Rhs: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError> {}
impl<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>> Rhs for F {}

impl Adaptive {
    fn k0_mut(&mut self) -> &mut Vec<f64> {
        match self {
            Adaptive::Dopri5(s) => s.k0_mut(),
            Adaptive::Dop853(s) => s.k0_mut(),
        }
    }

    fn x_new(&self) -> &[f64] {
        match self {
            Adaptive::Dopri5(s) => &s.x_new,
            Adaptive::Dop853(s) => &s.x_new,
        }
    }

    fn attempt(
        &mut self,
        f: &mut impl Rhs,
        t: f64,
        x: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> Result<Attempt, SimError> {
        match self {
            Adaptive::Dopri5(s) => dopri5_attempt(f, t, x, h, tol, s),
            Adaptive::Dop853(s) => dop853::dop853_attempt(f, t, x, h, tol, s),
        }
    }

    /// Before the dense output of an accepted step: DOP853's 3 more stages (Dormand-Prince
    /// 5(4) prepared it in the step).
    fn prepare_dense(
        &mut self,
        f: &mut impl Rhs,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), SimError> {
        match self {
            Adaptive::Dopri5(_) => Ok(()),
            Adaptive::Dop853(s) => dop853::prepare_dense(f, t, x, h, s),
        }
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        match self {
            Adaptive::Dopri5(s) => dense(s, theta, out),
            Adaptive::Dop853(s) => dop853::dense(s, theta, out),
        }
    }

    fn fsal(&mut self) {
        match self {
            Adaptive::Dopri5(s) => fsal(s),
            Adaptive::Dop853(s) => dop853::fsal(s),
        }
    }

    /// Σ b_j p_j over the stages of an accepted step (`p[j]` a scalar's rate at stage j, `p[0]`
    /// at the step's start): the step's increment of that scalar's integral, divided by h, as
    /// if it were one more component of the state.
    fn quadrature(&self, p: &[f64; STAGE_SLOTS]) -> f64 {
        match self {
            Adaptive::Dopri5(_) => DOPRI5_B.iter().zip(p).map(|(b, p)| b * p).sum(),
            Adaptive::Dop853(_) => dop853::B.iter().map(|&(j, b)| b * p[j]).sum(),
        }
    }

    /// The stage evaluated at the accepted step's end (the next step's first).
    fn end_stage(&self) -> usize {
        match self {
            Adaptive::Dopri5(_) => 6,
            Adaptive::Dop853(_) => dop853::STAGES,
        }
    }
}

/// Room for the dissipated power at each stage of a step (DOP853's 12 and its end, its dense
/// output's 3 more).
const STAGE_SLOTS: usize = 16;

/// The work dissipated since t = 0 ([`super::record::EnergySample::dissipated`]), J, kept
/// along the run: the explicit methods add each step's quadrature of the dissipated power with
/// their own weights (the integral it would be as a component of the state); the semi-implicit
/// steps, which evaluate once at each step's start, the trapezoid between those evaluations.
#[derive(Debug, Clone, Copy, Default)]
struct Work {
    /// The work up to the current state, J.
    done: f64,
    /// The dissipated power at the current state, W (when `pending` is 0).
    power: f64,
    /// The length of the steps taken since the power was last known, s.
    pending: f64,
    /// The work at a sample inside a step (dense output), which `done` does not hold.
    at_sample: Option<f64>,
    /// E₀ of the balance: the first sample's stored energies, J.
    e0: Option<f64>,
}

impl Work {
    /// The dissipated power `p` at the current state is known: close the trapezoid of a
    /// semi-implicit step that ended here.
    fn arrive(&mut self, p: f64) {
        if self.pending > 0.0 {
            self.done += 0.5 * self.pending * (self.power + p);
            self.pending = 0.0;
        }
        self.power = p;
    }
}

/// The work of a step from (t0, w0) with power p0 to (t0 + h, w1) with power p1 at fraction θ
/// of it: the cubic Hermite interpolant of its values and rates.
fn hermite(w0: f64, w1: f64, p0: f64, p1: f64, h: f64, theta: f64) -> f64 {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    w0 * (2.0 * t3 - 3.0 * t2 + 1.0)
        + w1 * (3.0 * t2 - 2.0 * t3)
        + h * (p0 * (t3 - 2.0 * t2 + theta) + p1 * (t3 - t2))
}

/// The scratch space of the samples.
struct Sampler {
    /// Whether the recorder needs the speed rates ([`Recorder::needs_rates`]).
    rates: bool,
    /// The generalized coordinates (Bryant angles).
    q: Vec<f64>,
    /// Bodies at their Bryant singularity.
    singular: Vec<usize>,
    /// Passive plus driver moments.
    joint_moments: Vec<f64>,
    /// A sample of the current state waits for the next implicit step's evaluation.
    pending: bool,
    /// The time of the last sample recorded, s.
    last: f64,
    /// The work dissipated, and E₀ of the balance.
    work: Work,
}

impl Sampler {
    fn new<R: Recorder>(sys: &System, rec: &R) -> Sampler {
        let n = sys.model.len();
        Sampler {
            rates: rec.needs_rates(),
            q: vec![0.0; 3 * n + 3],
            singular: Vec::with_capacity(n),
            joint_moments: vec![0.0; 3 * n + 3],
            pending: false,
            last: 0.0,
            work: Work::default(),
        }
    }

    /// Hand the recorder the sample of state `x` at `t` (`dx` scratch of the state's length).
    /// A recorded sample becomes `last` and is reported to `progress`.
    fn record<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Result<(), SimError>, R::Error> {
        let with_rates = match sys.observe(t, x, self.rates, dx) {
            Ok(w) => w,
            Err(e) => return Ok(Err(e)),
        };
        if self.work.at_sample.is_none() {
            self.work.arrive(sys.dissipation);
        }
        self.emit(sys, t, x, with_rates, rec, progress)
    }

    /// The sample of an output time: left pending for the next implicit step's evaluation
    /// when `defer` (there is a next implicit step) and [`Sampler::can_reuse`], else
    /// [`Sampler::record`]ed now.
    #[allow(clippy::too_many_arguments)]
    fn output<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
        defer: bool,
    ) -> Result<Result<(), SimError>, R::Error> {
        if defer && self.can_reuse(sys) {
            self.pending = true;
            return Ok(Ok(()));
        }
        self.record(sys, t, x, dx, rec, progress)
    }

    /// Whether a sample can be read off the evaluation of an implicit step at its state
    /// ([`Sampler::emit_evaluated`]): the recorder needs no ẏ and nothing is driven, so that
    /// the sample has no part that depends on the dynamics.
    fn can_reuse(&self, sys: &System) -> bool {
        !self.rates && !sys.any_driven()
    }

    /// Hand the recorder the sample of state `x` at `t` from the evaluation `sys` holds,
    /// that of the implicit step from (t, x) ([`System::rhs_implicit`]), without evaluating
    /// again: its moments (before the step's -h K ŷ), contacts, energy and momentum are those
    /// of that state. Only when [`Sampler::can_reuse`].
    fn emit_evaluated<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Result<(), SimError>, R::Error> {
        self.emit(sys, t, x, false, rec, progress)
    }

    fn emit<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        with_rates: bool,
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Result<(), SimError>, R::Error> {
        let Sampler {
            q,
            singular,
            joint_moments,
            ..
        } = self;
        let n = sys.model.len();
        q[0..3].copy_from_slice(&x[0..3]);
        singular.clear();
        for i in 0..n {
            // Those of `angles_from_matrix_lenient` (body-fixed XYZ), without its check that
            // S_JK is a rotation: it comes from a unit quaternion of a finite state.
            let (a, margin) = body_fixed_angles_unchecked(Sequence::XYZ, &sys.cfg.S_JK[i]);
            if a.iter().any(|v| !v.is_finite()) {
                return Ok(Err(SimError::Diverged { t }));
            }
            q[3 * i + 3..3 * i + 6].copy_from_slice(&a);
            if margin < SINGULARITY_TOLERANCE {
                singular.push(i + 1);
            }
        }
        for ((j, passive), driver) in joint_moments
            .iter_mut()
            .zip(&sys.tau)
            .zip(&sys.driver_moments)
        {
            *j = passive + driver;
        }
        let m = sys.momenta();
        let mut energy = sys.energy();
        let w = &mut self.work;
        energy.dissipated = w.at_sample.take().unwrap_or(w.done);
        let stored = energy.total + energy.contact + energy.limit;
        let e0 = *w.e0.get_or_insert(stored);
        energy.balance = (stored + energy.dissipated - e0) / e0.abs().max(DRIFT_FLOOR_J);
        let sample = Sample {
            t,
            q,
            y: &sys.y,
            ydot: if with_rates { &sys.ydot } else { &[] },
            joint_moments,
            driver_moments: &sys.driver_moments,
            contacts: &sys.contacts,
            energy,
            mass_center: m.p_OG_0,
            linear_momentum: m.linear,
            angular_momentum: m.angular_about_mass_center,
            singular,
        };
        rec.record(&sample)?;
        self.last = t;
        progress(t);
        Ok(Ok(()))
    }
}

impl Sampler {
    /// A semi-implicit Euler step from (t, x) that first hands the recorder the sample of
    /// (t, x) when one is pending, read off the step's own evaluation
    /// ([`Sampler::emit_evaluated`]); if that evaluation fails, the sample comes from an
    /// explicit one, so that the results keep it. `progress` follows the samples recorded.
    #[allow(clippy::too_many_arguments)]
    fn implicit_step<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &mut [f64],
        h: f64,
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Result<(), SimError>, R::Error> {
        if let Err(e) = sys.rhs_implicit(t, x, h, dx) {
            self.settle(sys, t, x, dx, rec, progress)?;
            return Ok(Err(e));
        }
        self.work.arrive(sys.dissipation);
        if self.pending {
            self.pending = false;
            if let Err(e) = self.emit_evaluated(sys, t, x, rec, progress)? {
                return Ok(Err(e));
            }
        }
        let advanced = advance(sys, t, x, h, dx);
        self.work.pending += h;
        Ok(advanced)
    }

    /// Record a pending sample of (t, x) by an explicit evaluation (before the run ends
    /// early).
    fn settle<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), R::Error> {
        if self.pending {
            self.pending = false;
            // A sample that cannot be taken is left out: the run is ending anyway, at `last`.
            let _ = self.record(sys, t, x, dx, rec, progress)?;
        }
        Ok(())
    }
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
    let n = model.len();
    let len = state_len(n);
    let mut x = sys.pack(0.0, cfg0, y0);
    if settings.zero_initial_momentum {
        if let Err(e) = sys.zero_momentum_speeds(&mut x) {
            return Ok(Outcome::Failed { at: 0.0, error: e });
        }
    }
    let mut dx = vec![0.0; len];
    let mut sampler = Sampler::new(&sys, rec);
    let mut out = vec![0.0; len];
    let dt_out = 1.0 / settings.output_rate;
    let n_out = (settings.duration * settings.output_rate).round() as usize;
    let out_time = |i: usize| (i as f64 * dt_out).min(settings.duration);
    let mut evaluations = 0usize;
    let mut steps = 0usize;
    if let Err(e) = sampler.record(&mut sys, 0.0, &x, &mut dx, rec, progress)? {
        return Ok(Outcome::Failed { at: 0.0, error: e });
    }
    let mut stages = Stages::new(len);
    let mut t = 0.0;
    let mut next_out = 1usize;
    match settings.method {
        Method::SemiImplicitEulerAdaptive(tol) => {
            let yo = len - (3 * n + 3);
            let mut control = StepControl::new(3 * n + 3, tol);
            while next_out <= n_out {
                let to = out_time(next_out);
                loop {
                    if stop.load(Ordering::Relaxed) {
                        sampler.settle(&mut sys, t, &x, &mut dx, rec, progress)?;
                        return Ok(Outcome::Interrupted { at: sampler.last });
                    }
                    let (h, ends) = control.next_step(t, to);
                    evaluations += 1;
                    let stepped =
                        sampler.implicit_step(&mut sys, t, &mut x, h, &mut dx, rec, progress)?;
                    if let Err(e) = stepped {
                        return Ok(Outcome::Failed {
                            at: sampler.last,
                            error: e,
                        });
                    }
                    steps += 1;
                    control.update(&dx[yo..], &x[yo..], h, ends && h < control.h);
                    t = if ends { to } else { t + h };
                    sys.normalize(&mut x);
                    sys.apply_drivers_to_state(t, &mut x);
                    if ends {
                        break;
                    }
                }
                let defer = next_out < n_out;
                if let Err(e) = sampler.output(&mut sys, t, &x, &mut dx, rec, progress, defer)? {
                    return Ok(Outcome::Failed {
                        at: sampler.last,
                        error: e,
                    });
                }
                next_out += 1;
            }
        }
        Method::Rk4 { step } | Method::SemiImplicitEuler { step } => {
            let implicit = matches!(settings.method, Method::SemiImplicitEuler { .. });
            let (h0, per_out) = fitted_step(step, settings.output_rate);
            let total = fixed_steps(settings.duration, h0) as usize;
            for i in 0..total {
                // The last step ends at the duration.
                let last_step = i + 1 == total;
                let h = if last_step {
                    settings.duration - i as f64 * h0
                } else {
                    h0
                };
                if stop.load(Ordering::Relaxed) {
                    sampler.settle(&mut sys, t, &x, &mut dx, rec, progress)?;
                    return Ok(Outcome::Interrupted { at: sampler.last });
                }
                let stepped = if implicit {
                    evaluations += 1;
                    sampler.implicit_step(&mut sys, t, &mut x, h, &mut dx, rec, progress)?
                } else {
                    let mut p = [0.0; 4];
                    let mut calls = 0;
                    let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
                        evaluations += 1;
                        let r = sys.rhs(tt, xx, d);
                        p[calls.min(3)] = sys.dissipation;
                        calls += 1;
                        r
                    };
                    let stepped = rk4_step(&mut f, t, &mut x, h, &mut stages);
                    sampler.work.done += h / 6.0 * (p[0] + 2.0 * (p[1] + p[2]) + p[3]);
                    stepped
                };
                if let Err(e) = stepped {
                    return Ok(Outcome::Failed {
                        at: sampler.last,
                        error: e,
                    });
                }
                steps += 1;
                t = if last_step {
                    settings.duration
                } else {
                    (i + 1) as f64 * h0
                };
                sys.normalize(&mut x);
                sys.apply_drivers_to_state(t, &mut x);
                if (i + 1) % per_out == 0 || last_step {
                    let defer = implicit && !last_step;
                    if let Err(e) =
                        sampler.output(&mut sys, t, &x, &mut dx, rec, progress, defer)?
                    {
                        return Ok(Outcome::Failed {
                            at: sampler.last,
                            error: e,
                        });
                    }
                }
            }
        }
        Method::Dopri5(tol) | Method::Dop853(tol) => {
            let mut pair = match settings.method {
                Method::Dop853(_) => Adaptive::Dop853(Box::new(dop853::Stages::new(len))),
                _ => Adaptive::Dopri5(Box::new(stages)),
            };
            let mut h = (tol.max_step).min(1e-3).min(settings.duration.max(1e-12));
            if let Err(e) = sys.rhs(0.0, &x, pair.k0_mut()) {
                return Ok(Outcome::Failed { at: 0.0, error: e });
            }
            evaluations += 1;
            // The dissipated power at each stage of the step (`[0]` at its start).
            let mut p = [0.0; STAGE_SLOTS];
            p[0] = sys.dissipation;
            while t < settings.duration && next_out <= n_out {
                if stop.load(Ordering::Relaxed) {
                    return Ok(Outcome::Interrupted { at: sampler.last });
                }
                h = h.min(settings.duration - t);
                let mut calls = 1;
                let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
                    evaluations += 1;
                    let r = sys.rhs(tt, xx, d);
                    p[calls.min(STAGE_SLOTS - 1)] = sys.dissipation;
                    calls += 1;
                    r
                };
                let a = match pair.attempt(&mut f, t, &x, h, &tol) {
                    Ok(a) => a,
                    Err(e) => {
                        // A failed stage (e.g. NaN): shrink the step and retry.
                        if h * 0.25 < tol.min_step {
                            return Ok(Outcome::Failed {
                                at: sampler.last,
                                error: SimError::Stalled {
                                    t,
                                    h,
                                    min: tol.min_step,
                                    cause: Box::new(e),
                                },
                            });
                        }
                        h *= 0.25;
                        continue;
                    }
                };
                if a.error <= 1.0 {
                    let t_new = t + h;
                    let (w0, p0, p1) = (sampler.work.done, p[0], p[pair.end_stage()]);
                    let w1 = w0 + h * pair.quadrature(&p);
                    // Outputs inside the step, by dense output.
                    let due =
                        |i: usize| i <= n_out && out_time(i) <= t_new + 1e-12 * t_new.max(1.0);
                    if due(next_out) {
                        let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
                            evaluations += 1;
                            sys.rhs(tt, xx, d)
                        };
                        if let Err(e) = pair.prepare_dense(&mut f, t, &x, h) {
                            return Ok(Outcome::Failed {
                                at: sampler.last,
                                error: e,
                            });
                        }
                    }
                    while due(next_out) {
                        let to = out_time(next_out);
                        let theta = ((to - t) / h).clamp(0.0, 1.0);
                        pair.dense(theta, &mut out);
                        sys.normalize(&mut out);
                        sys.apply_drivers_to_state(to, &mut out);
                        sampler.work.at_sample = Some(hermite(w0, w1, p0, p1, h, theta));
                        if let Err(e) =
                            sampler.record(&mut sys, to, &out, &mut dx, rec, progress)?
                        {
                            return Ok(Outcome::Failed {
                                at: sampler.last,
                                error: e,
                            });
                        }
                        next_out += 1;
                    }
                    t = t_new;
                    x.copy_from_slice(pair.x_new());
                    steps += 1;
                    sampler.work.done = w1;
                    p[0] = p1;
                    // First same as last: the last stage is ẋ at the new state, unless the
                    // quaternions have drifted from unit length (the dynamics normalize them
                    // anyway): then they are renormalized and k1 is evaluated afresh. The driven
                    // coordinates are integrated from their prescribed accelerations (within
                    // the tolerances) and set exactly at each output.
                    if sys.normalize_if_drifted(&mut x, 1e-9) {
                        evaluations += 1;
                        if let Err(e) = sys.rhs(t, &x, pair.k0_mut()) {
                            return Ok(Outcome::Failed {
                                at: sampler.last,
                                error: e,
                            });
                        }
                        p[0] = sys.dissipation;
                    } else {
                        pair.fsal();
                    }
                } else if a.next_h < tol.min_step {
                    return Ok(Outcome::Failed {
                        at: sampler.last,
                        error: SimError::StepTooSmall {
                            t,
                            h: a.next_h,
                            min: tol.min_step,
                        },
                    });
                }
                h = a.next_h;
            }
        }
    }
    Ok(Outcome::Completed { evaluations, steps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::scenario::BUILTIN_SCENARIOS;
    use crate::simulate::record::Memory;

    /// Memory that asks for the speed rates or not.
    struct Asking(Memory, bool);

    impl Recorder for Asking {
        type Error = std::convert::Infallible;
        fn record(&mut self, s: &Sample) -> Result<(), Self::Error> {
            if self.1 {
                assert_eq!(s.ydot.len(), s.y.len());
            }
            self.0.record(s)
        }
        fn needs_rates(&self) -> bool {
            self.1
        }
    }

    #[test]
    fn samples_without_rates_are_those_of_the_explicit_evaluation() {
        // Every built-in scenario (short), with every integrator: the samples of a recorder
        // that needs no rates equal, bit for bit, those taken after a full evaluation (with
        // the implicit steps and nothing driven, they are read off the next step's
        // evaluation).
        let methods = [
            None,
            Some(Method::Rk4 { step: 1e-4 }),
            Some(Method::SemiImplicitEuler { step: 1e-3 }),
            Some(Method::Dopri5(Tolerances {
                rtol: 1e-6,
                atol: 1e-8,
                max_step: 1e-2,
                min_step: 1e-12,
            })),
        ];
        let mut observed = 0;
        for b in BUILTIN_SCENARIOS {
            let (sc, y0) = crate::test_util::builtin_scenario(b.name);
            for method in methods {
                let settings = RunSettings {
                    duration: sc.settings.duration.min(0.3),
                    output_rate: 100.0,
                    method: method.unwrap_or(sc.settings.method),
                    ..sc.settings
                };
                let go = |rates: bool| {
                    let mut rec = Asking(Memory::default(), rates);
                    let outcome = run(
                        &sc.model,
                        &sc.setup,
                        &sc.initial.configuration,
                        &y0,
                        &settings,
                        &mut rec,
                        &AtomicBool::new(false),
                        &mut |_| {},
                    )
                    .unwrap();
                    (outcome, rec.0)
                };
                let (full, cheap) = (go(true), go(false));
                assert!(cheap.1.t.len() > 10, "{}", b.name);
                assert_eq!(full, cheap, "{} {method:?}", b.name);
                if sc.setup.drivers.is_empty() {
                    observed += 1;
                }
            }
        }
        assert!(observed >= 6, "{observed}");
    }

    #[test]
    fn an_interrupted_implicit_run_keeps_every_sample_up_to_its_stop() {
        // The samples of the implicit steps are recorded from the next step's evaluation (a
        // stop seen while one is pending records it by an explicit evaluation first): the
        // interrupted run's samples are those of the uninterrupted run up to the time it
        // names.
        let (sc, y0) = crate::test_util::builtin_scenario("fall");
        for method in [sc.settings.method, Method::SemiImplicitEuler { step: 1e-3 }] {
            let settings = RunSettings {
                duration: 0.3,
                method,
                ..sc.settings
            };
            let go = |stop_at: f64| {
                let mut rec = Memory::default();
                let stop = AtomicBool::new(false);
                let outcome = run(
                    &sc.model,
                    &sc.setup,
                    &sc.initial.configuration,
                    &y0,
                    &settings,
                    &mut rec,
                    &stop,
                    &mut |t| {
                        if t >= stop_at {
                            stop.store(true, Ordering::Relaxed);
                        }
                    },
                )
                .unwrap();
                (outcome, rec)
            };
            let (_, full) = go(f64::INFINITY);
            let (outcome, part) = go(0.1);
            let Outcome::Interrupted { at } = outcome else {
                panic!("{outcome:?}")
            };
            assert_eq!(part.t.last(), Some(&at), "{method:?}");
            assert!((0.1..=0.11).contains(&at), "{method:?}: stopped at {at}");
            let k = part.t.len();
            assert_eq!(part.t[..], full.t[..k]);
            assert_eq!(part.q[..], full.q[..k]);
            assert_eq!(part.energy[..], full.energy[..k]);
        }
    }
}
