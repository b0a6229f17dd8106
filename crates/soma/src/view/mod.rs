//! Pictures of the body: a self-contained HTML page that shows a motion in 3D (`html`), a
//! PNG snapshot drawn in Rust (`raster`), plots of a results folder (`plot`, and the
//! folder's own plots, [`ResultPlots`]), drawn by the generic SVG charting of `chart`. The
//! pictures of the body are built on a
//! [`Motion`] of a [`Model`] (a pose is a motion of one frame), through its [`Scene`]: each
//! body's ellipsoid of equal inertia and the sticks of a stick figure at each frame.

mod chart;
mod glyph_backend;
mod html;
mod plot;
mod raster;
mod result_plots;
mod scene;
mod style;

pub use chart::{draw_panels, render, time_range, Panel, PANEL_HEIGHT, PLOT_WIDTH};
pub use glyph_backend::GlyphBackend;
pub use plot::{plot_png, plot_svg, unit_of, Quantity, QUANTITIES};

pub use html::{view_html, HtmlOptions, ERROR_TITLE, READY_TITLE};
pub use raster::{view_png, PngOptions};
pub use result_plots::ResultPlots;
pub use scene::{equal_inertia_ellipsoid, Ellipsoid, Frame, Scene, SceneBody, MIN_SEMI_AXIS_M};
pub use style::ViewDirection;

use crate::model::Model;
use crate::motion::Motion;
use crate::results::ReadError;
use std::path::PathBuf;
use thiserror::Error;

/// How the segments are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Each body's ellipsoid of equal inertia (with thin sticks between the joints).
    #[default]
    Ellipsoids,
    /// A stick figure: joint to joint, with a dot at each joint.
    Sticks,
}

impl Style {
    /// The style's name: `ellipsoids` or `sticks`.
    pub fn name(self) -> &'static str {
        match self {
            Style::Ellipsoids => "ellipsoids",
            Style::Sticks => "sticks",
        }
    }
}

/// Why a picture or plot cannot be made: the file, the line or column, and the rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ViewError {
    /// The motion does not fit the model.
    #[error("{source_name}: {message}")]
    Motion {
        /// Where the motion came from.
        source_name: String,
        /// Why.
        message: String,
    },
    /// A results folder that cannot be read, or lacks what a plot needs.
    #[error(transparent)]
    Results(#[from] ReadError),
    /// A requested time outside the motion.
    #[error("time {time} s is outside the motion ({start} s to {end} s)")]
    TimeOutOfRange {
        /// The time asked for, s.
        time: f64,
        /// The first sample's time, s.
        start: f64,
        /// The last sample's time, s.
        end: f64,
    },
    /// A bad option (an image size of zero, a non-finite value).
    #[error("{0}")]
    Option(String),
    /// A column asked for by name that no file of the folder has.
    #[error("{}: no column '{column}' in {files} (see their header lines)", .dir.display())]
    UnknownColumn {
        /// The folder.
        dir: PathBuf,
        /// The column.
        column: String,
        /// The files searched.
        files: String,
    },
    /// A plot could not be drawn or encoded.
    #[error("cannot draw the plot: {0}")]
    Plot(String),
    /// The image could not be encoded.
    #[error("cannot encode the PNG: {0}")]
    Encode(String),
}

/// The scene of a motion, after checking that the motion fits the model.
pub fn view_scene(model: &Model, motion: &Motion) -> Result<Scene, ViewError> {
    motion.validate(model).map_err(|e| ViewError::Motion {
        source_name: motion.source.clone(),
        message: e.to_string(),
    })?;
    Ok(Scene::new(model, motion))
}
