//! One impact run with its recordings: the extended-XYZ trajectory ([`crate::record::trajectory`]) and
//! the GIF movie ([`crate::plot::movie`]), both fed by [`crate::model::impact::run_impact_observed`] as
//! the run proceeds. The run's results are those of [`crate::model::impact::run_impact_with`], bit for
//! bit.
//!
//! Both files are created before the run, so a path that cannot be written fails at once. If the
//! run itself fails, what was recorded up to then is still written (a trajectory up to the
//! failing step, a movie of the frames kept), and the run's error is returned.

pub mod trace;
pub mod trajectory;

use crate::model::impact::{
    prepare, run_impact_observed, ImpactError, ImpactOutcome, RunOptions, Snapshot,
};
use crate::model::integrator::Scheme;
use crate::model::params::ModelParams;
use crate::plot::movie::{Movie, MovieError};
use std::path::PathBuf;
use trace::{TraceError, TraceWriter};
use trajectory::{TrajectoryError, TrajectoryWriter};

/// What to record of one run.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The extended-XYZ trajectory, a frame every `every` steps.
    pub trajectory: Option<PathBuf>,
    /// Steps between trajectory frames (≥ 1).
    pub every: u64,
    /// The GIF movie.
    pub movie: Option<PathBuf>,
    /// The contact's time series (CSV), a row every `every` steps ([`trace`]).
    pub trace: Option<PathBuf>,
}

/// What the recordings hold.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Recorded {
    pub trajectory_frames: Option<usize>,
    pub movie_frames: Option<usize>,
    pub trace_rows: Option<usize>,
}

/// Why a recorded run failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Impact(#[from] ImpactError),
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    #[error(transparent)]
    Movie(#[from] MovieError),
    #[error(transparent)]
    Trace(#[from] TraceError),
}

impl RecordError {
    /// Whether the error is the user's input (bad parameters) rather than a failed run or write.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Self::Impact(ImpactError::Params(_) | ImpactError::Lattice(_))
        )
    }
}

/// Runs one impact at Ψ1 on realisation `seed`, recording it as `recording` asks.
pub fn run_recorded(
    params: &ModelParams,
    psi1: f64,
    seed: u64,
    options: RunOptions,
    recording: &Recording,
) -> Result<(ImpactOutcome, Option<Snapshot>, Recorded), RecordError> {
    let trajectory = match &recording.trajectory {
        Some(path) => {
            // The lattice names each point's body and surface; the run builds the same one.
            let (lattice, _) = prepare(params, psi1, seed)?;
            Some(TrajectoryWriter::create(
                path,
                recording.every,
                &lattice,
                psi1,
                seed,
                Scheme::for_params(params).step_length(params.time_step),
            )?)
        }
        None => None,
    };
    let movie = recording
        .movie
        .as_deref()
        .map(|path| Movie::create(path, psi1, seed))
        .transpose()?;
    let trace = recording
        .trace
        .as_deref()
        .map(|path| TraceWriter::create(path, recording.every))
        .transpose()?;
    let mut observers = ((trajectory, movie), trace);
    let run = run_impact_observed(params, psi1, seed, options, &mut observers);
    let ((trajectory, movie), trace) = observers;
    // A write error is why the run stopped, if it did: report it before the run's.
    let trajectory_frames = trajectory
        .map(|t| {
            let frames = t.frames();
            t.finish().map(|_| frames)
        })
        .transpose()?;
    let movie_frames = movie.map(Movie::finish).transpose()?;
    let trace_rows = trace.map(TraceWriter::finish).transpose()?;
    let (outcome, snapshot) = run?;
    Ok((
        outcome,
        snapshot,
        Recorded {
            trajectory_frames,
            movie_frames,
            trace_rows,
        },
    ))
}
