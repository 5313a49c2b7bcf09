//! RADAU5 (`Method::Radau`) against exact solutions: its order of convergence on a smooth
//! problem, and its stability on a lightly damped mode far above `1/h`, where BDF of
//! order 5 is unstable.

use rub_ode::{integrate, IntegratorOptions, Method, OdeSystem, StepSink, StepStats};

use crate::common::{two_mode_jacobian, two_mode_rates, Nothing};

const DECAY: f64 = -10.0;
const END_TIME: f64 = 2.0;
const INITIAL: [f64; 3] = [1.0, 0.0, 2.0];

/// A harmonic oscillator `ẏ₁ = y₂`, `ẏ₂ = −y₁` and a forced decaying component
/// `ẏ₃ = λ(y₃ − cos t) − sin t`, `λ = −10`: exact `cos t`, `−sin t`,
/// `cos t + (y₃(0) − 1)e^{λt}` (the problem of `convergence.rs`).
struct Smooth;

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

fn smooth_exact(time: f64) -> [f64; 3] {
    [
        time.cos(),
        -time.sin(),
        time.cos() + (INITIAL[2] - 1.0) * (DECAY * time).exp(),
    ]
}

/// Largest error of the uniform samples (dense output) against [`smooth_exact`].
#[derive(Default)]
struct SampleError {
    largest: f64,
}

impl StepSink for SampleError {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        for (value, exact) in state.iter().zip(smooth_exact(time)) {
            self.largest = self.largest.max((value - exact).abs());
        }
    }
}

/// Final error, dense-output error and work of a fixed-step run (`initial_step = max_step
/// = h` and an error test too loose to reject).
fn fixed_step(step: f64) -> (f64, f64, StepStats) {
    let options = IntegratorOptions {
        method: Method::Radau,
        relative_tolerance: 1e-1,
        absolute_tolerance: 1e3,
        initial_step: Some(step),
        max_step: step,
        sample_interval: 0.0123,
        ..IntegratorOptions::default()
    };
    let mut samples = SampleError::default();
    let run = integrate(&mut Smooth, 0.0, &INITIAL, END_TIME, &options, &mut samples).unwrap();
    let error = run
        .state
        .iter()
        .zip(smooth_exact(END_TIME))
        .map(|(value, exact)| (value - exact).abs())
        .fold(0.0, f64::max);
    (error, samples.largest, run.stats)
}

/// Halving a fixed step divides the final error by `2⁵ = 32` (Radau IIA with three stages
/// has order 2s − 1 = 5). The problem is linear and the Jacobian exact, so the simplified
/// Newton iteration solves each collocation system exactly (to rounding) and the error is
/// the method's alone. The ratio is taken in `[0.75, 1.3]·32`, the band the other methods'
/// order tests use: at `h ≤ 0.2` (`|hλ| ≤ 2`) the next term of the error expansion is
/// `O(h)` relative to the leading one. The dense output (the cubic collocation polynomial,
/// stage order 3) converges at least as `h³`.
#[test]
fn halving_a_fixed_step_divides_the_error_by_thirty_two() {
    let steps = [0.2, 0.1, 0.05];
    let runs: Vec<_> = steps.iter().map(|&h| fixed_step(h)).collect();
    for (run, &h) in runs.iter().zip(&steps) {
        let expected = (END_TIME / h).round() as usize;
        assert!(run.2.steps.abs_diff(expected) <= 1, "h = {h}: {:?}", run.2);
        assert_eq!(run.2.rejections, 0, "h = {h}");
    }
    let errors: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let dense: Vec<f64> = runs.iter().map(|r| r.1).collect();
    for pair in runs.windows(2) {
        let ratio = pair[0].0 / pair[1].0;
        assert!(
            (0.75 * 32.0..1.3 * 32.0).contains(&ratio),
            "final error ratio {ratio} (errors {errors:?})"
        );
        let dense_ratio = pair[0].1 / pair[1].1;
        assert!(
            dense_ratio > 0.75 * 8.0,
            "dense error ratio {dense_ratio} (errors {dense:?})"
        );
    }
}

/// Slow mode: `ω₁ = 1 rad/s`, `ζ₁ = 0.01`; fast mode: `ω₂ = 1e5 rad/s`, `ζ₂ = 4e-4` (the
/// casing modes of the flexible model: 0.7–1.5e5 rad/s, `ζ` 4e-4 to 9e-3).
const SLOW: (f64, f64) = (1.0, 0.01);
const FAST: (f64, f64) = (1e5, 4e-4);
/// Amplitude of the quasi-static forcing of the fast mode, `ω₂² a cos t`.
const FORCING: f64 = 1e-3;

