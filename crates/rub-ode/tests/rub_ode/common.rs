//! Set-ups shared by the test modules: the two-mode mechanical system of `automatic.rs`
//! and `radau.rs`, and a sink that keeps nothing.

use rub_ode::StepSink;

/// `ẏ` of two decoupled oscillators `q̈_i + 2ζ_iω_i q̇_i + ω_i² q_i = 0` in the state
/// `(q₁, q₂, q̇₁, q̇₂)`, `modes[i] = (ω_i, ζ_i)`, into `derivative`.
pub fn two_mode_rates(modes: [(f64, f64); 2], state: &[f64], derivative: &mut [f64]) {
    for (i, (omega, zeta)) in modes.into_iter().enumerate() {
        derivative[i] = state[2 + i];
        derivative[2 + i] = -omega * omega * state[i] - 2.0 * zeta * omega * state[2 + i];
    }
}

/// The exact Jacobian of [`two_mode_rates`] (row-major, `4 × 4`), into `jacobian`.
pub fn two_mode_jacobian(modes: [(f64, f64); 2], jacobian: &mut [f64]) {
    jacobian.fill(0.0);
    for (i, (omega, zeta)) in modes.into_iter().enumerate() {
        jacobian[i * 4 + 2 + i] = 1.0;
        jacobian[(2 + i) * 4 + i] = -omega * omega;
        jacobian[(2 + i) * 4 + 2 + i] = -2.0 * zeta * omega;
    }
}

/// A sink for runs whose end state alone is checked.
pub struct Nothing;

impl StepSink for Nothing {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
}
