//! The mapping of a BVH skeleton onto soma's bodies (a TOML file; the CMU default is
//! `data/mappings/cmu-bvh.toml`, docs/motion-import.md):
//!
//! ```toml
//! description = "..."
//! [[segment]]
//! joint = "left_shoulder"   # a soma joint: the body below it (upper left arm) is mapped
//! bvh = "LeftArm"           # the BVH joint whose global orientation it follows
//! toward = "LeftForeArm"    # optional: align the body's axis with the rest-pose bone to this
//!                           # BVH joint ("end": the End Site; "next": the first child
//!                           # joint, or the End Site if there is none)
//! align = "lower"           # optional instead of toward: the lower body's rest correction
//! ```
//!
//! Method. With G_k(t) the global orientation of body k's BVH joint (in soma's axes, after the
//! file's axes are converted; G = I in the BVH rest pose, all channels zero), soma's absolute
//! orientation is `S_0K(t) = G_k(t) C_k`, where C_k, the rest-pose correction, is the smallest
//! rotation that turns the body's reference axis d_k (from Ok to the next joint's origin in
//! soma's reference posture, or to the mass centre for a body with no higher body) onto the
//! rest-pose bone direction b_k (from the BVH joint to `toward`). Then S_JK = S_0J^T S_0K with
//! J = L(K). Bodies not mapped move with their lower body (S_JK = I).
//!
//! Approximation: the smallest rotation fixes the twist about the bone as the one with no
//! twist from soma's reference; a rest pose whose bones are twisted relative to soma's (e.g.
//! palms forward rather than facing the thighs) shows as a constant twist offset at that joint.
//! The root position p_OO1_0 is the position of the BVH joint mapped to body 1 (scaled and
//! converted), not soma's O1 exactly.

use super::bvh::{Bvh, BvhAxes};
use super::mapping::toml_error;
use super::ImportError;
use crate::io::located::line_of;
use crate::kinematics::Configuration;
use crate::model::Model;
use crate::motion::Motion;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::Deserialize;
use toml::Spanned;

/// The default mapping for the CMU mocap BVH conversion.
pub const CMU: &str = include_str!("../../../../../data/mappings/cmu-bvh.toml");

/// How a body's rest-pose correction C_k is found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Align {
    /// C_k = I: the BVH joint's rest axes are the body's reference axes.
    None,
    /// The smallest rotation from the body's reference axis onto the bone to this BVH joint
    /// (`None`: to the End Site).
    Toward(Option<String>),
    /// As [`Align::Toward`] the joint's first child in the file, or its End Site if it has
    /// none (`toward = "next"`: a foot that ends in a toe joint in one file, an End Site in
    /// another).
    Next,
    /// The lower body's C_j.
    Lower,
}

/// One mapped body.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentMap {
    /// The soma joint (the body below it is mapped).
    pub joint: String,
    /// The BVH joint.
    pub bvh: String,
    /// The rest-pose correction.
    pub align: Align,
    /// 1-based line in the mapping file, if from a file.
    pub line: Option<usize>,
}

/// A mapping of a BVH skeleton onto soma's bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonMapping {
    /// Where it comes from.
    pub source: String,
    /// One line on what it is for.
    pub description: String,
    /// The mapped bodies.
    pub segments: Vec<SegmentMap>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    description: Option<String>,
    segment: Vec<Spanned<SegmentSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentSpec {
    joint: String,
    bvh: String,
    toward: Option<String>,
    align: Option<String>,
}

/// The smallest rotation that turns unit vector `d` onto unit vector `b` (a half turn about
/// an axis perpendicular to both when they are opposite).
pub fn smallest_rotation(d: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    match Rotation3::rotation_between(d, b) {
        Some(r) => r.into_inner(),
        None => {
            let trial = if d.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let axis = Unit::new_normalize(d.cross(&trial));
            Rotation3::from_axis_angle(&axis, std::f64::consts::PI).into_inner()
        }
    }
}

/// Body k's reference axis in soma (unit, R components): from Ok to the origin of its first
/// higher body in the reference posture, or to its mass centre if it has none.
pub fn reference_axis(model: &Model, k: usize) -> Vector3<f64> {
    let child = model.bodies().iter().find(|b| b.lower == k);
    let v = match (child, model.body(k)) {
        (Some(c), _) => c.p_OjOk_J,
        (None, Some(b)) => b.p_OkGk_K,
        _ => Vector3::z(),
    };
    if v.norm() > 0.0 {
        v.normalize()
    } else {
        Vector3::z()
    }
}

