//! HDF5 files written atomically: created under a temporary name beside the
//! target and renamed into place by [`AtomicFile::finish`], so a crash never
//! leaves a half-written file under the real name. Every dataset gets a `units`
//! attribute; the root gets the provenance (resolved config, version, command).

use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use ndarray::{Array1, Array2};

use crate::IoError;

/// What made a file: written to the root group of every output file.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// `rubsim` package version.
    pub version: String,
    /// The command line, space-joined.
    pub command_line: String,
    /// The subcommand (`modes`, …).
    pub command: String,
    /// Case name from the config.
    pub case_name: String,
    /// The resolved config (every default written out), TOML.
    pub resolved_config: String,
    /// The config text as given, TOML.
    pub source_config: String,
}

/// A file being written under a temporary name.
pub struct AtomicFile {
    file: Option<hdf5::File>,
    temporary: PathBuf,
    target: PathBuf,
}

fn h5_error(path: &Path, error: hdf5::Error) -> IoError {
    IoError::Hdf5 {
        path: path.display().to_string(),
        message: error.to_string(),
    }
}

impl AtomicFile {
    /// Starts `target`; refuses an existing file unless `force`.
    pub fn create(target: &Path, force: bool) -> Result<Self, IoError> {
        if target.exists() && !force {
            return Err(IoError::Exists {
                path: target.display().to_string(),
            });
        }
        let file_name = target
            .file_name()
            .ok_or_else(|| IoError::BadPath {
                path: target.display().to_string(),
            })?
            .to_string_lossy()
            .to_string();
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !parent.is_dir() {
            return Err(IoError::BadPath {
                path: target.display().to_string(),
            });
        }
        let temporary = parent.join(format!(".{file_name}.partial-{}", std::process::id()));
        let file = hdf5::File::create(&temporary).map_err(|e| h5_error(&temporary, e))?;
        Ok(Self {
            file: Some(file),
            temporary,
            target: target.to_path_buf(),
        })
    }

    /// The open file.
    pub fn file(&self) -> &hdf5::File {
        self.file.as_ref().expect("open until finish")
    }

    /// Path being written (temporary).
    pub fn temporary_path(&self) -> &Path {
        &self.temporary
    }

    /// Writes the provenance attributes to the root group.
    pub fn write_provenance(&self, provenance: &Provenance) -> Result<(), IoError> {
        let root = self.file();
        for (name, value) in [
            ("rubsim_version", provenance.version.as_str()),
            ("command_line", provenance.command_line.as_str()),
            ("command", provenance.command.as_str()),
            ("case_name", provenance.case_name.as_str()),
            ("resolved_config_toml", provenance.resolved_config.as_str()),
            ("source_config_toml", provenance.source_config.as_str()),
        ] {
            write_string_attr(root, name, value).map_err(|e| h5_error(&self.temporary, e))?;
        }
        Ok(())
    }

    /// Closes the file and renames it to its target.
    pub fn finish(mut self) -> Result<PathBuf, IoError> {
        let file = self.file.take().expect("open until finish");
        file.close().map_err(|e| h5_error(&self.temporary, e))?;
        std::fs::rename(&self.temporary, &self.target).map_err(|e| IoError::Rename {
            from: self.temporary.display().to_string(),
            to: self.target.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(self.target.clone())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Abandoned (an error on the way): remove the partial file.
        if let Some(file) = self.file.take() {
            drop(file);
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// A scalar string attribute.
pub fn write_string_attr(location: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let value: VarLenUnicode = value
        .replace('\0', " ")
        .parse()
        .map_err(|e| hdf5::Error::from(format!("attribute {name}: {e:?}")))?;
    location
        .new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&value)
}

/// A 1-D float dataset with its unit.
pub fn write_vector(
    group: &hdf5::Group,
    name: &str,
    values: &[f64],
    units: &str,
) -> hdf5::Result<()> {
    let data = Array1::from(values.to_vec());
    let dataset = group.new_dataset_builder().with_data(&data).create(name)?;
    write_string_attr(&dataset, "units", units)
}

/// A 2-D float dataset (row-major `rows × cols`) with its unit.
pub fn write_matrix(
    group: &hdf5::Group,
    name: &str,
    rows: usize,
    cols: usize,
    values: &[f64],
    units: &str,
) -> hdf5::Result<()> {
    let data = Array2::from_shape_vec((rows, cols), values.to_vec())
        .map_err(|e| hdf5::Error::from(format!("dataset {name}: {e}")))?;
    let dataset = group.new_dataset_builder().with_data(&data).create(name)?;
    write_string_attr(&dataset, "units", units)
}

/// A 1-D string dataset (labels), unit "1".
pub fn write_strings(group: &hdf5::Group, name: &str, values: &[String]) -> hdf5::Result<()> {
    let converted: Vec<VarLenUnicode> = values
        .iter()
        .map(|v| v.parse().expect("strings without NUL convert"))
        .collect();
    let data = Array1::from(converted);
    let dataset = group.new_dataset_builder().with_data(&data).create(name)?;
    write_string_attr(&dataset, "units", "1")
}

/// Maps an HDF5 error on `path` into [`IoError`].
pub fn map_error(path: &Path) -> impl Fn(hdf5::Error) -> IoError + '_ {
    move |error| h5_error(path, error)
}

/// A 3-D float dataset (row-major) with its unit.
pub fn write_array3(
    group: &hdf5::Group,
    name: &str,
    shape: (usize, usize, usize),
    values: &[f64],
    units: &str,
) -> hdf5::Result<()> {
    let data = ndarray::Array3::from_shape_vec(shape, values.to_vec())
        .map_err(|e| hdf5::Error::from(format!("dataset {name}: {e}")))?;
    let dataset = group.new_dataset_builder().with_data(&data).create(name)?;
    write_string_attr(&dataset, "units", units)
}
