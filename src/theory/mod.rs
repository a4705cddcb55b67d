//! Phenomenological theory of the oblique impact, eqs. (3)–(11) of Kuninaka & Hayakawa,
//! Phys. Rev. Lett. 93, 154301 (2004).
//!
//! Units: lengths in R (undeformed disk radius), speeds in c (the 1D sound speed), times in R/c.
//! Symbols: Ψ1 = tan γ (incidence angle γ from the wall normal), μ = |J·t|/|J·n| (impulse ratio),
//! ν (Poisson's ratio), e (normal restitution along the undeformed normal n), α (rotation of the
//! local normal).
//!
//! * eq. (4): θ(ν, μ) = (1/π) arctan[(1−2ν)/(μ(2−2ν))], the asymmetry of the contact AB,
//!   (x_c − x_a)/l = 1 − θ;
//! * eq. (5): tan α = (2θ−1)/(2−2θ) · |x_c−x_a|/R — with a sign question, see [`TanAlphaSign`];
//! * eq. (6): e = (e_α + Ψ2^α tan α)/(1 − Ψ1^α tan α);
//! * eq. (7): Ψ1^α = (Ψ1 − tan α)/(1 + Ψ1 tan α);
//! * eq. (8): Ψ2^α = Ψ1^α − 3(1+e_α) μ_α (Walton's sliding 2D disk);
//! * eq. (9): μ_α = (μ + tan α)/(1 − μ tan α);
//! * eq. (11): the asperity model for μ(Ψ1) with parameters η0ρR and β;
//! * τc = π (R/c) √ln(4c/v_n), the contact duration used inside eq. (11).
//!
//! The vector route ([`Frame`], [`observables_in_frame`]) computes e, Ψ1, Ψ2, μ from velocity
//! vectors in any frame, so the closed forms (6), (7), (9) can be checked against plain
//! projections. A natural cubic spline ([`curves::CubicSpline`]) draws the smooth curve through the
//! per-angle theory points, as the paper does for its Fig. 2; it and the curves of Figs. 2 and 4
//! are in [`curves`].

pub mod curves;
pub mod fit;
pub mod refit;

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use thiserror::Error;

/// Paper's fitted e_α (fitting parameter of eqs. (6)–(8), solid line of Fig. 2).
pub const E_ALPHA_PAPER: f64 = 0.95;
/// Paper's fitted β of eq. (11) (solid line of Fig. 4).
pub const BETA_PAPER: f64 = 0.21;
/// Paper's fitted η0ρR of eq. (11) (solid line of Fig. 4).
pub const ETA0_RHO_R_PAPER: f64 = 0.18;
/// Paper's |x_c − x_a|/R in eq. (5), from the maximal compression of the disk.
pub const XC_XA_PAPER: f64 = 0.55;
/// Paper's Poisson ratio of the random lattice, ν = (7.50 ± 0.11)×10⁻² (C1).
pub const NU_PAPER: f64 = 0.075;
/// Its stated uncertainty.
pub const NU_PAPER_SD: f64 = 0.0011;
/// Paper's Young's modulus of the random lattice, E = (9.54 ± 0.231)×10³ m c²/R² (C2).
pub const YOUNG_PAPER: f64 = 9.54e3;
/// Its stated uncertainty.
pub const YOUNG_PAPER_SD: f64 = 0.231e3;
/// Where the paper puts e's peak (Ψ1, Fig. 2; C4) and μ's (Fig. 4; C5).
pub const E_PEAK_PSI_PAPER: f64 = 6.0;
pub const MU_PEAK_PSI_PAPER: f64 = 3.0;
/// Paper's impact speed |v(0)|/c.
pub const V0_PAPER: f64 = 0.1;
/// Upper end of the Ψ1 axis of Figs. 2 and 4.
pub const PSI1_MAX_PAPER: f64 = 10.0;
/// Factor 1 + 1/K of eq. (8) for a uniform disk, K = I/(MR²) = 1/2 (Walton's sliding impact).
pub const WALTON_FACTOR_DISK: f64 = 3.0;
/// The 4 in τc = π (R/c) √ln(4c/v_n) (Hertz-like 2D contact time quoted with eq. (11)).
pub const CONTACT_TIME_LOG_FACTOR: f64 = 4.0;

