//! `rubsim sweep` and `rubsim merge`: speed-up/speed-down maps over a parameter grid,
//! run in parallel, each finished sweep appended to the map (a `kill -9` leaves a valid
//! file), resumable, shardable for a cluster job array, with progress reported to a
//! [`SweepObserver`], figures and a jump-up/jump-down summary (printed by the binary's
//! `src/cli/sweep.rs`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use rub_config::sweep::{map_plan, ConfigCaseBuilder};
use rub_io::sweep::{
    jump_rows, read_map, write_map, MapAppender, MapContent, MapHeader, SweepRecord,
};
use rub_sweep::{SweepResult, SweepSink};
use serde::Serialize;

use crate::InputError;

fn parse_shard(text: &str) -> Result<(usize, usize), InputError> {
    let bad = || {
        InputError(format!(
            "--shard {text}: must be i/N with 0 <= i < N, e.g. 0/4"
        ))
    };
    let (index, count) = text.split_once('/').ok_or_else(bad)?;
    let index: usize = index.trim().parse().map_err(|_| bad())?;
    let count: usize = count.trim().parse().map_err(|_| bad())?;
    if count == 0 || index >= count {
        return Err(bad());
    }
    Ok((index, count))
}

/// What [`SweepObserver::start`] is told of a map that starts.
#[derive(Debug, Clone)]
pub struct MapStart {
    /// Sweeps to run.
    pub pending: usize,
    /// Speeds of a sweep, at most.
    pub speeds_per_job: usize,
    /// Worker threads.
    pub threads: usize,
    /// Each job's name (`job 3 up [0.2]`), by job id.
    pub labels: std::collections::BTreeMap<usize, String>,
}

/// What a running map tells its caller: the `rubsim` binary draws progress bars and
/// prints the notes; the Python package calls the user's callback.
pub trait SweepObserver {
    /// Something worth telling that is no error (a stale temporary removed, failed
    /// sweeps kept or run again).
    fn note(&mut self, message: String);
    /// The map starts.
    fn start(&mut self, map: MapStart);
    /// Job `job_id` finished its speed `speed_idx` (spin in rad/s).
    fn speed_done(&mut self, job_id: usize, speed_idx: usize, spin: f64);
    /// Job `job_id` finished (or failed) after `speeds` speeds; it is persisted next.
    fn sweep_done(&mut self, job_id: usize, speeds: usize);
}

/// The `v_ε` (m/s) of a sweep case's contact laws (one value per case, physics.md §3;
/// NaN when the law has none).
fn job_slip_scale(case: &rub_sweep::SweepCase) -> f64 {
    case.contact_laws
        .first()
        .and_then(|law| law.friction().slip_scale())
        .unwrap_or(f64::NAN)
}

/// Persists every finished sweep at once (appended to the map file) and tells the
/// observer.
struct FileSink<'a> {
    appender: MapAppender,
    /// Set when a write fails (or by a signal): no new sweep starts.
    stop: &'a std::sync::atomic::AtomicBool,
    content: MapContent,
    n_contacts: usize,
    /// `v_ε` (m/s) of each job's contact law, by job id (physics.md §3).
    slip_scales: std::collections::BTreeMap<usize, f64>,
    /// Relative and absolute (m) tolerance of each job's integrator, by job id.
    tolerances: std::collections::BTreeMap<usize, [f64; 2]>,
    error: Option<anyhow::Error>,
    /// Sweeps in the file under the real name after the last successful write.
    persisted: usize,
    observer: &'a mut dyn SweepObserver,
}

impl SweepSink for FileSink<'_> {
    fn on_speed_done(&mut self, job_id: usize, speed_idx: usize, spin: f64) {
        self.observer.speed_done(job_id, speed_idx, spin);
    }

    fn on_sweep_done(&mut self, result: &SweepResult) {
        let mut record = SweepRecord::from_result(result, self.n_contacts);
        record.slip_scale = self
            .slip_scales
            .get(&record.job_id)
            .copied()
            .unwrap_or(f64::NAN);
        [record.relative_tolerance, record.absolute_tolerance] = self
            .tolerances
            .get(&record.job_id)
            .copied()
            .unwrap_or([f64::NAN; 2]);
        self.observer.sweep_done(result.job_id, record.spin.len());
        let job_id = record.job_id;
        self.content.records.retain(|r| r.job_id != job_id);
        self.content.records.push(record);
        self.content.records.sort_by_key(|r| r.job_id);
        if self.error.is_some() {
            // A write already failed: the file keeps the last complete map.
            return;
        }
        match self.appender.append(&self.content, job_id) {
            Ok(()) => self.persisted = self.content.records.len(),
            Err(error) => {
                self.error = Some(error.into());
                self.stop.store(true, std::sync::atomic::Ordering::SeqCst);
            }
        }
    }
}

