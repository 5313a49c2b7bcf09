//! One model across engines (physics.md §3): a relative `v_ε` is resolved once per case
//! from the model alone, so `rubsim simulate`, a stepped `rubsim sweep`, a transient
//! (free-spin) `rubsim sweep` and `rubsim branches` of one case integrate one contact law,
//! whatever their spins, ranges and drives. Checked through what each command prints
//! (`--json`) and writes (HDF5), against the closed form of the rule on black-case-a; and
//! `--stepped` refuses a stepped map of another `v_ε`.

use crate::common;

use common::{json_run, rubsim, scratch};
use rub_io::tree::{read_tree, TreeGroup};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// black-case-a with `v_ε` given as `friction` (a `[contact_law]` line), without its
/// `[sweep]`, with `tail` appended, written to `dir/name`.
fn case(dir: &Path, name: &str, friction: &str, tail: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap();
    let head = &text[..text.find("[sweep]").unwrap()];
    let head = head.replace("slip_scale_m_per_s = 9.0e-4", friction);
    assert!(
        head.contains(friction),
        "the default case gives v_eps in m/s"
    );
    let path = dir.join(name);
    std::fs::write(&path, format!("{head}\n{tail}")).unwrap();
    path
}

/// The one value of dataset `path` (`a/b/name`) of an HDF5 file, with its units.
fn scalar(tree: &TreeGroup, path: &str) -> (f64, String) {
    let (group, name) = match path.rsplit_once('/') {
        Some((group, name)) => (common::group(tree, group), name),
        None => (tree, path),
    };
    let (values, units) = common::floats(group, name);
    (values[0], units)
}

const STEPPED: &str = "[sweep]\nspin_min_rad_per_s = 0.026\nspin_max_rad_per_s = 0.034\n\
    spin_steps = 3\ndirections = \"up\"\nsettle_min_s = 20.0\nsettle_max_s = 20.0\n\
    check_window_s = 10.0\nrecord_window_s = 20.0\nspectrum_bins = 32\n\
    spectrum_max_rad_per_s = 3.0\nsteady_prediction = false\n";

/// A run-up driven by a constant torque from 0.0285 rad/s: the drive, the start spin
/// and the range all differ from the stepped sweep's.
const TRANSIENT: &str = "[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0e7\n\
    bearing_drag_n_m_s_per_rad = 3333.0\ndrive = \"constant\"\ndrive_torque_n_m = 216.0\n\
    track_window_s = 20.0\n\n[sweep]\nmode = \"transient\"\ndirections = \"up\"\n\
    spin_min_rad_per_s = 0.0285\nspin_max_rad_per_s = 0.034\nrun_up_duration_s = 40.0\n";

#[test]
fn simulate_stepped_and_transient_sweeps_and_branches_resolve_one_v_eps() {
    let dir = scratch("one-model", "relative");
    let relative = "slip_scale_relative = 1.0e-3";
    // The closed form of the rule: v_ε = 1e-3 C_min ω_p, ω_p the damped frequency of the
    // pinned system (rotor and stator locked: m = 2, k = 5, c = 0.1), C = 1.
    let omega_n = (5.0_f64 / 2.0).sqrt();
    let zeta = 0.1 / (2.0 * 2.0 * omega_n);
    let expected = 1e-3 * 1.0 * omega_n * (1.0 - zeta * zeta).sqrt();

    let simulate = case(&dir, "simulate.toml", relative, "");
    let text = std::fs::read_to_string(&simulate)
        .unwrap()
        .replace("duration_s = 600.0", "duration_s = 2.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 1.0");
    std::fs::write(&simulate, text).unwrap();
    let sim = json_run("simulate", &simulate, "sim.h5", &[], &dir);
    let v_simulate = sim["resolved"]["slip_scale_m_per_s"].as_f64().unwrap();

    let stepped = case(&dir, "stepped.toml", relative, STEPPED);
    let map = json_run("sweep", &stepped, "stepped.h5", &["--quiet"], &dir);
    let v_stepped = map["grid"][0]["slip_scale_m_per_s"].as_f64().unwrap();

    let transient = case(&dir, "transient.toml", relative, TRANSIENT);
    let run = json_run(
        "sweep",
        &transient,
        "transient.h5",
        &["--quiet", "--stepped", "stepped.h5"],
        &dir,
    );
    let v_transient = run["slip_scale_m_per_s"].as_f64().unwrap();
    assert_eq!(
        run["stepped"]["slip_scale_m_per_s"].as_f64().unwrap(),
        v_stepped
    );

    let branches = json_run(
        "branches",
        &stepped,
        "branches.h5",
        &[
            "--spin-min-rad-per-s",
            "0.026",
            "--spin-max-rad-per-s",
            "0.034",
        ],
        &dir,
    );
    let rule = branches["slip_rule"].as_str().unwrap().to_string();

    // One value, bit for bit, in every output; and it is the rule's closed form (to the
    // rounding of the pinned eigenvalue, 1e-12 relative).
    for (what, v) in [
        ("stepped", v_stepped),
        ("transient", v_transient),
        ("simulate", v_simulate),
    ] {
        assert_eq!(v, v_simulate, "{what}");
    }
    assert!(
        (v_simulate / expected - 1.0).abs() < 1e-12,
        "{v_simulate} vs 1e-3 C ω_p = {expected}"
    );
    assert!(rule.contains(&format!("{v_simulate}")), "{rule}");
    let files = [
        ("sim.h5", "simulate/resolved/slip_scale"),
        ("stepped.h5", "sweep/jobs/job_00000/slip_scale"),
        ("transient.h5", "transient/slip_scale"),
    ];
    for (file, path) in files {
        let tree = read_tree(&dir.join(file)).unwrap();
        assert_eq!(
            scalar(&tree, path),
            (v_simulate, "m/s".to_string()),
            "{file}"
        );
    }
    let tree = read_tree(&dir.join("branches.h5")).unwrap();
    let (v_branches, units) = scalar(&tree, "slip_scale");
    assert_eq!((v_branches, units.as_str()), (v_simulate, "m/s"));
    // The rule reads no spin: the old rules gave 1e-3 Ω R at the sweep's lowest speed
    // (1.3e-3 m/s here) and at the run-up's start (1.425e-3 m/s).
    assert!((v_simulate - 1e-3 * 0.026 * 50.0).abs() > 1e-4);
    assert!((v_simulate - 1e-3 * 0.0285 * 50.0).abs() > 1e-4);
}

#[test]
fn a_stepped_map_of_another_v_eps_is_refused_beside_a_transient() {
    let dir = scratch("one-model", "refused");
    // The stepped map at the shipped v_ε = 9e-4 m/s, the transient at the relative rule's.
    let stepped = case(&dir, "stepped.toml", "slip_scale_m_per_s = 9.0e-4", STEPPED);
    json_run("sweep", &stepped, "stepped.h5", &["--quiet"], &dir);
    let transient = case(
        &dir,
        "transient.toml",
        "slip_scale_relative = 1.0e-3",
        TRANSIENT,
    );
    let out = rubsim(
        &[
            "sweep",
            transient.to_str().unwrap(),
            "-o",
            "t.h5",
            "--quiet",
            "--stepped",
            "stepped.h5",
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("v_eps = 9e-4 m/s (grid 0) is not this case's v_eps"),
        "{stderr}"
    );
    assert!(!dir.join("t.h5").exists(), "refused before any integration");
}
