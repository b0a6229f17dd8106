//! The one driver loop of a run ([`drive`]) over a [`Stepper`]: the fixed-step methods
//! ([`Fixed`]: RK4 and semi-implicit Euler), semi-implicit Euler with step control
//! ([`ImplicitAdaptive`]), and the embedded Dormand-Prince pairs with dense output
//! ([`Embedded`]). Each step hands the recorder the samples of the output times it reaches.

use super::integrator::semi_implicit::StepControl;
use super::integrator::{EmbeddedPair, Rk4, Tolerances, STAGE_SLOTS};
use super::record::Recorder;
use super::sampler::{hermite, Sampler, Stop};
use super::system::{SimError, System};
use std::sync::atomic::{AtomicBool, Ordering};

/// The output times of a run: t_i = min(i / output_rate, duration), i = 0..=n_out.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clock {
    /// The output interval 1 / output_rate, s.
    pub(crate) dt_out: f64,
    /// The number of the last output time, round(duration × output_rate).
    pub(crate) n_out: usize,
    /// The end time, s.
    pub(crate) duration: f64,
}

impl Clock {
    /// Output time number `i`, s.
    fn time(&self, i: usize) -> f64 {
        (i as f64 * self.dt_out).min(self.duration)
    }
}

/// The state of a run that every stepper advances: the system and its state, the samples and
/// their recorder, the time and the counts.
pub(crate) struct RunState<'r, 'a, R: Recorder> {
    pub(crate) sys: System<'a>,
    /// The state x at `t`.
    pub(crate) x: Vec<f64>,
    /// Scratch of the state's length (ẋ).
    pub(crate) dx: Vec<f64>,
    pub(crate) sampler: Sampler,
    pub(crate) rec: &'r mut R,
    pub(crate) progress: &'r mut dyn FnMut(f64),
    pub(crate) clock: Clock,
    /// The time of `x`, s.
    pub(crate) t: f64,
    /// The number of the next output time.
    pub(crate) next_out: usize,
    /// Right-hand-side evaluations.
    pub(crate) evaluations: usize,
    /// Steps taken (accepted).
    pub(crate) steps: usize,
}

impl<R: Recorder> RunState<'_, '_, R> {
    /// The state at t = 0 (with the zero-momentum speeds when asked) and its sample.
    pub(crate) fn start(&mut self, zero_initial_momentum: bool) -> Result<(), Stop<R::Error>> {
        if zero_initial_momentum {
            self.sys.zero_momentum_speeds(&mut self.x)?;
        }
        let s = &mut self.sampler;
        s.record(
            &mut self.sys,
            0.0,
            &self.x,
            &mut self.dx,
            self.rec,
            self.progress,
        )
    }

    /// After a step that ends at `t`: count it, renormalize the quaternions and set the driven
    /// coordinates exactly.
    fn end_step(&mut self, t: f64) {
        self.steps += 1;
        self.t = t;
        self.sys.normalize(&mut self.x);
        self.sys.apply_drivers_to_state(t, &mut self.x);
    }

    /// The sample of the output time `t` reached ([`Sampler::output`]).
    fn output(&mut self, defer: bool) -> Result<(), Stop<R::Error>> {
        let s = &mut self.sampler;
        let (sys, x, dx) = (&mut self.sys, &self.x, &mut self.dx);
        s.output(sys, self.t, x, dx, self.rec, self.progress, defer)
    }

    /// A semi-implicit Euler step of length h from (t, x) ([`Sampler::implicit_step`]).
    fn implicit_step(&mut self, h: f64) -> Result<(), Stop<R::Error>> {
        self.evaluations += 1;
        let s = &mut self.sampler;
        let (sys, x, dx) = (&mut self.sys, &mut self.x, &mut self.dx);
        s.implicit_step(sys, self.t, x, h, dx, self.rec, self.progress)
    }
}

/// How the loop ended without an error.
pub(crate) enum Ended {
    /// At the end time.
    Completed,
    /// By the stop flag.
    Interrupted,
}

/// An integration method as the driver loop sees it.
pub(crate) trait Stepper {
    /// Whether the run has steps left.
    fn running<R: Recorder>(&self, run: &RunState<'_, '_, R>) -> bool;

    /// One step (for an adaptive method, one attempt), with the samples of the output times
    /// it reaches.
    fn step<R: Recorder>(&mut self, run: &mut RunState<'_, '_, R>) -> Result<(), Stop<R::Error>>;
}

/// The driver loop: step until the end, or until `stop` is raised (then a pending sample is
/// recorded first).
pub(crate) fn drive<R: Recorder>(
    run: &mut RunState<'_, '_, R>,
    stepper: &mut impl Stepper,
    stop: &AtomicBool,
) -> Result<Ended, Stop<R::Error>> {
    while stepper.running(run) {
        if stop.load(Ordering::Relaxed) {
            let s = &mut run.sampler;
            let (sys, x, dx) = (&mut run.sys, &run.x, &mut run.dx);
            s.settle(sys, run.t, x, dx, run.rec, run.progress)
                .map_err(Stop::Record)?;
            return Ok(Ended::Interrupted);
        }
        stepper.step(run)?;
    }
    Ok(Ended::Completed)
}

