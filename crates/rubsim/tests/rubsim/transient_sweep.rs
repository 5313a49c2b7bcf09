//! `rubsim sweep` with `[sweep] mode = "transient"` (physics.md §6, docs/config.md): a
//! free-spin run-up and coast-down of black-case-a through its whirl window, end to end
//! (summary, `--json`, `/transient` in the file, figures, `--stepped`), and the invalid
//! combinations refused with exit 2, the key path and the rule.

use crate::common;

use common::{floats, group, json, json_run, rubsim, scratch};
use rub_io::tree::read_tree;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// black-case-a without its `[sweep]`, with `tail` appended, written to `dir/case.toml`.
fn black_case(dir: &Path, tail: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap();
    let head = &text[..text.find("[sweep]").unwrap()];
    let path = dir.join("case.toml");
    std::fs::write(&path, format!("{head}\n{tail}")).unwrap();
    path
}

fn refused(args: &[&str], dir: &Path, expected: &str) {
    common::assert_refused(&rubsim(args, dir), expected);
}

#[test]
fn invalid_transient_sweeps_are_refused_with_exit_2() {
    let dir = scratch("transient", "refused");
    let valid = "[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0\ndrive = \"constant\"\n\
        drive_torque_n_m = 1.0\ntrack_window_s = 10.0\n\n[sweep]\nmode = \"transient\"\n\
        spin_min_rad_per_s = 0.028\nspin_max_rad_per_s = 0.034\nrun_up_duration_s = 40.0\n\
        coast_down_duration_s = 40.0\n";
    let cases: [(&str, &str); 6] = [
        (
            "[sweep]\nmode = \"transient\"\nspin_min_rad_per_s = 0.028\nspin_max_rad_per_s = 0.034\nrun_up_duration_s = 40.0\ncoast_down_duration_s = 40.0\n",
            "sweep.mode = \"transient\": needs [spin] mode = \"free\"",
        ),
        (
            &valid.replace("track_window_s = 10.0\n", ""),
            "spin.track_window_s: a transient sweep labels its regimes in windows",
        ),
        (
            &valid.replace("run_up_duration_s = 40.0", "run_up_duration_s = 15.0"),
            "sweep.run_up_duration_s = 15: must be at least two track windows",
        ),
        (
            &valid.replace("mode = \"transient\"\n", "mode = \"transient\"\ndirections = \"down\"\n"),
            "sweep.run_up_duration_s: sweep.directions = \"down\" does not run this transient",
        ),
        (
            &valid.replace("track_window_s = 10.0\n", "track_window_s = 10.0\ndrive_end_time_s = 5.0\n"),
            "spin.drive_end_time_s: a transient sweep removes the drive itself",
        ),
        (
            &valid.replace("mode = \"transient\"\n", "record_window_s = 20.0\nmode = \"transient\"\n"),
            "sweep.record_window_s: belongs to mode = \"stepped\" or \"ramp\"",
        ),
    ];
    for (tail, expected) in cases {
        let config = black_case(&dir, tail);
        refused(
            &["sweep", config.to_str().unwrap(), "-o", "t.h5"],
            &dir,
            expected,
        );
    }
    // The transient keys in a stepped sweep.
    let config = black_case(
        &dir,
        "[sweep]\nspin_min_rad_per_s = 0.028\nspin_max_rad_per_s = 0.034\ncoast_down_duration_s = 40.0\n",
    );
    refused(
        &["sweep", config.to_str().unwrap(), "-o", "t.h5"],
        &dir,
        "sweep.coast_down_duration_s: belongs to mode = \"transient\"",
    );
    // Command-line flags that have no meaning for a transient sweep, and a bad map.
    let config = black_case(&dir, valid);
    let path = config.to_str().unwrap();
    refused(
        &["sweep", path, "-o", "t.h5", "--shard", "0/2"],
        &dir,
        "--shard: a transient sweep",
    );
    refused(
        &["sweep", path, "-o", "t.h5", "--stepped", "missing.h5"],
        &dir,
        "--stepped missing.h5:",
    );
    assert!(!dir.join("t.h5").exists(), "nothing is written");
    // `--stepped` with a stepped sweep.
    let stepped = black_case(
        &dir,
        "[sweep]\nspin_min_rad_per_s = 0.028\nspin_max_rad_per_s = 0.034\n",
    );
    refused(
        &[
            "sweep",
            stepped.to_str().unwrap(),
            "-o",
            "t.h5",
            "--stepped",
            "other.h5",
        ],
        &dir,
        "--stepped: only a transient sweep",
    );
}

