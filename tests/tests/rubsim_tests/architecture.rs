//! Keeps ARCHITECTURE.md true, for every crate of the workspace (the list comes from the
//! root `Cargo.toml`, not from this file, so a crate added later is checked too; any
//! crate it `exclude`s, built on its own, counts as a member here):
//!
//! * every workspace member has a row in the code map, and every `crates/…` row is a member;
//! * every crate appears in the dependency line, and depends on internal crates only
//!   further down that line (`rub-analytic` and `rub-dynamics` never on each other);
//! * the pure crates (all but `rub-config`, `rub-io` and `rubsim`) depend on no IO, serde
//!   or terminal crate, and only `rub-io` links libhdf5;
//! * only the `rubsim` binary prints (its `src/main.rs` and `src/cli/`; no library, the
//!   `rubsim` library and the Python package included), every source file opens with a
//!   module doc;
//! * the binary's CLI modules define no `execute` pipeline, and the `rubsim` library holds
//!   no CLI (no clap arguments, progress bars or `cli` module);
//! * every declared dependency is used (named in the sources its kind compiles).
//! * the integrators (`rub-ode`) name no contact, friction, bristle, rotor or stator in
//!   their code;
//! * rub-config's modules import each other in no circle (`use crate::…`, `crate::…` and
//!   `super::…` paths; the crate root, which declares them all, is not a node), and its
//!   value checks (`rules.rs`) import nothing of the crate but its error type.
//!
//! Manifests are parsed with `toml`, so `[dependencies.x]` tables, renamed packages
//! (`hdf5 = { package = "hdf5-metno" }`), `workspace = true` entries and
//! `[target.'cfg(…)'.dependencies]` all count.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn manifest(path: &Path) -> toml::Table {
    read(path)
        .parse::<toml::Table>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Which part of a package a dependency serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Normal,
    Dev,
    Build,
}

/// One declared dependency.
#[derive(Debug)]
struct Dependency {
    /// The name the code uses (the key in the manifest).
    key: String,
    /// The crates.io (or path) package it resolves to.
    package: String,
    kind: Kind,
    /// `Some(cfg)` for a `[target.cfg.…]` table.
    target: Option<String>,
}

/// A workspace member.
#[derive(Debug)]
struct Member {
    /// Its directory relative to the root (`crates/rub-model`, `tests`).
    path: String,
    name: String,
    dependencies: Vec<Dependency>,
}

impl Member {
    fn dir(&self) -> PathBuf {
        root().join(&self.path)
    }

    /// Internal (workspace) dependencies of the given kinds, by package name.
    fn internal(&self, members: &BTreeMap<String, Member>, kinds: &[Kind]) -> BTreeSet<String> {
        self.dependencies
            .iter()
            .filter(|d| kinds.contains(&d.kind) && members.contains_key(&d.package))
            .map(|d| d.package.clone())
            .collect()
    }
}

fn dependency_tables(table: &toml::Table) -> Vec<(Kind, &toml::Table)> {
    let mut out = Vec::new();
    for (key, kind) in [
        ("dependencies", Kind::Normal),
        ("dev-dependencies", Kind::Dev),
        ("dev_dependencies", Kind::Dev),
        ("build-dependencies", Kind::Build),
        ("build_dependencies", Kind::Build),
    ] {
        if let Some(deps) = table.get(key).and_then(|v| v.as_table()) {
            out.push((kind, deps));
        }
    }
    out
}

