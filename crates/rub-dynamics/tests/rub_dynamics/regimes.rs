//! The contact and system states of physics.md §4 and the signed spin torque of §1:
//!
//! * black-case-a 2 % inside each edge of its (compliant-contact) whirl window, from the
//!   rolling start, rolls for `v_ε = 10⁻⁴, 10⁻³, 10⁻²·ΩR` (the label must not depend on
//!   `v_ε`), at `ω = −ΩR/|d|` to 10⁻³ where the creep allows it;
//! * a contact slipping backward drives the spin, one slipping forward brakes it, with the
//!   known torque `±RμN` (the contact law alone, and through the analysis);
//! * a two-contact model where only one contact touches and rolls is single-contact whirl;
//! * the system table of §4 on every combination that names a state.

use crate::common;

use common::*;
use num_complex::Complex64;
use rub_dynamics::{
    analyse, evaluate_contact, rolling_slip_scales, ContactGeometry, ContactKinematics,
    ContactRegime, ContactState, FrictionLaw, Method, NormalDamping, Recorder, Reduction, Regime,
    RunAnalysis,
};
use rub_model::{Body, ContactStation, Support, System};

/// The compliant-contact whirl edge at backward precession `W` (a root of `P`): with
/// receptance `H = 1/D_r + 1/D_s` the single-contact balance `(−N + iF)H − N/k_c = C`
/// gives `F/N = Im H/Re H` (so the cone edges are the rigid ones, independent of `k_c`)
/// and `N = −C/(|H|²/Re H + 1/k_c)`; the edge spin is `Ω = W(C + N/k_c)/R`.
fn compliant_edge_spin(backward_precession: f64) -> f64 {
    let precession = -backward_precession;
    let rotor = dynamic_stiffness(ROTOR_STIFFNESS, ROTOR_MASS, ROTOR_DAMPING, precession);
    let stator = dynamic_stiffness(STATOR_STIFFNESS, STATOR_MASS, STATOR_DAMPING, precession);
    let receptance = 1.0 / rotor + 1.0 / stator;
    let normal = -CLEARANCE / (receptance.norm_sqr() / receptance.re + 1.0 / CONTACT_STIFFNESS);
    backward_precession * (CLEARANCE + normal / CONTACT_STIFFNESS) / RADIUS
}

fn run_black(spin: f64, slip_fraction: f64) -> RunAnalysis {
    let mut model = black_case_a(spin, tanh_friction(slip_fraction, spin));
    let state = black_rolling_state(&model, RADIUS / CLEARANCE * spin);
    let end_time = 600.0;
    // BDF: its cost barely depends on the friction slope (docs/dynamics.md).
    let integrator = sampled(Method::Bdf, 1e-8, 1e-10, 0.05);
    // Window [0.6 T, T] as in black_case_a.rs: the start-up transient is below 1e-3 of
    // itself by 360 time units.
    let window = (0.6 * end_time, end_time);
    simulate_window(&mut model, &state, integrator, vec![], window).0
}

