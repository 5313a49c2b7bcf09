//! Exact (set-valued) Coulomb friction with the compliant normal law
//! (`rub_steady::coulomb`) against independent answers: the linearly compliant analytic
//! whirl window of `rub_analytic` and its rolling kinematics (black-case-a), the
//! `v_ε → 0` extrapolation of the regularised branches' eigenvalues (tb-centred), and
//! the rigid-contact constrained linearisation as `k_c → ∞`.

use crate::common;

use num_complex::Complex64;
use rub_analytic::{ContactLaw as AnalyticLaw, RubModel};
use rub_dynamics::ContactLaw;
use rub_model::System;
use rub_steady::{
    orbit_state, rolling_forces, solve_steady, stability, trace_exact_branch, trace_exact_branches,
    BoundaryKind, BranchRequest, CoulombContact, CoulombModel, CoulombPoint, SlipScaling,
    SolutionRegime, SteadyModel,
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
    let solved = model
        .solve(&start, spin)
        .unwrap_or_else(|e| panic!("exact rolling at {spin}: {e}"));
    (model, solved)
}

#[test]
fn black_case_a_exact_whirl_window_is_the_compliant_analytic_window() {
    // The normal law of configs/black-case-a.toml is linear (exponent 1, k_c = 400), so
    // the analytic model with the linear spring k = 400 is the same contact on the
    // steady orbit (δ̇ = 0 there, the damping does not enter the solution): its band
    // edges (Brent to 1e-12 in W) and the exact model's cone boundaries (Newton to 1e-11
    // scaled) are the same points, to 1e-9 relative.
    let (system, laws, _) = common::black_case_a();
    let (lower, upper) = common::black_compliant_window();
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
        &[],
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
    assert!(at(upper).continuous, "{:?}", at(upper));
    assert!(!at(lower).continuous, "{:?}", at(lower));
}

#[test]
fn black_case_a_exact_rolling_has_the_exact_kinematics() {
    // Rolling: the slip row is an equation, so ω = −ΩR/|d| and v = t·ḋ + ΩR = 0 to
    // Newton's tolerance (1e-11 of the scaled unknowns); 1e-10 relative is a decade above it.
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
    let (_, upper) = common::black_compliant_window();
    let request = common::black_request((0.018, 0.036));
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let report = &exact.report;
    let whirl_top = report
        .branches
        .iter()
        .flat_map(|b| &b.points)
        .filter(|p| p.solution.regime() == SolutionRegime::Whirl)
        .map(|p| p.solution.spin)
        .fold(0.0_f64, f64::max);
    assert!(
        ((whirl_top - upper) / upper).abs() <= 1e-9,
        "{whirl_top} vs {upper}"
    );
}

/// tb-centred's contact law (k_c, α of configs/study/tb-centred.toml) with tanh friction
/// at a fixed absolute `v_ε` (m/s).
fn centred_law(stiffness: f64, slip_scale: f64) -> ContactLaw {
    common::tanh_law(stiffness, 50.0, slip_scale)
}

/// The regularised in-phase whirl's eigenvalues at spin `Ω` and absolute `v_ε`.
fn regularised_eigenvalues(stiffness: f64, slip_scale: f64, spin: f64) -> Vec<Complex64> {
    let rotor = common::study_centred_rotor();
    let system = rotor.system().unwrap();
    let laws = vec![centred_law(stiffness, slip_scale); 2];
    let mut model = SteadyModel::new(&system, laws, SlipScaling::Fixed).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness }).unwrap();
    let forces = rolling_forces(&analytic, spin, &[0.0, 0.0]).unwrap();
    let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
    let solution = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
    stability(&mut model, &solution.state, solution.precession, spin)
        .unwrap()
        .eigenvalues
}

