//! `soma simulate`: run a scenario (a file or a built-in) and write its results folder.

use crate::CliError;
use soma::simulate::output::{summary_text, OutputFolder, RunInfo, RunStatus, MAX_DIGITS};
use soma::simulate::{load_scenario, run, Method, Outcome, BUILTIN_SCENARIOS, DEFAULT_SCENARIO};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What `soma simulate` prints, and whether the run completed.
pub struct Report {
    /// The text for standard output.
    pub text: String,
    /// 0 completed, 1 failed, 130 interrupted.
    pub code: u8,
}

/// The built-in scenarios.
pub fn list() -> String {
    let mut s = String::from("built-in scenarios (soma simulate NAME):\n");
    for b in BUILTIN_SCENARIOS {
        let d = if b.name == DEFAULT_SCENARIO {
            " (default)"
        } else {
            ""
        };
        s.push_str(&format!("  {}{d}\n      {}\n", b.name, b.description));
    }
    s
}

/// Run a scenario into `out`.
pub fn simulate(
    scenario: &str,
    out: &Path,
    duration: Option<f64>,
    quiet: bool,
    digits: Option<u64>,
) -> Result<Report, CliError> {
    if let Some(n) = digits.filter(|n| !(1..=MAX_DIGITS as u64).contains(n)) {
        return Err(CliError(format!(
            "--digits {n}: must be a whole number of significant digits from 1 to {MAX_DIGITS}"
        )));
    }
    let mut sc = load_scenario(scenario)?;
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError(format!(
                "--duration {d}: must be a positive number of seconds"
            )));
        }
        sc.settings.duration = d;
    }
    // The step taken: the requested one, or less so that each output time ends a step.
    let fixed = |step: f64| match sc.settings.fixed_step() {
        Some((h, _)) if h != step => {
            format!("fixed step {h} s ({step} s requested, fitted to the output interval)")
        }
        _ => format!("fixed step {step} s"),
    };
    let integrator = match sc.settings.method {
        Method::Rk4 { step } => format!("rk4, {}", fixed(step)),
        Method::SemiImplicitEuler { step } => format!(
            "semi-implicit-euler (semi-implicit Euler, implicit damping, stiffness), {}",
            fixed(step)
        ),
        Method::SemiImplicitEulerAdaptive(t) => format!(
            "semi-implicit-euler-adaptive (semi-implicit Euler, implicit damping, stiffness, step control), rtol {:e}, atol {:e}, steps {} to {} s",
            t.rtol, t.atol, t.min_step, t.max_step
        ),
        Method::Dopri5(t) => format!(
            "dopri5 (Dormand-Prince 5(4), adaptive), rtol {:e}, atol {:e}, max step {} s",
            t.rtol, t.atol, t.max_step
        ),
        Method::Dop853(t) => format!(
            "dop853 (Dormand-Prince 8(5,3), adaptive), rtol {:e}, atol {:e}, max step {} s",
            t.rtol, t.atol, t.max_step
        ),
    };
    let info = RunInfo {
        scenario: sc.name.clone(),
        model: sc.model.name().to_string(),
        description: sc.description.clone(),
        gravity: sc.setup.gravity,
        integrator,
        output_rate: sc.settings.output_rate,
        duration: sc.settings.duration,
    };
    let mut folder = OutputFolder::create(out, &sc.model, &info)?;
    if let Some(n) = digits {
        folder.set_digits(n as usize);
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C while the first is being handled ends the process the usual way.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let bar = if !quiet && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {percent}% ({elapsed} elapsed, {eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(format!("simulating {}", sc.name));
        Some(b)
    } else {
        None
    };
    let total = sc.settings.duration;
    let mut progress = |t: f64| {
        if let Some(b) = &bar {
            b.set_position((1000.0 * t / total).round() as u64);
        }
    };
    let started = std::time::Instant::now();
    let outcome = run(
        &sc.model,
        &sc.setup,
        &sc.initial.configuration,
        sc.initial
            .speeds
            .as_deref()
            .unwrap_or(&vec![0.0; 3 * sc.model.len() + 3]),
        &sc.settings,
        &mut folder,
        &stop,
        &mut progress,
    );
    let wall = started.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (status, code, note) = match outcome {
        Ok(Outcome::Completed { evaluations, steps }) => (
            RunStatus::Completed,
            0,
            format!("completed: {steps} steps, {evaluations} evaluations, {wall:.2} s of computing for {total} s simulated ({:.1}x real time)", total / wall.max(1e-9)),
        ),
        Ok(Outcome::Interrupted { at }) => (RunStatus::Interrupted { at }, 130, format!("interrupted at t = {at} s: the results up to then are kept")),
        Ok(Outcome::Failed { at, error }) => (
            RunStatus::Failed { at, message: error.to_string() },
            1,
            format!("failed: {error}"),
        ),
        Err(e) => {
            // The recorder failed (e.g. a full disk): keep what can be kept.
            let at = folder.samples();
            let _ = folder.finish(RunStatus::Failed { at: 0.0, message: e.to_string() });
            return Err(CliError(format!("{e} (after {at} samples)")));
        }
    };
    let summary = folder.finish(status)?;
    let mut text = summary_text(&summary);
    text.push_str(&format!("\n{note}\nresults in {}\n", out.display()));
    Ok(Report { text, code })
}
