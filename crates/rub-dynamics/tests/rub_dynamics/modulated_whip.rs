//! Modulated (stick–slip) whip, physics.md §4: a whip window in which a contact rolls on
//! part of its samples is `Regime::ModulatedWhip` with that share as its rolling
//! fraction; a circular whip (constant slip) rolls on none and stays `Regime::Whip`; a
//! share below the 1 % threshold stays whip. Synthetic windows with known shares, so the
//! expected fractions are exact.

use num_complex::Complex64;
use rub_dynamics::{
    analyse, evaluate_contact, ContactGeometry, ContactKinematics, ContactLaw, ContactRegime,
    ContactState, FrictionLaw, NormalDamping, Recorder, Regime, MODULATED_WHIP_ROLLING_FRACTION,
};

use crate::common;

const SPIN: f64 = 0.03;
const SLIP_SCALE: f64 = 1e-3;

fn law() -> ContactLaw {
    let friction = FrictionLaw::Tanh {
        slip_scale: SLIP_SCALE,
    };
    common::penalty_law(400.0, 1.0, NormalDamping::Undamped, friction)
}

fn geometry() -> ContactGeometry {
    ContactGeometry {
        radius: 50.0,
        clearance: 1.0,
        friction_coefficient: 0.3,
    }
}

/// A window of `n` samples in full contact (`|d| = 1.01 C`, backward precession `ω`)
/// whose first `sticking` samples have zero slip and the others slip at `10 v_ε`
/// (`u = tanh 10`, past the cone). The tangential rate is chosen so that `v` of §1 is
/// that slip: `v = Im(ḋ conj u) + ΩR`.
fn window(n: usize, sticking: usize, precession: f64) -> Recorder {
    let (law, geometry) = (law(), geometry());
    let radius = 1.01;
    let mut recorder = Recorder::new(1, vec![]);
    recorder.contacts = vec![Vec::new()];
    for sample in 0..n {
        let slip = if sample < sticking {
            0.0
        } else {
            10.0 * SLIP_SCALE
        };
        let tangential = slip - SPIN * geometry.radius;
        let angle = precession * sample as f64 * 0.05;
        let direction = Complex64::from_polar(1.0, angle);
        let displacement = radius * direction;
        let velocity = Complex64::new(0.0, tangential) * direction;
        let kinematics = ContactKinematics {
            displacement: [displacement.re, displacement.im],
            velocity: [velocity.re, velocity.im],
            spin: SPIN,
            bristle: 0.0,
        };
        let response = evaluate_contact(&law, &geometry, &kinematics);
        assert!((response.slip_velocity - slip).abs() < 1e-12);
        recorder.times.push(sample as f64 * 0.05);
        recorder.spins.push(SPIN);
        recorder.contacts[0].push(ContactState::new(&kinematics, &response));
    }
    recorder
}

#[test]
fn a_whip_that_sticks_on_part_of_its_samples_is_a_modulated_whip() {
    // 30 % of 200 samples stick: the mean slip (7 v_ε) is past 2.3 v_ε, so the contact
    // slips on the mean, and the system is a whip that sticks on 30 % of its samples.
    let recorder = window(200, 60, -1.5);
    let analysis = analyse(&recorder, &[geometry()], &[law()], 0.0, 1e9).unwrap();
    let contact = &analysis.contacts[0];
    assert_eq!(contact.regime, ContactRegime::SlippingForward);
    assert_eq!(contact.rolling_fraction, 0.3);
    assert_eq!(analysis.regime, Regime::ModulatedWhip);
    assert_eq!(analysis.regime.name(), "modulated whip");
}

#[test]
fn a_circular_whip_and_a_lone_sticking_sample_stay_whip() {
    for (sticking, fraction) in [(0, 0.0), (1, 1.0 / 200.0)] {
        let recorder = window(200, sticking, -1.5);
        let analysis = analyse(&recorder, &[geometry()], &[law()], 0.0, 1e9).unwrap();
        assert_eq!(analysis.contacts[0].rolling_fraction, fraction);
        assert!(fraction < MODULATED_WHIP_ROLLING_FRACTION);
        assert_eq!(analysis.regime, Regime::Whip, "{sticking} sticking samples");
    }
}
