//! Spatial (6D) vectors in the inertial frame R (Featherstone's notation, in absolute
//! coordinates): motion `[ω; v_P]` and force `[n_P; F]`, angular part first, R components,
//! taken about a reference point P fixed in R.
//!
//! `v_P` is the velocity of the body point that is instantaneously at P, so a body's spatial
//! velocity is the same 6-vector whatever point of the body one starts from; `n_P` is the
//! moment about P. The functions here work for any P. The dynamics algorithms ([`crate::dynamics`]) take P = O1: the point of R where
//! body 1's origin O1 is at the configuration being evaluated (not the origin O of R), so that
//! the quantities keep their digits when the body is far from O.
//!
//! [`Motion`] (velocities, accelerations: rad/s and m/s, or rad/s^2 and m/s^2) and [`Force`]
//! (forces and momenta: N m and N, or N m s and N s) are typed wrappers of the 6-vectors: a
//! [`RigidInertia`] maps a Motion to a Force, and the pairing [`Force::dot`] of a force with
//! a motion is a power (W). Both are `#[repr(transparent)]` over `Vector6<f64>`, Copy, and
//! their operations are inlined component-wise operations of the same order as on the plain
//! vectors.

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

/// Spatial inertia about P of a body of mass `m` with mass centre at `c` (from P) and central
/// inertia `I_G`, all in R: `[[I_G - m [c×]², m [c×]], [-m [c×], m 1]]`.
pub fn inertia(m: f64, c: &Vector3<f64>, i_g: &Matrix3<f64>) -> Matrix6<f64> {
    RigidInertia::new(m, c, i_g).matrix()
}

/// A rigid body's spatial inertia about P, R components, by its ten parameters (Featherstone
/// 2008, Eq. 2.63 with the mass centre c from P): the mass m, the first moment h = m c and the
/// rotational inertia about P, Ī = I_G - m [c×]², standing for the 6x6 matrix
/// `[[Ī, [h×]], [[h×]ᵀ, m 1]]` of [`inertia`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// m, kg.
    pub mass: f64,
    /// h = m c: the first moment of mass about P, R components, kg m.
    pub h: Vector3<f64>,
    /// Ī = I_G + m (|c|² 1 - c cᵀ): the rotational inertia about P, R components, kg m^2
    /// (symmetric when I_G is).
    pub i_o: Matrix3<f64>,
}

impl RigidInertia {
    /// The inertia of a body of mass `m` (kg) with mass centre at `c` (from P, m) and central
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

/// I v for a spatial motion v = [ω; v_P]: `[Ī ω + h × v_P; m v_P - h × ω]` (a momentum for a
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

/// A force `F` acting at the point `p` (from P) with a couple `n`: `[n + p × F; F]`.
#[inline]
pub fn force_at(p: &Vector3<f64>, f: &Vector3<f64>, n: &Vector3<f64>) -> Vector6<f64> {
    join(&(n + p.cross(f)), f)
}

/// A spatial motion vector `[ω; v_P]` (R components, about the reference point P): a body's
/// spatial velocity (rad/s; m/s) or acceleration (rad/s^2; m/s^2).
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion(pub Vector6<f64>);

/// A spatial force vector `[n_P; F]` (R components, the moment about the reference point P
/// first): a force (N m; N) or a momentum (N m s; N s).
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force(pub Vector6<f64>);

/// The operations both kinds share: construction, parts, `+ - += -= * f64` and unary `-`,
/// component-wise and in the order of the plain `Vector6` operations.
macro_rules! spatial_vector {
    ($t:ident) => {
        impl $t {
            /// All zeros.
            #[inline]
            pub fn zeros() -> $t {
                $t(Vector6::zeros())
            }

            /// `[angular; linear]`.
            #[inline]
            pub fn new(angular: &Vector3<f64>, linear: &Vector3<f64>) -> $t {
                $t(join(angular, linear))
            }

            /// The angular part (first three components).
            #[inline]
            pub fn angular(&self) -> Vector3<f64> {
                ang(&self.0)
            }

            /// The linear part (last three components).
            #[inline]
            pub fn linear(&self) -> Vector3<f64> {
                lin(&self.0)
            }
        }

        impl std::ops::Deref for $t {
            type Target = Vector6<f64>;
            #[inline]
            fn deref(&self) -> &Vector6<f64> {
                &self.0
            }
        }

        impl std::ops::DerefMut for $t {
            #[inline]
            fn deref_mut(&mut self) -> &mut Vector6<f64> {
                &mut self.0
            }
        }

        impl std::ops::Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t(self.0 + o.0)
            }
        }

