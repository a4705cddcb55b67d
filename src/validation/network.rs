//! The linearised spring network of the elastic measurement: the assembled stiffness matrix
//! K = Σ k_a n nᵀ of the harmonic springs (n a spring's unit vector; k_a in m c²/R²), a
//! Jacobi-preconditioned conjugate-gradient solve of K u = f on the unconstrained degrees of
//! freedom, and the least-squares affine fit u = u0 + ∇u · r whose strains give E and ν
//! ([`crate::validation::elastic`]).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Relative residual ‖f - K u‖/‖f‖ at which the linear conjugate-gradient solve stops: well
/// below the 10⁻⁴ level at which E and ν are reported.
pub const CG_TOLERANCE: f64 = 1e-10;

/// A linear solve or an affine fit of the network that cannot be done (wrapped by
/// [`crate::validation::elastic::ElasticError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetworkError {
    #[error("conjugate gradients did not converge: relative residual {residual:.2e} after {iterations} iterations")]
    NotConverged { iterations: usize, residual: f64 },
    #[error("the affine fit has too few interior points ({0})")]
    TooFewFitPoints(usize),
}

/// A symmetric sparse matrix in compressed rows (both triangles stored).
#[derive(Clone, Debug)]
pub struct SparseMatrix {
    pub n: usize,
    pub row_start: Vec<usize>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl SparseMatrix {
    /// Sums duplicate (row, col, value) triplets into compressed rows.
    pub fn from_triplets(n: usize, mut t: Vec<(u32, u32, f64)>) -> Self {
        t.sort_unstable_by_key(|&(r, c, _)| (r, c));
        let mut row_start = vec![0usize; n + 1];
        let (mut col, mut val): (Vec<u32>, Vec<f64>) = (Vec::new(), Vec::new());
        let mut last: Option<(u32, u32)> = None;
        for (r, c, v) in t {
            if last == Some((r, c)) {
                *val.last_mut().expect("pushed before") += v;
            } else {
                col.push(c);
                val.push(v);
                row_start[r as usize + 1] = col.len();
                last = Some((r, c));
            }
        }
        for r in 1..=n {
            row_start[r] = row_start[r].max(row_start[r - 1]);
        }
        Self {
            n,
            row_start,
            col,
            val,
        }
    }

    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (r, out) in y.iter_mut().enumerate().take(self.n) {
            let mut s = 0.0;
            for k in self.row_start[r]..self.row_start[r + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *out = s;
        }
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|r| {
                (self.row_start[r]..self.row_start[r + 1])
                    .find(|&k| self.col[k] as usize == r)
                    .map_or(0.0, |k| self.val[k])
            })
            .collect()
    }
}

/// Stiffness matrix of harmonic springs k (all equal) at their rest state: for each spring with
/// unit vector n from i to j, blocks K_ii = K_jj = k n nᵀ and K_ij = K_ji = -k n nᵀ. Degrees of
/// freedom 2i (x) and 2i + 1 (y).
pub fn stiffness_matrix(x: &[f64], y: &[f64], springs: &[[u32; 2]], k: f64) -> SparseMatrix {
    let mut t = Vec::with_capacity(16 * springs.len());
    for &[i, j] in springs {
        let (dx, dy) = (x[j as usize] - x[i as usize], y[j as usize] - y[i as usize]);
        let r2 = dx * dx + dy * dy;
        let b = [dx * dx / r2, dx * dy / r2, dy * dy / r2];
        let block = [[b[0], b[1]], [b[1], b[2]]];
        for (p, q, sign) in [(i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)] {
            for (a, row) in block.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    t.push((2 * p + a as u32, 2 * q + c as u32, sign * k * v));
                }
            }
        }
    }
    SparseMatrix::from_triplets(2 * x.len(), t)
}

/// Result of a conjugate-gradient solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CgReport {
    pub iterations: usize,
    pub relative_residual: f64,
}

