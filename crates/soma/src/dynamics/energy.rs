//! Kinetic and potential energy, and the power of each force.

use super::workspace::{check_workspace, validate_loads, Workspace};
use super::{DynamicsError, Forces, LoadFrame};
use crate::model::Model;

/// Energies at a state, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy T = Σ ½ (m |v_G|² + ω · I ω).
    pub kinetic: f64,
    /// Gravitational potential energy V = -Σ m g · p_G (zero at O).
    pub potential: f64,
}

/// Power of each force at a state, W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Power {
    /// Of gravity: Σ m g · v_G.
    pub gravity: f64,
    /// Of the generalized applied forces τ (joint moments and root loads): τ · y.
    pub applied: f64,
    /// Of the external loads: Σ F · v_P + C · ω.
    pub external: f64,
}

/// Energies from the positions and velocities in `ws.kin` (e.g. after a dynamics call).
/// Fails only for a workspace made for a model of another size.
pub fn energy(
    model: &Model,
    gravity: &nalgebra::Vector3<f64>,
    ws: &Workspace,
) -> Result<Energy, DynamicsError> {
    check_workspace(model, ws)?;
    let kin = &ws.kin;
    let mut v = 0.0;
    for (i, b) in model.bodies().iter().enumerate() {
        v -= b.mass * gravity.dot(&kin.p_OGk_0[i]);
    }
    Ok(Energy {
        kinetic: crate::kinematics::kinetic_energy(model, kin),
        potential: v,
    })
}

/// The power of each force, from the positions and velocities in `ws.kin` and the speeds y.
/// Fails for a workspace of another model's size, speeds or τ of the wrong length, and loads
/// on bodies that do not exist or with values that are not finite.
pub fn power(
    model: &Model,
    y: &[f64],
    forces: &Forces,
    ws: &Workspace,
) -> Result<Power, DynamicsError> {
    check_workspace(model, ws)?;
    let names = |i: usize| crate::model::coordinate_names(model)[i].clone();
    crate::kinematics::check_vector("speeds", y, model.len(), names)?;
    if !forces.tau.is_empty() {
        crate::kinematics::check_vector("tau", forces.tau, model.len(), names)?;
    }
    validate_loads(model, forces.external)?;
    let kin = &ws.kin;
    let gravity = model
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, b)| b.mass * forces.gravity.dot(&kin.v_OGk_0[i]))
        .sum();
    let applied = if forces.tau.is_empty() {
        0.0
    } else {
        forces.tau.iter().zip(y).map(|(t, s)| t * s).sum()
    };
    let mut external = 0.0;
    for l in forces.external {
        let k = l.body - 1;
        let S = kin.S_0K[k];
        let (f, c) = match l.frame {
            LoadFrame::Inertial => (l.force, l.moment),
            LoadFrame::Body => (S * l.force, S * l.moment),
        };
        let r = S * l.p_OkP_K;
        let v_p = kin.v_OOk_0[k] + kin.w_0K_0[k].cross(&r);
        external += f.dot(&v_p) + c.dot(&kin.w_0K_0[k]);
    }
    Ok(Power {
        gravity,
        applied,
        external,
    })
}
