//! The `rubsim` library: the subcommands' engines-to-file pipelines, shared by the
//! `rubsim` binary and by the Python package (`python/`, which returns the same results
//! as Python objects). Each subcommand module has an `execute` function that computes,
//! writes the HDF5 file (and figures) and returns the summary; the library prints
//! nothing. The binary's `src/cli/` modules parse the command line, call these
//! functions, print the summaries (tables or `--json`) and choose the exit code;
//! [`signals`] is the state both share: the binary's handler records each signal
//! there and hands [`signals::STOP`] to a sweep, and a pipeline sets the resume hint the
//! handler prints.

pub mod branches;
pub mod branches_autonomous;
pub mod branches_periodic;
pub mod branches_periodic_param;
pub mod import_ross;
pub mod map_model;
pub mod modes;
pub mod regions;
pub mod signals;
pub mod simulate;
pub mod sweep;
pub mod transient;

use std::path::PathBuf;

/// What every `execute` function needs beyond the case and the output path.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Overwrite an existing output file.
    pub force: bool,
    /// Write the PNG figures beside the file.
    pub figures: bool,
    /// Recorded in the file's provenance (`command_line` attribute).
    pub command_line: String,
}

/// The figure `<stem><suffix>` beside the file `output` (`<stem>.h5`).
pub(crate) fn figure_beside(output: &std::path::Path, suffix: &str) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    output.with_file_name(format!("{stem}{suffix}"))
}

/// What a pipeline wrote: its case's name, the HDF5 file and the figures beside it, the
/// first keys of its `--json` summary.
#[derive(Debug, Default, serde::Serialize)]
pub struct Written {
    /// The case's name.
    pub case: String,
    /// The HDF5 file.
    pub output: String,
    /// The PNG figures, in the order they were written.
    pub figures: Vec<String>,
    /// What each figure drew where (its path and layout), for the image tests.
    #[serde(skip)]
    pub figure_layouts: Vec<(String, rub_io::figures::Layout)>,
}

impl Written {
    /// The HDF5 file `output` of case `case`, no figure yet.
    pub fn new(case: &str, output: &std::path::Path) -> Self {
        Self {
            case: case.to_string(),
            output: output.display().to_string(),
            ..Self::default()
        }
    }

    /// Records the figure `png` with what it drew where.
    pub fn add_figure(&mut self, png: &std::path::Path, layout: rub_io::figures::Layout) {
        self.figures.push(png.display().to_string());
        self.figure_layouts
            .push((png.display().to_string(), layout));
    }
}

impl RunOptions {
    /// The provenance of `command` run on `case`: the package version, this command
    /// line, the case's name, its resolved and its source config.
    pub fn provenance(&self, command: &str, case: &rub_config::Case) -> rub_io::Provenance {
        rub_io::Provenance {
            version: env!("CARGO_PKG_VERSION").to_string(),
            command_line: self.command_line.clone(),
            command: command.into(),
            case_name: case.name.clone(),
            resolved_config: rub_config::resolved_toml(case),
            source_config: case.source.clone(),
        }
    }

    /// Creates `output` (refused when it exists, unless `force`) with the provenance of
    /// `command` run on `case`.
    pub fn create_output(
        &self,
        command: &str,
        case: &rub_config::Case,
        output: &std::path::Path,
    ) -> Result<rub_io::AtomicFile, rub_io::IoError> {
        let file = rub_io::AtomicFile::create(output, self.force)?;
        file.write_provenance(&self.provenance(command, case))?;
        Ok(file)
    }
}

/// The figures a command writes beside `<stem>.h5`, as (text after the stem, ending):
/// a file `<stem><prefix>…<ending>` is one of them (`…` any text, or none).
pub fn figure_patterns(command: &str) -> &'static [(&'static str, &'static str)] {
    match command {
        "modes" => &[("-campbell", ".png")],
        "regions" => &[("-mu-map", ".png"), ("-spin-map", ".png")],
        "simulate" => &[
            ("-orbit", ".png"),
            ("-spectrum", ".png"),
            ("-forces", ".png"),
        ],
        "sweep" | "merge" => &[
            ("-precession", ".png"),
            ("-amplitude", ".png"),
            ("-cascade-g", ".png"),
            ("-regimes", ".png"),
        ],
        "branches" => &[("", ".png")],
        _ => &[],
    }
}

