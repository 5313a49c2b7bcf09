//! Continuation through folds: a constructed problem with known folds, and the fold of
//! black-case-a's regularised whirl branch against an independent computation from the
//! analytic kernel.

use crate::common;

use rub_analytic::{ContactLaw as AnalyticLaw, RubModel, SpinRule};
use rub_steady::{
    continue_branch, trace_branches, Branch, BranchReport, Jacobians, Problem, Seed, SteadyError,
    StopReason,
};

/// `F(x, y; p) = [x³ − 3x − p, y − x²]`: the S-curve `p = x³ − 3x` with folds at
/// `(x, p) = (−1, 2)` and `(1, −2)`; `y` rides along so the Jacobian is a matrix.
struct SCurve;

impl Problem for SCurve {
    type Error = SteadyError;
    fn size(&self) -> usize {
        2
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), SteadyError> {
        out[0] = u[0].powi(3) - 3.0 * u[0] - p;
        out[1] = u[1] - u[0] * u[0];
        Ok(())
    }
    fn jacobian(&mut self, u: &[f64], _p: f64, out: &mut Jacobians) -> Result<(), SteadyError> {
        out.by_unknowns[(0, 0)] = 3.0 * u[0] * u[0] - 3.0;
        out.by_unknowns[(0, 1)] = 0.0;
        out.by_unknowns[(1, 0)] = -2.0 * u[0];
        out.by_unknowns[(1, 1)] = 1.0;
        out.by_parameter[0] = -1.0;
        out.by_parameter[1] = 0.0;
        Ok(())
    }
}

#[test]
fn continuation_passes_both_folds_of_an_s_curve() {
    let settings = common::unit_settings(2, (-3.0, 3.0), 0.2);
    // Start on the lower branch at x = −2 (p = −2), going up in p.
    let run = continue_branch(&mut SCurve, &[-2.0, 4.0], -2.0, 1.0, &settings).unwrap();
    assert_eq!(run.stop, StopReason::ParameterRange);
    assert_eq!(run.folds.len(), 2, "{:?}", run.folds);
    // Bisection to 1e-10 of a step on dp/ds; near a fold p − p_f ∝ (x − x_f)², so p is
    // located to ~1e-20 and x to ~1e-10 of the step.
    let first = &run.folds[0];
    assert!((first.parameter - 2.0).abs() <= 1e-12, "{first:?}");
    assert!((first.unknowns[0] + 1.0).abs() <= 1e-8, "{first:?}");
    let second = &run.folds[1];
    assert!((second.parameter + 2.0).abs() <= 1e-12, "{second:?}");
    assert!((second.unknowns[0] - 1.0).abs() <= 1e-8, "{second:?}");
    // The branch was never lost: every point solves F = 0, x increases monotonically along
    // the S, and the run ends on the upper branch beyond x = 2.
    for pair in run.points.windows(2) {
        assert!(pair[1].unknowns[0] > pair[0].unknowns[0]);
    }
    for point in &run.points {
        let x = point.unknowns[0];
        assert!((x.powi(3) - 3.0 * x - point.parameter).abs() <= 1e-10);
        assert!((point.unknowns[1] - x * x).abs() <= 1e-10);
    }
    let last = run.points.last().unwrap();
    assert!(last.unknowns[0] > 2.0 && last.parameter > 3.0);
}

