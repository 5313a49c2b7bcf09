//! The check that a sweep map read beside a case (`branches --sweep`, `sweep --stepped`)
//! is a map of the case's model: the model digest (`rub_config::digest`) of the map's
//! recorded resolved config at the grid point read, its grid keys set to that point's
//! values, against the case's own. A foreign map, or one written before maps recorded
//! a digest, is refused (exit 2) unless `--allow-foreign-map` is given; then it is read
//! with a warning.

use crate::InputError;

/// What was found when the map is read anyway (`--allow-foreign-map`): the warning to
/// print, or `None` for a map of the case's model.
pub type Foreign = Option<String>;

/// Checks the map `content` (read from `shown`, for flag `flag`) at its grid point
/// `grid_idx` against `case`.
pub fn check(
    flag: &str,
    shown: &str,
    content: &rub_io::sweep::MapContent,
    grid_idx: usize,
    case: &rub_config::Case,
    allow_foreign: bool,
) -> Result<Foreign, InputError> {
    let own = rub_config::digest::model_digest(case);
    let problem = if content.header.model_digest.is_empty() {
        Some(format!(
            "{flag} {shown}: the map records no model digest (written by a rubsim before \
             maps recorded one), so it cannot be checked to be a map of this case's model \
             ({}); --allow-foreign-map reads it",
            own.digest
        ))
    } else {
        let values = content
            .records
            .iter()
            .find(|r| r.grid_idx == grid_idx)
            .map(|r| r.axis_values.clone())
            .unwrap_or_default();
        let names = &content.header.axis_names;
        match rub_config::sweep::case_at(&content.provenance.resolved_config, names, &values) {
            Err(e) => Some(format!(
                "{flag} {shown}: the map's recorded config does not load as a case ({e}), \
                 so its model cannot be compared with this case's ({}); --allow-foreign-map \
                 reads it",
                own.digest
            )),
            Ok(theirs) => {
                let theirs = rub_config::digest::model_digest(&theirs);
                (theirs.digest != own.digest).then(|| {
                    let differences = rub_config::digest::differences(&theirs, &own, 5);
                    format!(
                        "{flag} {shown}: a map of another model: its model digest at grid point \
                         {grid_idx} is {}, this case's is {} (differences, map vs case: {}); \
                         sweep this case, or give --allow-foreign-map to read it anyway",
                        theirs.digest,
                        own.digest,
                        if differences.is_empty() {
                            "none listed".to_string()
                        } else {
                            differences.join("; ")
                        }
                    )
                })
            }
        }
    };
    match problem {
        None => Ok(None),
        Some(message) if allow_foreign => Ok(Some(format!("--allow-foreign-map: {message}"))),
        Some(message) => Err(InputError(message)),
    }
}
