//! docs/study.md shows what one run of `scripts/study.sh` wrote: every block between the
//! page's `<!-- study.sh: NAME -->` markers equals `docs/figures/study/tables/NAME.md`,
//! which `scripts/study_doc.py` writes in the same run; every such file is shown on the
//! page; every block carries the same run line (commit and start time), so a page stitched
//! from two runs fails; every figure the page links exists and every figure in
//! docs/figures/study/ is linked; and the page names no "rerun"
//! patch.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The marked blocks of `text`, by name. Panics on an unclosed or doubled marker.
fn blocks(text: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut rest = text;
    while let Some(at) = rest.find("<!-- study.sh: ") {
        let after = &rest[at + "<!-- study.sh: ".len()..];
        let name_end = after.find(" -->").expect("marker closes");
        let name = after[..name_end].to_string();
        let body_start = name_end + " -->\n".len();
        let end_marker = format!("<!-- end study.sh: {name} -->");
        let body_len = after[body_start..]
            .find(&end_marker)
            .unwrap_or_else(|| panic!("block {name} has no end marker"));
        let body = after[body_start..body_start + body_len].to_string();
        assert!(
            out.insert(name.clone(), body).is_none(),
            "block {name} appears twice"
        );
        rest = &after[body_start + body_len + end_marker.len()..];
    }
    out
}

#[test]
fn the_block_reader_reads_what_the_generator_writes() {
    let text = "a\n<!-- study.sh: x -->\nline 1\nline 2\n<!-- end study.sh: x -->\nb\n\
                <!-- study.sh: y -->\n\n<!-- end study.sh: y -->\n";
    let found = blocks(text);
    assert_eq!(found.len(), 2);
    assert_eq!(found["x"], "line 1\nline 2\n");
    assert_eq!(found["y"], "\n");
}

#[test]
fn the_study_page_shows_one_run_of_the_study_script() {
    let page = std::fs::read_to_string(root().join("docs/study.md")).unwrap();
    let shown = blocks(&page);
    let dir = root().join("docs/figures/study/tables");
    let mut written = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            written.insert(name, std::fs::read_to_string(&path).unwrap());
        }
    }
    // The generator writes these eight blocks; a page or folder without one is stale.
    for name in [
        "run",
        "cases",
        "states",
        "jumps",
        "childs-kumar",
        "mu-map",
        "figures",
        "slowdown",
    ] {
        assert!(
            shown.contains_key(name),
            "docs/study.md shows no block {name}"
        );
        assert!(
            written.contains_key(name),
            "docs/figures/study/tables/{name}.md is missing"
        );
    }
    for (name, body) in &written {
        let on_page = shown
            .get(name)
            .unwrap_or_else(|| panic!("tables/{name}.md is not shown on docs/study.md"));
        assert_eq!(
            on_page, body,
            "docs/study.md block {name} differs from docs/figures/study/tables/{name}.md: \
             regenerate with scripts/study.sh instead of editing the page"
        );
    }
    for name in shown.keys() {
        assert!(
            written.contains_key(name),
            "docs/study.md block {name} has no generated file"
        );
    }
    let stamps: Vec<&str> = shown
        .values()
        .map(|b| b.lines().next().unwrap_or(""))
        .collect();
    assert!(
        stamps[0].starts_with("*Written by `scripts/study.sh` (run started "),
        "first line of a block is not the run line: {}",
        stamps[0]
    );
    assert!(
        stamps.iter().all(|s| *s == stamps[0]),
        "the blocks of docs/study.md come from different runs: {stamps:?}"
    );
    assert!(
        !page.to_lowercase().contains("rerun"),
        "docs/study.md patches its tables with a rerun instead of regenerating them"
    );
}

#[test]
fn every_figure_the_study_page_links_exists() {
    let page = std::fs::read_to_string(root().join("docs/study.md")).unwrap();
    let mut n = 0;
    for (at, _) in page.match_indices("](figures/") {
        let rest = &page[at + 2..];
        let end = rest.find(')').unwrap();
        let path = root().join("docs").join(&rest[..end]);
        assert!(path.is_file(), "docs/study.md links {}", path.display());
        n += 1;
    }
    assert!(n >= 2, "docs/study.md links only {n} figures");
    // The folder holds the figures of the run the page shows, nothing older.
    for entry in std::fs::read_dir(root().join("docs/figures/study")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "png") {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            assert!(
                page.contains(&format!("](figures/study/{name})")),
                "docs/figures/study/{name} is not shown on docs/study.md"
            );
        }
    }
}
