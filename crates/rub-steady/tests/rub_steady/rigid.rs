//! The constrained linearisation of rigid-contact solutions against
//! independent answers: a closed form for black-case-a's rolling whirl, and the compliant
//! linearisation (`rub_steady::stability`, the integrator's own right-hand side) in the
//! limit `k_c → ∞` (with `v_ε → 0` for rolling), whose error must fall like `1/k_c`.

use crate::common;

use num_complex::Complex64;
use rub_analytic::reference::BLACK_CASE_A;
use rub_analytic::{
    whip_solutions, ContactForces, ContactLaw as AnalyticLaw, RubModel, WhipRequest, WhipSpin,
};
use rub_model::System;
use rub_steady::{
    orbit_state, rigid_points, rolling_forces, solve_steady, stability, BranchRequest,
    RigidContactModel, RigidKinematics, SlipScaling, Stability, SteadyModel,
};

/// The compliant steady solution's stability with a linear contact spring `k_c`, damping
/// `alpha`, tanh friction with `v_ε = fraction·ΩR`, from the compliant analytic `forces`
/// (solved by `forces(model)`).
fn compliant_stability<F>(
    system: &System,
    stiffness: f64,
    alpha: f64,
    fraction: f64,
    spin: f64,
    forces: F,
) -> Stability
where
    F: Fn(&RubModel) -> ContactForces,
{
    let laws = vec![common::law(stiffness, alpha); system.contacts().len()];
    let mut model =
        SteadyModel::new(system, laws, SlipScaling::RelativeToSpin { fraction }).unwrap();
    let analytic = RubModel::new(system, AnalyticLaw::Linear { stiffness }).unwrap();
    let forces = forces(&analytic);
    let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
    let solution = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
    stability(&mut model, &solution.state, solution.precession, spin).unwrap()
}

fn rigid_whirl(
    system: &System,
    spin: f64,
    phases: &[f64],
) -> (RigidContactModel, rub_steady::RigidSolution) {
    let analytic = RubModel::new(system, AnalyticLaw::Rigid).unwrap();
    let model = RigidContactModel::new(system).unwrap();
    let forces = rolling_forces(&analytic, spin, phases).unwrap();
    let solution = model
        .solution(&analytic, &forces, spin, RigidKinematics::Rolling)
        .unwrap();
    (model, solution)
}

#[test]
fn black_case_a_rigid_rolling_whirl_has_the_closed_form_eigenvalues() {
    // With |d| = C and no slip, d(t) = C e^{i(ωt + θ₀)}: a perturbation can only shift θ₀
    // (the rotation). The stator then obeys (m_r + m_s) z̈_s + (c_r + c_s) ż_s +
    // (k_r + k_s) z_s = −(m_r d̈ + c_r ḋ + k_r d), whose perturbation is the free summed
    // oscillator: s = −a ± ib, a = (c_r + c_s)/(2M), b = √(K/M − a²), M = m_r + m_s,
    // K = k_r + k_s. In the frame rotating at ω = −W a complex perturbation e^{st} reads
    // e^{(s + iW)t}; real coordinates add the conjugates. Four eigenvalues, spin-free
    // damping: stable on every rigid whirl band.
    let p = BLACK_CASE_A;
    let (system, _, _) = common::black_case_a();
    let mass = p.rotor_mass + p.stator_mass;
    let a = (p.rotor_damping + p.stator_damping) / (2.0 * mass);
    let b = ((p.rotor_stiffness + p.stator_stiffness) / mass - a * a).sqrt();
    // Lower band (rigid window 0.020698–0.030234) and the upper band above W₂ C/R.
    for spin in [0.021, 0.025, 0.030, 0.045, 0.06] {
        let (model, solution) = rigid_whirl(&system, spin, &[0.0]);
        let linearisation = model.linearise(&solution).unwrap();
        // A_c must map the constraint subspace into itself (index reduction consistent).
        assert!(
            linearisation.leakage <= 1e-13,
            "leakage {:e}",
            linearisation.leakage
        );
        let result = model.stability(&solution).unwrap();
        let w = p.radius * spin / p.clearance;
        let mut expected = Vec::new();
        for s in [Complex64::new(-a, b), Complex64::new(-a, -b)] {
            let rotating = s + Complex64::new(0.0, w);
            expected.push(rotating);
            expected.push(rotating.conj());
        }
        assert_eq!(result.eigenvalues.len(), 4);
        // Real Schur of a 5 × 5 matrix of size ~W + √(K/M): rounding ~1e-15 of it; 1e-12
        // leaves three decades.
        let error = common::eigenvalue_error(&expected, &result.eigenvalues);
        assert!(
            error <= 1e-12,
            "spin {spin}: {:?} vs {expected:?}",
            result.eigenvalues
        );
        assert!(result.is_stable());
        assert!(result.symmetry_eigenvalue <= 1e-12);
        // The closed form's statement: the mode does not move the contact at all (δd = 0),
        // so the mode shape at the contact is reported as zero, not as normalised noise.
        let shape = result.mode_shape[0];
        assert_eq!(shape.radial.norm() + shape.tangential.norm(), 0.0);
    }
}

