//! Every integration test of `rub-sweep` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-sweep --test rub_sweep MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod autonomous_sweep;
mod bad_input;
mod black_case_a;
mod map;
mod periodic_start;
mod start_and_ramp;
mod steady_start;
mod unbalance_angle;
