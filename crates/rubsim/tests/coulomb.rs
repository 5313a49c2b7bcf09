//! `friction_law = "coulomb"` end to end: `rubsim simulate` of black-case-a runs the
//! event-driven stick–slip integrator and says so; the keys and methods that mean nothing
//! for set-valued friction exit 2 with the key path and the rule, writing nothing.

use std::path::{Path, PathBuf};

mod common;
use common::rubsim;

fn scratch(name: &str) -> PathBuf {
    common::scratch("coulomb", name)
}

/// black-case-a with the Coulomb law, automatic method, 60 units.
fn coulomb_case() -> String {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("configs/black-case-a.toml")).unwrap();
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

fn refused(name: &str, config: &str, expected: &str) {
    let dir = scratch(name);
    std::fs::write(dir.join("case.toml"), config).unwrap();
    let out = rubsim(&["simulate", "case.toml", "-o", "out.h5"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(expected),
        "expected `{expected}` in:\n{stderr}"
    );
    assert!(!dir.join("out.h5").exists());
    let _ = std::fs::remove_dir_all(&dir);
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
