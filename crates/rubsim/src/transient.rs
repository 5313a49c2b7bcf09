//! `rubsim sweep` with `[sweep] mode = "transient"` (and `[spin] mode = "free"`): the
//! whirl window crossed as a real transient (physics.md §6). The run-up starts at
//! `spin_min` with the drive on, the coast-down at `spin_max` with the drive removed at
//! `t = 0`; each is one free-spin integration (the pipeline of `rubsim simulate`),
//! labelled in windows of `[spin] track_window_s` by the rules of physics.md §4. Every
//! change of state between two windows is reported with the spin at which it happens and
//! its uncertainty (the window length times `|Ω̇|`); jump-up (rising, leaves whirl) comes
//! from the run-up and jump-down (falling, re-enters whirl) from the coast-down, beside
//! the analytic whirl windows of the same model (rigid and compliant, as a stepped sweep
//! reports them) and, with `--stepped MAP`, a stepped sweep's jumps. The two transients
//! are independent and run on two threads when there are two; the numbers do not depend
//! on it.

use std::path::{Path, PathBuf};

use rub_config::transient::Transient;
use rub_config::Case;
use rub_dynamics::{track_transitions, RunAnalysis, SpinProfile, TrackTransition, TransitionKind};
use rub_io::sweep::{JumpRow, SweepRecord};
use rub_steady::SolutionRegime;
use rub_sweep::{AnalyticOutcome, BranchCheck, Departure, Direction, SweepResult};
use serde::Serialize;

use crate::simulate::{run_case_observed, EnergySummary, FreeSpinOutcome, TrackRow};
use crate::InputError;

/// How [`execute`] runs, beyond the case and the output path.
#[derive(Debug, Clone)]
pub struct TransientOptions {
    /// Overwrite, figures, provenance command line.
    pub run: crate::RunOptions,
    /// Worker threads (`None`: all cores); with two or more the run-up and the
    /// coast-down run at once. Results do not depend on it.
    pub threads: Option<usize>,
    /// A stepped-sweep map whose jumps are shown beside the transient's.
    pub stepped: Option<PathBuf>,
    /// The grid point of `stepped` (needed when it holds more than one).
    pub stepped_grid: Option<usize>,
    /// Read a `stepped` map of another model with a warning instead of refusing it.
    pub allow_foreign_map: bool,
}

/// One change of label along a transient (the regime of one window against the next),
/// for output.
#[derive(Debug, Clone, Serialize)]
pub struct TransitionSummary {
    /// `jump-up`, `jump-down`, `enters whirl rising`, `leaves whirl falling`, `other`.
    pub kind: &'static str,
    /// Boundary between the two windows (s).
    pub time_s: f64,
    /// Spin at the change: mean of the two windows' mean spins (rad/s).
    pub spin_rad_per_s: f64,
    /// Window length × `|Ω̇|`: the difference of the two windows' mean spins (rad/s).
    pub spin_uncertainty_rad_per_s: f64,
    /// State before.
    pub from: &'static str,
    /// State after.
    pub to: &'static str,
    /// The change's kind in the language of jumps (`rub_sweep::departure`): `continuous`
    /// when both windows are on one steady branch, the kind of the departure at this
    /// boundary when there is one, else `none`.
    pub jump_kind: String,
}

impl TransitionSummary {
    fn new(t: &TrackTransition, jump_kind: &str) -> Self {
        Self {
            kind: t.kind.name(),
            time_s: t.time,
            spin_rad_per_s: t.spin,
            spin_uncertainty_rad_per_s: t.spin_uncertainty,
            from: t.from.name(),
            to: t.to.name(),
            jump_kind: jump_kind.to_string(),
        }
    }
}

/// One departure from a steady branch along a transient (`rub_sweep::departure`), for
/// output.
#[derive(Debug, Clone, Serialize)]
pub struct DepartureSummary {
    /// The branch left (index into the branches traced for the transient).
    pub branch: usize,
    /// Its regime where the state was last on it.
    pub branch_regime: &'static str,
    /// The branch's regimes over the windows the state was on it, in order.
    pub branch_regimes_on: Vec<&'static str>,
    /// Boundary between the last window on the branch and the first off it (s).
    pub time_s: f64,
    /// Mean of the two windows' mean spins (rad/s).
    pub spin_rad_per_s: f64,
    /// `|Ω̇| T`: the difference of the two windows' mean spins (rad/s).
    pub spin_uncertainty_rad_per_s: f64,
    /// The branch's largest eigenvalue real part where the state was last on it (1/s).
    pub growth_rate_per_s: f64,
    /// The measured distance of the state from the branch there (dimensionless).
    pub branch_distance: f64,
    /// `t_mid + ln(d_leave/d_last)/growth_rate` of that window (s); `None` on a branch
    /// the linearisation calls stable, or at zero distance.
    pub predicted_time_s: Option<f64>,
    /// Consecutive windows on the branch before the departure.
    pub windows_on_branch: usize,
    /// The branch of the first window off it, if any.
    pub next_branch: Option<usize>,
    /// Its kind in the language of jumps (`rub_sweep::departure`): `loss-of-contact`, the
    /// end of the branch's stable segment the state passed (`fold`, `hopf (…)`,
    /// `branch-point (…)`), or `none`.
    pub kind: String,
}

