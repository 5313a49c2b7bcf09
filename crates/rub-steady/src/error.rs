//! Errors of the steady-solution solver. Every variant carries the numbers that explain it.

use thiserror::Error;

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, SteadyError>;

/// What can go wrong when solving, linearising or continuing a steady solution.
#[derive(Debug, Error)]
pub enum SteadyError {
    /// The rotor or stator is anisotropic: circular orbits are not rotating-frame
    /// equilibria (physics.md §2.2's scope; use shooting, docs/analytic.md).
    #[error("steady solutions need an isotropic model: {0}")]
    Anisotropic(String),
    /// A parameter outside its documented range.
    #[error("{name} = {value}: {requirement}")]
    OutOfRange {
        /// Parameter name.
        name: String,
        /// Offending value.
        value: f64,
        /// The rule.
        requirement: String,
    },
    /// Newton did not converge from the start given.
    #[error(
        "Newton did not converge at spin {spin} rad/s after {iterations} iterations \
         (last scaled step {last_step:.3e}, residual {residual:.3e})"
    )]
    NewtonFailed {
        /// Spin (rad/s).
        spin: f64,
        /// Iterations done.
        iterations: usize,
        /// Last scaled step norm (dimensionless).
        last_step: f64,
        /// Last scaled residual norm (dimensionless).
        residual: f64,
    },
    /// A linear system of the solver was singular (a fold hit exactly, or a bad start).
    #[error("singular {what} at spin {spin} rad/s")]
    Singular {
        /// Which system.
        what: String,
        /// Spin (rad/s).
        spin: f64,
    },
    /// The eigenvalue iteration did not converge.
    #[error("eigenvalues did not converge at spin {spin} rad/s (dimension {dimension})")]
    Eigenvalues {
        /// Spin (rad/s).
        spin: f64,
        /// Matrix dimension.
        dimension: usize,
    },
    /// From the equations of motion.
    #[error(transparent)]
    Dynamics(#[from] rub_dynamics::DynamicsError),
    /// From the analytic (rigid-contact) solver.
    #[error(transparent)]
    Analytic(#[from] rub_analytic::AnalyticError),
    /// From the model assembly.
    #[error(transparent)]
    Model(#[from] rub_model::ModelError),
}
