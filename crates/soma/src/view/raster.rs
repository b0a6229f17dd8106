//! A PNG snapshot of one frame of a [`Scene`], drawn in Rust with no browser: a small ray
//! caster with a z-buffer. Each pixel's ray (orthographic, along the view direction) is
//! intersected with each body's ellipsoid of equal inertia (x = c + R diag(a) u, |u| = 1: a
//! quadratic in the ray parameter), shaded by Lambert's law with an ambient term, and the
//! nearest hit is kept; the ground z = 0 gets a grid every 0.5 m. Sticks are drawn as chains
//! of small spheres. The image is rendered at twice the size and averaged 2 x 2 (anti-aliasing),
//! then encoded with the `png` crate.

use super::scene::check_time;
use super::style::{body_rgb, ViewDirection};
use super::{view_scene, Frame, Scene, Style, ViewError};
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::{Matrix3, Vector3};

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

/// The solids of frame `frame` of `scene` as `style` draws them: the bodies' ellipsoids
/// (with [`Style::Ellipsoids`]), the sticks as chains of small spheres and the joints as
/// bigger ones.
fn frame_solids(scene: &Scene, frame: &Frame, style: &Style, cam: &Camera) -> Vec<Solid> {
    let mut solids = Vec::new();
    let ellipsoids = *style == Style::Ellipsoids;
    if ellipsoids {
        for (i, b) in scene.bodies.iter().enumerate() {
            solids.push(solid(
                frame.centres[i],
                &frame.orientations[i],
                b.ellipsoid.semi_axes,
                body_rgb(&b.name),
                cam,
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
            solids.push(solid(p, &eye, [rs; 3], rgb, cam));
        }
    }
    for (i, j) in frame.joints.iter().enumerate() {
        let rgb = if ellipsoids {
            STICK_GREY
        } else {
            let c = body_rgb(&scene.bodies[i].name);
            [c[0] / 2 + 40, c[1] / 2 + 30, c[2] / 2 + 30]
        };
        solids.push(solid(*j, &eye, [rj; 3], rgb, cam));
    }
    solids
}

/// The solids' extent on the image plane, m: (x0, x1, y0, y1) along the camera's right and
/// up; an error if it is not finite.
fn image_extent(solids: &[Solid], cam: &Camera) -> Result<(f64, f64, f64, f64), ViewError> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in solids {
        let (x, y) = (s.c.dot(&cam.right), s.c.dot(&cam.up));
        x0 = x0.min(x - s.ext.0);
        x1 = x1.max(x + s.ext.0);
        y0 = y0.min(y - s.ext.1);
        y1 = y1.max(y + s.ext.1);
    }
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return Err(ViewError::Option("the frame has no finite extent".into()));
    }
    Ok((x0, x1, y0, y1))
}

/// The supersampled image being drawn: its size, the mapping of pixels to the image plane,
/// the depth of the nearest hit per pixel and the colour per pixel (3 floats).
struct Canvas<'a> {
    cam: &'a Camera,
    /// Width and height, pixels.
    sw: usize,
    sh: usize,
    /// Pixels per metre.
    scale: f64,
    /// The image plane point at the centre, m (right, up).
    xc: f64,
    yc: f64,
    /// The ray direction (away from the eye).
    dir: Vector3<f64>,
    depth: Vec<f64>,
    rgb: Vec<f64>,
}

/// The ray's origin, m in front of the image plane.
const FAR: f64 = 100.0;

