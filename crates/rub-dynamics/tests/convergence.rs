//! Order of convergence of every integrator on a smooth linear problem with a known exact
//! solution, and the work each does at a fixed tolerance.
//!
//! The problem: a harmonic oscillator `ẏ₁ = y₂`, `ẏ₂ = −y₁` (exact `cos t`, `−sin t` from
//! `(1, 0)`) and a forced decaying component `ẏ₃ = λ(y₃ − cos t) − sin t` with `λ = −10`
//! (exact `cos t + (y₃(0) − 1)e^{λt}`), so the time derivative of `f` is exercised. With a
//! fixed step (`initial_step = max_step = h` and a loose error test) halving `h` divides
//! the error at `t = 2` by `2^p`: 32 for Dormand–Prince 5(4), 16 for RODAS4, 4 for
//! Rosenbrock 2(3).

use rub_dynamics::{integrate, IntegratorOptions, Method, OdeSystem, StepSink, StepStats};

const DECAY: f64 = -10.0;
const END_TIME: f64 = 2.0;
const INITIAL: [f64; 3] = [1.0, 0.0, 2.0];

struct Linear;

impl OdeSystem for Linear {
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

fn exact(time: f64) -> [f64; 3] {
    [
        time.cos(),
        -time.sin(),
        time.cos() + (INITIAL[2] - 1.0) * (DECAY * time).exp(),
    ]
}

/// Largest error of the uniform samples (dense output) against the exact solution.
#[derive(Default)]
struct SampleError {
    largest: f64,
}

impl StepSink for SampleError {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        let reference = exact(time);
        for (value, exact_value) in state.iter().zip(reference) {
            self.largest = self.largest.max((value - exact_value).abs());
        }
    }
}

/// Final-state error, sample (dense-output) error and work at the fixed step `step`.
fn fixed_step(method: Method, step: f64) -> (f64, f64, StepStats) {
    let options = IntegratorOptions {
        method,
        relative_tolerance: 1e-1,
        absolute_tolerance: 1e3,
        initial_step: Some(step),
        max_step: step,
        sample_interval: 0.0123,
        ..IntegratorOptions::default()
    };
    let mut samples = SampleError::default();
    let run = integrate(&mut Linear, 0.0, &INITIAL, END_TIME, &options, &mut samples).unwrap();
    let reference = exact(END_TIME);
    let error = run
        .state
        .iter()
        .zip(reference)
        .map(|(value, exact_value)| (value - exact_value).abs())
        .fold(0.0, f64::max);
    (error, samples.largest, run.stats)
}

/// Every integrator with its order, its dense-output order and the range the error ratio
/// per halving must fall in.
const METHODS: [(Method, f64, f64); 3] = [
    (Method::DormandPrince, 5.0, 4.0),
    (Method::Rosenbrock, 2.0, 2.0),
    (Method::Rodas, 4.0, 3.0),
];

#[test]
fn halving_a_fixed_step_divides_the_error_by_two_to_the_order() {
    for (method, order, dense_order) in METHODS {
        let steps = [0.04, 0.02, 0.01];
        let runs: Vec<_> = steps.iter().map(|&h| fixed_step(method, h)).collect();
        for (run, &h) in runs.iter().zip(&steps) {
            // Exactly END_TIME/h steps, no rejections, no events.
            let expected = (END_TIME / h).round() as usize;
            assert!(
                run.2.steps.abs_diff(expected) <= 1,
                "{method:?} h = {h}: {:?}",
                run.2
            );
            assert_eq!(run.2.rejections, 0, "{method:?}");
        }
        for pair in runs.windows(2) {
            let ratio = pair[0].0 / pair[1].0;
            let expected = 2f64.powf(order);
            assert!(
                (0.75 * expected..1.3 * expected).contains(&ratio),
                "{method:?}: final error ratio {ratio} (errors {:?})",
                runs.iter().map(|r| r.0).collect::<Vec<_>>()
            );
            let dense_ratio = pair[0].1 / pair[1].1;
            assert!(
                dense_ratio > 0.75 * 2f64.powf(dense_order),
                "{method:?}: dense error ratio {dense_ratio} (errors {:?})",
                runs.iter().map(|r| r.1).collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn rodas_fixed_step_accuracy_and_work_are_pinned() {
    let (error, _dense_error, stats) = fixed_step(Method::Rodas, 0.05);
    assert!(error < 1e-5, "error {error}");
    // One Jacobian, one ∂f/∂t difference and f(t, y) per step; five RHS and one LU per attempt.
    assert_eq!(stats.steps, 40);
    assert_eq!(stats.jacobian_calls, 40);
    assert_eq!(stats.factorisations, 40);
    assert_eq!(stats.rhs_calls, 7 * 40);
}

#[test]
fn rodas_error_follows_the_tolerance_and_its_work_is_pinned() {
    let mut errors = Vec::new();
    for relative_tolerance in [1e-6, 1e-8, 1e-10] {
        let options = IntegratorOptions {
            method: Method::Rodas,
            relative_tolerance,
            absolute_tolerance: relative_tolerance,
            sample_interval: 0.1,
            ..IntegratorOptions::default()
        };
        let mut samples = SampleError::default();
        let run = integrate(&mut Linear, 0.0, &INITIAL, END_TIME, &options, &mut samples).unwrap();
        let reference = exact(END_TIME);
        let error = run
            .state
            .iter()
            .zip(reference)
            .map(|(value, exact_value)| (value - exact_value).abs())
            .fold(0.0, f64::max);
        // Tolerance proportionality: the global error stays a fixed fraction of rtol
        // (measured 0.11–0.13).
        assert!(
            (0.03 * relative_tolerance..0.5 * relative_tolerance).contains(&error),
            "rtol {relative_tolerance}: {error}"
        );
        errors.push((error, run.stats));
    }
    // Work: steps grow as rtol^(−1/4) (×3.16 per factor 100); seven RHS calls per step
    // (f, ∂f/∂t, five stages) plus five per rejection; one Jacobian per step.
    let pinned = [
        (45..56, 300..400),
        (140..170, 980..1_200),
        (440..530, 3_100..3_750),
    ];
    for ((_, stats), (steps, rhs_calls)) in errors.iter().zip(pinned) {
        assert!(steps.contains(&stats.steps), "{stats:?}");
        assert!(rhs_calls.contains(&stats.rhs_calls), "{stats:?}");
        assert!(stats.rejections <= 5, "{stats:?}");
        assert_eq!(stats.jacobian_calls, stats.steps, "{stats:?}");
        assert_eq!(
            stats.factorisations,
            stats.steps + stats.rejections,
            "{stats:?}"
        );
    }
}
