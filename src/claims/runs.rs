//! The runs behind the verdicts, and how far each one is.
//!
//! Every claim judged on a sweep names that sweep in the ledger's `command`
//! (`restitution sweep … --out paper/results/<dir> …`). A verdict is only as final as its run: a
//! run with fewer disks recorded than its spec asks for (a sweep still growing), made by another
//! results version, or not made at all gives a verdict that can change when the run is
//! completed. The report lists every such run with the command that completes it, and marks the
//! verdicts that rest on it as **provisional** (`ClaimResult::pending`). The state is the one
//! `restitution sweep … --dry-run` prints for the same command (tests/suite/ledger.rs checks that the
//! two agree).

use crate::claims::ledger::{Claim, ClaimResult};
use crate::ensemble::run::{plan_of, DirPlan};
use crate::ensemble::spec::SweepRequest;
use crate::ensemble::stored::Runs;
use serde::Serialize;
use std::path::Path;

/// Seed of disk 0 in every sweep of the report (disk k uses seed + k).
pub const SEED_BASE: u64 = 1;

/// Presets of the paper's variants, in the order of the report.
pub const VARIANTS: [&str; 5] = ["hard-wall", "fixed-vn", "slow", "small", "smooth"];

/// A run behind a verdict that is a preset with changes: its directory under `paper/results/`
/// and the sweep it is (the ledger's command for it says the same; tests/suite/ledger.rs).
#[derive(Clone, Copy, Debug)]
pub struct ExtraRun {
    pub dir: &'static str,
    pub preset: &'static str,
    /// The angle grid, where it is not the preset's.
    pub psi: Option<&'static str>,
    /// `--set` changes.
    pub set: &'static [&'static str],
    /// The seed of disk 0.
    pub seed: u64,
}

impl ExtraRun {
    /// The sweep as `restitution sweep` would be asked for it.
    pub fn request(&self) -> crate::ensemble::spec::SweepRequest {
        crate::ensemble::spec::SweepRequest {
            psi: self.psi.map(str::to_string),
            preset: Some(self.preset.to_string()),
            seed: Some(self.seed),
            set: self.set.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        }
    }
}

/// C9 at v_n = 0.01c, where the 8R wall holds every impact.
pub const FIXED_VN_SLOW: ExtraRun = ExtraRun {
    dir: "fixed-vn-slow",
    preset: "fixed-vn",
    psi: None,
    set: &["speed=0.01"],
    seed: SEED_BASE,
};

/// C13 on fresh disks: the main preset at normal incidence, seeds 101–200.
pub const REAR_CONFIRM: ExtraRun = ExtraRun {
    dir: "c13-confirm",
    preset: "main",
    psi: Some("0"),
    set: &[],
    seed: 101,
};

/// C21: normal incidence at the impact speeds besides `slow`'s 0.01c and `main`'s 0.1c.
pub const HERTZ_RUNS: [ExtraRun; 4] = [
    ExtraRun {
        dir: "hertz/v0.005",
        preset: "main",
        psi: Some("0"),
        set: &["speed=0.005"],
        seed: SEED_BASE,
    },
    ExtraRun {
        dir: "hertz/v0.02",
        preset: "main",
        psi: Some("0"),
        set: &["speed=0.02"],
        seed: SEED_BASE,
    },
    ExtraRun {
        dir: "hertz/v0.05",
        preset: "main",
        psi: Some("0"),
        set: &["speed=0.05"],
        seed: SEED_BASE,
    },
    ExtraRun {
        dir: "hertz/v0.2",
        preset: "main",
        psi: Some("0"),
        set: &["speed=0.2"],
        seed: SEED_BASE,
    },
];

/// One run directory behind one or more verdicts.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RunState {
    /// The run directory, relative to the repository root.
    pub dir: String,
    /// What `sweep --dry-run` says of it (the [`DirPlan`] text, or why the stored run is not the
    /// ledger's sweep).
    pub state: String,
    /// Every pair the spec asks for is recorded.
    pub complete: bool,
    /// The claims whose ledger command names this directory.
    pub claims: Vec<String>,
    /// The ledger's command that makes or completes it.
    pub command: String,
}

