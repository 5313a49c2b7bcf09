//! Config errors found only once the model is built: each exits
//! 2 with the key path, the value and the rule, before any integration, and writes nothing.

use crate::common;

use common::black_case_a;

/// `common::refused` in this file's scratch group.
fn refused(name: &str, command: &str, config: &str, expected: &str) {
    common::refused("cfgerr", name, command, config, expected);
}

/// The pinned/free modes of case A are at 1 rad/s and above: a cut-off of 1e-3 rad/s
/// keeps nothing. Before: exit 1 (`modes`) or a message without the key (`simulate`).
#[test]
fn a_reduction_cut_off_below_every_mode_is_a_config_error() {
    let config = black_case_a().replace(
        "modes_per_direction = 2",
        "modes_per_direction = 2\nreduction_cutoff_rad_per_s = 1e-3",
    );
    assert_ne!(config, black_case_a());
    refused(
        "cutoff-modes",
        "modes",
        &config,
        "modes.reduction_cutoff_rad_per_s = 1e-3: is below every mode of the model (the lowest is 1 rad/s)",
    );
    let config = black_case_a().replace(
        "sample_interval_s = 0.05",
        "sample_interval_s = 0.05\nreduction_cutoff_rad_per_s = 1e-3",
    );
    assert_ne!(config, black_case_a());
    refused(
        "cutoff-simulate",
        "simulate",
        &config,
        "simulate.reduction_cutoff_rad_per_s = 1e-3: is below every mode of the model",
    );
}

/// A record window of 0.5 s at 0.05 s holds 11 samples. Before: `sweep: record_window =
/// 0.5 s holds 11 samples ...` without the key.
#[test]
fn a_sweep_record_window_with_too_few_samples_names_its_key() {
    let config = black_case_a().replace("record_window_s = 50.0", "record_window_s = 0.5");
    assert_ne!(config, black_case_a());
    refused(
        "record-window",
        "sweep",
        &config,
        "sweep.record_window_s = 0.5: holds 11 samples at sample_interval_s = 0.05 s; at least 16 are needed",
    );
}

/// Before: `sweep: grid point 2: contacts[0].friction_coefficient = -0.1: must be >= 0`,
/// with neither the file nor the grid axis.
#[test]
fn a_bad_grid_value_cites_the_file_and_the_grid_axis() {
    let config = black_case_a().replace(
        "\"contacts[*].friction_coefficient\" = [0.2, 0.3, 0.4]",
        "\"contacts[*].friction_coefficient\" = [0.2, 0.3, -0.1]",
    );
    assert_ne!(config, black_case_a());
    refused(
        "grid",
        "sweep",
        &config,
        "case.toml: sweep: grid point 2: sweep.grid.\"contacts[*].friction_coefficient\"[2] = -0.1: contacts[0].friction_coefficient = -0.1: must be >= 0",
    );
}