impl SkeletonMapping {
    /// Parse a mapping file's text (`file` names it in messages).
    pub fn parse(text: &str, file: &str) -> Result<SkeletonMapping, ImportError> {
        let spec: FileSpec = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        let mut segments = Vec::new();
        for s in &spec.segment {
            let line = line_of(text, s.span().start);
            let g = s.get_ref();
            let align = match (&g.toward, g.align.as_deref()) {
                (Some(_), Some(_)) => {
                    return Err(ImportError::at(
                        file,
                        line,
                        format!("segment {}: give `toward` or `align`, not both", g.joint),
                    ))
                }
                (Some(t), None) if t == "end" => Align::Toward(None),
                (Some(t), None) if t == "next" => Align::Next,
                (Some(t), None) => Align::Toward(Some(t.clone())),
                (None, Some("lower")) => Align::Lower,
                (None, Some("none")) | (None, None) => Align::None,
                (None, Some(o)) => {
                    return Err(ImportError::at(
                        file,
                        line,
                        format!("segment {}: align `{o}` is not `lower` or `none`", g.joint),
                    ))
                }
            };
            segments.push(SegmentMap {
                joint: g.joint.clone(),
                bvh: g.bvh.clone(),
                align,
                line: Some(line),
            });
        }
        Ok(SkeletonMapping {
            source: file.to_string(),
            description: spec.description.unwrap_or_default(),
            segments,
        })
    }

    /// The CMU mocap BVH conversion (`data/mappings/cmu-bvh.toml`).
    pub fn cmu() -> SkeletonMapping {
        let mut m = SkeletonMapping::parse(CMU, "cmu-bvh.toml").unwrap_or(SkeletonMapping {
            source: String::new(),
            description: String::new(),
            segments: vec![],
        });
        m.source = "default: CMU BVH skeleton (data/mappings/cmu-bvh.toml)".into();
        for s in &mut m.segments {
            s.line = None;
        }
        m
    }

    /// The motion of `model` that `bvh` describes, lengths times `scale` (m per file unit),
    /// the file's axes `axes` (the warnings of [`SkeletonMapping::apply_with_warnings`]
    /// dropped).
    pub fn apply(
        &self,
        model: &Model,
        bvh: &Bvh,
        scale: f64,
        axes: BvhAxes,
    ) -> Result<Motion, ImportError> {
        let o = BvhOptions {
            scale,
            axes,
            ignore_root_offset: false,
        };
        self.apply_with_warnings(model, bvh, &o).map(|(m, _)| m)
    }

    /// The motion of `model` that `bvh` describes under `options`, and what was assumed: a
    /// body aligned with its parent bone because its own has zero length (an End Site at
    /// OFFSET 0 0 0), a rest pose whose height is not a person's (a length unit other than
    /// the scale says: [`Bvh::stature_hint`]). Frame i is at t = (`bvh.first_index` + i) ·
    /// Frame Time.
    pub fn apply_with_warnings(
        &self,
        model: &Model,
        bvh: &Bvh,
        options: &BvhOptions,
    ) -> Result<(Motion, Vec<String>), ImportError> {
        let scale = options.scale;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ImportError::file(
                &bvh.file,
                format!("the length scale {scale} is not a positive number (metres per file unit)"),
            ));
        }
        let run = Applying {
            mapping: self,
            model,
            bvh,
            a: options.axes.to_soma(),
        };
        let (mut map, order) = run.map_segments()?;
        let mut warnings = run.align_segments(&mut map, &order)?;
        let root = map[0].ok_or_else(|| {
            run.here(
                None,
                "no BVH joint is mapped to soma's body 1 (the pelvis joint): the root".to_string(),
            )
        })?;
        warnings.extend(bvh.stature_hint(options.axes, scale));
        // The ROOT's OFFSET is added to every joint's position: without it, the positions are
        // the channels' alone (a file whose OFFSET repeats the height the channels give).
        let lift = match (options.ignore_root_offset, bvh.joints.first()) {
            (true, Some(r)) => r.offset,
            _ => Vector3::zeros(),
        };
        let motion = Motion {
            source: format!("{} (BVH; {})", bvh.file, self.source),
            time_s: (0..bvh.frames.len())
                .map(|i| (bvh.first_index + i) as f64 * bvh.frame_time)
                .collect(),
            frames: run.configurations(&map, root, scale, lift),
        };
        Ok((motion, warnings))
    }
}

