//! Golden output of the main job: `rubsim regions` and `rubsim sweep`
//! on the embedded default case (black-case-a), their `--json` summaries compared with
//! the committed `tests/data/golden/*.json` field by field, every number exactly. A
//! change of any number fails here, so it shows in review; re-mint with
//! `RUBSIM_REMINT=1 cargo test --workspace --test rubsim golden:: -- --include-ignored`
//! and list the change in CHANGELOG.md (see tests/data/README.md). The sweep is the whole
//! main job, so it is a slow test (`#[ignore]`: scripts/test.sh runs it after the others).
//!
//! What it has caught, each shown in review and re-minted with its reason (the list and the
//! re-mint steps are in tests/data/README.md, "The golden summaries"): whip precessions
//! moved in the 4th–5th digit by the stationarity test; numbers moved by up to 1.7e-4 by
//! BDF's Jacobian refresh; predicted jumps moved by the steady branches' label change and
//! left un-minted, seen in the next re-mint's diff; 80 whips relabelled modulated whip.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/golden")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rubsim-golden-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The `--json` summary of one command on the default case, without the fields that
/// name this run's files.
fn summary(args: &[&str], dir: &Path) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_rubsim"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rubsim");
    assert!(
        out.status.success(),
        "rubsim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut value: Value = serde_json::from_slice(&out.stdout).expect("--json output");
    let object = value.as_object_mut().expect("a JSON object");
    for volatile in ["output", "figure", "figures"] {
        object.remove(volatile);
    }
    value
}

/// The first place where `actual` and `expected` differ, as a JSON path.
fn first_difference(actual: &Value, expected: &Value, path: &str) -> Option<String> {
    match (actual, expected) {
        (Value::Object(a), Value::Object(e)) => {
            for key in a.keys().chain(e.keys()) {
                let here = format!("{path}.{key}");
                match (a.get(key), e.get(key)) {
                    (Some(x), Some(y)) => {
                        if let Some(found) = first_difference(x, y, &here) {
                            return Some(found);
                        }
                    }
                    (x, y) => return Some(format!("{here}: {x:?} vs golden {y:?}")),
                }
            }
            None
        }
        (Value::Array(a), Value::Array(e)) if a.len() == e.len() => a
            .iter()
            .zip(e)
            .enumerate()
            .find_map(|(idx, (x, y))| first_difference(x, y, &format!("{path}[{idx}]"))),
        _ if actual == expected => None,
        _ => Some(format!("{path}: {actual} vs golden {expected}")),
    }
}

fn check(name: &str, actual: Value) {
    let path = golden(name);
    if std::env::var_os("RUBSIM_REMINT").is_some() {
        let text = serde_json::to_string_pretty(&actual).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (mint it with RUBSIM_REMINT=1)", path.display()));
    let expected: Value = serde_json::from_str(&text).unwrap();
    if let Some(difference) = first_difference(&actual, &expected, name) {
        panic!(
            "the main job's numbers changed: {difference}\nIf the change is intended, re-mint \
             with `RUBSIM_REMINT=1 cargo test --workspace --test rubsim golden:: -- \
             --include-ignored` and say why in CHANGELOG.md."
        );
    }
}

#[test]
fn regions_of_the_default_case_match_the_golden_summary() {
    let dir = scratch("regions");
    let value = summary(&["regions", "-o", "r.h5", "--json", "--no-figure"], &dir);
    check("black-case-a-regions.json", value);
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn sweep_of_the_default_case_matches_the_golden_summary() {
    let dir = scratch("sweep");
    // Two threads: the summary must not depend on the thread count (it is pinned to
    // the same golden file whatever the machine's core count).
    let value = summary(
        &[
            "sweep",
            "-o",
            "s.h5",
            "--json",
            "--no-figure",
            "--quiet",
            "--threads",
            "2",
        ],
        &dir,
    );
    check("black-case-a-sweep.json", value);
}
