//! The equations of motion of a simulation as a first-order system ẋ = F(t, x) on a flat state
//! vector, without the Bryant-angle singularity: orientations are unit quaternions driven by the
//! generalized speeds; Bryant angles are only computed for reports.
//!
//! State layout (length 3 + 4N + 3N + 3): `x[0..3]` the position of O1 in R (m); then for each
//! body k the unit quaternion (w, x, y, z) of S_JK; then the generalized speeds y (Huston
//! Table 11.5). With ω_K = S_JKᵀ ω̂ (the relative angular velocity in Bk's frame), the
//! quaternion obeys q̇ = ½ q ⊗ (0, ω_K).
//!
//! Forces: gravity, passive joint moments ([`crate::dynamics::JointProperties`]), ground
//! contact ([`super::contact`]), timed external loads, and drivers: a driven joint (or the
//! root's translation) follows its time functions exactly, and the moments it takes are solved
//! for (mixed forward and inverse dynamics: the free speeds' accelerations and the driven
//! joints' moments from the same equations M ẏ = τ - C).

#![allow(non_snake_case)]
// Index loops over several arrays at once read closer to the formulas than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::contact::{ContactSphere, Ground};
use super::functions::TimeFunction;
use super::record::{ContactSample, EnergySample};
use crate::dynamics::{
    energy, mass_matrix_crba, DynamicsError, ExternalLoad, JointProperties, LimitArcs,
    PassiveEnergy, TimedLoad, Workspace,
};
use crate::kinematics::{momenta, Configuration};
use crate::model::{Model, RootJoint};
use crate::rotation::{bryant_matrix, bryant_rate_matrix};
use nalgebra::{DMatrix, Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3};
use thiserror::Error;

mod eval;

/// A joint (or the root's translation) that follows prescribed time functions.
#[derive(Debug, Clone, PartialEq)]
pub struct Driver {
    /// The body whose joint is driven (1..=N: its Bryant angles relative to its lower body, in
    /// rad), or 0 for the root's translation (the position of O1 in R, m).
    pub body: usize,
    /// α, β, γ (or x, y, z) as functions of time.
    pub functions: [TimeFunction; 3],
}

/// Everything a simulation applies to the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Gravity in R, m/s^2.
    pub gravity: Vector3<f64>,
    /// Passive properties per joint (`joints[k-1]` for body k).
    pub joints: Vec<Option<JointProperties>>,
    /// Drivers.
    pub drivers: Vec<Driver>,
    /// Contact spheres.
    pub contacts: Vec<ContactSphere>,
    /// Ground parameters.
    pub ground: Ground,
    /// Timed external loads.
    pub loads: Vec<TimedLoad>,
}

/// A simulation that cannot go on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The dynamics failed (e.g. a singular mass matrix).
    #[error("at t = {t} s: {source}")]
    Dynamics {
        /// Time.
        t: f64,
        /// The failure.
        source: DynamicsError,
    },
    /// The state became NaN or infinite.
    #[error("the simulation diverged at t = {t} s (a state variable is not finite); the results up to the last good output time are kept")]
    Diverged {
        /// Time.
        t: f64,
    },
    /// Every step size down to the minimum failed to evaluate (the state runs away).
    #[error("the simulation diverged at t = {t} s: even a step of {h:e} s (the minimum is {min:e} s) fails ({cause}); the results up to the last good output time are kept")]
    Stalled {
        /// Time.
        t: f64,
        /// The last step tried.
        h: f64,
        /// The minimum step.
        min: f64,
        /// The failure at that step.
        cause: Box<SimError>,
    },
    /// A speed grew beyond [`MAX_SPEED`]: the run is unstable (no human motion comes near).
    #[error("the simulation ran away at t = {t} s: the speed {coordinate} reached {value:.3e}, beyond {limit:e} (no human motion comes near: a step too large for the model's stiffness, or a force without bound); the results up to the last good output time are kept")]
    RanAway {
        /// Time.
        t: f64,
        /// The speed's name, e.g. `left_wrist.wy`.
        coordinate: String,
        /// Its value, m/s or rad/s.
        value: f64,
        /// [`MAX_SPEED`].
        limit: f64,
    },
    /// The adaptive step fell below the minimum.
    #[error("the step size fell to {h:e} s at t = {t} s, under the minimum {min:e} s (a stiff or diverging motion); the results so far are kept")]
    StepTooSmall {
        /// Time.
        t: f64,
        /// The step.
        h: f64,
        /// The minimum.
        min: f64,
    },
}

