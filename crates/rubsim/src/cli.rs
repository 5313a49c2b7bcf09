//! The command line of the `rubsim` binary: one module per subcommand with its clap
//! arguments, the `run` function that calls the library's pipeline (`rubsim::<command>`)
//! and prints its summary as a table or as `--json`, and the arguments every computing
//! subcommand shares (with the default output path). Nothing here computes or writes a
//! result.

pub mod branches;
pub mod import_ross;
pub mod modes;
pub mod regions;
pub mod signals;
pub mod simulate;
pub mod sweep;
mod sweep_steady;
mod sweep_table;
mod transient;

use std::path::PathBuf;

use rubsim::{
    check_figures, check_output_file, check_replaceable, command_line, figure_patterns, load_case,
    InputError, RunOptions,
};

/// The library's run options from the command line's shared arguments.
pub fn run_options(common: &CommonArgs) -> RunOptions {
    RunOptions {
        force: common.force,
        figures: !common.no_figure,
        command_line: command_line(),
    }
}

/// Prints `summary` on stdout: as `--json` when `json`, else as its `table`.
pub fn print_json_or_table<S: serde::Serialize>(
    summary: &S,
    json: bool,
    table: impl FnOnce(&S),
) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        table(summary);
    }
    Ok(())
}

/// Prints a pipeline's warnings on stderr, one line each.
pub fn print_warnings(warnings: &[String]) {
    for warning in warnings {
        eprintln!("rubsim: warning: {warning}");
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
    /// Calls the library's `pipeline` of a subcommand that takes no arguments of its
    /// own: loads the case, picks the output path of `command` (an existing file refused
    /// unless `--force`) and passes both with the run options.
    pub fn run_on_case<S>(
        &self,
        command: &str,
        pipeline: impl FnOnce(&rub_config::Case, &std::path::Path, &RunOptions) -> anyhow::Result<S>,
    ) -> anyhow::Result<S> {
        let case = load_case(self.config.as_ref())?;
        let output = self.output_path(&case.name, command, false)?;
        pipeline(&case, &output, &run_options(self))
    }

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
        if self.force {
            check_replaceable(&output)?;
        }
        // A map continued with --resume redraws its own figures; otherwise an existing
        // figure is refused now, before any computation, unless --force.
        let resuming = allow_existing && output.exists() && !self.force;
        if !self.no_figure && !resuming {
            check_figures(&output, figure_patterns(command), self.force)?;
        }
        Ok(output)
    }
}
