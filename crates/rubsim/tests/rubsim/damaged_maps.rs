//! Damaged and crafted map files are refused with exit 2, never crashed on (no signal
//! death, no panic) and never read as other numbers: a bit flipped at every 1 KiB of a
//! small map, given to `merge`, `sweep --resume` and `branches --sweep`; a map without
//! contacts given to the same readers.

use std::path::Path;
use std::process::Output;

use rub_io::sweep::{read_map, write_map};

use crate::common;

use common::{rubsim, text};

/// One μ: two sweeps (up, down).
const ONE_MU: &str = "\"contacts[*].friction_coefficient\" = [0.3]";

/// The three readers of a map, on `map` (a file name in `dir`).
fn readers<'a>(config: &'a str, map: &'a str) -> [Vec<&'a str>; 3] {
    [
        vec!["merge", map, "-o", "merged.h5", "--no-figure", "--force"],
        vec![
            "sweep",
            config,
            "-o",
            map,
            "--resume",
            "--quiet",
            "--no-figure",
            "--threads",
            "1",
        ],
        vec![
            "branches",
            config,
            "--sweep",
            map,
            "-o",
            "branches.h5",
            "--force",
        ],
    ]
}

/// Exit 2 with `expected` in the message; a signal death or a panic fails the test.
fn refused(out: &Output, expected: &str, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{what}: {}", text(out));
    assert_eq!(out.status.code(), Some(2), "{what}: {}", text(out));
    assert!(stderr.contains(expected), "{what}: {}", text(out));
}

fn small_map(dir: &Path) -> std::path::PathBuf {
    common::small_map(dir, ONE_MU)
}

#[test]
fn a_bit_flipped_at_every_kib_of_a_map_is_refused_by_every_reader() {
    let dir = common::scratch("damaged", "flips");
    let config = small_map(&dir);
    let config = config.to_str().unwrap();
    let sound = std::fs::read(dir.join("map.h5")).unwrap();
    // The sound map is read by every reader (branches draws it beside its branches).
    for args in readers(config, "map.h5") {
        let out = rubsim(&args, &dir);
        assert!(out.status.success(), "{args:?}: {}", text(&out));
    }
    let mut flips = 0;
    for (k, offset) in (0..sound.len()).step_by(1024).enumerate() {
        let mut damaged = sound.clone();
        // The bit cycles so every bit position of a byte is tried across the file.
        damaged[offset] ^= 1 << (k % 8);
        for args in readers(config, "damaged.h5") {
            // Written again for each reader: none may have changed it, but a resumed
            // map that was accepted would have been rewritten.
            std::fs::write(dir.join("damaged.h5"), &damaged).unwrap();
            let out = rubsim(&args, &dir);
            refused(
                &out,
                "damaged",
                &format!("byte {offset} bit {} {}", k % 8, args[0]),
            );
            assert_eq!(
                std::fs::read(dir.join("damaged.h5")).unwrap(),
                damaged,
                "{} changed the refused file",
                args[0]
            );
        }
        flips += 1;
    }
    assert!(flips >= 16, "the map is {} bytes", sound.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A map without contacts (the readers indexed contact 0 and panicked) is refused by
/// every reader with exit 2; the other crafted sizes (`n_jobs = 1e9`, `n_grid_points =
/// 1e12`, written into a sound map's datasets) are refused by the same check
/// (`crates/rub-io/tests/rub_io/crafted_maps.rs`).
#[test]
fn a_map_without_contacts_is_refused_by_every_reader() {
    let dir = common::scratch("damaged", "crafted");
    let config = small_map(&dir);
    let config = config.to_str().unwrap();
    let mut map = read_map(&dir.join("map.h5")).unwrap();
    map.header.contact_names.clear();
    write_map(&dir.join("written.h5"), &map).unwrap();
    // A copy: libhdf5 opens files without close-on-exec, so a child another test thread
    // spawns during the write may hold the written inode's lock for its lifetime.
    std::fs::copy(dir.join("written.h5"), dir.join("crafted.h5")).unwrap();
    for args in readers(config, "crafted.h5") {
        let out = rubsim(&args, &dir);
        refused(&out, "contact_names holds 0 names", args[0]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A map without a seal (written before maps were sealed, or by another program: a
/// plain HDF5 file, here a sealed map without its user block) is read by every reader
/// under the structural checks alone (docs/output.md, "Seal and limits of maps"): the
/// sound one is merged to the same records, and one without contacts is still refused.
#[test]
fn an_unsealed_map_is_read_under_the_structural_checks_only() {
    let dir = common::scratch("damaged", "unsealed");
    let config = small_map(&dir);
    let config = config.to_str().unwrap();
    let unseal = |from: &str, to: &str| {
        let bytes = std::fs::read(dir.join(from)).unwrap();
        let block = rub_io::seal::USERBLOCK as usize;
        assert!(bytes.starts_with(b"RUBSIM-SEAL 1 "), "{from} is sealed");
        assert!(bytes[block..].starts_with(b"\x89HDF\r\n\x1a\n"));
        std::fs::write(dir.join(to), &bytes[block..]).unwrap();
    };
    unseal("map.h5", "old.h5");
    let sound = read_map(&dir.join("map.h5")).unwrap();
    let old = read_map(&dir.join("old.h5")).expect("an unsealed map is read");
    assert_eq!(old.header, sound.header);
    assert_eq!(old.records.len(), sound.records.len());
    for args in readers(config, "old.h5") {
        let out = rubsim(&args, &dir);
        assert!(out.status.success(), "{args:?}: {}", text(&out));
    }
    let merged = read_map(&dir.join("merged.h5")).unwrap();
    assert_eq!(merged.header.contact_names, sound.header.contact_names);
    assert_eq!(merged.records.len(), sound.records.len());
    let mut no_contacts = sound.clone();
    no_contacts.header.contact_names.clear();
    write_map(&dir.join("written.h5"), &no_contacts).unwrap();
    unseal("written.h5", "crafted.h5");
    for args in readers(config, "crafted.h5") {
        let out = rubsim(&args, &dir);
        refused(&out, "contact_names holds 0 names", args[0]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