fn exact_eigenvalues(stiffness: f64, spin: f64) -> Vec<Complex64> {
    let rotor = common::study_centred_rotor();
    let system = rotor.system().unwrap();
    let laws = vec![centred_law(stiffness, 1.0); 2];
    let (model, solved) = exact_rolling(&system, &laws, stiffness, spin, &[0.0, 0.0]);
    model.stability(&solved, spin).unwrap().eigenvalues
}

#[test]
fn centred_exact_phase_eigenvalue_is_the_limit_of_the_regularised_ones() {
    for spin in [4.2, 6.0] {
        let regularised: Vec<f64> = [8e-6, 8e-7, 8e-8]
            .iter()
            .map(|&v| common::phase_eigenvalue(&regularised_eigenvalues(2e7, v, spin)))
            .collect();
        // λ(v_ε) = λ₀ + a v_ε + b v_ε² + …: the quadratic through the three points
        // (v_ε/8e-6 = 1, 0.1, 0.01) extrapolated to 0, and the linear (Richardson) one
        // through the two smallest, λ₃ − (λ₂ − λ₃)/9. Their difference estimates the
        // truncation of the cheaper one (the neglected b-term), so it bounds the
        // quadratic's error with margin 3. The floor 1e-5 1/s is the rounding of the
        // eigenvalue itself: the phase eigenvalue is ~1e-4 of the others at 4.2 rad/s, the
        // rolling solutions nearly form a family in the relative phase (both Newton solves
        // stagnate along it at scaled steps ~3e-7; `CoulombModel::solve`) and `A_c` is
        // strongly non-normal; measured: |exact − extrapolated| = 4.1e-6 at 4.2 and 7.9e-6
        // at 6.0 rad/s, against extrapolation differences 1.7e-6 and 1.6e-5.
        let [l1, l2, l3] = [regularised[0], regularised[1], regularised[2]];
        let linear = l3 - (l2 - l3) / 9.0;
        // Lagrange at 0 through x = 1, 0.1, 0.01.
        let (x1, x2, x3) = (1.0_f64, 0.1_f64, 0.01_f64);
        let quadratic = l1 * (x2 * x3) / ((x1 - x2) * (x1 - x3))
            + l2 * (x1 * x3) / ((x2 - x1) * (x2 - x3))
            + l3 * (x1 * x2) / ((x3 - x1) * (x3 - x2));
        let tolerance = (3.0 * (quadratic - linear).abs()).max(1e-5);
        let exact = common::phase_eigenvalue(&exact_eigenvalues(2e7, spin));
        assert!(
            (exact - quadratic).abs() <= tolerance,
            "Ω = {spin}: exact {exact}, extrapolated {quadratic} (linear {linear}), \
             regularised {regularised:?}, tolerance {tolerance}"
        );
        // The regularised eigenvalue is O(v_ε) (the exact limit is 1e2–1e4 times smaller
        // than at v_ε = 8e-6) and of the other sign: the in-phase whirl is weakly stable
        // in the exact limit, unstable at the configured v_ε.
        assert!(exact < 0.0 && l1 > 100.0 * exact.abs(), "{exact} vs {l1}");
    }
}

#[test]
fn exact_rolling_eigenvalues_tend_to_the_rigid_ones_like_one_over_k_c() {
    // black-case-a at Ω = 0.025 (inside the window): the rigid-contact constrained
    // linearisation (rub_steady::rigid) against the exact-friction one at k_c = 4e3, 4e4,
    // 4e5 (10, 100, 1000 × the config's). The exact model's extra eigenvalues are the
    // contact's radial modes (|λ| ~ √(k_c/m), far from the rigid ones); the distance of
    // each rigid eigenvalue to the nearest exact one must fall by ~10 per decade of k_c
    // (first-order in the compliance 1/k_c): ratios within [5, 20].
    use rub_steady::{RigidContactModel, RigidKinematics};
    let (system, _, _) = common::black_case_a();
    let spin = 0.025;
    let analytic = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    let rigid = RigidContactModel::new(&system).unwrap();
    let forces = rolling_forces(&analytic, spin, &[0.0]).unwrap();
    let solution = rigid
        .solution(&analytic, &forces, spin, RigidKinematics::Rolling)
        .unwrap();
    let rigid_values = rigid.stability(&solution).unwrap().eigenvalues;
    let errors: Vec<f64> = [4e3, 4e4, 4e5]
        .iter()
        .map(|&k| {
            let laws = vec![common::law(k, 1.0)];
            let (model, solved) = exact_rolling(&system, &laws, k, spin, &[0.0]);
            let values = model.stability(&solved, spin).unwrap().eigenvalues;
            common::eigenvalue_error(&rigid_values, &values)
        })
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((5.0..=20.0).contains(&ratio), "errors {errors:?}");
    }
}