/// `q̈₁ + 2ζ₁ω₁q̇₁ + ω₁²q₁ = 0` and the fast mode driven slowly,
/// `q̈₂ + 2ζ₂ω₂q̇₂ + ω₂²q₂ = ω₂² a cos t`, as a `(q, q̇)` system: a casing that follows a
/// slow load quasi-statically, with its own lightly damped mode far above `1/h`.
struct TwoModes;

impl OdeSystem for TwoModes {
    fn dimension(&self) -> usize {
        4
    }
    fn rhs(&mut self, time: f64, state: &[f64], derivative: &mut [f64]) {
        two_mode_rates([SLOW, FAST], state, derivative);
        derivative[3] += FAST.0 * FAST.0 * FORCING * time.cos();
    }
    fn jacobian(&mut self, _time: f64, _state: &[f64], jacobian: &mut [f64]) -> bool {
        two_mode_jacobian([SLOW, FAST], jacobian);
        true
    }
    fn second_order(&self) -> Option<usize> {
        Some(2)
    }
}

/// `(q, q̇)` of `q̈ + 2ζω q̇ + ω² q = 0` from `q(0) = q0`, `q̇(0) = 0` (underdamped).
fn damped(q0: f64, (omega, zeta): (f64, f64), time: f64) -> (f64, f64) {
    let sigma = zeta * omega;
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let decay = (-sigma * time).exp();
    let (sin, cos) = (omega_d * time).sin_cos();
    let q = q0 * decay * (cos + sigma / omega_d * sin);
    let v = -q0 * decay * (omega * omega / omega_d) * sin;
    (q, v)
}

/// `(q, q̇)` of the forced fast mode's steady response `Re(a H e^{it})`,
/// `H = ω²/(ω² − 1 + 2iζω)`: the exact solution from a start on it (no free vibration).
fn forced(time: f64) -> (f64, f64) {
    let (omega, zeta) = FAST;
    let response = FORCING * omega * omega
        / num_complex::Complex64::new(omega * omega - 1.0, 2.0 * zeta * omega);
    let phase = num_complex::Complex64::from_polar(1.0, time);
    let q = response * phase;
    (q.re, (num_complex::Complex64::i() * q).re)
}

/// The run of [`TwoModes`] over `[0, 2 s]` from the exact start, at rtol 1e-6.
fn two_modes(method: Method) -> rub_ode::Integration {
    let (q_fast, v_fast) = forced(0.0);
    let initial = [1.0, q_fast, 0.0, v_fast];
    let options = IntegratorOptions {
        method,
        relative_tolerance: 1e-6,
        absolute_tolerance: 1e-9,
        sample_interval: 0.5,
        ..IntegratorOptions::default()
    };
    integrate(
        &mut TwoModes,
        0.0,
        &initial,
        END_TIME,
        &options,
        &mut Nothing,
    )
    .unwrap()
}

/// The lightly damped fast mode stays at its exact (zero) free vibration while RADAU5 takes
/// steps with `h·ω₂ ≫ 1` (L-stable: a free vibration the steps excite is damped by the
/// method, not amplified), and the final state matches the exact solution. Tolerance: the
/// global error of local errors held to `rtol = 1e-6` over 0.3 periods of the slow mode is
/// a few `rtol` of each component's scale (1 for the slow mode, 1e-3 for the fast one);
/// the bound is 100 of them.
#[test]
fn a_lightly_damped_fast_mode_stays_stable_at_steps_far_above_its_period() {
    let run = two_modes(Method::Radau);
    let (q_slow, v_slow) = damped(1.0, SLOW, END_TIME);
    let (q_fast, v_fast) = forced(END_TIME);
    let expected = [q_slow, q_fast, v_slow, v_fast];
    let scales = [1.0, FORCING, 1.0, FORCING];
    for (i, (value, exact)) in run.state.iter().zip(expected).enumerate() {
        assert!(
            (value - exact).abs() < 1e-4 * scales[i],
            "component {i}: {value} vs {exact} ({:?})",
            run.stats
        );
    }
    // Mean h·ω₂ over the run: a step count below 2 s · ω₂ / 1000 means h·ω₂ > 1000 on
    // average, 100× past the top of BDF5's unstable range.
    let mean_step_times_omega = END_TIME / run.stats.steps as f64 * FAST.0;
    assert!(
        mean_step_times_omega > 1000.0,
        "mean h·ω = {mean_step_times_omega} ({:?})",
        run.stats
    );
    // BDF on the same run is held near the stability limit of its high orders by the fast
    // mode (measured: 427 205 steps against RADAU5's 43).
    let bdf = two_modes(Method::Bdf);
    assert!(
        bdf.stats.steps > 1000 * run.stats.steps,
        "radau {:?}, bdf {:?}",
        run.stats,
        bdf.stats
    );
}
