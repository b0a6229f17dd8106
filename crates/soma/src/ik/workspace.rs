//! The fixed data of one fit (the model, the markers used, each body's chain) and the storage
//! reused from frame to frame, so that the per-frame loop allocates nothing.

use super::marker_set::MarkerDef;
#[cfg(test)]
use super::marker_set::MarkerSet;
use super::IkOptions;
use crate::kinematics::{Configuration, Data};
use crate::model::Model;
use nalgebra::Vector3;

/// What does not change from frame to frame.
pub(super) struct Problem<'a> {
    /// The model.
    pub(super) model: &'a Model,
    /// The markers fitted (matched in the file, weight > 0), in set order.
    pub(super) markers: Vec<MarkerDef>,
    /// For each fitted marker, its trajectory's index in the marker file.
    pub(super) columns: Vec<usize>,
    /// For body k at index k-1: the 0-based indices of k and its lower bodies down to body 1.
    pub(super) chains: Vec<Vec<usize>>,
    /// μ, the prior's weight per body, m²/rad².
    pub(super) prior: f64,
}

impl<'a> Problem<'a> {
    /// Every marker of the set with a positive weight, its column its index in the set.
    #[cfg(test)]
    pub(super) fn new(model: &'a Model, set: &MarkerSet, opts: &IkOptions) -> Problem<'a> {
        let picked: Vec<(usize, MarkerDef)> = set
            .markers
            .iter()
            .enumerate()
            .filter(|(_, m)| m.weight > 0.0)
            .map(|(i, m)| (i, m.clone()))
            .collect();
        Problem::from_pairs(model, picked, opts)
    }

    /// The markers `picked` (a file column and a marker each).
    pub(super) fn from_pairs(
        model: &'a Model,
        picked: Vec<(usize, MarkerDef)>,
        opts: &IkOptions,
    ) -> Problem<'a> {
        let chains = model
            .bodies()
            .iter()
            .map(|b| {
                let mut c = vec![b.number - 1];
                let mut k = b.lower;
                while k > 0 {
                    c.push(k - 1);
                    k = model.body(k).map(|x| x.lower).unwrap_or(0);
                }
                c
            })
            .collect();
        let (columns, markers) = picked.into_iter().unzip();
        Problem {
            model,
            markers,
            columns,
            chains,
            prior: opts.prior_weight,
        }
    }
}

/// Storage for one fit, reused for every frame.
pub(super) struct Workspace {
    /// The number of increments, 3 + 3N.
    pub(super) n: usize,
    /// The model's kinematics at the current trial posture.
    pub(super) data: Data,
    /// JᵀWJ + μI, n × n row-major.
    pub(super) h: Vec<f64>,
    /// The damped matrix, factored in place.
    pub(super) a: Vec<f64>,
    /// JᵀWr + μφ.
    pub(super) g: Vec<f64>,
    /// The step.
    pub(super) delta: Vec<f64>,
    /// One marker's three rows of J, 3 × n row-major, zero outside the columns in use.
    pub(super) rows: Vec<f64>,
    /// The columns one marker's rows touch.
    pub(super) cols: Vec<usize>,
    /// Each fitted marker's target this frame, in R, m (`None`: not seen).
    pub(super) targets: Vec<Option<Vector3<f64>>>,
    /// The previous frame's solution (the prior's centre and the start).
    pub(super) previous: Configuration,
    /// A trial posture.
    pub(super) trial: Configuration,
}

impl Workspace {
    /// Storage for `problem`.
    pub(super) fn new(problem: &Problem) -> Workspace {
        let model = problem.model;
        let n = 3 + 3 * model.len();
        Workspace {
            n,
            data: Data::new(model),
            h: vec![0.0; n * n],
            a: vec![0.0; n * n],
            g: vec![0.0; n],
            delta: vec![0.0; n],
            rows: vec![0.0; 3 * n],
            cols: Vec::with_capacity(n),
            targets: vec![None; problem.markers.len()],
            previous: Configuration::reference(model),
            trial: Configuration::reference(model),
        }
    }
}
