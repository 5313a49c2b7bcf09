//! Errors of building the equations of motion and of integrating them. Every variant
//! carries the numbers that explain it (time, step size, counts, the offending value);
//! nothing here knows about files or configuration keys.

use thiserror::Error;

use crate::ode::StepStats;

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
    /// The step size fell below the floor the integrator allows.
    #[error("{solver}: step size collapsed to h = {step:e} s at t = {time} s (floor {floor:e} s) after {} steps, {} rejections, {} RHS calls", stats.steps, stats.rejections, stats.rhs_calls)]
    StepSizeCollapse {
        /// Which integrator.
        solver: &'static str,
        /// Time reached (s).
        time: f64,
        /// Step size tried last (s).
        step: f64,
        /// The step-size floor (s).
        floor: f64,
        /// Work done up to the failure.
        stats: StepStats,
    },
    /// The state or its derivative became NaN or infinite.
    #[error("{solver}: non-finite state at t = {time} s, h = {step:e} s (component {component}) after {} steps, {} RHS calls", stats.steps, stats.rhs_calls)]
    NonFiniteState {
        /// Which integrator.
        solver: &'static str,
        /// Time (s).
        time: f64,
        /// Step size (s).
        step: f64,
        /// First non-finite state component.
        component: usize,
        /// Work done up to the failure.
        stats: StepStats,
    },
    /// Too many step rejections in a row.
    #[error("{solver}: {consecutive} consecutive step rejections at t = {time} s, h = {step:e} s ({} steps, {} rejections in total)", stats.steps, stats.rejections)]
    TooManyRejections {
        /// Which integrator.
        solver: &'static str,
        /// Time (s).
        time: f64,
        /// Step size (s).
        step: f64,
        /// Rejections in a row.
        consecutive: usize,
        /// Work done up to the failure.
        stats: StepStats,
    },
    /// The step budget ran out before the end time.
    #[error("{solver}: step budget of {max_steps} exhausted at t = {time} s of {end_time} s (h = {step:e} s, {} rejections)", stats.rejections)]
    TooManySteps {
        /// Which integrator.
        solver: &'static str,
        /// Time reached (s).
        time: f64,
        /// Requested end time (s).
        end_time: f64,
        /// Step size (s).
        step: f64,
        /// The budget.
        max_steps: usize,
        /// Work done up to the failure.
        stats: StepStats,
    },
    /// Every integrator failed, each after its restarts, from the last state any of them
    /// reached (`ode::integrate`'s recovery).
    #[error("every integrator failed; reached t = {time} s of {end_time} s: {failures}")]
    AllMethodsFailed {
        /// Time reached (s): the last accepted state of the run.
        time: f64,
        /// Requested end time (s).
        end_time: f64,
        /// Each method's last failure, in the order they were tried.
        failures: String,
        /// Work done by all of them.
        stats: StepStats,
    },
    /// The Newton matrix `I − h γ J` of the implicit method is singular.
    #[error("{solver}: singular iteration matrix at t = {time} s, h = {step:e} s")]
    SingularIterationMatrix {
        /// Which integrator.
        solver: &'static str,
        /// Time (s).
        time: f64,
        /// Step size (s).
        step: f64,
    },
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

impl From<rub_model::rules::OutOfRange> for DynamicsError {
    fn from(error: rub_model::rules::OutOfRange) -> Self {
        DynamicsError::OutOfRange {
            name: error.name,
            value: error.value,
            requirement: error.requirement.to_string(),
        }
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
