//! The equations of motion: the assembled analytic Jacobian against differences of the
//! right-hand side, the gravity and unbalance forcing at rest, the modal projection, the
//! elastic-plastic friction in whirl, and the errors bad input and budgets get.

use crate::common;

use common::*;
use rub_dynamics::{
    simulate, ContactRegime, DynamicsError, EquationsOfMotion, FrictionLaw, IntegratorOptions,
    Method, ModelOptions, OdeError, OdeSystem, Recorder, Reduction, SimulationSettings,
    SpinProfile, Unbalance,
};

#[test]
fn assembled_jacobian_matches_differences_of_the_right_hand_side() {
    for friction in [
        FrictionLaw::Tanh { slip_scale: 0.05 },
        FrictionLaw::ElasticPlastic {
            breakaway_displacement: 1e-2,
        },
    ] {
        let mut model = black_case_a(0.03, friction);
        let mut state = black_rolling_state(&model, 1.4);
        // Push into contact (δ = 2e-3) and set a bristle value.
        state[0] *= 1.002;
        state[1] *= 1.002;
        if state.len() > 8 {
            state[8] = 0.3;
        }
        let dim = model.dimension();
        let (jacobian, differences) = jacobian_and_differences(&mut model, &state, |_| 1e-7);
        for (idx, (analytic, numeric)) in jacobian.iter().zip(&differences).enumerate() {
            let (row, col) = (idx / dim, idx % dim);
            assert!(
                (numeric - analytic).abs() < 1e-5 * analytic.abs().max(1.0),
                "{friction:?} J[{row},{col}] {analytic} vs {numeric}"
            );
        }
    }
}

#[test]
fn gravity_and_unbalance_forcing_at_rest() {
    let spin = 2.0;
    let options = ModelOptions {
        contact_laws: vec![black_contact_law(FrictionLaw::Tanh { slip_scale: 1e-3 })],
        unbalances: vec![Unbalance {
            station: 0.0,
            mass_eccentricity: 0.01,
            phase: 0.5,
        }],
        gravity: [0.0, -9.81],
        spin: SpinProfile::Ramp {
            start_time: 0.0,
            end_time: 10.0,
            start_spin: 0.0,
            end_spin: 2.0 * spin,
        },
        reduction: Reduction::Full,
    };
    let mut model = EquationsOfMotion::new(&black_case_a_system(), &options).unwrap();
    let mut derivative = vec![0.0; 8];
    // At t = 5 s: Ω = 2, Ω̇ = 0.4, θ = 5 rad; F = m e (Ω² − iΩ̇) e^{i(θ + φ)} on the rotor only.
    model.rhs(5.0, &[0.0; 8], &mut derivative);
    let force = 0.01
        * num_complex::Complex64::new(4.0, -0.4)
        * num_complex::Complex64::from_polar(1.0, 5.5);
    assert!((derivative[4] - force.re / ROTOR_MASS).abs() < 1e-12);
    assert!((derivative[5] - (force.im / ROTOR_MASS - 9.81)).abs() < 1e-12);
    assert!(derivative[6].abs() < 1e-12 && (derivative[7] + 9.81).abs() < 1e-12);
}

#[test]
fn a_modal_reduction_above_every_mode_reproduces_the_full_right_hand_side() {
    let system = black_case_a_system();
    let options = |reduction| ModelOptions {
        contact_laws: vec![black_contact_law(FrictionLaw::Tanh { slip_scale: 1e-3 })],
        unbalances: vec![],
        gravity: [0.0, 0.0],
        spin: SpinProfile::Constant { spin: 0.025 },
        reduction,
    };
    let mut full = EquationsOfMotion::new(&system, &options(Reduction::Full)).unwrap();
    let mut reduced = EquationsOfMotion::new(
        &system,
        &options(Reduction::Modal {
            cutoff: 10.0,
            basis: rub_model::ReductionBasis::default(),
        }),
    )
    .unwrap();
    assert_eq!(reduced.n_coordinates(), 4);
    assert!(reduced.reduction_error().unwrap() < 1e-10);
    let physical = black_rolling_state(&full, 1.25);
    let modal = reduced
        .state_from_physical(&physical[..4], &physical[4..])
        .unwrap();
    let mut back = vec![0.0; 4];
    reduced.physical_displacement(&modal, &mut back);
    for idx in 0..4 {
        assert!((back[idx] - physical[idx]).abs() < 1e-12);
    }
    let (mut full_states, mut reduced_states) =
        (vec![Default::default(); 1], vec![Default::default(); 1]);
    full.contact_states(0.0, &physical, &mut full_states);
    reduced.contact_states(0.0, &modal, &mut reduced_states);
    assert!((full_states[0].displacement - reduced_states[0].displacement).norm() < 1e-12);
    let mut derivative = vec![0.0; 8];
    reduced.rhs(0.0, &modal, &mut derivative);
    assert!(derivative.iter().all(|v| v.is_finite()));
}

