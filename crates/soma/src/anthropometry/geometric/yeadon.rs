//! Yeadon's (1990) inertia model from 95 body measurements, as a soma 17-segment model.
//!
//! M. R. Yeadon (1990), "The simulation of aerial movement—II. A mathematical inertia model of
//! the human body", J. Biomech. 23:67-74. The body is 40 solids of uniform density: 39 stadium
//! solids between measured levels and a semi-ellipsoid for the top of the head
//! ([`super::solids`]). The mapping onto soma's bodies is documented in `docs/measurements.md`;
//! in short:
//!
//! | soma body | Yeadon's solids (levels) | density group |
//! |---|---|---|
//! | 1 pelvis | s0 (Ls0 hip joint centres – Ls1 umbilicus) | abdomen-pelvis |
//! | 2 lumbar | s1 (Ls1 – Ls2 lowest front rib) | abdomen-pelvis |
//! | 3 chest | s2, s3, s4 (Ls2 – Ls3 nipple – Ls4 shoulder joint centres – Ls5 acromion) | thorax, thorax, shoulders |
//! | 7 neck | s5 (Ls5 base of the neck – Ls6 beneath the nose) | head-neck |
//! | 8 head | s6, s7 (Ls6 – Ls7 above the ear – Ls8 vertex; s7 the semi-ellipsoid) | head-neck |
//! | 4, 9 upper arms | a0, a1 / b0, b1 (shoulder – mid-arm – elbow) | upper-arm |
//! | 5, 10 forearms | a2, a3 / b2, b3 (elbow – maximum forearm perimeter – wrist) | forearm |
//! | 6, 11 hands | a4..a6 / b4..b6 (wrist – base of thumb – knuckles – fingernails) | hand |
//! | 15, 12 thighs | j0..j2 / k0..k2 (hip – crotch – mid-thigh – knee) | thigh |
//! | 16, 13 shanks | j3, j4 / k3, k4 (knee – maximum calf perimeter – ankle) | lower-leg |
//! | 17, 14 feet | j5..j8 / k5..k8 (ankle – heel – arch – ball – toenails) | foot |
//!
//! (a, j: left; b, k: right.) Frame R: X forward, Y left, Z up; O1 at the centre of the Ls0
//! stadium (the hip joint centres' level, on the mid-line), standing with the arms down. Joint
//! centres: lumbar at Ls1, thoracic at Ls2, lower neck at Ls5, upper neck at Ls6 (all on the
//! mid-line); shoulders at Ls4, ±w(Ls4)/2 to the side; hips at Ls0, ±w(Ls0)/4 to the side
//! (both as in the `yeadon` package); elbows, wrists, knees and ankles at their levels on the
//! limb axes. Yeadon's foot is a straight prolongation of the shank (toes down); soma turns it
//! about the ankle's Y axis by 90° so that it points forward (X), the heel stadium's long axis
//! then vertical. Two levels are not measured but set as Yeadon sets them: the arm's La1 at
//! half of La2L, the leg's levels 2 and 7 half-way between their neighbours, the top of the
//! thigh a circle of radius √(r w)/2 from the Ls0 stadium's r and w, and the acromion stadium
//! Ls5 of radius 0.57 r(Ls4) and the width of Ls4.

use super::measurements::{MeasurementError, MeasurementRule, Measurements};
use super::solids::{semi_ellipsoid, stadium_solid, SolidError, SolidProperties, Stadium};
use crate::anthropometry::scaling::HEAD_TOP;
use crate::inertia::{Inertia, MassProperties};
use crate::model::{Body, Landmark, Model, ModelInfo, Provenance};
use nalgebra::{Matrix3, Vector3};

/// The citation of the model.
pub const CITATION: &str = "M. R. Yeadon (1990), The simulation of aerial movement - II. A mathematical inertia model of the human body, J. Biomech. 23:67-74";

/// How a stadium's width lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Alignment {
    /// Medio-lateral: the width along Y (all stadia but the heel's).
    Lateral,
    /// Antero-posterior (Yeadon's heel, Lj6/Lk6): the width along the foot's sagittal axis.
    Sagittal,
}

