//! Sizes that drive allocations, bounded before anything is allocated (docs/config.md,
//! "Limits"): a size beyond its limit is refused with its key and the limit, so no
//! input makes the process abort on an allocation. Value *ranges* are checked where each
//! section is validated ([`crate::validate`] and the section modules); the limits here are
//! on how many things a file asks for.

use crate::error::ConfigError;
use crate::rules::invalid;
use crate::schema::ConfigFile;

/// Most shaft finite elements of one model, rotor and stator together (the sum of every
/// segment's `elements`): 1000 elements are 4004 coordinates per shaft; the modal and
/// Campbell analyses hold dense matrices of the coordinates (8 bytes each, squared).
pub const MAX_SHAFT_ELEMENTS: i64 = 1000;

/// Most element tables of a ROSS rotor file (shaft elements, disks, bearings and seals
/// together): the shaft elements become one config segment each, within
/// [`MAX_SHAFT_ELEMENTS`].
pub const MAX_ROSS_ELEMENTS: usize = 2000;

/// The total shaft element count of `file` within [`MAX_SHAFT_ELEMENTS`]; checked
/// before any shaft is built. Counts that are out of their own range (< 1) are left to
/// the validator's rule for that key.
pub(crate) fn check_file_sizes(file: &ConfigFile) -> Result<(), ConfigError> {
    let mut total: i64 = 0;
    for (body, name) in [(&file.rotor, "rotor"), (&file.stator, "stator")] {
        let Some(shaft) = body.shaft.as_ref() else {
            continue;
        };
        for (idx, segment) in shaft.segments.iter().enumerate() {
            let elements = segment.elements.unwrap_or(1).max(0);
            total = total.saturating_add(elements);
            if total > MAX_SHAFT_ELEMENTS {
                return Err(invalid(
                    &format!("{name}.shaft.segments[{idx}].elements"),
                    elements,
                    &format!(
                        "the shaft elements of rotor and stator together (here {total} so far) \
                         must be at most {MAX_SHAFT_ELEMENTS} (a limit of rubsim)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A ROSS file's element count within [`MAX_ROSS_ELEMENTS`], checked before any element
/// is read.
pub(crate) fn check_ross_size(tables: usize) -> Result<(), ConfigError> {
    if tables > MAX_ROSS_ELEMENTS {
        return Err(ConfigError::Invalid {
            path: "<element tables>".into(),
            value: Some(tables.to_string()),
            requirement: format!(
                "a ROSS file may hold at most {MAX_ROSS_ELEMENTS} elements (a limit of rubsim; \
                 rubsim's models hold at most {MAX_SHAFT_ELEMENTS} shaft elements)"
            ),
        });
    }
    Ok(())
}

/// Most stored spectrum values of one sweep direction (`spin_steps × spectrum_bins`,
/// 1 GiB of f64: one dataset of a map, the limit its reader checks too).
pub const MAX_SPECTRUM_VALUES: usize = 1 << 27;

/// `spin_steps × spectrum_bins` within [`MAX_SPECTRUM_VALUES`].
pub(crate) fn check_spectrum_size(steps: usize, bins: usize) -> Result<(), ConfigError> {
    let values = steps.saturating_mul(bins);
    if values > MAX_SPECTRUM_VALUES {
        return Err(invalid(
            "sweep.spectrum_bins",
            bins as i64,
            &format!(
                "spin_steps × spectrum_bins ({steps} × {bins}) must be at most \
                 {MAX_SPECTRUM_VALUES} stored values per sweep (a limit of rubsim)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const FLEXIBLE: &str = include_str!("../../../configs/flexible-rotor-casing.toml");

    /// The limit is on the sum over rotor and stator segments, and the error names the
    /// segment that crosses it; a whole config at the limit's edge passes the check.
    #[test]
    fn total_elements_bounded() {
        let mut file = crate::parse_file(FLEXIBLE).unwrap();
        let stator_elements = file.stator.shaft.as_ref().unwrap().segments[0]
            .elements
            .unwrap_or(1);
        let rotor = &mut file.rotor.shaft.as_mut().unwrap().segments[0];
        rotor.elements = Some(MAX_SHAFT_ELEMENTS - stator_elements);
        check_file_sizes(&file).unwrap();
        file.rotor.shaft.as_mut().unwrap().segments[0].elements =
            Some(MAX_SHAFT_ELEMENTS - stator_elements + 1);
        let error = check_file_sizes(&file).unwrap_err().to_string();
        assert!(
            error.contains("stator.shaft.segments[0].elements"),
            "{error}"
        );
        assert!(error.contains("at most 1000"), "{error}");
    }

    /// 10 001 elements in a config (the size that aborted with an allocation failure)
    /// are refused by `parse_case` with the key, before any shaft is built.
    #[test]
    fn huge_shaft_refused_at_load() {
        let text = FLEXIBLE.replacen("elements = 12", "elements = 10000", 1);
        let error = crate::parse_case(&text).unwrap_err().to_string();
        assert!(
            error.contains("rotor.shaft.segments[0].elements"),
            "{error}"
        );
        assert!(error.contains("at most 1000"), "{error}");
    }
}
