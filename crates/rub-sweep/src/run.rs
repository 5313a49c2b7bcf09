//! Running one sweep: speeds in order, each starting from the previous speed's final
//! state (continuation). At each speed the motion settles (check windows compared for
//! stationarity, see [`crate::SettleSettings`]), then a record window is integrated and
//! analysed by `rub_dynamics::analyse` (physics.md §4). A failed integration ends the
//! sweep and is recorded in the result with the speeds completed before it.
//!
//! Each speed's clock starts where the unbalance angle `θ = Ω t` of the previous speed
//! ended (`t₀ = θ_end mod 2π / |Ω|`; 0 at the first speed, without unbalance and at every
//! speed of a `start = "steady"` sweep, whose starts are orbits at `t = 0`), so the
//! rotating force does not jump between speeds; the analysis windows are local.
//! Sequential and deterministic: the result depends on the job only.

use num_complex::Complex64;
use rub_dynamics::{
    analyse, simulate, ContactAnalysis, DynamicsError, EquationsOfMotion, Recorder, Regime,
    RunAnalysis, SimulationSettings, SolverKind, SpinProfile, Statistics, StepStats,
};

use crate::analytic::{
    analytic_comparison, common_linear_stiffness, perturbed_rest, rolling_orbit, AnalyticOutcome,
};
use crate::branch_check::{check_speed, BranchCheck};
use crate::plan::{
    Direction, GridPoint, SettleSettings, StartState, SweepCase, SweepJob, SweepMode,
};
use crate::steady::{SpeedStart, SteadyOutcome};

/// The result at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedResult {
    /// Position in the direction's speed list.
    pub speed_idx: usize,
    /// The listed spin `Ω` (rad/s).
    pub spin: f64,
    /// Mean spin over the record window (rad/s): `spin` when stepped.
    pub mean_spin: f64,
    /// Settle time spent before the record window (s); the ramp segment's duration in
    /// ramp mode (after the first speed).
    pub settle_time: f64,
    /// Whether the stationarity test passed (always `false` on ramp segments).
    pub stationary: bool,
    /// The last measured change between check windows (dimensionless, the larger of the
    /// precession and amplitude changes over the contacts); `None` before two windows.
    pub stationarity_change: Option<f64>,
    /// The state of the whole system from the contact states (physics.md §4,
    /// [`Regime::of_contacts`]): whirl (every contact rolls), single-contact whirl, mixed,
    /// whip, intermittent rub or no contact.
    pub regime: Regime,
    /// Per contact: state, mean precession (rad/s), slip ratio, amplitude `|d|` (m), contact
    /// fraction, `N` and `F_t` statistics (N), drag and signed spin torque (N·m), friction
    /// utilisation, `δ/C`, spectrum peak.
    pub contacts: Vec<ContactAnalysis>,
    /// Total mean spin torque `Σ sgn(Ω) R_j F_t,j` (N·m), positive = drives the spin.
    pub spin_torque: f64,
    /// Whether the contacts that touch share one precession (two or more touching).
    pub precession_locked: Option<bool>,
    /// Phase of `d₂/d₁` (rad, two or more contacts).
    pub phase_second_to_first: Option<f64>,
    /// Integrator work at this speed (settle and record).
    pub stats: StepStats,
    /// The integrator that finished the record window.
    pub solver: SolverKind,
    /// Whether the automatic mode switched to the implicit method in any window.
    pub switched_to_implicit: bool,
    /// `method = "automatic"`: what it chose for the record window and why (the numbers
    /// that decided it; each window chooses from its own start state); `None` otherwise.
    pub method_reason: Option<String>,
    /// `|D(f_k)|` (m) of `d` at contact 1 over the record window on the settings' grid
    /// `f_k = −f_max + 2 f_max k/(bins − 1)` (rad/s): mean removed, Hann window,
    /// normalised so that a pure line `a e^{iωt}` at a bin gives `|a|`.
    pub spectrum: Vec<f64>,
}

/// Why and where a sweep stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFailure {
    /// Index of the speed that failed (= number of completed speeds).
    pub speed_idx: usize,
    /// Its spin (rad/s).
    pub spin: f64,
    /// The error, with its numbers (time, step size, counts).
    pub message: String,
}

