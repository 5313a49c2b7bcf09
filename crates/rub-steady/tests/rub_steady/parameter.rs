//! Continuation in a parameter other than spin: black-case-a's rolling
//! whirl at Ω = 0.025 rad/s traced in the friction coefficient μ. Rolling needs
//! `|F_t| ≤ μN`, and the rolling orbit (its `W`, `|d|`, `N`, `F_t`) does not depend on μ,
//! so whirl must end, and the branch fold in μ, at `μ_c = |F_t|/N` of the linearly
//! compliant analytic rolling solution (rub-analytic, k_c = 400): the known answer.

use crate::common;

use rub_analytic::{ContactLaw as AnalyticLaw, RubModel, SingleContact};
use rub_steady::{
    orbit_state, rolling_forces, solve_steady, trace_in_parameter, SolutionRegime, SteadyModel,
};

fn black_with_mu(mu: f64) -> rub_model::System {
    rub_analytic::reference::single_contact_system(&SingleContact {
        friction_coefficient: mu,
        ..rub_analytic::reference::BLACK_CASE_A
    })
    .unwrap()
}

#[test]
fn whirl_traced_in_mu_ends_where_friction_no_longer_holds_the_rolling_orbit() {
    let (_, laws, slip) = common::black_case_a();
    let spin = 0.025;
    let system = black_with_mu(0.3);
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let forces = rolling_forces(&analytic, spin, &[0.0]).unwrap();
    let critical = forces.friction_force[0].abs() / forces.normal_force[0];
    let mut model = SteadyModel::new(&system, laws.clone(), slip).unwrap();
    let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
    let seed = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
    let branch = trace_in_parameter(
        |mu| SteadyModel::new(&black_with_mu(mu), laws.clone(), slip),
        &seed,
        0.3,
        (0.5 * critical, 0.3),
        2000,
    )
    .unwrap();
    // The label change: the pair of consecutive points where whirl turns into not-whirl.
    let labels: Vec<(f64, bool)> = branch
        .points
        .iter()
        .zip(&branch.parameter)
        .map(|(p, mu)| (*mu, p.solution.regime() == SolutionRegime::Whirl))
        .collect();
    let pair = labels
        .windows(2)
        .find(|w| w[0].1 != w[1].1)
        .expect("a whirl label change");
    let (below, above) = (pair[0].0.min(pair[1].0), pair[0].0.max(pair[1].0));
    // With tanh friction (v_ε = 1e-3 ΩR) a contact counts as rolling while its slip is
    // below atanh(0.98) v_ε (the simulation's rule, physics.md §4), i.e. while
    // |F_t|/(μN) ≤ 0.98: whirl ends at μ = μ_c / 0.98, which must lie between the two
    // points; the slip also shifts F_t/N by O(ε) = 1e-3 (0.2 % margin).
    let boundary = critical / (1.0 - rub_dynamics::ROLLING_CONE_MARGIN);
    assert!(
        boundary >= below * (1.0 - 2e-3) && boundary <= above * (1.0 + 2e-3),
        "whirl label changes between μ = {below} and {above}, expected {boundary}"
    );
    // Below μ_c there is no rolling orbit: the branch folds in μ there and comes back as
    // the whip near the lowest root W₀ = 1.0349 (ω ≈ −1.03), which exists above the fold
    // too. The fold is where friction saturates: μ_c shifted by the regularisation's
    // O(ε) slip (measured +1.7e-3 relative; bound 5 ε).
    assert_eq!(branch.folds.len(), 1, "{:?}", branch.folds);
    let (fold, _) = branch.folds[0];
    assert!(
        (fold / critical - 1.0).abs() <= 5e-3,
        "fold at μ = {fold}, μ_c = {critical}"
    );
    assert!(branch.parameter.iter().all(|mu| *mu >= fold * (1.0 - 1e-9)));
    let far_side = branch.points.first().unwrap();
    assert_eq!(far_side.solution.regime(), SolutionRegime::Whip);
    assert!(
        (far_side.solution.precession + rub_analytic::reference::BLACK_CASE_A_WHIP_ROOTS[0]).abs()
            < 0.01,
        "{}",
        far_side.solution.precession
    );
    assert_eq!(
        branch.stops,
        [
            rub_steady::StopReason::ParameterRange,
            rub_steady::StopReason::ParameterRange
        ]
    );
}
