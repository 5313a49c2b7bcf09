//! The generic ODE layer: the [`OdeSystem`] trait every integrator drives, the
//! integrator options and statistics, and the one driver loop ([`integrate`]) shared by
//! the explicit Dormand–Prince 5(4), the linearly implicit RODAS4, the variable-order
//! BDF, the Radau IIA method of order 5 and the generalised-α method for second-order
//! systems.
//!
//! The driver owns step-size control, event location and uniform output sampling:
//! * **Events** (`g_k(t, y)` changing sign, e.g. contact onset `|d| − C = 0`) are located by
//!   stepping *to* them: a trial step whose end has a sign change is redone with the step
//!   shortened to the root of `g` on the trial's dense output (slightly past it), so the
//!   force kink falls at a step end instead of inside a step; this costs a retry, counted
//!   apart from the error-test rejections.
//! * **Samples** at `t_0 + k Δt_out` come from the method's dense output.
//!
//! Knows nothing of rotors or contacts. Allocates only in [`integrate`]'s set-up.

use rub_model::band::BandMatrix;

use crate::bdf::Bdf;
use crate::dopri::DormandPrince;
use crate::error::{DynamicsError, Result};
use crate::generalized_alpha::GeneralizedAlpha;
use crate::iteration::IterationMatrix;
use crate::radau::Radau;
use crate::rodas::Rodas4;

/// The banded mass form `M q̈ = F(t, q, q̇)` of a mechanical system
/// ([`OdeSystem::mass_band`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MassBand {
    /// `order[new] = old`: the coordinate order in which `M`, `∂F/∂q` and `∂F/∂q̇` are
    /// banded.
    pub order: Vec<usize>,
    /// `M` in that order (not factored); its band shape is the one
    /// [`OdeSystem::force_jacobian`] writes into.
    pub mass: BandMatrix,
}

/// The two `2 × 2` blocks of one rank-two term of a mechanical system's force Jacobian
/// ([`OdeSystem::rank_two_terms`]): the term adds `P D_q R` to `∂F/∂q` and `P D_v R` to
/// `∂F/∂q̇`, with `R` its `2 × n` rows and `P` its `n × 2` inputs
/// ([`OdeSystem::rank_two_maps`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RankTwo {
    /// `D_q`, row = output axis, column = axis of `R q`.
    pub displacement: [[f64; 2]; 2],
    /// `D_v`, row = output axis, column = axis of `R q̇`.
    pub velocity: [[f64; 2]; 2],
}

/// A first-order system `ẏ = f(t, y)` with optional event functions.
pub trait OdeSystem {
    /// Length of `y`.
    fn dimension(&self) -> usize;
    /// Writes `f(t, y)` into `derivative`. Must not allocate.
    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]);
    /// Writes `∂f/∂y` row-major (`dimension²`) and returns `true`, or returns `false` to
    /// let the implicit method difference `rhs` instead.
    fn jacobian(&mut self, _time: f64, _state: &[f64], _jacobian: &mut [f64]) -> bool {
        false
    }
    /// `Some(n)` when the state is `(q, q̇, …)` with `dimension = 2n` and the first `n`
    /// rates are exactly `q̇`, so that `∂f/∂y = [[0, I], [A, B]]`: the implicit methods then
    /// factor an `n × n` matrix instead of a `2n × 2n` one (see `iteration.rs`). `None` (the
    /// default) for any other system.
    fn second_order(&self) -> Option<usize> {
        None
    }
    /// `Some` when the system is `M q̈ = F(t, q, q̇)` on a `(q, q̇)` state
    /// ([`OdeSystem::second_order`]) with `M` and the force Jacobians banded in some
    /// coordinate order: the implicit methods then factor the banded
    /// `M − c ∂F/∂q̇ − c² ∂F/∂q` (see `iteration.rs`) from [`OdeSystem::force_jacobian`]
    /// instead of a dense `J`. `None` (the default) otherwise.
    fn mass_band(&self) -> Option<MassBand> {
        None
    }
    /// With [`OdeSystem::mass_band`]: adds `∂F/∂q` into `stiffness` and `∂F/∂q̇` into
    /// `damping` (zeroed by the caller, band order and shape of the mass band) at `(t, y)`
    /// and returns `true`. Must not allocate.
    fn force_jacobian(
        &mut self,
        _time: f64,
        _state: &[f64],
        _stiffness: &mut BandMatrix,
        _damping: &mut BandMatrix,
    ) -> bool {
        false
    }
    /// The fastest frequency (rad/s) the solution itself is expected to carry at `(t, y)`,
    /// for [`Method::Automatic`]'s choice: a rotor in rub precesses at most at `|Ω|R/C`
    /// (rolling whirl; whip precesses below it). `None` (the default): unknown, and the
    /// automatic mode keeps DP5 with the stiffness test switching to RODAS4.
    fn reference_frequency(&self, _time: f64, _state: &[f64]) -> Option<f64> {
        None
    }
    /// Number of rank-two terms of the force Jacobian of a `(q, q̇)` system
    /// ([`OdeSystem::second_order`]): the Jacobian ([`OdeSystem::force_jacobian`] when the
    /// system has a mass band, else the acceleration rows of [`OdeSystem::jacobian`]) is a
    /// part the terms leave out plus `Σ_k P_k D_k R_k`, with `D_k` the blocks of
    /// [`OdeSystem::rank_two_jacobians`]. The generalised-α method folds the terms into its
    /// factored matrix once per step size and follows their change at every Newton
    /// iteration by the Woodbury identity. 0 (the default): none.
    fn rank_two_terms(&self) -> usize {
        0
    }
    /// Term `term`'s maps `(rows, inputs)`: `rows` = `(col, R[0][col], R[1][col])` and
    /// `inputs` = `(row, P[row][0], P[row][1])` on their non-zeros, natural coordinate
    /// order, in the form of the Jacobian named in [`OdeSystem::rank_two_terms`].
    #[allow(clippy::type_complexity)]
    fn rank_two_maps(&self, _term: usize) -> (&[(usize, f64, f64)], &[(usize, f64, f64)]) {
        (&[], &[])
    }
    /// Writes each term's blocks at `(t, y)` into `blocks` (zero for a term that is
    /// inactive there). Must not allocate.
    fn rank_two_jacobians(&mut self, _time: f64, _state: &[f64], _blocks: &mut [RankTwo]) {}
    /// Writes each state component's absolute-tolerance scale into `scales` (length
    /// [`OdeSystem::dimension`], filled with 1 by the caller): component `i` is held to
    /// `atol · scales[i]`, with `atol` = [`IntegratorOptions::absolute_tolerance`] in the
    /// units of the components whose scale is 1, so that each component's tolerance is in
    /// its own units (a rotor model: metres for displacements, radians, m/s, rad/s; see
    /// docs/config.md "Tolerances"). The default keeps 1 for every component.
    fn tolerance_scales(&self, _time: f64, _state: &[f64], _scales: &mut [f64]) {}
    /// Number of event functions.
    fn n_events(&self) -> usize {
        0
    }
    /// Writes the event functions `g_k(t, y)`; an event is a sign change.
    fn events(&mut self, _time: f64, _state: &[f64], _values: &mut [f64]) {}
    /// Called at the end of the step that crossed event `event_idx` (`rising`: `g` went
    /// from negative to positive); may change the state (e.g. reset a bristle) and then
    /// returns `true`.
    fn apply_event(
        &mut self,
        _event_idx: usize,
        _rising: bool,
        _time: f64,
        _state: &mut [f64],
    ) -> bool {
        false
    }
}

