//! Files and figures of rubsim: HDF5 output through `hdf5-metno` (this is the
//! only crate that links libhdf5) and PNG figures through plotters with an
//! embedded DejaVu Sans font (so text renders on machines without fonts).
//! The layout of every file is documented in `docs/output.md`. Nothing here
//! prints or computes physics.

pub mod branches;
pub mod figures;
pub mod h5;
pub mod modes;
pub mod periodic_branches;
pub mod regions;
pub mod seal;
pub mod simulate;
pub mod sweep;
pub mod sweep_figures;
pub mod sweep_steady;
pub mod transient;
pub mod tree;

use thiserror::Error;

pub use h5::{quiesce_writes, remove_stale_temporaries, AtomicFile, Provenance, StagedFile};

/// Why a file or figure could not be written.
#[derive(Debug, Error)]
pub enum IoError {
    /// Refusing to overwrite.
    #[error("{path} exists; pass --force to overwrite it")]
    Exists {
        /// Target path.
        path: String,
    },
    /// Not a writable file path.
    #[error("{path}: not a file path in an existing directory")]
    BadPath {
        /// Target path.
        path: String,
    },
    /// HDF5 library error.
    #[error("{path}: HDF5 error: {message}")]
    Hdf5 {
        /// File path.
        path: String,
        /// Library message.
        message: String,
    },
    /// Rename of the finished temporary file failed.
    #[error("cannot rename {from} to {to}: {message}")]
    Rename {
        /// Temporary path.
        from: String,
        /// Target path.
        to: String,
        /// OS message.
        message: String,
    },
    /// An operating-system call on an output failed (fsync, write, remove).
    #[error("{path}: {action} failed: {message}")]
    Os {
        /// File or directory path.
        path: String,
        /// What was being done.
        action: String,
        /// OS message.
        message: String,
    },
    /// A file refused before reading: its seal does not match its bytes, or its sizes
    /// break the map's own rules or rubsim's limits.
    #[error("{path}: damaged or not a rubsim file: {what}")]
    Damaged {
        /// File path.
        path: String,
        /// What failed.
        what: String,
    },
    /// An output refused before anything is written: its content breaks the file's own
    /// rules or rubsim's limits (a map header whose sizes do not fit them).
    #[error("{path}: refused: {what}")]
    Refused {
        /// Target path.
        path: String,
        /// The rule broken.
        what: String,
    },
    /// A figure could not be drawn.
    #[error("{path}: figure error: {message}")]
    Figure {
        /// PNG path.
        path: String,
        /// Drawing backend message.
        message: String,
    },
}
