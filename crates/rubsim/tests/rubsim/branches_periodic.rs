//! `rubsim branches` on an anisotropic, unbalanced black-case-a: the command traces the
//! periodic orbits by shooting, says so (table header, JSON `method`), writes its file,
//! and its first point's Floquet multipliers are those of the library called on the same
//! model; set-valued Coulomb friction there is refused with exit 2 and the key path.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::common;

use common::{json, rubsim, scratch};
use rub_steady::{solve_periodic, PeriodicModel, PeriodicOptions, SlipScaling};

/// black-case-a with the rotor support anisotropic (k_x = 1, k_y = 1.5) and an unbalance
/// m e = 1 at phase 0: at spins 0.3–0.5 the forced response stays inside the clearance
/// (|z_x| ≤ meΩ²/|k_x − mΩ²| = 0.333 < C = 1), so Newton from rest converges at once.
fn config(dir: &Path, friction: &str) -> PathBuf {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let head = &base[..base.find("[sweep]").expect("default case has [sweep]")];
    let text = head
        .replacen(
            "stiffness_n_per_m = 1.0\n",
            "stiffness_x_n_per_m = 1.0\nstiffness_y_n_per_m = 1.5\n",
            1,
        )
        .replace(
            "friction_law = \"tanh\"",
            &format!("friction_law = \"{friction}\""),
        )
        .replace(
            "slip_scale_m_per_s = 9.0e-4\n",
            if friction == "coulomb" {
                ""
            } else {
                "slip_scale_m_per_s = 9.0e-4\n"
            },
        );
    // The set-valued law is integrated only by the event-driven integrator.
    let text = if friction == "coulomb" {
        text.replace("method = \"bdf\"", "method = \"automatic\"")
    } else {
        text
    };
    let text = format!(
        "{text}\n[[simulate.unbalance]]\nstation_m = 0.0\nmass_eccentricity_kg_m = 1.0\nphase_deg = 0.0\n"
    );
    let path = dir.join(format!("aniso-unbalance-{friction}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run(dir: &Path, config: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "branches",
        config.to_str().unwrap(),
        "-o",
        "b.h5",
        "--spin-min-rad-per-s",
        "0.3",
        "--spin-max-rad-per-s",
        "0.5",
    ];
    args.extend_from_slice(extra);
    rubsim(&args, dir)
}

/// The library on the same model: the case's contact laws at the lowest spin (the
/// command's rule), its unbalance, Newton from rest at 0.3 rad/s.
fn library_multipliers(config: &Path) -> Vec<[f64; 2]> {
    let case = rub_config::load_case(config).unwrap();
    let laws = case.contact_laws(0.3).unwrap();
    let simulate = case.simulate.as_ref().unwrap();
    let options = PeriodicOptions {
        contact_laws: laws,
        slip: SlipScaling::Fixed,
        unbalances: simulate.unbalances.clone(),
        gravity: simulate.gravity,
        reduction: simulate.reduction,
        steps_per_period: rub_steady::DEFAULT_STEPS_PER_PERIOD,
    };
    let mut model = PeriodicModel::new(&case.system, &options).unwrap();
    let rest = vec![0.0; model.state_dimension()];
    let orbit = solve_periodic(&mut model, &rest, 0.0, 0.3).unwrap();
    orbit
        .stability
        .multipliers
        .iter()
        .map(|m| [m.re, m.im])
        .collect()
}

#[test]
fn an_unbalanced_anisotropic_model_traces_periodic_orbits_and_names_the_method() {
    let dir = scratch("branches-periodic", "trace");
    let config = config(&dir, "tanh");
    let out = run(&dir, &config, &["--json", "--no-figure"]);
    let summary = json(&out);
    assert_eq!(summary["method"], "periodic orbits by shooting");
    assert!(dir.join("b.h5").exists());
    let branch = &summary["branches"][0];
    let table = branch["table"].as_array().unwrap();
    assert!(table.len() >= 2, "{branch}");
    let first = &table[0];
    assert_eq!(first["spin_rad_per_s"].as_f64(), Some(0.3));
    // Synchronous: T = 2π/Ω, to rounding of the division.
    let period = first["period_s"].as_f64().unwrap();
    assert!((period - 2.0 * PI / 0.3).abs() <= 1e-14 * period);
    let printed: Vec<[f64; 2]> = first["multipliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| [m[0].as_f64().unwrap(), m[1].as_f64().unwrap()])
        .collect();
    // The same computation on the same inputs, and JSON floats round-trip
    // (serde_json float_roundtrip): equal bit for bit.
    assert_eq!(printed, library_multipliers(&config));
    // Below contact the motion is linear: the least-stable multipliers are the rotor's
    // pairs (x and y, both decaying at c/2m = 0.01), |μ| = e^{−0.01 T}; the shooting
    // reproduces e^{λT} to 1e-6 (the bar of the shooting checks in docs/analytic.md).
    let modulus = first["least_stable_modulus"].as_f64().unwrap();
    assert!(
        (modulus - (-0.01 * period).exp()).abs() <= 1e-6,
        "|mu| {modulus}"
    );
    assert_eq!(first["least_stable_kind"], "neimark-sacker");
    // Below contact the orbit is the damped linear response: stable throughout.
    assert!(table.iter().all(|p| p["stable"] == true), "{branch}");
    // The continuation ends on its first step past the range's end.
    let last = table.last().unwrap()["spin_rad_per_s"].as_f64().unwrap();
    let before = table[table.len() - 2]["spin_rad_per_s"].as_f64().unwrap();
    assert!(before < 0.5 && last >= 0.5, "range end {before}, {last}");
    assert!(
        branch["stop"].as_str().unwrap().contains("Range"),
        "{branch}"
    );
    // The table names the method in its header.
    let out = run(&dir, &config, &["--no-figure", "--force"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let header = stdout.lines().next().unwrap_or_default();
    assert!(
        header.contains("method: periodic orbits by shooting"),
        "{stdout}"
    );
    assert!(
        stdout.contains("|mu| least") && stdout.contains("stable"),
        "{stdout}"
    );
}

#[test]
fn set_valued_friction_on_a_periodic_model_is_refused_with_the_key() {
    let dir = scratch("branches-periodic", "coulomb");
    let config = config(&dir, "coulomb");
    let out = run(&dir, &config, &["--no-figure"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("contact_law.friction_law = \"coulomb\"") && stderr.contains("regularised"),
        "{stderr}"
    );
    assert!(!dir.join("b.h5").exists());
}

#[test]
fn orbit_rows_of_spin_and_param_tables_keep_their_json_keys_in_order() {
    // The spin table's and the `--param` table's rows share their period and stability
    // columns (one flattened struct): each row's keys, in order, are the ones `--json`
    // has always printed.
    use rubsim::branches_periodic::{OrbitStability, PointSummary};
    use rubsim::branches_periodic_param::ParameterPoint;
    let orbit = || OrbitStability {
        period_s: 2.0,
        least_stable_modulus: 0.5,
        least_stable_kind: "fold".into(),
        multipliers: vec![[0.5, 0.0]],
        unstable_count: 0,
        stable: true,
    };
    let spin_row = serde_json::to_string(&PointSummary {
        spin_rad_per_s: 0.3,
        orbit: orbit(),
    })
    .unwrap();
    assert_eq!(
        spin_row,
        "{\"spin_rad_per_s\":0.3,\"period_s\":2.0,\"least_stable_modulus\":0.5,\
         \"least_stable_kind\":\"fold\",\"multipliers\":[[0.5,0.0]],\"unstable_count\":0,\
         \"stable\":true}"
    );
    let param_row = serde_json::to_string(&ParameterPoint {
        value: 0.7,
        orbit: orbit(),
        state: vec![1.0],
    })
    .unwrap();
    assert_eq!(
        param_row,
        "{\"value\":0.7,\"period_s\":2.0,\"least_stable_modulus\":0.5,\
         \"least_stable_kind\":\"fold\",\"multipliers\":[[0.5,0.0]],\"unstable_count\":0,\
         \"stable\":true,\"state\":[1.0]}"
    );
}
