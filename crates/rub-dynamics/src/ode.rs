//! The generic ODE layer of [`rub_ode`] under this crate's paths: the [`OdeSystem`] trait
//! the equations of motion implement, the options and statistics, the driver
//! ([`integrate`]) with its recovery and the automatic choice of the method. The
//! integrators know nothing of rotors or contacts; this crate supplies the system.

pub use rub_ode::{
    absolute_tolerances, error_shares, fallbacks, integrate, Integration, IntegratorOptions,
    MassBand, Method, OdeError, OdeSystem, RankTwo, SolverKind, StepSink, StepStats,
    AUTOMATIC_BDF_STEP_WEIGHT, AUTOMATIC_STIFFNESS_RATIO, AUTOMATIC_TRIAL_FRACTION, MAX_RESTARTS,
};
