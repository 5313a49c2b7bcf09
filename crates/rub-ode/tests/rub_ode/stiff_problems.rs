//! The solver harness: standard stiff problems on every integrator (DP5, RODAS4, BDF and
//! the automatic mode), with the exact work
//! each does pinned and the accuracy checked against independent reference solutions.
//!
//! * **Robertson** (1966) chemical kinetics on `[0, 40]`, `y(0) = (1, 0, 0)`: rate
//!   constants 0.04, 1e4, 3e7, eigenvalues down to ≈ −1e4 at `t = 40`.
//! * **Van der Pol** with `μ = 1000` on `[0, 3000]`, `y(0) = (2, 0)`: `ẏ₁ = y₂`,
//!   `ẏ₂ = μ(1 − y₁²) y₂ − y₁` (`ÿ − μ(1 − y²)ẏ + y = 0`, MATLAB's `vdp1000`); nearly two relaxation periods (`T ≈ 1614`), with four
//!   fast jumps; eigenvalues down to ≈ −3μ on the slow branches.
//!
//! References: scipy 1.17.1's Radau IIA (`scripts/peers/stiff_references.py`): Robertson
//! at rtol 1e-13 (Radau at 1e-12, LSODA at 1e-12 and BDF at 1e-10 agree to 5e-10
//! relative; the value is also Hairer & Wanner's, *Solving ODEs II*, §IV.1), Van der Pol at
//! rtol 1e-10 (1e-9 agrees to 1e-12).
//!
//! Work counts (accepted steps, error-test rejections, RHS calls, Jacobians, LU
//! factorisations) are pinned exactly: the runs are deterministic, so any change to a
//! method, its step control or the LU changes a count and must be re-measured here, in
//! docs/validation.md's work table and in CHANGELOG.md.

use rub_ode::{
    integrate, Integration, IntegratorOptions, Method, OdeSystem, SolverKind, StepStats,
};

use crate::common::Nothing;

/// Robertson's kinetics, with its analytic Jacobian.
struct Robertson;

impl OdeSystem for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, _time: f64, y: &[f64], rate: &mut [f64]) {
        rate[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        rate[2] = 3e7 * y[1] * y[1];
        rate[1] = -rate[0] - rate[2];
    }
    fn jacobian(&mut self, _time: f64, y: &[f64], jacobian: &mut [f64]) -> bool {
        jacobian.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        true
    }
}

const MU: f64 = 1000.0;

/// Van der Pol's oscillator in Liénard's first-order form `(y, ẏ)`; a second-order state,
/// so the implicit methods factor the 1 × 1 Schur complement.
struct VanDerPol;

impl OdeSystem for VanDerPol {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _time: f64, y: &[f64], rate: &mut [f64]) {
        rate[0] = y[1];
        rate[1] = MU * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(&mut self, _time: f64, y: &[f64], jacobian: &mut [f64]) -> bool {
        jacobian.copy_from_slice(&[
            0.0,
            1.0,
            -2.0 * MU * y[0] * y[1] - 1.0,
            MU * (1.0 - y[0] * y[0]),
        ]);
        true
    }
    fn second_order(&self) -> Option<usize> {
        Some(1)
    }
}

/// One problem of the harness.
struct Problem {
    name: &'static str,
    initial: &'static [f64],
    end_time: f64,
    relative_tolerance: f64,
    absolute_tolerance: f64,
    /// End state of scipy's Radau (see the module doc).
    reference: &'static [f64],
}

const ROBERTSON: Problem = Problem {
    name: "Robertson",
    initial: &[1.0, 0.0, 0.0],
    end_time: 40.0,
    relative_tolerance: 1e-6,
    // y₂ peaks at 3.6e-5 and is 9.2e-6 at t = 40: 1e-10 keeps it to ≈ 1e-5 relative.
    absolute_tolerance: 1e-10,
    reference: &[
        0.715_827_068_719_406,
        9.185_534_764_557_77e-6,
        0.284_163_745_745_830_5,
    ],
};

/// Van der Pol bound (units of the tolerance) for the one-step methods: the error is made
/// at the four jumps, where the timing error of a jump shifts the whole slow branch after
/// it; measured 4–5 for DP5 and RODAS4.
const VDP_BOUND: f64 = 20.0;

const VAN_DER_POL: Problem = Problem {
    name: "Van der Pol μ = 1000",
    initial: &[2.0, 0.0],
    end_time: 3000.0,
    relative_tolerance: 1e-6,
    absolute_tolerance: 1e-6,
    // scipy's Radau at rtol 1e-10, atol 1e-12 (at rtol 1e-9 it agrees to 1e-12).
    reference: &[-1.510_606_936_743_976, 1.178_380_000_731_190_9e-3],
};