#[test]
fn rigid_whirl_is_the_limit_of_the_compliant_whirl_as_the_contact_stiffens() {
    let (system, _, _) = common::black_case_a();
    for spin in [0.025, 0.06] {
        let (model, solution) = rigid_whirl(&system, spin, &[0.0]);
        let rigid = model.stability(&solution).unwrap();
        // k_c = 400·10^k with v_ε = 10⁻³⁻ᵏΩR: both the penetration N/k_c and the rolling
        // slip v_ε atanh(u) scale by 1/10 per step, so the finite eigenvalues must approach
        // the constrained ones like 1/k_c (ratio 0.1 per decade; 0.15 allows the
        // second-order term), while the contact's own modes (√(k_c/m), μN/(m v_ε)) leave.
        let errors: Vec<f64> = (0..4)
            .map(|k| {
                let stiffness = 400.0 * 10f64.powi(k);
                let fraction = 1e-3 * 10f64.powi(-k);
                let compliant = compliant_stability(&system, stiffness, 1.0, fraction, spin, |a| {
                    rolling_forces(a, spin, &[0.0]).unwrap()
                });
                assert_eq!(compliant.is_stable(), rigid.is_stable());
                common::eigenvalue_error(&rigid.eigenvalues, &compliant.eigenvalues)
            })
            .collect();
        for pair in errors.windows(2) {
            assert!(pair[1] <= 0.15 * pair[0], "spin {spin}: errors {errors:?}");
        }
        assert!(errors[3] <= 3e-5, "spin {spin}: errors {errors:?}");
    }
}

#[test]
fn rigid_whip_is_the_limit_of_the_compliant_whip_as_the_contact_stiffens() {
    let (system, _, _) = common::black_case_a();
    let analytic = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    let model = RigidContactModel::new(&system).unwrap();
    let roots = whip_solutions(&analytic, &whip_request(WhipSpin::Onset))
        .unwrap()
        .solutions;
    assert_eq!(roots.len(), 3);
    let mut unstable = Vec::new();
    for root in &roots {
        let w = root.forces.backward_precession;
        // Slip ratio 1/2 (v/v_ε = 500 at v_ε = 1e-3ΩR: tanh saturated, F = −μN as in the
        // rigid law). No polar inertia: the root's forces hold at any spin.
        let spin = 2.0 * w * p_ratio();
        let solution = model
            .solution(&analytic, &root.forces, spin, RigidKinematics::Sliding)
            .unwrap();
        assert!(model.linearise(&solution).unwrap().leakage <= 1e-13);
        let rigid = model.stability(&solution).unwrap();
        assert_eq!(
            rigid.eigenvalues.len(),
            5,
            "8 states − 2 constraints − rotation"
        );
        assert!(rigid.mode_shape[0].radial.norm() <= 1e-12);
        // Only k_c changes (the friction is saturated): error like 1/k_c again. Three
        // decades: at k_c = 4e5 the contact mode (900 rad/s) puts the eigenvalues' rounding
        // at the 1e-6 level and the ratio stalls.
        let errors: Vec<f64> = (0..3)
            .map(|k| {
                let stiffness = 400.0 * 10f64.powi(k);
                // The compliant whip from the compliant analytic whip solver at this spin.
                let compliant = compliant_stability(&system, stiffness, 1.0, 1e-3, spin, |a| {
                    let at_spin = whip_solutions(a, &whip_request(WhipSpin::Fixed(spin)))
                        .unwrap()
                        .solutions;
                    let nearest = at_spin
                        .iter()
                        .min_by(|x, y| {
                            let d = |s: &rub_analytic::WhipSolution| {
                                (s.forces.backward_precession - w).abs()
                            };
                            d(x).total_cmp(&d(y))
                        })
                        .unwrap();
                    nearest.forces.clone()
                });
                assert_eq!(compliant.unstable_count, rigid.unstable_count, "W = {w}");
                common::eigenvalue_error(&rigid.eigenvalues, &compliant.eigenvalues)
            })
            .collect();
        for pair in errors.windows(2) {
            assert!(pair[1] <= 0.15 * pair[0], "W = {w}: errors {errors:?}");
        }
        // 2e-2 at k_c = 400 (W₂, the stiffest), two decades of 1/k_c: 2e-4.
        assert!(errors[2] <= 3e-4, "W = {w}: errors {errors:?}");
        unstable.push(rigid.unstable_count);
    }
    // Every rigid whip root of black-case-a is unstable as a circular orbit (W₂: one real
    // eigenvalue, 1.88 1/s; the compliant model at k_c = 400 has 1.847, docs/analytic.md).
    assert!(unstable.iter().all(|count| *count > 0), "{unstable:?}");
}

