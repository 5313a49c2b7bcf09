//! Errors of building the equations of motion and of integrating them. Every variant
//! carries the numbers that explain it (time, step size, counts, the offending value);
//! nothing here knows about files or configuration keys.

use thiserror::Error;

/// Why a dynamic model could not be built or integrated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DynamicsError {
    /// A parameter outside its documented range.
    #[error("{name} = {value}: {requirement}")]
    OutOfRange {
        /// Parameter name.
        name: String,
        /// Offending value.
        value: f64,
        /// The documented range, e.g. "must be > 0".
        requirement: String,
    },
    /// A count that does not match the model (contacts, coordinates).
    #[error("{what}: expected {expected}, got {got}")]
    WrongLength {
        /// What was counted.
        what: String,
        /// What the model needs.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// The linear model failed (singular mass, empty reduction, bad station).
    #[error("linear model: {0}")]
    Model(#[from] rub_model::ModelError),
    /// The integration failed (a collapsed step, persistent rejections, a non-finite
    /// state, a singular iteration matrix, a spent step budget, every method failed).
    #[error(transparent)]
    Integration(rub_ode::OdeError),
    /// Set-valued Coulomb friction asked of a path that only handles regularised laws.
    #[error("{what}: set-valued Coulomb friction (friction_law = \"coulomb\") {rule}")]
    SetValuedFriction {
        /// The path that refused it.
        what: String,
        /// Why, and what to use instead.
        rule: String,
    },
    /// The analysis window holds too few samples.
    #[error("analysis window [{start} s, {end} s] holds {samples} samples; at least {required} are needed")]
    WindowTooShort {
        /// Window start (s).
        start: f64,
        /// Window end (s).
        end: f64,
        /// Samples found.
        samples: usize,
        /// Samples needed.
        required: usize,
    },
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, DynamicsError>;

/// A bad argument of the integrator stays the bad argument it is ([`DynamicsError::OutOfRange`],
/// [`DynamicsError::WrongLength`]); every other failure of the integration is
/// [`DynamicsError::Integration`].
impl From<rub_ode::OdeError> for DynamicsError {
    fn from(error: rub_ode::OdeError) -> Self {
        match error {
            rub_ode::OdeError::OutOfRange {
                name,
                value,
                requirement,
            } => DynamicsError::OutOfRange {
                name,
                value,
                requirement,
            },
            rub_ode::OdeError::WrongLength {
                what,
                expected,
                got,
            } => DynamicsError::WrongLength {
                what,
                expected,
                got,
            },
            other => DynamicsError::Integration(other),
        }
    }
}

/// A value a rule of [`rub_model::rules`] refuses is [`DynamicsError::OutOfRange`], by the
/// integrator's conversion and the one above (which keeps it the bad argument it is).
impl From<rub_model::rules::OutOfRange> for DynamicsError {
    fn from(error: rub_model::rules::OutOfRange) -> Self {
        rub_ode::OdeError::from(error).into()
    }
}

/// `Err(OutOfRange)` unless `value` is finite and strictly positive (the rule of [`rub_model::rules`]).
pub(crate) fn require_positive(name: &str, value: f64) -> Result<()> {
    Ok(rub_model::rules::require_positive(name, value)?)
}

/// `Err(OutOfRange)` unless `value` is finite and non-negative (the rule of [`rub_model::rules`]).
pub(crate) fn require_non_negative(name: &str, value: f64) -> Result<()> {
    Ok(rub_model::rules::require_non_negative(name, value)?)
}

/// `Err(WrongLength)` naming `what` unless `got == expected`.
pub(crate) fn require_length(what: &str, expected: usize, got: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(DynamicsError::WrongLength {
            what: what.into(),
            expected,
            got,
        })
    }
}

/// `Err(OutOfRange)` unless `value` is finite (the rule of [`rub_model::rules`]).
pub(crate) fn require_finite(name: &str, value: f64) -> Result<()> {
    Ok(rub_model::rules::require_finite(name, value)?)
}
