//! End-to-end tests of the `rubsim` binary: exit codes, output safety
//! (no overwrite without --force, no partial files), the JSON summary, and a
//! file read back with h5py.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;
use common::rubsim;

fn scratch(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

/// Runs `scripts/<script> args` with the Python of `RUBSIM_PYTHON` (h5py installed)
/// and asserts that it succeeds.
fn python_check(script: &str, args: &[&std::ffi::OsStr]) {
    let python = std::env::var("RUBSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let check = Command::new(&python)
        .arg(repo().join("scripts").join(script))
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run {python} ({e}); scripts/setup.sh installs Python with h5py")
        });
    assert!(
        check.status.success(),
        "{script} failed (scripts/setup.sh installs h5py):\n{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
}

/// Reads `file` with h5py: provenance on the root, units on every dataset.
fn check_units_with_h5py(file: &Path, command: &str) {
    python_check(
        "check_h5_units.py",
        &[file.as_os_str(), std::ffi::OsStr::new(command)],
    );
}

fn rub_default_case() -> String {
    std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn default_case_writes_hdf5_and_figure_that_h5py_reads() {
    let dir = scratch("default");
    let out = rubsim(&["modes", "-o", "modes.h5"], &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("pinned at spin 0.000000 rad/s"), "{stdout}");
    assert!(dir.join("modes.h5").is_file());
    let png = std::fs::read(dir.join("modes-campbell.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    python_check("check_modes_h5.py", &[dir.join("modes.h5").as_os_str()]);
}

#[test]
fn existing_output_is_kept_without_force_and_replaced_with_it() {
    let dir = scratch("force");
    std::fs::write(dir.join("out.h5"), b"precious").unwrap();
    let out = rubsim(&["modes", "-o", "out.h5", "--no-figure"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "rubsim: error: out.h5 exists; pass --force to overwrite it"
    );
    assert_eq!(std::fs::read(dir.join("out.h5")).unwrap(), b"precious");
    let out = rubsim(&["modes", "-o", "out.h5", "--no-figure", "--force"], &dir);
    assert!(out.status.success());
    // A sealed HDF5 file: the seal line, then the HDF5 superblock after the user block.
    let bytes = std::fs::read(dir.join("out.h5")).unwrap();
    assert_eq!(&bytes[..12], b"RUBSIM-SEAL ");
    assert_eq!(&bytes[512..516], b"\x89HDF");
}

#[test]
fn bad_config_exits_2_with_the_key_path_and_writes_nothing() {
    let dir = scratch("bad");
    let config = repo().join("configs/bad/negative-mass.toml");
    let out = rubsim(&["modes", config.to_str().unwrap(), "-o", "out.h5"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.ends_with("negative-mass.toml: rotor.point_mass.mass_kg = -2: must be > 0\n"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
    let missing = rubsim(&["modes", "no-such.toml"], &dir);
    assert_eq!(missing.status.code(), Some(2));
    let unknown_flag = rubsim(&["modes", "--spin", "3"], &dir);
    assert_eq!(unknown_flag.status.code(), Some(2));
}

#[test]
fn json_summary_is_machine_readable() {
    let dir = scratch("json");
    let config = repo().join("configs/two-bushing-rigid-centred.toml");
    let summary = common::json_run("modes", &config, "m.h5", &[], &dir);
    assert_eq!(summary["case"], "two-bushing-rigid-centred");
    assert_eq!(summary["form"], "complex");
    let pinned_rest = summary["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["model"] == "pinned" && m["spin_rad_per_s"] == 0.0)
        .unwrap();
    // Pinned bounce: the whole 0.4 kg on 2 × 1e5 N/m, √(2e5/0.4) = 707.1 rad/s,
    // damped by ζ = 2·5/(2√(2e5 · 0.4)).
    let frequencies: Vec<f64> = pinned_rest["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_rad_per_s"].as_f64().unwrap())
        .collect();
    let bounce = (2e5_f64 / 0.4).sqrt();
    let zeta = 10.0 / (2.0 * (2e5_f64 * 0.4).sqrt());
    assert!(
        frequencies
            .iter()
            .any(|f| (f - bounce * (1.0 - zeta * zeta).sqrt()).abs() < 1e-6 * bounce),
        "{frequencies:?}"
    );
}

#[test]
fn regions_reproduce_black_case_a_whip_roots_and_whirl_window() {
    let dir = scratch("regions");
    let out = rubsim(&["regions", "-o", "r.h5", "--json"], &dir);
    let summary = common::json(&out);
    // physics.md §2.1 reference case A, as rub-analytic's reference problems quote it:
    // the roots of P(W) (given to 6 figures, so compare to 5e-6) and the whirl window.
    use rub_analytic::reference::{BLACK_CASE_A_SPIN_WINDOW, BLACK_CASE_A_WHIP_ROOTS};
    let roots: Vec<f64> = summary["whip"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["backward_precession_rad_per_s"].as_f64().unwrap())
        .collect();
    assert_eq!(roots.len(), 3, "{roots:?}");
    for (root, expected) in roots.iter().zip(BLACK_CASE_A_WHIP_ROOTS) {
        assert!((root - expected).abs() < 5e-6, "{root} vs {expected}");
    }
    let band = &summary["whirl_bands"][0];
    let (low, high) = BLACK_CASE_A_SPIN_WINDOW;
    assert!((band["spin_min_rad_per_s"].as_f64().unwrap() - low).abs() < 5e-7);
    assert!((band["spin_max_rad_per_s"].as_f64().unwrap() - high).abs() < 5e-7);
    check_units_with_h5py(&dir.join("r.h5"), "regions");
    for png in ["r-mu-map.png", "r-spin-map.png"] {
        assert_eq!(&std::fs::read(dir.join(png)).unwrap()[..4], b"\x89PNG");
    }
}

#[test]
fn simulate_default_case_whirls_at_the_rolling_precession() {
    let dir = scratch("simulate");
    let out = rubsim(&["simulate", "-o", "s.h5", "--json", "--no-figure"], &dir);
    let summary = common::json(&out);
    let contact = &summary["contacts"][0];
    assert_eq!(contact["regime"], "rolling");
    assert_eq!(summary["regime"], "whirl");
    // Rolling friction with Ω > 0 and backward precession pushes backward: it brakes.
    assert!(summary["spin_torque_n_m"].as_f64().unwrap() < 0.0);
    // One contact: no frequency-locking statement.
    assert!(summary["precession_locked"].is_null());
    // Rolling: ω = −ΩR/|d| with the measured |d| (physics.md §1); the tanh creep at
    // v_ε = 1e-3·ΩR is below 1e-3 in the middle of the window.
    let omega = contact["mean_precession_rad_per_s"].as_f64().unwrap();
    let rolling = contact["rolling_precession_rad_per_s"].as_f64().unwrap();
    assert!(
        ((omega - rolling) / rolling).abs() < 1e-3,
        "{omega} vs {rolling}"
    );
    assert!(summary["steps"].as_u64().unwrap() > 0);
    check_units_with_h5py(&dir.join("s.h5"), "simulate");
}

/// The automatic method's choice and its reason reach the JSON summary, the printed
/// summary and the file; an explicitly requested method has none.
#[test]
fn simulate_records_the_automatic_choice_and_its_reason() {
    let dir = scratch("simulate-automatic");
    // The default case (whirl at 0.025, k_c = 400, v_ε = 1e-3·ΩR) over 20 units: the
    // trial covers the first 5 % (1 unit), where BDF's 179 steps × 2 are fewer than DP5
    // needs (over 5 units the 0.25-unit trial is too short for BDF to win: 96 × 2 ≥ 110).
    let case = rub_default_case()
        .replace("method = \"bdf\"", "method = \"automatic\"")
        .replace("duration_s = 600.0", "duration_s = 20.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 8.0");
    assert!(case.contains("method = \"automatic\"") && case.contains("duration_s = 20.0"));
    let config = dir.join("auto.toml");
    std::fs::write(&config, &case).unwrap();
    let path = config.to_str().unwrap();
    let out = rubsim(
        &["simulate", path, "-o", "a.h5", "--json", "--no-figure"],
        &dir,
    );
    let summary = common::json(&out);
    let reason = summary["method_reason"]
        .as_str()
        .expect("a reason")
        .to_string();
    // Stiff: ρ(J) = 34.6 /unit (the friction slope at the pressed start) against
    // ω_ref = ΩR/C = 1.25 rad/unit, ratio 27.7 ≥ 10.
    assert!(reason.starts_with("bdf: stiffness ratio"), "{reason}");
    assert!(reason.contains("/1.250e0 rad/s"), "{reason}");
    assert_eq!(summary["solver"], "Bdf");
    let tree = rub_io::tree::read_tree(&dir.join("a.h5")).unwrap();
    let simulate = &tree.groups.iter().find(|(n, _)| n == "simulate").unwrap().1;
    let attr = |name: &str| {
        simulate
            .attrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(attr("method_reason").as_deref(), Some(reason.as_str()));
    // Printed too.
    let out = rubsim(&["simulate", path, "-o", "b.h5", "--no-figure"], &dir);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("automatic method: {reason}")),
        "{text}"
    );
    // Requested explicitly: no reason, an empty attribute.
    let explicit = dir.join("bdf.toml");
    std::fs::write(
        &explicit,
        case.replace("method = \"automatic\"", "method = \"bdf\""),
    )
    .unwrap();
    let summary = common::json_run("simulate", &explicit, "c.h5", &[], &dir);
    assert!(summary["method_reason"].is_null());
    let tree = rub_io::tree::read_tree(&dir.join("c.h5")).unwrap();
    let simulate = &tree.groups.iter().find(|(n, _)| n == "simulate").unwrap().1;
    assert!(simulate
        .attrs
        .contains(&("method_reason".to_string(), String::new())));
}

#[test]
fn simulate_without_a_simulate_section_is_a_clear_input_error() {
    let dir = scratch("simulate-missing");
    let config = repo().join("configs/two-bushing-rigid-centred.toml");
    let out = rubsim(&["simulate", config.to_str().unwrap(), "-o", "s.h5"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no [simulate] section"));
    // A [simulate] section without a spin is refused by `simulate` (a sweep may use it).
    let no_spin = dir.join("no-spin.toml");
    std::fs::write(
        &no_spin,
        rub_default_case().replace("spin_rad_per_s = 0.025\n", ""),
    )
    .unwrap();
    let out = rubsim(&["simulate", no_spin.to_str().unwrap(), "-o", "s.h5"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("simulate: give spin_rad_per_s or spin_rpm"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_file(&no_spin).unwrap();
    let bad_spin = rubsim(&["simulate", "--spin-rad-per-s", "-1", "-o", "s.h5"], &dir);
    assert_eq!(bad_spin.status.code(), Some(2));
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn anisotropic_models_simulate_from_rest_and_regions_explains_why_not() {
    let dir = scratch("anisotropic");
    let text = rub_default_case()
        .replacen(
            "stiffness_n_per_m = 1.0\n",
            "stiffness_x_n_per_m = 1.0\nstiffness_y_n_per_m = 1.5\n",
            1,
        )
        .replace("initial_state = \"rolling\"", "initial_state = \"rest\"")
        .replace("duration_s = 600.0", "duration_s = 100.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 40.0");
    let config = dir.join("aniso.toml");
    std::fs::write(&config, text).unwrap();
    let out = rubsim(
        &[
            "simulate",
            config.to_str().unwrap(),
            "-o",
            "s.h5",
            "--json",
            "--no-figure",
        ],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = rubsim(
        &[
            "regions",
            config.to_str().unwrap(),
            "-o",
            "r.h5",
            "--no-figure",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("anisotropic"), "{stderr}");
    // The message names what works on the model instead.
    assert!(
        stderr.contains("`rubsim modes`") && stderr.contains("initial_state = \"rest\""),
        "{stderr}"
    );
    assert!(!dir.join("r.h5").exists());
    // `rubsim branches` traces such a model by periodic orbits (branches_autonomous.rs).
    // The rolling start: the orbit of the isotropic average, its mismatch reported.
    let rolling = std::fs::read_to_string(&config)
        .unwrap()
        .replace("initial_state = \"rest\"", "initial_state = \"rolling\"");
    let rolling_config = dir.join("aniso-rolling.toml");
    std::fs::write(&rolling_config, rolling).unwrap();
    let out = rubsim(
        &[
            "simulate",
            rolling_config.to_str().unwrap(),
            "-o",
            "rolling.h5",
            "--no-figure",
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("isotropic average"), "{stderr}");
}

#[test]
fn branches_of_the_default_case_predict_the_jump_up_at_the_compliant_edge() {
    let dir = scratch("branches");
    let out = rubsim(&["branches", "--json", "-o", "branches.h5"], &dir);
    let summary = common::json(&out);
    // black-case-a's compliant whirl window (k_c = 400) ends at W₁|d(W₁)|/R (rub-analytic's
    // `BLACK_CASE_A_COMPLIANT_SPIN_WINDOW`);
    // the stable whirl (then whip) segment ends by a Hopf point within 1 % above it
    // (rub-steady's tests derive the bound); the sweep's step is 4e-4 rad/s.
    let jump = summary["jump_up"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["stable_until_rad_per_s"].as_f64().unwrap())
        .find(|s| *s < 0.035)
        .expect("a jump-up below 0.035");
    let edge = rub_analytic::reference::BLACK_CASE_A_COMPLIANT_SPIN_WINDOW.1;
    assert!((edge..=edge * 1.01).contains(&jump), "{summary}");
    // That Hopf point is supercritical (the relative periodic orbits born there are stable
    // above it; docs/analytic.md, "The modulated whip"): one criticality and one note per
    // Hopf point in --json, the stable segment ending in the soft onset.
    let branch = &summary["branches"][0];
    let spins = branch["hopf_rad_per_s"].as_array().unwrap();
    let criticality = branch["hopf_criticality"].as_array().unwrap();
    let notes = branch["hopf_criticality_note"].as_array().unwrap();
    assert_eq!(spins.len(), criticality.len(), "{branch}");
    assert_eq!(spins.len(), notes.len(), "{branch}");
    let supercritical: Vec<f64> = spins
        .iter()
        .zip(criticality)
        .filter(|(_, c)| *c == "supercritical")
        .map(|(s, _)| s.as_f64().unwrap())
        .collect();
    assert_eq!(supercritical.len(), 1, "{branch}");
    assert!((edge..=edge * 1.01).contains(&supercritical[0]), "{branch}");
    assert!(
        summary["stable_segments"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s["ends"][1] == "hopf (supercritical, continuous)"),
        "{summary}"
    );
    // Rigid contact over 0.018–0.036: the lower whirl band at five spins, and the whip
    // roots W₀, W₁ (onset 0.0207, 0.0302; W₂'s 0.0424 is above the range). Rolling: the
    // closed form of crates/rub-steady/tests/rub_steady/rigid.rs, least damped −(c_r + c_s)/(2(m_r +
    // m_s)) = −0.025 1/s at every spin; whip: unstable.
    let rigid = summary["rigid"].as_array().unwrap();
    let kind = |name: &str| {
        rigid
            .iter()
            .filter(|r| r["kinematics"] == name)
            .collect::<Vec<_>>()
    };
    assert_eq!(kind("rolling").len(), 5, "{summary}");
    assert_eq!(kind("sliding").len(), 2, "{summary}");
    for r in kind("rolling") {
        assert_eq!(r["stable"], true);
        let re = r["least_damped"][0].as_f64().unwrap();
        assert!((re + 0.025).abs() <= 1e-12, "{r}");
    }
    assert!(kind("sliding").iter().all(|r| r["stable"] == false));
    // The exact friction limit (v_ε → 0, the compliant normal law): the whirl ends at the
    // compliant analytic edge itself (rub-steady's tests: to 1e-9),
    // continuously into a whip that is unstable there: a loss-of-stability jump-up.
    let levels = summary["convergence"]["levels"].as_array().unwrap();
    let names: Vec<&str> = levels
        .iter()
        .map(|l| l["level"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["configured", "v_eps/10", "exact"], "{summary}");
    let exact_jump = levels[2]["verdicts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["what"] == "jump-up")
        .unwrap_or_else(|| panic!("no exact-limit jump-up: {summary}"));
    let spin = exact_jump["spin_min_rad_per_s"].as_f64().unwrap();
    assert!((spin - edge).abs() <= 1e-7, "{exact_jump}");
    assert!(dir.join("branches.png").exists());
    check_units_with_h5py(&dir.join("branches.h5"), "branches");
}

#[test]
fn branches_with_a_bad_spin_range_exit_2() {
    let dir = scratch("branches-bad");
    let out = rubsim(
        &[
            "branches",
            "--spin-min-rad-per-s",
            "0.03",
            "--spin-max-rad-per-s",
            "0.02",
            "-o",
            "b.h5",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("spin range [0.03, 0.02]"), "{stderr}");
    assert!(!dir.join("b.h5").exists());
}
