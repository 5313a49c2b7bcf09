//! Every cross-crate test (`tests/`, package `rubsim-tests`) in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rubsim-tests --test rubsim_tests MODULE::` runs one file's tests.

mod analytic_flex;
mod architecture;
mod configs;
mod physics_refs;
mod reduction;
mod ross_import;
mod study_page;
