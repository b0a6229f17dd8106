//! `soma view` (an HTML page that shows the body in 3D, or a PNG snapshot) and `soma plot`
//! (SVG plots of a results folder). The pictures come from `soma::view`; this module picks the
//! motion (the reference posture, a pose file or a results folder) and writes the files
//! atomically (docs/view.md).

use crate::export::write_atomically;
use crate::CliError;
use soma::anthropometry::DEFAULT_MODEL;
use soma::io::pose_file::load_pose;
use soma::kinematics::Configuration;
use soma::model::Model;
use soma::motion::Motion;
use soma::results::read_results;
use soma::view::{plot_png, plot_svg, Quantity, QUANTITIES};
use soma::view::{view_html, view_png, HtmlOptions, PngOptions, Style, ViewDirection};
use std::path::{Path, PathBuf};

/// How the segments are drawn.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum StyleArg {
    /// each body's ellipsoid of equal inertia
    Ellipsoids,
    /// a stick figure
    Sticks,
}

/// The camera's direction.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ViewArg {
    /// from in front
    Front,
    /// from the body's right
    Side,
    /// from the front right, above
    Iso,
}

/// The options of `soma view`.
pub struct ViewArgs {
    pub model: Option<String>,
    pub pose: Option<String>,
    pub result: Option<String>,
    /// An imported motion file and how to read it.
    pub motion: Option<(String, crate::import::MotionArgs)>,
    pub output: Option<String>,
    pub png: Option<String>,
    pub style: StyleArg,
    pub view: Option<ViewArg>,
    pub time: Option<f64>,
    pub width: u32,
    pub height: u32,
}

/// The motion to show and a line saying what it is.
fn motion(args: &ViewArgs) -> Result<(Model, Motion), CliError> {
    if let Some((file, how)) = &args.motion {
        if args.pose.is_some() || args.result.is_some() {
            return Err(CliError(
                "give one of --pose, --result and --motion, not more".into(),
            ));
        }
        let m = crate::resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
        let motion = crate::import::load_motion_warned(&m, file, how)?;
        return Ok((m, motion));
    }
    match (&args.pose, &args.result) {
        (Some(_), Some(_)) => Err(CliError("give either --pose or --result, not both".into())),
        (Some(file), None) => {
            let m = crate::resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            let p = load_pose(&m, Path::new(file))?;
            let motion = Motion {
                source: format!("pose {file}"),
                time_s: vec![0.0],
                frames: vec![p.configuration],
            };
            Ok((m, motion))
        }
        (None, Some(dir)) => {
            let folder = read_results(Path::new(dir))?;
            // The model the run used (its source and content hash are in summary.json),
            // unless one is named.
            let m = match &args.model {
                Some(name) => crate::resolve_model(name)?,
                None => folder.run_model()?,
            };
            let motion = folder.motion(&m)?;
            Ok((m, motion))
        }
        (None, None) => {
            let m = crate::resolve_model(args.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
            let motion = Motion {
                source: "the reference (standing) configuration".into(),
                time_s: vec![0.0],
                frames: vec![Configuration::reference(&m)],
            };
            Ok((m, motion))
        }
    }
}

fn style(s: StyleArg) -> Style {
    match s {
        StyleArg::Ellipsoids => Style::Ellipsoids,
        StyleArg::Sticks => Style::Sticks,
    }
}

fn direction(v: ViewArg) -> ViewDirection {
    match v {
        ViewArg::Front => ViewDirection::Front,
        ViewArg::Side => ViewDirection::Side,
        ViewArg::Iso => ViewDirection::Iso,
    }
}

/// Run `soma view`: the page (to `-o`, default `view.html`) unless only `--png` is asked, and
/// the PNG with `--png`. Returns the lines saying what was written.
pub fn run(args: &ViewArgs) -> Result<String, CliError> {
    if let Some(t) = args.time {
        if !t.is_finite() {
            return Err(CliError(format!(
                "--time {t}: not a finite number of seconds"
            )));
        }
    }
    let (m, motion) = motion(args)?;
    let mut text = String::new();
    let span = format!(
        "{} frame{}, t = {} s to {} s",
        motion.time_s.len(),
        if motion.time_s.len() == 1 { "" } else { "s" },
        motion.time_s[0],
        motion.time_s[motion.time_s.len() - 1]
    );
    let html_out = match (&args.output, &args.png) {
        (Some(o), _) => Some(o.clone()),
        (None, None) => Some("view.html".to_string()),
        (None, Some(_)) => None,
    };
    if let Some(out) = html_out {
        let page = view_html(
            &m,
            &motion,
            &HtmlOptions {
                style: style(args.style),
                view: args.view.map_or(ViewDirection::Iso, direction),
                time_s: args.time,
            },
        )?;
        write_atomically(Path::new(&out), page.as_bytes())?;
        text += &format!(
            "wrote {out}: {} of {}, {span} (open it in a browser)\n",
            motion.source,
            m.name(),
        );
    }
    if let Some(png) = &args.png {
        let options = PngOptions {
            width: args.width,
            height: args.height,
            view: args.view.map_or(ViewDirection::Front, direction),
            style: style(args.style),
            time_s: args.time,
        };
        let bytes = view_png(&m, &motion, &options)?;
        write_atomically(Path::new(png), &bytes)?;
        text += &format!(
            "wrote {png}: {} x {} PNG, {} view, {} of {} at t = {} s\n",
            options.width,
            options.height,
            options.view.name(),
            motion.source,
            m.name(),
            args.time.unwrap_or(motion.time_s[0])
        );
    }
    Ok(text)
}

/// The file format of a plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlotFormat {
    /// SVG (text as text)
    Svg,
    /// PNG (900 pixels wide, 420 a panel)
    Png,
}

