//! The scene of a motion: for each frame, each body's ellipsoid of equal inertia (centre,
//! orientation, semi-axes), its joint point and the sticks of a stick figure, in R.
//!
//! The ellipsoid of equal inertia of a body of mass m whose central principal moments are
//! I1, I2, I3 (about the principal axes n1, n2, n3) is the homogeneous solid ellipsoid of the
//! same mass and the same central inertia. Its semi-axes along n1, n2, n3 are
//!
//! a1 = sqrt(5 / (2m) (I2 + I3 - I1)), a2 = sqrt(5 / (2m) (I3 + I1 - I2)),
//! a3 = sqrt(5 / (2m) (I1 + I2 - I3)),
//!
//! the inverse of I1 = m/5 (a2² + a3²), I2 = m/5 (a3² + a1²), I3 = m/5 (a1² + a2²). When the
//! triangle inequality of the moments holds only at rounding level (a body thin as a rod), the
//! radicand is at or below zero: the semi-axis is then clamped at [`MIN_SEMI_AXIS_M`] and
//! marked `clamped`, and that ellipsoid only approximates the body's inertia.

#![allow(non_snake_case)]

use super::ViewError;
use crate::kinematics::{update_positions_unchecked, Data};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::{Matrix3, Vector3};

/// The smallest semi-axis drawn, m (a clamp for rod-like bodies).
pub const MIN_SEMI_AXIS_M: f64 = 0.005;

/// A body's ellipsoid of equal inertia, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipsoid {
    /// Semi-axes a1, a2, a3 along the principal axes n1, n2, n3, m.
    pub semi_axes: [f64; 3],
    /// Whether each semi-axis was clamped at `MIN_SEMI_AXIS_M`.
    pub clamped: [bool; 3],
    /// The principal axes n1, n2, n3 as columns, components in the body's frame Bk (the
    /// principal moments ascend, I1 ≤ I2 ≤ I3).
    pub axes_K: Matrix3<f64>,
}

/// The ellipsoid of equal inertia of a mass `m` (kg) with central principal moments
/// `moments` (kg m², any order) about the columns of `axes` (unit vectors).
pub fn equal_inertia_ellipsoid(m: f64, moments: [f64; 3], axes: Matrix3<f64>) -> Ellipsoid {
    let [i1, i2, i3] = moments;
    let k = 5.0 / (2.0 * m);
    let mut semi_axes = [0.0; 3];
    let mut clamped = [false; 3];
    for (i, r) in [i2 + i3 - i1, i3 + i1 - i2, i1 + i2 - i3]
        .iter()
        .enumerate()
    {
        let a = (k * r).max(0.0).sqrt();
        if a.is_finite() && a >= MIN_SEMI_AXIS_M {
            semi_axes[i] = a;
        } else {
            semi_axes[i] = MIN_SEMI_AXIS_M;
            clamped[i] = true;
        }
    }
    Ellipsoid {
        semi_axes,
        clamped,
        axes_K: axes,
    }
}

/// What the scene knows of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneBody {
    /// The body number k.
    pub number: usize,
    /// Its name.
    pub name: String,
    /// Its joint's name (with the lower body).
    pub joint: String,
    /// Mass, kg.
    pub mass: f64,
    /// Its ellipsoid of equal inertia.
    pub ellipsoid: Ellipsoid,
}

/// One frame of the scene, all in R (X forward, Y left, Z up), m.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time, s.
    pub time_s: f64,
    /// p_OGk_0 for each body (index k-1): the ellipsoid's centre.
    pub centres: Vec<Vector3<f64>>,
    /// The ellipsoid's axes n1, n2, n3 as columns, components in R (S_0K times the axes in Bk).
    pub orientations: Vec<Matrix3<f64>>,
    /// p_OOk_0 for each body: its joint point (for body 1, the root O1).
    pub joints: Vec<Vector3<f64>>,
    /// Sticks of the stick figure: from each body's lower-body joint to its own joint
    /// (Oj to Ok), and for a body with no upper body from Ok to Ok + 2 (Gk - Ok).
    pub sticks: Vec<[Vector3<f64>; 2]>,
}

/// A motion made ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The model's name.
    pub model: String,
    /// Where the motion came from.
    pub source: String,
    /// The bodies, in number order.
    pub bodies: Vec<SceneBody>,
    /// The body (index k-1) each stick of a frame belongs to, in the order of
    /// [`Frame::sticks`].
    pub stick_bodies: Vec<usize>,
    /// The frames, in time order.
    pub frames: Vec<Frame>,
    /// The height of the ground drawn, m: z = 0 (where `soma simulate` puts it) when no frame
    /// reaches more than `GROUND_TOLERANCE_M` below it, else the lowest point of the motion
    /// (a pose whose O1 is at O, as the reference configuration, stands on its own feet).
    pub ground_z: f64,
}

/// How far below z = 0 a motion may reach and still be drawn on the ground z = 0, m.
pub const GROUND_TOLERANCE_M: f64 = 0.1;

