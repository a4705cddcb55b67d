//! restitution: a verification harness for Kuninaka & Hayakawa, "The anomalous behavior of
//! coefficient of normal restitution in the oblique impact", Phys. Rev. Lett. 93, 154301 (2004),
//! DOI 10.1103/PhysRevLett.93.154301.
//!
//! Data flow, one module a stage: [`params`] → [`lattice`] → [`system`] → [`forces`] →
//! [`integrator`] → [`impact`]. The validation stages ([`elastic`], [`conservation`], [`audit`])
//! check the model against the paper; [`validate`] runs them and writes the report.

pub mod audit;
pub mod conservation;
pub mod elastic;
pub mod forces;
pub mod impact;
pub mod integrator;
pub mod lattice;
pub mod params;
pub mod system;
pub mod validate;
