//! The files of a results folder, each written through `NAME.partial` and renamed when
//! complete ([`crate::io::atomic`]), so that a folder never holds half a file under its name.

use super::error::OutputError;
use crate::io::atomic::Stream;
use std::path::Path;

/// Start the streamed file `dir/name`, written to `dir/name.partial` until committed.
pub(crate) fn open(dir: &Path, name: &str) -> Result<Stream, OutputError> {
    Ok(Stream::create(
        dir.join(name),
        dir.join(format!("{name}.partial")),
    )?)
}

/// Write `bytes` to `dir/name` through `dir/name.partial`, synced, then renamed.
pub(crate) fn write_whole(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
    let mut s = open(dir, name)?;
    s.write(bytes)?;
    Ok(s.commit()?)
}
