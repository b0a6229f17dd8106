//! `soma.load_motion` and `soma.inverse_dynamics_of_motion`: motions imported from other tools'
//! files (OpenSim `.mot`/`.sto`, BVH) and the inverse dynamics over them, as numpy arrays and
//! pandas DataFrames.

use crate::errors::{error, located, plain, Class, Where};
use crate::model::PyModel;
use crate::simulate::{import_pandas, table_frame};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use soma::inverse_motion::{
    inverse_dynamics_of_motion as inverse_of_motion, InverseMotion, InverseSettings,
    DEFAULT_CUTOFF_HZ,
};
use soma::io::import::{
    load_motion as import_motion, BvhAxes, ImportError, ImportOptions, MotionFormat,
};
use soma::io::scenario::load_scenario;
use soma::model::{coordinate_names, moment_names};
use std::path::PathBuf;
use std::sync::Arc;

/// The MotionError of an import error, with its file and line.
fn import_error(e: ImportError) -> PyErr {
    let at = Where {
        file: Some(e.file.clone()),
        line: e.line,
        key: None,
    };
    error(Class::Motion, e.to_string(), at)
}

/// A (rows, width) array of rows of equal length.
fn stack<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    width: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut data = Vec::with_capacity(rows.len() * width);
    for r in rows {
        if r.len() != width {
            return Err(plain(
                Class::Motion,
                format!("a row of {} values, {width} expected", r.len()),
            ));
        }
        data.extend_from_slice(r);
    }
    PyArray1::from_vec(py, data).reshape([rows.len(), width])
}

/// A motion: postures of one model at increasing times, imported from a motion file
/// (`soma.load_motion`). `time` (n,) in s; `q` (n, nq): the position of O1 in R (m) and each
/// body's Bryant angles relative to its lower body (rad), by `coordinate_names`.
#[pyclass(name = "Motion", module = "soma", frozen)]
pub struct PyMotion {
    motion: soma::motion::Motion,
    model: Arc<soma::Model>,
}

impl PyMotion {
    /// q of every frame, or the MotionError of the first frame without Bryant angles.
    fn rows(&self) -> PyResult<Vec<Vec<f64>>> {
        let m = &self.motion;
        m.time_s
            .iter()
            .zip(&m.frames)
            .map(|(t, c)| {
                c.coordinates()
                    .map_err(|e| plain(Class::Motion, format!("{}: at t = {t} s: {e}", m.source)))
            })
            .collect()
    }
}

#[pymethods]
impl PyMotion {
    /// Where the motion came from (the file and its format), for reports.
    #[getter]
    fn source(&self) -> String {
        self.motion.source.clone()
    }
    /// The sample times, s, shape (n,).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.motion.time_s)
    }
    /// The coordinates at each sample, shape (n, nq): O1 in R (m), Bryant angles (rad).
    /// MotionError for a posture at the Bryant singularity (cos β = 0).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        stack(py, &self.rows()?, self.model.layout().dof())
    }
    /// The names of q's columns: `root.x`, ..., `<joint>.alpha`, `.beta`, `.gamma`.
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        coordinate_names(&self.model)
    }
    /// The model the motion was imported for.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            inner: self.model.clone(),
        }
    }
    /// The number of samples.
    fn __len__(&self) -> usize {
        self.motion.time_s.len()
    }
    /// A DataFrame of `time_s` and the coordinates (columns `coordinate_names`, m and rad).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = import_pandas(py)?;
        let rows = self.rows()?;
        let mut names = vec!["time_s".to_string()];
        names.extend(coordinate_names(&self.model));
        let mut columns = vec![self.motion.time_s.clone()];
        for j in 0..names.len() - 1 {
            columns.push(rows.iter().map(|r| r[j]).collect());
        }
        table_frame(py, &pd, &names, &columns)
    }
    fn __repr__(&self) -> String {
        format!(
            "<soma.Motion {}: {} samples, model {}>",
            self.motion.source,
            self.motion.time_s.len(),
            self.model.name()
        )
    }
}