/// Receives the output of the driver.
pub trait StepSink {
    /// A uniform output sample (from dense output).
    fn on_sample(&mut self, time: f64, state: &[f64]);
    /// A located event: `time` is the root, `state` the interpolated state there.
    fn on_event(&mut self, _event_idx: usize, _rising: bool, _time: f64, _state: &[f64]) {}
}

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
    /// with a [`OdeSystem::reference_frequency`] `ω_ref` (a rotor model), the stiffness ratio
    /// `S = ρ(J)/ω_ref` of the Jacobian's spectral radius at the start (power iteration)
    /// against the orbit's own frequency; when `S ≥` [`AUTOMATIC_STIFFNESS_RATIO`] a BDF/DP5
    /// trial over the first [`AUTOMATIC_TRIAL_FRACTION`] of the span picks BDF or DP5 by
    /// their step counts; else DP5. DP5 runs with Hairer's stiffness test (`h·ρ > 3` on 15
    /// accepted steps) switching to BDF.
    /// On a generic system (no reference frequency) DP5 with the test switching to RODAS4
    /// (BDF misses the tolerance 127× on Van der Pol where RODAS4 meets it). The choice and
    /// its numbers are [`Integration::method_reason`].
    Automatic,
    /// Generalised-α (Chung & Hulbert 1993) for `(q, q̇)` systems
    /// ([`OdeSystem::second_order`]): second order, unconditionally stable on linear
    /// problems, high-frequency spectral radius [`IntegratorOptions::spectral_radius`]
    /// (ρ∞ = 1: the trapezoidal rule, no numerical damping), Newton on the exact Jacobian at
    /// every iteration with the rank-two terms ([`OdeSystem::rank_two_terms`]) by the
    /// Woodbury identity, adaptive steps from the Zienkiewicz–Xie displacement error
    /// estimate (`generalized_alpha.rs`, docs/dynamics.md).
    GeneralizedAlpha,
    /// Radau IIA of order 5 (Hairer–Wanner's RADAU5, `radau.rs`): three-stage implicit
    /// Runge–Kutta, L-stable, so lightly damped modes far above `1/h` stay damped at any
    /// step (where BDF of order 5 is unstable for `h·ω ∈ [0.72, 9.4]`); simplified Newton on
    /// one real and one complex linear system with the system's Jacobian, kept across steps.
    Radau,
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

/// Work done by an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test.
    pub rejections: usize,
    /// Steps redone shorter to end at an event (not error-test rejections).
    pub event_retries: usize,
    /// Right-hand-side evaluations (including those for Jacobian differencing).
    pub rhs_calls: usize,
    /// Jacobian evaluations.
    pub jacobian_calls: usize,
    /// LU factorisations (RADAU5 counts its real and its complex LU as one each).
    pub factorisations: usize,
    /// Newton iterations (BDF and generalised-α: each one right-hand side and one solve;
    /// RADAU5: each three right-hand sides, one real and one complex solve).
    pub newton_iterations: usize,
    /// Events located.
    pub events: usize,
}

impl std::ops::AddAssign for StepStats {
    /// Adds every count; the destructuring names each field, so a field added to
    /// [`StepStats`] cannot be left out of a sum.
    fn add_assign(&mut self, more: Self) {
        let StepStats {
            steps,
            rejections,
            event_retries,
            rhs_calls,
            jacobian_calls,
            factorisations,
            newton_iterations,
            events,
        } = more;
        self.steps += steps;
        self.rejections += rejections;
        self.event_retries += event_retries;
        self.rhs_calls += rhs_calls;
        self.jacobian_calls += jacobian_calls;
        self.factorisations += factorisations;
        self.newton_iterations += newton_iterations;
        self.events += events;
    }
}

