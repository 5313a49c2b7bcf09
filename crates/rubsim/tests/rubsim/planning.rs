//! A signal while a sweep map is being planned (every grid point's model built and
//! validated before the map is written): SIGINT and SIGTERM stop the planning with
//! 130 and 143 (a second signal too), no map and no temporary is left, and the message
//! says that no map was written, naming no map to resume.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::common;

use common::scratch;

/// The default case cut to a short sweep, with a friction axis of the largest grid
/// rubsim accepts: planning it takes minutes, so a signal a few seconds in finds it
/// planning.
fn largest_grid_config(dir: &Path) -> std::path::PathBuf {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let head = &base[..base.find("[sweep]").expect("default case has [sweep]")];
    let n = rub_sweep::MAX_GRID_POINTS;
    let values: Vec<String> = (0..n)
        .map(|idx| format!("{:.8}", 0.2 + 0.2 * idx as f64 / n as f64))
        .collect();
    let text = format!(
        "{head}[sweep]\nsteady_prediction = false\nspin_min_rad_per_s = 0.026\n\
         spin_max_rad_per_s = 0.034\nspin_steps = 5\nsettle_min_s = 20.0\nsettle_max_s = 40.0\n\
         check_window_s = 10.0\nrecord_window_s = 20.0\nspectrum_bins = 32\n\
         spectrum_max_rad_per_s = 3.0\n\n[sweep.grid]\n\
         \"contacts[*].friction_coefficient\" = [{}]\n",
        values.join(", ")
    );
    let path = dir.join("largest.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn sigint_and_sigterm_during_planning_stop_with_no_map_and_name_none() {
    let dir = scratch("planning", "signals");
    let config = largest_grid_config(&dir);
    // SIGTERM is sent twice: the second abandons the run wherever the first left it
    // (still planning, or already stopping), and names no map either way.
    for (name, code, twice) in [("INT", 130, false), ("TERM", 143, true)] {
        let output = format!("{}.h5", name.to_lowercase());
        let mut child = Command::new(env!("CARGO_BIN_EXE_rubsim"))
            .args(["sweep", config.to_str().unwrap(), "-o", &output])
            .args(["--quiet", "--no-figure", "--threads", "1"])
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Loading takes well under a second; planning 1e5 points, minutes.
        std::thread::sleep(Duration::from_secs(3));
        assert!(
            child.try_wait().unwrap().is_none(),
            "planning ended within 3 s"
        );
        for _ in 0..if twice { 2 } else { 1 } {
            // The second kill may find the process gone: its status is not checked.
            let _ = Command::new("kill")
                .args([&format!("-{name}"), &child.id().to_string()])
                .status();
        }
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{stderr}");
        assert!(
            stderr.contains(&format!("SIG{name} received: stopped"))
                && stderr.contains("no map was written"),
            "{stderr}"
        );
        // No map to resume is named: neither the resume command nor the output file
        // (which does not exist).
        assert!(
            !stderr.contains("--resume") && !stderr.contains(&output),
            "{stderr}"
        );
        let left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|file| file != "largest.toml")
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
