//! Exact (set-valued) Coulomb friction with the compliant normal law
//! (`rub_steady::coulomb`) against independent answers: the linearly compliant analytic
//! whirl window of `rub_analytic` and its rolling kinematics (black-case-a), the
//! `v_ε → 0` extrapolation of the regularised branches' eigenvalues (tb-centred), and
//! the rigid-contact constrained linearisation as `k_c → ∞`.

mod common;

use num_complex::Complex64;
use rub_analytic::{whirl_scan, ContactLaw as AnalyticLaw, RubModel, WhirlRequest};
use rub_dynamics::ContactLaw;
use rub_model::System;
use rub_steady::{
    orbit_state, rolling_forces, solve_steady, stability, trace_exact_branch,
    trace_exact_branches, BoundaryKind, BranchRequest, CoulombContact, CoulombModel,
    CoulombPoint, SlipScaling, SolutionRegime, SteadyModel,
};

/// The exact-friction rolling solution of `system` with `laws` at spin `Ω` and contact
/// phases `phases`, started from the linearly compliant analytic rolling solution at
/// stiffness `stiffness`: `(model, unknowns)`.
fn exact_rolling(
    system: &System,
    laws: &[ContactLaw],
    stiffness: f64,
    spin: f64,
    phases: &[f64],
) -> (CoulombModel, Vec<f64>) {
    let analytic = RubModel::new(system, AnalyticLaw::Linear { stiffness }).unwrap();
    let layout = SteadyModel::new(system, laws.to_vec(), SlipScaling::Fixed).unwrap();
    let forces = rolling_forces(&analytic, spin, phases).unwrap();
    let state = orbit_state(&analytic, &layout, &forces, spin).unwrap();
    let mut model = CoulombModel::new(system, laws.to_vec()).unwrap();
    let start = model.unknowns(&state, -forces.backward_precession, &forces.friction_force);
    let solved = model.solve(&start, spin).unwrap();
    (model, solved)
}

fn black_compliant_window() -> (f64, f64) {
    let (system, _, _) = common::black_case_a();
    let model = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let scan = whirl_scan(
        &model,
        &WhirlRequest {
            min_backward_precession: 0.5,
            max_backward_precession: 2.0,
            points: 400,
            phases: vec![0.0],
        },
    )
    .unwrap();
    let band = scan.scan().unwrap().bands[0];
    (band.lower.spin, band.upper.spin)
}

#[test]
fn black_case_a_exact_whirl_window_is_the_compliant_analytic_window() {
    // The normal law of configs/black-case-a.toml is linear (exponent 1, k_c = 400), so
    // the analytic model with the linear spring k = 400 is the same contact on the
    // steady orbit (δ̇ = 0 there, the damping does not enter the solution): its band
    // edges (Brent to 1e-12 in W) and the exact model's cone boundaries (Newton to 1e-11
    // scaled) are the same points, to 1e-9 relative.
    let (system, laws, _) = common::black_case_a();
    let (lower, upper) = black_compliant_window();
    let (mut model, solved) = exact_rolling(&system, &laws, 400.0, 0.025, &[0.0]);
    let branch = trace_exact_branch(
        &mut model,
        &CoulombPoint {
            labels: vec![CoulombContact::Rolling],
            unknowns: solved,
            spin: 0.025,
        },
        (0.015, 0.04),
        3000,
    )
    .unwrap();
    let cone: Vec<_> = branch
        .transitions
        .iter()
        .filter(|t| t.kind == BoundaryKind::StickToSlip)
        .collect();
    assert!(cone.len() >= 2, "transitions {:?}", branch.transitions);
    let rolling_spins: Vec<f64> = branch
        .points
        .iter()
        .filter(|p| p.labels[0] == CoulombContact::Rolling)
        .map(|p| p.spin)
        .collect();
    let lowest = rolling_spins.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    let highest = rolling_spins.iter().fold(0.0_f64, |a, b| a.max(*b));
    assert!(
        ((lowest - lower) / lower).abs() <= 1e-9,
        "lower edge {lowest} vs compliant {lower}"
    );
    assert!(
        ((highest - upper) / upper).abs() <= 1e-9,
        "upper edge {highest} vs compliant {upper}"
    );
    // The lower edge turns the branch back into slipping (a nonsmooth fold), the upper
    // one goes on into whip (continuous), as the regularised branch does smoothly.
    let at = |spin: f64| {
        cone.iter()
            .find(|t| ((t.spin - spin) / spin).abs() <= 1e-9)
            .unwrap_or_else(|| panic!("no transition at {spin}: {:?}", branch.transitions))
    };
    eprintln!("transitions {:?}", branch.transitions);
    assert!(at(upper).continuous, "{:?}", at(upper));
}

#[test]
fn black_case_a_exact_rolling_has_the_exact_kinematics() {
    // Rolling: the slip row is an equation, so ω = −ΩR/|d| and v = t·ḋ + ΩR = 0 to
    // Newton's tolerance (1e-11 of the scaled unknowns): 1e-10 relative is two decades of
    // margin below it... above it.
    let (system, laws, _) = common::black_case_a();
    for spin in [0.0209, 0.0305] {
        let (model, solved) = exact_rolling(&system, &laws, 400.0, spin, &[0.0]);
        let n = model.n_coordinates();
        let solution = model.describe(&solved, spin);
        let contact = &solution.contacts[0];
        let distance = contact.displacement_ratio * 1.0;
        let expected = -spin * 50.0 / distance;
        assert!(
            ((solution.precession - expected) / expected).abs() <= 1e-10,
            "ω {} vs −ΩR/|d| {expected}",
            solution.precession
        );
        let (_, _, slip) = model.forces(&solved, spin)[0];
        assert!(slip.abs() <= 1e-10 * spin * 50.0, "slip {slip}");
        assert!(contact.utilisation <= 1.0, "{contact:?}");
        assert_eq!(solved.len(), 2 * n + 2);
    }
}

#[test]
fn black_case_a_exact_branches_report_whirl_and_its_edge() {
    let (system, laws, _) = common::black_case_a();
    let (_, upper) = black_compliant_window();
    let request = BranchRequest {
        spin_range: (0.018, 0.036),
        precession_range: (0.2, 4.0),
        precession_points: 400,
        phase_points: 8,
        whirl_phases: vec![vec![0.0]],
        max_points: 3000,
    };
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let report = &exact.report;
    eprintln!(
        "branches {} jump_up {:?} jump_down {:?} coexistence {:?} failed {:?}",
        report.branches.len(),
        report.jump_up,
        report.jump_down,
        report.coexistence,
        report.failed_seeds
    );
    let whirl_top = report
        .branches
        .iter()
        .flat_map(|b| &b.points)
        .filter(|p| p.solution.regime() == SolutionRegime::Whirl)
        .map(|p| p.solution.spin)
        .fold(0.0_f64, f64::max);
    assert!(((whirl_top - upper) / upper).abs() <= 1e-9, "{whirl_top} vs {upper}");
}
