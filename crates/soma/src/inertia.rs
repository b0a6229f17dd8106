//! Inertia properties: dyadics, second moments, parallel axes, principal moments and axes,
//! physical validity (Huston, Sections 10.1 to 10.7).
//!
//! An [`Inertia`] holds the matrix of an inertia dyadic, `I_ij = n_i · I · n_j` (Huston 10.13),
//! about one point with components in one frame. Which point and which frame is part of every
//! public name that returns one, Drake style (`I_Gk_K`: about the mass centre Gk, components in
//! Bk's frame). Off-diagonal entries are matrix elements: a product of inertia enters with its
//! sign as in Huston (10.13), `I_12 = -Σ m x y`.
//!
//! Units are whatever the caller's mass and length units are (SI inside soma: kg m^2).

use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// Why an inertia matrix cannot be a rigid body's, or why a principal-axes request failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InertiaError {
    /// An entry is NaN or infinite.
    #[error("inertia entry I{row}{col} is not a finite number ({value})")]
    NotFinite {
        /// Row of the entry (1-based).
        row: usize,
        /// Column of the entry (1-based).
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The matrix is not symmetric beyond the tolerance.
    #[error("inertia matrix is not symmetric: I{row}{col} = {a} but I{col}{row} = {b} (rule: I_ij = I_ji, Huston 10.13)")]
    NotSymmetric {
        /// Row of the first entry (1-based).
        row: usize,
        /// Column of the first entry (1-based).
        col: usize,
        /// I_row,col.
        a: f64,
        /// I_col,row.
        b: f64,
    },
    /// A principal moment is negative beyond the tolerance.
    #[error("inertia is not positive semi-definite: principal moment {moment} < 0 (rule: every moment of inertia is >= 0, Huston 10.21)")]
    NotPositive {
        /// The negative principal moment.
        moment: f64,
    },
    /// The triangle inequality on the principal moments fails beyond the tolerance.
    #[error("inertia violates the triangle inequality: I1 + I2 = {sum} < I3 = {largest} (rule: each principal moment is at most the sum of the other two)")]
    Triangle {
        /// The sum of the two smaller principal moments.
        sum: f64,
        /// The largest principal moment.
        largest: f64,
    },
    /// Finite entries so large that the principal moments overflow double precision.
    #[error(
        "the principal moments are not finite: entries up to {scale:e} overflow double precision"
    )]
    Overflow {
        /// The largest entry's magnitude.
        scale: f64,
    },
    /// A mass is negative, zero where it must be positive, or not finite.
    #[error("mass {mass} is not a positive finite number")]
    BadMass {
        /// The mass given.
        mass: f64,
    },
}

/// A finding of [`Inertia::check`] that is within the rounding tolerance: the matrix is
/// accepted, but a person should know.
#[derive(Debug, Clone, PartialEq)]
pub enum InertiaWarning {
    /// Asymmetry within tolerance; the matrix is used symmetrised.
    Asymmetric {
        /// Row of the first entry (1-based).
        row: usize,
        /// Column of the first entry (1-based).
        col: usize,
        /// I_row,col.
        a: f64,
        /// I_col,row.
        b: f64,
    },
    /// A principal moment is zero or slightly negative within tolerance (a particle, a slender rod).
    Degenerate {
        /// The principal moment.
        moment: f64,
    },
    /// The triangle inequality fails, but by less than the rounding of the data.
    Triangle {
        /// The sum of the two smaller principal moments.
        sum: f64,
        /// The largest principal moment.
        largest: f64,
        /// How much the largest exceeds the sum.
        excess: f64,
    },
}

impl std::fmt::Display for InertiaWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InertiaWarning::Asymmetric { row, col, a, b } => write!(
                f,
                "I{row}{col} = {a} and I{col}{row} = {b} differ within the rounding tolerance; the mean is used"
            ),
            InertiaWarning::Degenerate { moment } => write!(
                f,
                "a principal moment is {moment:e}: zero within the rounding tolerance (a particle or a slender rod)"
            ),
            InertiaWarning::Triangle { sum, largest, excess } => write!(
                f,
                "triangle inequality fails within the rounding of the data: I1 + I2 = {sum} < I3 = {largest} by {excess:e}"
            ),
        }
    }
}

