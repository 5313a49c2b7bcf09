//! Errors of model construction and linear analysis. Each variant carries the
//! numbers that explain it; the config layer adds the key path.

use thiserror::Error;

/// Why a model could not be built or analysed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter outside its documented range.
    #[error("{name} = {value}: {requirement}")]
    OutOfRange {
        /// Parameter name as the model knows it.
        name: String,
        /// Offending value.
        value: f64,
        /// The documented range, e.g. "must be > 0".
        requirement: String,
    },
    /// A station that does not coincide with a node of a shaft.
    #[error("station {station} m is not a node of {body}; nodes are at {nodes}")]
    NotANode {
        /// Body name.
        body: String,
        /// Requested axial station (m).
        station: f64,
        /// The node stations, formatted.
        nodes: String,
    },
    /// The complex isotropic form was asked of an anisotropic model.
    #[error("{body}: {what} differs between x and y (anisotropic); the complex isotropic form needs equal values (use the real form)")]
    Anisotropic {
        /// Body name.
        body: String,
        /// Which matrix.
        what: String,
    },
    /// The mass matrix cannot be inverted.
    #[error("{body}: mass matrix is singular or not positive definite (a coordinate with no mass or inertia?)")]
    SingularMass {
        /// Model name.
        body: String,
    },
    /// An eigenvalue iteration did not converge.
    #[error("{what}: eigenvalue iteration did not converge at spin {spin} rad/s ({size} states)")]
    EigenFailed {
        /// Which model.
        what: String,
        /// Spin (rad/s).
        spin: f64,
        /// State dimension.
        size: usize,
    },
    /// The eigenproblem gave a NaN or infinite eigenvalue: the mass and stiffness scales
    /// are too far apart for double precision (e.g. a mass of 1e-300 kg).
    #[error("{what}: eigenvalue {index} is not finite at spin {spin} rad/s ({size} states): the mass and stiffness scales are too far apart for double precision")]
    NonFiniteEigenvalue {
        /// Which model.
        what: String,
        /// Spin (rad/s).
        spin: f64,
        /// Index of the first non-finite eigenvalue.
        index: usize,
        /// State dimension.
        size: usize,
    },
    /// A modal reduction kept no mode.
    #[error(
        "modal reduction: no mode below the cut-off {cutoff} rad/s (lowest is {lowest} rad/s)"
    )]
    EmptyReduction {
        /// Cut-off (rad/s).
        cutoff: f64,
        /// Lowest natural frequency (rad/s).
        lowest: f64,
    },
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, ModelError>;

// `From<rules::OutOfRange>` and this crate's `require_finite`, `require_positive`,
// `require_non_negative`.
crate::out_of_range_error!(ModelError);
