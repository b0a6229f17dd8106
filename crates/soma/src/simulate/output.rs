//! The output folder of a simulation: the trajectory (CSV and OpenSim .mot), joint moments,
//! contact forces, energy, momentum, a summary (JSON and text) and SVG plots.
//!
//! Rows are streamed to disk as the samples arrive, so memory stays flat as the duration grows:
//! only the running statistics of the summary and a min/max envelope of each plotted series
//! (at most [`PLOT_POINTS`] points per series) are kept.
//!
//! Every file is written completely or not at all. While a run goes on, rows go to
//! `<name>.partial` files in the folder; [`OutputFolder::finish`] flushes, syncs and renames each
//! to its final name, and writes the plots and summaries through a temporary file and a rename
//! too (`summary.json` last, so its presence means the folder is complete). A run that fails
//! (a write error such as a full disk, or an [`OutputFolder`] dropped without `finish`) removes
//! its `.partial` files; a process killed outright leaves only `.partial` files, never a
//! truncated final file, and the next run into the folder removes them.
//!
//! One run writes into a folder at a time: [`OutputFolder::create`] takes an exclusive lock on
//! the folder's [`LOCK_FILE`] (an advisory `flock`, released by the system however the process
//! ends) holding the run's process id, and a second run into the locked folder is refused with
//! [`OutputError::Locked`], naming the folder and the other run's process id. The lock file is
//! removed when the run ends.
//!
//! The output is reproducible: numbers are formatted with a fixed format (`{:.9e}`, times
//! `{:.9}`), nothing holds a timestamp or a host name, and the same samples give byte-identical
//! files.
//!
//! Units (SI, in every column name): `_s`, `_m`, `_deg` (Bryant angles), `_mps`, `_radps`, `_N`,
//! `_Nm`, `_J`, `_kgmps` (kg m/s), `_kgm2ps` (kg m^2/s). Coordinates and speeds are those of
//! Huston Tables 11.2 and 11.5 (see [`crate::kinematics`]); joint moments are in each lower
//! body's frame, the root force and the pelvis (body 1) moment in R (see [`crate::dynamics`]).

#![allow(non_snake_case)]

use super::record::{Recorder, Sample};
use crate::model::Model;
use crate::model::{coordinate_names, moment_names, mot_names, speed_names, to_opensim};
use nalgebra::Vector3;
use plotters::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The lock file of a folder being written ([`OutputFolder::create`]); it holds the writing
/// process's id and is removed when the run ends.
pub const LOCK_FILE: &str = ".soma-simulate.lock";

/// The bytes of one number in the streamed files, with its separator, for estimates
/// ([`crate::simulate::work`]): `-1.234567890e-1,` (a sign, ten digits, the point, the
/// exponent's letter, sign and digit, the separator) is 16; times are shorter, exponents of two
/// digits longer.
pub const BYTES_PER_NUMBER: f64 = 16.0;

/// The bytes of one number written with `digits` significant digits
/// ([`OutputFolder::set_digits`]; None: the default format, [`BYTES_PER_NUMBER`]):
/// `-1.2345678901234567e-1,` is a sign, the digits, the point, the exponent's letter, sign and
/// digit, and the separator, `digits` + 6 (+1 for exponents of two digits).
pub fn bytes_per_number(digits: Option<usize>) -> f64 {
    match digits {
        None => BYTES_PER_NUMBER,
        Some(d) => d as f64 + 7.0,
    }
}

/// The numbers in one row of all the streamed files together, the times included, for a model
/// of `bodies` bodies (3N+3 = n coordinates) and `contacts` contact spheres:
/// `trajectory.csv` 1 + 2n, `trajectory.mot` 1 + n, `joint_moments.csv` 1 + 2n,
/// `contacts.csv` 1 + 7 per contact + 3, `energy.csv` 10, `momentum.csv` 11. It follows the
/// headers [`OutputFolder::create`] writes (a test compares it with a run's files).
pub fn numbers_per_row(bodies: usize, contacts: usize) -> usize {
    let n = 3 * bodies + 3;
    (1 + 2 * n) + (1 + n) + (1 + 2 * n) + (1 + 7 * contacts + 3) + 10 + 11
}

/// At most this many points are kept (and drawn) per plotted series.
pub const PLOT_POINTS: usize = 2000;

/// The format of the folder, written into `summary.json` as `format`.
pub const FORMAT: &str = "soma-simulation-output 1";

/// Relative energy drift is (E - E0) / max(|E0|, this), J: a floor for runs whose initial
/// energy is (near) zero, e.g. a body at rest in zero gravity.
pub const DRIFT_FLOOR_J: f64 = 1.0;

/// The files of a finished folder and what each holds, in the order they are listed.
pub const FILES: [(&str, &str); 13] = [
    (
        "trajectory.csv",
        "time; coordinates q (root position m, Bryant angles deg); speeds y (m/s, rad/s)",
    ),
    (
        "trajectory.mot",
        "OpenSim motion (Storage) file of q: root position in OpenSim's Y-up axes, angles in deg",
    ),
    (
        "joint_moments.csv",
        "total joint moments and the drivers' part, per joint component (N, N m)",
    ),
    (
        "contacts.csv",
        "per contact: force of the ground x y z (N), contact point x y z (m), depth (m); total force",
    ),
    (
        "energy.csv",
        "kinetic, potential, elastic and total energy (J), relative drift of the total, energy in the contacts and the limits, work dissipated (J), relative energy balance",
    ),
    (
        "momentum.csv",
        "mass centre (m), linear momentum (kg m/s), angular momentum about the mass centre and its magnitude (kg m^2/s)",
    ),
    ("energy.svg", "plot: energies and energy drift vs time"),
    (
        "momentum.svg",
        "plot: |H| and the linear momentum components vs time",
    ),
    (
        "contacts.svg",
        "plot: vertical ground force per contact and in total vs time",
    ),
    (
        "joint_moments.svg",
        "plot: the largest joint-moment magnitudes vs time",
    ),
    (
        "mass_center.svg",
        "plot: mass-centre height and horizontal position vs time",
    ),
    ("summary.txt", "this summary, as text"),
    ("summary.json", "this summary, as JSON"),
];

/// What a run is, for the summary. Written into `summary.json` as `run`.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RunInfo {
    /// The scenario's name, e.g. `fall`.
    pub scenario: String,
    /// The model's name, e.g. `huston-male-50`.
    pub model: String,
    /// Where the model came from: `builtin:NAME` or the model file's absolute path
    /// ([`crate::io::model_file::ModelSource`]).
    pub model_source: String,
    /// The content hash of the model's text, `fnv1a64:` and 16 hex digits
    /// ([`crate::io::model_file::content_hash`]).
    pub model_hash: String,
    /// Free text: what the run shows.
    pub description: String,
    /// Gravity g in R, m/s^2.
    #[serde(rename = "gravity_mps2")]
    pub gravity: Vector3<f64>,
    /// The integrator and its settings, e.g. `dopri5 rtol=1e-9 atol=1e-12`.
    pub integrator: String,
    /// Output samples per second, Hz.
    #[serde(rename = "output_rate_hz")]
    pub output_rate: f64,
    /// The duration requested, s.
    #[serde(rename = "duration_s")]
    pub duration: f64,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum RunStatus {
    /// It ran for the whole duration.
    Completed,
    /// It was stopped by the user (Ctrl-C) or a termination signal at time `at`, s.
    Interrupted {
        /// Simulated time when it stopped, s.
        #[serde(rename = "at_s")]
        at: f64,
    },
    /// It stopped on an error at time `at`, s.
    Failed {
        /// Simulated time when it stopped, s.
        #[serde(rename = "at_s")]
        at: f64,
        /// The error.
        message: String,
    },
}

