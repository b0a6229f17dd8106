//! The layout of a results folder: its files, their column headers, the format's name, the
//! lock file, and the size of a row (for the run's estimate, [`crate::simulate::work`]).
//!
//! The writer ([`super::OutputFolder`]) writes these headers and the reader
//! ([`super::read_results`]) looks the columns up by the same functions.

use crate::model::{coordinate_names, moment_names, mot_names, speed_names, Model};
use crate::simulate::RowSize;
use std::fmt::Write as _;

/// The lock file of a folder being written ([`super::OutputFolder::create`]); it holds the writing
/// process's id and is removed when the run ends.
pub const LOCK_FILE: &str = ".soma-simulate.lock";

/// The bytes of one number in the streamed files, with its separator, for estimates
/// (`crate::simulate::work`): `-1.234567890e-1,` (a sign, ten digits, the point, the
/// exponent's letter, sign and digit, the separator) is 16; times are shorter, exponents of two
/// digits longer.
pub const BYTES_PER_NUMBER: f64 = 16.0;

/// The bytes of one number written with `digits` significant digits
/// ([`super::OutputFolder::set_digits`]; None: the default format, [`BYTES_PER_NUMBER`]):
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
/// headers [`super::OutputFolder::create`] writes (a test compares it with a run's files).
pub fn numbers_per_row(bodies: usize, contacts: usize) -> usize {
    let n = 3 * bodies + 3;
    (1 + 2 * n) + (1 + n) + (1 + 2 * n) + (1 + 7 * contacts + 3) + 10 + 11
}

/// The size of one output row of all the streamed files of `model` with `contacts` contact
/// spheres, numbers written with `digits` significant digits (None: the default format), for
/// the run's estimate ([`crate::simulate::estimate_work`]).
pub fn row_size(model: &Model, contacts: usize, digits: Option<usize>) -> RowSize {
    RowSize {
        numbers: numbers_per_row(model.len(), contacts),
        bytes_per_number: bytes_per_number(digits),
    }
}

/// The format of the folder, written into `summary.json` as `format`.
pub const FORMAT: &str = "soma-simulation-output 1";

/// The files of a finished folder and what each holds, in the order they are listed.
pub const FILES: [(&str, &str); 13] = [
    (
        "trajectory.csv",
        "time; coordinates q (root position m, Bryant angles deg); speeds y (m/s, rad/s)",
    ),
    (
        "trajectory.mot",
        "OpenSim motion (Storage) file: root position in OpenSim's Y-up axes, angles in deg in each joint's sequence (soma_angle_sequences)",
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

/// The CSV files a results folder may hold, in the order trajectory, joint moments, contacts,
/// energy, momentum.
pub const CSV_FILES: [&str; 5] = [
    "trajectory.csv",
    "joint_moments.csv",
    "contacts.csv",
    "energy.csv",
    "momentum.csv",
];

/// The most significant digits [`super::OutputFolder::set_digits`] takes: 17 give back every f64
/// exactly when parsed.
pub const MAX_DIGITS: usize = 17;

/// The streamed body of `trajectory.mot` (its header, which needs the row count, is written
/// at the end).
pub(crate) const MOT_BODY: &str = "trajectory.mot.body";

/// The columns of `trajectory.csv`'s coordinates, in the order of q: `root.x_m`, ...,
/// `<joint>.alpha_deg`, `.beta_deg`, `.gamma_deg` of each body (root position in m, Bryant
/// angles in deg).
pub fn coordinate_columns(model: &Model) -> Vec<String> {
    coordinate_names(model)
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{c}_{}", if i < 3 { "m" } else { "deg" }))
        .collect()
}

/// The header line of `trajectory.csv`: time, the coordinates ([`coordinate_columns`]) and
/// the speeds.
pub fn trajectory_header(model: &Model, joints: &[String]) -> String {
    let mut line = String::from("time_s");
    for c in coordinate_columns(model) {
        let _ = write!(line, ",{c}");
    }
    for name in speed_names(joints) {
        let _ = write!(line, ",{name}");
    }
    line.push('\n');
    line
}

/// The column line of `trajectory.mot` (after its header): `time` and the OpenSim names of
/// the coordinates, tab-separated.
pub fn mot_columns(model: &Model) -> String {
    let mut line = String::from("time");
    for name in mot_names(&coordinate_names(model)) {
        let _ = write!(line, "\t{name}");
    }
    line.push('\n');
    line
}

/// The header line of `joint_moments.csv`: time, the total joint moments, then the drivers'
/// part of each (`<name>_driver_<unit>`).
pub fn joint_moments_header(joints: &[String]) -> String {
    let mut line = String::from("time_s");
    let moments = moment_names(joints);
    for m in &moments {
        let _ = write!(line, ",{m}");
    }
    for m in &moments {
        let (name, unit) = m.rsplit_once('_').unwrap_or((m.as_str(), ""));
        let _ = write!(line, ",{name}_driver_{unit}");
    }
    line.push('\n');
    line
}

/// The header line of `contacts.csv` for the contacts named `names`: seven columns per
/// contact, then the total force.
pub fn contacts_header(names: &[String]) -> String {
    let mut line = String::from("time_s");
    for c in contact_columns(names) {
        let _ = write!(line, ",{c}");
    }
    line.push_str(",total.fx_N,total.fy_N,total.fz_N\n");
    line
}

/// The seven columns of each contact in `contacts.csv`, in order: the force of the ground
/// (N, in R), the contact point (m, in R) and the depth (m).
pub const CONTACT_FIELDS: [&str; 7] = ["fx_N", "fy_N", "fz_N", "px_m", "py_m", "pz_m", "depth_m"];

/// The columns of the contacts named `names` in `contacts.csv` (`<name>.<field>`,
/// [`CONTACT_FIELDS`]), without the time and the total force.
pub fn contact_columns(names: &[String]) -> Vec<String> {
    names
        .iter()
        .flat_map(|c| CONTACT_FIELDS.iter().map(move |f| format!("{c}.{f}")))
        .collect()
}

/// The header line of `energy.csv`.
pub const ENERGY_HEADER: &str =
    "time_s,kinetic_J,potential_J,elastic_J,total_J,drift_rel,contact_J,limit_J,dissipated_J,balance_rel\n";

/// The header line of `momentum.csv`.
pub const MOMENTUM_HEADER: &str = "time_s,com.x_m,com.y_m,com.z_m,p.x_kgmps,p.y_kgmps,p.z_kgmps,\
     h.x_kgm2ps,h.y_kgm2ps,h.z_kgm2ps,h.norm_kgm2ps\n";
