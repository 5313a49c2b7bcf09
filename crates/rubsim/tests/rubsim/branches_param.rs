//! `rubsim branches --param KEY`: a key that is not in the schema and
//! an empty range are refused with exit 2 and the key path, before any solve. (The
//! continuation itself is tested against a known answer in
//! `crates/rub-steady/tests/rub_steady/parameter.rs`; a full CLI run takes seconds.)

use crate::common;

use common::{rubsim, scratch};

#[test]
fn a_bad_param_key_or_range_is_refused_with_the_key_path() {
    let dir = scratch("branches-param", "bad");
    let out = rubsim(
        &[
            "branches",
            "--param",
            "contacts[*].no_such_key",
            "--param-min",
            "0.1",
            "--param-max",
            "0.3",
            "--spin-rad-per-s",
            "0.025",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--param contacts[*].no_such_key = 0.2")
            && stderr.contains("contacts[0].no_such_key"),
        "{stderr}"
    );
    let out = rubsim(
        &[
            "branches",
            "--param",
            "contacts[*].friction_coefficient",
            "--param-min",
            "0.3",
            "--param-max",
            "0.1",
            "--spin-rad-per-s",
            "0.025",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("min < max"), "{stderr}");
}