/// Every member of the workspace, keyed by package name, with its parsed dependencies.
fn workspace() -> BTreeMap<String, Member> {
    let root_manifest = manifest(&root().join("Cargo.toml"));
    let workspace = root_manifest["workspace"].as_table().unwrap();
    let shared = workspace
        .get("dependencies")
        .and_then(|v| v.as_table())
        .cloned()
        .unwrap_or_default();
    let resolve = |key: &str, value: &toml::Value| -> String {
        let own = value.get("package").and_then(|p| p.as_str());
        let inherited = value.get("workspace").and_then(|w| w.as_bool()) == Some(true);
        match (own, inherited) {
            (Some(package), _) => package.to_string(),
            (None, true) => shared
                .get(key)
                .unwrap_or_else(|| panic!("{key} = {{ workspace = true }} not in the workspace"))
                .get("package")
                .and_then(|p| p.as_str())
                .unwrap_or(key)
                .to_string(),
            (None, false) => key.to_string(),
        }
    };
    let mut members = BTreeMap::new();
    let excluded = workspace
        .get("exclude")
        .and_then(|v| v.as_array())
        .cloned()
        .unwrap_or_default();
    for path in workspace["members"]
        .as_array()
        .unwrap()
        .iter()
        .chain(&excluded)
    {
        let path = path.as_str().unwrap().trim_end_matches('/').to_string();
        let table = manifest(&root().join(&path).join("Cargo.toml"));
        let name = table["package"]["name"].as_str().unwrap().to_string();
        let mut dependencies = Vec::new();
        let mut add = |tables: Vec<(Kind, &toml::Table)>, target: Option<&str>| {
            for (kind, deps) in tables {
                for (key, value) in deps {
                    dependencies.push(Dependency {
                        key: key.clone(),
                        package: resolve(key, value),
                        kind,
                        target: target.map(str::to_string),
                    });
                }
            }
        };
        add(dependency_tables(&table), None);
        if let Some(targets) = table.get("target").and_then(|t| t.as_table()) {
            for (cfg, target) in targets {
                add(dependency_tables(target.as_table().unwrap()), Some(cfg));
            }
        }
        members.insert(
            name.clone(),
            Member {
                path,
                name,
                dependencies,
            },
        );
    }
    assert!(members.len() >= 7, "workspace members: {members:?}");
    members
}

/// The first-column paths of the code map's rows (`crates/rub-model`, `tests`, …).
fn code_map() -> BTreeSet<String> {
    let architecture = read(&root().join("ARCHITECTURE.md"));
    let map: BTreeSet<String> = architecture
        .lines()
        .filter_map(|line| line.strip_prefix("| `"))
        .filter_map(|rest| rest.split('`').next())
        .map(|path| path.trim_end_matches('/').to_string())
        .collect();
    assert!(map.len() >= 7, "code map rows: {map:?}");
    map
}

/// The dependency line of ARCHITECTURE.md (`rubsim → rub-config, rub-io → … → rub-model`)
/// as layers, top first.
fn layers() -> Vec<BTreeSet<String>> {
    let architecture = read(&root().join("ARCHITECTURE.md"));
    let line = architecture
        .lines()
        .find(|line| line.starts_with("`rubsim") && line.contains('→'))
        .expect("ARCHITECTURE.md lost its dependency line `rubsim → … → rub-model`");
    line.trim_matches(|c: char| c == '`' || c.is_whitespace())
        .split('→')
        .map(|group| {
            group
                .split(',')
                .map(|name| name.trim().trim_matches('`').to_string())
                .collect()
        })
        .collect()
}

/// Crates that may do IO, parse files or print; every other crate is pure.
const IMPURE: [&str; 4] = ["rub-config", "rub-io", "rubsim", "rubsim-python"];

/// Crates with code of their own (not the cross-crate test and bench packages).
fn is_crate(member: &Member) -> bool {
    member.path.starts_with("crates/") || member.path == "python"
}
/// Package-name prefixes a pure crate may not depend on.
const BANNED_IN_PURE: [&str; 7] = [
    "hdf5",
    "serde",
    "toml",
    "plotters",
    "indicatif",
    "clap",
    "image",
];

#[test]
fn the_code_map_lists_exactly_the_workspace() {
    let members = workspace();
    let map = code_map();
    for member in members.values() {
        assert!(
            map.contains(&member.path),
            "{} ({}) has no row in ARCHITECTURE.md's code map",
            member.name,
            member.path
        );
    }
    let paths: BTreeSet<&str> = members.values().map(|m| m.path.as_str()).collect();
    for row in map.iter().filter(|row| row.starts_with("crates/")) {
        assert!(
            paths.contains(row.as_str()),
            "the code map names {row}, which is not a workspace member"
        );
    }
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        if dir.join("Cargo.toml").is_file() {
            let path = format!("crates/{}", dir.file_name().unwrap().to_string_lossy());
            assert!(
                paths.contains(path.as_str()),
                "{path} is not a workspace member"
            );
        }
    }
}

