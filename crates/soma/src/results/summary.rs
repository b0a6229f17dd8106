//! The summary of a run, as written to `summary.json` and `summary.txt`: what the run is, how
//! it ended, and the peaks and ends of its quantities.

use nalgebra::Vector3;
use serde::Serialize;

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

/// The peak of a non-negative quantity and when it occurred.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Peak {
    /// The peak value (0 when the quantity was never positive), in the unit of its field.
    pub value: f64,
    /// When it occurred, s (none when it was never positive).
    pub at_s: Option<f64>,
}

impl Peak {
    pub(crate) fn update(&mut self, v: f64, t: f64) {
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
    /// The drift's reference max(|E0|, [`crate::simulate::DRIFT_FLOOR_J`]), J.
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
    /// [`super::FORMAT`].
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
