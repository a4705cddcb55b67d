//! The options of the `restitution` subcommands that live in the library's stages, as typed on
//! the command line (clap), and their conversion into the library's plain requests. The library
//! holds no argument parsing.

pub mod bench;
pub mod ensemble;
pub mod plot;
pub mod scan;
pub mod validate;
