//! The validation suite: checks of the model against the paper, apart from the claims.
//! [`elastic`] measures ν and E of the random lattice (claims C1, C2) on the linearised
//! [`network`], [`conservation`] the energy error and the integrators' order (C14), [`audit`]
//! the units reading and the other open choices; [`validate`] runs them and gives the verdicts,
//! [`markdown`] writes `VALIDATION.md`; [`referee`] holds the referee's checks of the observables
//! (Δτ convergence, paired contact laws).

pub mod audit;
pub mod conservation;
pub mod elastic;
pub mod markdown;
pub mod network;
pub mod protocols;
pub mod referee;
pub mod validate;
