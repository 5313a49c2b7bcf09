//! The value checks of the config layer, with their one wording: every message is
//! `key.path = value: rule` (`rotor.disks[1].mass_kg = -2: must be > 0`) or, for keys
//! that contradict each other or are missing, `key.path: rule`; finite, positive and
//! non-negative are worded by `rub_model::rules`, as the engines word them. A leaf
//! module: it imports nothing of the crate but the error type it returns, so every
//! other module may use it and none is reached through it.

use rub_model::rules::Requirement;

use crate::error::ConfigError;

type Result<T> = std::result::Result<T, ConfigError>;

/// Longest string value quoted whole in a message; longer ones are cut.
const MAX_SHOWN_CHARS: usize = 80;

/// A string value as quoted in messages: escaped (`{:?}`), cut to
/// [`MAX_SHOWN_CHARS`] characters with the full length said.
pub(crate) fn shown(value: &str) -> String {
    let quoted = format!("{value:?}");
    let count = quoted.chars().count();
    if count <= MAX_SHOWN_CHARS {
        quoted
    } else {
        let head: String = quoted.chars().take(MAX_SHOWN_CHARS).collect();
        format!("{head}… ({} characters)", value.chars().count())
    }
}

/// A value as printed in messages: numbers in shortest round-trip form (`5e-324`, not
/// 324 digits), text cut when long ([`shown`] quotes user strings).
pub(crate) trait Shown {
    /// The printed form.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        // `Debug` and `LowerExp` of f64 both round-trip exactly; take the shorter
        // (`0.3`, `1e12`, `5e-324`), without a bare `.0`.
        let plain = format!("{self:?}");
        let plain = plain
            .strip_suffix(".0")
            .map(str::to_string)
            .unwrap_or(plain);
        let exponent = format!("{self:e}");
        if exponent.len() < plain.len() {
            exponent
        } else {
            plain
        }
    }
}

macro_rules! shown_as_display {
    ($($t:ty),*) => {$(
        impl Shown for $t {
            fn shown(&self) -> String {
                let text = self.to_string();
                if text.chars().count() > 120 {
                    let head: String = text.chars().take(120).collect();
                    format!("{head}…")
                } else {
                    text
                }
            }
        }
    )*};
}
shown_as_display!(i64, u64, usize, u32, i32, bool, String, &str, toml::Value);

impl<T: Shown> Shown for &T {
    fn shown(&self) -> String {
        (*self).shown()
    }
}

/// `path = value: requirement`.
pub(crate) fn invalid(path: &str, value: impl Shown, requirement: &str) -> ConfigError {
    ConfigError::Invalid {
        path: path.to_string(),
        value: Some(value.shown()),
        requirement: requirement.to_string(),
    }
}

/// `path: requirement` (keys that contradict each other, or are missing).
pub(crate) fn structural(path: &str, requirement: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        path: path.to_string(),
        value: None,
        requirement: requirement.into(),
    }
}

/// `Ok(value)`, or `path = value: rule` for the rule it breaks.
fn obey(path: &str, value: f64, broken: Option<Requirement>) -> Result<f64> {
    match broken {
        None => Ok(value),
        Some(rule) => Err(invalid(path, value, &rule.to_string())),
    }
}

/// Finite: `must be finite` (the rules of [`rub_model::rules`], which the engines share).
pub(crate) fn finite(path: &str, value: f64) -> Result<f64> {
    obey(path, value, rub_model::rules::finite_rule(value))
}

/// Finite and `> 0`: `must be finite`, `must be > 0`.
pub(crate) fn positive(path: &str, value: f64) -> Result<f64> {
    obey(path, value, rub_model::rules::positive_rule(value))
}

/// Finite and `>= 0`: `must be finite`, `must be >= 0`.
pub(crate) fn non_negative(path: &str, value: f64) -> Result<f64> {
    obey(path, value, rub_model::rules::non_negative_rule(value))
}

