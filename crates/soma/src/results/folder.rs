//! The results folder of a run: [`OutputFolder`] records the samples (a
//! [`crate::simulate::Recorder`]) and, at [`OutputFolder::finish`], renames the streamed files,
//! assembles `trajectory.mot`, writes the plots and the summaries.

use super::envelope::{Envelope, Plots};
use super::error::{io_err, OutputError};
use super::files::write_whole;
use super::layout::{FILES, MAX_DIGITS, MOT_BODY};
use super::lock::{Cleanup, FolderLock};
use super::plot::PlotRenderer;
use super::rows::Rows;
use super::stats::{relative_drift, Stats};
use super::summary::{RunInfo, RunStatus, Summary};
use super::text::summary_text;
use crate::model::Model;
use crate::simulate::{Recorder, Sample};
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};

/// An output folder that records the samples of a run (see [`crate::results`]).
pub struct OutputFolder {
    dir: PathBuf,
    info: RunInfo,
    /// 3N + 3.
    n: usize,
    joints: Vec<String>,
    contact_names: Vec<String>,
    pub(crate) rows: Rows,
    stats: Stats,
    plots: Plots,
    broken: Option<(PathBuf, String)>,
    /// Removes the `.partial` files unless finished, and holds the folder's lock.
    cleanup: Cleanup,
}

impl std::fmt::Debug for OutputFolder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputFolder")
            .field("dir", &self.dir)
            .field("samples", &self.stats.samples)
            .finish_non_exhaustive()
    }
}

