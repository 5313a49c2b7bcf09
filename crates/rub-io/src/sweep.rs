//! Sweep maps on disk: the record of each finished sweep, the map file (written whole
//! by [`write_map`], then each finished sweep appended by [`MapAppender`] with a spare
//! generation renamed into place, so a `kill -9` at any moment leaves a valid file
//! holding every completed sweep), reading it back for `--resume` and `rubsim merge`.
//! Layout in `docs/output.md`.

use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use rub_dynamics::{ContactRegime, Regime};
use rub_sweep::{AnalyticOutcome, Direction, SweepResult};

use crate::h5::{
    write_matrix, write_root_group, write_scalars, write_string_attr, write_strings, write_vector,
    AtomicFile, Provenance,
};
use crate::IoError;

/// The meaning of the stored codes, written as the `/sweep` attribute `regime_codes`.
pub const REGIME_CODES: &str = "system regime: 0 no contact, 1 intermittent rub, 2 whirl, \
    3 whip, 4 single-contact whirl, 5 mixed, 6 modulated whip; contact regime: 0 open, 1 intermittent, \
    2 rolling, 3 slipping forward, 4 slipping backward";

/// System regime code stored in files: 0 no contact, 1 intermittent rub, 2 whirl, 3 whip,
/// 4 single-contact whirl, 5 mixed, 6 modulated whip (a whip; files without code 6 called it 3). Codes 0–3 mean what they meant in files written
/// before the states 4 and 5 existed, so those files read unchanged.
pub fn regime_code(regime: Regime) -> f64 {
    match regime {
        Regime::NoContact => 0.0,
        Regime::IntermittentRub => 1.0,
        Regime::Whirl => 2.0,
        Regime::Whip => 3.0,
        Regime::SingleContactWhirl => 4.0,
        Regime::Mixed => 5.0,
        Regime::ModulatedWhip => 6.0,
    }
}

/// Inverse of [`regime_code`].
pub fn regime_from_code(code: f64) -> Regime {
    match code as i64 {
        2 => Regime::Whirl,
        3 => Regime::Whip,
        4 => Regime::SingleContactWhirl,
        5 => Regime::Mixed,
        6 => Regime::ModulatedWhip,
        1 => Regime::IntermittentRub,
        _ => Regime::NoContact,
    }
}

/// Contact regime code stored in files: 0 open, 1 intermittent, 2 rolling, 3 slipping
/// forward, 4 slipping backward. Files written before the direction of slip was stored
/// have 3 for any slip (then "whip"); they read as slipping forward.
pub fn contact_regime_code(regime: ContactRegime) -> f64 {
    match regime {
        ContactRegime::Open => 0.0,
        ContactRegime::Intermittent => 1.0,
        ContactRegime::Rolling => 2.0,
        ContactRegime::SlippingForward => 3.0,
        ContactRegime::SlippingBackward => 4.0,
    }
}

/// Inverse of [`contact_regime_code`].
pub fn contact_regime_from_code(code: f64) -> ContactRegime {
    match code as i64 {
        2 => ContactRegime::Rolling,
        3 => ContactRegime::SlippingForward,
        4 => ContactRegime::SlippingBackward,
        1 => ContactRegime::Intermittent,
        _ => ContactRegime::Open,
    }
}

/// Per-speed columns of one contact.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactColumns {
    /// Mean precession `Im(ḋ/d)` (rad/s).
    pub precession: Vec<f64>,
    /// Slip ratio `mean(v)/(ΩR)`.
    pub slip_ratio: Vec<f64>,
    /// Mean `|d|` (m).
    pub amplitude: Vec<f64>,
    /// Fraction of the window in contact.
    pub contact_fraction: Vec<f64>,
    /// Mean normal force (N).
    pub normal_force: Vec<f64>,
    /// Mean friction force (N).
    pub friction_force: Vec<f64>,
    /// Mean drag torque `R|F_t|` (N·m).
    pub drag_torque: Vec<f64>,
    /// `ρ = −ω|d|/(ΩR)`.
    pub rolling_ratio: Vec<f64>,
    /// Regime code of the contact ([`contact_regime_code`]).
    pub regime: Vec<f64>,
    /// Mean signed spin torque `sgn(Ω) R F_t` (N·m), positive = drives the spin (NaN in
    /// files written before it was stored).
    pub spin_torque: Vec<f64>,
    /// Mean friction utilisation `|F_t|/(μ_max N)` (bristle `|z|`) (NaN in older files).
    pub friction_utilisation: Vec<f64>,
    /// Mean `δ/C = |d|/C − 1` (NaN in older files).
    pub penetration_ratio: Vec<f64>,
    /// Share of the samples in contact that roll (physics.md §4; NaN in older files).
    pub rolling_fraction: Vec<f64>,
    /// Smallest and largest instantaneous precession over the window (rad/s; NaN in
    /// older files): the range of a modulated whip.
    pub precession_min: Vec<f64>,
    /// See `precession_min`.
    pub precession_max: Vec<f64>,
}

impl ContactColumns {
    /// Columns every file has.
    fn columns(&self) -> [(&'static str, &Vec<f64>, &'static str); 9] {
        [
            ("precession", &self.precession, "rad/s"),
            ("slip_ratio", &self.slip_ratio, "1"),
            ("amplitude", &self.amplitude, "m"),
            ("contact_fraction", &self.contact_fraction, "1"),
            ("normal_force", &self.normal_force, "N"),
            ("friction_force", &self.friction_force, "N"),
            ("drag_torque", &self.drag_torque, "N m"),
            ("rolling_ratio", &self.rolling_ratio, "1"),
            ("regime", &self.regime, "1"),
        ]
    }

    /// Columns added with the signed torque and the cone-based states; read as NaN from
    /// files that lack them.
    fn added_columns(&self) -> [(&'static str, &Vec<f64>, &'static str); 6] {
        [
            ("spin_torque", &self.spin_torque, "N m"),
            ("friction_utilisation", &self.friction_utilisation, "1"),
            ("penetration_ratio", &self.penetration_ratio, "1"),
            ("rolling_fraction", &self.rolling_fraction, "1"),
            ("precession_min", &self.precession_min, "rad/s"),
            ("precession_max", &self.precession_max, "rad/s"),
        ]
    }
}