impl From<&Departure> for DepartureSummary {
    fn from(d: &Departure) -> Self {
        Self {
            branch: d.branch,
            branch_regime: d.regime.name(),
            branch_regimes_on: d.regimes_on.iter().map(|r| r.name()).collect(),
            time_s: d.time,
            spin_rad_per_s: d.spin,
            spin_uncertainty_rad_per_s: d.spin_uncertainty,
            growth_rate_per_s: d.last.growth_rate,
            branch_distance: d.last.distance,
            predicted_time_s: finite(d.predicted_time),
            windows_on_branch: d.windows_on,
            next_branch: d.next_branch,
            kind: d.kind.clone(),
        }
    }
}

/// One transient's result, for output.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// `run-up` or `coast-down`.
    pub name: &'static str,
    /// `up` or `down`.
    pub direction: &'static str,
    /// Spin at the start (rad/s).
    pub start_spin_rad_per_s: f64,
    /// Spin at the end (rad/s).
    pub final_spin_rad_per_s: f64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// `(Ω_end − Ω_start)/duration` (rad/s²).
    pub mean_acceleration_rad_per_s2: f64,
    /// Integrator that finished the run.
    pub solver: String,
    /// Integrator steps.
    pub steps: usize,
    /// Right-hand-side calls.
    pub rhs_calls: usize,
    /// State over the last window.
    pub final_regime: &'static str,
    /// Energy balance over the run (J).
    pub energy: EnergySummary,
    /// Every change of label between neighbouring windows, in time order.
    pub transitions: Vec<TransitionSummary>,
    /// Every departure from a steady branch, in time order (empty when no branches were
    /// traced: `departure_failure`).
    pub departures: Vec<DepartureSummary>,
    /// The regime track.
    pub track: Vec<TrackRow>,
}

/// A stepped sweep's jumps (from `--stepped`), for output.
#[derive(Debug, Clone, Serialize)]
pub struct SteppedSummary {
    /// The map file as given.
    pub file: String,
    /// Its case name.
    pub case: String,
    /// Its grid point.
    pub grid_idx: usize,
    /// Jump-up (rad/s).
    pub jump_up_rad_per_s: Option<f64>,
    /// Jump-down (rad/s).
    pub jump_down_rad_per_s: Option<f64>,
    /// Jump-up − jump-down (rad/s).
    pub hysteresis_rad_per_s: Option<f64>,
    /// Its `v_ε` (m/s): equal to the transient's (a map of another `v_ε` is refused).
    pub slip_scale_m_per_s: Option<f64>,
}