impl std::iter::Sum for StepStats {
    /// The total of the counts, field by field through [`AddAssign`](std::ops::AddAssign).
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        let mut total = StepStats::default();
        for more in iter {
            total += more;
        }
        total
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
            return Err(DynamicsError::OutOfRange {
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
            return Err(DynamicsError::OutOfRange {
                name: "max_step".into(),
                value: self.max_step,
                requirement: "must be > 0".into(),
            });
        }
        crate::error::require_positive("min_step_fraction", self.min_step_fraction)?;
        crate::error::require_positive("sample_interval", self.sample_interval)?;
        if !(0.0..=1.0).contains(&self.spectral_radius) {
            return Err(DynamicsError::OutOfRange {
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

/// What a one-step method offers the driver.
pub(crate) trait Stepper {
    /// Which method.
    fn kind(&self) -> SolverKind;
    /// Exponent of the error norm in the step-size update, `1/(p̂ + 1)`.
    fn error_exponent(&self) -> f64;
    /// Prepares a step from `(t, y)`; `fresh` means `f(t, y)` is not cached (first step, or
    /// after an event changed the state).
    fn begin<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        fresh: bool,
        stats: &mut StepStats,
    ) -> Result<()>;
    /// Attempts a step of size `step` from the state given to `begin`; writes the candidate
    /// into `new_state` and returns the scaled RMS error norm.
    fn attempt<S: OdeSystem>(
        &mut self,
        system: &mut S,
        time: f64,
        state: &[f64],
        step: f64,
        new_state: &mut [f64],
        tolerances: Tolerances<'_>,
        stats: &mut StepStats,
    ) -> Result<f64>;
    /// Forms the continuous extension of the last attempt from `(y₀, y₁)`, before the
    /// first [`Stepper::dense`] of that attempt (whether or not it was accepted since).
    /// Methods that always form it keep the default, which does nothing.
    fn prepare_dense(&mut self, _state: &[f64], _new_state: &[f64]) {}
    /// Dense output of the last attempt at `θ ∈ [0, 1]`.
    fn dense(&self, fraction: f64, out: &mut [f64]);
    /// Marks the last attempt accepted (enables first-same-as-last reuse).
    fn accept(&mut self);
    /// The method's own choice of the next step after the last attempt (`accepted`, or
    /// rejected with the error it returned), overriding the driver's controller; `None`
    /// (the default) keeps the driver's PI controller. Called after [`Stepper::accept`].
    fn propose_step(&self, _step: f64, _accepted: bool) -> Option<f64> {
        None
    }
    /// Writes `e_i / (atol_i + rtol·|y_i|)` of the last attempt's error estimate, whose
    /// RMS is the norm it returned, and returns `true`; `false` (the default) for a method
    /// that does not keep them. Read by [`error_shares`] only.
    fn error_ratios(&self, _out: &mut [f64]) -> bool {
        false
    }
    /// `h·ρ`, the stiffness estimate of the last accepted step, if the method has one.
    fn stiffness_estimate(&self) -> Option<f64> {
        None
    }
}

/// A sign change of an event function. Neither end exactly on the root counts: a start
/// on it (`before == 0`, e.g. an initial state placed at first touch) is not a crossing,
/// and a step that ends on it (`after == 0`) keeps its old sign in the driver, so the
/// crossing is found once, on the step that leaves the root (and a touch that returns to
/// the side it came from is none).
fn crossed(before: f64, after: f64) -> bool {
    before != 0.0 && after != 0.0 && (before < 0.0) != (after < 0.0)
}

/// The tolerances of an error norm: one relative tolerance and one absolute tolerance per
/// state component (`atol · scale_i`, [`OdeSystem::tolerance_scales`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tolerances<'a> {
    /// Relative tolerance (dimensionless).
    pub relative: f64,
    /// Absolute tolerance of each component, in its units.
    pub absolute: &'a [f64],
}

/// The absolute tolerance of each state component: `atol · scale_i` with the system's
/// [`OdeSystem::tolerance_scales`] at `(t, y)`; a scale that is not finite and positive
/// counts as 1.
pub fn absolute_tolerances<S: OdeSystem>(
    system: &S,
    time: f64,
    state: &[f64],
    absolute_tolerance: f64,
) -> Vec<f64> {
    let mut scales = vec![1.0; state.len()];
    system.tolerance_scales(time, state, &mut scales);
    scales
        .iter()
        .map(|scale| {
            let scale = if scale.is_finite() && *scale > 0.0 {
                *scale
            } else {
                1.0
            };
            absolute_tolerance * scale
        })
        .collect()
}

/// `sqrt(mean((v_i w_i)²))`: the RMS of `values` weighted by `weight` (inverse scales),
/// shared by the implicit steppers' Newton and error tests.
pub(crate) fn weighted_rms(values: &[f64], weight: &[f64]) -> f64 {
    let sum: f64 = values
        .iter()
        .zip(weight)
        .map(|(value, weight)| (value * weight).powi(2))
        .sum();
    (sum / values.len().max(1) as f64).sqrt()
}

/// Scaled RMS norm `sqrt(mean((e_i / (atol_i + rtol·max(|y_i|, |ŷ_i|)))²))`.
pub(crate) fn error_norm(
    error: &[f64],
    state: &[f64],
    new_state: &[f64],
    tolerances: Tolerances<'_>,
) -> f64 {
    let (relative, absolute) = (tolerances.relative, tolerances.absolute);
    let mut sum = 0.0;
    for idx in 0..error.len() {
        let scale = absolute[idx] + relative * state[idx].abs().max(new_state[idx].abs());
        let ratio = error[idx] / scale;
        sum += ratio * ratio;
    }
    (sum / error.len().max(1) as f64).sqrt()
}

/// Integrates `system` from `(start_time, initial_state)` to `end_time`.
///
/// Output: `sink.on_sample` at `start_time + k·sample_interval` (including the start and,
/// if it falls on the grid, the end), and `sink.on_event` at every located event.
///
/// A run that fails by a collapsed step, persistent rejections, a non-finite state or a
/// singular iteration matrix is recovered from its last accepted state: the same method
/// once more from a fresh start (BDF at order 1, every implicit method with a fresh
/// Jacobian), then the other methods in turn ([`fallbacks`]). Each retry is recorded in
/// [`Integration::method_reason`]; the run fails only when every method has failed
/// ([`DynamicsError::AllMethodsFailed`]). An exhausted step budget is not recovered: it
/// is shared by every method of the run.
pub fn integrate<S: OdeSystem, K: StepSink>(
    system: &mut S,
    start_time: f64,
    initial_state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    sink: &mut K,
) -> Result<Integration> {
    integrate_with(
        system,
        start_time,
        initial_state,
        end_time,
        options,
        sink,
        true,
    )
}

/// Which state components dominate the error norm of `method` (BDF or generalised-α) on
/// `system` from `(start_time, initial_state)` to `end_time`: per component, its share
/// of `Σ_steps Σ_i (e_i/sc_i)²` over the accepted steps (the shares sum to 1), with
/// `sc_i = atol_i + rtol·|y_i|` in each component's own units
/// ([`OdeSystem::tolerance_scales`]) when `own_units`, else with one `atol` for every
/// component. A diagnostic of the step-size control: the component whose share is near 1
/// is the one the steps are cut for. No recovery: a failure is returned.
pub fn error_shares<S: OdeSystem>(
    system: &mut S,
    start_time: f64,
    initial_state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    own_units: bool,
) -> Result<(StepStats, Vec<f64>)> {
    options.validate()?;
    let dimension = system.dimension();
    if initial_state.len() != dimension {
        return Err(DynamicsError::WrongLength {
            what: "initial state".into(),
            expected: dimension,
            got: initial_state.len(),
        });
    }
    let mut driver = Driver::new(system, start_time, initial_state, end_time, options);
    if !own_units {
        driver.absolute.fill(options.absolute_tolerance);
    }
    driver.shares = vec![0.0; dimension];
    let mut stats = StepStats::default();
    match options.method {
        Method::Bdf => {
            let matrix = IterationMatrix::for_system(system);
            let mut stepper = Bdf::new(dimension, matrix, options.relative_tolerance);
            driver.run(system, &mut stepper, &mut NullSink, &mut stats, false)?;
        }
        Method::GeneralizedAlpha => {
            let radius = options.spectral_radius;
            let mut stepper = GeneralizedAlpha::new(system, radius, options.relative_tolerance)?;
            driver.run(system, &mut stepper, &mut NullSink, &mut stats, false)?;
        }
        Method::Radau => {
            let matrix = IterationMatrix::for_system(system);
            let mut stepper = Radau::new(dimension, matrix, options.relative_tolerance);
            driver.run(system, &mut stepper, &mut NullSink, &mut stats, false)?;
        }
        _ => {
            return Err(DynamicsError::OutOfRange {
                name: "method".into(),
                value: f64::NAN,
                requirement: "error_shares keeps the error ratios of bdf, radau5 and \
                              generalized-alpha only"
                    .into(),
            })
        }
    }
    let total: f64 = driver.shares.iter().sum();
    if total > 0.0 {
        for share in &mut driver.shares {
            *share /= total;
        }
    }
    Ok((stats, driver.shares))
}

/// [`integrate`], with `recover = false` for the automatic mode's trial runs, whose
/// failures are part of the choice.
fn integrate_with<S: OdeSystem, K: StepSink>(
    system: &mut S,
    start_time: f64,
    initial_state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    sink: &mut K,
    recover: bool,
) -> Result<Integration> {
    options.validate()?;
    if initial_state.len() != system.dimension() {
        return Err(DynamicsError::WrongLength {
            what: "initial state".into(),
            expected: system.dimension(),
            got: initial_state.len(),
        });
    }
    if !end_time.is_finite()
        || end_time.partial_cmp(&start_time) != Some(std::cmp::Ordering::Greater)
    {
        return Err(DynamicsError::OutOfRange {
            name: "end_time".into(),
            value: end_time,
            requirement: format!("must be > start_time ({start_time})"),
        });
    }
    let mut driver = Driver::new(system, start_time, initial_state, end_time, options);
    let mut stats = StepStats::default();
    let mut switched_at = None;
    let mut method_reason = None;
    let mut recovery = Recovery::new(recover, options);
    let solver = match options.method {
        Method::DormandPrince => {
            let mut stepper = DormandPrince::new(initial_state.len(), false);
            let first = driver.run(system, &mut stepper, sink, &mut stats, false);
            recovery.finish(
                first,
                SolverKind::DormandPrince,
                &mut driver,
                system,
                sink,
                &mut stats,
            )?
        }
        Method::Rodas => {
            let mut stepper = Rodas4::new(initial_state.len(), IterationMatrix::for_system(system));
            let first = driver.run(system, &mut stepper, sink, &mut stats, false);
            recovery.finish(
                first,
                SolverKind::Rodas,
                &mut driver,
                system,
                sink,
                &mut stats,
            )?
        }
        Method::Bdf => {
            let mut stepper = Bdf::new(
                initial_state.len(),
                IterationMatrix::for_system(system),
                options.relative_tolerance,
            );
            let first = driver.run(system, &mut stepper, sink, &mut stats, false);
            recovery.finish(
                first,
                SolverKind::Bdf,
                &mut driver,
                system,
                sink,
                &mut stats,
            )?
        }
        Method::GeneralizedAlpha => {
            let mut stepper =
                GeneralizedAlpha::new(system, options.spectral_radius, options.relative_tolerance)?;
            let first = driver.run(system, &mut stepper, sink, &mut stats, false);
            recovery.finish(
                first,
                SolverKind::GeneralizedAlpha,
                &mut driver,
                system,
                sink,
                &mut stats,
            )?
        }
        Method::Radau => {
            let mut stepper = Radau::new(
                initial_state.len(),
                IterationMatrix::for_system(system),
                options.relative_tolerance,
            );
            let first = driver.run(system, &mut stepper, sink, &mut stats, false);
            recovery.finish(
                first,
                SolverKind::Radau,
                &mut driver,
                system,
                sink,
                &mut stats,
            )?
        }
        Method::Automatic => {
            let choice = automatic_choice(
                system,
                start_time,
                initial_state,
                end_time,
                options,
                &mut stats,
            );
            let mut reason = choice.reason;
            if choice.bdf {
                let mut stepper = Bdf::new(
                    initial_state.len(),
                    IterationMatrix::for_system(system),
                    options.relative_tolerance,
                );
                let first = driver.run(system, &mut stepper, sink, &mut stats, false);
                method_reason = Some(reason);
                recovery.finish(
                    first,
                    SolverKind::Bdf,
                    &mut driver,
                    system,
                    sink,
                    &mut stats,
                )?
            } else {
                let mut stepper = DormandPrince::new(initial_state.len(), true);
                let solver = match driver.run(system, &mut stepper, sink, &mut stats, true) {
                    Ok(RunEnd::Finished) => SolverKind::DormandPrince,
                    Err(error) => recovery.finish(
                        Err(error),
                        SolverKind::DormandPrince,
                        &mut driver,
                        system,
                        sink,
                        &mut stats,
                    )?,
                    Ok(RunEnd::Stiff) => {
                        let at = driver.time;
                        switched_at = Some(at);
                        let matrix = IterationMatrix::for_system(system);
                        let target = if choice.switch_to_bdf {
                            let mut implicit =
                                Bdf::new(initial_state.len(), matrix, options.relative_tolerance);
                            let first = driver.run(system, &mut implicit, sink, &mut stats, false);
                            recovery.finish(
                                first,
                                SolverKind::Bdf,
                                &mut driver,
                                system,
                                sink,
                                &mut stats,
                            )?
                        } else {
                            let mut implicit = Rodas4::new(initial_state.len(), matrix);
                            let first = driver.run(system, &mut implicit, sink, &mut stats, false);
                            recovery.finish(
                                first,
                                SolverKind::Rodas,
                                &mut driver,
                                system,
                                sink,
                                &mut stats,
                            )?
                        };
                        reason.push_str(&format!(
                            "; DP5's stiffness test fired (h·ρ > {STIFFNESS_THRESHOLD} on \
                             {STIFF_STEPS} steps) at t = {:.6e} s: {} for the rest",
                            at,
                            target.name()
                        ));
                        target
                    }
                };
                method_reason = Some(reason);
                solver
            }
        }
    };
    if !recovery.notes.is_empty() {
        let notes = recovery.notes.join("; ");
        method_reason = Some(match method_reason {
            Some(reason) => format!("{reason}; recovered: {notes}"),
            None => format!(
                "{}: requested; recovered: {notes}",
                recovery.requested.map_or("", |kind| kind.name())
            ),
        });
    }
    Ok(Integration {
        time: driver.time,
        state: driver.state.clone(),
        stats,
        solver,
        switched_at,
        method_reason,
    })
}

/// Stiffness ratio `ρ(J)/ω_ref` at or above which [`Method::Automatic`] tries BDF against
/// DP5 on a system with a reference frequency; below it, DP5. Measured on every shipped
/// config (`scripts/method_choice.py`, docs/validation.md "Automatic method choice"): the
/// loaded rub starts have ratios 15–1.3e4, the starts without contact force 1.1–2.7, and
/// DP5 is the fastest method meeting the tolerance on the latter.
pub const AUTOMATIC_STIFFNESS_RATIO: f64 = 10.0;
/// Power-iteration steps of the spectral-radius estimate.
const POWER_ITERATIONS: usize = 96;

/// Share of the span over which a stiff-looking start is tried with BDF and DP5.
pub const AUTOMATIC_TRIAL_FRACTION: f64 = 0.05;
/// A BDF step costs about this many DP5 steps (callgrind on black-case-a: 9.5 k against
/// 5.8 k instructions, 1.6×; 1.6× in CPU time on the two-bushing rotor; less on the beam
/// models, where a DP5 step is six dense right-hand sides): BDF wins the trial when its
/// steps times this are fewer than DP5's.
pub const AUTOMATIC_BDF_STEP_WEIGHT: f64 = 2.0;

struct AutomaticChoice {
    bdf: bool,
    switch_to_bdf: bool,
    reason: String,
}

/// Receives nothing: the sink of the automatic mode's trial runs.
struct NullSink;

impl StepSink for NullSink {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
}

/// The trial of a stiff-looking start: BDF, then DP5 with a step budget of
/// [`AUTOMATIC_BDF_STEP_WEIGHT`] × BDF's steps, over the first
/// [`AUTOMATIC_TRIAL_FRACTION`] of the span, into no output. Returns whether BDF won and
/// the sentence saying so; the trials' work is added to `stats`.
fn trial<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    stats: &mut StepStats,
) -> (bool, String) {
    let trial_end = time + AUTOMATIC_TRIAL_FRACTION * (end_time - time);
    let mut add = |work: &StepStats| *stats += *work;
    let span = format!("trial to t = {trial_end:.4e} s");
    let bdf_options = IntegratorOptions {
        method: Method::Bdf,
        ..*options
    };
    let bdf = match integrate_with(
        system,
        time,
        state,
        trial_end,
        &bdf_options,
        &mut NullSink,
        false,
    ) {
        Ok(run) => run.stats,
        Err(error) => return (false, format!("{span}: bdf failed ({error})")),
    };
    add(&bdf);
    let budget = (AUTOMATIC_BDF_STEP_WEIGHT * bdf.steps as f64).ceil() as usize;
    let dopri_options = IntegratorOptions {
        method: Method::DormandPrince,
        max_steps: budget.max(1),
        ..*options
    };
    match integrate_with(
        system,
        time,
        state,
        trial_end,
        &dopri_options,
        &mut NullSink,
        false,
    ) {
        Ok(run) => {
            add(&run.stats);
            let bdf_wins = budget < run.stats.steps;
            (
                bdf_wins,
                format!(
                    "{span}: bdf {} steps × {AUTOMATIC_BDF_STEP_WEIGHT} {} dopri5 {} steps",
                    bdf.steps,
                    if bdf_wins { "<" } else { ">=" },
                    run.stats.steps
                ),
            )
        }
        Err(DynamicsError::TooManySteps {
            stats: work,
            time: at,
            ..
        }) => {
            add(&work);
            (
                true,
                format!(
                    "{span}: bdf {} steps × {AUTOMATIC_BDF_STEP_WEIGHT} < dopri5 (over its \
                     budget of {budget} steps at t = {:.4e} s)",
                    bdf.steps, at
                ),
            )
        }
        Err(error) => (true, format!("{span}: dopri5 failed ({error})")),
    }
}

/// [`Method::Automatic`]'s choice at the start (see there).
fn automatic_choice<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    stats: &mut StepStats,
) -> AutomaticChoice {
    let Some(reference) = system
        .reference_frequency(time, state)
        .filter(|w| w.is_finite())
    else {
        return AutomaticChoice {
            bdf: false,
            switch_to_bdf: false,
            reason: "dopri5: generic system (no reference frequency), RODAS4 if DP5's \
                     stiffness test fires"
                .into(),
        };
    };
    let radius = spectral_radius(system, time, state, stats);
    match radius {
        Some(radius) if reference > 0.0 && radius.is_finite() => {
            let ratio = radius / reference;
            let stiff = ratio >= AUTOMATIC_STIFFNESS_RATIO;
            let ratio_text = format!(
                "stiffness ratio ρ(J)/ω_ref = {radius:.3e}/{reference:.3e} rad/s = {ratio:.3e} \
                 {} {AUTOMATIC_STIFFNESS_RATIO}",
                if stiff { ">=" } else { "<" },
            );
            let (bdf, trial_text) = if stiff {
                let (bdf, text) = trial(system, time, state, end_time, options, stats);
                (bdf, format!("; {text}"))
            } else {
                (false, String::new())
            };
            AutomaticChoice {
                bdf,
                switch_to_bdf: true,
                reason: format!(
                    "{}: {ratio_text}{trial_text}",
                    if bdf { "bdf" } else { "dopri5" }
                ),
            }
        }
        _ => AutomaticChoice {
            bdf: false,
            switch_to_bdf: true,
            reason: format!(
                "dopri5: no stiffness ratio (ω_ref = {reference:.3e} rad/s, ρ(J) {}), BDF if \
                 DP5's stiffness test fires",
                radius.map_or("not available".to_string(), |r| format!("= {r:.3e} 1/s"))
            ),
        },
    }
}

/// The spectral radius of `∂f/∂y` at `(t, y)` by power iteration from a fixed start
/// vector (deterministic): the mean growth `‖J^k x‖` over the second half of
/// [`POWER_ITERATIONS`] steps, which converges to `max|λ|` also when the dominant
/// eigenvalues are a complex pair (the norm oscillates, its mean growth does not).
/// `None` when the system has no analytic Jacobian. Counts one Jacobian evaluation.
fn spectral_radius<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    stats: &mut StepStats,
) -> Option<f64> {
    let dim = state.len();
    let mut jacobian = vec![0.0; dim * dim];
    if !system.jacobian(time, state, &mut jacobian) {
        return None;
    }
    stats.jacobian_calls += 1;
    let mut vector: Vec<f64> = (0..dim).map(|i| ((i + 1) as f64).sin()).collect();
    let mut next = vec![0.0; dim];
    let mut log_growth = 0.0;
    for iteration in 0..POWER_ITERATIONS {
        for (row, out) in next.iter_mut().enumerate() {
            *out = jacobian[row * dim..(row + 1) * dim]
                .iter()
                .zip(&vector)
                .map(|(a, x)| a * x)
                .sum();
        }
        let norm = next.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            // J x = 0 on the whole Krylov space: no eigenvalue away from zero is reached.
            return (norm == 0.0).then_some(0.0);
        }
        if iteration >= POWER_ITERATIONS / 2 {
            log_growth += norm.ln();
        }
        for (x, v) in vector.iter_mut().zip(&next) {
            *x = v / norm;
        }
    }
    Some((log_growth / (POWER_ITERATIONS - POWER_ITERATIONS / 2) as f64).exp())
}

