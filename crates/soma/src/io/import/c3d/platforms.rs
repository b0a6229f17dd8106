//! C3D force platforms (FORCE_PLATFORM group: USED, TYPE, CHANNEL, CORNERS, ORIGIN,
//! CAL_MATRIX, FPCOPPOLY) and the loads they measure, per analog sample, in the file's
//! (laboratory) axes.
//!
//! The conventions are ezc3d's (pyomeca/ezc3d `modules/ForcePlatforms.cpp`, which follows the
//! C3D User Guide's force platform chapter and Vicon's reading of it):
//! - the plate's frame from its corners c1..c4 (lab axes): x̂ ∥ c1 − c2, ẑ ∥ x̂ × (c1 − c4),
//!   ŷ = ẑ × x̂; its centre c̄ the corners' mean;
//! - ORIGIN o, in the plate's frame, from the plate's centre to the sensor's origin, its
//!   z made negative where it is written positive (types 1-4; type 1 uses its z only);
//! - the channels measure the load between subject and plate, in the plate's frame (its z
//!   down into the floor): the plate's reaction on the subject, F_z negative under a
//!   standing subject in the files of ezc3d's test set, F up in lab axes; type 1 Fx Fy Fz, COPx COPy (from the centre), Tz; type 2 Fx Fy Fz Mx My Mz (about the
//!   sensor's origin); type 4 type 2 through the 6×6 CAL_MATRIX; type 3 (Kistler) fx12 fx34
//!   fy14 fy23 fz1 fz2 fz3 fz4, with ORIGIN (a, b, az0) the sensors' offsets;
//! - the moment about the centre M = M_s + F × o, the centre of pressure on the surface
//!   (−M_y/F_z, M_x/F_z, 0) (type 3 corrected by FPCOPPOLY), and the free moment about it
//!   T = M + F × p (only its z component is nonzero).
//!
//! Lengths are in m (the file's POINT:UNITS converted), moments in N m (analog moments are
//! in N × POINT:UNITS, as ezc3d reads them), forces in N.

use super::format::Parameters;
use super::{Analogs, ForcePlatform, PlatformLoads};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The analog channels a platform of `plate_type` uses, or `None` for a type soma does not
/// read.
fn channel_count(plate_type: u8) -> Option<usize> {
    match plate_type {
        1 | 2 | 4 => Some(6),
        3 => Some(8),
        _ => None,
    }
}

/// FORCE_PLATFORM's arrays, as numbers.
struct Group {
    types: Vec<f64>,
    channel: Vec<f64>,
    per_plate: usize,
    corners: Vec<f64>,
    origins: Vec<f64>,
}

/// The force platforms of FORCE_PLATFORM, lengths converted to m by `metres`; the analog
/// data has `n_channels` channels. The outer `Err` says why the group cannot be read (an
/// array it needs is missing); each platform that cannot be read (a type soma does not read,
/// a channel past ANALOG:USED, corners that do not span a plane, a CAL_MATRIX of the wrong
/// size, numbers that are not finite) is an inner `Err` naming it and what is wrong.
#[allow(clippy::type_complexity)]
pub(crate) fn read_platforms(
    p: &Parameters,
    n_channels: usize,
    metres: f64,
) -> Result<Vec<Result<ForcePlatform, String>>, String> {
    let used = p.count("FORCE_PLATFORM", "USED").unwrap_or(0);
    if used == 0 {
        return Ok(Vec::new());
    }
    let need = |name: &str| {
        p.numbers("FORCE_PLATFORM", name).ok_or_else(|| {
            format!("FORCE_PLATFORM:USED is {used}, but there is no numeric FORCE_PLATFORM:{name} parameter")
        })
    };
    let g = Group {
        types: need("TYPE")?,
        channel: need("CHANNEL")?,
        per_plate: p
            .find("FORCE_PLATFORM", "CHANNEL")
            .and_then(|q| q.dims.first().copied())
            .unwrap_or(0),
        corners: need("CORNERS")?,
        origins: need("ORIGIN")?,
    };
    if g.types.len() < used {
        return Err(format!(
            "FORCE_PLATFORM:USED is {used}, but FORCE_PLATFORM:TYPE has {} entries",
            g.types.len()
        ));
    }
    Ok((0..used)
        .map(|k| {
            read_plate(p, &g, k, n_channels, metres)
                .map_err(|e| format!("force platform {}: {e}", k + 1))
        })
        .collect())
}