/// One grid point of a map: its jumps beside the analytic and steady predictions, and every speed.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct GridSummary {
    pub grid_idx: usize,
    pub axis_values: Vec<f64>,
    /// `v_ε` of the grid point's contact law, resolved once for its case (m/s,
    /// physics.md §3).
    pub slip_scale_m_per_s: Option<f64>,
    pub jump_up_rad_per_s: Option<f64>,
    pub jump_down_rad_per_s: Option<f64>,
    pub hysteresis_rad_per_s: Option<f64>,
    pub lower_exit_rad_per_s: Option<f64>,
    pub simulated_whip_precession_rad_per_s: Option<f64>,
    pub analytic_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    /// The same for the simulation's linear contact spring (physics.md §2.2).
    pub analytic_contact_stiffness_n_per_m: Option<f64>,
    pub analytic_compliant_whirl_windows_rad_per_s: Vec<(String, [f64; 2])>,
    pub analytic_whip_precession_rad_per_s: Option<f64>,
    /// The steady branches of the same model (rub-steady, docs/analytic.md): "predicted",
    /// or why there is no prediction (out of scope, failed, not stored).
    pub steady_prediction: String,
    /// Which method made the steady prediction: "circular branches" or "periodic orbits
    /// by shooting" ("" without a prediction).
    pub steady_method: String,
    /// Per sweep direction ("up", "down"): the step between neighbouring speeds over which
    /// the settled mean `|d|` changes most (`rub_sweep::largest_amplitude_step`): where a
    /// forced response jumps, beside the periodic orbits' predicted jumps. Only with the
    /// periodic-orbit prediction (absent from `--json` otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub largest_amplitude_step: Vec<AmplitudeStepSummary>,
    /// Predicted jump-ups (rising: where a stable steady whirl ends), by spin.
    pub predicted_jump_up: Vec<PredictedJumpSummary>,
    /// Predicted jump-downs (falling: where a stable steady whip ends), by spin.
    pub predicted_jump_down: Vec<PredictedJumpSummary>,
    /// Spin intervals where two or more stable steady solutions coexist (rad/s).
    pub predicted_coexistence_rad_per_s: Vec<[f64; 2]>,
    /// `start = "steady"`: speeds with no stable steady solution, started from the
    /// rolling orbit instead (direction, spin).
    pub steady_start_fallback_rad_per_s: Vec<(String, f64)>,
    /// The steady prediction's verdicts at the configured `v_eps`, at `v_eps/10` and in
    /// the exact friction limit, each flagged where another level differs.
    pub predicted_convergence: ConvergenceSummary,
    /// Per sweep direction and speed: state, `δ/C`, total spin torque.
    pub speeds: Vec<SpeedSummary>,
}

/// The largest step of the settled amplitude along one sweep direction.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct AmplitudeStepSummary {
    pub direction: String,
    pub from_spin_rad_per_s: f64,
    pub to_spin_rad_per_s: f64,
    /// `(from + to)/2`: the simulated jump's estimate, within half a step.
    pub midpoint_rad_per_s: f64,
    /// `(a_to − a_from)/max(a_from, a_to)` of the contact's mean `|d|` that changes most.
    pub relative_change: f64,
}

/// The largest amplitude step of each direction of one grid point's records.
fn amplitude_steps(records: &[&rub_io::sweep::SweepRecord]) -> Vec<AmplitudeStepSummary> {
    records
        .iter()
        .filter_map(|r| {
            let amplitudes: Vec<Vec<f64>> =
                r.contacts.iter().map(|c| c.amplitude.clone()).collect();
            rub_sweep::largest_amplitude_step(&r.spin, &amplitudes).map(|step| {
                AmplitudeStepSummary {
                    direction: r.direction.clone(),
                    from_spin_rad_per_s: step.from_spin,
                    to_spin_rad_per_s: step.to_spin,
                    midpoint_rad_per_s: step.midpoint,
                    relative_change: step.relative_change,
                }
            })
        })
        .collect()
}

/// A jump the steady branches predict: its spin, kind and how far the state stays stable.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct PredictedJumpSummary {
    pub spin_rad_per_s: f64,
    /// "continuous" (the regime changes on a stable branch), "fold", "hopf (…)",
    /// "branch-point (…)", "loss-of-contact"; for periodic orbits "fold", "flip" or
    /// "neimark-sacker".
    pub kind: String,
    /// Where the stable segment itself ends on that side (rad/s).
    pub stable_until_rad_per_s: f64,
}

/// The steady prediction's verdicts at each friction regularisation level.
#[derive(Debug, Serialize)]
pub struct ConvergenceSummary {
    /// "" when traced, else why not.
    pub message: String,
    /// Spins of two levels' verdicts match within this (rad/s; one speed step).
    pub spin_tolerance_rad_per_s: Option<f64>,
    /// "configured", "v_eps/10", "exact" (only "exact" for friction_law = "coulomb").
    pub levels: Vec<LevelSummary>,
}

/// The verdicts at one regularisation level.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct LevelSummary {
    pub level: String,
    pub verdicts: Vec<VerdictSummary>,
}

/// One verdict at one level: the one `rubsim branches` reports.
pub use crate::branches::VerdictSummary;

