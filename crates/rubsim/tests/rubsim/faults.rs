//! Faults that must lose nothing: the process killed right after each
//! rename of the map, whole or appended (`RUBSIM_FAULT=abort-after-rename:N`), a full disk (a real write
//! failure: `ulimit -f` with SIGXFSZ ignored, so `write` fails with EFBIG like ENOSPC),
//! a failed write before the rename, SIGINT/SIGTERM, stale temporary files, retrying
//! failed sweeps and merges with missing or duplicated shards.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rub_io::sweep::read_map;

use crate::common;

const BIN: &str = env!("CARGO_BIN_EXE_rubsim");
use common::{rubsim_env, rubsim_with_file_limit, signal, small_config, text};

fn scratch(name: &str) -> PathBuf {
    common::scratch("faults", name)
}

/// One μ: two sweeps (up, down).
const ONE_MU: &str = "\"contacts[*].friction_coefficient\" = [0.3]";
/// Three μ: six sweeps.
const THREE_MU: &str = "\"contacts[*].friction_coefficient\" = [0.25, 0.3, 0.35]";

/// Temporary files (`.…partial-…`) left in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|name| name.contains(".partial-"))
        .collect()
}

fn sweep_args<'a>(config: &'a Path, output: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = common::sweep_args(config, output, &["--threads", "1"]);
    args.extend_from_slice(extra);
    args
}

#[test]
fn a_kill_right_after_any_rename_leaves_a_valid_map_that_resumes() {
    let dir = scratch("abort");
    let config = small_config(&dir, ONE_MU);
    // Write 1 is the empty map, writes 2 and 3 append the two sweeps. Before the fix
    // HDF5 closed the groups (object headers, superblock) after the rename, so a kill
    // there left a truncated file under the final name.
    for n in 1..=3usize {
        let output = format!("abort{n}.h5");
        let fault = format!("abort-after-rename:{n}");
        let out = rubsim_env(
            &sweep_args(&config, &output, &[]),
            &dir,
            &[("RUBSIM_FAULT", fault.as_str())],
        );
        assert_eq!(out.status.code(), None, "killed by SIGABRT: {}", text(&out));
        let map =
            read_map(&dir.join(&output)).unwrap_or_else(|e| panic!("kill after rename {n}: {e}"));
        assert_eq!(map.records.len(), n - 1, "write {n}");
        // An append keeps the previous generation as its spare (docs/output.md): a kill
        // right after the rename leaves that spare, and nothing else, until the next run
        // on the output removes it as a dead process's temporary file.
        let left = temporaries(&dir);
        let spare_prefix = format!(".{output}.partial-");
        assert!(
            left.iter()
                .all(|name| name.starts_with(&spare_prefix) && name.ends_with(".spare"))
                && left.len() == usize::from(n > 1),
            "write {n}: {left:?}"
        );
        let out = rubsim_env(&sweep_args(&config, &output, &["--resume"]), &dir, &[]);
        assert!(out.status.success(), "{}", text(&out));
        assert_eq!(read_map(&dir.join(&output)).unwrap().records.len(), 2);
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
    // The same for merge: killed right after renaming the merged map.
    let out = rubsim_env(
        &[
            "merge",
            "abort3.h5",
            "-o",
            "merged.h5",
            "--no-figure",
            "--force",
        ],
        &dir,
        &[("RUBSIM_FAULT", "abort-after-rename:1")],
    );
    assert_eq!(out.status.code(), None, "{}", text(&out));
    let merged = read_map(&dir.join("merged.h5")).expect("merged map valid after a kill");
    assert_eq!(merged.records.len(), 2);
}

#[test]
fn a_full_disk_stops_the_map_at_once_and_keeps_the_last_complete_file() {
    let dir = scratch("full");
    let config = small_config(&dir, THREE_MU);
    // The size of a map holding one sweep: killed right after its rename (write 2).
    let out = rubsim_env(
        &sweep_args(&config, "one.h5", &[]),
        &dir,
        &[("RUBSIM_FAULT", "abort-after-rename:2")],
    );
    assert_eq!(out.status.code(), None, "{}", text(&out));
    let one_sweep = std::fs::metadata(dir.join("one.h5")).unwrap().len();
    // A file-size limit that holds one sweep but not two: the third write fails in
    // HDF5's own write (EFBIG, as a full disk gives ENOSPC).
    let limit_kib = one_sweep / 1024 + 1;
    let out = rubsim_with_file_limit(&sweep_args(&config, "full.h5", &[]), &dir, limit_kib);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no further sweep was started") && stderr.contains("1 sweeps"),
        "{stderr}"
    );
    let map = read_map(&dir.join("full.h5")).expect("the last complete map is in place");
    assert_eq!(map.records.len(), 1);
    // (The probe killed above left its spare `.one.h5.partial-<pid>.spare`; only the
    // files of `full.h5` are this run's.)
    let full_temporaries = || -> Vec<String> {
        temporaries(&dir)
            .into_iter()
            .filter(|name| name.starts_with(".full.h5"))
            .collect()
    };
    assert!(full_temporaries().is_empty(), "{:?}", full_temporaries());
    // With one thread, the failed write stops the map: at most the failed sweep and the
    // one running beside it ran, not all six (before: all ran, exit 0, corrupt file).
    assert!(
        !stderr.contains("6 sweeps"),
        "the error must not wait for the whole map: {stderr}"
    );
    // A failure injected just before a rename: the temporary file goes, the previous
    // file stays, the error names the cause.
    let before = std::fs::read(dir.join("full.h5")).unwrap();
    let out = rubsim_env(
        &sweep_args(&config, "full.h5", &["--resume"]),
        &dir,
        &[("RUBSIM_FAULT", "fail-before-rename:1")],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        text(&out).contains("No space left on device"),
        "{}",
        text(&out)
    );
    assert_eq!(std::fs::read(dir.join("full.h5")).unwrap(), before);
    assert!(full_temporaries().is_empty(), "{:?}", full_temporaries());
}

