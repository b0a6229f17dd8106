//! `soma`: the command-line tool. Argument parsing and output formatting only; every number
//! comes from the `soma` library.

mod cli_args;
mod dynamics_report;
mod export;
mod generate;
mod ik;
mod import;
mod inverse;
mod kinematics_report;
mod markers_report;
mod report;
mod simulate;
mod study;
mod view;

use clap::Parser;
pub use cli_args::Format;
use cli_args::{
    Cli, Command, GenerateCommand, IkCommand, ImportCommand, InertiaCommand, InverseCommand,
    PlotCommand, SimulateCommand, StudyCommand, ViewCommand,
};
use soma::anthropometry::DEFAULT_MODEL;
use soma::io::pose_file::load_pose;
use soma::model::Model;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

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
        Command::Simulate(args) => return simulate_command(args),
        Command::Study(args) => return study_command(args),
        Command::Models { format } => Ok(report::models(format)),
        Command::Show { model, out } => {
            let m = resolve_model(&model)?;
            Ok(report::show(&m, out.units.into(), out.format))
        }
        Command::Arrays { model, format } => {
            let m = resolve_model(&model)?;
            Ok(report::arrays(&m, format))
        }
        Command::Inertia(args) => inertia_command(args),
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
        Command::Inverse(args) => inverse_command(args),
        Command::Import(args) => import_command(args),
        Command::Ik(args) => ik_command(args),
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
        Command::Generate(args) => generate_command(args),
        Command::View(args) => view_command(args),
        Command::Plot(args) => plot_command(args),
    };
    text.map(|t| (t, 0))
}

/// `soma simulate`: the list of built-ins, or a run; the text and the exit code.
fn simulate_command(args: SimulateCommand) -> Result<(String, u8), CliError> {
    if args.list {
        return Ok((simulate::list(), 0));
    }
    let r = simulate::simulate(
        args.scenario
            .as_deref()
            .unwrap_or(soma::io::scenario::DEFAULT_SCENARIO),
        Path::new(&args.out),
        args.duration,
        simulate::Limits {
            max_output_gb: args.max_output_gb,
            max_steps: args.max_steps,
        },
        args.quiet,
        args.digits,
    )?;
    Ok((r.text, r.code))
}

/// `soma study`: the text and the exit code.
fn study_command(args: StudyCommand) -> Result<(String, u8), CliError> {
    study::study(study::Request {
        file: &args.study,
        out: Path::new(&args.out),
        jobs: args.jobs,
        keep_runs: args.keep_runs,
        quiet: args.quiet,
    })
}

/// `soma inertia`: in the reference configuration, or in the posture of `--pose`.
fn inertia_command(args: InertiaCommand) -> Result<String, CliError> {
    let InertiaCommand {
        model,
        pose,
        about,
        out,
    } = args;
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

/// `soma inverse`: one state's moments (`--state`) or a motion's (`--motion`).
fn inverse_command(args: InverseCommand) -> Result<String, CliError> {
    let m = resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
    match (args.state, args.motion) {
        (Some(state), None) => {
            if args.output.is_some()
                || args.cutoff.is_some()
                || args.no_filter
                || args.loads_from.is_some()
                || args.grf_args.any()
            {
                return Err(CliError(
                    "-o, --cutoff, --no-filter, --loads-from, --grf, --external-loads, --grf-threshold and --per-kg are for --motion; --state gives one state's moments".into(),
                ));
            }
            let p = load_pose(&m, Path::new(&state))?;
            dynamics_report::inverse(&m, &p, &state, args.format)
                .map_err(|e| CliError(format!("model {}, state {state}: {}", m.name(), e.0)))
        }
        (None, Some(motion)) => inverse::inverse_motion(
            &m,
            &motion,
            &args.motion_args,
            args.cutoff,
            args.no_filter,
            args.loads_from.as_deref(),
            &args.grf_args,
            args.output.as_deref(),
            args.format,
        ),
        _ => Err(CliError(
            "inverse needs --state FILE (one state) or --motion FILE (a motion)".into(),
        )),
    }
}

/// `soma import`: a motion or marker file's summary, and its conversion with `-o`.
fn import_command(args: ImportCommand) -> Result<String, CliError> {
    let m = resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
    import::import(&m, &args.file, &args.motion_args, args.output.as_deref())
}

/// `soma ik`: a marker file fitted by inverse kinematics, written as a soma .mot.
fn ik_command(args: IkCommand) -> Result<String, CliError> {
    let m = resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
    ik::run(
        &m,
        &ik::IkRequest {
            markers: &args.markers,
            output: &args.output,
            marker_set: &args.marker_set,
            weights: args.weights.as_deref(),
            lab: (args.lab_up.as_deref(), args.lab_forward.as_deref()),
            window: (args.start, args.end),
            errors: args.errors.as_deref(),
        },
    )
}

/// `soma generate`: a model from a segment table or from measurements.
fn generate_command(args: GenerateCommand) -> Result<String, CliError> {
    generate::dispatch(
        generate::Request {
            stature: args.stature,
            mass: args.mass,
            sex: args.sex,
            table: args.table,
            measurements: args.measurements,
            static_trial: args.static_trial,
            marker_set: args.marker_set,
            window: (args.start, args.end),
            placed_markers: args.placed_markers,
        },
        args.output.as_deref(),
    )
}

/// `soma view`: the HTML page and/or the PNG snapshot.
fn view_command(args: ViewCommand) -> Result<String, CliError> {
    view::run(&view::ViewArgs {
        model: args.model,
        pose: args.pose,
        result: args.result,
        motion: args.motion.map(|m| (m, args.motion_args)),
        output: args.output,
        png: args.png,
        style: args.style,
        view: args.view,
        time: args.time,
        width: args.width,
        height: args.height,
    })
}

/// `soma plot`: one SVG or PNG plot of a results folder.
fn plot_command(args: PlotCommand) -> Result<String, CliError> {
    view::plot(&view::PlotArgs {
        format: args.format,
        result: args.result,
        quantity: args.quantity,
        columns: args.columns,
        output: args.output,
        out_dir: args.out_dir,
    })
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
