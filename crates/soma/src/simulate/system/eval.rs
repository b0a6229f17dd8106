//! The evaluation of ẋ = F(t, x) ([`System::rhs`], [`System::rhs_implicit`],
//! [`System::observe`]) as small named steps: the state's checks, the drivers' prescribed
//! rates, the passive joint moments, the external loads and contacts, the dynamics, and ẋ.

use super::{quat_at, speed_name, SimError, System, MAX_SPEED};
use crate::dynamics::{
    add_point_damping, hybrid_dynamics_aba_unchecked, passive, ExternalLoad, Forces,
    ImplicitDamping, LoadFrame,
};
use crate::kinematics::{update_positions_unchecked, update_velocities_unchecked};
use crate::rotation::{bryant_rate_matrix, bryant_rate_matrix_derivative};
use crate::simulate::contact::{contact_point, ground_contact, ground_force, spring_force};
use nalgebra::{Matrix6, Vector3};

impl System<'_> {
    /// Evaluate at (t, x): with `implicit` = Some(h) the damping and stiffness taken at the end
    /// of a step of length h; without `dynamics` no articulated-body pass (and no ẋ but the ẏ
    /// part, which then holds the drivers' prescribed rates only).
    pub(super) fn eval(
        &mut self,
        t: f64,
        x: &[f64],
        implicit: Option<f64>,
        dynamics: bool,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        self.check_state(t, x)?;
        self.unpack(x);
        self.prescribed_rates(t);
        // Kinematics for the contact forces.
        update_positions_unchecked(self.model, &self.cfg, &mut self.ws.kin);
        update_velocities_unchecked(self.model, &self.y, &mut self.ws.kin);
        self.passive_moments(implicit);
        if implicit.is_some() {
            self.body_damping.fill(Matrix6::zeros());
        }
        self.external_loads(t, implicit);
        if dynamics {
            self.dynamics(t, implicit)?;
        }
        self.state_rates(t, x, implicit.is_some() || !dynamics, dx)
    }

    /// The state is finite and no speed is beyond [`MAX_SPEED`].
    fn check_state(&self, t: f64, x: &[f64]) -> Result<(), SimError> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t });
        }
        let yo = self.model.layout().speeds().start;
        if let Some(l) = x[yo..].iter().position(|v| v.abs() > MAX_SPEED) {
            return Err(SimError::RanAway {
                t,
                coordinate: speed_name(self.model, l),
                value: x[yo + l],
                limit: MAX_SPEED,
            });
        }
        Ok(())
    }

    /// `ydot`: the ẏ the drivers prescribe at `t` (zero elsewhere).
    fn prescribed_rates(&mut self, t: f64) {
        let layout = self.model.layout();
        self.ydot.fill(0.0);
        for d in &self.setup.drivers {
            let v = [
                d.functions[0].eval(t),
                d.functions[1].eval(t),
                d.functions[2].eval(t),
            ];
            if d.body == 0 {
                for m in 0..3 {
                    self.ydot[m] = v[m][2];
                }
            } else {
                let (a, b) = (v[0][0], v[1][0]);
                let rates = Vector3::new(v[0][1], v[1][1], v[2][1]);
                let acc = Vector3::new(v[0][2], v[1][2], v[2][2]);
                // ŷ = W θ̇, so dŷ/dt = W θ̈ + Ẇ θ̇.
                let w = bryant_rate_matrix(a, b);
                let wd = bryant_rate_matrix_derivative(a, b, v[0][1], v[1][1]);
                let yd = w * acc + wd * rates;
                self.ydot[layout.joint(d.body)].copy_from_slice(yd.as_slice());
            }
        }
    }

    /// `tau` and `passive`: the passive joint moments and energies at the unpacked state; for
    /// an implicit step of length h also the joints' damping C + h K and, in `tau_step`, the
    /// moments the step's dynamics take.
    fn passive_moments(&mut self, implicit: Option<f64>) {
        self.tau.fill(0.0);
        let (damping, stiffness) = match implicit {
            Some(_) => (
                Some(&mut self.joint_damping[..]),
                Some(&mut self.joint_stiffness[..]),
            ),
            None => (None, None),
        };
        self.passive = passive(
            self.model,
            &self.cfg,
            &self.y,
            &self.setup.joints,
            Some(&self.limit_arcs),
            &mut self.tau,
            damping,
            stiffness,
        );
        let Some(h) = implicit else {
            return;
        };
        // The springs at the end of the step, linearized: τ(q⁺) ≈ τ - h K ŷ⁺ with
        // ŷ⁺ = ŷ + h a, so -h K ŷ joins τ (in `tau_step`: `tau` stays the moments at
        // this state) and h K joins the damping C.
        let layout = self.model.layout();
        self.tau_step.copy_from_slice(&self.tau);
        for (i, k) in self.joint_stiffness.iter().enumerate() {
            let j = layout.joint(i + 1).start;
            let w = Vector3::new(self.y[j], self.y[j + 1], self.y[j + 2]);
            let dt = k * w * h;
            for m in 0..3 {
                self.tau_step[j + m] -= dt[m];
            }
            self.joint_damping[i] += k * h;
        }
    }

    /// `loads`, `contacts`, `contact_energy` and `dissipation`: the timed loads active at `t`
    /// and the ground contacts' forces (implicit: with their damping C + h K in
    /// `body_damping`).
    fn external_loads(&mut self, t: f64, implicit: Option<f64>) {
        self.loads.clear();
        for l in &self.setup.loads {
            if t >= l.start && t <= l.end {
                self.loads.push(l.load);
            }
        }
        self.contact_energy = 0.0;
        self.dissipation = self.passive.dissipation;
        for (c, sample) in self.setup.contacts.iter().zip(self.contacts.iter_mut()) {
            let i = c.body - 1;
            let kin = &self.ws.kin;
            let (p, v) = contact_point(kin, c);
            // Implicit: the contact's damping C and stiffness K at the end of the step,
            // linearized as for the joints: F(p⁺, v⁺) ≈ F - h K v - h (C + h K) a_P.
            let (f, depth, applied) = if let Some(h) = implicit {
                let g = ground_contact(&self.setup.ground, &p, &v);
                if g.depth > 0.0 {
                    let p_o1p = p - kin.p_OOk_0[0];
                    add_point_damping(
                        &mut self.body_damping[i],
                        &p_o1p,
                        &(g.damping + g.stiffness * h),
                    );
                }
                (g.force, g.depth, g.force - g.stiffness * v * h)
            } else {
                let (f, depth) = ground_force(&self.setup.ground, &p, &v);
                (f, depth, f)
            };
            sample.point = p;
            sample.force = f;
            sample.depth = depth;
            if depth > 0.0 {
                // Stored: the spring k δ^n's potential; dissipated: minus the power of the
                // force on P less the spring's -dV/dt = k δ^n v_z (the normal damping, the
                // clamp that keeps F_n ≥ 0, and friction).
                let g = &self.setup.ground;
                let spring = spring_force(g, depth);
                self.contact_energy += spring * depth / (g.exponent + 1.0);
                self.dissipation -= f.dot(&v) - spring * v.z;
                let S = kin.S_0K[i];
                self.loads.push(ExternalLoad {
                    body: c.body,
                    p_OkP_K: S.transpose() * (p - kin.p_OOk_0[i]),
                    force: applied,
                    moment: Vector3::zeros(),
                    frame: LoadFrame::Inertial,
                });
            }
        }
    }

    /// `ydot` and `driver_moments`: forward dynamics, or mixed forward and inverse dynamics
    /// with drivers, in one O(N) pass (hybrid articulated body algorithm): the free speeds'
    /// accelerations, and the generalized forces the driven joints take; the drivers supply
    /// those minus the passive moments. With the damping taken at the end of an implicit
    /// step of length h.
    fn dynamics(&mut self, t: f64, implicit: Option<f64>) -> Result<(), SimError> {
        let tau_dynamics = if implicit.is_some() {
            &self.tau_step
        } else {
            &self.tau
        };
        let forces = Forces {
            gravity: self.setup.gravity,
            tau: tau_dynamics,
            external: &self.loads,
        };
        let at = |source| SimError::Dynamics { t, source };
        let damping = implicit.map(|h| ImplicitDamping {
            h,
            joint: &self.joint_damping,
            body: &self.body_damping,
        });
        // The configuration comes from unit quaternions, the state was checked finite above,
        // and the positions are those of this configuration (computed for the contacts).
        hybrid_dynamics_aba_unchecked(
            self.model,
            &self.y,
            &forces,
            &self.prescribed,
            &self.ydot,
            damping.as_ref(),
            &mut self.ws,
        )
        .map_err(at)?;
        self.ydot.copy_from_slice(self.ws.ydot.as_slice());
        for l in 0..self.model.layout().dof() {
            self.driver_moments[l] = if self.driven[l] {
                self.ws.tau[l] - tau_dynamics[l]
            } else {
                0.0
            };
        }
        Ok(())
    }

    /// ẋ into `dx`: ẏ, and unless `only_speeds` (the implicit step turns the orientations
    /// itself and reads only ẏ; a sample without the dynamics reads none of it) ṗ_O1 = the
    /// root's speeds and q̇ = ½ q ⊗ (0, ω_K) for each body. Fails when not finite.
    fn state_rates(
        &self,
        t: f64,
        x: &[f64],
        only_speeds: bool,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        let layout = self.model.layout();
        let yo = layout.speeds().start;
        dx[yo..].copy_from_slice(&self.ydot);
        if only_speeds {
            return if dx[yo..].iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(SimError::Diverged { t })
            };
        }
        dx[0..3].copy_from_slice(&self.y[0..3]);
        for k in 1..=layout.bodies() {
            let o = layout.quaternion(k).start;
            let q = quat_at(x, o);
            let j = layout.joint(k).start;
            let w_hat = Vector3::new(self.y[j], self.y[j + 1], self.y[j + 2]);
            let w_k: Vector3<f64> = self.cfg.S_JK[k - 1].transpose() * w_hat;
            // q̇ = ½ q ⊗ (0, ω_K).
            let (qw, qv) = (q.w, Vector3::new(q.i, q.j, q.k));
            let dw = -0.5 * qv.dot(&w_k);
            let dv = (w_k * qw + qv.cross(&w_k)) * 0.5;
            dx[o] = dw;
            dx[o + 1] = dv.x;
            dx[o + 2] = dv.y;
            dx[o + 3] = dv.z;
        }
        if dx.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t });
        }
        Ok(())
    }
}