/// The result of one sweep (completed or failed).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// The job's id.
    pub job_id: usize,
    /// Grid index.
    pub grid_idx: usize,
    /// Up or down.
    pub direction: Direction,
    /// The grid point's axis values.
    pub point: GridPoint,
    /// The speeds completed, in sweep order.
    pub speeds: Vec<SpeedResult>,
    /// `Some` if the sweep stopped early.
    pub failure: Option<SweepFailure>,
    /// The analytic prediction for the same model: rigid contact and the simulation's
    /// linear contact stiffness.
    pub analytic: AnalyticOutcome,
    /// Work summed over the sweep (in speed order).
    pub total_stats: StepStats,
    /// What the steady branches of the same model predict (`crate::steady`).
    pub steady: SteadyOutcome,
    /// With `StartState::Steady`: per completed speed, the branch it started on (`None`:
    /// no stable steady solution there, the rolling fallback). Empty for other starts.
    pub steady_starts: Vec<Option<usize>>,
    /// Per completed speed: the steady branch the settled state is on, its stability and
    /// the time to leave it (`crate::branch_check`); `None` where the state is on no
    /// traced branch. Empty when no branches were traced.
    pub branch_checks: Vec<Option<BranchCheck>>,
}

impl SweepResult {
    /// Whether every speed completed.
    pub fn is_complete(&self) -> bool {
        self.failure.is_none()
    }

    /// `(spin (rad/s), regime)` per completed speed.
    pub fn regimes(&self) -> Vec<(f64, Regime)> {
        self.speeds
            .iter()
            .map(|speed| (speed.spin, speed.regime))
            .collect()
    }
}

/// Sums two work counts (every field, by `StepStats`' `AddAssign`).
pub fn add_stats(total: &mut StepStats, more: &StepStats) {
    *total += *more;
}

/// The system regime from the contact states (see [`SpeedResult::regime`]).
pub fn system_regime(contacts: &[ContactAnalysis]) -> Regime {
    Regime::of_analyses(contacts)
}

/// Runs one job to its end or its first failure.
pub fn run_sweep(job: &SweepJob) -> SweepResult {
    run_sweep_with_progress(job, &mut |_, _| {})
}