#[test]
fn a_figure_that_cannot_be_written_leaves_the_previous_figure() {
    let dir = scratch("figure");
    let config = small_config(&dir, ONE_MU);
    let out = rubsim_env(
        &[
            "sweep",
            config.to_str().unwrap(),
            "-o",
            "f.h5",
            "--quiet",
            "--threads",
            "1",
        ],
        &dir,
        &[],
    );
    assert!(out.status.success(), "{}", text(&out));
    let figure = dir.join("f-precession-g0.png");
    let previous = std::fs::read(&figure).unwrap();
    let map_size = std::fs::metadata(dir.join("f.h5")).unwrap().len();
    assert!(
        previous.len() as u64 > map_size + 4096,
        "the figure must be larger than the map for this test"
    );
    // Room for the map, not for the figure.
    let limit_kib = map_size / 1024 + 2;
    let config = config.to_str().unwrap();
    let args = [
        "sweep",
        config,
        "-o",
        "f.h5",
        "--quiet",
        "--force",
        "--threads",
        "1",
    ];
    let out = rubsim_with_file_limit(&args, &dir, limit_kib);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("figure error"), "{}", text(&out));
    assert_eq!(
        std::fs::read(&figure).unwrap(),
        previous,
        "no truncated PNG under the final name"
    );
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