#[test]
fn black_case_a_lower_fold_matches_the_analytic_kernel() {
    // With v_ε = ε ΩR and tanh friction, a steady rolling-slipping orbit at W has
    // u = |F|/(μN) from the contact equations (one contact, no polar inertia: independent
    // of Ω) and slip v = ε ΩR atanh(u) = ΩR − W|d|, so Ω(W) = W|d(W)| / (R (1 − ε atanh u)).
    // The lower fold of the branch is the minimum of Ω(W) near W₀, found here by golden
    // section on the analytic kernel: no right-hand side, no continuation.
    let (system, laws, _) = common::black_case_a();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let mut workspace = analytic.workspace();
    let mut spin_of = |w: f64| {
        let f = analytic
            .solve_forces(w, SpinRule::Fixed(0.02), &[0.0], &mut workspace)
            .unwrap();
        let u = f.friction_force[0].abs() / (0.3 * f.normal_force[0]);
        w * f.displacement_magnitude[0] / (50.0 * (1.0 - 1e-3 * u.atanh()))
    };
    let w0 = 1.034909;
    let (mut a, mut b) = (w0 + 1e-7, w0 + 0.01);
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let c = b - ratio * (b - a);
        let d = a + ratio * (b - a);
        if spin_of(c) < spin_of(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let fold_spin = spin_of(0.5 * (a + b));
    let (report, branch_idx) = black_whirl_branches(&laws);
    let branch = &report.branches[branch_idx];
    let fold = branch
        .folds
        .iter()
        .min_by(|x, y| x.spin.total_cmp(&y.spin))
        .expect("the lower fold");
    // Both sides solve the same steady equations to rounding; a minimum is flat, so the
    // golden section fixes Ω_fold to ~ε and the fold bisection to 1e-10 of a step
    // squared: 1e-9 relative is far above either.
    let error = (fold.spin - fold_spin).abs() / fold_spin;
    assert!(
        error <= 1e-9,
        "fold {} vs kernel {fold_spin} ({error:e})",
        fold.spin
    );
    // Found as a fold (dΩ/ds changes sign between the two points that bracket it), so the
    // real eigenvalue crossing there is the fold itself: no separate real crossing, and the
    // stable segment that reaches it ends by the fold.
    assert!(
        branch.real_crossings.is_empty(),
        "{:?}",
        branch.real_crossings
    );
    let bracket = &branch.points[fold.after_point..=fold.after_point + 1];
    assert_ne!(
        bracket[0].stability.unstable_count,
        bracket[1].stability.unstable_count
    );
    assert!(report
        .stable_segments
        .iter()
        .any(|s| s.branch == branch_idx && s.ends.0 == rub_steady::SegmentEnd::Fold));
    // And the continuation turned there: points on both sides of the fold in W.
    assert!(branch
        .points
        .iter()
        .any(|p| -p.solution.precession < -fold.precession - 1e-5));
    assert!(branch
        .points
        .iter()
        .any(|p| -p.solution.precession > -fold.precession + 1e-3));
}

/// The branches of black-case-a with `laws` at its contact, traced over Ω in
/// [0.018, 0.036] from W in [0.2, 4.0], and the index of the first whirl branch.
fn black_whirl_branches(laws: &[rub_dynamics::ContactLaw]) -> (BranchReport, usize) {
    let (system, _, slip) = common::black_case_a();
    let report =
        trace_branches(&system, laws, slip, &common::black_request((0.018, 0.036))).unwrap();
    let whirl = report
        .branches
        .iter()
        .position(|b| matches!(b.seed, Seed::Whirl { .. }))
        .expect("a whirl branch");
    (report, whirl)
}

/// The first whirl branch of [`black_whirl_branches`] with the normal law `N = k δ^exponent`
/// (k = 400 in the law's units), checked to hold more than 20 points.
fn power_law_whirl_branch(exponent: f64) -> Branch {
    let (_, laws, _) = common::black_case_a();
    let normal = rub_dynamics::NormalLaw {
        exponent,
        ..*laws[0].normal()
    };
    let law = rub_dynamics::ContactLaw::new(normal, *laws[0].friction()).unwrap();
    let (mut report, whirl) = black_whirl_branches(&[law]);
    let branch = report.branches.swap_remove(whirl);
    assert!(branch.points.len() > 20);
    branch
}

#[test]
fn black_case_a_with_a_quadratic_normal_law_is_traced() {
    // N = k δ² (k = 400 N/m²): the secant start at 1e-3 C is a 0.4 N/m spring against the
    // 4 N/m rotor, whose analytic rolling fixed point collapses to |d| = 0 ("dynamic
    // stiffness singular at precession −inf"); the next guess (1e-2 C) starts it. The
    // branch must be traced and every point must be a pressed solution of the law:
    // N_j = k δ² with δ = |d| − C from the contact's own displacement.
    let branch = power_law_whirl_branch(2.0);
    for point in &branch.points {
        let c = &point.solution.contacts[0];
        let delta = (c.displacement_ratio - 1.0) * 1.0;
        // Relative 1e-9: the Newton tolerance (1e-11 scaled) on N and |d|.
        assert!(
            (c.normal_force - 400.0 * delta * delta).abs() <= 1e-9 * c.normal_force,
            "{c:?}"
        );
    }
}

#[test]
fn black_case_a_with_a_cubic_normal_law_is_traced() {
    // N = k δ³ (k = 400 N/m³): every secant guess (1e-5 C to 1e-1 C) gives a spring whose
    // rolling fixed point in |d| diverges to |d| = 0 ("dynamic stiffness singular at
    // precession −inf"); the bracketed root of W|d| = ΩR starts it. The branch must be
    // traced and every point must be a pressed solution of the law: N_j = k δ³ with
    // δ = |d| − C from the contact's own displacement.
    let branch = power_law_whirl_branch(3.0);
    for point in &branch.points {
        let c = &point.solution.contacts[0];
        let delta = c.displacement_ratio - 1.0;
        // Relative 1e-9: the Newton tolerance (1e-11 scaled) on N and |d|.
        assert!(
            (c.normal_force - 400.0 * delta.powi(3)).abs() <= 1e-9 * c.normal_force,
            "{c:?}"
        );
    }
}