/// As [`run_sweep`], calling `progress(speed_idx, spin)` after each completed speed.
pub fn run_sweep_with_progress(
    job: &SweepJob,
    progress: &mut dyn FnMut(usize, f64),
) -> SweepResult {
    let speeds = job.speeds();
    let analytic = analytic_comparison(
        &job.case.system,
        speeds,
        &job.settings.analytic,
        common_linear_stiffness(&job.case.contact_laws),
    );
    let mut result = SweepResult {
        job_id: job.job_id,
        grid_idx: job.grid_idx,
        direction: job.direction,
        point: job.point.clone(),
        speeds: Vec::with_capacity(speeds.len()),
        failure: None,
        analytic,
        total_stats: StepStats::default(),
        steady: SteadyOutcome::Failed(String::new()),
        steady_starts: Vec::new(),
        branch_checks: Vec::new(),
    };
    let periodic = crate::periodic::trace_for_sweep(&job.case, &job.settings);
    let traced = crate::steady::trace_for_sweep(&job.case, &job.settings);
    result.steady = match (&periodic, &traced) {
        (Some(Ok(trace)), _) => {
            SteadyOutcome::Predicted(crate::periodic::prediction(trace, &job.settings))
        }
        (Some(Err(outcome)), _) => outcome.clone(),
        (None, Ok((report, _))) => {
            let mut prediction = crate::steady::prediction(report, &job.settings);
            prediction.convergence = if job.settings.analytic.steady_prediction {
                crate::steady::convergence(&job.case, &job.settings, report)
            } else {
                Err("off (sweep.steady_prediction = false)".into())
            };
            SteadyOutcome::Predicted(prediction)
        }
        (None, Err(outcome)) => outcome.clone(),
    };
    let autonomous = crate::autonomous::trace_for_sweep(&job.case, &job.settings);
    if let Some(outcome) = &autonomous {
        result.steady = match outcome {
            Ok(trace) => {
                SteadyOutcome::Predicted(crate::autonomous::prediction(trace, &job.settings))
            }
            Err(outcome) => outcome.clone(),
        };
        if let StartState::Steady { phases } = &job.settings.start {
            crate::autonomous::run_started(job, outcome, phases, &mut result, progress);
            return result;
        }
    }
    if let (StartState::Steady { .. }, Some(periodic)) = (&job.settings.start, &periodic) {
        match periodic {
            Ok(trace) => run_started(
                job,
                &|spin| match crate::periodic::speed_start(trace, spin, job.direction) {
                    crate::periodic::OrbitStart::Orbit { segment, state } => {
                        Ok((state, Some(segment)))
                    }
                    crate::periodic::OrbitStart::Fallback => {
                        let equations = EquationsOfMotion::new(
                            &job.case.system,
                            &job.case.model_options(SpinProfile::Constant { spin }),
                        )
                        .map_err(dynamics_message)?;
                        Ok((vec![0.0; equations.state_dimension()], None))
                    }
                },
                &mut result,
                progress,
            ),
            Err(outcome) => {
                result.failure = Some(SweepFailure {
                    speed_idx: 0,
                    spin: speeds.first().copied().unwrap_or(f64::NAN),
                    message: format!(
                        "start = \"steady\": no periodic orbits: {}",
                        outcome_message(outcome)
                    ),
                });
            }
        }
        return result;
    }
    if let StartState::Steady { phases } = &job.settings.start {
        match &traced {
            Ok((report, Some(model))) => {
                run_steady_started(job, report, model, phases, &mut result, progress)
            }
            Ok((_, None)) => {
                result.failure = Some(SweepFailure {
                    speed_idx: 0,
                    spin: speeds.first().copied().unwrap_or(f64::NAN),
                    message: "start = \"steady\": friction_law = \"coulomb\" has no regularised steady model to start from: use start = \"rolling\"".into(),
                });
            }
            Err(outcome) => {
                let message = outcome_message(outcome);
                result.failure = Some(SweepFailure {
                    speed_idx: 0,
                    spin: speeds.first().copied().unwrap_or(f64::NAN),
                    message: format!("start = \"steady\": no steady branches: {message}"),
                });
            }
        }
        check_branches(job, &traced, &mut result);
        return result;
    }
    let mut state: Option<Vec<f64>> = None;
    let mut angle = 0.0;
    for (speed_idx, &spin) in speeds.iter().enumerate() {
        let outcome = match (&job.settings.mode, speed_idx, &state) {
            (_, 0, _) | (SweepMode::Stepped(_), _, _) => {
                let settle = match job.settings.mode {
                    SweepMode::Stepped(settle) => settle,
                    SweepMode::Ramp { initial_settle, .. } => initial_settle,
                };
                run_stepped_speed(job, speed_idx, spin, &settle, state.as_deref(), angle)
            }
            (SweepMode::Ramp { ramp_rate, .. }, _, Some(previous)) => run_ramp_segment(
                job,
                speed_idx,
                speeds[speed_idx - 1],
                spin,
                *ramp_rate,
                previous,
            )
            .map(|(speed, state)| (speed, state, 0.0)),
            (SweepMode::Ramp { .. }, _, None) => Err("ramp segment without a state".into()),
        };
        match outcome {
            Ok((speed, final_state, end_angle)) => {
                add_stats(&mut result.total_stats, &speed.stats);
                result.speeds.push(speed);
                state = Some(final_state);
                angle = end_angle;
                progress(speed_idx, spin);
            }
            Err(message) => {
                result.failure = Some(SweepFailure {
                    speed_idx,
                    spin,
                    message,
                });
                break;
            }
        }
    }
    check_branches(job, &traced, &mut result);
    result
}

/// Fills `result.branch_checks` from the branches traced for the sweep (nothing when none
/// were traced).
fn check_branches(
    job: &SweepJob,
    traced: &Result<(rub_steady::BranchReport, Option<rub_steady::SteadyModel>), SteadyOutcome>,
    result: &mut SweepResult,
) {
    if let Ok((report, model)) = traced {
        result.branch_checks = result
            .speeds
            .iter()
            .map(|speed| check_speed(speed, &job.case, report, model.as_ref()))
            .collect();
    }
}