#[test]
fn rolling_orbits_near_both_window_edges_are_whirl_for_every_slip_scale() {
    // The compliant window (k_c = 400), computed below; 2 % inside each edge the
    // orbit uses 65 % (lower) and 70 % (upper) of the friction limit. The old test (slip
    // ratio < 1e-3) called these orbits whip at v_ε = 1e-2·ΩR (creep 7.7e-3 and 8.7e-3)
    // and, closer to the edges, at 1e-3·ΩR too. At 1.5 % inside the lower edge the
    // v_ε = 1e-2·ΩR run loses contact: its creep (0.9 %) slows the precession towards the
    // edge, so that orbit is not the same orbit (measured; the 1e-4 and 1e-3 runs roll).
    let lower = compliant_edge_spin(LOWER_ROOT);
    let upper = compliant_edge_spin(WHIP_ROOT);
    // The same edges as the receptance solver's (rub-analytic): 1e-5 of ~0.03 covers this
    // fixed-point estimate of |d|.
    let (low, high) = rub_analytic::reference::BLACK_CASE_A_COMPLIANT_SPIN_WINDOW;
    assert!((lower - low).abs() < 1e-5 && (upper - high).abs() < 1e-5);
    for spin in [lower * 1.02, upper * 0.98] {
        for slip_fraction in [1e-4, 1e-3, 1e-2] {
            let analysis = run_black(spin, slip_fraction);
            let contact = analysis.contacts[0];
            assert_eq!(
                contact.regime,
                ContactRegime::Rolling,
                "Ω {spin}, v_ε {slip_fraction}·ΩR: {contact:?}"
            );
            assert_eq!(analysis.regime, Regime::Whirl);
            let rolling = -spin * RADIUS / contact.displacement.mean;
            let error = ((contact.mean_precession - rolling) / rolling).abs();
            // The tanh law creeps at v = v_ε atanh(u) (physics.md §3), so the precession is
            // −(ΩR − v)/|d|: its error is (v_ε/ΩR)·atanh(u) ≈ 0.8e-3·(v_ε/1e-3ΩR) here.
            let creep = slip_fraction * contact.friction_utilisation.atanh();
            if slip_fraction <= 1e-3 {
                assert!(
                    error < 1e-3,
                    "Ω {spin}, v_ε {slip_fraction}: error {error:e}"
                );
            } else {
                // 1e-2·ΩR: the creep itself is ~1e-2, so ω = −ΩR/|d| to 1e-3 is impossible
                // for any rolling orbit; check instead that the error is the creep, to
                // 10 % (the utilisation varies by less over the orbit).
                assert!(
                    ((error - creep) / creep).abs() < 0.1,
                    "Ω {spin}: error {error:e}, creep {creep:e}"
                );
            }
            // The utilisation is the orbit's (analytic 0.647 / 0.700 at 2 % inside), not
            // v_ε's, while the creep is small; at 1e-2·ΩR the creep itself slows the
            // precession by 1 %, moving the orbit towards the lower edge (measured u = 0.81
            // there), still inside the cone.
            if slip_fraction <= 1e-3 {
                assert!(
                    (0.6..0.75).contains(&contact.friction_utilisation),
                    "Ω {spin}, v_ε {slip_fraction}: u {}",
                    contact.friction_utilisation
                );
            }
            // Friction on a rolling contact with Ω > 0 and backward precession: F_t < 0,
            // so it brakes the spin.
            assert!(analysis.spin_torque < 0.0);
        }
    }
}

#[test]
fn backward_slip_drives_the_spin_forward_slip_brakes_it() {
    // A contact pressed in by δ = 1e-3 (N = kδ = 0.4, no damping) with the rotor surface
    // sliding ±0.5 m/s relative to the stator (Ω R = 0.5, tangential ḋ = 0 or −1): tanh
    // with v_ε = 1e-6 is saturated (tanh(5e5) = 1), so F_t = −μN sgn(v) and the spin torque
    // sgn(Ω) R F_t is exactly ∓RμN.
    let friction = FrictionLaw::Tanh { slip_scale: 1e-6 };
    let law = penalty_law(CONTACT_STIFFNESS, 1.0, NormalDamping::Undamped, friction);
    let geometry = ContactGeometry {
        radius: 0.05,
        clearance: 1.0,
        friction_coefficient: 0.3,
    };
    let expected = geometry.radius * 0.3 * CONTACT_STIFFNESS * 1e-3;
    let spin = 10.0;
    let torque = |tangential_rate: f64, spin: f64| {
        let response = evaluate_contact(
            &law,
            &geometry,
            &ContactKinematics {
                displacement: [1.001, 0.0],
                velocity: [0.0, tangential_rate],
                spin,
                bristle: 0.0,
            },
        );
        (
            response.slip_velocity,
            response.spin_torque,
            response.drag_torque,
        )
    };
    let (forward_slip, forward, forward_drag) = torque(0.0, spin);
    let (backward_slip, backward, backward_drag) = torque(-1.0, spin);
    assert!((forward_slip - 0.5).abs() < 1e-12 && (backward_slip + 0.5).abs() < 1e-12);
    assert!(
        (forward + expected).abs() < 1e-12,
        "forward {forward} vs −{expected}"
    );
    assert!(
        (backward - expected).abs() < 1e-12,
        "backward {backward} vs {expected}"
    );
    // The magnitude is the same either way: the drag torque loses the sign.
    assert!((forward_drag - backward_drag).abs() < 1e-12);
    // Spinning the other way (Ω < 0), the same friction force brakes what it drove.
    let (_, reversed, _) = torque(-1.0, -spin);
    assert!(reversed * backward < 0.0);

    // Through the analysis: a steady window of each, labelled by slip direction.
    for (tangential_rate, state, sign) in [
        (0.0, ContactRegime::SlippingForward, -1.0),
        (-1.0, ContactRegime::SlippingBackward, 1.0),
    ] {
        let mut recorder = Recorder::new(1, vec![]);
        recorder.contacts = vec![Vec::new()];
        for sample in 0..64 {
            let time = sample as f64 * 0.01;
            let kinematics = ContactKinematics {
                displacement: [1.001, 0.0],
                velocity: [0.0, tangential_rate],
                spin,
                bristle: 0.0,
            };
            let response = evaluate_contact(&law, &geometry, &kinematics);
            recorder.times.push(time);
            recorder.spins.push(spin);
            recorder.contacts[0].push(ContactState::new(&kinematics, &response));
        }
        let analysis = analyse(&recorder, &[geometry], &[law], 0.0, 1.0).unwrap();
        assert_eq!(analysis.contacts[0].regime, state);
        assert_eq!(analysis.regime, Regime::Whip);
        assert!((analysis.spin_torque - sign * expected).abs() < 1e-12);
    }
}

