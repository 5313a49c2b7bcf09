//! Sizes that would have aborted the process on an allocation (exit 134) are refused
//! with exit 2, the key and the limit, before anything is built: a shaft of 1e5
//! elements, a ROSS file of 10 001 elements (docs/config.md, "Limits"; the limits
//! themselves are `crates/rub-config/src/limits.rs`).

use std::path::Path;

use crate::common;

use common::{rubsim, scratch, text};

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn a_shaft_of_100000_elements_is_refused_with_its_key_by_every_command() {
    let dir = scratch("bounded", "shaft");
    let flexible =
        std::fs::read_to_string(repo().join("configs/flexible-rotor-casing.toml")).unwrap();
    assert!(flexible.contains("elements = 12"));
    std::fs::write(
        dir.join("huge.toml"),
        flexible.replacen("elements = 12", "elements = 100000", 1),
    )
    .unwrap();
    for command in ["modes", "regions", "simulate", "sweep", "branches"] {
        let out = rubsim(&[command, "huge.toml", "-o", "out.h5", "--no-figure"], &dir);
        assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out));
        assert!(
            text(&out).contains("rotor.shaft.segments[0].elements = 100000")
                && text(&out).contains("must be at most 1000 (a limit of rubsim)"),
            "{command}: {}",
            text(&out)
        );
        assert!(!dir.join("out.h5").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_ross_file_of_10001_elements_is_refused_before_any_element_is_read() {
    let dir = scratch("bounded", "ross");
    let mut file = String::from("ross_version = \"2.3.0\"\n\n[parameters]\n\n");
    for k in 0..10_001 {
        file.push_str(&format!(
            "[\"ShaftElement_Shaft Element {k}\"]\nL = 0.05\nidl = 0.0\nodl = 0.03\n\
             idr = 0.0\nodr = 0.03\nn = {k}\nshear_effects = true\nrotary_inertia = true\n\
             gyroscopic = true\nshear_method_calc = \"cowper\"\ntag = \"Shaft Element {k}\"\n\n"
        ));
    }
    std::fs::write(dir.join("long.toml"), file).unwrap();
    let out = rubsim(&common::import_ross_args("long.toml", "case.toml"), &dir);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("a ROSS file may hold at most 2000 elements"),
        "{}",
        text(&out)
    );
    assert!(!dir.join("case.toml").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_output_name_too_long_for_the_file_system_is_refused_before_any_work() {
    // 250 bytes fit a file system's 255-byte name limit, but not once the temporary's
    // `.<name>.partial-<pid>` and the figure suffixes are added: refused with exit 2
    // before the run, nothing written (it failed after the run with an HDF5 error on
    // the temporary).
    let dir = scratch("bounded-input", "long-name");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/black-case-a.toml"),
        dir.join("a.toml"),
    )
    .unwrap();
    let name = format!("{}.h5", "x".repeat(247));
    assert_eq!(name.len(), 250);
    let out = rubsim(&["modes", "a.toml", "-o", &name], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the name (250 bytes) is too long for its file system"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("a.toml")], "{left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
