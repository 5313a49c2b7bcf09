//! Every `rubsim` command that README.md and docs/study.md list in their fenced code
//! blocks runs and exits with 0. Each command runs as written, except that its config
//! (the embedded default case when it names none) is replaced by a cut-down copy: short
//! durations and windows, three speeds, the first value of each grid axis. The commands of
//! one page run in order in one scratch folder, so that a later command may read an
//! earlier one's output (`--stepped tb-centred.h5`). This checks that the listed commands
//! and configs are accepted and run end to end, not their numbers (docs/study.md's numbers
//! come from `scripts/study.sh`).

use crate::common;

use common::{rubsim, scratch};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const SUBCOMMANDS: [&str; 7] = [
    "modes",
    "regions",
    "simulate",
    "sweep",
    "merge",
    "import-ross",
    "branches",
];

/// The `rubsim` argument lists of the fenced code blocks of `text`: lines holding
/// `cargo run … -p rubsim -- ARGS` or starting with `rubsim ARGS`, trailing `# …` comments
/// removed.
fn listed_commands(text: &str) -> Vec<Vec<String>> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            continue;
        }
        let line = line.split(" #").next().unwrap_or("").trim();
        let args = if let Some(i) = line.find("-p rubsim -- ") {
            &line[i + "-p rubsim -- ".len()..]
        } else if let Some(rest) = line.strip_prefix("rubsim ") {
            rest
        } else {
            continue;
        };
        let words: Vec<String> = args.split_whitespace().map(str::to_string).collect();
        if words
            .first()
            .is_some_and(|w| SUBCOMMANDS.contains(&w.as_str()))
        {
            out.push(words);
        }
    }
    out
}

/// Multiplies the float `key` of `table` by `factor`, if present.
fn scale(table: &mut toml::Table, key: &str, factor: f64) {
    if let Some(toml::Value::Float(x)) = table.get(key) {
        let scaled = x * factor;
        table.insert(key.into(), toml::Value::Float(scaled));
    }
}

/// The config `source` cut down so that any command on it runs in seconds: `[simulate]`
/// durations and windows and the stepped sweep's settle and record windows divided by 10,
/// three speeds (and three `[modes]` spin points), no steady prediction beside a stepped
/// sweep, the first value of each `[sweep.grid]` axis, transient durations cut to three
/// track windows.
fn cut_down(source: &str) -> String {
    let mut table: toml::Table = source.parse().expect("listed config parses");
    if let Some(toml::Value::Table(simulate)) = table.get_mut("simulate") {
        for key in ["duration_s", "analysis_window_s"] {
            scale(simulate, key, 0.1);
        }
    }
    let track = table
        .get("spin")
        .and_then(|s| s.get("track_window_s"))
        .and_then(toml::Value::as_float);
    if let Some(toml::Value::Table(modes)) = table.get_mut("modes") {
        if modes.contains_key("spin_points") {
            modes.insert("spin_points".into(), toml::Value::Integer(3));
        }
    }
    if let Some(toml::Value::Table(sweep)) = table.get_mut("sweep") {
        if sweep.contains_key("spin_steps") {
            sweep.insert("spin_steps".into(), toml::Value::Integer(3));
            // The steady prediction traces every branch over the whole range at three
            // friction levels; `rubsim branches` runs it where a page lists that command.
            if sweep.get("start").and_then(toml::Value::as_str) != Some("steady") {
                sweep.insert("steady_prediction".into(), toml::Value::Boolean(false));
            }
        }
        for key in [
            "settle_min_s",
            "settle_max_s",
            "check_window_s",
            "record_window_s",
        ] {
            scale(sweep, key, 0.1);
        }
        if let Some(track) = track {
            for key in ["run_up_duration_s", "coast_down_duration_s"] {
                if sweep.contains_key(key) {
                    sweep.insert(key.into(), toml::Value::Float(3.0 * track));
                }
            }
        }
        if let Some(toml::Value::Table(grid)) = sweep.get_mut("grid") {
            for (_, axis) in grid.iter_mut() {
                if let toml::Value::Array(values) = axis {
                    values.truncate(1);
                }
            }
        }
    }
    toml::to_string(&table).expect("config serialises")
}

/// Runs the commands `page` lists, in `dir`, each on a cut-down copy of its config.
fn run_page(page: &str, dir: &Path) -> usize {
    let text = std::fs::read_to_string(repo().join(page)).unwrap();
    let commands = listed_commands(&text);
    for (n, words) in commands.iter().enumerate() {
        let mut args = words.clone();
        let config = args
            .iter()
            .position(|w| w.ends_with(".toml") && repo().join(w).is_file());
        // `import-ross` reads a ROSS file, not a rubsim config: its path is taken as it is.
        let takes_config = !matches!(args[0].as_str(), "import-ross" | "merge");
        if takes_config {
            let source = match config {
                Some(i) => std::fs::read_to_string(repo().join(&args[i])).unwrap(),
                None => rub_config::DEFAULT_CASE.to_string(),
            };
            let path = dir.join(format!("cmd{n}.toml"));
            std::fs::write(&path, cut_down(&source)).unwrap();
            let path = path.to_str().unwrap().to_string();
            match config {
                Some(i) => args[i] = path,
                None => args.insert(1, path),
            }
        } else if let Some(i) = config {
            args[i] = repo().join(&args[i]).to_str().unwrap().to_string();
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = rubsim(&refs, dir);
        assert!(
            out.status.success(),
            "{page}: `rubsim {}` exited with {:?}:\n{}",
            words.join(" "),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    commands.len()
}

#[test]
fn the_commands_readme_lists_run() {
    let dir = scratch("readme", "commands");
    let n = run_page("README.md", &dir);
    assert!(n >= 5, "README.md lists {n} rubsim commands");
}

#[test]
fn the_commands_the_study_page_lists_run() {
    let dir = scratch("readme", "study");
    let n = run_page("docs/study.md", &dir);
    assert!(n >= 3, "docs/study.md lists {n} rubsim commands");
}
