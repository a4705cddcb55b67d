//! The validation suite: checks of the model against the paper, apart from the claims.
//! [`elastic`] measures ν and E of the random lattice (claims C1, C2), [`conservation`] the energy
//! error and the integrators' order (C14), [`audit`] the units reading and the other open
//! choices; [`validate`] runs them, gives the verdicts and writes `VALIDATION.md`.

pub mod audit;
pub mod conservation;
pub mod elastic;
pub mod markdown;
pub mod validate;
