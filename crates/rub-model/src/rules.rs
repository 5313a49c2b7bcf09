//! The value checks every layer shares, with their one wording: a value that is not
//! finite `must be finite`, one below its bound `must be > 0` or `must be >= 0`. The
//! engines (`rub-model`, `rub-analytic`, `rub-dynamics`, `rub-sweep`) turn the
//! [`OutOfRange`] into their own error, which names the parameter
//! ([`crate::out_of_range_error!`] writes that link); the config layer words its key-path
//! messages with the same [`Requirement`]s.

use std::fmt;

/// The rule a refused value breaks, as users read it after `name = value: `.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Requirement {
    /// `must be finite` (NaN or ±∞ given).
    Finite,
    /// `must be > 0`.
    Positive,
    /// `must be >= 0`.
    NonNegative,
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Requirement::Finite => "must be finite",
            Requirement::Positive => "must be > 0",
            Requirement::NonNegative => "must be >= 0",
        })
    }
}

/// A parameter outside its documented range: its name, the value and the rule.
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfRange {
    /// Parameter name as the caller knows it.
    pub name: String,
    /// Offending value.
    pub value: f64,
    /// The rule it breaks.
    pub requirement: Requirement,
}

/// The rule `value` breaks as a finite number, if any.
pub fn finite_rule(value: f64) -> Option<Requirement> {
    (!value.is_finite()).then_some(Requirement::Finite)
}

/// The rule `value` breaks as a positive number (finite first), if any.
pub fn positive_rule(value: f64) -> Option<Requirement> {
    finite_rule(value).or((value <= 0.0).then_some(Requirement::Positive))
}

/// The rule `value` breaks as a non-negative number (finite first), if any.
pub fn non_negative_rule(value: f64) -> Option<Requirement> {
    finite_rule(value).or((value < 0.0).then_some(Requirement::NonNegative))
}

fn check(name: &str, value: f64, broken: Option<Requirement>) -> Result<(), OutOfRange> {
    match broken {
        None => Ok(()),
        Some(requirement) => Err(OutOfRange {
            name: name.to_string(),
            value,
            requirement,
        }),
    }
}

/// `Err` unless `value` is finite.
pub fn require_finite(name: &str, value: f64) -> Result<(), OutOfRange> {
    check(name, value, finite_rule(value))
}

/// `Err` unless `value` is finite and strictly positive.
pub fn require_positive(name: &str, value: f64) -> Result<(), OutOfRange> {
    check(name, value, positive_rule(value))
}

/// `Err` unless `value` is finite and non-negative.
pub fn require_non_negative(name: &str, value: f64) -> Result<(), OutOfRange> {
    check(name, value, non_negative_rule(value))
}

/// The link from these rules to one crate's error enum, whose `OutOfRange { name, value,
/// requirement: String }` variant carries them: `impl From<OutOfRange>` and the crate's
/// `require_finite`, `require_positive` and `require_non_negative`, each returning that
/// error. A macro because each crate must implement `From` for its own error type.
#[macro_export]
macro_rules! out_of_range_error {
    ($error:ident) => {
        impl From<$crate::rules::OutOfRange> for $error {
            fn from(error: $crate::rules::OutOfRange) -> Self {
                $error::OutOfRange {
                    name: error.name,
                    value: error.value,
                    requirement: error.requirement.to_string(),
                }
            }
        }

        /// `Err(OutOfRange)` unless `value` is finite (the rule of `rub_model::rules`).
        #[allow(dead_code)]
        pub(crate) fn require_finite(name: &str, value: f64) -> std::result::Result<(), $error> {
            Ok($crate::rules::require_finite(name, value)?)
        }

        /// `Err(OutOfRange)` unless `value` is finite and strictly positive (the rule of
        /// `rub_model::rules`).
        #[allow(dead_code)]
        pub(crate) fn require_positive(name: &str, value: f64) -> std::result::Result<(), $error> {
            Ok($crate::rules::require_positive(name, value)?)
        }

        /// `Err(OutOfRange)` unless `value` is finite and non-negative (the rule of
        /// `rub_model::rules`).
        #[allow(dead_code)]
        pub(crate) fn require_non_negative(
            name: &str,
            value: f64,
        ) -> std::result::Result<(), $error> {
            Ok($crate::rules::require_non_negative(name, value)?)
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_refuses_exactly_its_values_with_its_wording() {
        let broken = |result: Result<(), OutOfRange>| result.unwrap_err().requirement.to_string();
        assert_eq!(broken(require_positive("k", 0.0)), "must be > 0");
        assert_eq!(broken(require_positive("k", f64::NAN)), "must be finite");
        assert_eq!(broken(require_non_negative("c", -1e-300)), "must be >= 0");
        assert_eq!(
            broken(require_non_negative("c", f64::INFINITY)),
            "must be finite"
        );
        assert_eq!(
            broken(require_finite("x", f64::NEG_INFINITY)),
            "must be finite"
        );
        assert!(require_positive("k", f64::MIN_POSITIVE).is_ok());
        assert!(require_non_negative("c", 0.0).is_ok());
        assert!(require_finite("x", -1e300).is_ok());
        let error = require_positive("mass", -2.0).unwrap_err();
        assert_eq!((error.name.as_str(), error.value), ("mass", -2.0));
    }
}