/// Why an error outcome has no steady branches.
pub(crate) fn outcome_message(outcome: &SteadyOutcome) -> String {
    match outcome.clone() {
        SteadyOutcome::OutOfScope(reason) | SteadyOutcome::Failed(reason) => reason,
        SteadyOutcome::Off => "the steady prediction is off".into(),
        SteadyOutcome::Predicted(_) => "predicted".into(),
    }
}

/// The start state and the branch (or segment) of one speed, or why it cannot be built.
pub(crate) type StartOf<'a> = dyn Fn(f64) -> Result<(Vec<f64>, Option<usize>), String> + Sync + 'a;

/// The speeds of a steady-started sweep on the circular branches, each from its own start
/// (`crate::steady`): see [`run_started`].
fn run_steady_started(
    job: &SweepJob,
    report: &rub_steady::BranchReport,
    model: &rub_steady::SteadyModel,
    phases: &[f64],
    result: &mut SweepResult,
    progress: &mut dyn FnMut(usize, f64),
) {
    run_started(
        job,
        &|spin| {
            let start = crate::steady::speed_start(model, report, spin, job.direction);
            Ok(match start {
                SpeedStart::Steady { branch, state, .. } => {
                    let equations = EquationsOfMotion::new(
                        &job.case.system,
                        &job.case.model_options(SpinProfile::Constant { spin }),
                    )
                    .map_err(dynamics_message)?;
                    let n = model.n_coordinates();
                    let state = if equations.state_dimension() == state.len()
                        && matches!(job.case.reduction, rub_dynamics::Reduction::Full)
                    {
                        state
                    } else {
                        equations
                            .state_from_physical(&state[..n], &state[n..2 * n])
                            .map_err(dynamics_message)?
                    };
                    (state, Some(branch))
                }
                SpeedStart::Fallback => {
                    let equations = EquationsOfMotion::new(
                        &job.case.system,
                        &job.case.model_options(SpinProfile::Constant { spin }),
                    )
                    .map_err(dynamics_message)?;
                    let rolling = StartState::Rolling {
                        phases: phases.to_vec(),
                    };
                    (initial_state(&job.case, &rolling, &equations, spin)?, None)
                }
            })
        },
        result,
        progress,
    );
}

/// The speeds of a steady-started sweep, each from its own start (`start_of(spin)`), in
/// parallel on the current rayon pool (the map's, so idle map threads take speeds of
/// running sweeps). Every speed depends on the job and its index only, so the numbers do
/// not depend on the thread count; results are kept in speed order up to the first
/// failure, and `progress` is called in that order once all have finished.
pub(crate) fn run_started(
    job: &SweepJob,
    start_of: &StartOf<'_>,
    result: &mut SweepResult,
    progress: &mut dyn FnMut(usize, f64),
) {
    use rayon::prelude::*;
    let settle = job.settings.first_settle();
    let speeds = job.speeds();
    let outcomes: Vec<_> = speeds
        .par_iter()
        .enumerate()
        .map(|(speed_idx, &spin)| {
            let (state, branch) = start_of(spin)?;
            let (speed, _, _) =
                run_stepped_speed(job, speed_idx, spin, &settle, Some(&state), 0.0)?;
            Ok::<_, String>((speed, branch))
        })
        .collect();
    for (speed_idx, outcome) in outcomes.into_iter().enumerate() {
        match outcome {
            Ok((speed, branch)) => {
                add_stats(&mut result.total_stats, &speed.stats);
                let spin = speed.spin;
                result.speeds.push(speed);
                result.steady_starts.push(branch);
                progress(speed_idx, spin);
            }
            Err(message) => {
                result.failure = Some(SweepFailure {
                    speed_idx,
                    spin: speeds[speed_idx],
                    message,
                });
                break;
            }
        }
    }
}

pub(crate) fn dynamics_message(error: DynamicsError) -> String {
    error.to_string()
}