/// Finite and `>= min`: `must be >= min`.
pub(crate) fn at_least(path: &str, value: f64, min: f64) -> Result<f64> {
    if finite(path, value)? < min {
        Err(invalid(path, value, &format!("must be >= {}", min.shown())))
    } else {
        Ok(value)
    }
}

/// Finite and `<= max`: `must be <= max`.
pub(crate) fn at_most(path: &str, value: f64, max: f64) -> Result<f64> {
    if finite(path, value)? > max {
        Err(invalid(path, value, &format!("must be <= {}", max.shown())))
    } else {
        Ok(value)
    }
}

/// One end of an allowed interval: included (`[1`, `3]`) or not (`(0`, `0.5)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum End {
    /// The end itself is allowed.
    Closed(f64),
    /// Only values strictly inside are allowed.
    Open(f64),
}

/// Finite and inside the interval from `lower` to `upper`: `must be in (0, 1]`.
pub(crate) fn in_interval(path: &str, value: f64, lower: End, upper: End) -> Result<f64> {
    let value = finite(path, value)?;
    let (above, left) = match lower {
        End::Closed(min) => (value >= min, format!("[{}", min.shown())),
        End::Open(min) => (value > min, format!("({}", min.shown())),
    };
    let (below, right) = match upper {
        End::Closed(max) => (value <= max, format!("{}]", max.shown())),
        End::Open(max) => (value < max, format!("{})", max.shown())),
    };
    if above && below {
        Ok(value)
    } else {
        Err(invalid(path, value, &format!("must be in {left}, {right}")))
    }
}

/// An optional integer key, `default` when absent, in `range` ([`integer_in`]).
pub(crate) fn integer_or(
    path: &str,
    value: Option<i64>,
    default: i64,
    range: std::ops::RangeInclusive<i64>,
) -> Result<usize> {
    integer_in(path, value.unwrap_or(default), *range.start(), *range.end())
}

/// An integer in `[min, max]`: `must be an integer in [min, max]`.
pub(crate) fn integer_in(path: &str, value: i64, min: i64, max: i64) -> Result<usize> {
    if value < min || value > max {
        Err(invalid(
            path,
            value,
            &format!("must be an integer in [{min}, {max}]"),
        ))
    } else {
        Ok(value as usize)
    }
}

/// Exactly one of two unit spellings of one quantity, converted to SI by `to_si`:
/// `section: give a or b, not both`.
pub(crate) fn one_of_units(
    section: &str,
    first: (&str, Option<f64>, fn(f64) -> f64),
    second: (&str, Option<f64>, fn(f64) -> f64),
) -> Result<Option<(String, f64)>> {
    match (first.1, second.1) {
        (Some(_), Some(_)) => Err(structural(
            section,
            format!("give {} or {}, not both", first.0, second.0),
        )),
        (Some(value), None) => Ok(Some((format!("{section}.{}", first.0), (first.2)(value)))),
        (None, Some(value)) => Ok(Some((format!("{section}.{}", second.0), (second.2)(value)))),
        (None, None) => Ok(None),
    }
}

/// A speed given as `<name>_rpm` or `<name>_rad_per_s` in `section`, not both: its key
/// path and its value (rad/s), or `None` when neither is given.
pub(crate) fn speed_of_units(
    section: &str,
    name: &str,
    rpm: Option<f64>,
    rad_per_s: Option<f64>,
) -> Result<Option<(String, f64)>> {
    one_of_units(
        section,
        (&format!("{name}_rpm"), rpm, rub_model::rpm_to_rad_per_s),
        (&format!("{name}_rad_per_s"), rad_per_s, identity),
    )
}

/// The identity unit conversion (the key is in SI already).
pub(crate) fn identity(value: f64) -> f64 {
    value
}

/// Longest name accepted (case and contact names).
pub(crate) const MAX_NAME_CHARS: usize = 64;

