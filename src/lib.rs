//! restitution: a verification harness for Kuninaka & Hayakawa, "The anomalous behavior of
//! coefficient of normal restitution in the oblique impact", Phys. Rev. Lett. 93, 154301 (2004),
//! DOI 10.1103/PhysRevLett.93.154301.
//!
//! Data flow, one module a stage: [`params`] → [`lattice`] → [`system`] → [`forces`] →
//! [`integrator`] → [`impact`] → [`ensemble`] → [`summary`] → [`theory`] → [`fit`] → [`report`];
//! [`presets`] names the paper's sweeps, [`plot`] draws Figs. 2 and 4. The validation stages
//! ([`elastic`], [`conservation`], [`audit`]) check the model against the paper; [`validate`] runs
//! them and writes the report; [`reproduce`] runs everything and judges the claims.

pub mod audit;
pub mod conservation;
pub mod elastic;
pub mod ensemble;
pub mod files;
pub mod fit;
pub mod forces;
pub mod impact;
pub mod integrator;
pub mod lattice;
pub mod params;
pub mod plot;
pub mod presets;
pub mod refit;
pub mod report;
pub mod reproduce;
pub mod summary;
pub mod system;
pub mod theory;
pub mod validate;
