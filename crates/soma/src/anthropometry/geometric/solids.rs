//! Yeadon's solids of uniform density: the stadium solid (a loft between two parallel stadia,
//! which includes the truncated cone and the cylinder) and the semi-ellipsoid of revolution.
//!
//! M. R. Yeadon (1990), "The simulation of aerial movement—II. A mathematical inertia model of
//! the human body", J. Biomech. 23:67-74, Appendix. A **stadium** of radius r and thickness t
//! is a rectangle 2t × 2r with a half-disc of radius r on each of its short sides: width
//! w = 2t + 2r, depth d = 2r, perimeter p = 4t + 2πr, area A = 4rt + πr². A circle is the
//! stadium with t = 0. A **stadium solid** of height h has a stadium at each end, r and t
//! varying linearly between them.
//!
//! # Frame
//! Each solid has its own frame: origin at the centre of its bottom stadium, `w` (the third
//! axis) along its height towards the top stadium, `u` along the stadium's width (the
//! direction of t), `v` along its depth. Mass centres are on `w`; the central inertia is
//! diagonal in (u, v, w). Units: SI (m, kg/m³, kg, kg m²).
//!
//! # The closed forms
//! With ζ = z/h, r(ζ) = r0 + (r1 − r0)ζ and t(ζ) = t0 + (t1 − t0)ζ, the section's area and
//! second moments about its centre are
//!
//! - A = 4rt + πr²,
//! - ∫v² dA = 4tr³/3 + πr⁴/4 (about the width axis u),
//! - ∫u² dA = 4rt³/3 + πr²t² + 8r³t/3 + πr⁴/4 (about the depth axis v),
//!
//! and mass m = ρh∫A dζ, mass centre z̄ = h∫ζA dζ / ∫A dζ,
//! I_u = ρh(∫∫v²dA dζ + h²∫ζ²A dζ) − m z̄², I_v likewise with ∫u²dA, I_w = ρh∫(∫u²+∫v²)dA dζ.
//! These are Yeadon's Appendix formulas (his F1…F5 are the same integrals written with the
//! ratios a = (r1 − r0)/r0, b = (t1 − t0)/t0); here the polynomials in ζ are integrated
//! exactly from the end values, so no case needs t0 ≠ 0.
//!
//! Yeadon's printed I_u (his I_x) carries the term 4r t³/3 where the section's second moment
//! about the width axis is 4t r³/3 (the integral of v² over the 2t × 2r rectangle); the
//! `yeadon` package (2.0.1) computes it as printed. soma uses 4t r³/3, which the tests check
//! against a numerical integration over the solid; the difference vanishes for circles (t = 0)
//! and is reported by the peer test (docs/measurements.md).

use std::f64::consts::PI;
use thiserror::Error;

/// A stadium that cannot exist.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolidError {
    /// A length that is not a positive finite number.
    #[error("{what} {value} is not a positive finite number")]
    NotPositive {
        /// What the value is ("perimeter", "width", "depth", "radius", "height").
        what: &'static str,
        /// The value (m).
        value: f64,
    },
    /// A thickness below zero.
    #[error("thickness {value} is negative")]
    NegativeThickness {
        /// The value (m).
        value: f64,
    },
    /// p ≤ 2w: a stadium's perimeter exceeds twice its width (r = (p − 2w)/(2π − 4) > 0).
    #[error("perimeter {perimeter:.4} m is not more than twice the width {width:.4} m (a stadium needs 2w < p <= pi w)")]
    PerimeterTooSmall {
        /// p (m).
        perimeter: f64,
        /// w (m).
        width: f64,
    },
    /// p > πw: a perimeter longer than a circle's of that width (t = (πw − p)/(2π − 4) ≥ 0).
    #[error("perimeter {perimeter:.4} m is more than pi times the width {width:.4} m (a stadium needs 2w < p <= pi w; p = pi w is a circle)")]
    PerimeterTooLarge {
        /// p (m).
        perimeter: f64,
        /// w (m).
        width: f64,
    },
    /// d > w: a stadium's depth 2r exceeds its width 2r + 2t.
    #[error("depth {depth:.4} m is more than the width {width:.4} m (a stadium needs d <= w)")]
    DepthExceedsWidth {
        /// d (m).
        depth: f64,
        /// w (m).
        width: f64,
    },
}

