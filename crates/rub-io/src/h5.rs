//! Every output file written atomically: created under a temporary name beside the
//! target (`.<name>.partial-<pid>`, `.<name>.partial-<pid>.png` for figures), every
//! HDF5 object closed, the bytes fsynced, renamed into place, then the directory
//! fsynced ([`AtomicFile::finish`], [`StagedFile::commit`]). So a crash, a signal or a
//! full disk never leaves a half-written file under the real name: the previous
//! complete file stays until the new one is whole on disk, and a failed write removes
//! its temporary file. Every dataset gets a `units` attribute; the root gets the
//! provenance (resolved config, version, command). Every HDF5 file is sealed before its
//! rename: a CRC-64 of its bytes in its user block ([`crate::seal`]), checked before it
//! is read.
//!
//! Signals: every write holds one process-wide lock from its temporary file's creation
//! to its rename (or removal); [`quiesce_writes`] takes that lock and removes the spare
//! generations of appended maps (`crate::sweep::MapAppender`, `.<name>.partial-<pid>`
//! kept between appends), so a signal handler that holds it knows no temporary file
//! exists and none will be started.
//!
//! Fault injection (for `crates/rubsim/tests/rubsim/faults.rs` and the fault table of
//! docs/validation.md; documented in docs/output.md, never set it in production):
//! `RUBSIM_FAULT=abort-after-rename:N` aborts the process (no destructors, no atexit)
//! right after the N-th output's rename; `RUBSIM_FAULT=abort-before-rename:N` aborts it
//! while the N-th output exists only under its temporary name (a `kill -9` in the middle
//! of that write: the final name untouched, the temporary left for the next run);
//! `RUBSIM_FAULT=fail-before-rename:N` makes the N-th output fail like a full disk just
//! before its rename; `RUBSIM_FAULT=pause-before-rename:N` holds the N-th output under
//! its temporary name, the write lock held, until a signal handler asks for the lock
//! ([`quiesce_writes`]) or 60 s have passed, so a test can signal the process in the
//! middle of that write.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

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

/// Held by every write from its temporary file's creation to its rename or removal.
static WRITE_LOCK: Mutex<()> = Mutex::new(());

/// Outputs finished so far by this process (the fault-injection counter).
static FINISHED_OUTPUTS: AtomicUsize = AtomicUsize::new(0);

/// Set by [`quiesce_writes`] before it waits for the write lock (ends the
/// `pause-before-rename` fault).
static QUIESCING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Spare files kept between writes (the previous generation of an appended map), removed
/// by [`quiesce_writes`].
static SPARES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Records `path` as a spare file for [`quiesce_writes`] to remove.
pub(crate) fn register_spare(path: &Path) {
    let mut spares = SPARES.lock().unwrap_or_else(|p| p.into_inner());
    spares.push(path.to_path_buf());
}

/// Forgets a spare file registered with [`register_spare`].
pub(crate) fn unregister_spare(path: &Path) {
    let mut spares = SPARES.lock().unwrap_or_else(|p| p.into_inner());
    spares.retain(|p| p != path);
}

pub(crate) fn write_lock() -> MutexGuard<'static, ()> {
    WRITE_LOCK
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Waits until no output is being written and keeps new writes from starting while the
/// guard lives, and removes the spare generations of appended maps: a signal handler
/// holding it may exit knowing no temporary file exists (the files under their final
/// names are complete). Do not call it on a thread that is writing an output (it would
/// wait for itself).
pub fn quiesce_writes() -> MutexGuard<'static, ()> {
    QUIESCING.store(true, Ordering::SeqCst);
    let guard = write_lock();
    let spares = SPARES.lock().unwrap_or_else(|p| p.into_inner());
    for spare in spares.iter() {
        let _ = std::fs::remove_file(spare);
    }
    guard
}

/// The injected fault `RUBSIM_FAULT=<kind>:<n>` if it names `kind`.
fn fault_at(kind: &str) -> Option<usize> {
    let text = std::env::var("RUBSIM_FAULT").ok()?;
    let (name, n) = text.split_once(':')?;
    (name == kind).then(|| n.trim().parse().ok()).flatten()
}

/// `.<name>.partial-<pid><suffix>` beside `target`, refusing a path without a file name
/// or whose directory does not exist.
pub(crate) fn temporary_beside(target: &Path, suffix: &str) -> Result<PathBuf, IoError> {
    let bad = || IoError::BadPath {
        path: target.display().to_string(),
    };
    let file_name = target
        .file_name()
        .ok_or_else(bad)?
        .to_string_lossy()
        .to_string();
    if target.is_dir() {
        return Err(bad());
    }
    let parent = parent_dir(target);
    if !parent.is_dir() {
        return Err(bad());
    }
    Ok(parent.join(format!(
        ".{file_name}.partial-{}{suffix}",
        std::process::id()
    )))
}