/// What `rubsim sweep` prints for a transient sweep (`--json`).
#[derive(Debug, Clone, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    pub case: String,
    pub output: String,
    pub figures: Vec<String>,
    /// Always `transient`.
    pub mode: &'static str,
    /// Window of the regime track (s).
    pub window_s: f64,
    /// `v_ε` of the contact law, resolved once for the case (m/s, physics.md §3).
    pub slip_scale_m_per_s: Option<f64>,
    /// Start imperfection of both runs (rad, `[simulate] start_imperfection_rad`,
    /// physics.md §4.1).
    pub start_imperfection_rad: Option<f64>,
    pub runs: Vec<RunSummary>,
    /// `d_leave`: the distance from a steady branch at which the state has left it
    /// (dimensionless, `rub_sweep::DEPARTURE_DISTANCE`).
    pub departure_distance: f64,
    /// Jump-up by departure: the run-up's last departure from a branch it was on in
    /// whirl (rad/s).
    pub departure_jump_up_rad_per_s: Option<f64>,
    /// Its uncertainty, `|Ω̇| T` (rad/s).
    pub departure_jump_up_uncertainty_rad_per_s: Option<f64>,
    /// The time of that departure (s).
    pub departure_jump_up_time_s: Option<f64>,
    /// The whirl branch's growth rate where the state was last on it (1/s).
    pub departure_jump_up_growth_rate_per_s: Option<f64>,
    /// That departure's kind (`rub_sweep::departure`).
    pub departure_jump_up_kind: Option<String>,
    /// Jump-down by departure: the coast-down's last departure from a branch it was on in
    /// whip (rad/s).
    pub departure_jump_down_rad_per_s: Option<f64>,
    /// Its uncertainty, `|Ω̇| T` (rad/s).
    pub departure_jump_down_uncertainty_rad_per_s: Option<f64>,
    /// The time of that departure (s).
    pub departure_jump_down_time_s: Option<f64>,
    /// The whip branch's growth rate where the state was last on it (1/s).
    pub departure_jump_down_growth_rate_per_s: Option<f64>,
    /// That departure's kind (`rub_sweep::departure`).
    pub departure_jump_down_kind: Option<String>,
    /// Why there are no departures (no steady branches traced), if so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub departure_failure: Option<String>,
    /// Jump-up by label change: the run-up's first window boundary where whirl changes to
    /// another label (rad/s).
    pub jump_up_rad_per_s: Option<f64>,
    /// Its uncertainty, window × |Ω̇| (rad/s).
    pub jump_up_uncertainty_rad_per_s: Option<f64>,
    /// Its kind (`continuous`, a departure's kind, or `none`: the transition's `jump_kind`).
    pub jump_up_kind: Option<String>,
    /// Jump-down by label change: the coast-down's first re-entry into whirl (rad/s).
    pub jump_down_rad_per_s: Option<f64>,
    /// Its uncertainty (rad/s).
    pub jump_down_uncertainty_rad_per_s: Option<f64>,
    /// Its kind (the transition's `jump_kind`).
    pub jump_down_kind: Option<String>,
    /// Label-change jump-up − jump-down (rad/s).
    pub hysteresis_rad_per_s: Option<f64>,
    /// Rigid-contact whirl windows, labelled by case (rad/s).
    pub analytic_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    /// The simulation's linear contact stiffness, when it has one (N/m).
    pub analytic_contact_stiffness_n_per_m: Option<f64>,
    /// The same windows for that contact spring (rad/s).
    pub analytic_compliant_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    /// Why the analytic comparison failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic_failure: Option<String>,
    /// The stepped sweep's jumps (`--stepped`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stepped: Option<SteppedSummary>,
    /// Warnings: a stepped map of another model read with `allow_foreign_map`, then
    /// the settings the runs changed.
    pub warnings: Vec<String>,
}

/// Analytic whirl windows with the label of their case (rad/s).
type LabelledWindows = Vec<(String, [f64; 2])>;

/// What one transient produced.
struct RunResult {
    name: &'static str,
    direction: Direction,
    transient: Transient,
    free_spin: FreeSpinOutcome,
    transitions: Vec<TrackTransition>,
    report: rub_dynamics::SimulationReport,
    final_regime: &'static str,
    contact_stiffness: f64,
    /// `v_ε` of the run's contact law (m/s).
    slip_scale: Option<f64>,
    /// Relative and absolute (m) tolerance the run integrated at.
    tolerances: [f64; 2],
    warnings: Vec<String>,
    /// Per window: the steady branch the state is on (filled after both runs).
    checks: Vec<Option<BranchCheck>>,
    /// The departures from the branches (filled after both runs).
    departures: Vec<Departure>,
    /// Per transition: its kind in the language of jumps (filled after both runs).
    transition_kinds: Vec<String>,
}

fn run_one(
    case: &Case,
    direction: Direction,
    transient: Transient,
    window: f64,
    progress: &(dyn Fn(Direction, f64, f64) + Sync),
) -> anyhow::Result<RunResult> {
    let mut case = case.clone();
    let mut options = case
        .spin
        .expect("validated: a transient sweep has a free spin");
    if direction == Direction::Down {
        options.drive_end_time = Some(0.0);
    }
    case.spin = Some(options);
    case.spin_track_window = Some(window);
    let mut settings = case
        .simulate
        .clone()
        .expect("validated: a transient sweep has [simulate]");
    settings.spin = Some(SpinProfile::Constant {
        spin: transient.start_spin,
    });
    settings.duration = Some(transient.duration);
    // Progress at most every thousandth of the run.
    let tick = transient.duration / 1000.0;
    let mut next = 0.0;
    let mut report_progress = |time: f64, spin: f64| {
        if time >= next {
            next = time + tick;
            progress(direction, time, spin);
        }
    };
    let name = match direction {
        Direction::Up => "run-up",
        Direction::Down => "coast-down",
    };
    let outcome = run_case_observed(&case, &settings, &mut report_progress)
        .map_err(|e| e.context(format!("{name} from {} rad/s", transient.start_spin)))?;
    let free_spin = outcome
        .free_spin
        .expect("a free-spin run reports its free spin");
    let track: Vec<rub_dynamics::TrackWindow> = free_spin
        .track_analyses
        .iter()
        .map(rub_dynamics::TrackWindow::of)
        .collect();
    Ok(RunResult {
        name,
        direction,
        transient,
        transitions: track_transitions(&track),
        final_regime: track.last().map(|w| w.regime.name()).unwrap_or("none"),
        free_spin,
        report: outcome.report,
        contact_stiffness: outcome.resolved.contact_stiffness,
        slip_scale: outcome.resolved.slip_scale_m_per_s,
        tolerances: [
            outcome.resolved.relative_tolerance,
            outcome.resolved.absolute_tolerance,
        ],
        warnings: outcome.warnings,
        checks: Vec::new(),
        departures: Vec::new(),
        transition_kinds: Vec::new(),
    })
}

