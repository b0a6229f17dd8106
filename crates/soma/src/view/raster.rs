//! A PNG snapshot of one frame of a [`Scene`], drawn in Rust with no browser: a small ray
//! caster with a z-buffer. Each pixel's ray (orthographic, along the view direction) is
//! intersected with each body's ellipsoid of equal inertia (x = c + R diag(a) u, |u| = 1: a
//! quadratic in the ray parameter), shaded by Lambert's law with an ambient term, and the
//! nearest hit is kept; the ground z = 0 gets a grid every 0.5 m. Sticks are drawn as chains
//! of small spheres. The image is rendered at twice the size and averaged 2 x 2 (anti-aliasing),
//! then encoded with the `png` crate.

use super::html::body_rgb;
use super::{view_scene, Scene, Style, ViewError};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::{Matrix3, Vector3};

/// Where the camera looks from. Azimuth is about Z from +X (forward), elevation above the
/// ground, deg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewDirection {
    /// From in front of the body (on +X), looking back: its left on the image's right.
    #[default]
    Front,
    /// From the body's right (on -Y): forward is to the image's right.
    Side,
    /// From the front right and above.
    Iso,
}

impl ViewDirection {
    /// (azimuth, elevation), deg.
    pub fn angles_deg(self) -> (f64, f64) {
        match self {
            ViewDirection::Front => (0.0, 5.0),
            ViewDirection::Side => (-90.0, 5.0),
            ViewDirection::Iso => (-40.0, 22.0),
        }
    }

    /// The name: `front`, `side` or `iso`.
    pub fn name(self) -> &'static str {
        match self {
            ViewDirection::Front => "front",
            ViewDirection::Side => "side",
            ViewDirection::Iso => "iso",
        }
    }
}

/// Options of a snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct PngOptions {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The view.
    pub view: ViewDirection,
    /// How the segments are drawn.
    pub style: Style,
    /// The time of the motion shown, s (default: the first sample).
    pub time_s: Option<f64>,
}

impl Default for PngOptions {
    fn default() -> Self {
        PngOptions {
            width: 800,
            height: 600,
            view: ViewDirection::Front,
            style: Style::Ellipsoids,
            time_s: None,
        }
    }
}

/// The largest image side, pixels.
pub const MAX_SIDE: u32 = 8192;

/// The background colour, sRGB.
pub const BACKGROUND: [u8; 3] = [238, 241, 245];
const GROUND: [f64; 3] = [224.0, 228.0, 234.0];
const GRID: [f64; 3] = [196.0, 201.0, 208.0];
const STICK_GREY: [u8; 3] = [70, 70, 80];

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

/// One solid to draw: an ellipsoid c + A u with A = R diag(a), and its colour.
struct Solid {
    c: Vector3<f64>,
    /// A^{-1} = diag(1/a) R^T.
    a_inv: Matrix3<f64>,
    /// Half-extents on the image axes (right, up), m.
    ext: (f64, f64),
    rgb: [u8; 3],
}

