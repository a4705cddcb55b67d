//! Named sweeps: the paper's main run and every variant its text mentions (claims C3–C5, C8–C12
//! of MODEL.md §9), plus a reduced `quick` sweep for tests.
//!
//! A preset is a set of [`ModelParams`] changes, an angle grid Ψ1 = tan γ (dimensionless) and a
//! number of disks per angle. Each preset sets the fields that define it (point numbers, the
//! impact speed |v(0)| in c, the incidence rule, k_a^(w)/k_a^(d), the roughness σ in R) and
//! leaves every other field alone, so a `--config` file supplies the rest. The units reading is
//! never set by a preset: it stays the [`ModelParams`] default (or the config's) unless
//! `--reading` overrides it (MODEL.md §6: the reading is what the validation suite decides).
//!
//! | preset | change from the paper's main run | claim |
//! |---|---|---|
//! | `main` | none: 800/4000 points, \|v(0)\| = 0.1c, Ψ1 = 0, 0.5, …, 10, 100 disks (Figs. 2, 4) | C3–C7 |
//! | `hard-wall` | k_a^(w) = 10 k_a^(d), integrated with `forest-ruth` (the wall is no slow part) | C8 |
//! | `fixed-vn` | v_n = 0.1c fixed, Ψ1 raised through v_t | C9 |
//! | `slow` | \|v(0)\| = 0.01c | C10 |
//! | `small` | 400/2000 points | C11 |
//! | `smooth` | roughness σ = 0 (no spin expected) | C12 |
//! | `quick` | 200/1000 points, Ψ1 ∈ {0, 2, 4, 6}, 3 disks: a smoke test, not a result | — |

use crate::model::params::{Incidence, IntegratorKind, ModelParams};

/// The paper's number of disk points (text above eq. 2).
pub const PAPER_DISK_POINTS: usize = 800;
/// The paper's number of wall points.
pub const PAPER_WALL_POINTS: usize = 4000;
/// The paper's impact speed |v(0)| in c.
pub const PAPER_SPEED: f64 = 0.1;
/// The paper's k_a^(w)/k_a^(d).
pub const PAPER_WALL_RATIO: f64 = 1e-2;
/// The paper's surface roughness σ in R.
pub const PAPER_ROUGHNESS: f64 = 0.03;
/// Disks per angle in every figure of the paper ("100 disks with different configurations").
pub const PAPER_DISKS: usize = 100;
/// Hard-wall variant: k_a^(w) = 10 k_a^(d) (claim C8).
pub const HARD_WALL_RATIO: f64 = 10.0;
/// Slow variant: |v(0)| = 0.01c (claim C10).
pub const SLOW_SPEED: f64 = 0.01;

/// Points of the `quick` preset: a quarter of the paper's, the smallest size at which the disk
/// still has a few boundary points per asperity and one impact takes seconds, not minutes.
pub const QUICK_POINTS: (usize, usize) = (200, 1000);
/// Angles of the `quick` preset: the normal impact, the rise (2, 4) and the paper's peak region
/// (6), so that a regression in any part of the e(Ψ1) curve shows.
pub const QUICK_ANGLES: [f64; 4] = [0.0, 2.0, 4.0, 6.0];
/// Disks per angle of the `quick` preset: enough for a standard deviation, few enough to finish
/// in about two minutes on one core.
pub const QUICK_DISKS: usize = 3;

/// Every preset name, in the order of the table above.
pub const NAMES: [&str; 7] = [
    "main",
    "hard-wall",
    "fixed-vn",
    "slow",
    "small",
    "smooth",
    "quick",
];

/// A preset name that is not one of [`NAMES`].
#[derive(Debug, thiserror::Error)]
#[error("unknown preset `{name}`: expected one of main, hard-wall, fixed-vn, slow, small, smooth, quick")]
pub struct UnknownPreset {
    pub name: String,
}