/// One finished sweep as stored: everything the outputs are computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRecord {
    /// Job id (`grid_idx · n_directions + direction index`).
    pub job_id: usize,
    /// Grid point.
    pub grid_idx: usize,
    /// `"up"` or `"down"`.
    pub direction: String,
    /// The grid point's axis values, in axis order.
    pub axis_values: Vec<f64>,
    /// Listed speed (rad/s).
    pub spin: Vec<f64>,
    /// Mean spin over the record window (rad/s).
    pub mean_spin: Vec<f64>,
    /// Settle time used (s).
    pub settle_time: Vec<f64>,
    /// 1 if stationarity was reached, else 0.
    pub stationary: Vec<f64>,
    /// System regime code.
    pub regime: Vec<f64>,
    /// Phase of `d₂/d₁` (rad; NaN with one contact).
    pub phase: Vec<f64>,
    /// Total mean spin torque (N·m), positive = drives the spin (NaN in older files).
    pub spin_torque: Vec<f64>,
    /// 1 if the contacts that touch share one precession, 0 if not, NaN with fewer than
    /// two touching (and in older files).
    pub precession_locked: Vec<f64>,
    /// Integrator steps per speed.
    pub steps: Vec<f64>,
    /// RHS calls per speed.
    pub rhs_calls: Vec<f64>,
    /// The integrator that ran the record window, per speed ("dopri5", "rodas4", "bdf";
    /// empty in older files).
    pub solver: Vec<String>,
    /// `method = "automatic"`: its choice and the numbers that decided it, per speed (empty
    /// for an explicitly requested method and in older files).
    pub method_reason: Vec<String>,
    /// Per contact.
    pub contacts: Vec<ContactColumns>,
    /// `n_speed × bins` full-spectrum magnitudes of `d` at contact 1 (m).
    pub spectrum: Vec<f64>,
    /// Spectrum bins per speed.
    pub spectrum_bins: usize,
    /// Spin (rad/s) and message of a failed integration.
    pub failure: Option<(f64, String)>,
    /// Analytic (rigid contact) whirl windows `[spin_min, spin_max]` of every whirl case
    /// (single contact; in phase, out of phase), in case order.
    pub analytic_windows: Vec<[f64; 2]>,
    /// Index into `analytic_cases` of each window.
    pub analytic_window_case: Vec<f64>,
    /// Labels of the analytic whirl cases.
    pub analytic_cases: Vec<String>,
    /// Whip root bounding each case's lowest whirl band above (rad/s; NaN if none).
    pub analytic_case_whip: Vec<f64>,
    /// Analytic whip frequency `W_1` bounding the whirl band above (rad/s; NaN if none).
    pub analytic_whip: f64,
    /// Analytic pinned precessions (rad/s).
    pub analytic_pinned: Vec<f64>,
    /// Analytic `R/C` (NaN if unequal).
    pub analytic_radius_to_clearance: f64,
    /// Linear contact stiffness `k_c` (N/m) of the compliant analytic windows (NaN when
    /// the simulation's contact law is not linear with one stiffness, and in older files).
    pub analytic_contact_stiffness: f64,
    /// Compliant-contact whirl windows `[spin_min, spin_max, W_min, W_max]` (rad/s) for
    /// `analytic_contact_stiffness`, every case, in case order.
    pub analytic_compliant_windows: Vec<[f64; 4]>,
    /// Index into `analytic_cases` of each compliant window.
    pub analytic_compliant_window_case: Vec<f64>,
    /// Why the analytic comparison failed ("" if it did not).
    pub analytic_message: String,
    /// The steady-branch prediction (and steady starts), subgroup `steady`.
    pub steady: crate::sweep_steady::SteadyColumns,
    /// Friction regularisation speed `v_ε` of the sweep's contact law, resolved once for
    /// its case (m/s, physics.md §3; NaN: none, or an older file). Dataset `slip_scale`.
    pub slip_scale: f64,
    /// Relative tolerance the job's integrations ran at (`relative_tolerance`, or resolved
    /// from `accuracy`; NaN in older files). Dataset `relative_tolerance`.
    pub relative_tolerance: f64,
    /// Absolute tolerance of the displacements (m; NaN in older files). Dataset
    /// `absolute_tolerance`.
    pub absolute_tolerance: f64,
}

impl SweepRecord {
    /// Every per-speed column, the system's and each contact's, as long as `spin`:
    /// what the readers of a map index by speed (a damaged file is refused, not a panic).
    fn check_lengths(&self) -> Result<(), String> {
        let n_speeds = self.spin.len();
        let system = [
            ("mean_spin", &self.mean_spin),
            ("settle_time", &self.settle_time),
            ("stationary", &self.stationary),
            ("regime", &self.regime),
            ("phase_second_to_first", &self.phase),
            ("spin_torque", &self.spin_torque),
            ("precession_locked", &self.precession_locked),
            ("steps", &self.steps),
            ("rhs_calls", &self.rhs_calls),
        ];
        let contacts = self.contacts.iter().enumerate().flat_map(|(idx, contact)| {
            contact
                .columns()
                .into_iter()
                .chain(contact.added_columns())
                .map(move |(name, values, _)| (format!("contact_{idx}/{name}"), values))
        });
        for (name, values) in system
            .into_iter()
            .map(|(name, values)| (name.to_string(), values))
            .chain(contacts)
        {
            if values.len() != n_speeds {
                return Err(format!(
                    "{name} has {} values for {n_speeds} speeds",
                    values.len()
                ));
            }
        }
        for (name, values) in [
            ("solver", &self.solver),
            ("method_reason", &self.method_reason),
        ] {
            if values.len() != n_speeds {
                return Err(format!(
                    "{name} has {} values for {n_speeds} speeds",
                    values.len()
                ));
            }
        }
        if self.spectrum.len() != n_speeds * self.spectrum_bins {
            return Err(format!(
                "spectrum has {} values for {n_speeds} speeds × {} bins",
                self.spectrum.len(),
                self.spectrum_bins
            ));
        }
        Ok(())
    }