/// Solves K u = f on the degrees of freedom with `free[d]`; the others keep the values already in
/// `u` (prescribed displacements). Jacobi-preconditioned conjugate gradients to
/// [`CG_TOLERANCE`].
pub fn solve_constrained(
    k: &SparseMatrix,
    f: &[f64],
    free: &[bool],
    u: &mut [f64],
) -> Result<CgReport, NetworkError> {
    let n = k.n;
    // r = f - K u over the free dofs (prescribed values move to the right-hand side).
    let mut ku = vec![0.0; n];
    k.mul(u, &mut ku);
    let mask = |v: &mut [f64]| {
        for (d, vv) in v.iter_mut().enumerate() {
            if !free[d] {
                *vv = 0.0;
            }
        }
    };
    let mut r: Vec<f64> = (0..n).map(|d| f[d] - ku[d]).collect();
    mask(&mut r);
    let fnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
    if fnorm == 0.0 {
        return Ok(CgReport {
            iterations: 0,
            relative_residual: 0.0,
        });
    }
    let diag = k.diagonal();
    let inv: Vec<f64> = (0..n)
        .map(|d| {
            if free[d] && diag[d] > 0.0 {
                1.0 / diag[d]
            } else {
                0.0
            }
        })
        .collect();
    let mut z: Vec<f64> = (0..n).map(|d| inv[d] * r[d]).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let mut q = vec![0.0; n];
    let max_iter = 20 * n + 100;
    for it in 1..=max_iter {
        k.mul(&p, &mut q);
        mask(&mut q);
        let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
        let alpha = rz / pq;
        for d in 0..n {
            u[d] += alpha * p[d];
            r[d] -= alpha * q[d];
        }
        let res = r.iter().map(|v| v * v).sum::<f64>().sqrt() / fnorm;
        if res < CG_TOLERANCE {
            return Ok(CgReport {
                iterations: it,
                relative_residual: res,
            });
        }
        for d in 0..n {
            z[d] = inv[d] * r[d];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for d in 0..n {
            p[d] = z[d] + beta * p[d];
        }
    }
    let res = r.iter().map(|v| v * v).sum::<f64>().sqrt() / fnorm;
    Err(NetworkError::NotConverged {
        iterations: max_iter,
        residual: res,
    })
}

/// Strains of the affine fit u = u0 + ∇u · r.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AffineFit {
    /// ∂u_x/∂x
    pub exx: f64,
    /// ∂u_y/∂y
    pub eyy: f64,
    /// ∂u_x/∂y and ∂u_y/∂x
    pub exy: f64,
    pub eyx: f64,
    pub points: usize,
    /// RMS of the residual displacements relative to the RMS displacement of the fit points.
    pub nonaffinity: f64,
}

/// Least-squares affine fit of (ux, uy) at positions (x, y) of the points `sel`.
pub fn affine_fit(
    x: &[f64],
    y: &[f64],
    ux: &[f64],
    uy: &[f64],
    sel: &[usize],
) -> Result<AffineFit, NetworkError> {
    if sel.len() < 6 {
        return Err(NetworkError::TooFewFitPoints(sel.len()));
    }
    // Centre the coordinates for a well-conditioned normal matrix.
    let m = sel.len() as f64;
    let cx = sel.iter().map(|&k| x[k]).sum::<f64>() / m;
    let cy = sel.iter().map(|&k| y[k]).sum::<f64>() / m;
    let mut a = Matrix3::<f64>::zeros();
    let (mut bx, mut by) = (Vector3::<f64>::zeros(), Vector3::<f64>::zeros());
    for &k in sel {
        let v = Vector3::new(1.0, x[k] - cx, y[k] - cy);
        a += v * v.transpose();
        bx += v * ux[k];
        by += v * uy[k];
    }
    let lu = a.lu();
    let (cxs, cys) = match (lu.solve(&bx), lu.solve(&by)) {
        (Some(p), Some(q)) => (p, q),
        _ => return Err(NetworkError::TooFewFitPoints(sel.len())),
    };
    let (mut res2, mut mag2) = (0.0, 0.0);
    for &k in sel {
        let v = Vector3::new(1.0, x[k] - cx, y[k] - cy);
        let (fx, fy) = (cxs.dot(&v), cys.dot(&v));
        res2 += (ux[k] - fx).powi(2) + (uy[k] - fy).powi(2);
        mag2 += (fx - cxs[0]).powi(2) + (fy - cys[0]).powi(2);
    }
    Ok(AffineFit {
        exx: cxs[1],
        exy: cxs[2],
        eyx: cys[1],
        eyy: cys[2],
        points: sel.len(),
        nonaffinity: if mag2 > 0.0 {
            (res2 / mag2).sqrt()
        } else {
            0.0
        },
    })
}
