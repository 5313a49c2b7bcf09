//! Every integration test of `rub-analytic` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-analytic --test rub_analytic MODULE::` runs one file's tests.

mod common;
mod compliant_and_maps;
mod single_contact;
mod two_bushing;
