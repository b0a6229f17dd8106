//! Scenario files (TOML; documented in docs/scenario-format.md, schema in
//! docs/scenario.schema.json) and the built-in scenarios: the text becomes a
//! [`crate::simulate::Setup`] with its model, initial state and run settings; the engine knows
//! no file format.

mod error;
mod lean;
pub mod overrides;
mod parse;
mod raw;
mod values;

pub use error::{ScenarioError, ScenarioErrorKind};

use crate::inverse_motion::InverseSettings;
use crate::io::model_file::ModelSource;
use crate::io::read::{read_text, resolve_source, ReadError, Source, BUILTIN_PREFIX, TEXT_CAP};
use crate::model::Model;
use crate::pose::Pose;
use crate::simulate::{RunSettings, Setup};
use std::path::{Path, PathBuf};

/// A loaded scenario: the model, what acts on it, where it starts and how to integrate.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// One paragraph on what it shows.
    pub description: String,
    /// The model.
    pub model: Model,
    /// Where the model came from (a built-in or a file's absolute path) and the content hash
    /// of its text.
    pub model_source: ModelSource,
    /// Forces, drivers, contacts.
    pub setup: Setup,
    /// The initial posture and speeds.
    pub initial: Pose,
    /// Duration, output rate, integrator.
    pub settings: RunSettings,
}

impl Scenario {
    /// The settings of the inverse dynamics of a motion of `model` under this scenario's
    /// gravity and timed loads (`soma inverse --motion --loads-from`), low-pass filtered at
    /// `cutoff_hz` (None: no filter). Refused when the scenario's model has another number of
    /// bodies than `model`.
    pub fn inverse_settings(
        &self,
        model: &Model,
        cutoff_hz: Option<f64>,
    ) -> Result<InverseSettings, String> {
        if self.model.len() != model.len() {
            return Err(format!(
                "its model has {} bodies, the model {} has {}",
                self.model.len(),
                model.name(),
                model.len()
            ));
        }
        Ok(InverseSettings {
            cutoff_hz,
            gravity: self.setup.gravity,
            loads: self.setup.loads.clone(),
            measured: None,
        })
    }
}

/// A built-in scenario: name, description, file text.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinScenario {
    /// The name a user types.
    pub name: &'static str,
    /// One line.
    pub description: &'static str,
    /// The scenario file.
    pub text: &'static str,
}

/// The built-in scenarios, the default first.
pub const BUILTIN_SCENARIOS: &[BuiltinScenario] = &[
    BuiltinScenario {
        name: "fall",
        description: "a passive body with joint spring-dampers and limits falls from standing onto the ground",
        text: include_str!("../../../../../data/scenarios/fall.toml"),
    },
    BuiltinScenario {
        name: "self-rotation",
        description: "a free-floating body in zero gravity turns itself by arm motions; its angular momentum stays zero",
        text: include_str!("../../../../../data/scenarios/self-rotation.toml"),
    },
    BuiltinScenario {
        name: "drop",
        description: "a body dropped flat from 1 m lands on the ground",
        text: include_str!("../../../../../data/scenarios/drop.toml"),
    },
    BuiltinScenario {
        name: "lift",
        description: "a prescribed lifting motion (inverse dynamics): the lumbar and shoulder moments it takes",
        text: include_str!("../../../../../data/scenarios/lift.toml"),
    },
];

/// The top-level keys of a scenario file (docs/scenario-format.md), each with whether its value
/// is a table (`[integrator]`, `[initial]`, `[joints.NAME]`, `[contact]`).
pub const SCENARIO_KEYS: &[(&str, bool)] = &[
    ("name", false),
    ("description", false),
    ("model", false),
    ("duration", false),
    ("output_rate", false),
    ("gravity", false),
    ("units", false),
    ("integrator", true),
    ("initial", true),
    ("initial_speeds", false),
    ("hold_undriven", false),
    ("joints", true),
    ("driver", false),
    ("contact", true),
    ("external_force", false),
];

/// The default scenario's name.
pub const DEFAULT_SCENARIO: &str = "fall";

/// Load a scenario by the one rule of [`resolve_source`] ([`scenario_text`]).
pub fn load_scenario(arg: &str) -> Result<Scenario, ScenarioError> {
    let text = scenario_text(arg)?;
    parse_scenario(&text.text, Some(&text.file), text.dir.as_deref())
}

/// The text of a scenario argument, before it is parsed: what [`parse_scenario`] takes.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioText {
    /// The scenario file's text.
    pub text: String,
    /// What names it in errors: `builtin:NAME`, or the argument (a path).
    pub file: String,
    /// The folder that resolves a relative model path (a file's folder; None for a built-in).
    pub dir: Option<PathBuf>,
}

/// The text of the scenario `arg` by the one rule of [`resolve_source`]: `builtin:NAME` is a
/// built-in only; a bare name is a regular file of that name if there is one, else the
/// built-in of that name (a directory, e.g. a results folder `fall`, does not shadow the
/// built-in `fall`).
pub fn scenario_text(arg: &str) -> Result<ScenarioText, ScenarioError> {
    scenario_text_in(arg, None)
}

/// [`scenario_text`] with a relative path taken from `dir` (a study's scenario, beside the
/// study file).
pub fn scenario_text_in(arg: &str, dir: Option<&Path>) -> Result<ScenarioText, ScenarioError> {
    let builtin = |name: &str| {
        BUILTIN_SCENARIOS
            .iter()
            .find(|b| b.name.eq_ignore_ascii_case(name.trim()))
    };
    let error = |kind: ScenarioErrorKind| ScenarioError::new(kind).in_file(Some(arg));
    let unknown = |file_checked: bool| {
        error(ScenarioErrorKind::Rule(format!(
            "{}not a built-in scenario (built-ins: {})",
            if file_checked {
                "no such file, and "
            } else {
                ""
            },
            BUILTIN_SCENARIOS
                .iter()
                .map(|b| b.name)
                .collect::<Vec<_>>()
                .join(", ")
        )))
    };
    match resolve_source(arg, dir, |n| builtin(n).is_some()) {
        Source::Builtin(name) => match builtin(name) {
            Some(b) => Ok(ScenarioText {
                text: b.text.to_string(),
                file: format!("{BUILTIN_PREFIX}{}", b.name),
                dir: None,
            }),
            None => Err(unknown(false)),
        },
        Source::File(path) => {
            let text = read_text(&path, TEXT_CAP).map_err(|e| match e {
                ReadError::NotFound => unknown(true),
                e => error(ScenarioErrorKind::Read(e)),
            })?;
            Ok(ScenarioText {
                text,
                file: arg.to_string(),
                dir: path.parent().map(Path::to_path_buf),
            })
        }
    }
}

/// Parse a scenario's text. `file` names it in errors; `dir` resolves a relative model path.
pub fn parse_scenario(
    text: &str,
    file: Option<&str>,
    dir: Option<&Path>,
) -> Result<Scenario, ScenarioError> {
    parse::scenario(text, file, dir, None)
}

/// Parse a scenario's text for the given model instead of the one its `model` key names (the
/// key is then not read): the bodies and joints of its initial state, joints, drivers,
/// contacts and loads are those of `model`, recorded as coming from `source`.
pub fn parse_scenario_with_model(
    text: &str,
    file: Option<&str>,
    dir: Option<&Path>,
    model: Model,
    source: ModelSource,
) -> Result<Scenario, ScenarioError> {
    parse::scenario(text, file, dir, Some((model, source)))
}

#[cfg(test)]
mod tests;