/// The first transition of `kind` in `run`.
fn first(run: Option<&RunResult>, kind: TransitionKind) -> Option<&TrackTransition> {
    run?.transitions.iter().find(|t| t.kind == kind)
}

/// The windows of a run as sweep speeds (spin = each window's mean spin).
fn speed_results(run: &RunResult) -> Vec<rub_sweep::SpeedResult> {
    run.free_spin
        .track_analyses
        .iter()
        .enumerate()
        .map(|(idx, a): (usize, &RunAnalysis)| rub_sweep::SpeedResult {
            speed_idx: idx,
            spin: a.mean_spin,
            mean_spin: a.mean_spin,
            settle_time: 0.0,
            stationary: false,
            stationarity_change: None,
            regime: a.regime,
            contacts: a.contacts.clone(),
            spin_torque: a.spin_torque,
            precession_locked: a.precession_locked,
            phase_second_to_first: a.phase_second_to_first,
            stats: Default::default(),
            solver: run.report.solver,
            switched_to_implicit: false,
            method_reason: run.report.method_reason.clone(),
            spectrum: Vec::new(),
        })
        .collect()
}

/// Checks every window of every run against the steady branches of the case's model
/// traced over `range` (rad/s) and finds the departures; the error says why no branches
/// were traced.
fn check_windows(case: &Case, runs: &mut [RunResult], range: (f64, f64)) -> Result<(), String> {
    let sweep_case = rub_config::sweep::sweep_case(case, range.0).map_err(|e| e.to_string())?;
    let (report, model) = rub_sweep::steady::trace_over_range(
        &sweep_case,
        range,
        &rub_sweep::AnalyticSettings::default(),
    )?;
    for run in runs.iter_mut() {
        let speeds = speed_results(run);
        let spins: Vec<f64> = speeds.iter().map(|s| s.mean_spin).collect();
        let spans = window_spans(&spins);
        run.checks = speeds
            .iter()
            .zip(&spans)
            .map(|(s, span)| {
                rub_sweep::check_window(s, *span, &sweep_case, &report, model.as_ref())
            })
            .collect();
        let windows: Vec<(f64, f64)> = run
            .free_spin
            .track_analyses
            .iter()
            .map(|a| (a.window_start, a.window_end))
            .collect();
        let full_contact: Vec<bool> = speeds
            .iter()
            .map(|s| {
                s.contacts
                    .iter()
                    .all(|c| c.contact_fraction >= rub_dynamics::FULL_CONTACT_FRACTION)
            })
            .collect();
        run.departures = rub_sweep::departures(&windows, &spins, &run.checks, &full_contact);
        let rising = run.direction == Direction::Up;
        rub_sweep::departure::name_kinds(&mut run.departures, &report, &spins, rising);
        run.transition_kinds = run
            .transitions
            .iter()
            .map(|t| transition_kind(run, t))
            .collect();
    }
    Ok(())
}

/// The spin span of each window (rad/s): from the midpoint with the window before to the
/// midpoint with the window after (the windows abut and the spin changes smoothly), the
/// end windows mirrored about their mean spin.
fn window_spans(spins: &[f64]) -> Vec<(f64, f64)> {
    let n = spins.len();
    (0..n)
        .map(|k| {
            let before = k.checked_sub(1).map(|p| 0.5 * (spins[p] + spins[k]));
            let after = (k + 1 < n).then(|| 0.5 * (spins[k] + spins[k + 1]));
            let (a, b) = match (before, after) {
                (Some(a), Some(b)) => (a, b),
                (Some(a), None) => (a, 2.0 * spins[k] - a),
                (None, Some(b)) => (2.0 * spins[k] - b, b),
                (None, None) => (spins[k], spins[k]),
            };
            (a.min(b), a.max(b))
        })
        .collect()
}

