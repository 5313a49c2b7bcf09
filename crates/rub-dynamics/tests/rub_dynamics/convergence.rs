//! Order of convergence of every integrator on a smooth linear problem with a known exact
//! solution, and the work each does at a fixed tolerance.
//!
//! The problem: a harmonic oscillator `ẏ₁ = y₂`, `ẏ₂ = −y₁` (exact `cos t`, `−sin t` from
//! `(1, 0)`) and a forced decaying component `ẏ₃ = λ(y₃ − cos t) − sin t` with `λ = −10`
//! (exact `cos t + (y₃(0) − 1)e^{λt}`), so the time derivative of `f` is exercised. With a
//! fixed step (`initial_step = max_step = h` and a loose error test) halving `h` divides
//! the error at `t = 2` by `2^p`: 32 for Dormand–Prince 5(4), 16 for RODAS4.

use crate::common;

use crate::common::smooth::{fixed_step, run_smooth, END_TIME};
use rub_dynamics::{integrate, IntegratorOptions, Method, OdeSystem, StepSink, StepStats};

/// [`run_smooth`] adaptively at `rtol = atol = tolerance`, samples every 0.1.
fn adaptive(method: Method, tolerance: f64) -> (f64, f64, StepStats) {
    run_smooth(&IntegratorOptions {
        method,
        relative_tolerance: tolerance,
        absolute_tolerance: tolerance,
        sample_interval: 0.1,
        ..IntegratorOptions::default()
    })
}

/// Every integrator with its order, its dense-output order and the range the error ratio
/// per halving must fall in.
const METHODS: [(Method, f64, f64); 2] =
    [(Method::DormandPrince, 5.0, 4.0), (Method::Rodas, 4.0, 3.0)];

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
        let (error, _dense_error, stats) = adaptive(Method::Rodas, relative_tolerance);
        // Tolerance proportionality: the global error stays a fixed fraction of rtol
        // (measured 0.11–0.13).
        assert!(
            (0.03 * relative_tolerance..0.5 * relative_tolerance).contains(&error),
            "rtol {relative_tolerance}: {error}"
        );
        errors.push((error, stats));
    }
    // Work: steps grow as rtol^(−1/4) (×3.16 per factor 100); one RHS call for the first
    // step's size guess, seven per step (f, ∂f/∂t, five stages) and five per rejection (the
    // stages again, at the same point); one Jacobian per step. rtol^(−1/4) over a factor
    // 1e4 is ×10; the step controller's safety factors and the first step's guess move it
    // by less than a factor two either way.
    let growth = errors[2].1.steps as f64 / errors[0].1.steps as f64;
    assert!(
        (5.0..20.0).contains(&growth),
        "×{growth} from rtol 1e-6 to 1e-10"
    );
    for (_, stats) in &errors {
        assert_eq!(
            stats.rhs_calls,
            1 + 7 * stats.steps + 5 * stats.rejections,
            "{stats:?}"
        );
        assert_eq!(stats.jacobian_calls, stats.steps, "{stats:?}");
        assert_eq!(
            stats.factorisations,
            stats.steps + stats.rejections,
            "{stats:?}"
        );
    }
    common::assert_work!(
        "rodas_rtol_1e-6_1e-8_1e-10",
        "RODAS4's step control on the linear problem at three tolerances",
        errors.iter().map(|(_, stats)| *stats).collect::<Vec<_>>()
    );
}

/// scipy 1.17.1 `solve_ivp(f, (0, 2), [1, 0, 2], method="BDF", rtol=r, atol=r, jac=J)` on
/// the smooth problem (the formulas, constants and step control of `Method::Bdf`; its
/// Newton iteration is the one of diffsol and the first step's guess differs): (rtol,
/// steps, RHS calls, max |y(2) − exact|).
const SCIPY_BDF: [(f64, usize, usize, f64); 3] = [
    (1e-6, 73, 148, 8.122_520e-7),
    (1e-8, 132, 266, 5.513_175e-8),
    (1e-10, 248, 498, 1.656_116e-9),
];