/// Fixed point tolerance of [`curves::closed_loop_restitution`]: far below any resolution of the
/// simulation; the map e ↦ e(μ(e)) contracts strongly (|de/dμ · dμ/de| ≲ 0.1).
pub const FIXED_POINT_TOL: f64 = 1e-13;
/// Iteration cap of [`curves::closed_loop_restitution`]; a contraction of ratio 0.1 needs ~15.
pub const FIXED_POINT_MAX_ITER: usize = 500;

/// Errors of the theory module (spline construction, fixed point, non-finite results).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TheoryError {
    /// A spline needs at least two knots.
    #[error("cubic spline needs at least 2 points, got {n}")]
    SplineTooFewPoints { n: usize },
    /// xs and ys differ in length.
    #[error("cubic spline: {xs} x values but {ys} y values")]
    SplineLengthMismatch { xs: usize, ys: usize },
    /// Knots must be strictly increasing (no duplicates).
    #[error(
        "cubic spline: x values must increase strictly, but x[{index}] = {next} follows {prev}"
    )]
    SplineNotIncreasing { index: usize, prev: f64, next: f64 },
    /// A knot is NaN or infinite.
    #[error("cubic spline: point {index} is not finite")]
    SplineNonFinite { index: usize },
    /// The e ↦ e(μ(e)) iteration did not settle.
    #[error(
        "closed-loop restitution at Psi1 = {psi1}: no fixed point after {iterations} iterations"
    )]
    FixedPointNotReached { psi1: f64, iterations: usize },
    /// A theory value came out NaN or infinite.
    #[error("{what} is not finite at Psi1 = {psi1}")]
    NonFinite { what: &'static str, psi1: f64 },
}

/// Which sign of tan α in eq. (5) is used.
///
/// **Conventions of the paper.** n is the unit normal out of the wall, so v(0)·n < 0 on approach,
/// and Ψ1 = −(v(0)·t)/(v(0)·n) = tan γ ≥ 0 forces v(0)·t ≥ 0: t points along the sliding
/// direction (Fig. 3, left to right). Take n = (0, 1), t = (1, 0). Eq. (6) then gives
/// n_α = cos α n − sin α t = (−sin α, cos α) and t_α = sin α n + cos α t = (cos α, sin α):
/// t_α is the contact chord with slope tan α measured along the motion, n_α its outward normal,
/// and α > 0 tilts n_α backwards, against the motion. Eq. (7) is exact for these vectors and
/// gives Ψ1^α < Ψ1 for α > 0: the disk meets a ramp and the impact looks less oblique.
///
/// **Geometry.** Friction drags the soft wall's surface forwards: it rises ahead of the disk and
/// sinks behind it (the tangential-load surface displacement of a half plane, and Galin's sliding
/// punch), so the contact reaches further ahead of the lowest point x_c than behind it. Eq. (4)
/// gives |x_c − x_a| = (1−θ) l ≥ l/2 (θ ≤ 1/2), so A is the *leading* end. On the parabola (3)
/// the leading end is then the higher one, the chord rises along the motion, and
/// tan α = [f(x_A) − f(x_B)]/l = (1−2θ)/(2−2θ) · |x_c−x_a|/R ≥ 0.
///
/// Eq. (5) as printed, (2θ−1)/(2−2θ)·|x_c−x_a|/R ≤ 0, is the same chord with A at the trailing
/// end (x_a < x_b along the motion): a contact zone lagging behind the lowest point, a normal
/// tilted forwards, Ψ1^α > Ψ1, and e falling with Ψ1.
///
/// **What the argument for `Derived` does not show** (issue 13). With the paper's definition
/// tan α ≡ (f(x_b) − f(x_a))/l and x_a < x_b, eq. (4)'s (x_c − x_a)/l = 1 − θ ≥ 1/2 puts the
/// lowest point ahead of the contact's centre, so A is the *trailing* end and the printed sign
/// follows; "A is the leading end" is an assumption, not a consequence. `Derived` is kept as the
/// default because only it lets eqs. (6)–(9) give e > 1, which is what the paper's Fig. 2 shows.
///
/// **What the simulation says** (claim C17, [`crate::claims::mechanism`]): the measured tilt of
/// the deformed wall under the contact at maximum compression ([`crate::model::tilt`]). On a
/// paper-size sample of 4 disks × Ψ1 = 0, 1, …, 10, pooled over Ψ1 ≥ 2 (36 impacts), the
/// least-squares slope along the motion is tan α = −0.009 ± 0.015 and the chord −0.004 ± 0.012
/// (mean ± SE; the same lattices at every angle, so the SE is optimistic), against
/// eq. (5)'s ≈ ∓0.08 for either sign with the lattice's ν = 0.287: the sign is not decided by
/// these data, and the tilt is several times smaller than eq. (5) for either sign. The main
/// sweep's C17 verdict in `paper/REPRODUCTION.md` settles it at 100 disks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TanAlphaSign {
    /// tan α = (2θ−1)/(2−2θ)·|x_c−x_a|/R ≤ 0, eq. (5) exactly as printed.
    AsPrinted,
    /// tan α = (1−2θ)/(2−2θ)·|x_c−x_a|/R ≥ 0: leading edge raised, n_α tilted backwards.
    Derived,
}