/// The tolerance of [`Inertia::check`]: deviations up to `rounding` (in the matrix's own units)
/// are the rounding of printed data and give warnings; larger ones are errors.
///
/// For a table printed to four decimals, `rounding` is half a unit of the last digit times the
/// number of values that enter a rule (see `Tolerance::printed`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute tolerance, in the inertia's units (kg m^2 inside soma).
    pub rounding: f64,
}

impl Tolerance {
    /// Exact data: only floating-point noise (1e-9 of the largest moment) is tolerated.
    pub const EXACT: Tolerance = Tolerance { rounding: 0.0 };

    /// Printed data whose entries are rounded to `half_unit` (half a unit of the last printed
    /// digit): a rule that adds three rounded values may be off by three half units.
    pub fn printed(half_unit: f64) -> Tolerance {
        Tolerance {
            rounding: 3.0 * half_unit.abs(),
        }
    }

    fn band(&self, scale: f64) -> f64 {
        self.rounding + 1e-9 * scale
    }
}

/// An inertia dyadic's matrix `I_ij` (Huston 10.13) about a point, components in a frame.
///
/// Units: mass times length squared (kg m^2 inside soma).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// The 3x3 matrix of matrix elements `I_ij = n_i · I · n_j`.
    pub matrix: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Inertia::zero()
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    /// Sum of dyadics about the same point, in the same frame (Huston 10.28 to 10.40).
    fn add(self, rhs: Inertia) -> Inertia {
        Inertia {
            matrix: self.matrix + rhs.matrix,
        }
    }
}

impl std::ops::AddAssign for Inertia {
    fn add_assign(&mut self, rhs: Inertia) {
        self.matrix += rhs.matrix;
    }
}

impl std::iter::Sum for Inertia {
    fn sum<I: Iterator<Item = Inertia>>(iter: I) -> Inertia {
        iter.fold(Inertia::zero(), |a, b| a + b)
    }
}

/// Principal moments and axes of an inertia (Huston 10.56 to 10.62).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Principal {
    /// Principal moments λa ≤ λb ≤ λc, ascending, in the inertia's units.
    pub moments: [f64; 3],
    /// Unit eigenvectors na, nb, nc as the columns, components in the inertia's frame. They are
    /// orthonormal and right-handed (na × nb = nc, det = +1). The columns form the matrix S of
    /// Huston (10.79): n_i = S n_a.
    pub axes: Matrix3<f64>,
    /// How many principal moments coincide (1: all distinct, 2: a repeated root, 3: a triple
    /// root), judged with a relative tolerance of 1e-9 of the largest moment.
    pub multiplicity: u8,
}

impl Principal {
    /// The unit eigenvector for moment `i` (0, 1, 2), components in the inertia's frame.
    pub fn axis(&self, i: usize) -> Vector3<f64> {
        self.axes.column(i).into_owned()
    }
}

fn skew(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0)
}

impl Inertia {
    /// The zero dyadic.
    pub fn zero() -> Inertia {
        Inertia {
            matrix: Matrix3::zeros(),
        }
    }

    /// From a full matrix of matrix elements `I_ij`. No check: see [`Inertia::check`].
    pub fn from_matrix(matrix: Matrix3<f64>) -> Inertia {
        Inertia { matrix }
    }

    /// From principal (diagonal) moments about the frame's axes.
    pub fn from_diagonal(ixx: f64, iyy: f64, izz: f64) -> Inertia {
        Inertia {
            matrix: Matrix3::from_diagonal(&Vector3::new(ixx, iyy, izz)),
        }
    }

    /// From the six independent matrix elements `I11, I22, I33, I12, I13, I23` (Huston 10.13);
    /// a product of inertia enters with its sign as a matrix element.
    pub fn from_elements(i11: f64, i22: f64, i33: f64, i12: f64, i13: f64, i23: f64) -> Inertia {
        Inertia {
            matrix: Matrix3::new(i11, i12, i13, i12, i22, i23, i13, i23, i33),
        }
    }

    /// Inertia of a particle of mass `m` at position `p` from the reference point:
    /// `I = m (|p|^2 U - p p^T)` (Huston 10.9 to 10.13).
    pub fn of_particle(m: f64, p: &Vector3<f64>) -> Inertia {
        // Huston (10.9): I_a = m p × (n_a × p); in matrix form -m [p×][p×].
        let s = skew(p);
        Inertia {
            matrix: -(s * s) * m,
        }
    }