/// `configs/study/tb-three-quarter.toml`: the study rotor with its CG at 0.03 m, so the
/// bushing at 0.04 m carries 2–13 times the load of the one at 0.
fn three_quarter() -> System {
    let mut rotor = common::study_centred_rotor();
    rotor.rotor_cg_station = 0.03;
    rotor.system().unwrap()
}

/// The phase φ₂ in (−10°, 0) where contact 1's `F/N` reaches `−μ` on the linearly
/// compliant analytic rolling family at spin `Ω` (bisection, 60 halvings).
fn cone_edge_phase(analytic: &RubModel, spin: f64, mu: f64) -> f64 {
    let g = |phi: f64| {
        let f = rolling_forces(analytic, spin, &[0.0, phi]).unwrap();
        f.friction_force[0] / f.normal_force[0] + mu
    };
    let (mut a, mut b) = (-10f64.to_radians(), 0.0);
    assert!(g(a) * g(b) < 0.0);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if g(m) * g(a) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn three_quarter_exact_whirl_is_mixed_at_the_cone_edge() {
    // Rolling at both bushings needs |d_1| = |d_2| (equal R), i.e. N_1 = N_2, which no
    // relative phase of the rolling family gives on this rotor: the exact-limit lower band
    // has bushing 1 slipping forward on its cone edge and bushing 2 rolling.
    let system = three_quarter();
    let laws = vec![centred_law(2e7, 8e-6); 2];
    let request = BranchRequest::for_system(&system, (4.0, 7.5), None, 400, 24).unwrap();
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 2e7 }).unwrap();
    let near = |spin: f64| {
        let in_phase = exact
            .report
            .branches
            .iter()
            .flat_map(|b| b.points.iter())
            .filter(|p| p.solution.contacts[1].phase.abs() < 10f64.to_radians());
        rub_steady::nearest_in_spin(in_phase, spin)
            .expect("a near-in-phase exact whirl point")
            .solution
            .clone()
    };
    for spin in [4.5, 5.0, 6.0] {
        let s = near(spin);
        assert!((s.spin - spin).abs() < 0.05, "{} vs {spin}", s.spin);
        let [c1, c2] = [&s.contacts[0], &s.contacts[1]];
        assert_eq!(c1.regime, rub_steady::ContactRegime::Slipping);
        assert_eq!(c2.regime, rub_steady::ContactRegime::Rolling);
        // Kinematics: ω = −ΩR/|d_2| (rolling) and v_1 = ω|d_1| + ΩR (slip) to rounding.
        let (r, c) = (2.0e-3, 25.0e-6);
        let rolling = -s.spin * r / (c2.displacement_ratio * c);
        assert!((s.precession - rolling).abs() <= 1e-12 * rolling.abs());
        let slip = s.precession * c1.displacement_ratio * c + s.spin * r;
        assert!((c1.slip_velocity - slip).abs() <= 1e-9 * s.spin * r);
        assert!(slip > 0.0 && (c1.utilisation - 1.0).abs() <= 1e-9);
        // Independent: the phase where the compliant analytic family reaches the cone at
        // bushing 1. The analytic family precesses with bushing 1 rolling, so it differs
        // by the slip ratio v_1/ΩR (≤ 1.4e-3 here) in ω; measured 2e-4 rad at 6.0 rad/s,
        // tolerance 1e-3 rad.
        let edge = cone_edge_phase(&analytic, s.spin, 0.2);
        assert!(
            (c2.phase - edge).abs() <= 1e-3,
            "Ω = {}: phase {} vs cone edge {edge}",
            s.spin,
            c2.phase
        );
    }
}

