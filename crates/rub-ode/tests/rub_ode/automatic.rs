//! `Method::Automatic` on a second-order system with a lightly damped high mode: it takes
//! RADAU5, says why in `method_reason`, and meets the tolerance against the exact solution;
//! with the same mode well damped the BDF/DP5 trial decides.

use rub_ode::{
    integrate, IntegratorOptions, Method, OdeSystem, SolverKind, AUTOMATIC_LIGHT_DAMPING,
};

use crate::common::{two_mode_jacobian, two_mode_rates, Nothing};

const SLOW: (f64, f64) = (1.0, 0.05);
const END_TIME: f64 = 3.0;
const INITIAL: [f64; 4] = [1.0, 1e-3, 0.0, 0.0];

/// Two decoupled oscillators `q̈_i + 2ζ_iω_i q̇_i + ω_i² q_i = 0` in the state
/// `(q₁, q₂, q̇₁, q̇₂)`: a slow one (`ω = 1`, the reference frequency) and a fast one.
struct Oscillators {
    modes: [(f64, f64); 2],
}

impl OdeSystem for Oscillators {
    fn dimension(&self) -> usize {
        4
    }
    fn rhs(&mut self, _time: f64, state: &[f64], derivative: &mut [f64]) {
        two_mode_rates(self.modes, state, derivative);
    }
    fn jacobian(&mut self, _time: f64, _state: &[f64], jacobian: &mut [f64]) -> bool {
        two_mode_jacobian(self.modes, jacobian);
        true
    }
    fn second_order(&self) -> Option<usize> {
        Some(2)
    }
    fn reference_frequency(&self, _time: f64, _state: &[f64]) -> Option<f64> {
        Some(self.modes[0].0)
    }
}

/// `q(t)` of an underdamped oscillator released from `q₀` at rest.
fn exact(q0: f64, (omega, zeta): (f64, f64), time: f64) -> f64 {
    let damped = omega * (1.0 - zeta * zeta).sqrt();
    q0 * (-zeta * omega * time).exp()
        * ((damped * time).cos() + zeta * omega / damped * (damped * time).sin())
}

fn automatic(fast: (f64, f64)) -> rub_ode::Integration {
    let options = IntegratorOptions {
        method: Method::Automatic,
        relative_tolerance: 1e-6,
        absolute_tolerance: 1e-9,
        ..IntegratorOptions::default()
    };
    let mut system = Oscillators {
        modes: [SLOW, fast],
    };
    integrate(&mut system, 0.0, &INITIAL, END_TIME, &options, &mut Nothing).unwrap()
}

/// The fast mode at ω = 1e4 rad/s with ζ = 1e-3 (ρ(J)/ω_ref = 1e4, stiff; ζ below
/// [`AUTOMATIC_LIGHT_DAMPING`]): RADAU5, with the mode's ζ and ω and BDF5's unstable band
/// (undamped `h·ω ∈ [0.71, 9.4]`, at ζ = 1e-3 [0.721, 9.384]) in the reason. The slow coordinate
/// matches the exact solution within rtol (amplitude 1): RADAU5's measured error is
/// 2.2e-9 (its order-5 steps hold each local error well inside rtol), so the bound has a
/// margin of about 450 and still lies far below the 1e-3 of an unstable or wrongly damped
/// run. The fast coordinate, 1e-3 and decayed by e^{−30}, is below atol.
#[test]
fn a_lightly_damped_high_mode_takes_radau5_and_says_why() {
    let run = automatic((1e4, 1e-3));
    assert_eq!(run.solver, SolverKind::Radau);
    let reason = run.method_reason.expect("automatic gives its reason");
    assert!(reason.starts_with("radau5: stiffness ratio"), "{reason}");
    assert!(
        reason.contains("ζ = 1.000e-3 at ω = 1.000e4 rad/s"),
        "{reason}"
    );
    assert!(
        reason.contains(&format!("< {AUTOMATIC_LIGHT_DAMPING}")),
        "{reason}"
    );
    assert!(reason.contains("h·ω ∈ [0.721, 9.384]"), "{reason}");
    let slow = exact(INITIAL[0], SLOW, END_TIME);
    assert!(
        (run.state[0] - slow).abs() < 1e-6,
        "{} vs {slow}",
        run.state[0]
    );
    assert!(run.state[1].abs() < 1e-9, "{}", run.state[1]);
}

/// The same mode with ζ = 0.2 (above [`AUTOMATIC_LIGHT_DAMPING`], BDF3 stable on it): no
/// RADAU5; the reason gives the ratio it was compared with.
#[test]
fn a_well_damped_high_mode_leaves_the_choice_to_the_trial() {
    let run = automatic((1e4, 0.2));
    assert_ne!(run.solver, SolverKind::Radau);
    let reason = run.method_reason.expect("automatic gives its reason");
    assert!(
        reason.contains(&format!(
            "lightest high mode ζ = 2.000e-1 >= {AUTOMATIC_LIGHT_DAMPING}"
        )),
        "{reason}"
    );
    assert!(reason.contains("trial to t ="), "{reason}");
}
