//! `soma export MODEL --to urdf|mjcf|osim|biomod [-o FILE]`: the model as a file of another
//! tool (docs/export.md). The text comes from `soma::io::export`; this module only writes it,
//! to stdout or atomically to a file.

use crate::CliError;
use soma::io::atomic::{write_atomic_in_existing_folder, AtomicError};
use soma::io::export::{export, Format};
use std::path::Path;

/// A format name for the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ExportFormat {
    /// URDF (Z up; each spherical joint as three revolute joints; the loader adds the free root)
    Urdf,
    /// MuJoCo MJCF (Z up; ball joints and a freejoint root)
    Mjcf,
    /// OpenSim 4.x .osim (Y up; BallJoints and a FreeJoint root)
    Osim,
    /// biorbd .bioMod (Z up; rotations xyz, root translations xyz)
    Biomod,
}

impl From<ExportFormat> for Format {
    fn from(f: ExportFormat) -> Format {
        match f {
            ExportFormat::Urdf => Format::Urdf,
            ExportFormat::Mjcf => Format::Mjcf,
            ExportFormat::Osim => Format::Osim,
            ExportFormat::Biomod => Format::Biomod,
        }
    }
}

/// Run `soma export`: the file's text for stdout, or an empty string once it is written to
/// `out`.
pub fn run(model: &str, to: ExportFormat, out: Option<&str>) -> Result<String, CliError> {
    let m = crate::resolve_model(model)?;
    let text = export(&m, to.into());
    match out {
        None => Ok(text),
        Some(path) => {
            write_atomically(Path::new(path), text.as_bytes())?;
            Ok(String::new())
        }
    }
}

/// Write `bytes` to `path` through a temporary file in the same directory, renamed over `path`
/// only once it is complete (`soma::io::atomic`): a failure leaves any existing file as it was
/// and no partial file. The directory must exist.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    write_atomic_in_existing_folder(path, bytes).map_err(|e| {
        let shown = path.display();
        CliError(match e {
            AtomicError::NotAFileName { .. } => format!("{shown}: not a file name"),
            AtomicError::NotAFolder { folder, .. } => format!(
                "{shown}: cannot write: {} is not a directory",
                folder.display()
            ),
            AtomicError::NoFolder { folder, .. } => format!(
                "{shown}: cannot write: the directory {} does not exist",
                folder.display()
            ),
            AtomicError::IsAFolder { .. } => format!("{shown}: cannot write: it is a directory"),
            AtomicError::Io { source, .. } => format!("{shown}: cannot write: {source}"),
        })
    })
}
