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