/// The options of `soma plot`.
pub struct PlotArgs {
    pub format: Option<PlotFormat>,
    pub result: String,
    pub quantity: Option<String>,
    pub columns: Option<String>,
    pub output: Option<String>,
    pub out_dir: Option<String>,
}

/// Run `soma plot`: one SVG or PNG file of a quantity or of chosen columns. The format is
/// `--format`, else PNG when `-o` ends in `.png`, else SVG.
pub fn plot(args: &PlotArgs) -> Result<String, CliError> {
    let quantity = match &args.quantity {
        None => None,
        Some(q) => Some(Quantity::from_name(q).ok_or_else(|| {
            let names: Vec<&str> = QUANTITIES.iter().map(|q| q.name()).collect();
            CliError(format!(
                "--quantity {q}: unknown (one of {})",
                names.join(", ")
            ))
        })?),
    };
    let columns: Option<Vec<String>> = args.columns.as_ref().map(|c| {
        c.split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()
    });
    if columns.as_ref().is_some_and(|c| c.is_empty()) {
        return Err(CliError("--columns: no column names given".into()));
    }
    let folder = read_results(Path::new(&args.result))?;
    let format = args.format.unwrap_or(match &args.output {
        Some(o) if o.to_ascii_lowercase().ends_with(".png") => PlotFormat::Png,
        _ => PlotFormat::Svg,
    });
    let ext = match format {
        PlotFormat::Svg => "svg",
        PlotFormat::Png => "png",
    };
    let stem = match (quantity, &columns) {
        (Some(q), None) => q.name().to_string(),
        (None, None) => Quantity::Energy.name().to_string(),
        (_, Some(_)) => "columns".to_string(),
    };
    let path: PathBuf = match (&args.output, &args.out_dir) {
        (Some(_), Some(_)) => {
            return Err(CliError("give either -o FILE or -O DIR, not both".into()))
        }
        (Some(o), None) => PathBuf::from(o),
        (None, Some(d)) => Path::new(d).join(format!("{stem}.{ext}")),
        (None, None) => PathBuf::from(format!("{stem}.{ext}")),
    };
    let bytes = match format {
        PlotFormat::Svg => plot_svg(&folder, quantity, columns.as_deref())?.into_bytes(),
        PlotFormat::Png => plot_png(&folder, quantity, columns.as_deref())?,
    };
    write_atomically(&path, &bytes)?;
    Ok(format!(
        "wrote {}: {} plot of {} from {}\n",
        path.display(),
        ext.to_uppercase(),
        match &columns {
            Some(c) => format!("columns {}", c.join(", ")),
            None => stem,
        },
        args.result
    ))
}