/// Refuses (exit 2) an existing figure of `output` unless `force`, and with `force`
/// one that is not a regular file (a FIFO, a device node, a directory).
pub fn check_figures(
    output: &std::path::Path,
    patterns: &[(&str, &str)],
    force: bool,
) -> anyhow::Result<()> {
    let Some(stem) = output.file_stem().map(|s| s.to_string_lossy().to_string()) else {
        return Ok(());
    };
    let parent = output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    let mut found: Vec<PathBuf> = entries
        .flatten()
        .filter(|entry| {
            let name = entry.file_name().to_string_lossy().to_string();
            patterns.iter().any(|(prefix, ending)| {
                let head = format!("{stem}{prefix}");
                let exact = prefix.is_empty() && name == format!("{stem}{ending}");
                let figure = !prefix.is_empty()
                    && name.len() >= head.len() + ending.len()
                    && name.starts_with(&head)
                    && name.ends_with(ending)
                    && !name.ends_with(".h5");
                exact || figure
            })
        })
        .map(|entry| entry.path())
        .collect();
    found.sort();
    for path in &found {
        if !force {
            return Err(InputError(format!(
                "{} exists (a figure of {}); pass --force to overwrite it, or --no-figure",
                path.display(),
                output.display()
            ))
            .into());
        }
        check_replaceable(path)?;
    }
    Ok(())
}

/// Refuses (exit 2) to replace an existing path that is not a regular file: `--force`
/// replaces files, never a FIFO, a device node or a socket.
pub fn check_replaceable(path: &std::path::Path) -> anyhow::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if !meta.file_type().is_file() && !meta.file_type().is_symlink() => {
            Err(InputError(format!(
                "{}: not a regular file; --force replaces only regular files",
                path.display()
            ))
            .into())
        }
        Ok(meta) if meta.file_type().is_symlink() && !path.is_file() && path.exists() => {
            Err(InputError(format!(
                "{}: a link to something that is not a regular file; --force replaces only \
                 regular files",
                path.display()
            ))
            .into())
        }
        _ => Ok(()),
    }
}

/// Refuses, before any work, an output path that is a directory or whose directory
/// does not exist (exit 2).
pub fn check_output_file(output: &std::path::Path) -> anyhow::Result<()> {
    if output.is_dir() {
        return Err(InputError(format!(
            "output {}: is a directory; give a file path, e.g. {}",
            output.display(),
            output.join("map.h5").display()
        ))
        .into());
    }
    let parent = output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if !parent.is_dir() {
        return Err(InputError(format!(
            "output {}: directory {} does not exist",
            output.display(),
            parent.display()
        ))
        .into());
    }
    check_name_length(output)?;
    Ok(())
}

/// Longest text added to an output's file name by its temporaries and figures
/// (`.<name>.partial-<pid>.spare`, `.<stem>-cascade-g<i>-<dir>.png.partial-<pid>.png`).
const LONGEST_ADDITION: usize = 64;

/// Refuses (exit 2), before any work, an output name that the file system cannot hold
/// together with its temporaries: a probe file of the longest such name is created
/// and removed in the output's directory.
fn check_name_length(output: &std::path::Path) -> anyhow::Result<()> {
    let Some(name) = output.file_name() else {
        return Ok(());
    };
    let parent = output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let probe = parent.join(format!(
        ".{}{}",
        name.to_string_lossy(),
        "~".repeat(LONGEST_ADDITION - 1)
    ));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(error) if error.raw_os_error() == Some(36) => Err(InputError(format!(
            "output {}: the name ({} bytes) is too long for its file system once rubsim's \
             temporary and figure names ({} more bytes) are added",
            output.display(),
            name.len(),
            LONGEST_ADDITION
        ))
        .into()),
        Err(_) => Ok(()),
    }
}

/// The worker threads of `--threads`: the count given (0 refused), or one per
/// available core.
pub(crate) fn thread_count(threads: Option<usize>) -> Result<usize, InputError> {
    match threads {
        Some(0) => Err(InputError("--threads 0: must be >= 1".into())),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)),
    }
}

/// An error that is the user's input (exit code 2) rather than a failure (exit 1).
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Loads the config at `path`, or the embedded default case.
pub fn load_case(path: Option<&PathBuf>) -> anyhow::Result<rub_config::Case> {
    let result = match path {
        Some(path) => {
            rub_config::load_case(path).map_err(|e| InputError(format!("{}: {e}", path.display())))
        }
        None => rub_config::parse_case(rub_config::DEFAULT_CASE)
            .map_err(|e| InputError(format!("embedded default case: {e}"))),
    };
    Ok(result?)
}

/// The command line as one string, for provenance.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}