fn convergence_summary(c: &rub_io::sweep_steady::ConvergenceColumns) -> ConvergenceSummary {
    let mut levels: Vec<LevelSummary> = Vec::new();
    for idx in 0..c.level.len() {
        let verdict = VerdictSummary {
            what: c.what[idx].clone(),
            spin_min_rad_per_s: c.spin_min[idx],
            spin_max_rad_per_s: c.spin_max[idx],
            text: c.verdict[idx].clone(),
            changed: c.changed[idx] != 0.0,
            missing_at: c.missing_at[idx]
                .split(", ")
                .filter(|l| !l.is_empty())
                .map(str::to_string)
                .collect(),
        };
        match levels.last_mut() {
            Some(level) if level.level == c.level[idx] => level.verdicts.push(verdict),
            _ => levels.push(LevelSummary {
                level: c.level[idx].clone(),
                verdicts: vec![verdict],
            }),
        }
    }
    ConvergenceSummary {
        message: c.message.clone(),
        spin_tolerance_rad_per_s: finite(c.spin_tolerance),
        levels,
    }
}

fn predicted(jumps: &rub_io::sweep_steady::PredictedJumps) -> Vec<PredictedJumpSummary> {
    (0..jumps.spin.len())
        .map(|idx| PredictedJumpSummary {
            spin_rad_per_s: jumps.spin[idx],
            kind: jumps.kind.get(idx).cloned().unwrap_or_default(),
            stable_until_rad_per_s: jumps.stable_until.get(idx).copied().unwrap_or(f64::NAN),
        })
        .collect()
}

/// The settled state of one sweep at one speed.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct SpeedSummary {
    pub direction: String,
    pub spin_rad_per_s: f64,
    pub regime: String,
    /// State of each contact (open, intermittent, rolling, slipping forward/backward).
    pub contact_states: Vec<String>,
    /// Mean precession of each contact (rad/s): two contacts may whip at two frequencies.
    pub precession_rad_per_s: Vec<f64>,
    /// Mean `δ/C` at each contact.
    pub penetration_to_clearance: Vec<f64>,
    /// Share of each contact's samples in contact that roll (physics.md §4; a modulated
    /// whip has some).
    pub rolling_fraction: Vec<f64>,
    /// Each contact's smallest and largest instantaneous precession (rad/s).
    pub precession_range_rad_per_s: Vec<[f64; 2]>,
    /// Total signed spin torque (N m), positive drives the spin.
    pub spin_torque_n_m: f64,
    /// Whether the contacts that touch share one precession (two or more touching).
    pub precession_locked: Option<bool>,
    /// The integrator of the record window ("dopri5", "rodas4", "bdf"; empty from older files).
    pub solver: String,
    /// `method = "automatic"`: its choice and the numbers that decided it.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub method_reason: String,
    /// The steady branch the settled state is on (docs/sweep.md, "Settled states on
    /// unstable branches"); `None`: on no traced branch, or none traced.
    pub on_branch: Option<usize>,
    /// That branch's regime ("whirl", "whip", "mixed"; "" on no branch).
    pub branch_regime: String,
    /// Whether the linearisation calls that branch unstable (the table's `*`).
    pub on_unstable_branch: Option<bool>,
    /// Largest real part of the branch's eigenvalues at this speed (1/s).
    pub growth_rate_per_s: Option<f64>,
    /// `d_now`: the measured relative departure of the state from the branch.
    pub branch_distance: Option<f64>,
    /// `ln(d_leave/d_now)/growth_rate` (s) on an unstable branch; `None` on a stable one,
    /// and when `branch_distance` is 0 (an exactly symmetric state: infinite).
    pub time_to_leave_s: Option<f64>,
}

/// What `rubsim sweep` and `rubsim merge` print (`--json`): per grid point the jumps,
/// the analytic windows and the state at every speed.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct Summary {
    pub case: String,
    pub output: String,
    pub figures: Vec<String>,
    pub axes: Vec<String>,
    pub jobs_in_map: usize,
    pub sweeps_in_file: usize,
    pub failed_sweeps: Vec<(usize, String)>,
    /// Start imperfection of the first speed (rad, physics.md §4.1), from the resolved
    /// config the file records; `None` for a file that records none.
    pub start_imperfection_rad: Option<f64>,
    /// Jobs the file should hold but does not (interrupted sweep, partial merge).
    pub missing_jobs: Vec<MissingJob>,
    pub grid: Vec<GridSummary>,
}