/// One of Yeadon's solids placed in the standing model.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedSolid {
    /// Yeadon's label: `s0`..`s7`, `a0`..`a6`, `b0`..`b6`, `j0`..`j8`, `k0`..`k8`.
    pub label: &'static str,
    /// The levels it spans, e.g. "Ls0 hip joint centre - Ls1 umbilicus".
    pub levels: String,
    /// The soma body it belongs to.
    pub body: usize,
    /// Its density group (a name of `DENSITY_GROUPS`).
    pub group: &'static str,
    /// ρ, kg/m³ (after any scaling to a measured mass).
    pub density: f64,
    /// Mass, mass centre and inertia in its own frame (u, v, w).
    pub own: SolidProperties,
    /// Its bottom and top stadia (None for the semi-ellipsoid).
    pub stadia: Option<[Stadium; 2]>,
    /// Its height (m).
    pub height: f64,
    /// The centre of its bottom face (the lower stadium in Yeadon's zero configuration: the
    /// distal one for the limbs), from O1, components in R, m.
    pub bottom: Vector3<f64>,
    /// Its axes u, v, w as the columns, components in R.
    pub axes: Matrix3<f64>,
    /// Mass, mass centre (from O1, in R) and central inertia (in R).
    pub properties: MassProperties,
}

/// The model and the solids it was made of.
#[derive(Debug, Clone, PartialEq)]
pub struct YeadonModel {
    /// The 17-segment model (Huston's numbering, names and joints).
    pub model: Model,
    /// The 40 solids, torso, left arm, right arm, left leg, right leg.
    pub solids: Vec<PlacedSolid>,
    /// The factor the densities were multiplied by to give a measured mass (1 if none).
    pub density_scale: f64,
}

/// Axes (u, v, w) for a stadium solid along +Z: u along the width.
fn axes_for(alignment: Alignment) -> Matrix3<f64> {
    match alignment {
        // u = Y, v = -X, w = Z.
        Alignment::Lateral => Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        // u = X, v = Y, w = Z.
        Alignment::Sagittal => Matrix3::identity(),
    }
}

/// The foot's turn about Y at the ankle: −Z (Yeadon's toes-down foot) to +X (forward).
pub fn foot_turn() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0)
}

struct Builder<'a> {
    m: &'a Measurements,
    densities: [f64; 10],
    solids: Vec<PlacedSolid>,
}

/// A level: its stadium, where the stadium's measurement was read (for errors), alignment.
#[derive(Clone, Copy)]
struct Level {
    stadium: Stadium,
    alignment: Alignment,
}

impl Builder<'_> {
    fn stadium(
        &self,
        name: &str,
        s: Result<Stadium, SolidError>,
    ) -> Result<Stadium, MeasurementError> {
        s.map_err(|e| self.m.error(name, MeasurementRule::Stadium(e)))
    }
    fn pw(&self, p: &str, w: &str) -> Result<Level, MeasurementError> {
        let s = self.stadium(
            p,
            Stadium::from_perimeter_width(self.m.get(p), self.m.get(w)),
        )?;
        Ok(Level {
            stadium: s,
            alignment: Alignment::Lateral,
        })
    }
    fn circle(&self, p: &str) -> Result<Level, MeasurementError> {
        let s = self.stadium(p, Stadium::circle(self.m.get(p)))?;
        Ok(Level {
            stadium: s,
            alignment: Alignment::Lateral,
        })
    }
    fn density(&self, group: &'static str) -> f64 {
        let i = super::measurements::DENSITY_GROUPS
            .iter()
            .position(|g| *g == group)
            .expect("a density group");
        self.densities[i]
    }

    /// Push a stadium solid between `lower` (at `bottom`) and `upper`, height h, along +Z
    /// (then turned by `turn` about `pivot`).
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        label: &'static str,
        levels: String,
        body: usize,
        group: &'static str,
        lower: Level,
        upper: Level,
        height: f64,
        bottom: Vector3<f64>,
        turn: Option<(Matrix3<f64>, Vector3<f64>)>,
    ) -> Result<(), MeasurementError> {
        let density = self.density(group);
        let own = stadium_solid(density, &lower.stadium, &upper.stadium, height)
            .map_err(|e| self.m.error(label, MeasurementRule::Stadium(e)))?;
        let alignment =
            if lower.alignment == Alignment::Sagittal || upper.alignment == Alignment::Sagittal {
                Alignment::Sagittal
            } else {
                Alignment::Lateral
            };
        self.place(
            label,
            levels,
            body,
            group,
            density,
            own,
            (Some([lower.stadium, upper.stadium]), height),
            bottom,
            axes_for(alignment),
            turn,
        );
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn place(
        &mut self,
        label: &'static str,
        levels: String,
        body: usize,
        group: &'static str,
        density: f64,
        own: SolidProperties,
        (stadia, height): (Option<[Stadium; 2]>, f64),
        bottom: Vector3<f64>,
        axes: Matrix3<f64>,
        turn: Option<(Matrix3<f64>, Vector3<f64>)>,
    ) {
        let (bottom, axes) = match turn {
            Some((r, pivot)) => (pivot + r * (bottom - pivot), r * axes),
            None => (bottom, axes),
        };
        let [iu, iv, iw] = own.inertia_uvw;
        let inertia = Inertia::from_diagonal(iu, iv, iw).rotated(&axes);
        let properties = MassProperties {
            mass: own.mass,
            mass_center: bottom + axes.column(2) * own.mass_center_height,
            inertia_about_mass_center: inertia,
        };
        self.solids.push(PlacedSolid {
            label,
            levels,
            body,
            group,
            density,
            own,
            stadia,
            height,
            bottom,
            axes,
            properties,
        });
    }
}

