//! Every integration test of `rub-io` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-io --test rub_io MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod crafted_maps;
mod figures;
mod h5_structure;
mod map_append;
mod map_append_io;
