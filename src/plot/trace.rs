//! The figure of the contact's time series (issue 22, item 4): F_t/F_n (the ratio of the total
//! contact force on the disk along t to that along n) and the slip v_t + ωR against τ, one curve a
//! trace file of `restitution impact … --trace` ([`crate::record::trace`]). The ratio is drawn
//! only while F_n exceeds [`MIN_FN_SHARE`] of its largest value, where it is defined. Written as
//! SVG and PNG ([`crate::plot`]'s bundled font), two panels one above the other.

use super::{draw_err, register_fonts, FAMILY};
use crate::plot::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// F_t/F_n is drawn where F_n is at least this share of its largest value.
pub const MIN_FN_SHARE: f64 = 0.05;
/// The figure's size (pixels): two panels.
pub const TRACE_FIGURE_SIZE: (u32, u32) = (900, 900);

/// One trace: its legend label and rows (time, f_t, f_n, slip).
#[derive(Clone, Debug, PartialEq)]
pub struct TraceCurve {
    pub label: String,
    pub rows: Vec<[f64; 4]>,
}

/// Reads a trace file (the columns of [`crate::record::trace::TRACE_HEADER`]).
pub fn read_trace(path: &Path) -> Result<Vec<[f64; 4]>, PlotError> {
    let bad = |m: String| PlotError::Theory {
        path: path.display().to_string(),
        message: m,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    r.records()
        .map(|rec| {
            let rec = rec.map_err(|e| bad(e.to_string()))?;
            let v = |k: usize| -> Result<f64, PlotError> {
                rec.get(k)
                    .ok_or_else(|| bad(format!("row without column {k}")))?
                    .parse::<f64>()
                    .map_err(|e| bad(e.to_string()))
            };
            Ok([v(0)?, v(1)?, v(2)?, v(3)?])
        })
        .collect()
}

fn colour(k: usize) -> RGBColor {
    [
        RGBColor(200, 40, 40),
        RGBColor(230, 130, 0),
        RGBColor(30, 80, 200),
        RGBColor(0, 140, 60),
    ][k % 4]
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[(String, Vec<(f64, f64)>)],
    title: &str,
    y_label: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let pts = curves.iter().flat_map(|c| c.1.iter());
    let (x1, (y0, y1)) = pts.fold((0.0f64, (0.0f64, 0.0f64)), |(x, (a, b)), p| {
        (x.max(p.0), (a.min(p.1), b.max(p.1)))
    });
    let pad = ((y1 - y0) * 0.08).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 18))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..x1.max(1e-6), (y0 - pad)..(y1 + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc("τ (R/c)")
        .y_desc(y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .y_label_formatter(&|v| super::tick(*v))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new([(0.0, 0.0), (x1, 0.0)], BLACK.mix(0.4)))
        .map_err(e)?;
    for (k, (label, p)) in curves.iter().enumerate() {
        let col = colour(k);
        chart
            .draw_series(LineSeries::new(p.iter().copied(), col.stroke_width(2)))
            .map_err(e)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(e)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[TraceCurve],
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, bottom) = root.split_vertically(TRACE_FIGURE_SIZE.1 / 2);
    let ratio: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .map(|c| {
            let fmax = c.rows.iter().map(|r| r[2]).fold(0.0f64, f64::max);
            let pts = c
                .rows
                .iter()
                .filter(|r| fmax > 0.0 && r[2] >= MIN_FN_SHARE * fmax)
                .map(|r| (r[0], r[1] / r[2]))
                .collect();
            (c.label.clone(), pts)
        })
        .collect();
    let slip: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .map(|c| {
            (
                c.label.clone(),
                c.rows.iter().map(|r| (r[0], r[3])).collect(),
            )
        })
        .collect();
    panel(&top, &ratio, title, "F_t / F_n (contact force on the disk)")?;
    panel(&bottom, &slip, "slip of the contact point", "v_t + ωR (c)")?;
    root.present().map_err(|e| e.to_string())
}

/// Draws the figure as `<base>.svg` and `<base>.png`; returns the files written.
pub fn fig_trace(
    curves: &[TraceCurve],
    title: &str,
    base: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    if curves.iter().all(|c| c.rows.is_empty()) {
        return Err(PlotError::NoData);
    }
    register_fonts();
    let svg = base.with_extension("svg");
    let png = base.with_extension("png");
    draw(
        SVGBackend::new(&svg, TRACE_FIGURE_SIZE).into_drawing_area(),
        curves,
        title,
    )
    .map_err(draw_err(&svg))?;
    draw(
        BitMapBackend::new(&png, TRACE_FIGURE_SIZE).into_drawing_area(),
        curves,
        title,
    )
    .map_err(draw_err(&png))?;
    Ok(vec![svg, png])
}