impl TanAlphaSign {
    /// Both readings, for reports that show them side by side.
    pub const ALL: [TanAlphaSign; 2] = [TanAlphaSign::AsPrinted, TanAlphaSign::Derived];

    /// +1 for [`TanAlphaSign::AsPrinted`], −1 for [`TanAlphaSign::Derived`].
    pub fn factor(self) -> f64 {
        match self {
            TanAlphaSign::AsPrinted => 1.0,
            TanAlphaSign::Derived => -1.0,
        }
    }
}

/// Which closed form of μ_α enters eq. (8).
///
/// With the vectors of eq. (6), J = M(v(τc) − v(0)) has J·n > 0 and J·t < 0, and
/// −(J·t_α)/(J·n_α) = (μ − tan α)/(1 + μ tan α): the same structure as eq. (7). The printed
/// eq. (9) has the opposite sign of tan α. Both are offered; the effect on e is small because μ_α
/// enters e only through the product Ψ2^α tan α.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MuAlphaForm {
    /// μ_α = (μ + tan α)/(1 − μ tan α), eq. (9) as printed.
    AsPrinted,
    /// μ_α = (μ − tan α)/(1 + μ tan α), the projection of J on n_α, t_α of eq. (6).
    FromVectors,
}

/// Eq. (4): θ = (1/π) arctan[(1−2ν)/(μ(2−2ν))], with (x_c − x_a)/l = 1 − θ.
///
/// μ is a magnitude (its absolute value is used); μ → 0 gives θ → 1/2 (symmetric contact),
/// large μ gives θ → 0. For 0 ≤ ν < 1/2 the result lies in (0, 1/2].
///
/// ```
/// use restitution::theory::theta;
/// assert!((theta(0.075, 0.0) - 0.5).abs() < 1e-15);
/// assert!((theta(0.075, 0.05) - 0.46550).abs() < 1e-5);
/// ```
pub fn theta(nu: f64, mu: f64) -> f64 {
    // atan2 keeps μ = 0 finite: atan2(1−2ν, 0) = π/2.
    (1.0 - 2.0 * nu).atan2(mu.abs() * (2.0 - 2.0 * nu)) / PI
}

/// Eq. (5): tan α = ±(2θ−1)/(2−2θ) · |x_c − x_a|/R, the sign chosen by `sign`
/// (see [`TanAlphaSign`] for the derivation). `xc_minus_xa_over_r` is |x_c − x_a|/R
/// (paper: [`XC_XA_PAPER`] = 0.55); its absolute value is used.
pub fn tan_alpha(theta: f64, xc_minus_xa_over_r: f64, sign: TanAlphaSign) -> f64 {
    sign.factor() * (2.0 * theta - 1.0) / (2.0 - 2.0 * theta) * xc_minus_xa_over_r.abs()
}

/// Eq. (7): Ψ1^α = (Ψ1 − tan α)/(1 + Ψ1 tan α), i.e. tan(γ − α).
pub fn psi1_alpha(psi1: f64, tan_alpha: f64) -> f64 {
    (psi1 - tan_alpha) / (1.0 + psi1 * tan_alpha)
}

