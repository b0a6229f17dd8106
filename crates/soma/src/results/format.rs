//! The number formats of the streamed files: `{:.9e}` for values and `{:.9}` for times by
//! default (fast kernels, [`super::sci`]), or a chosen number of significant digits.

use super::sci;
use std::io::Write as _;

/// A value in the files' number format (`{:.9e}`, or with `digits` significant digits
/// `{:.(digits-1)e}`), after the separator `sep`.
pub(crate) fn push_num(line: &mut Vec<u8>, sep: u8, v: f64, digits: Option<usize>) {
    let v = v + 0.0; // -0 is written as 0
    line.push(sep);
    match digits {
        None => sci::push_sci9(line, v),
        Some(d) => push_digits(line, v, d),
    }
}

/// A time in the files' time format (`{:.9}`, or with `digits` significant digits as
/// [`push_num`] writes the values).
pub(crate) fn push_time(line: &mut Vec<u8>, t: f64, digits: Option<usize>) {
    match digits {
        None => sci::push_fixed9(line, t + 0.0),
        Some(d) => push_digits(line, t + 0.0, d),
    }
}

/// v as `{:.(digits-1)e}` (the standard library's exact, correctly rounded formatting).
pub(crate) fn push_digits(line: &mut Vec<u8>, v: f64, digits: usize) {
    let _ = write!(line, "{:.*e}", digits.saturating_sub(1), v);
}
