//! Committed artifacts cannot go stale: every committed run directory's `summary.csv` and
//! `summary.json` are what the project's summary code makes of its `impacts.jsonl` today (byte
//! for byte: values to the last bit as written, counts exactly), and the README's claims table is
//! the one in `paper/REPRODUCTION.md`. A failure names the file and the command that rewrites it.

use restitution::ensemble::summary::{load, summary_csv, summary_json, SUMMARY_CSV, SUMMARY_JSON};
use std::path::{Path, PathBuf};

/// Every committed run directory: `paper/results/*`, the scan cells `paper/results/*/*` and
/// `paper/quick/runs/*`.
fn run_dirs() -> Vec<PathBuf> {
    let children = |parent: &Path| -> Vec<PathBuf> {
        let mut found: Vec<PathBuf> = std::fs::read_dir(parent)
            .unwrap_or_else(|e| panic!("{}: {e}", parent.display()))
            .map(|e| e.expect("entry").path())
            .filter(|p| p.is_dir())
            .collect();
        found.sort();
        found
    };
    let mut dirs = Vec::new();
    for parent in ["paper/results", "paper/quick/runs"] {
        for dir in children(Path::new(parent)) {
            if dir.join("impacts.jsonl").is_file() {
                dirs.push(dir);
            } else if parent == "paper/results" {
                // A scan folder: its cells are run directories.
                dirs.extend(
                    children(&dir)
                        .into_iter()
                        .filter(|c| c.join("impacts.jsonl").is_file()),
                );
            }
        }
    }
    dirs
}

#[test]
fn committed_summaries_are_recomputed_from_their_impacts() {
    let dirs = run_dirs();
    assert!(dirs.len() >= 7, "too few run directories found: {dirs:?}");
    let mut stale = Vec::new();
    for dir in &dirs {
        let summary = load(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let csv = summary_csv(&summary.rows);
        let json = serde_json::to_string_pretty(&summary_json(&summary.rows)).unwrap() + "\n";
        let committed = |name: &str| std::fs::read(dir.join(name)).unwrap_or_default();
        if committed(SUMMARY_CSV) != csv {
            stale.push(dir.join(SUMMARY_CSV));
        }
        if committed(SUMMARY_JSON) != json.as_bytes() {
            stale.push(dir.join(SUMMARY_JSON));
        }
    }
    assert!(
        stale.is_empty(),
        "stale summaries (rewrite with `restitution summarize DIR`): {stale:?}"
    );
}

/// The claims table of a Markdown text: the lines from its header to the first non-table line.
fn claims_table(text: &str) -> Vec<&str> {
    text.lines()
        .skip_while(|l| !l.starts_with("| claim |"))
        .take_while(|l| l.starts_with('|'))
        .collect()
}

#[test]
fn the_readme_shows_the_reports_claims_table() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let block = readme
        .split("<!-- BEGIN CLAIMS -->")
        .nth(1)
        .and_then(|b| b.split("<!-- END CLAIMS -->").next())
        .expect("the README's claims block");
    let report = std::fs::read_to_string(Path::new("paper/REPRODUCTION.md")).unwrap();
    let table = claims_table(&report);
    assert!(table.len() > 2, "no claims table in paper/REPRODUCTION.md");
    assert_eq!(
        claims_table(block),
        table,
        "the README's claims block is not paper/REPRODUCTION.md's table; copy it over"
    );
}

