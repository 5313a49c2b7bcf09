//! The transient sweep on disk (`rubsim sweep` with `[sweep] mode = "transient"`): group
//! `/transient` with the run-up and the coast-down, each a regime track (one row per
//! window: spin, state, per-contact means, the columns of a sweep job), its changes of
//! state with their spins and uncertainties, and its energy balance; the jump speeds read
//! from them, the analytic whirl windows (rigid and compliant, as in a sweep job) and the
//! jumps of a stepped sweep when one was given. Layout in `docs/output.md`.

use rub_dynamics::TrackTransition;

use crate::h5::{
    write_columns, write_dataset_attr, write_root_group, write_scalars, write_string_attr,
    write_strings, write_vector, AtomicFile,
};
use crate::sweep::{regime_code, write_analytic, write_contact_columns, JumpRow, SweepRecord};
use crate::IoError;

/// The meaning of `transitions/kind_code`, written as the attribute `kind_codes` of that
/// dataset (and of its group `transitions`, where older files have it).
pub const TRANSITION_KIND_CODES: &str = "0 jump-up (rising, leaves whirl), 1 jump-down \
    (falling, re-enters whirl), 2 enters whirl rising, 3 leaves whirl falling, 4 other";

/// One transient (run-up or coast-down).
pub struct TransientRun<'a> {
    /// Group name: `run_up` or `coast_down`.
    pub name: &'static str,
    /// Per-window columns (`spin` and `mean_spin` are the window's mean spin).
    pub record: &'a SweepRecord,
    /// Window start and end times (s).
    pub window_start: Vec<f64>,
    /// Window end times (s).
    pub window_end: Vec<f64>,
    /// Changes of label between windows.
    pub transitions: &'a [TrackTransition],
    /// The kind of each transition in the language of jumps (`continuous`, a departure's
    /// kind, or `none`; `rub_sweep::departure`), one per transition.
    pub transition_jump_kinds: Vec<String>,
    /// Departures from the steady branches (`rub_sweep::departure`).
    pub departures: &'a [rub_sweep::Departure],
    /// Per window: the steady branch the state is on (empty when none were traced).
    pub branch_checks: &'a [Option<rub_sweep::BranchCheck>],
    /// Scalars `(name, value, unit)`: speeds, duration, work counts, energy balance.
    pub scalars: Vec<(&'static str, f64, &'static str)>,
}

/// A stepped sweep's jumps shown beside the transient's.
pub struct SteppedJumps {
    /// The map file it was read from, as given.
    pub file: String,
    /// Its case name.
    pub case_name: String,
    /// Its jump row.
    pub row: JumpRow,
}

/// Everything `/transient` holds.
pub struct TransientOutput<'a> {
    /// Contact names, in order.
    pub contact_names: Vec<String>,
    /// Window of the regime track (s).
    pub window: f64,
    /// The transients run.
    pub runs: Vec<TransientRun<'a>>,
    /// Headline results `(name, value, unit)`: jump speeds and their uncertainties (NaN
    /// when not crossed).
    pub jumps: Vec<(&'static str, f64, &'static str)>,
    /// A stepped sweep's jumps, when one was given.
    pub stepped: Option<SteppedJumps>,
}

fn kind_code(kind: rub_dynamics::TransitionKind) -> f64 {
    use rub_dynamics::TransitionKind as K;
    match kind {
        K::JumpUp => 0.0,
        K::JumpDown => 1.0,
        K::EntersWhirlRising => 2.0,
        K::LeavesWhirlFalling => 3.0,
        K::Other => 4.0,
    }
}

/// Writes `/transient` into an open output file.
pub fn write_transient(file: &AtomicFile, output: &TransientOutput<'_>) -> Result<(), IoError> {
    write_root_group(file, "transient", |root| {
        write_string_attr(root, "regime_codes", crate::sweep::REGIME_CODES)?;
        write_strings(root, "contact_names", &output.contact_names)?;
        write_vector(root, "window", &[output.window], "s")?;
        write_scalars(root, &output.jumps)?;
        if let Some(first) = output.runs.first() {
            write_analytic(root, first.record)?;
        }
        for run in &output.runs {
            write_run(&root.create_group(run.name)?, run)?;
        }
        let Some(stepped) = &output.stepped else {
            return Ok(());
        };
        let group = root.create_group("stepped")?;
        write_string_attr(&group, "file", &stepped.file)?;
        write_string_attr(&group, "case_name", &stepped.case_name)?;
        let row = &stepped.row;
        write_scalars(
            &group,
            &[
                ("grid_idx", row.grid_idx as f64, "1"),
                ("jump_up", row.jump_up, "rad/s"),
                ("jump_down", row.jump_down, "rad/s"),
                ("hysteresis", row.hysteresis, "rad/s"),
                ("lower_exit", row.lower_exit, "rad/s"),
                ("up_entry", row.up_entry, "rad/s"),
            ],
        )
    })
}

