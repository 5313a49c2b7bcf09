//! Engines that gave up where they could recover, run end to end through the CLI:
//! `branches` with a quadratic normal law (`normal_exponent = 2`; the rolling start's
//! secant spring was so soft that the analytic fixed point collapsed: "dynamic
//! stiffness is singular at precession -inf", exit 1) traces its branches and exits 0.
//! (The engine's own test, with every point checked against the law:
//! `crates/rub-steady/tests/rub_steady/folds.rs`.)

use crate::common;

use common::{json, rubsim, scratch, small_config};

#[test]
fn branches_with_a_quadratic_normal_law_trace_the_branches() {
    let dir = scratch("engine-recovery", "exponent");
    let small = std::fs::read_to_string(small_config(
        &dir,
        "\"contacts[*].friction_coefficient\" = [0.3]",
    ))
    .unwrap();
    let config = small.replacen(
        "[contact_law]\n",
        "[contact_law]\nnormal_exponent = 2.0\n",
        1,
    );
    assert_ne!(config, small);
    std::fs::write(dir.join("case.toml"), config).unwrap();
    let out = rubsim(
        &[
            "branches",
            "case.toml",
            "-o",
            "b.h5",
            "--json",
            "--no-figure",
            "--spin-min-rad-per-s",
            "0.026",
            "--spin-max-rad-per-s",
            "0.03",
        ],
        &dir,
    );
    let summary = json(&out);
    let branches = summary["branches"].as_array().expect("branches");
    assert!(!branches.is_empty(), "{summary}");
    assert!(
        branches
            .iter()
            .any(|b| b["points"].as_u64().is_some_and(|n| n > 10)),
        "{summary}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
