//! The full-model BDF run of `configs/study/flex.toml` at Ω = 7 rad/s: it
//! started on a grazing contact (`|g| ~ 1e-16 m`, far below the absolute tolerance) and
//! chased that noise-level root with event step cuts until "step size collapsed to
//! h = 1.2e-14 s at t = 2.2e-10 s". A short span past the collapse point, work pinned;
//! the same run with the generalised-α method, through the CLI.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `rubsim simulate --json` on the full model of `flex.toml` at Ω = 7 rad/s for 20 µs
/// with `method` (the `[simulate]` lines that choose it); the JSON summary.
/// The work of a run: (steps, rejections, RHS calls) of its summary.
fn work_of(summary: &serde_json::Value) -> (u64, u64, u64) {
    let count = |key: &str| summary[key].as_u64().unwrap();
    (count("steps"), count("rejections"), count("rhs_calls"))
}

fn full_model_at_whip_onset(label: &str, method: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("rubsim-flex-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo().join("configs/study/flex.toml")).unwrap();
    // The symmetric start the collapse was found from (no start imperfection).
    let spin_line = format!("spin_rad_per_s = 7.0\nstart_imperfection_rad = 0.0\n{method}");
    let mut config = String::new();
    for line in text.lines() {
        let line = match line {
            // The full model: no reduction.
            "reduction_cutoff_rad_per_s = 2.0e4" => continue,
            "spin_rad_per_s = 5.0" => spin_line.as_str(),
            // 20 µs: 1e5 times past the old collapse at 2.2e-10 s, ~1 s of debug time.
            "duration_s = 0.3" => "duration_s = 2.0e-5\nsample_interval_s = 2.5e-7",
            "analysis_window_s = 0.1" => "analysis_window_s = 1.0e-5",
            // The v_ε of the run the collapse was found in (1e-3 ΩR at Ω = 7), not the
            // study's one for its sweep range.
            "slip_scale_m_per_s = 3.0e-5" => "slip_scale_m_per_s = 7.0e-5",
            other => other,
        };
        config.push_str(line);
        config.push('\n');
    }
    // Every rewrite must have happened: a changed flex.toml must fail here, not land a
    // 0.3 s full-model run in the suite.
    assert!(config.contains(method) && !config.contains("reduction_cutoff"));
    assert!(
        config.contains("duration_s = 2.0e-5")
            && config.contains("analysis_window_s = 1.0e-5")
            && config.contains("slip_scale_m_per_s = 7.0e-5")
    );
    let path = dir.join(format!("flex-full-{label}.toml"));
    std::fs::write(&path, config).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rubsim"))
        .args([
            "simulate",
            path.to_str().unwrap(),
            "-o",
            "run.h5",
            "--json",
            "--no-figure",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    common::json(&out)
}

#[test]
fn full_model_bdf_at_whip_onset_runs_past_the_old_collapse() {
    let summary = full_model_at_whip_onset("bdf", "method = \"bdf\"");
    assert_eq!(summary["solver"], "Bdf");
    assert!(
        summary["resolved"]["reduction_basis"].is_null(),
        "full model"
    );
    insta::with_settings!({
        description => "BDF's work (steps, rejections, RHS calls) on the full flexible model \
            at whip onset: the event and step policy, the LU reuse, each state's own tolerance",
        omit_expression => true,
    }, {
        insta::assert_debug_snapshot!("full_model_bdf_work", work_of(&summary));
    });
}

#[test]
fn full_model_generalized_alpha_at_whip_onset() {
    let summary = full_model_at_whip_onset(
        "alpha",
        "method = \"generalized-alpha\"\nspectral_radius = 0.8",
    );
    assert_eq!(summary["solver"], "GeneralizedAlpha");
    // With the velocities in its error estimate the grazing start costs it many rejections
    // in these 20 µs; over whole runs they buy the contact-force accuracy docs/validation.md
    // "Error norms in each state's own units" measures.
    insta::with_settings!({
        description => "generalised-α's work (steps, rejections, RHS calls) on the same 20 µs \
            as BDF's: its error estimate with the velocities, its step control",
        omit_expression => true,
    }, {
        insta::assert_debug_snapshot!("full_model_alpha_work", work_of(&summary));
    });
}
