//! The ledger reads the paper as written (issue 30): every claim quotes the paper's words, which
//! stand in the paper's TeX source (checked where the source is present: `../shared/paper/`,
//! as in CI); every claim has a kind; every command the ledger gives for a sweep describes
//! exactly its committed run directory, complete and of the current results version; and the
//! numbers quoted in the ledger's reasons are what the code computes.

use restitution::claims::ledger::{claims, detex, ClaimKind};
use restitution::claims::peaks::shape;
use restitution::model::RESULTS_VERSION;
use restitution::stats::paired::DiskTable;
use std::path::Path;
use std::process::Command;

/// Where the paper's TeX source lies beside the repository (not committed: the paper is not ours).
const PAPER_TEX: &str = "../shared/paper/kuninaka-hayakawa-2004.tex";

#[test]
fn every_quote_stands_in_the_papers_source() {
    let Ok(tex) = std::fs::read_to_string(PAPER_TEX) else {
        eprintln!("{PAPER_TEX} is not here: the quotes are not checked on this machine");
        return;
    };
    let plain = detex(&tex);
    for c in claims() {
        let quote = c.quote.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            quote.len() >= 20,
            "{}: a quote this short says nothing",
            c.id
        );
        assert!(
            plain.contains(&quote),
            "{}: its quote is not in the paper's text: {quote:?}",
            c.id
        );
    }
}

#[test]
fn detex_writes_the_markup_out() {
    assert_eq!(
        detex("$\\nu=(7.50 \\pm 0.11) \\times 10^{-2}$ and eq.(\\ref{toy})\\cite{x}."),
        "ν=(7.50 ± 0.11) × 10^-2 and eq.(11)."
    );
    assert_eq!(detex("${\\bf v}(0)$\n  and\t$\\Psi_1$"), "v(0) and Ψ_1");
}

#[test]
fn every_claim_has_a_kind_and_the_kinds_are_the_papers() {
    let c = claims();
    let ids: Vec<String> = c.iter().map(|c| c.id.clone()).collect();
    let expected: Vec<String> = (1..=21).map(|k| format!("C{k}")).collect();
    assert_eq!(ids, expected);
    let kind = |id: &str| c.iter().find(|c| c.id == id).unwrap().kind;
    for id in ["C1", "C2", "C8", "C9", "C12"] {
        assert_eq!(kind(id), ClaimKind::Cited, "{id}");
    }
    assert_eq!(kind("C15"), ClaimKind::Input);
    assert_eq!(kind("C16"), ClaimKind::Implied);
    assert_eq!(kind("C17"), ClaimKind::Ours);
    assert_eq!(kind("C20"), ClaimKind::Theory);
    for id in ["C3", "C4", "C5", "C18", "C19", "C21"] {
        assert_eq!(kind(id), ClaimKind::Finding, "{id}");
    }
    // A claim about a size states its margin's reason.
    for c in &c {
        let sized = c
            .numbers
            .keys()
            .any(|k| k.contains("margin") || k == "fall_fraction");
        assert!(
            !sized || c.margin_reason.as_deref().is_some_and(|r| r.len() > 20),
            "{} has a margin without its reason",
            c.id
        );
    }
}

/// The `restitution sweep …` commands of a ledger command line, as argument lists.
fn sweep_commands(command: &str) -> Vec<Vec<String>> {
    command
        .split("&&")
        .map(|c| c.split_whitespace().map(str::to_string).collect::<Vec<_>>())
        .filter(|w| w.len() > 2 && w[0] == "restitution" && w[1] == "sweep")
        .map(|w| w[2..].to_vec())
        .collect()
}

/// The report's line for a run directory in its "Runs behind the verdicts" table, if listed.
fn report_line<'a>(report: &'a str, dir: &str) -> Option<&'a str> {
    let key = format!("| `{dir}` |");
    report.lines().find(|l| l.starts_with(&key))
}