    /// Inertia about a common point of a set of particles `(m, p)` (Huston 10.28 to 10.31).
    pub fn of_particles<'a, I>(particles: I) -> Inertia
    where
        I: IntoIterator<Item = &'a (f64, Vector3<f64>)>,
    {
        particles
            .into_iter()
            .map(|(m, p)| Inertia::of_particle(*m, p))
            .sum()
    }

    /// Second moment vector `I_a = I · n_a` for the unit vector `n_a` (Huston 10.9).
    pub fn second_moment_vector(&self, n_a: &Vector3<f64>) -> Vector3<f64> {
        self.matrix * n_a
    }

    /// Moment of inertia `I_aa = n_a · I · n_a` for a unit vector (Huston 10.20, 10.21).
    pub fn moment(&self, n_a: &Vector3<f64>) -> f64 {
        n_a.dot(&(self.matrix * n_a))
    }

    /// Product of inertia `I_ab = n_a · I · n_b` for unit vectors (Huston 10.22, 10.23); a
    /// matrix element, with the sign convention of Huston (10.13).
    pub fn product(&self, n_a: &Vector3<f64>, n_b: &Vector3<f64>) -> f64 {
        n_a.dot(&(self.matrix * n_b))
    }

    /// Change of unit-vector basis (Huston 10.26, 10.27). `s_ab` is the transformation matrix
    /// with `n_a = S n_b` in the sense that a vector's `a` components are `S` times its `b`
    /// components; `self` has components in `a`; the result has components in `b`:
    /// `I_b = S^T I_a S`.
    pub fn in_basis(&self, s_ab: &Matrix3<f64>) -> Inertia {
        Inertia {
            matrix: s_ab.transpose() * self.matrix * s_ab,
        }
    }

    /// Re-express in the frame `a` an inertia with components in `b`: `I_a = S I_b S^T`, with
    /// `s_ab` mapping `b` components to `a` components (the transpose of [`Inertia::in_basis`]).
    pub fn rotated(&self, s_ab: &Matrix3<f64>) -> Inertia {
        Inertia {
            matrix: s_ab * self.matrix * s_ab.transpose(),
        }
    }

    /// Parallel axis theorem, from the mass centre G to a point Q (Huston 10.49 to 10.55):
    /// `I_Q = I_G + I(G/Q)`, where `I(G/Q)` is the inertia of a particle of the body's mass at G
    /// about Q, and `p_QG` locates G from Q (same frame as `self`).
    pub fn shift_from_mass_center(&self, mass: f64, p_qg: &Vector3<f64>) -> Inertia {
        // Huston (10.52): I^{B/Q} = I^{B/G} + I^{G/Q}
        Inertia {
            matrix: self.matrix + Inertia::of_particle(mass, p_qg).matrix,
        }
    }

    /// Parallel axis theorem the other way: the central inertia `I_G` from `I_Q` about a point Q,
    /// with `p_QG` locating G from Q (Huston 10.55).
    pub fn shift_to_mass_center(&self, mass: f64, p_qg: &Vector3<f64>) -> Inertia {
        Inertia {
            matrix: self.matrix - Inertia::of_particle(mass, p_qg).matrix,
        }
    }

    /// Radius of gyration `k_a = sqrt(I_aa / m)` about the axis through the reference point along
    /// the unit vector `n_a` (Huston 10.46). Length units. `None` for a non-positive mass or a
    /// negative moment.
    pub fn radius_of_gyration(&self, mass: f64, n_a: &Vector3<f64>) -> Option<f64> {
        let i = self.moment(n_a);
        if !is_positive_finite(mass) || i.is_nan() || i < 0.0 {
            return None;
        }
        Some((i / mass).sqrt())
    }

