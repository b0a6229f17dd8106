//! The streamed files of a results folder: their headers, and one row of each per sample.

use super::error::OutputError;
use super::files::open;
use super::format::{push_num, push_time};
use super::layout::{
    contacts_header, joint_moments_header, mot_columns, trajectory_header, ENERGY_HEADER,
    MOMENTUM_HEADER, MOT_BODY,
};
use super::mot::assemble_mot;
use super::stats::energy_row;
use super::summary::RunInfo;
use crate::io::atomic::Stream;
use crate::io::import::{angles_about_axes, clinical_sequences, sequences_value, SEQUENCE_KEY};
use crate::model::{to_opensim, Model};
use crate::rotation::{bryant_matrix, Sequence};
use crate::simulate::Sample;
use nalgebra::Vector3;
use std::path::Path;

/// The streamed files and the buffers of the row being written.
pub(crate) struct Rows {
    pub(crate) trajectory: Stream,
    pub(crate) mot_body: Stream,
    pub(crate) joint_moments: Stream,
    pub(crate) contacts: Stream,
    pub(crate) energy: Stream,
    pub(crate) momentum: Stream,
    /// 3N + 3.
    n: usize,
    /// The row being written.
    line: Vec<u8>,
    /// The trajectory's Bryant angles (deg) of the sample, each after a ','.
    angles: Vec<u8>,
    /// Each body's angle sequence in `trajectory.mot` (the clinical ones: `YXZ` at the
    /// hips, knees and elbows; io::import::soma_mot).
    sequences: Vec<Sequence>,
    /// The header line of the sequences (`soma_angle_sequences=...`).
    sequences_line: String,
    /// The previous sample's `trajectory.mot` angles (rad; NaN before the first), which the
    /// next ones are unwrapped against.
    mot_previous: Vec<f64>,
    /// Significant digits of the numbers; None: the default formats.
    pub(crate) digits: Option<usize>,
}

impl Rows {
    /// Start the streamed files in `dir` for `model` (joints `joints`, body order) and write
    /// their headers, but that of `contacts.csv`, which needs the contacts' names
    /// ([`Rows::contacts_header`]).
    pub(crate) fn create(
        dir: &Path,
        model: &Model,
        joints: &[String],
    ) -> Result<Rows, OutputError> {
        let n = 3 * model.len() + 3;
        let header = trajectory_header(model, joints);
        let capacity = header.len().max(64 * n);
        let mut trajectory = open(dir, "trajectory.csv")?;
        trajectory.write(header.as_bytes())?;
        let mut mot_body = open(dir, MOT_BODY)?;
        mot_body.write(mot_columns(model).as_bytes())?;
        let mut joint_moments = open(dir, "joint_moments.csv")?;
        joint_moments.write(joint_moments_header(joints).as_bytes())?;
        let contacts = open(dir, "contacts.csv")?;
        let mut energy = open(dir, "energy.csv")?;
        energy.write(ENERGY_HEADER.as_bytes())?;
        let mut momentum = open(dir, "momentum.csv")?;
        momentum.write(MOMENTUM_HEADER.as_bytes())?;
        Ok(Rows {
            trajectory,
            mot_body,
            joint_moments,
            contacts,
            energy,
            momentum,
            n,
            line: Vec::with_capacity(capacity),
            angles: Vec::with_capacity(16 * n),
            sequences_line: format!(
                "{SEQUENCE_KEY}={}\n",
                sequences_value(model, &clinical_sequences(model))
            ),
            sequences: clinical_sequences(model),
            mot_previous: vec![f64::NAN; n - 3],
            digits: None,
        })
    }

    /// Write the header of `contacts.csv` for the contacts named `names`.
    pub(crate) fn contacts_header(&mut self, names: &[String]) -> Result<(), OutputError> {
        Ok(self.contacts.write(contacts_header(names).as_bytes())?)
    }

    /// Rename the streamed files to their final names and assemble `trajectory.mot` of
    /// `samples` rows (run `info`).
    pub(crate) fn finish(
        mut self,
        dir: &Path,
        info: &RunInfo,
        samples: u64,
    ) -> Result<(), OutputError> {
        if samples == 0 {
            // No sample named the contacts: a header without them.
            self.contacts_header(&[])?;
        }
        for s in [
            self.trajectory,
            self.joint_moments,
            self.contacts,
            self.energy,
            self.momentum,
        ] {
            s.commit()?;
        }
        assemble_mot(
            dir,
            self.mot_body,
            info,
            samples,
            self.n + 1,
            &self.sequences_line,
        )
    }

