//! Figures under the maps' guarantees, for every command that draws (`modes`,
//! `regions`, `simulate`, a stepped and a transient `sweep`, `merge`, `branches`):
//! a kill in the middle of any output's write (`RUBSIM_FAULT=abort-before-rename:N`,
//! N = every output in turn) leaves the previous file under the final name and no
//! partial PNG, and the next run of any kind removes the dead process's temporary; a
//! full disk (`ulimit -f` with SIGXFSZ ignored: the PNG encoder's own `write` fails
//! with EFBIG, as with ENOSPC) leaves the previous figure and no temporary; an
//! existing figure is refused before any computation without `--force`, and a FIFO
//! under a figure's name is refused with it; SIGINT and SIGTERM while a figure is
//! being written (`RUBSIM_FAULT=pause-before-rename:N` holds it under its temporary
//! name until the handler asks for the write lock) stop with 130 / 143 and leave no
//! partial file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common;

use common::{signal, small_config, text};

const BIN: &str = env!("CARGO_BIN_EXE_rubsim");

/// One μ: two sweeps (up, down).
const ONE_MU: &str = "\"contacts[*].friction_coefficient\" = [0.3]";

/// A pid no process can have (Linux pids never exceed 2^22): its temporaries are stale.
const DEAD_PID: u32 = 4_194_305;

/// The free-spin run-up and coast-down of `transient_sweep.rs`, shortened to 60 s each
/// (the figures need records, not the whole whirl window).
const TRANSIENT: &str = "[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0e7\n\
    bearing_drag_n_m_s_per_rad = 3333.0\ndrive = \"constant\"\ndrive_torque_n_m = 216.0\n\
    track_window_s = 20.0\n\n[sweep]\nmode = \"transient\"\nspin_min_rad_per_s = 0.0285\n\
    spin_max_rad_per_s = 0.034\nrun_up_duration_s = 60.0\ncoast_down_duration_s = 60.0\n";

/// A command that draws figures, run in its own folder: `args` write `<stem>.h5` and
/// its figures `<stem>-….png` (or `<stem>.png`); `h5_writes` HDF5 outputs come before
/// the first figure.
struct Drawing {
    name: &'static str,
    dir: PathBuf,
    stem: &'static str,
    args: Vec<String>,
    h5_writes: usize,
}

impl Drawing {
    fn run(&self, extra: &[&str], env: &[(&str, &str)]) -> Output {
        self.spawn(extra, env).wait_with_output().unwrap()
    }

    fn spawn(&self, extra: &[&str], env: &[(&str, &str)]) -> std::process::Child {
        let mut command = Command::new(BIN);
        command
            .args(&self.args)
            .args(extra)
            .current_dir(&self.dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        for (key, value) in env {
            command.env(key, value);
        }
        command.spawn().unwrap()
    }

    /// The figures of this command in its folder, with their bytes.
    fn figures(&self) -> BTreeMap<String, Vec<u8>> {
        files(&self.dir)
            .into_iter()
            .filter(|(name, _)| {
                name.ends_with(".png")
                    && !name.starts_with('.')
                    && (name == &format!("{}.png", self.stem)
                        || name.starts_with(&format!("{}-", self.stem)))
            })
            .collect()
    }
}

/// Every file of `dir` with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// Temporary files (`.…partial-…`) in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|name| name.contains(".partial-"))
        .collect();
    names.sort();
    names
}

/// A whole PNG: the signature, then chunks ending with IEND and its CRC.
fn complete_png(bytes: &[u8]) -> bool {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    const IEND: &[u8] = b"\0\0\0\0IEND\xaeB\x60\x82";
    bytes.len() > SIGNATURE.len() + IEND.len()
        && bytes.starts_with(SIGNATURE)
        && bytes.ends_with(IEND)
}

/// A stepped sweep of two sweeps (one μ, up and down) over 3 speeds with short windows.
const SWEEP: &str = "[sweep]\nspin_min_rad_per_s = 0.026\nspin_max_rad_per_s = 0.034\n\
    spin_steps = 3\nsettle_min_s = 10.0\nsettle_max_s = 20.0\ncheck_window_s = 5.0\n\
    record_window_s = 10.0\nspectrum_bins = 32\nspectrum_max_rad_per_s = 3.0\n\
    steady_prediction = false\n\n[sweep.grid]\n\"contacts[*].friction_coefficient\" = [0.3]\n";