/// The integrator state `[q, q̇, z]` of `start` for `model` (built from `case`) at spin
/// `spin` (rad/s): see [`StartState`]. The error says why the start cannot be built
/// (unequal `R/C` for rolling, a singular dynamic stiffness, …).
pub fn initial_state(
    case: &SweepCase,
    start: &StartState,
    model: &EquationsOfMotion,
    spin: f64,
) -> Result<Vec<f64>, String> {
    let (displacement, velocity) = match start {
        StartState::Rest {
            perturbation,
            imperfection,
        } => {
            let displacement = perturbed_rest(&case.system, *perturbation, *imperfection, model)?;
            let velocity = vec![0.0; displacement.len()];
            (displacement, velocity)
        }
        StartState::Rolling { phases } | StartState::Steady { phases } => {
            rolling_orbit(&case.system, spin, phases)?
        }
    };
    model
        .state_from_physical(&displacement, &velocity)
        .map_err(dynamics_message)
}

/// Integrates `[start, end]` recording every sample; returns the recorder and the report.
fn integrate_window(
    model: &mut EquationsOfMotion,
    job: &SweepJob,
    state: &[f64],
    start: f64,
    end: f64,
) -> Result<(Recorder, rub_dynamics::SimulationReport), String> {
    let settings = SimulationSettings {
        start_time: start,
        end_time: end,
        integrator: job.case.integrator,
    };
    let mut recorder = Recorder::new(1, vec![]);
    let report = simulate(model, state, &settings, &mut recorder).map_err(dynamics_message)?;
    Ok((recorder, report))
}

/// Share of a window's range (max − min) by which the statistics of a stationary but
/// modulated orbit may move between check windows. A modulated whip's window means wander
/// by the partial modulation periods each window cuts: on black-case-a at Ω = 0.033 (25 s
/// windows, modulation period ≈ 2.2 s) the mean precession moves by up to 2.5 % of its
/// range while the envelope is still for 1e-5. A transient decaying with time constant τ
/// moves its range by `1 − e^{−T/τ}` per window `T`: 5 % passes only τ > 20 T (500 s on the
/// demo, beyond its 400 s settle limit).
pub const MODULATION_SHARE: f64 = 0.05;

/// One statistic's change between check windows, in units of its reference scale (`C` for
/// `|d|`, `|ω|` for the precession), less the part the modulation explains
/// ([`MODULATION_SHARE`] of the larger of the two windows' ranges), never negative.
fn unexplained_change(before: f64, after: f64, range: f64, scale: f64) -> f64 {
    (((after - before).abs() - MODULATION_SHARE * range) / scale).max(0.0)
}

/// Largest relative change between two check windows over the contacts, stationary in
/// distribution: of the mean, minimum and maximum of `|d|` (over `C`) and of the
/// instantaneous precession (over `|ω|`), each less [`MODULATION_SHARE`] of its range (on a circular orbit, range
/// ≈ 0, the plain relative changes);
/// the precession is skipped for a contact at rest in both (`|d| < 10⁻¹² C`: the
/// precession of a vanishing orbit is noise).
fn stationarity_change(previous: &RunAnalysis, current: &RunAnalysis, job: &SweepJob) -> f64 {
    let contacts = job.case.system.contacts();
    let mut change: f64 = 0.0;
    for ((before, after), station) in previous
        .contacts
        .iter()
        .zip(&current.contacts)
        .zip(contacts)
    {
        let mut compare = |a: &Statistics, b: &Statistics, scale: f64| {
            let range = (a.max - a.min).max(b.max - b.min);
            for (x, y) in [(a.mean, b.mean), (a.min, b.min), (a.max, b.max)] {
                change = change.max(unexplained_change(x, y, range, scale));
            }
        };
        compare(&before.displacement, &after.displacement, station.clearance);
        if after.displacement.max > 1e-12 * station.clearance {
            let scale = after.mean_precession.abs().max(f64::MIN_POSITIVE);
            compare(&before.precession, &after.precession, scale);
        }
    }
    change
}