/// The largest speed a simulation accepts, m/s or rad/s: a generalized speed beyond it ends the
/// run with [`SimError::RanAway`] (a golf club's head reaches about 50 m/s, a thrower's
/// shoulder about 100 rad/s; an unstable integration passes 1e4 within a few steps of leaving
/// the physical range, long before the numbers overflow).
pub const MAX_SPEED: f64 = 1e4;

/// The name of generalized speed `l`: `root.vx`, ..., `<joint>.wx`, ... (the relative angular
/// velocity's components in the lower body's frame).
fn speed_name(model: &Model, l: usize) -> String {
    let c = ["x", "y", "z"][l % 3];
    match l / 3 {
        0 => format!("root.v{c}"),
        k => model.body(k).map_or_else(
            || format!("speed {}", l + 1),
            |b| format!("{}.w{c}", b.joint),
        ),
    }
}

/// The system ẋ = F(t, x) for a model and a setup, with all its per-evaluation storage.
pub struct System<'a> {
    pub(crate) model: &'a Model,
    pub(crate) setup: &'a Setup,
    pub(crate) cfg: Configuration,
    pub(crate) y: Vec<f64>,
    pub(crate) ydot: Vec<f64>,
    /// The passive joint moments at the evaluated state (N m, N; the generalized forces of
    /// the speeds).
    pub(crate) tau: Vec<f64>,
    /// The moments an implicit step's dynamics take: τ - h K ŷ (the springs at the end of the
    /// step, linearized).
    tau_step: Vec<f64>,
    pub(crate) driver_moments: Vec<f64>,
    pub(crate) loads: Vec<ExternalLoad>,
    pub(crate) contacts: Vec<ContactSample>,
    /// The joints' stored energies and dissipated power at the evaluated state.
    pub(crate) passive: PassiveEnergy,
    /// The energy stored in the contacts at the evaluated state, Σ k δ^(n+1) / (n+1), J.
    pub(crate) contact_energy: f64,
    /// The power dissipated at the evaluated state by the joints (damping, friction, the
    /// limits' damping) and the contacts (normal damping, friction), W (≥ 0).
    pub(crate) dissipation: f64,
    pub(crate) ws: Workspace,
    driven: Vec<bool>,
    prescribed: Vec<bool>,
    joint_damping: Vec<Matrix3<f64>>,
    joint_stiffness: Vec<Matrix3<f64>>,
    body_damping: Vec<Matrix6<f64>>,
    /// The joints' limits prepared for the quick within-limits test.
    limit_arcs: Vec<Option<LimitArcs>>,
}

/// The quaternion (w, x, y, z) at `o..o + 4` of a state vector, as it is (unchecked).
fn quat_at(x: &[f64], o: usize) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(x[o], x[o + 1], x[o + 2], x[o + 3]))
}

/// Write the quaternion `q` as (w, x, y, z) at `o..o + 4` of a state vector.
pub(crate) fn write_quat(x: &mut [f64], o: usize, q: &UnitQuaternion<f64>) {
    x[o] = q.w;
    x[o + 1] = q.i;
    x[o + 2] = q.j;
    x[o + 3] = q.k;
}

/// The squared norm of the quaternion at `o..o + 4` of a state vector.
fn norm_squared(x: &[f64], o: usize) -> f64 {
    x[o] * x[o] + x[o + 1] * x[o + 1] + x[o + 2] * x[o + 2] + x[o + 3] * x[o + 3]
}

/// The unit quaternion of a rotation matrix (taken as one, unchecked).
fn quat_of(s: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*s))
}

