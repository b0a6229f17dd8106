//! The samples of a run: what the recorder is handed at each output time (the Bryant angles,
//! moments, energies and momenta of a state), the work dissipated along the run, and the
//! samples of the implicit steps read off the next step's evaluation.

use super::integrator::semi_implicit::advance;
use super::record::{Recorder, Sample, DRIFT_FLOOR_J};
use super::system::{SimError, System};
use crate::rotation::{body_fixed_angles_unchecked, Sequence, SINGULARITY_TOLERANCE};

/// Why a run ended before its end time: the simulation failed (its results up to the last
/// sample are valid), or the recorder did (e.g. a full disk: the run ends at once).
pub(crate) enum Stop<E> {
    /// The simulation cannot go on.
    Sim(SimError),
    /// The recorder failed.
    Record(E),
}

impl<E> From<SimError> for Stop<E> {
    fn from(e: SimError) -> Stop<E> {
        Stop::Sim(e)
    }
}

/// The work dissipated since t = 0 ([`super::record::EnergySample::dissipated`]), J, kept
/// along the run: the explicit methods add each step's quadrature of the dissipated power with
/// their own weights (the integral it would be as a component of the state); the semi-implicit
/// steps, which evaluate once at each step's start, the trapezoid between those evaluations.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Work {
    /// The work up to the current state, J.
    pub(crate) done: f64,
    /// The dissipated power at the current state, W (when `pending` is 0).
    power: f64,
    /// The length of the steps taken since the power was last known, s.
    pending: f64,
    /// The work at a sample inside a step (dense output), which `done` does not hold.
    pub(crate) at_sample: Option<f64>,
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
pub(crate) fn hermite(w0: f64, w1: f64, p0: f64, p1: f64, h: f64, theta: f64) -> f64 {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    w0 * (2.0 * t3 - 3.0 * t2 + 1.0)
        + w1 * (3.0 * t2 - 2.0 * t3)
        + h * (p0 * (t3 - 2.0 * t2 + theta) + p1 * (t3 - t2))
}

/// The scratch space of the samples.
pub(crate) struct Sampler {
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
    pub(crate) last: f64,
    /// The work dissipated, and E₀ of the balance.
    pub(crate) work: Work,
}

impl Sampler {
    pub(crate) fn new<R: Recorder>(sys: &System, rec: &R) -> Sampler {
        let layout = sys.model.layout();
        Sampler {
            rates: rec.needs_rates(),
            q: vec![0.0; layout.dof()],
            singular: Vec::with_capacity(layout.bodies()),
            joint_moments: vec![0.0; layout.dof()],
            pending: false,
            last: 0.0,
            work: Work::default(),
        }
    }

    /// Hand the recorder the sample of state `x` at `t` (`dx` scratch of the state's length).
    /// A recorded sample becomes `last` and is reported to `progress`.
    pub(crate) fn record<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), Stop<R::Error>> {
        let with_rates = sys.observe(t, x, self.rates, dx)?;
        if self.work.at_sample.is_none() {
            self.work.arrive(sys.dissipation);
        }
        self.emit(sys, t, x, with_rates, rec, progress)
    }

    /// The sample of an output time: left pending for the next implicit step's evaluation
    /// when `defer` (there is a next implicit step) and [`Sampler::can_reuse`], else
    /// [`Sampler::record`]ed now.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn output<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
        defer: bool,
    ) -> Result<(), Stop<R::Error>> {
        if defer && self.can_reuse(sys) {
            self.pending = true;
            return Ok(());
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
    ) -> Result<(), Stop<R::Error>> {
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
    ) -> Result<(), Stop<R::Error>> {
        let Sampler {
            q,
            singular,
            joint_moments,
            ..
        } = self;
        let layout = sys.model.layout();
        q[layout.root()].copy_from_slice(&x[layout.position()]);
        singular.clear();
        for i in 0..layout.bodies() {
            // Those of `angles_from_matrix_lenient` (body-fixed XYZ), without its check that
            // S_JK is a rotation: it comes from a unit quaternion of a finite state.
            let (a, margin) = body_fixed_angles_unchecked(Sequence::XYZ, &sys.cfg.S_JK[i]);
            if a.iter().any(|v| !v.is_finite()) {
                return Err(Stop::Sim(SimError::Diverged { t }));
            }
            q[layout.joint(i + 1)].copy_from_slice(&a);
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
        let mut energy = sys
            .energy()
            .map_err(|source| SimError::Dynamics { t, source })?;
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
        rec.record(&sample).map_err(Stop::Record)?;
        self.last = t;
        progress(t);
        Ok(())
    }
}

impl Sampler {
    /// A semi-implicit Euler step from (t, x) that first hands the recorder the sample of
    /// (t, x) when one is pending, read off the step's own evaluation
    /// ([`Sampler::emit_evaluated`]); if that evaluation fails, the sample comes from an
    /// explicit one, so that the results keep it. `progress` follows the samples recorded.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn implicit_step<R: Recorder>(
        &mut self,
        sys: &mut System,
        t: f64,
        x: &mut [f64],
        h: f64,
        dx: &mut [f64],
        rec: &mut R,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), Stop<R::Error>> {
        if let Err(e) = sys.rhs_implicit(t, x, h, dx) {
            self.settle(sys, t, x, dx, rec, progress)
                .map_err(Stop::Record)?;
            return Err(Stop::Sim(e));
        }
        self.work.arrive(sys.dissipation);
        if self.pending {
            self.pending = false;
            self.emit_evaluated(sys, t, x, rec, progress)?;
        }
        let advanced = advance(sys, t, x, h, dx);
        self.work.pending += h;
        Ok(advanced?)
    }

    /// Record a pending sample of (t, x) by an explicit evaluation (before the run ends
    /// early).
    pub(crate) fn settle<R: Recorder>(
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
            match self.record(sys, t, x, dx, rec, progress) {
                Err(Stop::Record(e)) => return Err(e),
                Ok(()) | Err(Stop::Sim(_)) => {}
            }
        }
        Ok(())
    }
}