/// Fresh starts of one method after a failure, each granted only when the method got
/// past the time of its previous failure; after that (or when it failed again where it
/// failed before) the run moves on to the next method of [`fallbacks`].
pub const MAX_RESTARTS: usize = 4;

/// The methods tried, in turn, once `kind` has failed for good: an implicit method hands
/// over to the other implicit one, then to DP5 (a step collapse of an implicit method is
/// often a kink its error estimate cannot pass, which the explicit method steps across);
/// DP5 hands over to the implicit methods (its step collapses under stiffness).
pub fn fallbacks(kind: SolverKind) -> &'static [SolverKind] {
    match kind {
        SolverKind::Bdf => &[SolverKind::Rodas, SolverKind::DormandPrince],
        SolverKind::Rodas => &[SolverKind::Bdf, SolverKind::DormandPrince],
        SolverKind::DormandPrince => &[SolverKind::Rodas, SolverKind::Bdf],
        SolverKind::GeneralizedAlpha => &[
            SolverKind::Bdf,
            SolverKind::Rodas,
            SolverKind::DormandPrince,
        ],
        SolverKind::Radau => &[
            SolverKind::Bdf,
            SolverKind::Rodas,
            SolverKind::DormandPrince,
        ],
    }
}

/// Failures that a fresh start or another method may get past (not a spent step budget,
/// which every method of the run shares, nor a bad argument).
fn recoverable(error: &DynamicsError) -> bool {
    matches!(
        error,
        DynamicsError::StepSizeCollapse { .. }
            | DynamicsError::TooManyRejections { .. }
            | DynamicsError::NonFiniteState { .. }
            | DynamicsError::SingularIterationMatrix { .. }
    )
}