impl OutputFolder {
    /// Create (or reuse) the folder `dir`, lock it ([`super::LOCK_FILE`];
    /// [`OutputError::Locked`] when another run holds it) and start the streamed files. Files
    /// of an earlier run with the names this folder writes (and their `.partial` files) are
    /// removed first, so that a folder never mixes two runs; other files are left alone. An
    /// empty `dir` (which would mean the current folder) is refused.
    pub fn create(dir: &Path, model: &Model, info: &RunInfo) -> Result<OutputFolder, OutputError> {
        if dir.as_os_str().is_empty() {
            return Err(OutputError::Folder {
                path: dir.to_path_buf(),
                problem: "an empty name would mean the current folder, whose files of these names would be replaced; name a folder".into(),
            });
        }
        fs::create_dir_all(dir).map_err(|e| io_err(dir, "create the folder", e))?;
        let cleanup = Cleanup {
            dir: dir.to_path_buf(),
            done: false,
            _lock: FolderLock::acquire(dir)?,
        };
        remove_earlier_run(dir)?;
        let joints: Vec<String> = model.bodies().iter().map(|b| b.joint.clone()).collect();
        Ok(OutputFolder {
            dir: dir.to_path_buf(),
            info: info.clone(),
            n: 3 * model.len() + 3,
            rows: Rows::create(dir, model, &joints)?,
            joints,
            contact_names: Vec::new(),
            stats: Stats::new(model),
            plots: Plots::new(model.len()),
            broken: None,
            cleanup,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The number of samples recorded so far.
    pub fn samples(&self) -> u64 {
        self.stats.samples
    }

    /// Write the numbers of every CSV file and of `trajectory.mot` (times included) with
    /// `digits` significant digits, as `{:.(digits-1)e}` (e.g. `1.0106000000000000e0` for 17),
    /// instead of the default `{:.9e}` (10 digits; times `{:.9}`). `digits` is taken within
    /// 1..=[`MAX_DIGITS`]; with 17, parsing the text gives back each f64 exactly. For the
    /// samples recorded after the call (call it before the first).
    pub fn set_digits(&mut self, digits: usize) {
        self.rows.digits = Some(digits.clamp(1, MAX_DIGITS));
    }

    /// Check that a sample fits the model and the earlier samples.
    fn check(&self, s: &Sample) -> Result<(), OutputError> {
        let bad = |file: &str, problem: String| OutputError::Sample {
            path: self.dir.join(file),
            problem: format!("the sample at t = {} s: {problem}", s.t),
        };
        let n = self.n;
        for (what, len, file) in [
            ("q", s.q.len(), "trajectory.csv"),
            ("y", s.y.len(), "trajectory.csv"),
            ("joint_moments", s.joint_moments.len(), "joint_moments.csv"),
        ] {
            if len != n {
                return Err(bad(
                    file,
                    format!("{what} has {len} values, the model has 3N+3 = {n}"),
                ));
            }
        }
        let d = s.driver_moments.len();
        if d != n && d != 0 {
            return Err(bad(
                "joint_moments.csv",
                format!("driver_moments has {d} values, the model has 3N+3 = {n} (or 0: none)"),
            ));
        }
        if self.stats.samples > 0 && !self.same_contacts(s) {
            return Err(bad(
                "contacts.csv",
                format!(
                    "its contacts ({}) are not those of the first sample ({})",
                    s.contacts
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    self.contact_names.join(", ")
                ),
            ));
        }
        if let Some(&k) = s
            .singular
            .iter()
            .find(|&&k| k == 0 || k > self.joints.len())
        {
            return Err(bad(
                "trajectory.csv",
                format!(
                    "singular names body {k}, the model has bodies 1..={}",
                    self.joints.len()
                ),
            ));
        }
        Ok(())
    }

    /// Whether the sample's contacts are those of the first sample, in the same order.
    fn same_contacts(&self, s: &Sample) -> bool {
        s.contacts.len() == self.contact_names.len()
            && s.contacts
                .iter()
                .zip(&self.contact_names)
                .all(|(c, name)| &c.name == name)
    }

    fn first_sample(&mut self, s: &Sample) -> Result<(), OutputError> {
        self.contact_names = s.contacts.iter().map(|c| c.name.clone()).collect();
        self.plots.contact_fz = s.contacts.iter().map(|_| Envelope::new()).collect();
        self.rows.contacts_header(&self.contact_names)?;
        self.stats.first_sample(s);
        Ok(())
    }

    /// Close the folder: rename the streamed files to their final names, assemble
    /// `trajectory.mot`, draw the plots with `plots` (soma's are `crate::view::ResultPlots`)
    /// and write the summaries (`summary.json` last).
    pub fn finish(
        self,
        status: RunStatus,
        plots: &dyn PlotRenderer,
    ) -> Result<Summary, OutputError> {
        if let Some((path, message)) = self.broken {
            return Err(OutputError::Incomplete { path, message });
        }
        let OutputFolder {
            dir,
            info,
            joints,
            rows,
            stats,
            plots: series,
            mut cleanup,
            ..
        } = self;
        rows.finish(&dir, &info, stats.samples)?;
        let summary = stats.into_summary(info, status, &joints);
        write_plots_and_summaries(&dir, plots, &series, &summary)?;
        cleanup.done = true;
        drop(cleanup);
        Ok(summary)
    }
}

/// Remove the files of an earlier run with the names a folder writes, and their `.partial`
/// files.
fn remove_earlier_run(dir: &Path) -> Result<(), OutputError> {
    for name in FILES.iter().map(|f| f.0).chain([MOT_BODY]) {
        for p in [dir.join(name), dir.join(format!("{name}.partial"))] {
            match fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(io_err(&p, "remove the earlier", e)),
            }
        }
    }
    Ok(())
}

/// The plots (drawn by `renderer`), `summary.txt` and `summary.json` (last), each written
/// atomically; then the folder synced.
fn write_plots_and_summaries(
    dir: &Path,
    renderer: &dyn PlotRenderer,
    plots: &Plots,
    summary: &Summary,
) -> Result<(), OutputError> {
    let files = renderer
        .render(plots, summary)
        .map_err(|f| OutputError::Plot {
            path: dir.join(f.file),
            message: f.message,
        })?;
    for (name, svg) in files {
        write_whole(dir, name, svg.as_bytes())?;
    }
    write_whole(dir, "summary.txt", summary_text(summary).as_bytes())?;
    let json_path = dir.join("summary.json");
    let mut json = serde_json::to_string_pretty(summary).map_err(|e| OutputError::Json {
        path: json_path,
        message: e.to_string(),
    })?;
    json.push('\n');
    write_whole(dir, "summary.json", json.as_bytes())?;
    // Make the renames durable; not every file system can sync a folder, so this is best
    // effort (every file itself is already synced).
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

impl Recorder for OutputFolder {
    type Error = OutputError;

    /// Write one sample's rows. A sample that does not fit the model (wrong lengths) or the
    /// first sample (other contacts) is refused with nothing written. After a failed write the
    /// folder is broken: later samples are refused and `finish` keeps the `.partial` files.
    fn record(&mut self, s: &Sample) -> Result<(), OutputError> {
        if let Some((path, message)) = &self.broken {
            return Err(OutputError::Incomplete {
                path: path.clone(),
                message: message.clone(),
            });
        }
        self.check(s)?;
        let first = self.stats.samples == 0;
        let written = if first { self.first_sample(s) } else { Ok(()) }
            .and_then(|()| self.rows.write(s, self.stats.e0));
        if let Err(e) = written {
            let path = match &e {
                OutputError::Io { path, .. } => path.clone(),
                _ => self.dir.clone(),
            };
            self.broken = Some((path, e.to_string()));
            return Err(e);
        }
        self.stats.update(s);
        let drift = relative_drift(self.stats.e0, s.energy.total);
        self.plots.update(s, drift);
        Ok(())
    }

    /// The results files print no speed rates.
    fn needs_rates(&self) -> bool {
        false
    }
}
