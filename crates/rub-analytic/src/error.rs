//! Errors of the analytic solver. Each variant carries the numbers that explain
//! it (frequency, spin, contact index); the config layer adds the key path.
//! This module knows nothing of how the solutions are computed.

use thiserror::Error;

/// Why an analytic computation could not be done.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalyticError {
    /// The model could not be assembled into its complex isotropic form.
    #[error("model: {0}")]
    Model(#[from] rub_model::ModelError),
    /// A request parameter outside its documented range.
    #[error("{name} = {value}: {requirement}")]
    OutOfRange {
        /// Parameter name.
        name: String,
        /// Offending value.
        value: f64,
        /// The documented range.
        requirement: String,
    },
    /// The model has no contact station.
    #[error("the model has no contact station: nothing to solve")]
    NoContacts,
    /// A phase vector of the wrong length.
    #[error("{got} contact phases given, the model has {expected} contacts")]
    PhaseCount {
        /// Number of contacts of the model.
        expected: usize,
        /// Number of phases given.
        got: usize,
    },
    /// A contact index beyond the model's contacts.
    #[error("contact index {index} out of range: the model has {n_contacts} contacts")]
    ContactIndex {
        /// Requested index.
        index: usize,
        /// Number of contacts.
        n_contacts: usize,
    },
    /// `Z(ω, Ω)` has an exactly zero pivot: the model has a mode exactly at this
    /// precession (e.g. a free body at `ω = 0`).
    #[error("dynamic stiffness is singular at precession {precession} rad/s, spin {spin} rad/s (pivot {pivot})")]
    SingularDynamicStiffness {
        /// Signed precession `ω` (rad/s).
        precession: f64,
        /// Spin `Ω` (rad/s).
        spin: f64,
        /// Index of the zero pivot.
        pivot: usize,
    },
    /// The contact equations `A f = c` are singular (zero contact receptance).
    #[error("contact equations are singular at backward precession {backward_precession} rad/s, spin {spin} rad/s")]
    SingularContactEquations {
        /// Backward precession `W` (rad/s).
        backward_precession: f64,
        /// Spin `Ω` (rad/s).
        spin: f64,
    },
    /// Brent's method did not bracket a root to its tolerance: the function is not finite
    /// inside the bracket (or at an end), or the iteration limit was reached.
    #[error("root search (Brent) on [{lower}, {upper}] failed: {reason} after {iterations} iterations (last x = {estimate}, f(x) = {residual})")]
    RootNotConverged {
        /// Lower end of the last bracket.
        lower: f64,
        /// Upper end of the last bracket.
        upper: f64,
        /// Last iterate.
        estimate: f64,
        /// The function there.
        residual: f64,
        /// Iterations done.
        iterations: usize,
        /// What went wrong.
        reason: &'static str,
    },
    /// The spin ↔ normal-force fixed point of a compliant, gyroscopic model did not converge.
    #[error("compliant rolling spin did not converge at W = {backward_precession} rad/s after {iterations} iterations (last relative change {last_change})")]
    SpinFixedPoint {
        /// Backward precession `W` (rad/s).
        backward_precession: f64,
        /// Iterations done.
        iterations: usize,
        /// Last relative change of the spin.
        last_change: f64,
    },
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, AnalyticError>;

// `From<rub_model::rules::OutOfRange>` and this crate's `require_finite`,
// `require_positive`, `require_non_negative`.
rub_model::out_of_range_error!(AnalyticError);

/// [`require_range`] for a backward-precession grid `W ∈ [lower, upper]` (rad/s) of
/// `points ≥ 2` points, the grid of every whirl, whip and map search.
pub(crate) fn require_precession_grid(lower: f64, upper: f64, points: usize) -> Result<()> {
    require_range("backward precession", lower, upper, points, 2)
}

/// `Err(OutOfRange)` unless `lower < upper` (both positive, finite) and `points ≥ minimum`.
pub(crate) fn require_range(
    name: &str,
    lower: f64,
    upper: f64,
    points: usize,
    minimum_points: usize,
) -> Result<()> {
    require_positive(&format!("{name} lower limit"), lower)?;
    require_positive(&format!("{name} upper limit"), upper)?;
    if upper <= lower {
        return Err(AnalyticError::OutOfRange {
            name: format!("{name} upper limit"),
            value: upper,
            requirement: format!("must be > the lower limit {lower}"),
        });
    }
    if points < minimum_points {
        return Err(AnalyticError::OutOfRange {
            name: format!("{name} points"),
            value: points as f64,
            requirement: format!("must be >= {minimum_points}"),
        });
    }
    Ok(())
}