    /// The invariants `[I_I, I_II, I_III]` of the characteristic equation
    /// `λ^3 - I_I λ^2 + I_II λ - I_III = 0` (Huston 10.62 to 10.65).
    pub fn invariants(&self) -> [f64; 3] {
        let m = &self.matrix;
        // Huston (10.63)
        let i1 = m[(0, 0)] + m[(1, 1)] + m[(2, 2)];
        // Huston (10.64)
        let i2 = m[(1, 1)] * m[(2, 2)] - m[(2, 1)] * m[(1, 2)] + m[(0, 0)] * m[(2, 2)]
            - m[(2, 0)] * m[(0, 2)]
            + m[(0, 0)] * m[(1, 1)]
            - m[(0, 1)] * m[(1, 0)];
        // Huston (10.65)
        let i3 = m.determinant();
        [i1, i2, i3]
    }

    /// The symmetric part `(I + I^T)/2`.
    pub fn symmetrized(&self) -> Inertia {
        Inertia {
            matrix: (self.matrix + self.matrix.transpose()) * 0.5,
        }
    }

    /// Principal moments (ascending) and unit eigenvectors (right-handed, orthonormal) of the
    /// symmetric part of the matrix (Huston 10.56 to 10.62).
    ///
    /// Signs and degenerate roots are fixed so that the result is deterministic:
    /// - each of the first two axes has its largest-magnitude component positive, the third is
    ///   their cross product (so `det = +1`);
    /// - with a repeated root, the axis of the distinct moment is an eigenvector and the two
    ///   axes of the repeated moment are any orthonormal pair in the plane perpendicular to it:
    ///   soma takes the projection of the frame axis most nearly in that plane, then the cross
    ///   product;
    /// - with a triple root every direction is principal and the axes are the frame's own.
    ///
    /// `Err` only for non-finite input.
    pub fn principal(&self) -> Result<Principal, InertiaError> {
        self.ensure_finite()?;
        let sym = self.symmetrized().matrix;
        let scale = sym.abs().max();
        if scale == 0.0 {
            return Ok(Principal {
                moments: [0.0; 3],
                axes: Matrix3::identity(),
                multiplicity: 3,
            });
        }
        let eig = sym.symmetric_eigen();
        let mut order = [0usize, 1, 2];
        // nalgebra's symmetric_eigen does not sort.
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let moments = [
            eig.eigenvalues[order[0]],
            eig.eigenvalues[order[1]],
            eig.eigenvalues[order[2]],
        ];
        let tol = 1e-9 * scale;
        let eq01 = (moments[1] - moments[0]).abs() <= tol;
        let eq12 = (moments[2] - moments[1]).abs() <= tol;
        let (axes, multiplicity) = if eq01 && eq12 {
            (Matrix3::identity(), 3)
        } else if eq01 || eq12 {
            // The distinct moment's axis is well defined.
            let distinct = if eq01 { 2 } else { 0 };
            let d = canonical_sign(eig.eigenvectors.column(order[distinct]).normalize());
            let (u, v) = plane_basis(&d);
            let cols = if distinct == 2 {
                [u, v, d]
            } else {
                // moments[1] == moments[2]: na = d, nb and nc span the plane.
                [d, u, v]
            };
            (right_handed(cols[0], cols[1]), 2)
        } else {
            let a = orthonormal_sign(eig.eigenvectors.column(order[0]).normalize());
            let b0 = eig.eigenvectors.column(order[1]).into_owned();
            let b = orthonormal_sign((b0 - a * a.dot(&b0)).normalize());
            (right_handed(a, b), 1)
        };
        if moments.iter().chain(axes.iter()).any(|x| !x.is_finite()) {
            return Err(InertiaError::Overflow {
                scale: self.matrix.abs().max(),
            });
        }
        Ok(Principal {
            moments,
            axes,
            multiplicity,
        })
    }

