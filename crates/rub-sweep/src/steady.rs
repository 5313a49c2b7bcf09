//! Steady branches beside a sweep (rub-steady, docs/analytic.md): the jump-up and
//! jump-down the stable steady whirl and whip of the sweep's own contact laws predict,
//! and the per-speed start states of `StartState::Steady`.
//!
//! The branches are traced once per sweep over the spin range of both directions (so the
//! up and down sweeps of a grid point carry the same prediction), with the sweep's contact
//! laws as they are (a relative `v_ε` was fixed at the lowest speed by the config layer:
//! `SlipScaling::Fixed`), seeds and search as `rubsim branches` makes them
//! ([`BranchRequest::for_system`]) over the analytic settings' precession range.
//!
//! Scope: circular orbits are rotating-frame equilibria only for an isotropic model with
//! no unbalance and no gravity (either forces the orbit at the spin frequency or shifts
//! it off centre); [`steady_scope`] says why a case is outside it. An unbalanced case
//! outside it is predicted from its synchronous periodic orbits ([`crate::periodic`]), one
//! without unbalance from its free-period orbits ([`crate::autonomous`]).

use rub_steady::{
    stable_solutions_at, three_level_branches, trace_branches, trace_exact_branches, BranchReport,
    BranchRequest, SlipScaling, SolutionRegime, SteadyModel,
};

pub use rub_steady::{FrictionLevel, JumpKind, PredictedJump, Verdict};

use crate::plan::{AnalyticSettings, Direction, StartState, SweepCase, SweepSettings};

/// The method label of the circular branches' prediction.
pub const METHOD: &str = "circular branches";

/// What the steady branches predict for one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyPrediction {
    /// Which method made it: [`METHOD`] (the circular branches) or
    /// [`crate::periodic::METHOD`] (periodic orbits by shooting) or
    /// [`crate::autonomous::METHOD`] (free-period orbits by shooting).
    pub method: String,
    /// Spin range traced `[min, max]` (rad/s).
    pub spin_range: [f64; 2],
    /// Number of branches traced.
    pub branches: usize,
    /// Predicted jump-ups (rising: where a stable whirl ends), by increasing spin.
    pub jump_up: Vec<PredictedJump>,
    /// Predicted jump-downs (falling: where a stable whip ends), by increasing spin.
    pub jump_down: Vec<PredictedJump>,
    /// Spin intervals (rad/s) where two or more stable steady solutions coexist.
    pub coexistence: Vec<(f64, f64)>,
    /// The verdicts at the configured `v_ε`, at `v_ε/10` and in the exact limit
    /// ([`convergence`]), or why there are none.
    pub convergence: Result<ConvergencePrediction, String>,
}

/// One verdict of one friction level, with the levels where it has no match.
#[derive(Debug, Clone, PartialEq)]
pub struct FlaggedVerdict {
    /// The verdict.
    pub verdict: Verdict,
    /// Levels with no matching verdict (empty: the same at every level).
    pub missing_at: Vec<FrictionLevel>,
}

/// The verdicts of one friction level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelVerdicts {
    /// Which level.
    pub level: FrictionLevel,
    /// `v_ε` (m/s) per contact (`None`: the exact limit, or a law without one).
    pub slip_scales: Vec<Option<f64>>,
    /// Its verdicts, flagged.
    pub verdicts: Vec<FlaggedVerdict>,
}

/// The steady prediction's verdicts at each level of the friction regularisation
/// (`rub_steady::three_level_branches`): configured `v_ε`, `v_ε/10`, exact limit; one level,
/// the exact one, for set-valued Coulomb friction.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergencePrediction {
    /// Spins of two verdicts match within this (rad/s): the sweep's smallest speed step.
    pub spin_tolerance: f64,
    /// The levels in order.
    pub levels: Vec<LevelVerdicts>,
}

/// The prediction, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum SteadyOutcome {
    /// Traced.
    Predicted(SteadyPrediction),
    /// The case is outside the steady solver's scope (the reason).
    OutOfScope(String),
    /// The tracing failed (the solver's message).
    Failed(String),
    /// Not asked for (`AnalyticSettings::steady_prediction` false).
    Off,
}

/// `Ok` when steady circular orbits of `case` are rotating-frame equilibria: isotropic
/// rotor and stator, no unbalance, no gravity; else the reason.
pub fn steady_scope(case: &SweepCase) -> Result<(), String> {
    if !case.unbalances.is_empty() {
        return Err(format!(
            "{} unbalance(s) force the orbit at the spin frequency (no circular equilibrium)",
            case.unbalances.len()
        ));
    }
    if case.gravity != [0.0, 0.0] {
        return Err(format!(
            "gravity [{}, {}] m/s² shifts the orbit off centre (no circular equilibrium)",
            case.gravity[0], case.gravity[1]
        ));
    }
    case.system
        .coupled()
        .complex_form()
        .map_err(|e| format!("anisotropic model ({e}); see docs/analytic.md on shooting"))?;
    Ok(())
}

