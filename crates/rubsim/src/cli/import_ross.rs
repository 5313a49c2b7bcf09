//! `rubsim import-ross`: its arguments, the speed flag's check, the call of
//! [`rubsim::import_ross::execute`] and what it prints (the imported rotor, warnings and
//! notes on stderr, the next step).

use std::path::PathBuf;

use clap::Args;
use rubsim::import_ross::{execute, ImportRossOptions};
use rubsim::InputError;

/// Arguments of `rubsim import-ross`.
#[derive(Debug, Args)]
pub struct ImportRossArgs {
    /// Rotor file saved by ROSS (`rotor.save("rotor.toml")`).
    pub rotor: PathBuf,
    /// The rubsim config to write (TOML).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Case name written to the config (default: the ROSS file's stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Speed (rad/s) at which speed-dependent bearing and seal coefficients are
    /// evaluated, as the file's ROSS version does (docs/ross.md).
    #[arg(long, conflicts_with = "speed_rpm")]
    pub speed_rad_per_s: Option<f64>,
    /// The same speed in rpm.
    #[arg(long)]
    pub speed_rpm: Option<f64>,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
}

/// Runs `rubsim import-ross`.
pub fn run(args: ImportRossArgs) -> anyhow::Result<()> {
    rubsim::check_output_file(&args.output)?;
    if args.output.exists() && !args.force {
        return Err(InputError(format!(
            "{} exists; pass --force to overwrite it",
            args.output.display()
        ))
        .into());
    }
    let speed = match (args.speed_rad_per_s, args.speed_rpm) {
        (Some(speed), None) => Some((speed, "--speed-rad-per-s")),
        (None, Some(rpm)) => Some((rpm * std::f64::consts::PI / 30.0, "--speed-rpm")),
        _ => None,
    };
    if let Some((speed, flag)) = speed {
        if !speed.is_finite() || speed < 0.0 {
            return Err(InputError(format!("{flag} = {speed}: must be finite and >= 0")).into());
        }
    }
    let options = ImportRossOptions {
        name: args.name.clone(),
        speed: speed.map(|(speed, _)| speed),
    };
    let summary = execute(&args.rotor, &args.output, &options)?;
    println!(
        "imported {} (ROSS {}): {} {} shaft elements in {} segment(s), {} disk(s), {} support(s); \
         rotor length {} m",
        summary.rotor,
        summary.ross_version,
        summary.shaft_elements,
        summary.shaft_theory,
        summary.shaft_segments,
        summary.disks,
        summary.supports,
        summary.rotor_length_m,
    );
    if !summary.tested_version {
        eprintln!(
            "rubsim: warning: the file was written by ROSS {}; the importer is tested on ROSS {}",
            summary.ross_version,
            summary.tested_versions.join(", ")
        );
    }
    for note in &summary.notes {
        eprintln!("rubsim: note: {note}");
    }
    println!(
        "wrote {}: fill in the stator and contacts in its \"TO FILL IN\" block, then run \
         `rubsim modes {}`",
        summary.output, summary.output
    );
    Ok(())
}