/// RK4 or semi-implicit Euler with a fixed step h0, `per_out` steps per output interval; the
/// run's last step ends at the duration.
pub(crate) struct Fixed {
    /// Semi-implicit Euler (else RK4).
    implicit: bool,
    h0: f64,
    per_out: usize,
    /// The number of steps.
    total: usize,
    /// The number of the next step.
    i: usize,
    rk4: Rk4,
}

impl Fixed {
    /// `total` steps of `h0` for states of length `len`, `per_out` per output interval.
    pub(crate) fn new(implicit: bool, h0: f64, per_out: usize, total: usize, len: usize) -> Fixed {
        Fixed {
            implicit,
            h0,
            per_out,
            total,
            i: 0,
            rk4: Rk4::new(len),
        }
    }

    /// An RK4 step of length h from (t, x), with the work dissipated along it (Simpson's rule
    /// on the stages' dissipated power, RK4's own weights).
    fn rk4_step<R: Recorder>(
        &mut self,
        run: &mut RunState<'_, '_, R>,
        h: f64,
    ) -> Result<(), SimError> {
        let mut p = [0.0; 4];
        let mut calls = 0;
        let (sys, evaluations) = (&mut run.sys, &mut run.evaluations);
        let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
            *evaluations += 1;
            let r = sys.rhs(tt, xx, d);
            p[calls.min(3)] = sys.dissipation;
            calls += 1;
            r
        };
        let stepped = self.rk4.step(&mut f, run.t, &mut run.x, h);
        run.sampler.work.done += h / 6.0 * (p[0] + 2.0 * (p[1] + p[2]) + p[3]);
        stepped
    }
}

impl Stepper for Fixed {
    fn running<R: Recorder>(&self, _: &RunState<'_, '_, R>) -> bool {
        self.i < self.total
    }

    fn step<R: Recorder>(&mut self, run: &mut RunState<'_, '_, R>) -> Result<(), Stop<R::Error>> {
        let i = self.i;
        // The last step ends at the duration.
        let last_step = i + 1 == self.total;
        let duration = run.clock.duration;
        let h = if last_step {
            duration - i as f64 * self.h0
        } else {
            self.h0
        };
        if self.implicit {
            run.implicit_step(h)?;
        } else {
            self.rk4_step(run, h)?;
        }
        run.end_step(if last_step {
            duration
        } else {
            (i + 1) as f64 * self.h0
        });
        self.i += 1;
        if (i + 1).is_multiple_of(self.per_out) || last_step {
            run.output(self.implicit && !last_step)?;
        }
        Ok(())
    }
}

/// Semi-implicit Euler with step control ([`StepControl`]): the steps end at the output times.
pub(crate) struct ImplicitAdaptive {
    control: StepControl,
    /// The offset of the speeds y in the state.
    yo: usize,
}

impl ImplicitAdaptive {
    /// For the state layout of `sys`'s model.
    pub(crate) fn new(sys: &System, tol: Tolerances) -> ImplicitAdaptive {
        let layout = sys.model.layout();
        ImplicitAdaptive {
            control: StepControl::new(layout.dof(), tol),
            yo: layout.speeds().start,
        }
    }
}

impl Stepper for ImplicitAdaptive {
    fn running<R: Recorder>(&self, run: &RunState<'_, '_, R>) -> bool {
        run.next_out <= run.clock.n_out
    }

    fn step<R: Recorder>(&mut self, run: &mut RunState<'_, '_, R>) -> Result<(), Stop<R::Error>> {
        let to = run.clock.time(run.next_out);
        let (h, ends) = self.control.next_step(run.t, to);
        run.implicit_step(h)?;
        let yo = self.yo;
        let shortened = ends && h < self.control.h;
        self.control
            .update(&run.dx[yo..], &run.x[yo..], h, shortened);
        run.end_step(if ends { to } else { run.t + h });
        if ends {
            run.output(run.next_out < run.clock.n_out)?;
            run.next_out += 1;
        }
        Ok(())
    }
}

/// An embedded Dormand-Prince pair `P` with error control, its samples by dense output.
pub(crate) struct Embedded<P> {
    pair: P,
    tol: Tolerances,
    /// The next step to try, s.
    h: f64,
    /// The dissipated power at each stage of the step (`[0]` at its start), W.
    p: [f64; STAGE_SLOTS],
    /// The dense output at an output time.
    out: Vec<f64>,
}

impl<P: EmbeddedPair> Embedded<P> {
    /// The pair at the run's start: k₁ = F(0, x₀), a first step of min(max_step, 1 ms).
    pub(crate) fn start<R: Recorder>(
        run: &mut RunState<'_, '_, R>,
        tol: Tolerances,
    ) -> Result<Embedded<P>, SimError> {
        let len = run.x.len();
        let mut pair = P::new(len);
        run.sys.rhs(0.0, &run.x, pair.k0_mut())?;
        run.evaluations += 1;
        let mut p = [0.0; STAGE_SLOTS];
        p[0] = run.sys.dissipation;
        Ok(Embedded {
            pair,
            tol,
            h: (tol.max_step).min(1e-3).min(run.clock.duration.max(1e-12)),
            p,
            out: vec![0.0; len],
        })
    }