#[test]
fn dependencies_point_down_the_documented_line() {
    let members = workspace();
    let layers = layers();
    let layer_of = |name: &str| layers.iter().position(|layer| layer.contains(name));
    for member in members.values().filter(|m| is_crate(m)) {
        let own = layer_of(&member.name).unwrap_or_else(|| {
            panic!(
                "{} is missing from ARCHITECTURE.md's dependency line {layers:?}",
                member.name
            )
        });
        for dependency in member.internal(&members, &[Kind::Normal, Kind::Build]) {
            let theirs = layer_of(&dependency)
                .unwrap_or_else(|| panic!("{dependency} is missing from the dependency line"));
            assert!(
                theirs > own,
                "{} depends on {dependency}, which is not below it in {layers:?}",
                member.name
            );
        }
    }
    // The line itself says the two engines are independent and the model is at the bottom.
    let engines = layer_of("rub-analytic");
    assert!(engines.is_some() && engines == layer_of("rub-dynamics"));
    assert_eq!(layers.last().unwrap().len(), 1);
    assert!(layers.last().unwrap().contains("rub-model"));
}

#[test]
fn pure_crates_link_no_io_and_no_serde() {
    let members = workspace();
    let mut checked = 0;
    for member in members
        .values()
        .filter(|m| is_crate(m) && !IMPURE.contains(&m.name.as_str()))
    {
        checked += 1;
        for dependency in member.dependencies.iter().filter(|d| d.kind != Kind::Dev) {
            for banned in BANNED_IN_PURE {
                assert!(
                    !dependency.package.starts_with(banned) && !dependency.key.starts_with(banned),
                    "{} depends on {} (package {}{}), an IO/serde crate",
                    member.name,
                    dependency.key,
                    dependency.package,
                    dependency
                        .target
                        .as_deref()
                        .map(|t| format!(", target {t}"))
                        .unwrap_or_default()
                );
            }
        }
    }
    assert!(checked >= 4, "pure crates checked: {checked}");
}

#[test]
fn only_rub_io_links_libhdf5() {
    for member in workspace().values().filter(|m| m.name != "rub-io") {
        for dependency in member.dependencies.iter().filter(|d| d.kind != Kind::Dev) {
            assert!(
                !dependency.package.starts_with("hdf5"),
                "{} links {} directly; only rub-io may",
                member.name,
                dependency.package
            );
        }
    }
}

/// The print macros; a file that names one prints.
const PRINTS: [&str; 5] = ["println!", "eprintln!", "print!(", "eprint!(", "dbg!("];

/// Whether `file` (under `crates/rubsim/src`) belongs to the `rubsim` binary: its root
/// `main.rs` and the command line `cli.rs` with its modules under `cli/`. Every other
/// file there is the library.
fn is_binary_file(src: &Path, file: &Path) -> bool {
    let relative = file.strip_prefix(src).unwrap_or(file);
    relative == Path::new("main.rs")
        || relative == Path::new("cli.rs")
        || relative.starts_with("cli")
}

/// `(path, text)` of source files.
type Texts = Vec<(String, String)>;