    fn ensure_finite(&self) -> Result<(), InertiaError> {
        for r in 0..3 {
            for c in 0..3 {
                let v = self.matrix[(r, c)];
                if !v.is_finite() {
                    return Err(InertiaError::NotFinite {
                        row: r + 1,
                        col: c + 1,
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }

    /// Physical validity: finite, symmetric, positive semi-definite, and satisfying the
    /// triangle inequality on the principal moments. Deviations within `tol` are returned as
    /// warnings (rounding in printed data); larger ones are errors (an impossible inertia).
    pub fn check(&self, tol: Tolerance) -> Result<Vec<InertiaWarning>, InertiaError> {
        self.ensure_finite()?;
        let mut warnings = Vec::new();
        let scale = self.matrix.abs().max();
        let band = tol.band(scale);
        for (r, c) in [(0, 1), (0, 2), (1, 2)] {
            let a = self.matrix[(r, c)];
            let b = self.matrix[(c, r)];
            let d = (a - b).abs();
            if d > band {
                return Err(InertiaError::NotSymmetric {
                    row: r + 1,
                    col: c + 1,
                    a,
                    b,
                });
            } else if d > 1e-12 * scale {
                warnings.push(InertiaWarning::Asymmetric {
                    row: r + 1,
                    col: c + 1,
                    a,
                    b,
                });
            }
        }
        let p = self.principal()?;
        let [l1, l2, l3] = p.moments;
        if l1 < -band {
            return Err(InertiaError::NotPositive { moment: l1 });
        }
        if scale > 0.0 && l1 <= band {
            warnings.push(InertiaWarning::Degenerate { moment: l1 });
        }
        let excess = l3 - (l1 + l2);
        if excess > band {
            return Err(InertiaError::Triangle {
                sum: l1 + l2,
                largest: l3,
            });
        } else if excess > 1e-12 * scale {
            warnings.push(InertiaWarning::Triangle {
                sum: l1 + l2,
                largest: l3,
                excess,
            });
        }
        Ok(warnings)
    }
}

/// True for a finite number > 0 (false for NaN).
pub fn is_positive_finite(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// Flip a unit vector so that its largest-magnitude component is positive.
fn canonical_sign(v: Vector3<f64>) -> Vector3<f64> {
    let i = v.iamax();
    if v[i] < 0.0 {
        -v
    } else {
        v
    }
}

fn orthonormal_sign(v: Vector3<f64>) -> Vector3<f64> {
    canonical_sign(v)
}

/// Columns (a, b, a × b).
fn right_handed(a: Vector3<f64>, b: Vector3<f64>) -> Matrix3<f64> {
    let c = a.cross(&b);
    Matrix3::from_columns(&[a, b, c])
}

/// An orthonormal pair (u, v) perpendicular to the unit vector d, with u the projection of the
/// frame axis most nearly perpendicular to d and v = d × u (so that (u, v, d) is right-handed).
fn plane_basis(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let i = d.iamin();
    let mut e = Vector3::zeros();
    e[i] = 1.0;
    let u = (e - d * d.dot(&e)).normalize();
    let v = d.cross(&u);
    (u, v)
}

/// Mass, mass centre and central inertia of a body or a set of bodies (Huston 10.32 to 10.40).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass m (kg).
    pub mass: f64,
    /// Mass centre G from the reference point, components in the frame (m).
    pub mass_center: Vector3<f64>,
    /// Central inertia `I(B/G)` (kg m^2), components in the frame.
    pub inertia_about_mass_center: Inertia,
}

impl MassProperties {
    /// A particle of mass `m` at `p`.
    pub fn particle(m: f64, p: Vector3<f64>) -> MassProperties {
        MassProperties {
            mass: m,
            mass_center: p,
            inertia_about_mass_center: Inertia::zero(),
        }
    }

    /// Inertia about the point `q` (same frame and origin as the mass centre), by the parallel
    /// axis theorem (Huston 10.52).
    pub fn inertia_about(&self, q: &Vector3<f64>) -> Inertia {
        self.inertia_about_mass_center
            .shift_from_mass_center(self.mass, &(self.mass_center - q))
    }

    /// The composite of several parts, all with components in the same frame and positions from
    /// the same origin (Huston 10.32 to 10.40). Returns `Err` if the total mass is not positive.
    pub fn combine<'a, I>(parts: I) -> Result<MassProperties, InertiaError>
    where
        I: IntoIterator<Item = &'a MassProperties> + Clone,
    {
        let mut mass = 0.0;
        let mut moment = Vector3::zeros();
        for p in parts.clone() {
            mass += p.mass;
            moment += p.mass_center * p.mass;
        }
        if !is_positive_finite(mass) {
            return Err(InertiaError::BadMass { mass });
        }
        let g = moment / mass;
        let inertia = parts.into_iter().map(|p| p.inertia_about(&g)).sum();
        Ok(MassProperties {
            mass,
            mass_center: g,
            inertia_about_mass_center: inertia,
        })
    }
}

#[cfg(test)]
mod tests;
