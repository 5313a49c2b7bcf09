//! Errors of integrating an ODE. Every variant carries the numbers that explain it (time,
//! step size, counts, the offending value); nothing here knows about files,
//! configuration keys or the system integrated.

use thiserror::Error;

use crate::stats::StepStats;

/// Why an integration could not run or did not reach its end.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OdeError {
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
    /// A count that does not match the system (the initial state against its dimension).
    #[error("{what}: expected {expected}, got {got}")]
    WrongLength {
        /// What was counted.
        what: String,
        /// What the model needs.
        expected: usize,
        /// What was given.
        got: usize,
    },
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
    /// reached ([`crate::integrate`]'s recovery).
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
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, OdeError>;

impl From<rub_model::rules::OutOfRange> for OdeError {
    fn from(error: rub_model::rules::OutOfRange) -> Self {
        OdeError::OutOfRange {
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
