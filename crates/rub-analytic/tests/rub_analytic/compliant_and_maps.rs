//! The compliant-contact option against its single-contact closed form, the region
//! maps as data, the region summary, and the errors of bad requests.

use std::f64::consts::PI;

use crate::common;

use rub_analytic::reference::{
    single_contact_system, TwoBushingRotor, BLACK_CASE_A, BLACK_CASE_A_COMPLIANT_SPIN_WINDOW,
    BLACK_CASE_A_CONTACT_STIFFNESS, BLACK_CASE_A_SPIN_WINDOW, BLACK_CASE_A_WHIP_ROOTS,
};
use rub_analytic::{
    analyse_regions, friction_precession_map, spin_map, whirl_point, AnalyticError, ContactLaw,
    FrictionPrecessionMapRequest, RegionRequest, RubModel, SpinMapRequest, WhipGrid,
};

fn case_a(law: ContactLaw) -> RubModel {
    RubModel::new(&single_contact_system(&BLACK_CASE_A).unwrap(), law).unwrap()
}

/// The whip searches of the maps: `W ∈ [0.05, 3.0]` on 200 points, 4 phases.
fn whip_grid() -> WhipGrid {
    WhipGrid {
        min_backward_precession: 0.05,
        max_backward_precession: 3.0,
        precession_points: 200,
        phase_points: 4,
    }
}

#[test]
fn compliant_contact_matches_its_closed_form_and_keeps_the_band_edges() {
    let stiffness = 50.0; // k_c = 12.5 k_s: a soft contact, so the correction is visible
    let compliant = case_a(ContactLaw::Linear { stiffness });
    for w in [0.5, 1.2, 1.8, 2.5] {
        // −N + iF = G (C + N/k_c), G = D_r D_s/(D_r + D_s): N = −C Re G/(1 + Re G/k_c).
        let omega = -w;
        let rotor = num_complex::Complex64::new(1.0 - omega * omega, 0.02 * omega);
        let stator = num_complex::Complex64::new(4.0 - omega * omega, 0.08 * omega);
        let g = rotor * stator / (rotor + stator);
        let normal = -g.re / (1.0 + g.re / stiffness);
        let friction = g.im * (1.0 + normal / stiffness);
        let point = whirl_point(&compliant, w, &[0.0]).unwrap();
        // A 2×2 real solve of O(1) numbers: 1e-12 relative.
        assert!((point.forces.normal_force[0] - normal).abs() < 1e-12 * normal.abs().max(1.0));
        assert!((point.forces.friction_force[0] - friction).abs() < 1e-12 * normal.abs().max(1.0));
        // Rolling at the compliant radius: Ω = W|d|/R, |d| = C + N/k_c.
        let displacement = 1.0 + normal / stiffness;
        assert!((point.forces.displacement_magnitude[0] - displacement).abs() < 1e-14);
        assert!((point.forces.spin - w * displacement / 50.0).abs() < 1e-15);
    }
    // F/N = −Im G/Re G does not depend on k_c for one contact without polar inertia, so
    // the band edges in W are those of the rigid contact (to the Brent tolerance) while
    // the spin windows stretch by |d|/C.
    let rigid = common::single_scan(&case_a(ContactLaw::Rigid), (0.05, 3.0), 300)
        .unwrap()
        .scan()
        .unwrap()
        .clone();
    let soft = common::single_scan(&compliant, (0.05, 3.0), 300)
        .unwrap()
        .scan()
        .unwrap()
        .clone();
    assert_eq!(rigid.bands.len(), soft.bands.len());
    for (a, b) in rigid.bands.iter().zip(&soft.bands) {
        assert!((a.upper.backward_precession - b.upper.backward_precession).abs() < 1e-11);
        assert!(b.upper.spin > a.upper.spin || b.upper.backward_precession == 3.0);
    }
}

#[test]
fn friction_precession_map_is_the_whirl_zone_and_its_whip_curves() {
    let model = case_a(ContactLaw::Rigid);
    let map = friction_precession_map(
        &model,
        &FrictionPrecessionMapRequest {
            friction_coefficients: vec![0.1, 0.3, 0.6],
            min_backward_precession: 0.05,
            max_backward_precession: 3.0,
            points: 500,
            phase_cases: vec![vec![0.0]],
            whip: Some(whip_grid()),
        },
    )
    .unwrap();
    // The μ = 0.3 row equals the whirl scan's admissibility, point by point.
    let scan = common::single_scan(&model, (0.05, 3.0), 500).unwrap();
    let scan = scan.scan().unwrap();
    for w_idx in 0..500 {
        assert_eq!(map.admissible(0, 1, w_idx), scan.admissible[w_idx]);
    }
    assert_eq!(map.admissible_grid(0).len(), 3 * 500);
    // Whip curves: at μ = 0.3 the three roots of case A; each root has μ_req(W) = μ.
    let at_point_three: Vec<f64> = map
        .whip_friction_coefficient
        .iter()
        .zip(&map.whip_backward_precession)
        .filter(|(mu, _)| **mu == 0.3)
        .map(|(_, w)| *w)
        .collect();
    assert_eq!(at_point_three.len(), 3);
    for (mu, w) in map
        .whip_friction_coefficient
        .iter()
        .zip(&map.whip_backward_precession)
    {
        let point = whirl_point(&model, *w, &[0.0]).unwrap();
        assert!(
            (point.required_friction - mu).abs() < 1e-9,
            "μ {mu} W {w}: {}",
            point.required_friction
        );
    }
}