/// Synthetic steady contact states: `N`, utilisation `u` (F_t = −μNu·sgn v), slip `v`.
fn steady(normal: f64, utilisation: f64, slip: f64, clearance: f64, open: bool) -> ContactState {
    let friction = -0.3 * normal * utilisation * slip.signum();
    ContactState {
        displacement: Complex64::new(if open { 0.5 * clearance } else { clearance }, 0.0),
        velocity: Complex64::new(0.0, -1.0),
        penetration: if open { -0.5 * clearance } else { 0.0 },
        penetration_rate: 0.0,
        normal_force: if open { 0.0 } else { normal },
        friction_force: if open { 0.0 } else { friction },
        slip_velocity: slip,
        drag_torque: 0.0,
        spin_torque: 0.0,
        bristle: 0.0,
    }
}

#[test]
fn the_rolling_rule_is_the_friction_cone_not_a_slip_ratio() {
    // A tanh contact carrying u = 0.9 creeps at v = v_ε atanh(0.9) = 1.47 v_ε: rolling for
    // every v_ε, though its slip ratio is 1.5e-2 at v_ε = 1e-2 ΩR. The same contact on the
    // cone (u = 0.999, v = 3.8 v_ε) slips, and so does one inside the cone whose slip is far
    // above its creep (linear-saturated, v = 5 v_ε, u capped at 1).
    let surface_speed = 1.0;
    let geometry = ContactGeometry {
        radius: 1.0,
        clearance: 1.0,
        friction_coefficient: 0.3,
    };
    let label = |friction: FrictionLaw, utilisation: f64, slip: f64| {
        let law = black_contact_law(friction);
        let mut recorder = Recorder::new(1, vec![]);
        recorder.contacts = vec![Vec::new()];
        for sample in 0..32 {
            recorder.times.push(sample as f64);
            recorder.spins.push(surface_speed);
            recorder.contacts[0].push(steady(2.0, utilisation, slip, 1.0, false));
        }
        analyse(&recorder, &[geometry], &[law], 0.0, 31.0)
            .unwrap()
            .contacts[0]
            .regime
    };
    for slip_scale in [1e-4, 1e-3, 1e-2] {
        let tanh = FrictionLaw::Tanh { slip_scale };
        let creep = slip_scale * 0.9_f64.atanh();
        assert_eq!(label(tanh, 0.9, creep), ContactRegime::Rolling);
        assert_eq!(label(tanh, 0.9, -creep), ContactRegime::Rolling);
        let on_cone = slip_scale * 0.999_f64.atanh();
        assert_eq!(label(tanh, 0.999, on_cone), ContactRegime::SlippingForward);
        assert_eq!(
            label(tanh, 0.999, -on_cone),
            ContactRegime::SlippingBackward
        );
        let saturated = FrictionLaw::LinearSaturated { slip_scale };
        assert_eq!(
            label(saturated, 0.9, 0.9 * slip_scale),
            ContactRegime::Rolling
        );
        assert_eq!(
            label(saturated, 1.0, 5.0 * slip_scale),
            ContactRegime::SlippingForward
        );
    }
    // The slip bound of the rule is the tanh creep at the cone margin.
    assert!((rolling_slip_scales() - 0.98_f64.atanh()).abs() < 1e-15);
}

