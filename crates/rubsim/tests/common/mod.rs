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

/// The repository's root folder.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The text of the default case, `configs/black-case-a.toml`.
pub fn black_case_a() -> String {
    std::fs::read_to_string(repo().join("configs/black-case-a.toml")).unwrap()
}

/// The path of the ROSS rotor file `name` in the repository's `tests/data/ross/`.
pub fn ross_file(name: &str) -> String {
    repo()
        .join("tests/data/ross")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// The arguments `import-ross ROTOR -o CONFIG --speed-rad-per-s 0`: the rotor imported
/// at rest.
pub fn import_ross_args<'a>(rotor: &'a str, config: &'a str) -> [&'a str; 6] {
    ["import-ross", rotor, "-o", config, "--speed-rad-per-s", "0"]
}

/// Runs `rubsim COMMAND case.toml -o out.h5` on `config` written as `case.toml` in a
/// fresh folder `scratch(group, name)`; asserts exit 2, that stderr holds `expected`,
/// and that no output file was written.
pub fn refused(group: &str, name: &str, command: &str, config: &str, expected: &str) {
    let dir = scratch(group, name);
    std::fs::write(dir.join("case.toml"), config).unwrap();
    let out = rubsim(&[command, "case.toml", "-o", "out.h5"], &dir);
    assert_refused(&out, expected);
    assert!(!dir.join("out.h5").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default case cut down to 5 speeds across the upper whirl edge and short
/// windows, with the given `[sweep.grid]` body, written to `dir/small.toml`.
pub fn small_config(dir: &Path, grid: &str) -> PathBuf {
    let base = black_case_a();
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

/// `rubsim COMMAND CONFIG -o OUTPUT --json --no-figure EXTRA…` in `dir`: the JSON
/// summary of a successful run (panics with its stderr otherwise).
pub fn json_run(
    command: &str,
    config: &Path,
    output: &str,
    extra: &[&str],
    dir: &Path,
) -> serde_json::Value {
    let config = config.to_str().expect("a UTF-8 config path");
    let mut args = vec![command, config, "-o", output, "--json", "--no-figure"];
    args.extend_from_slice(extra);
    json(&rubsim(&args, dir))
}

/// The arguments `sweep CONFIG -o OUTPUT --quiet --no-figure EXTRA…`.
pub fn sweep_args<'a>(config: &'a Path, output: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        config.to_str().expect("a UTF-8 config path"),
        "-o",
        output,
        "--quiet",
        "--no-figure",
    ];
    args.extend_from_slice(extra);
    args
}

/// `small_config(dir, grid)` and its sweep map `dir/map.h5` (one thread); the config.
pub fn small_map(dir: &Path, grid: &str) -> PathBuf {
    let config = small_config(dir, grid);
    let out = rubsim(&sweep_args(&config, "map.h5", &["--threads", "1"]), dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    config
}

/// Runs `rubsim args` in `dir` under a file-size limit of `limit_kib` KiB with SIGXFSZ
/// ignored, so that a write past the limit fails with EFBIG as a full disk fails with
/// ENOSPC.
pub fn rubsim_with_file_limit(args: &[&str], dir: &Path, limit_kib: u64) -> Output {
    let script = format!("trap '' XFSZ; ulimit -f {limit_kib}; exec \"$0\" \"$@\"");
    Command::new("bash")
        .args(["-c", &script, env!("CARGO_BIN_EXE_rubsim")])
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rubsim under bash")
}

/// Sends the signal `SIG<name>` to the process `pid` with `kill`.
pub fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// Asserts that a run exited 2 with `expected` in its stderr.
pub fn assert_refused(out: &Output, expected: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(expected),
        "expected `{expected}` in:\n{stderr}"
    );
}

/// A finished run's exit status, stdout and stderr, for assertion messages.
pub fn text(out: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The group at `path` (`a/b/c`) of an HDF5 tree read by `rub_io::tree::read_tree`.
pub fn group<'a>(tree: &'a rub_io::tree::TreeGroup, path: &str) -> &'a rub_io::tree::TreeGroup {
    path.split('/').fold(tree, |g, name| {
        &g.groups
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no group {name} in {path}"))
            .1
    })
}

/// The values and units of the float dataset `name` of `group`.
pub fn floats(group: &rub_io::tree::TreeGroup, name: &str) -> (Vec<f64>, String) {
    let dataset = group
        .datasets
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("no dataset {name}"));
    match &dataset.data {
        rub_io::tree::TreeData::Floats { values, .. } => (values.clone(), dataset.units.clone()),
        rub_io::tree::TreeData::Strings(_) => panic!("{name} holds strings"),
    }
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
