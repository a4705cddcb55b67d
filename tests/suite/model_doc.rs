//! Every citation of the model document resolves to a section of `paper/MODEL.md`.
//!
//! The code cites sections of the model document as the file name followed by a section sign and
//! a number (`§6`, `§6.2`, lists such as `§1, §3, §6`, ranges such as `§6–7`). This test walks
//! `src/`, `tests/`, `validation/` and `benches/` recursively (so files may move between
//! folders), reads every `.rs` file, every `README.md` and `paper/claims.toml`, collects each
//! citation, and checks that `paper/MODEL.md` has a heading `## §N …` (or `### §N.M …`) for it.
//! It fails if no citation is found at all, so it cannot pass on an empty scan, and it fails on a
//! citation whose path points outside the repository's `paper/` folder.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The document's file name, assembled so that this file's own text holds no citation.
const DOC: &str = concat!("MODEL", ".md");
/// Folders scanned, recursively.
const DIRS: [&str; 4] = ["src", "tests", "validation", "benches"];

/// One citation found in a source file.
#[derive(Debug, Clone, PartialEq)]
struct Citation {
    file: PathBuf,
    line: usize,
    /// Section number as written: "6" or "6.2".
    section: String,
    /// The path written before the file name ("" for a bare name).
    prefix: String,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Files to scan: `.rs` and `README.md` under the scanned folders, the top README and the ledger.
fn files_to_scan(root: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs")
                || path.file_name().is_some_and(|n| n == "README.md")
            {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    for dir in DIRS {
        walk(&root.join(dir), &mut files);
    }
    for extra in ["README.md", "paper/claims.toml"] {
        let path = root.join(extra);
        if path.is_file() {
            files.push(path);
        }
    }
    files
}

/// Reads a section number "N" or "N.M" at the start of `s`; returns it and the rest.
fn section_number(s: &str) -> Option<(String, &str)> {
    let end = s
        .char_indices()
        .find(|&(_, c)| !(c.is_ascii_digit() || c == '.'))
        .map_or(s.len(), |(i, _)| i);
    let number = s[..end].trim_end_matches('.');
    if number.is_empty() || !number.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    Some((number.to_string(), &s[number.len()..]))
}

/// Strips the comment markers and indentation that start a continuation line.
fn strip_line_start(line: &str) -> &str {
    let t = line.trim_start();
    for marker in ["//!", "///", "//", "#", "*"] {
        if let Some(rest) = t.strip_prefix(marker) {
            return rest.trim_start();
        }
    }
    t
}

/// The sections cited right after one occurrence of the file name. `after` is the rest of the
/// line, `next` the following line (a citation may wrap after the file name).
fn sections_after(after: &str, next: Option<&str>) -> Vec<String> {
    let mut rest = after.strip_prefix('`').unwrap_or(after).trim_start();
    if rest.is_empty() {
        if let Some(next) = next {
            rest = strip_line_start(next);
        }
    }
    let mut sections = Vec::new();
    while let Some(body) = rest.strip_prefix('§') {
        let Some((number, tail)) = section_number(body) else {
            break;
        };
        let mut tail = tail;
        // A range §a–b (en dash or hyphen) of whole sections.
        for dash in ['–', '-'] {
            if let Some(r) = tail.strip_prefix(dash) {
                if let Some((upper, t)) = section_number(r.strip_prefix('§').unwrap_or(r)) {
                    if let (Ok(a), Ok(b)) = (number.parse::<u32>(), upper.parse::<u32>()) {
                        sections.extend((a + 1..=b).map(|n| n.to_string()));
                    }
                    tail = t;
                }
                break;
            }
        }
        sections.push(number);
        // A list: "§1, §3 and §6".
        let t = tail.trim_start();
        let t = t.strip_prefix(',').unwrap_or(t).trim_start();
        let t = t.strip_prefix("and ").unwrap_or(t).trim_start();
        if t.starts_with('§') {
            rest = t;
        } else {
            break;
        }
    }
    sections.sort();
    sections.dedup();
    sections
}

/// Every citation of the document in `text`; `file` only labels them.
fn citations_in(file: &Path, text: &str) -> Vec<Citation> {
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let mut start = 0;
        while let Some(pos) = line[start..].find(DOC) {
            let at = start + pos;
            let prefix: String = line[..at]
                .chars()
                .rev()
                .take_while(|c| c.is_alphanumeric() || matches!(c, '/' | '.' | '_' | '-'))
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            let after = &line[at + DOC.len()..];
            for section in sections_after(after, lines.get(i + 1).copied()) {
                found.push(Citation {
                    file: file.to_path_buf(),
                    line: i + 1,
                    section,
                    prefix: prefix.clone(),
                });
            }
            start = at + DOC.len();
        }
    }
    found
}

/// Section numbers of the headings `#… §N Title` of the document, with duplicates reported.
fn headings(doc: &str) -> (BTreeSet<String>, Vec<String>) {
    let mut sections = BTreeSet::new();
    let mut duplicates = Vec::new();
    let mut in_code = false;
    for line in doc.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        }
        if in_code || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#').trim_start();
        if let Some(body) = title.strip_prefix('§') {
            if let Some((number, tail)) = section_number(body) {
                if (tail.is_empty() || tail.starts_with(' ')) && !sections.insert(number.clone()) {
                    duplicates.push(number);
                }
            }
        }
    }
    (sections, duplicates)
}