/// A name used in files and paths: not empty, at most [`MAX_NAME_CHARS`] characters,
/// printable (no control characters, NUL included), no `/` or `\\` (HDF5 group and path
/// separators); a case name (`is_file_stem`) may also not start with `.`, since it
/// names the default output file inside `rubsim-out/`.
pub(crate) fn check_name(path: &str, value: &str, is_file_stem: bool) -> Result<()> {
    let rule = if value.trim().is_empty() {
        Some("must not be empty".to_string())
    } else if value.chars().count() > MAX_NAME_CHARS {
        Some(format!("must be at most {MAX_NAME_CHARS} characters"))
    } else if value.chars().any(|c| c.is_control()) {
        Some("must be printable (no control characters such as NUL or newline)".to_string())
    } else if value.contains('/') || value.contains('\\') {
        Some("must not contain '/' or '\\' (it names an HDF5 group or a file)".to_string())
    } else if is_file_stem && value.starts_with('.') {
        Some("must not start with '.' (it names the output file in rubsim-out/)".to_string())
    } else {
        None
    };
    match rule {
        Some(rule) => Err(invalid(path, shown(value), &rule)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(result: Result<f64>) -> String {
        result.unwrap_err().to_string()
    }

    #[test]
    fn each_check_names_path_value_and_rule() {
        assert_eq!(message(positive("a.b", 0.0)), "a.b = 0: must be > 0");
        assert_eq!(
            message(positive("a.b", f64::NAN)),
            "a.b = NaN: must be finite"
        );
        assert_eq!(message(non_negative("a", -2.5)), "a = -2.5: must be >= 0");
        assert_eq!(
            message(finite("a", f64::INFINITY)),
            "a = inf: must be finite"
        );
        assert_eq!(message(at_least("a", 0.5, 1.0)), "a = 0.5: must be >= 1");
        assert_eq!(message(at_most("a", 3.0, 2.0)), "a = 3: must be <= 2");
        let open_closed = in_interval("e", 0.0, End::Open(0.0), End::Closed(1.0));
        assert_eq!(message(open_closed), "e = 0: must be in (0, 1]");
        let closed_open = in_interval("nu", 0.5, End::Closed(-1.0), End::Open(0.5));
        assert_eq!(message(closed_open), "nu = 0.5: must be in [-1, 0.5)");
        let tiny = in_interval("r", 1.0, End::Closed(1e-13), End::Closed(1e-2));
        assert_eq!(message(tiny), "r = 1: must be in [1e-13, 0.01]");
        let integer = integer_in("n", 0, 1, 64).unwrap_err().to_string();
        assert_eq!(integer, "n = 0: must be an integer in [1, 64]");
    }

    #[test]
    fn the_ends_of_an_interval_are_kept_or_refused_as_written() {
        // Every boundary value, on each side of each kind of end.
        assert_eq!(
            in_interval("x", 1.0, End::Closed(1.0), End::Closed(3.0)),
            Ok(1.0)
        );
        assert_eq!(
            in_interval("x", 3.0, End::Closed(1.0), End::Closed(3.0)),
            Ok(3.0)
        );
        assert!(in_interval("x", 1.0, End::Open(1.0), End::Closed(3.0)).is_err());
        assert!(in_interval("x", 3.0, End::Closed(1.0), End::Open(3.0)).is_err());
        assert_eq!(at_least("x", 1.0, 1.0), Ok(1.0));
        assert_eq!(at_most("x", 2.0, 2.0), Ok(2.0));
        assert_eq!(positive("x", f64::MIN_POSITIVE), Ok(f64::MIN_POSITIVE));
        assert_eq!(non_negative("x", 0.0), Ok(0.0));
    }

    #[test]
    fn long_strings_are_cut_and_counted() {
        let long = "x".repeat(200);
        let text = shown(&long);
        assert!(text.ends_with("… (200 characters)"), "{text}");
        assert_eq!(shown("ab"), "\"ab\"");
    }
}
