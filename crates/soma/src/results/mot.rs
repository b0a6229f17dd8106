//! `trajectory.mot`, the OpenSim motion (Storage) file of the trajectory: its body is
//! streamed during the run, and its header, which needs the row count, is joined at the end.

use super::error::{io_err, OutputError};
use super::files::open;
use super::summary::RunInfo;
use crate::io::atomic::Stream;
use std::fs::{self, File};
use std::path::Path;

/// Write the .mot header (now that nRows is known; `sequences` the line of the angle
/// sequences) and the streamed body into `trajectory.mot.partial`, sync, rename, and remove
/// the body.
pub(crate) fn assemble_mot(
    dir: &Path,
    body: Stream,
    info: &RunInfo,
    rows: u64,
    columns: usize,
    sequences: &str,
) -> Result<(), OutputError> {
    let body_path = body.close()?;
    let mut out = open(dir, "trajectory.mot")?;
    let name = if info.scenario.is_empty() {
        "soma"
    } else {
        info.scenario.as_str()
    };
    let header = format!(
        "{name}\nversion=1\nnRows={rows}\nnColumns={columns}\ninDegrees=yes\n{sequences}\
         Coordinates of soma model '{}': root_tx root_ty root_tz is the position of the root \
         (origin of body 1) in m, in OpenSim's axes (X forward, Y up, Z right; from soma's X \
         forward, Y left, Z up: (x, y, z) -> (x, z, -y)); <joint>_alpha _beta _gamma are the \
         angles (deg) of each body relative to its lower body about its X, Y, Z axes, taken in \
         the joint's sequence (soma_angle_sequences: xyz, Huston's Bryant angles as in \
         trajectory.csv; yxz, flexion first), unwrapped.\nendheader\n",
        info.model
    );
    out.write(header.as_bytes())?;
    let mut src = File::open(&body_path).map_err(|e| io_err(&body_path, "open", e))?;
    out.copy_from(&mut src)?;
    drop(src);
    out.commit()?;
    fs::remove_file(&body_path).map_err(|e| io_err(&body_path, "remove", e))
}
