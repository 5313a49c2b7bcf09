//! One contact (physics.md §2.1): the general receptance solver against the
//! independent closed form `P(W)`, Black's reference case A, the rigid-stator
//! closed form, and the free rotor with an independently solved quartic.

use nalgebra::DMatrix;

use crate::common;
use rub_analytic::reference::{
    single_contact_system, BLACK_CASE_A, BLACK_CASE_A_SPIN_WINDOW, BLACK_CASE_A_WHIP_ROOTS,
};
use rub_analytic::{
    whip_solutions, whirl_point, ContactLaw, EdgeCause, RubModel, SingleContact, WhipRequest,
    WhipSpin,
};

fn model_of(parameters: &SingleContact) -> RubModel {
    RubModel::new(
        &single_contact_system(parameters).unwrap(),
        ContactLaw::Rigid,
    )
    .unwrap()
}

fn scan(model: &RubModel, min: f64, max: f64, points: usize) -> rub_analytic::WhirlScan {
    common::single_scan(model, (min, max), points)
        .unwrap()
        .scan()
        .expect("one contact always has a common R/C")
        .clone()
}

#[test]
fn black_case_a_whip_roots_and_spin_window() {
    let model = model_of(&BLACK_CASE_A);
    let whirl = scan(&model, 0.05, 3.0, 600);
    // Bands [1.03491, 1.51169] and [2.11919, scan end]; physics.md quotes 5 significant
    // figures, so compare to 1e-5 absolute (half a unit in the last quoted place is 5e-6).
    assert_eq!(whirl.bands.len(), 2, "{:?}", whirl.bands);
    let edges = [
        whirl.bands[0].lower.backward_precession,
        whirl.bands[0].upper.backward_precession,
        whirl.bands[1].lower.backward_precession,
    ];
    for (edge, expected) in edges.iter().zip(BLACK_CASE_A_WHIP_ROOTS) {
        assert!((edge - expected).abs() < 1e-5, "edge {edge} vs {expected}");
    }
    assert_eq!(whirl.bands[1].upper.cause, EdgeCause::ScanLimit);
    assert!(matches!(
        whirl.bands[0].upper.cause,
        EdgeCause::FrictionCone { contact: 0 }
    ));
    let (spin_low, spin_high) = BLACK_CASE_A_SPIN_WINDOW;
    // Quoted to 5 significant figures of ~0.02: 1e-6 absolute.
    assert!((whirl.bands[0].lower.spin - spin_low).abs() < 1e-6);
    assert!((whirl.bands[0].upper.spin - spin_high).abs() < 1e-6);

    // The whip solver finds the same three frequencies, each with N > 0, and its
    // solutions satisfy A f = c to 1e-10 of the clearance.
    let whip = whip_solutions(
        &model,
        &WhipRequest {
            min_backward_precession: 0.05,
            max_backward_precession: 3.0,
            precession_points: 300,
            phase_points: 4,
            spin: WhipSpin::Onset,
        },
    )
    .unwrap();
    let found: Vec<f64> = whip
        .solutions
        .iter()
        .map(|s| s.forces.backward_precession)
        .collect();
    assert_eq!(found.len(), 3, "{found:?}");
    for (root, expected) in found.iter().zip(BLACK_CASE_A_WHIP_ROOTS) {
        assert!((root - expected).abs() < 1e-5);
    }
    for solution in &whip.solutions {
        assert!(solution.residual <= 1e-10, "{}", solution.residual);
        assert!(solution.forces.normal_force[0] > 0.0);
        // Onset of whip: spin W·C/R, slip zero at the contact.
        assert!((solution.minimum_spin - solution.forces.backward_precession / 50.0).abs() < 1e-15);
    }
    // Work done: one grid evaluation per W grid node (one contact: no phase axis).
    assert_eq!(whip.work.grid_evaluations, 300);
}

