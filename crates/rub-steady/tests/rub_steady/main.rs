//! Every integration test of `rub-steady` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-steady --test rub_steady MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod cone_edge;
mod coulomb;
mod folds;
mod overhung_mixed;
mod parameter;
mod periodic;
mod periodic_auto;
mod phase_eigenvalue;
mod range_edge;
mod relative;
mod rigid;
mod search_end;
mod steady;
mod switching;
