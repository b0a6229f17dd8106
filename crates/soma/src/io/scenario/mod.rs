//! Scenario files (TOML; documented in docs/scenario-format.md, schema in
//! docs/scenario.schema.json) and the built-in scenarios: the text becomes a
//! [`crate::simulate::Setup`] with its model, initial state and run settings; the engine knows
//! no file format.

mod error;
mod parse;
mod raw;
mod values;

pub use error::{ScenarioError, ScenarioErrorKind};

use crate::io::model_file::ModelSource;
use crate::io::read::{read_text, resolve_source, ReadError, Source, BUILTIN_PREFIX, TEXT_CAP};
use crate::model::Model;
use crate::pose::Pose;
use crate::simulate::{RunSettings, Setup};
use std::path::Path;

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

/// The default scenario's name.
pub const DEFAULT_SCENARIO: &str = "fall";

/// Load a scenario by the one rule of [`resolve_source`]: `builtin:NAME` is a built-in only; a
/// bare name is a regular file of that name if there is one, else the built-in of that name (a
/// directory, e.g. a results folder `fall`, does not shadow the built-in `fall`).
pub fn load_scenario(arg: &str) -> Result<Scenario, ScenarioError> {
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
    match resolve_source(arg, None, |n| builtin(n).is_some()) {
        Source::Builtin(name) => match builtin(name) {
            Some(b) => parse_scenario(b.text, Some(&format!("{BUILTIN_PREFIX}{}", b.name)), None),
            None => Err(unknown(false)),
        },
        Source::File(path) => {
            let text = read_text(&path, TEXT_CAP).map_err(|e| match e {
                ReadError::NotFound => unknown(true),
                e => error(ScenarioErrorKind::Read(e)),
            })?;
            parse_scenario(&text, Some(arg), path.parent())
        }
    }
}

/// Parse a scenario's text. `file` names it in errors; `dir` resolves a relative model path.
pub fn parse_scenario(
    text: &str,
    file: Option<&str>,
    dir: Option<&Path>,
) -> Result<Scenario, ScenarioError> {
    parse::scenario(text, file, dir)
}

#[cfg(test)]
mod tests;