/// The recovery of [`integrate`]: restarts and method switches from the last accepted
/// state, and the notes that say what was done.
struct Recovery {
    enabled: bool,
    options: IntegratorOptions,
    /// The method the run started with (for the notes of an explicitly requested one).
    requested: Option<SolverKind>,
    /// One sentence per restart or switch, in order.
    notes: Vec<String>,
}

impl Recovery {
    fn new(enabled: bool, options: &IntegratorOptions) -> Self {
        Self {
            enabled,
            options: *options,
            requested: None,
            notes: Vec::new(),
        }
    }

    /// Takes the outcome of `kind`'s run; on a recoverable failure restarts it and then
    /// runs the [`fallbacks`] from the driver's last accepted state until one reaches the
    /// end. Returns the method that finished.
    fn finish<S: OdeSystem, K: StepSink>(
        &mut self,
        outcome: Result<RunEnd>,
        kind: SolverKind,
        driver: &mut Driver,
        system: &mut S,
        sink: &mut K,
        stats: &mut StepStats,
    ) -> Result<SolverKind> {
        self.requested.get_or_insert(kind);
        let mut error = match outcome {
            Ok(_) => return Ok(kind),
            Err(error) if self.enabled && recoverable(&error) => error,
            Err(error) => return Err(error),
        };
        let mut current = kind;
        let mut chain = fallbacks(kind).iter().copied();
        let mut restarts = 0;
        let mut failed_at = f64::NEG_INFINITY;
        let mut failures = Vec::new();
        loop {
            let at = driver.time;
            if restarts < MAX_RESTARTS && at > failed_at {
                restarts += 1;
                failed_at = at;
                let fresh = match current {
                    SolverKind::Bdf => " at order 1 with a fresh Jacobian",
                    SolverKind::DormandPrince => "",
                    _ => " with a fresh Jacobian",
                };
                self.notes.push(format!(
                    "{error}; {} restarted from t = {at} s{fresh}",
                    current.name()
                ));
            } else {
                failures.push(error.to_string());
                let Some(next) = chain.next() else {
                    return Err(DynamicsError::AllMethodsFailed {
                        time: at,
                        end_time: driver.end_time,
                        failures: failures.join("; "),
                        stats: *stats,
                    });
                };
                self.notes
                    .push(format!("{error}; {} from t = {at} s", next.name()));
                current = next;
                restarts = 0;
                failed_at = f64::NEG_INFINITY;
            }
            // A fresh step-size guess at the restart state.
            driver.step = 0.0;
            match self.run(current, driver, system, sink, stats) {
                Ok(()) => return Ok(current),
                Err(next_error) if recoverable(&next_error) => error = next_error,
                Err(next_error) => return Err(next_error),
            }
        }
    }

