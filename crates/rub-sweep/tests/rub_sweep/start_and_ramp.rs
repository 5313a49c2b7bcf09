//! The named start states and the ramp mode: the rolling orbit of a two-contact model
//! touches both bushings at their clearance with the requested phases and rolls
//! (`ω = −RCl·Ω`); the perturbed rest puts `d = perturbation` at the contact; a ramp sweep
//! analyses each segment's end with the spin inside the segment.

use crate::common;

use std::collections::BTreeSet;
use std::f64::consts::PI;

use common::*;
use rub_analytic::reference::TwoBushingRotor;
use rub_dynamics::{
    ContactLaw, ContactState, EquationsOfMotion, FrictionLaw, NormalDamping, NormalLaw, Regime,
    SpinProfile,
};
use rub_sweep::{
    initial_state, run_map, MapPlan, NullSink, SettleSettings, StartState, SweepCase, SweepMode,
};

fn contact_states(case: &SweepCase, start: &StartState, spin: f64) -> Vec<ContactState> {
    let mut model = EquationsOfMotion::new(
        &case.system,
        &case.model_options(SpinProfile::Constant { spin }),
    )
    .unwrap();
    let state = initial_state(case, start, &model, spin).unwrap();
    let mut out = vec![ContactState::default(); model.n_contacts()];
    model.contact_states(0.0, &state, &mut out);
    out
}

#[test]
fn the_rolling_start_touches_every_contact_at_its_clearance_and_rolls() {
    let rotor = TwoBushingRotor::centred_example();
    let law = ContactLaw::new(
        NormalLaw {
            stiffness: 1e8,
            exponent: 1.0,
            damping: NormalDamping::Undamped,
        },
        FrictionLaw::Tanh { slip_scale: 1e-4 },
    )
    .unwrap();
    let case = SweepCase {
        system: rotor.system().unwrap(),
        contact_laws: vec![law, law],
        unbalances: vec![],
        gravity: [0.0, 0.0],
        reduction: rub_dynamics::Reduction::Full,
        integrator: integrator(1e-6),
    };
    let spin = 2.0;
    let ratio = rotor.radius / rotor.clearance;
    for phase in [0.0, PI] {
        let states = contact_states(
            &case,
            &StartState::Rolling {
                phases: vec![0.0, phase],
            },
            spin,
        );
        for (idx, state) in states.iter().enumerate() {
            assert!(
                (state.displacement.norm() - rotor.clearance).abs() < 1e-12 * rotor.clearance,
                "contact {idx}: |d| = {}",
                state.displacement.norm()
            );
            // ω = Im(ḋ/d) = −RCl·Ω, and no slip.
            let precession = (state.velocity / state.displacement).im;
            assert!((precession + ratio * spin).abs() < 1e-9 * ratio * spin);
            assert!(state.slip_velocity.abs() < 1e-9 * spin * rotor.radius);
        }
        let relative = (states[1].displacement / states[0].displacement).arg();
        assert!(
            ((relative - phase + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-9,
            "phase {relative} vs {phase}"
        );
    }
    // Wrong number of phases is refused with the counts.
    let model = EquationsOfMotion::new(
        &case.system,
        &case.model_options(SpinProfile::Constant { spin }),
    )
    .unwrap();
    let error = initial_state(
        &case,
        &StartState::Rolling { phases: vec![0.0] },
        &model,
        spin,
    )
    .unwrap_err();
    assert_eq!(
        error,
        "rolling start: 1 phases given, the model has 2 contacts"
    );
}

#[test]
fn rest_with_a_perturbation_displaces_the_contact_and_stays_out_of_contact() {
    let case = cheap_builder(
        &MapPlan::new(vec![], cheap_settings(vec![0.025], vec![]))
            .unwrap()
            .grid_point(0),
    )
    .unwrap();
    let states = contact_states(
        &case,
        &StartState::Rest {
            perturbation: 0.3,
            imperfection: 0.0,
        },
        0.025,
    );
    assert!((states[0].displacement.re - 0.3).abs() < 1e-15);
    assert_eq!(states[0].displacement.im, 0.0);
    assert_eq!(states[0].velocity.norm(), 0.0);
    // Nothing forces this rotor: from a perturbation inside the clearance it never touches.
    let mut settings = cheap_settings(vec![0.024, 0.028], vec![]);
    settings.start = StartState::Rest {
        perturbation: 0.3,
        imperfection: 0.0,
    };
    let jobs = MapPlan::new(vec![], settings)
        .unwrap()
        .jobs(&cheap_builder)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    assert!(results[0]
        .speeds
        .iter()
        .all(|s| s.regime == Regime::NoContact));
}

#[test]
fn a_ramp_sweep_analyses_each_segment_end() {
    let mut settings = cheap_settings(vec![0.024, 0.026, 0.028], vec![]);
    settings.mode = SweepMode::Ramp {
        ramp_rate: 1e-4,
        initial_settle: SettleSettings {
            min_settle_time: 10.0,
            max_settle_time: 30.0,
            check_window: 10.0,
            stationarity_tolerance: 1e-3,
        },
    };
    let jobs = MapPlan::new(vec![], settings)
        .unwrap()
        .jobs(&cheap_builder)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let sweep = &results[0];
    assert!(sweep.is_complete(), "{:?}", sweep.failure);
    assert_eq!(sweep.speeds.len(), 3);
    for (idx, speed) in sweep.speeds.iter().enumerate().skip(1) {
        // Segment of 0.002/1e-4 = 20 s; the last 10 s span Ω ∈ [spin − 0.001, spin].
        assert!(
            (speed.settle_time - 20.0).abs() < 1e-9,
            "{}",
            speed.settle_time
        );
        assert!(!speed.stationary);
        assert!(
            speed.mean_spin < speed.spin && speed.mean_spin > speed.spin - 1e-3,
            "speed {idx}: mean spin {}",
            speed.mean_spin
        );
        assert_eq!(
            speed.regime,
            Regime::Whirl,
            "speed {idx}: {:?}",
            speed.contacts[0]
        );
    }
}