fn run(problem: &Problem, method: Method) -> Integration {
    let options = IntegratorOptions {
        method,
        relative_tolerance: problem.relative_tolerance,
        absolute_tolerance: problem.absolute_tolerance,
        // One sample at the end: output costs nothing here.
        sample_interval: problem.end_time,
        ..IntegratorOptions::default()
    };
    let result = if problem.name == "Robertson" {
        integrate(
            &mut Robertson,
            0.0,
            problem.initial,
            problem.end_time,
            &options,
            &mut Nothing,
        )
    } else {
        integrate(
            &mut VanDerPol,
            0.0,
            problem.initial,
            problem.end_time,
            &options,
            &mut Nothing,
        )
    };
    result.unwrap_or_else(|e| panic!("{} with {method:?}: {e}", problem.name))
}

/// Largest componentwise error in units of the tolerance, the step control's own measure:
/// `max_i |y_i − ref_i| / (atol + rtol |ref_i|)`.
fn scaled_error(problem: &Problem, state: &[f64]) -> f64 {
    state
        .iter()
        .zip(problem.reference)
        .map(|(value, reference)| {
            (value - reference).abs()
                / (problem.absolute_tolerance + problem.relative_tolerance * reference.abs())
        })
        .fold(0.0, f64::max)
}

/// The pinned work of one run.
fn work(stats: &StepStats) -> [usize; 5] {
    [
        stats.steps,
        stats.rejections,
        stats.rhs_calls,
        stats.jacobian_calls,
        stats.factorisations,
    ]
}

fn check(problem: &Problem, method: Method, pinned: [usize; 5], solver: SolverKind, bound: f64) {
    let run = run(problem, method);
    assert_eq!(run.time, problem.end_time);
    assert_eq!(run.solver, solver, "{} {method:?}", problem.name);
    assert_eq!(
        work(&run.stats),
        pinned,
        "{} {method:?}: [steps, rejections, rhs, jacobians, LUs] changed",
        problem.name
    );
    let error = scaled_error(problem, &run.state);
    assert!(
        error <= bound,
        "{} {method:?}: error {error:.3} × tolerance, allowed {bound}",
        problem.name
    );
}

// Pins: [steps, rejections, RHS calls, Jacobians, LUs]. Errors in units of the tolerance
// `atol + rtol|y|` (measured: Robertson DP5 0.32, RODAS4 0.08, BDF 2.33, automatic 0.08;
// scipy 1.17.1 at the same tolerances: see scripts/peers/stiff_references.py). Bound 5:
// a global error of a few tolerances is what tolerance-proportional step control gives
// on these dissipative problems; a wrong Jacobian, order or LU errs by orders more.
// BDF pinned with the Jacobian refreshed after a slowly contracting Newton
// iteration (`REFRESH_RATE`): Robertson [140, 5, 383, 5, 38] → [139, 5, 346, 7, 39]
// (error 1.99 → 2.33), Van der Pol [1221, 106, 3864, 85, 371] → [1194, 110, 3528, 96,
// 377] (error 116 → 127): 10 % fewer RHS calls for a few more Jacobians. Then with the
// LU kept while h/α_k moves < 30 % and diffsol's Newton iteration: Robertson
// [142, 8, 392, 3, 28], Van der Pol [1153, 165, 3685, 18, 163]: LUs 39 → 28 and
// 377 → 163, Jacobians 7 → 3 and 96 → 18, RHS calls 13 % and 4 % more.

#[test]
fn robertson_on_every_integrator() {
    for (method, pinned, solver) in [
        (
            Method::DormandPrince,
            [34_584, 1, 207_512, 0, 0],
            SolverKind::DormandPrince,
        ),
        (Method::Rodas, [85, 0, 596, 85, 85], SolverKind::Rodas),
        (Method::Bdf, [142, 8, 392, 3, 28], SolverKind::Bdf),
        // Automatic: DP5 detects the stiffness at t ≈ 0.03 and hands over to RODAS4.
        (Method::Automatic, [89, 1, 595, 53, 53], SolverKind::Rodas),
    ] {
        check(&ROBERTSON, method, pinned, solver, 5.0);
    }
}

#[test]
fn van_der_pol_on_the_implicit_integrators() {
    for (method, pinned, solver, bound) in [
        (
            Method::Rodas,
            [905, 152, 7_096, 905, 1_057],
            SolverKind::Rodas,
            VDP_BOUND,
        ),
        // BDF's error on the jumps is ~100 tolerances, as scipy's BDF (same algorithm) at
        // the same tolerances (measured: ours 127, scipy's 89, LSODA 110;
        // stiff_references.py).
        (
            Method::Bdf,
            [1_153, 165, 3_685, 18, 163],
            SolverKind::Bdf,
            200.0,
        ),
        (
            Method::Automatic,
            [922, 154, 7_208, 900, 1_050],
            SolverKind::Rodas,
            VDP_BOUND,
        ),
    ] {
        check(&VAN_DER_POL, method, pinned, solver, bound);
    }
}

/// DP5 is stability-bound on the slow branches (`h ≲ 3.3/|λ|`, `|λ| ≈ 2000`): 1.7 million
/// steps, about 1900× RODAS4's, 4 s. Its own test so it runs beside the others.
#[test]
fn van_der_pol_on_the_explicit_integrator() {
    check(
        &VAN_DER_POL,
        Method::DormandPrince,
        [1_691_258, 73, 10_147_988, 0, 0],
        SolverKind::DormandPrince,
        VDP_BOUND,
    );
}
