//! No allocation in the step loop: a counting global allocator (this test binary's own)
//! counts the heap allocations of the integrating thread, and a sink reads the count at
//! every output sample. After a warm-up (the first samples: workspaces sized, histories
//! filled, the first Jacobians and factorisations done), the count must not move between
//! samples, for DP5, RODAS4, BDF, RADAU5 and generalised-α, on black-case-a (dense iteration
//! matrix, in whirl and in whip) and on the pressed, rubbing beam of `banded_beam.rs`
//! (banded iteration matrix, 56 coordinates; `common::beam`'s pressed case).
//!
//! The count is the process's (`stats_alloc`), so this binary runs without the test harness
//! (`harness = false` in Cargo.toml): its `main` runs the cases one after the other on the
//! only thread of the process. Under libtest the harness's own thread allocates beside the
//! test (its "running for over 60 seconds" notice on a loaded machine), which a process
//! count cannot tell apart. Sampling is part of the loop measured (dense output and the
//! sink run between steps).

mod common;

use common::*;
use rub_dynamics::{integrate, IntegratorOptions, Method, OdeSystem, StepSink};
use stats_alloc::{StatsAlloc, INSTRUMENTED_SYSTEM};

#[global_allocator]
static GLOBAL: &StatsAlloc<std::alloc::System> = &INSTRUMENTED_SYSTEM;

/// Allocations and reallocations so far, of every thread.
fn allocations() -> usize {
    let stats = GLOBAL.stats();
    stats.allocations + stats.reallocations
}

/// The allocation count at each sample, in a buffer reserved before the run (so the sink
/// itself never allocates).
struct Counts(Vec<usize>);

impl StepSink for Counts {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {
        assert!(
            self.0.len() < self.0.capacity(),
            "more samples than reserved"
        );
        self.0.push(allocations());
    }
}

const SAMPLES: usize = 40;
/// Samples taken as warm-up: a quarter of the run.
const WARM_UP: usize = SAMPLES / 4;

/// Integrates `model` from `state` over `span` with `method` and returns the allocations
/// between the end of the warm-up and the last sample, and the steps of the whole run.
fn allocations_after_warm_up<S: OdeSystem>(
    model: &mut S,
    state: &[f64],
    span: f64,
    method: Method,
    relative_tolerance: f64,
    absolute_tolerance: f64,
) -> (usize, usize) {
    let options = IntegratorOptions {
        method,
        relative_tolerance,
        absolute_tolerance,
        sample_interval: span / SAMPLES as f64,
        ..IntegratorOptions::default()
    };
    let mut counts = Counts(Vec::with_capacity(SAMPLES + 2));
    let result = integrate(model, 0.0, state, span, &options, &mut counts).unwrap();
    assert!(
        result.method_reason.is_none(),
        "{method:?}: no recovery expected: {:?}",
        result.method_reason
    );
    let counts = &counts.0;
    assert!(
        counts.len() > SAMPLES,
        "{method:?}: {} samples",
        counts.len()
    );
    (
        counts[counts.len() - 1] - counts[WARM_UP],
        result.stats.steps,
    )
}

const METHODS: [Method; 5] = [
    Method::DormandPrince,
    Method::Rodas,
    Method::Bdf,
    Method::Radau,
    Method::GeneralizedAlpha,
];

/// Runs the cases unless the command line asks only for ignored tests (`cargo test --
/// --ignored`, the slow-test pass: this binary has none) or for a listing.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--ignored" || a == "--list") {
        return;
    }
    black_case_a_steps();
    banded_beam_steps();
    eprintln!("allocations: steps allocate nothing after warm-up");
}

fn black_case_a_steps() {
    // Ω = 0.025 settles in whirl, 0.035 in whip (black_case_a.rs); 100 time units from the
    // rolling start are some thousands of steps for every method at rtol 1e-6.
    for spin in [0.025, 0.035] {
        for method in METHODS {
            let mut model = black_case_a(spin, tanh_friction(1e-3, spin));
            let state = black_rolling_state(&model, RADIUS / CLEARANCE * spin);
            let (allocated, steps) =
                allocations_after_warm_up(&mut model, &state, 100.0, method, 1e-6, 1e-8);
            eprintln!(
                "Ω = {spin}, {method:?}: {steps} steps, {allocated} allocations after warm-up"
            );
            assert!(steps > 200, "Ω = {spin}, {method:?}: only {steps} steps");
            assert_eq!(
                allocated, 0,
                "Ω = {spin}, {method:?}: {allocated} allocations in the last 3/4 of {steps} steps"
            );
        }
    }
}

fn banded_beam_steps() {
    let system = beam::system(true, 1e-4, 0.2);
    for method in METHODS {
        let mut model = beam::pressed_model(&system);
        let state = beam::pressed_state(&system, &model);
        let (allocated, steps) =
            allocations_after_warm_up(&mut model, &state, 2e-3, method, 1e-6, 1e-10);
        eprintln!("beam, {method:?}: {steps} steps, {allocated} allocations after warm-up");
        assert!(steps > 100, "{method:?}: only {steps} steps");
        assert_eq!(
            allocated, 0,
            "{method:?}: {allocated} allocations in the last 3/4 of {steps} steps"
        );
    }
}
