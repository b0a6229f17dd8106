//! Compliant contact between the ground plane z = 0 and spheres fixed on segments:
//! Hunt-Crossley normal force with regularized Coulomb friction.
//!
//! For a sphere of radius r with centre C, the contact point P is the sphere's lowest point,
//! C - r ẑ, and the penetration is δ = r - C_z. When δ > 0, with δ̇ = -v_P,z:
//! - normal force F_n = k δ^n (1 + 3/2 c δ̇), and never pulling (F_n ≥ 0)
//!   (Hunt & Crossley 1975; c in s/m);
//! - friction F_t = -μ F_n tanh(|v_t| / v_s) v_t / |v_t|, v_t the horizontal velocity of P.

use crate::kinematics::Data;
use nalgebra::{Matrix3, Vector3};

/// A contact sphere fixed in a body.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSphere {
    /// Its name, e.g. `right_heel`.
    pub name: String,
    /// The body it is fixed in.
    pub body: usize,
    /// Its centre from the body's origin Ok, components in Bk's frame, m.
    pub center: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

/// The ground's contact parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Stiffness k, N/m^n.
    pub stiffness: f64,
    /// Exponent n (1.5 for Hertzian spheres).
    pub exponent: f64,
    /// Hunt-Crossley damping c, s/m.
    pub damping: f64,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Slip speed v_s of the regularized friction, m/s.
    pub slip_speed: f64,
}

impl Default for Ground {
    fn default() -> Self {
        Ground {
            stiffness: 2.0e5,
            exponent: 1.5,
            damping: 1.0,
            friction: 0.8,
            slip_speed: 0.05,
        }
    }
}

/// The contact point P of `sphere` (its lowest point, C - r ẑ, in R, m) and P's velocity
/// (R, m/s), from the positions and velocities of the bodies in `kin`.
pub(crate) fn contact_point(kin: &Data, sphere: &ContactSphere) -> (Vector3<f64>, Vector3<f64>) {
    let i = sphere.body - 1;
    let center = kin.p_OOk_0[i] + kin.S_0K[i] * sphere.center;
    let p = center - Vector3::new(0.0, 0.0, sphere.radius);
    let v = kin.v_OOk_0[i] + kin.w_0K_0[i].cross(&(p - kin.p_OOk_0[i]));
    (p, v)
}

/// The force of the ground on a sphere whose lowest point is at `p` moving with `v` (R),
/// and the penetration depth.
pub fn ground_force(g: &Ground, p: &Vector3<f64>, v: &Vector3<f64>) -> (Vector3<f64>, f64) {
    let c = ground_contact(g, p, v);
    (c.force, c.depth)
}

/// A contact's force and its derivatives, for linearly implicit integration
/// ([`ground_contact`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundContact {
    /// The force of the ground on the sphere at its lowest point P, N (R components).
    pub force: Vector3<f64>,
    /// The penetration δ, m (zero without contact).
    pub depth: f64,
    /// C = -∂F/∂v_P, N s/m (R).
    pub damping: Matrix3<f64>,
    /// K = -∂F/∂p_P, N/m (R).
    pub stiffness: Matrix3<f64>,
}

/// The elastic part k δ^n of the normal force at penetration δ > 0, N (its potential is
/// k δ^(n+1) / (n+1): [`spring_force`] times δ / (n+1)).
pub(crate) fn spring_force(g: &Ground, depth: f64) -> f64 {
    // δ^n; δ √δ for Hertz's n = 1.5 (pow costs ten times as much).
    let power = if g.exponent == 1.5 {
        depth * depth.sqrt()
    } else {
        depth.powf(g.exponent)
    };
    g.stiffness * power
}