/// What a figure holds before the runs under test: any change to it is a write.
const PREVIOUS: &[u8] = b"the previous figure, not a PNG";

/// The seven drawing commands on cut-down cases, each in `root/<name>/`.
fn drawings(root: &Path) -> Vec<Drawing> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let black = std::fs::read_to_string(repo.join("configs/black-case-a.toml")).unwrap();
    let head = &black[..black.find("[sweep]").unwrap()];
    let folder = |name: &str| {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    };
    let args = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut out = Vec::new();
    for (name, stem, list, h5_writes) in [
        (
            "modes",
            "modes",
            &["modes", "small.toml", "-o", "modes.h5"][..],
            1,
        ),
        (
            "regions",
            "regions",
            &["regions", "small.toml", "-o", "regions.h5"][..],
            1,
        ),
        (
            "simulate",
            "sim",
            &["simulate", "sim.toml", "-o", "sim.h5"][..],
            1,
        ),
        (
            "sweep",
            "map",
            &[
                "sweep",
                "fast.toml",
                "-o",
                "map.h5",
                "--quiet",
                "--threads",
                "1",
            ][..],
            // The map as planned, then one append per sweep (up, down).
            3,
        ),
        (
            "transient",
            "tr",
            &[
                "sweep",
                "transient.toml",
                "-o",
                "tr.h5",
                "--quiet",
                "--threads",
                "1",
            ][..],
            1,
        ),
        (
            "merge",
            "merged",
            &["merge", "source.h5", "-o", "merged.h5"][..],
            1,
        ),
        (
            "branches",
            "br",
            &["branches", "small.toml", "-o", "br.h5"][..],
            1,
        ),
    ] {
        let dir = folder(name);
        let small = small_config(&dir, ONE_MU);
        std::fs::write(dir.join("fast.toml"), format!("{head}{SWEEP}")).unwrap();
        match name {
            // A coarse whirl grid: a file smaller than its figures (the full-disk case).
            "regions" => {
                let text = std::fs::read_to_string(&small).unwrap();
                std::fs::write(&small, format!("{text}\n[regions]\nwhirl_points = 201\n")).unwrap();
            }
            "simulate" => {
                let text = std::fs::read_to_string(&small)
                    .unwrap()
                    .replacen("duration_s = 600.0", "duration_s = 60.0", 1)
                    .replacen("analysis_window_s = 240.0", "analysis_window_s = 20.0", 1);
                std::fs::write(dir.join("sim.toml"), text).unwrap();
            }
            "transient" => {
                std::fs::write(dir.join("transient.toml"), format!("{head}\n{TRANSIENT}")).unwrap();
            }
            "merge" => {
                let out = Command::new(BIN)
                    .args([
                        "sweep",
                        "fast.toml",
                        "-o",
                        "source.h5",
                        "--quiet",
                        "--no-figure",
                        "--threads",
                        "1",
                    ])
                    .current_dir(&dir)
                    .output()
                    .unwrap();
                assert!(out.status.success(), "{}", text(&out));
            }
            _ => {}
        }
        out.push(Drawing {
            name,
            dir,
            stem,
            args: args(list),
            h5_writes,
        });
    }
    out
}

/// Every figure of the clean run replaced by [`PREVIOUS`].
fn replace_figures(drawing: &Drawing, clean: &BTreeMap<String, Vec<u8>>) {
    for name in clean.keys() {
        std::fs::write(drawing.dir.join(name), PREVIOUS).unwrap();
    }
}

