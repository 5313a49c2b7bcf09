//! The relative-phase eigenvalue of the exact-limit rolling whirl of the two-bushing
//! anemometer rotor (tb-centred's, at μ = 0.1 as on its μ map): a real eigenvalue of order
//! 1e-3 1/s, far below the rotor's (|λ| > 9 1/s), whose sign decides cylindrical against
//! conical whirl. Its sign must follow the smooth curve along the branch, with no crossing
//! made by the rounding of the eigen-solve (`CoulombModel::stability`).

use crate::common;

use rub_steady::{trace_exact_branches, BranchRequest, JumpKind, SolutionRegime};

/// `(spin, phase eigenvalue)` of the rolling-whirl points of the branches whose contact 2
/// lies at relative phase `phase` (rad) from contact 1, sorted by spin, over `[lo, hi]`.
fn phase_curve(
    report: &rub_steady::BranchReport,
    phase: f64,
    (lo, hi): (f64, f64),
) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = report
        .branches
        .iter()
        .flat_map(|b| b.points.iter())
        .filter(|p| {
            let relative = p.solution.contacts[1].phase - p.solution.contacts[0].phase;
            let off = (relative - phase).sin().abs() + (1.0 - (relative - phase).cos());
            p.solution.regime() == SolutionRegime::Whirl
                && off < 1e-3
                && (lo..=hi).contains(&p.solution.spin)
        })
        .map(|p| {
            (
                p.solution.spin,
                common::phase_eigenvalue(&p.stability.eigenvalues),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn anemometer_exact_whirl_phase_eigenvalue_has_no_rounding_crossings() {
    let mut rotor = common::study_centred_rotor();
    rotor.friction_coefficient = 0.1;
    let system = rotor.system().unwrap();
    // The request of `rubsim branches` on configs/study/tb-centred-mu-map.toml (spin
    // 4–14 rad/s, the default whip search).
    let request = BranchRequest::for_system(&system, (4.0, 14.0), None, 400, 24).unwrap();
    // tb-centred's contact law (k_c, α of configs/study/tb-centred.toml); the friction law
    // is not used by the exact-limit model.
    let laws = [common::law(2e7, 50.0), common::law(2e7, 50.0)];
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let report = &exact.report;
    let window = (3.9, 5.0);
    let in_phase = phase_curve(report, 0.0, window);
    let out_of_phase = phase_curve(report, std::f64::consts::PI, window);
    assert!(in_phase.len() > 50 && out_of_phase.len() > 10);
    // The sign of the phase eigenvalue is the physics: the in-phase (cylindrical) whirl
    // is weakly stable over the window (−6.6e-4 to −4.1e-3 1/s), the out-of-phase
    // (conical) one weakly unstable (+6.3e-4 to +3.9e-3). Rounded in an unscaled basis the
    // eigenvalue is +3.7e-3 and +4.3e-2 at two in-phase points (4.63497, 4.63803) and
    // negative at two conical ones, which would read as "branch-point" jump-ups.
    for &(spin, value) in &in_phase {
        assert!(value < 0.0, "in phase at {spin}: {value}");
    }
    for &(spin, value) in &out_of_phase {
        assert!(value > 0.0, "out of phase at {spin}: {value}");
    }
    // Smooth along the branch: each interior point within 2e-4 1/s of the chord of its
    // neighbours. Measured, the largest such deviation is 1.6e-5 (curvature of the curve
    // over steps up to 0.09 rad/s, and rounding, together); against 4.6e-2 with the
    // unscaled basis. 2e-4 is 12 times the measured one and under a third of the smallest
    // |λ| (6.3e-4), so a rounding error large enough to flip a sign fails it.
    for curve in [&in_phase, &out_of_phase] {
        for w in curve.windows(3) {
            let (a, b, c) = (w[0], w[1], w[2]);
            if c.0 - a.0 < 1e-6 {
                continue;
            }
            let chord = a.1 + (b.0 - a.0) / (c.0 - a.0) * (c.1 - a.1);
            assert!(
                (b.1 - chord).abs() <= 2e-4,
                "at {}: {} against the chord {chord}",
                b.0,
                b.1
            );
        }
    }
    let spurious: Vec<f64> = report
        .jump_up
        .iter()
        .filter(|j| matches!(j.kind, JumpKind::BranchPoint(_)) && j.spin < 5.0)
        .map(|j| j.spin)
        .collect();
    assert!(spurious.is_empty(), "branch-point jump-ups at {spurious:?}");
    assert!(
        report.coexistence.iter().all(|c| c.0 > 5.0),
        "{:?}",
        report.coexistence
    );
}