#[test]
fn spin_map_gives_whirl_windows_and_whip_beyond() {
    let model = case_a(ContactLaw::Rigid);
    let map = spin_map(
        &model,
        &SpinMapRequest {
            min_spin: 0.005,
            max_spin: 0.06,
            points: 200,
            phases: vec![0.0],
            whip: whip_grid(),
        },
    )
    .unwrap();
    // The rigid window (physics.md §2.1, five figures: 1e-6 absolute), then a second one
    // from the third root, 2.11919/50 = 0.042384.
    let (low, high) = BLACK_CASE_A_SPIN_WINDOW;
    assert_eq!(map.whirl_windows.len(), 2);
    assert!((map.whirl_windows[0].min_spin - low).abs() < 1e-6);
    assert!((map.whirl_windows[0].max_spin - high).abs() < 1e-6);
    // Above the window, whip at the whip root W₁ with positive slip (five figures: 1e-5);
    // never below its onset spin.
    for ((spin, w), slip) in map
        .whip_spin
        .iter()
        .zip(&map.whip_backward_precession)
        .zip(&map.whip_min_slip_ratio)
    {
        assert!(*slip > 0.0 && *spin > w / 50.0);
    }
    assert!(map
        .whip_spin
        .iter()
        .zip(&map.whip_backward_precession)
        .any(|(spin, w)| *spin > 0.031 && (w - BLACK_CASE_A_WHIP_ROOTS[1]).abs() < 1e-5));
}

#[test]
fn black_case_a_compliant_window_is_the_quoted_one() {
    // The rigid band edges in W at |d| = C + N/k_c with the simulations' k_c = 400, edges
    // by Brent to 1e-12 in W: the constant quotes the lower edge to five figures (half a
    // unit in the last place, 5e-7) and the upper to seven (5e-8).
    let model = case_a(ContactLaw::Linear {
        stiffness: BLACK_CASE_A_CONTACT_STIFFNESS,
    });
    let scan = common::single_scan(&model, (0.5, 2.0), 400).unwrap();
    let band = scan.scan().unwrap().bands[0];
    let (low, high) = BLACK_CASE_A_COMPLIANT_SPIN_WINDOW;
    assert!((band.lower.spin - low).abs() <= 5e-7, "{}", band.lower.spin);
    assert!(
        (band.upper.spin - high).abs() <= 5e-8,
        "{}",
        band.upper.spin
    );
    // Above the rigid window: |d| > C on the whole band.
    assert!(band.upper.spin > BLACK_CASE_A_SPIN_WINDOW.1);
}

#[test]
fn region_summary_of_the_two_bushing_rotor() {
    let rotor = TwoBushingRotor::centred_example();
    let model = RubModel::new(&rotor.system().unwrap(), ContactLaw::Rigid).unwrap();
    let report = analyse_regions(
        &model,
        &RegionRequest {
            min_backward_precession: 5.0,
            max_backward_precession: 600.0,
            whirl_points: 400,
            phase_scan_points: 12,
            whip_precession_points: 120,
            whip_phase_points: 24,
        },
    )
    .unwrap();
    assert_eq!(report.whirl.len(), 2);
    assert_eq!(report.whirl[1].phases, vec![0.0, PI]);
    assert_eq!(report.whip.solutions.len(), 4);
    assert!(
        report.mixed.is_empty(),
        "equal R/C: no mixed solutions computed"
    );
    let phase_scan = report.phase_scan.unwrap();
    assert_eq!(phase_scan.required_friction.len(), 12 * 400);
    // φ = 0 of the phase scan is the in-phase case.
    assert_eq!(
        phase_scan.bands[0],
        report.whirl[0].outcome.scan().unwrap().bands
    );
    // Pinned bounce at rest: damped frequency √(2k/m − (2c/2m)²), m = m_r + m_s = 3 kg,
    // ≈ 258.2 rad/s. A 4-state Schur decomposition is accurate to ~1e-13: assert 1e-9.
    let bounce = (2.0e5 / 3.0 - (40.0_f64 / 6.0).powi(2)).sqrt();
    assert!(
        report
            .pinned_precessions_at_rest
            .iter()
            .any(|p| (p.abs() - bounce).abs() < 1e-9 * bounce),
        "{:?}",
        report.pinned_precessions_at_rest
    );
}

#[test]
fn bad_requests_name_their_error() {
    let model = case_a(ContactLaw::Rigid);
    let bad_range = common::single_scan(&model, (2.0, 1.0), 10);
    assert!(
        matches!(bad_range, Err(AnalyticError::OutOfRange { ref name, .. }) if name == "backward precession upper limit")
    );
    let bad_phases = whirl_point(&model, 1.0, &[0.0, 0.0]);
    assert_eq!(
        bad_phases.unwrap_err(),
        AnalyticError::PhaseCount {
            expected: 1,
            got: 2
        }
    );
    let bad_law = RubModel::new(
        &single_contact_system(&BLACK_CASE_A).unwrap(),
        ContactLaw::Linear { stiffness: -1.0 },
    );
    assert!(matches!(bad_law, Err(AnalyticError::OutOfRange { value, .. }) if value == -1.0));
    // A free rotor at exactly W = 0 has a singular Z: a typed error with the numbers.
    let mut free = BLACK_CASE_A;
    free.rotor_stiffness = 0.0;
    free.rotor_damping = 0.0;
    let free_model =
        RubModel::new(&single_contact_system(&free).unwrap(), ContactLaw::Rigid).unwrap();
    let singular = free_model.receptance().evaluate_matrix(0.0, 0.0);
    assert!(
        matches!(singular, Err(AnalyticError::SingularDynamicStiffness { precession, .. }) if precession == 0.0)
    );
}