pub(crate) fn parent_dir(target: &Path) -> &Path {
    target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

pub(crate) fn os_error(path: &Path, action: &str, error: std::io::Error) -> IoError {
    IoError::Os {
        path: path.display().to_string(),
        action: action.to_string(),
        message: error.to_string(),
    }
}

/// fsyncs the closed temporary file, renames it onto `target`, fsyncs the directory.
/// The temporary file is the caller's to remove if this fails.
pub(crate) fn sync_and_rename(temporary: &Path, target: &Path) -> Result<(), IoError> {
    let serial = FINISHED_OUTPUTS.fetch_add(1, Ordering::SeqCst) + 1;
    std::fs::File::open(temporary)
        .and_then(|f| f.sync_all())
        .map_err(|e| os_error(temporary, "fsync", e))?;
    if fault_at("abort-before-rename") == Some(serial) {
        std::process::abort();
    }
    if fault_at("pause-before-rename") == Some(serial) {
        let start = std::time::Instant::now();
        while !QUIESCING.load(Ordering::SeqCst)
            && start.elapsed() < std::time::Duration::from_secs(60)
        {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }
    if fault_at("fail-before-rename") == Some(serial) {
        return Err(os_error(
            temporary,
            "write",
            std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "No space left on device (injected by RUBSIM_FAULT)",
            ),
        ));
    }
    std::fs::rename(temporary, target).map_err(|e| IoError::Rename {
        from: temporary.display().to_string(),
        to: target.display().to_string(),
        message: e.to_string(),
    })?;
    if fault_at("abort-after-rename") == Some(serial) {
        std::process::abort();
    }
    let parent = parent_dir(target);
    std::fs::File::open(parent)
        .and_then(|d| d.sync_all())
        .map_err(|e| os_error(parent, "fsync", e))?;
    Ok(())
}

/// Temporary files beside `target` left by processes that are no longer running (no
/// `/proc/<pid>`), removed; returns the removed paths. They are the target's own
/// (`.<name>.partial-<pid>`, and `.<name>.partial-<pid>.spare`, the previous generation
/// of an appended map between its link and rename) and its figures'
/// (`.<stem>-….png.partial-<pid>.png`).
/// Without `/proc` (not Linux) nothing is removed.
pub fn remove_stale_temporaries(target: &Path) -> Result<Vec<PathBuf>, IoError> {
    let Some(file_name) = target.file_name() else {
        return Ok(Vec::new());
    };
    if !Path::new("/proc/self").exists() {
        return Ok(Vec::new());
    }
    let prefix = format!(".{}.partial-", file_name.to_string_lossy());
    let figure_prefix = format!(
        ".{}-",
        target
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default()
    );
    let parent = parent_dir(target);
    let entries = match std::fs::read_dir(parent) {
        Ok(entries) => entries,
        Err(_) => return Ok(Vec::new()),
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let rest = match name.strip_prefix(&prefix) {
            Some(rest) => rest,
            None if name.starts_with(&figure_prefix) => match name.split_once(".png.partial-") {
                Some((_, rest)) => rest,
                None => continue,
            },
            None => continue,
        };
        // `<pid>`, then nothing, `.spare` or the target's own extension (a staged
        // figure `.png`, a staged config `.toml`).
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let (pid_text, tail) = rest.split_at(digits);
        let extension = Path::new(&name)
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        if !(tail.is_empty() || tail == ".spare" || tail == ".png" || tail == extension) {
            continue;
        }
        let Ok(pid) = pid_text.parse::<u32>() else {
            continue;
        };
        if pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let path = entry.path();
        std::fs::remove_file(&path).map_err(|e| os_error(&path, "remove", e))?;
        removed.push(path);
    }
    removed.sort();
    Ok(removed)
}

/// A non-HDF5 output (a figure) being written under a temporary name: write to
/// [`StagedFile::path`], then [`StagedFile::commit`]. Dropped without commit, it
/// removes the temporary file.
pub struct StagedFile {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
    _lock: MutexGuard<'static, ()>,
}

impl StagedFile {
    /// Starts `target` (overwriting it at commit). The temporary name keeps the
    /// target's extension, which the PNG encoder reads.
    pub fn new(target: &Path) -> Result<Self, IoError> {
        let suffix = target
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        // Temporaries of dead processes (a kill -9) go with the next write beside them.
        let _ = remove_stale_temporaries(target);
        let lock = write_lock();
        let temporary = temporary_beside(target, &suffix)?;
        Ok(Self {
            temporary,
            target: target.to_path_buf(),
            committed: false,
            _lock: lock,
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.temporary
    }

    /// fsyncs and renames the written file onto its target.
    pub fn commit(mut self) -> Result<(), IoError> {
        let result = sync_and_rename(&self.temporary, &self.target);
        self.committed = result.is_ok();
        result
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// An HDF5 file being written under a temporary name. Every group and dataset taken
/// from [`AtomicFile::file`] must be dropped before [`AtomicFile::finish`]: the file is
/// opened with the *semi* close degree, so finishing with an object still open is an
/// error rather than a close deferred past the rename.
pub struct AtomicFile {
    file: Option<hdf5::File>,
    temporary: PathBuf,
    target: PathBuf,
    finished: bool,
    _lock: MutexGuard<'static, ()>,
}

pub(crate) fn h5_error(path: &Path, error: hdf5::Error) -> IoError {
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
        // Temporaries of dead processes (a kill -9) go with the next write beside them.
        let _ = remove_stale_temporaries(target);
        let lock = write_lock();
        let temporary = temporary_beside(target, "")?;
        let file = hdf5::File::with_options()
            .with_fapl(|fapl| fapl.fclose_degree(hdf5::file::FileCloseDegree::Semi))
            .with_fcpl(|fcpl| fcpl.userblock(crate::seal::USERBLOCK))
            .create(&temporary)
            .map_err(|e| h5_error(&temporary, e));
        let file = match file {
            Ok(file) => file,
            Err(error) => {
                let _ = std::fs::remove_file(&temporary);
                return Err(error);
            }
        };
        Ok(Self {
            file: Some(file),
            temporary,
            target: target.to_path_buf(),
            finished: false,
            _lock: lock,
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
        let p = provenance;
        for (name, value) in [
            ("rubsim_version", &p.version),
            ("command_line", &p.command_line),
            ("command", &p.command),
            ("case_name", &p.case_name),
            ("resolved_config_toml", &p.resolved_config),
            ("source_config_toml", &p.source_config),
        ] {
            write_string_attr(root, name, value).map_err(|e| h5_error(&self.temporary, e))?;
        }
        Ok(())
    }

    /// Closes the file (failing if any object in it is still open), fsyncs it, renames
    /// it to its target and fsyncs the directory. On failure the temporary file is
    /// removed and the previous file under the target name is untouched.
    pub fn finish(mut self) -> Result<PathBuf, IoError> {
        let file = self.file.take().expect("open until finish");
        file.close().map_err(|e| h5_error(&self.temporary, e))?;
        crate::seal::seal(&self.temporary)?;
        sync_and_rename(&self.temporary, &self.target)?;
        self.finished = true;
        Ok(self.target.clone())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Abandoned (an error on the way) or failed to finish: remove the partial file.
        drop(self.file.take());
        if !self.finished {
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
    let converted = values
        .iter()
        .map(|v| {
            v.parse::<VarLenUnicode>()
                .map_err(|e| hdf5::Error::from(format!("dataset {name}: {v:?}: {e:?}")))
        })
        .collect::<hdf5::Result<Vec<_>>>()?;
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

/// Writes the root group of `output` with `body`: the one boundary where a writer's HDF5
/// errors become an [`IoError`] naming the file being written.
pub fn write_root(
    output: &AtomicFile,
    body: impl FnOnce(&hdf5::Group) -> hdf5::Result<()>,
) -> Result<(), IoError> {
    body(output.file()).map_err(map_error(output.temporary_path()))
}

/// Writes the new group `name` at the root of `output` with `body` ([`write_root`]).
pub fn write_root_group(
    output: &AtomicFile,
    name: &str,
    body: impl FnOnce(&hdf5::Group) -> hdf5::Result<()>,
) -> Result<(), IoError> {
    write_root(output, |root| body(&root.create_group(name)?))
}

/// One single-element dataset per `(name, value, units)`.
pub fn write_scalars(group: &hdf5::Group, scalars: &[(&str, f64, &str)]) -> hdf5::Result<()> {
    for (name, value, units) in scalars {
        write_vector(group, name, &[*value], units)?;
    }
    Ok(())
}

/// One 1-D dataset per `(name, values, units)`.
pub fn write_columns(group: &hdf5::Group, columns: &[(&str, &[f64], &str)]) -> hdf5::Result<()> {
    for (name, values, units) in columns {
        write_vector(group, name, values, units)?;
    }
    Ok(())
}

/// A string attribute on the existing dataset `dataset` of `group` (a code table, the
/// meaning of columns).
pub fn write_dataset_attr(
    group: &hdf5::Group,
    dataset: &str,
    name: &str,
    value: &str,
) -> hdf5::Result<()> {
    let dataset = group.dataset(dataset)?;
    write_string_attr(&dataset, name, value)
}

/// `values` as 1 (true) and 0 (false).
pub fn bools(values: &[bool]) -> Vec<f64> {
    values.iter().map(|&b| f64::from(u8::from(b))).collect()
}
