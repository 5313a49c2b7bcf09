//! End-to-end tests of `rubsim import-ross`: a ROSS file becomes a config that runs
//! once its template is filled; refused elements and malformed files exit 2 with the
//! element's table and key path.

use std::path::PathBuf;
use std::process::Output;

use crate::common;
use common::{assert_refused, import_ross_args, ross_file, rubsim};

fn scratch(name: &str) -> PathBuf {
    common::scratch("ross", name)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn imported_config_runs_modes_once_filled_in() {
    let dir = scratch("ok");
    let rotor = ross_file("stepped-rotor.toml");
    let out = rubsim(&import_ross_args(&rotor, "case.toml"), &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let written = std::fs::read_to_string(dir.join("case.toml")).unwrap();
    assert!(written.contains(rub_config::ross::TEMPLATE_BEGIN));
    // As written the case is incomplete, and says so.
    let incomplete = rubsim(&["modes", "case.toml", "-o", "a.h5"], &dir);
    assert_eq!(incomplete.status.code(), Some(2), "{}", stderr(&incomplete));
    std::fs::write(
        dir.join("filled.toml"),
        rub_config::ross::uncomment_template(&written),
    )
    .unwrap();
    let modes = rubsim(
        &[
            "modes",
            "filled.toml",
            "-o",
            "m.h5",
            "--json",
            "--no-figure",
        ],
        &dir,
    );
    assert!(modes.status.success(), "{}", stderr(&modes));
    // No second import over the first without --force.
    let again = rubsim(&import_ross_args(&rotor, "case.toml"), &dir);
    assert_refused(&again, "--force");
}

#[test]
fn refused_element_exits_2_with_its_name() {
    let dir = scratch("refused");
    let out = rubsim(
        &[
            "import-ross",
            &ross_file("magnetic-bearing-rotor.toml"),
            "-o",
            "c.toml",
        ],
        &dir,
    );
    assert_refused(&out, "BearingElement_amb: a magnetic bearing");
    assert!(
        !dir.join("c.toml").exists(),
        "nothing written for a refused file"
    );
}

#[test]
fn malformed_file_exits_2_with_the_key_path() {
    let dir = scratch("malformed");
    let text = std::fs::read_to_string(ross_file("stepped-rotor.toml"))
        .unwrap()
        .replacen("L = 0.05", "L = -0.05", 1);
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    let out = rubsim(&import_ross_args("bad.toml", "c.toml"), &dir);
    assert_refused(
        &out,
        "\"ShaftElement_Shaft Element 0\".L = -0.05: must be > 0",
    );
    std::fs::write(dir.join("junk.toml"), "this is = = not toml").unwrap();
    let out = rubsim(&["import-ross", "junk.toml", "-o", "c.toml"], &dir);
    assert_refused(&out, "TOML syntax error");
}