    /// Attempt a step of `self.h` from (t, x), recording each stage's dissipated power.
    fn attempt<R: Recorder>(
        &mut self,
        run: &mut RunState<'_, '_, R>,
    ) -> Result<super::integrator::Attempt, SimError> {
        let mut calls = 1;
        let (sys, evaluations, p) = (&mut run.sys, &mut run.evaluations, &mut self.p);
        let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
            *evaluations += 1;
            let r = sys.rhs(tt, xx, d);
            p[calls.min(STAGE_SLOTS - 1)] = sys.dissipation;
            calls += 1;
            r
        };
        self.pair.attempt(&mut f, run.t, &run.x, self.h, &self.tol)
    }

    /// An accepted step of `self.h`: its samples, then the new state and the next step's k₁.
    fn accept<R: Recorder>(&mut self, run: &mut RunState<'_, '_, R>) -> Result<(), Stop<R::Error>> {
        let h = self.h;
        let t_new = run.t + h;
        let (w0, p0, p1) = (run.sampler.work.done, self.p[0], self.p[P::END_STAGE]);
        let w1 = w0 + h * self.pair.quadrature(&self.p);
        self.samples(run, t_new, [w0, w1, p0, p1])?;
        run.t = t_new;
        run.x.copy_from_slice(self.pair.x_new());
        run.steps += 1;
        run.sampler.work.done = w1;
        self.p[0] = p1;
        // First same as last: the last stage is ẋ at the new state, unless the quaternions
        // have drifted from unit length (the dynamics normalize them anyway): then they are
        // renormalized and k1 is evaluated afresh. The driven coordinates are integrated from
        // their prescribed accelerations (within the tolerances) and set exactly at each
        // output.
        if run.sys.normalize_if_drifted(&mut run.x, 1e-9) {
            run.evaluations += 1;
            run.sys.rhs(run.t, &run.x, self.pair.k0_mut())?;
            self.p[0] = run.sys.dissipation;
        } else {
            self.pair.fsal();
        }
        Ok(())
    }

    /// The samples of the output times inside the accepted step from t to `t_new`, by dense
    /// output; `work` = [w0, w1, p0, p1], the work at its ends and the power there.
    fn samples<R: Recorder>(
        &mut self,
        run: &mut RunState<'_, '_, R>,
        t_new: f64,
        work: [f64; 4],
    ) -> Result<(), Stop<R::Error>> {
        let [w0, w1, p0, p1] = work;
        let (t, h, clock) = (run.t, self.h, run.clock);
        let due = |i: usize| i <= clock.n_out && clock.time(i) <= t_new + 1e-12 * t_new.max(1.0);
        if due(run.next_out) {
            let (sys, evaluations) = (&mut run.sys, &mut run.evaluations);
            let mut f = |tt: f64, xx: &[f64], d: &mut [f64]| {
                *evaluations += 1;
                sys.rhs(tt, xx, d)
            };
            self.pair.prepare_dense(&mut f, t, &run.x, h)?;
        }
        while due(run.next_out) {
            let to = clock.time(run.next_out);
            let theta = ((to - t) / h).clamp(0.0, 1.0);
            self.pair.dense(theta, &mut self.out);
            run.sys.normalize(&mut self.out);
            run.sys.apply_drivers_to_state(to, &mut self.out);
            let s = &mut run.sampler;
            s.work.at_sample = Some(hermite(w0, w1, p0, p1, h, theta));
            s.record(
                &mut run.sys,
                to,
                &self.out,
                &mut run.dx,
                run.rec,
                run.progress,
            )?;
            run.next_out += 1;
        }
        Ok(())
    }
}

impl<P: EmbeddedPair> Stepper for Embedded<P> {
    fn running<R: Recorder>(&self, run: &RunState<'_, '_, R>) -> bool {
        run.t < run.clock.duration && run.next_out <= run.clock.n_out
    }

    fn step<R: Recorder>(&mut self, run: &mut RunState<'_, '_, R>) -> Result<(), Stop<R::Error>> {
        let (t, min) = (run.t, self.tol.min_step);
        self.h = self.h.min(run.clock.duration - t);
        let a = match self.attempt(run) {
            Ok(a) => a,
            Err(e) => {
                // A failed stage (e.g. NaN): shrink the step and retry.
                let h = self.h;
                if h * 0.25 < min {
                    let cause = Box::new(e);
                    return Err(SimError::Stalled { t, h, min, cause }.into());
                }
                self.h *= 0.25;
                return Ok(());
            }
        };
        if a.error <= 1.0 {
            self.accept(run)?;
        } else if a.next_h < min {
            let h = a.next_h;
            return Err(SimError::StepTooSmall { t, h, min }.into());
        }
        self.h = a.next_h;
        Ok(())
    }
}