/// `(path, text)` of the `rubsim` crate's library files and of its binary's files.
fn rubsim_split() -> (Texts, Texts) {
    let src = root().join("crates/rubsim/src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let (binary, library): (Vec<PathBuf>, Vec<PathBuf>) =
        files.into_iter().partition(|f| is_binary_file(&src, f));
    let texts = |paths: Vec<PathBuf>| -> Texts {
        paths
            .into_iter()
            .map(|p| (p.display().to_string(), read(&p)))
            .collect()
    };
    (texts(library), texts(binary))
}

#[test]
fn only_the_binary_prints() {
    // Every crate's library prints nothing; `rubsim`'s library neither.
    let mut checked = 0;
    for member in workspace()
        .values()
        .filter(|m| is_crate(m) && m.name != "rubsim")
    {
        let mut files = Vec::new();
        sources(&member.dir().join("src"), &mut files);
        assert!(!files.is_empty(), "{} has no sources", member.name);
        for file in files {
            let text = read(&file);
            checked += 1;
            for macro_name in PRINTS {
                assert!(
                    !text.contains(macro_name),
                    "{} uses {macro_name}",
                    file.display()
                );
            }
        }
    }
    let (library, binary) = rubsim_split();
    assert!(library.len() >= 8 && binary.len() >= 8, "rubsim's files");
    for (path, text) in &library {
        checked += 1;
        for macro_name in PRINTS {
            assert!(
                !text.contains(macro_name),
                "{path} uses {macro_name}; only the rubsim binary (src/main.rs, src/cli/) prints"
            );
        }
    }
    assert!(checked > 50, "only {checked} library files checked");
}

/// What breaks "CLI modules do not export pipelines, the library holds no CLI", for the
/// library's and the binary's `(path, text)`: a binary file that defines an `execute…`
/// function, a library file with clap arguments, a progress bar or a print, or the
/// library declaring the `cli` module.
fn pipeline_split_violations(
    library: &[(String, String)],
    binary: &[(String, String)],
) -> Vec<String> {
    let mut found = Vec::new();
    for (path, text) in binary {
        let code = code_only(text);
        if code.contains("fn execute") {
            found.push(format!(
                "{path} defines an `execute` pipeline; it belongs in the library"
            ));
        }
    }
    for (path, text) in library {
        let code = code_only(text);
        let cli = [
            "clap::",
            "use clap",
            "#[arg(",
            "#[command(",
            "indicatif",
            "mod cli",
        ];
        for needle in cli.iter().chain(&PRINTS) {
            if code.contains(needle) {
                found.push(format!(
                    "{path} has `{needle}`; it belongs in the binary (src/cli/)"
                ));
            }
        }
    }
    found
}

#[test]
fn cli_modules_export_no_pipelines() {
    let (library, binary) = rubsim_split();
    let found = pipeline_split_violations(&library, &binary);
    assert!(found.is_empty(), "{}", found.join("\n"));
    // The binary declares its command line itself: `mod cli` in main.rs.
    let main = binary
        .iter()
        .find(|(path, _)| path.ends_with("main.rs"))
        .expect("crates/rubsim/src/main.rs");
    assert!(code_only(&main.1).contains("mod cli;"));
}

#[test]
fn the_split_check_sees_pipelines_in_the_cli_and_clap_in_the_library() {
    let file = |path: &str, text: &str| vec![(path.to_string(), text.to_string())];
    let clean_library = file("modes.rs", "pub fn execute() {} // clap::Args, println!");
    let clean_binary = file("cli/modes.rs", "use clap::Args; fn run() { println!(); }");
    assert!(pipeline_split_violations(&clean_library, &clean_binary).is_empty());
    let pipeline_in_cli = file("cli/modes.rs", "pub fn execute_observed() {}");
    assert_eq!(
        pipeline_split_violations(&clean_library, &pipeline_in_cli).len(),
        1
    );
    for planted in [
        "#[derive(Debug, clap::Args)] struct A;",
        "use clap::Args;",
        "struct A { #[arg(long)] quiet: bool }",
        "fn f() { eprintln!(\"x\"); }",
        "use indicatif::ProgressBar;",
        "pub mod cli;",
    ] {
        let library = file("sweep.rs", planted);
        assert!(
            !pipeline_split_violations(&library, &clean_binary).is_empty(),
            "not seen: {planted}"
        );
    }
}

#[test]
fn every_source_file_opens_with_a_module_doc() {
    let mut count = 0;
    for member in workspace().values() {
        let mut files = Vec::new();
        for dir in ["src", "tests", "benches", "examples"] {
            sources(&member.dir().join(dir), &mut files);
        }
        for file in files {
            count += 1;
            assert!(
                read(&file).trim_start().starts_with("//!"),
                "{} lacks a //! header",
                file.display()
            );
        }
    }
    assert!(count > 50, "only {count} source files found");
}

/// `text` with `//` comments removed (so a mention in a doc comment is no use).
fn code_only(text: &str) -> String {
    text.lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Whether the code names the crate `name` (`name::…`, `use name`, `extern crate name`).
fn uses(code: &str, name: &str) -> bool {
    let bytes = code.as_bytes();
    code.match_indices(name).any(|(at, _)| {
        let before = at.checked_sub(1).map(|i| bytes[i]);
        let starts_identifier =
            before.is_none_or(|b| !(b.is_ascii_alphanumeric() || b == b'_' || b == b':'));
        let rest = &code[at + name.len()..];
        let whole = rest
            .bytes()
            .next()
            .is_none_or(|b| !(b.is_ascii_alphanumeric() || b == b'_'));
        let prefix = &code[..at];
        starts_identifier
            && whole
            && (rest.starts_with("::")
                || prefix.ends_with("use ")
                || prefix.ends_with("extern crate "))
    })
}

#[test]
fn every_dependency_is_used() {
    let mut unused = Vec::new();
    let mut checked = 0;
    for member in workspace().values() {
        let dir = member.dir();
        let text_of = |dirs: &[&str], files: &[&str]| {
            let mut paths = Vec::new();
            for d in dirs {
                sources(&dir.join(d), &mut paths);
            }
            paths.extend(files.iter().map(|f| dir.join(f)).filter(|p| p.is_file()));
            paths
                .iter()
                .map(|p| code_only(&read(p)))
                .collect::<Vec<_>>()
                .join("\n")
        };
        // Normal dependencies must be used by the library or binaries themselves;
        // dev-dependencies anywhere a test, bench or example compiles.
        let normal = text_of(&["src"], &[]);
        let dev = text_of(&["src", "tests", "benches", "examples"], &[]);
        let build = text_of(&[], &["build.rs"]);
        for dependency in &member.dependencies {
            checked += 1;
            let name = dependency.key.replace('-', "_");
            let code = match dependency.kind {
                Kind::Normal => &normal,
                Kind::Dev => &dev,
                Kind::Build => &build,
            };
            if !uses(code, &name) {
                unused.push(format!(
                    "{}: {:?} dependency {}",
                    member.name, dependency.kind, dependency.key
                ));
            }
        }
    }
    assert!(checked > 40, "only {checked} dependencies found");
    assert!(
        unused.is_empty(),
        "declared but never named in the code (remove them from Cargo.toml):\n  {}",
        unused.join("\n  ")
    );
}

#[test]
fn the_manifest_parser_sees_what_the_old_prefix_match_missed() {
    // A `[dependencies.x]` table, a rename and a target table, as cargo reads them.
    let table: toml::Table = r#"
        [package]
        name = "probe"
        [dependencies.hdf5]
        package = "hdf5-metno"
        version = "0.15"
        [target.'cfg(unix)'.dependencies]
        serde_json = "1"
    "#
    .parse()
    .unwrap();
    let tables = dependency_tables(&table);
    assert_eq!(tables.len(), 1);
    assert_eq!(tables[0].1["hdf5"]["package"].as_str(), Some("hdf5-metno"));
    let targets = table["target"].as_table().unwrap();
    let unix = dependency_tables(targets["cfg(unix)"].as_table().unwrap());
    assert!(unix[0].1.contains_key("serde_json"));
    // And the use detector: a path, a `use`, not a mere suffix or a comment.
    // (A made-up crate name, so these strings do not count as uses of a real one.)
    assert!(uses("let m = probe_la::Matrix::zeros(2, 2);", "probe_la"));
    assert!(uses("use probe_la;", "probe_la"));
    assert!(!uses("my_probe_la::x", "probe_la"));
    assert!(!uses("probe_la_extra::x", "probe_la"));
    assert!(!uses(&code_only("// probe_la::Matrix"), "probe_la"));
}

#[test]
fn the_python_package_is_checked_like_a_member() {
    // A member left out of `default-members` (PyO3 needs Python to build), held to the
    // same rules: its row, its place on the dependency line, no printing, module docs.
    let members = workspace();
    let python = members
        .get("rubsim-python")
        .expect("python/ (package rubsim-python) is a member of the root Cargo.toml");
    assert_eq!(python.path, "python");
    assert!(is_crate(python));
    assert!(python
        .internal(&members, &[Kind::Normal])
        .contains("rubsim"));
}

/// The first path segment after each `prefix` (`crate::`, `super::`) in `code`, with the
/// first segment of every item of a `prefix{a::b, c}` group.
fn segments_after(code: &str, prefix: &str) -> Vec<String> {
    let identifier = |text: &str| -> String {
        text.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (at, _) in code.match_indices(prefix) {
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = code[at + prefix.len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // The items at the group's top level: split on commas outside inner braces.
            let mut depth = 0usize;
            let mut item_start = true;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && !c.is_whitespace() => {
                        item_start = false;
                        out.push(identifier(&group[i..]));
                    }
                    _ => {}
                }
            }
        } else {
            out.push(identifier(rest));
        }
    }
    out
}

/// The module graph of a crate from its sources: one node per file of `src/` other than
/// the root (`lib.rs`, `main.rs`; a `foo/mod.rs` is module `foo`), and an edge `a → b`
/// when `a`'s code (comments stripped) names `crate::b…`, `super::b…`, or `b` inside a
/// `crate::{…}` group. Items of the root itself (`crate::Case`) name no module.
fn module_graph(files: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let names: BTreeSet<&str> = files.iter().map(|(name, _)| name.as_str()).collect();
    files
        .iter()
        .map(|(name, text)| {
            let code = code_only(text);
            let targets = segments_after(&code, "crate::")
                .into_iter()
                .chain(segments_after(&code, "super::"))
                .filter(|target| target != name && names.contains(target.as_str()))
                .collect();
            (name.clone(), targets)
        })
        .collect()
}

/// A circle of the graph as its modules in order (`[a, b, a]`), if there is one.
fn find_circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    // Depth-first search; a node met again while still on the stack closes a circle.
    fn visit<'a>(
        node: &'a str,
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) -> Option<Vec<String>> {
        if let Some(at) = stack.iter().position(|n| *n == node) {
            let mut circle: Vec<String> = stack[at..].iter().map(|n| n.to_string()).collect();
            circle.push(node.to_string());
            return Some(circle);
        }
        if !done.insert(node) {
            return None;
        }
        stack.push(node);
        for next in graph.get(node).into_iter().flatten() {
            if let Some(circle) = visit(next, graph, stack, done) {
                return Some(circle);
            }
        }
        stack.pop();
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

/// `(module name, text)` of every module file of a crate's `src/`.
fn module_files(src: &Path) -> Vec<(String, String)> {
    let mut paths = Vec::new();
    sources(src, &mut paths);
    paths
        .iter()
        .filter_map(|path| {
            let relative = path.strip_prefix(src).ok()?.with_extension("");
            let name = relative.to_string_lossy().replace('\\', "/");
            let name = name.strip_suffix("/mod").unwrap_or(&name).to_string();
            (name != "lib" && name != "main").then(|| (name, read(path)))
        })
        .collect()
}

#[test]
fn rub_config_has_no_module_circles() {
    let files = module_files(&root().join("crates/rub-config/src"));
    let graph = module_graph(&files);
    assert!(graph.len() >= 10, "rub-config modules: {:?}", graph.keys());
    if let Some(circle) = find_circle(&graph) {
        panic!(
            "rub-config's modules import each other in a circle: {}",
            circle.join(" → ")
        );
    }
    // The value checks are a leaf: `rules` names no module but the error type it returns,
    // and that names none.
    let allowed: BTreeSet<String> = ["error".to_string()].into();
    assert!(
        graph["rules"].is_subset(&allowed),
        "rules.rs imports {:?}; it may import only the error type",
        graph["rules"]
    );
    assert!(
        graph["error"].is_empty(),
        "error.rs imports {:?}",
        graph["error"]
    );
    // Every module but those two uses the checks, or builds on one that does.
    assert!(graph["validate"].contains("rules") && graph["dynamics"].contains("rules"));
}

#[test]
fn the_circle_finder_sees_circles_through_uses_groups_and_paths() {
    let file = |name: &str, text: &str| (name.to_string(), text.to_string());
    // A two-module circle through a `use`, and one through a group and an inline path.
    let pair = [
        file("a", "use crate::b::thing;"),
        file("b", "fn f() { crate::a::g() }"),
    ];
    assert_eq!(
        find_circle(&module_graph(&pair)),
        Some(vec!["a".into(), "b".into(), "a".into()])
    );
    let three = [
        file("a", "use crate::{b::x, Case};"),
        file("b", "use super::c;"),
        file("c", "use crate::{error::E, a::{y, z}};"),
        file("error", ""),
    ];
    assert_eq!(find_circle(&module_graph(&three)).map(|c| c.len()), Some(4));
    // No circle: a chain, root items, mentions in comments, a longer name, `self` paths.
    let chain = [
        file("a", "use crate::b::x; // crate::c::y\nuse crate::Case;"),
        file(
            "b",
            "use crate::c::y; fn f() { my_crate::a::g(); super::Thing; }",
        ),
        file("c", "mod tests { use super::*; use crate::ab::z; }"),
    ];
    let graph = module_graph(&chain);
    assert_eq!(find_circle(&graph), None);
    assert_eq!(graph["a"], ["b".to_string()].into());
    assert!(graph["c"].is_empty());
}

/// The words of the rotor–stator model that the integrators' code (comments aside) never
/// names: `rub-ode` integrates any `OdeSystem`, and what a contact adds stays in
/// `rub-dynamics`.
const MODEL_WORDS: [&str; 5] = ["contact", "friction", "bristle", "rotor", "stator"];

#[test]
fn the_integrators_know_no_contact() {
    let mut files = Vec::new();
    sources(&root().join("crates/rub-ode/src"), &mut files);
    assert!(files.len() >= 10, "rub-ode sources found: {}", files.len());
    for file in files {
        let code = code_only(&read(&file)).to_lowercase();
        for word in MODEL_WORDS {
            assert!(
                !code.contains(word),
                "{} names `{word}` outside its comments: the integrators know no contact",
                file.display()
            );
        }
    }
}