/// Why an output folder could not be written: the file and the problem.
#[derive(Debug, Error)]
pub enum OutputError {
    /// An I/O operation on a file or folder failed.
    #[error("cannot {action} {}: {source}", .path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done, e.g. "write", "rename".
        action: &'static str,
        /// The I/O error.
        source: io::Error,
    },
    /// A sample that does not fit the model or the earlier samples; nothing of it was written.
    #[error("{}: {problem}", .path.display())]
    Sample {
        /// The file the sample was for.
        path: PathBuf,
        /// What does not fit.
        problem: String,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {}: {message}", .path.display())]
    Plot {
        /// The plot's file.
        path: PathBuf,
        /// The drawing library's message.
        message: String,
    },
    /// The summary could not be encoded.
    #[error("cannot encode {}: {message}", .path.display())]
    Json {
        /// The summary's file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// An earlier write failed, so the streamed files may miss rows: they are not renamed,
    /// and their `.partial` files are removed.
    #[error("{}: an earlier write failed ({message}); the partial files are removed", .path.display())]
    Incomplete {
        /// The file whose write failed.
        path: PathBuf,
        /// The earlier error.
        message: String,
    },
    /// Another run holds the folder's lock ([`LOCK_FILE`]): one run writes into a folder at a
    /// time.
    #[error("{}: another soma run ({}) is writing into this results folder (lock file {}); one run writes into a folder at a time: wait for it to end or choose another folder", .path.display(), .pid.map_or_else(|| "process id unknown".to_string(), |p| format!("process {p}")), .lock.display())]
    Locked {
        /// The folder.
        path: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The other run's process id, when its lock file names it.
        pid: Option<u32>,
    },
    /// A folder name that cannot be a results folder, e.g. an empty one.
    #[error("results folder \"{}\": {problem}", .path.display())]
    Folder {
        /// The folder as given.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

/// The peak of a non-negative quantity and when it occurred.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Peak {
    /// The peak value (0 when the quantity was never positive), in the unit of its field.
    pub value: f64,
    /// When it occurred, s (none when it was never positive).
    pub at_s: Option<f64>,
}

impl Peak {
    fn update(&mut self, v: f64, t: f64) {
        if v > self.value {
            self.value = v;
            self.at_s = Some(t);
        }
    }
}

/// Energies over the run, J.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct EnergySummary {
    /// Total energy at the first sample, J.
    #[serde(rename = "initial_total_J")]
    pub initial_total: Option<f64>,
    /// Total energy at the last sample, J.
    #[serde(rename = "final_total_J")]
    pub final_total: Option<f64>,
    /// The drift's reference max(|E0|, [`DRIFT_FLOOR_J`]), J.
    #[serde(rename = "drift_reference_J")]
    pub drift_reference: Option<f64>,
    /// max |E - E0| / reference over the run (relative, dimensionless).
    pub drift_max_rel: Peak,
    /// max |balance_rel| over the run: the energy balance of `energy.csv` (kinetic +
    /// potential + elastic + contact + limit + dissipated − E0) / E0 (dimensionless).
    pub balance_max_rel: Peak,
}

/// Momenta over the run.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct MomentumSummary {
    /// max |H|, the angular momentum about the mass centre, kg m^2/s.
    #[serde(rename = "angular_max_kgm2ps")]
    pub angular_max: Peak,
    /// max |p|, the linear momentum, kg m/s.
    #[serde(rename = "linear_max_kgmps")]
    pub linear_max: Peak,
}

/// One contact's peak force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactPeak {
    /// The contact's name.
    pub name: String,
    /// The body it is fixed in.
    pub body: usize,
    /// Peak |F| of the ground on the body, N.
    #[serde(rename = "peak_force_N")]
    pub peak_force: Peak,
}

/// Contact forces over the run.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ContactSummary {
    /// Peak magnitude of the sum of all contact forces, N.
    #[serde(rename = "peak_total_force_N")]
    pub peak_total_force: Peak,
    /// Each contact.
    pub each: Vec<ContactPeak>,
}

/// One joint's peak moment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointPeak {
    /// The joint's name, e.g. `left_elbow`.
    pub joint: String,
    /// The body it moves (Bk, the joint between L(Bk) and Bk).
    pub body: usize,
    /// Peak |M| of the total joint moment, N m.
    #[serde(rename = "peak_moment_Nm")]
    pub peak_moment: Peak,
    /// Peak |M| of the drivers' moment, N m.
    #[serde(rename = "peak_driver_moment_Nm")]
    pub peak_driver_moment: Peak,
}

/// A body whose Bryant angles were reported at their singularity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingularBody {
    /// The body number.
    pub body: usize,
    /// Its joint.
    pub joint: String,
    /// In how many samples.
    pub samples: u64,
    /// The first such time, s.
    pub first_at_s: f64,
}

/// One file of the folder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileEntry {
    /// The file name, relative to the folder.
    pub name: String,
    /// What it holds.
    pub contents: String,
}

/// The summary of a run, as written to `summary.json` and `summary.txt`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// [`FORMAT`].
    pub format: String,
    /// What the run is.
    pub run: RunInfo,
    /// How it ended.
    pub status: RunStatus,
    /// The number of samples recorded.
    pub samples: u64,
    /// Time of the first sample, s.
    pub start_time_s: Option<f64>,
    /// Time of the last sample, s.
    pub final_time_s: Option<f64>,
    /// Energies.
    pub energy: EnergySummary,
    /// Momenta.
    pub momentum: MomentumSummary,
    /// Contact forces.
    pub contacts: ContactSummary,
    /// Peak |F| of the force applied on B1 at O1 (the root's force), N.
    #[serde(rename = "root_force_peak_N")]
    pub root_force_peak: Peak,
    /// Each joint's peak moment, in body order.
    pub joints: Vec<JointPeak>,
    /// Mass centre at the first sample, m, in R.
    #[serde(rename = "mass_center_start_m")]
    pub mass_center_start: Option<Vector3<f64>>,
    /// Mass centre at the last sample, m, in R.
    #[serde(rename = "mass_center_end_m")]
    pub mass_center_end: Option<Vector3<f64>>,
    /// Bodies reported at their Bryant singularity.
    pub singular: Vec<SingularBody>,
    /// The files of the folder.
    pub files: Vec<FileEntry>,
}

/// One streamed file: rows go to `<name>.partial` until [`Stream::commit`].
struct Stream {
    path: PathBuf,
    partial: PathBuf,
    w: BufWriter<File>,
}

