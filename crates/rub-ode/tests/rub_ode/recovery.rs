//! Recovery of a failed integration (`rub_ode::integrate`): a method whose step collapses is
//! restarted from the last accepted state, then replaced by the next method, and the
//! switch is recorded in `method_reason`; a problem no method can pass fails with every
//! method named and the time reached.

use rub_ode::{
    integrate, Integration, IntegratorOptions, Method, OdeError, OdeSystem, SolverKind, StepSink,
};

/// `ẏ = −y`, `y(0) = 1` (exact `y = e^{−t}`), whose analytic Jacobian is NaN from
/// `t = BROKEN_FROM` on, with an event there that restarts the methods (as a bristle
/// reset does) so that BDF, which otherwise keeps the Jacobian of a linear problem for
/// ever, evaluates it anew: the implicit methods' iteration matrices are then NaN, their
/// trials fail, their steps are cut until they collapse, and only the explicit method,
/// which never reads the Jacobian, can go on.
struct BrokenJacobian;

const BROKEN_FROM: f64 = 0.5;

impl OdeSystem for BrokenJacobian {
    fn dimension(&self) -> usize {
        1
    }
    fn rhs(&mut self, _time: f64, state: &[f64], rate: &mut [f64]) {
        rate[0] = -state[0];
    }
    fn jacobian(&mut self, time: f64, _state: &[f64], jacobian: &mut [f64]) -> bool {
        jacobian[0] = if time < BROKEN_FROM { -1.0 } else { f64::NAN };
        true
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, time: f64, _state: &[f64], values: &mut [f64]) {
        values[0] = time - BROKEN_FROM;
    }
    fn apply_event(&mut self, _idx: usize, _rising: bool, _time: f64, _state: &mut [f64]) -> bool {
        true
    }
}

/// `ẏ = y²`, `y(0) = 1`: the solution `1/(1 − t)` blows up at `t = 1`, so no method can
/// reach `t = 2`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dimension(&self) -> usize {
        1
    }
    fn rhs(&mut self, _time: f64, state: &[f64], rate: &mut [f64]) {
        rate[0] = state[0] * state[0];
    }
    fn jacobian(&mut self, _time: f64, state: &[f64], jacobian: &mut [f64]) -> bool {
        jacobian[0] = 2.0 * state[0];
        true
    }
}

#[derive(Default)]
struct Samples(Vec<(f64, f64)>);

impl StepSink for Samples {
    fn on_sample(&mut self, time: f64, state: &[f64]) {
        self.0.push((time, state[0]));
    }
}

fn options(method: Method) -> IntegratorOptions {
    IntegratorOptions {
        method,
        relative_tolerance: 1e-8,
        absolute_tolerance: 1e-12,
        sample_interval: 0.05,
        ..IntegratorOptions::default()
    }
}

/// `system` from `y(0) = 1` over `[0, end_time]` with `method` ([`options`]), and its
/// samples.
fn run_from_one<S: OdeSystem>(
    system: &mut S,
    end_time: f64,
    method: Method,
) -> (rub_ode::Result<Integration>, Samples) {
    let mut samples = Samples::default();
    let run = integrate(
        system,
        0.0,
        &[1.0],
        end_time,
        &options(method),
        &mut samples,
    );
    (run, samples)
}

#[test]
fn a_failed_bdf_run_is_finished_by_the_next_methods_from_its_last_state() {
    let (run, samples) = run_from_one(&mut BrokenJacobian, 1.0, Method::Bdf);
    let run = run.expect("DP5 finishes what BDF and RODAS4 cannot");
    assert_eq!(run.solver, SolverKind::DormandPrince);
    // Global error of BDF (to 0.5) then DP5 at rtol 1e-8 over one decay time: a few
    // times rtol × |y| (3.7e-9); 1e-7 leaves a factor 25.
    assert!(
        (run.state[0] - (-1.0_f64).exp()).abs() < 1e-7,
        "y(1) = {}",
        run.state[0]
    );
    let reason = run.method_reason.expect("the recovery is recorded");
    assert!(
        reason.starts_with("bdf: requested; recovered: bdf: singular iteration matrix at t = 0.5"),
        "{reason}"
    );
    assert!(reason.contains("bdf restarted from t = "), "{reason}");
    assert!(reason.contains("; rodas4 from t = "), "{reason}");
    assert!(reason.contains("rodas4 restarted from t = "), "{reason}");
    assert!(reason.contains("; dopri5 from t = "), "{reason}");
    // The switch happens where the Jacobian breaks: at the event that ends the last
    // accepted BDF step, within the event location's overshoot (1e-7 of a step) of 0.5.
    let switch: f64 = reason
        .split("; dopri5 from t = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("the switch time");
    assert!((switch - BROKEN_FROM).abs() < 1e-6, "switched at {switch}");
    // Every sample once, in order, on the exact solution (the restarts neither repeat
    // nor skip output).
    assert_eq!(samples.0.len(), 21);
    for (idx, (time, value)) in samples.0.iter().enumerate() {
        assert!(
            (time - 0.05 * idx as f64).abs() < 1e-12,
            "sample {idx} at {time}"
        );
        // Dense output of BDF (order ≤ 5) and DP5 (order 4): within 1e-7 as above.
        assert!((value - (-time).exp()).abs() < 1e-7, "y({time}) = {value}");
    }
}

#[test]
fn the_automatic_mode_recovers_too() {
    // Without a reference frequency the automatic mode takes DP5, which needs no
    // Jacobian: it finishes with no recovery and no note of one.
    let (run, _) = run_from_one(&mut BrokenJacobian, 1.0, Method::Automatic);
    let run = run.expect("DP5 runs");
    assert_eq!(run.solver, SolverKind::DormandPrince);
    assert!(!run.method_reason.unwrap().contains("recovered"));
    // RODAS4 requested: it fails at the break, BDF fails there too, DP5 finishes.
    let (run, _) = run_from_one(&mut BrokenJacobian, 1.0, Method::Rodas);
    let run = run.expect("DP5 finishes");
    assert_eq!(run.solver, SolverKind::DormandPrince);
    let reason = run.method_reason.unwrap();
    assert!(
        reason.starts_with("rodas4: requested; recovered: rodas4:"),
        "{reason}"
    );
    assert!(
        reason.contains("; bdf from t = ") && reason.contains("; dopri5 from t = "),
        "{reason}"
    );
}

#[test]
fn a_problem_no_method_can_pass_names_every_method_and_the_time_reached() {
    let (run, _) = run_from_one(&mut BlowUp, 2.0, Method::Bdf);
    let error = run.expect_err("y = 1/(1 − t) cannot be continued past t = 1");
    let OdeError::AllMethodsFailed {
        time,
        end_time,
        failures,
        ..
    } = &error
    else {
        panic!("expected AllMethodsFailed, got {error}");
    };
    assert_eq!(*end_time, 2.0);
    // Each method's steps shrink with the blow-up until the floor (2e-12 s); the last
    // accepted state is where y is so large that the step the tolerance allows is below
    // it, at most 1e-3 before the singularity (y ≥ 1e3).
    assert!(*time > 0.999 && *time < 1.0, "reached t = {time}");
    for name in ["bdf:", "rodas4:", "dopri5:"] {
        assert!(failures.contains(name), "{name} missing from: {failures}");
    }
    let message = error.to_string();
    assert!(
        message.starts_with("every integrator failed; reached t = 0.99"),
        "{message}"
    );
}
