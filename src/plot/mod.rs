//! Figures: the paper's Fig. 2 (e against Ψ1) and Fig. 4 (μ against Ψ1) from a run directory,
//! and a picture of one collision at maximum compression.
//!
//! Figs. 2 and 4 show, at each Ψ1 = tan γ, the mean over the disks as a cross and ±1 sample
//! standard deviation as an error bar (the paper's convention), the line e = 1 in Fig. 2 (above it
//! the rebound's normal speed exceeds the approach's), and optionally theory curves read from a
//! CSV file with columns `psi1,e_theory,mu_theory` (eqs. 4–9 for e, eq. 11 for μ; either column
//! may be empty). Each figure is written as SVG and as PNG.
//!
//! The collision picture draws every spring of disk and wall at the moment the disk's
//! centre-of-mass normal velocity turns positive (maximum compression), coloured by its strain
//! x/l = (|r_ij| − l_ij)/l_ij: blue compressed, red stretched, grey unstrained; cropped to the
//! disk's lower half and the wall beneath it. Lengths on the axes are in R. [`movie`] animates the
//! same drawing through the whole collision.
//!
//! The PNG backend rasterises text with ab_glyph from a bundled font (DejaVu Sans, Bitstream Vera
//! licence in `src/plot/DejaVuSans-LICENSE.txt`), so no system font is needed.
//!
//! [`scan`] draws the small multiples of a sensitivity scan (one panel per cell).

pub mod scan;

pub mod alpha;
pub mod trace;

use crate::ensemble::summary::{self, AngleSummary};
use crate::ensemble::EnsembleError;
use crate::model::impact::{prepare, ImpactError, ImpactOutcome, Snapshot};
use crate::model::params::ModelParams;
use crate::model::system::System;
use crate::stats::Stat;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub mod movie;

/// The bundled font (DejaVu Sans 2.37, Bitstream Vera licence).
static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");
/// Font family every text style here asks for.
pub(crate) const FAMILY: &str = "sans-serif";

/// Figure size in pixels (PNG) and SVG units.
pub const FIGURE_SIZE: (u32, u32) = (900, 640);
/// Width of the collision picture's plotting area in pixels: enough to tell the springs of an
/// 800-point disk apart (about 20 pixels a spring), few enough for a PNG of about 0.3 MB.
pub const PICTURE_WIDTH: u32 = 800;
/// Space around the disk in the picture (R): room for the wall's deformed surface either side.
pub const PICTURE_SIDE_MARGIN: f64 = 0.25;
/// Depth of wall shown below the disk's lowest point (R): the strain field of the contact fades
/// within about the contact width, a fraction of R.
pub const PICTURE_WALL_DEPTH: f64 = 0.6;
/// Height of disk shown above its lowest point (R): its lower half, where the contact strains it.
pub const PICTURE_DISK_HEIGHT: f64 = 1.0;
/// Colour scale of the strain: this quantile of |x/l| maps to full colour, so that a few extreme
/// springs at the contact do not wash out the rest.
pub const STRAIN_QUANTILE: f64 = 0.995;
/// Colour steps a sign of strain in a movie frame: enough to read the strain field, few enough
/// for a small palette (GIF).
pub const MOVIE_COLOUR_STEPS: u32 = 6;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    #[error(transparent)]
    Impact(#[from] ImpactError),
    #[error("cannot read the theory curves {path}: {message}")]
    Theory { path: String, message: String },
    #[error("cannot draw {path}: {message}")]
    Draw { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("the run has no successful impact to plot")]
    NoData,
    #[error("the impact recorded no state at maximum compression")]
    NoSnapshot,
}

impl PlotError {
    /// Whether the error is the user's input (exit status 2) rather than a failed run (1).
    pub fn is_input(&self) -> bool {
        match self {
            Self::Ensemble(e) => e.is_input(),
            Self::Impact(ImpactError::Params(_) | ImpactError::Lattice(_)) => true,
            Self::Theory { .. } | Self::NoData => true,
            Self::Impact(_) | Self::Draw { .. } | Self::Write { .. } | Self::NoSnapshot => false,
        }
    }
}

/// Registers the bundled font with plotters (once per process).
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic] {
            if plotters::style::register_font(FAMILY, style, FONT).is_err() {
                panic!("the bundled DejaVu Sans font is not a valid font file");
            }
        }
    });
}

