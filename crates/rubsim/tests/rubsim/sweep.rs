//! End-to-end tests of `rubsim sweep` and `rubsim merge` on a small black-case-a map:
//! thread-count determinism, kill-and-resume equivalence, shard-and-merge
//! equivalence, a failing sweep recorded while the map continues, and bad grids.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rub_io::sweep::{read_map, MapContent};

use crate::common;
use common::{rubsim, small_config};

fn scratch(name: &str) -> PathBuf {
    common::scratch("sweep", name)
}

/// Bit-for-bit equality of two record lists (NaN phases included).
fn same(a: &[rub_io::sweep::SweepRecord], b: &[rub_io::sweep::SweepRecord]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same_numbers(y))
}

const MU_GRID: &str = "\"contacts[*].friction_coefficient\" = [0.25, 0.3, 0.35]";
const LONG_GRID: &str = "\"contacts[*].friction_coefficient\" = [0.2, 0.25, 0.3, 0.35, 0.4]";

fn run_map(dir: &Path, config: &Path, output: &str, extra: &[&str]) -> MapContent {
    let out = rubsim(&common::sweep_args(config, output, extra), dir);
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    read_map(&dir.join(output)).unwrap()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let config = small_config(&dir, MU_GRID);
    let one = run_map(&dir, &config, "one.h5", &["--threads", "1"]);
    let two = run_map(&dir, &config, "two.h5", &["--threads", "2"]);
    assert_eq!(one.records.len(), 6);
    // Bit for bit: every stored number, and the header; only the command line differs.
    assert!(same(&one.records, &two.records));
    assert_eq!(one.header, two.header);
    // The whirl edge moves up with μ (physics.md §2.1: W_1 grows with μ).
    let python = std::env::var("RUBSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let check = Command::new(&python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check_h5_units.py"))
        .arg(dir.join("two.h5"))
        .arg("sweep")
        .output()
        .expect("python3 with h5py (scripts/setup.sh installs it)");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let rows = rub_io::sweep::jump_rows(&one.records);
    assert!(
        rows.windows(2).all(|w| w[0].jump_up <= w[1].jump_up),
        "{rows:?}"
    );
}

