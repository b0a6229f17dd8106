//! A parsed BVH made ready for its skeleton mapping (docs/motion-import.md): a prefix of its
//! joint names stripped (Mixamo's `mixamorig:`), the rest-pose (T-pose) frames it begins with
//! dropped, and the stature of its rest pose, for a hint about the length unit.

use super::bvh::{Bvh, BvhAxes, Channel};
use super::ImportError;

/// The largest change of a rotation channel (deg) between the frames of a leading rest pose:
/// the frames a BVH file begins with that hold one pose.
pub const REST_POSE_TOLERANCE_DEG: f64 = 0.5;

/// The smallest jump (deg, largest over the rotation channels) from the last frame of a
/// leading rest pose to the next frame for [`Bvh::leading_rest_frames`] to count it.
pub const REST_POSE_JUMP_DEG: f64 = 10.0;

/// How many times larger than every one of the next [`JUMP_WINDOW`] frame-to-frame changes the
/// jump out of a leading rest pose must be.
pub const REST_POSE_JUMP_RATIO: f64 = 4.0;

/// The frames after a leading rest pose whose changes the jump is compared with.
pub const JUMP_WINDOW: usize = 10;

/// The plausible range of a person's stature, m: a rest pose outside it suggests a wrong
/// `--scale`.
pub const PLAUSIBLE_STATURE_M: (f64, f64) = (1.0, 2.5);

/// The difference b − a of two angles (deg) brought into (−180, 180].
fn angle_change(a: f64, b: f64) -> f64 {
    let d = (b - a) % 360.0;
    if d > 180.0 {
        d - 360.0
    } else if d <= -180.0 {
        d + 360.0
    } else {
        d
    }
}

