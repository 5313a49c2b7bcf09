//! The `rubsim` binary: parses the command line (one module of [`cli`] per
//! subcommand), calls the library's pipelines (`rubsim::<command>::execute`), prints
//! their summaries and chooses the exit code. It is the only part of the workspace that
//! prints. Exit codes: 0 success, 1 failure while running, 2 bad input (config or
//! arguments), 130 / 143 stopped by SIGINT / SIGTERM (see [`signals`], [`rubsim::signals`]).

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use cli::{branches, import_ross, modes, regions, signals, simulate, sweep};
use rubsim::InputError;

mod cli;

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
    // A signal during the command's last write: its handler is stopping the process.
    if result.is_ok() {
        signals::stop_if_signalled();
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            if let Some(interrupted) = error.downcast_ref::<rubsim::signals::Interrupted>() {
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