/// How a BVH file's numbers become soma's: the length unit, the axes, the root's OFFSET.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhOptions {
    /// Metres per file length unit (0.01 for cm, 0.0254 for inches).
    pub scale: f64,
    /// The file's up and forward axes.
    pub axes: BvhAxes,
    /// Leave the ROOT's OFFSET out of the positions (a file whose root OFFSET repeats the
    /// height its position channels already give floats that high above the floor).
    pub ignore_root_offset: bool,
}

/// Body index (0-based) -> (the BVH joint mapped to it, its rest-pose correction C_k).
type BodyMap = Vec<Option<(usize, Matrix3<f64>)>>;

/// The mapped segments with their bodies' indices (0-based), lower bodies first.
type SegmentOrder<'a> = Vec<(usize, &'a SegmentMap)>;

/// One [`SkeletonMapping::apply`]: the mapping, the model, the BVH file and the matrix from
/// the file's axes to soma's.
struct Applying<'a> {
    mapping: &'a SkeletonMapping,
    model: &'a Model,
    bvh: &'a Bvh,
    /// File components -> soma components ([`BvhAxes::to_soma`]).
    a: Matrix3<f64>,
}

impl Applying<'_> {
    /// An error at the mapping file's `line`, or (a built-in mapping) in the BVH file.
    fn here(&self, line: Option<usize>, msg: String) -> ImportError {
        match line {
            Some(l) => ImportError::at(&self.mapping.source, l, msg),
            None => ImportError::file(&self.bvh.file, format!("{msg} ({})", self.mapping.source)),
        }
    }

    /// The BVH joints' names, comma-separated, for messages.
    fn joint_names(&self) -> String {
        let v: Vec<&str> = self.bvh.joints.iter().map(|j| j.name.as_str()).collect();
        v.join(", ")
    }

    /// The rest pose positions of the BVH joints (file axes, file units).
    fn rest_positions(&self) -> Vec<Vector3<f64>> {
        let mut p: Vec<Vector3<f64>> = Vec::with_capacity(self.bvh.joints.len());
        for j in &self.bvh.joints {
            let v = match j.parent {
                Some(pi) => p[pi] + j.offset,
                None => j.offset,
            };
            p.push(v);
        }
        p
    }

    /// Each segment's body and BVH joint (C_k = I for now), a body mapped once at most; and
    /// the segments with their body indices, lower bodies first.
    fn map_segments(&self) -> Result<(BodyMap, SegmentOrder<'_>), ImportError> {
        let (model, bvh) = (self.model, self.bvh);
        let mut map: BodyMap = vec![None; model.len()];
        let mut order: SegmentOrder = Vec::new();
        for s in &self.mapping.segments {
            let body = model.find_joint(&s.joint).ok_or_else(|| {
                self.here(
                    s.line,
                    format!("`{}` is not a joint of model {}", s.joint, model.name()),
                )
            })?;
            let j = bvh.joint(&s.bvh).ok_or_else(|| {
                self.here(
                    s.line,
                    format!(
                        "segment {}: the BVH skeleton has no joint `{}` (its joints: {}); {}",
                        s.joint,
                        s.bvh,
                        self.joint_names(),
                        match bvh.joints.first().and_then(|r| r.name.split_once(':')) {
                            Some((p, _)) =>
                                format!("its names have a prefix: try --bvh-prefix {p}:"),
                            None => "give a mapping (--mapping NAME|FILE)".to_string(),
                        }
                    ),
                )
            })?;
            if map[body.number - 1].is_some() {
                return Err(self.here(s.line, format!("joint `{}` is mapped twice", s.joint)));
            }
            map[body.number - 1] = Some((j, Matrix3::identity()));
            order.push((body.number - 1, s));
        }
        order.sort_by_key(|(b, _)| *b);
        Ok((map, order))
    }

    /// Each mapped body's C_k, in `order` (lower bodies first, so that [`Align::Lower`] finds
    /// its lower body's); the warnings of the bodies aligned with a parent bone instead.
    fn align_segments(
        &self,
        map: &mut BodyMap,
        order: &[(usize, &SegmentMap)],
    ) -> Result<Vec<String>, ImportError> {
        let rest = self.rest_positions();
        let mut warnings = Vec::new();
        for (b, s) in order {
            let (j, _) = map[*b].unwrap_or((0, Matrix3::identity()));
            let c = match &s.align {
                Align::None => Matrix3::identity(),
                Align::Lower => {
                    let lower = self.model.bodies()[*b].lower;
                    match lower.checked_sub(1).and_then(|l| map[l]) {
                        Some((_, c)) => c,
                        None => Matrix3::identity(),
                    }
                }
                Align::Toward(_) | Align::Next => {
                    let child = match &s.align {
                        Align::Toward(t) => t.clone(),
                        _ => self
                            .bvh
                            .joints
                            .iter()
                            .find(|c| c.parent == Some(j))
                            .map(|c| c.name.clone()),
                    };
                    let (c, w) = self.toward(*b, s, j, child.as_deref(), &rest)?;
                    warnings.extend(w);
                    c
                }
            };
            map[*b] = Some((j, c));
        }
        Ok(warnings)
    }

    /// C_k of body `b` (0-based) for [`Align::Toward`]: the smallest rotation from its
    /// reference axis onto the bone from BVH joint `j` to joint `t` (`None`: its End Site).
    /// A bone of zero length (an End Site at OFFSET 0 0 0) is replaced by the bone from the
    /// nearest joint above `j` that is elsewhere (the body continues its parent bone), with a
    /// warning saying so.
    fn toward(
        &self,
        b: usize,
        s: &SegmentMap,
        j: usize,
        t: Option<&str>,
        rest: &[Vector3<f64>],
    ) -> Result<(Matrix3<f64>, Option<String>), ImportError> {
        let bvh = self.bvh;
        let bone = match t {
            None => bvh.joints[j].end_site.ok_or_else(|| {
                self.here(
                    s.line,
                    format!("segment {}: BVH joint {} has no End Site", s.joint, s.bvh),
                )
            })?,
            Some(t) => {
                let c = bvh
                    .joint(t)
                    .filter(|&c| is_below(bvh, c, j))
                    .ok_or_else(|| {
                        self.here(
                            s.line,
                            format!(
                                "segment {}: `{t}` is not a BVH joint below {} (its joints: {})",
                                s.joint,
                                s.bvh,
                                self.joint_names()
                            ),
                        )
                    })?;
                rest[c] - rest[j]
            }
        };
        let mut b_soma = self.a * bone;
        let mut warning = None;
        if b_soma.norm() == 0.0 {
            let mut k = bvh.joints[j].parent;
            while let Some(p) = k.filter(|&p| rest[j] == rest[p]) {
                k = bvh.joints[p].parent;
            }
            let p = k.ok_or_else(|| {
                self.here(
                    s.line,
                    format!(
                        "segment {}: the bone from {} has zero length, and so has every bone above it",
                        s.joint, s.bvh
                    ),
                )
            })?;
            b_soma = self.a * (rest[j] - rest[p]);
            warning = Some(format!(
                "segment {}: the bone from BVH joint {} to {} has zero length; the body is aligned with the bone from {} to {} instead",
                s.joint,
                s.bvh,
                t.unwrap_or("its End Site"),
                bvh.joints[p].name,
                s.bvh
            ));
        }
        Ok((
            smallest_rotation(&reference_axis(self.model, b + 1), &b_soma.normalize()),
            warning,
        ))
    }

    /// One configuration per BVH frame: the root's position (m) from the BVH joint `root`
    /// maps to, each body's orientation from its BVH joint's (or its lower body's if unmapped).
    /// `lift` (file units) is taken off the root position (the ROOT's OFFSET, if ignored).
    fn configurations(
        &self,
        map: &BodyMap,
        root: (usize, Matrix3<f64>),
        scale: f64,
        lift: Vector3<f64>,
    ) -> Vec<Configuration> {
        let (model, bvh, a) = (self.model, self.bvh, self.a);
        let mut frames = Vec::with_capacity(bvh.frames.len());
        for f in 0..bvh.frames.len() {
            let g = bvh.globals(f);
            let mut s0: Vec<Matrix3<f64>> = Vec::with_capacity(model.len());
            let mut c = Configuration {
                p_OO1_0: a * (g[root.0].1 - lift) * scale,
                S_JK: Vec::with_capacity(model.len()),
            };
            for (i, b) in model.bodies().iter().enumerate() {
                let lower = b.lower.checked_sub(1).map(|l| s0[l]);
                let s = match map[i] {
                    Some((j, ck)) => a * g[j].0 * a.transpose() * ck,
                    None => lower.unwrap_or_else(Matrix3::identity),
                };
                c.S_JK.push(match lower {
                    Some(l) => l.transpose() * s,
                    None => s,
                });
                s0.push(s);
            }
            frames.push(c);
        }
        frames
    }
}

/// Whether BVH joint `c` is in the subtree below joint `j`.
fn is_below(bvh: &Bvh, c: usize, j: usize) -> bool {
    let mut k = bvh.joints[c].parent;
    while let Some(p) = k {
        if p == j {
            return true;
        }
        k = bvh.joints[p].parent;
    }
    false
}