fn positive(what: &'static str, value: f64) -> Result<f64, SolidError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SolidError::NotPositive { what, value })
    }
}

/// A stadium (Yeadon 1990, Fig. 2): radius r > 0 and thickness t ≥ 0, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stadium {
    /// r: the radius of the end half-discs, half the depth (m).
    pub radius: f64,
    /// t: half the length of the straight sides (m); 0 for a circle.
    pub thickness: f64,
}

/// Relative slack for p = πw measured as a circle (rounding of the input).
const CIRCLE_SLACK: f64 = 1e-12;

impl Stadium {
    /// From r and t.
    pub fn new(radius: f64, thickness: f64) -> Result<Stadium, SolidError> {
        positive("radius", radius)?;
        if !(thickness.is_finite() && thickness >= 0.0) {
            return Err(SolidError::NegativeThickness { value: thickness });
        }
        Ok(Stadium { radius, thickness })
    }

    /// A circle of perimeter p: r = p/2π, t = 0.
    pub fn circle(perimeter: f64) -> Result<Stadium, SolidError> {
        positive("perimeter", perimeter)?;
        Ok(Stadium {
            radius: perimeter / (2.0 * PI),
            thickness: 0.0,
        })
    }

    /// From perimeter p and width w (Yeadon's usual measurements): t = (πw − p)/(2π − 4),
    /// r = (p − 2w)/(2π − 4). Needs 2w < p ≤ πw.
    pub fn from_perimeter_width(perimeter: f64, width: f64) -> Result<Stadium, SolidError> {
        positive("perimeter", perimeter)?;
        positive("width", width)?;
        if perimeter <= 2.0 * width {
            return Err(SolidError::PerimeterTooSmall { perimeter, width });
        }
        if perimeter > PI * width * (1.0 + CIRCLE_SLACK) {
            return Err(SolidError::PerimeterTooLarge { perimeter, width });
        }
        let k = 2.0 * PI - 4.0;
        Ok(Stadium {
            radius: (perimeter - 2.0 * width) / k,
            thickness: ((PI * width - perimeter) / k).max(0.0),
        })
    }

    /// From depth d = 2r and width w = 2r + 2t. Needs 0 < d ≤ w.
    pub fn from_depth_width(depth: f64, width: f64) -> Result<Stadium, SolidError> {
        positive("depth", depth)?;
        positive("width", width)?;
        if depth > width {
            return Err(SolidError::DepthExceedsWidth { depth, width });
        }
        Ok(Stadium {
            radius: depth / 2.0,
            thickness: (width - depth) / 2.0,
        })
    }

    /// p = 4t + 2πr (m).
    pub fn perimeter(&self) -> f64 {
        4.0 * self.thickness + 2.0 * PI * self.radius
    }

    /// w = 2t + 2r (m).
    pub fn width(&self) -> f64 {
        2.0 * (self.thickness + self.radius)
    }

    /// A = 4rt + πr² (m²).
    pub fn area(&self) -> f64 {
        4.0 * self.radius * self.thickness + PI * self.radius * self.radius
    }
}

/// Mass, mass centre and central inertia of one solid in its own frame (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidProperties {
    /// m (kg).
    pub mass: f64,
    /// z̄: the mass centre's height above the bottom face, along w (m).
    pub mass_center_height: f64,
    /// Central moments about u (the width axis), v (the depth axis) and w (the height axis),
    /// kg m²; the products are zero.
    pub inertia_uvw: [f64; 3],
}

/// Polynomials in ζ with coefficients lowest first, and their integral over [0, 1].
fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn integral(p: &[f64]) -> f64 {
    p.iter()
        .enumerate()
        .map(|(k, c)| c / (k as f64 + 1.0))
        .sum()
}

