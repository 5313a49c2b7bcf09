//! `rubsim branches` on anisotropic and gravity-loaded black-case-a without unbalance:
//! the free-period whirl and whip seeded from the isotropic average's circular branches,
//! the method named, the file written; and `--param` on an unbalanced anisotropic rotor
//! below contact against the closed-form linear response as a support stiffness varies.

use std::path::{Path, PathBuf};

use crate::common;

use common::{json, rubsim, scratch};
use num_complex::Complex64;

/// black-case-a without `[sweep]`, its rotor support `k_y = ratio k_x` (`k_x = 1`), with
/// `extra` appended to `[simulate]`.
fn config(dir: &Path, name: &str, ratio: f64, extra: &str) -> PathBuf {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let head = &base[..base.find("[sweep]").expect("default case has [sweep]")];
    let text = head.replacen(
        "stiffness_n_per_m = 1.0\n",
        &format!(
            "stiffness_x_n_per_m = 1.0\nstiffness_y_n_per_m = {:?}\n",
            ratio * 1.0
        ),
        1,
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("{text}{extra}")).unwrap();
    path
}

/// Runs `rubsim branches` over 0.025–0.026 rad/s (inside the whirl window
/// 0.0207–0.0306 of the isotropic case) with `--json`.
fn branches(dir: &Path, config: &Path) -> serde_json::Value {
    let out = rubsim(
        &[
            "branches",
            config.to_str().unwrap(),
            "-o",
            "b.h5",
            "--spin-min-rad-per-s",
            "0.025",
            "--spin-max-rad-per-s",
            "0.026",
            "--json",
            "--no-figure",
        ],
        dir,
    );
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("b.h5").exists());
    json(&out)
}

/// The common shape of an autonomous run: method and forcing named, at least one
/// branch seeded from the isotropic average, every point inside the spin range (up to
/// the continuation's last step) with a positive period. The orbits' values are checked
/// against the circular branches and direct simulation in rub-steady's `periodic_auto`.
fn check_autonomous(summary: &serde_json::Value, reason: &str) {
    assert_eq!(summary["method"], "periodic orbits by shooting");
    assert_eq!(summary["forcing"], "autonomous (free period)");
    let reasons = summary["reasons"].as_array().unwrap();
    assert!(
        reasons.iter().any(|r| r.as_str().unwrap().contains(reason)),
        "{reasons:?}"
    );
    let branches = summary["branches"].as_array().unwrap();
    assert!(!branches.is_empty(), "{summary}");
    for b in branches {
        let seed = b["seed"].as_str().unwrap();
        assert!(seed.contains("isotropic average"), "{seed}");
        let table = b["table"].as_array().unwrap();
        assert!(table.len() >= 2, "{b}");
        for p in table {
            let spin = p["spin_rad_per_s"].as_f64().unwrap();
            // The continuation ends on its first point past a range end: within one
            // largest step (0.1 of the spin scale) of the range.
            assert!((0.025 * 0.9..=0.026 * 1.1).contains(&spin), "spin {spin}");
            assert!(p["period_s"].as_f64().unwrap() > 0.0);
        }
    }
}

#[test]
fn anisotropic_supports_without_unbalance_trace_the_seeded_whirl_and_whip() {
    let dir = scratch("branches-autonomous", "aniso");
    let config = config(&dir, "aniso", 1.2, "");
    let summary = branches(&dir, &config);
    check_autonomous(&summary, "anisotropic");
    // The rolling whirl of the isotropic average (stable throughout 0.025–0.026) keeps
    // a stable orbit on the model: the whirl's branch has a stable segment.
    let whirl = summary["branches"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["seed"].as_str().unwrap().starts_with("whirl seed"))
        .expect("a whirl branch");
    assert!(
        !whirl["stable_segments"].as_array().unwrap().is_empty(),
        "{whirl}"
    );
    // Every seed is accounted for: a branch or a line saying why not.
    let seeds = summary["branches"].as_array().unwrap().len()
        + summary["failed_seeds"].as_array().unwrap().len();
    assert!(seeds >= 2, "{summary}");
}

#[test]
fn gravity_without_unbalance_traces_the_seeded_orbits() {
    let dir = scratch("branches-autonomous", "gravity");
    let config = config(&dir, "gravity", 1.0, "gravity_y_m_per_s2 = -0.05\n");
    let summary = branches(&dir, &config);
    check_autonomous(&summary, "gravity");
}

#[test]
fn param_continues_the_unbalance_response_in_a_support_stiffness_as_the_closed_form() {
    let dir = scratch("branches-autonomous", "param");
    // Rotor support k_x varied, k_y = 1.5; m e = 1 at phase 0; Ω = 0.3: |z| ≤
    // meΩ²/(k_x − Ω²) ≤ 0.18 < C = 1 over k_x ∈ [0.6, 0.9], so the motion is linear.
    let config = config(
        &dir,
        "param",
        1.5,
        "\n[[simulate.unbalance]]\nstation_m = 0.0\nmass_eccentricity_kg_m = 1.0\nphase_deg = 0.0\n",
    );
    let key = "rotor.supports[0].stiffness_x_n_per_m";
    let out = rubsim(
        &[
            "branches",
            config.to_str().unwrap(),
            "--param",
            key,
            "--param-min",
            "0.6",
            "--param-max",
            "0.9",
            "--spin-rad-per-s",
            "0.3",
            "--json",
        ],
        &dir,
    );
    let summary = json(&out);
    assert_eq!(summary["method"], "periodic orbits by shooting");
    assert_eq!(summary["key"], key);
    let branches = summary["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 1, "{summary}");
    let table = branches[0]["table"].as_array().unwrap();
    assert!(table.len() >= 3, "{summary}");
    let (spin, c, ky) = (0.3, 0.02, 1.5);
    let amplitude = |k: f64| spin * spin / Complex64::new(k - spin * spin, c * spin);
    let mut inside = 0;
    for p in table {
        let kx = p["value"].as_f64().unwrap();
        let state: Vec<f64> = p["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // x = Re[A_x e^{iΩt}], y = Re[−i A_y e^{iΩt}] at t = 0 (unbalance at phase 0); the
        // stator stays at rest. The forced discrete map's O((Ωh)⁴) ≈ 1e-10 local error and
        // the 1e-11 Newton tolerance against a response of 0.1–0.2: 1e-9 absolute.
        let (ax, ay) = (amplitude(kx), amplitude(ky));
        let expected = [ax.re, (Complex64::new(0.0, -1.0) * ay).re, 0.0, 0.0];
        for (idx, want) in expected.iter().enumerate() {
            assert!(
                (state[idx] - want).abs() <= 1e-9,
                "k_x {kx}: state[{idx}] {} vs {want}",
                state[idx]
            );
        }
        // Below contact every multiplier is e^{λT} of a damped linear pair: stable.
        assert_eq!(p["stable"], true);
        if (0.6..=0.9).contains(&kx) {
            inside += 1;
        }
    }
    assert!(inside >= 3, "{inside} points inside the range");
    let values: Vec<f64> = table.iter().map(|p| p["value"].as_f64().unwrap()).collect();
    assert!(values.first().unwrap() <= &0.6 && values.last().unwrap() >= &0.9);
    assert!(branches[0]["crossings"].as_array().unwrap().is_empty());
}
