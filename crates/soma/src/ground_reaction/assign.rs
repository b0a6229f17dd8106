//! Which foot each plate's load goes to: per contiguous loaded interval (the plate's vertical
//! force F_z above a threshold), either the foot nearest the centre of pressure, decided over
//! the whole interval, or the body an OpenSim ExternalLoads file names.
//!
//! The automatic rule: for each sample of the interval within the motion's time range, the
//! horizontal distance (X, Y of R) from the centre of pressure P to the mass centre G of soma's
//! `right foot` and of its `left foot` (the posture linearly interpolated between the motion's
//! samples); the foot with the smaller mean distance over the interval takes the whole
//! interval. The foot's mass centre lies between heel and toes (for Huston's foot 10 cm in
//! front of the ankle), the part of the foot a plate's centre of pressure travels under.

use super::{GroundReactionError, GroundReactions};
use crate::kinematics::{update_positions, Data};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::Vector3;

/// The default threshold on a plate's vertical force, N, below which it is unloaded (its
/// centre of pressure undefined and its load taken as zero).
pub const DEFAULT_THRESHOLD_N: f64 = 20.0;

/// One contiguous stretch of samples during which a plate is loaded, and the body it loads.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedInterval {
    /// The plate (index into [`GroundReactions::plates`]).
    pub plate: usize,
    /// Its first and last loaded sample (indices on the GRF's time base), inclusive.
    pub first: usize,
    /// The last loaded sample.
    pub last: usize,
    /// The times of `first` and `last`, s.
    pub start_s: f64,
    /// The time of `last`, s.
    pub end_s: f64,
    /// The body its load goes to (1..=N).
    pub body: usize,
    /// For the automatic rule: the mean horizontal distance, m, from the centre of pressure to
    /// the chosen foot's mass centre, and to the other foot's; `None` for an explicit body.
    pub distances_m: Option<(f64, f64)>,
}

/// The loaded intervals `(first, last)` of plate `p`: maximal runs of samples with
/// F_z > `threshold_n`.
pub fn loaded_runs(grf: &GroundReactions, p: usize, threshold_n: f64) -> Vec<(usize, usize)> {
    let f = &grf.plates[p].force;
    let mut out = Vec::new();
    let mut start = None;
    for (i, v) in f.iter().enumerate() {
        match (v.z > threshold_n, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, f.len() - 1));
    }
    out
}

/// Every plate's loaded intervals, each given to `bodies[plate]` (as an OpenSim
/// ExternalLoads file assigns them); a plate with `None` is not used.
pub fn assign_explicit(
    grf: &GroundReactions,
    bodies: &[Option<usize>],
    threshold_n: f64,
) -> Vec<LoadedInterval> {
    let mut out = Vec::new();
    for (p, body) in bodies.iter().enumerate().take(grf.plates.len()) {
        let Some(body) = *body else { continue };
        for (first, last) in loaded_runs(grf, p, threshold_n) {
            out.push(LoadedInterval {
                plate: p,
                first,
                last,
                start_s: grf.time_s[first],
                end_s: grf.time_s[last],
                body,
                distances_m: None,
            });
        }
    }
    out
}

/// The mass centre of body `k` (1-based) in R at every sample of `motion`.
fn mass_centres(
    model: &Model,
    motion: &Motion,
    k: usize,
) -> Result<Vec<Vector3<f64>>, GroundReactionError> {
    let mut data = Data::new(model);
    motion
        .frames
        .iter()
        .map(|c| {
            update_positions(model, c, &mut data)
                .map_err(|e| GroundReactionError::Motion(e.to_string()))?;
            Ok(data.p_OGk_0[k - 1])
        })
        .collect()
}

/// The value of the series `v` (on the increasing times `t`) at time `x` by linear
/// interpolation; `None` outside `t`'s range.
pub(crate) fn interpolate(t: &[f64], v: &[Vector3<f64>], x: f64) -> Option<Vector3<f64>> {
    let n = t.len();
    if n == 0 || x < t[0] || x > t[n - 1] {
        return None;
    }
    let j = t.partition_point(|&ti| ti <= x);
    if j == 0 {
        return Some(v[0]);
    }
    if j >= n {
        return Some(v[n - 1]);
    }
    let (a, b) = (t[j - 1], t[j]);
    let w = if b > a { (x - a) / (b - a) } else { 0.0 };
    Some(v[j - 1] * (1.0 - w) + v[j] * w)
}

