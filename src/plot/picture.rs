//! The collision picture: every spring of disk and wall at maximum compression, coloured by its
//! strain (blue compressed, red stretched), cropped to the disk's lower half and the wall beneath
//! it; [`super::movie`] draws the same picture through the whole collision.

use super::{
    draw_then_write, register_fonts, PlotError, FAMILY, PICTURE_DISK_HEIGHT, PICTURE_SIDE_MARGIN,
    PICTURE_WALL_DEPTH, PICTURE_WIDTH, STRAIN_QUANTILE,
};
use crate::model::impact::{prepare, ImpactOutcome, Snapshot};
use crate::model::params::ModelParams;
use crate::model::system::System;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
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
