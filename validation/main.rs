//! The validation suite, as one test binary: each module is one check of the model against a
//! law or another engine (validation/README.md). Run one with `cargo test --test validation
//! <name>::`.

mod audit;
mod conservation;
mod lammps;
mod moduli;