/// The spin range of both directions' speeds (rad/s), widened by 1e-3 on each side when
/// a single speed is swept (continuation needs an interval).
pub fn sweep_spin_range(settings: &SweepSettings) -> (f64, f64) {
    spin_range(settings)
}

/// The trace of a periodic-orbit method beside a sweep: `None` when the method does not
/// apply to the case; `Off` when the sweep asks for neither a prediction nor a steady
/// start; else `trace` over the sweep's spin range ([`sweep_spin_range`]), its error as
/// the outcome `Failed`.
// The error is the outcome stored in the result as it is (once per sweep): no boxing.
#[allow(clippy::result_large_err)]
pub fn trace_beside_sweep<T>(
    applies: bool,
    settings: &SweepSettings,
    trace: impl FnOnce((f64, f64)) -> Result<T, String>,
) -> Option<Result<T, SteadyOutcome>> {
    if !applies {
        return None;
    }
    if !settings.analytic.steady_prediction && !matches!(settings.start, StartState::Steady { .. })
    {
        return Some(Err(SteadyOutcome::Off));
    }
    Some(trace(sweep_spin_range(settings)).map_err(SteadyOutcome::Failed))
}

fn spin_range(settings: &SweepSettings) -> (f64, f64) {
    let (lo, hi) = settings
        .up_speeds
        .iter()
        .chain(&settings.down_speeds)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(*s), b.max(*s))
        });
    if hi > lo {
        (lo, hi)
    } else {
        (lo * (1.0 - 1e-3), hi * (1.0 + 1e-3))
    }
}

fn request(case: &SweepCase, settings: &SweepSettings) -> Result<BranchRequest, String> {
    request_over(case, spin_range(settings), &settings.analytic)
}

/// The branch request of `case` over the spin `range` (rad/s) with the seeds and
/// precession range of `analytic`.
fn request_over(
    case: &SweepCase,
    range: (f64, f64),
    analytic: &AnalyticSettings,
) -> Result<BranchRequest, String> {
    let AnalyticSettings {
        min_backward_precession,
        max_backward_precession,
        whip_precession_points,
        whip_phase_points,
        ..
    } = *analytic;
    let mut request = BranchRequest::for_system(
        &case.system,
        range,
        None,
        whip_precession_points,
        whip_phase_points,
    )
    .map_err(|e| e.to_string())?;
    if let Some(lo) = min_backward_precession {
        request.precession_range.0 = lo;
    }
    if let Some(hi) = max_backward_precession {
        request.precession_range.1 = hi;
    }
    Ok(request)
}

/// Whether every contact law of `case` is set-valued Coulomb friction (the exact limit:
/// its branches are `rub_steady::trace_exact_branches`, and there is no regularised model).
pub fn is_exact_limit(case: &SweepCase) -> bool {
    case.contact_laws
        .iter()
        .all(|law| law.friction().is_set_valued())
}

/// Traces the branches of `case` over the sweep's spin range: the report and the
/// regularised model it was traced on (`None` for set-valued Coulomb friction, whose
/// branches are the exact-limit ones), or the outcome saying why not.
// The error is the outcome stored in the result as it is (once per sweep): no boxing.
#[allow(clippy::result_large_err)]
pub fn trace_for_sweep(
    case: &SweepCase,
    settings: &SweepSettings,
) -> Result<(BranchReport, Option<SteadyModel>), SteadyOutcome> {
    if !settings.analytic.steady_prediction && !matches!(settings.start, StartState::Steady { .. })
    {
        return Err(SteadyOutcome::Off);
    }
    steady_scope(case).map_err(SteadyOutcome::OutOfScope)?;
    let request = request(case, settings).map_err(SteadyOutcome::Failed)?;
    trace_request(case, &request)
}

/// Traces the branches of `case` over the spin `range` (rad/s), seeds and search as
/// [`trace_for_sweep`] makes them with `analytic`: for a transient, whose speeds are not a
/// list. The error says why there are none (out of scope, or the solver's message).
pub fn trace_over_range(
    case: &SweepCase,
    range: (f64, f64),
    analytic: &AnalyticSettings,
) -> Result<(BranchReport, Option<SteadyModel>), String> {
    steady_scope(case)?;
    let request = request_over(case, range, analytic)?;
    trace_request(case, &request).map_err(|outcome| match outcome {
        SteadyOutcome::OutOfScope(reason) | SteadyOutcome::Failed(reason) => reason,
        SteadyOutcome::Off => "the steady prediction is off".into(),
        SteadyOutcome::Predicted(_) => unreachable!("an error outcome"),
    })
}

