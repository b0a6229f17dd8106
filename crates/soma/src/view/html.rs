//! The viewer page: one self-contained HTML file (inline CSS and JavaScript, no network, no
//! external fonts) that draws a [`Scene`] on a 2D canvas: each body's ellipsoid of equal
//! inertia as a shaded ellipse (its exact outline under the view), drawn far to near, or a stick
//! figure; a ground grid; play, pause, a time slider, speed, style, camera orbit (drag) and
//! zoom (wheel).
//!
//! The scene is embedded as JSON (lengths in m, in R: X forward, Y left, Z up; rotations
//! row-major). Once the first frame is drawn the page sets `document.title` to
//! [`READY_TITLE`]; on a script error to `soma view: error: <message>`.

use super::raster::ViewDirection;
use super::{view_scene, Scene, Style, ViewError};
use crate::model::Model;
use crate::motion::Motion;
use serde::Serialize;

/// The page's title once the first frame is drawn.
pub const READY_TITLE: &str = "soma view: ready";

/// The page's title prefix after a script error.
pub const ERROR_TITLE: &str = "soma view: error: ";

const TEMPLATE: &str = include_str!("page.html");
const DATA_MARK: &str = "/*SOMA_DATA*/";

/// Options of the page.
#[derive(Debug, Clone, PartialEq)]
pub struct HtmlOptions {
    /// How the segments are drawn at first (the page can switch).
    pub style: Style,
    /// The first view (the page can orbit).
    pub view: ViewDirection,
    /// The time shown at first, s (default: the first sample).
    pub time_s: Option<f64>,
}

impl Default for HtmlOptions {
    fn default() -> Self {
        HtmlOptions {
            style: Style::Ellipsoids,
            view: ViewDirection::Iso,
            time_s: None,
        }
    }
}

/// The colour of a body, sRGB: the left side a little darker than the right, the trunk and
/// head between. All are warm (red well above blue), which the tests use to find the body.
pub fn body_rgb(name: &str) -> [u8; 3] {
    let n = name.to_ascii_lowercase();
    if n.contains("left") {
        [196, 128, 100]
    } else if n.contains("right") {
        [228, 172, 132]
    } else {
        [214, 152, 116]
    }
}

#[derive(Serialize)]
struct PageBody {
    n: usize,
    name: String,
    a: [f64; 3],
    rgb: [u8; 3],
}

#[derive(Serialize)]
struct PageData {
    model: String,
    source: String,
    style: &'static str,
    view: &'static str,
    start_frame: usize,
    bounds: [[f64; 3]; 2],
    ground_z: f64,
    bodies: Vec<PageBody>,
    /// The body each stick belongs to (for its colour).
    stick_body: Vec<usize>,
    t: Vec<f64>,
    /// Per frame: the centres, 3 per body.
    c: Vec<Vec<f64>>,
    /// Per frame: the ellipsoid axes in R, 9 per body, row-major.
    r: Vec<Vec<f64>>,
    /// Per frame: the joint points, 3 per body.
    o: Vec<Vec<f64>>,
    /// Per frame: the sticks, 6 per stick.
    s: Vec<Vec<f64>>,
}

/// Round to 0.01 mm (lengths) or 1e-5 (direction cosines): the page needs no more, and the
/// file stays small.
fn r5(x: f64) -> f64 {
    let v = (x * 1e5).round() / 1e5;
    v + 0.0
}

