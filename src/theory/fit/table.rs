//! Files of the fits: a user's table of per-angle points (CSV), the theory curves (CSV) and
//! the fitted values (JSON).

use crate::theory::curves::CurveRow;
use crate::theory::fit::{AnglePoint, FitError};
use serde::Serialize;
use std::path::Path;

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

/// A CSV reader's error in words of this module: the file's, or the header's or a row's, with
/// this module's row numbering (the reader's own record numbers count from 0 and include the
/// header, so its message is not passed on).
fn io_or_csv(path: &Path, err: csv::Error, at: Option<RowRef>) -> FitError {
    let reason = match err.kind() {
        csv::ErrorKind::Utf8 { err: e, .. } => {
            format!("its cell {} is not UTF-8 text", e.field() + 1)
        }
        _ => "it is no CSV record".to_string(),
    };
    if err.is_io_error() {
        if let csv::ErrorKind::Io(source) = err.into_kind() {
            return FitError::Io {
                path: path.to_path_buf(),
                source,
            };
        }
        unreachable!("is_io_error() implies ErrorKind::Io");
    }
    match at {
        Some(at) => FitError::CsvRow {
            path: path.to_path_buf(),
            at,
            reason,
        },
        None => FitError::Csv {
            path: path.to_path_buf(),
            reason,
        },
    }
}

/// Where a data row of a table lies: its number among the data rows (1-based, header and
/// comment lines excluded) and its line in the file (1-based). Shown as `row 2 (line 3)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowRef {
    pub row: usize,
    pub line: u64,
}

impl std::fmt::Display for RowRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "row {} (line {})", self.row, self.line)
    }
}

/// A user's table of per-angle points, as [`read_points_csv`] reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct PointsTable {
    /// The points, sorted by Ψ1.
    pub points: Vec<AnglePoint>,
    /// Rows left out because `e` or `mu` is empty (not measured), with the empty column.
    pub left_out: Vec<(RowRef, &'static str)>,
    /// The separator found in the header line: `,` or a tab.
    pub separator: char,
}

/// The separator of a table: a tab where the header line (its first line that is neither empty
/// nor a `#` comment) holds a tab and no comma, else a comma.
fn separator(text: &str) -> u8 {
    let header = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    if header.contains('\t') && !header.contains(',') {
        b'\t'
    } else {
        b','
    }
}

/// Reads per-angle points from a CSV file whose header names the columns `psi1`, `e`, `mu` and
/// optionally `e_err`, `mu_err` (any order, case-insensitive, extra columns ignored).
///
/// - Lines that start with `#` are comments; the separator is a comma, or a tab where the
///   header line holds tabs and no comma.
/// - Every row has as many cells as the header. An empty cell is "not measured": a row whose
///   `e` or `mu` is empty is left out ([`PointsTable::left_out`]); `psi1` must be given in every
///   row; `e_err` and `mu_err` are standard errors (> 0) given in every row or in none.
/// - Ψ1 must be at least 0 and appear once; the points are sorted by it.
///
/// Errors name the file, the data row (1-based, header and comments excluded), the file line
/// and the column, as `row 2 (line 3), column `e``.
pub fn read_points_csv(path: impl AsRef<Path>) -> Result<PointsTable, FitError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| FitError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let sep = separator(&String::from_utf8_lossy(&bytes));
    let text = blank_comments(&bytes);
    let lines = LineIndex::new(&text);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .delimiter(sep)
        .flexible(true)
        .from_reader(text.as_slice());
    let headers = reader
        .headers()
        .map_err(|e| io_or_csv(path, e, None))?
        .clone();
    let columns = Columns::find(path, &headers)?;
    let mut rows: Vec<(RowRef, Row)> = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let at = |position: Option<&csv::Position>| RowRef {
            row: i + 1,
            line: position.map_or(i as u64 + 2, |p| lines.line_at(p.byte())),
        };
        let record = record.map_err(|e| {
            let here = at(e.position());
            io_or_csv(path, e, Some(here))
        })?;
        let at = at(record.position());
        if record.len() != headers.len() {
            return Err(FitError::RowLength {
                path: path.to_path_buf(),
                at,
                found: record.len(),
                expected: headers.len(),
            });
        }
        rows.push((at, columns.row(path, at, &record)?));
    }
    for (k, column) in ["e_err", "mu_err"].into_iter().enumerate() {
        let given = rows.iter().any(|(_, r)| r.errs[k].is_some());
        if let Some((at, _)) = rows.iter().find(|(_, r)| r.errs[k].is_none()) {
            if given {
                return Err(FitError::MixedUncertaintyRows {
                    path: path.to_path_buf(),
                    at: *at,
                    column,
                });
            }
        }
    }
    let mut left_out = Vec::new();
    let mut points: Vec<(RowRef, AnglePoint)> = Vec::new();
    for (at, r) in rows {
        match (r.e, r.mu) {
            (Some(e), Some(mu)) => points.push((
                at,
                AnglePoint {
                    psi1: r.psi1,
                    e,
                    e_err: r.errs[0],
                    mu,
                    mu_err: r.errs[1],
                },
            )),
            (None, _) => left_out.push((at, "e")),
            (_, None) => left_out.push((at, "mu")),
        }
    }
    points.sort_by(|a, b| a.1.psi1.total_cmp(&b.1.psi1));
    if let Some(w) = points.windows(2).find(|w| w[0].1.psi1 == w[1].1.psi1) {
        let (a, b) = (w[0].0, w[1].0);
        return Err(FitError::DuplicateAngle {
            path: path.to_path_buf(),
            first: if a.row < b.row { a } else { b },
            second: if a.row < b.row { b } else { a },
            psi1: w[0].1.psi1,
        });
    }
    Ok(PointsTable {
        points: points.into_iter().map(|(_, p)| p).collect(),
        left_out,
        separator: sep as char,
    })
}

