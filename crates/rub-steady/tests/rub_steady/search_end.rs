//! The seed search of the branches stops short of its backward-precession range where the
//! analytic kernel's compliant rolling spin has no converged fixed point, says where and
//! why, and the branches below are traced: the centred two-bushing rotor scanned up to 30
//! times its highest pinned precession, where the spin ↔ normal-force iteration
//! `Ω ← W|d(Ω)|/R` stops contracting.

use crate::common;
use rub_analytic::{whirl_scan, AnalyticError, ContactLaw as AnalyticLaw, RubModel, WhirlRequest};
use rub_steady::{matched_analytic_model, trace_branches, BranchRequest};

const POINTS: usize = 200;

#[test]
fn a_failed_rolling_spin_fixed_point_ends_the_whirl_search_with_the_reason() {
    let (system, laws, slip) = common::two_bushing();
    let rigid = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    let highest = rigid
        .pinned_precessions(0.0)
        .unwrap()
        .iter()
        .fold(0.0_f64, |acc, p| acc.max(p.abs()));
    let range = (1e-3 * highest, 30.0 * highest);
    let phases = vec![0.0, 0.0];
    // Independently: the full scan of the analytic model the branches seed from fails,
    // at some W inside the range.
    let analytic = matched_analytic_model(&system, &laws[0], |_| Ok(None)).unwrap();
    let full = whirl_scan(
        &analytic,
        &WhirlRequest {
            min_backward_precession: range.0,
            max_backward_precession: range.1,
            points: POINTS,
            phases: phases.clone(),
        },
    );
    let Err(AnalyticError::SpinFixedPoint {
        backward_precession: failed_at,
        ..
    }) = full
    else {
        panic!("the full scan should fail its rolling spin fixed point: {full:?}");
    };
    let report = trace_branches(
        &system,
        &laws,
        slip,
        &BranchRequest {
            spin_range: (1.0, 1.2),
            precession_range: range,
            precession_points: POINTS,
            phase_points: 16,
            whirl_phases: vec![phases.clone()],
            max_points: 500,
        },
    )
    .expect("a failed fixed point in the seed search does not fail the run");
    assert_eq!(report.search_ends.len(), 1, "{:?}", report.search_ends);
    let end = &report.search_ends[0];
    assert!(end.contains("range edge"), "{end}");
    assert!(
        end.contains("compliant rolling spin did not converge"),
        "{end}"
    );
    let w_end: f64 = end
        .split("ends at W = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("no W in {end}"));
    // The search ends at the last grid point (the requested spacing) below the first
    // failure, and the scan up to there succeeds.
    let spacing = (range.1 - range.0) / (POINTS - 1) as f64;
    assert!(
        w_end < failed_at && failed_at - w_end <= spacing * (1.0 + 1e-12),
        "end {w_end}, failure {failed_at}, spacing {spacing}"
    );
    let shortened = whirl_scan(
        &analytic,
        &WhirlRequest {
            min_backward_precession: range.0,
            max_backward_precession: w_end,
            points: ((w_end - range.0) / spacing).round() as usize + 1,
            phases,
        },
    );
    assert!(shortened.is_ok(), "{shortened:?}");
}