#[test]
fn sigint_and_sigterm_keep_finished_sweeps_and_say_how_to_resume() {
    let dir = scratch("signals");
    let config = small_config(&dir, THREE_MU);
    for (name, code, twice) in [("INT", 130, false), ("TERM", 143, true)] {
        let output = format!("{}.h5", name.to_lowercase());
        let child = Command::new(BIN)
            .args(sweep_args(&config, &output, &[]))
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while read_map(&dir.join(&output)).map_or(true, |m| m.records.is_empty()) {
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "no sweep in 120 s"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        signal(child.id(), name);
        if twice {
            std::thread::sleep(Duration::from_millis(200));
            signal(child.id(), name);
        }
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(code), "{}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(&format!("SIG{name} received"))
                && stderr.contains(&format!("-o {output} --resume")),
            "{stderr}"
        );
        let kept = read_map(&dir.join(&output)).expect("valid map after the signal");
        assert!(!kept.records.is_empty() && kept.records.len() < 6);
        let left: Vec<String> = temporaries(&dir)
            .into_iter()
            .filter(|t| t.starts_with(&format!(".{output}")))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
    // A stale temporary file of a dead process (pids never exceed 2^22 on Linux) and
    // one of a live process (this test): --resume removes the first only.
    let stale = dir.join(".int.h5.partial-4194305");
    let live = dir.join(format!(".int.h5.partial-{}", std::process::id()));
    std::fs::write(&stale, b"left by kill -9").unwrap();
    std::fs::write(&live, b"being written").unwrap();
    let out = rubsim_env(&sweep_args(&config, "int.h5", &["--resume"]), &dir, &[]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("partial-4194305"));
    assert!(
        !stale.exists(),
        "stale temporary file of a dead process removed"
    );
    assert!(live.exists(), "a live process's temporary file is kept");
    assert_eq!(read_map(&dir.join("int.h5")).unwrap().records.len(), 6);
}

#[test]
fn retry_failed_runs_the_failed_sweeps_again_and_resume_alone_does_not() {
    let dir = scratch("retry");
    // A 300-step budget cannot settle a speed: both sweeps of that point fail.
    let config = small_config(&dir, "\"simulate.max_steps\" = [300.0]");
    let out = rubsim_env(&sweep_args(&config, "r.h5", &[]), &dir, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert_eq!(read_map(&dir.join("r.h5")).unwrap().records.len(), 2);
    // Write 1 of a resume is the loaded map; a second write means a sweep ran again.
    let probe = [("RUBSIM_FAULT", "abort-after-rename:2")];
    let out = rubsim_env(&sweep_args(&config, "r.h5", &["--resume"]), &dir, &probe);
    assert_eq!(
        out.status.code(),
        Some(1),
        "no sweep re-run: {}",
        text(&out)
    );
    assert!(text(&out).contains("pass --retry-failed"), "{}", text(&out));
    let out = rubsim_env(
        &sweep_args(&config, "r.h5", &["--resume", "--retry-failed"]),
        &dir,
        &probe,
    );
    assert_eq!(
        out.status.code(),
        None,
        "a failed sweep re-ran: {}",
        text(&out)
    );
    assert!(
        text(&out).contains("running the 2 failed sweeps again (jobs 0, 1)"),
        "{}",
        text(&out)
    );
    // Without the probe it completes, each failure recorded once.
    let out = rubsim_env(
        &sweep_args(&config, "r.h5", &["--resume", "--retry-failed"]),
        &dir,
        &[],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let map = read_map(&dir.join("r.h5")).unwrap();
    assert_eq!(map.records.len(), 2);
    assert!(map.records.iter().all(|r| r.failure.is_some()));
}

#[test]
fn merge_refuses_missing_shards_and_names_duplicated_ones() {
    let dir = scratch("merge");
    let config = small_config(&dir, ONE_MU);
    for shard in ["0/2", "1/2"] {
        let output = format!("s{}.h5", &shard[..1]);
        let out = rubsim_env(
            &sweep_args(&config, &output, &["--shard", shard]),
            &dir,
            &[],
        );
        assert!(out.status.success(), "{}", text(&out));
    }
    let merge = |inputs: &[&str], extra: &[&str]| {
        let mut args = vec!["merge"];
        args.extend_from_slice(inputs);
        args.extend_from_slice(&["-o", "m.h5", "--no-figure", "--force"]);
        args.extend_from_slice(extra);
        rubsim_env(&args, &dir, &[])
    };
    let out = merge(&["s0.h5"], &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("1 of 2 jobs of the map are in none of the inputs (jobs 1)"),
        "{}",
        text(&out)
    );
    assert!(!dir.join("m.h5").exists(), "nothing written");
    let out = merge(&["s0.h5"], &["--allow-partial"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("MISSING 1 of 2 jobs"), "{}", text(&out));
    let file = read_map(&dir.join("m.h5")).unwrap();
    assert_eq!(file.header.shard, "partial merge");
    assert_eq!(
        rub_io::sweep::missing_jobs(&file.header, &file.records),
        vec![1]
    );
    // The partial merge is resumable: --resume runs the missing job into it.
    std::fs::copy(dir.join("m.h5"), dir.join("partial.h5")).unwrap();
    let out = rubsim_env(&sweep_args(&config, "partial.h5", &["--resume"]), &dir, &[]);
    assert!(out.status.success(), "{}", text(&out));
    let resumed = read_map(&dir.join("partial.h5")).unwrap();
    assert_eq!(resumed.records.len(), 2);
    assert_eq!(resumed.header.shard, "");
    let out = merge(&["s0.h5", "s1.h5", "s0.h5"], &[]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        text(&out).contains("s0.h5 and s0.h5 both hold job 0 (identical numbers; kept once)"),
        "{}",
        text(&out)
    );
    assert_eq!(read_map(&dir.join("m.h5")).unwrap().records.len(), 2);
}

#[test]
fn an_output_that_is_a_directory_or_in_no_directory_is_refused_before_any_work() {
    let dir = scratch("outpath");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml");
    for (output, expected) in [
        (".", "output .: is a directory"),
        ("no/such/dir/x.h5", "directory no/such/dir does not exist"),
    ] {
        for command in ["modes", "simulate", "sweep"] {
            let out = rubsim_env(
                &[
                    command,
                    config.to_str().unwrap(),
                    "-o",
                    output,
                    "--no-figure",
                ],
                &dir,
                &[],
            );
            assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out));
            assert!(text(&out).contains(expected), "{command}: {}", text(&out));
        }
    }
    let out = rubsim_env(&["merge", "a.h5", "-o", "."], &dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    // A case name that would leave rubsim-out/ is refused at load, exit 2.
    let escaping = std::fs::read_to_string(&config)
        .unwrap()
        .replace("name = \"black-case-a\"", "name = \"../../escaped\"");
    std::fs::write(dir.join("escape.toml"), escaping).unwrap();
    let out = rubsim_env(&["modes", "escape.toml", "--no-figure"], &dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(!dir.join("../../escaped-modes.h5").exists());
    assert!(!dir.join("../escaped-modes.h5").exists());
}
