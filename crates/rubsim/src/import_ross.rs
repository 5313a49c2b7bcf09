//! `rubsim import-ross`: reads a rotor saved by ROSS (`Rotor.save`, TOML) and writes a
//! rubsim config whose rotor is complete and whose stator and contacts are a marked
//! template for the user (`rub_config::ross` holds the mapping and its refusals); returns
//! what was imported, which the binary prints.

use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use crate::InputError;

/// How [`execute`] imports a rotor, beyond the two paths.
#[derive(Debug, Clone, Default)]
pub struct ImportRossOptions {
    /// Case name written to the config (`None`: the ROSS file's stem, made a valid name).
    pub name: Option<String>,
    /// Speed (rad/s) at which speed-dependent bearing and seal coefficients are
    /// evaluated, as the file's ROSS version does (docs/ross.md).
    pub speed: Option<f64>,
}

/// What [`execute`] imported and wrote.
#[derive(Debug, Clone, Serialize)]
pub struct ImportRossSummary {
    /// The ROSS file read.
    pub rotor: String,
    /// The config written.
    pub output: String,
    /// The ROSS version that wrote the file.
    pub ross_version: String,
    /// Whether the importer is tested on that version.
    pub tested_version: bool,
    /// The ROSS versions the importer is tested on.
    pub tested_versions: Vec<String>,
    /// Shaft elements over all segments.
    pub shaft_elements: i64,
    /// The shaft's beam theory (`timoshenko`, …).
    pub shaft_theory: String,
    /// Shaft segments.
    pub shaft_segments: usize,
    /// Disks.
    pub disks: usize,
    /// Supports.
    pub supports: usize,
    /// Rotor length (m), as written in the config.
    pub rotor_length_m: String,
    /// What the importer changed or left out, one sentence each.
    pub notes: Vec<String>,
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

/// A rotor imported and checked, not yet written: the config text (stator and contacts
/// as a commented template) and what [`execute`] reports about it.
#[derive(Debug, Clone)]
pub struct ImportedRotor {
    /// The rubsim config `rubsim import-ross` writes.
    pub config_text: String,
    /// What was imported (`output` empty: nothing is written yet).
    pub summary: ImportRossSummary,
}

/// Imports the ROSS rotor file `rotor` and checks that the rotor validates with the
/// template filled in, writing nothing: the conversion of [`execute`], which the Python
/// package's `import_ross` calls too.
pub fn import(rotor: &Path, options: &ImportRossOptions) -> anyhow::Result<ImportedRotor> {
    if let Some(speed) = options.speed {
        if !speed.is_finite() || speed < 0.0 {
            return Err(InputError(format!(
                "speed_rad_per_s = {speed}: must be finite and >= 0"
            ))
            .into());
        }
    }
    let text = std::fs::read_to_string(rotor)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", rotor.display())))?;
    let stem = rotor
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let import_options = rub_config::ross::RossImportOptions {
        name: options.name.clone().unwrap_or_else(|| case_name(&stem)),
        speed: options.speed,
        source_name: rotor
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let import = rub_config::ross::import_ross(&text, &import_options)
        .map_err(|e| InputError(format!("{}: {e}", rotor.display())))?;
    // The rotor must validate on its own: check it with the template filled in.
    let filled = rub_config::ross::uncomment_template(&import.config_text);
    rub_config::parse_case(&filled).map_err(|e| {
        anyhow::anyhow!(
            "the imported rotor does not validate ({e}); please report this with the ROSS file"
        )
    })?;
    let shaft = import.rotor.shaft.as_ref().ok_or_else(|| {
        anyhow::anyhow!("the imported rotor has no shaft; please report this with the ROSS file")
    })?;
    let tested = rub_config::ross::TESTED_ROSS_VERSIONS;
    let summary = ImportRossSummary {
        rotor: rotor.display().to_string(),
        output: String::new(),
        tested_version: tested.contains(&import.ross_version.as_str()),
        tested_versions: tested.iter().map(|v| v.to_string()).collect(),
        ross_version: import.ross_version.clone(),
        shaft_elements: shaft.segments.iter().map(|s| s.elements.unwrap_or(1)).sum(),
        shaft_theory: shaft.theory.as_deref().unwrap_or("timoshenko").to_string(),
        shaft_segments: shaft.segments.len(),
        disks: import.rotor.disks.len(),
        supports: import.rotor.supports.len(),
        rotor_length_m: rub_config::ross::format_metres(
            import.node_stations.last().copied().unwrap_or(0.0),
        ),
        notes: import.notes.clone(),
    };
    Ok(ImportedRotor {
        config_text: import.config_text,
        summary,
    })
}

/// Imports the ROSS rotor file `rotor` ([`import`]), writes the config to `output`
/// (replacing a file there: the caller refuses one it may not replace) and returns what
/// it imported.
pub fn execute(
    rotor: &Path,
    output: &Path,
    options: &ImportRossOptions,
) -> anyhow::Result<ImportRossSummary> {
    let imported = import(rotor, options)?;
    write_atomically(output, &imported.config_text)?;
    let mut summary = imported.summary;
    summary.output = output.display().to_string();
    Ok(summary)
}
