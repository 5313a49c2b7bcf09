//! `[spin]` through the binary (physics.md §6): a free-spin anemometer run reports its
//! energy balance, a `[spin] mode = "prescribed"` section changes no number, and a
//! stepped sweep refuses a free spin with exit 2 (`[sweep] mode = "transient"` runs it:
//! `tests/rubsim/transient_sweep.rs`).

use crate::common;

use common::{json_run, rubsim, scratch};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `configs/<relative>` with `[simulate]` `duration_s` and `analysis_window_s` replaced,
/// and `extra` appended, written to `dir/case.toml`.
fn shortened(dir: &Path, relative: &str, duration: f64, window: f64, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs").join(relative)).unwrap();
    let text: String = text
        .lines()
        .map(|line| {
            if line.starts_with("duration_s") {
                format!("duration_s = {duration}")
            } else if line.starts_with("analysis_window_s") {
                format!("analysis_window_s = {window}")
            } else {
                line.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("case.toml");
    std::fs::write(&path, format!("{text}\n{extra}")).unwrap();
    path
}

#[test]
fn a_free_spin_anemometer_run_reports_its_energy_balance() {
    let dir = scratch("free-spin", "anemometer");
    let config = shortened(&dir, "study/tb-anemometer.toml", 0.03, 0.01, "");
    let summary = json_run("simulate", &config, "s.h5", &[], &dir);
    let spin = &summary["free_spin"];
    assert_eq!(spin["drive"], "anemometer");
    // The rotor model's polar inertia (configs: 2.0e-4 kg m²) is the default.
    assert_eq!(spin["polar_inertia_kg_m2"].as_f64(), Some(2.0e-4));
    // Ω₀(V) = (V/r)(1 − k)/(1 + k), k = √(0.38/1.42), V = 1.32 m/s, r = 0.07 m.
    let k = (0.38_f64 / 1.42).sqrt();
    let free_running = 1.32 / 0.07 * (1.0 - k) / (1.0 + k);
    let reported = spin["drive_equilibrium_rad_per_s"].as_f64().unwrap();
    assert!((reported - free_running).abs() < 1e-12 * free_running);
    // Started at 6 rad/s, just above Ω₀ = 6.0007 ... below it the cups drive: in 0.03 s
    // the rolling bushings' braking torque (≈ 1e-5 N m) wins over the aerodynamic one.
    let start = spin["start_spin_rad_per_s"].as_f64().unwrap();
    let end = spin["final_spin_rad_per_s"].as_f64().unwrap();
    assert_eq!(start, 6.0);
    assert!(end < start, "rub brakes: {start} → {end}");
    let energy = &spin["energy"];
    let residual = energy["relative_residual"].as_f64().unwrap();
    // rtol 1e-7 in the config: 1e-5 is 100 rtol (docs/dynamics.md, "Free spin").
    assert!(residual.abs() < 1e-5, "energy residual {residual}");
    assert!(energy["friction_spin_work_j"].as_f64().unwrap() < 0.0);
    assert!(energy["damper_dissipation_j"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_prescribed_spin_section_changes_no_number() {
    // black-case-a for 40 units: with and without `[spin] mode = "prescribed"` the JSON
    // summaries are equal to the bit (float_roundtrip parse), output names aside.
    let mut summaries = Vec::new();
    for (name, extra) in [
        ("plain", ""),
        ("prescribed", "[spin]\nmode = \"prescribed\"\n"),
    ] {
        let dir = scratch("free-spin", name);
        let text = std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap();
        let head = &text[..text.find("[sweep]").unwrap()];
        let head = head
            .replace("duration_s = 600.0", "duration_s = 40.0")
            .replace("analysis_window_s = 240.0", "analysis_window_s = 20.0");
        let config = dir.join("case.toml");
        std::fs::write(&config, format!("{head}\n{extra}")).unwrap();
        let mut summary = json_run("simulate", &config, "s.h5", &[], &dir);
        let object = summary.as_object_mut().unwrap();
        object.remove("output");
        object.remove("figures");
        assert!(!object.contains_key("free_spin"));
        summaries.push(summary);
    }
    assert_eq!(summaries[0], summaries[1]);
}

#[test]
fn a_stepped_sweep_refuses_a_free_spin_with_exit_2() {
    let dir = scratch("free-spin", "sweep");
    let text = std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap();
    let config = dir.join("case.toml");
    std::fs::write(
        &config,
        format!("{text}\n[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0\n"),
    )
    .unwrap();
    let out = rubsim(&["sweep", config.to_str().unwrap(), "-o", "w.h5"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "sweep.mode = \"stepped\": rubsim sweep steps a prescribed spin, but spin.mode = \"free\"; set [sweep] mode = \"transient\""
        ),
        "{stderr}"
    );
}