/// Import a motion file for a model: OpenSim `.mot` / `.sto` or Biovision `.bvh`
/// (docs/motion-import.md), as `soma import` and `soma inverse --motion` read it.
///
/// `mapping` is a mapping file (TOML): a `.mot` coordinate mapping or a BVH skeleton mapping
/// (default: soma's own columns or OpenSim's full-body names; the CMU skeleton). `model`
/// (default: the default built-in, huston-male-50). `format` is `"mot"` or `"bvh"` (default:
/// from the file name). BVH only: `scale` in metres per file unit (0.01 for cm), and the
/// file's `bvh_up` and `bvh_forward` axes (`x`, `y`, `z`, `-x`, `-y`, `-z`). Raises
/// MotionError (with `file` and `line`) for a file that cannot be imported.
#[pyfunction]
#[pyo3(signature = (path, mapping=None, model=None, format=None, scale=1.0, bvh_up="y", bvh_forward="z"))]
#[allow(clippy::too_many_arguments)]
pub fn load_motion(
    py: Python<'_>,
    path: PathBuf,
    mapping: Option<PathBuf>,
    model: Option<PyRef<'_, PyModel>>,
    format: Option<&str>,
    scale: f64,
    bvh_up: &str,
    bvh_forward: &str,
) -> PyResult<PyMotion> {
    let model = match model {
        Some(m) => m.inner.clone(),
        None => crate::model::named(soma::io::model_file::DEFAULT_MODEL)?.inner,
    };
    let bvh_axes = BvhAxes::parse(bvh_up, bvh_forward).ok_or_else(|| {
        plain(
            Class::Motion,
            format!("bvh_up {bvh_up} bvh_forward {bvh_forward}: each must be one of x, y, z, -x, -y, -z, and they must be different axes"),
        )
    })?;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(plain(
            Class::Motion,
            format!("scale {scale}: must be a positive number of metres per file unit"),
        ));
    }
    let format = match format {
        None => None,
        Some("mot") | Some("sto") => Some(MotionFormat::Storage),
        Some("bvh") => Some(MotionFormat::Bvh),
        Some(f) => {
            return Err(plain(
                Class::Motion,
                format!(
                    "format {f}: must be 'mot' (.mot, .sto) or 'bvh', or None (from the file name)"
                ),
            ))
        }
    };
    let options = ImportOptions {
        format,
        mapping,
        scale,
        bvh_axes,
        ..ImportOptions::default()
    };
    let m = model.clone();
    let motion = py
        .detach(|| import_motion(&m, &path, &options))
        .map_err(import_error)?;
    Ok(PyMotion { motion, model })
}

/// The inverse dynamics of every sample of a motion (`soma.inverse_dynamics_of_motion`):
/// `time` (n,), s; `q` (n, nq), the filtered coordinates (m, rad, unwrapped); `y` (n, nv) and
/// `ydot` (n, nv), their speeds and rates (m/s, rad/s; m/s^2, rad/s^2); `tau` (n, nv), the
/// generalized forces: `tau[:, 0:3]` the residual force on B1 at O1 and `tau[:, 3:6]` the
/// residual moment (R components, N and N m), then the moment of each lower body on its body
/// at their joint, in the lower body's frame (N m). `joint_moment_names` names tau's columns.
#[pyclass(name = "InverseMotion", module = "soma", frozen)]
pub struct PyInverseMotion {
    inner: InverseMotion,
    names: Vec<String>,
    cutoff_hz: Option<f64>,
}

