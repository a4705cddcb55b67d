//! Every path a document names exists, and every local link resolves.
//!
//! The documents are the top `README.md`, every `paper/*.md` (the generated reports included)
//! and `validation/README.md`. Two checks:
//!
//! - **Named paths.** A path is a token that starts where a word starts, with one of [`ROOTS`]
//!   (`src/`, `tests/`, `validation/`, `benches/`, `paper/`, …), and runs over ASCII letters,
//!   digits and `_ - . /`; a trailing `.` is the sentence's, not the path's. It is taken from
//!   the repository root, or from the document's folder where it starts with `./` or `../`, and
//!   it must exist (a file or a folder). Not checked: a token right after an output flag
//!   ([`OUTPUT_FLAGS`], e.g. `--out paper/results/hertz/v0.2`), which names what a command would
//!   write; and a token followed by a placeholder ([`PLACEHOLDERS`], e.g.
//!   `paper/results/<preset>/`, `psi0.5-seed$s.csv`), which is a pattern, not a path.
//! - **Links.** Every markdown link or image `](target)` whose target has no scheme resolves
//!   from the document's folder, and a `#fragment` names a heading of the target document
//!   (GitHub's anchors: lower case, punctuation dropped, spaces to hyphens, `-1`, `-2`, … for
//!   repeats).
//!
//! Both scans fail if they find nothing, so they cannot pass on a broken scanner. Each failure
//! names the document, the line and the path.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The folders (and the CI script's folder) whose paths the documents must get right.
const ROOTS: [&str; 8] = [
    "src/",
    "tests/",
    "validation/",
    "benches/",
    "paper/",
    "examples/",
    "snapshots/",
    ".ci/",
];

/// Flags whose argument is a file or folder a command writes: it need not exist yet.
const OUTPUT_FLAGS: [&str; 5] = ["--out", "--trace", "--movie", "--picture", "--trajectory"];

/// Characters that, right after a token, make it a pattern rather than a path.
const PLACEHOLDERS: [char; 5] = ['<', '$', '{', '*', '…'];

