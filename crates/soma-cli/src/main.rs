//! `soma`: the command-line tool. Argument parsing and output formatting only; every number
//! comes from the `soma` library.

mod dynamics_report;
mod export;
mod generate;
mod import;
mod kinematics_report;
mod report;
mod simulate;
mod view;

use clap::{Parser, Subcommand, ValueEnum};
use soma::anthropometry::DEFAULT_MODEL;
use soma::io::pose_file::load_pose;
use soma::model::Model;
use soma::units::UnitSystem;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// Computational human body models after Huston, Principles of Biomechanics (ch. 10-11).
#[derive(Parser, Debug)]
#[command(name = "soma", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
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

#[derive(clap::Args, Debug, Clone, Copy)]
struct Out {
    /// Unit system of the report.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    units: Units,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Subcommand, Debug)]
enum Command {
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
    Inertia {
        /// A built-in model name or a model file [default: huston-male-50].
        model: Option<String>,
        /// A pose file (TOML, or JSON if the name ends in .json; docs/pose-format.md): report
        /// the inertia in that posture instead of the reference configuration.
        #[arg(long)]
        pose: Option<String>,
        /// Also give the inertia about this point: `com` (the mass centre), `origin` (O, the
        /// origin of R, where O1 is), or `X,Y,Z` in R (in the report's length unit).
        #[arg(long)]
        about: Option<String>,
        #[command(flatten)]
        out: Out,
    },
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
    Simulate {
        /// A scenario file (TOML; docs/scenario-format.md) or a built-in name [default: fall].
        scenario: Option<String>,
        /// The results folder.
        #[arg(long, default_value = "soma-out")]
        out: String,
        /// Override the scenario's duration, s.
        #[arg(long, allow_hyphen_values = true)]
        duration: Option<f64>,
        /// Refuse a run whose results files are estimated larger than this, GB (1e9 bytes).
        #[arg(long, default_value_t = soma::simulate::DEFAULT_MAX_OUTPUT_BYTES / 1e9, allow_hyphen_values = true)]
        max_output_gb: f64,
        /// Refuse a run estimated to take more integration steps than this.
        #[arg(long, default_value_t = soma::simulate::DEFAULT_MAX_STEPS, allow_hyphen_values = true)]
        max_steps: f64,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Significant digits of every number in the CSV files and trajectory.mot, 1 to 17
        /// (17: each value parses back exactly) [default: 10, times with 9 decimals].
        #[arg(long)]
        digits: Option<u64>,
        /// List the built-in scenarios and exit.
        #[arg(long)]
        list: bool,
    },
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
    Inverse {
        /// A built-in model name or a model file [default: huston-male-50].
        model: Option<String>,
        /// The state file, with `speed_rates` (docs/pose-format.md).
        #[arg(long, conflicts_with = "motion")]
        state: Option<String>,
        /// A motion file (.mot, .sto, .bvh).
        #[arg(long)]
        motion: Option<String>,
        #[command(flatten)]
        motion_args: import::MotionArgs,
        /// The low-pass cut-off, Hz [default: 6] (zero-lag 4th-order Butterworth).
        #[arg(long)]
        cutoff: Option<f64>,
        /// Differentiate the raw samples, with no filter.
        #[arg(long = "no-filter")]
        no_filter: bool,
        /// Gravity and external loads (with their time windows) of this scenario (a file or a
        /// built-in name, e.g. `lift`).
        #[arg(long = "loads-from")]
        loads_from: Option<String>,
        /// With --motion: write the joint moments CSV here (atomically).
        #[arg(short = 'o', long)]
        output: Option<String>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// A motion file (.mot, .sto, .bvh) or marker file (.c3d, .trc): a summary; with -o, the motion as
    /// a soma .mot, or the markers as .csv or .trc (docs/motion-import.md).
    Import {
        /// The file.
        file: String,
        /// A built-in model name or a model file [default: huston-male-50].
        #[arg(long)]
        model: Option<String>,
        #[command(flatten)]
        motion_args: import::MotionArgs,
        /// Write the motion (.mot) or the markers (.csv, .trc) here (atomically).
        #[arg(short = 'o', long)]
        output: Option<String>,
    },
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
    Generate {
        /// Standing height, floor to vertex, m (with a table).
        #[arg(long)]
        stature: Option<f64>,
        /// Body mass, kg (with a table; with --measurements, a measured mass that scales the
        /// densities).
        #[arg(long)]
        mass: Option<f64>,
        /// male or female (with a table).
        #[arg(long)]
        sex: Option<String>,
        /// deleva (de Leva 1996), dumas (Dumas et al. 2007) or huston (the built-in, scaled).
        #[arg(long)]
        table: Option<String>,
        /// A measurement file (soma's TOML, or the yeadon package's .txt): Yeadon's (1990)
        /// geometric model instead of a table.
        #[arg(long)]
        measurements: Option<String>,
        /// Write to this file (atomically) instead of standard output.
        #[arg(short = 'o', long)]
        output: Option<String>,
    },
    /// A self-contained HTML page that shows the body in 3D (play, pause, scrub, orbit), or a
    /// PNG snapshot with --png: the reference posture, a pose, or a simulation result
    /// (docs/view.md).
    #[command(allow_negative_numbers = true)]
    View {
        /// A built-in model name or a model file [default: the result's model, or
        /// huston-male-50].
        model: Option<String>,
        /// A pose file (docs/pose-format.md).
        #[arg(long)]
        pose: Option<String>,
        /// A results folder of `soma simulate`.
        #[arg(long)]
        result: Option<String>,
        /// An imported motion: OpenSim .mot/.sto or BVH (docs/motion-import.md).
        #[arg(long)]
        motion: Option<String>,
        #[command(flatten)]
        motion_args: import::MotionArgs,
        /// The HTML page to write (atomically) [default: view.html, unless only --png is given].
        #[arg(short = 'o', long)]
        output: Option<String>,
        /// Also (or only) write a PNG snapshot to this file.
        #[arg(long)]
        png: Option<String>,
        /// How the segments are drawn.
        #[arg(long, value_enum, default_value_t = view::StyleArg::Ellipsoids)]
        style: view::StyleArg,
        /// The camera direction [default: front for the PNG, iso for the page].
        #[arg(long, value_enum)]
        view: Option<view::ViewArg>,
        /// The time shown (PNG) or shown first (page), s [default: the first sample].
        #[arg(long)]
        time: Option<f64>,
        /// PNG width, pixels.
        #[arg(long, default_value_t = 800)]
        width: u32,
        /// PNG height, pixels.
        #[arg(long, default_value_t = 600)]
        height: u32,
    },
    /// SVG or PNG plots of a results folder of `soma simulate`: a quantity or chosen columns
    /// against time, with labelled axes and units (docs/view.md).
    Plot {
        /// The results folder.
        result: String,
        /// joint-angles, joint-moments, contact-forces, energy, momentum or mass-centre
        /// [default: energy].
        #[arg(long)]
        quantity: Option<String>,
        /// Comma-separated column names of the CSV files (e.g. left_knee.beta_deg,total.fz_N).
        #[arg(long)]
        columns: Option<String>,
        /// svg or png [default: png if -o ends in .png, else svg].
        #[arg(long, value_enum)]
        format: Option<view::PlotFormat>,
        /// The file to write [default: QUANTITY.svg or QUANTITY.png].
        #[arg(short = 'o', long)]
        output: Option<String>,
        /// Write QUANTITY.svg (or .png) into this folder instead.
        #[arg(short = 'O', long = "out-dir")]
        out_dir: Option<String>,
    },
}

/// A failure the user can act on: the message, already naming the file, line, body and rule.
pub struct CliError(pub String);

impl<E: std::fmt::Display> From<E> for CliError {
    fn from(e: E) -> CliError {
        CliError(e.to_string())
    }
}

/// Load a model by the library's one rule (`soma::io::model_file::load_named`): `builtin:NAME`,
/// a regular file, else a built-in name.
pub fn resolve_model(arg: &str) -> Result<Model, CliError> {
    soma::io::model_file::load_named(arg, None).map_err(CliError::from)
}

fn run(command: Command) -> Result<(String, u8), CliError> {
    let text = match command {
        Command::Simulate {
            scenario,
            out,
            duration,
            max_output_gb,
            max_steps,
            quiet,
            digits,
            list,
        } => {
            if list {
                return Ok((simulate::list(), 0));
            }
            let r = simulate::simulate(
                scenario
                    .as_deref()
                    .unwrap_or(soma::io::scenario::DEFAULT_SCENARIO),
                Path::new(&out),
                duration,
                simulate::Limits {
                    max_output_gb,
                    max_steps,
                },
                quiet,
                digits,
            )?;
            return Ok((r.text, r.code));
        }
        Command::Models { format } => Ok(report::models(format)),
        Command::Show { model, out } => {
            let m = resolve_model(&model)?;
            Ok(report::show(&m, out.units.into(), out.format))
        }
        Command::Arrays { model, format } => {
            let m = resolve_model(&model)?;
            Ok(report::arrays(&m, format))
        }
        Command::Inertia {
            model,
            pose,
            about,
            out,
        } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            match pose {
                None => report::inertia(&m, about.as_deref(), out.units.into(), out.format, None),
                Some(file) => {
                    let p = load_pose(&m, Path::new(&file))?;
                    let data = kinematics_report::evaluate(&m, &p)?;
                    let posture = report::Posture {
                        file: &file,
                        S_0K: &data.S_0K,
                        p_OOk_0: &data.p_OOk_0,
                    };
                    report::inertia(
                        &m,
                        about.as_deref(),
                        out.units.into(),
                        out.format,
                        Some(&posture),
                    )
                }
            }
        }
        Command::Kinematics { model, pose, out } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            let p = load_pose(&m, Path::new(&pose))?;
            Ok(kinematics_report::kinematics(
                &m,
                &p,
                &pose,
                out.units.into(),
                out.format,
            )?)
        }
        Command::Dynamics {
            model,
            state,
            format,
        } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            let p = load_pose(&m, Path::new(&state))?;
            dynamics_report::dynamics(&m, &p, &state, format)
                .map_err(|e| CliError(format!("model {}, state {state}: {}", m.name(), e.0)))
        }
        Command::Inverse {
            model,
            state,
            motion,
            motion_args,
            cutoff,
            no_filter,
            loads_from,
            output,
            format,
        } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            match (state, motion) {
                (Some(state), None) => {
                    if output.is_some() || cutoff.is_some() || no_filter || loads_from.is_some() {
                        return Err(CliError(
                            "-o, --cutoff, --no-filter and --loads-from are for --motion; --state gives one state's moments".into(),
                        ));
                    }
                    let p = load_pose(&m, Path::new(&state))?;
                    dynamics_report::inverse(&m, &p, &state, format).map_err(|e| {
                        CliError(format!("model {}, state {state}: {}", m.name(), e.0))
                    })
                }
                (None, Some(motion)) => import::inverse_motion(
                    &m,
                    &motion,
                    &motion_args,
                    cutoff,
                    no_filter,
                    loads_from.as_deref(),
                    output.as_deref(),
                    format,
                ),
                _ => Err(CliError(
                    "inverse needs --state FILE (one state) or --motion FILE (a motion)".into(),
                )),
            }
        }
        Command::Import {
            file,
            model,
            motion_args,
            output,
        } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            import::import(&m, &file, &motion_args, output.as_deref())
        }
        Command::Partials {
            model,
            pose,
            format,
        } => {
            let m = resolve_model(model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            let p = load_pose(&m, Path::new(&pose))?;
            Ok(kinematics_report::partials(&m, &p, &pose, format)?)
        }
        Command::Principal {
            ixx,
            iyy,
            izz,
            ixy,
            ixz,
            iyz,
            format,
        } => report::principal([ixx, iyy, izz, ixy, ixz, iyz], format),
        Command::Check { model, format } => {
            let m = resolve_model(&model)?;
            Ok(report::check(&m, format))
        }
        Command::Export { model, to, output } => export::run(&model, to, output.as_deref()),
        Command::Generate {
            stature,
            mass,
            sex,
            table,
            measurements,
            output,
        } => generate::dispatch(
            generate::Request {
                stature,
                mass,
                sex,
                table,
                measurements,
            },
            output.as_deref(),
        ),
        Command::View {
            model,
            pose,
            result,
            motion,
            motion_args,
            output,
            png,
            style,
            view,
            time,
            width,
            height,
        } => view::run(&view::ViewArgs {
            model,
            pose,
            result,
            motion: motion.map(|m| (m, motion_args)),
            output,
            png,
            style,
            view,
            time,
            width,
            height,
        }),
        Command::Plot {
            result,
            quantity,
            columns,
            format,
            output,
            out_dir,
        } => view::plot(&view::PlotArgs {
            format,
            result,
            quantity,
            columns,
            output,
            out_dir,
        }),
    };
    text.map(|t| (t, 0))
}

/// A message with its control characters escaped (`\0`, `\u{1b}`), so that a name or file
/// name with NUL or ESC in it never reaches the terminal raw. Line breaks stay.
pub fn printable(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    for c in msg.chars() {
        if c.is_control() && c != '\n' {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok((text, code)) => {
            // The whole report is built first, then written once.
            let mut stdout = std::io::stdout().lock();
            if stdout.write_all(text.as_bytes()).is_err() {
                return ExitCode::from(1);
            }
            ExitCode::from(code)
        }
        Err(CliError(msg)) => {
            eprintln!("soma: error: {}", printable(&msg));
            ExitCode::from(1)
        }
    }
}
