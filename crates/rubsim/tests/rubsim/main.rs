//! Every integration test of `rubsim` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rubsim --test rubsim MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod accuracy;
mod bounded_input;
mod branch_check;
mod branches_autonomous;
mod branches_param;
mod branches_periodic;
mod cli;
mod config_errors;
mod coulomb;
mod damaged_maps;
mod engine_recovery;
mod engine_values;
mod exact_limit_labels;
mod faults;
mod figure_faults;
mod figure_layouts;
mod flexible_bdf;
mod foreign_map;
mod free_spin;
mod fuzz;
mod golden;
mod import_ross;
mod modulated_whip;
mod one_model;
mod planning;
mod readme_commands;
mod ross_rub;
mod simulate_progress;
mod start_imperfection;
mod steady_prediction;
mod sweep;
mod sweep_convergence;
mod transient_departure;
mod transient_sweep;
