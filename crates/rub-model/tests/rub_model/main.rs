//! Every integration test of `rub-model` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-model --test rub_model MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod band;
mod campbell;
mod closed_forms;
mod lu;