/// [`ground_force`] and its derivatives at P, computed together.
///
/// The damping C = -∂F/∂v_P (3x3, N s/m, in R): the normal damping ∂F_n/∂δ̇ = 3/2 c k δ^n on
/// zz (when F_n > 0), and the friction's μ F_n (ψ (I - t tᵀ) + φ' t tᵀ) on the horizontal
/// block, with t = v_t/|v_t|, φ(s) = tanh(s/v_s), ψ = φ/s (μ F_n / v_s I at rest). The
/// coupling of friction to the normal speed is left out, so that C is symmetric and positive
/// semi-definite.
///
/// The stiffness K = -∂F/∂p_P: the normal ∂F_n/∂δ = n k δ^(n-1) (1 + 3/2 c δ̇) on zz (when
/// F_n > 0); the friction's dependence on the depth (through F_n) is left out likewise.
/// All zero without contact.
pub fn ground_contact(g: &Ground, p: &Vector3<f64>, v: &Vector3<f64>) -> GroundContact {
    let mut out = GroundContact {
        force: Vector3::zeros(),
        depth: 0.0,
        damping: Matrix3::zeros(),
        stiffness: Matrix3::zeros(),
    };
    let depth = -p.z;
    if depth <= 0.0 {
        return out;
    }
    out.depth = depth;
    let spring = spring_force(g, depth);
    let factor = 1.0 + 1.5 * g.damping * (-v.z);
    let fn_ = spring * factor;
    if fn_ <= 0.0 {
        return out;
    }
    let c = &mut out.damping;
    c[(2, 2)] = 1.5 * g.damping * spring;
    out.stiffness[(2, 2)] = g.exponent * spring / depth * factor;
    let vs = g.slip_speed;
    let s = (v.x * v.x + v.y * v.y).sqrt();
    let mu_n = g.friction * fn_;
    let th = crate::fast_math::tanh(s / vs);
    out.force = if s > 0.0 {
        let ft = -Vector3::new(v.x, v.y, 0.0) / s * (mu_n * th);
        Vector3::new(ft.x, ft.y, fn_)
    } else {
        Vector3::new(0.0, 0.0, fn_)
    };
    if s > 1e-9 * vs {
        let t = nalgebra::Vector2::new(v.x, v.y) / s;
        let tt = t * t.transpose();
        let blk =
            ((nalgebra::Matrix2::identity() - tt) * (th / s) + tt * ((1.0 - th * th) / vs)) * mu_n;
        c.fixed_view_mut::<2, 2>(0, 0).copy_from(&blk);
    } else {
        c[(0, 0)] = mu_n / vs;
        c[(1, 1)] = mu_n / vs;
    }
    out
}

