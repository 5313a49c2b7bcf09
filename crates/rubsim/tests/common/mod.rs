//! Helpers shared by the `rubsim` end-to-end tests: run the binary, a fresh scratch
//! folder, and the default case cut down to a small sweep map. Each test file uses a
//! subset of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `rubsim args` in `dir`.
pub fn rubsim(args: &[&str], dir: &Path) -> Output {
    rubsim_env(args, dir, &[])
}

/// Runs `rubsim args` in `dir` with extra environment variables.
pub fn rubsim_env(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_rubsim"));
    command.args(args).current_dir(dir);
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("run rubsim")
}

/// An empty folder of this test process: `<tmp>/rubsim-<group>-<name>-<pid>`.
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rubsim-{group}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default case cut down to 5 speeds across the upper whirl edge and short
/// windows, with the given `[sweep.grid]` body, written to `dir/small.toml`.
pub fn small_config(dir: &Path, grid: &str) -> PathBuf {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let head = &base[..base.find("[sweep]").expect("default case has [sweep]")];
    let text = format!(
        "{head}[sweep]\nspin_min_rad_per_s = 0.026\nspin_max_rad_per_s = 0.034\nspin_steps = 5\n\
         settle_min_s = 20.0\nsettle_max_s = 40.0\ncheck_window_s = 10.0\nrecord_window_s = 20.0\n\
         spectrum_bins = 32\nspectrum_max_rad_per_s = 3.0\n\n[sweep.grid]\n{grid}\n"
    );
    let path = dir.join("small.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The JSON a successful run printed on stdout (panics with its stderr otherwise).
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}