impl Stream {
    fn open(dir: &Path, name: &str) -> Result<Stream, OutputError> {
        let path = dir.join(name);
        let partial = dir.join(format!("{name}.partial"));
        let f = File::create(&partial).map_err(|e| io_err(&partial, "create", e))?;
        Ok(Stream {
            path,
            partial,
            w: BufWriter::new(f),
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.w
            .write_all(bytes)
            .map_err(|e| io_err(&self.partial, "write", e))
    }

    /// Flush and sync the partial file and return it with its paths.
    fn close(self) -> Result<(File, PathBuf, PathBuf), OutputError> {
        let Stream { path, partial, w } = self;
        let f = w
            .into_inner()
            .map_err(|e| io_err(&partial, "write", e.into_error()))?;
        f.sync_all().map_err(|e| io_err(&partial, "sync", e))?;
        Ok((f, path, partial))
    }

    /// Flush, sync and rename to the final name.
    fn commit(self) -> Result<(), OutputError> {
        let (f, path, partial) = self.close()?;
        drop(f);
        fs::rename(&partial, &path).map_err(|e| io_err(&path, "rename into", e))
    }
}

fn io_err(path: &Path, action: &'static str, source: io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Write `bytes` to `dir/name` through `dir/name.partial`, synced, then renamed.
fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
    let path = dir.join(name);
    let partial = dir.join(format!("{name}.partial"));
    let mut f = File::create(&partial).map_err(|e| io_err(&partial, "create", e))?;
    f.write_all(bytes)
        .map_err(|e| io_err(&partial, "write", e))?;
    f.sync_all().map_err(|e| io_err(&partial, "sync", e))?;
    drop(f);
    fs::rename(&partial, &path).map_err(|e| io_err(&path, "rename into", e))
}

/// The exclusive lock of a folder being written: an advisory lock on [`LOCK_FILE`], which
/// holds the process id. Dropping it removes the file (while still locked), then unlocks.
struct FolderLock {
    path: PathBuf,
    _file: File,
}

impl FolderLock {
    /// Lock `dir`, or name the run that holds it.
    fn acquire(dir: &Path) -> Result<FolderLock, OutputError> {
        let path = dir.join(LOCK_FILE);
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| io_err(&path, "create the lock file", e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    let _ = io::Read::read_to_string(&mut file, &mut text);
                    return Err(OutputError::Locked {
                        path: dir.to_path_buf(),
                        lock: path,
                        pid: text.trim().parse().ok(),
                    });
                }
                // A file system without locks: write unlocked rather than not at all.
                Err(fs::TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {}
                Err(fs::TryLockError::Error(e)) => return Err(io_err(&path, "lock", e)),
            }
            // The run that held the lock may have removed the file between our open and our
            // lock: then the lock is on a file no longer in the folder, and we start again.
            if !same_file(&file, &path) {
                continue;
            }
            file.set_len(0)
                .and_then(|()| file.write_all(format!("{}\n", std::process::id()).as_bytes()))
                .map_err(|e| io_err(&path, "write", e))?;
            return Ok(FolderLock { path, _file: file });
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// Whether the open `file` is the file now at `path`.
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Remove the `.partial` files of the names a results folder writes, and its [`LOCK_FILE`]:
/// what a run leaves when it ends without [`OutputFolder::finish`]. Best effort (errors are
/// ignored). For a process about to exit without unwinding (e.g. on a second Ctrl-C); an
/// [`OutputFolder`] dropped without `finish` does the same by itself.
pub fn remove_unfinished(dir: &Path) {
    remove_partials(dir);
    let _ = fs::remove_file(dir.join(LOCK_FILE));
}

fn remove_partials(dir: &Path) {
    for name in FILES.iter().map(|f| f.0).chain([MOT_BODY]) {
        let _ = fs::remove_file(dir.join(format!("{name}.partial")));
    }
}

/// Removes the folder's `.partial` files when dropped unless `done`, then releases the lock.
/// The last field of [`OutputFolder`], so the streams are closed first.
struct Cleanup {
    dir: PathBuf,
    done: bool,
    _lock: FolderLock,
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        if !self.done {
            remove_partials(&self.dir);
        }
    }
}

/// The most significant digits [`OutputFolder::set_digits`] takes: 17 give back every f64
/// exactly when parsed.
pub const MAX_DIGITS: usize = 17;

/// A value in the files' number format (`{:.9e}`, or with `digits` significant digits
/// `{:.(digits-1)e}`), after the separator `sep`.
fn push_num(line: &mut Vec<u8>, sep: u8, v: f64, digits: Option<usize>) {
    let v = v + 0.0; // -0 is written as 0
    line.push(sep);
    match digits {
        None => super::sci::push_sci9(line, v),
        Some(d) => push_digits(line, v, d),
    }
}

/// A time in the files' time format (`{:.9}`, or with `digits` significant digits as
/// [`push_num`] writes the values).
fn push_time(line: &mut Vec<u8>, t: f64, digits: Option<usize>) {
    match digits {
        None => super::sci::push_fixed9(line, t + 0.0),
        Some(d) => push_digits(line, t + 0.0, d),
    }
}

/// v as `{:.(digits-1)e}` (the standard library's exact, correctly rounded formatting).
fn push_digits(line: &mut Vec<u8>, v: f64, digits: usize) {
    let _ = write!(line, "{:.*e}", digits.saturating_sub(1), v);
}

/// One bucket of an envelope: its lowest and highest point (t, v).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bucket {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Bucket {
    fn new(p: (f64, f64)) -> Bucket {
        Bucket { lo: p, hi: p }
    }
    fn add(&mut self, p: (f64, f64)) {
        if p.1 < self.lo.1 {
            self.lo = p;
        }
        if p.1 > self.hi.1 {
            self.hi = p;
        }
    }
    fn merge(a: Bucket, b: Bucket) -> Bucket {
        let mut m = a;
        m.add(b.lo);
        m.add(b.hi);
        m
    }
    fn points(&self, out: &mut Vec<(f64, f64)>) {
        if self.lo == self.hi {
            out.push(self.lo);
        } else if self.lo.0 <= self.hi.0 {
            out.extend([self.lo, self.hi]);
        } else {
            out.extend([self.hi, self.lo]);
        }
    }
}

/// A downsampled series for a plot: consecutive samples are grouped into buckets of `stride`
/// samples, each keeping its lowest and highest point (so peaks survive); when the buckets
/// reach half of [`PLOT_POINTS`], neighbours are merged and the stride doubles. Memory is
/// bounded whatever the number of samples, and the result depends only on the samples.
#[derive(Debug, Clone)]
struct Envelope {
    stride: usize,
    full: Vec<Bucket>,
    open: Option<(Bucket, usize)>,
}

impl Envelope {
    const BUCKETS: usize = PLOT_POINTS / 2;

    fn new() -> Envelope {
        Envelope {
            stride: 1,
            full: Vec::with_capacity(Self::BUCKETS),
            open: None,
        }
    }

    /// Add a point; non-finite points are not plotted.
    fn push(&mut self, t: f64, v: f64) {
        if !t.is_finite() || !v.is_finite() {
            return;
        }
        let (b, n) = match self.open.take() {
            None => (Bucket::new((t, v)), 1),
            Some((mut b, n)) => {
                b.add((t, v));
                (b, n + 1)
            }
        };
        if n < self.stride {
            self.open = Some((b, n));
            return;
        }
        self.full.push(b);
        if self.full.len() >= Self::BUCKETS {
            let half = self.full.len() / 2;
            for i in 0..half {
                self.full[i] = Bucket::merge(self.full[2 * i], self.full[2 * i + 1]);
            }
            if self.full.len() % 2 == 1 {
                self.full[half] = self.full[self.full.len() - 1];
                self.full.truncate(half + 1);
            } else {
                self.full.truncate(half);
            }
            self.stride *= 2;
        }
    }

    /// The points to draw, in time order.
    fn points(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(2 * self.full.len() + 2);
        for b in &self.full {
            b.points(&mut out);
        }
        if let Some((b, _)) = &self.open {
            b.points(&mut out);
        }
        out
    }
}

/// The series kept for the plots.
struct Plots {
    energy: [Envelope; 4],
    drift: Envelope,
    h_norm: Envelope,
    p: [Envelope; 3],
    /// Vertical force per contact.
    contact_fz: Vec<Envelope>,
    total_fz: Envelope,
    /// |M| per joint (body order).
    joint_m: Vec<Envelope>,
    com: [Envelope; 3],
}

fn envelopes<const N: usize>() -> [Envelope; N] {
    std::array::from_fn(|_| Envelope::new())
}

/// The running statistics of the summary.
struct Stats {
    samples: u64,
    t_first: Option<f64>,
    t_last: Option<f64>,
    e0: Option<f64>,
    e_last: Option<f64>,
    drift: Peak,
    balance: Peak,
    h: Peak,
    p: Peak,
    contact_total: Peak,
    contacts: Vec<ContactPeak>,
    root_force: Peak,
    joints: Vec<JointPeak>,
    com_first: Option<Vector3<f64>>,
    com_last: Option<Vector3<f64>>,
    /// (samples, first time) per body.
    singular: Vec<(u64, f64)>,
}

/// An output folder that records the samples of a run (see the module's documentation).
pub struct OutputFolder {
    dir: PathBuf,
    info: RunInfo,
    /// 3N + 3.
    n: usize,
    joints: Vec<String>,
    contact_names: Vec<String>,
    trajectory: Stream,
    mot_body: Stream,
    joint_moments: Stream,
    contacts: Stream,
    energy: Stream,
    momentum: Stream,
    /// The row being written.
    line: Vec<u8>,
    /// The trajectory's Bryant angles (deg) of the sample, each after a ','.
    angles: Vec<u8>,
    stats: Stats,
    plots: Plots,
    broken: Option<(PathBuf, String)>,
    /// Significant digits of the files' numbers ([`OutputFolder::set_digits`]); None: the
    /// default formats.
    digits: Option<usize>,
    /// Removes the `.partial` files unless finished, and holds the folder's lock.
    cleanup: Cleanup,
}

impl std::fmt::Debug for OutputFolder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputFolder")
            .field("dir", &self.dir)
            .field("samples", &self.stats.samples)
            .finish_non_exhaustive()
    }
}