/// A named sweep: parameter changes, angle grid and disks per angle.
#[derive(Clone, Debug)]
pub struct Preset {
    pub name: &'static str,
    /// One line: what the preset runs and which claim it tests.
    pub description: &'static str,
    /// Ψ1 values, increasing.
    pub angles: Vec<f64>,
    /// Disks (lattice realisations) per angle.
    pub disks: usize,
    changes: fn(&mut ModelParams),
}

impl Preset {
    /// Applies the preset's changes to `params` (the units reading is left alone).
    pub fn apply(&self, params: &mut ModelParams) {
        (self.changes)(params)
    }

    /// The paper's defaults with this preset applied.
    pub fn params(&self) -> ModelParams {
        let mut p = ModelParams::default();
        self.apply(&mut p);
        p
    }
}

/// The paper's grid Ψ1 = 0, 0.5, …, 10 (21 angles; Figs. 2 and 4).
pub fn paper_angles() -> Vec<f64> {
    (0..=20).map(|k| k as f64 * 0.5).collect()
}

fn main_changes(p: &mut ModelParams) {
    p.disk_points = PAPER_DISK_POINTS;
    p.wall_points = PAPER_WALL_POINTS;
    p.speed = PAPER_SPEED;
    p.incidence = Incidence::FixedSpeed;
    p.wall_spring_ratio = PAPER_WALL_RATIO;
    p.roughness = PAPER_ROUGHNESS;
}

/// Looks a preset up by name.
///
/// ```
/// let p = restitution::ensemble::presets::preset("hard-wall").unwrap();
/// assert_eq!(p.params().wall_spring_ratio, 10.0);
/// assert_eq!(p.angles.len(), 21);
/// ```
pub fn preset(name: &str) -> Result<Preset, UnknownPreset> {
    let paper = |name, description, changes| Preset {
        name,
        description,
        angles: paper_angles(),
        disks: PAPER_DISKS,
        changes,
    };
    Ok(match name {
        "main" => paper(
            "main",
            "the paper's main run: 800/4000 points, |v(0)| = 0.1c (Figs. 2 and 4; C3-C7)",
            main_changes,
        ),
        "hard-wall" => paper("hard-wall", "hard wall, k_a^(w) = 10 k_a^(d) (C8)", |p| {
            main_changes(p);
            p.wall_spring_ratio = HARD_WALL_RATIO;
            // A wall stiffer than the disk is no slow part: multiple time stepping does not apply.
            p.integrator = IntegratorKind::ForestRuth;
        }),
        "fixed-vn" => paper(
            "fixed-vn",
            "fixed v_n = 0.1c, Ψ1 raised through v_t (C9)",
            |p| {
                main_changes(p);
                p.incidence = Incidence::FixedNormal;
            },
        ),
        "slow" => paper("slow", "|v(0)| = 0.01c (C10)", |p| {
            main_changes(p);
            p.speed = SLOW_SPEED;
        }),
        "small" => paper("small", "the smaller system, 400/2000 points (C11)", |p| {
            main_changes(p);
            p.disk_points = PAPER_DISK_POINTS / 2;
            p.wall_points = PAPER_WALL_POINTS / 2;
        }),
        "smooth" => paper(
            "smooth",
            "smooth surfaces, roughness 0: the disk should not spin (C12)",
            |p| {
                main_changes(p);
                p.roughness = 0.0;
            },
        ),
        "quick" => Preset {
            name: "quick",
            description: "reduced sweep for tests: 200/1000 points, Ψ1 ∈ {0, 2, 4, 6}, 3 disks",
            angles: QUICK_ANGLES.to_vec(),
            disks: QUICK_DISKS,
            changes: |p| {
                main_changes(p);
                p.disk_points = QUICK_POINTS.0;
                p.wall_points = QUICK_POINTS.1;
            },
        },
        _ => {
            return Err(UnknownPreset {
                name: name.to_string(),
            })
        }
    })
}
