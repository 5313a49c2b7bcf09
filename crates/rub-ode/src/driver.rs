//! The one driver loop ([`integrate`]) shared by the explicit Dormand–Prince 5(4), the
//! linearly implicit RODAS4, the variable-order BDF, the Radau IIA method of order 5 and
//! the generalised-α method for second-order systems, and the error-share diagnostic
//! ([`error_shares`]).
//!
//! The driver owns step-size control, event location and uniform output sampling:
//! * **Events** (`g_k(t, y)` changing sign, e.g. contact onset `|d| − C = 0`) are located by
//!   stepping *to* them: a trial step whose end has a sign change is redone with the step
//!   shortened to the root of `g` on the trial's dense output (slightly past it), so the
//!   force kink falls at a step end instead of inside a step; this costs a retry, counted
//!   apart from the error-test rejections.
//! * **Samples** at `t_0 + k Δt_out` come from the method's dense output.
//!
//! Allocates only in [`integrate`]'s set-up.

use crate::automatic::{automatic_choice, run_automatic, NullSink};
use crate::bdf::Bdf;
use crate::dopri::DormandPrince;
use crate::error::{OdeError, Result};
use crate::generalized_alpha::GeneralizedAlpha;
use crate::iteration::IterationMatrix;
use crate::norm::{absolute_tolerances, error_norm, Tolerances};
use crate::options::{Integration, IntegratorOptions, SolverKind};
use crate::radau::Radau;
use crate::recovery::Recovery;
use crate::rodas::Rodas4;
use crate::stats::StepStats;
use crate::traits::{OdeSystem, Start, StepSink, Stepper, Trial};

