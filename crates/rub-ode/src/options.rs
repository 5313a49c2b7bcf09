//! What a caller chooses and gets back: the [`Method`], the [`IntegratorOptions`] with
//! their documented ranges, the [`SolverKind`] that ran and the [`Integration`] result.

use crate::error::{OdeError, Result};
use crate::stats::StepStats;

/// Which integrator to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Explicit Dormand–Prince 5(4) with dense output.
    DormandPrince,
    /// Linearly implicit RODAS4 (Hairer–Wanner), L-stable and stiffly accurate, order 4
    /// with an order-3 error estimate and order-3 dense output, using the system's Jacobian.
    Rodas,
    /// Variable-order (1–5) BDF/NDF in quasi-constant step-size form (Shampine–Reichelt,
    /// scipy's `BDF`), with a simplified Newton iteration on the system's Jacobian. Its
    /// error estimate follows the solution's own derivatives, so it takes long steps on
    /// steady rolling orbits held by stiff contacts (black-case-a whirl: 10× fewer steps than
    /// DP5 at rtol 1e-8). An event that changes the state (an elastic-plastic bristle
    /// reset) restarts it at order 1; other contact events keep its history.
    Bdf,
    /// Chooses before the run (docs/dynamics.md "Automatic choice"): on a system
    /// with a [`OdeSystem::reference_frequency`](crate::OdeSystem::reference_frequency) `ω_ref` (a rotor model), the stiffness ratio
    /// `S = ρ(J)/ω_ref` of the Jacobian's spectral radius at the start (power iteration)
    /// against the orbit's own frequency; when `S ≥` [`AUTOMATIC_STIFFNESS_RATIO`] on a
    /// second-order system whose lightest mode at or above [`AUTOMATIC_LIGHT_MODE_RATIO`]
    /// `· ω_ref` has a damping ratio below [`AUTOMATIC_LIGHT_DAMPING`], RADAU5; on another
    /// stiff-looking start a BDF/DP5
    /// trial over the first [`AUTOMATIC_TRIAL_FRACTION`] of the span picks BDF or DP5 by
    /// their step counts; else DP5. DP5 runs with Hairer's stiffness test (`h·ρ > 3` on 15
    /// accepted steps) switching to BDF.
    /// On a generic system (no reference frequency) DP5 with the test switching to RODAS4
    /// (BDF misses the tolerance 127× on Van der Pol where RODAS4 meets it). The choice and
    /// its numbers are [`Integration::method_reason`].
    Automatic,
    /// Generalised-α (Chung & Hulbert 1993) for `(q, q̇)` systems
    /// ([`OdeSystem::second_order`](crate::OdeSystem::second_order)): second order, unconditionally stable on linear
    /// problems, high-frequency spectral radius [`IntegratorOptions::spectral_radius`]
    /// (ρ∞ = 1: the trapezoidal rule, no numerical damping), Newton on the exact Jacobian at
    /// every iteration with the rank-two terms ([`OdeSystem::rank_two_terms`](crate::OdeSystem::rank_two_terms)) by the
    /// Woodbury identity, adaptive steps from the Zienkiewicz–Xie displacement error
    /// estimate (`generalized_alpha.rs`, docs/dynamics.md).
    GeneralizedAlpha,
    /// Radau IIA of order 5 (Hairer–Wanner's RADAU5, `radau.rs`): three-stage implicit
    /// Runge–Kutta, L-stable, so lightly damped modes far above `1/h` stay damped at any
    /// step (where BDF of order 5 is unstable for `h·ω ∈ [0.71, 9.4]`); simplified Newton on
    /// one real and one complex linear system with the system's Jacobian, kept across steps.
    Radau,
}

impl Method {
    /// The one integrator the method names; `None` for [`Method::Automatic`], which
    /// chooses before the run.
    pub fn solver(self) -> Option<SolverKind> {
        match self {
            Method::DormandPrince => Some(SolverKind::DormandPrince),
            Method::Rodas => Some(SolverKind::Rodas),
            Method::Bdf => Some(SolverKind::Bdf),
            Method::GeneralizedAlpha => Some(SolverKind::GeneralizedAlpha),
            Method::Radau => Some(SolverKind::Radau),
            Method::Automatic => None,
        }
    }
}