/// The distance tables of the committed sensitivity reports name the peaks the verdicts judge:
/// in every cell, the Ψ1 and value of e's and μ's peak are those of the cell's `peaks` (C4's and
/// C5's whole-disk rule), whose interval holds the point estimate, as the judge's text gives it.
#[test]
fn the_sensitivity_distances_use_the_judges_peaks() {
    for path in ["paper/sensitivity.json", "paper/refine/sensitivity.json"] {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let cells = json["cells"].as_array().unwrap();
        assert!(!cells.is_empty(), "{path}");
        for c in cells {
            for (id, of, psi_key, value_key) in [
                ("C4", "e", "e_peak_psi", "e_peak_value"),
                ("C5", "mu", "mu_peak_psi", "mu_peak_value"),
            ] {
                let name = &c["name"];
                let peak = &c["peaks"][of];
                let num = |k: &str| peak[k].as_f64().unwrap();
                let (psi, lo, hi, p) = (num("psi1"), num("lo"), num("hi"), num("p_in_window"));
                assert!(
                    lo <= psi + 1e-9 && psi <= hi + 1e-9,
                    "{path} {name} {id}: {peak}"
                );
                assert!((0.0..=1.0).contains(&p), "{path} {name} {id}: {peak}");
                // The verdict's text names the same peak ("… Ψ1 = 9.5 with 95% interval …").
                let ours = c["ours"][id].as_str().unwrap();
                // A cell with too few disks at some angle names no peak: its verdict is open.
                if ours.ends_with("disks at the thinnest angle") {
                    assert_eq!(c["verdicts"][id], "inconclusive", "{path} {name} {id}");
                } else {
                    let named: f64 = ours
                        .split("Ψ1 = ")
                        .nth(1)
                        .unwrap()
                        .split(' ')
                        .next()
                        .unwrap()
                        .parse()
                        .unwrap();
                    assert!((named - psi).abs() < 5e-3, "{path} {name} {id}: {ours}");
                }
                let d = &c["distance"];
                assert_eq!(
                    d[psi_key]["ours"].as_f64().unwrap(),
                    psi,
                    "{path} {name} {id}"
                );
                assert_eq!(
                    d[value_key]["ours"].as_f64().unwrap(),
                    num("value"),
                    "{path} {name} {id}"
                );
            }
        }
    }
}

/// GitHub's anchor of a Markdown heading: lower case, punctuation dropped (but `-` and `_`),
/// spaces as hyphens.
fn heading_anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The relative link targets `[text](target)` of a Markdown text (images included), without
/// web addresses.
fn relative_links(text: &str) -> Vec<String> {
    text.split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .map(|t| t.trim().to_string())
        .filter(|t| !t.is_empty() && !t.contains("://") && !t.starts_with("mailto:"))
        .collect()
}

/// Every relative link of the README and of the documents behind it resolves: the file exists,
/// and an anchor names a heading of it.
#[test]
fn the_documents_links_resolve() {
    let docs = [
        "README.md",
        "paper/FINDINGS.md",
        "paper/PERFORMANCE.md",
        "paper/FORMATS.md",
        "paper/cluster.md",
    ];
    let mut broken = Vec::new();
    for doc in docs {
        let text = std::fs::read_to_string(doc).unwrap();
        let base = Path::new(doc).parent().unwrap();
        for link in relative_links(&text) {
            let (file, anchor) = link.split_once('#').unwrap_or((&link, ""));
            let target = if file.is_empty() {
                PathBuf::from(doc)
            } else {
                base.join(file)
            };
            if !target.exists() {
                broken.push(format!("{doc}: {link} (no {})", target.display()));
                continue;
            }
            if !anchor.is_empty() {
                let headings = std::fs::read_to_string(&target).unwrap();
                let found = headings
                    .lines()
                    .filter_map(|l| l.strip_prefix('#'))
                    .map(|l| heading_anchor(l.trim_start_matches('#')))
                    .any(|a| a == anchor);
                if !found {
                    broken.push(format!("{doc}: {link} (no heading #{anchor})"));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
}

/// The README stays a front door (issue 24: about 200 lines), and its source map names every
/// source file of the crate.
#[test]
fn the_readme_is_short_and_its_source_map_is_complete() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let lines = readme.lines().count();
    assert!(
        lines <= 200,
        "README.md has {lines} lines; keep it to about 200"
    );
    let map = readme
        .split("\n## Source map")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("a Source map section");
    let mut missing = Vec::new();
    let mut stack = vec![PathBuf::from("src")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                let name = path.file_name().unwrap().to_string_lossy().to_string();
                if !map.contains(&format!("{name}/")) && !map.contains(&format!("`{name}`")) {
                    missing.push(path.display().to_string());
                }
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let stem = path.file_stem().unwrap().to_string_lossy().to_string();
                if ["mod", "lib", "main"].contains(&stem.as_str()) {
                    continue;
                }
                let named = map.contains(&format!("`{stem}`"))
                    || map.contains(&format!("`{stem}/`"))
                    || map.contains(&format!("{stem}.rs"));
                if !named {
                    missing.push(path.display().to_string());
                }
            }
        }
    }
    missing.sort();
    assert!(
        missing.is_empty(),
        "the README's source map leaves out {missing:?}"
    );
}
