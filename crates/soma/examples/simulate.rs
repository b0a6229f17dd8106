//! A simulation: the built-in `fall` scenario (a standing body topples onto the ground) for
//! 0.5 s, its results folder (CSV, OpenSim .mot, SVG plots, summary) in a temporary folder.
//!
//! Run: `cargo run -p soma --example simulate`

use soma::results::{summary_text, OutputFolder, RunInfo, RunStatus};
use soma::{io::scenario::load_scenario, run, view::ResultPlots, Outcome};
use std::sync::atomic::AtomicBool;

pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut sc = load_scenario("fall")?;
    sc.settings.duration = 0.5;
    let y0 = (sc.initial.speeds.clone()).unwrap_or_else(|| vec![0.0; sc.initial.q.len()]);
    let dir = std::env::temp_dir().join(format!("soma-example-fall-{}", std::process::id()));
    let mut out = OutputFolder::create(&dir, &sc.model, &RunInfo::default())?;
    let (q0, no_stop) = (&sc.initial.configuration, AtomicBool::new(false));
    let outcome = run(
        &sc.model,
        &sc.setup,
        q0,
        &y0,
        &sc.settings,
        &mut out,
        &no_stop,
        &mut |_| {},
    )?;
    let status = match outcome {
        Outcome::Completed { .. } => RunStatus::Completed,
        Outcome::Interrupted { at } => RunStatus::Interrupted { at },
        Outcome::Failed { at, error } => RunStatus::Failed {
            at,
            message: error.to_string(),
        },
    };
    let summary = out.finish(status, &ResultPlots)?;
    println!("{}\nresults in {}", summary_text(&summary), dir.display());
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