/// The kind of a change of label (`TransitionSummary::jump_kind`).
fn transition_kind(run: &RunResult, t: &TrackTransition) -> String {
    let k = t.window_idx;
    let branch = |idx: usize| {
        run.checks
            .get(idx)
            .and_then(|c| c.as_ref())
            .map(|c| c.branch)
    };
    if let (Some(a), Some(b)) = (k.checked_sub(1).and_then(branch), branch(k)) {
        if a == b {
            return "continuous".into();
        }
    }
    run.departures
        .iter()
        .find(|d| d.last_window + 1 == k)
        .map_or_else(|| "none".into(), |d| d.kind.clone())
}

/// The kind of `run`'s transition `t` (`none` when no branches were traced).
fn kind_of(run: Option<&RunResult>, t: Option<&TrackTransition>) -> Option<String> {
    let (run, t) = (run?, t?);
    let idx = run.transitions.iter().position(|x| std::ptr::eq(x, t))?;
    Some(
        run.transition_kinds
            .get(idx)
            .cloned()
            .unwrap_or_else(|| "none".into()),
    )
}

/// The departure jump of `run`: the last departure from a branch of `regime`.
fn departure_jump(run: Option<&RunResult>, regime: SolutionRegime) -> Option<&Departure> {
    rub_sweep::departure_jump(&run?.departures, regime)
}

/// The per-window columns of a run as a sweep record (spin = each window's mean spin),
/// for the file and the sweep figures.
fn record(run: &RunResult, analytic: &AnalyticOutcome, n_contacts: usize) -> SweepRecord {
    let speeds = speed_results(run);
    let result = SweepResult {
        job_id: usize::from(run.direction == Direction::Down),
        grid_idx: 0,
        direction: run.direction,
        point: rub_sweep::GridPoint {
            grid_idx: 0,
            indices: Vec::new(),
            names: Vec::new(),
            values: Vec::new(),
        },
        speeds,
        failure: None,
        analytic: analytic.clone(),
        total_stats: run.report.stats,
        steady: rub_sweep::SteadyOutcome::Off,
        steady_starts: Vec::new(),
        branch_checks: Vec::new(),
    };
    let mut record = SweepRecord::from_result(&result, n_contacts);
    record.slip_scale = run.slip_scale.unwrap_or(f64::NAN);
    record.relative_tolerance = run.tolerances[0];
    record.absolute_tolerance = run.tolerances[1];
    record
}

