//! The assigned loads at one motion sample as the external loads of the recursive
//! Newton-Euler algorithm: each (plate, body) series' force F applied at the body's origin Ok,
//! with the moment transferred there, M_Ok = M_O − p_OOk × F (components in R).

use super::filter::AssignedLoads;
use super::GroundReactionError;
use crate::dynamics::{ExternalLoad, LoadFrame};
use crate::kinematics::Data;
use nalgebra::Vector3;

impl AssignedLoads {
    /// An error unless these loads are on the times `time_s` (those of the motion they are
    /// applied to: same count, each within 1 µs).
    pub fn check_times(&self, time_s: &[f64]) -> Result<(), GroundReactionError> {
        let same = self.time_s.len() == time_s.len()
            && self
                .time_s
                .iter()
                .zip(time_s)
                .all(|(a, b)| (a - b).abs() <= 1e-6);
        if same {
            Ok(())
        } else {
            Err(GroundReactionError::TimeBase {
                loads: self.time_s.len(),
                motion: time_s.len(),
            })
        }
    }

    /// Push the loads of motion sample `i` onto `out` as [`ExternalLoad`]s on the bodies'
    /// origins, from the positions in `kin` (current for the sample's posture). Allocates
    /// nothing when `out` has room for [`AssignedLoads::series`]'s length.
    pub fn push_loads(&self, i: usize, kin: &Data, out: &mut Vec<ExternalLoad>) {
        for s in &self.series {
            let f = s.force[i];
            if f == Vector3::zeros() && s.moment_O[i] == Vector3::zeros() {
                continue;
            }
            let p_OOk = kin.p_OOk_0[s.body - 1];
            out.push(ExternalLoad {
                body: s.body,
                p_OkP_K: Vector3::zeros(),
                force: f,
                moment: s.moment_O[i] - p_OOk.cross(&f),
                frame: LoadFrame::Inertial,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::anthropometry::load_builtin;
    use crate::ground_reaction::{measured_loads, Assignment, GroundReactions, Plate};
    use crate::inverse_motion::{inverse_dynamics_of_motion, InverseSettings};
    use crate::kinematics::{update_positions, Configuration, Data};
    use crate::motion::Motion;
    use nalgebra::Vector3;

    /// Standing still on one plate that carries the body weight at the point below the
    /// whole-body mass centre: the load balances gravity, so the root residual force and moment
    /// vanish, whichever foot the load is applied to (the moment is transferred to the foot's
    /// origin); on a point 10 cm forward, the residual moment is m g × 0.1 m about y.
    #[test]
    fn body_weight_under_the_mass_centre_leaves_no_residual() {
        let m = load_builtin("huston-male-50").unwrap();
        let mut c = Configuration::reference(&m);
        c.p_OO1_0 = Vector3::new(0.3, 0.1, 1.0);
        let mut d = Data::new(&m);
        update_positions(&m, &c, &mut d).unwrap();
        let com = m
            .bodies()
            .iter()
            .zip(&d.p_OGk_0)
            .map(|(b, g)| g * b.mass)
            .sum::<Vector3<f64>>()
            / m.total_mass();
        let motion = Motion {
            source: "still".into(),
            time_s: (0..=50).map(|i| 0.1 + i as f64 * 0.01).collect(),
            frames: vec![c; 51],
        };
        let g = InverseSettings::default().gravity;
        let weight = -g * m.total_mass();
        let n = 1001;
        let plate = |x_off: f64| GroundReactions {
            source: "plate".into(),
            time_s: (0..n).map(|i| i as f64 * 0.001).collect(),
            plates: vec![Plate {
                name: String::new(),
                force: vec![weight; n],
                cop: vec![Vector3::new(com.x + x_off, com.y, 0.0); n],
                free_moment: vec![Vector3::zeros(); n],
            }],
        };
        for (foot, x_off) in [(14, 0.0), (17, 0.0), (17, 0.1)] {
            let grf = plate(x_off);
            let loads = measured_loads(
                &m,
                &motion,
                &grf,
                Assignment::Bodies(&[Some(foot)]),
                20.0,
                Some(6.0),
            )
            .unwrap();
            assert!(loads.warnings.is_empty(), "{:?}", loads.warnings);
            let s = InverseSettings {
                measured: Some(loads),
                ..InverseSettings::default()
            };
            let r = inverse_dynamics_of_motion(&m, &motion, &s).unwrap();
            for tau in &r.tau {
                let f = Vector3::new(tau[0], tau[1], tau[2]);
                let mo = Vector3::new(tau[3], tau[4], tau[5]);
                assert!(f.norm() < 1e-6, "foot {foot}: residual force {f}");
                // The centre of pressure x_off in front of the mass centre: the plate's load has
                // the moment (x_off, 0, 0) × (0, 0, m g) = (0, -x_off m g, 0) about the mass
                // centre, which the residual balances: (0, +x_off m g, 0).
                let expect = Vector3::new(0.0, x_off * weight.z, 0.0);
                assert!(
                    (mo - expect).norm() < 1e-6,
                    "foot {foot}: residual moment {mo}"
                );
            }
        }
    }
}