/// The text with every comment line (one whose first non-blank character is `#`) blanked, its
/// newline kept: the reader's own comment option would shift the byte offsets, and so the
/// line numbers, of the rows after it.
fn blank_comments(bytes: &[u8]) -> Vec<u8> {
    bytes
        .split_inclusive(|&b| b == b'\n')
        .flat_map(|line| {
            if line.trim_ascii_start().starts_with(b"#") {
                &line[line.len() - usize::from(line.ends_with(b"\n"))..]
            } else {
                line
            }
        })
        .copied()
        .collect()
}

/// The line numbers of a text, by byte offset.
struct LineIndex<'a> {
    text: &'a [u8],
    newlines: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    fn new(text: &'a [u8]) -> Self {
        let newlines = (0..text.len()).filter(|&i| text[i] == b'\n').collect();
        Self { text, newlines }
    }

    /// The line (1-based) of a record that the reader says starts at `byte`: its position
    /// counts the blank lines before the record as part of it, so they are skipped first.
    fn line_at(&self, byte: u64) -> u64 {
        let from = (byte as usize).min(self.text.len());
        let start = self.text[from..]
            .iter()
            .position(|&b| b != b'\n' && b != b'\r')
            .map_or(self.text.len(), |k| from + k);
        self.newlines.partition_point(|&i| i < start) as u64 + 1
    }
}

/// Where a table's columns are: `psi1`, `e` and `mu` required, `e_err` and `mu_err` optional.
struct Columns {
    psi1: usize,
    e: usize,
    mu: usize,
    errs: [Option<usize>; 2],
}

/// One data row as read: its angle, its `e` and `mu` where measured, and its standard errors.
struct Row {
    psi1: f64,
    e: Option<f64>,
    mu: Option<f64>,
    /// `e_err`, `mu_err`.
    errs: [Option<f64>; 2],
}

impl Columns {
    fn find(path: &Path, headers: &csv::StringRecord) -> Result<Columns, FitError> {
        let find = |name: &str| headers.iter().position(|h| h.eq_ignore_ascii_case(name));
        let required = |name: &'static str| {
            find(name).ok_or_else(|| FitError::MissingColumn {
                path: path.to_path_buf(),
                column: name,
            })
        };
        Ok(Columns {
            psi1: required("psi1")?,
            e: required("e")?,
            mu: required("mu")?,
            errs: [find("e_err"), find("mu_err")],
        })
    }

    /// The row `at` of `record`: its cells read and checked (Ψ1 given and ≥ 0, standard errors
    /// above 0).
    fn row(&self, path: &Path, at: RowRef, record: &csv::StringRecord) -> Result<Row, FitError> {
        let cell = |col: usize, column: &'static str| {
            number_cell(path, at, column, record.get(col).unwrap_or(""))
        };
        let psi1 = cell(self.psi1, "psi1")?.ok_or_else(|| FitError::MissingAngle {
            path: path.to_path_buf(),
            at,
        })?;
        if psi1 < 0.0 {
            return Err(FitError::NegativeAngle {
                path: path.to_path_buf(),
                at,
                psi1,
            });
        }
        let mut errs = [None, None];
        for (k, column) in ["e_err", "mu_err"].into_iter().enumerate() {
            let Some(col) = self.errs[k] else { continue };
            errs[k] = cell(col, column)?;
            if let Some(value) = errs[k].filter(|&v| v <= 0.0) {
                return Err(FitError::BadUncertaintyCell {
                    path: path.to_path_buf(),
                    at,
                    column,
                    value,
                });
            }
        }
        Ok(Row {
            psi1,
            e: cell(self.e, "e")?,
            mu: cell(self.mu, "mu")?,
            errs,
        })
    }
}

/// One cell as a number: `None` where it is empty (not measured), an error naming the row and
/// the column where it is no finite number.
fn number_cell(
    path: &Path,
    at: RowRef,
    column: &'static str,
    text: &str,
) -> Result<Option<f64>, FitError> {
    if text.is_empty() {
        return Ok(None);
    }
    let v: f64 = text.parse().map_err(|_| FitError::BadCell {
        path: path.to_path_buf(),
        row: at.row,
        line: at.line,
        column,
        value: text.to_string(),
    })?;
    if !v.is_finite() {
        return Err(FitError::NonFiniteCell {
            path: path.to_path_buf(),
            row: at.row,
            line: at.line,
            column,
            value: text.to_string(),
        });
    }
    Ok(Some(v))
}

/// Writes theory curve rows ([`CurveRow`]) as CSV with a header of the field names.
pub fn write_curves_csv(path: impl AsRef<Path>, rows: &[CurveRow]) -> Result<(), FitError> {
    let path = path.as_ref();
    let as_write = |e: csv::Error| FitError::Write {
        path: path.to_path_buf(),
        source: match e.into_kind() {
            csv::ErrorKind::Io(source) => source,
            other => std::io::Error::other(format!("{other:?}")),
        },
    };
    let mut writer = csv::Writer::from_path(path).map_err(as_write)?;
    for row in rows {
        writer.serialize(row).map_err(as_write)?;
    }
    writer.flush().map_err(|source| FitError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes any result (e.g. [`MuFit`](super::MuFit), [`EFit`](super::EFit)) as pretty JSON.
pub fn write_json(path: impl AsRef<Path>, value: &impl Serialize) -> Result<(), FitError> {
    let path = path.as_ref();
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text).map_err(|source| FitError::Write {
        path: path.to_path_buf(),
        source,
    })
}