    /// The record of a finished sweep.
    pub fn from_result(result: &SweepResult, n_contacts: usize) -> Self {
        let speeds = &result.speeds;
        let column =
            |f: &dyn Fn(&rub_sweep::SpeedResult) -> f64| speeds.iter().map(f).collect::<Vec<f64>>();
        let contacts = (0..n_contacts)
            .map(|idx| {
                let c = |f: &dyn Fn(&rub_dynamics::ContactAnalysis) -> f64| {
                    speeds
                        .iter()
                        .map(|s| f(&s.contacts[idx]))
                        .collect::<Vec<f64>>()
                };
                ContactColumns {
                    precession: c(&|a| a.mean_precession),
                    slip_ratio: c(&|a| a.slip_ratio),
                    amplitude: c(&|a| a.displacement.mean),
                    contact_fraction: c(&|a| a.contact_fraction),
                    normal_force: c(&|a| a.normal_force.mean),
                    friction_force: c(&|a| a.friction_force.mean),
                    drag_torque: c(&|a| a.drag_torque.mean),
                    rolling_ratio: c(&|a| a.rolling_ratio),
                    regime: c(&|a| contact_regime_code(a.regime)),
                    spin_torque: c(&|a| a.spin_torque.mean),
                    friction_utilisation: c(&|a| a.friction_utilisation),
                    penetration_ratio: c(&|a| a.penetration_ratio),
                    rolling_fraction: c(&|a| a.rolling_fraction),
                    precession_min: c(&|a| a.precession.min),
                    precession_max: c(&|a| a.precession.max),
                }
            })
            .collect();
        let spectrum_bins = speeds.first().map(|s| s.spectrum.len()).unwrap_or(0);
        let mut windows = Vec::new();
        let mut window_case = Vec::new();
        let mut cases = Vec::new();
        let mut case_whip = Vec::new();
        let mut compliant_windows = Vec::new();
        let mut compliant_window_case = Vec::new();
        let mut contact_stiffness = f64::NAN;
        let (whip, pinned, ratio, message) = match &result.analytic {
            AnalyticOutcome::Computed(comparison) => {
                if let Some(compliant) = &comparison.compliant {
                    contact_stiffness = compliant.contact_stiffness;
                    for (case_idx, case) in compliant.whirl.iter().enumerate() {
                        for window in &case.windows {
                            compliant_windows.push([
                                window.min_spin,
                                window.max_spin,
                                window.min_backward_precession,
                                window.max_backward_precession,
                            ]);
                            compliant_window_case.push(case_idx as f64);
                        }
                    }
                }
                for (case_idx, case) in comparison.whirl.iter().enumerate() {
                    cases.push(case.label.clone());
                    case_whip.push(case.upper_whip_backward_precession.unwrap_or(f64::NAN));
                    for window in &case.windows {
                        windows.push([window.min_spin, window.max_spin]);
                        window_case.push(case_idx as f64);
                    }
                }
                (
                    comparison.whip_backward_precession.unwrap_or(f64::NAN),
                    comparison.pinned_precessions.clone(),
                    comparison.radius_to_clearance.unwrap_or(f64::NAN),
                    String::new(),
                )
            }
            AnalyticOutcome::Failed { message } => {
                (f64::NAN, Vec::new(), f64::NAN, message.clone())
            }
        };
        Self {
            job_id: result.job_id,
            grid_idx: result.grid_idx,
            direction: result.direction.name().to_string(),
            axis_values: result.point.values.clone(),
            spin: column(&|s| s.spin),
            mean_spin: column(&|s| s.mean_spin),
            settle_time: column(&|s| s.settle_time),
            stationary: column(&|s| if s.stationary { 1.0 } else { 0.0 }),
            regime: column(&|s| regime_code(s.regime)),
            phase: column(&|s| s.phase_second_to_first.unwrap_or(f64::NAN)),
            spin_torque: column(&|s| s.spin_torque),
            precession_locked: column(&|s| match s.precession_locked {
                Some(true) => 1.0,
                Some(false) => 0.0,
                None => f64::NAN,
            }),
            steps: column(&|s| s.stats.steps as f64),
            rhs_calls: column(&|s| s.stats.rhs_calls as f64),
            solver: speeds.iter().map(|s| s.solver.name().to_string()).collect(),
            method_reason: speeds
                .iter()
                .map(|s| s.method_reason.clone().unwrap_or_default())
                .collect(),
            contacts,
            spectrum: speeds
                .iter()
                .flat_map(|s| s.spectrum.iter().copied())
                .collect(),
            spectrum_bins,
            failure: result.failure.as_ref().map(|f| (f.spin, f.message.clone())),
            analytic_windows: windows,
            analytic_window_case: window_case,
            analytic_cases: cases,
            analytic_case_whip: case_whip,
            analytic_whip: whip,
            analytic_pinned: pinned,
            analytic_radius_to_clearance: ratio,
            analytic_contact_stiffness: contact_stiffness,
            analytic_compliant_windows: compliant_windows,
            analytic_compliant_window_case: compliant_window_case,
            analytic_message: message,
            steady: crate::sweep_steady::SteadyColumns::from_result(result),
            slip_scale: f64::NAN,
            relative_tolerance: f64::NAN,
            absolute_tolerance: f64::NAN,
        }
    }

    /// Bit-for-bit equality of every stored number (`==` would call two NaN phases
    /// different). `f64`'s `Debug` form is its shortest round-trip representation, so
    /// equal text means equal values, NaN included.
    pub fn same_numbers(&self, other: &Self) -> bool {
        format!("{self:?}") == format!("{other:?}")
    }

    /// The sweep direction.
    pub fn direction(&self) -> Direction {
        if self.direction == "down" {
            Direction::Down
        } else {
            Direction::Up
        }
    }

    /// Regimes in sweep order.
    pub fn regimes(&self) -> Vec<Regime> {
        self.regime.iter().map(|c| regime_from_code(*c)).collect()
    }

    fn scalar_columns(&self) -> [(&'static str, &Vec<f64>, &'static str); 10] {
        [
            ("spin", &self.spin, "rad/s"),
            ("mean_spin", &self.mean_spin, "rad/s"),
            ("settle_time", &self.settle_time, "s"),
            ("stationary", &self.stationary, "1"),
            ("regime", &self.regime, "1"),
            ("phase_second_to_first", &self.phase, "rad"),
            ("steps", &self.steps, "1"),
            ("rhs_calls", &self.rhs_calls, "1"),
            ("spin_torque", &self.spin_torque, "N m"),
            ("precession_locked", &self.precession_locked, "1"),
        ]
    }
}

/// The plan facts stored with a map, checked on resume and merge.
#[derive(Debug, Clone, PartialEq)]
pub struct MapHeader {
    /// Grid axis names (config key paths).
    pub axis_names: Vec<String>,
    /// Grid axis values.
    pub axis_values: Vec<Vec<f64>>,
    /// Contact names.
    pub contact_names: Vec<String>,
    /// Number of jobs in the whole (unsharded) map.
    pub n_jobs: usize,
    /// Number of grid points.
    pub n_grid_points: usize,
    /// Frequencies of the stored spectrum bins (rad/s).
    pub spectrum_frequency: Vec<f64>,
    /// `i/N` of a shard, or "" for a whole map.
    pub shard: String,
    /// The model digest of the map's case (`rub_config::digest`, grid keys at their
    /// config values), the `model_digest` attribute of `/sweep`; "" for a map written
    /// before maps recorded one.
    pub model_digest: String,
}

/// A map file's content.
#[derive(Debug, Clone, PartialEq)]
pub struct MapContent {
    /// Provenance of the run that wrote it.
    pub provenance: Provenance,
    /// Plan facts.
    pub header: MapHeader,
    /// Finished sweeps, by job id.
    pub records: Vec<SweepRecord>,
}

