//! Markers placed on a subject from a static trial, as OpenSim's scale tool's marker placer
//! does: the model is fitted to the trial frame by frame ([`super::solve`]), then each marker
//! is moved to where the trial shows it, in its body's frame, averaged over the frames it is
//! seen in: p_OkM_K = mean of S_0K^T (x − p_OOk).

use super::{solve, IkError, IkOptions, IkResult, MarkerSet};
use crate::kinematics::{update_positions, Data};
use crate::markers::Markers;
use crate::model::Model;
use nalgebra::Vector3;

/// The set with each marker seen in the static trial moved to its measured place on `model`
/// (markers not in the trial keep their positions), and the fit of the trial it came from.
pub fn place_markers(
    model: &Model,
    set: &MarkerSet,
    markers: &Markers,
    opts: &IkOptions,
) -> Result<(MarkerSet, IkResult), IkError> {
    let fit = solve(model, set, markers, opts)?;
    let a = opts.lab_axes.to_soma();
    let columns = set.match_labels(markers);
    let mut sums = vec![(Vector3::zeros(), 0usize); set.markers.len()];
    let mut data = Data::new(model);
    let first = (0..markers.positions.len())
        .find(|&f| (markers.time(f) - fit.motion.time_s[0]).abs() < 1e-9)
        .unwrap_or(0);
    for (i, (cfg, f)) in fit.motion.frames.iter().zip(&fit.frames).enumerate() {
        if f.error.is_none() || update_positions(model, cfg, &mut data).is_err() {
            continue;
        }
        let row = &markers.positions[first + i];
        for (m, (def, col)) in set.markers.iter().zip(&columns).enumerate() {
            let Some(x) = col.and_then(|c| row.get(c).copied().flatten()) else {
                continue;
            };
            let k = def.body - 1;
            sums[m].0 += data.S_0K[k].transpose() * (a * x - data.p_OOk_0[k]);
            sums[m].1 += 1;
        }
    }
    let mut placed = set.clone();
    for (def, (s, n)) in placed.markers.iter_mut().zip(sums) {
        if n > 0 {
            def.p_OkM_K = s / n as f64;
            def.note = Some(format!(
                "placed from the static trial {} ({n} frames)",
                markers.file
            ));
        }
    }
    Ok((placed, fit))
}
