//! Time integration of rotor–stator rub: the contact and friction laws (physics.md §3),
//! the equations of motion on a [`rub_model`] system as an [`OdeSystem`] of [`rub_ode`]'s
//! integrators (Dormand–Prince 5(4), RODAS4, variable-order BDF, Radau IIA of order 5,
//! generalised-α; re-exported in [`ode`]) with located contact events, the
//! event-driven stick–slip integrator for set-valued Coulomb friction, observers, and the signal
//! analysis that names the motion (physics.md §4).
//!
//! The CLI's path: build a [`rub_model::System`], choose one [`ContactLaw`] per contact and
//! the [`ModelOptions`], make [`EquationsOfMotion::new`], an initial state with
//! [`EquationsOfMotion::state_from_physical`], run [`simulate`] with an [`Observer`]
//! (e.g. [`Recorder`]), then [`analyse`] a steady window.
//!
//! Units are SI (m, kg, s, N, rad, rad/s). This crate never writes files and prints nothing.

pub mod analysis;
pub mod contact;
pub mod error;
pub mod model;
pub mod observer;
pub mod ode;
pub mod simulate;
pub mod spin;
pub mod stick_slip;
mod terms;

pub use analysis::{
    analyse, full_spectrum, hann_windowed, rolling_slip_scales, ContactAnalysis, ContactRegime,
    Regime, RunAnalysis, SpectrumPeak, Statistics, COULOMB_ROLLING_STICK_FRACTION,
    FREQUENCY_LOCK_TOLERANCE, FULL_CONTACT_FRACTION, MODULATED_WHIP_ROLLING_FRACTION,
    ROLLING_CONE_MARGIN,
};
pub use contact::{
    achieved_restitution, contact_force, evaluate_contact, relative_slip_scale,
    restitution_hysteresis_factor, ContactGeometry, ContactKinematics, ContactLaw, ContactResponse,
    FrictionLaw, NormalDamping, NormalLaw,
};
pub use error::{DynamicsError, Result};
pub use model::{ContactState, EquationsOfMotion, ModelOptions, Reduction, SpinProfile, Unbalance};
pub use observer::{
    ContactEvent, ContactEventKind, NullObserver, Observer, Recorder, RunInfo, Sample,
    SimulationReport,
};
pub use ode::{
    absolute_tolerances, error_shares, integrate, Integration, IntegratorOptions, MassBand, Method,
    OdeError, OdeSystem, RankTwo, SolverKind, StepSink, StepStats,
};
pub use simulate::{circular_orbit_state, simulate, SimulationSettings};
pub use spin::{
    track_analyses, track_regimes, track_transitions, transient_jumps, CupAnemometer, DriveTorque,
    EnergyBalance, FreeSpin, FreeSpinOptions, FreeSpinReport, TrackTransition, TrackWindow,
    TransitionKind, WORK_STATES,
};
pub use stick_slip::{
    integrate_stick_slip, simulate_coulomb, simulate_coulomb_with, CoulombMode, CoulombSystem,
    FrictionContact, ModeSwitch, StickSlipIntegration, SwitchKind,
};