impl Bvh {
    /// Strip `prefix` from the start of every joint name that has it (Mixamo's `mixamorig:`,
    /// `mixamorig7:`), so that a mapping written without it matches. Returns how many names
    /// changed.
    ///
    /// # Errors
    /// No joint name starts with `prefix`, or two joints would then have one name.
    pub fn strip_prefix(&mut self, prefix: &str) -> Result<usize, ImportError> {
        let mut changed = 0;
        for j in &mut self.joints {
            if let Some(rest) = j.name.strip_prefix(prefix) {
                if !rest.is_empty() {
                    j.name = rest.to_string();
                    changed += 1;
                }
            }
        }
        if changed == 0 {
            let shown: Vec<&str> = self
                .joints
                .iter()
                .take(4)
                .map(|j| j.name.as_str())
                .collect();
            return Err(ImportError::file(
                &self.file,
                format!(
                    "--bvh-prefix `{prefix}`: no joint name starts with it (the joints: {}{})",
                    shown.join(", "),
                    if self.joints.len() > 4 { ", ..." } else { "" }
                ),
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(j) = self.joints.iter().find(|j| !seen.insert(j.name.as_str())) {
            return Err(ImportError::at(
                &self.file,
                j.line,
                format!(
                    "--bvh-prefix `{prefix}`: two joints are named `{}` without it",
                    j.name
                ),
            ));
        }
        Ok(changed)
    }

    /// The (frame, channel) rotation values, deg, of frame `f`.
    fn rotations(&self, f: usize) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().flat_map(move |j| {
            j.channels
                .iter()
                .enumerate()
                .filter(|(_, c)| matches!(c, Channel::Rotation(_)))
                .map(move |(i, _)| self.frames[f][j.first_channel + i])
        })
    }

    /// The largest change of a rotation channel from frame `a` to frame `b`, deg.
    fn pose_change(&self, a: usize, b: usize) -> f64 {
        self.rotations(a)
            .zip(self.rotations(b))
            .map(|(x, y)| angle_change(x, y).abs())
            .fold(0.0, f64::max)
    }

    /// How many frames at the start of the file are a rest pose (often the T-pose, all
    /// rotation channels 0, that CMU's conversions and exporters put first) rather than the
    /// motion: the leading frames that hold one pose (every rotation channel within
    /// [`REST_POSE_TOLERANCE_DEG`] of the first frame's), when the next frame jumps away from
    /// it (by at least [`REST_POSE_JUMP_DEG`] in some channel, and [`REST_POSE_JUMP_RATIO`]
    /// times the largest change between any two of the [`JUMP_WINDOW`] frames after it) and
    /// they are at most half the file. 0 if the file does not begin so. Through a motion's
    /// differentiation such a jump gives root forces of tens of kN.
    pub fn leading_rest_frames(&self) -> usize {
        let n = self.frames.len();
        let mut b = 1;
        while b < n && self.pose_change(0, b) <= REST_POSE_TOLERANCE_DEG {
            b += 1;
        }
        if b >= n || 2 * b > n {
            return 0;
        }
        let jump = self.pose_change(b - 1, b);
        let after = (b..(b + JUMP_WINDOW).min(n - 1))
            .map(|k| self.pose_change(k, k + 1))
            .fold(0.0, f64::max);
        if jump >= REST_POSE_JUMP_DEG && jump >= REST_POSE_JUMP_RATIO * after {
            b
        } else {
            0
        }
    }

    /// Drop the first `n` frames (at most all but one), keeping the others' times on the
    /// file's time base ([`Bvh::first_index`]).
    pub fn drop_leading_frames(&mut self, n: usize) {
        let n = n.min(self.frames.len().saturating_sub(1));
        self.frames.drain(..n);
        self.frame_lines.drain(..n);
        self.first_index += n;
    }

    /// The height of the rest pose (all channels 0): from the lowest to the highest joint or
    /// End Site along the file's up axis (`axes`), in the file's length unit. Times the length
    /// scale, a person's stature (head top to feet, as far as the skeleton reaches).
    pub fn rest_height(&self, axes: BvhAxes) -> f64 {
        let up = axes.up.unit_vector();
        let mut p = Vec::with_capacity(self.joints.len());
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in &self.joints {
            let v = match j.parent {
                Some(pi) => p[pi] + j.offset,
                None => j.offset,
            };
            p.push(v);
            let ends = std::iter::once(v).chain(j.end_site.map(|e| v + e));
            for e in ends {
                let h = e.dot(&up);
                lo = lo.min(h);
                hi = hi.max(h);
            }
        }
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    }

    /// A warning when the rest pose's height times `scale` (m) is not a plausible stature
    /// ([`PLAUSIBLE_STATURE_M`]): the file's length unit is likely not what `scale` says.
    pub fn stature_hint(&self, axes: BvhAxes, scale: f64) -> Option<String> {
        let h = self.rest_height(axes) * scale;
        let (lo, hi) = PLAUSIBLE_STATURE_M;
        (h > 0.0 && !(lo..=hi).contains(&h)).then(|| {
            format!(
                "the rest pose is {h:.3} m tall with --scale {scale} (a person is {lo} to {hi} m): the file's length unit may be another; try --scale 0.01 (cm), 0.0254 (in) or 0.056444 (CMU's conversions), i.e. {:.4}, {:.4} or {:.4} m tall",
                h / scale * 0.01,
                h / scale * 0.0254,
                h / scale * 0.056444
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::import::parse_bvh;

    fn two_joint(rows: &[&str]) -> Bvh {
        let text = format!(
            "HIERARCHY\nROOT mixamorig:Hips\n{{\n OFFSET 0 90 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT mixamorig:Spine\n {{\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {{\n   OFFSET 0 70 0\n  }}\n }}\n}}\nMOTION\nFrames: {}\nFrame Time: 0.1\n{}\n",
            rows.len(),
            rows.join("\n")
        );
        parse_bvh(&text, "t.bvh").unwrap()
    }

    #[test]
    fn angle_change_wraps() {
        assert_eq!(angle_change(170.0, -170.0), 20.0);
        assert_eq!(angle_change(-170.0, 170.0), -20.0);
        assert_eq!(angle_change(0.0, 180.0), 180.0);
        assert_eq!(angle_change(10.0, 5.0), -5.0);
    }

    #[test]
    fn a_leading_t_pose_followed_by_a_jump_is_found() {
        // Two rest frames, then the motion 30° away, changing by 1° a frame.
        let b = two_joint(&[
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 0.2 0 0 0 0 0",
            "0 90 0 30 0 0 0 -20 0",
            "0 90 0 31 0 0 0 -21 0",
            "0 90 0 32 0 0 0 -22 0",
            "0 90 0 33 0 0 0 -23 0",
            "0 90 0 34 0 0 0 -24 0",
        ]);
        assert_eq!(b.leading_rest_frames(), 2);
        let mut d = b.clone();
        d.drop_leading_frames(2);
        assert_eq!(
            (d.frames.len(), d.first_index, d.frame_lines[0]),
            (5, 2, 21)
        );
        // A smooth start (no jump), a jump no larger than the motion's changes, a rest pose
        // that is most of the file: nothing.
        let smooth = two_joint(&[
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 1 0 0 0 0 0",
            "0 90 0 2 0 0 0 0 0",
        ]);
        assert_eq!(smooth.leading_rest_frames(), 0);
        let jumpy = two_joint(&[
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 30 0 0 0 0 0",
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 30 0 0 0 0 0",
        ]);
        assert_eq!(jumpy.leading_rest_frames(), 0);
        let mostly = two_joint(&[
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 0 0 0 0 0 0",
            "0 90 0 40 0 0 0 0 0",
        ]);
        assert_eq!(mostly.leading_rest_frames(), 0);
        // Position channels do not count; a 357.5° wrap is a 2.5° change.
        let wrap = two_joint(&[
            "0 90 0 -179 0 0 0 0 0",
            "500 90 0 -179 0 0 0 0 0",
            "0 90 0 178.5 0 0 0 0 0",
            "0 90 0 178 0 0 0 0 0",
        ]);
        assert_eq!(wrap.leading_rest_frames(), 0);
    }

    #[test]
    fn prefix_is_stripped_or_refused() {
        let mut b = two_joint(&["0 90 0 0 0 0 0 0 0"]);
        assert_eq!(b.strip_prefix("mixamorig:").unwrap(), 2);
        assert_eq!(b.joints[1].name, "Spine");
        let e = b.strip_prefix("mixamorig:").unwrap_err();
        assert!(e.message.contains("no joint name starts with it"), "{e}");
    }

    #[test]
    fn rest_height_and_the_unit_hint() {
        // Root at 90 (its OFFSET), spine 10 above, End Site 70 above: 80 units from the root
        // up; the lowest point is the root itself.
        let b = two_joint(&["0 90 0 0 0 0 0 0 0"]);
        let axes = BvhAxes::default();
        assert!((b.rest_height(axes) - 80.0).abs() < 1e-12);
        assert!(b.stature_hint(axes, 0.02).is_none()); // 1.6 m
        let h = b.stature_hint(axes, 1.0).unwrap(); // 80 m
        assert!(h.contains("80.000 m tall") && h.contains("0.8000"), "{h}");
        assert!(b.stature_hint(axes, 0.001).is_some()); // 0.08 m
    }
}