fn draw_err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError::Draw {
        path: path.display().to_string(),
        message,
    }
}

fn write_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Draws with `draw` on `root`, then writes the file: a failure of the drawing is
/// [`PlotError::Draw`], one of the writing (the backend writes on `present`) [`PlotError::Write`].
pub(crate) fn draw_then_write<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    path: &Path,
    draw: impl FnOnce(DrawingArea<DB, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    draw(root.clone()).map_err(draw_err(path))?;
    root.present().map_err(write_err(path))
}

/// One point of a theory curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TheoryPoint {
    pub psi1: f64,
    /// e from eqs. (4)–(9), NaN where the file leaves it empty.
    pub e: f64,
    /// μ from eq. (11), NaN where empty.
    pub mu: f64,
    /// The same with the paper's parameters (columns `e_paper`, `mu_paper`), NaN where absent.
    pub e_paper: f64,
    pub mu_paper: f64,
}

/// Reads theory curves: a CSV file with a header naming `psi1`, `e_theory`, `mu_theory` (other
/// columns are ignored; empty cells are NaN).
pub fn read_theory(path: &Path) -> Result<Vec<TheoryPoint>, PlotError> {
    let err = |message: String| PlotError::Theory {
        path: path.display().to_string(),
        message,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| err(e.to_string()))?;
    let headers = r.headers().map_err(|e| err(e.to_string()))?.clone();
    let col = |name: &str| headers.iter().position(|h| h.trim() == name);
    let psi = col("psi1").ok_or_else(|| err("no `psi1` column".into()))?;
    let (e, mu) = (col("e_theory"), col("mu_theory"));
    let (e_paper, mu_paper) = (col("e_paper"), col("mu_paper"));
    if e.is_none() && mu.is_none() {
        return Err(err("neither an `e_theory` nor a `mu_theory` column".into()));
    }
    let mut out = Vec::new();
    for (k, row) in r.records().enumerate() {
        let row = row.map_err(|e| err(e.to_string()))?;
        let cell = |c: Option<usize>| -> Result<f64, PlotError> {
            match c.and_then(|c| row.get(c)).map(str::trim) {
                None | Some("") => Ok(f64::NAN),
                Some(s) => s
                    .parse::<f64>()
                    .map_err(|_| err(format!("row {}: `{s}` is not a number", k + 2))),
            }
        };
        let p = cell(Some(psi))?;
        if !p.is_finite() {
            return Err(err(format!("row {}: psi1 is missing", k + 2)));
        }
        out.push(TheoryPoint {
            psi1: p,
            e: cell(e)?,
            mu: cell(mu)?,
            e_paper: cell(e_paper)?,
            mu_paper: cell(mu_paper)?,
        });
    }
    out.sort_by(|a, b| a.psi1.total_cmp(&b.psi1));
    Ok(out)
}

/// What one ensemble figure shows.
struct Figure<'a> {
    title: String,
    y_label: &'a str,
    /// (Ψ1, mean, sd) at every angle with data; no sd (no error bar) below two impacts.
    points: Vec<(f64, f64, Option<f64>)>,
    /// Draw the line y = 1 (Fig. 2).
    unit_line: bool,
    theory: Vec<(f64, f64)>,
    theory_label: &'a str,
    /// The theory with the paper's parameters (dashed), if given.
    paper: Vec<(f64, f64)>,
    paper_label: &'a str,
}

