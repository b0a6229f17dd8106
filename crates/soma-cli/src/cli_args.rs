//! The command line of `soma`: the subcommands and their arguments (clap definitions only;
//! `main.rs` runs them).

use clap::{Parser, Subcommand, ValueEnum};
use soma::units::UnitSystem;

use crate::{export, import, view};

/// Computational human body models after Huston, Principles of Biomechanics (ch. 10-11).
#[derive(Parser, Debug)]
#[command(name = "soma", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Unit system of a report.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Units {
    /// kg, m, kg m^2
    Si,
    /// slug, ft, slug ft^2
    Us,
}

impl From<Units> for UnitSystem {
    fn from(u: Units) -> UnitSystem {
        match u {
            Units::Si => UnitSystem::Si,
            Units::Us => UnitSystem::Us,
        }
    }
}

/// Output format.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Format {
    /// Tables for a person to read.
    Text,
    /// JSON for a program (keys documented in docs/cli-json.md).
    Json,
}

/// The units and format of a report.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct Out {
    /// Unit system of the report.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    pub units: Units,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// List the built-in models, with description and provenance.
    Models {
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The segment table of a model.
    Show {
        /// A built-in model name or a model file (.toml or .json).
        model: String,
        #[command(flatten)]
        out: Out,
    },
    /// The lower body arrays L(K), L2(K), ..., laid out like Huston's Table 10.3.
    Arrays {
        /// A built-in model name or a model file.
        model: String,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Whole-body inertia in the reference (standing) configuration, or in a pose.
    Inertia(InertiaCommand),
    /// Principal moments and axes of any inertia matrix, given by its matrix elements I_ij
    /// (a product of inertia enters with its sign, Huston 10.13). The book's example 10.66:
    /// `soma principal 30 41 41 -2.449490 -2.449490 -15`.
    #[command(allow_negative_numbers = true)]
    Principal {
        /// I11
        ixx: f64,
        /// I22
        iyy: f64,
        /// I33
        izz: f64,
        /// I12 (matrix element)
        ixy: f64,
        /// I13 (matrix element)
        ixz: f64,
        /// I23 (matrix element)
        iyz: f64,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Orientations, positions, angular velocities, velocities and momenta in a pose.
    Kinematics {
        /// A built-in model name or a model file [default: huston-male-50].
        model: Option<String>,
        /// The pose file (TOML, or JSON if the name ends in .json; docs/pose-format.md).
        #[arg(long)]
        pose: String,
        #[command(flatten)]
        out: Out,
    },
    /// Simulate a scenario (a scenario file, or a built-in: fall, self-rotation, drop, lift) and
    /// write its results folder: trajectory (CSV and OpenSim .mot), joint moments, contact
    /// forces, energy, momentum, a summary (JSON and text) and SVG plots. With no arguments: the
    /// built-in `fall`, into ./soma-out.
    Simulate(SimulateCommand),
    /// Run a study (docs/studies.md): a scenario over a population of bodies and varied
    /// parameters, on all cores, into a folder with the table of outcomes (runs.parquet,
    /// runs.csv), summary.txt, study.json and plots. Interrupted, the same command resumes.
    Study(StudyCommand),
    /// Equations of motion at a state: the mass matrix M, the forces f and the accelerations ẏ
    /// of M ẏ = f, and each body's accelerations. With no forces in the state file: gravity
    /// 9.80665 m/s^2 along -Z and free joints.
    Dynamics {
        /// A built-in model name or a model file [default: huston-male-50].
        model: Option<String>,
        /// The state file (a pose file with speeds, joint moments, external forces, gravity;
        /// docs/pose-format.md).
        #[arg(long)]
        state: String,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Inverse dynamics at a state (`--state`): the joint moments (and the root's residual
    /// force and moment) that give the state's speed rates; or over a motion (`--motion`, a
    /// .mot/.sto or .bvh file; docs/motion-import.md): the joint moments at every sample, from
    /// the filtered and differentiated motion.
    Inverse(InverseCommand),
    /// A motion file (.mot, .sto, .bvh) or marker file (.c3d, .trc): a summary; with -o, the motion as
    /// a soma .mot, or the markers as .csv or .trc (docs/motion-import.md).
    Import(ImportCommand),
    /// Inverse kinematics: a marker file (.trc, .c3d) fitted frame by frame with a marker set
    /// (docs/ik.md, docs/marker-sets.md); writes a soma .mot:
    /// `soma ik walk.trc --marker-set gait2392 -o walk.mot`.
    #[command(allow_negative_numbers = true)]
    Ik(IkCommand),
    /// The partial angular velocity array in a pose, laid out like Huston's Table 11.6.
    Partials {
        /// A built-in model name or a model file [default: huston-male-50].
        model: Option<String>,
        /// The pose file (TOML, or JSON if the name ends in .json; docs/pose-format.md).
        #[arg(long)]
        pose: String,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Data-quality report: every suspect value and what the model uses.
    Check {
        /// A built-in model name or a model file.
        model: String,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The model as a URDF, MJCF (MuJoCo), OpenSim or biorbd file (docs/export.md).
    Export {
        /// A built-in model name or a model file.
        model: String,
        /// The file format.
        #[arg(long, value_enum)]
        to: export::ExportFormat,
        /// Write to this file (atomically: a temporary file in the same directory, then renamed)
        /// instead of standard output.
        #[arg(short = 'o', long)]
        output: Option<String>,
    },
    /// A 17-segment model of a given stature, mass and sex from a published segment table
    /// (docs/segment-tables.md): `soma generate --stature 1.80 --mass 80 --sex male -o body.toml`;
    /// or Yeadon's geometric model from body measurements (docs/measurements.md):
    /// `soma generate --measurements body.toml -o model.toml`.
    #[command(allow_negative_numbers = true)]
    Generate(GenerateCommand),
    /// A self-contained HTML page that shows the body in 3D (play, pause, scrub, orbit), or a
    /// PNG snapshot with --png: the reference posture, a pose, or a simulation result
    /// (docs/view.md).
    #[command(allow_negative_numbers = true)]
    View(ViewCommand),
    /// SVG or PNG plots of a results folder of `soma simulate`: a quantity or chosen columns
    /// against time, with labelled axes and units (docs/view.md).
    Plot(PlotCommand),
}

/// The arguments of `soma inertia`.
#[derive(clap::Args, Debug)]
pub struct InertiaCommand {
    /// A built-in model name or a model file [default: huston-male-50].
    pub model: Option<String>,
    /// A pose file (TOML, or JSON if the name ends in .json; docs/pose-format.md): report
    /// the inertia in that posture instead of the reference configuration.
    #[arg(long)]
    pub pose: Option<String>,
    /// Also give the inertia about this point: `com` (the mass centre), `origin` (O, the
    /// origin of R, where O1 is), or `X,Y,Z` in R (in the report's length unit).
    #[arg(long)]
    pub about: Option<String>,
    #[command(flatten)]
    pub out: Out,
}

/// The arguments of `soma simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateCommand {
    /// A scenario file (TOML; docs/scenario-format.md) or a built-in name [default: fall].
    pub scenario: Option<String>,
    /// The results folder.
    #[arg(long, default_value = "soma-out")]
    pub out: String,
    /// Override the scenario's duration, s.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Refuse a run whose results files are estimated larger than this, GB (1e9 bytes).
    #[arg(long, default_value_t = soma::simulate::DEFAULT_MAX_OUTPUT_BYTES / 1e9, allow_hyphen_values = true)]
    pub max_output_gb: f64,
    /// Refuse a run estimated to take more integration steps than this.
    #[arg(long, default_value_t = soma::simulate::DEFAULT_MAX_STEPS, allow_hyphen_values = true)]
    pub max_steps: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Significant digits of every number in the CSV files and trajectory.mot, 1 to 17
    /// (17: each value parses back exactly) [default: 10, times with 9 decimals].
    #[arg(long)]
    pub digits: Option<u64>,
    /// List the built-in scenarios and exit.
    #[arg(long)]
    pub list: bool,
}

/// The arguments of `soma study`.
#[derive(clap::Args, Debug)]
pub struct StudyCommand {
    /// The study file (TOML; docs/studies.md).
    pub study: String,
    /// The study's folder (made if missing; a folder of the same study resumes).
    #[arg(long)]
    pub out: String,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Keep each run's full results folder in OUT/runs/.
    #[arg(long)]
    pub keep_runs: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The arguments of `soma inverse`.
#[derive(clap::Args, Debug)]
pub struct InverseCommand {
    /// A built-in model name or a model file [default: huston-male-50].
    pub model: Option<String>,
    /// The state file, with `speed_rates` (docs/pose-format.md).
    #[arg(long, conflicts_with = "motion")]
    pub state: Option<String>,
    /// A motion file (.mot, .sto, .bvh).
    #[arg(long)]
    pub motion: Option<String>,
    #[command(flatten)]
    pub motion_args: import::MotionArgs,
    /// The low-pass cut-off, Hz [default: 6] (zero-lag 4th-order Butterworth).
    #[arg(long)]
    pub cutoff: Option<f64>,
    /// Differentiate the raw samples, with no filter.
    #[arg(long = "no-filter")]
    pub no_filter: bool,
    /// Gravity and external loads (with their time windows) of this scenario (a file or a
    /// built-in name, e.g. `lift`).
    #[arg(long = "loads-from")]
    pub loads_from: Option<String>,
    #[command(flatten)]
    pub grf_args: crate::inverse::GrfArgs,
    /// With --motion: write the joint moments CSV here (atomically).
    #[arg(short = 'o', long)]
    pub output: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The arguments of `soma import`.
#[derive(clap::Args, Debug)]
pub struct ImportCommand {
    /// The file.
    pub file: String,
    /// A built-in model name or a model file [default: huston-male-50].
    #[arg(long)]
    pub model: Option<String>,
    #[command(flatten)]
    pub motion_args: import::MotionArgs,
    /// Write the motion (.mot) or the markers (.csv, .trc) here (atomically).
    #[arg(short = 'o', long)]
    pub output: Option<String>,
}

/// The arguments of `soma ik`.
#[derive(clap::Args, Debug)]
pub struct IkCommand {
    /// The marker file (.trc or .c3d).
    pub markers: String,
    /// The motion to write (a soma .mot, atomically).
    #[arg(short = 'o', long)]
    pub output: String,
    /// A built-in marker set (gait2392, plug-in-gait-lower, plug-in-gait-full) or a marker-set
    /// file (docs/marker-sets.md).
    #[arg(long = "marker-set")]
    pub marker_set: String,
    /// A built-in model name or a model file [default: huston-male-50].
    #[arg(long)]
    pub model: Option<String>,
    /// A weights file (`[weights] "R.ASIS" = 10`) over the marker set's weights.
    #[arg(long)]
    pub weights: Option<String>,
    /// The marker file's up axis (x, y, z, -x, -y, -z) [default: the marker set's, else y for
    /// .trc (OpenSim), z for .c3d].
    #[arg(long = "lab-up", allow_hyphen_values = true)]
    pub lab_up: Option<String>,
    /// The marker file's forward axis (the direction of walking) [default: the marker set's,
    /// else x].
    #[arg(long = "lab-forward", allow_hyphen_values = true)]
    pub lab_forward: Option<String>,
    /// Fit only the frames from this time on, s (from the file's first frame).
    #[arg(long)]
    pub start: Option<f64>,
    /// Fit only the frames up to this time, s.
    #[arg(long)]
    pub end: Option<f64>,
    /// Write the per-frame marker errors here (CSV: time, markers, RMS, max, worst marker).
    #[arg(long)]
    pub errors: Option<String>,
}

/// The arguments of `soma generate`.
#[derive(clap::Args, Debug)]
pub struct GenerateCommand {
    /// Standing height, floor to vertex, m (with a table).
    #[arg(long)]
    pub stature: Option<f64>,
    /// Body mass, kg (with a table; with --measurements, a measured mass that scales the
    /// densities).
    #[arg(long)]
    pub mass: Option<f64>,
    /// male or female (with a table).
    #[arg(long)]
    pub sex: Option<String>,
    /// deleva (de Leva 1996), dumas (Dumas et al. 2007) or huston (the built-in, scaled).
    #[arg(long)]
    pub table: Option<String>,
    /// A measurement file (soma's TOML, or the yeadon package's .txt): Yeadon's (1990)
    /// geometric model instead of a table.
    #[arg(long)]
    pub measurements: Option<String>,
    /// A static trial (.trc or .c3d): Huston's model (--sex, default male) scaled segment by
    /// segment from its marker distances, as OpenSim's scale tool does (docs/ik.md); needs
    /// --marker-set and --mass.
    #[arg(long = "static")]
    pub static_trial: Option<String>,
    /// With --static: the marker set (a built-in name or a file).
    #[arg(long = "marker-set")]
    pub marker_set: Option<String>,
    /// With --static: also write the marker set placed on the scaled subject (each marker
    /// moved to where the static trial shows it on its body, as OpenSim's marker placer does),
    /// for `soma ik --model OUT --marker-set FILE`.
    #[arg(long = "placed-markers")]
    pub placed_markers: Option<String>,
    /// With --static: average the trial from this time, s.
    #[arg(long)]
    pub start: Option<f64>,
    /// With --static: average the trial up to this time, s.
    #[arg(long)]
    pub end: Option<f64>,
    /// Write to this file (atomically) instead of standard output.
    #[arg(short = 'o', long)]
    pub output: Option<String>,
}

/// The arguments of `soma view`.
#[derive(clap::Args, Debug)]
pub struct ViewCommand {
    /// A built-in model name or a model file [default: the result's model, or
    /// huston-male-50].
    pub model: Option<String>,
    /// A pose file (docs/pose-format.md).
    #[arg(long)]
    pub pose: Option<String>,
    /// A results folder of `soma simulate`.
    #[arg(long)]
    pub result: Option<String>,
    /// An imported motion: OpenSim .mot/.sto or BVH (docs/motion-import.md).
    #[arg(long)]
    pub motion: Option<String>,
    #[command(flatten)]
    pub motion_args: import::MotionArgs,
    /// The HTML page to write (atomically) [default: view.html, unless only --png is given].
    #[arg(short = 'o', long)]
    pub output: Option<String>,
    /// Also (or only) write a PNG snapshot to this file.
    #[arg(long)]
    pub png: Option<String>,
    /// How the segments are drawn.
    #[arg(long, value_enum, default_value_t = view::StyleArg::Ellipsoids)]
    pub style: view::StyleArg,
    /// The camera direction [default: front for the PNG, iso for the page].
    #[arg(long, value_enum)]
    pub view: Option<view::ViewArg>,
    /// The time shown (PNG) or shown first (page), s [default: the first sample].
    #[arg(long)]
    pub time: Option<f64>,
    /// PNG width, pixels.
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// PNG height, pixels.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
}

/// The arguments of `soma plot`.
#[derive(clap::Args, Debug)]
pub struct PlotCommand {
    /// The results folder.
    pub result: String,
    /// joint-angles, joint-moments, contact-forces, energy, momentum or mass-centre
    /// [default: energy].
    #[arg(long)]
    pub quantity: Option<String>,
    /// Comma-separated column names of the CSV files (e.g. left_knee.beta_deg,total.fz_N).
    #[arg(long)]
    pub columns: Option<String>,
    /// svg or png [default: png if -o ends in .png, else svg].
    #[arg(long, value_enum)]
    pub format: Option<view::PlotFormat>,
    /// The file to write [default: QUANTITY.svg or QUANTITY.png].
    #[arg(short = 'o', long)]
    pub output: Option<String>,
    /// Write QUANTITY.svg (or .png) into this folder instead.
    #[arg(short = 'O', long = "out-dir")]
    pub out_dir: Option<String>,
}
