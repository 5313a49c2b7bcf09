//! Time integration of ODEs `ẏ = f(t, y)`, knowing nothing of the system integrated: the
//! method traits ([`OdeSystem`], [`StepSink`]; `traits.rs`), our own Dormand–Prince 5(4),
//! RODAS4, variable-order BDF, Radau IIA (order 5) and generalised-α steppers (one module
//! each), their shared iteration matrices (`iteration.rs`: dense, second-order and banded
//! mass forms), the error norms (`norm.rs`), the work counts ([`StepStats`], `stats.rs`),
//! the options ([`IntegratorOptions`], `options.rs`), the one driver with event location
//! and dense output ([`integrate`], `driver.rs`), the recovery of a failed run
//! (`recovery.rs`) and the automatic choice of the method (`automatic.rs`).
//!
//! A system's structure is offered through [`OdeSystem`]'s optional methods: a `(q, q̇)`
//! state, a banded mass form ([`MassBand`]) and rank-two force-Jacobian terms
//! ([`RankTwo`]). The implicit methods factor with `rub_model`'s dense and banded LU.
//!
//! Units are those of the system; times in s. This crate never writes files and prints
//! nothing.

mod automatic;
mod bdf;
mod dopri;
mod driver;
pub mod error;
mod generalized_alpha;
mod iteration;
mod norm;
mod options;
mod radau;
mod recovery;
mod rodas;
mod stats;
mod traits;

pub use automatic::{
    bdf5_unstable_band, AUTOMATIC_BDF_STEP_WEIGHT, AUTOMATIC_LIGHT_DAMPING,
    AUTOMATIC_LIGHT_MODE_RATIO, AUTOMATIC_STIFFNESS_RATIO, AUTOMATIC_TRIAL_FRACTION,
};
pub use driver::{error_shares, integrate};
pub use error::{OdeError, Result};
pub use norm::absolute_tolerances;
pub use options::{Integration, IntegratorOptions, Method, SolverKind};
pub use recovery::{fallbacks, MAX_RESTARTS};
pub use stats::StepStats;
pub use traits::{MassBand, OdeSystem, RankTwo, StepSink};

pub(crate) use norm::{error_norm, weighted_rms};
pub(crate) use traits::{Start, Stepper, Trial};
