//! `rubsim import-ross`: reads a rotor saved by ROSS (`Rotor.save`, TOML) and writes a
//! rubsim config whose rotor is complete and whose stator and contacts are a marked
//! template for the user (`rub_config::ross` holds the mapping and its refusals).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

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

/// A name usable as rubsim's case name (the rule of `name` in docs/config.md): ASCII
/// letters, digits, `-` and `_`, at most 64 characters.
fn case_name(stem: &str) -> String {
    let name: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .take(64)
        .collect();
    if name.is_empty() || name.starts_with('-') && name.chars().all(|c| c == '-') {
        "ross-rotor".to_string()
    } else {
        name
    }
}

/// Writes `text` to `path` through rub-io's temporary-file-and-rename path (fsynced,
/// renamed into place, folder fsynced), so a reader never sees a partial config.
fn write_atomically(path: &Path, text: &str) -> anyhow::Result<()> {
    let staged = rub_io::StagedFile::new(path)?;
    std::fs::write(staged.path(), text).with_context(|| format!("writing {}", path.display()))?;
    staged.commit()?;
    Ok(())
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
    let text = std::fs::read_to_string(&args.rotor)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", args.rotor.display())))?;
    let stem = args
        .rotor
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let options = rub_config::ross::RossImportOptions {
        name: args.name.clone().unwrap_or_else(|| case_name(&stem)),
        speed: speed.map(|(speed, _)| speed),
        source_name: args
            .rotor
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let import = rub_config::ross::import_ross(&text, &options)
        .map_err(|e| InputError(format!("{}: {e}", args.rotor.display())))?;
    // The rotor must validate on its own: check it with the template filled in.
    let filled = rub_config::ross::uncomment_template(&import.config_text);
    rub_config::parse_case(&filled).map_err(|e| {
        anyhow::anyhow!(
            "the imported rotor does not validate ({e}); please report this with the ROSS file"
        )
    })?;
    write_atomically(&args.output, &import.config_text)?;
    let shaft = import
        .rotor
        .shaft
        .as_ref()
        .expect("an imported rotor has a shaft");
    let elements: i64 = shaft.segments.iter().map(|s| s.elements.unwrap_or(1)).sum();
    println!(
        "imported {} (ROSS {}): {elements} {} shaft elements in {} segment(s), {} disk(s), {} support(s); \
         rotor length {} m",
        args.rotor.display(),
        import.ross_version,
        shaft.theory.as_deref().unwrap_or("timoshenko"),
        shaft.segments.len(),
        import.rotor.disks.len(),
        import.rotor.supports.len(),
        rub_config::ross::format_metres(import.node_stations.last().copied().unwrap_or(0.0)),
    );
    if !rub_config::ross::TESTED_ROSS_VERSIONS.contains(&import.ross_version.as_str()) {
        eprintln!(
            "rubsim: warning: the file was written by ROSS {}; the importer is tested on ROSS {}",
            import.ross_version,
            rub_config::ross::TESTED_ROSS_VERSIONS.join(", ")
        );
    }
    for note in &import.notes {
        eprintln!("rubsim: note: {note}");
    }
    println!(
        "wrote {}: fill in the stator and contacts in its \"TO FILL IN\" block, then run \
         `rubsim modes {}`",
        args.output.display(),
        args.output.display()
    );
    Ok(())
}
