//! Small multiples of a sensitivity scan: one panel per cell, the cell's per-angle mean ± one
//! standard error (SE, not the sd of Figs. 2 and 4: the panels compare cells' means) of e (or μ)
//! against Ψ1 = tan γ, and the paper's theory curve (eqs. (4)–(9) with e_α = 0.95, or eq. (11)
//! with η0ρR = 0.18, β = 0.21) overlaid, all panels on one y range so they compare, under a legend
//! line that says so. The heat map of distances has a colour bar.

use crate::plot::{draw_then_write, register_fonts, PlotError, FAMILY};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::path::Path;

/// Pixels of one panel, and of the legend line above the panels.
pub const PANEL_SIZE: (u32, u32) = (300, 220);
const LEGEND_HEIGHT: u32 = 28;

/// One cell's panel.
#[derive(Clone, Debug)]
pub struct Panel {
    pub title: String,
    /// (Ψ1, mean, standard error; 0 where undefined).
    pub points: Vec<(f64, f64, f64)>,
    /// The paper's theory at the same angles (finite values only).
    pub theory: Vec<(f64, f64)>,
}

fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    cols: usize,
    y_label: &str,
    unit_line: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (legend, grid) = root.split_vertically(LEGEND_HEIGHT);
    let font = (FAMILY, 13).into_font();
    let mut x = 8;
    let mid = LEGEND_HEIGHT as i32 / 2;
    legend
        .draw(&Circle::new((x + 4, mid), 3, RED.filled()))
        .map_err(e)?;
    legend
        .draw(&PathElement::new([(x + 4, mid - 6), (x + 4, mid + 6)], RED))
        .map_err(e)?;
    x += 14;
    let key = |t: &str| Text::new(t.to_string(), (0, 0), font.clone());
    let text = format!(
        "the cell's mean ± 1 SE over its disks (not the sd of Figs. 2 and 4)   {}",
        if unit_line { "dashed: e = 1" } else { "" }
    );
    legend
        .draw(&(EmptyElement::at((x, mid - 7)) + key(&text)))
        .map_err(e)?;
    let x2 = x + 470;
    legend
        .draw(&PathElement::new(
            [(x2, mid), (x2 + 20, mid)],
            RGBColor(0, 140, 60).stroke_width(2),
        ))
        .map_err(e)?;
    legend
        .draw(
            &(EmptyElement::at((x2 + 26, mid - 7)) + key("the paper's theory with its parameters")),
        )
        .map_err(e)?;
    let rows = panels.len().div_ceil(cols);
    let areas = grid.split_evenly((rows, cols));
    let ys = panels.iter().flat_map(|p| {
        p.points
            .iter()
            .flat_map(|q| [q.1 - q.2, q.1 + q.2])
            .chain(p.theory.iter().map(|t| t.1))
    });
    let (y0, y1) = ys.filter(|y| y.is_finite()).fold(
        (0.0f64, if unit_line { 1.0f64 } else { 0.0 }),
        |(a, b), y| (a.min(y), b.max(y)),
    );
    let y1 = if y1 > y0 { y1 * 1.05 } else { y0 + 1.0 };
    let x1 = panels
        .iter()
        .flat_map(|p| p.points.iter().map(|q| q.0))
        .fold(1.0f64, f64::max);
    for (area, p) in areas.iter().zip(panels) {
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, (FAMILY, 13))
            .margin(6)
            .x_label_area_size(30)
            .y_label_area_size(36)
            .build_cartesian_2d(-0.3..x1 + 0.3, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(6)
            .y_labels(5)
            .y_desc(y_label)
            .x_desc("Ψ1")
            .label_style((FAMILY, 11))
            .axis_desc_style((FAMILY, 11))
            .draw()
            .map_err(e)?;
        if unit_line {
            chart
                .draw_series(DashedLineSeries::new(
                    [(-0.3, 1.0), (x1 + 0.3, 1.0)],
                    6,
                    4,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(e)?;
        }
        chart
            .draw_series(LineSeries::new(
                p.theory.iter().copied(),
                RGBColor(0, 140, 60).stroke_width(2),
            ))
            .map_err(e)?;
        chart
            .draw_series(
                p.points.iter().map(|&(x, m, s)| {
                    PathElement::new([(x, m - s), (x, m + s)], RED.stroke_width(1))
                }),
            )
            .map_err(e)?;
        chart
            .draw_series(
                p.points
                    .iter()
                    .map(|&(x, m, _)| Circle::new((x, m), 3, RED.filled())),
            )
            .map_err(e)?;
    }
    Ok(())
}

/// Draws `panels` as an SVG grid into `path`: simulation (red, mean ± SE) and the paper's
/// theory (green line) of each cell.
pub fn small_multiples(
    panels: &[Panel],
    path: &Path,
    y_label: &str,
    unit_line: bool,
) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Err(PlotError::NoData);
    }
    register_fonts();
    let cols = (panels.len() as f64).sqrt().ceil() as usize;
    let rows = panels.len().div_ceil(cols);
    let size = (
        (PANEL_SIZE.0 * cols as u32).max(860),
        PANEL_SIZE.1 * rows as u32 + LEGEND_HEIGHT,
    );
    draw_then_write(
        SVGBackend::new(path, size).into_drawing_area(),
        path,
        |root| draw_panels(root, panels, cols, y_label, unit_line),
    )
}

