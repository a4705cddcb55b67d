//! The contact's time series of one impact (`restitution impact … --trace FILE.csv`), a row
//! every `every` steps and at the end:
//!
//! - `time` (R/c);
//! - `f_t`, `f_n`: the total contact force on the disk along t (+x) and n (+y), m c²/R (m the
//!   mass of one lattice point). The disk's springs pull its points against each other and cancel
//!   in the sum, so the total force on the disk is the contact's; it is taken as the change of the
//!   disk's momentum M V over the interval since the last row, divided by its length: the
//!   interval's mean force, whose integral over the rows is the impulse J exactly;
//! - `slip`: v_t + ωR of the disk at that instant (c; R = 1, ω counter-clockwise about the
//!   centre of mass), positive while its bottom slides forward;
//! - `contact_points`: disk points within the contact's cutoff of the wall.
//!
//! The first row (τ = 0) has no interval behind it: its forces are 0.

use crate::model::observe::{Frame, Observer};
use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// The header of the trace file.
pub const TRACE_HEADER: [&str; 5] = ["time", "f_t", "f_n", "slip", "contact_points"];

/// A trace that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the trace {path}: {message}")]
pub struct TraceError {
    pub path: PathBuf,
    pub message: String,
}

/// Writes the rows as the run proceeds (an observer of [`crate::model::impact::run_impact_observed`]).
pub struct TraceWriter {
    path: PathBuf,
    every: u64,
    out: csv::Writer<BufWriter<File>>,
    /// (time, M v_x, M v_y) of the last row.
    last: Option<(f64, f64, f64)>,
    rows: usize,
    error: Option<String>,
}

impl TraceWriter {
    /// Creates `path` (with its header) for a row every `every` steps (≥ 1).
    pub fn create(path: &Path, every: u64) -> Result<TraceWriter, TraceError> {
        let err = |e: &dyn std::fmt::Display| TraceError {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let file = File::create(path).map_err(|e| err(&e))?;
        let mut out = csv::Writer::from_writer(BufWriter::new(file));
        out.write_record(TRACE_HEADER).map_err(|e| err(&e))?;
        Ok(TraceWriter {
            path: path.to_path_buf(),
            every: every.max(1),
            out,
            last: None,
            rows: 0,
            error: None,
        })
    }

    /// Rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes the file; the first write error of the run, if any.
    pub fn finish(mut self) -> Result<usize, TraceError> {
        let flushed = self.out.flush().map_err(|e| e.to_string());
        match self.error.take().map(Err).unwrap_or(flushed) {
            Ok(()) => Ok(self.rows),
            Err(message) => Err(TraceError {
                path: self.path,
                message,
            }),
        }
    }
}

impl Observer for TraceWriter {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    fn observe(&mut self, frame: &Frame) -> ControlFlow<()> {
        let m = frame.system.disk_motion();
        let (px, py) = (m.mass * m.vx, m.mass * m.vy);
        let (f_t, f_n) = match self.last {
            Some((t, qx, qy)) if frame.time > t => {
                ((px - qx) / (frame.time - t), (py - qy) / (frame.time - t))
            }
            // The end may repeat the last row's step: nothing new to write.
            Some(_) => return ControlFlow::Continue(()),
            None => (0.0, 0.0),
        };
        self.last = Some((frame.time, px, py));
        let row = [
            format!("{:e}", frame.time),
            format!("{f_t:e}"),
            format!("{f_n:e}"),
            format!("{:e}", m.vx + m.omega),
            frame.system.last_contact.points_in_contact.to_string(),
        ];
        match self.out.write_record(&row) {
            Ok(()) => {
                self.rows += 1;
                ControlFlow::Continue(())
            }
            Err(e) => {
                self.error = Some(e.to_string());
                ControlFlow::Break(())
            }
        }
    }
}