fn whip_request(spin: WhipSpin) -> WhipRequest {
    WhipRequest {
        min_backward_precession: 0.2,
        max_backward_precession: 4.0,
        precession_points: 400,
        phase_points: 8,
        spin,
    }
}

/// R/C of black-case-a inverted: Ω = W C/R is rolling.
fn p_ratio() -> f64 {
    BLACK_CASE_A.clearance / BLACK_CASE_A.radius
}

#[test]
fn two_bushing_rigid_whirl_is_neutral_along_its_phase_family_and_compliance_decides() {
    let (system, _, _) = common::study_centred();
    // Inside the rigid lower bands (in phase to 8.34, out of phase to 7.39 rad/s).
    for (spin, phases) in [
        (4.18, vec![0.0, 0.0]),
        (3.70, vec![0.0, std::f64::consts::PI]),
    ] {
        let (model, solution) = rigid_whirl(&system, spin, &phases);
        let linearisation = model.linearise(&solution).unwrap();
        assert!(linearisation.leakage <= 1e-12);
        let rigid = model.stability(&solution).unwrap();
        // Two structural zeros (rotation, relative phase) removed, rounding-small
        // against the matrix (~W = 80Ω ≈ 300 1/s).
        assert_eq!(rigid.eigenvalues.len(), 16 - 6 - 2);
        assert!(
            rigid.symmetry_eigenvalue <= 1e-9,
            "{}",
            rigid.symmetry_eigenvalue
        );
        // The relative-phase family is the neutral direction: the rigid whirl at φ₂ ± h
        // differs by δx, and A_c δx = 0 up to the O(h²) of the central difference.
        let h = 1e-4;
        let shifted = |delta: f64| {
            let mut p = phases.clone();
            p[1] += delta;
            rigid_whirl(&system, spin, &p).1.state
        };
        let (plus, minus) = (shifted(h), shifted(-h));
        let tangent = nalgebra::DVector::from_iterator(
            plus.len(),
            plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * h)),
        );
        let image = &linearisation.matrix * &tangent;
        assert!(
            image.norm() <= 1e-6 * linearisation.matrix.norm() * tangent.norm(),
            "phase family not neutral: {:e}",
            image.norm() / (linearisation.matrix.norm() * tangent.norm())
        );
        // Compliant: the family's eigenvalue is O(1/k_c) (its sign decides the compliant
        // stability) and the other eigenvalues approach the constrained ones like 1/k_c.
        let at = |k: i32| {
            compliant_stability(
                &system,
                2e6 * 10f64.powi(k),
                50.0,
                1e-3 * 10f64.powi(-k),
                spin,
                |a| rolling_forces(a, spin, &phases).unwrap(),
            )
        };
        let (coarse, fine) = (at(0), at(1));
        let family = |s: &Stability| {
            s.eigenvalues
                .iter()
                .filter(|v| v.im.abs() < 1e-9)
                .min_by(|a, b| a.norm().total_cmp(&b.norm()))
                .copied()
                .unwrap()
        };
        let ratio = family(&fine).norm() / family(&coarse).norm();
        assert!(
            (0.05..=0.15).contains(&ratio),
            "family eigenvalue ratio {ratio}"
        );
        let errors = [
            common::eigenvalue_error(&rigid.eigenvalues, &coarse.eigenvalues),
            common::eigenvalue_error(&rigid.eigenvalues, &fine.eigenvalues),
        ];
        assert!(errors[1] <= 0.15 * errors[0], "{errors:?}");
    }
}

#[test]
fn rigid_points_of_black_case_a_report_stable_whirl_and_unstable_whip() {
    let (system, _, _) = common::black_case_a();
    let request =
        BranchRequest::for_system(&system, (0.018, 0.09), Some((0.2, 4.0)), 400, 8).unwrap();
    let points = rigid_points(&system, &request).unwrap();
    let whirl: Vec<_> = points
        .iter()
        .filter(|p| p.kinematics == RigidKinematics::Rolling)
        .collect();
    let whip: Vec<_> = points
        .iter()
        .filter(|p| p.kinematics == RigidKinematics::Sliding)
        .collect();
    // Two bands (lower window, upper from W₂ C/R = 0.0424), five points each; three roots.
    assert_eq!(whirl.len(), 10);
    assert_eq!(whip.len(), 3);
    assert!(whirl
        .iter()
        .all(|p| p.stability.is_stable() && p.neutral == 1));
    assert!(whip.iter().all(|p| !p.stability.is_stable()));
}
