//! Reading back a results folder of `soma simulate` (see [`crate::simulate::output`]): the
//! model's name, source and content hash from `summary.json` (and the model itself,
//! [`ResultsFolder::run_model`]), the motion from `trajectory.csv` (root position in m,
//! Bryant angles of each body relative to its lower body in deg), and the columns of every CSV
//! file, for plots.

use super::ViewError;
use crate::io::model_file::{content_hash, parse_model, Syntax, BUILTIN_PREFIX};
use crate::io::read::{read_text, DATA_CAP, TEXT_CAP};
use crate::kinematics::{coordinate_names, Configuration};
use crate::model::Model;
use crate::motion::Motion;
use std::path::{Path, PathBuf};

/// One CSV file of the folder, by columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file.
    pub path: PathBuf,
    /// The column names of the header, e.g. `time_s`, `left_knee.beta_deg`.
    pub names: Vec<String>,
    /// The values of each column, in the order of `names`.
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    /// The values of a column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// A results folder, read.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultsFolder {
    /// The folder.
    pub dir: PathBuf,
    /// The model named by `summary.json` (`run.model`), when the file is there.
    pub model: Option<String>,
    /// Where the run's model came from (`run.model_source`: `builtin:NAME` or a model file's
    /// absolute path), when `summary.json` records it.
    pub model_source: Option<String>,
    /// The content hash of the run's model text (`run.model_hash`, `fnv1a64:...`), when
    /// `summary.json` records it.
    pub model_hash: Option<String>,
    /// The scenario named by `summary.json` (`run.scenario`), when the file is there.
    pub scenario: Option<String>,
    /// The CSV files present, in the order trajectory, joint moments, contacts, energy,
    /// momentum.
    pub tables: Vec<Table>,
}

/// The CSV files a results folder may hold.
pub const CSV_FILES: [&str; 5] = [
    "trajectory.csv",
    "joint_moments.csv",
    "contacts.csv",
    "energy.csv",
    "momentum.csv",
];

