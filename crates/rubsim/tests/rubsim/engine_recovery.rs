//! Engines that gave up where they could recover, run end to end through the CLI:
//! `branches` with a quadratic or a cubic normal law (`normal_exponent = 2`, 3; the
//! rolling start's secant spring was so soft that the analytic fixed point collapsed:
//! "dynamic stiffness is singular at precession -inf", exit 1) traces its branches and
//! exits 0.
//! (The engine's own test, with every point checked against the law:
//! `crates/rub-steady/tests/rub_steady/folds.rs`.)

use crate::common;

use common::{json_run, scratch, small_config};
use std::path::Path;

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
    let summary = json_run(
        "branches",
        Path::new("case.toml"),
        "b.h5",
        &[
            "--spin-min-rad-per-s",
            "0.026",
            "--spin-max-rad-per-s",
            "0.03",
        ],
        &dir,
    );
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

#[test]
fn branches_with_a_cubic_normal_law_trace_the_branches() {
    // black-case-a with N = k δ³ over the default spin range: the rolling fixed point of
    // every secant start diverges to |d| = 0 ("dynamic stiffness is singular at
    // precession -inf rad/s, spin 0.027", exit 1); the bracketed root starts the whirl
    // branch, which is traced across the whole range (the engine's check of every point
    // against the law: `black_case_a_with_a_cubic_normal_law_is_traced`).
    let dir = scratch("engine-recovery", "cubic");
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let config = base.replacen(
        "[contact_law]\n",
        "[contact_law]\nnormal_exponent = 3.0\n",
        1,
    );
    assert_ne!(config, base);
    std::fs::write(dir.join("e3.toml"), config).unwrap();
    let summary = json_run("branches", Path::new("e3.toml"), "e3.h5", &[], &dir);
    let branches = summary["branches"].as_array().expect("branches");
    let whirl = branches
        .iter()
        .find(|b| b["seed"].as_str().is_some_and(|s| s.starts_with("whirl")))
        .unwrap_or_else(|| panic!("a whirl branch: {summary}"));
    assert!(whirl["points"].as_u64().is_some_and(|n| n > 20), "{whirl}");
    let stops = whirl["stops"].as_str().unwrap_or_default();
    assert!(!stops.contains("failed"), "{stops}");
    // Traced to both ends of the default range, 0.018–0.036 rad/s (the lower end is the
    // whirl band's fold, above 0.018).
    assert!(
        whirl["spin_max_rad_per_s"]
            .as_f64()
            .is_some_and(|s| s >= 0.036),
        "{whirl}"
    );
    assert!(dir.join("e3.h5").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_coastdown_readme_command_runs_in_simulate_and_sweep() {
    // configs/study/tb-coastdown.toml, a README command, where BDF's step collapses at
    // t = 2.3975 s without the recovery. Both commands must run the whole 10 s coast-down
    // and say which integrator did (the recovery's own switches are tested in
    // crates/rub-ode/tests/rub_ode/recovery.rs): the automatic
    // choice in `method_reason`, and after "recovered:" any restart or switch.
    let dir = scratch("engine-recovery", "coastdown");
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/study/tb-coastdown.toml"),
        dir.join("cd.toml"),
    )
    .unwrap();
    let summary = json_run("simulate", Path::new("cd.toml"), "sim.h5", &[], &dir);
    let reason = summary["method_reason"].as_str().unwrap_or_default();
    assert!(
        reason.starts_with("bdf: ") || reason.starts_with("dopri5: "),
        "{reason}"
    );
    assert!(dir.join("sim.h5").exists());
    let summary = json_run("sweep", Path::new("cd.toml"), "sweep.h5", &[], &dir);
    let run = &summary["runs"][0];
    assert_eq!(run["duration_s"].as_f64(), Some(10.0), "{run}");
    // Coasting down from 14 rad/s with no drive: slower at the end.
    assert!(
        run["final_spin_rad_per_s"]
            .as_f64()
            .is_some_and(|s| s < 14.0),
        "{run}"
    );
    assert!(dir.join("sweep.h5").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