/// The jumps of a stepped map's grid point, refused (exit 2) when the map is not one of
/// the case's model (its model digest, [`crate::map_model`]) or its `v_ε` is not the
/// case's own `slip_scale` (m/s): the two would not be sweeps of one model
/// (physics.md §3). With `allow_foreign`, either is a warning added to `warnings`
/// instead.
fn stepped_jumps(
    path: &Path,
    grid: Option<usize>,
    case: &rub_config::Case,
    allow_foreign: bool,
    warnings: &mut Vec<String>,
) -> anyhow::Result<(rub_io::transient::SteppedJumps, f64)> {
    let slip_scale = case.contact_law.slip_speed();
    let shown = path.display();
    let content =
        rub_io::sweep::read_map(path).map_err(|e| InputError(format!("--stepped {shown}: {e}")))?;
    let rows = rub_io::sweep::jump_rows(&content.records);
    let row = match grid {
        Some(idx) => rows
            .into_iter()
            .find(|r| r.grid_idx == idx)
            .ok_or_else(|| {
                InputError(format!(
                "--stepped-grid {idx}: {shown} holds no sweep of grid point {idx} ({} grid points)",
                content.header.n_grid_points
            ))
            })?,
        None if rows.len() == 1 => rows.into_iter().next().expect("one row"),
        None => {
            return Err(InputError(format!(
            "--stepped {shown}: holds {} grid points with sweeps; choose one with --stepped-grid",
            rows.len()
        ))
            .into())
        }
    };
    let stepped_scale = content
        .records
        .iter()
        .find(|r| r.grid_idx == row.grid_idx)
        .map_or(f64::NAN, |r| r.slip_scale);
    let own = slip_scale.unwrap_or(f64::NAN);
    // The same resolution of the same model gives the same f64; a relative margin of
    // 1e-12 only absorbs a different summation order of the pinned modes.
    let same = (stepped_scale.is_nan() && own.is_nan())
        || (stepped_scale - own).abs() <= 1e-12 * own.abs().max(stepped_scale.abs());
    if !same {
        let message = format!(
            "--stepped {shown}: its friction regularisation v_eps = {} m/s (grid {}) is not this case's v_eps = {} m/s: the jumps would not be those of one model (physics.md §3); sweep the same model{}",
            if stepped_scale.is_nan() { "unrecorded".to_string() } else { format!("{stepped_scale:e}") },
            row.grid_idx,
            if own.is_nan() { "none".to_string() } else { format!("{own:e}") },
            if stepped_scale.is_nan() { " again (the map predates the recorded v_eps)" } else { "" }
        );
        if !allow_foreign {
            return Err(InputError(message).into());
        }
        warnings.push(format!("--allow-foreign-map: {message}"));
    }
    if let Some(warning) = crate::map_model::check(
        "--stepped",
        &shown.to_string(),
        &content,
        row.grid_idx,
        case,
        allow_foreign,
    )? {
        warnings.push(warning);
    }
    Ok((
        rub_io::transient::SteppedJumps {
            file: shown.to_string(),
            case_name: content.provenance.case_name,
            row,
        },
        stepped_scale,
    ))
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

/// Runs the transient sweep of `case` into `output` (and its figures beside it) and
/// returns the summary; `progress(direction, t, Ω)` is told of each run's advance.
pub fn execute(
    case: &Case,
    output: &Path,
    options: &TransientOptions,
    progress: &(dyn Fn(Direction, f64, f64) + Sync),
) -> anyhow::Result<Summary> {
    let config = case.transient.ok_or_else(|| {
        InputError(format!(
            "{}: no [sweep] mode = \"transient\" (see docs/config.md)",
            case.name
        ))
    })?;
    let threads = crate::thread_count(options.threads)?;
    // Read the stepped map first: a bad path is refused before any integration.
    // The warnings of reading a foreign stepped map (`allow_foreign_map`).
    let mut stepped_warnings = Vec::new();
    let stepped = match &options.stepped {
        Some(path) => Some(stepped_jumps(
            path,
            options.stepped_grid,
            case,
            options.allow_foreign_map,
            &mut stepped_warnings,
        )?),
        None => None,
    };
    let jobs: Vec<(Direction, Transient)> = [
        (Direction::Up, config.run_up),
        (Direction::Down, config.coast_down),
    ]
    .into_iter()
    .filter_map(|(d, t)| t.map(|t| (d, t)))
    .collect();
    let window = config.window;
    let results: Vec<anyhow::Result<RunResult>> = if threads >= 2 && jobs.len() == 2 {
        std::thread::scope(|scope| {
            let handles: Vec<_> = jobs
                .iter()
                .map(|&(d, t)| scope.spawn(move || run_one(case, d, t, window, progress)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a transient thread panicked"))
                .collect()
        })
    } else {
        jobs.iter()
            .map(|&(d, t)| run_one(case, d, t, window, progress))
            .collect()
    };
    let mut runs = results.into_iter().collect::<anyhow::Result<Vec<_>>>()?;

    // The analytic windows and the steady branches over every speed the transients saw.
    let mut speeds = vec![config.spin_min, config.spin_max];
    for run in &runs {
        speeds.extend(run.free_spin.track_analyses.iter().map(|a| a.mean_spin));
    }
    let low = speeds.iter().copied().fold(f64::INFINITY, f64::min);
    let high = speeds.iter().copied().fold(0.0_f64, f64::max);
    let departure_failure = check_windows(case, &mut runs, (low, high)).err();
    let run_up = runs.iter().find(|r| r.direction == Direction::Up);
    let coast_down = runs.iter().find(|r| r.direction == Direction::Down);
    let departure_up = departure_jump(run_up, SolutionRegime::Whirl);
    let departure_down = departure_jump(coast_down, SolutionRegime::Whip);
    let stiffness = runs
        .first()
        .map(|r| r.contact_stiffness)
        .unwrap_or(f64::NAN);
    let compliant = (case.contact_law.exponent == 1.0).then_some(stiffness);
    let analytic = rub_sweep::analytic_comparison(
        &case.system,
        &[low, high],
        &rub_sweep::AnalyticSettings::default(),
        compliant,
    );
    let n_contacts = case.system.contacts().len();
    let records: Vec<SweepRecord> = runs
        .iter()
        .map(|r| record(r, &analytic, n_contacts))
        .collect();

    let up = first(run_up, TransitionKind::JumpUp);
    let down = first(coast_down, TransitionKind::JumpDown);
    let hysteresis = up.zip(down).map(|(u, d)| u.spin - d.spin);
    let row = JumpRow {
        grid_idx: 0,
        jump_up: up.map_or(f64::NAN, |t| t.spin),
        jump_down: down.map_or(f64::NAN, |t| t.spin),
        hysteresis: hysteresis.unwrap_or(f64::NAN),
        lower_exit: first(coast_down, TransitionKind::LeavesWhirlFalling)
            .map_or(f64::NAN, |t| t.spin),
        up_entry: first(run_up, TransitionKind::EntersWhirlRising).map_or(f64::NAN, |t| t.spin),
        whip_precession: f64::NAN,
    };

    let file = options.run.create_output("sweep", case, output)?;
    let scalars = |run: &RunResult| {
        let mut rows = vec![
            ("duration", run.transient.duration, "s"),
            (
                "start_imperfection",
                case.simulate
                    .as_ref()
                    .map_or(f64::NAN, |s| s.start_imperfection),
                "rad",
            ),
            ("steps", run.report.stats.steps as f64, "1"),
            ("rhs_calls", run.report.stats.rhs_calls as f64, "1"),
        ];
        // The simulate rows (speeds, energy balance) less its own jump fields: the
        // transitions group holds them.
        rows.extend(
            run.free_spin
                .rows()
                .into_iter()
                .filter(|(name, _, _)| !name.starts_with("transient_jump")),
        );
        rows
    };
    let uncertainty = |t: Option<&TrackTransition>| t.map_or(f64::NAN, |t| t.spin_uncertainty);
    let spin_of = |d: Option<&Departure>| d.map_or(f64::NAN, |d| d.spin);
    let uncertainty_of = |d: Option<&Departure>| d.map_or(f64::NAN, |d| d.spin_uncertainty);
    let time_of = |d: Option<&Departure>| d.map_or(f64::NAN, |d| d.time);
    let growth_of = |d: Option<&Departure>| d.map_or(f64::NAN, |d| d.last.growth_rate);
    rub_io::transient::write_transient(
        &file,
        &rub_io::transient::TransientOutput {
            contact_names: case.contact_names(),
            window,
            runs: runs
                .iter()
                .zip(&records)
                .map(|(run, record)| rub_io::transient::TransientRun {
                    name: match run.direction {
                        Direction::Up => "run_up",
                        Direction::Down => "coast_down",
                    },
                    record,
                    window_start: run
                        .free_spin
                        .track_analyses
                        .iter()
                        .map(|a| a.window_start)
                        .collect(),
                    window_end: run
                        .free_spin
                        .track_analyses
                        .iter()
                        .map(|a| a.window_end)
                        .collect(),
                    transitions: &run.transitions,
                    transition_jump_kinds: (0..run.transitions.len())
                        .map(|i| {
                            run.transition_kinds
                                .get(i)
                                .cloned()
                                .unwrap_or_else(|| "none".into())
                        })
                        .collect(),
                    departures: &run.departures,
                    branch_checks: &run.checks,
                    scalars: scalars(run),
                })
                .collect(),
            jumps: vec![
                ("jump_up", row.jump_up, "rad/s"),
                ("jump_up_uncertainty", uncertainty(up), "rad/s"),
                ("jump_down", row.jump_down, "rad/s"),
                ("jump_down_uncertainty", uncertainty(down), "rad/s"),
                ("hysteresis", row.hysteresis, "rad/s"),
                ("lower_exit", row.lower_exit, "rad/s"),
                ("up_entry", row.up_entry, "rad/s"),
                ("departure_distance", rub_sweep::DEPARTURE_DISTANCE, "1"),
                ("departure_jump_up", spin_of(departure_up), "rad/s"),
                (
                    "departure_jump_up_uncertainty",
                    uncertainty_of(departure_up),
                    "rad/s",
                ),
                ("departure_jump_up_time", time_of(departure_up), "s"),
                (
                    "departure_jump_up_growth_rate",
                    growth_of(departure_up),
                    "1/s",
                ),
                ("departure_jump_down", spin_of(departure_down), "rad/s"),
                (
                    "departure_jump_down_uncertainty",
                    uncertainty_of(departure_down),
                    "rad/s",
                ),
                ("departure_jump_down_time", time_of(departure_down), "s"),
                (
                    "departure_jump_down_growth_rate",
                    growth_of(departure_down),
                    "1/s",
                ),
            ],
            stepped: stepped
                .as_ref()
                .map(|(s, _)| rub_io::transient::SteppedJumps {
                    file: s.file.clone(),
                    case_name: s.case_name.clone(),
                    row: s.row,
                }),
        },
    )?;
    let written = file.finish()?;

    let mut figures = Vec::new();
    if options.run.figures && !records.is_empty() {
        let refs: Vec<&SweepRecord> = records.iter().collect();
        let precession = crate::figure_beside(&written, "-precession.png");
        rub_io::sweep_figures::precession_png(
            &precession,
            &format!(
                "Precession against Ω(t), run-up and coast-down ({window} s windows): {}",
                case.name
            ),
            &refs,
            Some(&row),
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?;
        figures.push(precession.display().to_string());
        let amplitude = crate::figure_beside(&written, "-amplitude.png");
        rub_io::sweep_figures::amplitude_torque_png(
            &amplitude,
            &format!("Amplitude and drag torque against Ω(t): {}", case.name),
            &refs,
            Some(&row),
            case.system.contacts()[0].clearance,
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?;
        figures.push(amplitude.display().to_string());
    }

    let first_record = records.first();
    let labelled = |windows: &dyn Fn(&SweepRecord) -> LabelledWindows| {
        first_record.map(windows).unwrap_or_default()
    };
    Ok(Summary {
        case: case.name.clone(),
        output: written.display().to_string(),
        figures,
        mode: "transient",
        window_s: window,
        slip_scale_m_per_s: case.contact_law.slip_speed(),
        start_imperfection_rad: case.simulate.as_ref().map(|s| s.start_imperfection),
        departure_distance: rub_sweep::DEPARTURE_DISTANCE,
        departure_jump_up_rad_per_s: departure_up.map(|d| d.spin),
        departure_jump_up_uncertainty_rad_per_s: departure_up.map(|d| d.spin_uncertainty),
        departure_jump_up_time_s: departure_up.map(|d| d.time),
        departure_jump_up_growth_rate_per_s: departure_up.map(|d| d.last.growth_rate),
        departure_jump_up_kind: departure_up.map(|d| d.kind.clone()),
        departure_jump_down_rad_per_s: departure_down.map(|d| d.spin),
        departure_jump_down_uncertainty_rad_per_s: departure_down.map(|d| d.spin_uncertainty),
        departure_jump_down_time_s: departure_down.map(|d| d.time),
        departure_jump_down_growth_rate_per_s: departure_down.map(|d| d.last.growth_rate),
        departure_jump_down_kind: departure_down.map(|d| d.kind.clone()),
        departure_failure,
        jump_up_rad_per_s: up.map(|t| t.spin),
        jump_up_uncertainty_rad_per_s: up.map(|t| t.spin_uncertainty),
        jump_up_kind: kind_of(run_up, up),
        jump_down_rad_per_s: down.map(|t| t.spin),
        jump_down_uncertainty_rad_per_s: down.map(|t| t.spin_uncertainty),
        jump_down_kind: kind_of(coast_down, down),
        hysteresis_rad_per_s: hysteresis,
        analytic_whirl_windows_rad_per_s: labelled(&|r| {
            crate::sweep::labelled_windows(r, &r.analytic_windows, &r.analytic_window_case, |w| *w)
        }),
        analytic_contact_stiffness_n_per_m: first_record
            .and_then(|r| finite(r.analytic_contact_stiffness)),
        analytic_compliant_whirl_windows_rad_per_s: labelled(&|r| {
            crate::sweep::labelled_windows(
                r,
                &r.analytic_compliant_windows,
                &r.analytic_compliant_window_case,
                |w| [w[0], w[1]],
            )
        }),
        analytic_failure: match &analytic {
            AnalyticOutcome::Failed { message } => Some(message.clone()),
            AnalyticOutcome::Computed(_) => None,
        },
        stepped: stepped.map(|(s, scale)| SteppedSummary {
            file: s.file,
            case: s.case_name,
            grid_idx: s.row.grid_idx,
            jump_up_rad_per_s: finite(s.row.jump_up),
            jump_down_rad_per_s: finite(s.row.jump_down),
            hysteresis_rad_per_s: finite(s.row.hysteresis),
            slip_scale_m_per_s: finite(scale),
        }),
        warnings: stepped_warnings
            .into_iter()
            .chain(
                runs.iter()
                    .flat_map(|r| r.warnings.iter().map(move |w| format!("{}: {w}", r.name))),
            )
            .collect(),
        runs: runs
            .iter()
            .map(|run| RunSummary {
                name: run.name,
                direction: run.direction.name(),
                start_spin_rad_per_s: run.transient.start_spin,
                final_spin_rad_per_s: run.free_spin.final_spin_rad_per_s,
                duration_s: run.transient.duration,
                mean_acceleration_rad_per_s2: (run.free_spin.final_spin_rad_per_s
                    - run.transient.start_spin)
                    / run.transient.duration,
                solver: format!("{:?}", run.report.solver),
                steps: run.report.stats.steps,
                rhs_calls: run.report.stats.rhs_calls,
                final_regime: run.final_regime,
                energy: run.free_spin.energy,
                transitions: run
                    .transitions
                    .iter()
                    .enumerate()
                    .map(|(i, t)| {
                        TransitionSummary::new(
                            t,
                            run.transition_kinds.get(i).map_or("none", |k| k.as_str()),
                        )
                    })
                    .collect(),
                departures: run.departures.iter().map(DepartureSummary::from).collect(),
                track: run.free_spin.track.clone(),
            })
            .collect(),
    })
}
