//! Every integration test of `rub-ode` in one test binary, one module per file: the
//! integrators on systems with exact or independently computed solutions, and the
//! recovery of a failed run. `cargo test -p rub-ode --test rub_ode MODULE::` runs one
//! file's tests.

mod automatic;
mod common;
mod radau;
mod recovery;
mod stiff_problems;