#[test]
fn three_quarter_regularised_branches_hold_the_conical_whirl_the_sweep_lands_on() {
    // At the configured v_ε the in-phase seed's branch (φ₂ ≈ −2°) is unstable (a real
    // eigenvalue of the relative phase), and the out-of-phase seed used to fail (the
    // compliant start at exactly π lifts off). The simulation settles at φ₂ 167–180°
    // (docs/study.md): the regularised report must hold a stable whirl there.
    let system = three_quarter();
    let laws = vec![centred_law(2e7, 8e-6); 2];
    let request = BranchRequest::for_system(&system, (4.0, 7.5), None, 400, 24).unwrap();
    let report = rub_steady::trace_branches(&system, &laws, SlipScaling::Fixed, &request).unwrap();
    for spin in [4.5, 5.5, 6.0] {
        let stable_conical = report
            .branches
            .iter()
            .flat_map(|b| b.points.iter())
            .any(|p| {
                (p.solution.spin - spin).abs() < 0.1
                    && p.solution.contacts[1].phase.abs() > 150f64.to_radians()
                    && p.solution.regime() == SolutionRegime::Whirl
                    && p.stability.is_stable()
            });
        assert!(stable_conical, "no stable conical whirl near {spin} rad/s");
    }
}

/// The relative phase `arg(d_2/d_1)` (rad) at each sample.
struct RelativePhase {
    samples: Vec<(f64, f64)>,
}

impl rub_dynamics::Observer for RelativePhase {
    fn on_sample(&mut self, sample: &rub_dynamics::Sample<'_>) {
        let c = sample.contacts;
        self.samples
            .push((sample.time, (c[1].displacement / c[0].displacement).arg()));
    }
}