const CONTACTS_TOTAL_HEADER: &str = ",total.fx_N,total.fy_N,total.fz_N\n";

const MOT_BODY: &str = "trajectory.mot.body";

impl OutputFolder {
    /// Create (or reuse) the folder `dir`, lock it ([`LOCK_FILE`]; [`OutputError::Locked`] when
    /// another run holds it) and start the streamed files. Files of an earlier run with the
    /// names this folder writes (and their `.partial` files) are removed first, so that a
    /// folder never mixes two runs; other files are left alone. An empty `dir` (which would
    /// mean the current folder) is refused.
    pub fn create(dir: &Path, model: &Model, info: &RunInfo) -> Result<OutputFolder, OutputError> {
        if dir.as_os_str().is_empty() {
            return Err(OutputError::Folder {
                path: dir.to_path_buf(),
                problem: "an empty name would mean the current folder, whose files of these names would be replaced; name a folder".into(),
            });
        }
        fs::create_dir_all(dir).map_err(|e| io_err(dir, "create the folder", e))?;
        let cleanup = Cleanup {
            dir: dir.to_path_buf(),
            done: false,
            _lock: FolderLock::acquire(dir)?,
        };
        for name in FILES.iter().map(|f| f.0).chain([MOT_BODY]) {
            for p in [dir.join(name), dir.join(format!("{name}.partial"))] {
                match fs::remove_file(&p) {
                    Ok(()) => {}
                    Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                    Err(e) => return Err(io_err(&p, "remove the earlier", e)),
                }
            }
        }
        let coords = coordinate_names(model);
        let n = coords.len();
        let joints: Vec<String> = model.bodies().iter().map(|b| b.joint.clone()).collect();

        let mut line = String::with_capacity(64 * n);

        let mut trajectory = Stream::open(dir, "trajectory.csv")?;
        line.push_str("time_s");
        for (i, c) in coords.iter().enumerate() {
            let unit = if i < 3 { "m" } else { "deg" };
            let _ = write!(line, ",{c}_{unit}");
        }
        for name in speed_names(&joints) {
            let _ = write!(line, ",{name}");
        }
        line.push('\n');
        trajectory.write(line.as_bytes())?;

        let mut mot_body = Stream::open(dir, MOT_BODY)?;
        line.clear();
        line.push_str("time");
        for name in mot_names(&coords) {
            let _ = write!(line, "\t{name}");
        }
        line.push('\n');
        mot_body.write(line.as_bytes())?;

        let mut joint_moments = Stream::open(dir, "joint_moments.csv")?;
        line.clear();
        line.push_str("time_s");
        let moments = moment_names(&joints);
        for m in &moments {
            let _ = write!(line, ",{m}");
        }
        for m in &moments {
            let (name, unit) = m.rsplit_once('_').unwrap_or((m.as_str(), ""));
            let _ = write!(line, ",{name}_driver_{unit}");
        }
        line.push('\n');
        joint_moments.write(line.as_bytes())?;

        // Its header needs the contacts' names: written at the first sample.
        let contacts = Stream::open(dir, "contacts.csv")?;

        let mut energy = Stream::open(dir, "energy.csv")?;
        energy.write(
            b"time_s,kinetic_J,potential_J,elastic_J,total_J,drift_rel,contact_J,limit_J,dissipated_J,balance_rel\n",
        )?;

        let mut momentum = Stream::open(dir, "momentum.csv")?;
        momentum.write(
            b"time_s,com.x_m,com.y_m,com.z_m,p.x_kgmps,p.y_kgmps,p.z_kgmps,\
             h.x_kgm2ps,h.y_kgm2ps,h.z_kgm2ps,h.norm_kgm2ps\n",
        )?;

        let stats = Stats {
            samples: 0,
            t_first: None,
            t_last: None,
            e0: None,
            e_last: None,
            drift: Peak::default(),
            balance: Peak::default(),
            h: Peak::default(),
            p: Peak::default(),
            contact_total: Peak::default(),
            contacts: Vec::new(),
            root_force: Peak::default(),
            joints: model
                .bodies()
                .iter()
                .map(|b| JointPeak {
                    joint: b.joint.clone(),
                    body: b.number,
                    peak_moment: Peak::default(),
                    peak_driver_moment: Peak::default(),
                })
                .collect(),
            com_first: None,
            com_last: None,
            singular: vec![(0, 0.0); model.len()],
        };
        let plots = Plots {
            energy: envelopes(),
            drift: Envelope::new(),
            h_norm: Envelope::new(),
            p: envelopes(),
            contact_fz: Vec::new(),
            total_fz: Envelope::new(),
            joint_m: (0..model.len()).map(|_| Envelope::new()).collect(),
            com: envelopes(),
        };
        Ok(OutputFolder {
            dir: dir.to_path_buf(),
            info: info.clone(),
            n,
            joints,
            contact_names: Vec::new(),
            trajectory,
            mot_body,
            joint_moments,
            contacts,
            energy,
            momentum,
            line: Vec::with_capacity(line.capacity()),
            angles: Vec::with_capacity(16 * n),
            digits: None,
            stats,
            plots,
            broken: None,
            cleanup,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The number of samples recorded so far.
    pub fn samples(&self) -> u64 {
        self.stats.samples
    }

    /// Check that a sample fits the model and the earlier samples.
    fn check(&self, s: &Sample) -> Result<(), OutputError> {
        let n = self.n;
        let bad = |file: &str, problem: String| OutputError::Sample {
            path: self.dir.join(file),
            problem: format!("the sample at t = {} s: {problem}", s.t),
        };
        for (what, len, file) in [
            ("q", s.q.len(), "trajectory.csv"),
            ("y", s.y.len(), "trajectory.csv"),
            ("joint_moments", s.joint_moments.len(), "joint_moments.csv"),
        ] {
            if len != n {
                return Err(bad(
                    file,
                    format!("{what} has {len} values, the model has 3N+3 = {n}"),
                ));
            }
        }
        let d = s.driver_moments.len();
        if d != n && d != 0 {
            return Err(bad(
                "joint_moments.csv",
                format!("driver_moments has {d} values, the model has 3N+3 = {n} (or 0: none)"),
            ));
        }
        if self.stats.samples > 0 {
            let same = s.contacts.len() == self.contact_names.len()
                && s.contacts
                    .iter()
                    .zip(&self.contact_names)
                    .all(|(c, name)| &c.name == name);
            if !same {
                return Err(bad(
                    "contacts.csv",
                    format!(
                        "its contacts ({}) are not those of the first sample ({})",
                        s.contacts
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                        self.contact_names.join(", ")
                    ),
                ));
            }
        }
        if let Some(&k) = s
            .singular
            .iter()
            .find(|&&k| k == 0 || k > self.joints.len())
        {
            return Err(bad(
                "trajectory.csv",
                format!(
                    "singular names body {k}, the model has bodies 1..={}",
                    self.joints.len()
                ),
            ));
        }
        Ok(())
    }

    fn first_sample(&mut self, s: &Sample) -> Result<(), OutputError> {
        self.contact_names = s.contacts.iter().map(|c| c.name.clone()).collect();
        self.stats.contacts = s
            .contacts
            .iter()
            .map(|c| ContactPeak {
                name: c.name.clone(),
                body: c.body,
                peak_force: Peak::default(),
            })
            .collect();
        self.plots.contact_fz = s.contacts.iter().map(|_| Envelope::new()).collect();
        let mut line = String::from("time_s");
        for c in &self.contact_names {
            for col in ["fx_N", "fy_N", "fz_N", "px_m", "py_m", "pz_m", "depth_m"] {
                let _ = write!(line, ",{c}.{col}");
            }
        }
        line.push_str(CONTACTS_TOTAL_HEADER);
        self.contacts.write(line.as_bytes())?;
        self.stats.t_first = Some(s.t);
        self.stats.e0 = Some(s.energy.total);
        self.stats.com_first = Some(s.mass_center);
        Ok(())
    }

    /// Write the numbers of every CSV file and of `trajectory.mot` (times included) with
    /// `digits` significant digits, as `{:.(digits-1)e}` (e.g. `1.0106000000000000e0` for 17),
    /// instead of the default `{:.9e}` (10 digits; times `{:.9}`). `digits` is taken within
    /// 1..=[`MAX_DIGITS`]; with 17, parsing the text gives back each f64 exactly. For the
    /// samples recorded after the call (call it before the first).
    pub fn set_digits(&mut self, digits: usize) {
        self.digits = Some(digits.clamp(1, MAX_DIGITS));
    }

    fn write_rows(&mut self, s: &Sample) -> Result<(), OutputError> {
        let t = s.t;
        let d = self.digits;
        let line = &mut self.line;
        // The angles (deg) appear in both trajectory files: formatted once.
        let angles = &mut self.angles;
        angles.clear();
        for &v in &s.q[3..] {
            push_num(angles, b',', v.to_degrees(), d);
        }

        // trajectory.csv
        line.clear();
        push_time(line, t, d);
        for &v in &s.q[..3] {
            push_num(line, b',', v, d);
        }
        line.extend_from_slice(angles);
        for &v in s.y {
            push_num(line, b',', v, d);
        }
        line.push(b'\n');
        self.trajectory.write(line)?;

        // trajectory.mot: root position mapped to OpenSim's axes (see `to_opensim`).
        line.clear();
        push_time(line, t, d);
        let r = to_opensim(Vector3::new(s.q[0], s.q[1], s.q[2]));
        for v in r.iter() {
            push_num(line, b'\t', *v, d);
        }
        let start = line.len();
        line.extend_from_slice(angles);
        // Numbers have no ',': only the separators change (branch-free: vectorised).
        for c in &mut line[start..] {
            *c = if *c == b',' { b'\t' } else { *c };
        }
        line.push(b'\n');
        self.mot_body.write(line)?;

        // joint_moments.csv
        line.clear();
        push_time(line, t, d);
        for &v in s.joint_moments {
            push_num(line, b',', v, d);
        }
        if s.driver_moments.is_empty() {
            for _ in 0..self.n {
                push_num(line, b',', 0.0, d);
            }
        } else {
            for &v in s.driver_moments {
                push_num(line, b',', v, d);
            }
        }
        line.push(b'\n');
        self.joint_moments.write(line)?;

        // contacts.csv
        line.clear();
        push_time(line, t, d);
        let mut total = Vector3::zeros();
        for c in s.contacts {
            for v in c.force.iter().chain(c.point.iter()) {
                push_num(line, b',', *v, d);
            }
            push_num(line, b',', c.depth, d);
            total += c.force;
        }
        for v in total.iter() {
            push_num(line, b',', *v, d);
        }
        line.push(b'\n');
        self.contacts.write(line)?;

        // energy.csv
        let e = s.energy;
        let drift = relative_drift(self.stats.e0, e.total);
        line.clear();
        push_time(line, t, d);
        for v in [
            e.kinetic,
            e.potential,
            e.elastic,
            e.total,
            drift,
            e.contact,
            e.limit,
            e.dissipated,
            e.balance,
        ] {
            push_num(line, b',', v, d);
        }
        line.push(b'\n');
        self.energy.write(line)?;

        // momentum.csv
        line.clear();
        push_time(line, t, d);
        let h = s.angular_momentum;
        for v in s
            .mass_center
            .iter()
            .chain(s.linear_momentum.iter())
            .chain(h.iter())
        {
            push_num(line, b',', *v, d);
        }
        push_num(line, b',', h.norm(), d);
        line.push(b'\n');
        self.momentum.write(line)?;
        Ok(())
    }

    fn update(&mut self, s: &Sample) {
        let t = s.t;
        let st = &mut self.stats;
        let pl = &mut self.plots;
        st.samples += 1;
        st.t_last = Some(t);
        st.e_last = Some(s.energy.total);
        st.com_last = Some(s.mass_center);
        let drift = relative_drift(st.e0, s.energy.total);
        st.drift.update(drift.abs(), t);
        st.balance.update(s.energy.balance.abs(), t);
        let h = s.angular_momentum.norm();
        st.h.update(h, t);
        st.p.update(s.linear_momentum.norm(), t);
        let mut total = Vector3::zeros();
        for (i, c) in s.contacts.iter().enumerate() {
            st.contacts[i].peak_force.update(c.force.norm(), t);
            pl.contact_fz[i].push(t, c.force.z);
            total += c.force;
        }
        st.contact_total.update(total.norm(), t);
        pl.total_fz.push(t, total.z);
        let jm = s.joint_moments;
        st.root_force
            .update(Vector3::new(jm[0], jm[1], jm[2]).norm(), t);
        for (i, j) in st.joints.iter_mut().enumerate() {
            let m = Vector3::new(jm[3 * i + 3], jm[3 * i + 4], jm[3 * i + 5]).norm();
            j.peak_moment.update(m, t);
            pl.joint_m[i].push(t, m);
            if let Some(d) = s.driver_moments.get(3 * i + 3..3 * i + 6) {
                j.peak_driver_moment
                    .update(Vector3::new(d[0], d[1], d[2]).norm(), t);
            }
        }
        for &k in s.singular {
            let entry = &mut st.singular[k - 1];
            if entry.0 == 0 {
                entry.1 = t;
            }
            entry.0 += 1;
        }
        let e = s.energy;
        for (env, v) in pl
            .energy
            .iter_mut()
            .zip([e.kinetic, e.potential, e.elastic, e.total])
        {
            env.push(t, v);
        }
        pl.drift.push(t, drift);
        pl.h_norm.push(t, h);
        for (env, v) in pl.p.iter_mut().zip(s.linear_momentum.iter()) {
            env.push(t, *v);
        }
        for (env, v) in pl.com.iter_mut().zip(s.mass_center.iter()) {
            env.push(t, *v);
        }
    }

    /// Close the folder: rename the streamed files to their final names, assemble
    /// `trajectory.mot`, draw the plots and write the summaries (`summary.json` last).
    pub fn finish(self, status: RunStatus) -> Result<Summary, OutputError> {
        if let Some((path, message)) = self.broken {
            return Err(OutputError::Incomplete { path, message });
        }
        let OutputFolder {
            dir,
            info,
            n,
            joints,
            trajectory,
            mot_body,
            joint_moments,
            contacts,
            energy,
            momentum,
            stats,
            plots,
            mut cleanup,
            ..
        } = self;
        let mut contacts = contacts;
        if stats.samples == 0 {
            // No sample named the contacts: a header without them.
            contacts.write(format!("time_s{CONTACTS_TOTAL_HEADER}").as_bytes())?;
        }
        for s in [trajectory, joint_moments, contacts, energy, momentum] {
            s.commit()?;
        }
        assemble_mot(&dir, mot_body, &info, stats.samples, n + 1)?;

        let summary = Summary {
            format: FORMAT.to_string(),
            run: info,
            status,
            samples: stats.samples,
            start_time_s: stats.t_first,
            final_time_s: stats.t_last,
            energy: EnergySummary {
                initial_total: stats.e0,
                final_total: stats.e_last,
                drift_reference: stats.e0.map(|e| e.abs().max(DRIFT_FLOOR_J)),
                drift_max_rel: stats.drift,
                balance_max_rel: stats.balance,
            },
            momentum: MomentumSummary {
                angular_max: stats.h,
                linear_max: stats.p,
            },
            contacts: ContactSummary {
                peak_total_force: stats.contact_total,
                each: stats.contacts,
            },
            root_force_peak: stats.root_force,
            joints: stats.joints,
            mass_center_start: stats.com_first,
            mass_center_end: stats.com_last,
            singular: stats
                .singular
                .iter()
                .enumerate()
                .filter(|(_, s)| s.0 > 0)
                .map(|(i, s)| SingularBody {
                    body: i + 1,
                    joint: joints[i].clone(),
                    samples: s.0,
                    first_at_s: s.1,
                })
                .collect(),
            files: FILES
                .iter()
                .map(|(name, contents)| FileEntry {
                    name: name.to_string(),
                    contents: contents.to_string(),
                })
                .collect(),
        };

        let x_range = time_range(summary.start_time_s, summary.final_time_s);
        for (name, panels) in plot_panels(&plots, &summary) {
            let svg = render(x_range, &panels).map_err(|message| OutputError::Plot {
                path: dir.join(name),
                message,
            })?;
            write_atomic(&dir, name, svg.as_bytes())?;
        }
        write_atomic(&dir, "summary.txt", summary_text(&summary).as_bytes())?;
        let json_path = dir.join("summary.json");
        let mut json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError::Json {
            path: json_path,
            message: e.to_string(),
        })?;
        json.push('\n');
        write_atomic(&dir, "summary.json", json.as_bytes())?;
        // Make the renames durable; not every file system can sync a folder, so this is best
        // effort (every file itself is already synced).
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        cleanup.done = true;
        drop(cleanup);
        Ok(summary)
    }
}

impl Recorder for OutputFolder {
    type Error = OutputError;

    /// Write one sample's rows. A sample that does not fit the model (wrong lengths) or the
    /// first sample (other contacts) is refused with nothing written. After a failed write the
    /// folder is broken: later samples are refused and `finish` keeps the `.partial` files.
    fn record(&mut self, s: &Sample) -> Result<(), OutputError> {
        if let Some((path, message)) = &self.broken {
            return Err(OutputError::Incomplete {
                path: path.clone(),
                message: message.clone(),
            });
        }
        self.check(s)?;
        let first = self.stats.samples == 0;
        let written =
            if first { self.first_sample(s) } else { Ok(()) }.and_then(|()| self.write_rows(s));
        if let Err(e) = written {
            let path = match &e {
                OutputError::Io { path, .. } => path.clone(),
                _ => self.dir.clone(),
            };
            self.broken = Some((path, e.to_string()));
            return Err(e);
        }
        self.update(s);
        Ok(())
    }

    /// The results files print no speed rates.
    fn needs_rates(&self) -> bool {
        false
    }
}

/// (E - E0) / max(|E0|, [`DRIFT_FLOOR_J`]); 0 before the first sample.
fn relative_drift(e0: Option<f64>, e: f64) -> f64 {
    let e0 = e0.unwrap_or(e);
    (e - e0) / e0.abs().max(DRIFT_FLOOR_J)
}

/// Write the .mot header (now that nRows is known) and the streamed body into
/// `trajectory.mot.partial`, sync, rename, and remove the body.
fn assemble_mot(
    dir: &Path,
    body: Stream,
    info: &RunInfo,
    rows: u64,
    columns: usize,
) -> Result<(), OutputError> {
    let (_, _, body_path) = body.close()?;
    let mut out = Stream::open(dir, "trajectory.mot")?;
    let name = if info.scenario.is_empty() {
        "soma"
    } else {
        info.scenario.as_str()
    };
    let header = format!(
        "{name}\nversion=1\nnRows={rows}\nnColumns={columns}\ninDegrees=yes\n\
         Coordinates of soma model '{}': root_tx root_ty root_tz is the position of the root \
         (origin of body 1) in m, in OpenSim's axes (X forward, Y up, Z right; from soma's X \
         forward, Y left, Z up: (x, y, z) -> (x, z, -y)); the other columns are soma's Bryant \
         angles of each body relative to its lower body, deg.\nendheader\n",
        info.model
    );
    out.write(header.as_bytes())?;
    let mut src = File::open(&body_path).map_err(|e| io_err(&body_path, "open", e))?;
    io::copy(&mut src, &mut out.w).map_err(|e| io_err(&out.partial, "write", e))?;
    drop(src);
    out.commit()?;
    fs::remove_file(&body_path).map_err(|e| io_err(&body_path, "remove", e))
}

/// One panel of a plot: its title, the y-axis description, and its series (label, points).
/// One panel of a plot: a title, the y axis' label (with its unit) and labelled series of
/// (time s, value) points. Shared with [`crate::view::plot`].
pub(crate) struct Panel {
    pub(crate) title: String,
    pub(crate) y_desc: String,
    pub(crate) series: Vec<(String, Vec<(f64, f64)>)>,
}

pub(crate) fn time_range(t0: Option<f64>, t1: Option<f64>) -> (f64, f64) {
    match (t0, t1) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > a => (a, b),
        (Some(a), _) if a.is_finite() => (a, a + 1.0),
        _ => (0.0, 1.0),
    }
}

fn plot_panels(p: &Plots, s: &Summary) -> Vec<(&'static str, Vec<Panel>)> {
    let pts = |e: &Envelope| e.points();
    let energy = vec![
        Panel {
            title: "Energy".into(),
            y_desc: "energy (J)".into(),
            series: ["kinetic", "potential", "elastic", "total"]
                .iter()
                .zip(&p.energy)
                .map(|(l, e)| (l.to_string(), pts(e)))
                .collect(),
        },
        Panel {
            title: format!(
                "Relative drift of the total energy, (E - E0) / {:.6} J",
                s.energy.drift_reference.unwrap_or(DRIFT_FLOOR_J)
            ),
            y_desc: "drift (-)".into(),
            series: vec![("drift".into(), pts(&p.drift))],
        },
    ];
    let momentum = vec![
        Panel {
            title: "Angular momentum about the mass centre".into(),
            y_desc: "|H| (kg m^2/s)".into(),
            series: vec![("|H|".into(), pts(&p.h_norm))],
        },
        Panel {
            title: "Linear momentum".into(),
            y_desc: "p (kg m/s)".into(),
            series: ["p.x", "p.y", "p.z"]
                .iter()
                .zip(&p.p)
                .map(|(l, e)| (l.to_string(), pts(e)))
                .collect(),
        },
    ];
    let mut contact_series: Vec<(String, Vec<(f64, f64)>)> = s
        .contacts
        .each
        .iter()
        .zip(&p.contact_fz)
        .filter(|(c, _)| c.peak_force.value > 0.0)
        .map(|(c, e)| (c.name.clone(), pts(e)))
        .collect();
    contact_series.push(("total".into(), pts(&p.total_fz)));
    let contacts = vec![Panel {
        title: "Vertical ground force (contacts that never touched are left out)".into(),
        y_desc: "Fz (N)".into(),
        series: contact_series,
    }];
    const LARGEST: usize = 5;
    let mut order: Vec<usize> = (0..s.joints.len()).collect();
    // Largest peak first; ties in body order (a stable sort), so the choice is reproducible.
    order.sort_by(|&a, &b| {
        s.joints[b]
            .peak_moment
            .value
            .total_cmp(&s.joints[a].peak_moment.value)
    });
    let joints = vec![Panel {
        title: format!("Joint moment magnitudes (the largest {LARGEST})"),
        y_desc: "|M| (N m)".into(),
        series: order
            .iter()
            .take(LARGEST)
            .map(|&i| (s.joints[i].joint.clone(), pts(&p.joint_m[i])))
            .collect(),
    }];
    let com = vec![
        Panel {
            title: "Mass-centre height".into(),
            y_desc: "z (m)".into(),
            series: vec![("z (up)".into(), pts(&p.com[2]))],
        },
        Panel {
            title: "Mass-centre horizontal position".into(),
            y_desc: "position (m)".into(),
            series: vec![
                ("x (forward)".into(), pts(&p.com[0])),
                ("y (left)".into(), pts(&p.com[1])),
            ],
        },
    ];
    vec![
        ("energy.svg", energy),
        ("momentum.svg", momentum),
        ("contacts.svg", contacts),
        ("joint_moments.svg", joints),
        ("mass_center.svg", com),
    ]
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn y_range(series: &[(String, Vec<(f64, f64)>)]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, pts) in series {
        for &(_, v) in pts {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * lo.abs().max(hi.abs()) && span > f64::MIN_POSITIVE {
        0.05 * span
    } else {
        0.1 * lo.abs().max(1e-9)
    };
    let (a, b) = (lo - pad, hi + pad);
    if a.is_finite() && b.is_finite() && b > a {
        (a, b)
    } else {
        (-1.0, 1.0)
    }
}

/// A tick-label format for an axis from `lo` to `hi`: fixed decimals enough to tell the
/// (about ten) ticks apart, or scientific notation for very small or very large values.
fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let big = lo.abs().max(hi.abs());
    let step = (hi - lo) / 10.0;
    let scientific = !(1e-3..1e6).contains(&big) || step.is_nan() || step <= big * 1e-5;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        let v = *v + 0.0; // no "-0"
        if v == 0.0 {
            "0".to_string()
        } else if scientific {
            format!("{v:.3e}")
        } else {
            let text = format!("{v:.decimals$}");
            // A tick a rounding error below zero reads 0, not -0.00.
            match text.strip_prefix('-') {
                Some(digits) if digits.bytes().all(|c| c == b'0' || c == b'.') => {
                    digits.to_string()
                }
                _ => text,
            }
        }
    }
}

/// The width of a plot, and the height of each of its panels, pixels.
pub(crate) const PLOT_WIDTH: u32 = 900;
pub(crate) const PANEL_HEIGHT: u32 = 420;

/// Draw the panels, stacked, into an SVG string (text as SVG text elements: no fonts needed).
pub(crate) fn render(x_range: (f64, f64), panels: &[Panel]) -> Result<String, String> {
    let height = PANEL_HEIGHT * panels.len().max(1) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (PLOT_WIDTH, height)).into_drawing_area();
        draw_panels(&root, x_range, panels)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// Draw the panels, stacked, on any plotters drawing area: a white background, one chart per
/// panel with the time axis, the panel's y label, tick labels, one line per series and a legend.
pub(crate) fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    x_range: (f64, f64),
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (y0, y1) = y_range(&panel.series);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.0..x_range.1, y0..y1)
            .map_err(|e| e.to_string())?;
        let x_tick = tick_formatter(x_range.0, x_range.1);
        let y_tick = tick_formatter(y0, y1);
        // Grid lines at the labelled ticks only: the minor mesh (ten lines between ticks) cost
        // most of the drawing and crowded the curves.
        chart
            .configure_mesh()
            .max_light_lines(0)
            .x_desc("time (s)")
            .y_desc(panel.y_desc.as_str())
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (label, pts)) in panel.series.iter().enumerate() {
            let color = if label == "total" && panel.series.len() > 1 {
                BLACK
            } else {
                COLORS[i % COLORS.len()]
            };
            let style = color.stroke_width(2);
            let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            let keep = on_the_line(&pixels);
            let pts = pts.iter().zip(keep).filter_map(|(p, k)| k.then_some(*p));
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(|e| e.to_string())?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Which points of a polyline (pixel coordinates) to draw: all but those on the straight
/// segment between the last one kept and the next one (a flat or straight stretch becomes one
/// segment; a repeated pixel, nothing), so that the line drawn is the same, with fewer points.
fn on_the_line(p: &[(i32, i32)]) -> Vec<bool> {
    let mut keep = vec![true; p.len()];
    let mut last = 0;
    for b in 1..p.len().saturating_sub(1) {
        let (a, c) = (p[last], p[b + 1]);
        let (u, v) = (
            (i64::from(p[b].0 - a.0), i64::from(p[b].1 - a.1)),
            (i64::from(c.0 - p[b].0), i64::from(c.1 - p[b].1)),
        );
        let straight = u.0 * v.1 == u.1 * v.0 && u.0 * v.0 + u.1 * v.1 >= 0;
        if straight {
            keep[b] = false;
        } else {
            last = b;
        }
    }
    keep
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.6} {unit}"))
}