fn figure_ranges(fig: &Figure) -> ((f64, f64), (f64, f64)) {
    let xs = fig
        .points
        .iter()
        .map(|p| p.0)
        .chain(fig.theory.iter().map(|t| t.0));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let ys = fig
        .points
        .iter()
        .flat_map(|p| [p.1 - p.2.unwrap_or(0.0), p.1 + p.2.unwrap_or(0.0)])
        .chain(fig.theory.iter().map(|t| t.1))
        .chain(fig.paper.iter().map(|t| t.1))
        .chain(if fig.unit_line { vec![1.0] } else { vec![] });
    let (y0, y1) = ys.fold((0.0f64, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    let pad_x = ((x1 - x0) * 0.04).max(0.25);
    let y1 = if y1 > y0 { y1 } else { y0 + 1.0 };
    ((x0 - pad_x, x1 + pad_x), (y0, y1 + (y1 - y0) * 0.08))
}

/// The axes of a figure against Ψ1 = tan γ: a white page, the title, margins and label areas
/// (the y labels `y_area` pixels wide), a mesh without minor lines, the bundled font.
pub(crate) fn psi_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    y_area: u32,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    String,
> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FAMILY, 20))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc("Ψ1 = tan γ")
        .y_desc(y_label)
        .label_style((FAMILY, 16))
        .axis_desc_style((FAMILY, 18))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let ((x0, x1), (y0, y1)) = figure_ranges(fig);
    let mut chart = psi_chart(&root, &fig.title, fig.y_label, 64, x0..x1, y0..y1)?;
    if fig.unit_line {
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, 1.0), (x1, 1.0)],
                8,
                6,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(e)?
            .label("e = 1")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.6)));
    }
    if !fig.theory.is_empty() {
        chart
            .draw_series(LineSeries::new(
                fig.theory.iter().copied(),
                BLUE.stroke_width(2),
            ))
            .map_err(e)?
            .label(fig.theory_label)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    }
    if !fig.paper.is_empty() {
        let green = RGBColor(0, 140, 60);
        chart
            .draw_series(DashedLineSeries::new(
                fig.paper.iter().copied(),
                10,
                5,
                green.stroke_width(2),
            ))
            .map_err(e)?
            .label(fig.paper_label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], green.stroke_width(2)));
    }
    let bar = RED.stroke_width(1);
    let cap = (x1 - x0) * 0.008;
    chart
        .draw_series(
            fig.points
                .iter()
                .filter_map(|&(x, m, s)| s.map(|s| (x, m, s)))
                .map(|(x, m, s)| PathElement::new([(x, m - s), (x, m + s)], bar)),
        )
        .map_err(e)?;
    for sign in [-1.0, 1.0] {
        chart
            .draw_series(
                fig.points
                    .iter()
                    .filter_map(|&(x, m, s)| s.map(|s| (x, m, s)))
                    .map(|(x, m, s)| {
                        PathElement::new([(x - cap, m + sign * s), (x + cap, m + sign * s)], bar)
                    }),
            )
            .map_err(e)?;
    }
    chart
        .draw_series(
            fig.points
                .iter()
                .map(|&(x, m, _)| Cross::new((x, m), 6, RED.stroke_width(2))),
        )
        .map_err(e)?
        .label("simulation: mean ± s.d.")
        .legend(|(x, y)| Cross::new((x + 10, y), 6, RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(e)?;
    Ok(())
}

fn write_figure(fig: &Figure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_fonts();
    let svg = base.with_extension("svg");
    let png = base.with_extension("png");
    draw_then_write(
        SVGBackend::new(&svg, FIGURE_SIZE).into_drawing_area(),
        &svg,
        |root| draw_figure(root, fig),
    )?;
    draw_then_write(
        BitMapBackend::new(&png, FIGURE_SIZE).into_drawing_area(),
        &png,
        |root| draw_figure(root, fig),
    )?;
    Ok(vec![svg, png])
}

fn mean_sd(rows: &[AngleSummary], pick: fn(&AngleSummary) -> Stat) -> Vec<(f64, f64, Option<f64>)> {
    rows.iter()
        .map(|r| (r.psi1, pick(r)))
        .filter_map(|(x, s)| Some((x, s.checked_mean()?, s.checked_sd())))
        .collect()
}

/// File stems of the two figures inside the output directory.
pub const FIG2: &str = "fig2_e";
pub const FIG4: &str = "fig4_mu";

/// Draws Fig. 2 (e against Ψ1) and Fig. 4 (μ against Ψ1) of the run in `dir` into `out`
/// (default: `dir`) as `fig2_e.{svg,png}` and `fig4_mu.{svg,png}`; returns the files written.
pub fn figures(
    dir: &Path,
    theory: Option<&Path>,
    out: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    let theory = theory.map(read_theory).transpose()?.unwrap_or_default();
    let s = summary::load(dir)?;
    if s.samples.is_empty() {
        return Err(PlotError::NoData);
    }
    let out = out.unwrap_or(dir);
    std::fs::create_dir_all(out).map_err(write_err(out))?;
    let failed: usize = s.rows.iter().map(|r| r.n_failed).sum();
    let (lo, hi) = s
        .rows
        .iter()
        .fold((usize::MAX, 0), |(a, b), r| (a.min(r.n_ok), b.max(r.n_ok)));
    let disks = if lo == hi {
        format!("{lo}")
    } else {
        format!("{lo}–{hi}")
    };
    let about = format!(
        "{disks} of {} disks/angle{}, {}+{} points, |v(0)| = {}c, {}",
        s.spec.disks,
        if failed > 0 {
            format!(", {failed} failed")
        } else {
            String::new()
        },
        s.spec.params.disk_points,
        s.spec.params.wall_points,
        s.spec.params.speed,
        s.spec.params.reading
    );
    let curve = |f: fn(&TheoryPoint) -> f64| -> Vec<(f64, f64)> {
        theory
            .iter()
            .filter(|t| f(t).is_finite())
            .map(|t| (t.psi1, f(t)))
            .collect()
    };
    let fig2 = Figure {
        title: format!("Fig. 2: e against Ψ1 ({about})"),
        y_label: "e = −v(τc)·n / v(0)·n",
        points: mean_sd(&s.rows, |r| r.e),
        unit_line: true,
        theory: curve(|t| t.e),
        theory_label: "theory, eqs. (4)–(9), fitted e_α",
        paper: curve(|t| t.e_paper),
        paper_label: "theory, paper's e_α = 0.95",
    };
    let fig4 = Figure {
        title: format!("Fig. 4: μ against Ψ1 ({about})"),
        y_label: "μ = |J·t| / |J·n|",
        points: mean_sd(&s.rows, |r| r.mu),
        unit_line: false,
        theory: curve(|t| t.mu),
        theory_label: "theory, eq. (11), fitted η0ρR, β",
        paper: curve(|t| t.mu_paper),
        paper_label: "theory, paper's η0ρR = 0.18, β = 0.21",
    };
    let mut files = write_figure(&fig2, &out.join(FIG2))?;
    files.extend(write_figure(&fig4, &out.join(FIG4))?);
    Ok(files)
}

/// Diverging colour of a strain scaled to [-1, 1]: blue (compressed) – grey – red (stretched).
fn strain_colour(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let grey = (190.0, 190.0, 190.0);
    let end = if t < 0.0 {
        (20.0, 60.0, 220.0)
    } else {
        (220.0, 20.0, 20.0)
    };
    let a = t.abs().sqrt();
    let mix = |g: f64, c: f64| (g + (c - g) * a).round() as u8;
    RGBColor(mix(grey.0, end.0), mix(grey.1, end.1), mix(grey.2, end.2))
}

/// Draws the deformed lattice of one impact at maximum compression (springs coloured by strain)
/// into `path`: SVG if it ends in `.svg`, PNG otherwise. `snapshot` is the one returned by
/// [`crate::model::impact::run_impact_with`] with `keep_snapshot`; the springs are rebuilt from
/// `(params, psi1, seed)`.
pub fn collision_picture(
    params: &ModelParams,
    psi1: f64,
    seed: u64,
    outcome: &ImpactOutcome,
    snapshot: Option<&Snapshot>,
    path: &Path,
) -> Result<(), PlotError> {
    let snap = snapshot.ok_or(PlotError::NoSnapshot)?;
    let (_, sys) = prepare(params, psi1, seed)?;
    let nd = sys.n_disk;
    let (x, y) = (&snap.x, &snap.y);
    let fold = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                (a.min(t), b.max(t))
            })
    };
    let (dx0, dx1) = fold(&x[..nd]);
    let (dy0, dy1) = fold(&y[..nd]);
    let view_x = (dx0 - PICTURE_SIDE_MARGIN, dx1 + PICTURE_SIDE_MARGIN);
    let view_y = (
        dy0 - PICTURE_WALL_DEPTH,
        (dy0 + PICTURE_DISK_HEIGHT).min(dy1 + 0.05),
    );
    let springs = strained_springs(&sys, x, y, view_x, view_y);
    let scale = strain_scale(&springs);

    let mc = outcome.max_compression.as_ref();
    let title = format!(
        "Ψ1 = {psi1}, seed {seed}: maximum compression at τ = {:.2} R/c (e = {:.3}, μ = {:.3}, ω = {:.4} c/R)",
        mc.map_or(f64::NAN, |m| m.time),
        outcome.e,
        outcome.mu,
        outcome.omega
    );
    let (label_x, label_y, margin, bar_w, title_h) = (44u32, 56u32, 12u32, 200u32, 40u32);
    let plot_w = PICTURE_WIDTH;
    let plot_h = ((view_y.1 - view_y.0) / (view_x.1 - view_x.0) * plot_w as f64).round() as u32;
    let size = (
        plot_w + label_y + 2 * margin + bar_w,
        plot_h + label_x + 2 * margin + title_h,
    );
    let marks: Vec<(f64, &str)> = mc
        .map(|m| vec![(m.x_a, "x_a"), (m.x_c, "x_c"), (m.x_b, "x_b")])
        .unwrap_or_default()
        .into_iter()
        .filter(|(v, _)| v.is_finite())
        .collect();
    let is_svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let picture = Picture {
        title,
        view_x,
        view_y,
        springs,
        scale,
        marks,
        mark_y: dy0,
        sizes: (label_x, label_y, margin, bar_w, title_h),
        font: 1.0,
        // Antialiased lines cost a PNG about twice the bytes; an SVG has real lines.
        sharp: !is_svg,
        colour_steps: None,
    };
    register_fonts();
    if is_svg {
        draw_then_write(
            SVGBackend::new(path, size).into_drawing_area(),
            path,
            |root| draw_picture(root, &picture),
        )
    } else {
        draw_then_write(
            BitMapBackend::new(path, size).into_drawing_area(),
            path,
            |root| draw_picture(root, &picture),
        )
    }
}