#[test]
fn a_killed_map_resumes_to_the_same_numbers() {
    let dir = scratch("resume");
    let config = small_config(&dir, LONG_GRID);
    let reference = run_map(&dir, &config, "reference.h5", &["--threads", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rubsim"))
        .args([
            "sweep",
            config.to_str().unwrap(),
            "-o",
            "killed.h5",
            "--quiet",
            "--no-figure",
            "--threads",
            "1",
        ])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until at least two sweeps are persisted, then kill -9.
    let start = Instant::now();
    loop {
        if let Ok(content) = read_map(&dir.join("killed.h5")) {
            if content.records.len() >= 2 {
                break;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no sweep persisted in 120 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    let _ = child.wait();
    // The file under the real name is valid and holds only whole sweeps.
    let partial = read_map(&dir.join("killed.h5")).unwrap();
    // Killed part-way: some, not all, of the 10 sweeps are in the file.
    assert!(
        !partial.records.is_empty() && partial.records.len() < 10,
        "{}",
        partial.records.len()
    );
    for record in &partial.records {
        let twin = reference
            .records
            .iter()
            .find(|r| r.job_id == record.job_id)
            .unwrap();
        assert!(record.same_numbers(twin), "job {}", record.job_id);
    }
    let resumed = run_map(&dir, &config, "killed.h5", &["--resume", "--threads", "2"]);
    assert!(same(&resumed.records, &reference.records));
}

#[test]
fn shards_merge_to_the_unsharded_map() {
    let dir = scratch("shards");
    let config = small_config(&dir, MU_GRID);
    let whole = run_map(&dir, &config, "whole.h5", &[]);
    let first = run_map(&dir, &config, "s0.h5", &["--shard", "0/2"]);
    let second = run_map(&dir, &config, "s1.h5", &["--shard", "1/2"]);
    assert_eq!(first.records.len() + second.records.len(), 6);
    assert!(first.records.iter().all(|r| r.job_id % 2 == 0));
    let out = rubsim(
        &["merge", "s0.h5", "s1.h5", "-o", "merged.h5", "--no-figure"],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let merged = read_map(&dir.join("merged.h5")).unwrap();
    assert!(same(&merged.records, &whole.records));
    assert_eq!(merged.header, whole.header);
    // Merging files of different configs is refused.
    let other = small_config(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    run_map(&dir, &other, "other.h5", &[]);
    let out = rubsim(
        &["merge", "s0.h5", "other.h5", "-o", "bad.h5", "--no-figure"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("different config"));
}

#[test]
fn a_failing_sweep_is_recorded_and_the_map_continues() {
    let dir = scratch("failure");
    // A 300-step budget cannot settle a speed; 2e7 can.
    let config = small_config(&dir, "\"simulate.max_steps\" = [300.0, 2.0e7]");
    let out = rubsim(
        &[
            "sweep",
            config.to_str().unwrap(),
            "-o",
            "f.h5",
            "--quiet",
            "--no-figure",
        ],
        &dir,
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "failures are reported by the exit code"
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("2 of 4 sweeps failed"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let content = read_map(&dir.join("f.h5")).unwrap();
    assert_eq!(content.records.len(), 4);
    for record in &content.records {
        if record.grid_idx == 0 {
            let (_, message) = record.failure.as_ref().expect("budget of 300 fails");
            assert!(message.contains("300"), "{message}");
        } else {
            assert!(record.failure.is_none());
            assert_eq!(record.spin.len(), 5);
        }
    }
}

#[test]
fn bad_grids_and_settings_are_refused_with_their_key() {
    let dir = scratch("bad");
    for (grid, expected) in [
        (
            "\"contacts[*].friction_coefficient\" = []",
            "sweep.grid.\"contacts[*].friction_coefficient\": an axis needs at least one value",
        ),
        (
            "\"rotor.no_such_body.mass_kg\" = [1.0]",
            "`no_such_body` is not in the config",
        ),
        (
            "\"contacts[*].friction_coefficient\" = [0.3, -0.1]",
            "contacts[0].friction_coefficient = -0.1: must be >= 0",
        ),
        (
            "\"contacts[7].clearance_m\" = [1.0]",
            "`contacts` has no table at index 7 (1 entries)",
        ),
        (
            "\"contacts[*].friction_coefficient\" = [nan]",
            "sweep.grid.\"contacts[*].friction_coefficient\"[0] = NaN: must be finite",
        ),
    ] {
        let config = small_config(&dir, grid);
        let out = rubsim(
            &["sweep", config.to_str().unwrap(), "-o", "x.h5", "--quiet"],
            &dir,
        );
        assert_eq!(out.status.code(), Some(2), "{grid}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{grid}: {stderr}");
        assert!(!dir.join("x.h5").exists(), "{grid}: nothing written");
    }
    let config = small_config(&dir, MU_GRID);
    for (args, expected) in [
        (vec!["--threads", "0"], "--threads 0: must be >= 1"),
        (
            vec!["--shard", "2/2"],
            "--shard 2/2: must be i/N with 0 <= i < N",
        ),
    ] {
        let mut all = vec!["sweep", config.to_str().unwrap(), "-o", "x.h5", "--quiet"];
        all.extend(args.iter());
        let out = rubsim(&all, &dir);
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(expected));
    }
    let text = std::fs::read_to_string(&config)
        .unwrap()
        .replace("settle_min_s = 20.0", "settle_min_s = 90.0");
    std::fs::write(&config, text).unwrap();
    let out = rubsim(
        &["sweep", config.to_str().unwrap(), "-o", "x.h5", "--quiet"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("sweep.settle_min_s = 90: must be <= settle_max_s (40)"));
}

#[test]
fn the_compliant_window_of_the_sweep_summary_is_the_one_rubsim_regions_gives() {
    // black-case-a's contact law is linear with k_c = 400: the sweep summary shows the
    // compliant analytic window beside the rigid one; `rubsim regions` with
    // `[regions] contact_stiffness_n_per_m = 400` solves the same problem (same kernel,
    // refined band edges) on its own precession grid, so the edges agree to the
    // refinement's tolerance, far inside 1e-9.
    let dir = scratch("compliant");
    let config = small_config(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    let sweep = common::json_run("sweep", &config, "map.h5", &["--quiet"], &dir);
    let grid = &sweep["grid"][0];
    assert_eq!(grid["analytic_contact_stiffness_n_per_m"], 400.0);
    let window = |value: &serde_json::Value| -> [f64; 2] {
        [value[1][0].as_f64().unwrap(), value[1][1].as_f64().unwrap()]
    };
    let compliant = window(&grid["analytic_compliant_whirl_windows_rad_per_s"][0]);
    let rigid = window(&grid["analytic_whirl_windows_rad_per_s"][0]);
    // δ/C is reported at every speed (mean penetration of a contact in contact is > 0).
    let speeds = grid["speeds"].as_array().unwrap();
    assert!(speeds.len() >= 10, "{} speeds", speeds.len());
    assert!(speeds
        .iter()
        .all(|s| s["penetration_to_clearance"][0].as_f64().is_some()));

    let regions_config = dir.join("regions.toml");
    let text = std::fs::read_to_string(&config).unwrap();
    std::fs::write(
        &regions_config,
        format!("{text}\n[regions]\ncontact_stiffness_n_per_m = 400.0\n"),
    )
    .unwrap();
    let regions = common::json_run("regions", &regions_config, "regions.h5", &[], &dir);
    let band = &regions["whirl_bands"][0];
    let expected = [
        band["spin_min_rad_per_s"].as_f64().unwrap(),
        band["spin_max_rad_per_s"].as_f64().unwrap(),
    ];
    for (got, want) in compliant.iter().zip(expected) {
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "sweep {compliant:?} vs regions {expected:?}"
        );
    }
    // And it is not the rigid window: compliance moves the top edge up by 1.2 % (both
    // windows as rub-analytic's reference problems quote them; 1e-5 is above their rounding).
    let compliant_high = rub_analytic::reference::BLACK_CASE_A_COMPLIANT_SPIN_WINDOW.1;
    let rigid_high = rub_analytic::reference::BLACK_CASE_A_SPIN_WINDOW.1;
    assert!(
        (compliant[1] - compliant_high).abs() < 1e-5,
        "{compliant:?}"
    );
    assert!((rigid[1] - rigid_high).abs() < 1e-5, "{rigid:?}");
}