fn power(p: &[f64], n: usize) -> Vec<f64> {
    (0..n).fold(vec![1.0], |acc, _| mul(&acc, p))
}

fn scaled(p: &[f64], s: f64) -> Vec<f64> {
    p.iter().map(|c| c * s).collect()
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| a.get(i).copied().unwrap_or(0.0) + b.get(i).copied().unwrap_or(0.0))
        .collect()
}

/// The stadium solid of density ρ (kg/m³) and height h (m) between `bottom` and `top`
/// (Yeadon 1990, Appendix; see the module doc for the formulas and the frame).
pub fn stadium_solid(
    density: f64,
    bottom: &Stadium,
    top: &Stadium,
    height: f64,
) -> Result<SolidProperties, SolidError> {
    positive("density", density)?;
    positive("height", height)?;
    let r = [bottom.radius, top.radius - bottom.radius];
    let t = [bottom.thickness, top.thickness - bottom.thickness];
    let zeta = [0.0, 1.0];
    // Section area and second moments as polynomials in ζ.
    let area = add(&scaled(&mul(&r, &t), 4.0), &scaled(&power(&r, 2), PI));
    let r4 = power(&r, 4);
    let vv = add(
        &scaled(&mul(&t, &power(&r, 3)), 4.0 / 3.0),
        &scaled(&r4, PI / 4.0),
    );
    let uu = add(
        &add(
            &scaled(&mul(&r, &power(&t, 3)), 4.0 / 3.0),
            &scaled(&mul(&power(&r, 2), &power(&t, 2)), PI),
        ),
        &add(
            &scaled(&mul(&power(&r, 3), &t), 8.0 / 3.0),
            &scaled(&r4, PI / 4.0),
        ),
    );
    let a0 = integral(&area);
    let a1 = integral(&mul(&area, &zeta));
    let a2 = integral(&mul(&area, &power(&zeta, 2)));
    let mass = density * height * a0;
    let zbar = height * a1 / a0;
    let axial = density * height * (integral(&uu) + integral(&vv));
    let about_base = |s: &[f64]| density * height * (integral(s) + height * height * a2);
    Ok(SolidProperties {
        mass,
        mass_center_height: zbar,
        inertia_uvw: [
            about_base(&vv) - mass * zbar * zbar,
            about_base(&uu) - mass * zbar * zbar,
            axial,
        ],
    })
}