/// One limb hanging from its proximal joint: solid i between levels i and i + 1 at depths
/// `depth[i]`, `depth[i + 1]` below `joint`; solids from `turn_from` on (the foot) turned forward
/// about the level `turn_from` (the ankle).
struct Limb<'a> {
    prefix: &'a str,
    labels: &'a [&'static str],
    level_names: &'a [&'static str],
    bodies: &'a [usize],
    groups: &'a [&'static str],
    levels: &'a [Level],
    depth: &'a [f64],
    joint: Vector3<f64>,
    turn_from: Option<usize>,
}

fn push_limb(b: &mut Builder, l: &Limb) -> Result<(), MeasurementError> {
    let z = |h: f64| Vector3::new(0.0, 0.0, h);
    let p = l.prefix;
    for i in 0..l.labels.len() {
        let turn = l
            .turn_from
            .filter(|&f| i >= f)
            .map(|f| (foot_turn(), l.joint - z(l.depth[f])));
        b.push(
            l.labels[i],
            format!(
                "{p}{i} {} - {p}{} {}",
                l.level_names[i],
                i + 1,
                l.level_names[i + 1]
            ),
            l.bodies[i],
            l.groups[i],
            l.levels[i + 1],
            l.levels[i],
            l.depth[i + 1] - l.depth[i],
            l.joint - z(l.depth[i + 1]),
            turn,
        )?;
    }
    Ok(())
}

