//! What the HTML page and the PNG snapshot share: the view directions and the body colours.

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