/// Jump-up/jump-down summary of one grid point (spins in rad/s, NaN when absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpRow {
    /// Grid point.
    pub grid_idx: usize,
    /// Jump-up (rising, leaving whirl): midpoint of the last-whirl and first-other speeds.
    pub jump_up: f64,
    /// Jump-down (falling, entering whirl).
    pub jump_down: f64,
    /// `jump_up − jump_down`.
    pub hysteresis: f64,
    /// Falling, leaving whirl at the lower edge.
    pub lower_exit: f64,
    /// Rising, entering whirl.
    pub up_entry: f64,
    /// `|ω|` at contact 1 at the first whip speed at or after the jump-up (rad/s).
    pub whip_precession: f64,
}

/// Jump rows of every grid point present in `records`.
pub fn jump_rows(records: &[SweepRecord]) -> Vec<JumpRow> {
    let mut grid: Vec<usize> = records.iter().map(|r| r.grid_idx).collect();
    grid.sort_unstable();
    grid.dedup();
    grid.into_iter()
        .map(|grid_idx| jump_row(records, grid_idx))
        .collect()
}

/// The jump row of grid point `grid_idx` from its sweeps in `records` (all NaN when
/// there are none).
fn jump_row(records: &[SweepRecord], grid_idx: usize) -> JumpRow {
    let find = |direction: &str| {
        records
            .iter()
            .find(|r| r.grid_idx == grid_idx && r.direction == direction)
    };
    let crossings = |record: &SweepRecord| {
        rub_sweep::crossings(record.direction(), &record.spin, &record.regimes())
    };
    let up = find("up");
    let report = rub_sweep::jump_report_from_crossings(
        grid_idx,
        up.map(crossings),
        find("down").map(crossings),
    );
    let midpoint = |location: Option<rub_sweep::JumpLocation>| {
        location.map(|l| l.midpoint).unwrap_or(f64::NAN)
    };
    // The whip the jump goes into: the first whip speed at or after the jump-up
    // (the up sweep's first whip speed when there is no jump-up).
    let whip_precession = up
        .and_then(|record| {
            let from = report.jump_up.map(|j| j.speed_idx).unwrap_or(0);
            (from..record.regime.len())
                .find(|&idx| record.regime[idx] == 3.0 || record.regime[idx] == 6.0)
                .map(|idx| record.contacts[0].precession[idx].abs())
        })
        .unwrap_or(f64::NAN);
    JumpRow {
        grid_idx,
        jump_up: midpoint(report.jump_up),
        jump_down: midpoint(report.jump_down),
        hysteresis: report.hysteresis.unwrap_or(f64::NAN),
        lower_exit: midpoint(report.down_exit),
        up_entry: midpoint(report.up_entry),
        whip_precession,
    }
}

/// Jobs the file should hold but does not, in job-id order: of the whole map, or of
/// its shard when `header.shard` is `i/N` (jobs with `job_id mod N = i`). A finished
/// map has none; an interrupted sweep or a partial merge lists what is left.
pub fn missing_jobs(header: &MapHeader, records: &[SweepRecord]) -> Vec<usize> {
    let shard = header.shard.split_once('/').and_then(|(i, n)| {
        let index: usize = i.trim().parse().ok()?;
        let count: usize = n.trim().parse().ok()?;
        (count > 0).then_some((index, count))
    });
    (0..header.n_jobs)
        .filter(|job| shard.is_none_or(|(index, count)| job % count == index))
        .filter(|job| !records.iter().any(|r| r.job_id == *job))
        .collect()
}

/// Writes the whole map file atomically (temporary name, then rename).
///
/// Every group and dataset is closed before the rename (they live in
/// [`write_map_objects`]), so nothing is written to the file under its final name.
/// The header's sizes, which the file's datasets are allocated from, are checked first
/// against the map's rules and rubsim's limits ([`check_plan_sizes`]), and so is every
/// record's job and grid point ([`check_record`]): a header out of them is refused with
/// [`IoError::Refused`] before anything is allocated or created.
pub fn write_map(path: &Path, content: &MapContent) -> Result<(), IoError> {
    let refused = |what: String| IoError::Refused {
        path: path.display().to_string(),
        what,
    };
    check_plan_sizes(&content.header, content.records.len()).map_err(refused)?;
    for record in &content.records {
        check_record(&content.header, record).map_err(refused)?;
    }
    let file = AtomicFile::create(path, true)?;
    file.write_provenance(&content.provenance)?;
    write_map_objects(&file, content)?;
    file.finish()?;
    Ok(())
}

/// Appends finished sweeps to a map file written by [`write_map`], in O(size of the new
/// sweep) I/O per sweep instead of rewriting the whole map.
///
/// The file under the final name is never written to. Beside it lives a spare
/// generation, `.<name>.partial-<pid>`: the map as it was one append ago (a hard link
/// to the previous final file). [`MapAppender::append`] writes the sweeps the spare
/// lacks (the previous append's and the new one) into it in place (one group each, the
/// `job_done` entry and the grid point's `jumps` row), closes and fsyncs it, keeps a
/// hard link to the current final file (`.<name>.partial-<pid>.spare`), renames the
/// spare onto the final name, fsyncs the directory, and the link becomes the next spare.
/// So every generation under the final name is a complete file, made exactly as
/// [`write_map`] makes it (the map guarantees of docs/sweep.md hold: a kill or a full disk during an
/// append leaves the previous generation; a failure removes the spare). Where hard
/// links are refused, the next append starts from a byte copy of the final file.
///
/// The spares are removed when the appender is dropped, by
/// [`crate::quiesce_writes`] (a signal), or by the next
/// [`crate::remove_stale_temporaries`] after a `kill -9`.
pub struct MapAppender {
    target: PathBuf,
    /// The spare generation (renamed onto `target` by the next append).
    spare: PathBuf,
    /// The link kept to the final file while the spare replaces it.
    previous: PathBuf,
    /// Jobs whose sweeps the spare lacks; `None` when there is no spare.
    spare_lacks: Option<Vec<usize>>,
}

impl MapAppender {
    /// An appender for the complete map at `target` (written by [`write_map`]).
    pub fn new(target: &Path) -> Result<Self, IoError> {
        let spare = crate::h5::temporary_beside(target, "")?;
        let mut previous = spare.clone().into_os_string();
        previous.push(".spare");
        let appender = Self {
            target: target.to_path_buf(),
            spare,
            previous: PathBuf::from(previous),
            spare_lacks: None,
        };
        crate::h5::register_spare(&appender.spare);
        crate::h5::register_spare(&appender.previous);
        Ok(appender)
    }