/// One run (`run_up` or `coast_down`): its windows, transitions, steady-branch checks
/// and departures.
fn write_run(group: &hdf5::Group, run: &TransientRun<'_>) -> hdf5::Result<()> {
    let record = run.record;
    write_string_attr(group, "direction", &record.direction)?;
    write_columns(
        group,
        &[
            ("window_start", &run.window_start, "s"),
            ("window_end", &run.window_end, "s"),
            ("mean_spin", &record.mean_spin, "rad/s"),
            ("regime", &record.regime, "1"),
            ("phase_second_to_first", &record.phase, "rad"),
            ("spin_torque", &record.spin_torque, "N m"),
            ("precession_locked", &record.precession_locked, "1"),
        ],
    )?;
    write_contact_columns(group, record)?;
    write_scalars(group, &run.scalars)?;
    write_transitions(&group.create_group("transitions")?, run)?;
    // Per window: the steady branch the state is on (the stepped sweep's columns).
    if !run.branch_checks.is_empty() {
        crate::sweep_steady::BranchCheckColumns::from_checks(run.branch_checks).write(group)?;
    }
    write_departures(&group.create_group("departures")?, run.departures)
}

/// A run's changes of state between windows, `/transient/<run>/transitions`.
fn write_transitions(transitions: &hdf5::Group, run: &TransientRun<'_>) -> hdf5::Result<()> {
    // Also on the group, where older files have it, so their readers keep working.
    write_string_attr(transitions, "kind_codes", TRANSITION_KIND_CODES)?;
    let column = |f: &dyn Fn(&TrackTransition) -> f64| -> Vec<f64> {
        run.transitions.iter().map(f).collect()
    };
    write_columns(
        transitions,
        &[
            ("time", &column(&|t| t.time), "s"),
            ("spin", &column(&|t| t.spin), "rad/s"),
            (
                "spin_uncertainty",
                &column(&|t| t.spin_uncertainty),
                "rad/s",
            ),
            ("from_regime", &column(&|t| regime_code(t.from)), "1"),
            ("to_regime", &column(&|t| regime_code(t.to)), "1"),
            ("kind_code", &column(&|t| kind_code(t.kind)), "1"),
            ("window_idx", &column(&|t| t.window_idx as f64), "1"),
        ],
    )?;
    write_dataset_attr(
        transitions,
        "kind_code",
        "kind_codes",
        TRANSITION_KIND_CODES,
    )?;
    let kinds: Vec<String> = run
        .transitions
        .iter()
        .map(|t| t.kind.name().to_string())
        .collect();
    write_strings(transitions, "kind", &kinds)?;
    write_strings(transitions, "jump_kind", &run.transition_jump_kinds)
}

/// A run's departures from the steady branches, `/transient/<run>/departures`.
fn write_departures(departures: &hdf5::Group, list: &[rub_sweep::Departure]) -> hdf5::Result<()> {
    let column =
        |f: &dyn Fn(&rub_sweep::Departure) -> f64| -> Vec<f64> { list.iter().map(f).collect() };
    let next_branch = column(&|d| d.next_branch.map_or(f64::NAN, |b| b as f64));
    write_columns(
        departures,
        &[
            ("time", &column(&|d| d.time), "s"),
            ("spin", &column(&|d| d.spin), "rad/s"),
            (
                "spin_uncertainty",
                &column(&|d| d.spin_uncertainty),
                "rad/s",
            ),
            ("branch", &column(&|d| d.branch as f64), "1"),
            ("growth_rate", &column(&|d| d.last.growth_rate), "1/s"),
            ("distance", &column(&|d| d.last.distance), "1"),
            ("predicted_time", &column(&|d| d.predicted_time), "s"),
            ("windows_on_branch", &column(&|d| d.windows_on as f64), "1"),
            ("last_window_idx", &column(&|d| d.last_window as f64), "1"),
            ("next_branch", &next_branch, "1"),
        ],
    )?;
    let regimes: Vec<String> = list.iter().map(|d| d.regime.name().to_string()).collect();
    write_strings(departures, "branch_regime", &regimes)?;
    let regimes_on: Vec<String> = (list.iter())
        .map(|d| {
            d.regimes_on
                .iter()
                .map(|r| r.name())
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    write_strings(departures, "branch_regimes_on", &regimes_on)?;
    let kinds: Vec<String> = list.iter().map(|d| d.kind.clone()).collect();
    write_strings(departures, "kind", &kinds)
}