/// The semi-ellipsoid of revolution of density ρ (kg/m³) on a circular base of radius r and
/// height h (m), base down (Yeadon's top of the head): m = 2πρr²h/3, z̄ = 3h/8,
/// I_w = 2mr²/5, I_u = I_v = m(r² + h²)/5 − m z̄².
pub fn semi_ellipsoid(
    density: f64,
    radius: f64,
    height: f64,
) -> Result<SolidProperties, SolidError> {
    positive("density", density)?;
    positive("radius", radius)?;
    positive("height", height)?;
    let mass = 2.0 * PI * density * radius * radius * height / 3.0;
    let zbar = 3.0 * height / 8.0;
    let side = mass * (radius * radius + height * height) / 5.0 - mass * zbar * zbar;
    Ok(SolidProperties {
        mass,
        mass_center_height: zbar,
        inertia_uvw: [side, side, 2.0 * mass * radius * radius / 5.0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Midpoint-rule integration over the solid (n³ cells in the bounding box): mass, z̄ and
    /// central moments about u, v, w.
    fn numerical(density: f64, s0: &Stadium, s1: &Stadium, h: f64, n: usize) -> [f64; 5] {
        let (mut m, mut mz, mut uu, mut vv, mut zz) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let hw = s0.width().max(s1.width()) / 2.0;
        let hd = s0.radius.max(s1.radius);
        let (du, dv, dz) = (2.0 * hw / n as f64, 2.0 * hd / n as f64, h / n as f64);
        for k in 0..n {
            let z = (k as f64 + 0.5) * dz;
            let f = z / h;
            let r = s0.radius + (s1.radius - s0.radius) * f;
            let t = s0.thickness + (s1.thickness - s0.thickness) * f;
            for i in 0..n {
                let u = -hw + (i as f64 + 0.5) * du;
                for j in 0..n {
                    let v = -hd + (j as f64 + 0.5) * dv;
                    let e = (u.abs() - t).max(0.0);
                    if e * e + v * v <= r * r {
                        let dm = density * du * dv * dz;
                        m += dm;
                        mz += dm * z;
                        uu += dm * u * u;
                        vv += dm * v * v;
                        zz += dm * z * z;
                    }
                }
            }
        }
        let zbar = mz / m;
        let zc = zz - m * zbar * zbar;
        [m, zbar, vv + zc, uu + zc, uu + vv]
    }

    #[test]
    fn stadium_from_measurements() {
        let s = Stadium::from_perimeter_width(0.869, 0.324).unwrap();
        assert_relative_eq!(s.perimeter(), 0.869, max_relative = 1e-14);
        assert_relative_eq!(s.width(), 0.324, max_relative = 1e-14);
        let c = Stadium::from_perimeter_width(PI * 0.1, 0.1).unwrap();
        assert_eq!(c.thickness, 0.0);
        assert_relative_eq!(c.radius, 0.05, max_relative = 1e-14);
        let d = Stadium::from_depth_width(0.151, 0.303).unwrap();
        assert_relative_eq!(d.radius, 0.0755);
        assert_relative_eq!(d.width(), 0.303, max_relative = 1e-14);
        assert_relative_eq!(Stadium::circle(1.0).unwrap().radius, 0.5 / PI);
    }

    #[test]
    fn impossible_stadia_are_errors() {
        use SolidError::*;
        let pw = Stadium::from_perimeter_width;
        assert!(matches!(pw(0.2, 0.1), Err(PerimeterTooSmall { .. })));
        assert!(matches!(pw(0.15, 0.1), Err(PerimeterTooSmall { .. })));
        assert!(matches!(pw(0.32, 0.1), Err(PerimeterTooLarge { .. })));
        assert!(matches!(
            pw(-0.3, 0.1),
            Err(NotPositive {
                what: "perimeter",
                ..
            })
        ));
        assert!(matches!(
            pw(0.3, 0.0),
            Err(NotPositive { what: "width", .. })
        ));
        assert!(matches!(pw(f64::NAN, 0.1), Err(NotPositive { .. })));
        assert!(matches!(
            Stadium::from_depth_width(0.2, 0.1),
            Err(DepthExceedsWidth { .. })
        ));
        assert!(matches!(Stadium::circle(0.0), Err(NotPositive { .. })));
        assert!(matches!(
            Stadium::new(0.1, -0.01),
            Err(NegativeThickness { .. })
        ));
        let s = Stadium::new(0.1, 0.1).unwrap();
        assert!(stadium_solid(1000.0, &s, &s, 0.0).is_err());
        assert!(stadium_solid(-1.0, &s, &s, 1.0).is_err());
        assert!(semi_ellipsoid(1000.0, 0.1, f64::INFINITY).is_err());
    }

    #[test]
    fn stadium_prism_with_no_thickness_is_a_cylinder() {
        let (rho, r, h) = (1000.0, 0.07, 0.3);
        let c = Stadium::new(r, 0.0).unwrap();
        let p = stadium_solid(rho, &c, &c, h).unwrap();
        let m = rho * PI * r * r * h;
        assert_relative_eq!(p.mass, m, max_relative = 1e-14);
        assert_relative_eq!(p.mass_center_height, h / 2.0, max_relative = 1e-14);
        let side = m * (3.0 * r * r + h * h) / 12.0;
        assert_relative_eq!(p.inertia_uvw[0], side, max_relative = 1e-13);
        assert_relative_eq!(p.inertia_uvw[1], side, max_relative = 1e-13);
        assert_relative_eq!(p.inertia_uvw[2], m * r * r / 2.0, max_relative = 1e-13);
    }

    #[test]
    fn truncated_cone_matches_the_textbook() {
        // Frustum of radii R (bottom) and r (top): z̄ = h (R² + 2Rr + 3r²) / (4 (R² + Rr + r²)),
        // I_w = 3m (R⁵ − r⁵) / (10 (R³ − r³)).
        let (rho, rb, rt, h) = (1050.0, 0.09, 0.05, 0.4);
        let p = stadium_solid(
            rho,
            &Stadium::new(rb, 0.0).unwrap(),
            &Stadium::new(rt, 0.0).unwrap(),
            h,
        )
        .unwrap();
        let m = rho * PI * h * (rb * rb + rb * rt + rt * rt) / 3.0;
        assert_relative_eq!(p.mass, m, max_relative = 1e-14);
        let zbar =
            h * (rb * rb + 2.0 * rb * rt + 3.0 * rt * rt) / (4.0 * (rb * rb + rb * rt + rt * rt));
        assert_relative_eq!(p.mass_center_height, zbar, max_relative = 1e-14);
        let iw = 3.0 * m * (rb.powi(5) - rt.powi(5)) / (10.0 * (rb.powi(3) - rt.powi(3)));
        assert_relative_eq!(p.inertia_uvw[2], iw, max_relative = 1e-13);
        // A cone (top radius zero) has z̄ = h/4.
        let cone = stadium_solid(
            rho,
            &Stadium::new(rb, 0.0).unwrap(),
            &Stadium {
                radius: 0.0,
                thickness: 0.0,
            },
            h,
        )
        .unwrap();
        assert_relative_eq!(cone.mass_center_height, h / 4.0, max_relative = 1e-14);
    }

    #[test]
    fn stadium_with_no_radius_limit_is_a_box() {
        // r → 0 leaves the 2t × 2r rectangle: a box of sides 2t, 2r, h.
        let (rho, r, t, h) = (900.0, 1e-7, 0.12, 0.25);
        let s = Stadium::new(r, t).unwrap();
        let p = stadium_solid(rho, &s, &s, h).unwrap();
        let (a, b) = (2.0 * t, 2.0 * r);
        let m = rho * a * b * h;
        assert_relative_eq!(p.mass, m, max_relative = 1e-5);
        assert_relative_eq!(
            p.inertia_uvw[0],
            m * (b * b + h * h) / 12.0,
            max_relative = 1e-5
        );
        assert_relative_eq!(
            p.inertia_uvw[1],
            m * (a * a + h * h) / 12.0,
            max_relative = 1e-5
        );
        assert_relative_eq!(
            p.inertia_uvw[2],
            m * (a * a + b * b) / 12.0,
            max_relative = 1e-5
        );
    }

    #[test]
    fn closed_forms_match_numerical_integration() {
        let cases = [
            (
                Stadium::new(0.097, 0.065).unwrap(),
                Stadium::new(0.08, 0.06).unwrap(),
                0.14,
            ),
            (
                Stadium {
                    radius: 0.0,
                    thickness: 0.0,
                },
                Stadium::new(0.05, 0.1).unwrap(),
                0.2,
            ),
            (
                Stadium::new(0.06, 0.0).unwrap(),
                Stadium::new(0.02, 0.03).unwrap(),
                0.1,
            ),
        ];
        for (s0, s1, h) in cases {
            let p = stadium_solid(1000.0, &s0, &s1, h).unwrap();
            let n = numerical(1000.0, &s0, &s1, h, 240);
            assert_relative_eq!(p.mass, n[0], max_relative = 2e-3);
            assert_relative_eq!(p.mass_center_height, n[1], max_relative = 2e-3);
            for k in 0..3 {
                assert_relative_eq!(p.inertia_uvw[k], n[2 + k], max_relative = 5e-3);
            }
        }
    }

    /// Yeadon's F-functions (1990, Appendix): F1…F5 integrate products of (1 + aζ) and
    /// (1 + bζ); with a = (r1 − r0)/r0 and b = (t1 − t0)/t0 they give the same mass, mass
    /// centre, I_v and I_w as the end-value form.
    #[test]
    fn agrees_with_yeadons_ratio_form() {
        let f1 = |a: f64, b: f64| 1.0 + (a + b) / 2.0 + a * b / 3.0;
        let f2 = |a: f64, b: f64| 0.5 + (a + b) / 3.0 + a * b / 4.0;
        let f3 = |a: f64, b: f64| 1.0 / 3.0 + (a + b) / 4.0 + a * b / 5.0;
        let f4 = |a: f64, b: f64| {
            1.0 + (a + 3.0 * b) / 2.0
                + (a * b + b * b)
                + (3.0 * a * b * b + b.powi(3)) / 4.0
                + a * b.powi(3) / 5.0
        };
        let f5 = |a: f64, b: f64| {
            1.0 + (a + b)
                + (a * a + 4.0 * a * b + b * b) / 3.0
                + a * b * (a + b) / 2.0
                + a * a * b * b / 5.0
        };
        let (d, h) = (1010.0, 0.139);
        let (s0, s1) = (
            Stadium::new(0.0968, 0.0652).unwrap(),
            Stadium::new(0.081, 0.058).unwrap(),
        );
        let (r0, t0) = (s0.radius, s0.thickness);
        let a = (s1.radius - r0) / r0;
        let b = (s1.thickness - t0) / t0;
        let m = d * h * r0 * (4.0 * t0 * f1(a, b) + PI * r0 * f1(a, a));
        let z = d * h * h * (4.0 * r0 * t0 * f2(a, b) + PI * r0 * r0 * f2(a, a)) / m;
        let iw = d
            * h
            * (4.0 * r0 * t0.powi(3) * f4(a, b) / 3.0
                + PI * r0 * r0 * t0 * t0 * f5(a, b)
                + 4.0 * r0.powi(3) * t0 * f4(b, a)
                + PI * r0.powi(4) * f4(a, a) / 2.0);
        let iv = d
            * h
            * (4.0 * r0 * t0.powi(3) * f4(a, b) / 3.0
                + PI * r0 * r0 * t0 * t0 * f5(a, b)
                + 8.0 * r0.powi(3) * t0 * f4(b, a) / 3.0
                + PI * r0.powi(4) * f4(a, a) / 4.0)
            + d * h.powi(3) * (4.0 * r0 * t0 * f3(a, b) + PI * r0 * r0 * f3(a, a))
            - m * z * z;
        // I_u with the section's 4 t r³ / 3 (see the module doc).
        let iu =
            d * h * (4.0 * r0.powi(3) * t0 * f4(b, a) / 3.0 + PI * r0.powi(4) * f4(a, a) / 4.0)
                + d * h.powi(3) * (4.0 * r0 * t0 * f3(a, b) + PI * r0 * r0 * f3(a, a))
                - m * z * z;
        let p = stadium_solid(d, &s0, &s1, h).unwrap();
        assert_relative_eq!(p.mass, m, max_relative = 1e-13);
        assert_relative_eq!(p.mass_center_height, z, max_relative = 1e-13);
        assert_relative_eq!(p.inertia_uvw[0], iu, max_relative = 1e-12);
        assert_relative_eq!(p.inertia_uvw[1], iv, max_relative = 1e-12);
        assert_relative_eq!(p.inertia_uvw[2], iw, max_relative = 1e-12);
    }

    #[test]
    fn semi_ellipsoid_limits() {
        // A hemisphere: z̄ = 3r/8, I about the base's diameter = 2mr²/5.
        let (rho, r) = (1110.0, 0.09);
        let p = semi_ellipsoid(rho, r, r).unwrap();
        let m = 2.0 * PI * rho * r.powi(3) / 3.0;
        assert_relative_eq!(p.mass, m, max_relative = 1e-14);
        assert_relative_eq!(p.mass_center_height, 3.0 * r / 8.0);
        let z = 3.0 * r / 8.0;
        assert_relative_eq!(
            p.inertia_uvw[0] + m * z * z,
            2.0 * m * r * r / 5.0,
            max_relative = 1e-13
        );
        assert_relative_eq!(
            p.inertia_uvw[2],
            2.0 * m * r * r / 5.0,
            max_relative = 1e-13
        );
    }
}
