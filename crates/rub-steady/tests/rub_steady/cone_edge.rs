//! The upper end of the exact-limit whirl window of the two-bushing anemometer rotor
//! (tb-centred): the rolling branch meets its cone edge (both bushings at `|F| = μN`) and
//! turns into the slipping whip. Its stability changes there by a jump of the spectrum
//! between the rolling (constrained) and the slipping linearisation, not by an eigenvalue
//! crossing the imaginary axis: a nonsmooth Hopf point with no Lyapunov coefficient.

use crate::common;

use rub_steady::{
    trace_exact_branches, BranchRequest, Criticality, JumpKind, SegmentEnd, SolutionRegime,
};

#[test]
fn anemometer_exact_window_end_is_a_nonsmooth_hopf_point() {
    let system = common::study_centred_rotor().system().unwrap();
    let request = BranchRequest::for_system(&system, (4.0, 14.0), None, 400, 24).unwrap();
    // tb-centred's contact law (k_c, α of configs/study/tb-centred.toml).
    let laws = [common::law(2e7, 50.0), common::law(2e7, 50.0)];
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let report = &exact.report;
    let jump = report
        .jump_up
        .iter()
        .find(|j| (j.spin - 8.371).abs() < 0.01)
        .expect("the jump-up at the cone edge (8.371 rad/s, docs/analytic.md)");
    assert_eq!(jump.kind, JumpKind::Hopf(Criticality::Nonsmooth));
    assert_eq!(jump.kind.name(), "hopf (nonsmooth)");
    assert_eq!(jump.segment_end, SegmentEnd::Hopf(Criticality::Nonsmooth));
    // The two points either side of the edge: the last rolling one is the located edge
    // (utilisation 1 to the Newton tolerance) and stable with a margin, the next one
    // slips and is unstable by a finite amount. No eigenvalue passes through the axis:
    // the least-damped real part jumps from −1.43 to +93.9 1/s (the whip's, independent of
    // the spin: `coulomb::centred_exact_whip_growth_is_spin_independent_…`), so the
    // margins 1 and 50 1/s are far from both (a classical Hopf would have a real part
    // tending to 0 from both sides).
    let branch = &report.branches[jump.branch];
    let k = *branch
        .label_changes
        .iter()
        .find(|&&k| (branch.points[k].solution.spin - jump.spin).abs() < 1e-9)
        .expect("a label change at the jump");
    let (rolling, slipping) = (&branch.points[k], &branch.points[k + 1]);
    assert_eq!(rolling.solution.regime(), SolutionRegime::Whirl);
    assert_eq!(slipping.solution.regime(), SolutionRegime::Whip);
    for c in &rolling.solution.contacts {
        assert!((c.utilisation - 1.0).abs() < 1e-6, "{}", c.utilisation);
    }
    assert!(
        rolling.stability.least_damped.re < -1.0,
        "{}",
        rolling.stability.least_damped
    );
    assert!(
        slipping.stability.least_damped.re > 50.0,
        "{}",
        slipping.stability.least_damped
    );
}