/// Platform `k` (0-based) of the group.
fn read_plate(
    p: &Parameters,
    g: &Group,
    k: usize,
    n_channels: usize,
    metres: f64,
) -> Result<ForcePlatform, String> {
    let t = g.types[k];
    let plate_type = if t as u8 as f64 == t { t as u8 } else { 0 };
    let n = channel_count(plate_type)
        .ok_or_else(|| format!("type {t} is not read (soma reads types 1, 2, 3 and 4)"))?;
    let per_plate = g.per_plate;
    if per_plate < n || g.channel.len() < per_plate * (k + 1) {
        return Err(format!(
            "FORCE_PLATFORM:CHANNEL gives {per_plate} channels per platform in {} entries; type {plate_type} needs {n}",
            g.channel.len()
        ));
    }
    let mut channels = Vec::with_capacity(n);
    for &c in &g.channel[per_plate * k..per_plate * k + n] {
        if !(c >= 1.0 && c <= n_channels as f64) {
            return Err(format!(
                "FORCE_PLATFORM:CHANNEL {c} is not an analog channel (ANALOG:USED is {n_channels})"
            ));
        }
        channels.push(c as usize - 1);
    }
    let corner = |i: usize| {
        g.corners
            .get(12 * k + 3 * i..12 * k + 3 * i + 3)
            .map(|c| Vector3::new(c[0], c[1], c[2]) * metres)
    };
    let [Some(c0), Some(c1), Some(c2), Some(c3)] = [corner(0), corner(1), corner(2), corner(3)]
    else {
        return Err(format!(
            "FORCE_PLATFORM:CORNERS has {} numbers; 12 per platform are needed",
            g.corners.len()
        ));
    };
    let corners = [c0, c1, c2, c3];
    let mut origin = g
        .origins
        .get(3 * k..3 * k + 3)
        .map(|o| Vector3::new(o[0], o[1], o[2]) * metres)
        .ok_or_else(|| {
            format!(
                "FORCE_PLATFORM:ORIGIN has {} numbers; 3 per platform are needed",
                g.origins.len()
            )
        })?;
    if plate_type == 1 {
        origin.x = 0.0;
        origin.y = 0.0;
    }
    if origin.z > 0.0 {
        origin = -origin;
    }
    if !corners
        .iter()
        .chain([&origin])
        .all(|v| v.iter().all(|x| x.is_finite()))
    {
        return Err("its CORNERS or ORIGIN are not finite numbers".to_string());
    }
    let rotation = plate_frame(&corners).ok_or("its CORNERS do not span a plane")?;
    let cal_matrix = if plate_type == 4 {
        Some(cal_matrix(p, k)?)
    } else {
        None
    };
    let cop_poly = if plate_type == 3 {
        p.numbers("FORCE_PLATFORM", "FPCOPPOLY")
            .and_then(|v| v.get(12 * k..12 * k + 12).map(|c| c.to_vec()))
            .filter(|c| c.iter().all(|x| x.is_finite()))
    } else {
        None
    };
    Ok(ForcePlatform {
        number: k + 1,
        plate_type,
        channels,
        corners,
        origin,
        rotation,
        cal_matrix,
        cop_poly,
    })
}

/// The plate's axes (columns, in lab axes) from its corners, as ezc3d builds them; `None`
/// where the corners do not span a plane.
fn plate_frame(c: &[Vector3<f64>; 4]) -> Option<Matrix3<f64>> {
    let x = c[0] - c[1];
    let z = x.cross(&(c[0] - c[3]));
    let y = z.cross(&x);
    let (nx, ny, nz) = (x.norm(), y.norm(), z.norm());
    // The two edges at corner 1 at least 1e-3 rad from parallel.
    if !(nz > 1e-3 * nx * (c[0] - c[3]).norm() && nz.is_finite() && nx > 0.0 && ny > 0.0) {
        return None;
    }
    Some(Matrix3::from_columns(&[x / nx, y / ny, z / nz]))
}

/// Platform `k`'s 6×6 CAL_MATRIX (dimensions 6, 6, platforms; stored column by column, as
/// ezc3d reads it); an empty one is the identity (Motion Analysis writes none).
fn cal_matrix(p: &Parameters, k: usize) -> Result<Matrix6<f64>, String> {
    let q = p
        .find("FORCE_PLATFORM", "CAL_MATRIX")
        .ok_or("type 4 needs FORCE_PLATFORM:CAL_MATRIX, which the file lacks")?;
    let v = p
        .numbers("FORCE_PLATFORM", "CAL_MATRIX")
        .unwrap_or_default();
    if v.is_empty() {
        return Ok(Matrix6::identity());
    }
    if q.dims.len() < 3 || q.dims[0] != 6 || q.dims[1] != 6 || q.dims[2] <= k {
        return Err(format!(
            "FORCE_PLATFORM:CAL_MATRIX has dimensions {:?}; type 4 needs 6 by 6 for each platform",
            q.dims
        ));
    }
    let m = Matrix6::from_column_slice(&v[36 * k..36 * k + 36]);
    if !m.iter().all(|x| x.is_finite()) {
        return Err("its CAL_MATRIX holds numbers that are not finite".to_string());
    }
    Ok(m)
}