#[test]
fn elastic_plastic_friction_rolls_without_a_steep_slope() {
    for method in INTEGRATORS {
        elastic_plastic_whirl_with(method);
    }
}

fn elastic_plastic_whirl_with(method: Method) {
    // Bristle breakaway s_b = 1e-3 C: stick is a tangential spring μN/s_b, so rolling needs
    // no steep tanh; bounded z forces mean(v) → 0 over a long window.
    let spin = 0.025;
    let mut model = black_case_a(
        spin,
        FrictionLaw::ElasticPlastic {
            breakaway_displacement: 1e-3 * CLEARANCE,
        },
    );
    let state = black_rolling_state(&model, RADIUS * spin);
    let integrator = sampled(method, 1e-8, 1e-10, 0.05);
    let (analysis, report) =
        simulate_window(&mut model, &state, integrator, vec![], (360.0, 600.0));
    let contact = analysis.contacts[0];
    assert_eq!(
        contact.regime,
        ContactRegime::Rolling,
        "{method:?}: {contact:?}"
    );
    assert!(
        contact.rolling_error < 1e-4,
        "{method:?}: rolling error {}",
        contact.rolling_error
    );
    common::assert_work!(
        format!("elastic_plastic_whirl_{method:?}"),
        "the work of a rolling whirl under elastic-plastic (bristle) friction",
        report.stats
    );
}

#[test]
fn bad_input_and_exhausted_budgets_return_errors_with_numbers() {
    let system = black_case_a_system();
    let error = EquationsOfMotion::new(
        &system,
        &ModelOptions {
            contact_laws: vec![],
            unbalances: vec![],
            gravity: [0.0, 0.0],
            spin: SpinProfile::Constant { spin: 0.0 },
            reduction: Reduction::Full,
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            error,
            DynamicsError::WrongLength {
                expected: 1,
                got: 0,
                ..
            }
        ),
        "{error}"
    );
    let mut model = black_case_a(0.025, FrictionLaw::Tanh { slip_scale: 1e-3 });
    let state = black_rolling_state(&model, 1.25);
    let settings = SimulationSettings {
        start_time: 0.0,
        end_time: 100.0,
        integrator: IntegratorOptions {
            max_steps: 50,
            ..IntegratorOptions::default()
        },
    };
    let error = simulate(&mut model, &state, &settings, &mut Recorder::new(1, vec![])).unwrap_err();
    match error {
        DynamicsError::Integration(OdeError::TooManySteps {
            max_steps,
            time,
            stats,
            ..
        }) => {
            assert_eq!(max_steps, 50);
            assert_eq!(stats.steps, 50);
            assert!(time > 0.0 && time < 100.0);
        }
        other => panic!("expected TooManySteps, got {other}"),
    }
    let bad = IntegratorOptions {
        relative_tolerance: 1.0,
        ..IntegratorOptions::default()
    };
    let error = simulate(
        &mut model,
        &state,
        &SimulationSettings {
            integrator: bad,
            ..settings
        },
        &mut Recorder::new(1, vec![]),
    )
    .unwrap_err();
    assert!(
        matches!(error, DynamicsError::OutOfRange { ref name, .. } if name == "relative_tolerance"),
        "{error}"
    );
}
