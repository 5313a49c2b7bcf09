//! Errors of sweep plans and of running them. Every variant carries the numbers that
//! explain it (the offending value, its index, the job id); the config layer adds the
//! key path. Integration failures inside a sweep are not errors of this type: they are
//! recorded in the sweep's result ([`crate::SweepFailure`]) and the map continues.

use thiserror::Error;

/// Why a sweep plan, a grid or a map run was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SweepError {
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
    /// A speed list or axis entry that is NaN or infinite.
    #[error("{what}[{index}] = {value}: must be finite")]
    NonFinite {
        /// Which list.
        what: String,
        /// Position in the list.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A speed list out of order or with a repeated speed.
    #[error("{what}[{index}] = {value} rad/s after {previous} rad/s: {direction} speeds must be strictly {order}")]
    NotMonotonic {
        /// Which list.
        what: String,
        /// Position of the offending speed.
        index: usize,
        /// The speed before it (rad/s).
        previous: f64,
        /// The offending speed (rad/s).
        value: f64,
        /// "up" or "down".
        direction: String,
        /// "ascending" or "descending".
        order: String,
    },
    /// Neither an up nor a down speed list.
    #[error("no speeds: both the up and the down speed lists are empty")]
    NoSpeeds,
    /// `min_settle_time > max_settle_time`.
    #[error("min_settle_time = {min} s exceeds max_settle_time = {max} s")]
    SettleBounds {
        /// Minimum settle time (s).
        min: f64,
        /// Maximum settle time (s).
        max: f64,
    },
    /// A window too short for the analysis at the case's output interval.
    #[error("{what} = {window} s holds {samples} samples at sample_interval = {sample_interval} s; at least {required} are needed")]
    WindowTooShort {
        /// Which window.
        what: String,
        /// Its length (s).
        window: f64,
        /// The case's output sampling interval (s).
        sample_interval: f64,
        /// Samples it would hold.
        samples: usize,
        /// Samples the analysis needs.
        required: usize,
    },
    /// A parameter axis with no values.
    #[error("parameter axis {index} ({name:?}) has no values")]
    EmptyAxis {
        /// Axis position.
        index: usize,
        /// Axis name.
        name: String,
    },
    /// Two axes with the same name, or an empty name.
    #[error("parameter axis {index} has name {name:?}: {requirement}")]
    AxisName {
        /// Axis position.
        index: usize,
        /// The name.
        name: String,
        /// What is wrong.
        requirement: String,
    },
    /// The case of a grid point could not be built or is inconsistent.
    #[error("grid point {grid_idx}: {message}")]
    Case {
        /// Grid index.
        grid_idx: usize,
        /// Why.
        message: String,
    },
    /// `--shard i/N` with `N = 0` or `i ≥ N`.
    #[error("shard {index}/{count}: need count ≥ 1 and index < count")]
    Shard {
        /// Shard index.
        index: usize,
        /// Number of shards.
        count: usize,
    },
    /// `run_map` with zero threads.
    #[error("threads = {threads}: need at least 1")]
    Threads {
        /// Requested thread count.
        threads: usize,
    },
    /// The rayon pool could not be built.
    #[error("thread pool of {threads} threads: {message}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// The same job id twice in one map.
    #[error("job id {job_id} appears twice in the map")]
    DuplicateJob {
        /// The repeated id.
        job_id: usize,
    },
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, SweepError>;

impl From<rub_model::rules::OutOfRange> for SweepError {
    fn from(error: rub_model::rules::OutOfRange) -> Self {
        SweepError::OutOfRange {
            name: error.name,
            value: error.value,
            requirement: error.requirement.to_string(),
        }
    }
}