/// Eq. (9) as printed: μ_α = (μ + tan α)/(1 − μ tan α).
pub fn mu_alpha(mu: f64, tan_alpha: f64) -> f64 {
    (mu + tan_alpha) / (1.0 - mu * tan_alpha)
}

/// μ_α = (μ − tan α)/(1 + μ tan α): the signed ratio −(J·t_α)/(J·n_α) for the vectors of
/// eq. (6); the printed eq. (9) with tan α → −tan α (see [`MuAlphaForm`]).
pub fn mu_alpha_from_vectors(mu: f64, tan_alpha: f64) -> f64 {
    (mu - tan_alpha) / (1.0 + mu * tan_alpha)
}

/// Eq. (8): Ψ2^α = Ψ1^α − 3(1+e_α) μ_α, Walton's sliding 2D disk ([`WALTON_FACTOR_DISK`]).
///
/// The factor 3 = 1 + 1/K belongs to the velocity of the *contact point* of a disk that does not
/// spin initially; the centre-of-mass velocity alone would give the factor 1.
pub fn psi2_alpha(psi1_alpha: f64, e_alpha: f64, mu_alpha: f64) -> f64 {
    psi1_alpha - WALTON_FACTOR_DISK * (1.0 + e_alpha) * mu_alpha
}

/// Eq. (6): e = (e_α + Ψ2^α tan α)/(1 − Ψ1^α tan α), exact for centre-of-mass velocities.
pub fn restitution_from_alpha(
    e_alpha: f64,
    psi1_alpha: f64,
    psi2_alpha: f64,
    tan_alpha: f64,
) -> f64 {
    (e_alpha + psi2_alpha * tan_alpha) / (1.0 - psi1_alpha * tan_alpha)
}

/// Every intermediate of eqs. (4)–(9) at one Ψ1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlphaChain {
    /// θ of eq. (4).
    pub theta: f64,
    /// tan α of eq. (5).
    pub tan_alpha: f64,
    /// Ψ1^α of eq. (7).
    pub psi1_alpha: f64,
    /// μ_α of eq. (9) (or its vector form).
    pub mu_alpha: f64,
    /// Ψ2^α of eq. (8).
    pub psi2_alpha: f64,
    /// e of eq. (6).
    pub e: f64,
}

/// Eqs. (4)–(9) composed, keeping every intermediate; `mu_form` picks the μ_α closed form.
pub fn theory_chain(
    psi1: f64,
    mu: f64,
    nu: f64,
    e_alpha: f64,
    xc_xa_over_r: f64,
    sign: TanAlphaSign,
    mu_form: MuAlphaForm,
) -> AlphaChain {
    let th = theta(nu, mu);
    let ta = tan_alpha(th, xc_xa_over_r, sign);
    let p1a = psi1_alpha(psi1, ta);
    let mua = match mu_form {
        MuAlphaForm::AsPrinted => mu_alpha(mu, ta),
        MuAlphaForm::FromVectors => mu_alpha_from_vectors(mu, ta),
    };
    let p2a = psi2_alpha(p1a, e_alpha, mua);
    AlphaChain {
        theta: th,
        tan_alpha: ta,
        psi1_alpha: p1a,
        mu_alpha: mua,
        psi2_alpha: p2a,
        e: restitution_from_alpha(e_alpha, p1a, p2a, ta),
    }
}

/// Eqs. (4)–(9) composed with the printed eq. (9): e as a function of Ψ1 and the measured μ.
///
/// ```
/// use restitution::theory::*;
/// // No friction: θ = 1/2, α = 0, e = e_α at any incidence.
/// let e = theory_restitution(3.0, 0.0, NU_PAPER, 0.95, XC_XA_PAPER, TanAlphaSign::Derived);
/// assert!((e - 0.95).abs() < 1e-14);
/// ```
pub fn theory_restitution(
    psi1: f64,
    mu: f64,
    nu: f64,
    e_alpha: f64,
    xc_xa_over_r: f64,
    sign: TanAlphaSign,
) -> f64 {
    theory_chain(
        psi1,
        mu,
        nu,
        e_alpha,
        xc_xa_over_r,
        sign,
        MuAlphaForm::AsPrinted,
    )
    .e
}

