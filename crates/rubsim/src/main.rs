//! The `rubsim` binary: parses the command line, loads and validates the config,
//! calls the engines and the file writers, and prints. It is the only crate that
//! prints. Exit codes: 0 success, 1 failure while running, 2 bad input (config or
//! arguments), 130 / 143 stopped by SIGINT / SIGTERM (see [`signals`]).

mod branches;
mod import_ross;
mod modes;
mod regions;
mod signals;
mod simulate;
mod sweep;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Rotor–stator rub simulator: modes, dry-friction whirl/whip regions, time
/// integration with contact, and speed sweeps.
#[derive(Debug, Parser)]
#[command(name = "rubsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Natural frequencies and Campbell diagram of the rotor alone, the stator alone
    /// and the pinned system (rotor and stator locked at the contact stations).
    Modes(modes::ModesArgs),
    /// Analytic dry-friction whirl bands, whip and mixed solutions, μ × W and spin
    /// maps (physics.md §2), for rigid or linearly compliant contact.
    Regions(regions::RegionsArgs),
    /// Nonlinear time integration with Hunt–Crossley-family contact and Coulomb
    /// friction; names the motion (no contact, rub, whirl, whip) at each contact.
    Simulate(simulate::SimulateArgs),
    /// Speed-up/speed-down sweeps over a parameter grid, in parallel: regimes per speed,
    /// jump-up/jump-down and hysteresis, beside the analytic prediction.
    Sweep(sweep::SweepArgs),
    /// Join shard files of one sweep map (`rubsim sweep --shard i/N`).
    Merge(sweep::MergeArgs),
    /// Convert a rotor saved by ROSS (`Rotor.save`, TOML) into a rubsim config whose
    /// stator and contacts are left for you to fill in.
    ImportRoss(import_ross::ImportRossArgs),
    /// Steady whirl and whip of the compliant contact model traced in spin, with their
    /// stability, folds and Hopf points: predicted jump-up, jump-down and hysteresis.
    Branches(branches::BranchesArgs),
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

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let _ = error.print();
            return match error.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                    ExitCode::SUCCESS
                }
                _ => ExitCode::from(2),
            };
        }
    };
    if let Err(error) = signals::install() {
        eprintln!("rubsim: error: {error:#}");
        return ExitCode::from(1);
    }
    let result = match cli.command {
        Command::Modes(args) => modes::run(args),
        Command::Regions(args) => regions::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => sweep::merge(args),
        Command::ImportRoss(args) => import_ross::run(args),
        Command::Branches(args) => branches::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            if let Some(interrupted) = error.downcast_ref::<signals::Interrupted>() {
                eprintln!("rubsim: {interrupted}");
                return ExitCode::from(interrupted.code);
            }
            eprintln!("rubsim: error: {error:#}");
            if error.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