    /// One run of `kind` from the driver's state to the end (no stiffness test).
    fn run<S: OdeSystem, K: StepSink>(
        &self,
        kind: SolverKind,
        driver: &mut Driver,
        system: &mut S,
        sink: &mut K,
        stats: &mut StepStats,
    ) -> Result<()> {
        let dimension = driver.state.len();
        let tolerance = self.options.relative_tolerance;
        match kind {
            SolverKind::DormandPrince => {
                let mut stepper = DormandPrince::new(dimension, false);
                driver.run(system, &mut stepper, sink, stats, false)?;
            }
            SolverKind::Rodas => {
                let mut stepper = Rodas4::new(dimension, IterationMatrix::for_system(system));
                driver.run(system, &mut stepper, sink, stats, false)?;
            }
            SolverKind::Bdf => {
                let matrix = IterationMatrix::for_system(system);
                let mut stepper = Bdf::new(dimension, matrix, tolerance);
                driver.run(system, &mut stepper, sink, stats, false)?;
            }
            SolverKind::GeneralizedAlpha => {
                let radius = self.options.spectral_radius;
                let mut stepper = GeneralizedAlpha::new(system, radius, tolerance)?;
                driver.run(system, &mut stepper, sink, stats, false)?;
            }
            SolverKind::Radau => {
                let matrix = IterationMatrix::for_system(system);
                let mut stepper = Radau::new(dimension, matrix, tolerance);
                driver.run(system, &mut stepper, sink, stats, false)?;
            }
        }
        Ok(())
    }
}

enum RunEnd {
    Finished,
    Stiff,
}

/// Hairer's stiffness test (dopri5.f): `h·ρ` above this on [`STIFF_STEPS`] accepted
/// steps, the count reset only by [`NON_STIFF_RESET`] non-stiff steps in a row. dopri5
/// uses 3.25, the edge of DP5's stability region on the negative real axis (≈ 3.3); we take
/// 3.0 because a step-size controller at the stability limit hovers just below the edge.
const STIFFNESS_THRESHOLD: f64 = 3.0;
const NON_STIFF_RESET: usize = 6;
/// Consecutive stiff-looking steps before switching (dopri5's `nstiff` counter uses 15).
const STIFF_STEPS: usize = 15;
/// Step-size controller: safety factor 0.9 and growth limits 0.2–10 (dopri5 defaults).
const SAFETY: f64 = 0.9;
const SHRINK_LIMIT: f64 = 0.2;
const GROWTH_LIMIT: f64 = 10.0;
/// At most this many event retries of one step before it is taken as it is.
const MAX_EVENT_RETRIES: usize = 4;
/// A root within this fraction of the trial's end is taken at the end (no retry).
const EVENT_END_FRACTION: f64 = 1e-6;
/// A root within this fraction of the trial's start is stepped across (no retry): the
/// kink then sits in the first thousandth of the step, whose error the error test weighs.
const EVENT_START_FRACTION: f64 = 1e-3;
/// Overshoot of the retried step past the located root, as a fraction of the step, so
/// the kink lies just inside the step's end rather than just after it.
const EVENT_OVERSHOOT: f64 = 1e-7;

struct Driver {
    time: f64,
    end_time: f64,
    state: Vec<f64>,
    new_state: Vec<f64>,
    scratch: Vec<f64>,
    events_old: Vec<f64>,
    events_new: Vec<f64>,
    events_probe: Vec<f64>,
    /// Absolute tolerance of each state component ([`absolute_tolerances`]).
    absolute: Vec<f64>,
    /// Per component, `Σ (e_i/sc_i)²` over the accepted steps ([`error_shares`]; empty:
    /// not kept).
    shares: Vec<f64>,
    step: f64,
    fresh: bool,
    next_sample: usize,
    start_time: f64,
    options: IntegratorOptions,
}