    /// Write the sample's row of every streamed file; `e0` is the run's initial total energy.
    pub(crate) fn write(&mut self, s: &Sample, e0: Option<f64>) -> Result<(), OutputError> {
        // The angles (deg) appear in both trajectory files: formatted once.
        self.angles.clear();
        for &v in &s.q[3..] {
            push_num(&mut self.angles, b',', v.to_degrees(), self.digits);
        }
        self.trajectory(s)?;
        self.mot(s)?;
        self.joint_moments(s)?;
        self.contacts(s)?;
        self.energy(s, e0)?;
        self.momentum(s)
    }

    fn trajectory(&mut self, s: &Sample) -> Result<(), OutputError> {
        let d = self.digits;
        let line = &mut self.line;
        start(line, s.t, d);
        for &v in &s.q[..3] {
            push_num(line, b',', v, d);
        }
        line.extend_from_slice(&self.angles);
        for &v in s.y {
            push_num(line, b',', v, d);
        }
        line.push(b'\n');
        Ok(self.trajectory.write(line)?)
    }

    /// trajectory.mot: root position mapped to OpenSim's axes (see `to_opensim`); each body's
    /// angles about X, Y, Z in its sequence ([`Rows::sequences`]), unwrapped against the
    /// previous sample's. Allocates nothing.
    fn mot(&mut self, s: &Sample) -> Result<(), OutputError> {
        let d = self.digits;
        let line = &mut self.line;
        start(line, s.t, d);
        let r = to_opensim(Vector3::new(s.q[0], s.q[1], s.q[2]));
        for v in r.iter() {
            push_num(line, b'\t', *v, d);
        }
        let tau = std::f64::consts::TAU;
        for (b, seq) in self.sequences.iter().enumerate() {
            let q = &s.q[3 + 3 * b..6 + 3 * b];
            let xyz = match seq {
                Sequence::XYZ => [q[0], q[1], q[2]],
                _ => angles_about_axes(*seq, &bryant_matrix(q[0], q[1], q[2]))
                    .unwrap_or([q[0], q[1], q[2]]),
            };
            for (a, mut v) in xyz.into_iter().enumerate() {
                let prev = &mut self.mot_previous[3 * b + a];
                if prev.is_finite() {
                    v -= tau * ((v - *prev) / tau).round();
                }
                *prev = v;
                push_num(line, b'\t', v.to_degrees(), d);
            }
        }
        line.push(b'\n');
        Ok(self.mot_body.write(line)?)
    }

    fn joint_moments(&mut self, s: &Sample) -> Result<(), OutputError> {
        let (d, n) = (self.digits, self.n);
        let line = &mut self.line;
        start(line, s.t, d);
        for &v in s.joint_moments {
            push_num(line, b',', v, d);
        }
        if s.driver_moments.is_empty() {
            for _ in 0..n {
                push_num(line, b',', 0.0, d);
            }
        } else {
            for &v in s.driver_moments {
                push_num(line, b',', v, d);
            }
        }
        line.push(b'\n');
        Ok(self.joint_moments.write(line)?)
    }

    fn contacts(&mut self, s: &Sample) -> Result<(), OutputError> {
        let d = self.digits;
        let line = &mut self.line;
        start(line, s.t, d);
        let mut total = Vector3::zeros();
        for c in s.contacts {
            for v in c.force.iter().chain(c.point.iter()) {
                push_num(line, b',', *v, d);
            }
            push_num(line, b',', c.depth, d);
            total += c.force;
        }
        for v in total.iter() {
            push_num(line, b',', *v, d);
        }
        line.push(b'\n');
        Ok(self.contacts.write(line)?)
    }

    fn energy(&mut self, s: &Sample, e0: Option<f64>) -> Result<(), OutputError> {
        let d = self.digits;
        let line = &mut self.line;
        start(line, s.t, d);
        for v in energy_row(&s.energy, e0) {
            push_num(line, b',', v, d);
        }
        line.push(b'\n');
        Ok(self.energy.write(line)?)
    }

    fn momentum(&mut self, s: &Sample) -> Result<(), OutputError> {
        let d = self.digits;
        let line = &mut self.line;
        start(line, s.t, d);
        let h = s.angular_momentum;
        for v in s
            .mass_center
            .iter()
            .chain(s.linear_momentum.iter())
            .chain(h.iter())
        {
            push_num(line, b',', *v, d);
        }
        push_num(line, b',', h.norm(), d);
        line.push(b'\n');
        Ok(self.momentum.write(line)?)
    }
}

/// Start a row at time `t`.
fn start(line: &mut Vec<u8>, t: f64, digits: Option<usize>) {
    line.clear();
    push_time(line, t, digits);
}