impl<'a> System<'a> {
    /// The system for `model` under `setup`.
    pub fn new(model: &'a Model, setup: &'a Setup) -> System<'a> {
        let layout = model.layout();
        let (n, dof) = (layout.bodies(), layout.dof());
        let mut driven = vec![false; dof];
        for d in &setup.drivers {
            driven[layout.joint(d.body)].fill(true);
        }
        if model.root() == RootJoint::Pinned {
            driven[layout.root()].fill(true);
        }
        let prescribed: Vec<bool> = (0..=n).map(|b| driven[layout.joint(b).start]).collect();
        System {
            model,
            setup,
            cfg: Configuration::reference(model),
            y: vec![0.0; dof],
            ydot: vec![0.0; dof],
            tau: vec![0.0; dof],
            tau_step: vec![0.0; dof],
            driver_moments: vec![0.0; dof],
            loads: Vec::with_capacity(setup.loads.len() + setup.contacts.len()),
            contacts: setup
                .contacts
                .iter()
                .map(|c| ContactSample {
                    name: c.name.clone(),
                    body: c.body,
                    point: Vector3::zeros(),
                    force: Vector3::zeros(),
                    depth: 0.0,
                })
                .collect(),
            passive: PassiveEnergy::default(),
            contact_energy: 0.0,
            dissipation: 0.0,
            ws: Workspace::new(model),
            driven,
            prescribed,
            joint_damping: vec![Matrix3::zeros(); n],
            joint_stiffness: vec![Matrix3::zeros(); n],
            body_damping: vec![Matrix6::zeros(); n],
            limit_arcs: setup
                .joints
                .iter()
                .map(|p| p.and_then(|p| p.limits).map(|l| LimitArcs::new(&l)))
                .collect(),
        }
    }

    /// The state vector of a configuration and speeds (drivers applied at `t`).
    pub fn pack(&mut self, t: f64, cfg: &Configuration, y: &[f64]) -> Vec<f64> {
        let layout = self.model.layout();
        let mut x = vec![0.0; layout.state_len()];
        x[layout.position()].copy_from_slice(cfg.p_OO1_0.as_slice());
        for (i, s) in cfg.S_JK.iter().enumerate() {
            write_quat(&mut x, layout.quaternion(i + 1).start, &quat_of(s));
        }
        x[layout.speeds()].copy_from_slice(y);
        self.apply_drivers_to_state(t, &mut x);
        x
    }

    /// Overwrite the driven parts of a state vector with the drivers' values at `t` (after each
    /// step, so that driven joints follow their functions exactly).
    pub fn apply_drivers_to_state(&mut self, t: f64, x: &mut [f64]) {
        let layout = self.model.layout();
        let yo = layout.speeds().start;
        for d in &self.setup.drivers {
            let v: [[f64; 3]; 3] = [
                d.functions[0].eval(t),
                d.functions[1].eval(t),
                d.functions[2].eval(t),
            ];
            if d.body == 0 {
                for m in 0..3 {
                    x[m] = v[m][0];
                    x[yo + m] = v[m][1];
                }
            } else {
                let s = bryant_matrix(v[0][0], v[1][0], v[2][0]);
                write_quat(x, layout.quaternion(d.body).start, &quat_of(&s));
                let w =
                    bryant_rate_matrix(v[0][0], v[1][0]) * Vector3::new(v[0][1], v[1][1], v[2][1]);
                let j = layout.joint(d.body);
                x[yo + j.start..yo + j.end].copy_from_slice(w.as_slice());
            }
        }
        if self.model.root() == RootJoint::Pinned {
            x[yo..yo + 3].fill(0.0);
        }
    }

    /// Renormalize the quaternions of a state vector.
    pub fn normalize(&self, x: &mut [f64]) {
        let layout = self.model.layout();
        for k in 1..=layout.bodies() {
            let o = layout.quaternion(k).start;
            let norm = norm_squared(x, o).sqrt();
            if norm > 0.0 {
                for v in &mut x[o..o + 4] {
                    *v /= norm;
                }
            }
        }
    }

    /// Renormalize the quaternions when one of them is further than `tol` from unit length;
    /// true if it did.
    pub fn normalize_if_drifted(&self, x: &mut [f64], tol: f64) -> bool {
        let layout = self.model.layout();
        let drifted = (1..=layout.bodies())
            .any(|k| (norm_squared(x, layout.quaternion(k).start) - 1.0).abs() > tol);
        if drifted {
            self.normalize(x);
        }
        drifted
    }

    /// Unpack a state vector into `self.cfg` and `self.y`.
    pub(crate) fn unpack(&mut self, x: &[f64]) {
        let layout = self.model.layout();
        self.cfg.p_OO1_0 = Vector3::new(x[0], x[1], x[2]);
        for k in 1..=layout.bodies() {
            let q = quat_at(x, layout.quaternion(k).start);
            let norm = q.as_ref().norm();
            let q = UnitQuaternion::new_unchecked(q.into_inner() / norm);
            self.cfg.S_JK[k - 1] = *q.to_rotation_matrix().matrix();
        }
        self.y.copy_from_slice(&x[layout.speeds()]);
    }

    /// Evaluate ẋ = F(t, x) into `dx`; afterwards `self` holds the kinematics, forces, ẏ and
    /// driver moments of (t, x). Allocates nothing.
    pub fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), SimError> {
        self.eval(t, x, None, true, dx)
    }

    /// What a sample reports at (t, x), as [`System::rhs`] computes it: the passive and
    /// driver moments, the contacts and, when `rates` is set or a coordinate is driven (a
    /// driver, or a pinned root: their moments come out of the dynamics), the explicit speed
    /// rates ẏ. Returns whether ẏ (`self.ydot`, and the ẏ part of `dx`) was computed; without
    /// it the articulated-body pass, most of an evaluation's cost, is skipped (with nothing
    /// driven, the moments and contacts do not depend on it).
    pub(crate) fn observe(
        &mut self,
        t: f64,
        x: &[f64],
        rates: bool,
        dx: &mut [f64],
    ) -> Result<bool, SimError> {
        let dynamics = rates || self.any_driven();
        self.eval(t, x, None, dynamics, dx)?;
        Ok(dynamics)
    }

    /// Whether any coordinate is driven (a pinned root counts).
    pub(crate) fn any_driven(&self) -> bool {
        self.driven.iter().any(|&d| d)
    }

    /// Like [`System::rhs`], but the ẏ part of `dx` is the acceleration a of a linearly
    /// implicit velocity step of length h, y⁺ = y + h a: the damping of the joints (viscous,
    /// friction, limits) and of the ground contacts (normal damping, friction), and their
    /// stiffness (springs, limits, the contacts' normal stiffness), are taken at the end of the
    /// step, linearized ([`crate::dynamics::hybrid_dynamics_aba`] with [`crate::dynamics::ImplicitDamping`]
    /// holding C + h K).
    /// Only the ẏ part of `dx` is written (the step turns the orientations itself from the
    /// speeds at its end). Allocates nothing.
    pub fn rhs_implicit(
        &mut self,
        t: f64,
        x: &[f64],
        h: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        self.eval(t, x, Some(h), true, dx)
    }

    /// Set the free speeds of a state so that the generalized momenta of the free coordinates are
    /// zero given the driven speeds: y_F = -M_FF⁻¹ M_FP y_P. For a free-floating body this
    /// makes its linear and angular momentum zero while its driven joints already move (a body
    /// "at rest" whose arms start moving at t = 0).
    pub fn zero_momentum_speeds(&mut self, x: &mut [f64]) -> Result<(), SimError> {
        let layout = self.model.layout();
        let dof = layout.dof();
        self.unpack(x);
        let at = |source| SimError::Dynamics { t: 0.0, source };
        mass_matrix_crba(self.model, &self.cfg, &mut self.ws).map_err(at)?;
        let m = &self.ws.M;
        // Once per run: allocating here is fine.
        let free: Vec<usize> = (0..dof).filter(|&l| !self.driven[l]).collect();
        let nf = free.len();
        let yo = layout.speeds().start;
        let mut mff = DMatrix::zeros(nf, nf);
        let mut rhs = nalgebra::DVector::zeros(nf);
        for (a, &fa) in free.iter().enumerate() {
            let mut r = 0.0;
            for l in 0..dof {
                if self.driven[l] {
                    r -= m[(fa, l)] * x[yo + l];
                }
            }
            rhs[a] = r;
            for (b, &fb) in free.iter().enumerate() {
                mff[(a, b)] = m[(fa, fb)];
            }
        }
        let sol = mff
            .cholesky()
            .ok_or(at(DynamicsError::Singular { body: 1 }))?
            .solve(&rhs);
        for (a, &fa) in free.iter().enumerate() {
            x[yo + fa] = sol[a];
        }
        Ok(())
    }

    /// Energies of the state last evaluated by [`System::rhs`] (those of
    /// [`crate::dynamics::energy()`], the joints' springs and limits, and the contacts), J;
    /// `dissipated` and `balance` are left to the run loop.
    pub fn energy(&self) -> Result<EnergySample, DynamicsError> {
        let e = energy(self.model, &self.setup.gravity, &self.ws)?;
        let elastic = self.passive.spring;
        Ok(EnergySample {
            kinetic: e.kinetic,
            potential: e.potential,
            elastic,
            total: e.kinetic + e.potential + elastic,
            contact: self.contact_energy,
            limit: self.passive.limit,
            // The run loop adds the work dissipated and the balance.
            dissipated: 0.0,
            balance: 0.0,
        })
    }

    /// Momenta of the state last evaluated.
    pub fn momenta(&self) -> crate::kinematics::Momenta {
        momenta(self.model, &self.ws.kin)
    }

    /// The configuration last evaluated.
    pub fn configuration(&self) -> &Configuration {
        &self.cfg
    }
}
