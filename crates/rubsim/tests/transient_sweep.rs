//! `rubsim sweep` with `[sweep] mode = "transient"` (physics.md §6, docs/config.md): a
//! free-spin run-up and coast-down of black-case-a through its whirl window, end to end
//! (summary, `--json`, `/transient` in the file, figures, `--stepped`), and the invalid
//! combinations refused with exit 2, the key path and the rule.

mod common;

use common::{rubsim, scratch};
use rub_io::tree::{read_tree, TreeData, TreeGroup};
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

fn group<'a>(tree: &'a TreeGroup, path: &str) -> &'a TreeGroup {
    path.split('/').fold(tree, |g, name| {
        &g.groups
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no group {name}"))
            .1
    })
}

fn floats(group: &TreeGroup, name: &str) -> (Vec<f64>, String) {
    let dataset = group
        .datasets
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no dataset {name}"));
    match &dataset.data {
        TreeData::Floats { values, .. } => (values.clone(), dataset.units.clone()),
        TreeData::Strings(_) => panic!("{name} holds strings"),
    }
}

fn refused(args: &[&str], dir: &Path, expected: &str) {
    let out = rubsim(args, dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(expected), "{stderr}");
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