#[test]
fn general_solver_and_closed_form_agree_on_case_a() {
    let model = model_of(&BLACK_CASE_A);
    let roots = BLACK_CASE_A.positive_roots();
    assert_eq!(roots.len(), 3, "{roots:?}");
    let whirl = scan(&model, 0.05, 3.0, 300);
    let edges = [
        whirl.bands[0].lower.backward_precession,
        whirl.bands[0].upper.backward_precession,
        whirl.bands[1].lower.backward_precession,
    ];
    // Two independent paths, each refined to rounding: the closed form by Newton on P,
    // the general solver by Brent on the cone margin (1e-13 relative). 1e-9 relative is
    // the band-edge contract of the issue.
    for (edge, root) in edges.iter().zip(&roots) {
        assert!(
            (edge - root).abs() <= 1e-9 * root,
            "edge {edge} vs root {root}"
        );
    }
    // Pointwise: forces from the receptance equal Black's polar-receptance forces, and
    // admissibility agrees with the sign of P, on the scan grid.
    for (point_idx, w) in whirl.backward_precession.iter().enumerate() {
        let (normal, friction) = BLACK_CASE_A.whirl_forces(*w);
        let scale = normal.abs().max(friction.abs());
        // Both are a 2×2 complex solve of O(1) numbers: agreement to ~1e-15 relative; 1e-12 leaves margin.
        assert!((whirl.normal_force[0][point_idx] - normal).abs() <= 1e-12 * scale);
        assert!((whirl.friction_force[0][point_idx] - friction).abs() <= 1e-12 * scale);
        let polynomial = BLACK_CASE_A.polynomial(*w);
        if polynomial.abs() > 1e-9 {
            assert_eq!(
                whirl.admissible[point_idx],
                polynomial < 0.0,
                "W = {w}, P = {polynomial}"
            );
        }
    }
    // Coefficients reproduce the polynomial (expansion check).
    let coefficients = BLACK_CASE_A.coefficients();
    for w in [0.3, 1.1, 2.7] {
        let horner = coefficients.iter().rev().fold(0.0, |acc, c| acc * w + c);
        assert!((horner - BLACK_CASE_A.polynomial(w)).abs() < 1e-12 * horner.abs().max(1.0));
    }
}

#[test]
fn rigid_stator_lower_edge_matches_the_closed_form() {
    // W_0/ω_r = (ζ + √(ζ² + μ²))/μ (physics.md §2.1). The stator is rigid exactly: the
    // model is the rotor alone (A = 1/D_r), so the only error is the Brent tolerance of
    // 1e-13 relative; assert 1e-9 relative.
    let (mass, stiffness): (f64, f64) = (2.0, 800.0);
    let natural = (stiffness / mass).sqrt();
    for zeta in [0.0, 0.01, 0.05, 0.2, 0.7] {
        for mu in [0.05, 0.1, 0.3, 0.6, 1.2] {
            let parameters = SingleContact {
                rotor_mass: mass,
                rotor_stiffness: stiffness,
                rotor_damping: 2.0 * zeta * (stiffness * mass).sqrt(),
                stator_mass: 1.0,
                stator_stiffness: 1.0,
                stator_damping: 0.0,
                friction_coefficient: mu,
                clearance: 1e-4,
                radius: 0.02,
            };
            let system = single_contact_system(&parameters).unwrap();
            let model = RubModel::with_rigid_stator(&system, ContactLaw::Rigid).unwrap();
            let expected = natural * (zeta + (zeta * zeta + mu * mu).sqrt()) / mu;
            let whirl = scan(&model, 0.01 * natural, 40.0 * natural, 400);
            assert_eq!(whirl.bands.len(), 1, "ζ={zeta} μ={mu}: {:?}", whirl.bands);
            let edge = whirl.bands[0].lower.backward_precession;
            assert!(
                (edge - expected).abs() <= 1e-9 * expected,
                "ζ={zeta} μ={mu}: {edge} vs {expected}"
            );
            assert_eq!(whirl.bands[0].upper.cause, EdgeCause::ScanLimit);
        }
    }
}

#[test]
fn very_stiff_stator_converges_to_the_rigid_stator() {
    // A stator with k_s = 1e8 k_r, m_s = m_r: the contact receptance differs from the
    // rotor's by 1/D_s ~ 1e-8 of it near W_0, so W_0 moves by O(1e-8) relative;
    // assert 1e-6 relative (two decades of margin over the perturbation).
    let parameters = SingleContact {
        rotor_mass: 1.0,
        rotor_stiffness: 1.0,
        rotor_damping: 0.1,
        stator_mass: 1.0,
        stator_stiffness: 1e8,
        stator_damping: 0.0,
        friction_coefficient: 0.3,
        clearance: 1.0,
        radius: 10.0,
    };
    let zeta = 0.05;
    let expected = (zeta + (zeta * zeta + 0.09_f64).sqrt()) / 0.3;
    let whirl = scan(&model_of(&parameters), 0.1, 5.0, 200);
    let edge = whirl.bands[0].lower.backward_precession;
    assert!(
        (edge - expected).abs() <= 1e-6 * expected,
        "{edge} vs {expected}"
    );
}

