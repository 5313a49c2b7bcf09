//! [`Method::Automatic`]'s choice before the run: the stiffness ratio of the Jacobian's
//! spectral radius (power iteration) against the system's reference frequency, and on a
//! stiff-looking start a BDF/DP5 trial over the first part of the span.

use crate::driver::{integrate_with, run_method, Driver, RunEnd, STIFFNESS_THRESHOLD, STIFF_STEPS};
use crate::error::{OdeError, Result};
use crate::options::{IntegratorOptions, Method, SolverKind};
use crate::recovery::Recovery;
use crate::stats::StepStats;
use crate::traits::{OdeSystem, StepSink};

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

pub(crate) struct AutomaticChoice {
    pub(crate) bdf: bool,
    pub(crate) switch_to_bdf: bool,
    pub(crate) reason: String,
}

/// Receives nothing: the sink of the automatic mode's trial runs.
pub(crate) struct NullSink;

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
        Err(OdeError::TooManySteps {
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
pub(crate) fn automatic_choice<S: OdeSystem>(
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

/// The run of [`Method::Automatic`] after its `choice`, from the driver's state, through
/// `recovery`: BDF, or DP5 with its stiffness test handing over to BDF (or RODAS4 on a
/// generic system) when it fires. Returns the method that finished, when DP5 handed over
/// (s) and the choice's reason with the hand-over appended.
pub(crate) fn run_automatic<S: OdeSystem, K: StepSink>(
    choice: AutomaticChoice,
    options: &IntegratorOptions,
    (driver, recovery): (&mut Driver, &mut Recovery),
    system: &mut S,
    sink: &mut K,
    stats: &mut StepStats,
) -> Result<(SolverKind, Option<f64>, String)> {
    let mut reason = choice.reason;
    if choice.bdf {
        let first = run_method(SolverKind::Bdf, options, driver, system, sink, stats, false);
        let solver = recovery.finish(first, SolverKind::Bdf, driver, system, sink, stats)?;
        return Ok((solver, None, reason));
    }
    let dopri = SolverKind::DormandPrince;
    match run_method(dopri, options, driver, system, sink, stats, true) {
        Ok(RunEnd::Finished) => Ok((dopri, None, reason)),
        Err(error) => {
            let solver = recovery.finish(Err(error), dopri, driver, system, sink, stats)?;
            Ok((solver, None, reason))
        }
        Ok(RunEnd::Stiff) => {
            let at = driver.time;
            let implicit = if choice.switch_to_bdf {
                SolverKind::Bdf
            } else {
                SolverKind::Rodas
            };
            let first = run_method(implicit, options, driver, system, sink, stats, false);
            let target = recovery.finish(first, implicit, driver, system, sink, stats)?;
            reason.push_str(&format!(
                "; DP5's stiffness test fired (h·ρ > {STIFFNESS_THRESHOLD} on \
                 {STIFF_STEPS} steps) at t = {:.6e} s: {} for the rest",
                at,
                target.name()
            ));
            Ok((target, Some(at), reason))
        }
    }
}
