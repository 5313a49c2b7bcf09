//! Branch points and branch switching: a constructed pitchfork with a known answer, and
//! the symmetry-breaking branch point of the centred two-bushing rotor's cylindrical
//! whirl (docs/analytic.md, "Branch switching").

use crate::common;

use rub_steady::{
    continue_branch, switch_branch, ContinuationSettings, Criticality, Jacobians, Problem, Seed,
    SegmentEnd, SteadyError,
};

/// `F(a, b; p) = [p a − a³, b − p]`: the trivial branch `a = 0` and the pitchfork
/// `a² = p` crossing it at `p = 0`; `b` rides along so the Jacobian is a matrix.
struct Pitchfork;

impl Problem for Pitchfork {
    type Error = SteadyError;
    fn size(&self) -> usize {
        2
    }
    fn residual(&mut self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), SteadyError> {
        out[0] = p * u[0] - u[0].powi(3);
        out[1] = u[1] - p;
        Ok(())
    }
    fn jacobian(&mut self, u: &[f64], p: f64, out: &mut Jacobians) -> Result<(), SteadyError> {
        out.by_unknowns[(0, 0)] = p - 3.0 * u[0] * u[0];
        out.by_unknowns[(0, 1)] = 0.0;
        out.by_unknowns[(1, 0)] = 0.0;
        out.by_unknowns[(1, 1)] = 1.0;
        out.by_parameter[0] = u[0];
        out.by_parameter[1] = -1.0;
        Ok(())
    }
}

fn settings() -> ContinuationSettings {
    common::unit_settings(2, (-1.0, 1.0), 0.1)
}

#[test]
fn a_pitchfork_is_located_and_switched_onto_its_other_branch() {
    let settings = settings();
    let run = continue_branch(&mut Pitchfork, &[0.0, -0.9], -0.9, 1.0, &settings).unwrap();
    // One branch point, no fold (dp/ds > 0 all along the trivial branch).
    assert!(run.folds.is_empty(), "{:?}", run.folds);
    assert_eq!(run.branch_points.len(), 1, "{:?}", run.branch_points);
    let at = &run.branch_points[0];
    // Bisected to 1e-10 of a step (≤ 0.1) on the trivial branch, where p is the arclength
    // up to the scale: |p| ≤ 1e-11, taken as 1e-10.
    assert!(at.parameter.abs() <= 1e-10, "{at:?}");
    assert!(at.unknowns[0].abs() <= 1e-12, "{at:?}");
    let start = switch_branch(&mut Pitchfork, at, 1e-2, &settings)
        .unwrap()
        .expect("switched");
    let (u, p, direction) = (start.unknowns, start.parameter, start.direction);
    // The other branch: a ≠ 0 on a² = p (a corrected point solves F to the tolerance).
    assert!(u[0].abs() > 5e-3, "{u:?}");
    assert!((u[0] * u[0] - p).abs() <= 1e-12, "{u:?} {p}");
    // Its direction at the branch point is along a (the null vector orthogonal to the
    // trivial branch's tangent (0, 1, 1)/√2).
    assert!(direction[0].abs() > 0.999, "{direction:?}");
    let away = rub_steady::continue_from(&mut Pitchfork, &u, p, &direction, &settings).unwrap();
    for point in &away.points {
        let a = point.unknowns[0];
        assert!((a * a - point.parameter).abs() <= 1e-10, "{point:?}");
    }
    assert!(away.points.last().unwrap().unknowns[0].abs() > 0.9);
}

#[test]
fn centred_rotor_cylindrical_whirl_pitchfork_is_switched_to_an_asymmetric_branch() {
    // tb-centred (v_ε = 1e-3 ΩR at each spin): the cylindrical (in-phase) whirl gains
    // stability rising through a real eigenvalue near 7.84 rad/s; the branch crossing it
    // there has a relative contact phase neither 0 nor π.
    let report = common::study_centred_branches((7.6, 8.0), (200.0, 1100.0));
    let (parent, cylindrical) = report
        .branches
        .iter()
        .enumerate()
        .find(|(_, b)| matches!(&b.seed, Seed::Whirl { phases } if phases[1] == 0.0))
        .expect("the cylindrical whirl");
    let crossing = cylindrical
        .real_crossings
        .iter()
        .find(|r| r.located)
        .expect("a located branch point");
    assert!(crossing.spin > 7.7 && crossing.spin < 7.9, "{crossing:?}");
    // At the branch point the crossing is a real eigenvalue, not the fold: no fold here.
    assert!(cylindrical.folds.is_empty(), "{:?}", cylindrical.folds);
    let switched: Vec<_> = report
        .branches
        .iter()
        .filter(|b| matches!(b.seed, Seed::BranchPoint { branch, .. } if branch == parent))
        .collect();
    assert_eq!(switched.len(), 1, "{:?}", report.failed_seeds);
    let branch = switched[0];
    let phases: Vec<f64> = branch
        .points
        .iter()
        .map(|p| (p.solution.contacts[1].phase - p.solution.contacts[0].phase).abs())
        .collect();
    let largest = phases.iter().copied().fold(0.0, f64::max);
    // Intermediate phase: away from 0 by far more than the rounding of a symmetric
    // solution (1e-14 rad here) and away from π.
    assert!(
        largest > 1e-2 && largest < 3.0,
        "largest |φ₂ − φ₁| = {largest}"
    );
    // Every point of the switched branch is a steady solution of the same equations
    // near the branch point in spin (a pitchfork: Ω − Ω* ∝ φ²).
    assert!(branch
        .points
        .iter()
        .all(|p| (p.solution.spin - crossing.spin).abs() < 0.2));
    // The cylindrical whirl's stable segment starts at that branch point; the switched
    // branch next to it is unstable, so the branch point is subcritical there.
    let segment = report
        .stable_segments
        .iter()
        .find(|s| s.branch == parent)
        .expect("a stable cylindrical segment");
    assert_eq!(
        segment.ends.0,
        SegmentEnd::BranchPoint(Criticality::Subcritical),
        "{segment:?}"
    );
}
