//! The tilt of the deformed wall surface under the contact, at maximum compression (MODEL.md §5,
//! §8; claim C17): the measured counterpart of tan α in eq. (5).
//!
//! The wall's surface is the polyline of its top points, left to right, heights y(x) in R. Over
//! the contact AB, x ∈ [x_a, x_b] (x_a < x_b, the extent of the disk points within l_th):
//! - the chord slope s_chord = (y(x_b) − y(x_a))/(x_b − x_a), the heights interpolated linearly
//!   on the polyline — the paper's definition tan α ≡ (f(x_b) − f(x_a))/l applied to the wall;
//! - the least-squares slope s_fit of the line through the surface points with x ∈ [x_a, x_b]
//!   (closed form: s = Σ(x − x̄)(y − ȳ)/Σ(x − x̄)²), none with fewer than two such points.
//!
//! A slope dy/dx is turned into tan α along the sliding direction t by the sign of v_t(0):
//! tan α = sign(v_t) dy/dx (sign +1 at normal incidence). With the vectors of eq. (6),
//! n_α = cos α n − sin α t is the outward normal of a surface of slope tan α along t, so tan α > 0
//! is a surface rising ahead of the disk (a ramp, Ψ1^α < Ψ1) and tan α < 0 one falling ahead.
//!
//! ```
//! use restitution::model::tilt::surface_tilt;
//! // A plane of slope 0.1 under a contact from 0.2 to 0.6 R: both slopes are 0.1.
//! let xs = [0.0, 0.25, 0.5, 0.75, 1.0];
//! let ys: Vec<f64> = xs.iter().map(|x| 0.1 * x).collect();
//! let t = surface_tilt(&xs, &ys, 0.2, 0.6, 1.0).unwrap();
//! assert!((t.chord - 0.1).abs() < 1e-12);
//! assert!((t.fit.unwrap() - 0.1).abs() < 1e-12);
//! // Sliding to the left (v_t < 0) flips the sign along t.
//! let m = surface_tilt(&xs, &ys, 0.2, 0.6, -1.0).unwrap();
//! assert!((m.chord + 0.1).abs() < 1e-12);
//! ```

use serde::{Deserialize, Serialize};

/// Which end of the contact the end A (at x_a, the smaller x) is, relative to the sliding
/// direction t (the sign of v_t(0)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactEnd {
    /// A is behind the disk's lowest point along its motion (v_t > 0: A is the left end).
    Trailing,
    /// A is ahead along the motion (v_t < 0).
    Leading,
}

impl ContactEnd {
    /// The end A is, for a tangential velocity `vt`; none at normal incidence (v_t = 0).
    pub fn of_a(vt: f64) -> Option<ContactEnd> {
        if vt > 0.0 {
            Some(ContactEnd::Trailing)
        } else if vt < 0.0 {
            Some(ContactEnd::Leading)
        } else {
            None
        }
    }

    /// The word of result tables.
    pub fn as_str(self) -> &'static str {
        match self {
            ContactEnd::Trailing => "trailing",
            ContactEnd::Leading => "leading",
        }
    }
}

/// The measured tilt of the wall under the contact, along t.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SurfaceTilt {
    /// Chord slope between the interpolated surface heights at x_a and x_b.
    pub chord: f64,
    /// Least-squares slope through the surface points in [x_a, x_b]; none with fewer than 2.
    pub fit: Option<f64>,
    /// Surface points in [x_a, x_b].
    pub fit_points: usize,
}

/// Height of the polyline (xs increasing) at x, linear between points; none outside it.
pub fn height_at(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    let k = xs.partition_point(|&v| v <= x);
    if k == 0 || k > xs.len() || !x.is_finite() {
        return None;
    }
    if k == xs.len() {
        return (xs[k - 1] == x).then(|| ys[k - 1]);
    }
    let (x0, x1, y0, y1) = (xs[k - 1], xs[k], ys[k - 1], ys[k]);
    Some(y0 + (y1 - y0) * (x - x0) / (x1 - x0))
}

/// The tilt along t of the surface polyline (xs increasing, heights ys) over [x_a, x_b], for a
/// disk sliding with tangential velocity `vt`; none when x_b ≤ x_a or the ends lie off the wall.
pub fn surface_tilt(xs: &[f64], ys: &[f64], x_a: f64, x_b: f64, vt: f64) -> Option<SurfaceTilt> {
    if x_b.partial_cmp(&x_a) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let sign = if vt < 0.0 { -1.0 } else { 1.0 };
    let (ya, yb) = (height_at(xs, ys, x_a)?, height_at(xs, ys, x_b)?);
    let inside: (Vec<f64>, Vec<f64>) = xs
        .iter()
        .zip(ys)
        .filter(|(&x, _)| x >= x_a && x <= x_b)
        .map(|(&x, &y)| (x, y))
        .unzip();
    Some(SurfaceTilt {
        chord: sign * (yb - ya) / (x_b - x_a),
        fit: crate::stats::ols_slope(&inside.0, &inside.1).map(|s| sign * s),
        fit_points: inside.0.len(),
    })
}
