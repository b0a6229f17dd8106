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
//! finite number (NaN is refused), times that do not increase strictly, and a file with more
//! or fewer columns than its header says. A row count (`nRows`, `datarows`) that differs from
//! the rows read is a warning ([`Storage::warnings`]), not an error: every row has been read
//! whole (a row cut short is an error at its line), so the rows are the data.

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
    /// The header's other `key=value` lines (OpenSim 4 style), in order, trimmed: e.g. soma's
    /// `soma_angle_sequences=...`.
    pub metadata: Vec<(String, String)>,
    /// What the reader noticed but read past (a row count that differs from the header's),
    /// for the caller to show.
    pub warnings: Vec<String>,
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

/// What the header (the lines before `endheader`) says.
#[derive(Default)]
struct Header {
    /// The name line, if any.
    name: Option<String>,
    /// `inDegrees=yes|no`, if given.
    in_degrees: Option<bool>,
    /// `nRows` / `datarows`: (count, 1-based line).
    n_rows: Option<(usize, usize)>,
    /// `nColumns` / `datacolumns`: (count, 1-based line).
    n_cols: Option<(usize, usize)>,
    /// The other `key=value` lines.
    metadata: Vec<(String, String)>,
}

/// The 0-based index of the `endheader` line.
fn find_endheader(lines: &[&str], file: &str) -> Result<usize, ImportError> {
    lines
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case("endheader"))
        .ok_or_else(|| {
            ImportError::at(
                file,
                lines.len().max(1),
                "no `endheader` line: not an OpenSim .mot/.sto file, or its header is cut short",
            )
        })
}

/// `inDegrees=v`: yes/true or no/false (any case).
fn parse_in_degrees(file: &str, ln: usize, v: &str) -> Result<bool, ImportError> {
    match v.trim().to_ascii_lowercase().as_str() {
        "yes" | "true" => Ok(true),
        "no" | "false" => Ok(false),
        other => Err(ImportError::at(
            file,
            ln,
            format!("header inDegrees: `{other}` is not yes or no"),
        )),
    }
}

impl Header {
    /// Read the header lines `lines` (those before `endheader`).
    fn parse(lines: &[&str], file: &str) -> Result<Header, ImportError> {
        let mut header = Header::default();
        for (i, raw) in lines.iter().enumerate() {
            let ln = i + 1;
            let l = raw.trim();
            if l.is_empty() {
                continue;
            }
            if let Some((k, v)) = l.split_once('=') {
                header.key_value(file, ln, k, v)?;
            } else {
                header.simm_line(file, i, l)?;
            }
        }
        Ok(header)
    }

    /// An OpenSim 4 `key=value` line on 1-based line `ln`; unknown keys are ignored.
    fn key_value(&mut self, file: &str, ln: usize, k: &str, v: &str) -> Result<(), ImportError> {
        match k.trim() {
            "nRows" => self.n_rows = Some((parse_count(file, ln, "nRows", v)?, ln)),
            "nColumns" => self.n_cols = Some((parse_count(file, ln, "nColumns", v)?, ln)),
            "inDegrees" => self.in_degrees = Some(parse_in_degrees(file, ln, v)?),
            "version" => {}
            other => self
                .metadata
                .push((other.to_string(), v.trim().to_string())),
        }
        Ok(())
    }

    /// A SIMM-style `key value ...` line `l` at 0-based index `i` (the first line is the name).
    fn simm_line(&mut self, file: &str, i: usize, l: &str) -> Result<(), ImportError> {
        let ln = i + 1;
        let mut words = l.split_whitespace();
        let key = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        match key {
            "datacolumns" | "datarows" => {
                let v = rest.first().copied().unwrap_or_default();
                let n = parse_count(file, ln, key, v)?;
                if key == "datacolumns" {
                    self.n_cols = Some((n, ln));
                } else {
                    self.n_rows = Some((n, ln));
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
            _ if i == 0 => self.name = Some(l.to_string()),
            _ => {}
        }
        Ok(())
    }
}

/// The column labels: the first non-blank line after `endheader` (index `end`). Returns the
/// labels and the 0-based index of their line; checks `time` first, no label twice, and the
/// header's column count `n_cols`.
fn parse_labels(
    lines: &[&str],
    end: usize,
    file: &str,
    n_cols: Option<(usize, usize)>,
) -> Result<(Vec<String>, usize), ImportError> {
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
    Ok((labels, k))
}

/// The data rows after the labels (on 0-based line `k`, 1-based `labels_line`): the rows and
/// the 1-based line of each.
fn parse_rows(
    lines: &[&str],
    k: usize,
    labels: &[String],
    labels_line: usize,
    file: &str,
) -> Result<(Vec<Vec<f64>>, Vec<usize>), ImportError> {
    let mut rows = Vec::new();
    let mut row_lines = Vec::new();
    for (i, raw) in lines.iter().enumerate().skip(k + 1) {
        let ln = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let last_line = i + 1 == lines.len();
        let row = parse_row(raw, ln, last_line, labels, labels_line, file)?;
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
    Ok((rows, row_lines))
}

/// One data row `raw` on 1-based line `ln` (`last_line`: the file's last line): one finite
/// number per label.
fn parse_row(
    raw: &str,
    ln: usize,
    last_line: bool,
    labels: &[String],
    labels_line: usize,
    file: &str,
) -> Result<Vec<f64>, ImportError> {
    let words: Vec<&str> = raw.split_whitespace().collect();
    if words.len() != labels.len() {
        return Err(ImportError::at(
            file,
            ln,
            format!(
                "{} values, but there are {} columns (labels on line {labels_line}){}",
                words.len(),
                labels.len(),
                if last_line && words.len() < labels.len() {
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
    Ok(row)
}

/// At least one row; a warning (returned) if the header's `n_rows` says another count.
fn check_row_count(
    rows: usize,
    n_rows: Option<(usize, usize)>,
    last_line: usize,
    file: &str,
) -> Result<Option<String>, ImportError> {
    if rows == 0 {
        return Err(ImportError::at(
            file,
            last_line,
            "no data rows after the column labels (truncated?)",
        ));
    }
    Ok(n_rows.filter(|(n, _)| *n != rows).map(|(n, ln)| {
        format!(
            "{rows} data rows, every one complete, but the header (line {ln}) says {n}{}: the {rows} rows are read",
            if rows < n { " (truncated file?)" } else { "" }
        )
    }))
}

/// Parse the text of a `.mot` / `.sto` file named `file` (for messages).
pub fn parse_storage(text: &str, file: &str) -> Result<Storage, ImportError> {
    let lines: Vec<&str> = text.lines().collect();
    let end = find_endheader(&lines, file)?;
    let header = Header::parse(&lines[..end], file)?;
    let (labels, k) = parse_labels(&lines, end, file, header.n_cols)?;
    let labels_line = k + 1;
    let (rows, row_lines) = parse_rows(&lines, k, &labels, labels_line, file)?;
    let warnings = check_row_count(rows.len(), header.n_rows, lines.len().max(1), file)?
        .into_iter()
        .collect();
    Ok(Storage {
        file: file.to_string(),
        name: header.name,
        in_degrees: header.in_degrees,
        labels,
        labels_line,
        rows,
        row_lines,
        metadata: header.metadata,
        warnings,
    })
}