/// One spring as drawn: its ends (x_i, y_i, x_j, y_j) and its strain x/l = (|r_ij| − l_ij)/l_ij.
pub(crate) type DrawnSpring = (f64, f64, f64, f64, f64);

/// The springs of wall and disk (in that order) with an end inside the view, at positions (x, y)
/// of the points of `sys` (whose springs and rest lengths are used).
pub(crate) fn strained_springs(
    sys: &System,
    x: &[f64],
    y: &[f64],
    view_x: (f64, f64),
    view_y: (f64, f64),
) -> Vec<DrawnSpring> {
    let inside =
        |k: usize| (view_x.0..=view_x.1).contains(&x[k]) && (view_y.0..=view_y.1).contains(&y[k]);
    let mut springs = Vec::new();
    for set in [&sys.wall_springs, &sys.disk_springs] {
        for s in 0..set.i.len() {
            let (i, j) = (set.i[s] as usize, set.j[s] as usize);
            if !(inside(i) || inside(j)) {
                continue;
            }
            let len = (x[i] - x[j]).hypot(y[i] - y[j]);
            springs.push((x[i], y[i], x[j], y[j], (len - set.rest[s]) / set.rest[s]));
        }
    }
    springs
}

/// The strain that maps to full colour: the [`STRAIN_QUANTILE`] of |x/l| (10⁻⁶ if all are 0).
pub(crate) fn strain_scale(springs: &[DrawnSpring]) -> f64 {
    let mut mags: Vec<f64> = springs.iter().map(|s| s.4.abs()).collect();
    mags.sort_by(f64::total_cmp);
    mags.get(((mags.len() as f64 - 1.0) * STRAIN_QUANTILE) as usize)
        .copied()
        .filter(|&s| s > 0.0)
        .unwrap_or(1e-6)
}