#[test]
fn every_command_s_figures_survive_a_kill_mid_write_and_a_full_disk() {
    let root = common::scratch("figure-faults", "kill");
    for drawing in drawings(&root) {
        let what = drawing.name;
        // The clean run: the figures this command draws.
        let out = drawing.run(&[], &[]);
        assert!(out.status.success(), "{what}: {}", text(&out));
        let clean = drawing.figures();
        assert!(!clean.is_empty(), "{what}: no figure drawn");
        assert!(
            clean.values().all(|bytes| complete_png(bytes)),
            "{what}: {:?}",
            clean.keys()
        );
        let h5_size = std::fs::metadata(drawing.dir.join(format!("{}.h5", drawing.stem)))
            .unwrap()
            .len();
        replace_figures(&drawing, &clean);

        // Killed in the middle of the N-th output, N = every output in turn: the file under
        // that name is the previous one, the earlier outputs are whole, the temporary is
        // the killed process's own, and the next run removed the one before it.
        let mut n = 1;
        let mut first_figure = None;
        loop {
            assert!(
                n <= drawing.h5_writes + clean.len() + 1,
                "{what}: too many outputs"
            );
            let before = files(&drawing.dir);
            let fault = format!("abort-before-rename:{n}");
            let child = drawing.spawn(&["--force"], &[("RUBSIM_FAULT", fault.as_str())]);
            let pid = child.id();
            let out = child.wait_with_output().unwrap();
            if out.status.success() {
                break;
            }
            assert_eq!(out.status.code(), None, "{what}, {fault}: {}", text(&out));
            // The killed write's temporary (and, for an append of the map, the spare
            // generation it keeps), all of the killed process: the earlier run's are gone.
            let left = temporaries(&drawing.dir);
            assert!(
                left.iter().all(|t| t.contains(&format!(".partial-{pid}"))),
                "{what}, {fault}: the earlier run's temporary was not removed: {left:?}"
            );
            // An appended map keeps its previous generation as a spare between appends
            // (`.<name>.partial-<pid>.spare`, then `.<name>.partial-<pid>` while its
            // figures are drawn; docs/validation.md, map-file I/O).
            let spare = format!(".{}.h5.partial-{pid}", drawing.stem);
            let mut written: Vec<&String> =
                left.iter().filter(|t| !t.ends_with(".spare")).collect();
            if written.len() > 1 {
                written.retain(|t| **t != spare);
            }
            assert_eq!(written.len(), 1, "{what}, {fault}: {left:?}");
            let temporary = written[0];
            let target = temporary
                .strip_prefix('.')
                .and_then(|t| t.split_once(".partial-"))
                .map(|(target, _)| target.to_string())
                .unwrap();
            if target.ends_with(".png") {
                // (An HDF5 target is checked by `faults.rs`: a map killed between its
                // appends is the last complete generation, which `--resume` continues.)
                assert!(
                    files(&drawing.dir).get(&target) == before.get(&target),
                    "{what}, {fault}: {target} changed by the killed write"
                );
                first_figure.get_or_insert(n);
                assert!(clean.contains_key(&target), "{what}: {target}");
            }
            for (name, bytes) in drawing.figures() {
                assert!(
                    bytes == PREVIOUS || complete_png(&bytes),
                    "{what}, {fault}: {name} is neither the previous file nor a whole PNG"
                );
            }
            n += 1;
        }
        assert_eq!(
            first_figure,
            Some(drawing.h5_writes + 1),
            "{what}: the first figure is output {} (after the HDF5 writes)",
            drawing.h5_writes + 1
        );
        assert_eq!(
            n - 1,
            drawing.h5_writes + clean.len(),
            "{what}: outputs killed"
        );
        // The run that finished removed the last killed run's temporary and wrote every
        // figure whole, as the clean run did.
        assert!(temporaries(&drawing.dir).is_empty(), "{what}");
        assert_eq!(
            drawing.figures(),
            clean,
            "{what}: figures of the finished run"
        );

        // Temporaries of every kind a dead process can leave beside this output (the
        // map, its spare generation, a figure): the next run of this command removes
        // them, and keeps a live process's (this test's).
        let stale = [
            format!(".{}.h5.partial-{DEAD_PID}", drawing.stem),
            format!(".{}.h5.partial-{DEAD_PID}.spare", drawing.stem),
            format!(".{}-orbit.png.partial-{DEAD_PID}.png", drawing.stem),
            format!(".{}-campbell.png.partial-{DEAD_PID}.png", drawing.stem),
        ];
        let live = format!(".{}.h5.partial-{}", drawing.stem, std::process::id());
        for name in stale.iter().chain([&live]) {
            std::fs::write(drawing.dir.join(name), b"left by a kill").unwrap();
        }

        // A full disk: a file-size limit that holds the HDF5 file, not the largest
        // figure. The figure whose write fails keeps its previous bytes, no temporary
        // is left, exit 1 with the figure's error.
        replace_figures(&drawing, &clean);
        let largest = clean.values().map(Vec::len).max().unwrap() as u64;
        let limit_kib = h5_size / 1024 + 1;
        assert!(
            largest > limit_kib * 1024,
            "{what}: the largest figure ({largest} bytes) must exceed the HDF5 file \
             ({h5_size} bytes) for this test"
        );
        let mut args: Vec<&str> = drawing.args.iter().map(String::as_str).collect();
        args.push("--force");
        let out = common::rubsim_with_file_limit(&args, &drawing.dir, limit_kib);
        assert_eq!(out.status.code(), Some(1), "{what}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("figure"), "{what}: {stderr}");
        assert!(
            stderr.contains("File too large") || stderr.contains("os error 27"),
            "{what}: the write itself failed: {stderr}"
        );
        let left = temporaries(&drawing.dir);
        assert_eq!(
            left,
            vec![live.clone()],
            "{what}: only the live temporary is left"
        );
        let figures = drawing.figures();
        assert!(
            figures.values().any(|bytes| bytes == PREVIOUS),
            "{what}: some figure was not written"
        );
        for (name, bytes) in &figures {
            assert!(
                bytes == PREVIOUS || bytes == &clean[name],
                "{what}: {name} is neither the previous figure nor the whole new one"
            );
        }
        std::fs::remove_file(drawing.dir.join(&live)).unwrap();
    }
    std::fs::remove_dir_all(&root).unwrap();
}

/// One figure name of each command (a pattern of `figure_patterns`).
fn one_figure(drawing: &Drawing) -> String {
    let tail = match drawing.name {
        "modes" => "-campbell.png",
        "regions" => "-mu-map.png",
        "simulate" => "-orbit.png",
        "sweep" => "-regimes.png",
        "transient" => "-precession.png",
        "merge" => "-amplitude-g0.png",
        "branches" => ".png",
        other => panic!("{other}"),
    };
    format!("{}{tail}", drawing.stem)
}

#[test]
fn an_existing_figure_is_refused_before_any_computation_and_force_replaces_only_files() {
    let root = common::scratch("figure-faults", "exists");
    for drawing in drawings(&root) {
        let what = drawing.name;
        let figure = one_figure(&drawing);
        let path = drawing.dir.join(&figure);
        let h5 = drawing.dir.join(format!("{}.h5", drawing.stem));
        // Without the .h5 and without --force: exit 2 naming the figure, nothing written.
        std::fs::write(&path, PREVIOUS).unwrap();
        let out = drawing.run(&[], &[]);
        assert_eq!(out.status.code(), Some(2), "{what}: {}", text(&out));
        let expected = format!(
            "{figure} exists (a figure of {}.h5); pass --force to overwrite it, or --no-figure",
            drawing.stem
        );
        assert!(text(&out).contains(&expected), "{what}: {}", text(&out));
        assert_eq!(std::fs::read(&path).unwrap(), PREVIOUS, "{what}");
        assert!(!h5.exists(), "{what}: nothing is computed or written");
        assert!(temporaries(&drawing.dir).is_empty(), "{what}");
        // --force onto a FIFO under the figure's name: exit 2, the FIFO stays.
        std::fs::remove_file(&path).unwrap();
        let status = Command::new("mkfifo").arg(&path).status().unwrap();
        assert!(status.success());
        let out = drawing.run(&["--force"], &[]);
        assert_eq!(out.status.code(), Some(2), "{what}: {}", text(&out));
        assert!(
            text(&out).contains(&format!(
                "{figure}: not a regular file; --force replaces only regular files"
            )),
            "{what}: {}",
            text(&out)
        );
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&path)
            .unwrap()
            .file_type()
            .is_fifo());
        assert!(!h5.exists(), "{what}");
        std::fs::remove_file(&path).unwrap();
    }
    // The check comes before the computation: cases whose computation fails (a step
    // budget of 300 steps cannot reach the end of the run: exit 1) are refused for their
    // figure with exit 2 instead.
    let dir = root.join("simulate");
    let failing = std::fs::read_to_string(dir.join("sim.toml"))
        .unwrap()
        .replacen("[simulate]\n", "[simulate]\nmax_steps = 300\n", 1);
    std::fs::write(dir.join("fails.toml"), failing).unwrap();
    let run = |args: &[&str]| {
        Command::new(BIN)
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let out = run(&["simulate", "fails.toml", "-o", "fails.h5", "--no-figure"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(!dir.join("fails.h5").exists());
    std::fs::write(dir.join("fails-forces.png"), PREVIOUS).unwrap();
    let out = run(&["simulate", "fails.toml", "-o", "fails.h5"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("fails-forces.png exists"),
        "{}",
        text(&out)
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn sigint_and_sigterm_while_a_figure_is_written_stop_with_130_and_143() {
    let root = common::scratch("figure-faults", "signals");
    for drawing in drawings(&root) {
        let what = drawing.name;
        for (name, code) in [("INT", 130), ("TERM", 143)] {
            // The first figure held under its temporary name until the handler asks for
            // the write lock: the signal arrives in the middle of that figure's write.
            let fault = format!("pause-before-rename:{}", drawing.h5_writes + 1);
            let mut child = drawing.spawn(&["--force"], &[("RUBSIM_FAULT", fault.as_str())]);
            let pid = child.id();
            let held = format!(".png.partial-{pid}.png");
            let start = Instant::now();
            while !temporaries(&drawing.dir).iter().any(|t| t.ends_with(&held)) {
                assert!(
                    child.try_wait().unwrap().is_none(),
                    "{what}: ended before its first figure"
                );
                assert!(
                    start.elapsed() < Duration::from_secs(600),
                    "{what}: no figure in 600 s"
                );
                std::thread::sleep(Duration::from_millis(10));
            }
            signal(pid, name);
            let out = child.wait_with_output().unwrap();
            assert_eq!(
                out.status.code(),
                Some(code),
                "{what}, SIG{name}: {}",
                text(&out)
            );
            assert!(
                String::from_utf8_lossy(&out.stderr).contains(&format!("SIG{name} received")),
                "{what}: {}",
                text(&out)
            );
            assert!(
                temporaries(&drawing.dir).is_empty(),
                "{what}: {:?}",
                temporaries(&drawing.dir)
            );
            for (figure, bytes) in drawing.figures() {
                assert!(
                    complete_png(&bytes),
                    "{what}, SIG{name}: {figure} is not whole"
                );
            }
        }
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn import_ross_killed_mid_write_leaves_no_config_and_the_next_run_removes_its_temporary() {
    let dir = common::scratch("figure-faults", "ross");
    let rotor = common::ross_file("stepped-rotor.toml");
    let args = common::import_ross_args(&rotor, "case.toml");
    let spawn = |env: &[(&str, &str)]| {
        let mut command = Command::new(BIN);
        command
            .args(args)
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        for (key, value) in env {
            command.env(key, value);
        }
        command.spawn().unwrap()
    };
    let child = spawn(&[("RUBSIM_FAULT", "abort-before-rename:1")]);
    let pid = child.id();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), None, "{}", text(&out));
    assert!(
        !dir.join("case.toml").exists(),
        "no partial config under the name"
    );
    assert_eq!(
        temporaries(&dir),
        vec![format!(".case.toml.partial-{pid}.toml")]
    );
    let out = spawn(&[]).wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out));
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    assert!(std::fs::read_to_string(dir.join("case.toml"))
        .unwrap()
        .contains(rub_config::ross::TEMPLATE_BEGIN));
    std::fs::remove_dir_all(&dir).unwrap();
}
