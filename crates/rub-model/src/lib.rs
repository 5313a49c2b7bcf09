//! Linear rotor and stator models for rubsim.
//!
//! Builds the rotor and the stator from point masses, rigid bodies, Timoshenko
//! shaft elements, disks and supports; assembles them with their couplings and
//! contact stations into the complex isotropic form (for modal analysis and the
//! analytic solver) and the real form (for the time integrator); computes modes,
//! Campbell diagrams and modal reductions; the dense LU ([`lu`]) and its banded
//! counterpart with a bandwidth-reducing ordering ([`band`]) the engines solve with.
//!
//! Units are SI throughout (m, kg, s, N, rad, rad/s). This crate does no IO,
//! derives no `Deserialize`, and prints nothing.

pub mod band;
pub mod body;
pub mod element;
pub mod error;
pub mod lu;
pub mod modal;
pub mod reduction;
pub mod rules;
pub mod system;
pub mod tracking;

pub use body::{Body, CrossCoupling, DofKind, ShaftSegment, Support};
pub use element::{BeamElement, BeamTheory, Disk, Material, RigidBody};
pub use error::{ModelError, Result};
pub use modal::{
    campbell, campbell_real, campbell_with, complex_modes, complex_modes_and_shapes, real_modes,
    real_modes_and_shapes, Campbell, MissingSpin, Mode, ModesAndShapes, WhirlDirection,
};
pub use reduction::{
    contact_loaded_frequency, contact_receptance, reduce, reduce_with, ModalReduction,
    ReductionBasis, ReductionCheck, ReductionOptions, MAX_STATIC_ORDER,
};
pub use system::{ComplexForm, ContactStation, Coupling, PlanarAssembly, RealForm, System};
pub use tracking::{TrackLabel, Tracks};

/// Revolutions per minute to rad/s: `Ω = 2π n / 60`.
pub fn rpm_to_rad_per_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}

/// rad/s to revolutions per minute.
pub fn rad_per_s_to_rpm(rad_per_s: f64) -> f64 {
    rad_per_s * 30.0 / std::f64::consts::PI
}