/// Positive real roots of `Σ c_k W^k` (lowest first) from a companion matrix, written
/// here so the test does not share the crate's root finder.
fn quartic_positive_roots(coefficients: [f64; 5]) -> Vec<f64> {
    let leading = coefficients[4];
    let companion = DMatrix::from_fn(4, 4, |row, col| {
        if col == 3 {
            -coefficients[row] / leading
        } else if row == col + 1 {
            1.0
        } else {
            0.0
        }
    });
    let mut roots: Vec<f64> = companion
        .complex_eigenvalues()
        .iter()
        .filter(|lambda| lambda.im.abs() < 1e-9 && lambda.re > 0.0)
        .map(|lambda| lambda.re)
        .collect();
    roots.sort_by(f64::total_cmp);
    roots
}

#[test]
fn free_rotor_band_starts_at_zero_and_ends_below_the_pinned_frequency() {
    // Anemometer rotor: k_r = c_r = 0, m_r = 1; stator m_s = 1, k_s = 4, c_s = 0.08, μ = 0.3.
    let (m_r, m_s, k_s, c_s, mu): (f64, f64, f64, f64, f64) = (1.0, 1.0, 4.0, 0.08, 0.3);
    // With a_r = −m_r W²: P = m_r²W⁴(μ a_s + c_s W) − μ m_r W²(a_s² + c_s²W²), so P = W² Q with
    // Q = m_r²W²(μ(k_s − m_sW²) + c_sW) − μ m_r((k_s − m_sW²)² + c_s²W²), a quartic:
    let quartic = [
        -mu * m_r * k_s * k_s,
        0.0,
        mu * m_r * m_r * k_s + 2.0 * mu * m_r * k_s * m_s - mu * m_r * c_s * c_s,
        m_r * m_r * c_s,
        -mu * m_r * m_r * m_s - mu * m_r * m_s * m_s,
    ];
    let roots = quartic_positive_roots(quartic);
    assert_eq!(roots.len(), 2, "{roots:?}");
    let (w_1, w_2) = (roots[0], roots[1]);
    let pinned = (k_s / (m_r + m_s)).sqrt();
    assert!(w_1 < pinned && w_2 > (k_s / m_s).sqrt(), "{w_1} {w_2}");

    let parameters = SingleContact {
        rotor_mass: m_r,
        rotor_stiffness: 0.0,
        rotor_damping: 0.0,
        stator_mass: m_s,
        stator_stiffness: k_s,
        stator_damping: c_s,
        friction_coefficient: mu,
        clearance: 1e-3,
        radius: 0.05,
    };
    let model = model_of(&parameters);
    let whirl = scan(&model, 1e-4, 4.0, 400);
    assert_eq!(whirl.bands.len(), 2, "{:?}", whirl.bands);
    // Starts at the scan start (W → 0 is admissible: N ~ m_r W² C, |F| ~ m_r²c_s W⁵C/k_s²).
    assert_eq!(whirl.bands[0].lower.cause, EdgeCause::ScanLimit);
    assert!(whirl.admissible[0]);
    // Both refined to rounding (Brent 1e-13, eigenvalues of a well-conditioned 4×4 to
    // ~1e-14): 1e-9 relative.
    assert!((whirl.bands[0].upper.backward_precession - w_1).abs() <= 1e-9 * w_1);
    assert!((whirl.bands[1].lower.backward_precession - w_2).abs() <= 1e-9 * w_2);
    // Pinned frequency reported by the model: ±√(k_s/(m_r + m_s)) at rest.
    let pinned_precessions = model.pinned_precessions(0.0).unwrap();
    assert!(pinned_precessions
        .iter()
        .any(|p| (p.abs() - pinned).abs() < 1e-3 * pinned));
    // W → 0: one point check of the asymptotics (relative to N; both ∝ C).
    let low = whirl_point(&model, 1e-3, &[0.0]).unwrap();
    assert!(low.admissible && low.required_friction < 1e-8);
}