/// FPCOPPOLY's correction of a Kistler plate's centre of pressure (x, y, in the plate's
/// frame, file units as ezc3d applies it; BMClab's KistlerForcePlateCalculation and ezc3d
/// issue 253): the offsets to subtract.
fn kistler_cop_offset(c: &[f64], x: f64, y: f64) -> (f64, f64) {
    let dx = (c[0] * y.powi(4) + c[1] * y.powi(2) + c[2]) * x.powi(3)
        + (c[3] * y.powi(4) + c[4] * y.powi(2) + c[5]) * x;
    let dy = (c[6] * x.powi(4) + c[7] * x.powi(2) + c[8]) * y.powi(3)
        + (c[9] * x.powi(4) + c[10] * x.powi(2) + c[11]) * y;
    (dx, dy)
}

impl ForcePlatform {
    /// The plate's centre (the corners' mean), m, lab axes.
    pub fn centre(&self) -> Vector3<f64> {
        self.corners.iter().sum::<Vector3<f64>>() / 4.0
    }

    /// The loads the plate measures, per analog sample (`analogs` the file's; lengths in the
    /// file's units times `metres`, as [`read_platforms`] converted the corners), in lab
    /// axes. Where the plate's normal force is 0 (or not finite), the centre of pressure is
    /// taken at the plate's centre.
    pub(crate) fn loads(&self, analogs: &Analogs, metres: f64) -> PlatformLoads {
        let n = analogs.channels.first().map_or(0, |c| c.values.len());
        let (r, centre, o) = (self.rotation, self.centre(), self.origin);
        let mut out = PlatformLoads {
            force: Vec::with_capacity(n),
            moment: Vec::with_capacity(n),
            cop: Vec::with_capacity(n),
            free_moment: Vec::with_capacity(n),
        };
        let mut ch = [0.0f64; 8];
        for i in 0..n {
            for (v, &c) in ch.iter_mut().zip(&self.channels) {
                *v = analogs.channels[c].values[i];
            }
            let (f, m_c, cop, t) = if self.plate_type == 1 {
                let f = Vector3::new(ch[0], ch[1], ch[2]);
                let cop = Vector3::new(ch[3] * metres, ch[4] * metres, 0.0);
                let t = Vector3::new(0.0, 0.0, ch[5] * metres);
                (f, cop.cross(&f) + t, cop, t)
            } else {
                let (f, m) = if self.plate_type == 3 {
                    let (a, b, az0) = (o.x, o.y, o.z);
                    let f =
                        Vector3::new(ch[0] + ch[1], ch[2] + ch[3], ch[4] + ch[5] + ch[6] + ch[7]);
                    let m = Vector3::new(
                        b * (ch[4] + ch[5] - ch[6] - ch[7]),
                        a * (ch[5] + ch[6] - ch[4] - ch[7]),
                        b * (ch[1] - ch[0]) + a * (ch[2] - ch[3]),
                    );
                    (f, m + f.cross(&Vector3::new(0.0, 0.0, az0)))
                } else {
                    let mut raw = Vector6::new(ch[0], ch[1], ch[2], ch[3], ch[4], ch[5]);
                    if let Some(cal) = &self.cal_matrix {
                        raw = cal * raw;
                    }
                    let f = Vector3::new(raw[0], raw[1], raw[2]);
                    let m = Vector3::new(raw[3], raw[4], raw[5]) * metres;
                    (f, m + f.cross(&o))
                };
                let mut cop = if f.z != 0.0 && f.z.is_finite() {
                    Vector3::new(-m.y / f.z, m.x / f.z, 0.0)
                } else {
                    Vector3::zeros()
                };
                if let Some(c) = &self.cop_poly {
                    // ezc3d applies the polynomial in the file's length units.
                    let (dx, dy) = kistler_cop_offset(c, cop.x / metres, cop.y / metres);
                    cop.x -= dx * metres;
                    cop.y -= dy * metres;
                }
                (f, m, cop, m + f.cross(&cop))
            };
            out.force.push(r * f);
            out.moment.push(r * m_c);
            out.cop.push(r * cop + centre);
            out.free_moment.push(r * t);
        }
        out
    }
}