/// The `--out` directories of the `restitution sweep` commands in a ledger command line, each
/// with the sweep's own command text.
pub fn sweep_outs(command: &str) -> Vec<(String, String)> {
    command
        .split("&&")
        .map(str::trim)
        .filter(|c| c.starts_with("restitution sweep "))
        .filter_map(|c| {
            let words: Vec<&str> = c.split_whitespace().collect();
            let at = words.iter().position(|w| *w == "--out")?;
            Some((words.get(at + 1)?.to_string(), c.to_string()))
        })
        .collect()
}

/// The state of every run the ledger's sweeps name, `request_of` giving the sweep a directory
/// holds (the reproduction's own list of sweeps); a directory it does not know is reported as
/// such.
pub fn states(
    runs: &Runs,
    claims: &[Claim],
    request_of: impl Fn(&str) -> Option<SweepRequest>,
) -> Vec<RunState> {
    let mut out: Vec<RunState> = Vec::new();
    for c in claims {
        for (dir, command) in sweep_outs(&c.command) {
            if let Some(s) = out.iter_mut().find(|s| s.dir == dir) {
                if !s.claims.contains(&c.id) {
                    s.claims.push(c.id.clone());
                }
                continue;
            }
            let (state, complete) = match request_of(&dir).map(|r| r.spec()) {
                None => ("not a sweep the reproduction reads".to_string(), false),
                Some(Err(e)) => (format!("its sweep cannot be built: {e}"), false),
                Some(Ok(spec)) => match runs
                    .find(Path::new(&dir))
                    .and_then(|r| r.map_or(Ok(DirPlan::New), |r| plan_of(&r, &spec)))
                {
                    Ok(plan) => {
                        let complete =
                            matches!(plan, DirPlan::Same { done, pairs } if done >= pairs);
                        (plan.to_string(), complete)
                    }
                    Err(e) => (format!("not the ledger's sweep: {e}"), false),
                },
            };
            out.push(RunState {
                dir,
                state,
                complete,
                claims: vec![c.id.clone()],
                command,
            });
        }
    }
    out
}

/// Marks each verdict resting on an incomplete run as provisional (`pending` lists the runs).
pub fn mark_pending(results: &mut [ClaimResult], runs: &[RunState]) {
    for r in results.iter_mut() {
        r.pending = runs
            .iter()
            .filter(|s| !s.complete && s.claims.contains(&r.id))
            .map(|s| format!("{}: {}", s.dir, s.state))
            .collect();
    }
}

/// The report's section: every run behind a verdict, its state, and the command that completes
/// the incomplete ones.
pub fn markdown(runs: &[RunState]) -> String {
    let mut s = String::from(
        "## Runs behind the verdicts\n\nEach claim's run as the ledger's command names it, and what \
         `restitution sweep … --dry-run` says of its directory. A verdict resting on a run that is \
         not complete is marked **provisional** in the claims table: it can change when the run is \
         completed by the command shown (every sweep resumes where it stopped).\n\n\
         | run directory | claims | state | command |\n|---|---|---|---|\n",
    );
    for r in runs {
        s.push_str(&format!(
            "| `{}` | {} | {}{} | `{}` |\n",
            r.dir,
            r.claims.join(", "),
            if r.complete { "" } else { "**incomplete**: " },
            r.state,
            r.command
        ));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outs_of_a_chained_command_are_each_sweeps() {
        let outs = sweep_outs(
            "restitution sweep --preset main --psi 0 --out a/b --seed 1 && restitution fit x && \
             restitution sweep --out c --preset slow",
        );
        assert_eq!(
            outs.iter().map(|o| o.0.as_str()).collect::<Vec<_>>(),
            ["a/b", "c"]
        );
        assert!(outs[1].1.ends_with("--preset slow"));
    }
}
