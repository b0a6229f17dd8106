//! A vector of generalized quantities being set entry by entry, with the checks of each entry.

use super::{body_label, PostureError, MAX_ROOT_POSITION};
use crate::model::{coordinate_names, Model, StateLayout};
use std::ops::Range;

/// Check a list of numbers: exactly `expected` entries, all finite.
pub(crate) fn check_list(
    values: &[f64],
    expected: usize,
    what: &'static str,
) -> Result<(), PostureError> {
    if values.len() != expected {
        return Err(PostureError::WrongCount {
            what,
            expected,
            found: values.len(),
        });
    }
    check_finite(values)
}

/// Check that every number is finite.
fn check_finite(values: &[f64]) -> Result<(), PostureError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PostureError::NotFinite {
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// A vector of generalized quantities (q, y, ẏ or τ: length 3N + 3, in the order of
/// [`StateLayout`]) being filled, with the origin (a key path) that set each entry, so that an
/// entry set twice is refused.
pub(crate) struct Slots {
    /// The values, SI.
    pub(crate) values: Vec<f64>,
    /// The key path that set each entry, if one did.
    pub(crate) seen: Vec<Option<String>>,
}

impl Slots {
    /// All zeros, none set, for a model of this layout.
    pub(crate) fn new(layout: StateLayout) -> Slots {
        Slots {
            values: vec![0.0; layout.dof()],
            seen: vec![None; layout.dof()],
        }
    }

    /// Set the entries `at` to `values` (checked: as many, finite) times `factor`, from
    /// `origin`, over what was there.
    pub(crate) fn set_range(
        &mut self,
        at: Range<usize>,
        values: &[f64],
        what: &'static str,
        factor: f64,
        origin: &str,
    ) -> Result<(), PostureError> {
        check_list(values, at.len(), what)?;
        for (i, v) in at.zip(values) {
            self.values[i] = v * factor;
            self.seen[i] = Some(origin.to_string());
        }
        Ok(())
    }

    /// Set body k's three entries (checked: three, finite) times `factor`, from `origin`,
    /// refusing a body already set.
    pub(crate) fn set_body(
        &mut self,
        model: &Model,
        k: usize,
        values: &[f64],
        what: &'static str,
        factor: f64,
        origin: &str,
    ) -> Result<(), PostureError> {
        check_list(values, 3, what)?;
        let at = model.layout().joint(k);
        if let Some(first) = self.seen[at.clone()].iter().flatten().next() {
            return Err(PostureError::Duplicate {
                what: body_label(model, k),
                first: first.clone(),
            });
        }
        self.set_range(at, values, what, factor, origin)
    }

    /// Set the coordinate at `index` (checked: finite) times `factor`, from `origin`,
    /// refusing one already set.
    pub(crate) fn set_one(
        &mut self,
        model: &Model,
        index: usize,
        value: f64,
        factor: f64,
        origin: &str,
    ) -> Result<(), PostureError> {
        check_finite(&[value])?;
        if let Some(first) = &self.seen[index] {
            return Err(PostureError::Duplicate {
                what: format!("coordinate {}", coordinate_names(model)[index]),
                first: first.clone(),
            });
        }
        self.values[index] = value * factor;
        self.seen[index] = Some(origin.to_string());
        Ok(())
    }

    /// The first root translation entry beyond [`MAX_ROOT_POSITION`] (or NaN): the key path
    /// that set it (if one did) and the error.
    pub(crate) fn root_out_of_range(&self) -> Option<(Option<&str>, PostureError)> {
        let i = (0..3)
            .find(|&i| self.values[i].is_nan() || self.values[i].abs() > MAX_ROOT_POSITION)?;
        Some((
            self.seen[i].as_deref(),
            PostureError::OutOfRange {
                value: self.values[i],
                max: MAX_ROOT_POSITION,
            },
        ))
    }
}
