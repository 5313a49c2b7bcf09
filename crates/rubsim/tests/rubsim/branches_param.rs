//! `rubsim branches --param KEY`: a key that is not in the schema, an empty range and a
//! range end the key's rule refuses are refused with exit 2 and the key path, before any
//! solve; the continuation in a clearance, whose corrector can reach a clearance the
//! config refuses, traces its branches to the ends of the key range. (The continuation itself is tested
//! against a known answer in `crates/rub-steady/tests/rub_steady/parameter.rs`, its end
//! at the edge of the valid range in `crates/rub-steady/tests/rub_steady/range_edge.rs`.)

use crate::common;

use common::{rubsim, scratch};

#[test]
fn a_bad_param_key_or_range_is_refused_with_the_key_path() {
    let dir = scratch("branches-param", "bad");
    let out = rubsim(
        &[
            "branches",
            "--param",
            "contacts[*].no_such_key",
            "--param-min",
            "0.1",
            "--param-max",
            "0.3",
            "--spin-rad-per-s",
            "0.025",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--param-min 0.1 (--param contacts[*].no_such_key)")
            && stderr.contains("contacts[0].no_such_key"),
        "{stderr}"
    );
    let out = rubsim(
        &[
            "branches",
            "--param",
            "contacts[*].friction_coefficient",
            "--param-min",
            "0.3",
            "--param-max",
            "0.1",
            "--spin-rad-per-s",
            "0.025",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("min < max"), "{stderr}");
}

#[test]
fn a_clearance_continuation_ends_its_branches_at_the_key_range() {
    // black-case-a at 0.025 rad/s, clearance 0.5–1.5: a corrector that reached a
    // negative clearance ended a branch as "failed evaluation (… −11.54: must be > 0)",
    // and the whip-seeded branch crept to the point budget (2000 points a direction)
    // in steps scaled by its nearly still stator. Both branches are the one curve
    // through the fold in C (whip below it on one side, whirl on the other), so they
    // must end at the key range, both ends, with the same fold.
    let dir = scratch("branches-param", "clearance");
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
        dir.join("a.toml"),
    )
    .unwrap();
    let out = rubsim(
        &[
            "branches",
            "a.toml",
            "--param",
            "contacts[0].clearance_m",
            "--param-min",
            "0.5",
            "--param-max",
            "1.5",
            "--spin-rad-per-s",
            "0.025",
            "--json",
        ],
        &dir,
    );
    let summary = common::json(&out);
    let branches = summary["branches"].as_array().expect("branches");
    assert!(!branches.is_empty(), "{summary}");
    let mut folds = Vec::new();
    for branch in branches {
        assert_eq!(
            branch["stops"].as_str(),
            Some("key range; key range"),
            "{branch}"
        );
        assert!(
            branch["points"].as_u64().is_some_and(|n| n < 2000),
            "{branch}"
        );
        folds.extend(
            branch["folds"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_f64().unwrap()),
        );
    }
    // Folds are located by bisection to 1e-10 of a step on each run: the same fold
    // within 1e-8 relative.
    assert!(!folds.is_empty());
    assert!(
        folds
            .iter()
            .all(|f| (f - folds[0]).abs() <= 1e-8 * folds[0]),
        "{folds:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_range_end_outside_the_keys_rule_is_refused_with_the_rule_before_any_solve() {
    // black-case-a: a clearance must be > 0 and a friction coefficient >= 0 (the config
    // validator's rules). A negative end (decimal or with an exponent) is parsed as a
    // number, not as a flag, and is refused with the flag, the key path, the value and
    // the rule.
    let dir = scratch("branches-param", "rule");
    for (key, flag, min, max, element, rule) in [
        (
            "contacts[0].clearance_m",
            "--param-min",
            "-0.5",
            "1.5",
            "contacts[0].clearance_m = -0.5",
            "must be > 0",
        ),
        (
            "contacts[*].friction_coefficient",
            "--param-min",
            "-0.1",
            "0.3",
            "contacts[0].friction_coefficient = -0.1",
            "must be >= 0",
        ),
        (
            "contacts[0].clearance_m",
            "--param-min",
            "-1e-3",
            "0.5",
            "contacts[0].clearance_m = -1e-3",
            "must be > 0",
        ),
    ] {
        let out = rubsim(
            &[
                "branches",
                "--param",
                key,
                "--param-min",
                min,
                "--param-max",
                max,
                "--spin-rad-per-s",
                "0.025",
            ],
            &dir,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(flag) && stderr.contains(element) && stderr.contains(rule),
            "{stderr}"
        );
        // Refused before any solve: nothing printed on stdout.
        assert!(
            out.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
