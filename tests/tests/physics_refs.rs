//! Keeps the project's physics self-contained: every `physics.md §n` reference in code,
//! configs, scripts and docs names a section that exists in `docs/physics.md`, the
//! upper-case `PHYSICS.md` of the old outside contract is not referenced any more, and no
//! file points outside the repository (`../shared`, `/work/shared`).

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