/// The integrator that actually ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverKind {
    /// Explicit Dormand–Prince 5(4).
    DormandPrince,
    /// RODAS4.
    Rodas,
    /// BDF/NDF orders 1–5.
    Bdf,
    /// Generalised-α.
    GeneralizedAlpha,
    /// Radau IIA order 5.
    Radau,
}

impl SolverKind {
    /// Short name for messages and output ("dopri5", "rodas4", "bdf", "generalized-alpha",
    /// "radau5").
    pub fn name(&self) -> &'static str {
        match self {
            SolverKind::DormandPrince => "dopri5",
            SolverKind::Rodas => "rodas4",
            SolverKind::Bdf => "bdf",
            SolverKind::GeneralizedAlpha => "generalized-alpha",
            SolverKind::Radau => "radau5",
        }
    }
}

/// Integrator options. Defaults: `rtol = 1e-8`, `atol = 1e-10` (state units; pick them from
/// the clearance), no initial-step guess, `h_max = ∞`, `h_min = 1e-12·|t_end − t_0|`,
/// 20 million steps, 60 consecutive rejections, output every 0.05 s, generalised-α
/// spectral radius ρ∞ = 0.8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorOptions {
    /// The method.
    pub method: Method,
    /// Relative tolerance (dimensionless), in `[1e-13, 1e-1]`.
    pub relative_tolerance: f64,
    /// Absolute tolerance (state units), > 0.
    pub absolute_tolerance: f64,
    /// First step (s); `None` picks it from the RHS (Hairer's `hinit`).
    pub initial_step: Option<f64>,
    /// Largest step (s), > 0.
    pub max_step: f64,
    /// Step-size floor as a fraction of the span (dimensionless), > 0.
    pub min_step_fraction: f64,
    /// Step budget.
    pub max_steps: usize,
    /// Error-test rejections in a row before failing.
    pub max_consecutive_rejections: usize,
    /// Output sampling interval `Δt_out` (s), > 0.
    pub sample_interval: f64,
    /// High-frequency spectral radius ρ∞ of [`Method::GeneralizedAlpha`] (dimensionless),
    /// in `[0, 1]`: 1 keeps every mode undamped (trapezoidal rule), 0 annihilates the
    /// highest ones in one step. Read by no other method.
    pub spectral_radius: f64,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            method: Method::DormandPrince,
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-10,
            initial_step: None,
            max_step: f64::INFINITY,
            min_step_fraction: 1e-12,
            max_steps: 20_000_000,
            max_consecutive_rejections: 60,
            sample_interval: 0.05,
            spectral_radius: 0.8,
        }
    }
}

impl IntegratorOptions {
    /// Checks every documented range.
    pub fn validate(&self) -> Result<()> {
        let tol = self.relative_tolerance;
        if !(tol.is_finite() && (1e-13..=1e-1).contains(&tol)) {
            return Err(OdeError::OutOfRange {
                name: "relative_tolerance".into(),
                value: tol,
                requirement: "must be in [1e-13, 1e-1]".into(),
            });
        }
        crate::error::require_positive("absolute_tolerance", self.absolute_tolerance)?;
        if let Some(step) = self.initial_step {
            crate::error::require_positive("initial_step", step)?;
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(OdeError::OutOfRange {
                name: "max_step".into(),
                value: self.max_step,
                requirement: "must be > 0".into(),
            });
        }
        crate::error::require_positive("min_step_fraction", self.min_step_fraction)?;
        crate::error::require_positive("sample_interval", self.sample_interval)?;
        if !(0.0..=1.0).contains(&self.spectral_radius) {
            return Err(OdeError::OutOfRange {
                name: "spectral_radius".into(),
                value: self.spectral_radius,
                requirement: "must be in [0, 1]".into(),
            });
        }
        Ok(())
    }
}

/// The result of [`integrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Integration {
    /// Final time (s).
    pub time: f64,
    /// Final state.
    pub state: Vec<f64>,
    /// Work done (both methods together when the automatic mode switched).
    pub stats: StepStats,
    /// The integrator that finished the run.
    pub solver: SolverKind,
    /// When the automatic mode switched to the implicit method (s), if it did.
    pub switched_at: Option<f64>,
    /// What the automatic mode chose and why, with the numbers that decided it (`None`
    /// for an explicitly requested method).
    pub method_reason: Option<String>,
}
