//! Model files, motion files, exporters and importers.
//!
//! - [`export`]: a model to URDF, MJCF (MuJoCo), OpenSim 4.x `.osim` and biorbd `.bioMod`
//!   (docs/export.md).
//! - [`read`]: reading a user's file (regular files only, with a size cap) and the rule that
//!   resolves a built-in or file name (`builtin:NAME`).
//! - [`import`]: motions from OpenSim `.mot`/`.sto`, BVH and C3D markers
//!   (docs/motion-import.md).

pub mod export;
pub mod import;
pub mod read;