/// One settled speed from `previous_state` (or the sweep's start) and the unbalance angle
/// `θ` (rad) at the end of it. With an unbalance the speed's clock starts at
/// `t₀ = (start_angle mod 2π)/|Ω|`, so that the unbalance force continues at the angle the
/// previous speed ended on instead of jumping back to its configured phase (a jump that
/// would kick a forced orbit by up to twice its amplitude at every step); without one
/// `t₀ = 0`. Settle and record times are counted from `t₀`.
fn run_stepped_speed(
    job: &SweepJob,
    speed_idx: usize,
    spin: f64,
    settle: &SettleSettings,
    previous_state: Option<&[f64]>,
    start_angle: f64,
) -> Result<(SpeedResult, Vec<f64>, f64), String> {
    let mut model = EquationsOfMotion::new(
        &job.case.system,
        &job.case.model_options(SpinProfile::Constant { spin }),
    )
    .map_err(dynamics_message)?;
    let mut state = match previous_state {
        Some(state) => state.to_vec(),
        None => initial_state(&job.case, &job.settings.start, &model, spin)?,
    };
    let geometries = model.contact_geometries().to_vec();
    let laws = model.contact_laws().to_vec();
    let mut stats = StepStats::default();
    let mut switched = false;
    let forced = job
        .case
        .unbalances
        .iter()
        .any(|u| u.mass_eccentricity > 0.0)
        && spin != 0.0;
    // The run starts at the time where the unbalance angle `Ω t` is `start_angle` (mod
    // 2π), for either sense of the spin.
    let start_time = if forced {
        let angle = start_angle.rem_euclid(std::f64::consts::TAU);
        if spin > 0.0 {
            angle / spin
        } else {
            (std::f64::consts::TAU - angle).rem_euclid(std::f64::consts::TAU) / spin.abs()
        }
    } else {
        0.0
    };
    let mut time = start_time;
    let mut previous: Option<RunAnalysis> = None;
    let mut last_change = None;
    let mut stationary = false;
    while time - start_time < settle.max_settle_time {
        let end = time + settle.check_window;
        let (recorder, report) = integrate_window(&mut model, job, &state, time, end)?;
        add_stats(&mut stats, &report.stats);
        switched |= report.switched_at.is_some();
        let analysis =
            analyse(&recorder, &geometries, &laws, time, end).map_err(dynamics_message)?;
        state = report.final_state;
        time = end;
        if let Some(before) = &previous {
            let change = stationarity_change(before, &analysis, job);
            last_change = Some(change);
            if time - start_time >= settle.min_settle_time
                && change <= settle.stationarity_tolerance
            {
                stationary = true;
                break;
            }
        }
        previous = Some(analysis);
    }
    let settle_time = time - start_time;
    let end = time + job.settings.record_window;
    let (recorder, report) = integrate_window(&mut model, job, &state, time, end)?;
    add_stats(&mut stats, &report.stats);
    switched |= report.switched_at.is_some();
    let analysis = analyse(&recorder, &geometries, &laws, time, end).map_err(dynamics_message)?;
    let speed = SpeedResult {
        speed_idx,
        spin,
        mean_spin: analysis.mean_spin,
        settle_time,
        stationary,
        stationarity_change: last_change,
        regime: system_regime(&analysis.contacts),
        spectrum: spectrum(job, &recorder, time, end),
        contacts: analysis.contacts,
        spin_torque: analysis.spin_torque,
        precession_locked: analysis.precession_locked,
        phase_second_to_first: analysis.phase_second_to_first,
        stats,
        solver: report.solver,
        switched_to_implicit: switched,
        method_reason: report.method_reason.clone(),
    };
    Ok((speed, report.final_state, spin * end))
}