#[pymethods]
impl PyInverseMotion {
    /// The sample times, s, shape (n,).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.time_s)
    }
    /// The filtered coordinates, shape (n, nq), m and rad.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        stack(py, &self.inner.q, self.names.len())
    }
    /// The speeds y, shape (n, nv), m/s and rad/s (Huston Table 11.5).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        stack(py, &self.inner.y, self.names.len())
    }
    /// Their rates, shape (n, nv), m/s^2 and rad/s^2.
    #[getter]
    fn ydot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        stack(py, &self.inner.ydot, self.names.len())
    }
    /// The generalized forces, shape (n, nv), N and N m (see the class).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        stack(py, &self.inner.tau, self.names.len())
    }
    /// The joint moments, the same as `tau`.
    #[getter]
    fn joint_moments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.tau(py)
    }
    /// The names of tau's columns (those of `soma inverse --motion -o FILE`'s CSV):
    /// `root.fx_N`, ..., `<joint>.mx_Nm`, ...
    #[getter]
    fn joint_moment_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// The mean sampling rate, Hz.
    #[getter]
    fn sample_hz(&self) -> f64 {
        self.inner.sample_hz
    }
    /// The low-pass cut-off used, Hz (None: not filtered).
    #[getter]
    fn cutoff_hz(&self) -> Option<f64> {
        self.cutoff_hz
    }
    /// The largest norm of each triple of tau and its time, `(peak, t s)`: index 0 the root
    /// residual force (N), index k the moment at body k's joint (N m; k = 1: the root residual
    /// moment).
    fn peaks(&self) -> Vec<(f64, f64)> {
        self.inner.peaks()
    }
    /// A DataFrame of `time_s` and the joint moments, the columns of the CLI's CSV.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = import_pandas(py)?;
        let mut names = vec!["time_s".to_string()];
        names.extend(self.names.iter().cloned());
        let mut columns = vec![self.inner.time_s.clone()];
        for j in 0..self.names.len() {
            columns.push(self.inner.tau.iter().map(|r| r[j]).collect());
        }
        table_frame(py, &pd, &names, &columns)
    }
    fn __len__(&self) -> usize {
        self.inner.time_s.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "<soma.InverseMotion: {} samples at {:.3} Hz>",
            self.inner.time_s.len(),
            self.inner.sample_hz
        )
    }
}

/// Inverse dynamics over a motion, as `soma inverse MODEL --motion FILE` computes it: each
/// signal (O1's position, each joint's quaternion) low-pass filtered by the zero-lag 4th-order
/// Butterworth filter at `cutoff_hz` (default 6 Hz; `filter=False`: the raw samples),
/// differentiated, then the recursive Newton-Euler algorithm at every sample under gravity
/// (and, with `loads_from`, a scenario's gravity and timed external loads, as `--loads-from`).
/// Returns an `InverseMotion`. MotionError for a motion the model cannot follow or too short
/// (< 3 samples), non-uniform sampling with a filter, or a bad `loads_from` scenario
/// (ScenarioError).
#[pyfunction]
#[pyo3(signature = (model, motion, cutoff_hz=None, filter=true, loads_from=None))]
pub fn inverse_dynamics_of_motion(
    py: Python<'_>,
    model: PyRef<'_, PyModel>,
    motion: PyRef<'_, PyMotion>,
    cutoff_hz: Option<f64>,
    filter: bool,
    loads_from: Option<&str>,
) -> PyResult<PyInverseMotion> {
    if let (Some(c), false) = (cutoff_hz, filter) {
        return Err(plain(
            Class::Motion,
            format!("cutoff_hz {c} and filter=False: give one or the other"),
        ));
    }
    let cutoff = filter.then(|| cutoff_hz.unwrap_or(DEFAULT_CUTOFF_HZ));
    let m = model.inner.clone();
    let settings = match loads_from {
        None => InverseSettings {
            cutoff_hz: cutoff,
            ..InverseSettings::default()
        },
        Some(sc) => load_scenario(sc)
            .map_err(|e| located(Class::Scenario, &e))?
            .inverse_settings(&m, cutoff)
            .map_err(|e| plain(Class::Motion, format!("loads_from {sc}: {e}")))?,
    };
    let mo = &motion.motion;
    let source = mo.source.clone();
    let inner = py
        .detach(|| inverse_of_motion(&m, mo, &settings))
        .map_err(|e| plain(Class::Motion, format!("{source}: {e}")))?;
    let joints: Vec<String> = m.bodies().iter().map(|b| b.joint.clone()).collect();
    Ok(PyInverseMotion {
        inner,
        names: moment_names(&joints),
        cutoff_hz: settings.cutoff_hz,
    })
}