#[test]
fn three_quarter_in_phase_whirl_grows_at_its_predicted_rate() {
    // The near-in-phase regularised whirl at 5.0 and 5.5 rad/s (v_ε = 8e-6 m/s): one
    // real eigenvalue (+10.3 and +25.4 1/s, the relative phase), not an artefact of the
    // Jacobian. The integrator, started on the orbit plus 1e-7 of the state along the
    // eigenvector, must show the relative phase growing at that rate. Unbalanced, the
    // eigenvalue solver also reported +3548 1/s at 5.5 (two unstable), which the
    // integrator does not show: no growth of rounding over 4 ms, where e^14 was due.
    let system = three_quarter();
    let laws = vec![centred_law(2e7, 8e-6); 2];
    for spin in [5.0, 5.5] {
        let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 2e7 }).unwrap();
        let mut model = SteadyModel::new(&system, laws.clone(), SlipScaling::Fixed).unwrap();
        let forces = rolling_forces(&analytic, spin, &[0.0, -1f64.to_radians()]).unwrap();
        let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
        let whirl = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
        assert_eq!(whirl.regime(), SolutionRegime::Whirl);
        assert!(whirl.contacts[1].phase.abs() < 5f64.to_radians());
        let report = stability(&mut model, &whirl.state, whirl.precession, spin).unwrap();
        let growth = report.least_damped;
        assert!(growth.re > 1.0 && growth.im == 0.0, "{growth}");
        assert_eq!(report.unstable_count, 1, "{:?}", &report.eigenvalues[..3]);
        let (vector, largest) = common::real_eigenvector(&mut model, &whirl, spin, growth);
        let size = whirl.state.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        let perturbed: Vec<f64> = whirl
            .state
            .iter()
            .zip(&vector)
            .map(|(y, v)| y + 1e-7 * size * v / largest)
            .collect();
        let mut equations = model.equations_at(spin).unwrap();
        let mut observer = RelativePhase {
            samples: Vec::new(),
        };
        let settings = rub_dynamics::SimulationSettings {
            start_time: 0.0,
            end_time: 5.5 / growth.re,
            integrator: rub_dynamics::IntegratorOptions {
                method: rub_dynamics::Method::Bdf,
                relative_tolerance: 1e-10,
                absolute_tolerance: 1e-16,
                sample_interval: 1e-3,
                ..rub_dynamics::IntegratorOptions::default()
            },
        };
        rub_dynamics::simulate(&mut equations, &perturbed, &settings, &mut observer).unwrap();
        let phase0 = whirl.contacts[1].phase;
        let at = |time: f64| {
            observer
                .samples
                .iter()
                .min_by(|a, b| (a.0 - time).abs().total_cmp(&(b.0 - time).abs()))
                .map(|&(t, phase)| (t, (phase - phase0).abs()))
                .unwrap()
        };
        let ((t1, p1), (t2, p2)) = (at(1.0 / growth.re), at(5.0 / growth.re));
        let measured = (p2 / p1).ln() / (t2 - t1);
        // Over e^1 … e^5 of growth the phase offset stays below 2e-6 rad, so nonlinear terms
        // are ~1e-4 of it; the other modes start at the eigenvector's rounding and decay;
        // the integrator at rtol 1e-10 resolves the phase to ~1e-9 rad against offsets from
        // 3e-8: 1e-3 relative leaves margin (measured 10.3097 against 10.3097 at 5.0 rad/s).
        let error = (measured - growth.re).abs() / growth.re;
        assert!(
            error <= 1e-3,
            "measured {measured}, predicted {} ({error:e})",
            growth.re
        );
    }
}

/// tb-centred's exact-limit in-phase whip at spin `Ω`, both bushings slipping forward,
/// solved by Newton from the exact rolling whirl at 8.3 rad/s (just below its cone edge,
/// where the whirl turns into this whip), for the rotor with polar inertia `polar`:
/// `(model, unknowns)`.
fn centred_exact_whip(polar: f64, spin: f64) -> (CoulombModel, Vec<f64>) {
    let mut rotor = common::study_centred_rotor();
    rotor.rotor_polar_inertia = polar;
    let system = rotor.system().unwrap();
    let laws = vec![centred_law(2e7, 1.0); 2];
    let (mut model, rolling) = exact_rolling(&system, &laws, 2e7, 8.3, &[0.0, 0.0]);
    let n = model.n_coordinates();
    model
        .set_labels(vec![CoulombContact::Slipping { direction: 1.0 }; 2])
        .unwrap();
    let start = model.unknowns(&rolling[..2 * n], rolling[2 * n], &[]);
    let solved = model
        .solve(&start, spin)
        .unwrap_or_else(|e| panic!("exact whip at {spin}: {e}"));
    (model, solved)
}

