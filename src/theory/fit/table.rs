//! Files of the fits: a user's table of per-angle points (CSV), the theory curves (CSV) and
//! the fitted values (JSON).

use crate::theory::curves::CurveRow;
use crate::theory::fit::{AnglePoint, FitError};
use serde::Serialize;
use std::path::Path;

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

fn io_or_csv(path: &Path, err: csv::Error, row: Option<usize>) -> FitError {
    if err.is_io_error() {
        if let csv::ErrorKind::Io(source) = err.into_kind() {
            return FitError::Io {
                path: path.to_path_buf(),
                source,
            };
        }
        unreachable!("is_io_error() implies ErrorKind::Io");
    }
    match row {
        Some(row) => FitError::CsvRow {
            path: path.to_path_buf(),
            row,
            source: err,
        },
        None => FitError::Csv {
            path: path.to_path_buf(),
            source: err,
        },
    }
}

/// Reads per-angle points from a CSV file whose header names the columns `psi1`, `e`, `mu` and
/// optionally `e_err`, `mu_err` (any order, case-insensitive, extra columns ignored; an empty
/// error cell means "not given"). Errors name the file, the data row (1-based, header excluded),
/// the file line and the column.
pub fn read_points_csv(path: impl AsRef<Path>) -> Result<Vec<AnglePoint>, FitError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|source| FitError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let headers = reader
        .headers()
        .map_err(|e| io_or_csv(path, e, None))?
        .clone();
    let find = |name: &str| headers.iter().position(|h| h.eq_ignore_ascii_case(name));
    let required = |name: &'static str| {
        find(name).ok_or_else(|| FitError::MissingColumn {
            path: path.to_path_buf(),
            column: name,
        })
    };
    let (c_psi, c_e, c_mu) = (required("psi1")?, required("e")?, required("mu")?);
    let (c_e_err, c_mu_err) = (find("e_err"), find("mu_err"));

    let mut points = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let row = i + 1;
        let record = record.map_err(|e| io_or_csv(path, e, Some(row)))?;
        let line = record.position().map_or(row as u64 + 1, |p| p.line());
        let cell = |col: usize, column: &'static str| -> Result<Option<f64>, FitError> {
            let text = record.get(col).unwrap_or("");
            if text.is_empty() {
                return Ok(None);
            }
            let v: f64 = text.parse().map_err(|_| FitError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column,
                value: text.to_string(),
            })?;
            if !v.is_finite() {
                return Err(FitError::NonFiniteCell {
                    path: path.to_path_buf(),
                    row,
                    line,
                    column,
                    value: text.to_string(),
                });
            }
            Ok(Some(v))
        };
        let needed = |col: usize, column: &'static str| -> Result<f64, FitError> {
            cell(col, column)?.ok_or_else(|| FitError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column,
                value: String::new(),
            })
        };
        points.push(AnglePoint {
            psi1: needed(c_psi, "psi1")?,
            e: needed(c_e, "e")?,
            e_err: c_e_err.map(|c| cell(c, "e_err")).transpose()?.flatten(),
            mu: needed(c_mu, "mu")?,
            mu_err: c_mu_err.map(|c| cell(c, "mu_err")).transpose()?.flatten(),
        });
    }
    Ok(points)
}

/// Writes theory curve rows ([`CurveRow`]) as CSV with a header of the field names.
pub fn write_curves_csv(path: impl AsRef<Path>, rows: &[CurveRow]) -> Result<(), FitError> {
    let path = path.as_ref();
    let as_write = |e: FitError| match e {
        FitError::Io { path, source } => FitError::Write { path, source },
        other => other,
    };
    let mut writer =
        csv::Writer::from_path(path).map_err(|e| as_write(io_or_csv(path, e, None)))?;
    for (i, row) in rows.iter().enumerate() {
        writer
            .serialize(row)
            .map_err(|e| as_write(io_or_csv(path, e, Some(i + 1))))?;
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