/// Check that lengths measured from one level increase: each solid has a positive height.
fn check_order(m: &Measurements, names: &[&'static str]) -> Result<(), MeasurementError> {
    for w in names.windows(2) {
        let (a, b) = (m.get(w[0]), m.get(w[1]));
        if b <= a {
            return Err(m.error(
                w[1],
                MeasurementRule::Order {
                    below: w[0],
                    below_value: a,
                    value: b,
                },
            ));
        }
    }
    Ok(())
}

const TORSO_LEVELS: [&str; 9] = [
    "Ls0 hip joint centre",
    "Ls1 umbilicus",
    "Ls2 lowest front rib",
    "Ls3 nipple",
    "Ls4 shoulder joint centre",
    "Ls5 acromion",
    "Ls6 beneath nose",
    "Ls7 above ear",
    "Ls8 top of head",
];
const ARM_LEVELS: [&str; 8] = [
    "shoulder joint centre",
    "mid-arm",
    "elbow joint centre",
    "maximum forearm perimeter",
    "wrist joint centre",
    "base of thumb",
    "knuckles",
    "fingernails",
];
const LEG_LEVELS: [&str; 10] = [
    "hip joint centre",
    "crotch",
    "mid-thigh",
    "knee joint centre",
    "maximum calf perimeter",
    "ankle joint centre",
    "heel",
    "arch",
    "ball",
    "toe nails",
];

/// Build Yeadon's model from the measurements (averaged left and right first if
/// `m.symmetric`), as a soma model in the standing reference configuration.
pub fn yeadon_model(measurements: &Measurements) -> Result<YeadonModel, MeasurementError> {
    let first = build(measurements, 1.0)?;
    let Some(target) = measurements.mass else {
        return Ok(first);
    };
    let scale = target / first.model.total_mass();
    build(measurements, scale)
}

fn build(measurements: &Measurements, scale: f64) -> Result<YeadonModel, MeasurementError> {
    // The raw values are checked first, so that errors name the line as measured.
    check(measurements)?;
    let averaged;
    let m = if measurements.symmetric {
        averaged = measurements.averaged();
        &averaged
    } else {
        measurements
    };
    let mut b = Builder {
        m,
        densities: m.density.densities().map(|d| d * scale),
        solids: Vec::with_capacity(40),
    };
    let g = |n: &str| m.get(n);
    let z = |h: f64| Vector3::new(0.0, 0.0, h);

    // Torso.
    let ls0 = b.pw("Ls0p", "Ls0w")?;
    let ls1 = b.pw("Ls1p", "Ls1w")?;
    let ls2 = b.pw("Ls2p", "Ls2w")?;
    let ls3 = b.pw("Ls3p", "Ls3w")?;
    let ls4 = Level {
        stadium: b.stadium("Ls4d", Stadium::from_depth_width(g("Ls4d"), g("Ls4w")))?,
        alignment: Alignment::Lateral,
    };
    let r5 = 0.57 * ls4.stadium.radius;
    let ls5 = Level {
        stadium: b.stadium("Ls4w", Stadium::new(r5, ls4.stadium.width() / 2.0 - r5))?,
        alignment: Alignment::Lateral,
    };
    let neck = b.circle("Ls5p")?;
    let ls6 = b.circle("Ls6p")?;
    let ls7 = b.circle("Ls7p")?;
    let h5 = g("Ls5L");
    let zs = [
        0.0,
        g("Ls1L"),
        g("Ls2L"),
        g("Ls3L"),
        g("Ls4L"),
        h5,
        h5 + g("Ls6L"),
        h5 + g("Ls7L"),
        h5 + g("Ls8L"),
    ];
    let tl = |i: usize| format!("{} - {}", TORSO_LEVELS[i], TORSO_LEVELS[i + 1]);
    let torso = [
        ("s0", 1, "abdomen-pelvis", ls0, ls1),
        ("s1", 2, "abdomen-pelvis", ls1, ls2),
        ("s2", 3, "thorax", ls2, ls3),
        ("s3", 3, "thorax", ls3, ls4),
        ("s4", 3, "shoulders", ls4, ls5),
        ("s5", 7, "head-neck", neck, ls6),
        ("s6", 8, "head-neck", ls6, ls7),
    ];
    for (i, (label, body, group, lo, hi)) in torso.into_iter().enumerate() {
        b.push(
            label,
            tl(i),
            body,
            group,
            lo,
            hi,
            zs[i + 1] - zs[i],
            z(zs[i]),
            None,
        )?;
    }
    let density = b.density("head-neck");
    let top = semi_ellipsoid(density, ls7.stadium.radius, zs[8] - zs[7])
        .map_err(|e| m.error("Ls8L", MeasurementRule::Stadium(e)))?;
    b.place(
        "s7",
        tl(7),
        8,
        "head-neck",
        density,
        top,
        (None, zs[8] - zs[7]),
        z(zs[7]),
        Matrix3::identity(),
        None,
    );

    // Arms: shoulders at Ls4, ±w(Ls4)/2.
    let shoulder_y = ls4.stadium.width() / 2.0;
    let arm_labels = [
        ["a0", "a1", "a2", "a3", "a4", "a5", "a6"],
        ["b0", "b1", "b2", "b3", "b4", "b5", "b6"],
    ];
    let arm_groups = [
        "upper-arm",
        "upper-arm",
        "forearm",
        "forearm",
        "hand",
        "hand",
        "hand",
    ];
    for (side, (p, bodies)) in [
        ("La", [4, 4, 5, 5, 6, 6, 6]),
        ("Lb", [9, 9, 10, 10, 11, 11, 11]),
    ]
    .into_iter()
    .enumerate()
    {
        let n = |s: &str| format!("{p}{s}");
        let y = if side == 0 { shoulder_y } else { -shoulder_y };
        let mut levels = Vec::with_capacity(8);
        for i in 0..4 {
            levels.push(b.circle(&n(&format!("{i}p")))?);
        }
        for i in 4..8 {
            levels.push(b.pw(&n(&format!("{i}p")), &n(&format!("{i}w")))?);
        }
        let (l2, l4) = (g(&n("2L")), g(&n("4L")));
        let depth = [
            0.0,
            l2 / 2.0,
            l2,
            g(&n("3L")),
            l4,
            l4 + g(&n("5L")),
            l4 + g(&n("6L")),
            l4 + g(&n("7L")),
        ];
        let limb = Limb {
            prefix: p,
            labels: &arm_labels[side],
            level_names: &ARM_LEVELS,
            bodies: &bodies,
            groups: &arm_groups,
            levels: &levels,
            depth: &depth,
            joint: Vector3::new(0.0, y, zs[4]),
            turn_from: None,
        };
        push_limb(&mut b, &limb)?;
    }

    // Legs: hips at Ls0, ±w(Ls0)/4.
    let hip_y = ls0.stadium.width() / 4.0;
    let thigh_top = Level {
        stadium: Stadium {
            radius: 0.5 * (ls0.stadium.radius * ls0.stadium.width()).sqrt(),
            thickness: 0.0,
        },
        alignment: Alignment::Lateral,
    };
    let leg_labels = [
        ["j0", "j1", "j2", "j3", "j4", "j5", "j6", "j7", "j8"],
        ["k0", "k1", "k2", "k3", "k4", "k5", "k6", "k7", "k8"],
    ];
    let leg_groups = [
        "thigh",
        "thigh",
        "thigh",
        "lower-leg",
        "lower-leg",
        "foot",
        "foot",
        "foot",
        "foot",
    ];
    for (side, (p, bodies)) in [
        ("Lj", [15, 15, 15, 16, 16, 17, 17, 17, 17]),
        ("Lk", [12, 12, 12, 13, 13, 14, 14, 14, 14]),
    ]
    .into_iter()
    .enumerate()
    {
        let n = |s: &str| format!("{p}{s}");
        let y = if side == 0 { hip_y } else { -hip_y };
        let mut levels = vec![thigh_top];
        for i in 1..6 {
            levels.push(b.circle(&n(&format!("{i}p")))?);
        }
        let heel = b.stadium(
            &n("6p"),
            Stadium::from_perimeter_width(g(&n("6p")), g(&n("6d"))),
        )?;
        levels.push(Level {
            stadium: heel,
            alignment: Alignment::Sagittal,
        });
        levels.push(b.circle(&n("7p"))?);
        levels.push(b.pw(&n("8p"), &n("8w"))?);
        levels.push(b.pw(&n("9p"), &n("9w"))?);
        let (l1, l3, l5, l6, l8) = (
            g(&n("1L")),
            g(&n("3L")),
            g(&n("5L")),
            g(&n("6L")),
            g(&n("8L")),
        );
        let depth = [
            0.0,
            l1,
            (l1 + l3) / 2.0,
            l3,
            g(&n("4L")),
            l5,
            l5 + l6,
            l5 + (l6 + l8) / 2.0,
            l5 + l8,
            l5 + g(&n("9L")),
        ];
        let limb = Limb {
            prefix: p,
            labels: &leg_labels[side],
            level_names: &LEG_LEVELS,
            bodies: &bodies,
            groups: &leg_groups,
            levels: &levels,
            depth: &depth,
            joint: Vector3::new(0.0, y, 0.0),
            turn_from: Some(5),
        };
        push_limb(&mut b, &limb)?;
    }
    assemble(m, measurements, b.solids, scale, &zs, shoulder_y, hip_y)
}

/// The rules the values must meet before any solid is made: lengths in order along each
/// segment (every solid a positive height), and the stadia that can exist.
fn check(m: &Measurements) -> Result<(), MeasurementError> {
    check_order(m, &["Ls1L", "Ls2L", "Ls3L", "Ls4L", "Ls5L"])?;
    check_order(m, &["Ls6L", "Ls7L", "Ls8L"])?;
    for p in ["La", "Lb"] {
        let n = |s: &str| -> &'static str { leak(format!("{p}{s}")) };
        check_order(m, &[n("2L"), n("3L"), n("4L")])?;
        check_order(m, &[n("5L"), n("6L"), n("7L")])?;
        for i in 4..8 {
            let (pp, w) = (n(&format!("{i}p")), n(&format!("{i}w")));
            Stadium::from_perimeter_width(m.get(pp), m.get(w))
                .map_err(|e| m.error(pp, MeasurementRule::Stadium(e)))?;
        }
    }
    for p in ["Lj", "Lk"] {
        let n = |s: &str| -> &'static str { leak(format!("{p}{s}")) };
        check_order(m, &[n("1L"), n("3L"), n("4L"), n("5L")])?;
        check_order(m, &[n("6L"), n("8L"), n("9L")])?;
        for (pp, w) in [(n("6p"), n("6d")), (n("8p"), n("8w")), (n("9p"), n("9w"))] {
            Stadium::from_perimeter_width(m.get(pp), m.get(w))
                .map_err(|e| m.error(pp, MeasurementRule::Stadium(e)))?;
        }
    }
    for i in 0..4 {
        let (pp, w) = (leak(format!("Ls{i}p")), leak(format!("Ls{i}w")));
        Stadium::from_perimeter_width(m.get(pp), m.get(w))
            .map_err(|e| m.error(pp, MeasurementRule::Stadium(e)))?;
    }
    Stadium::from_depth_width(m.get("Ls4d"), m.get("Ls4w"))
        .map_err(|e| m.error("Ls4d", MeasurementRule::Stadium(e)))?;
    Ok(())
}

/// A measurement name as `&'static str` (from [`super::measurements::NAMES`]).
fn leak(name: String) -> &'static str {
    super::measurements::NAMES
        .iter()
        .copied()
        .find(|n| *n == name)
        .expect("a Yeadon measurement name")
}