impl Driver {
    fn new<S: OdeSystem>(
        system: &mut S,
        start_time: f64,
        initial_state: &[f64],
        end_time: f64,
        options: &IntegratorOptions,
    ) -> Self {
        let n_events = system.n_events();
        let mut events_old = vec![0.0; n_events];
        system.events(start_time, initial_state, &mut events_old);
        Self {
            time: start_time,
            end_time,
            state: initial_state.to_vec(),
            new_state: vec![0.0; initial_state.len()],
            scratch: vec![0.0; initial_state.len()],
            events_new: vec![0.0; n_events],
            events_probe: vec![0.0; n_events],
            events_old,
            absolute: absolute_tolerances(
                system,
                start_time,
                initial_state,
                options.absolute_tolerance,
            ),
            shares: Vec::new(),
            step: 0.0,
            fresh: true,
            next_sample: 0,
            start_time,
            options: *options,
        }
    }

    fn sample_time(&self, index: usize) -> f64 {
        self.start_time + index as f64 * self.options.sample_interval
    }

    fn initial_step<S: OdeSystem>(&mut self, system: &mut S, stats: &mut StepStats) -> f64 {
        if let Some(step) = self.options.initial_step {
            return step;
        }
        // Hairer's hinit, simplified: h = 0.01 ‖y‖/‖f‖, limited by the span.
        let absolute = std::mem::take(&mut self.absolute);
        let tolerances = Tolerances {
            relative: self.options.relative_tolerance,
            absolute: &absolute,
        };
        system.rhs(self.time, &self.state, &mut self.scratch);
        stats.rhs_calls += 1;
        let zeros = vec![0.0; self.state.len()];
        let state_norm = error_norm(&self.state, &zeros, &self.state, tolerances);
        let rate_norm = error_norm(&self.scratch, &zeros, &self.state, tolerances);
        self.absolute = absolute;
        let guess = if state_norm < 1e-5 || rate_norm < 1e-5 {
            1e-6
        } else {
            0.01 * state_norm / rate_norm
        };
        guess
            .min(self.options.max_step)
            .min(self.end_time - self.time)
    }

    fn run<S: OdeSystem, P: Stepper, K: StepSink>(
        &mut self,
        system: &mut S,
        stepper: &mut P,
        sink: &mut K,
        stats: &mut StepStats,
        detect_stiffness: bool,
    ) -> Result<RunEnd> {
        if self.step <= 0.0 {
            self.step = self.initial_step(system, stats);
        }
        let absolute = std::mem::take(&mut self.absolute);
        let outcome = self.steps(system, stepper, sink, stats, detect_stiffness, &absolute);
        self.absolute = absolute;
        outcome
    }

    /// The step loop of [`Driver::run`], with the absolute tolerances borrowed apart.
    fn steps<S: OdeSystem, P: Stepper, K: StepSink>(
        &mut self,
        system: &mut S,
        stepper: &mut P,
        sink: &mut K,
        stats: &mut StepStats,
        detect_stiffness: bool,
        absolute: &[f64],
    ) -> Result<RunEnd> {
        let span = self.end_time - self.start_time;
        let floor = self.options.min_step_fraction * span;
        let tolerances = Tolerances {
            relative: self.options.relative_tolerance,
            absolute,
        };
        if self.next_sample == 0 {
            sink.on_sample(self.time, &self.state);
            self.next_sample = 1;
        }
        self.fresh = true;
        let mut consecutive_rejections = 0;
        let mut stiff_count = 0;
        let mut non_stiff_count = 0;
        let mut previous_error: f64 = 1e-4;
        let exponent = stepper.error_exponent();
        while self.time < self.end_time {
            if stats.steps >= self.options.max_steps {
                return Err(DynamicsError::TooManySteps {
                    solver: stepper.kind().name(),
                    time: self.time,
                    end_time: self.end_time,
                    step: self.step,
                    max_steps: self.options.max_steps,
                    stats: *stats,
                });
            }
            stepper.begin(system, self.time, &self.state, self.fresh, stats)?;
            self.fresh = false;
            let mut step = self.step.min(self.options.max_step);
            let mut at_end = false;
            if self.time + step >= self.end_time || self.time + 1.01 * step >= self.end_time {
                step = self.end_time - self.time;
                at_end = true;
            }
            let mut event_retries = 0;
            let accepted_error;
            // Whether `events_new` holds the events at the end of the current trial.
            let mut events_current;
            loop {
                events_current = false;
                if step < floor {
                    return Err(DynamicsError::StepSizeCollapse {
                        solver: stepper.kind().name(),
                        time: self.time,
                        step,
                        floor,
                        stats: *stats,
                    });
                }
                let error = stepper.attempt(
                    system,
                    self.time,
                    &self.state,
                    step,
                    &mut self.new_state,
                    tolerances,
                    stats,
                )?;
                if let Some(component) = self.new_state.iter().position(|v| !v.is_finite()) {
                    // A trial that overflows (e.g. an implicit stage evaluated deep inside a
                    // stiff contact after a long free flight) is a step too long: reject it
                    // and shrink. Only a non-finite state that persists is an error.
                    stats.rejections += 1;
                    consecutive_rejections += 1;
                    if consecutive_rejections > self.options.max_consecutive_rejections {
                        return Err(DynamicsError::NonFiniteState {
                            solver: stepper.kind().name(),
                            time: self.time,
                            step,
                            component,
                            stats: *stats,
                        });
                    }
                    step *= SHRINK_LIMIT;
                    at_end = false;
                    continue;
                }
                // Events: step to the earliest root if it lies well inside the trial.
                if !self.events_old.is_empty()
                    && event_retries < MAX_EVENT_RETRIES
                    && error.is_finite()
                {
                    let trial_end = if at_end {
                        self.end_time
                    } else {
                        self.time + step
                    };
                    system.events(trial_end, &self.new_state, &mut self.events_new);
                    events_current = true;
                    let resolution = self.options.absolute_tolerance;
                    if let Some(fraction) = self.earliest_root(system, stepper, step, resolution) {
                        if fraction > EVENT_START_FRACTION && fraction < 1.0 - EVENT_END_FRACTION {
                            event_retries += 1;
                            stats.event_retries += 1;
                            step *= (fraction + EVENT_OVERSHOOT).min(1.0);
                            at_end = false;
                            continue;
                        }
                    }
                }
                if error.is_finite() && error <= 1.0 {
                    accepted_error = error;
                    break;
                }
                stats.rejections += 1;
                consecutive_rejections += 1;
                if consecutive_rejections > self.options.max_consecutive_rejections {
                    return Err(DynamicsError::TooManyRejections {
                        solver: stepper.kind().name(),
                        time: self.time,
                        step,
                        consecutive: consecutive_rejections,
                        stats: *stats,
                    });
                }
                let factor = if error.is_finite() {
                    (SAFETY * error.powf(-exponent)).clamp(SHRINK_LIMIT, 1.0)
                } else {
                    SHRINK_LIMIT
                };
                step = stepper.propose_step(step, false).unwrap_or(step * factor);
                at_end = false;
            }
            consecutive_rejections = 0;
            stats.steps += 1;
            if !self.shares.is_empty() && stepper.error_ratios(&mut self.scratch) {
                for (share, ratio) in self.shares.iter_mut().zip(&self.scratch) {
                    *share += ratio * ratio;
                }
            }
            stepper.accept();
            let new_time = if at_end {
                self.end_time
            } else {
                self.time + step
            };
            // Samples inside (t, t + h].
            loop {
                let sample_time = self.sample_time(self.next_sample);
                if sample_time > new_time + 1e-12 * span {
                    break;
                }
                let fraction = ((sample_time - self.time) / step).clamp(0.0, 1.0);
                stepper.prepare_dense(&self.state, &self.new_state);
                stepper.dense(fraction, &mut self.scratch);
                sink.on_sample(sample_time, &self.scratch);
                self.next_sample += 1;
            }
            // Events crossed in this step (their roots at or near its end).
            let mut state_changed = false;
            if !self.events_old.is_empty() {
                if !events_current {
                    system.events(new_time, &self.new_state, &mut self.events_new);
                }
                for event_idx in 0..self.events_old.len() {
                    let before = self.events_old[event_idx];
                    let after = self.events_new[event_idx];
                    if crossed(before, after) {
                        stepper.prepare_dense(&self.state, &self.new_state);
                        let fraction = self.locate(system, stepper, step, event_idx);
                        stepper.dense(fraction, &mut self.scratch);
                        let rising = after >= 0.0;
                        sink.on_event(
                            event_idx,
                            rising,
                            self.time + fraction * step,
                            &self.scratch,
                        );
                        stats.events += 1;
                        state_changed |=
                            system.apply_event(event_idx, rising, new_time, &mut self.new_state);
                    }
                }
                if state_changed {
                    system.events(new_time, &self.new_state, &mut self.events_new);
                }
                // A step that ends exactly on a root (g = 0) keeps the sign it came from, so
                // the crossing is found on the next step rather than lost.
                for (old, new) in self.events_old.iter_mut().zip(&self.events_new) {
                    if *new != 0.0 {
                        *old = *new;
                    }
                }
            }
            self.time = new_time;
            self.state.copy_from_slice(&self.new_state);
            if state_changed {
                self.fresh = true;
            }
            // Step-size update (PI controller, dopri5's β = 0.04).
            let error = accepted_error.max(1e-10);
            let beta = 0.04;
            let factor = SAFETY * error.powf(-(exponent - 0.75 * beta)) * previous_error.powf(beta);
            previous_error = error.max(1e-4);
            self.step = stepper
                .propose_step(step, true)
                .unwrap_or(step * factor.clamp(SHRINK_LIMIT, GROWTH_LIMIT));
            if detect_stiffness {
                if let Some(estimate) = stepper.stiffness_estimate() {
                    if estimate > STIFFNESS_THRESHOLD {
                        non_stiff_count = 0;
                        stiff_count += 1;
                        if stiff_count >= STIFF_STEPS {
                            return Ok(RunEnd::Stiff);
                        }
                    } else {
                        non_stiff_count += 1;
                        if non_stiff_count >= NON_STIFF_RESET {
                            stiff_count = 0;
                        }
                    }
                }
            }
        }
        Ok(RunEnd::Finished)
    }

