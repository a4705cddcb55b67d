//! The trajectory of one impact as extended XYZ (extxyz), the text format that OVITO, ASE and
//! VMD read: frame after frame, each a count line, a comment line of `key=value` pairs, and one
//! line a point.
//!
//! Units are the model's: lengths in R, times in R/c, velocities in c, energies in m c². The
//! system is 2D; z is a nominal 0 and the box's third side a nominal 1 R. Every point has mass
//! m = 1, so the velocities are also the momenta.
//!
//! The comment line of each frame holds
//! - `Lattice="Lx 0 0 0 Ly 0 0 0 1"` and `Origin="x0 y0 -0.5"`: a box enclosing every point of
//!   the frame, [`BOX_MARGIN`] wider on each side; `pbc="F F F"`;
//! - `Properties=species:S:1:pos:R:3:velo:R:3:body:S:1:surface:I:1`;
//! - `Time` (τ), `step`, and the energies `kinetic_energy`, `spring_energy`, `contact_energy` and
//!   `total_energy` (the parts of eq. (2)'s Hamiltonian; their sum is conserved up to the
//!   integrator's error);
//! - the run's `psi1`, `seed` and `time_step` (the time between two steps, so that
//!   `Time` = `step` × `time_step`: M Δτ under `respa-forest-ruth`), and `units`.
//!
//! Each point's line: a species placeholder for readers that need a chemical element
//! ([`species`]), x, y, 0, v_x, v_y, 0, its body (`disk`, `wall`, or `fixed` for a wall point
//! held in place) and 1 if it is a surface point (the disk's boundary, the wall's top edge), else
//! 0. Points keep their order in every frame: the disk's first, then the wall's.
//!
//! Floats are written in Rust's shortest round-trip form (`{:e}`), so a reader parsing them with
//! a correct decimal-to-binary conversion gets the very bits of the run back.

use crate::model::lattice::Lattice;
use crate::model::observe::{Frame, Observer};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::Path;

/// Steps between frames when `--every` is not given: 0.1 R/c at the paper's Δτ = 10⁻³ R/c, so an
/// impact of 10–20 R/c gives 100–200 frames.
pub const DEFAULT_EVERY: u64 = 100;

/// Space between the outermost points and the frame's box (R).
pub const BOX_MARGIN: f64 = 0.1;

/// The `Properties` of every frame.
pub const PROPERTIES: &str = "species:S:1:pos:R:3:velo:R:3:body:S:1:surface:I:1";

/// Buffer of the file writer: a paper-size frame is about 0.7 MB.
const BUFFER: usize = 1 << 20;

/// Which body a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyTag {
    Disk,
    Wall,
    /// A wall point held in place (the wall's sides and bottom).
    Fixed,
}

impl BodyTag {
    /// The name in the `body` column.
    pub fn name(self) -> &'static str {
        match self {
            Self::Disk => "disk",
            Self::Wall => "wall",
            Self::Fixed => "fixed",
        }
    }
}

/// The `species` column: the chemical element of atomic number 1, 2, 3 for disk, wall and fixed
/// points, a placeholder only (ASE needs an element symbol; OVITO and VMD colour by it).
pub fn species(body: BodyTag) -> &'static str {
    match body {
        BodyTag::Disk => "H",
        BodyTag::Wall => "He",
        BodyTag::Fixed => "Li",
    }
}

/// Why a trajectory could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the trajectory {path}: {source}")]
pub struct TrajectoryError {
    pub path: String,
    #[source]
    pub source: std::io::Error,
}

/// Writes the frames of one run as they come, through a buffer; keeps none in memory.
pub struct TrajectoryWriter<W: Write> {
    out: W,
    /// Where `out` goes, for messages.
    name: String,
    every: u64,
    body: Vec<BodyTag>,
    surface: Vec<bool>,
    /// `psi1=… seed=… time_step=…`, the run's part of every comment line.
    run: String,
    frames: usize,
    last_step: Option<u64>,
    line: String,
    error: Option<std::io::Error>,
}

