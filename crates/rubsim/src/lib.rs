//! The `rubsim` library: the subcommands' engines-to-file pipelines, shared by the
//! `rubsim` binary (which parses the command line and prints) and by the Python package
//! (`python/`, which returns the same results as Python objects). Each subcommand module
//! has an `execute` function that computes, writes the HDF5 file (and figures) and
//! returns the summary the binary prints; nothing here prints except the `run`
//! functions, which the binary calls.

pub mod branches;
pub mod import_ross;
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

impl RunOptions {
    /// The options of the command line's shared arguments.
    pub fn from_common(common: &CommonArgs) -> Self {
        Self {
            force: common.force,
            figures: !common.no_figure,
            command_line: command_line(),
        }
    }
}

/// The arguments every computing subcommand shares.
#[derive(Debug, clap::Args)]
pub struct CommonArgs {
    /// Config file (TOML). Without one, the embedded default case (black-case-a).
    pub config: Option<PathBuf>,
    /// Output HDF5 file; default `rubsim-out/<case>-<command>.h5`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Print a JSON summary on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Do not write the PNG figures.
    #[arg(long)]
    pub no_figure: bool,
}

impl CommonArgs {
    /// The output path (default `rubsim-out/<case>-<command>.h5`), refusing an existing
    /// file unless `--force` (or `allow_existing`).
    pub fn output_path(
        &self,
        case_name: &str,
        command: &str,
        allow_existing: bool,
    ) -> anyhow::Result<PathBuf> {
        let output = match &self.output {
            Some(path) => path.clone(),
            None => {
                // The validated case name is one plain file-name component; checked
                // again here so the default path can never leave rubsim-out/.
                let file_name = format!("{case_name}-{command}.h5");
                let mut components = std::path::Path::new(&file_name).components();
                if !matches!(
                    (components.next(), components.next()),
                    (Some(std::path::Component::Normal(_)), None)
                ) {
                    return Err(InputError(format!(
                        "name = {case_name:?}: must be a plain file name (the default output is \
                         rubsim-out/<name>-{command}.h5); or give -o"
                    ))
                    .into());
                }
                std::fs::create_dir_all("rubsim-out")
                    .map_err(|e| anyhow::anyhow!("creating rubsim-out: {e}"))?;
                PathBuf::from("rubsim-out").join(file_name)
            }
        };
        check_output_file(&output)?;
        if output.exists() && !self.force && !allow_existing {
            return Err(InputError(format!(
                "{} exists; pass --force to overwrite it",
                output.display()
            ))
            .into());
        }
        Ok(output)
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
    Ok(())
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