        impl std::ops::Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t(self.0 - o.0)
            }
        }

        impl std::ops::AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.0 += o.0;
            }
        }

        impl std::ops::SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.0 -= o.0;
            }
        }

        impl std::ops::Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t(-self.0)
            }
        }

        impl std::ops::Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t(self.0 * s)
            }
        }
    };
}

spatial_vector!(Motion);
spatial_vector!(Force);

impl Motion {
    /// `self ×m u`: [`cross_motion`] (the rate of a motion vector fixed in a body moving with
    /// `self`).
    #[inline]
    pub fn cross(&self, u: &Motion) -> Motion {
        Motion(cross_motion(&self.0, &u.0))
    }

    /// `self ×f f`: [`cross_force`] (the rate of a force vector fixed in a body moving with
    /// `self`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force(cross_force(&self.0, &f.0))
    }

    /// The same motion about the point `p` (from P, R components, m) as reference point:
    /// `[ω; v_P + ω × p]`.
    #[inline]
    pub fn about(&self, p: &Vector3<f64>) -> Motion {
        let w = self.angular();
        Motion::new(&w, &(self.linear() + w.cross(p)))
    }
}

impl Force {
    /// A force `f` at the point `p` (from P) with a couple `n`: [`force_at`].
    #[inline]
    pub fn at(p: &Vector3<f64>, f: &Vector3<f64>, n: &Vector3<f64>) -> Force {
        Force(force_at(p, f, n))
    }

    /// The dual pairing `f · v`: the power of this force on the motion `v` (W for a force and
    /// a velocity), the same whatever the reference point.
    #[inline]
    pub fn dot(&self, v: &Motion) -> f64 {
        self.0.dot(&v.0)
    }

    /// The same force about the point `p` (from P, R components, m) as reference point:
    /// `[n_P - p × F; F]`.
    #[inline]
    pub fn about(&self, p: &Vector3<f64>) -> Force {
        let f = self.linear();
        Force::new(&(self.angular() - p.cross(&f)), &f)
    }
}

/// A 6x6 spatial inertia (an articulated inertia Iᴬ, a damping) times a motion: a force (the
/// plain matrix-vector product).
impl std::ops::Mul<Motion> for Matrix6<f64> {
    type Output = Force;
    #[inline]
    fn mul(self, v: Motion) -> Force {
        Force(self * v.0)
    }
}

/// I v for a spatial motion: the momentum of a velocity, the force of an acceleration
/// (the same operations as `RigidInertia * Vector6`).
impl std::ops::Mul<Motion> for RigidInertia {
    type Output = Force;
    #[inline]
    fn mul(self, v: Motion) -> Force {
        Force(self * v.0)
    }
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

    #[test]
    fn typed_vectors_pair_to_a_power_that_does_not_depend_on_the_point() {
        let v = Motion(Vector6::new(0.1, 0.2, -0.3, 1.0, -2.0, 0.5));
        let f = Force(Vector6::new(1.0, 2.0, 3.0, -1.0, 0.5, 0.25));
        let p = Vector3::new(0.3, -0.1, 0.7);
        assert!((f.dot(&v) - f.about(&p).dot(&v.about(&p))).abs() < 1e-14);
        assert_eq!((v + v - v * 2.0).0, Vector6::zeros());
        assert_eq!(-f + f, Force::zeros());
        assert_eq!(v.cross(&v).0, cross_motion(&v.0, &v.0));
        assert_eq!(v.cross_force(&f).0, cross_force(&v.0, &f.0));
        let r = RigidInertia::new(2.0, &p, &Matrix3::identity());
        assert_eq!((r * v).0, r * v.0);
        assert_eq!(Force::at(&p, &p, &p).linear(), p);
    }
}
