//! Keeps ARCHITECTURE.md true: every crate it names exists, the pure crates
//! depend on no IO or serde crate, and only the binary prints.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_crate_in_the_code_map_exists() {
    let architecture = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    for name in [
        "rub-model",
        "rub-analytic",
        "rub-dynamics",
        "rub-config",
        "rub-io",
        "rubsim",
    ] {
        assert!(
            architecture.contains(&format!("`crates/{name}`")),
            "{name} missing from the code map"
        );
        assert!(
            root()
                .join("crates")
                .join(name)
                .join("Cargo.toml")
                .is_file(),
            "crates/{name} does not exist"
        );
    }
}

#[test]
fn pure_crates_link_no_io_and_no_serde() {
    for name in [
        "rub-model",
        "rub-analytic",
        "rub-dynamics",
        "rub-steady",
        "rub-sweep",
    ] {
        let manifest =
            std::fs::read_to_string(root().join("crates").join(name).join("Cargo.toml")).unwrap();
        let dependencies = manifest
            .split("[dependencies]")
            .nth(1)
            .unwrap_or("")
            .split("\n[")
            .next()
            .unwrap_or("");
        for banned in ["hdf5", "serde", "plotters", "indicatif", "toml"] {
            assert!(
                !dependencies
                    .lines()
                    .any(|line| line.trim_start().starts_with(banned)),
                "{name} depends on {banned}"
            );
        }
    }
}

#[test]
fn only_the_binary_prints() {
    for name in [
        "rub-model",
        "rub-analytic",
        "rub-dynamics",
        "rub-config",
        "rub-io",
    ] {
        let mut files = Vec::new();
        sources(&root().join("crates").join(name).join("src"), &mut files);
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            for macro_name in ["println!", "eprintln!", "print!(", "eprint!(", "dbg!("] {
                assert!(
                    !text.contains(macro_name),
                    "{} uses {macro_name}",
                    file.display()
                );
            }
        }
    }
}

#[test]
fn every_source_file_opens_with_a_module_doc() {
    for name in [
        "rub-model",
        "rub-analytic",
        "rub-dynamics",
        "rub-config",
        "rub-io",
        "rubsim",
    ] {
        let mut files = Vec::new();
        sources(&root().join("crates").join(name).join("src"), &mut files);
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            assert!(
                text.trim_start().starts_with("//!"),
                "{} lacks a //! header",
                file.display()
            );
        }
    }
}
