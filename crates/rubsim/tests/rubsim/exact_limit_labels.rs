//! Regime labels in the exact friction limit (physics.md §4): with set-valued Coulomb
//! friction a contact rolls over a window when the stick–slip integrator has it stuck on at
//! least 99 % of its samples in contact. black-case-a (μ = 0.3, configs/study) with
//! `friction_law = "coulomb"`: a stepped sweep through the upper part of its whirl window
//! reads whirl at every speed, with rolling precession `−ΩR/|d|`, and the modulated whip at
//! 0.035 rad/s still reads modulated whip, with its precession range and rolling fraction.

use crate::common;

use common::{json_run, scratch};
use std::path::Path;

/// configs/study/black-case-a.toml in the exact friction limit (no `v_ε`, the stick–slip
/// integrator chosen automatically), with its `[sweep]` table replaced by `sweep`.
fn exact_case(sweep: &str) -> String {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("configs/study/black-case-a.toml")).unwrap();
    let head = &text[..text.find("[sweep]").expect("a [sweep] table")];
    let text: String = head
        .lines()
        .filter(|line| !line.starts_with("slip_scale") && !line.starts_with("method ="))
        .map(|line| format!("{line}\n"))
        .collect::<String>()
        .replace("friction_law = \"tanh\"", "friction_law = \"coulomb\"");
    assert!(text.contains("friction_law = \"coulomb\"") && !text.contains("slip_scale"));
    text + sweep
}

fn f(value: &serde_json::Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{value} is no number"))
}

#[test]
fn an_exact_limit_rolling_whirl_is_whirl_and_its_sweep_reports_no_false_jump() {
    let dir = scratch("exact-labels", "whirl");
    // Five speeds 4e-4 apart (the study's step) across 0.0246 rad/s, where the exact-limit
    // sweep labelled by "every sample sticks" reported a jump inside the whirl window; the
    // study's settling (80 time units at least, 50 recorded).
    std::fs::write(
        dir.join("case.toml"),
        exact_case(
            "[sweep]\nspin_min_rad_per_s = 0.0238\nspin_max_rad_per_s = 0.0254\nspin_steps = 5\n\
             directions = \"up\"\nsettle_min_s = 80.0\nsettle_max_s = 400.0\ncheck_window_s = 25.0\n\
             stationarity_tolerance = 1.0e-4\nrecord_window_s = 50.0\nstart = \"rolling\"\n\
             spectrum_bins = 32\nspectrum_max_rad_per_s = 3.0\nsteady_prediction = false\n",
        ),
    )
    .unwrap();
    let summary = json_run("sweep", Path::new("case.toml"), "s.h5", &["--quiet"], &dir);
    let grid = &summary["grid"][0];
    let speeds = grid["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 5);
    let mut least_stuck: f64 = 1.0;
    for speed in speeds {
        let spin = f(&speed["spin_rad_per_s"]);
        assert_eq!(speed["regime"], "whirl", "at {spin}: {speed}");
        let share = speed["rolling_fraction"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .fold(1.0, f64::min);
        least_stuck = least_stuck.min(share);
        assert!(share >= 0.99, "at {spin}: rolling fraction {share}");
    }
    // The label is a jump-free whirl over the whole range: the inside of the window.
    assert!(grid["jump_up_rad_per_s"].is_null(), "{grid}");
    // The record does slip at switching events (measured: 1 sample of 1001 at
    // 0.0246–0.0254 rad/s), which a rule on every sample would have labelled slipping.
    assert!(least_stuck < 1.0, "least-stuck share {least_stuck}");
}

#[test]
fn the_exact_limit_modulated_whip_at_0_035_keeps_its_label_range_and_rolling_fraction() {
    let dir = scratch("exact-labels", "whip");
    std::fs::write(dir.join("case.toml"), exact_case("")).unwrap();
    let summary = json_run(
        "simulate",
        Path::new("case.toml"),
        "whip.h5",
        &["--spin-rad-per-s", "0.035"],
        &dir,
    );
    assert_eq!(summary["regime"], "modulated whip", "{summary}");
    let contact = &summary["contacts"][0];
    assert_eq!(contact["regime"], "slipping forward");
    let range = contact["precession_range_rad_per_s"].as_array().unwrap();
    let (low, high) = (f(&range[0]), f(&range[1]));
    let rolling = f(&contact["rolling_fraction"]);
    // The regularised run's review numbers (tests/modulated_whip.rs): 24 % of the samples
    // rolling; a window over other cycles holds a share within a cycle's worth of samples
    // of it (the same allowance). Measured 0.239.
    assert!((rolling - 0.24).abs() < 0.02, "rolling fraction {rolling}");
    // A swing, not a circle: a circular whip's precession range is round-off wide; this
    // one spans about half a rad/s (regularised: −1.727 to −1.202; exact, measured −1.738
    // to −1.195).
    assert!(high - low > 0.1, "precession range {low} to {high}");
    println!("rolling fraction {rolling}, precession {low} .. {high}");
}