fn run_ramp_segment(
    job: &SweepJob,
    speed_idx: usize,
    start_spin: f64,
    end_spin: f64,
    ramp_rate: f64,
    previous_state: &[f64],
) -> Result<(SpeedResult, Vec<f64>), String> {
    let duration = (end_spin - start_spin).abs() / ramp_rate;
    let mut model = EquationsOfMotion::new(
        &job.case.system,
        &job.case.model_options(SpinProfile::Ramp {
            start_time: 0.0,
            end_time: duration,
            start_spin,
            end_spin,
        }),
    )
    .map_err(dynamics_message)?;
    let geometries = model.contact_geometries().to_vec();
    let laws = model.contact_laws().to_vec();
    let (recorder, report) = integrate_window(&mut model, job, previous_state, 0.0, duration)?;
    let window_start = (duration - job.settings.record_window).max(0.0);
    let analysis =
        analyse(&recorder, &geometries, &laws, window_start, duration).map_err(dynamics_message)?;
    let speed = SpeedResult {
        speed_idx,
        spin: end_spin,
        mean_spin: analysis.mean_spin,
        settle_time: duration,
        stationary: false,
        stationarity_change: None,
        regime: system_regime(&analysis.contacts),
        spectrum: spectrum(job, &recorder, window_start, duration),
        contacts: analysis.contacts,
        spin_torque: analysis.spin_torque,
        precession_locked: analysis.precession_locked,
        phase_second_to_first: analysis.phase_second_to_first,
        stats: report.stats,
        solver: report.solver,
        switched_to_implicit: report.switched_at.is_some(),
        method_reason: report.method_reason.clone(),
    };
    Ok((speed, report.final_state))
}

/// Samples between exact phase anchors of [`spectrum`]'s rotation recurrence.
const SPECTRUM_ANCHOR: usize = 32;

/// The fixed-grid full spectrum of `d` at contact 1 over `[start, end]` (see
/// [`SpeedResult::spectrum`]), by direct summation (bins × samples complex products, in
/// sample order: deterministic).
fn spectrum(job: &SweepJob, recorder: &Recorder, start: f64, end: f64) -> Vec<f64> {
    let settings = job.settings.spectrum;
    if settings.bins == 0 || recorder.contacts.is_empty() {
        return Vec::new();
    }
    let samples: Vec<(f64, Complex64)> = recorder
        .times
        .iter()
        .zip(&recorder.contacts[0])
        .filter(|(time, _)| **time >= start && **time <= end)
        .map(|(time, state)| (*time, state.displacement))
        .collect();
    let n = samples.len();
    if n < 2 {
        return vec![0.0; settings.bins];
    }
    let values: Vec<Complex64> = samples.iter().map(|(_, d)| *d).collect();
    let (windowed, weight_sum) = rub_dynamics::hann_windowed(&values, n);
    let origin = samples[0].0;
    let interval = (samples[n - 1].0 - origin) / (n - 1) as f64;
    (0..settings.bins)
        .map(|bin| {
            let frequency = if settings.bins == 1 {
                0.0
            } else {
                -settings.max_frequency
                    + 2.0 * settings.max_frequency * bin as f64 / (settings.bins - 1) as f64
            };
            // `e^{−iω(t_k − t_0)}` by rotation from an exact anchor every
            // `SPECTRUM_ANCHOR` samples (uniform samples, see `Recorder`): one sin/cos per
            // block instead of per sample, phase error ≤ `SPECTRUM_ANCHOR` × 2 ulp.
            let rotation = Complex64::from_polar(1.0, -frequency * interval);
            let mut phase = Complex64::new(1.0, 0.0);
            let mut sum = Complex64::new(0.0, 0.0);
            for (idx, ((time, _), value)) in samples.iter().zip(&windowed).enumerate() {
                if idx % SPECTRUM_ANCHOR == 0 {
                    phase = Complex64::from_polar(1.0, -frequency * (time - origin));
                }
                sum += value * phase;
                phase *= rotation;
            }
            sum.norm() / weight_sum
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circular_orbit_keeps_the_plain_relative_change() {
        // Range 0: the change is |Δ|/scale (exact in binary here).
        assert_eq!(unexplained_change(1.0, 1.5, 0.0, 2.0), 0.25);
    }

    #[test]
    fn a_modulated_orbit_is_charged_only_beyond_its_share_of_the_range() {
        // Range 0.2: a mean that moves by 0.009 (under 5 % of the range) is explained …
        assert_eq!(unexplained_change(1.0, 1.009, 0.2, 1.0), 0.0);
        // … and a move of 0.03 is charged for the 0.02 beyond it.
        let change = unexplained_change(1.0, 1.03, 0.2, 1.0);
        assert!((change - 0.02).abs() < 1e-15, "{change}");
    }
}