/// The page for a scene.
pub fn scene_html(scene: &Scene, options: &HtmlOptions) -> Result<String, ViewError> {
    let start_frame = match options.time_s {
        None => 0,
        Some(t) => super::raster::check_time(scene, t)?,
    };
    let (lo, hi) = scene.bounds();
    let data = PageData {
        model: scene.model.clone(),
        source: scene.source.clone(),
        style: options.style.name(),
        view: options.view.name(),
        start_frame,
        bounds: [
            [r5(lo.x), r5(lo.y), r5(lo.z)],
            [r5(hi.x), r5(hi.y), r5(hi.z)],
        ],
        ground_z: r5(scene.ground_z),
        bodies: scene
            .bodies
            .iter()
            .map(|b| PageBody {
                n: b.number,
                name: b.name.clone(),
                a: b.ellipsoid.semi_axes.map(r5),
                rgb: body_rgb(&b.name),
            })
            .collect(),
        stick_body: scene.stick_bodies.clone(),
        t: scene.frames.iter().map(|f| f.time_s).collect(),
        c: scene
            .frames
            .iter()
            .map(|f| {
                f.centres
                    .iter()
                    .flat_map(|v| v.iter().map(|x| r5(*x)))
                    .collect()
            })
            .collect(),
        r: scene
            .frames
            .iter()
            .map(|f| {
                f.orientations
                    .iter()
                    .flat_map(|m| {
                        let mut row = Vec::with_capacity(9);
                        for i in 0..3 {
                            for j in 0..3 {
                                row.push(r5(m[(i, j)]));
                            }
                        }
                        row
                    })
                    .collect()
            })
            .collect(),
        o: scene
            .frames
            .iter()
            .map(|f| {
                f.joints
                    .iter()
                    .flat_map(|v| v.iter().map(|x| r5(*x)))
                    .collect()
            })
            .collect(),
        s: scene
            .frames
            .iter()
            .map(|f| {
                f.sticks
                    .iter()
                    .flat_map(|s| s.iter().flat_map(|v| v.iter().map(|x| r5(*x))))
                    .collect()
            })
            .collect(),
    };
    let json = serde_json::to_string(&data).map_err(|e| ViewError::Plot(e.to_string()))?;
    // Inside <script>, "<" could close the element: JSON allows it escaped.
    let json = json.replace('<', "\\u003c");
    Ok(TEMPLATE.replacen(DATA_MARK, &json, 1))
}

/// The viewer page of a motion of a model (a pose is a motion of one frame).
pub fn view_html(
    model: &Model,
    motion: &Motion,
    options: &HtmlOptions,
) -> Result<String, ViewError> {
    let scene = view_scene(model, motion)?;
    scene_html(&scene, options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::kinematics::Configuration;

    #[test]
    fn the_page_is_self_contained_and_holds_the_data() {
        let m = load_builtin("huston-male-50").unwrap();
        let motion = Motion {
            source: "a </script> test".into(),
            time_s: vec![0.0],
            frames: vec![Configuration::reference(&m)],
        };
        let page = view_html(&m, &motion, &HtmlOptions::default()).unwrap();
        assert!(!page.contains(DATA_MARK));
        for bad in ["http://", "https://", "src=\"//", "@import", "url("] {
            assert!(!page.contains(bad), "the page refers to {bad}");
        }
        assert!(!page.contains("a </script> test"));
        assert!(page.contains("a \\u003c/script> test"));
        assert!(page.contains("\"model\":\"huston-male-50\""));
        assert!(page.contains("upper left arm"));
        assert!(page.contains(READY_TITLE));
        assert!(page.contains(ERROR_TITLE.trim_end()));
        // The data parse back, with the scene's numbers.
        let start = page.find("id=\"soma-data\">").unwrap() + "id=\"soma-data\">".len();
        let end = start + page[start..].find("</script>").unwrap();
        let v: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
        let scene = Scene::new(&m, &motion);
        let c = v["c"][0].as_array().unwrap();
        assert_eq!(c.len(), 3 * m.len());
        let z8 = c[3 * 7 + 2].as_f64().unwrap();
        assert!((z8 - scene.frames[0].centres[7].z).abs() < 1e-5);
        assert_eq!(v["stick_body"].as_array().unwrap().len(), 21);
        assert!(matches!(
            view_html(
                &m,
                &motion,
                &HtmlOptions {
                    time_s: Some(2.0),
                    ..HtmlOptions::default()
                }
            ),
            Err(ViewError::TimeOutOfRange { .. })
        ));
    }
}
