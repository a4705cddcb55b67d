//! The figure of claim C17: the measured tan α at maximum compression against Ψ1 = tan γ (chord
//! and least-squares fit of what C17 judges, mean ± one standard error of the mean over disks)
//! with the curves of eq. (5), tan α = ±(2θ − 1)/(2 − 2θ) · |x_c − x_a|/R, for the lattice's and
//! the paper's ν (solid: the ledger's sign, tan α ≥ 0; dashed: the sign as printed; the legend
//! draws them so), and the line tan α = 0. The y range leaves room above the curves for the
//! legend. Written as SVG and PNG ([`crate::plot`]'s size and bundled font).

use super::{draw_err, register_fonts, FAMILY, FIGURE_SIZE};
use crate::plot::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One theory curve of the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaCurve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// 0: blue (lattice ν), 1: green (paper ν).
    pub colour: usize,
    pub dashed: bool,
}

/// What the figure shows: (Ψ1, mean, SE) of the chord and fit slopes, and the curves.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaFigure {
    pub title: String,
    pub chord: Vec<(f64, f64, Option<f64>)>,
    pub fit: Vec<(f64, f64, Option<f64>)>,
    pub curves: Vec<AlphaCurve>,
}

fn colour(k: usize) -> RGBColor {
    match k {
        0 => RGBColor(30, 80, 200),
        _ => RGBColor(0, 140, 60),
    }
}

fn ranges(fig: &AlphaFigure) -> ((f64, f64), (f64, f64)) {
    let pts = fig.chord.iter().chain(&fig.fit);
    let xs = pts.clone().map(|p| p.0);
    let (x0, x1) = xs.fold((0.0f64, 1.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let ys = pts
        .flat_map(|p| [p.1 - p.2.unwrap_or(0.0), p.1 + p.2.unwrap_or(0.0)])
        .chain(fig.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)))
        .filter(|y| y.is_finite());
    let (y0, y1) = ys.fold((0.0f64, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let pad = ((y1 - y0) * 0.08).max(0.01);
    // Room above the data for the legend (six lines), so that it hides no curve.
    let legend = (y1 - y0) * 0.75;
    ((x0 - 0.4, x1 + 0.4), (y0 - pad, y1 + pad + legend))
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &AlphaFigure) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let ((x0, x1), (y0, y1)) = ranges(fig);
    let mut chart = super::psi_chart(
        &root,
        &fig.title,
        "tan α along the motion",
        72,
        x0..x1,
        y0..y1,
    )?;
    chart
        .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.4)))
        .map_err(e)?;
    for c in &fig.curves {
        let col = colour(c.colour);
        let style = col.stroke_width(2);
        let series = if c.dashed {
            chart.draw_series(DashedLineSeries::new(c.points.iter().copied(), 8, 6, style))
        } else {
            chart.draw_series(LineSeries::new(c.points.iter().copied(), style))
        };
        let dashed = c.dashed;
        series
            .map_err(e)?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                // Two strokes with a gap for a dashed curve, meeting for a solid one.
                let (a, b) = if dashed { (7, 13) } else { (10, 10) };
                EmptyElement::at((x, y))
                    + PathElement::new([(0, 0), (a, 0)], col.stroke_width(2))
                    + PathElement::new([(b, 0), (20, 0)], col.stroke_width(2))
            });
    }
    // Measured points, the chord shifted a little left and the fit right so bars do not overlap.
    let shift = (x1 - x0) * 0.006;
    for (pts, dx, col, label, is_fit) in [
        (
            &fig.chord,
            -shift,
            RGBColor(120, 120, 120),
            "measured: chord AB, mean ± SE",
            false,
        ),
        (
            &fig.fit,
            shift,
            RED,
            "measured: least-squares fit, mean ± SE",
            true,
        ),
    ] {
        chart
            .draw_series(pts.iter().filter_map(|&(x, m, s)| {
                s.map(|s| PathElement::new([(x + dx, m - s), (x + dx, m + s)], col.stroke_width(1)))
            }))
            .map_err(e)?;
        let marks = pts.iter().map(move |&(x, m, _)| (x + dx, m));
        if is_fit {
            chart
                .draw_series(marks.map(|p| Cross::new(p, 6, col.stroke_width(2))))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| Cross::new((x + 10, y), 6, col.stroke_width(2)));
        } else {
            chart
                .draw_series(marks.map(|p| Circle::new(p, 4, col.stroke_width(2))))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, col.stroke_width(2)));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

/// Draws the figure as `<base>.svg` and `<base>.png`; returns the files written.
pub fn fig_alpha(fig: &AlphaFigure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if fig.fit.is_empty() && fig.chord.is_empty() {
        return Err(PlotError::NoData);
    }
    register_fonts();
    let svg = base.with_extension("svg");
    let png = base.with_extension("png");
    draw(SVGBackend::new(&svg, FIGURE_SIZE).into_drawing_area(), fig).map_err(draw_err(&svg))?;
    draw(
        BitMapBackend::new(&png, FIGURE_SIZE).into_drawing_area(),
        fig,
    )
    .map_err(draw_err(&png))?;
    Ok(vec![svg, png])
}