fn assemble(
    m: &Measurements,
    given: &Measurements,
    solids: Vec<PlacedSolid>,
    scale: f64,
    zs: &[f64; 9],
    shoulder_y: f64,
    hip_y: f64,
) -> Result<YeadonModel, MeasurementError> {
    let template =
        crate::anthropometry::load_builtin("huston-male-50").expect("the built-in model loads");
    let g = |n: &str| m.get(n);
    let z = |h: f64| Vector3::new(0.0, 0.0, h);
    // Body origins in R (reference posture; every body frame parallel to R).
    let mut origin = [Vector3::zeros(); 18];
    origin[1] = Vector3::zeros();
    origin[2] = z(zs[1]);
    origin[3] = z(zs[2]);
    origin[7] = z(zs[5]);
    origin[8] = z(zs[6]);
    for (side, (p, k)) in [("La", 4), ("Lb", 9)].into_iter().enumerate() {
        let y = if side == 0 { shoulder_y } else { -shoulder_y };
        origin[k] = Vector3::new(0.0, y, zs[4]);
        origin[k + 1] = origin[k] - z(g(&format!("{p}2L")));
        origin[k + 2] = origin[k] - z(g(&format!("{p}4L")));
    }
    for (side, (p, k)) in [("Lj", 15), ("Lk", 12)].into_iter().enumerate() {
        let y = if side == 0 { hip_y } else { -hip_y };
        origin[k] = Vector3::new(0.0, y, 0.0);
        origin[k + 1] = origin[k] - z(g(&format!("{p}3L")));
        origin[k + 2] = origin[k] - z(g(&format!("{p}5L")));
    }
    let mut bodies = Vec::with_capacity(17);
    for k in 1..=17 {
        let t = template.body(k).expect("17 bodies");
        let parts: Vec<MassProperties> = solids
            .iter()
            .filter(|s| s.body == k)
            .map(|s| s.properties)
            .collect();
        let labels: Vec<&str> = solids
            .iter()
            .filter(|s| s.body == k)
            .map(|s| s.label)
            .collect();
        let whole = MassProperties::combine(&parts)
            .map_err(|source| model_error(m, MeasurementRule::Combine { body: k, source }))?;
        bodies.push(Body {
            number: k,
            name: t.name.clone(),
            lower: t.lower,
            p_OjOk_J: if t.lower == 0 {
                origin[k]
            } else {
                origin[k] - origin[t.lower]
            },
            mass: whole.mass,
            p_OkGk_K: whole.mass_center - origin[k],
            I_Gk_K: whole.inertia_about_mass_center,
            source: Some(format!("Yeadon (1990) solids {}", labels.join(", "))),
            printed: vec![],
            joint: t.joint.clone(),
        });
    }
    // Landmarks.
    let lm = |name: &str, body: usize, p: Vector3<f64>, note: &str| Landmark {
        name: name.to_string(),
        body,
        p_OkP_K: p,
        note: Some(note.to_string()),
    };
    let mut landmarks = vec![lm(
        HEAD_TOP,
        8,
        z(zs[8] - zs[6]),
        "vertex: the top of Yeadon's semi-ellipsoid (Ls8)",
    )];
    for (side, (p, k)) in [("left", ("La", 6)), ("right", ("Lb", 11))] {
        landmarks.push(lm(
            &format!("{side}_fingertip"),
            k,
            z(-g(&format!("{p}7L"))),
            "fingernail level La7/Lb7 on the hand's axis",
        ));
    }
    let mut sole = 0.0f64;
    for (side, (p, k)) in [("right", ("Lk", 14)), ("left", ("Lj", 17))] {
        let heel = Stadium::from_perimeter_width(g(&format!("{p}6p")), g(&format!("{p}6d")))
            .map_err(|e| m.error(leak(format!("{p}6p")), MeasurementRule::Stadium(e)))?;
        let toe = Stadium::from_perimeter_width(g(&format!("{p}9p")), g(&format!("{p}9w")))
            .map_err(|e| m.error(leak(format!("{p}9p")), MeasurementRule::Stadium(e)))?;
        let heel_p = Vector3::new(g(&format!("{p}6L")), 0.0, -heel.width() / 2.0);
        sole = sole.min(origin[k].z + heel_p.z);
        landmarks.push(lm(
            &format!("{side}_heel"),
            k,
            heel_p,
            "underside of the heel stadium (Lj6/Lk6), the foot turned forward",
        ));
        landmarks.push(lm(
            &format!("{side}_toe"),
            k,
            Vector3::new(g(&format!("{p}9L")), 0.0, -toe.radius),
            "underside of the toenail level (Lj9/Lk9), the foot turned forward",
        ));
    }
    let name = given.name.clone().unwrap_or_else(|| "yeadon".to_string());
    let notes = [
        format!("Yeadon's 40 solids (39 stadium solids and a semi-ellipsoid) from {} measurements{}", super::measurements::NAMES.len(), m.file.as_ref().map(|f| format!(" in {f}")).unwrap_or_default()),
        format!("densities: the {} set of Yeadon (1990), as in the yeadon package 2.0.1{}", m.density, if given.mass.is_some() { format!(", times {scale:.6} to give the measured mass {:.3} kg", given.mass.unwrap_or_default()) } else { String::new() }),
        if m.symmetric { "left and right limb measurements averaged".to_string() } else { "left and right limbs as measured".to_string() },
        "bodies: pelvis s0, lumbar s1, chest s2-s4, neck s5, head s6-s7, upper arms a0-a1/b0-b1, forearms a2-a3/b2-b3, hands a4-a6/b4-b6, thighs j0-j2/k0-k2, shanks j3-j4/k3-k4, feet j5-j8/k5-k8".to_string(),
        "joints: lumbar Ls1, thoracic Ls2, lower neck Ls5, upper neck Ls6, shoulders at Ls4 and +-w(Ls4)/2, hips at Ls0 and +-w(Ls0)/4, the limb joints at their levels; O1 at the centre of Ls0".to_string(),
        "the feet are Yeadon's toes-down feet turned forward about the ankle (docs/measurements.md)".to_string(),
        "I about a stadium's width axis uses the section moment 4 t r^3 / 3 (Yeadon's printed formula and the yeadon package have 4 r t^3 / 3)".to_string(),
    ];
    let stature = zs[8] - sole;
    let info = ModelInfo {
        name: name.clone(),
        description: format!(
            "Yeadon (1990) geometric model of {name} ({} density set), {:.1} kg, vertex to heel {:.3} m",
            m.density,
            bodies.iter().map(|b| b.mass).sum::<f64>(),
            stature
        ),
        provenance: Provenance {
            source: Some(CITATION.to_string()),
            tables: Some("95 anthropometric measurements (Fig. 1); densities (Table 1 of the yeadon package's sets: Dempster, Chandler, Clauser)".to_string()),
            pages: None,
            notes: Some(notes.join("; ")),
        },
        errata: vec![],
        tolerance: None,
        landmarks,
        root: Default::default(),
    };
    let model = Model::new(info, bodies).map_err(|e| model_error(m, MeasurementRule::Model(e)))?;
    Ok(YeadonModel {
        model,
        solids,
        density_scale: scale,
    })
}

fn model_error(m: &Measurements, rule: MeasurementRule) -> MeasurementError {
    MeasurementError::new(rule).in_file(m.file.as_deref())
}