/// A job the map should hold but the file does not.
#[derive(Debug, Serialize)]
// A field without a doc is the `--json` key of its name, its unit in the name where it has one.
#[allow(missing_docs)]
pub struct MissingJob {
    pub job_id: usize,
    pub grid_idx: usize,
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

/// Row `idx` of a `steady/branch_check` column, `None` when absent or not finite.
fn branch_column(column: &[f64], idx: usize) -> Option<f64> {
    column.get(idx).copied().and_then(finite)
}

/// Each analytic window with the label of its whirl case (in phase, out of phase, …):
/// `windows[i]` belongs to case `case_idx[i]`; `spins` picks its spin edges.
pub(crate) fn labelled_windows<W>(
    record: &rub_io::sweep::SweepRecord,
    windows: &[W],
    case_idx: &[f64],
    spins: impl Fn(&W) -> [f64; 2],
) -> Vec<(String, [f64; 2])> {
    windows
        .iter()
        .zip(case_idx)
        .map(|(window, case)| {
            let label = record
                .analytic_cases
                .get(*case as usize)
                .cloned()
                .unwrap_or_default();
            (label, spins(window))
        })
        .collect()
}

fn summarise(content: &MapContent, output: &Path, figures: Vec<String>) -> Summary {
    let rows = jump_rows(&content.records);
    Summary {
        case: content.provenance.case_name.clone(),
        output: output.display().to_string(),
        figures,
        axes: content.header.axis_names.clone(),
        jobs_in_map: content.header.n_jobs,
        sweeps_in_file: content.records.len(),
        failed_sweeps: content
            .records
            .iter()
            .filter_map(|r| r.failure.as_ref().map(|f| (r.job_id, f.1.clone())))
            .collect(),
        start_imperfection_rad: rub_config::recorded_sweep_imperfection(
            &content.provenance.resolved_config,
        ),
        missing_jobs: rub_io::sweep::missing_jobs(&content.header, &content.records)
            .into_iter()
            .map(|job_id| MissingJob {
                job_id,
                grid_idx: job_id
                    / (content.header.n_jobs / content.header.n_grid_points.max(1)).max(1),
            })
            .collect(),
        grid: rows
            .iter()
            .map(|row| {
                let record = content
                    .records
                    .iter()
                    .find(|r| r.grid_idx == row.grid_idx)
                    .expect("row from records");
                GridSummary {
                    grid_idx: row.grid_idx,
                    axis_values: record.axis_values.clone(),
                    slip_scale_m_per_s: finite(record.slip_scale),
                    jump_up_rad_per_s: finite(row.jump_up),
                    jump_down_rad_per_s: finite(row.jump_down),
                    hysteresis_rad_per_s: finite(row.hysteresis),
                    lower_exit_rad_per_s: finite(row.lower_exit),
                    simulated_whip_precession_rad_per_s: finite(row.whip_precession),
                    analytic_whirl_windows_rad_per_s: labelled_windows(
                        record,
                        &record.analytic_windows,
                        &record.analytic_window_case,
                        |w| *w,
                    ),
                    analytic_contact_stiffness_n_per_m: finite(record.analytic_contact_stiffness),
                    analytic_compliant_whirl_windows_rad_per_s: labelled_windows(
                        record,
                        &record.analytic_compliant_windows,
                        &record.analytic_compliant_window_case,
                        |w| [w[0], w[1]],
                    ),
                    analytic_whip_precession_rad_per_s: finite(record.analytic_whip),
                    steady_prediction: if record.steady.message.is_empty() {
                        "predicted".into()
                    } else {
                        record.steady.message.clone()
                    },
                    steady_method: record.steady.method.clone(),
                    largest_amplitude_step: if record.steady.method != rub_sweep::periodic::METHOD {
                        Vec::new()
                    } else {
                        amplitude_steps(
                            &content
                                .records
                                .iter()
                                .filter(|r| r.grid_idx == row.grid_idx)
                                .collect::<Vec<_>>(),
                        )
                    },
                    predicted_jump_up: predicted(&record.steady.jump_up),
                    predicted_jump_down: predicted(&record.steady.jump_down),
                    predicted_coexistence_rad_per_s: record.steady.coexistence.clone(),
                    predicted_convergence: convergence_summary(&record.steady.convergence),
                    steady_start_fallback_rad_per_s: content
                        .records
                        .iter()
                        .filter(|r| r.grid_idx == row.grid_idx)
                        .flat_map(|r| {
                            r.steady
                                .start_branch
                                .iter()
                                .zip(&r.spin)
                                .filter(|(branch, _)| branch.is_nan())
                                .map(|(_, spin)| (r.direction.clone(), *spin))
                        })
                        .collect(),
                    speeds: content
                        .records
                        .iter()
                        .filter(|r| r.grid_idx == row.grid_idx)
                        .flat_map(|r| {
                            (0..r.spin.len()).map(move |idx| SpeedSummary {
                                direction: r.direction.clone(),
                                spin_rad_per_s: r.spin[idx],
                                regime: rub_io::sweep::regime_from_code(r.regime[idx])
                                    .name()
                                    .to_string(),
                                contact_states: r
                                    .contacts
                                    .iter()
                                    .map(|c| {
                                        rub_io::sweep::contact_regime_from_code(c.regime[idx])
                                            .name()
                                            .to_string()
                                    })
                                    .collect(),
                                precession_rad_per_s: r
                                    .contacts
                                    .iter()
                                    .map(|c| c.precession[idx])
                                    .collect(),
                                penetration_to_clearance: r
                                    .contacts
                                    .iter()
                                    .map(|c| c.penetration_ratio[idx])
                                    .collect(),
                                rolling_fraction: r
                                    .contacts
                                    .iter()
                                    .map(|c| c.rolling_fraction[idx])
                                    .collect(),
                                precession_range_rad_per_s: r
                                    .contacts
                                    .iter()
                                    .map(|c| [c.precession_min[idx], c.precession_max[idx]])
                                    .collect(),
                                spin_torque_n_m: r.spin_torque[idx],
                                precession_locked: r.precession_locked[idx]
                                    .is_finite()
                                    .then_some(r.precession_locked[idx] == 1.0),
                                solver: r.solver[idx].clone(),
                                method_reason: r.method_reason[idx].clone(),
                                on_branch: branch_column(&r.steady.branch_check.branch, idx)
                                    .map(|b| b as usize),
                                branch_regime: r
                                    .steady
                                    .branch_check
                                    .regime
                                    .get(idx)
                                    .cloned()
                                    .unwrap_or_default(),
                                on_unstable_branch: branch_column(
                                    &r.steady.branch_check.unstable,
                                    idx,
                                )
                                .map(|u| u == 1.0),
                                growth_rate_per_s: branch_column(
                                    &r.steady.branch_check.growth_rate,
                                    idx,
                                ),
                                branch_distance: branch_column(
                                    &r.steady.branch_check.distance,
                                    idx,
                                ),
                                time_to_leave_s: branch_column(
                                    &r.steady.branch_check.time_to_leave,
                                    idx,
                                ),
                            })
                        })
                        .collect(),
                }
            })
            .collect(),
    }
}

/// `[sweep] record_window_s` of `case` (s; NaN without a sweep section).
fn record_window(case: &rub_config::Case) -> f64 {
    case.sweep
        .as_ref()
        .map_or(f64::NAN, |sweep| sweep.settings.record_window)
}

/// Draws every figure of a map beside the file; `record_window` (s) is the case's
/// `[sweep] record_window_s`, the cascade's resolution.
fn draw_figures(
    output: &Path,
    content: &MapContent,
    clearance: f64,
    record_window: f64,
    units: rub_io::figures::Units,
) -> anyhow::Result<Vec<String>> {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let rows = jump_rows(&content.records);
    let mut figures = Vec::new();
    let case = &content.provenance.case_name;
    for row in rows.iter().take(12) {
        let records: Vec<&SweepRecord> = content
            .records
            .iter()
            .filter(|r| r.grid_idx == row.grid_idx)
            .collect();
        let values: Vec<String> = records[0]
            .axis_values
            .iter()
            .zip(&content.header.axis_names)
            .map(|(v, n)| format!("{n} = {v}"))
            .collect();
        let suffix = if values.is_empty() {
            String::new()
        } else {
            format!(" ({})", values.join(", "))
        };
        let precession = output.with_file_name(format!("{stem}-precession-g{}.png", row.grid_idx));
        rub_io::sweep_figures::precession_png(
            &precession,
            &format!("Precession against speed: {case}{suffix}"),
            &records,
            Some(row),
            units,
        )?;
        figures.push(precession.display().to_string());
        let amplitude = output.with_file_name(format!("{stem}-amplitude-g{}.png", row.grid_idx));
        rub_io::sweep_figures::amplitude_torque_png(
            &amplitude,
            &format!("Amplitude and drag torque: {case}{suffix}"),
            &records,
            Some(row),
            clearance,
            units,
        )?;
        figures.push(amplitude.display().to_string());
    }
    if let Some(first) = rows.first() {
        for record in content
            .records
            .iter()
            .filter(|r| r.grid_idx == first.grid_idx)
        {
            let cascade = output.with_file_name(format!(
                "{stem}-cascade-g{}-{}.png",
                record.grid_idx, record.direction
            ));
            rub_io::sweep_figures::cascade_png(
                &cascade,
                &format!("Full-spectrum cascade, contact 1: {case}"),
                record,
                &content.header.spectrum_frequency,
                record_window,
                units,
            )?;
            figures.push(cascade.display().to_string());
        }
    }
    if !content.header.axis_names.is_empty() {
        let regimes = output.with_file_name(format!("{stem}-regimes.png"));
        rub_io::sweep_figures::regime_map_png(
            &regimes,
            &format!(
                "Regime over {} × speed: {case}",
                content.header.axis_names[0]
            ),
            &content.header,
            &content.records,
            units,
        )?;
        figures.push(regimes.display().to_string());
    }
    Ok(figures)
}

/// How [`execute`] runs a map, beyond the case and the output path.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Overwrite, figures, provenance command line.
    pub run: crate::RunOptions,
    /// Continue the map in the output file: run only its missing sweeps.
    pub resume: bool,
    /// With `resume`: run the sweeps recorded as failed again.
    pub retry_failed: bool,
    /// Worker threads (`None`: all cores). Results do not depend on it.
    pub threads: Option<usize>,
    /// The deterministic subset `i/N` of the jobs (job_id mod N = i).
    pub shard: Option<String>,
    /// Where the config came from (its path), cited by grid-point errors.
    pub origin: String,
}

