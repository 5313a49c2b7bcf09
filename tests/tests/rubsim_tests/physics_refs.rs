//! Keeps the project's physics self-contained: every `physics.md §n` reference in code,
//! configs, scripts and docs names a section that exists in `docs/physics.md`, the
//! upper-case `PHYSICS.md` of the old outside contract is not referenced any more, and no
//! file points outside the repository (`../shared`, `/work/shared`); and docs, comments, configs
//! and scripts describe the product, not the history of its writing.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Text files of the repository (sources, docs, configs, scripts), without build output.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') && name != "rubsim-out" {
                files(&path, out);
            }
        } else if ["rs", "md", "toml", "py", "sh"]
            .iter()
            .any(|ext| path.extension().is_some_and(|e| e == *ext))
        {
            out.push(path);
        }
    }
}

/// Section numbers of `docs/physics.md`: `## 3.` → "3", `### 2.1` → "2.1".
fn sections(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter(|line| line.starts_with("## ") || line.starts_with("### "))
        .filter_map(|line| {
            let number: String = line
                .trim_start_matches('#')
                .trim_start()
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let number = number.trim_end_matches('.').to_string();
            (!number.is_empty()).then_some(number)
        })
        .collect()
}

/// Every section number referenced as `physics.md §n` (also `§3–§4`, `§3–4`,
/// `` physics.md` (§1 …, §3 …) ``) in `text`, with its byte offset.
fn references(text: &str) -> Vec<(usize, String)> {
    let lower = text.to_lowercase();
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(hit) = lower[from..].find("physics.md") {
        let start = from + hit;
        from = start + "physics.md".len();
        let rest = &text[from..];
        let trimmed = rest.trim_start_matches(['`', ' ', '(']);
        let mut cursor = match trimmed.strip_prefix('§') {
            Some(after) => after,
            None => continue,
        };
        loop {
            let number: String = cursor
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let consumed = number.len();
            let number = number.trim_end_matches('.').to_string();
            found.push((start, number));
            cursor = &cursor[consumed..];
            // A list or range continues with another number.
            let next = ["–§", "–", "-§", ", §", " and §", " or §"]
                .iter()
                .find_map(|sep| cursor.strip_prefix(sep));
            match next {
                Some(after) if after.starts_with(|c: char| c.is_ascii_digit()) => cursor = after,
                _ => break,
            }
        }
    }
    found
}

fn contract() -> BTreeSet<String> {
    sections(&std::fs::read_to_string(root().join("docs/physics.md")).expect("docs/physics.md"))
}

#[test]
fn the_contract_has_sections_one_to_five() {
    let sections = contract();
    for number in ["1", "2", "2.1", "2.2", "3", "4", "5"] {
        assert!(
            sections.contains(number),
            "docs/physics.md lacks §{number}: {sections:?}"
        );
    }
}

#[test]
fn the_reference_scanner_reads_lists_and_ranges() {
    let found: Vec<String> = references(
        "see physics.md §2.1. and PHYSICS.md §3–§4, `docs/physics.md` (§1 a, §5 b) physics.md §9–7",
    )
    .into_iter()
    .map(|(_, n)| n)
    .collect();
    assert_eq!(found, ["2.1", "3", "4", "1", "9", "7"]);
    // A reference to a missing section is caught.
    let sections = sections("## 1. a\n### 2.1 b\n");
    assert!(!sections.contains("9") && sections.contains("2.1") && sections.contains("1"));
}

#[test]
fn every_physics_reference_names_an_existing_section() {
    let sections = contract();
    let mut paths = Vec::new();
    files(&root(), &mut paths);
    let this = Path::new(file!()).file_name().unwrap().to_owned();
    let mut bad = Vec::new();
    let mut checked = 0;
    for path in paths {
        if path.file_name() == Some(this.as_os_str()) {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        for (offset, number) in references(&text) {
            checked += 1;
            if !sections.contains(&number) {
                let line = text[..offset].lines().count();
                bad.push(format!("{}:{line}: §{number}", path.display()));
            }
        }
        if text.contains("PHYSICS.md") {
            bad.push(format!(
                "{}: names PHYSICS.md (use docs/physics.md)",
                path.display()
            ));
        }
        for outside in ["../shared", "/work/shared"] {
            if text.contains(outside) {
                bad.push(format!(
                    "{}: points outside the repository ({outside})",
                    path.display()
                ));
            }
        }
    }
    // The code cites the contract well over a hundred times; a scanner that finds
    // nothing is broken, not a clean tree.
    assert!(checked > 100, "only {checked} references found");
    assert!(
        bad.is_empty(),
        "bad physics references:\n{}",
        bad.join("\n")
    );
}

/// The phrases by which a text narrates how or when the project was written instead of
/// what it does: a tracker's issue or a working session by number, "this session",
/// builders working alongside, and a style guide that is not in the repository. Each found phrase is returned with its byte offset.
fn narration(text: &str) -> Vec<(usize, String)> {
    let lower = text.to_lowercase();
    let mut found = Vec::new();
    for word in ["issue", "session"] {
        for (at, _) in lower.match_indices(word) {
            let before = lower[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let after = &lower[at + word.len()..];
            let Some(rest) = after.strip_prefix("s ").or_else(|| after.strip_prefix(' ')) else {
                continue;
            };
            let digits = rest.strip_prefix('#').unwrap_or(rest);
            let count = digits.chars().take_while(char::is_ascii_digit).count();
            if count > 0 {
                let end = at + word.len() + (after.len() - digits.len()) + count;
                found.push((at, text[at..end].to_string()));
            }
        }
    }
    for phrase in ["this session", "other helpers", "style.md"] {
        for (at, _) in lower.match_indices(phrase) {
            found.push((at, phrase.to_string()));
        }
    }
    found.sort();
    found
}

#[test]
fn the_narration_scanner_finds_what_it_refuses() {
    let found: Vec<String> = narration(
        "fixed in Issue 11, item 2; sessions 3 and issue #4; see tissue 5, this session, \
         STYLE.md; an issue with 3 contacts; session-wide",
    )
    .into_iter()
    .map(|(_, p)| p)
    .collect();
    assert_eq!(
        found,
        [
            "Issue 11",
            "sessions 3",
            "issue #4",
            "this session",
            "style.md"
        ]
    );
}

/// Docs, comments, configs and scripts speak of the product (what it does, and why),
/// not of how or when it was written: no tracker issue or work session by number, no
/// "this session", and no style guide from outside the repository (the physics test above
/// refuses every other path outside it).
#[test]
fn docs_and_code_speak_of_the_product() {
    let mut paths = Vec::new();
    files(&root(), &mut paths);
    let this = Path::new(file!()).file_name().unwrap().to_owned();
    let mut bad = Vec::new();
    for path in &paths {
        if path.file_name() == Some(this.as_os_str()) {
            continue;
        }
        let text = std::fs::read_to_string(path).unwrap_or_default();
        for (offset, phrase) in narration(&text) {
            let line = text[..offset].lines().count().max(1);
            bad.push(format!("{}:{line}: \"{phrase}\"", path.display()));
        }
    }
    assert!(paths.len() > 100, "only {} files scanned", paths.len());
    assert!(
        bad.is_empty(),
        "history narrated instead of the product described:\n{}",
        bad.join("\n")
    );
}