/// The automatic rule (module doc): each loaded interval of each plate given to the nearer of
/// the model's `right foot` and `left foot`. Intervals that lie wholly outside the motion's
/// time range are not used (returned in the second list, as (plate, start s, end s)).
#[allow(clippy::type_complexity)]
pub fn assign_nearest_foot(
    model: &Model,
    motion: &Motion,
    grf: &GroundReactions,
    threshold_n: f64,
) -> Result<(Vec<LoadedInterval>, Vec<(usize, f64, f64)>), GroundReactionError> {
    let foot = |name: &str| {
        model
            .find_body(name)
            .map(|b| b.number)
            .ok_or_else(|| GroundReactionError::NoFoot(name.to_string()))
    };
    let (right, left) = (foot("right foot")?, foot("left foot")?);
    let g_right = mass_centres(model, motion, right)?;
    let g_left = mass_centres(model, motion, left)?;
    let mut out = Vec::new();
    let mut unused = Vec::new();
    for p in 0..grf.plates.len() {
        for (first, last) in loaded_runs(grf, p, threshold_n) {
            let (mut dr, mut dl, mut n) = (0.0, 0.0, 0usize);
            for i in first..=last {
                let t = grf.time_s[i];
                let (Some(gr), Some(gl)) = (
                    interpolate(&motion.time_s, &g_right, t),
                    interpolate(&motion.time_s, &g_left, t),
                ) else {
                    continue;
                };
                let cop = grf.plates[p].cop[i];
                let h = |g: Vector3<f64>| (g - cop).xy().norm();
                dr += h(gr);
                dl += h(gl);
                n += 1;
            }
            if n == 0 {
                unused.push((p, grf.time_s[first], grf.time_s[last]));
                continue;
            }
            let (dr, dl) = (dr / n as f64, dl / n as f64);
            let (body, d) = if dr <= dl {
                (right, (dr, dl))
            } else {
                (left, (dl, dr))
            };
            out.push(LoadedInterval {
                plate: p,
                first,
                last,
                start_s: grf.time_s[first],
                end_s: grf.time_s[last],
                body,
                distances_m: Some(d),
            });
        }
    }
    Ok((out, unused))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_reaction::Plate;

    fn plate(fz: &[f64]) -> GroundReactions {
        GroundReactions {
            source: "t".into(),
            time_s: (0..fz.len()).map(|i| i as f64 * 0.01).collect(),
            plates: vec![Plate {
                name: String::new(),
                force: fz.iter().map(|&z| Vector3::new(0.0, 0.0, z)).collect(),
                cop: vec![Vector3::zeros(); fz.len()],
                free_moment: vec![Vector3::zeros(); fz.len()],
            }],
        }
    }

    #[test]
    fn runs_above_the_threshold() {
        let g = plate(&[0.0, 30.0, 40.0, 10.0, 25.0, 25.0]);
        assert_eq!(loaded_runs(&g, 0, 20.0), vec![(1, 2), (4, 5)]);
        assert_eq!(loaded_runs(&g, 0, 50.0), vec![]);
        let e = assign_explicit(&g, &[Some(14)], 20.0);
        assert_eq!(e.len(), 2);
        assert_eq!((e[1].start_s, e[1].end_s, e[1].body), (0.04, 0.05, 14));
    }

    #[test]
    fn interpolation() {
        let t = [0.0, 1.0, 3.0];
        let v = [
            Vector3::zeros(),
            Vector3::new(2.0, 0.0, 0.0),
            Vector3::new(4.0, 0.0, 0.0),
        ];
        assert_eq!(interpolate(&t, &v, 0.5), Some(Vector3::new(1.0, 0.0, 0.0)));
        assert_eq!(interpolate(&t, &v, 2.0), Some(Vector3::new(3.0, 0.0, 0.0)));
        assert_eq!(interpolate(&t, &v, 3.0), Some(Vector3::new(4.0, 0.0, 0.0)));
        assert_eq!(interpolate(&t, &v, 3.5), None);
        assert_eq!(interpolate(&t, &v, -0.1), None);
    }
}

#[cfg(test)]
mod nearest_tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::ground_reaction::Plate;
    use crate::kinematics::Configuration;

    /// Standing still, feet 0.156 m apart: a plate whose centre of pressure is under the left
    /// foot's mass centre goes to the left foot, then (a second footfall) under the right one
    /// to the right foot; the distances are the hand values.
    #[test]
    fn each_footfall_to_the_nearer_foot() {
        let m = load_builtin("huston-male-50").unwrap();
        let c = Configuration::reference(&m);
        let mut d = Data::new(&m);
        update_positions(&m, &c, &mut d).unwrap();
        let (gr, gl) = (d.p_OGk_0[13], d.p_OGk_0[16]);
        let motion = Motion {
            source: "still".into(),
            time_s: vec![0.0, 0.5, 1.0],
            frames: vec![c; 3],
        };
        let n = 101;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let cop = t
            .iter()
            .map(|&x| {
                if x < 0.5 {
                    gl + Vector3::new(0.02, 0.0, 0.0)
                } else {
                    gr
                }
            })
            .collect();
        let force = t
            .iter()
            .map(|&x| {
                Vector3::new(
                    0.0,
                    0.0,
                    if (0.48..0.52).contains(&x) {
                        0.0
                    } else {
                        400.0
                    },
                )
            })
            .collect();
        let grf = GroundReactions {
            source: "p".into(),
            time_s: t,
            plates: vec![Plate {
                name: String::new(),
                force,
                cop,
                free_moment: vec![Vector3::zeros(); n],
            }],
        };
        let (iv, unused) = assign_nearest_foot(&m, &motion, &grf, 20.0).unwrap();
        assert!(unused.is_empty());
        assert_eq!(iv.len(), 2);
        assert_eq!((iv[0].body, iv[0].first, iv[0].last), (17, 0, 47));
        assert_eq!((iv[1].body, iv[1].first, iv[1].last), (14, 52, 100));
        let (near, far) = iv[0].distances_m.unwrap();
        let sep = (gl - gr).xy().norm();
        assert!((near - 0.02).abs() < 1e-9, "{near}");
        assert!(
            (far - (sep * sep + 0.02 * 0.02).sqrt()).abs() < 1e-9,
            "{far}"
        );
        assert!((sep - 0.156).abs() < 1e-4, "{sep}"); // hips at y = ±0.078 m
    }
}
