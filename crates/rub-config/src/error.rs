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

impl ConfigError {
    /// The key path the error is about (`rotor.disks[1].mass_kg`), when it names one:
    /// the `path` of [`ConfigError::Invalid`], or the `key.path:` a
    /// [`ConfigError::Parse`] message starts with (unknown, missing or mistyped key;
    /// a TOML syntax error names a line, not a key, and gives `None`).
    pub fn key_path(&self) -> Option<&str> {
        match self {
            ConfigError::Invalid { path, .. } => Some(path),
            ConfigError::Parse { message } if !message.starts_with("TOML syntax error") => {
                let (head, _) = message.split_once(": ")?;
                (!head.is_empty() && !head.contains(char::is_whitespace)).then_some(head)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_come_from_the_path_or_the_message_head() {
        let invalid = ConfigError::Invalid {
            path: "rotor.disks[1].mass_kg".into(),
            value: Some("-1".into()),
            requirement: "must be > 0".into(),
        };
        assert_eq!(invalid.key_path(), Some("rotor.disks[1].mass_kg"));
        let unknown = ConfigError::Parse {
            message: "contacts[0].radius: unknown field `radius`, expected one of `name`, \
                      `radius_m` (line 26)"
                .into(),
        };
        assert_eq!(unknown.key_path(), Some("contacts[0].radius"));
        let syntax = ConfigError::Parse {
            message: "TOML syntax error (line 2): invalid key".into(),
        };
        assert_eq!(syntax.key_path(), None);
        let bare = ConfigError::Parse {
            message: "missing field `name`".into(),
        };
        assert_eq!(bare.key_path(), None);
    }
}