/// One row of a heat map: a label and one signed relative distance per column (`None`: not
/// measured).
#[derive(Clone, Debug)]
pub struct HeatRow {
    pub label: String,
    pub values: Vec<Option<f64>>,
}

/// Pixels of a heat-map cell, and the width of the row labels.
pub const HEAT_CELL: (u32, u32) = (110, 26);
pub const HEAT_LABEL_WIDTH: u32 = 260;

/// Colour of |relative distance| `d` on [0, cap]: green, through yellow, to red.
fn heat_colour(d: f64, cap: f64) -> RGBColor {
    let t = (d.abs() / cap).clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, u: f64| (a + (b - a) * u).round() as u8;
    if t < 0.5 {
        let u = t / 0.5;
        RGBColor(
            lerp(60.0, 240.0, u),
            lerp(170.0, 200.0, u),
            lerp(80.0, 60.0, u),
        )
    } else {
        let u = (t - 0.5) / 0.5;
        RGBColor(
            lerp(240.0, 210.0, u),
            lerp(200.0, 50.0, u),
            lerp(60.0, 40.0, u),
        )
    }
}

fn draw_heat<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    rows: &[HeatRow],
    columns: &[&str],
    cap: f64,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (w, h) = (HEAT_CELL.0 as i32, HEAT_CELL.1 as i32);
    let x0 = HEAT_LABEL_WIDTH as i32;
    let font = (FAMILY, 12).into_font();
    let centred = TextStyle::from(font.clone()).pos(text_anchor::Pos::new(
        text_anchor::HPos::Center,
        text_anchor::VPos::Center,
    ));
    for (j, c) in columns.iter().enumerate() {
        root.draw(&Text::new(
            c.to_string(),
            (x0 + j as i32 * w + w / 2, h / 2),
            centred.clone(),
        ))
        .map_err(e)?;
    }
    for (i, r) in rows.iter().enumerate() {
        let y = (i as i32 + 1) * h;
        root.draw(&Text::new(
            r.label.clone(),
            (6, y + h / 2),
            TextStyle::from(font.clone()).pos(text_anchor::Pos::new(
                text_anchor::HPos::Left,
                text_anchor::VPos::Center,
            )),
        ))
        .map_err(e)?;
        for (j, v) in r.values.iter().enumerate() {
            let x = x0 + j as i32 * w;
            let (fill, text) = match v {
                Some(d) => (heat_colour(*d, cap), format!("{:+.0}%", 100.0 * d)),
                None => (RGBColor(220, 220, 220), "–".to_string()),
            };
            root.draw(&Rectangle::new(
                [(x, y), (x + w - 2, y + h - 2)],
                fill.filled(),
            ))
            .map_err(e)?;
            root.draw(&Text::new(text, (x + w / 2, y + h / 2), centred.clone()))
                .map_err(e)?;
        }
    }
    // The colour bar: |distance| from 0 to the cap, in steps.
    let bar_y = (rows.len() as i32 + 1) * h + 10;
    const STEPS: i32 = 20;
    let step_w = (w * columns.len() as i32 / 2) / STEPS;
    root.draw(&Text::new(
        "|ours/paper − 1|:".to_string(),
        (6, bar_y + 8),
        TextStyle::from(font.clone()).pos(text_anchor::Pos::new(
            text_anchor::HPos::Left,
            text_anchor::VPos::Center,
        )),
    ))
    .map_err(e)?;
    for k in 0..STEPS {
        let d = cap * (k as f64 + 0.5) / STEPS as f64;
        let x = x0 + k * step_w;
        root.draw(&Rectangle::new(
            [(x, bar_y), (x + step_w, bar_y + 16)],
            heat_colour(d, cap).filled(),
        ))
        .map_err(e)?;
    }
    for (k, label) in [
        (0, "0%".to_string()),
        (STEPS / 2, format!("{:.0}%", 50.0 * cap)),
        (STEPS, format!("≥ {:.0}%", 100.0 * cap)),
    ] {
        root.draw(&Text::new(
            label,
            (x0 + k * step_w, bar_y + 28),
            centred.clone(),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// Draws a heat map of signed relative distances into the SVG `path`: one row per entry of
/// `rows`, one column per entry of `columns`, coloured by |distance| up to `cap`, each cell
/// labelled with its distance in percent.
pub fn heat_map(
    rows: &[HeatRow],
    columns: &[&str],
    cap: f64,
    path: &Path,
) -> Result<(), PlotError> {
    if rows.is_empty() {
        return Err(PlotError::NoData);
    }
    register_fonts();
    let size = (
        HEAT_LABEL_WIDTH + HEAT_CELL.0 * columns.len() as u32 + 8,
        HEAT_CELL.1 * (rows.len() as u32 + 1) + 8 + 46,
    );
    draw_then_write(
        SVGBackend::new(path, size).into_drawing_area(),
        path,
        |root| draw_heat(root, rows, columns, cap),
    )
}
