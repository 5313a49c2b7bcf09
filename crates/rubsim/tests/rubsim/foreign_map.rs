//! A sweep map read beside a case (`branches --sweep`, `sweep --stepped`) must be a map
//! of the case's model: its model digest is compared with the case's, and a foreign
//! map, or one written before maps recorded a digest, is refused with exit 2 naming both
//! digests and the keys that differ, unless `--allow-foreign-map` is given (then it is
//! read with a warning).

use crate::common;

use common::{rubsim, scratch, small_map};
use rub_io::sweep::{read_map, write_map};
use std::path::Path;

/// `small.toml` with its one contact's clearance 1.0 m replaced by `clearance`.
fn with_clearance(dir: &Path, name: &str, clearance: &str) -> String {
    let text = std::fs::read_to_string(dir.join("small.toml")).unwrap();
    let changed = text.replacen(
        "clearance_m = 1.0\n",
        &format!("clearance_m = {clearance}\n"),
        1,
    );
    assert_ne!(changed, text, "the default case's clearance is 1.0 m");
    std::fs::write(dir.join(name), changed).unwrap();
    name.to_string()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn branches_sweep_refuses_a_map_of_another_model_unless_allowed() {
    let dir = scratch("foreign", "branches");
    small_map(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    let digest = read_map(&dir.join("map.h5")).unwrap().header.model_digest;
    assert!(digest.starts_with("fnv1a64:"), "{digest}");

    // The map of this case's model is drawn without a word.
    let branches = |config: &str, map: &str, extra: &[&str]| {
        let mut args = vec!["branches", config, "--sweep", map, "-o", "b.h5", "--force"];
        args.extend_from_slice(extra);
        rubsim(&args, &dir)
    };
    let own = branches("small.toml", "map.h5", &[]);
    assert!(own.status.success(), "{}", stderr(&own));
    assert!(!stderr(&own).contains("warning"), "{}", stderr(&own));

    // Another clearance is another model: refused before any computation, both digests
    // and the differing key named.
    let other = with_clearance(&dir, "other.toml", "1.1");
    std::fs::remove_file(dir.join("b.h5")).unwrap();
    let refused = branches(&other, "map.h5", &[]);
    let message = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{message}");
    assert!(
        message.contains(&format!("model digest at grid point 0 is {digest}")),
        "{message}"
    );
    assert!(message.contains("this case's is fnv1a64:"), "{message}");
    assert!(
        message.contains("contacts[0].clearance_m: 1.0 vs 1.1"),
        "{message}"
    );
    assert!(message.contains("--allow-foreign-map"), "{message}");
    assert!(!dir.join("b.h5").exists(), "refused before any output");

    // --allow-foreign-map draws it with the same message as a warning.
    let allowed = branches(&other, "map.h5", &["--allow-foreign-map"]);
    assert!(allowed.status.success(), "{}", stderr(&allowed));
    assert!(
        stderr(&allowed).contains(
            "rubsim: warning: --allow-foreign-map: --sweep map.h5: a map of another model"
        ),
        "{}",
        stderr(&allowed)
    );

    // A map that records no digest (as written before maps recorded one) is refused
    // even for the case that made it, and read with --allow-foreign-map.
    let mut old = read_map(&dir.join("map.h5")).unwrap();
    old.header.model_digest = String::new();
    write_map(&dir.join("written.h5"), &old).unwrap();
    // A copy for the child processes: libhdf5 opens files without close-on-exec, so a
    // child that another test thread spawns while this process writes inherits the
    // descriptor and its lock on the written inode (seen as "unable to lock file,
    // errno = 11"); the copy is a new inode, opened by std with close-on-exec.
    std::fs::copy(dir.join("written.h5"), dir.join("old.h5")).unwrap();
    let refused = branches("small.toml", "old.h5", &[]);
    let message = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{message}");
    assert!(
        message.contains("the map records no model digest"),
        "{message}"
    );
    assert!(
        message.contains("--allow-foreign-map reads it"),
        "{message}"
    );
    let allowed = branches("small.toml", "old.h5", &["--allow-foreign-map"]);
    assert!(allowed.status.success(), "{}", stderr(&allowed));
    assert!(stderr(&allowed).contains("warning"), "{}", stderr(&allowed));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A transient sweep's `--stepped` map is checked the same way, before any integration.
#[test]
fn stepped_refuses_a_map_of_another_model() {
    let dir = scratch("foreign", "stepped");
    small_map(&dir, "\"contacts[*].friction_coefficient\" = [0.3]");
    // The same case as a free-spin run-up, its clearance changed.
    let text = std::fs::read_to_string(dir.join("small.toml")).unwrap();
    let head = &text[..text.find("[sweep]").unwrap()];
    let transient = format!(
        "{}\n[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0e7\n\
         bearing_drag_n_m_s_per_rad = 3333.0\ndrive = \"constant\"\ndrive_torque_n_m = 216.0\n\
         track_window_s = 20.0\n\n[sweep]\nmode = \"transient\"\ndirections = \"up\"\n\
         spin_min_rad_per_s = 0.0285\nspin_max_rad_per_s = 0.034\nrun_up_duration_s = 40.0\n",
        head.replacen("clearance_m = 1.0\n", "clearance_m = 1.1\n", 1)
    );
    std::fs::write(dir.join("transient.toml"), transient).unwrap();
    let refused = rubsim(
        &[
            "sweep",
            "transient.toml",
            "-o",
            "t.h5",
            "--quiet",
            "--no-figure",
            "--stepped",
            "map.h5",
        ],
        &dir,
    );
    let message = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{message}");
    assert!(
        message.contains("--stepped map.h5: a map of another model"),
        "{message}"
    );
    assert!(
        message.contains("contacts[0].clearance_m: 1.0 vs 1.1"),
        "{message}"
    );
    assert!(!dir.join("t.h5").exists(), "refused before any integration");
    std::fs::remove_dir_all(&dir).unwrap();
}
