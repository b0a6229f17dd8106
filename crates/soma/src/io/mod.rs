//! Model files, motion files, exporters and importers.
//!
//! - [`export`]: a model to URDF, MJCF (MuJoCo), OpenSim 4.x `.osim` and biorbd `.bioMod`
//!   (docs/export.md).
//! - [`import`]: motions from OpenSim `.mot`/`.sto`, BVH and C3D markers
//!   (docs/motion-import.md).

pub mod export;
pub mod import;