/// Eqs. (6)–(9) at a given tan α (a measured one, say, instead of eq. (5)'s): e as a function of
/// Ψ1, the measured μ, e_α and tan α along the sliding direction.
///
/// ```
/// use restitution::theory::*;
/// // α = 0: the normal is not rotated and e = e_α.
/// let e = restitution_at_tan_alpha(4.0, 0.3, 0.85, 0.0, MuAlphaForm::AsPrinted);
/// assert!((e - 0.85).abs() < 1e-15);
/// // A ramp (tan α > 0) raises e at oblique incidence.
/// assert!(restitution_at_tan_alpha(4.0, 0.3, 0.85, 0.05, MuAlphaForm::AsPrinted) > 0.85);
/// ```
pub fn restitution_at_tan_alpha(
    psi1: f64,
    mu: f64,
    e_alpha: f64,
    tan_alpha: f64,
    mu_form: MuAlphaForm,
) -> f64 {
    let p1a = psi1_alpha(psi1, tan_alpha);
    let mua = match mu_form {
        MuAlphaForm::AsPrinted => mu_alpha(mu, tan_alpha),
        MuAlphaForm::FromVectors => mu_alpha_from_vectors(mu, tan_alpha),
    };
    restitution_from_alpha(e_alpha, p1a, psi2_alpha(p1a, e_alpha, mua), tan_alpha)
}

/// e of eqs. (4)–(9) under both readings of the sign of eq. (5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SignPair {
    /// With [`TanAlphaSign::AsPrinted`].
    pub as_printed: f64,
    /// With [`TanAlphaSign::Derived`].
    pub derived: f64,
}

/// [`theory_restitution`] for both signs of eq. (5), for reports that show both.
pub fn theory_restitution_both(
    psi1: f64,
    mu: f64,
    nu: f64,
    e_alpha: f64,
    xc_xa_over_r: f64,
) -> SignPair {
    SignPair {
        as_printed: theory_restitution(
            psi1,
            mu,
            nu,
            e_alpha,
            xc_xa_over_r,
            TanAlphaSign::AsPrinted,
        ),
        derived: theory_restitution(psi1, mu, nu, e_alpha, xc_xa_over_r, TanAlphaSign::Derived),
    }
}

/// Eq. (11), the asperity model (the paper calls it a toy model):
/// μ = [π η0ρR/(1+e)] · Ψ1/(1+βΨ1²) · √[Ψ1²/(1+Ψ1²) · ln((4/(|v(0)|/c)) √(1+Ψ1²))] · |v(0)|/c.
///
/// The paper's 40 is 4c/|v(0)| at |v(0)| = 0.1c; here it is 4/`v0_over_c`, which reduces to 40
/// at [`V0_PAPER`]. The logarithm is ln(4c/v_n(0)) of τc with v_n(0) = |v(0)| cos γ.
/// Odd in Ψ1; for small Ψ1 it grows as Ψ1² (the sliding length is itself ∝ v_t).
///
/// ```
/// use restitution::theory::*;
/// let mu = asperity_friction(3.0, 1.0, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
/// assert!((mu - 0.061259).abs() < 1e-6);
/// ```
pub fn asperity_friction(psi1: f64, e: f64, eta0_rho_r: f64, beta: f64, v0_over_c: f64) -> f64 {
    let p2 = psi1 * psi1;
    let log_term = (CONTACT_TIME_LOG_FACTOR / v0_over_c * (1.0 + p2).sqrt()).ln();
    PI * eta0_rho_r / (1.0 + e) * psi1 / (1.0 + beta * p2)
        * (p2 / (1.0 + p2) * log_term).sqrt()
        * v0_over_c
}

/// τc = π (R/c) √ln(4c/v_n), in units of R/c; `v_n_over_c` is the normal speed v_n(0)/c.
/// Defined for 0 < v_n/c < 4 (NaN otherwise).
///
/// ```
/// let tc = restitution::theory::contact_duration(0.1);
/// assert!((tc - 6.0339).abs() < 1e-4);
/// ```
pub fn contact_duration(v_n_over_c: f64) -> f64 {
    PI * (CONTACT_TIME_LOG_FACTOR / v_n_over_c).ln().sqrt()
}

// ---------------------------------------------------------------------------------------------
// Vector route
// ---------------------------------------------------------------------------------------------

/// A plane vector (x, y).
pub type Vec2 = [f64; 2];