/// How a map run by [`execute`] ended (errors apart).
#[derive(Debug)]
pub enum SweepEnd {
    /// Every job of the map (or shard) is in the file; figures drawn if asked for.
    Finished(Summary),
    /// `stop` was set: the running sweeps finished and were persisted, no new one
    /// started; the file is a valid map that `resume` continues.
    Stopped {
        /// Sweeps in the file.
        persisted: usize,
        /// Jobs of the map (or shard).
        jobs: usize,
    },
}

/// Runs the speed-sweep map of `case` into `output`, persisting it after every finished
/// sweep (so the file is always a valid, resumable map), then draws the figures and
/// returns the summary `rubsim sweep` prints. Setting `stop` starts no new sweep: the
/// running ones finish, are persisted, and the result is [`SweepEnd::Stopped`].
pub fn execute(
    case: &rub_config::Case,
    output: &Path,
    options: &SweepOptions,
    observer: &mut dyn SweepObserver,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<SweepEnd> {
    if case.transient.is_some() {
        return Err(InputError(format!(
            "{}: sweep.mode = \"transient\": a free-spin run-up and coast-down is run by `rubsim sweep` on the command line (rubsim::transient::execute); this entry point (and the Python package's sweep) runs stepped and ramped maps only",
            case.name
        ))
        .into());
    }
    let config = case.sweep.clone().ok_or_else(|| {
        InputError(format!(
            "{}: no [sweep] section (see docs/config.md)",
            case.name
        ))
    })?;
    if case.spin.is_some() {
        return Err(InputError(format!(
            "{}: sweep.mode = \"{}\": rubsim sweep steps a prescribed spin, but spin.mode = \"free\"; set [sweep] mode = \"transient\" for a run-up and coast-down (docs/config.md)",
            case.name,
            match config.settings.mode {
                rub_sweep::SweepMode::Stepped(_) => "stepped",
                rub_sweep::SweepMode::Ramp { .. } => "ramp",
            }
        ))
        .into());
    }
    let plan = map_plan(&config).map_err(|e| InputError(format!("sweep: {e}")))?;
    let builder = ConfigCaseBuilder::new(&case.source, config.slip_reference_spin);
    let origin = &options.origin;
    // Until a new map is written, a signal that abandons the run names no map to resume.
    let resume_hint = (!options.resume).then(|| {
        crate::signals::replace_resume_hint(if output.exists() {
            format!("no map was written ({} is untouched)", output.display())
        } else {
            "no map was written".into()
        })
    });
    // Planning builds every grid point's model: a signal stops it at the next point.
    let stoppable = |point: &rub_sweep::GridPoint| {
        if stop.load(std::sync::atomic::Ordering::SeqCst) {
            return Err(rub_sweep::SweepError::Case {
                grid_idx: point.grid_idx,
                message: "stopped by a signal".into(),
            });
        }
        rub_sweep::CaseBuilder::build(&builder, point)
    };
    let planned = plan.jobs(&stoppable);
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        let (signal, name) = crate::signals::received().unwrap_or((2, "SIGINT"));
        return Err(crate::signals::Interrupted {
            code: (128 + signal) as u8,
            message: format!(
                "{name} received: stopped while planning the map; no map was written{}",
                if output.exists() {
                    format!(" ({} is untouched)", output.display())
                } else {
                    String::new()
                }
            ),
        }
        .into());
    }
    let mut jobs = planned.map_err(|e| InputError(format!("{origin}: sweep: {e}")))?;
    let shard_label = match &options.shard {
        Some(text) => {
            let (index, count) = parse_shard(text)?;
            jobs = rub_sweep::shard(jobs, index, count)
                .map_err(|e| InputError(format!("sweep: {e}")))?;
            format!("{index}/{count}")
        }
        None => String::new(),
    };
    let threads = crate::thread_count(options.threads)?;
    if matches!(config.settings.start, rub_sweep::StartState::Rolling { .. }) {
        let (_, mismatch) = case.system.coupled().isotropic_average();
        if mismatch > 0.0 {
            observer.note(format!(
                "sweep.start = \"rolling\": the model is anisotropic, so each sweep starts \
                 from the rolling orbit of its isotropic average (x and y supports averaged, \
                 cross-coupled terms dropped), which differs from the model by {:.3} % \
                 (largest entry of K_x − K_y, C_x − C_y or the cross-coupled terms against \
                 the mean); the integration itself uses the anisotropic model",
                100.0 * mismatch
            ));
        }
    }
    for stale in rub_io::remove_stale_temporaries(output)? {
        observer.note(format!(
            "removed {} (temporary file of a process no longer running)",
            stale.display()
        ));
    }
    let provenance = options.run.provenance("sweep", case);
    let bins = config.settings.spectrum.bins;
    let max_frequency = config.settings.spectrum.max_frequency;
    let header = MapHeader {
        axis_names: plan.axes().iter().map(|a| a.name.clone()).collect(),
        axis_values: plan.axes().iter().map(|a| a.values.clone()).collect(),
        contact_names: case.contact_names(),
        n_jobs: plan.n_jobs(),
        n_grid_points: plan.n_grid_points(),
        spectrum_frequency: (0..bins)
            .map(|k| {
                if bins > 1 {
                    -max_frequency + 2.0 * max_frequency * k as f64 / (bins - 1) as f64
                } else {
                    0.0
                }
            })
            .collect(),
        shard: shard_label,
        model_digest: rub_config::digest::model_digest(case).digest,
    };
    let mut records = Vec::new();
    if output.exists() {
        if options.resume {
            let previous = read_map(output).map_err(|e| InputError(format!("--resume: {e}")))?;
            if previous.provenance.source_config != case.source {
                return Err(InputError(format!(
                    "--resume: {} was made from a different config; use --force to start again",
                    output.display()
                ))
                .into());
            }
            // A partial merge (`merge --allow-partial`) is the whole map with jobs
            // missing: resuming it without --shard runs them into it.
            let mut previous_header = previous.header.clone();
            if previous_header.shard == "partial merge" && header.shard.is_empty() {
                previous_header.shard = String::new();
            }
            // A map written before maps recorded a digest resumes as it was made (the
            // same config text, checked above).
            if previous_header.model_digest.is_empty() {
                previous_header.model_digest = header.model_digest.clone();
            }
            if previous_header != header {
                return Err(InputError(format!(
                    "--resume: {} holds a different plan (grid, contacts, spectrum or shard)",
                    output.display()
                ))
                .into());
            }
            records = previous.records;
            let failed: Vec<String> = records
                .iter()
                .filter(|r| r.failure.is_some())
                .map(|r| r.job_id.to_string())
                .collect();
            if !failed.is_empty() {
                if options.retry_failed {
                    observer.note(format!(
                        "--retry-failed: running the {} failed sweeps again (jobs {})",
                        failed.len(),
                        failed.join(", ")
                    ));
                } else {
                    observer.note(format!(
                        "keeping the {} failed sweeps as failed (jobs {}); pass \
                         --retry-failed to run them again",
                        failed.len(),
                        failed.join(", ")
                    ));
                }
            }
        } else if !options.run.force {
            return Err(InputError(format!(
                "{} exists; pass --force to overwrite it or --resume to continue it",
                output.display()
            ))
            .into());
        }
    }
    let completed: BTreeSet<usize> = records
        .iter()
        .filter(|r| !(options.retry_failed && r.failure.is_some()))
        .map(|r| r.job_id)
        .collect();
    let content = MapContent {
        provenance,
        header,
        records,
    };
    write_map(output, &content)?;
    if let Some(hint) = resume_hint {
        crate::signals::set_resume_hint(hint);
    }

    let pending = jobs
        .iter()
        .filter(|j| !completed.contains(&j.job_id))
        .count();
    let speeds_per_job = config
        .settings
        .up_speeds
        .len()
        .max(config.settings.down_speeds.len());
    let labels = jobs
        .iter()
        .map(|job| {
            let values: Vec<String> = job.point.values.iter().map(|v| format!("{v}")).collect();
            (
                job.job_id,
                format!(
                    "job {} {} [{}]",
                    job.job_id,
                    job.direction.name(),
                    values.join(", ")
                ),
            )
        })
        .collect();
    observer.start(MapStart {
        pending,
        speeds_per_job,
        threads,
        labels,
    });
    let mut sink = FileSink {
        appender: MapAppender::new(output)?,
        stop,
        persisted: content.records.len(),
        content,
        n_contacts: case.system.contacts().len(),
        slip_scales: jobs
            .iter()
            .map(|job| (job.job_id, job_slip_scale(&job.case)))
            .collect(),
        tolerances: jobs
            .iter()
            .map(|job| {
                let integrator = &job.case.integrator;
                (
                    job.job_id,
                    [integrator.relative_tolerance, integrator.absolute_tolerance],
                )
            })
            .collect(),
        error: None,
        observer,
    };
    rub_sweep::run_map_until(&jobs, threads, &completed, &mut sink, stop)
        .map_err(|e| InputError(format!("sweep: {e}")))?;
    if let Some(error) = sink.error.take() {
        return Err(error.context(format!(
            "persisting {} (no further sweep was started; the file keeps the last complete \
             map, {} sweeps)",
            output.display(),
            sink.persisted
        )));
    }
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        return Ok(SweepEnd::Stopped {
            persisted: sink.persisted,
            jobs: jobs.len(),
        });
    }
    let content = sink.content;
    let clearance = case.system.contacts()[0].clearance;
    // The map is complete: a signal now stops the figures at the next file boundary
    // (the handler waits for the figure being written) instead of letting them finish.
    crate::signals::set_resume_hint(format!(
        "the map {} is complete; its figures may not all be drawn",
        output.display()
    ));
    crate::signals::set_graceful(false);
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        return Ok(SweepEnd::Stopped {
            persisted: sink.persisted,
            jobs: jobs.len(),
        });
    }
    let figures = if options.run.figures {
        draw_figures(
            output,
            &content,
            clearance,
            record_window(case),
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?
    } else {
        Vec::new()
    };
    Ok(SweepEnd::Finished(summarise(&content, output, figures)))
}