/// `unit` with its leading space, e.g. " N", or "" for a ratio.
fn peak(p: &Peak, unit: &str) -> String {
    match p.at_s {
        Some(t) => format!("{:.6e}{unit} at t = {t:.6} s", p.value),
        None => format!("0{unit}"),
    }
}

fn vec3(v: Option<Vector3<f64>>) -> String {
    v.map_or_else(
        || "-".to_string(),
        |v| format!("({:.6}, {:.6}, {:.6}) m", v.x + 0.0, v.y + 0.0, v.z + 0.0),
    )
}

/// The summary as text.
pub fn summary_text(s: &Summary) -> String {
    let mut o = String::new();
    let r = &s.run;
    let _ = writeln!(o, "soma simulation: {}", r.scenario);
    let _ = writeln!(o, "model:       {}", r.model);
    if !r.model_source.is_empty() {
        let _ = writeln!(o, "model from:  {} ({})", r.model_source, r.model_hash);
    }
    if !r.description.is_empty() {
        let _ = writeln!(o, "description: {}", r.description);
    }
    let _ = writeln!(
        o,
        "gravity:     ({}, {}, {}) m/s^2",
        r.gravity.x, r.gravity.y, r.gravity.z
    );
    let _ = writeln!(o, "integrator:  {}", r.integrator);
    let _ = writeln!(o, "output rate: {} Hz", r.output_rate);
    let _ = writeln!(o, "duration:    {} s requested", r.duration);
    let status = match &s.status {
        RunStatus::Completed => "completed".to_string(),
        RunStatus::Interrupted { at } => format!("interrupted (Ctrl-C) at t = {at} s"),
        RunStatus::Failed { at, message } => format!("failed at t = {at} s: {message}"),
    };
    let _ = writeln!(o, "status:      {status}");
    let _ = writeln!(o, "samples:     {}", s.samples);
    let _ = writeln!(
        o,
        "time:        {} to {}",
        opt(s.start_time_s, "s"),
        opt(s.final_time_s, "s")
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "energy:      total {} at the start, {} at the end",
        opt(s.energy.initial_total, "J"),
        opt(s.energy.final_total, "J")
    );
    let _ = writeln!(
        o,
        "             max relative drift {} (relative to {})",
        peak(&s.energy.drift_max_rel, ""),
        opt(s.energy.drift_reference, "J")
    );
    let _ = writeln!(
        o,
        "             max |energy balance| {} (energy.csv's balance_rel: stored + dissipated against the start)",
        peak(&s.energy.balance_max_rel, "")
    );
    let _ = writeln!(
        o,
        "momentum:    max |H| {}; max |p| {}",
        peak(&s.momentum.angular_max, " kg m^2/s"),
        peak(&s.momentum.linear_max, " kg m/s")
    );
    let _ = writeln!(
        o,
        "mass centre: {} at the start, {} at the end",
        vec3(s.mass_center_start),
        vec3(s.mass_center_end)
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "contacts:    peak total force {}",
        peak(&s.contacts.peak_total_force, " N")
    );
    for c in &s.contacts.each {
        let _ = writeln!(
            o,
            "  {:<20} (body {:>2}) peak {}",
            c.name,
            c.body,
            peak(&c.peak_force, " N")
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "root force:  peak {}", peak(&s.root_force_peak, " N"));
    let _ = writeln!(o, "joint moments (peak |M| total; drivers):");
    for j in &s.joints {
        let _ = writeln!(
            o,
            "  {:<20} (body {:>2}) {}; {}",
            j.joint,
            j.body,
            peak(&j.peak_moment, " N m"),
            peak(&j.peak_driver_moment, " N m")
        );
    }
    if !s.singular.is_empty() {
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "Bryant angles reported at their singularity (cos beta = 0):"
        );
        for b in &s.singular {
            let _ = writeln!(
                o,
                "  body {:>2} ({}): in {} samples, first at t = {:.6} s",
                b.body, b.joint, b.samples, b.first_at_s
            );
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "files:");
    for f in &s.files {
        let _ = writeln!(o, "  {:<18} {}", f.name, f.contents);
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "axes: X forward, Y left, Z up (trajectory.mot: OpenSim's X forward, Y up, Z right); \
         joint moments in each lower body's frame, the root force and the pelvis moment in R."
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("soma-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .map(|r| {
                r.filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    }

    /// Record `count` samples of the body at rest in the reference posture.
    fn record_rest(out: &mut OutputFolder, model: &Model, count: usize) -> Result<(), OutputError> {
        let n = 3 * model.len() + 3;
        let zeros = vec![0.0; n];
        for i in 0..count {
            out.record(&Sample {
                t: i as f64 * 0.01,
                q: &zeros,
                y: &zeros,
                ydot: &[],
                joint_moments: &zeros,
                driver_moments: &[],
                contacts: &[],
                energy: Default::default(),
                mass_center: Vector3::zeros(),
                linear_momentum: Vector3::zeros(),
                angular_momentum: Vector3::zeros(),
                singular: &[],
            })?;
        }
        Ok(())
    }

    fn male() -> Model {
        crate::anthropometry::load_builtin("huston-male-50").expect("parses")
    }

    #[test]
    fn disk_full_removes_the_partial_files() {
        // An injected write error (the trajectory's writer is a read-only handle of its own
        // partial file, so every flush fails as a full disk's would): the run's error names
        // the file, `finish` refuses, and neither a `.partial` file nor the lock is left.
        let dir = temp_folder("write-error");
        let m = male();
        let mut out = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
        let read_only = File::open(&out.trajectory.partial).expect("open");
        out.trajectory.w = BufWriter::with_capacity(16, read_only);
        let err = record_rest(&mut out, &m, 3).expect_err("the write fails");
        assert!(err.to_string().contains("trajectory.csv.partial"), "{err}");
        let again = record_rest(&mut out, &m, 1).expect_err("broken");
        assert!(matches!(again, OutputError::Incomplete { .. }), "{again}");
        let end = out.finish(RunStatus::Completed).expect_err("incomplete");
        assert!(
            end.to_string().contains("the partial files are removed"),
            "{end}"
        );
        assert_eq!(names(&dir), Vec::<String>::new(), "nothing is left");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_output_folder_dropped_without_finish_removes_its_partial_files() {
        let dir = temp_folder("dropped");
        let m = male();
        let mut out = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
        record_rest(&mut out, &m, 5).expect("recorded");
        let during = names(&dir);
        assert!(during.contains(&LOCK_FILE.to_string()), "{during:?}");
        assert!(during.iter().any(|n| n.ends_with(".partial")), "{during:?}");
        drop(out);
        assert_eq!(names(&dir), Vec::<String>::new());
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_second_run_into_a_locked_folder_is_refused() {
        let dir = temp_folder("locked");
        let m = male();
        let mut first = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
        record_rest(&mut first, &m, 4).expect("recorded");
        let err = OutputFolder::create(&dir, &m, &RunInfo::default()).expect_err("locked");
        match &err {
            OutputError::Locked { path, pid, .. } => {
                assert_eq!(path, &dir);
                assert_eq!(*pid, Some(std::process::id()));
            }
            other => panic!("{other}"),
        }
        let text = err.to_string();
        assert!(text.contains(&dir.display().to_string()), "{text}");
        assert!(
            text.contains(&format!("process {}", std::process::id())),
            "{text}"
        );
        // The refused run touched nothing of the first one.
        let s = first.finish(RunStatus::Completed).expect("finished");
        assert_eq!(s.samples, 4);
        let rows = fs::read_to_string(dir.join("trajectory.csv")).expect("csv");
        assert_eq!(rows.lines().count(), 5);
        assert!(!dir.join(LOCK_FILE).exists(), "the lock file is removed");
        // Unlocked: the next run may write.
        let next = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("unlocked");
        next.finish(RunStatus::Completed).expect("finished");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_empty_output_folder_name_is_refused() {
        let err =
            OutputFolder::create(Path::new(""), &male(), &RunInfo::default()).expect_err("refused");
        assert!(matches!(err, OutputError::Folder { .. }), "{err}");
        assert!(err.to_string().contains("current folder"), "{err}");
    }

    #[test]
    fn digits_17_round_trip_every_f64_exactly() {
        // --digits 17: the text of any f64 (normal, subnormal, extreme, ±0) parses back to
        // the same bits (-0 is written as 0); without --digits the formats are the default.
        let mut r = crate::test_util::Lcg(97);
        let mut values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
            0.1,
            1.0106,
            2.9999999999999996,
            1e22,
            1e23,
        ];
        for _ in 0..200_000 {
            // Random bit patterns: every exponent, subnormals included.
            let bits = ((r.next() + 1.0) * 2f64.powi(31)) as u64
                ^ (((r.next() + 1.0) * 2f64.powi(31)) as u64) << 32;
            let v = f64::from_bits(bits);
            if v.is_finite() {
                values.push(v);
            }
            values.push(r.next() * 10f64.powi((r.next() * 300.0) as i32));
        }
        let mut line = Vec::new();
        for &v in &values {
            for time in [false, true] {
                line.clear();
                if time {
                    push_time(&mut line, v, Some(MAX_DIGITS));
                } else {
                    push_num(&mut line, b',', v, Some(MAX_DIGITS));
                }
                let text = std::str::from_utf8(&line).unwrap().trim_start_matches(',');
                let back: f64 = text.parse().unwrap();
                assert_eq!(back.to_bits(), (v + 0.0).to_bits(), "{v:e} written {text}");
            }
        }
        let subnormals = values.iter().filter(|v| v.is_subnormal()).count();
        assert!(subnormals > 2, "{subnormals} subnormals");
        // The default formats are those of before.
        for &v in &values[..1000] {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            push_num(&mut a, b',', v, None);
            b.push(b',');
            super::super::sci::push_sci9(&mut b, v + 0.0);
            assert_eq!(a, b);
        }
        line.clear();
        push_num(&mut line, b',', 1.0106, Some(3));
        push_time(&mut line, 0.07, Some(17));
        assert_eq!(
            std::str::from_utf8(&line).unwrap(),
            ",1.01e07.0000000000000007e-2"
        );
    }

    #[test]
    fn envelope_is_bounded_and_keeps_peaks() {
        let mut e = Envelope::new();
        let n = 1_000_003;
        for i in 0..n {
            let t = i as f64 * 1e-3;
            let v = if i == 777_777 { 50.0 } else { (t).sin() };
            e.push(t, v);
        }
        let pts = e.points();
        assert!(pts.len() <= PLOT_POINTS + 2, "{} points", pts.len());
        assert!(pts.len() > PLOT_POINTS / 4);
        assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        assert!(pts.iter().any(|p| p.1 == 50.0), "the spike survives");
        assert_eq!(pts.first().map(|p| p.0), Some(0.0));
        assert_eq!(pts.last().map(|p| p.0), Some((n - 1) as f64 * 1e-3));
    }

    #[test]
    fn envelope_keeps_few_points_exactly_and_skips_non_finite() {
        let mut e = Envelope::new();
        for i in 0..10 {
            e.push(i as f64, if i == 3 { f64::NAN } else { i as f64 });
        }
        let pts = e.points();
        assert_eq!(pts.len(), 9);
        assert!(pts.iter().all(|p| p.1.is_finite()));
    }

    #[test]
    fn opensim_axes() {
        // forward stays forward, left becomes -Z (OpenSim Z is right), up becomes Y.
        assert_eq!(
            to_opensim(Vector3::new(1.0, 2.0, 3.0)),
            Vector3::new(1.0, 3.0, -2.0)
        );
    }

    #[test]
    fn lines_keep_their_corners_only() {
        // Flat and straight stretches and repeated pixels collapse; corners, ends and
        // reversals stay.
        let p = [
            (0, 5),
            (1, 5),
            (2, 5),
            (2, 5),
            (3, 4),
            (4, 3),
            (5, 3),
            (4, 3),
            (6, 9),
        ];
        let keep = on_the_line(&p);
        let kept: Vec<_> = p
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(q, _)| *q)
            .collect();
        assert_eq!(kept, [(0, 5), (2, 5), (4, 3), (5, 3), (4, 3), (6, 9)]);
        assert_eq!(on_the_line(&[(0, 0), (0, 0)]), [true, true]);
        assert!(on_the_line(&[]).is_empty());
    }

    #[test]
    fn ticks_a_rounding_error_below_zero_read_zero() {
        let f = tick_formatter(-0.95, 0.05);
        assert_eq!(f(&-1.1e-17), "0.0");
        assert_eq!(f(&-0.1), "-0.1");
        assert_eq!(f(&0.0), "0");
        assert_eq!(tick_formatter(-2e-6, 1e-6)(&-1e-22), "-1.000e-22");
    }

    #[test]
    fn y_range_handles_flat_and_empty_series() {
        assert_eq!(y_range(&[]), (-1.0, 1.0));
        let (a, b) = y_range(&[("c".into(), vec![(0.0, 0.0), (1.0, 0.0)])]);
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = y_range(&[("c".into(), vec![(0.0, 700.0), (1.0, 700.0)])]);
        assert!(a < 700.0 && b > 700.0);
    }
}
