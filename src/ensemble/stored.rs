//! A run directory read once (issue 31): its spec (`run.json`) and its records (`impacts.jsonl`)
//! as one value, [`Run`], which every later stage (the summaries, the evidence, the fits, the
//! figures, the verdicts) takes instead of the directory's path. [`Runs`] holds the directories
//! one report reads, each read at most once however many stages ask for it; the composition root
//! (`restitution reproduce`, `judge`, `sensitivity`) makes one and hands it down.
//!
//! Reading never writes: `results.csv` and the summaries are rewritten only by the commands that
//! make a run (`sweep`, `merge`, `summarize`).

use crate::ensemble::records::{read_records, Records};
use crate::ensemble::spec::RunSpec;
use crate::ensemble::summary::{summarize_records, EnsembleSummary};
use crate::ensemble::{EnsembleError, SPEC_JSON};
use std::cell::{OnceCell, RefCell};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// One run directory as it stands: the spec it was made with and every record read back (a run
/// still in progress is read as far as it has got; a torn last line is left out).
#[derive(Clone, Debug)]
pub struct Run {
    /// The directory, as given.
    pub dir: PathBuf,
    pub spec: RunSpec,
    pub records: Records,
    /// The summary of the records, computed the first time a stage asks for it.
    summary: OnceCell<EnsembleSummary>,
}

impl Run {
    /// Reads `dir`'s spec and records.
    pub fn read(dir: &Path) -> Result<Run, EnsembleError> {
        let spec = RunSpec::load(dir)?;
        let records = read_records(dir, &spec)?;
        Ok(Run {
            dir: dir.to_path_buf(),
            spec,
            records,
            summary: OnceCell::new(),
        })
    }

    /// Whether `dir` holds a run (its `run.json`).
    pub fn exists(dir: &Path) -> bool {
        dir.join(SPEC_JSON).exists()
    }

    /// The per-angle rows and per-disk samples of the run's records (computed once).
    pub fn summary(&self) -> &EnsembleSummary {
        self.summary
            .get_or_init(|| summarize_records(&self.spec, &self.records.records))
    }

    /// The directory as text, for reports.
    pub fn shown(&self) -> String {
        self.dir.display().to_string()
    }
}

/// The run directories of one report, each read the first time a stage asks for it and shared
/// after that.
#[derive(Debug, Default)]
pub struct Runs {
    read: RefCell<BTreeMap<PathBuf, Rc<Run>>>,
}

impl Runs {
    pub fn new() -> Runs {
        Runs::default()
    }

    /// The run in `dir`, read now if no stage has read it yet.
    pub fn get(&self, dir: &Path) -> Result<Rc<Run>, EnsembleError> {
        if let Some(run) = self.read.borrow().get(dir) {
            return Ok(Rc::clone(run));
        }
        let run = Rc::new(Run::read(dir)?);
        self.read
            .borrow_mut()
            .insert(dir.to_path_buf(), Rc::clone(&run));
        Ok(run)
    }

    /// The run in `dir`, or `None` where `dir` holds none.
    pub fn find(&self, dir: &Path) -> Result<Option<Rc<Run>>, EnsembleError> {
        if Run::exists(dir) {
            self.get(dir).map(Some)
        } else {
            Ok(None)
        }
    }

    /// How many directories have been read.
    pub fn len(&self) -> usize {
        self.read.borrow().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_without_a_run_is_none_and_reads_nothing() {
        let runs = Runs::new();
        let dir = std::env::temp_dir().join("restitution-stored-none");
        assert!(runs.find(&dir).unwrap().is_none());
        assert!(runs.is_empty());
    }
}