// As `trace_for_sweep`: the error is the outcome as it is stored.
#[allow(clippy::result_large_err)]
fn trace_request(
    case: &SweepCase,
    request: &BranchRequest,
) -> Result<(BranchReport, Option<SteadyModel>), SteadyOutcome> {
    if is_exact_limit(case) {
        let exact = trace_exact_branches(&case.system, &case.contact_laws, request)
            .map_err(|e| SteadyOutcome::Failed(e.to_string()))?;
        return Ok((exact.report, None));
    }
    let report = trace_branches(
        &case.system,
        &case.contact_laws,
        SlipScaling::Fixed,
        request,
    )
    .map_err(|e| SteadyOutcome::Failed(e.to_string()))?;
    let model = SteadyModel::new(&case.system, case.contact_laws.clone(), SlipScaling::Fixed)
        .map_err(|e| SteadyOutcome::Failed(e.to_string()))?;
    Ok((report, Some(model)))
}

/// The verdicts of `report` (traced by [`trace_for_sweep`]) at the configured `v_ε`, at
/// `v_ε/10` and in the exact limit, each flagged where another level has no match within
/// one speed step of the sweep (1e-3 of the highest speed for a single speed). For
/// set-valued Coulomb friction, the one exact level. The error is the solver's message.
pub fn convergence(
    case: &SweepCase,
    settings: &SweepSettings,
    report: &BranchReport,
) -> Result<ConvergencePrediction, String> {
    let request = request(case, settings)?;
    let tolerance = settings
        .speed_step()
        .unwrap_or(1e-3 * spin_range(settings).1);
    let levels = three_level_branches(
        &case.system,
        &case.contact_laws,
        &request,
        tolerance,
        Some(report.clone()),
    )
    .map_err(|e| e.to_string())?;
    Ok(ConvergencePrediction {
        spin_tolerance: levels.spin_tolerance,
        levels: levels
            .flagged()
            .map(|(level, verdicts)| LevelVerdicts {
                level: level.level,
                slip_scales: level.slip_scales.clone(),
                verdicts: verdicts
                    .into_iter()
                    .map(|(verdict, missing_at)| FlaggedVerdict {
                        verdict: verdict.clone(),
                        missing_at,
                    })
                    .collect(),
            })
            .collect(),
    })
}

/// The prediction of a traced report over `settings`' spin range.
pub fn prediction(report: &BranchReport, settings: &SweepSettings) -> SteadyPrediction {
    let (lo, hi) = spin_range(settings);
    SteadyPrediction {
        method: METHOD.to_string(),
        spin_range: [lo, hi],
        branches: report.branches.len(),
        jump_up: report.jump_up.clone(),
        jump_down: report.jump_down.clone(),
        coexistence: report.coexistence.clone(),
        convergence: Err("not traced".into()),
    }
}

/// The regimes a sweep direction prefers to start on: rising, whirl (the branch a rolling
/// start is on, followed while it stays stable); falling, whip (the branch above the
/// jump-up, followed down while it stays stable).
pub fn preference(direction: Direction) -> [SolutionRegime; 3] {
    match direction {
        Direction::Up => [
            SolutionRegime::Whirl,
            SolutionRegime::Mixed,
            SolutionRegime::Whip,
        ],
        Direction::Down => [
            SolutionRegime::Whip,
            SolutionRegime::Mixed,
            SolutionRegime::Whirl,
        ],
    }
}

/// The start of one speed of a `StartState::Steady` sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedStart {
    /// The stable steady solution on this branch (index into the traced branches).
    Steady {
        /// Branch index.
        branch: usize,
        /// Its regime.
        regime: SolutionRegime,
        /// The steady state `[q, q̇, z]` in full coordinates.
        state: Vec<f64>,
    },
    /// No stable steady solution at this speed: the rolling orbit at this speed.
    Fallback,
}

/// The start of a `StartState::Steady` sweep at `spin` (rad/s) in `direction`: the first
/// stable steady solution in the direction's [`preference`], else [`SpeedStart::Fallback`].
pub fn speed_start(
    model: &SteadyModel,
    report: &BranchReport,
    spin: f64,
    direction: Direction,
) -> SpeedStart {
    let mut model = model.clone();
    match stable_solutions_at(&mut model, report, spin, &preference(direction))
        .into_iter()
        .next()
    {
        Some((branch, solution, _)) => SpeedStart::Steady {
            branch,
            regime: solution.regime(),
            state: solution.state,
        },
        None => SpeedStart::Fallback,
    }
}
