//! black-case-a (physics.md §2.1) as the dynamics bench and the compiled-peer counts build
//! it: compliant contact k_c = 400, fixed α = 1 s/m, tanh friction v_ε = 1e-3·ΩR, μ = 0.3,
//! integrated at rtol 1e-8, atol 1e-10 from the state 400 time units after the
//! rigid-contact rolling orbit.

use num_complex::Complex64;
use rub_analytic::reference::{self, BLACK_CASE_A};
use rub_dynamics::{
    circular_orbit_state, simulate, ContactLaw, EquationsOfMotion, FrictionLaw, IntegratorOptions,
    Method, ModelOptions, NormalDamping, NormalLaw, NullObserver, Reduction, SimulationSettings,
    SpinProfile,
};

/// Contact radius `R` (the slip speed is `ΩR`).
pub const RADIUS: f64 = BLACK_CASE_A.radius;

/// The model at spin `spin`.
pub fn model(spin: f64) -> EquationsOfMotion {
    model_with(
        spin,
        FrictionLaw::Tanh {
            slip_scale: 1e-3 * spin * RADIUS,
        },
    )
}

/// The model at spin `spin` with set-valued Coulomb friction (the stick–slip integrator's).
pub fn coulomb_model(spin: f64) -> EquationsOfMotion {
    model_with(spin, FrictionLaw::Coulomb)
}

/// The model at spin `spin` with the friction law `friction`.
pub fn model_with(spin: f64, friction: FrictionLaw) -> EquationsOfMotion {
    let system = reference::single_contact_system(&BLACK_CASE_A).unwrap();
    let law = ContactLaw::new(
        NormalLaw {
            stiffness: reference::BLACK_CASE_A_CONTACT_STIFFNESS,
            exponent: 1.0,
            damping: NormalDamping::FixedAlpha {
                alpha: reference::BLACK_CASE_A_CONTACT_ALPHA,
            },
        },
        friction,
    )
    .unwrap();
    EquationsOfMotion::new(
        &system,
        &ModelOptions {
            contact_laws: vec![law],
            unbalances: vec![],
            gravity: [0.0, 0.0],
            spin: SpinProfile::Constant { spin },
            reduction: Reduction::Full,
        },
    )
    .unwrap()
}

/// Rigid-contact rolling orbit at backward precession `w`.
pub fn rolling_state(model: &EquationsOfMotion, w: f64) -> Vec<f64> {
    let precession = -w;
    let rotor = Complex64::new(1.0 - precession * precession, 0.02 * precession);
    let stator = Complex64::new(4.0 - precession * precession, 0.08 * precession);
    let (displacement, velocity) = circular_orbit_state(
        4,
        &[(0, 1), (2, 3)],
        &[
            rotor.inv() * (rotor * stator / (rotor + stator)),
            -(stator.inv()) * (rotor * stator / (rotor + stator)),
        ],
        precession,
    );
    model.state_from_physical(&displacement, &velocity).unwrap()
}

/// The bench options (rtol 1e-8, atol 1e-10, samples every 0.05) with `method`.
pub fn method_options(method: Method) -> IntegratorOptions {
    IntegratorOptions {
        method,
        relative_tolerance: 1e-8,
        absolute_tolerance: 1e-10,
        sample_interval: 0.05,
        ..IntegratorOptions::default()
    }
}

/// `[start_time, end_time]` with `integrator`.
pub fn span(start_time: f64, end_time: f64, integrator: IntegratorOptions) -> SimulationSettings {
    SimulationSettings {
        start_time,
        end_time,
        integrator,
    }
}

/// The model and its state after settling 400 time units (DP5) from the rolling orbit at
/// `RCl·Ω`.
pub fn settled(spin: f64) -> (EquationsOfMotion, Vec<f64>) {
    let mut model = model(spin);
    let start = rolling_state(&model, RADIUS * spin);
    let report = simulate(
        &mut model,
        &start,
        &span(0.0, 400.0, method_options(Method::DormandPrince)),
        &mut NullObserver,
    )
    .unwrap();
    (model, report.final_state)
}

/// The Coulomb model and its state after settling 400 time units (the stick–slip
/// integrator, bench options) from the rolling orbit at `RCl·Ω`.
pub fn coulomb_settled(spin: f64) -> (EquationsOfMotion, Vec<f64>) {
    let mut model = coulomb_model(spin);
    let start = rolling_state(&model, RADIUS * spin);
    let report = simulate(
        &mut model,
        &start,
        &span(0.0, 400.0, method_options(Method::Automatic)),
        &mut NullObserver,
    )
    .unwrap();
    (model, report.final_state)
}
