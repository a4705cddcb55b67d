//! Watching an impact while it runs, without changing it: the hook behind the trajectory
//! (`--trajectory`) and the movie (`--movie`).
//!
//! [`crate::model::impact::run_impact_observed`] asks its [`Observer`] after every step n (and before
//! the first, n = 0) whether it [`wants`](Observer::wants) the state at τ = n Δτ, and only then
//! computes the energies and hands over a [`Frame`]; at the end of a measured run it hands over
//! the final state once more with [`Frame::end`] set. An observer sees the system by shared
//! reference, so it cannot change the run: the plain run ([`NoObserver`], which wants nothing) and
//! an observed run take the same floating-point steps and give the same bits.

use crate::model::system::{Energy, System};
use std::ops::ControlFlow;

/// The state after `step` steps, as an observer sees it.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Steps taken (0: the initial state).
    pub step: u64,
    /// τ = step · Δτ (R/c).
    pub time: f64,
    /// Positions, velocities, springs and contact after the step.
    pub system: &'a System,
    /// The parts of the total energy at this state (m c²).
    pub energy: Energy,
    /// Whether this is the final state of a measured run. It may repeat the step of the last
    /// frame an observer wanted: the state is then the same.
    pub end: bool,
}

/// Something that watches a run: a trajectory writer, a movie.
pub trait Observer {
    /// Whether to see the state after `step` steps (0: the start). Asked every step: keep it
    /// cheap.
    fn wants(&self, step: u64) -> bool;

    /// Whether to see the final state of a measured run as well.
    fn wants_end(&self) -> bool {
        true
    }

    /// Receives a state; [`ControlFlow::Break`] stops the run with
    /// [`crate::model::impact::ImpactError::Stopped`] (the observer keeps its own reason).
    fn observe(&mut self, frame: &Frame) -> ControlFlow<()>;
}

/// The plain run: wants nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    #[inline(always)]
    fn wants(&self, _step: u64) -> bool {
        false
    }

    fn wants_end(&self) -> bool {
        false
    }

    fn observe(&mut self, _frame: &Frame) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Whether `observer` takes `frame`: a step it wants, or the end if it wants the end.
fn takes<O: Observer + ?Sized>(observer: &O, frame: &Frame) -> bool {
    if frame.end {
        observer.wants_end()
    } else {
        observer.wants(frame.step)
    }
}

/// An observer that may be absent.
impl<O: Observer> Observer for Option<O> {
    fn wants(&self, step: u64) -> bool {
        self.as_ref().is_some_and(|o| o.wants(step))
    }

    fn wants_end(&self) -> bool {
        self.as_ref().is_some_and(|o| o.wants_end())
    }

    fn observe(&mut self, frame: &Frame) -> ControlFlow<()> {
        match self {
            Some(o) => o.observe(frame),
            None => ControlFlow::Continue(()),
        }
    }
}

/// Two observers of one run; each sees only the frames it wants.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn wants(&self, step: u64) -> bool {
        self.0.wants(step) || self.1.wants(step)
    }

    fn wants_end(&self) -> bool {
        self.0.wants_end() || self.1.wants_end()
    }

    fn observe(&mut self, frame: &Frame) -> ControlFlow<()> {
        if takes(&self.0, frame) {
            self.0.observe(frame)?;
        }
        if takes(&self.1, frame) {
            self.1.observe(frame)?;
        }
        ControlFlow::Continue(())
    }
}