    /// Puts `content` (the map with the new sweep `job_id` among its records) under the
    /// final name, writing only the sweeps the spare lacks. On failure the final file
    /// is the previous generation, untouched, and no spare is left.
    pub fn append(&mut self, content: &MapContent, job_id: usize) -> Result<(), IoError> {
        let _lock = crate::h5::write_lock();
        let result = self.append_locked(content, job_id);
        if result.is_err() {
            self.spare_lacks = None;
            let _ = std::fs::remove_file(&self.spare);
            let _ = std::fs::remove_file(&self.previous);
        }
        result
    }

    fn append_locked(&mut self, content: &MapContent, job_id: usize) -> Result<(), IoError> {
        let mut jobs = match self.spare_lacks.take() {
            Some(lacks) => lacks,
            None => {
                std::fs::copy(&self.target, &self.spare)
                    .map_err(|e| crate::h5::os_error(&self.spare, "copy", e))?;
                Vec::new()
            }
        };
        jobs.push(job_id);
        jobs.sort_unstable();
        jobs.dedup();
        let file = match open_map_rw(&self.spare) {
            Ok(file) => file,
            Err(_) => {
                // A reader still holds the spare (the generation it opened two appends
                // ago: HDF5's file lock refuses a writer), or it is damaged: start a new
                // spare from a copy of the final file, leaving the reader's untouched.
                let _ = std::fs::remove_file(&self.spare);
                std::fs::copy(&self.target, &self.spare)
                    .map_err(|e| crate::h5::os_error(&self.spare, "copy", e))?;
                jobs = vec![job_id];
                open_map_rw(&self.spare)?
            }
        };
        append_records(file, &self.spare, content, &jobs)?;
        crate::seal::seal(&self.spare)?;
        let _ = std::fs::remove_file(&self.previous);
        let linked = std::fs::hard_link(&self.target, &self.previous).is_ok();
        crate::h5::sync_and_rename(&self.spare, &self.target)?;
        if linked && std::fs::rename(&self.previous, &self.spare).is_ok() {
            // The previous final file: every sweep but the one just added (or the old
            // version of it, for a retried failure).
            self.spare_lacks = Some(vec![job_id]);
        } else {
            let _ = std::fs::remove_file(&self.previous);
        }
        Ok(())
    }
}

impl Drop for MapAppender {
    fn drop(&mut self) {
        let _lock = crate::h5::write_lock();
        for path in [&self.spare, &self.previous] {
            let _ = std::fs::remove_file(path);
            crate::h5::unregister_spare(path);
        }
    }
}

/// Opens a map file for writing in place (closing it fails if an object is left open).
fn open_map_rw(path: &Path) -> Result<hdf5::File, IoError> {
    hdf5::File::with_options()
        .with_fapl(|fapl| fapl.fclose_degree(hdf5::file::FileCloseDegree::Semi))
        .open_rw(path)
        .map_err(crate::h5::map_error(path))
}

/// Writes the sweeps `job_ids` of `content` into the open map `file` (at `path`) in
/// place (a sweep already there is replaced: a retried failure), sets their `job_done`
/// entries, rewrites their grid points' `jumps` rows and closes the file.
fn append_records(
    file: hdf5::File,
    path: &Path,
    content: &MapContent,
    job_ids: &[usize],
) -> Result<(), IoError> {
    let map = crate::h5::map_error(path);
    {
        let root = file.group("sweep").map_err(&map)?;
        let jobs = root.group("jobs").map_err(&map)?;
        let job_done = root.dataset("job_done").map_err(&map)?;
        let jumps = root.group("jumps").map_err(&map)?;
        let mut grid_points = Vec::new();
        for &job_id in job_ids {
            let record = content
                .records
                .iter()
                .find(|r| r.job_id == job_id)
                .ok_or_else(|| IoError::Hdf5 {
                    path: path.display().to_string(),
                    message: format!("job {job_id} is not among the map's records"),
                })?;
            let name = format!("job_{job_id:05}");
            if jobs.link_exists(&name) {
                jobs.unlink(&name).map_err(&map)?;
            }
            write_record(&jobs, record).map_err(&map)?;
            job_done
                .write_slice(&[1.0], job_id..job_id + 1)
                .map_err(&map)?;
            grid_points.push(record.grid_idx);
        }
        grid_points.sort_unstable();
        grid_points.dedup();
        for grid_idx in grid_points {
            let row = jump_row(&content.records, grid_idx);
            for (name, pick) in JUMP_COLUMNS {
                jumps
                    .dataset(name)
                    .and_then(|d| d.write_slice(&[pick(&row)], grid_idx..grid_idx + 1))
                    .map_err(&map)?;
            }
        }
    }
    file.close().map_err(&map)
}

fn write_map_objects(file: &AtomicFile, content: &MapContent) -> Result<(), IoError> {
    write_root_group(file, "sweep", |root| {
        let header = &content.header;
        write_strings(root, "axis_names", &header.axis_names)?;
        write_strings(root, "contact_names", &header.contact_names)?;
        write_string_attr(root, "shard", &header.shard)?;
        write_string_attr(root, "regime_codes", REGIME_CODES)?;
        write_string_attr(root, "model_digest", &header.model_digest)?;
        write_vector(root, "n_jobs", &[header.n_jobs as f64], "1")?;
        write_vector(root, "n_grid_points", &[header.n_grid_points as f64], "1")?;
        write_vector(
            root,
            "spectrum_frequency",
            &header.spectrum_frequency,
            "rad/s",
        )?;
        let mut job_done = vec![0.0; header.n_jobs];
        for record in &content.records {
            if let Some(done) = job_done.get_mut(record.job_id) {
                *done = 1.0;
            }
        }
        write_vector(root, "job_done", &job_done, "1")?;
        let axes = root.create_group("axes")?;
        for (idx, values) in header.axis_values.iter().enumerate() {
            write_vector(&axes, &format!("axis_{idx}"), values, "as named")?;
        }
        let jobs = root.create_group("jobs")?;
        for record in &content.records {
            write_record(&jobs, record)?;
        }
        // One row per grid point, NaN where neither of its sweeps is in the file, so an
        // append rewrites one row in place ([`MapAppender`]).
        let rows: Vec<JumpRow> = (0..header.n_grid_points)
            .map(|grid_idx| jump_row(&content.records, grid_idx))
            .collect();
        let jumps = root.create_group("jumps")?;
        for (name, pick) in JUMP_COLUMNS {
            let unit = if name == "grid_idx" { "1" } else { "rad/s" };
            write_vector(
                &jumps,
                name,
                &rows.iter().map(pick).collect::<Vec<_>>(),
                unit,
            )?;
        }
        Ok(())
    })
}

