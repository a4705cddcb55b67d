//! The paper's Fig. 2 (e against Ψ1) and Fig. 4 (μ against Ψ1) from a run directory: the mean
//! over the disks at each Ψ1 as a cross with ±1 sample sd as its error bar, the line e = 1, and
//! the theory curves of a `curves.csv` (eqs. 4–9 for e, eq. 11 for μ).

use super::{
    draw_then_write, psi_chart, register_fonts, write_err, PlotError, FAMILY, FIGURE_SIZE,
};
use crate::ensemble::summary::{AngleSummary, EnsembleSummary};
use crate::stats::Stat;
use crate::theory;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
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
    /// The window in Ψ1 where the paper puts the curve's peak, shaded, if given.
    window: Option<[f64; 2]>,
}

/// Where the paper puts the peaks of e (Fig. 2) and μ (Fig. 4): the windows of the ledger's C4
/// and C5, shaded on the figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakWindows {
    pub e: [f64; 2],
    pub mu: [f64; 2],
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

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let ((x0, x1), (y0, y1)) = figure_ranges(fig);
    let mut chart = psi_chart(&root, &fig.title, fig.y_label, 64, x0..x1, y0..y1)?;
    if let Some([w0, w1]) = fig.window {
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(w0, y0), (w1, y1)],
                grey.mix(0.12).filled(),
            )))
            .map_err(e)?
            .label(format!("the paper's peak, Ψ1 in [{w0}, {w1}]"))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], grey.mix(0.25).filled())
            });
    }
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

/// Draws Fig. 2 (e against Ψ1) and Fig. 4 (μ against Ψ1) of a run's summary into `out` as `fig2_e.{svg,png}` and `fig4_mu.{svg,png}`; returns the files written.
pub fn figures(
    s: &EnsembleSummary,
    theory: Option<&Path>,
    out: &Path,
    windows: Option<PeakWindows>,
) -> Result<Vec<PathBuf>, PlotError> {
    let theory = theory.map(read_theory).transpose()?.unwrap_or_default();
    if s.samples.is_empty() {
        return Err(PlotError::NoData);
    }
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
    // The dashed curves are the paper's formulas with the paper's constants, fed with this
    // run's measured μ (Fig. 2) or e (Fig. 4) at each angle, as the paper fed its own.
    let paper_e_label = format!(
        "eqs. (4)–(9), paper's e_α = {}, ν, |x_c − x_a|, with our μ",
        theory::E_ALPHA_PAPER
    );
    let paper_mu_label = format!(
        "eq. (11), paper's η0ρR = {}, β = {}, with our e",
        theory::ETA0_RHO_R_PAPER,
        theory::BETA_PAPER
    );
    let fig2 = Figure {
        title: format!("Fig. 2: e against Ψ1 ({about})"),
        y_label: "e = −v(τc)·n / v(0)·n",
        points: mean_sd(&s.rows, |r| r.stat.e),
        unit_line: true,
        theory: curve(|t| t.e),
        theory_label: "eqs. (4)–(9) refitted (e_α), with our μ",
        paper: curve(|t| t.e_paper),
        paper_label: &paper_e_label,
        window: windows.map(|w| w.e),
    };
    let fig4 = Figure {
        title: format!("Fig. 4: μ against Ψ1 ({about})"),
        y_label: "μ = |J·t| / |J·n|",
        points: mean_sd(&s.rows, |r| r.stat.mu),
        unit_line: false,
        theory: curve(|t| t.mu),
        theory_label: "eq. (11) refitted (η0ρR, β), with our e",
        paper: curve(|t| t.mu_paper),
        paper_label: &paper_mu_label,
        window: windows.map(|w| w.mu),
    };
    let mut files = write_figure(&fig2, &out.join(FIG2))?;
    files.extend(write_figure(&fig4, &out.join(FIG4))?);
    Ok(files)
}
