//! The `restitution` commands: each command's options as typed on the command line (clap), their
//! conversion into the library's plain requests, and one function a command that runs it and
//! prints. `main.rs` only parses and dispatches; the library holds no argument parsing and
//! prints nothing but progress bars.

pub mod bench;
pub mod ensemble;
pub mod fit;
pub mod impact;
pub mod plot;
pub mod reproduce;
pub mod scan;
pub mod validate;

use restitution::ensemble::spec::read_config;
use restitution::ensemble::EnsembleError;
use restitution::model::overrides::parse_overrides;
use restitution::model::params::{ModelParams, UnitsReading};
use restitution::plot::PlotError;
use std::path::PathBuf;

/// Options shared by every command that runs the model.
#[derive(clap::Args, Clone)]
pub struct ModelArgs {
    /// TOML file of model parameters; omitted fields keep the paper's values.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Units reading: literal, lattice-sound, wall-sound or scale:<s> (paper/MODEL.md §6).
    #[arg(long)]
    pub reading: Option<String>,
    /// Set any model parameter, KEY=VALUE (repeatable; e.g. --set roughness=0.01 --set
    /// contact_form=gradient), checked as in a config file and applied last.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ModelArgs {
    /// The parameters these options give: the config file (a run.toml's `[params]` too), the
    /// reading, then each `--set`.
    pub fn params(&self) -> Result<ModelParams, String> {
        let mut p = match &self.config {
            Some(path) => read_config(path).map_err(|e| e.to_string())?,
            None => ModelParams::default(),
        };
        if let Some(r) = &self.reading {
            p.reading = r.parse::<UnitsReading>().map_err(|e| e.to_string())?;
        }
        let set = parse_overrides(&self.set).map_err(|e| e.to_string())?;
        let p = p.with_overrides(&set).map_err(|e| e.to_string())?;
        Ok(p)
    }
}

pub fn ensemble_failure(e: EnsembleError) -> Failure {
    if e.is_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Run(e.to_string())
    }
}

pub fn plot_failure(e: PlotError) -> Failure {
    if e.is_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Run(e.to_string())
    }
}

/// How a command failed: the user's input (exit status 2) or the run (1), with its one sentence.
pub enum Failure {
    Input(String),
    Run(String),
}
