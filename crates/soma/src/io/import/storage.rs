//! OpenSim Storage files (`.mot`, `.sto`): a header ending in `endheader`, a line of column
//! labels, then one row of numbers per sample, the first column the time in s.
//!
//! Two header styles are read:
//!
//! - OpenSim 4: an optional first line with the name, then `key=value` lines (`version=1`,
//!   `nRows=N`, `nColumns=M`, `inDegrees=yes|no`, and others that are kept as text), free
//!   text, `endheader`.
//! - SIMM / OpenSim 3: the first line the file name, then `datacolumns M`, `datarows N`,
//!   `range a b` (any of them), free text, `endheader`.
//!
//! Labels and numbers are separated by tabs or spaces. Every fault names the 1-based line:
//! no `endheader`, no labels, a row with the wrong number of columns, a value that is not a
//! finite number (NaN is refused), times that do not increase strictly, and a file with fewer
//! or more rows (or columns) than its header says (a truncated file).

use super::ImportError;

/// The contents of a Storage file.
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    /// The file (as given), for messages.
    pub file: String,
    /// The name line (OpenSim 4's optional first line, SIMM's file name), if any.
    pub name: Option<String>,
    /// `inDegrees=yes|no` if the header says; `None` if it does not.
    pub in_degrees: Option<bool>,
    /// The column labels, the first one the time (`time`).
    pub labels: Vec<String>,
    /// The 1-based line of the labels.
    pub labels_line: usize,
    /// The rows: `rows[i][j]` is column j of sample i (column 0 the time, s).
    pub rows: Vec<Vec<f64>>,
    /// The 1-based line of each row.
    pub row_lines: Vec<usize>,
}

impl Storage {
    /// The index of a column by its label (exact match first, then case-insensitive).
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label).or_else(|| {
            self.labels
                .iter()
                .position(|l| l.eq_ignore_ascii_case(label))
        })
    }

    /// The sample times, s.
    pub fn times(&self) -> Vec<f64> {
        self.rows.iter().map(|r| r[0]).collect()
    }
}

fn parse_count(file: &str, line: usize, key: &str, v: &str) -> Result<usize, ImportError> {
    v.trim().parse::<usize>().map_err(|_| {
        ImportError::at(
            file,
            line,
            format!("header {key}: `{}` is not a whole number", v.trim()),
        )
    })
}