impl<'a> Canvas<'a> {
    /// A canvas of `sw` x `sh` pixels that fits the extent (x0, x1, y0, y1) into 85 % of it.
    fn new(cam: &'a Camera, sw: usize, sh: usize, extent: (f64, f64, f64, f64)) -> Canvas<'a> {
        let (x0, x1, y0, y1) = extent;
        let scale =
            (0.85 * sw as f64 / (x1 - x0).max(1e-3)).min(0.85 * sh as f64 / (y1 - y0).max(1e-3));
        let (xc, yc) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        Canvas {
            cam,
            sw,
            sh,
            scale,
            xc,
            yc,
            dir: -cam.eye,
            depth: vec![f64::INFINITY; sw * sh],
            rgb: vec![0f64; sw * sh * 3],
        }
    }

    /// The origin of pixel (px, py)'s ray, world frame, m.
    fn to_world(&self, px: usize, py: usize) -> Vector3<f64> {
        let (sw, sh, scale, cam) = (self.sw, self.sh, self.scale, self.cam);
        let x = self.xc + (px as f64 + 0.5 - sw as f64 / 2.0) / scale;
        let y = self.yc + (sw as f64 * 0.0 + sh as f64 / 2.0 - py as f64 - 0.5) / scale;
        cam.right * x + cam.up * y + cam.eye * FAR
    }

    /// Every pixel: the background, or the ground (with its grid) around the scene's bounds.
    fn draw_ground(&mut self, scene: &Scene) {
        let (lo, hi) = scene.bounds();
        let pixel_m = 1.0 / self.scale;
        let dir = self.dir;
        for py in 0..self.sh {
            for px in 0..self.sw {
                let i = py * self.sw + px;
                let mut c = BACKGROUND.map(f64::from);
                let q = self.to_world(px, py);
                if dir.z < -1e-9 {
                    let t = (scene.ground_z - q.z) / dir.z;
                    let g = q + dir * t;
                    if g.x > lo.x - 1.0 && g.x < hi.x + 1.0 && g.y > lo.y - 1.0 && g.y < hi.y + 1.0
                    {
                        self.depth[i] = t;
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
                self.rgb[3 * i..3 * i + 3].copy_from_slice(&c);
            }
        }
    }

    /// The pixel box (px0..px1, py0..py1) that solid `s` may cover.
    fn pixel_box(&self, s: &Solid) -> (usize, usize, usize, usize) {
        let (sw, sh, scale, xc, yc) = (self.sw, self.sh, self.scale, self.xc, self.yc);
        let (cx, cy) = (s.c.dot(&self.cam.right), s.c.dot(&self.cam.up));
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
        (px0, px1, py0, py1)
    }

    /// Ray-cast solid `s`, lit from `light` (unit), where it is nearer than what is drawn.
    fn draw_solid(&mut self, s: &Solid, light: &Vector3<f64>) {
        let (px0, px1, py0, py1) = self.pixel_box(s);
        let ud = s.a_inv * self.dir;
        let qa = ud.dot(&ud);
        for py in py0..py1 {
            for px in px0..px1 {
                let q = self.to_world(px, py);
                let u0 = s.a_inv * (q - s.c);
                let qb = 2.0 * u0.dot(&ud);
                let qc = u0.dot(&u0) - 1.0;
                let disc = qb * qb - 4.0 * qa * qc;
                if disc < 0.0 {
                    continue;
                }
                let t = (-qb - disc.sqrt()) / (2.0 * qa);
                let i = py * self.sw + px;
                if t.is_nan() || t >= self.depth[i] {
                    continue;
                }
                self.depth[i] = t;
                let u = u0 + ud * t;
                // The normal: A^{-T} u.
                let n = (s.a_inv.transpose() * u).normalize();
                let diffuse = n.dot(light).max(0.0);
                let half = (light + self.cam.eye).normalize();
                let spec = n.dot(&half).max(0.0).powi(24) * 0.18;
                for k in 0..3 {
                    self.rgb[3 * i + k] =
                        f64::from(s.rgb[k]) * (0.38 + 0.72 * diffuse) + 255.0 * spec;
                }
            }
        }
    }

    /// The `w` x `h` image: each pixel the rounded mean of its `ss` x `ss` samples.
    fn downsample(&self, w: u32, h: u32, ss: u32) -> Vec<u8> {
        let (sw, rgb) = (self.sw, &self.rgb);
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
        out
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
    let cam = Camera::new(options.view);
    let solids = frame_solids(scene, &scene.frames[fi], &options.style, &cam);
    // Fit the frame's image-plane extent into 85 % of the image.
    let extent = image_extent(&solids, &cam)?;
    let ss = 2u32; // supersampling
    let mut canvas = Canvas::new(&cam, (w * ss) as usize, (h * ss) as usize, extent);
    let light = (cam.eye * 0.8 - cam.right * 0.45 + cam.up * 0.6).normalize();
    // Background and ground.
    canvas.draw_ground(scene);
    for s in &solids {
        canvas.draw_solid(s, &light);
    }
    // Average 2 x 2 and round.
    Ok(canvas.downsample(w, h, ss))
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