impl TrajectoryWriter<BufWriter<File>> {
    /// Creates (or truncates) `path`, failing at once if it cannot be written; a frame every
    /// `every` steps (`every` ≥ 1), and the final state of the run.
    pub fn create(
        path: &Path,
        every: u64,
        lattice: &Lattice,
        psi1: f64,
        seed: u64,
        time_step: f64,
    ) -> Result<Self, TrajectoryError> {
        let file = File::create(path).map_err(|source| TrajectoryError {
            path: path.display().to_string(),
            source,
        })?;
        let out = BufWriter::with_capacity(BUFFER, file);
        Ok(Self::new(
            out,
            path.display().to_string(),
            every,
            lattice,
            psi1,
            seed,
            time_step,
        ))
    }
}

impl<W: Write> TrajectoryWriter<W> {
    /// A writer into any `out` (named `name` in messages).
    pub fn new(
        out: W,
        name: String,
        every: u64,
        lattice: &Lattice,
        psi1: f64,
        seed: u64,
        time_step: f64,
    ) -> Self {
        let (disk, wall) = (&lattice.disk, &lattice.wall);
        let nd = disk.x.len();
        let mut body = vec![BodyTag::Disk; nd];
        body.extend(
            wall.fixed
                .iter()
                .map(|&f| if f { BodyTag::Fixed } else { BodyTag::Wall }),
        );
        let mut surface = vec![false; body.len()];
        for &k in &disk.surface {
            surface[k as usize] = true;
        }
        for &k in &wall.surface {
            surface[nd + k as usize] = true;
        }
        Self {
            out,
            name,
            every: every.max(1),
            body,
            surface,
            run: format!(
                "psi1={psi1:e} seed={seed} time_step={time_step:e} units=\"length R, time R/c, velocity c, energy m c^2\""
            ),
            frames: 0,
            last_step: None,
            line: String::with_capacity(256),
            error: None,
        }
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes one frame.
    pub fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        let sys = frame.system;
        let n = sys.len();
        assert_eq!(
            n,
            self.body.len(),
            "the trajectory's lattice is not the run's"
        );
        let fold = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                    (a.min(t), b.max(t))
                })
        };
        let (x0, x1) = fold(&sys.x);
        let (y0, y1) = fold(&sys.y);
        let (ox, oy) = (x0 - BOX_MARGIN, y0 - BOX_MARGIN);
        let (lx, ly) = (x1 - x0 + 2.0 * BOX_MARGIN, y1 - y0 + 2.0 * BOX_MARGIN);
        let e = &frame.energy;
        writeln!(self.out, "{n}")?;
        writeln!(
            self.out,
            "Lattice=\"{lx:e} 0 0 0 {ly:e} 0 0 0 1\" Origin=\"{ox:e} {oy:e} -0.5\" Properties={PROPERTIES} pbc=\"F F F\" Time={:e} step={} kinetic_energy={:e} spring_energy={:e} contact_energy={:e} total_energy={:e} {}",
            frame.time,
            frame.step,
            e.disk_kinetic + e.wall_kinetic,
            e.disk_springs + e.wall_springs,
            e.contact,
            e.total(),
            self.run
        )?;
        for k in 0..n {
            let b = self.body[k];
            self.line.clear();
            // Writing into a String cannot fail.
            let _ = writeln!(
                self.line,
                "{} {:e} {:e} 0 {:e} {:e} 0 {} {}",
                species(b),
                sys.x[k],
                sys.y[k],
                sys.vx[k],
                sys.vy[k],
                b.name(),
                u8::from(self.surface[k])
            );
            self.out.write_all(self.line.as_bytes())?;
        }
        self.frames += 1;
        self.last_step = Some(frame.step);
        Ok(())
    }

    /// Flushes the buffer; returns the first error met while writing, if any.
    pub fn finish(mut self) -> Result<W, TrajectoryError> {
        let flushed = match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        };
        flushed.map_err(|source| TrajectoryError {
            path: self.name.clone(),
            source,
        })?;
        Ok(self.out)
    }

    /// Where the frames go, for messages.
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl<W: Write> Observer for TrajectoryWriter<W> {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    fn observe(&mut self, frame: &Frame) -> ControlFlow<()> {
        if frame.end && self.last_step == Some(frame.step) {
            return ControlFlow::Continue(());
        }
        match self.write_frame(frame) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}