    /// Earliest root fraction among events whose sign differs between `events_old` and
    /// `events_new`, on the stepper's dense output of the current attempt.
    ///
    /// A crossing with both values within the absolute tolerance `resolution` of zero is
    /// left out: the solution is not resolved to that level, so its root is noise (a
    /// grazing contact started exactly at the clearance, `|g| ~ 1e-16 m`), and stepping to
    /// it cut the steps geometrically until they collapsed (seen on full-model BDF,
    /// `study/flex.toml` at Ω = 7 rad/s). It is still located and reported at the step's
    /// end, as every crossing is.
    fn earliest_root<S: OdeSystem, P: Stepper>(
        &mut self,
        system: &mut S,
        stepper: &mut P,
        step: f64,
        resolution: f64,
    ) -> Option<f64> {
        let mut earliest: Option<f64> = None;
        for event_idx in 0..self.events_old.len() {
            let (before, after) = (self.events_old[event_idx], self.events_new[event_idx]);
            if crossed(before, after) && before.abs().max(after.abs()) > resolution {
                stepper.prepare_dense(&self.state, &self.new_state);
                let fraction = self.locate(system, stepper, step, event_idx);
                earliest = Some(earliest.map_or(fraction, |e: f64| e.min(fraction)));
            }
        }
        earliest
    }

    /// Root of event `event_idx` on the dense output, by the Illinois false-position
    /// method on `θ ∈ [0, 1]` (bracket from `events_old`/`events_new`), to `1e-12` in θ.
    fn locate<S: OdeSystem, P: Stepper>(
        &mut self,
        system: &mut S,
        stepper: &P,
        step: f64,
        event_idx: usize,
    ) -> f64 {
        let (mut low, mut high) = (0.0_f64, 1.0_f64);
        let (mut value_low, mut value_high) =
            (self.events_old[event_idx], self.events_new[event_idx]);
        let mut side = 0i32;
        for _ in 0..60 {
            if (high - low) < 1e-12 {
                break;
            }
            let mut fraction = (low * value_high - high * value_low) / (value_high - value_low);
            if !(fraction > low && fraction < high) {
                fraction = 0.5 * (low + high);
            }
            stepper.dense(fraction, &mut self.scratch);
            system.events(
                self.time + fraction * step,
                &self.scratch,
                &mut self.events_probe,
            );
            let value = self.events_probe[event_idx];
            if (value < 0.0) == (value_low < 0.0) {
                low = fraction;
                value_low = value;
                if side == -1 {
                    value_high *= 0.5;
                }
                side = -1;
            } else {
                high = fraction;
                value_high = value;
                if side == 1 {
                    value_low *= 0.5;
                }
                side = 1;
            }
        }
        high
    }
}

#[cfg(test)]
mod tests {
    use super::StepStats;

    #[test]
    fn step_stats_sum_keeps_every_field() {
        // Distinct primes per field: a dropped or swapped field changes the sum.
        let a = StepStats {
            steps: 2,
            rejections: 3,
            event_retries: 5,
            rhs_calls: 7,
            jacobian_calls: 11,
            factorisations: 13,
            newton_iterations: 17,
            events: 19,
        };
        let mut total = a;
        total += a;
        assert_eq!(
            total,
            StepStats {
                steps: 4,
                rejections: 6,
                event_retries: 10,
                rhs_calls: 14,
                jacobian_calls: 22,
                factorisations: 26,
                newton_iterations: 34,
                events: 38,
            }
        );
        // `Sum` of three copies goes through the same `AddAssign`: every field tripled.
        let tripled: StepStats = [a, a, a].into_iter().sum();
        assert_eq!(tripled.newton_iterations, 51);
        assert_eq!(tripled.events, 57);
        assert_eq!(tripled.steps, 6);
        assert_eq!(StepStats::default(), std::iter::empty().sum());
    }
}