/// Parse the text of a `.mot` / `.sto` file named `file` (for messages).
pub fn parse_storage(text: &str, file: &str) -> Result<Storage, ImportError> {
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case("endheader"))
        .ok_or_else(|| {
            ImportError::at(
                file,
                lines.len().max(1),
                "no `endheader` line: not an OpenSim .mot/.sto file, or its header is cut short",
            )
        })?;
    let mut name = None;
    let mut in_degrees = None;
    let mut n_rows: Option<(usize, usize)> = None; // (count, line)
    let mut n_cols: Option<(usize, usize)> = None;
    for (i, raw) in lines[..end].iter().enumerate() {
        let ln = i + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        if let Some((k, v)) = l.split_once('=') {
            match k.trim() {
                "nRows" => n_rows = Some((parse_count(file, ln, "nRows", v)?, ln)),
                "nColumns" => n_cols = Some((parse_count(file, ln, "nColumns", v)?, ln)),
                "inDegrees" => {
                    in_degrees = Some(match v.trim().to_ascii_lowercase().as_str() {
                        "yes" | "true" => true,
                        "no" | "false" => false,
                        other => {
                            return Err(ImportError::at(
                                file,
                                ln,
                                format!("header inDegrees: `{other}` is not yes or no"),
                            ))
                        }
                    })
                }
                _ => {}
            }
            continue;
        }
        let mut words = l.split_whitespace();
        let key = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        match key {
            "datacolumns" | "datarows" => {
                let v = rest.first().copied().unwrap_or_default();
                let n = parse_count(file, ln, key, v)?;
                if key == "datacolumns" {
                    n_cols = Some((n, ln));
                } else {
                    n_rows = Some((n, ln));
                }
            }
            "range"
                if rest.len() != 2
                    || rest
                        .iter()
                        .any(|w| !w.parse::<f64>().is_ok_and(f64::is_finite)) =>
            {
                return Err(ImportError::at(
                    file,
                    ln,
                    "header range: needs two finite numbers, `range START END`",
                ));
            }
            "range" => {}
            _ if i == 0 => name = Some(l.to_string()),
            _ => {}
        }
    }
    // Labels: the first non-blank line after endheader.
    let mut k = end + 1;
    while k < lines.len() && lines[k].trim().is_empty() {
        k += 1;
    }
    if k >= lines.len() {
        return Err(ImportError::at(
            file,
            lines.len().max(1),
            "the file ends after `endheader`: no column labels (truncated?)",
        ));
    }
    let labels_line = k + 1;
    let labels: Vec<String> = lines[k].split_whitespace().map(str::to_string).collect();
    if !labels[0].eq_ignore_ascii_case("time") {
        return Err(ImportError::at(
            file,
            labels_line,
            format!(
                "the first column label is `{}`; an OpenSim motion starts with `time`",
                labels[0]
            ),
        ));
    }
    // One pass with a set (a scan per label was quadratic in the columns).
    let mut seen = std::collections::HashSet::with_capacity(labels.len());
    if let Some(twice) = labels[1..].iter().find(|l| !seen.insert(l.as_str())) {
        return Err(ImportError::at(
            file,
            labels_line,
            format!("the column label `{twice}` appears twice"),
        ));
    }
    if let Some((n, ln)) = n_cols {
        if n != labels.len() {
            return Err(ImportError::at(
                file,
                labels_line,
                format!(
                    "{} column labels, but the header (line {ln}) says {n} columns",
                    labels.len()
                ),
            ));
        }
    }
    let mut rows = Vec::new();
    let mut row_lines = Vec::new();
    for (i, raw) in lines.iter().enumerate().skip(k + 1) {
        let ln = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let words: Vec<&str> = raw.split_whitespace().collect();
        if words.len() != labels.len() {
            return Err(ImportError::at(
                file,
                ln,
                format!(
                    "{} values, but there are {} columns (labels on line {labels_line}){}",
                    words.len(),
                    labels.len(),
                    if i + 1 == lines.len() && words.len() < labels.len() {
                        "; the last row is cut short (truncated file?)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        let mut row = Vec::with_capacity(words.len());
        for (j, w) in words.iter().enumerate() {
            match w.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                Ok(_) => {
                    return Err(ImportError::at(
                        file,
                        ln,
                        format!(
                            "column {} ({}): `{w}` is not a finite number",
                            j + 1,
                            labels[j]
                        ),
                    ))
                }
                Err(_) => {
                    return Err(ImportError::at(
                        file,
                        ln,
                        format!("column {} ({}): `{w}` is not a number", j + 1, labels[j]),
                    ))
                }
            }
        }
        if let Some(prev) = rows.last().map(|r: &Vec<f64>| r[0]) {
            if row[0] <= prev {
                return Err(ImportError::at(
                    file,
                    ln,
                    format!(
                        "time {} s is not after the previous row's {prev} s (line {}): times must increase strictly",
                        row[0],
                        row_lines.last().copied().unwrap_or(ln)
                    ),
                ));
            }
        }
        rows.push(row);
        row_lines.push(ln);
    }
    if rows.is_empty() {
        return Err(ImportError::at(
            file,
            lines.len().max(1),
            "no data rows after the column labels (truncated?)",
        ));
    }
    if let Some((n, ln)) = n_rows {
        if n != rows.len() {
            return Err(ImportError::at(
                file,
                lines.len().max(1),
                format!(
                    "{} data rows, but the header (line {ln}) says {n}{}",
                    rows.len(),
                    if rows.len() < n {
                        " (truncated file?)"
                    } else {
                        ""
                    }
                ),
            ));
        }
    }
    Ok(Storage {
        file: file.to_string(),
        name,
        in_degrees,
        labels,
        labels_line,
        rows,
        row_lines,
    })
}
