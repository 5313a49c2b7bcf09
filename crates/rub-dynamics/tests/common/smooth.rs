//! The smooth linear problem with a known exact solution that the order-of-convergence
//! tests integrate: a harmonic oscillator `ẏ₁ = y₂`, `ẏ₂ = −y₁` (exact `cos t`, `−sin t`
//! from `(1, 0)`) and a forced decaying component `ẏ₃ = λ(y₃ − cos t) − sin t` with
//! `λ = −10` (exact `cos t + (y₃(0) − 1)e^{λt}`), so the time derivative of `f` is
//! exercised.

use rub_dynamics::{integrate, IntegratorOptions, Method, OdeSystem, StepSink, StepStats};

/// `λ` (1/s).
pub const DECAY: f64 = -10.0;
/// End of the runs (s).
pub const END_TIME: f64 = 2.0;
/// `y(0)`.
pub const INITIAL: [f64; 3] = [1.0, 0.0, 2.0];

/// The problem's right-hand side and its exact Jacobian.
pub struct Smooth;

impl OdeSystem for Smooth {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        derivative[0] = state[1];
        derivative[1] = -state[0];
        derivative[2] = DECAY * (state[2] - time.cos()) - time.sin();
    }
    fn jacobian(&mut self, _time: f64, _state: &[f64], jacobian: &mut [f64]) -> bool {
        jacobian.copy_from_slice(&[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, DECAY]);
        true
    }
}

/// The exact solution from [`INITIAL`] at `time`.
pub fn exact(time: f64) -> [f64; 3] {
    [
        time.cos(),
        -time.sin(),
        time.cos() + (INITIAL[2] - 1.0) * (DECAY * time).exp(),
    ]
}

/// Largest error of the uniform samples (dense output) against [`exact`].
#[derive(Default)]
pub struct SampleError {
    /// The largest absolute error of any component at any sample so far.
    pub largest: f64,
}

impl StepSink for SampleError {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        for (value, exact_value) in state.iter().zip(exact(time)) {
            self.largest = self.largest.max((value - exact_value).abs());
        }
    }
}

/// Final-state error (largest component), sample (dense-output) error and work of one
/// run of [`Smooth`] over `[0, END_TIME]`.
pub fn run_smooth(options: &IntegratorOptions) -> (f64, f64, StepStats) {
    let mut samples = SampleError::default();
    let run = integrate(&mut Smooth, 0.0, &INITIAL, END_TIME, options, &mut samples).unwrap();
    let error = run
        .state
        .iter()
        .zip(exact(END_TIME))
        .map(|(value, exact_value)| (value - exact_value).abs())
        .fold(0.0, f64::max);
    (error, samples.largest, run.stats)
}

/// [`run_smooth`] with `method` at the fixed step `step` (`initial_step = max_step = h`
/// and an error test too loose to reject).
pub fn fixed_step(method: Method, step: f64) -> (f64, f64, StepStats) {
    run_smooth(&IntegratorOptions {
        method,
        relative_tolerance: 1e-1,
        absolute_tolerance: 1e3,
        initial_step: Some(step),
        max_step: step,
        sample_interval: 0.0123,
        ..IntegratorOptions::default()
    })
}
