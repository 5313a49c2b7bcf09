//! Steady dry-friction whirl and whip solutions on any linear rotor/stator model
//! (physics.md §2): contact-point receptances `A(ω, Ω)`, the contact forces of a steady
//! precession `A f = c`, whirl admissibility and band edges, whip roots, mixed
//! solutions, and region maps as plain data.
//!
//! Entry points: build a [`RubModel`] from a `rub_model::System`, then call
//! [`whirl_scan`], [`whirl_phase_scan`], [`whip_solutions`], [`mixed_solutions`],
//! [`friction_precession_map`], [`spin_map`], or [`analyse_regions`] for all of them.
//! [`SingleContact`] is the closed form of physics.md §2.1, an independent code path.
//!
//! Units are SI (m, N, kg, s, rad, rad/s). Backward precession is `W = −ω > 0`.
//! This crate does no IO and prints nothing; every function is pure in its inputs.

pub mod closed_form;
pub mod error;
pub mod maps;
pub mod model;
pub mod orbit;
pub mod receptance;
pub mod reference;
pub mod regions;
mod roots;
pub mod whip;
pub mod whirl;

pub use closed_form::SingleContact;
pub use error::{AnalyticError, Result};
pub use maps::{
    friction_precession_map, spin_map, FrictionPrecessionMap, FrictionPrecessionMapRequest,
    PhaseCaseMap, SpinMap, SpinMapRequest, SpinWindow, WhipGrid,
};
pub use model::{ContactForces, ContactLaw, ContactParameters, RubModel, SpinRule, Workspace};
pub use orbit::{rolling_orbit, RollingOrbit};
pub use receptance::{ContactReceptance, ReceptanceWorkspace};
pub use regions::{analyse_regions, whirl_phase_cases, RegionReport, RegionRequest, WhirlCase};
pub use roots::RootSearchWork;
pub use whip::{
    mixed_solutions, whip_solutions, MixedBand, MixedReport, MixedRequest, MixedSolution,
    Rejections, WhipReport, WhipRequest, WhipSolution, WhipSpin, WHIP_RESIDUAL_TOLERANCE,
};
pub use whirl::{
    whirl_phase_scan, whirl_point, whirl_point_with, whirl_scan, BandEdge, EdgeCause, PhaseScan,
    PhaseScanRequest, WhirlBand, WhirlOutcome, WhirlPoint, WhirlRequest, WhirlScan,
};