#[test]
fn the_system_state_table() {
    use ContactRegime::*;
    for (contacts, system) in [
        (vec![Open, Open], Regime::NoContact),
        (vec![Rolling, Intermittent], Regime::IntermittentRub),
        (vec![Rolling, Rolling], Regime::Whirl),
        (vec![Rolling], Regime::Whirl),
        (vec![Rolling, Open], Regime::SingleContactWhirl),
        (vec![Open, Rolling], Regime::SingleContactWhirl),
        (vec![Rolling, SlippingForward], Regime::Mixed),
        (vec![SlippingBackward, Rolling], Regime::Mixed),
        (vec![SlippingForward, SlippingBackward], Regime::Whip),
        (vec![SlippingForward, Open], Regime::Whip),
        (vec![SlippingForward], Regime::Whip),
    ] {
        assert_eq!(Regime::of_contacts(&contacts), system, "{contacts:?}");
    }
}

#[test]
fn one_contact_rolling_and_the_other_open_is_single_contact_whirl() {
    // Black-case-a with a second contact station at the same place but a clearance of 10:
    // the orbit (|d| ≈ 1.002) never reaches it, the first contact rolls at Ω = 0.025.
    let mut rotor = Body::point_mass("rotor", ROTOR_MASS).unwrap();
    rotor
        .add_support(0.0, Support::isotropic(ROTOR_STIFFNESS, ROTOR_DAMPING))
        .unwrap();
    let mut stator = Body::point_mass("stator", STATOR_MASS).unwrap();
    stator
        .add_support(0.0, Support::isotropic(STATOR_STIFFNESS, STATOR_DAMPING))
        .unwrap();
    let station = |name: &str, clearance: f64| ContactStation {
        name: name.into(),
        rotor_station: 0.0,
        stator_station: 0.0,
        radius: RADIUS,
        clearance,
        friction_coefficient: FRICTION,
    };
    let system = System::new(
        rotor,
        stator,
        vec![],
        vec![station("near", CLEARANCE), station("far", 10.0 * CLEARANCE)],
    )
    .unwrap();
    let spin = 0.025;
    let law = black_contact_law(tanh_friction(1e-3, spin));
    let mut model = constant_spin_model(&system, vec![law, law], spin, Reduction::Full);
    let state = black_rolling_state(&model, RADIUS / CLEARANCE * spin);
    let integrator = sampled(Method::Bdf, 1e-8, 1e-10, 0.05);
    let (analysis, _) = simulate_window(&mut model, &state, integrator, vec![], (360.0, 600.0));
    assert_eq!(analysis.contacts[0].regime, ContactRegime::Rolling);
    assert_eq!(analysis.contacts[1].regime, ContactRegime::Open);
    assert_eq!(analysis.regime, Regime::SingleContactWhirl);
    // One contact touches: no frequency-locking statement.
    assert_eq!(analysis.precession_locked, None);
}

#[test]
fn contacts_precessing_at_two_frequencies_are_flagged() {
    // Two contacts in full contact on circular orbits |d| = C at ω₁ = −1.0 and ω₂ (a
    // synthetic pair: every two-contact case of docs/study.md precesses at one frequency):
    // locked iff |ω₁ − ω₂| ≤ 10⁻² max|ω|.
    let geometry = ContactGeometry {
        radius: 1.0,
        clearance: 1.0,
        friction_coefficient: 0.3,
    };
    let law = black_contact_law(FrictionLaw::Tanh { slip_scale: 1e-3 });
    let window = |second: f64| {
        let mut recorder = Recorder::new(1, vec![]);
        recorder.contacts = vec![Vec::new(), Vec::new()];
        for sample in 0..2000 {
            let time = sample as f64 * 0.01;
            recorder.times.push(time);
            recorder.spins.push(0.5);
            for (idx, precession) in [-1.0, second].into_iter().enumerate() {
                let displacement = Complex64::from_polar(1.0, precession * time);
                let slip = precession + 0.5;
                recorder.contacts[idx].push(ContactState {
                    displacement,
                    velocity: Complex64::new(0.0, precession) * displacement,
                    normal_force: 1.0,
                    friction_force: -0.3 * slip.signum(),
                    slip_velocity: slip,
                    ..ContactState::default()
                });
            }
        }
        analyse(&recorder, &[geometry, geometry], &[law, law], 0.0, 20.0).unwrap()
    };
    let locked = window(-1.0);
    assert_eq!(locked.precession_locked, Some(true));
    assert!(locked.precession_spread.unwrap() < 1e-12);
    let near = window(-1.005);
    assert_eq!(near.precession_locked, Some(true));
    let two = window(-1.3);
    assert_eq!(two.precession_locked, Some(false));
    assert!((two.precession_spread.unwrap() - 0.3 / 1.3).abs() < 1e-9);
    assert!((two.contacts[1].mean_precession + 1.3).abs() < 1e-9);
}