fn solid(c: Vector3<f64>, r: &Matrix3<f64>, a: [f64; 3], rgb: [u8; 3], cam: &Camera) -> Solid {
    let a_inv =
        Matrix3::from_diagonal(&Vector3::new(1.0 / a[0], 1.0 / a[1], 1.0 / a[2])) * r.transpose();
    let half = |axis: &Vector3<f64>| {
        (0..3)
            .map(|j| (a[j] * r.column(j).dot(axis)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    Solid {
        c,
        a_inv,
        ext: (half(&cam.right), half(&cam.up)),
        rgb,
    }
}

struct Camera {
    right: Vector3<f64>,
    up: Vector3<f64>,
    /// Towards the eye.
    eye: Vector3<f64>,
}

impl Camera {
    fn new(view: ViewDirection) -> Camera {
        let (az, el) = view.angles_deg();
        let (a, b) = (az.to_radians(), el.to_radians());
        let eye = Vector3::new(b.cos() * a.cos(), b.cos() * a.sin(), b.sin());
        let right = Vector3::new(-a.sin(), a.cos(), 0.0);
        let up = eye.cross(&right);
        Camera { right, up, eye }
    }
}

/// The RGB pixels (row-major, 3 bytes a pixel, top row first) of one frame.
pub fn render_rgb(scene: &Scene, options: &PngOptions) -> Result<Vec<u8>, ViewError> {
    let (w, h) = (options.width, options.height);
    if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(ViewError::Option(format!(
            "image size {w} x {h}: each side must be 1 to {MAX_SIDE} pixels"
        )));
    }
    let fi = match options.time_s {
        None => 0,
        Some(t) => check_time(scene, t)?,
    };
    let frame = &scene.frames[fi];
    let cam = Camera::new(options.view);
    let mut solids = Vec::new();
    let ellipsoids = options.style == Style::Ellipsoids;
    if ellipsoids {
        for (i, b) in scene.bodies.iter().enumerate() {
            solids.push(solid(
                frame.centres[i],
                &frame.orientations[i],
                b.ellipsoid.semi_axes,
                body_rgb(&b.name),
                &cam,
            ));
        }
    }
    // Sticks as chains of spheres, a third of the radius apart; joints as bigger spheres.
    let (rs, rj) = if ellipsoids {
        (0.007, 0.012)
    } else {
        (0.016, 0.024)
    };
    let eye = Matrix3::identity();
    for (s, &bi) in frame.sticks.iter().zip(&scene.stick_bodies) {
        let rgb = if ellipsoids {
            STICK_GREY
        } else {
            body_rgb(&scene.bodies[bi].name)
        };
        let len = (s[1] - s[0]).norm();
        let n = ((len / (rs / 3.0)).ceil() as usize).clamp(1, 10_000);
        for k in 0..=n {
            let p = s[0] + (s[1] - s[0]) * (k as f64 / n as f64);
            solids.push(solid(p, &eye, [rs; 3], rgb, &cam));
        }
    }
    for (i, j) in frame.joints.iter().enumerate() {
        let rgb = if ellipsoids {
            STICK_GREY
        } else {
            let c = body_rgb(&scene.bodies[i].name);
            [c[0] / 2 + 40, c[1] / 2 + 30, c[2] / 2 + 30]
        };
        solids.push(solid(*j, &eye, [rj; 3], rgb, &cam));
    }
    // Fit the frame's image-plane extent into 85 % of the image.
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &solids {
        let (x, y) = (s.c.dot(&cam.right), s.c.dot(&cam.up));
        x0 = x0.min(x - s.ext.0);
        x1 = x1.max(x + s.ext.0);
        y0 = y0.min(y - s.ext.1);
        y1 = y1.max(y + s.ext.1);
    }
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return Err(ViewError::Option("the frame has no finite extent".into()));
    }
    let ss = 2u32; // supersampling
    let (sw, sh) = ((w * ss) as usize, (h * ss) as usize);
    let scale =
        (0.85 * sw as f64 / (x1 - x0).max(1e-3)).min(0.85 * sh as f64 / (y1 - y0).max(1e-3));
    let (xc, yc) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let far = 100.0; // the ray's origin, m in front of the image plane
    let to_world = |px: usize, py: usize| -> Vector3<f64> {
        let x = xc + (px as f64 + 0.5 - sw as f64 / 2.0) / scale;
        let y = yc + (sw as f64 * 0.0 + sh as f64 / 2.0 - py as f64 - 0.5) / scale;
        cam.right * x + cam.up * y + cam.eye * far
    };
    let dir = -cam.eye;
    let light = (cam.eye * 0.8 - cam.right * 0.45 + cam.up * 0.6).normalize();
    let mut depth = vec![f64::INFINITY; sw * sh];
    let mut rgb = vec![0f64; sw * sh * 3];
    // Background and ground.
    let (lo, hi) = scene.bounds();
    let pixel_m = 1.0 / scale;
    for py in 0..sh {
        for px in 0..sw {
            let i = py * sw + px;
            let mut c = BACKGROUND.map(f64::from);
            let q = to_world(px, py);
            if dir.z < -1e-9 {
                let t = (scene.ground_z - q.z) / dir.z;
                let g = q + dir * t;
                if g.x > lo.x - 1.0 && g.x < hi.x + 1.0 && g.y > lo.y - 1.0 && g.y < hi.y + 1.0 {
                    depth[i] = t;
                    c = GROUND;
                    // Grid lines 0.5 m apart, about a pixel wide on the ground.
                    let wline = pixel_m / (-dir.z).max(0.05) * 0.6;
                    let on = |v: f64| {
                        let f = (v / 0.5).rem_euclid(1.0) * 0.5;
                        f < wline || 0.5 - f < wline
                    };
                    if on(g.x) || on(g.y) {
                        c = GRID;
                    }
                }
            }
            rgb[3 * i..3 * i + 3].copy_from_slice(&c);
        }
    }
    for s in &solids {
        let (cx, cy) = (s.c.dot(&cam.right), s.c.dot(&cam.up));
        let px0 = (((cx - s.ext.0 - xc) * scale + sw as f64 / 2.0)
            .floor()
            .max(0.0)) as usize;
        let px1 = (((cx + s.ext.0 - xc) * scale + sw as f64 / 2.0)
            .ceil()
            .max(0.0) as usize)
            .min(sw);
        let py0 = ((sh as f64 / 2.0 - (cy + s.ext.1 - yc) * scale)
            .floor()
            .max(0.0)) as usize;
        let py1 = ((sh as f64 / 2.0 - (cy - s.ext.1 - yc) * scale)
            .ceil()
            .max(0.0) as usize)
            .min(sh);
        let ud = s.a_inv * dir;
        let qa = ud.dot(&ud);
        for py in py0..py1 {
            for px in px0..px1 {
                let q = to_world(px, py);
                let u0 = s.a_inv * (q - s.c);
                let qb = 2.0 * u0.dot(&ud);
                let qc = u0.dot(&u0) - 1.0;
                let disc = qb * qb - 4.0 * qa * qc;
                if disc < 0.0 {
                    continue;
                }
                let t = (-qb - disc.sqrt()) / (2.0 * qa);
                let i = py * sw + px;
                if t.is_nan() || t >= depth[i] {
                    continue;
                }
                depth[i] = t;
                let u = u0 + ud * t;
                // The normal: A^{-T} u.
                let n = (s.a_inv.transpose() * u).normalize();
                let diffuse = n.dot(&light).max(0.0);
                let half = (light + cam.eye).normalize();
                let spec = n.dot(&half).max(0.0).powi(24) * 0.18;
                for k in 0..3 {
                    rgb[3 * i + k] = f64::from(s.rgb[k]) * (0.38 + 0.72 * diffuse) + 255.0 * spec;
                }
            }
        }
    }
    // Average 2 x 2 and round.
    let mut out = vec![0u8; (w * h * 3) as usize];
    for y in 0..h as usize {
        for x in 0..w as usize {
            for k in 0..3 {
                let mut v = 0.0;
                for dy in 0..ss as usize {
                    for dx in 0..ss as usize {
                        let i = (y * ss as usize + dy) * sw + x * ss as usize + dx;
                        v += rgb[3 * i + k];
                    }
                }
                out[(y * w as usize + x) * 3 + k] =
                    (v / (ss * ss) as f64).round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    Ok(out)
}

/// Encode RGB pixels (3 bytes a pixel, top row first) as a PNG file's bytes.
pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, ViewError> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| ViewError::Encode(e.to_string()))?;
        w.write_image_data(rgb)
            .map_err(|e| ViewError::Encode(e.to_string()))?;
        w.finish().map_err(|e| ViewError::Encode(e.to_string()))?;
    }
    Ok(bytes)
}

/// A PNG snapshot of a motion of a model at one time (a pose is a motion of one frame).
pub fn view_png(
    model: &Model,
    motion: &Motion,
    options: &PngOptions,
) -> Result<Vec<u8>, ViewError> {
    let scene = view_scene(model, motion)?;
    let rgb = render_rgb(&scene, options)?;
    encode_png(options.width, options.height, &rgb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::kinematics::Configuration;

    /// The bounding box (x0, y0, x1, y1) of the warm (body-coloured) pixels, and their count.
    fn body_box(w: u32, h: u32, rgb: &[u8]) -> (usize, usize, usize, usize, usize) {
        let (mut x0, mut y0, mut x1, mut y1, mut n) = (usize::MAX, usize::MAX, 0, 0, 0);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let p = &rgb[(y * w as usize + x) * 3..][..3];
                if i32::from(p[0]) - i32::from(p[2]) > 40 {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                    n += 1;
                }
            }
        }
        (x0, y0, x1, y1, n)
    }

    #[test]
    fn a_standing_body_is_taller_than_wide_with_the_head_on_top() {
        let m = load_builtin("huston-male-50").unwrap();
        let motion = Motion {
            source: "reference".into(),
            time_s: vec![0.0],
            frames: vec![Configuration::reference(&m)],
        };
        let scene = view_scene(&m, &motion).unwrap();
        let opt = PngOptions {
            width: 300,
            height: 300,
            ..PngOptions::default()
        };
        let rgb = render_rgb(&scene, &opt).unwrap();
        let (x0, y0, x1, y1, n) = body_box(300, 300, &rgb);
        assert!(n > 3000, "{n} body pixels");
        let (bw, bh) = (x1 - x0, y1 - y0);
        assert!(bh as f64 > 2.0 * bw as f64, "box {bw} x {bh}");
        // The head (body 8) projects near the top of the box: its centre's row.
        let head = scene.frames[0].centres[7].z;
        let feet = scene.frames[0].centres[13].z;
        assert!(head > feet);
        // The top rows of the figure are narrow (a head), the rows at the shoulders wide.
        let width_at = |y: usize| {
            (0..300)
                .filter(|&x| {
                    let p = &rgb[(y * 300 + x) * 3..][..3];
                    i32::from(p[0]) - i32::from(p[2]) > 40
                })
                .count()
        };
        let top = width_at(y0 + bh / 30);
        let shoulders = (y0..y0 + bh / 3).map(width_at).max().unwrap();
        assert!(top * 2 < shoulders, "top {top}, shoulders {shoulders}");
        // A side view is narrower than a front view (the body is wider than deep).
        let side = render_rgb(
            &scene,
            &PngOptions {
                view: ViewDirection::Side,
                ..opt.clone()
            },
        )
        .unwrap();
        let (sx0, _, sx1, _, _) = body_box(300, 300, &side);
        assert!(sx1 - sx0 < bw, "side {} front {bw}", sx1 - sx0);
        // The PNG decodes back to the same pixels.
        let bytes = encode_png(300, 300, &rgb).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (300, 300));
        assert_eq!(&buf[..info.buffer_size()], &rgb[..]);
    }

    #[test]
    fn bad_options_are_errors() {
        let m = load_builtin("huston-male-50").unwrap();
        let motion = Motion {
            source: "reference".into(),
            time_s: vec![0.0],
            frames: vec![Configuration::reference(&m)],
        };
        let zero = PngOptions {
            width: 0,
            ..PngOptions::default()
        };
        assert!(matches!(
            view_png(&m, &motion, &zero),
            Err(ViewError::Option(_))
        ));
        for t in [f64::NAN, -1.0, 0.5] {
            let o = PngOptions {
                time_s: Some(t),
                ..PngOptions::default()
            };
            assert!(matches!(
                view_png(&m, &motion, &o),
                Err(ViewError::TimeOutOfRange { .. })
            ));
        }
    }
}