#[test]
fn bdf_matches_scipy_on_the_linear_problem_and_its_work_is_pinned() {
    let mut work = Vec::new();
    for (relative_tolerance, scipy_steps, scipy_rhs_calls, scipy_error) in SCIPY_BDF {
        let (error, dense_error, stats) = adaptive(Method::Bdf, relative_tolerance);
        // scipy's formulas, error estimate and step control with diffsol's Newton iteration
        // (up to 10 iterations, tolerance 0.03, the LU kept while h/α_k moves < 30 %), and
        // a different first step. The Newton safety factor 0.9·21/(20 + m) of 10 iterations
        // (scipy: 0.9·9/(8 + m) of 4) takes about 6 % longer steps, so 3–8 % fewer (measured
        // 68/125/235 against 73/132/248), and at orders 4–5 the global error grows as
        // h^4–h^5: 1.06^5 ≈ 1.34 more (measured +47 %, +31 %, +29 %): the error within
        // [0.85, 1.6]× scipy's, the RHS calls within 3 % (measured 144/262/488).
        let ratio = error / scipy_error;
        assert!(
            (0.85..1.6).contains(&ratio),
            "rtol {relative_tolerance}: error {error} vs scipy {scipy_error}"
        );
        let near = |ours: usize, theirs: usize, within: f64| {
            (ours as f64 / theirs as f64 - 1.0).abs() < within
        };
        assert!(
            near(stats.steps, scipy_steps, 0.08),
            "{stats:?} vs {scipy_steps} steps"
        );
        assert!(
            near(stats.rhs_calls, scipy_rhs_calls, 0.03),
            "{stats:?} vs {scipy_rhs_calls} RHS"
        );
        // A linear system: the first Jacobian serves the whole run; an LU per step-size or
        // order change only.
        assert_eq!(stats.jacobian_calls, 1, "{stats:?}");
        assert!(stats.factorisations < stats.steps / 3, "{stats:?}");
        assert!(stats.rejections <= 5, "{stats:?}");
        // Dense output (the step's interpolating polynomial) at the samples: of the order of
        // the global error (measured 3.6, 2.1 and 1.5 times it).
        assert!(
            dense_error < 5.0 * error,
            "rtol {relative_tolerance}: dense {dense_error} vs end {error}"
        );
        work.push(stats);
    }
    common::assert_work!(
        "bdf_rtol_1e-6_1e-8_1e-10",
        "BDF's step, order and LU-reuse control on the linear problem at three tolerances",
        work
    );
}

/// `ẋ = rate` from `x = 1/2 − rate/2` with the event `g = x − 1/2`: fixed steps of 1/4
/// land exactly on the root (`g = 0.0` at the end of the second step; every value is
/// exact in binary). `rate = −1` falls through the root, `+1` rises through it.
struct Crossing {
    rate: f64,
}

impl OdeSystem for Crossing {
    fn dimension(&self) -> usize {
        1
    }
    fn rhs(&mut self, _time: f64, _state: &[f64], derivative: &mut [f64]) {
        derivative[0] = self.rate;
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _time: f64, state: &[f64], values: &mut [f64]) {
        values[0] = state[0] - 0.5;
    }
}

#[derive(Default)]
struct Events(Vec<(bool, f64)>);

impl StepSink for Events {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
    fn on_event(&mut self, _event_idx: usize, rising: bool, time: f64, _state: &[f64]) {
        self.0.push((rising, time));
    }
}

#[test]
fn a_root_hit_exactly_at_a_step_end_is_reported_once() {
    for method in [Method::DormandPrince, Method::Rodas, Method::Bdf] {
        for rate in [-1.0, 1.0] {
            let options = IntegratorOptions {
                method,
                initial_step: Some(0.25),
                max_step: 0.25,
                sample_interval: 1.0,
                ..IntegratorOptions::default()
            };
            let mut events = Events::default();
            let start = 0.5 - 0.5 * rate;
            integrate(
                &mut Crossing { rate },
                0.0,
                &[start],
                1.0,
                &options,
                &mut events,
            )
            .unwrap();
            assert_eq!(events.0.len(), 1, "{method:?}, rate {rate}: {:?}", events.0);
            let (rising, time) = events.0[0];
            assert_eq!(rising, rate > 0.0, "{method:?}, rate {rate}");
            assert!(
                (time - 0.5).abs() < 1e-12,
                "{method:?}, rate {rate}: at {time}"
            );
        }
    }
}