/// A picture of the lattice with its springs coloured by strain (the collision picture, a frame
/// of the movie).
pub(crate) struct Picture<'a> {
    pub title: String,
    pub view_x: (f64, f64),
    pub view_y: (f64, f64),
    pub springs: Vec<DrawnSpring>,
    /// The strain drawn in full colour.
    pub scale: f64,
    /// Ticks below the contact, (x, name).
    pub marks: Vec<(f64, &'a str)>,
    pub mark_y: f64,
    /// (x label area, y label area, margin, colour bar width, title height), pixels.
    pub sizes: (u32, u32, u32, u32, u32),
    /// Text size relative to the collision picture's.
    pub font: f64,
    /// Springs as pixels without antialiasing (bitmaps), not as lines (SVG).
    pub sharp: bool,
    /// Colour steps a sign of strain, if the scale is to be stepped (GIF frames: few colours).
    pub colour_steps: Option<u32>,
}

impl Picture<'_> {
    /// The colour of a strain scaled to [-1, 1], stepped if the picture asks for steps.
    fn colour(&self, t: f64) -> RGBColor {
        strain_colour(match self.colour_steps {
            Some(n) => (t * n as f64).round() / n as f64,
            None => t,
        })
    }
}

/// Draws the springs of `p` in `order` as single pixels a step apart, without antialiasing (a
/// PNG of them takes about half the bytes, a GIF with few colour steps a third). Pixels outside
/// the view are left out.
fn draw_sharp_springs<DB: DrawingBackend>(
    chart: &mut ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    p: &Picture,
    order: &[usize],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let ((vx0, vx1), (vy0, vy1)) = (p.view_x, p.view_y);
    let (sx, sy) = (w as f64 / (vx1 - vx0), h as f64 / (vy1 - vy0));
    chart.draw_series(order.iter().flat_map(|&k| {
        let (x0, y0, x1, y1, s) = p.springs[k];
        let colour = p.colour(s / p.scale);
        let n = ((x1 - x0) * sx)
            .abs()
            .max(((y1 - y0) * sy).abs())
            .ceil()
            .max(1.0) as usize;
        (0..=n)
            .map(move |i| {
                let t = i as f64 / n as f64;
                (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
            })
            .filter(move |&(x, y)| (vx0..=vx1).contains(&x) && (vy0..=vy1).contains(&y))
            .map(move |q| Pixel::new(q, colour))
    }))?;
    Ok(())
}

/// Draws `p` onto `root` and presents it (for a GIF backend: adds a frame).
pub(crate) fn draw_picture<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    p: &Picture,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (label_x, label_y, margin, bar_w, title_h) = p.sizes;
    let pt = |size: f64| (size * p.font).round() as u32;
    root.fill(&WHITE).map_err(e)?;
    let (title, body) = root.split_vertically(title_h);
    title.titled(&p.title, (FAMILY, pt(20.0))).map_err(e)?;
    let (w, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(w - bar_w);
    let mut chart = ChartBuilder::on(&main)
        .margin(margin)
        .x_label_area_size(label_x)
        .y_label_area_size(label_y)
        .build_cartesian_2d(p.view_x.0..p.view_x.1, p.view_y.0..p.view_y.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (R)")
        .y_desc("y (R)")
        .label_style((FAMILY, pt(14.0)))
        .axis_desc_style((FAMILY, pt(16.0)))
        .draw()
        .map_err(e)?;
    // Weakly strained springs first, so the strained ones at the contact are drawn on top.
    let mut order: Vec<usize> = (0..p.springs.len()).collect();
    order.sort_by(|&a, &b| p.springs[a].4.abs().total_cmp(&p.springs[b].4.abs()));
    if p.sharp {
        draw_sharp_springs(&mut chart, p, &order).map_err(e)?;
    } else {
        chart
            .draw_series(order.iter().map(|&k| {
                let (x0, y0, x1, y1, s) = p.springs[k];
                PathElement::new([(x0, y0), (x1, y1)], p.colour(s / p.scale).stroke_width(1))
            }))
            .map_err(e)?;
    }
    let dy = (p.view_y.1 - p.view_y.0) * 0.03;
    for &(mx, name) in &p.marks {
        chart
            .draw_series([PathElement::new(
                [(mx, p.mark_y - 3.0 * dy), (mx, p.mark_y - 1.5 * dy)],
                BLACK.stroke_width(2),
            )])
            .map_err(e)?;
        chart
            .draw_series([Text::new(
                name.to_string(),
                (mx, p.mark_y - 3.2 * dy),
                (FAMILY, pt(14.0)).into_font().color(&BLACK),
            )])
            .map_err(e)?;
    }
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin(margin)
        .margin_left(2 * margin)
        .x_label_area_size(label_x)
        .y_label_area_size(pt(110.0))
        .build_cartesian_2d(0.0..1.0, -p.scale..p.scale)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("strain x/l")
        // A tick at 0 may come out as ±1e-17 of the scale: print it as 0.
        .y_label_formatter(&|v| {
            if v.abs() < 1e-9 * p.scale {
                "0".to_string()
            } else {
                format!("{v:.1e}")
            }
        })
        .label_style((FAMILY, pt(13.0)))
        .axis_desc_style((FAMILY, pt(15.0)))
        .draw()
        .map_err(e)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let t0 = -1.0 + 2.0 * k as f64 / steps as f64;
        let t1 = -1.0 + 2.0 * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, t0 * p.scale), (1.0, t1 * p.scale)],
            p.colour(0.5 * (t0 + t1)).filled(),
        )
    }))
    .map_err(e)?;
    Ok(())
}