#[test]
fn every_model_doc_citation_resolves_to_a_heading() {
    let root = root();
    let doc_path = root.join("paper").join(DOC);
    let doc = fs::read_to_string(&doc_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", doc_path.display()));
    let (sections, duplicates) = headings(&doc);
    assert!(
        duplicates.is_empty(),
        "paper/{DOC} has more than one heading for section(s) {duplicates:?}"
    );

    let files = files_to_scan(&root);
    assert!(!files.is_empty(), "no files found under {DIRS:?}");
    let mut citations = Vec::new();
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        let rel = file.strip_prefix(&root).unwrap_or(file);
        citations.extend(citations_in(rel, &text));
    }
    assert!(
        !citations.is_empty(),
        "no citation of {DOC} § found in {} files under {DIRS:?} and the README: the scan is broken",
        files.len()
    );

    let mut problems = Vec::new();
    for c in &citations {
        let place = format!("{}:{}", c.file.display(), c.line);
        if !sections.contains(&c.section) {
            problems.push(format!(
                "{place}: cites {DOC} §{} but paper/{DOC} has no heading `## §{} …`",
                c.section, c.section
            ));
        }
        if !(c.prefix.is_empty() || c.prefix.ends_with("paper/")) {
            problems.push(format!(
                "{place}: cites `{}{DOC}`, which is not the repository's paper/{DOC}",
                c.prefix
            ));
        }
    }
    let cited: BTreeSet<&str> = citations.iter().map(|c| c.section.as_str()).collect();
    println!(
        "{} citations of {DOC} in {} files; sections cited: {cited:?}; headings: {sections:?}",
        citations.len(),
        files.len()
    );
    assert!(
        problems.is_empty(),
        "{} unresolved citation(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_citation_parser_reads_lists_ranges_and_wrapped_lines() {
    let cite = |text: &str| -> Vec<(usize, String, String)> {
        citations_in(Path::new("x.rs"), text)
            .into_iter()
            .map(|c| (c.line, c.section, c.prefix))
            .collect()
    };
    let plain = format!("//! see {DOC} §6.");
    assert_eq!(cite(&plain), vec![(1, "6".into(), "".into())]);
    let list = format!("//! Open choices ({DOC} §1, §3, §6) are");
    let got: Vec<String> = cite(&list).into_iter().map(|c| c.1).collect();
    assert_eq!(got, ["1", "3", "6"]);
    let range = format!("audits (`shared/docs/{DOC}` §6–7; claims");
    assert_eq!(
        cite(&range),
        vec![
            (1, "6".into(), "shared/docs/".into()),
            (1, "7".into(), "shared/docs/".into())
        ]
    );
    let sub = format!("/// as in {DOC} §8.2, below");
    assert_eq!(cite(&sub), vec![(1, "8.2".into(), "".into())]);
    let wrapped = format!("//! the paper ({DOC}\n//! §5) and");
    assert_eq!(cite(&wrapped), vec![(1, "5".into(), "".into())]);
    let bare = format!("the \"s = 100\" reading of {DOC}); the");
    assert!(cite(&bare).is_empty());

    let (sections, duplicates) =
        headings("# Title\n## §0 Units\n## §6 Reading\n### §6.2 Audit\n```\n## §9 code\n```\n#§7x");
    assert_eq!(sections.into_iter().collect::<Vec<_>>(), ["0", "6", "6.2"]);
    assert!(duplicates.is_empty());
}