#[test]
fn centred_exact_whip_growth_is_spin_independent_and_gyroscopically_decoupled() {
    // The branch check reads +93.93 1/s on tb-centred's exact whip at every spin. With
    // both contacts slipping forward, F_j = −μN_j does not depend on Ω, and the in-phase
    // (cylindrical) orbit does not tilt, so ΩG does not act on it: the orbit is the same
    // at every spin. Its least-damped mode is cylindrical too (equal at both bushings), so
    // the growth rate is spin-independent physics, not an interpolation artefact.
    // Independent checks: Newton at each spin separately, and the same rotor with the
    // polar inertia (the only way Ω enters) set to 0 and doubled.
    let reference = {
        let (model, u) = centred_exact_whip(2.0e-4, 10.0);
        model.stability(&u, 10.0).unwrap()
    };
    let growth = reference.least_damped.re;
    assert!(
        growth > 90.0 && growth < 100.0,
        "{}",
        reference.least_damped
    );
    // The mode moves both bushings alike (cylindrical): equal magnitudes and phases at the
    // two contacts (normalised: the largest component is 1), to the eigenvector's rounding,
    // which the 1e-4 relative resolution of its eigenvalue bounds: 1e-3.
    let [m1, m2] = [&reference.mode_shape[0], &reference.mode_shape[1]];
    let mismatch = (m1.radial - m2.radial)
        .norm()
        .max((m1.tangential - m2.tangential).norm());
    assert!(mismatch <= 1e-3, "mode not cylindrical: {m1:?} vs {m2:?}");
    for (polar, spin) in [
        (2.0e-4, 8.6),
        (2.0e-4, 12.0),
        (2.0e-4, 14.0),
        (0.0, 10.0),
        (4.0e-4, 10.0),
    ] {
        let (model, u) = centred_exact_whip(polar, spin);
        let report = model.stability(&u, spin).unwrap();
        let solution = model.describe(&u, spin);
        eprintln!(
            "I_p = {polar}, Ω = {spin}: least damped {}",
            report.least_damped
        );
        // Tolerance: the pair 93.9 ± 1165i of a strongly non-normal matrix with entries
        // up to ~1e9 1/s (k_c/m) is resolved to ~1e-4 relative: along the traced branch,
        // whose orbit is the same to 1e-16 at every point, it reads 93.919–93.933 1/s
        // (`rubsim branches`). 1e-3 relative (0.09 1/s) covers that rounding, while a
        // gyroscopic contribution (the conical whip's rate moves by 0.5 1/s over 7.5–13.7
        // rad/s, I_p changes the spectrum by more than 1 1/s, checked below) would not fit.
        assert!(
            (report.least_damped.re - growth).abs() <= 1e-3 * growth,
            "I_p = {polar}, Ω = {spin}: {} vs {growth}",
            report.least_damped
        );
        // The orbit itself does not depend on Ω: same precession, the slip grows with ΩR.
        assert!((solution.precession - u[2 * model.n_coordinates()]).abs() == 0.0);
        assert!(solution.contacts.iter().all(|c| c.slip_velocity > 0.0));
        let reference_precession = {
            let (m, r) = centred_exact_whip(2.0e-4, 10.0);
            r[2 * m.n_coordinates()]
        };
        assert!(
            (solution.precession - reference_precession).abs() <= 1e-9 * reference_precession.abs(),
            "Ω = {spin}: ω {} vs {reference_precession}",
            solution.precession
        );
    }
    // Ω does enter the whip's linearisation elsewhere (the conical modes): with the polar
    // inertia changed the spectrum differs, so the equality above is not because G is
    // absent from the model.
    let (model, u) = centred_exact_whip(4.0e-4, 10.0);
    let other = model.stability(&u, 10.0).unwrap();
    let largest_change = reference
        .eigenvalues
        .iter()
        .zip(&other.eigenvalues)
        .fold(0.0_f64, |a, (x, y)| a.max((x - y).norm()));
    assert!(
        largest_change > 1.0,
        "spectrum unchanged by I_p: {largest_change}"
    );
}

/// The largest departure of `|d_j|` from `radius` over samples in `[from, to)` (m).
fn radial_envelope(
    samples: &[(f64, Vec<f64>, Vec<f64>)],
    radii: &[f64],
    from: f64,
    to: f64,
) -> f64 {
    samples
        .iter()
        .filter(|(t, _, _)| *t >= from && *t < to)
        .flat_map(|(_, d, _)| d.iter().zip(radii).map(|(d, r)| (d - r).abs()))
        .fold(0.0, f64::max)
}

