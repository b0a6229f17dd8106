//! The integrators of ẋ = F(t, x) behind the run loop ([`super::run`]): the classical fixed-step
//! Runge-Kutta 4 ([`rk4`]), the embedded Dormand-Prince pairs with error control and dense
//! output ([`EmbeddedPair`]: [`dopri5`], [`dop853`]), and semi-implicit Euler
//! ([`semi_implicit`]). Private to the engine: a user chooses one with [`super::Method`] and
//! sets the adaptive ones' error control with [`Tolerances`].

pub(crate) mod dop853;
pub(crate) mod dopri5;
pub(crate) mod rk4;
pub(crate) mod semi_implicit;

pub(crate) use dop853::Dop853;
pub(crate) use dopri5::Dopri5;
pub(crate) use rk4::Rk4;

/// Error-control settings of the adaptive integrators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// Smallest step, s: below it the run stops with an error.
    pub min_step: f64,
}

/// Outcome of one attempted step of an [`EmbeddedPair`].
pub(crate) struct Attempt {
    /// Scaled error norm (accepted when ≤ 1).
    pub(crate) error: f64,
    /// The suggested next step, s.
    pub(crate) next_h: f64,
}

/// Room for a scalar's rate at each stage of a step (DOP853's 12 and its end, its dense
/// output's 3 more): the argument of [`EmbeddedPair::quadrature`].
pub(crate) const STAGE_SLOTS: usize = 16;

/// An embedded Runge-Kutta pair with error control and dense output, and its scratch space
/// (made once per state length, so that a step allocates nothing).
///
/// A step from (t, x): k₁ = F(t, x) is in [`EmbeddedPair::k0_mut`]; [`EmbeddedPair::attempt`]
/// evaluates the other stages and the error; on acceptance (error ≤ 1) the new state is in
/// [`EmbeddedPair::x_new`] and F at it in the stage [`EmbeddedPair::END_STAGE`];
/// [`EmbeddedPair::prepare_dense`] then readies [`EmbeddedPair::dense`] and
/// [`EmbeddedPair::fsal`] makes that last stage k₁ of the next step.
pub(crate) trait EmbeddedPair {
    /// The stage evaluated at an accepted step's end (the next step's first).
    const END_STAGE: usize;

    /// The scratch space for states of length `n`.
    fn new(n: usize) -> Self;

    /// k₁ of the next step (F at the current state), to be written by the caller.
    fn k0_mut(&mut self) -> &mut [f64];

    /// The state at the end of the last attempted step.
    fn x_new(&self) -> &[f64];

    /// Attempt one step of size h from (t, x), with k₁ = F(t, x) already in place. `f(t, x, ẋ)`.
    fn attempt<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> Result<Attempt, E>;

    /// After an accepted step of size h from (t, x): what the dense output needs beyond the
    /// step's own stages (none for a pair whose attempt prepares it).
    fn prepare_dense<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), E>;

    /// The dense output of the last accepted step at fraction θ ∈ [0, 1] of it, into `out`.
    fn dense(&self, theta: f64, out: &mut [f64]);

    /// After an accepted step: k₁ of the next step is the last stage of this one.
    fn fsal(&mut self);

    /// Σ b_j p_j over the stages of an accepted step (`p[j]` a scalar's rate at stage j, `p[0]`
    /// at the step's start): the step's increment of that scalar's integral, divided by h, as
    /// if it were one more component of the state.
    fn quadrature(&self, p: &[f64; STAGE_SLOTS]) -> f64;
}