/// How [`merge_execute`] merges, beyond the inputs and the output path.
#[derive(Debug, Clone)]
pub struct MergeOptions {
    /// Overwrite, figures, provenance command line.
    pub run: crate::RunOptions,
    /// Write the merge even when jobs of the map are missing from the inputs.
    pub allow_partial: bool,
}

/// Merges the shard files `inputs` of one config into `output` (and its figures), as
/// `rubsim merge` does; returns the summary it prints and its warnings.
pub fn merge_execute(
    inputs: &[PathBuf],
    output: &Path,
    options: &MergeOptions,
) -> anyhow::Result<(Summary, Vec<String>)> {
    if inputs.is_empty() {
        return Err(InputError("merge: give one or more shard files".into()).into());
    }
    let mut warnings = Vec::new();
    crate::check_output_file(output)?;
    if output.exists() && !options.run.force {
        return Err(InputError(format!(
            "{} exists; pass --force to overwrite it",
            output.display()
        ))
        .into());
    }
    if options.run.force {
        crate::check_replaceable(output)?;
    }
    if options.run.figures {
        crate::check_figures(output, crate::figure_patterns("merge"), options.run.force)?;
    }
    let mut merged: Option<MapContent> = None;
    // Input that brought each job, and the inputs whose jobs were all already there.
    let mut origin: std::collections::BTreeMap<usize, usize> = Default::default();
    let mut duplicated: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
    for (input_idx, input) in inputs.iter().enumerate() {
        let content = read_map(input).map_err(|e| InputError(format!("merge: {e}")))?;
        match merged.as_mut() {
            None => {
                for record in &content.records {
                    origin.insert(record.job_id, input_idx);
                }
                merged = Some(content);
            }
            Some(target) => {
                if content.provenance.source_config != target.provenance.source_config {
                    return Err(InputError(format!(
                        "merge: {} was made from a different config than {}",
                        input.display(),
                        inputs[0].display()
                    ))
                    .into());
                }
                let mut theirs = content.header.clone();
                theirs.shard = target.header.shard.clone();
                if theirs != target.header {
                    return Err(InputError(format!(
                        "merge: {} holds a different plan than {}",
                        input.display(),
                        inputs[0].display()
                    ))
                    .into());
                }
                for record in content.records {
                    match target.records.iter().find(|r| r.job_id == record.job_id) {
                        Some(existing) if !existing.same_numbers(&record) => {
                            return Err(InputError(format!(
                                "merge: job {} differs between {} and {}",
                                record.job_id,
                                inputs[origin[&record.job_id]].display(),
                                input.display()
                            ))
                            .into())
                        }
                        Some(_) => duplicated
                            .entry((origin[&record.job_id], input_idx))
                            .or_default()
                            .push(record.job_id),
                        None => {
                            origin.insert(record.job_id, input_idx);
                            target.records.push(record)
                        }
                    }
                }
            }
        }
    }
    for ((first, second), jobs) in &duplicated {
        let ids: Vec<String> = jobs.iter().map(|j| j.to_string()).collect();
        warnings.push(format!(
            "{} and {} both hold job{} {} (identical numbers; kept once)",
            inputs[*first].display(),
            inputs[*second].display(),
            if jobs.len() == 1 { "" } else { "s" },
            ids.join(", ")
        ));
    }
    let mut content = merged.expect("inputs checked non-empty");
    content.records.sort_by_key(|r| r.job_id);
    content.header.shard = String::new();
    let missing = rub_io::sweep::missing_jobs(&content.header, &content.records);
    if !missing.is_empty() {
        let ids: Vec<String> = missing.iter().map(|j| j.to_string()).collect();
        if !options.allow_partial {
            return Err(InputError(format!(
                "merge: {} of {} jobs of the map are in none of the inputs (jobs {}): a shard \
                 is missing or unfinished; pass --allow-partial to write a partial map",
                missing.len(),
                content.header.n_jobs,
                ids.join(", ")
            ))
            .into());
        }
        warnings.push(format!(
            "--allow-partial: {} of {} jobs missing (jobs {}); they \
             are 0 in sweep/job_done and marked missing in the table",
            missing.len(),
            content.header.n_jobs,
            ids.join(", ")
        ));
        content.header.shard = "partial merge".into();
    }
    content.provenance.command_line = options.run.command_line.clone();
    write_map(output, &content)?;
    let figures = if !options.run.figures {
        Vec::new()
    } else {
        let case = rub_config::parse_case(&content.provenance.source_config)
            .map_err(|e| InputError(format!("merge: embedded config: {e}")))?;
        draw_figures(
            output,
            &content,
            case.system.contacts()[0].clearance,
            record_window(&case),
            rub_io::figures::Units::from_nondimensional(case.nondimensional),
        )?
    };
    Ok((summarise(&content, output, figures), warnings))
}