/// The fewest named paths and links the scans must find in the repository's documents: far
/// fewer than there are (hundreds), enough that a scanner which finds nothing fails.
const MIN_FOUND: usize = 20;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The documents, relative to the root: README.md, paper/*.md (sorted), validation/README.md.
fn documents(root: &Path) -> Vec<PathBuf> {
    let mut docs = vec![PathBuf::from("README.md")];
    let mut paper: Vec<PathBuf> = fs::read_dir(root.join("paper"))
        .expect("paper/ is readable")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "md"))
        .map(|p| p.strip_prefix(root).unwrap().to_path_buf())
        .collect();
    paper.sort();
    docs.extend(paper);
    docs.push(PathBuf::from("validation/README.md"));
    docs
}

/// One path or link target found in a document.
#[derive(Debug, Clone, PartialEq)]
struct Named {
    line: usize,
    /// As written (without a trailing `.`; for a link, without its `#fragment`).
    text: String,
    /// Relative to the root (folders `..` resolved).
    path: PathBuf,
    /// A link's `#fragment`, if any.
    anchor: Option<String>,
}

fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/')
}

/// `dir.join(rel)` with `.` and `..` folded, relative to the root.
fn resolve(dir: &Path, rel: &str) -> PathBuf {
    let mut out = PathBuf::new();
    for part in dir.join(rel).components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// Whether `before` (the line up to a token) ends with an output flag and its separator.
fn after_output_flag(before: &str) -> bool {
    let b = before.trim_end_matches([' ', '=', '"', '\'']);
    OUTPUT_FLAGS.iter().any(|flag| {
        b.strip_suffix(flag)
            .is_some_and(|rest| rest.is_empty() || rest.ends_with([' ', '`', '(']))
    })
}

/// The paths named in `text`, a document in the folder `dir` (relative to the root).
fn paths_in(dir: &Path, text: &str) -> Vec<Named> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let chars: Vec<(usize, char)> = line.char_indices().collect();
        let mut k = 0;
        while k < chars.len() {
            let (start, c) = chars[k];
            let starts_word = k == 0 || !is_path_char(chars[k - 1].1);
            if !(starts_word && is_path_char(c)) {
                k += 1;
                continue;
            }
            let mut e = k;
            while e < chars.len() && is_path_char(chars[e].1) {
                e += 1;
            }
            let end = chars.get(e).map_or(line.len(), |&(b, _)| b);
            let next = chars.get(e).map(|&(_, c)| c);
            k = e;
            let token = line[start..end].trim_end_matches('.');
            let mut body = token;
            while let Some(rest) = body.strip_prefix("../").or_else(|| body.strip_prefix("./")) {
                body = rest;
            }
            if !ROOTS.iter().any(|r| body.starts_with(r))
                || next.is_some_and(|n| PLACEHOLDERS.contains(&n))
                || after_output_flag(&line[..start])
            {
                continue;
            }
            let path = if body.len() == token.len() {
                PathBuf::from(body.trim_end_matches('/'))
            } else {
                resolve(dir, token.trim_end_matches('/'))
            };
            found.push(Named {
                line: i + 1,
                text: token.to_string(),
                path,
                anchor: None,
            });
        }
    }
    found
}

/// The local targets of the markdown links and images in `text` (a document in `dir`).
fn links_in(dir: &Path, doc: &Path, text: &str) -> Vec<Named> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(close) = after.find(')') else {
                break;
            };
            rest = &after[close + 1..];
            let target = after[..close]
                .split_whitespace()
                .next()
                .unwrap_or("")
                .trim_matches(['<', '>']);
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a.to_string())),
                None => (target, None),
            };
            let path = if file.is_empty() {
                doc.to_path_buf()
            } else {
                resolve(dir, file)
            };
            found.push(Named {
                line: i + 1,
                text: target.to_string(),
                path,
                anchor,
            });
        }
    }
    found
}

/// GitHub's anchor of a heading's text.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a markdown document's headings (outside code blocks), repeats numbered.
fn anchors(text: &str) -> Vec<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = Vec::new();
    let mut in_code = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#');
        if !title.starts_with(' ') {
            continue;
        }
        let base = slug(title);
        let n = seen.entry(base.clone()).or_insert(0);
        out.push(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

fn read(root: &Path, doc: &Path) -> String {
    fs::read_to_string(root.join(doc))
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", doc.display()))
}

/// The run directories `paper/REPRODUCTION.md`'s runs table lists as not yet made: the documents
/// name them as the runs their commands make, so they need not exist.
fn runs_to_be_made(root: &Path) -> Vec<PathBuf> {
    read(root, Path::new("paper/REPRODUCTION.md"))
        .lines()
        .filter(|l| l.contains("| **incomplete**: a new run directory |"))
        .filter_map(|l| l.strip_prefix("| `")?.split('`').next().map(PathBuf::from))
        .collect()
}

#[test]
fn every_path_a_document_names_exists() {
    let root = root();
    let mut found = 0;
    let mut missing = Vec::new();
    let to_be_made = runs_to_be_made(&root);
    for doc in documents(&root) {
        let text = read(&root, &doc);
        let dir = doc.parent().unwrap_or(Path::new(""));
        for n in paths_in(dir, &text) {
            found += 1;
            if !root.join(&n.path).exists() && !to_be_made.contains(&n.path) {
                missing.push(format!(
                    "{}:{}: `{}` does not exist ({})",
                    doc.display(),
                    n.line,
                    n.text,
                    n.path.display()
                ));
            }
        }
    }
    println!("{found} named paths checked");
    assert!(
        found >= MIN_FOUND,
        "only {found} paths found in the documents: the scan is broken"
    );
    assert!(
        missing.is_empty(),
        "{} named path(s) missing:\n{}",
        missing.len(),
        missing.join("\n")
    );
}

#[test]
fn every_local_link_resolves() {
    let root = root();
    let mut found = 0;
    let mut broken = Vec::new();
    for doc in documents(&root) {
        let text = read(&root, &doc);
        let dir = doc.parent().unwrap_or(Path::new(""));
        for n in links_in(dir, &doc, &text) {
            found += 1;
            let place = format!("{}:{}: link `{}`", doc.display(), n.line, n.text);
            let target = root.join(&n.path);
            if !target.exists() {
                broken.push(format!("{place}: {} does not exist", n.path.display()));
                continue;
            }
            let Some(anchor) = &n.anchor else {
                continue;
            };
            if target.extension().is_some_and(|x| x == "md") {
                let heads = anchors(&read(&root, &n.path));
                if !heads.iter().any(|h| h == anchor) {
                    broken.push(format!(
                        "{place}: {} has no heading with the anchor #{anchor}",
                        n.path.display()
                    ));
                }
            }
        }
    }
    println!("{found} local links checked");
    assert!(
        found >= MIN_FOUND,
        "only {found} local links found in the documents: the scan is broken"
    );
    assert!(
        broken.is_empty(),
        "{} broken link(s):\n{}",
        broken.len(),
        broken.join("\n")
    );
}

#[test]
fn the_scanner_reads_paths_and_skips_outputs_and_patterns() {
    let got = |dir: &str, text: &str| -> Vec<(usize, String)> {
        paths_in(Path::new(dir), text)
            .into_iter()
            .map(|n| (n.line, n.path.display().to_string()))
            .collect()
    };
    let text = "See `src/model/params.rs` and src/claims/.\n\
                run `restitution sweep --preset main --out paper/results/hertz/v0.2 --seed 1`\n\
                with --trace paper/trace/x.csv, --out=paper/y and a pattern paper/results/<preset>/\n\
                or psi0.5-seed$s.csv: paper/trace/psi0.5-seed$s.csv\n\
                \"seed 4=paper/trace/psi0.5-seed4.csv\" (tests/docs.rs:12); https://x.org/src/a.rs";
    assert_eq!(
        got("", text),
        vec![
            (1, "src/model/params.rs".to_string()),
            (1, "src/claims".to_string()),
            (5, "paper/trace/psi0.5-seed4.csv".to_string()),
            (5, "tests/docs.rs".to_string()),
        ]
    );
    // A path written from the document's own folder.
    assert_eq!(
        got("validation", "audits (`../paper/MODEL.md` §6)"),
        vec![(1, "paper/MODEL.md".to_string())]
    );

    let links = links_in(
        Path::new("paper"),
        Path::new("paper/X.md"),
        "![f](fig2_e.svg) [m](MODEL.md#91-the-disk) [w](https://doi.org/1) [s](#top)",
    );
    let got: Vec<(String, Option<String>)> = links
        .into_iter()
        .map(|n| (n.path.display().to_string(), n.anchor))
        .collect();
    assert_eq!(
        got,
        vec![
            ("paper/fig2_e.svg".to_string(), None),
            (
                "paper/MODEL.md".to_string(),
                Some("91-the-disk".to_string())
            ),
            ("paper/X.md".to_string(), Some("top".to_string())),
        ]
    );

    assert_eq!(
        anchors("# T\n## §9.1 The disk is the unit of evidence\n```\n## no\n```\n## §3 Disk–wall contact (eq. 2, last term)\n## A\n## A"),
        [
            "t",
            "91-the-disk-is-the-unit-of-evidence",
            "3-diskwall-contact-eq-2-last-term",
            "a",
            "a-1"
        ]
    );
}