impl Scene {
    /// The scene of a motion of a model. The motion must fit the model
    /// ([`Motion::validate`]; [`super::view_scene`] checks it).
    pub fn new(model: &Model, motion: &Motion) -> Scene {
        let bodies: Vec<SceneBody> = model
            .bodies()
            .iter()
            .map(|b| {
                let (moments, axes) = match b.I_Gk_K.principal() {
                    Ok(p) => (p.moments, p.axes),
                    // Not finite: a model that passed its checks has finite inertia; draw a
                    // small sphere rather than fail.
                    Err(_) => ([0.0; 3], Matrix3::identity()),
                };
                SceneBody {
                    number: b.number,
                    name: b.name.clone(),
                    joint: b.joint.clone(),
                    mass: b.mass,
                    ellipsoid: equal_inertia_ellipsoid(b.mass, moments, axes),
                }
            })
            .collect();
        let has_upper: Vec<bool> = (1..=model.len())
            .map(|k| model.bodies().iter().any(|b| b.lower == k))
            .collect();
        let mut stick_bodies = Vec::new();
        for (i, b) in model.bodies().iter().enumerate() {
            if b.lower > 0 {
                stick_bodies.push(i);
            }
            if !has_upper[i] {
                stick_bodies.push(i);
            }
        }
        let mut data = Data::new(model);
        let frames = motion
            .time_s
            .iter()
            .zip(&motion.frames)
            .map(|(&t, cfg)| {
                update_positions_unchecked(model, cfg, &mut data);
                let mut sticks = Vec::new();
                for (i, b) in model.bodies().iter().enumerate() {
                    if let Some(j) = b.parent_index() {
                        sticks.push([data.p_OOk_0[j], data.p_OOk_0[i]]);
                    }
                    if !has_upper[i] {
                        let o = data.p_OOk_0[i];
                        sticks.push([o, o + 2.0 * (data.p_OGk_0[i] - o)]);
                    }
                }
                Frame {
                    time_s: t,
                    centres: data.p_OGk_0.clone(),
                    orientations: data
                        .S_0K
                        .iter()
                        .zip(&bodies)
                        .map(|(s, b)| s * b.ellipsoid.axes_K)
                        .collect(),
                    joints: data.p_OOk_0.clone(),
                    sticks,
                }
            })
            .collect();
        let mut scene = Scene {
            model: model.name().to_string(),
            source: motion.source.clone(),
            bodies,
            stick_bodies,
            frames,
            ground_z: 0.0,
        };
        let low = scene.bounds().0.z;
        if low < -GROUND_TOLERANCE_M {
            scene.ground_z = low;
        }
        scene
    }

    /// The index of the last frame at or before time `t` (s); the first frame before the start.
    pub fn frame_at(&self, t: f64) -> usize {
        self.frames
            .iter()
            .rposition(|f| f.time_s <= t + 1e-12)
            .unwrap_or(0)
    }

    /// The smallest box holding every ellipsoid of every frame, m: (min, max) corners in R.
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for f in &self.frames {
            for (i, b) in self.bodies.iter().enumerate() {
                // Half-extent of an ellipsoid along R's axis j: sqrt(sum_i (a_i A_ji)^2).
                let a = &b.ellipsoid.semi_axes;
                let r = &f.orientations[i];
                for j in 0..3 {
                    let e = ((a[0] * r[(j, 0)]).powi(2)
                        + (a[1] * r[(j, 1)]).powi(2)
                        + (a[2] * r[(j, 2)]).powi(2))
                    .sqrt();
                    lo[j] = lo[j].min(f.centres[i][j] - e);
                    hi[j] = hi[j].max(f.centres[i][j] + e);
                }
            }
            for s in &f.sticks {
                for p in s {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
            }
        }
        if !lo.iter().all(|v| v.is_finite()) || !hi.iter().all(|v| v.is_finite()) {
            return (Vector3::repeat(-1.0), Vector3::repeat(1.0));
        }
        (lo, hi)
    }
}

