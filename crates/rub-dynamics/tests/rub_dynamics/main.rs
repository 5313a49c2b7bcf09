//! Every integration test of `rub-dynamics` in one test binary, one module per file:
//! one link instead of one per file, and the files' tests share one pool of threads.
//! `cargo test -p rub-dynamics --test rub_dynamics MODULE::` runs one file's tests.

#[path = "../common/mod.rs"]
mod common;

mod banded_beam;
mod black_case_a;
mod contact_law;
mod convergence;
mod equations_of_motion;
mod error_norm;
mod fft;
mod free_spin;
mod free_spin_coulomb;
mod friction_oscillator;
mod generalized_alpha;
mod modulated_whip;
mod regimes;
mod stick_slip;
mod two_bushing_rotor;