/// Every ledger sweep is the sweep its committed directory holds, of the current results version
/// and 100 disks per angle. A directory it does not yet complete (a sweep still running, one to
/// grow, one not made) is listed as incomplete in `paper/REPRODUCTION.md` with what
/// `sweep --dry-run` says of it, and every verdict resting on it is marked provisional in
/// `paper/reproduction.json`.
#[test]
fn every_ledger_sweep_describes_its_committed_directory_exactly() {
    let report = std::fs::read_to_string("paper/REPRODUCTION.md").unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("paper/reproduction.json").unwrap()).unwrap();
    let pending = |id: &str| -> Vec<String> {
        json["claims"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .and_then(|c| c["pending"].as_array())
            .map_or(Vec::new(), |p| {
                p.iter().map(|x| x.as_str().unwrap().to_string()).collect()
            })
    };
    let mut checked = 0;
    for c in claims() {
        for (dir, _) in restitution::claims::runs::sweep_outs(&c.command) {
            let args = sweep_commands(&c.command)
                .into_iter()
                .find(|a| a.windows(2).any(|w| w[0] == "--out" && w[1] == dir))
                .unwrap();
            let out = Command::new(env!("CARGO_BIN_EXE_restitution"))
                .arg("sweep")
                .args(&args)
                .arg("--dry-run")
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&out.stdout);
            let first = text.lines().next().unwrap_or_default();
            assert!(
                out.status.success() && first.starts_with(&format!("{dir}: ")),
                "{}: `restitution sweep {}` is not the sweep of its directory: {first} {}",
                c.id,
                args.join(" "),
                String::from_utf8_lossy(&out.stderr)
            );
            let spec: serde_json::Value =
                serde_json::from_str(text.lines().nth(1).unwrap()).unwrap();
            assert_eq!(spec["version"], RESULTS_VERSION, "{}: {dir}", c.id);
            assert_eq!(spec["disks"], 100, "{}: {dir}", c.id);
            let state = first.trim_start_matches(&format!("{dir}: "));
            let line = report_line(&report, &dir)
                .unwrap_or_else(|| panic!("{dir} is not in REPRODUCTION.md's runs table"));
            if state.starts_with("the same sweep, complete") {
                assert!(!line.contains("**incomplete**"), "{line}");
                assert!(
                    pending(&c.id)
                        .iter()
                        .all(|p| !p.starts_with(&format!("{dir}:"))),
                    "{}: marked provisional on the complete {dir}",
                    c.id
                );
            } else {
                assert!(
                    line.contains(&format!("**incomplete**: {state}")),
                    "{}: REPRODUCTION.md does not say what --dry-run says of {dir} ({state}): {line}",
                    c.id
                );
                assert!(
                    pending(&c.id).contains(&format!("{dir}: {state}")),
                    "{}: its verdict rests on the incomplete {dir} and is not marked provisional",
                    c.id
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} ledger sweeps");
}

/// Every committed run behind a verdict was made by the current results version (an older model's
/// run is moved aside and made again, not compared with the current one's).
#[test]
fn every_run_behind_a_verdict_is_of_the_current_results_version() {
    let mut seen = 0;
    for c in claims() {
        for (dir, _) in restitution::claims::runs::sweep_outs(&c.command) {
            let path = Path::new(&dir);
            if !path.join("run.json").exists() {
                continue;
            }
            let spec = restitution::ensemble::spec::RunSpec::load(path).unwrap();
            assert_eq!(spec.version, RESULTS_VERSION, "{}", path.display());
            seen += 1;
        }
    }
    assert!(seen >= 8, "only {seen} committed runs");
}

/// The reason of C4 and C5's `fall_fraction` says the paper's own eq. (11) curve falls onto the
/// flank beyond [2, 4] by 0.27 of its rise into it: measured here on that curve (e = 1,
/// |v(0)| = 0.1c), and the ledger quotes the number.
#[test]
fn the_papers_mu_curve_falls_by_the_share_the_ledger_quotes() {
    use restitution::theory::paper_mu;
    let angles: Vec<f64> = (0..=20).map(|k| 0.5 * k as f64).collect();
    // Two identical disks on the curve: the shape of the curve itself, with no spread.
    let table = DiskTable::new(
        &angles,
        angles.iter().flat_map(|&q| {
            [
                (1, q, Some(paper_mu(q, 0.1))),
                (2, q, Some(paper_mu(q, 0.1))),
            ]
        }),
    )
    .unwrap();
    let plan = restitution::claims::ledger::evidence_plan();
    let s = shape(&table, &plan, [2.0, 4.0], 0.1, 0.01, 2).unwrap();
    let share = s.fall.value / s.rise.value;
    println!(
        "eq. (11), β = 0.21, η0ρR = 0.18: rise {:.4}, fall {:.4}, fall/rise {share:.2}",
        s.rise.value, s.fall.value
    );
    let quoted = format!("by {share:.2} of its rise");
    let c5 = claims().into_iter().find(|c| c.id == "C5").unwrap();
    assert!(
        c5.margin_reason.as_deref().unwrap_or("").contains(&quoted),
        "C5's margin_reason should say '{quoted}'"
    );
    assert!(share > 0.1, "the paper's curve must itself pass the rule");
}