/// The frame shown at time `t` (s): the last sample at or before it. `t` must be finite and
/// within the motion's time span.
pub fn check_time(scene: &Scene, t: f64) -> Result<usize, ViewError> {
    let start = scene.frames.first().map_or(0.0, |f| f.time_s);
    let end = scene.frames.last().map_or(0.0, |f| f.time_s);
    let tol = 1e-9 * (1.0 + end.abs());
    if !t.is_finite() || t < start - tol || t > end + tol {
        return Err(ViewError::TimeOutOfRange {
            time: t,
            start,
            end,
        });
    }
    Ok(scene.frame_at(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::kinematics::Configuration;
    use crate::rotation::bryant_matrix;

    fn model() -> Model {
        load_builtin("huston-male-50").unwrap()
    }

    #[test]
    fn semi_axes_reproduce_the_principal_moments() {
        for name in ["huston-male-50", "huston-female-50"] {
            let m = load_builtin(name).unwrap();
            let motion = Motion {
                source: "test".into(),
                time_s: vec![0.0],
                frames: vec![Configuration::reference(&m)],
            };
            let scene = Scene::new(&m, &motion);
            let mut clamped = Vec::new();
            for (b, sb) in m.bodies().iter().zip(&scene.bodies) {
                let p = b.I_Gk_K.principal().unwrap();
                let e = &sb.ellipsoid;
                if e.clamped != [false; 3] {
                    clamped.push((b.number, e.clamped));
                    continue;
                }
                let [a1, a2, a3] = e.semi_axes;
                let back = [
                    b.mass / 5.0 * (a2 * a2 + a3 * a3),
                    b.mass / 5.0 * (a3 * a3 + a1 * a1),
                    b.mass / 5.0 * (a1 * a1 + a2 * a2),
                ];
                for (i, back_i) in back.iter().enumerate() {
                    assert!(
                        (back_i - p.moments[i]).abs() <= 1e-12 * p.moments[2],
                        "{name} body {}: I{} = {} from the ellipsoid, {} from the model",
                        b.number,
                        i + 1,
                        back_i,
                        p.moments[i]
                    );
                }
                // The axes are the principal axes: A^T I A is diagonal with the moments.
                let d = e.axes_K.transpose() * b.I_Gk_K.matrix * e.axes_K;
                assert!((d - Matrix3::from_diagonal(&p.moments.into())).abs().max() < 1e-12);
            }
            // Where the printed moments meet the triangle inequality at rounding level (the
            // feet's I1 + I2 - I3 of about 1e-6 kg m^2, and the female hands), measured.
            let want: &[usize] = if name == "huston-male-50" {
                &[17]
            } else {
                &[6, 11, 14, 17]
            };
            let got: Vec<usize> = clamped.iter().map(|c| c.0).collect();
            assert_eq!(got, want, "{name}");
            assert!(clamped.iter().all(|c| c.1 == [false, false, true]));
            // The shank (body 13) is thin: along it ~0.10 m, across 0.02 to 0.035 m.
            let s = scene.bodies[12].ellipsoid.semi_axes;
            let mut sorted = s;
            sorted.sort_by(f64::total_cmp);
            assert!(sorted[2] > 0.08 && sorted[2] < 0.13, "{name} shank {s:?}");
            assert!(sorted[0] > 0.015 && sorted[1] < 0.04, "{name} shank {s:?}");
        }
    }

    #[test]
    fn a_rod_is_clamped() {
        // A thin rod: I1 = 0, I2 = I3.
        let e = equal_inertia_ellipsoid(1.0, [0.0, 0.1, 0.1], Matrix3::identity());
        assert!((e.semi_axes[0] - (5.0 / 2.0 * 0.2f64).sqrt()).abs() < 1e-15);
        assert_eq!(e.clamped, [false, true, true]);
        assert_eq!(e.semi_axes[1], MIN_SEMI_AXIS_M);
        // A sphere of radius r: I = 2/5 m r^2.
        let r = 0.1;
        let i = 0.4 * 2.0 * r * r;
        let e = equal_inertia_ellipsoid(2.0, [i, i, i], Matrix3::identity());
        for a in e.semi_axes {
            assert!((a - r).abs() < 1e-15);
        }
    }

    #[test]
    fn positions_equal_the_kinematics() {
        let m = model();
        let mut c = Configuration::reference(&m);
        c.S_JK[4] = bryant_matrix(0.3, -0.2, 0.5);
        c.S_JK[0] = bryant_matrix(0.1, 0.2, -0.4);
        c.p_OO1_0 = Vector3::new(0.3, -0.1, 1.2);
        let motion = Motion {
            source: "test".into(),
            time_s: vec![0.0, 0.5],
            frames: vec![Configuration::reference(&m), c.clone()],
        };
        let scene = Scene::new(&m, &motion);
        let mut d = Data::new(&m);
        update_positions_unchecked(&m, &c, &mut d);
        let f = &scene.frames[1];
        assert_eq!(f.time_s, 0.5);
        for i in 0..m.len() {
            assert_eq!(f.centres[i], d.p_OGk_0[i]);
            assert_eq!(f.joints[i], d.p_OOk_0[i]);
            let want = d.S_0K[i] * scene.bodies[i].ellipsoid.axes_K;
            assert!((f.orientations[i] - want).abs().max() < 1e-15);
        }
        // 16 joint sticks and one tip stick for each of the 5 end bodies (hands, head, feet).
        assert_eq!(f.sticks.len(), 16 + 5);
        assert_eq!(scene.frame_at(0.49), 0);
        assert_eq!(scene.frame_at(0.5), 1);
        assert_eq!(scene.frame_at(-1.0), 0);
        let lifted = Scene::new(
            &m,
            &Motion {
                source: "lifted".into(),
                time_s: vec![0.0],
                frames: vec![c.clone()],
            },
        );
        assert_eq!(
            lifted.ground_z, 0.0,
            "O1 lifted to 1.2 m: the feet are above z = 0"
        );
        let reference = Scene::new(
            &m,
            &Motion {
                source: "reference".into(),
                time_s: vec![0.0],
                frames: vec![Configuration::reference(&m)],
            },
        );
        assert!(reference.ground_z < -0.9, "{}", reference.ground_z);
        let (lo, hi) = scene.bounds();
        assert!(hi.z - lo.z > 1.5 && hi.z - lo.z < 3.5, "{lo} {hi}");
    }
}