/// Scalar product.
pub fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// An orthonormal pair (n, t): n the normal out of the wall, t the tangent along the motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Unit normal.
    pub n: Vec2,
    /// Unit tangent, n rotated by −90°.
    pub t: Vec2,
}

impl Frame {
    /// The undeformed wall of Fig. 3: n = (0, 1) upwards, t = (1, 0) along the motion.
    pub fn wall() -> Frame {
        Frame {
            n: [0.0, 1.0],
            t: [1.0, 0.0],
        }
    }

    /// Eq. (6) rotation: n_α = cos α n − sin α t, t_α = sin α n + cos α t.
    pub fn rotated(&self, alpha: f64) -> Frame {
        let (s, c) = alpha.sin_cos();
        Frame {
            n: [c * self.n[0] - s * self.t[0], c * self.n[1] - s * self.t[1]],
            t: [s * self.n[0] + c * self.t[0], s * self.n[1] + c * self.t[1]],
        }
    }
}

/// Collision observables projected on one frame (eqs. (1), (6) and the definitions of Ψ1, Ψ2, μ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameObservables {
    /// e = −(v(τc)·n)/(v(0)·n), eq. (1) (e_α in the rotated frame).
    pub e: f64,
    /// Ψ1 = −(v(0)·t)/(v(0)·n).
    pub psi1: f64,
    /// Ψ2 = −(v(τc)·t)/(v(0)·n).
    pub psi2: f64,
    /// μ = |J·t|/|J·n| with J ∝ v(τc) − v(0).
    pub mu: f64,
    /// −(J·t)/(J·n): equals μ when friction opposes the sliding.
    pub mu_signed: f64,
}

/// Projects v(0) and v(τc) (centre-of-mass velocities; the mass cancels in μ) on a frame.
pub fn observables_in_frame(frame: &Frame, v0: Vec2, v1: Vec2) -> FrameObservables {
    let v0n = dot(v0, frame.n);
    let j = [v1[0] - v0[0], v1[1] - v0[1]];
    let jn = dot(j, frame.n);
    let jt = dot(j, frame.t);
    FrameObservables {
        e: -dot(v1, frame.n) / v0n,
        psi1: -dot(v0, frame.t) / v0n,
        psi2: -dot(v1, frame.t) / v0n,
        mu: jt.abs() / jn.abs(),
        mu_signed: -jt / jn,
    }
}

/// Velocity of a body point at offset `r` from the centre: v + ω ẑ × r = (v_x − ω r_y, v_y + ω r_x).
pub fn contact_point_velocity(v: Vec2, omega: f64, r: Vec2) -> Vec2 {
    [v[0] - omega * r[1], v[1] + omega * r[0]]
}

/// Fine grid for the peaks of the paper's curves (Ψ1 step).
pub const PAPER_CURVE_STEP: f64 = 0.01;

/// The largest value of `f` on the fine grid of [0, 10] (step [`PAPER_CURVE_STEP`]): (Ψ1, value).
pub fn paper_curve_peak(f: impl Fn(f64) -> f64) -> (f64, f64) {
    let n = (PSI1_MAX_PAPER / PAPER_CURVE_STEP).round() as usize;
    (0..=n)
        .map(|k| k as f64 * PAPER_CURVE_STEP)
        .map(|p| (p, f(p)))
        .filter(|(_, v)| v.is_finite())
        .fold(
            (0.0, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
}

/// The peak (Ψ1, value) of the paper's eq. (11) μ at impact speed `speed` (e = 1).
pub fn paper_mu_peak(speed: f64) -> (f64, f64) {
    paper_curve_peak(|p| paper_mu(p, speed))
}

/// The paper's μ(Ψ1): eq. (11) with its η0ρR and β, e = 1.
pub fn paper_mu(psi: f64, speed: f64) -> f64 {
    asperity_friction(psi, 1.0, ETA0_RHO_R_PAPER, BETA_PAPER, speed)
}

/// The paper's e(Ψ1) for a given μ: eqs. (4)–(9) with e_α = 0.95 and the derived sign.
pub fn paper_e(psi: f64, mu: f64) -> f64 {
    theory_restitution(
        psi,
        mu,
        NU_PAPER,
        E_ALPHA_PAPER,
        XC_XA_PAPER,
        TanAlphaSign::Derived,
    )
}