/// A sign change of an event function. Neither end exactly on the root counts: a start
/// on it (`before == 0`, e.g. an initial state placed at first touch) is not a crossing,
/// and a step that ends on it (`after == 0`) keeps its old sign in the driver, so the
/// crossing is found once, on the step that leaves the root (and a touch that returns to
/// the side it came from is none).
fn crossed(before: f64, after: f64) -> bool {
    before != 0.0 && after != 0.0 && (before < 0.0) != (after < 0.0)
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
/// ([`OdeError::AllMethodsFailed`]). An exhausted step budget is not recovered: it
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
        return Err(OdeError::WrongLength {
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
    match options.method.solver() {
        Some(kind @ (SolverKind::Bdf | SolverKind::GeneralizedAlpha | SolverKind::Radau)) => {
            run_method(
                kind,
                options,
                &mut driver,
                system,
                &mut NullSink,
                &mut stats,
                false,
            )?;
        }
        _ => {
            return Err(OdeError::OutOfRange {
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

/// One run of `kind`, built from `options`, from the driver's state to the end: the one
/// place each method's stepper is made. `stiffness_test` arms DP5's stiffness test
/// (the run then ends [`RunEnd::Stiff`] when it fires); the other methods run without it.
pub(crate) fn run_method<S: OdeSystem, K: StepSink>(
    kind: SolverKind,
    options: &IntegratorOptions,
    driver: &mut Driver,
    system: &mut S,
    sink: &mut K,
    stats: &mut StepStats,
    stiffness_test: bool,
) -> Result<RunEnd> {
    let dimension = driver.state.len();
    let tolerance = options.relative_tolerance;
    match kind {
        SolverKind::DormandPrince => {
            let mut stepper = DormandPrince::new(dimension, stiffness_test);
            driver.run(system, &mut stepper, sink, stats, stiffness_test)
        }
        SolverKind::Rodas => {
            let mut stepper = Rodas4::new(dimension, IterationMatrix::for_system(system));
            driver.run(system, &mut stepper, sink, stats, false)
        }
        SolverKind::Bdf => {
            let matrix = IterationMatrix::for_system(system);
            let mut stepper = Bdf::new(dimension, matrix, tolerance);
            driver.run(system, &mut stepper, sink, stats, false)
        }
        SolverKind::GeneralizedAlpha => {
            let radius = options.spectral_radius;
            let mut stepper = GeneralizedAlpha::new(system, radius, tolerance)?;
            driver.run(system, &mut stepper, sink, stats, false)
        }
        SolverKind::Radau => {
            let matrix = IterationMatrix::for_system(system);
            let mut stepper = Radau::new(dimension, matrix, tolerance);
            driver.run(system, &mut stepper, sink, stats, false)
        }
    }
}

/// [`integrate`], with `recover = false` for the automatic mode's trial runs, whose
/// failures are part of the choice.
pub(crate) fn integrate_with<S: OdeSystem, K: StepSink>(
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
        return Err(OdeError::WrongLength {
            what: "initial state".into(),
            expected: system.dimension(),
            got: initial_state.len(),
        });
    }
    if !end_time.is_finite()
        || end_time.partial_cmp(&start_time) != Some(std::cmp::Ordering::Greater)
    {
        return Err(OdeError::OutOfRange {
            name: "end_time".into(),
            value: end_time,
            requirement: format!("must be > start_time ({start_time})"),
        });
    }
    let mut driver = Driver::new(system, start_time, initial_state, end_time, options);
    let mut stats = StepStats::default();
    let mut recovery = Recovery::new(recover, options);
    let (solver, switched_at, method_reason) = match options.method.solver() {
        Some(kind) => {
            let first = run_method(kind, options, &mut driver, system, sink, &mut stats, false);
            let solver = recovery.finish(first, kind, &mut driver, system, sink, &mut stats)?;
            (solver, None, None)
        }
        None => {
            let choice = automatic_choice(
                system,
                start_time,
                initial_state,
                end_time,
                options,
                &mut stats,
            );
            let (solver, switched_at, reason) = run_automatic(
                choice,
                options,
                (&mut driver, &mut recovery),
                system,
                sink,
                &mut stats,
            )?;
            (solver, switched_at, Some(reason))
        }
    };
    Ok(Integration {
        time: driver.time,
        state: driver.state.clone(),
        stats,
        solver,
        switched_at,
        method_reason: recovery.annotate(method_reason),
    })
}

pub(crate) enum RunEnd {
    Finished,
    Stiff,
}

/// Hairer's stiffness test (dopri5.f): `h·ρ` above this on [`STIFF_STEPS`] accepted
/// steps, the count reset only by [`NON_STIFF_RESET`] non-stiff steps in a row. dopri5
/// uses 3.25, the edge of DP5's stability region on the negative real axis (≈ 3.3); we take
/// 3.0 because a step-size controller at the stability limit hovers just below the edge.
pub(crate) const STIFFNESS_THRESHOLD: f64 = 3.0;
const NON_STIFF_RESET: usize = 6;
/// Consecutive stiff-looking steps before switching (dopri5's `nstiff` counter uses 15).
pub(crate) const STIFF_STEPS: usize = 15;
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

pub(crate) struct Driver {
    pub(crate) time: f64,
    pub(crate) end_time: f64,
    pub(crate) state: Vec<f64>,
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
    pub(crate) step: f64,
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

    pub(crate) fn run<S: OdeSystem, P: Stepper, K: StepSink>(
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
                return Err(OdeError::TooManySteps {
                    solver: stepper.kind().name(),
                    time: self.time,
                    end_time: self.end_time,
                    step: self.step,
                    max_steps: self.options.max_steps,
                    stats: *stats,
                });
            }
            let start = Start {
                time: self.time,
                state: &self.state,
                fresh: self.fresh,
                stats,
            };
            stepper.begin(system, start)?;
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
                    return Err(OdeError::StepSizeCollapse {
                        solver: stepper.kind().name(),
                        time: self.time,
                        step,
                        floor,
                        stats: *stats,
                    });
                }
                let trial = Trial {
                    time: self.time,
                    state: &self.state,
                    step,
                    new_state: &mut self.new_state,
                    tolerances,
                    stats,
                };
                let error = stepper.attempt(system, trial)?;
                if let Some(component) = self.new_state.iter().position(|v| !v.is_finite()) {
                    // A trial that overflows (e.g. an implicit stage evaluated deep inside a
                    // stiff contact after a long free flight) is a step too long: reject it
                    // and shrink. Only a non-finite state that persists is an error.
                    stats.rejections += 1;
                    consecutive_rejections += 1;
                    if consecutive_rejections > self.options.max_consecutive_rejections {
                        return Err(OdeError::NonFiniteState {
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
                    return Err(OdeError::TooManyRejections {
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