/// black-case-a (μ = 0.3, `k_c` = 400, whirl window up to 0.0306 rad/s compliant) with a
/// free spin: a 1e7 kg m² flywheel, a constant drive of 216 N m against a bearing drag of
/// 3333 N m s/rad and the rub (≈ 16 N m rolling), so the run-up from 0.0285 rises at
/// ≈ 1e-5 rad/s² and the coast-down from 0.034 (drive removed) falls at ≈ 1.4e-5 rad/s².
const TRANSIENT: &str = "[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0e7\n\
    bearing_drag_n_m_s_per_rad = 3333.0\ndrive = \"constant\"\ndrive_torque_n_m = 216.0\n\
    track_window_s = 20.0\n\n[sweep]\nmode = \"transient\"\nspin_min_rad_per_s = 0.0285\n\
    spin_max_rad_per_s = 0.034\nrun_up_duration_s = 400.0\ncoast_down_duration_s = 400.0\n";

fn f(value: &serde_json::Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{value} is no number"))
}

#[test]
fn a_run_up_and_coast_down_report_their_jumps_beside_theory_and_a_stepped_sweep() {
    let dir = scratch("transient", "sweep");
    // The stepped sweep of the same model (5 speeds, the cut-down settling of the other
    // CLI tests) whose jumps are shown beside the transient's.
    let stepped = dir.join("stepped.toml");
    std::fs::write(
        &stepped,
        std::fs::read_to_string(black_case(&dir, "")).unwrap()
            + "[sweep]\nspin_min_rad_per_s = 0.026\nspin_max_rad_per_s = 0.034\nspin_steps = 5\n\
               settle_min_s = 20.0\nsettle_max_s = 40.0\ncheck_window_s = 10.0\n\
               record_window_s = 20.0\nspectrum_bins = 32\nspectrum_max_rad_per_s = 3.0\n\
               steady_prediction = false\n",
    )
    .unwrap();
    let map = json_run("sweep", &stepped, "stepped.h5", &["--quiet"], &dir);
    let config = black_case(&dir, TRANSIENT);
    let path = config.to_str().unwrap();
    let args = |output: &'static str, threads: &'static str| {
        vec![
            "sweep",
            path,
            "-o",
            output,
            "--json",
            "--quiet",
            "--threads",
            threads,
            "--stepped",
            "stepped.h5",
        ]
    };
    let summary = json(&rubsim(&args("t.h5", "2"), &dir));
    assert_eq!(summary["mode"], "transient");
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(
        (&runs[0]["name"], &runs[1]["name"]),
        (&"run-up".into(), &"coast-down".into())
    );
    assert_eq!(f(&runs[0]["start_spin_rad_per_s"]), 0.0285);
    assert_eq!(f(&runs[1]["start_spin_rad_per_s"]), 0.034);
    // Every change of state of the track is listed, at the mean of the two windows' mean
    // spins, with their difference as the uncertainty (exact: the same two numbers).
    for run in runs {
        let track = run["track"].as_array().unwrap();
        assert_eq!(track.len(), 20, "400 s in 20 s windows");
        let transitions = run["transitions"].as_array().unwrap();
        let mut listed = transitions.iter();
        for pair in track.windows(2) {
            if pair[0]["regime"] == pair[1]["regime"] {
                continue;
            }
            let t = listed.next().expect("a transition for every change");
            let (a, b) = (
                f(&pair[0]["mean_spin_rad_per_s"]),
                f(&pair[1]["mean_spin_rad_per_s"]),
            );
            assert_eq!(f(&t["time_s"]), f(&pair[0]["end_s"]));
            assert_eq!(f(&t["spin_rad_per_s"]), 0.5 * (a + b));
            assert_eq!(f(&t["spin_uncertainty_rad_per_s"]), (b - a).abs());
            assert_eq!(
                (&t["from"], &t["to"]),
                (&pair[0]["regime"], &pair[1]["regime"])
            );
        }
        assert!(listed.next().is_none());
        let energy = f(&run["energy"]["relative_residual"]);
        // rtol 1e-8 (black-case-a's default): 100 rtol, as the simulate tests allow.
        assert!(energy.abs() < 1e-6, "energy residual {energy}");
    }
    let first = |run: &serde_json::Value, kind: &str| {
        run["transitions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["kind"] == kind)
            .cloned()
            .unwrap_or_else(|| panic!("{} has no {kind}", run["name"]))
    };
    let up = first(&runs[0], "jump-up");
    let down = first(&runs[1], "jump-down");
    assert_eq!(f(&summary["jump_up_rad_per_s"]), f(&up["spin_rad_per_s"]));
    assert_eq!(
        f(&summary["jump_down_rad_per_s"]),
        f(&down["spin_rad_per_s"])
    );
    assert_eq!(
        f(&summary["hysteresis_rad_per_s"]),
        f(&up["spin_rad_per_s"]) - f(&down["spin_rad_per_s"])
    );
    assert_eq!(up["from"], "whirl");
    assert_eq!(down["to"], "whirl");
    // Physics: both jumps are at the compliant analytic upper whirl edge (physics.md §2.2,
    // the same contact spring), within what the transient can resolve: the window's
    // uncertainty plus the lag of an orbit that settles in τ = 1/(ζω) = 40 s (the
    // config's comment) while the spin moves at Ω̇, i.e. |Ω̇|τ ≈ 5e-4 rad/s, 1.6 % of the
    // edge (the rigid edge, 0.030234, is 1.2 % lower: the test tells the two apart only
    // with the lag bound, not inside it).
    let windows = summary["analytic_compliant_whirl_windows_rad_per_s"]
        .as_array()
        .unwrap();
    let edge = f(&windows[0][1][1]);
    assert!((edge - 0.0306).abs() < 1e-4, "compliant edge {edge}");
    for (jump, run) in [(&up, &runs[0]), (&down, &runs[1])] {
        let lag = f(&run["mean_acceleration_rad_per_s2"]).abs() * 40.0;
        let spin = f(&jump["spin_rad_per_s"]);
        let allowed = lag + f(&jump["spin_uncertainty_rad_per_s"]);
        assert!(
            (spin - edge).abs() < allowed,
            "{}: {spin} against the edge {edge} ± {allowed}",
            run["name"]
        );
    }
    // The stepped sweep's jumps, as that map reports them.
    let stepped_row = &map["grid"][0];
    assert_eq!(
        summary["stepped"]["jump_up_rad_per_s"],
        stepped_row["jump_up_rad_per_s"]
    );
    assert_eq!(
        summary["stepped"]["jump_down_rad_per_s"],
        stepped_row["jump_down_rad_per_s"]
    );
    // The file holds the same numbers with their units; the figures are beside it.
    let tree = read_tree(&dir.join("t.h5")).unwrap();
    let root = group(&tree, "transient");
    assert_eq!(
        floats(root, "jump_up"),
        (vec![f(&up["spin_rad_per_s"])], "rad/s".to_string())
    );
    assert_eq!(
        floats(root, "jump_down_uncertainty"),
        (
            vec![f(&down["spin_uncertainty_rad_per_s"])],
            "rad/s".to_string()
        )
    );
    let transitions = group(&tree, "transient/coast_down/transitions");
    let spins: Vec<f64> = runs[1]["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| f(&t["spin_rad_per_s"]))
        .collect();
    assert_eq!(floats(transitions, "spin"), (spins, "rad/s".to_string()));
    let (mean_spin, units) = floats(group(&tree, "transient/run_up"), "mean_spin");
    assert_eq!((mean_spin.len(), units.as_str()), (20, "rad/s"));
    let (precession, units) = floats(group(&tree, "transient/run_up/contact_0"), "precession");
    assert_eq!((precession.len(), units.as_str()), (20, "rad/s"));
    assert_eq!(
        floats(group(&tree, "transient/stepped"), "jump_up").0,
        vec![f(&stepped_row["jump_up_rad_per_s"])]
    );
    for figure in ["t-precession.png", "t-amplitude.png"] {
        assert!(dir.join(figure).is_file(), "{figure}");
    }
    // One thread instead of two: the same numbers.
    let mut single = json(&rubsim(&args("t1.h5", "1"), &dir));
    let mut both = summary.clone();
    for value in [&mut single, &mut both] {
        let object = value.as_object_mut().unwrap();
        object.remove("output");
        object.remove("figures");
    }
    assert_eq!(single, both);
}
