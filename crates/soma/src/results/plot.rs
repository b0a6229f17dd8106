//! The plots of a results folder are drawn by a renderer the caller gives
//! ([`super::OutputFolder::finish`]): the results module keeps the series ([`Plots`]) and the
//! summary, and knows no drawing library (the renderer of soma's plots is
//! `crate::view::ResultPlots`).

use super::envelope::Plots;
use super::summary::Summary;

/// A plot that could not be drawn: its file and the drawing library's message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotFailure {
    /// The plot's file name, relative to the folder, e.g. `energy.svg`.
    pub file: &'static str,
    /// What went wrong.
    pub message: String,
}

/// Draws the plot files of a finished run from its series and its summary.
pub trait PlotRenderer {
    /// The plot files, (file name relative to the folder, e.g. `energy.svg`, its contents),
    /// in the order they are written.
    fn render(
        &self,
        plots: &Plots,
        summary: &Summary,
    ) -> Result<Vec<(&'static str, String)>, PlotFailure>;
}

/// A renderer that draws nothing: a folder without its plot files (they are still listed in
/// the summary's `files`).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPlots;

impl PlotRenderer for NoPlots {
    fn render(&self, _: &Plots, _: &Summary) -> Result<Vec<(&'static str, String)>, PlotFailure> {
        Ok(Vec::new())
    }
}
