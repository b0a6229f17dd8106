//! Spatial (6D) vectors in the inertial frame R, about the origin O (Featherstone's notation,
//! in absolute coordinates): motion `[ω; v_O]` and force `[n_O; F]`, angular part first.
//!
//! `v_O` is the velocity of the body point that is instantaneously at O, so a body's spatial
//! velocity is the same 6-vector whatever point of the body one starts from.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The angular part (first three components).
#[inline]
pub fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// The linear part (last three components).
#[inline]
pub fn lin(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

/// `[a; b]`.
#[inline]
pub fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Motion cross product `v ×m u` (the derivative of a motion vector fixed in a body moving
/// with `v`).
#[inline]
pub fn cross_motion(v: &Vector6<f64>, u: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (ang(v), lin(v));
    let (uw, uv) = (ang(u), lin(u));
    join(&w.cross(&uw), &(vo.cross(&uw) + w.cross(&uv)))
}

/// Force cross product `v ×f f`.
#[inline]
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (ang(v), lin(v));
    let (n, fl) = (ang(f), lin(f));
    join(&(w.cross(&n) + vo.cross(&fl)), &w.cross(&fl))
}

/// Spatial inertia about O of a body of mass `m` with mass centre at `c` (from O) and central
/// inertia `I_G`, all in R: `[[I_G - m [c×]², m [c×]], [-m [c×], m 1]]`.
pub fn inertia(m: f64, c: &Vector3<f64>, i_g: &Matrix3<f64>) -> Matrix6<f64> {
    RigidInertia::new(m, c, i_g).matrix()
}

/// A rigid body's spatial inertia about O, R components, by its ten parameters (Featherstone
/// 2008, Eq. 2.63 with the mass centre c from O): the mass m, the first moment h = m c and the
/// rotational inertia about O, Ī = I_G - m [c×]², standing for the 6x6 matrix
/// `[[Ī, [h×]], [[h×]ᵀ, m 1]]` of [`inertia`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// m, kg.
    pub mass: f64,
    /// h = m c: the first moment of mass about O, R components, kg m.
    pub h: Vector3<f64>,
    /// Ī = I_G + m (|c|² 1 - c cᵀ): the rotational inertia about O, R components, kg m^2
    /// (symmetric when I_G is).
    pub i_o: Matrix3<f64>,
}

impl RigidInertia {
    /// The inertia of a body of mass `m` (kg) with mass centre at `c` (from O, m) and central
    /// inertia `i_g` (kg m^2), all in R.
    pub fn new(m: f64, c: &Vector3<f64>, i_g: &Matrix3<f64>) -> RigidInertia {
        let cc = c * c.transpose();
        RigidInertia {
            mass: m,
            h: c * m,
            i_o: i_g + (Matrix3::from_diagonal_element(c.norm_squared()) - cc) * m,
        }
    }

    /// The 6x6 matrix, `[[Ī, [h×]], [[h×]ᵀ, m 1]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        self.write_matrix(&mut out);
        out
    }

    /// [`RigidInertia::matrix`] written into `out` (every entry).
    #[inline]
    pub fn write_matrix(&self, out: &mut Matrix6<f64>) {
        let (m, h) = (self.mass, self.h);
        for c in 0..3 {
            for r in 0..3 {
                out[(r, c)] = self.i_o[(r, c)];
                out[(r + 3, c + 3)] = if r == c { m } else { 0.0 };
            }
        }
        // [h×] = [[0, -hz, hy], [hz, 0, -hx], [-hy, hx, 0]] top right, its transpose
        // (= -[h×]) bottom left.
        let hx = [[0.0, -h.z, h.y], [h.z, 0.0, -h.x], [-h.y, h.x, 0.0]];
        for r in 0..3 {
            for c in 0..3 {
                out[(r, c + 3)] = hx[r][c];
                out[(c + 3, r)] = hx[r][c];
            }
        }
    }
}

/// I v for a spatial motion v = [ω; v_O]: `[Ī ω + h × v_O; m v_O - h × ω]` (a momentum for a
/// velocity, a force for an acceleration).
impl std::ops::Mul<Vector6<f64>> for RigidInertia {
    type Output = Vector6<f64>;
    #[inline]
    fn mul(self, v: Vector6<f64>) -> Vector6<f64> {
        let (w, vo) = (ang(&v), lin(&v));
        join(
            &(self.i_o * w + self.h.cross(&vo)),
            &(vo * self.mass - self.h.cross(&w)),
        )
    }
}

/// A force `F` acting at the point `p` (from O) with a couple `n`: `[n + p × F; F]`.
#[inline]
pub fn force_at(p: &Vector3<f64>, f: &Vector3<f64>, n: &Vector3<f64>) -> Vector6<f64> {
    join(&(n + p.cross(f)), f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_gives_momentum_and_energy() {
        let m = 2.0;
        let c = Vector3::new(0.1, -0.2, 0.3);
        let ig = Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, -0.02, 0.0, -0.02, 0.25);
        let w = Vector3::new(0.4, -1.0, 2.0);
        let v_o = Vector3::new(1.0, 0.5, -0.3);
        let v = join(&w, &v_o);
        let h = inertia(m, &c, &ig) * v;
        let v_g = v_o + w.cross(&c);
        assert!((lin(&h) - v_g * m).norm() < 1e-14);
        assert!((ang(&h) - (ig * w + c.cross(&(v_g * m)))).norm() < 1e-14);
        let t = 0.5 * v.dot(&h);
        assert!((t - 0.5 * (m * v_g.norm_squared() + w.dot(&(ig * w)))).abs() < 1e-14);
    }

    #[test]
    fn rigid_inertia_is_the_matrix() {
        let c = Vector3::new(0.1, -0.2, 0.3);
        let ig = Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, -0.02, 0.0, -0.02, 0.25);
        let r = RigidInertia::new(2.0, &c, &ig);
        let v = Vector6::new(0.4, -1.0, 2.0, 1.0, 0.5, -0.3);
        let m = r.matrix();
        assert_eq!(m, m.transpose());
        assert!((r * v - m * v).norm() < 1e-14);
        let cx = c.cross_matrix();
        assert!((m.fixed_view::<3, 3>(0, 0) - (ig - cx * cx * 2.0)).norm() < 1e-15);
    }

    #[test]
    fn cross_products_are_dual() {
        // (v ×m u) · f = -u · (v ×f f).
        let v = Vector6::new(0.1, 0.2, -0.3, 1.0, -2.0, 0.5);
        let u = Vector6::new(-0.4, 0.7, 0.2, 0.3, 0.1, -1.0);
        let f = Vector6::new(1.0, 2.0, 3.0, -1.0, 0.5, 0.25);
        assert!((cross_motion(&v, &u).dot(&f) + u.dot(&cross_force(&v, &f))).abs() < 1e-14);
    }
}