/// The pair of `whirl`'s eigenvalues nearest `frequency` (rad/s, rotating frame): the
/// integrator (DP5: explicit, no numerical damping at resolved frequencies, unlike BDF),
/// started on the orbit plus 1e-6 of the state along the pair's eigenvector, must show
/// the contact radii's departure decaying at the pair's rate. Returns the pair.
fn assert_pair_decays(
    model: &mut SteadyModel,
    whirl: &rub_steady::SteadySolution,
    frequency: f64,
) -> Complex64 {
    let spin = whirl.spin;
    let report = stability(model, &whirl.state, whirl.precession, spin).unwrap();
    let pair = *report
        .eigenvalues
        .iter()
        .filter(|v| v.im > 0.0)
        .min_by(|a, b| {
            (a.im - frequency)
                .abs()
                .total_cmp(&(b.im - frequency).abs())
        })
        .unwrap();
    assert!((pair.im - frequency).abs() < 0.05 * frequency, "{pair}");
    assert!(
        pair.re < -50.0,
        "the contact normal pair is not damped: {pair}"
    );
    let perturbed = common::perturbed_along(model, whirl, spin, pair, 1e-6);
    let mut equations = model.equations_at(spin).unwrap();
    let mut observer = common::ContactRecord::default();
    let decay = -pair.re;
    let settings = common::tight_settings(4.5 / decay, 1e-5);
    rub_dynamics::simulate(&mut equations, &perturbed, &settings, &mut observer).unwrap();
    let radii: Vec<f64> = whirl
        .contacts
        .iter()
        .map(|c| c.displacement_ratio * 25.0e-6)
        .collect();
    // Envelopes over windows of 1/(4 decay) (4–8 periods of the pair at 150–250 1/s)
    // centred at 1/decay and 4/decay: e^-1 and e^-4 of the start.
    let window = 0.25 / decay;
    let envelope = |t: f64| {
        radial_envelope(
            &observer.samples,
            &radii,
            t - window / 2.0,
            t + window / 2.0,
        )
    };
    let (t1, t2) = (1.0 / decay, 4.0 / decay);
    let measured = (envelope(t2) / envelope(t1)).ln() / (t2 - t1);
    eprintln!("Ω = {spin}: pair {pair}, measured decay rate {measured} 1/s");
    // Tolerance 5 %: each envelope is a maximum over a window in which the envelope itself
    // changes by e^(±1/8) (at the same relative position in both windows, so nearly
    // cancelling in the ratio) and is sampled at 1e-5 s against a period of ≥ 3.6e-4 s
    // (≤ 0.4 %); the perturbation is 1e-6 of the state (a few % of the penetration; the
    // linear normal law is exactly linear in δ), so the departure is linear; an unstable
    // eigenvalue elsewhere (|λ| ≤ 10 1/s) grows from rounding only.
    assert!(
        (measured - pair.re).abs() <= 0.05 * decay,
        "measured {measured}, predicted {}",
        pair.re
    );
    pair
}

#[test]
fn three_quarter_contact_normal_pair_decays_at_its_predicted_rate() {
    // On the near-in-phase regularised whirl at 4.48 rad/s (v_ε = 8e-6 m/s) the unbalanced
    // eigenvalue solver reported a pair +53 ± 17340i 1/s near the contact's normal
    // frequency. The balanced linearisation gives that pair a negative real part (the
    // contacts' radial mode, √(k_c/m) scale), and the integrator shows it decaying so.
    let system = three_quarter();
    let laws = vec![centred_law(2e7, 8e-6); 2];
    let spin = 4.48;
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 2e7 }).unwrap();
    let mut model = SteadyModel::new(&system, laws, SlipScaling::Fixed).unwrap();
    let forces = rolling_forces(&analytic, spin, &[0.0, -1f64.to_radians()]).unwrap();
    let start = orbit_state(&analytic, &model, &forces, spin).unwrap();
    let whirl = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
    assert_eq!(whirl.regime(), SolutionRegime::Whirl);
    assert_pair_decays(&mut model, &whirl, 17340.0);
}