/// The default contact set of a 17-segment model with Huston's numbering and the built-in
/// landmarks: heels and toes (on the soles), knees, hands, elbows, buttocks and head, and
/// also the chest (front and back), the belly and the shoulders, so that a body landing on its
/// face, back or side is carried by spheres, not only by its limbs.
/// Positions come from the model's landmarks and joint centres; radii are typical for an
/// adult (documented in docs/scenario-format.md).
pub fn default_spheres(model: &crate::model::Model) -> Vec<ContactSphere> {
    let mut out = Vec::new();
    let mut add = |name: &str, body: usize, center: Vector3<f64>, radius: f64| {
        if body >= 1 && body <= model.len() {
            out.push(ContactSphere {
                name: name.to_string(),
                body,
                center,
                radius,
            });
        }
    };
    let lm = |n: &str| model.landmark(n).map(|l| (l.body, l.p_OkP_K));
    let r_foot = 0.025;
    for side in ["right", "left"] {
        for part in ["heel", "toe"] {
            if let Some((b, p)) = lm(&format!("{side}_{part}")) {
                add(
                    &format!("{side}_{part}"),
                    b,
                    p + Vector3::new(0.0, 0.0, r_foot),
                    r_foot,
                );
            }
        }
    }
    let origin = |b: usize| model.body(b).map(|_| ());
    // Knees: the lower legs' origins, a sphere in front of the joint.
    for (name, b) in [("right_knee", 13), ("left_knee", 16)] {
        if origin(b).is_some() {
            add(name, b, Vector3::new(0.03, 0.0, 0.0), 0.05);
        }
    }
    // Elbows: the forearms' origins, behind the joint.
    for (name, b) in [("right_elbow", 10), ("left_elbow", 5)] {
        if origin(b).is_some() {
            add(name, b, Vector3::new(-0.02, 0.0, 0.0), 0.04);
        }
    }
    // Hands: at the hand's mass centre.
    for (name, b) in [("right_hand", 11), ("left_hand", 6)] {
        if let Some(body) = model.body(b) {
            add(name, b, body.p_OkGk_K, 0.04);
        }
    }
    // Buttocks: behind and below the pelvis origin.
    if model.body(1).is_some() {
        add("right_buttock", 1, Vector3::new(-0.08, -0.07, -0.06), 0.08);
        add("left_buttock", 1, Vector3::new(-0.08, 0.07, -0.06), 0.08);
    }
    // The trunk's front and back, so that a body falling on its face or its back lands on it:
    // the chest (front and back) and the belly, in the chest's and lumbar's frames.
    if model.body(3).is_some() {
        add("chest_front", 3, Vector3::new(0.06, 0.0, 0.12), 0.10);
        add("upper_back", 3, Vector3::new(-0.06, 0.0, 0.12), 0.10);
    }
    if model.body(2).is_some() {
        add("belly", 2, Vector3::new(0.04, 0.0, 0.10), 0.10);
    }
    // Shoulders: at the upper arms' origins.
    for (name, b) in [("right_shoulder", 9), ("left_shoulder", 4)] {
        if origin(b).is_some() {
            add(name, b, Vector3::new(0.0, 0.0, 0.0), 0.05);
        }
    }
    // Head: a sphere about the head's mass centre.
    if let Some(body) = model.body(8) {
        add("head", 8, body.p_OkGk_K, 0.10);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hunt_crossley_and_friction() {
        let g = Ground::default();
        let (f, d) = ground_force(&g, &Vector3::new(0.0, 0.0, 0.01), &Vector3::zeros());
        assert_eq!((f, d), (Vector3::zeros(), 0.0));
        let (f, d) = ground_force(&g, &Vector3::new(0.0, 0.0, -0.004), &Vector3::zeros());
        assert!((d - 0.004).abs() < 1e-15);
        assert!((f.z - 2.0e5 * 0.004f64.powf(1.5)).abs() < 1e-9);
        // Moving down: more force; sliding along +X: friction along -X.
        let (f2, _) = ground_force(
            &g,
            &Vector3::new(0.0, 0.0, -0.004),
            &Vector3::new(1.0, 0.0, -0.1),
        );
        assert!(f2.z > f.z);
        assert!(f2.x < 0.0 && (f2.x + 0.8 * f2.z * (20.0f64).tanh()).abs() < 1e-9);
        // Pulling away fast: never pulls.
        let (f3, _) = ground_force(
            &g,
            &Vector3::new(0.0, 0.0, -0.004),
            &Vector3::new(0.0, 0.0, 10.0),
        );
        assert_eq!(f3.z, 0.0);
    }

    #[test]
    fn damping_is_the_speed_derivative_of_the_force() {
        // C = -∂F/∂v by central differences (without the friction-normal coupling, which C
        // leaves out: checked on the columns of v_x, v_y, and on F_z for v_z).
        let g = Ground::default();
        let p = Vector3::new(0.1, 0.2, -0.004);
        for v in [
            Vector3::new(0.03, -0.02, -0.1),
            Vector3::new(0.0, 0.0, 0.05),
            Vector3::new(1.0, 0.5, 0.0),
        ] {
            let c = ground_contact(&g, &p, &v).damping;
            let eps = 1e-7;
            for col in 0..3 {
                let (mut vp, mut vm) = (v, v);
                vp[col] += eps;
                vm[col] -= eps;
                let fd = -(ground_force(&g, &p, &vp).0 - ground_force(&g, &p, &vm).0) / (2.0 * eps);
                let rows: &[usize] = if col == 2 { &[2] } else { &[0, 1, 2] };
                for &row in rows {
                    assert!(
                        (fd[row] - c[(row, col)]).abs() < 1e-5 * (1.0 + fd[row].abs()),
                        "v {v:?} C[{row}][{col}] {} vs {}",
                        c[(row, col)],
                        fd[row]
                    );
                }
            }
            assert_eq!(c, c.transpose());
        }
        assert_eq!(
            ground_contact(&g, &Vector3::new(0.0, 0.0, 0.01), &Vector3::zeros()).damping,
            Matrix3::zeros()
        );
    }

    #[test]
    fn stiffness_is_the_position_derivative_of_the_normal_force() {
        // K = -∂F/∂p by central differences: F_z in p_z; F does not change with the
        // horizontal position; the friction's depth dependence is left out of K.
        let g = Ground::default();
        for (p, v) in [
            (
                Vector3::new(0.1, 0.2, -0.004),
                Vector3::new(0.03, -0.02, -0.1),
            ),
            (
                Vector3::new(0.0, 0.0, -0.0005),
                Vector3::new(0.0, 0.0, 0.05),
            ),
            (Vector3::new(-0.3, 0.0, -0.01), Vector3::zeros()),
        ] {
            let c = ground_contact(&g, &p, &v);
            assert_eq!((c.force, c.depth), ground_force(&g, &p, &v));
            let eps = 1e-8;
            let (mut pp, mut pm) = (p, p);
            pp.z += eps;
            pm.z -= eps;
            let fd = -(ground_force(&g, &pp, &v).0.z - ground_force(&g, &pm, &v).0.z) / (2.0 * eps);
            let k = c.stiffness[(2, 2)];
            assert!((fd - k).abs() < 1e-6 * fd.abs(), "p {p:?}: {k} vs {fd}");
            assert!(k > 0.0);
            let mut off = c.stiffness;
            off[(2, 2)] = 0.0;
            assert_eq!(off, Matrix3::zeros());
        }
    }
}
