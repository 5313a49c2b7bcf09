//! `friction_law = "coulomb"` end to end: `rubsim simulate` of black-case-a runs the
//! event-driven stick–slip integrator and says so; the keys and methods that mean nothing
//! for set-valued friction exit 2 with the key path and the rule, writing nothing.

use std::path::PathBuf;

use crate::common;
use common::rubsim;

fn scratch(name: &str) -> PathBuf {
    common::scratch("coulomb", name)
}

/// black-case-a with the Coulomb law, automatic method, 60 units.
fn coulomb_case() -> String {
    let text = common::black_case_a();
    // Every slip-scale key goes: set-valued friction has none.
    let text: String = text
        .lines()
        .filter(|line| !line.trim_start().starts_with("slip_scale"))
        .map(|line| format!("{line}\n"))
        .collect();
    let text = text
        .replace("friction_law = \"tanh\"", "friction_law = \"coulomb\"")
        .replace("method = \"bdf\"", "method = \"automatic\"")
        .replace("duration_s = 600.0", "duration_s = 60.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 20.0");
    assert!(text.contains("friction_law = \"coulomb\"") && !text.contains("slip_scale"));
    text
}

/// `rubsim simulate` refuses `config` with `expected` on stderr, writing nothing.
fn refused(name: &str, config: &str, expected: &str) {
    common::refused("coulomb", name, "simulate", config, expected);
}

#[test]
fn simulate_with_coulomb_friction_runs_the_stick_slip_integrator() {
    let dir = scratch("simulate");
    std::fs::write(dir.join("case.toml"), coulomb_case()).unwrap();
    let out = rubsim(&["simulate", "case.toml", "-o", "out.h5", "--json"], &dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stdout.contains("event-driven stick–slip integrator"),
        "{stdout}"
    );
    assert!(dir.join("out.h5").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn coulomb_refuses_a_slip_scale_and_the_smooth_methods() {
    refused(
        "slip-scale",
        &coulomb_case().replace(
            "friction_law = \"coulomb\"",
            "friction_law = \"coulomb\"\nslip_scale_relative = 1e-3",
        ),
        "contact_law.slip_scale_relative: friction_law = \"coulomb\" is set-valued and has no slip scale",
    );
    refused(
        "method",
        &coulomb_case().replace("method = \"automatic\"", "method = \"bdf\""),
        "simulate.method: friction_law = \"coulomb\" is integrated only by the event-driven stick–slip integrator",
    );
}

/// `rubsim branches` of the Coulomb case: the exact-limit branches are the main report,
/// the convergence block has the one exact level and says why, and the HDF5 file and
/// the figure are written.
#[test]
fn branches_with_coulomb_friction_report_the_exact_limit() {
    let dir = scratch("branches");
    std::fs::write(dir.join("case.toml"), coulomb_case()).unwrap();
    let out = rubsim(&["branches", "case.toml", "-o", "b.h5", "--json"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let summary = common::json(&out);
    assert!(dir.join("b.h5").exists() && dir.join("b.png").exists());
    let jump_up = summary["jump_up"].as_array().unwrap();
    assert_eq!(jump_up.len(), 1, "{summary:#}");
    // The compliant analytic whirl window of black-case-a (physics.md §2.2, |d| = C +
    // N/k_c with k_c = 400 N/m) ends at the upper edge of rub-analytic's
    // `BLACK_CASE_A_COMPLIANT_SPIN_WINDOW`, given to 7 digits (rounding 5e-8); the
    // exact-limit continuation locates its label change to well below that.
    let edge = rub_analytic::reference::BLACK_CASE_A_COMPLIANT_SPIN_WINDOW.1;
    let spin = jump_up[0]["spin_rad_per_s"].as_f64().unwrap();
    assert!((spin - edge).abs() <= 5e-8, "jump-up {spin}");
    let convergence = &summary["convergence"];
    assert!(
        convergence["regularisation"]
            .as_str()
            .unwrap()
            .starts_with("none: friction_law = \"coulomb\""),
        "{convergence:#}"
    );
    let levels = convergence["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 1);
    assert_eq!(levels[0]["level"], "exact");
    // The one level's jump-up is the main report's, with the same kind.
    let kind = jump_up[0]["kind"].as_str().unwrap();
    assert!(levels[0]["verdicts"]
        .as_array()
        .unwrap()
        .iter()
        .any(|v| v["what"] == "jump-up"
            && v["spin_min_rad_per_s"].as_f64() == Some(spin)
            && v["text"].as_str().unwrap().contains(kind)));
    assert!(convergence["changed"].as_array().unwrap().is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}