/// Read a CSV file of the folder's format: a header of names, then rows of numbers, all of the
/// header's length.
pub fn read_table(path: &Path) -> Result<Table, ViewError> {
    let text = read_text(path, DATA_CAP).map_err(|e| ViewError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |line: usize, message: String| ViewError::Csv {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = match lines.next() {
        Some((_, h)) if !h.trim().is_empty() => h,
        _ => return Err(bad(1, "the file is empty: no header".into())),
    };
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let mut columns = vec![Vec::new(); names.len()];
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != names.len() {
            return Err(bad(
                i + 1,
                format!(
                    "{} fields, the header has {} (a truncated or damaged file?)",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        for (j, f) in fields.iter().enumerate() {
            let v: f64 = f.trim().parse().map_err(|_| {
                bad(
                    i + 1,
                    format!("column {} ({}): '{}' is not a number", j + 1, names[j], f),
                )
            })?;
            columns[j].push(v);
        }
    }
    if columns.is_empty() || columns[0].is_empty() {
        return Err(bad(2, "no rows after the header".into()));
    }
    Ok(Table {
        path: path.to_path_buf(),
        names,
        columns,
    })
}

/// Read a results folder: `summary.json` if present, and every CSV file present;
/// `trajectory.csv` must be there.
pub fn read_results(dir: &Path) -> Result<ResultsFolder, ViewError> {
    if !dir.exists() {
        return Err(ViewError::MissingFolder(dir.to_path_buf()));
    }
    if !dir.is_dir() {
        return Err(ViewError::NotAFolder(dir.to_path_buf()));
    }
    let trajectory = dir.join(CSV_FILES[0]);
    if !trajectory.is_file() {
        return Err(ViewError::MissingFile(trajectory));
    }
    let mut tables = Vec::new();
    for name in CSV_FILES {
        let p = dir.join(name);
        if p.is_file() {
            tables.push(read_table(&p)?);
        }
    }
    let (mut model, mut scenario, mut model_source, mut model_hash) = (None, None, None, None);
    let summary = dir.join("summary.json");
    if summary.is_file() {
        let text = read_text(&summary, TEXT_CAP).map_err(|e| ViewError::Io {
            path: summary.clone(),
            message: e.to_string(),
        })?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| ViewError::Summary {
            path: summary.clone(),
            message: e.to_string(),
        })?;
        let get = |k: &str| {
            v.get("run")
                .and_then(|r| r.get(k))
                .and_then(|m| m.as_str())
                .map(str::to_string)
        };
        model = get("model");
        scenario = get("scenario");
        model_source = get("model_source");
        model_hash = get("model_hash");
        if model.is_none() {
            return Err(ViewError::Summary {
                path: summary,
                message: "no run.model".into(),
            });
        }
    }
    Ok(ResultsFolder {
        dir: dir.to_path_buf(),
        model,
        model_source,
        model_hash,
        scenario,
        tables,
    })
}

impl ResultsFolder {
    /// The model the run used: the built-in or the model file that `summary.json` names
    /// (`run.model_source`), if its content hash is still the run's (`run.model_hash`).
    /// Refused, naming the source and both hashes, when the built-in or the file has changed
    /// since the run, when the file cannot be read, and when `summary.json` does not record
    /// the source (a folder without a summary, or of an older soma).
    pub fn run_model(&self) -> Result<Model, ViewError> {
        let summary = self.dir.join("summary.json");
        let refuse = |message: String| ViewError::Summary {
            path: summary.clone(),
            message,
        };
        let name = self.model.as_deref().unwrap_or("?");
        let (Some(source), Some(hash)) = (&self.model_source, &self.model_hash) else {
            return Err(refuse(if summary.is_file() {
                format!(
                    "records no run.model_source and run.model_hash (written by an older soma), so which model '{name}' the run used is unknown; give the model to draw explicitly (soma view MODEL --result DIR)"
                )
            } else {
                "missing, so the run's model is unknown; give the model to draw explicitly (soma view MODEL --result DIR)".into()
            }));
        };
        let (text, syntax, label): (std::borrow::Cow<str>, Syntax, String) = match source
            .strip_prefix(BUILTIN_PREFIX)
        {
            Some(b) => {
                let builtin = crate::anthropometry::builtin(b).ok_or_else(|| {
                        refuse(format!(
                            "the run used the built-in model '{b}' (run.model_source), which this soma does not have; give the model to draw explicitly (soma view MODEL --result DIR)"
                        ))
                    })?;
                (builtin.text.into(), Syntax::Toml, source.clone())
            }
            None => {
                let path = Path::new(source);
                let text = read_text(path, TEXT_CAP).map_err(|e| {
                        refuse(format!(
                            "the run's model file {source} (run.model_source) cannot be read: {e}; give the model to draw explicitly (soma view MODEL --result DIR)"
                        ))
                    })?;
                (text.into(), Syntax::from_path(path), source.clone())
            }
        };
        let now = content_hash(text.as_bytes());
        if &now != hash {
            return Err(refuse(format!(
                "the run's model {source} (run.model_source) has changed since the run: its content hash is {now}, the run's was {hash} (run.model_hash); give the model to draw explicitly (soma view MODEL --result DIR)"
            )));
        }
        parse_model(&text, syntax, Some(&label)).map_err(|e| refuse(e.to_string()))
    }

    /// A table by file name, e.g. `energy.csv`.
    pub fn table(&self, file: &str) -> Option<&Table> {
        self.tables
            .iter()
            .find(|t| t.path.file_name().is_some_and(|n| n == file))
    }

    /// The motion of `trajectory.csv` for `model`: the columns `root.x_m`, `root.y_m`,
    /// `root.z_m` and `<joint>.alpha_deg`, `.beta_deg`, `.gamma_deg` of each body, by name.
    pub fn motion(&self, model: &Model) -> Result<Motion, ViewError> {
        let t = self
            .table(CSV_FILES[0])
            .ok_or_else(|| ViewError::MissingFile(self.dir.join(CSV_FILES[0])))?;
        let missing = |column: String| ViewError::MissingColumn {
            path: t.path.clone(),
            column,
            model: model.name().to_string(),
        };
        let time = t.column("time_s").ok_or_else(|| missing("time_s".into()))?;
        let mut cols = Vec::new();
        for (i, n) in coordinate_names(model).iter().enumerate() {
            let (name, scale) = if i < 3 {
                (format!("{n}_m"), 1.0)
            } else {
                (format!("{n}_deg"), std::f64::consts::PI / 180.0)
            };
            let c = t.column(&name).ok_or_else(|| missing(name.clone()))?;
            cols.push((c, scale));
        }
        let mut frames = Vec::with_capacity(time.len());
        let mut q = vec![0.0; cols.len()];
        for row in 0..time.len() {
            for (j, (c, s)) in cols.iter().enumerate() {
                q[j] = c[row] * s;
            }
            let cfg = Configuration::from_coordinates(model, &q).map_err(|e| ViewError::Row {
                path: t.path.clone(),
                line: row + 2,
                message: e.to_string(),
            })?;
            frames.push(cfg);
        }
        let source = match &self.scenario {
            Some(s) => format!("{} (scenario {s})", t.path.display()),
            None => t.path.display().to_string(),
        };
        let motion = Motion {
            source,
            time_s: time.to_vec(),
            frames,
        };
        motion.validate(model).map_err(|e| ViewError::Motion {
            source_name: t.path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(motion)
    }
}