#[test]
fn overhung_conical_whirl_is_traced_and_its_contact_pair_decays() {
    // configs/study/tb-overhung.toml: rotor CG at 0.06 m, beyond the bushing at 0.04. The
    // regularised conical seed at φ₂ = π lifts off; restarted from the exact limit's
    // mixed orbit (φ₂ ≈ −162° … −179°) it converges. The pair near the contact's normal
    // frequency (reported +65 ± 13592i by the unbalanced solver at 2.5 rad/s) decays.
    let laws = vec![centred_law(2e7, 8e-6); 2];
    let (_, system, solution) = common::overhung_conical_solution(&laws, (2.4, 2.6), 2.5);
    assert!((solution.spin - 2.5).abs() < 0.05);
    assert_eq!(solution.regime(), SolutionRegime::Whirl);
    let mut model = SteadyModel::new(&system, laws, SlipScaling::Fixed).unwrap();
    assert_pair_decays(&mut model, &solution, 14600.0);
}

/// The spin interval of the exact-limit in-phase whirl branch through `spin` (rad/s) of
/// the anemometer rotor (tb-centred's) traced over `range`: `(lowest, highest)` spin of
/// its rolling-whirl points, and the stop reasons of its two ends.
fn anemometer_in_phase_whirl(range: (f64, f64), spin: f64) -> ((f64, f64), [String; 2]) {
    let system = common::study_centred_rotor().system().unwrap();
    let laws = vec![centred_law(2e7, 1.0); 2];
    let request = BranchRequest::for_system(&system, range, None, 400, 24).unwrap();
    let exact = trace_exact_branches(&system, &laws, &request).unwrap();
    let in_phase_whirl = |p: &rub_steady::BranchPoint| {
        p.solution.regime() == SolutionRegime::Whirl && p.solution.contacts[1].phase.abs() < 0.1
    };
    let branch = exact
        .report
        .branches
        .iter()
        .find(|b| {
            b.points
                .iter()
                .any(|p| in_phase_whirl(p) && (p.solution.spin - spin).abs() < 0.05)
        })
        .expect("an in-phase whirl branch through the spin");
    let spins = branch
        .points
        .iter()
        .filter(|p| in_phase_whirl(p))
        .map(|p| p.solution.spin);
    let lowest = spins.clone().fold(f64::INFINITY, f64::min);
    let highest = spins.fold(f64::NEG_INFINITY, f64::max);
    let stops = branch.stops.map(|s| rub_steady::stop_name(s).to_string());
    ((lowest, highest), stops)
}

#[test]
fn anemometer_exact_whirl_branch_does_not_depend_on_the_spin_range() {
    // Without restarts the continuation of the lower in-phase whirl stalls on its step
    // limit on the near-family of relative phases, at a spin set by where the seed falls
    // (5.16 rad/s over 2–40 rad/s, 3.88 over 2–30). Restarted past each stall, the branch
    // runs to the range end below and to its cone edge above (8.371 rad/s,
    // docs/analytic.md), whatever the range above it.
    let (a, stops_a) = anemometer_in_phase_whirl((2.0, 40.0), 5.0);
    let (b, stops_b) = anemometer_in_phase_whirl((2.0, 30.0), 5.0);
    // Below, both run to the range end (the continuation's last point lies one step past
    // 2 rad/s, so its spin depends on the step sequence: only the stop is compared).
    // Above, the end is the cone edge, located by Newton on the rates with the margin
    // appended (scaled tolerance 1e-11): equal to 1e-9 relative whatever the range.
    for (ends, stops) in [(a, &stops_a), (b, &stops_b)] {
        assert!(
            ends.0 <= 2.0 && stops[0] == "range end",
            "lower end {} ({stops:?})",
            ends.0
        );
    }
    assert!(
        (a.1 - b.1).abs() <= 1e-9 * a.1,
        "2–40: {a:?} ({stops_a:?}); 2–30: {b:?} ({stops_b:?})"
    );
    assert!((a.1 - 8.371).abs() < 1e-3, "upper end {}", a.1);
}
