//! The one error type of the config layer. Its message always names the file
//! position or key path, and the value when there is one.

use thiserror::Error;

/// Why a config file was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read: {message}")]
    Read {
        /// File path.
        path: String,
        /// OS message.
        message: String,
    },
    /// TOML syntax error, unknown key, missing key or wrong type.
    #[error("{message}")]
    Parse {
        /// `key.path: what (line N)`.
        message: String,
    },
    /// A value outside its documented range, or keys that contradict each other.
    #[error("{path}{}: {requirement}", value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default())]
    Invalid {
        /// Key path, e.g. `rotor.disks[1].mass_kg`.
        path: String,
        /// The offending value, as written.
        value: Option<String>,
        /// The allowed range or rule.
        requirement: String,
    },
}