/// A column of `/sweep/jumps`: its name and how a row gives its value.
type JumpColumn = (&'static str, fn(&JumpRow) -> f64);

/// The columns of `/sweep/jumps`.
const JUMP_COLUMNS: [JumpColumn; 7] = [
    ("grid_idx", |r| r.grid_idx as f64),
    ("jump_up", |r| r.jump_up),
    ("jump_down", |r| r.jump_down),
    ("hysteresis", |r| r.hysteresis),
    ("lower_exit", |r| r.lower_exit),
    ("up_entry", |r| r.up_entry),
    ("whip_precession", |r| r.whip_precession),
];

/// Writes one sweep's group `job_<id>` into `/sweep/jobs`.
fn write_record(jobs: &hdf5::Group, record: &SweepRecord) -> hdf5::Result<()> {
    let group = jobs.create_group(&format!("job_{:05}", record.job_id))?;
    write_string_attr(&group, "direction", &record.direction)?;
    write_vector(&group, "job_id", &[record.job_id as f64], "1")?;
    write_vector(&group, "grid_idx", &[record.grid_idx as f64], "1")?;
    write_vector(&group, "axis_values", &record.axis_values, "as named")?;
    for (name, values, unit) in record.scalar_columns() {
        write_vector(&group, name, values, unit)?;
    }
    write_strings(&group, "solver", &record.solver)?;
    write_strings(&group, "method_reason", &record.method_reason)?;
    write_contact_columns(&group, record)?;
    write_matrix(
        &group,
        "spectrum",
        record.spin.len(),
        record.spectrum_bins,
        &record.spectrum,
        "m",
    )?;
    let failure_spin = record.failure.as_ref().map(|f| f.0).unwrap_or(f64::NAN);
    write_vector(&group, "failure_spin", &[failure_spin], "rad/s")?;
    write_string_attr(
        &group,
        "failure",
        record.failure.as_ref().map(|f| f.1.as_str()).unwrap_or(""),
    )?;
    write_analytic(&group, record)?;
    record.steady.write(&group)?;
    Ok(())
}

/// The per-contact columns of `record`, one group `contact_<j>` each, into `group`.
pub(crate) fn write_contact_columns(group: &hdf5::Group, record: &SweepRecord) -> hdf5::Result<()> {
    for (idx, contact) in record.contacts.iter().enumerate() {
        let sub = group.create_group(&format!("contact_{idx}"))?;
        for (name, values, unit) in contact.columns().into_iter().chain(contact.added_columns()) {
            write_vector(&sub, name, values, unit)?;
        }
    }
    Ok(())
}

/// The analytic comparison of `record` (`analytic_*` datasets and the `analytic_failure`
/// attribute) into `group`.
pub(crate) fn write_analytic(group: &hdf5::Group, record: &SweepRecord) -> hdf5::Result<()> {
    let windows: Vec<f64> = record.analytic_windows.iter().flatten().copied().collect();
    let n_windows = record.analytic_windows.len();
    write_matrix(
        group,
        "analytic_whirl_windows",
        n_windows,
        2,
        &windows,
        "rad/s",
    )?;
    let window_case = &record.analytic_window_case;
    write_vector(group, "analytic_whirl_window_case", window_case, "1")?;
    write_strings(group, "analytic_whirl_cases", &record.analytic_cases)?;
    let case_whip = &record.analytic_case_whip;
    write_vector(group, "analytic_case_whip_precession", case_whip, "rad/s")?;
    write_vector(
        group,
        "analytic_whip_precession",
        &[record.analytic_whip],
        "rad/s",
    )?;
    write_vector(
        group,
        "analytic_pinned_precession",
        &record.analytic_pinned,
        "rad/s",
    )?;
    write_scalars(
        group,
        &[
            (
                "analytic_radius_to_clearance",
                record.analytic_radius_to_clearance,
                "1",
            ),
            (
                "analytic_contact_stiffness",
                record.analytic_contact_stiffness,
                "N/m",
            ),
            ("slip_scale", record.slip_scale, "m/s"),
            ("relative_tolerance", record.relative_tolerance, "1"),
            ("absolute_tolerance", record.absolute_tolerance, "m"),
        ],
    )?;
    let compliant = &record.analytic_compliant_windows;
    let flat: Vec<f64> = compliant.iter().flatten().copied().collect();
    let name = "analytic_compliant_whirl_windows";
    write_matrix(group, name, compliant.len(), 4, &flat, "rad/s")?;
    let compliant_case = &record.analytic_compliant_window_case;
    write_vector(
        group,
        "analytic_compliant_whirl_window_case",
        compliant_case,
        "1",
    )?;
    write_string_attr(group, "analytic_failure", &record.analytic_message)
}

/// The scalar string attribute `name` of `location`.
pub(crate) fn read_string_attr(location: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    let value: VarLenUnicode = location.attr(name)?.read_scalar()?;
    Ok(value.as_str().to_string())
}

/// The 1-D string dataset `name` of `group` ([`MAX_DATASET_VALUES`] at most).
pub(crate) fn read_strings(group: &hdf5::Group, name: &str) -> hdf5::Result<Vec<String>> {
    let values: Vec<VarLenUnicode> = bounded(group.dataset(name)?, name)?.read_raw()?;
    Ok(values.iter().map(|v| v.as_str().to_string()).collect())
}

/// The float dataset `name` of `group`, row-major ([`MAX_DATASET_VALUES`] at most).
pub(crate) fn read_vector(group: &hdf5::Group, name: &str) -> hdf5::Result<Vec<f64>> {
    bounded(group.dataset(name)?, name)?.read_raw()
}

/// The first value of the float dataset `name` of `group`, NaN when it is empty.
pub(crate) fn read_scalar(group: &hdf5::Group, name: &str) -> hdf5::Result<f64> {
    Ok(read_vector(group, name)?
        .first()
        .copied()
        .unwrap_or(f64::NAN))
}

/// Refuses columns of a table `group_path` whose row counts differ from the key column's:
/// `key` is (its name, its rows), `columns` the (name, rows) of the others.
pub(crate) fn check_rows(
    group_path: &str,
    (key, n): (&str, usize),
    columns: &[(&str, usize)],
) -> hdf5::Result<()> {
    match columns.iter().find(|(_, len)| *len != n) {
        Some((name, len)) => Err(hdf5::Error::from(format!(
            "dataset {group_path}/{name} holds {len} rows, {key} {n}"
        ))),
        None => Ok(()),
    }
}

/// Most values of one dataset read from a map (1 GiB of f64), checked before the read
/// allocates (a crafted file may declare any size).
pub const MAX_DATASET_VALUES: usize = 1 << 27;

/// The dataset, if it holds at most [`MAX_DATASET_VALUES`] values.
fn bounded(dataset: hdf5::Dataset, name: &str) -> hdf5::Result<hdf5::Dataset> {
    let size = dataset.size();
    if size > MAX_DATASET_VALUES {
        return Err(hdf5::Error::from(format!(
            "dataset {name} declares {size} values, more than the {MAX_DATASET_VALUES} a map \
             may hold"
        )));
    }
    Ok(dataset)
}

/// The map's plan sizes against its own rules and rubsim's limits, before any sweep
/// is read: at least one contact (and at most [`MAX_MAP_CONTACTS`]), axes within
/// [`rub_sweep::MAX_AXES`], `n_grid_points` the product of the axis lengths and within
/// [`rub_sweep::MAX_GRID_POINTS`], `n_jobs` one or two sweeps per grid point, the
/// spectrum within [`rub_sweep::MAX_SPECTRUM_BINS`] and no more sweep groups than jobs.
fn check_header(header: &MapHeader, job_groups: usize) -> Result<(), String> {
    let contacts = header.contact_names.len();
    if contacts == 0 || contacts > MAX_MAP_CONTACTS {
        return Err(format!(
            "sweep/contact_names holds {contacts} names; a map has 1 to {MAX_MAP_CONTACTS} \
             contacts"
        ));
    }
    check_plan_sizes(header, job_groups)
}

/// The sizes that a map's datasets are allocated from (axes, grid points, jobs,
/// spectrum bins, sweep groups) against the map's own rules and rubsim's limits: the
/// part of [`check_header`] that [`write_map`] also applies before it allocates.
fn check_plan_sizes(header: &MapHeader, job_groups: usize) -> Result<(), String> {
    if header.axis_names.len() != header.axis_values.len()
        || header.axis_names.len() > rub_sweep::MAX_AXES
    {
        return Err(format!(
            "{} axis names and {} axes (at most {})",
            header.axis_names.len(),
            header.axis_values.len(),
            rub_sweep::MAX_AXES
        ));
    }
    let product = header
        .axis_values
        .iter()
        .try_fold(1usize, |product, axis| product.checked_mul(axis.len()))
        .filter(|&p| p <= rub_sweep::MAX_GRID_POINTS);
    if product != Some(header.n_grid_points) {
        return Err(format!(
            "sweep/n_grid_points is {}, but the axes' lengths {:?} give {} (at most {} grid \
             points)",
            header.n_grid_points,
            header.axis_values.iter().map(Vec::len).collect::<Vec<_>>(),
            product.map_or("too many".to_string(), |p| p.to_string()),
            rub_sweep::MAX_GRID_POINTS
        ));
    }
    if header.n_jobs != header.n_grid_points && header.n_jobs != 2 * header.n_grid_points {
        return Err(format!(
            "sweep/n_jobs is {}, not one or two sweeps per grid point ({} grid points)",
            header.n_jobs, header.n_grid_points
        ));
    }
    if header.spectrum_frequency.len() > rub_sweep::MAX_SPECTRUM_BINS {
        return Err(format!(
            "sweep/spectrum_frequency holds {} bins (at most {})",
            header.spectrum_frequency.len(),
            rub_sweep::MAX_SPECTRUM_BINS
        ));
    }
    if job_groups > header.n_jobs {
        return Err(format!(
            "sweep/jobs holds {job_groups} sweeps, more than the map's {} jobs",
            header.n_jobs
        ));
    }
    Ok(())
}

/// Most contacts a map may name.
pub const MAX_MAP_CONTACTS: usize = 64;

/// A sweep's ids and speed count against its map's header.
fn check_record(header: &MapHeader, record: &SweepRecord) -> Result<(), String> {
    if record.job_id >= header.n_jobs || record.grid_idx >= header.n_grid_points {
        return Err(format!(
            "job {} of grid point {} is outside the map ({} jobs, {} grid points)",
            record.job_id, record.grid_idx, header.n_jobs, header.n_grid_points
        ));
    }
    let directions = header.n_jobs / header.n_grid_points.max(1);
    if record.job_id / directions.max(1) != record.grid_idx {
        return Err(format!(
            "job {} is not a sweep of grid point {}",
            record.job_id, record.grid_idx
        ));
    }
    if record.spin.len() > rub_sweep::MAX_SPEEDS {
        return Err(format!(
            "job {} holds {} speeds (at most {})",
            record.job_id,
            record.spin.len(),
            rub_sweep::MAX_SPEEDS
        ));
    }
    Ok(())
}

/// A column added after files were first written: NaN of length `len` when absent.
fn read_added(group: &hdf5::Group, name: &str, len: usize) -> hdf5::Result<Vec<f64>> {
    if group.link_exists(name) {
        read_vector(group, name)
    } else {
        Ok(vec![f64::NAN; len])
    }
}

/// A string column added after files were first written: `len` empty strings when absent.
fn read_added_strings(group: &hdf5::Group, name: &str, len: usize) -> hdf5::Result<Vec<String>> {
    if group.link_exists(name) {
        read_strings(group, name)
    } else {
        Ok(vec![String::new(); len])
    }
}

/// The one value of a scalar dataset; an error (not a panic) when a damaged or
/// foreign file holds none.
fn scalar(values: Vec<f64>, name: &str) -> hdf5::Result<f64> {
    values
        .first()
        .copied()
        .ok_or_else(|| hdf5::Error::from(format!("dataset {name} is empty (not a rubsim map?)")))
}

/// Consecutive groups of `N` values (window edges); an error when the length is not a
/// multiple of `N`.
fn groups_of<const N: usize>(values: Vec<f64>, name: &str) -> hdf5::Result<Vec<[f64; N]>> {
    if values.len() % N != 0 {
        return Err(hdf5::Error::from(format!(
            "dataset {name} holds {} values, not a multiple of {N} (not a rubsim map?)",
            values.len()
        )));
    }
    Ok(values
        .chunks_exact(N)
        .map(|w| std::array::from_fn(|i| w[i]))
        .collect())
}

/// Reads a map file written by [`write_map`].
pub fn read_map(path: &Path) -> Result<MapContent, IoError> {
    let map = crate::h5::map_error(path);
    crate::seal::verify(path)?;
    let damaged = |what: String| IoError::Damaged {
        path: path.display().to_string(),
        what,
    };
    let file = hdf5::File::open(path).map_err(&map)?;
    let provenance = read_provenance(&file).map_err(&map)?;
    let root = file.group("sweep").map_err(&map)?;
    let header = read_header(&root).map_err(&map)?;
    let jobs = root.group("jobs").map_err(&map)?;
    let mut names = jobs.member_names().map_err(&map)?;
    names.sort();
    check_header(&header, names.len()).map_err(damaged)?;
    let mut seen = std::collections::BTreeSet::new();
    let mut records = Vec::with_capacity(names.len());
    for name in names {
        let group = jobs.group(&name).map_err(&map)?;
        let record = read_record(&group, header.contact_names.len()).map_err(&map)?;
        check_record(&header, &record).map_err(damaged)?;
        if !seen.insert(record.job_id) {
            return Err(damaged(format!("job {} appears twice", record.job_id)));
        }
        record.check_lengths().map_err(|message| IoError::Hdf5 {
            path: path.display().to_string(),
            message: format!("/sweep/jobs/{name}: {message} (not a complete rubsim map?)"),
        })?;
        records.push(record);
    }
    Ok(MapContent {
        provenance,
        header,
        records,
    })
}

/// The provenance attributes of the root group.
fn read_provenance(file: &hdf5::File) -> hdf5::Result<Provenance> {
    Ok(Provenance {
        version: read_string_attr(file, "rubsim_version")?,
        command_line: read_string_attr(file, "command_line")?,
        command: read_string_attr(file, "command")?,
        case_name: read_string_attr(file, "case_name")?,
        resolved_config: read_string_attr(file, "resolved_config_toml")?,
        source_config: read_string_attr(file, "source_config_toml")?,
    })
}

/// The map's plan: grid axes, sizes, spectrum bins, shard and model digest (`/sweep`).
fn read_header(root: &hdf5::Group) -> hdf5::Result<MapHeader> {
    let axis_names = read_strings(root, "axis_names")?;
    let axes = root.group("axes")?;
    let axis_values = (0..axis_names.len())
        .map(|idx| read_vector(&axes, &format!("axis_{idx}")))
        .collect::<hdf5::Result<Vec<_>>>()?;
    let contact_names = read_strings(root, "contact_names")?;
    let n_jobs = scalar(read_vector(root, "n_jobs")?, "n_jobs")? as usize;
    let n_grid_points = scalar(read_vector(root, "n_grid_points")?, "n_grid_points")? as usize;
    let spectrum_frequency = read_vector(root, "spectrum_frequency")?;
    let shard = read_string_attr(root, "shard")?;
    let has_digest = root.attr_names()?.iter().any(|n| n == "model_digest");
    Ok(MapHeader {
        axis_names,
        axis_values,
        n_jobs,
        n_grid_points,
        spectrum_frequency,
        shard,
        contact_names,
        model_digest: if has_digest {
            read_string_attr(root, "model_digest")?
        } else {
            String::new()
        },
    })
}

/// One contact's columns of a sweep (`contact_<j>`); columns added since the first maps
/// are NaN when absent.
fn read_contact(sub: &hdf5::Group) -> hdf5::Result<ContactColumns> {
    let c = |name: &str| read_vector(sub, name);
    let n_speeds = read_vector(sub, "regime")?.len();
    let added = |name: &str| read_added(sub, name, n_speeds);
    Ok(ContactColumns {
        precession: c("precession")?,
        slip_ratio: c("slip_ratio")?,
        amplitude: c("amplitude")?,
        contact_fraction: c("contact_fraction")?,
        normal_force: c("normal_force")?,
        friction_force: c("friction_force")?,
        drag_torque: c("drag_torque")?,
        rolling_ratio: c("rolling_ratio")?,
        regime: c("regime")?,
        spin_torque: added("spin_torque")?,
        friction_utilisation: added("friction_utilisation")?,
        penetration_ratio: added("penetration_ratio")?,
        rolling_fraction: added("rolling_fraction")?,
        precession_min: added("precession_min")?,
        precession_max: added("precession_max")?,
    })
}

/// One sweep's group `job_<id>` as written by [`write_record`].
fn read_record(group: &hdf5::Group, n_contacts: usize) -> hdf5::Result<SweepRecord> {
    let column = |name: &str| read_vector(group, name);
    let value = |name: &str| scalar(column(name)?, name);
    let added_value = |name: &str| scalar(read_added(group, name, 1)?, name);
    let contacts = (0..n_contacts)
        .map(|idx| read_contact(&group.group(&format!("contact_{idx}"))?))
        .collect::<hdf5::Result<Vec<_>>>()?;
    let spectrum_dataset = group.dataset("spectrum")?;
    let spectrum_bins = spectrum_dataset.shape().get(1).copied().unwrap_or(0);
    let failure_message = read_string_attr(group, "failure")?;
    let failure_spin = value("failure_spin")?;
    let windows = column("analytic_whirl_windows")?;
    let n_speeds = column("spin")?.len();
    Ok(SweepRecord {
        job_id: value("job_id")? as usize,
        grid_idx: value("grid_idx")? as usize,
        direction: read_string_attr(group, "direction")?,
        axis_values: column("axis_values")?,
        spin: column("spin")?,
        mean_spin: column("mean_spin")?,
        settle_time: column("settle_time")?,
        stationary: column("stationary")?,
        regime: column("regime")?,
        phase: column("phase_second_to_first")?,
        spin_torque: read_added(group, "spin_torque", n_speeds)?,
        precession_locked: read_added(group, "precession_locked", n_speeds)?,
        steps: column("steps")?,
        rhs_calls: column("rhs_calls")?,
        solver: read_added_strings(group, "solver", n_speeds)?,
        method_reason: read_added_strings(group, "method_reason", n_speeds)?,
        contacts,
        spectrum: spectrum_dataset.read_raw()?,
        spectrum_bins,
        failure: (!failure_message.is_empty()).then_some((failure_spin, failure_message)),
        analytic_windows: groups_of::<2>(windows, "analytic_whirl_windows")?,
        analytic_window_case: column("analytic_whirl_window_case")?,
        analytic_cases: read_strings(group, "analytic_whirl_cases")?,
        analytic_case_whip: column("analytic_case_whip_precession")?,
        analytic_whip: value("analytic_whip_precession")?,
        analytic_pinned: column("analytic_pinned_precession")?,
        analytic_radius_to_clearance: value("analytic_radius_to_clearance")?,
        analytic_contact_stiffness: added_value("analytic_contact_stiffness")?,
        slip_scale: added_value("slip_scale")?,
        relative_tolerance: added_value("relative_tolerance")?,
        absolute_tolerance: added_value("absolute_tolerance")?,
        analytic_compliant_windows: groups_of::<4>(
            read_added(group, "analytic_compliant_whirl_windows", 0)?,
            "analytic_compliant_whirl_windows",
        )?,
        analytic_compliant_window_case: read_added(
            group,
            "analytic_compliant_whirl_window_case",
            0,
        )?,
        analytic_message: read_string_attr(group, "analytic_failure")?,
        steady: crate::sweep_steady::SteadyColumns::read(group)?,
    })
}
