//! `restitution plot`: options as typed on the command line.

use std::path::PathBuf;

/// `restitution plot`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct PlotArgs {
    /// The run directory.
    pub dir: PathBuf,
    /// Theory curves: CSV with columns psi1,e_theory,mu_theory.
    #[arg(long)]
    pub theory: Option<PathBuf>,
    /// Directory for the figures (default: the run directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
}
