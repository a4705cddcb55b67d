//! A movie of one impact: an animated GIF of the lattice with its springs coloured by strain,
//! drawn as the collision picture is ([`super::collision_picture`]), through the whole run.
//!
//! The [`Movie`] watches the run ([`crate::model::observe::Observer`]) and keeps the positions at evenly
//! spaced steps: every step at first, and whenever it holds 2 [`MOVIE_FRAMES`] states it drops
//! every other one and doubles the spacing. A run of any length thus gives between
//! [`MOVIE_FRAMES`] and 2 [`MOVIE_FRAMES`] evenly spaced frames (fewer only if it has fewer
//! steps), plus its final state, in bounded memory; the run itself is untouched.
//!
//! Each frame shows the wall's near field and the disk's lower part, in a view of fixed size
//! that follows the disk's centre of mass along the wall: [`MOVIE_HALF_WIDTH`] either side of
//! it, from [`super::PICTURE_WALL_DEPTH`] below the disk's lowest point over the run upwards, with
//! equal scales on both axes. Lengths are in R, the time τ in R/c. One strain scale, the largest
//! of the frames' [`super::STRAIN_QUANTILE`]s of |x/l|, holds for all frames, so colours compare
//! across the movie.

use super::{
    draw_picture, register_fonts, strain_scale, strained_springs, DrawnSpring, Picture,
    MOVIE_COLOUR_STEPS, PICTURE_WALL_DEPTH,
};
use crate::model::observe::{Frame, Observer};
use crate::model::system::System;
use plotters::prelude::*;
use std::fs::File;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// Size of the movie in pixels: small enough for a README.
pub const MOVIE_SIZE: (u32, u32) = (480, 360);
/// The fewest evenly spaced frames of a run (the most is twice this), besides its final state.
pub const MOVIE_FRAMES: usize = 32;
/// Time each frame is shown (ms).
pub const FRAME_DELAY_MS: u32 = 100;
/// Half the width of the view (R): the disk and a quarter radius of wall either side.
pub const MOVIE_HALF_WIDTH: f64 = 0.9;
/// Text size relative to the collision picture's.
const FONT_SCALE: f64 = 0.65;
/// (x label area, y label area, margin, colour bar width, title height), pixels.
const SIZES: (u32, u32, u32, u32, u32) = (30, 40, 6, 150, 26);

/// Why a movie could not be made.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the movie {path}: {message}")]
pub struct MovieError {
    pub path: String,
    pub message: String,
}

/// One kept state.
struct Still {
    step: u64,
    time: f64,
    points_in_contact: usize,
    end: bool,
    x: Vec<f64>,
    y: Vec<f64>,
}

/// Keeps evenly spaced states of a run and draws them into a GIF.
pub struct Movie {
    path: PathBuf,
    psi1: f64,
    seed: u64,
    interval: u64,
    kept: Vec<Still>,
    /// The run's system as first seen: its springs and rest lengths.
    system: Option<System>,
}

impl Movie {
    /// A movie of the run at `psi1`, `seed` into `path`, which is created (empty) at once so that
    /// a path that cannot be written fails before the run.
    pub fn create(path: &Path, psi1: f64, seed: u64) -> Result<Self, MovieError> {
        File::create(path).map_err(|e| MovieError {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            psi1,
            seed,
            interval: 1,
            kept: Vec::with_capacity(2 * MOVIE_FRAMES + 1),
            system: None,
        })
    }

    /// States kept so far.
    pub fn frames(&self) -> usize {
        self.kept.len()
    }

    /// Draws the kept states into the GIF; returns the number of frames.
    pub fn finish(self) -> Result<usize, MovieError> {
        let err = |message: String| MovieError {
            path: self.path.display().to_string(),
            message,
        };
        let Some(sys) = &self.system else {
            return Err(err("the run ended before its first state".into()));
        };
        let nd = sys.n_disk;
        let (label_x, label_y, margin, bar_w, title_h) = SIZES;
        let plot_w = MOVIE_SIZE.0 - bar_w - label_y - 2 * margin;
        let plot_h = MOVIE_SIZE.1 - title_h - label_x - 2 * margin;
        let bottom = self
            .kept
            .iter()
            .flat_map(|s| s.y[..nd].iter())
            .fold(f64::INFINITY, |a, &b| a.min(b))
            - PICTURE_WALL_DEPTH;
        let height = 2.0 * MOVIE_HALF_WIDTH * plot_h as f64 / plot_w as f64;
        let view_y = (bottom, bottom + height);
        let views: Vec<((f64, f64), Vec<DrawnSpring>)> = self
            .kept
            .iter()
            .map(|s| {
                let cx = s.x[..nd].iter().sum::<f64>() / nd as f64;
                let view_x = (cx - MOVIE_HALF_WIDTH, cx + MOVIE_HALF_WIDTH);
                (view_x, strained_springs(sys, &s.x, &s.y, view_x, view_y))
            })
            .collect();
        let scale = views
            .iter()
            .map(|(_, springs)| strain_scale(springs))
            .fold(0.0, f64::max);
        register_fonts();
        let backend = BitMapBackend::gif(&self.path, MOVIE_SIZE, FRAME_DELAY_MS)
            .map_err(|e| err(e.to_string()))?;
        let root = backend.into_drawing_area();
        for (still, (view_x, springs)) in self.kept.iter().zip(views) {
            let picture = Picture {
                title: format!(
                    "Ψ1 = {}, seed {}: τ = {:.2} R/c, {} point{} in contact{}",
                    self.psi1,
                    self.seed,
                    still.time,
                    still.points_in_contact,
                    if still.points_in_contact == 1 {
                        ""
                    } else {
                        "s"
                    },
                    if still.end { " (released)" } else { "" }
                ),
                view_x,
                view_y,
                springs,
                scale,
                marks: Vec::new(),
                mark_y: view_y.0,
                sizes: SIZES,
                font: FONT_SCALE,
                sharp: true,
                colour_steps: Some(MOVIE_COLOUR_STEPS),
            };
            draw_picture(root.clone(), &picture).map_err(err)?;
            // The GIF backend writes one frame at each present.
            root.present().map_err(|e| err(e.to_string()))?;
        }
        Ok(self.kept.len())
    }
}

impl Observer for Movie {
    fn wants(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval)
    }

    fn observe(&mut self, frame: &Frame) -> ControlFlow<()> {
        let sys = frame.system;
        if frame.end && self.kept.last().is_some_and(|s| s.step == frame.step) {
            return ControlFlow::Continue(());
        }
        if self.system.is_none() {
            self.system = Some(sys.clone());
        }
        self.kept.push(Still {
            step: frame.step,
            time: frame.time,
            points_in_contact: sys.last_contact.points_in_contact,
            end: frame.end,
            x: sys.x.clone(),
            y: sys.y.clone(),
        });
        if !frame.end && self.kept.len() >= 2 * MOVIE_FRAMES {
            let mut k = 0;
            self.kept.retain(|_| {
                k += 1;
                k % 2 == 1
            });
            self.interval *= 2;
        }
        ControlFlow::Continue(())
    }
}
