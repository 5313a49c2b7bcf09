//! The progress bar of `rubsim simulate` on simulated time: drawn on stderr when it is a
//! terminal (a pseudo-terminal from util-linux `script`), hidden with `--quiet` and when
//! stderr is not a terminal; the numbers written do not depend on it.

use crate::common;

use std::process::Command;

use common::scratch;

/// black-case-a with a 60 s run analysed over its last 30 s (a second or so in debug).
fn short_case(dir: &std::path::Path) -> std::path::PathBuf {
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
    )
    .unwrap();
    let text = base
        .replace("duration_s = 600.0", "duration_s = 60.0")
        .replace("analysis_window_s = 240.0", "analysis_window_s = 30.0");
    assert_ne!(
        text, base,
        "black-case-a.toml changed its [simulate] durations"
    );
    let path = dir.join("short.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// What a run under a pseudo-terminal shows (stdout and stderr, as the terminal got them).
fn on_a_terminal(dir: &std::path::Path, args: &str) -> String {
    let bin = env!("CARGO_BIN_EXE_rubsim");
    let out = Command::new("script")
        .args(["-qec", &format!("{bin} {args}"), "/dev/null"])
        .current_dir(dir)
        .output()
        .expect("util-linux `script` runs (it gives the run a terminal)");
    assert!(out.status.success(), "{out:?}");
    String::from_utf8_lossy(&out.stdout).to_string()
}

#[test]
fn the_bar_is_drawn_on_a_terminal_and_hidden_otherwise() {
    let dir = scratch("simulate-progress", "bar");
    let case = short_case(&dir);
    let case = case.display();
    let shown = on_a_terminal(&dir, &format!("simulate {case} -o bar.h5 --no-figure"));
    assert!(
        shown.contains("ms simulated") && shown.contains("/60000"),
        "no bar on a terminal: {shown}"
    );
    let quiet = on_a_terminal(
        &dir,
        &format!("simulate {case} -o quiet.h5 --no-figure --quiet"),
    );
    assert!(
        !quiet.contains("ms simulated"),
        "--quiet drew the bar: {quiet}"
    );
    assert!(
        quiet.contains("system state"),
        "the table is still printed: {quiet}"
    );
    let piped = Command::new(env!("CARGO_BIN_EXE_rubsim"))
        .args([
            "simulate",
            &case.to_string(),
            "-o",
            "piped.h5",
            "--no-figure",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(piped.status.success());
    let stderr = String::from_utf8_lossy(&piped.stderr);
    assert!(!stderr.contains("ms simulated"), "bar on a pipe: {stderr}");
    // The bar changes no number: the three files hold the same history, byte for byte
    // (the HDF5 files differ only in their provenance's command line).
    let history = |name: &str| {
        let tree = rub_io::tree::read_tree(&dir.join(name)).unwrap();
        format!("{:?}", tree.groups)
    };
    assert_eq!(history("bar.h5"), history("piped.h5"));
    assert_eq!(history("quiet.h5"), history("piped.h5"));
}
