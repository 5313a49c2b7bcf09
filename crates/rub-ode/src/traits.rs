//! The traits of the ODE layer: [`OdeSystem`], the system every integrator drives (with
//! its optional second-order, banded-mass and rank-two structure, [`MassBand`] and
//! [`RankTwo`]), [`StepSink`], which receives the driver's output, and [`Stepper`], what a
//! one-step method offers the driver.

use rub_model::band::BandMatrix;

use crate::error::Result;
use crate::norm::Tolerances;
use crate::options::SolverKind;
use crate::stats::StepStats;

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

/// Where [`Stepper::begin`] prepares a step from.
pub(crate) struct Start<'a> {
    /// `t`.
    pub time: f64,
    /// `y(t)`.
    pub state: &'a [f64],
    /// `f(t, y)` is not cached (first step, or after an event changed the state).
    pub fresh: bool,
    /// The work counts the preparation adds to.
    pub stats: &'a mut StepStats,
}

/// One trial step of [`Stepper::attempt`]: from `(t, y)` by `h`, the candidate `y(t + h)`
/// written into `new_state`, its error norm scaled by `tolerances`, its work added to
/// `stats`.
pub(crate) struct Trial<'a> {
    /// `t`, the time of the state given to [`Stepper::begin`].
    pub time: f64,
    /// `y(t)`.
    pub state: &'a [f64],
    /// `h`.
    pub step: f64,
    /// Receives the candidate `y(t + h)`.
    pub new_state: &'a mut [f64],
    /// The tolerances of the error norm.
    pub tolerances: Tolerances<'a>,
    /// The work counts the attempt adds to.
    pub stats: &'a mut StepStats,
}

/// What a one-step method offers the driver.
pub(crate) trait Stepper {
    /// Which method.
    fn kind(&self) -> SolverKind;
    /// Exponent of the error norm in the step-size update, `1/(p̂ + 1)`.
    fn error_exponent(&self) -> f64;
    /// Prepares a step from the start's `(t, y)`.
    fn begin<S: OdeSystem>(&mut self, system: &mut S, start: Start<'_>) -> Result<()>;
    /// Attempts the trial's step from the state given to `begin`; writes the candidate
    /// into the trial's `new_state` and returns the scaled RMS error norm.
    fn attempt<S: OdeSystem>(&mut self, system: &mut S, trial: Trial<'_>) -> Result<f64>;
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
