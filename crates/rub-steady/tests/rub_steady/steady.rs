//! Steady solutions of the compliant model against the analytic solver, their
//! linearisation against finite differences of the integrator's own right-hand side, and
//! their stability against time integration by the integrator.

use crate::common;

use rub_analytic::{
    whip_solutions, ContactLaw as AnalyticLaw, RubModel, SpinRule, WhipRequest, WhipSpin,
};
use rub_dynamics::{simulate, Observer, Sample};
use rub_steady::{
    eigenvalues, orbit_state, solve_steady, stability, trace_branches, Criticality, JumpKind, Seed,
    SegmentEnd, SolutionRegime, SteadyModel, SteadySolution,
};

/// A steady solution of black-case-a from the rigid analytic forces, pressed in by 0.5 %
/// so the start is not already the answer.
fn black_from_rigid(
    model: &mut SteadyModel,
    forces: &rub_analytic::ContactForces,
    spin: f64,
) -> SteadySolution {
    let (system, _, _) = common::black_case_a();
    let rigid = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    let start: Vec<f64> = orbit_state(&rigid, model, forces, spin)
        .unwrap()
        .iter()
        .map(|v| 1.005 * v)
        .collect();
    solve_steady(model, &start, -forces.backward_precession, spin).unwrap()
}

#[test]
fn black_case_a_whip_at_the_roots_matches_the_whip_solver() {
    let (system, laws, slip) = common::black_case_a();
    let mut model = SteadyModel::new(&system, laws, slip).unwrap();
    let compliant = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    let roots = common::black_rigid_whip();
    assert_eq!(roots.len(), 3, "black-case-a has three whip roots");
    for root in &roots {
        let backward = root.forces.backward_precession;
        // Slip ratio 1/2: v/v_ε = 500, where the tanh law is exactly ±1 (beyond 19.1),
        // so the friction is F = −μN as in the whip solver.
        let spin = 2.0 * backward * 1.0 / 50.0;
        let solution = black_from_rigid(&mut model, &root.forces, spin);
        assert_eq!(solution.regime(), SolutionRegime::Whip);
        // One contact without polar inertia: F/N depends on W only, so the compliant whip
        // precession is the rigid root itself; 1e-9 is the bar, and both sides are
        // converged to ~1e-13 (Brent on P(W), Newton on the rotating-frame equations).
        let error = (-solution.precession - backward).abs() / backward;
        assert!(
            error <= 1e-9,
            "W = {backward}: compliant {} (rel {error:e})",
            -solution.precession
        );
        // The normal force and |d| equal the compliant analytic solution at that W.
        let mut workspace = compliant.workspace();
        let analytic = compliant
            .solve_forces(backward, SpinRule::Fixed(spin), &[0.0], &mut workspace)
            .unwrap();
        let contact = &solution.contacts[0];
        let n_error =
            (contact.normal_force - analytic.normal_force[0]).abs() / analytic.normal_force[0];
        let d_error = (contact.displacement_ratio - analytic.displacement_magnitude[0]).abs();
        assert!(n_error <= 1e-9, "W = {backward}: N rel error {n_error:e}");
        assert!(d_error <= 1e-9, "W = {backward}: |d|/C error {d_error:e}");
        assert!((contact.utilisation - 1.0).abs() <= 1e-12);
    }
}

#[test]
fn two_bushing_whip_matches_the_compliant_whip_solver_with_polar_inertia() {
    let (system, laws, slip) = common::two_bushing();
    let mut model = SteadyModel::new(&system, laws, slip).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 1.0e7 }).unwrap();
    let spin = 6.0;
    let report = whip_solutions(
        &analytic,
        &WhipRequest {
            min_backward_precession: 100.0,
            max_backward_precession: 500.0,
            precession_points: 400,
            phase_points: 16,
            spin: WhipSpin::Fixed(spin),
        },
    )
    .unwrap();
    assert_eq!(report.solutions.len(), 4, "{:?}", report.solutions);
    for root in &report.solutions {
        let forces = &root.forces;
        let start = orbit_state(&analytic, &model, forces, spin).unwrap();
        let solution = solve_steady(&mut model, &start, -forces.backward_precession, spin).unwrap();
        assert_eq!(solution.regime(), SolutionRegime::Whip);
        // Same compliant equations, two code paths (complex receptances and Newton on the
        // 2x2 contact system; real right-hand side in the rotating frame): rounding-level
        // agreement, bounded by the 1e-9.
        let backward = forces.backward_precession;
        let error = (-solution.precession - backward).abs() / backward;
        assert!(
            error <= 1e-9,
            "W = {backward}: {} ({error:e})",
            -solution.precession
        );
        let relative_phase = solution.contacts[1].phase - solution.contacts[0].phase;
        let phase_error = (relative_phase - forces.phases[1]).sin().abs();
        assert!(
            phase_error <= 1e-9,
            "phase {relative_phase} vs {}",
            forces.phases[1]
        );
        for (contact, normal) in solution.contacts.iter().zip(&forces.normal_force) {
            let n_error = (contact.normal_force - normal).abs() / normal;
            assert!(
                n_error <= 1e-9,
                "W = {backward}: N {} vs {normal}",
                contact.normal_force
            );
        }
    }
}

#[test]
fn black_case_a_whirl_branch_is_stable_inside_the_compliant_window_and_ends_at_its_edge() {
    let (system, laws, slip) = common::black_case_a();
    let (lower, upper) = common::black_compliant_window();
    // The sweep's range (configs/black-case-a.toml).
    let report =
        trace_branches(&system, &laws, slip, &common::black_request((0.018, 0.036))).unwrap();
    let branch_idx = report
        .branches
        .iter()
        .position(|b| matches!(b.seed, Seed::Whirl { .. }))
        .expect("a whirl branch");
    let branch = &report.branches[branch_idx];
    let whirl: Vec<_> = branch
        .points
        .iter()
        .filter(|p| p.solution.regime() == SolutionRegime::Whirl)
        .collect();
    let lowest = whirl
        .iter()
        .map(|p| p.solution.spin)
        .fold(f64::INFINITY, f64::min);
    let highest = whirl.iter().map(|p| p.solution.spin).fold(0.0, f64::max);
    // Rolling needs v = ε ΩR atanh(u) (ε = 1e-3), so Ω(1 − ε atanh u) = W|d|/R: whirl
    // (slip ≤ 3 v_ε) ends within a factor 1/(1 − 3ε) of the compliant edge; the
    // continuation points lie 0.3 % apart or closer there.
    // At the lower end the branch folds (it turns into the unstable whip at W₀) where the
    // rolling point's W is 5e-4 above W₀: lowest ∈ [1, (1 + 1e-3)/(1 − 3e-3)] × edge.
    assert!(
        lowest >= lower && lowest <= lower * (1.0 + 1e-3) / (1.0 - 3e-3),
        "lowest whirl {lowest} vs compliant edge {lower}"
    );
    assert!(
        highest >= upper * (1.0 - 3e-3) && highest <= upper / (1.0 - 3e-3),
        "highest whirl {highest} vs compliant edge {upper}"
    );
    // Stable everywhere inside the window (0.5 % margins for the edge regions above).
    let inside: Vec<_> = whirl
        .iter()
        .filter(|p| p.solution.spin > lower * 1.005 && p.solution.spin < upper * 0.995)
        .collect();
    assert!(inside.len() >= 20, "{} points inside", inside.len());
    for point in &inside {
        assert!(
            point.stability.is_stable(),
            "unstable whirl at {}: {}",
            point.solution.spin,
            point.stability.least_damped
        );
    }
    // The stable segment ends within 1 % above the upper edge, by a loss of stability of
    // the whip the branch turns into (a Hopf point), supercritical: the relative periodic
    // orbits born there lie above it and are stable (docs/analytic.md, "The modulated
    // whip", where they are continued and checked against direct simulation).
    let jump = report
        .jump_up
        .iter()
        .find(|j| j.branch == branch_idx)
        .expect("a jump-up on the whirl branch");
    assert!(
        jump.stable_until >= upper && jump.stable_until <= upper * 1.01,
        "{jump:?}"
    );
    assert_eq!(
        jump.segment_end,
        SegmentEnd::Hopf(Criticality::Supercritical),
        "{jump:?}"
    );
    assert_eq!(jump.segment_end.name(), "hopf (supercritical, continuous)");
    let hopf = branch
        .hopf
        .iter()
        .find(|h| (h.spin - jump.stable_until).abs() <= 1e-3 * upper)
        .unwrap_or_else(|| panic!("Hopf points {:?}", branch.hopf));
    assert_eq!(hopf.criticality, Criticality::Supercritical, "{hopf:?}");
    // The decision's own bisection of the crossing: the Hopf spin that the relative-orbit
    // test (relative.rs) and the fixed-frame shooting's Neimark–Sacker point
    // (periodic.rs) both find, 0.0307270032 to the ten digits quoted; the bisection stops
    // at 1e-12 relative, so 1e-9 leaves room for the digits.
    let (a, b) = (
        &branch.points[hopf.after_point],
        &branch.points[hopf.after_point + 1],
    );
    let (stable, beyond) = if a.stability.is_stable() {
        (a, b)
    } else {
        (b, a)
    };
    let model = SteadyModel::new(&system, laws.clone(), slip).unwrap();
    let verdict = rub_steady::hopf_criticality(&model, &stable.solution, &beyond.solution);
    assert_eq!(
        verdict.criticality,
        Criticality::Supercritical,
        "{verdict:?}"
    );
    let spin_h = verdict.spin.expect("a bisected Hopf spin");
    assert!((spin_h - 0.0307270032).abs() <= 1e-9, "Ω_H {spin_h}");
    // The branch's note is the evidence of the same decision.
    assert!(
        hopf.criticality_note.starts_with("Ω_H = 0.03072700"),
        "{}",
        hopf.criticality_note
    );
    // Whirl turns into whip on the stable segment, before the Hopf point: a continuous
    // change, the same spin for both directions (zero hysteresis), where the slip reaches
    // the simulation's rolling limit atanh(0.98) v_ε (regula falsi on the branch to 1e-12).
    assert_eq!(jump.kind, JumpKind::Continuous, "{jump:?}");
    let down = report
        .jump_down
        .iter()
        .find(|j| j.branch == branch_idx && j.kind == JumpKind::Continuous)
        .expect("the same continuous change falling");
    assert_eq!(down.spin, jump.spin);
    assert!(jump.spin < jump.stable_until);
    let mut model = SteadyModel::new(&system, laws.clone(), slip).unwrap();
    let near = rub_steady::nearest_in_spin(&branch.points, jump.spin).unwrap();
    let at = solve_steady(
        &mut model,
        &near.solution.state,
        near.solution.precession,
        jump.spin,
    )
    .unwrap();
    let scale = model.slip_scales(jump.spin).unwrap()[0].unwrap();
    let ratio = at.contacts[0].slip_velocity.abs() / scale;
    // The spin is bisected to 1e-12 relative; the slip ratio's slope in spin is
    // O(1/(ε Ω)) ~ 1e5 here, so the ratio lands within ~1e-6 of the limit.
    assert!(
        (ratio - rub_dynamics::rolling_slip_scales()).abs() <= 1e-5,
        "slip {ratio} v_eps at {}",
        jump.spin
    );
    // The fold at the lower end is the fold, not a separate real crossing.
    assert!(
        branch.real_crossings.is_empty(),
        "{:?}",
        branch.real_crossings
    );
}

#[test]
fn black_case_a_upper_whirl_band_above_the_third_root_is_stable() {
    let (system, laws, slip) = common::black_case_a();
    let roots = common::black_rigid_whip();
    let third = roots[2].forces.backward_precession;
    assert!((third - 2.1192).abs() < 1e-4);
    let report =
        trace_branches(&system, &laws, slip, &common::black_request((0.04, 0.06))).unwrap();
    // Rolling W = ΩR/|d| well above W₂ (Ω ≥ 1.03 W₂ C/R, clear of the fold at the band's
    // compliant edge): every whirl point there is stable.
    let mut checked = 0;
    for branch in &report.branches {
        for point in &branch.points {
            let s = &point.solution;
            if s.regime() == SolutionRegime::Whirl && s.spin >= 1.03 * third / 50.0 {
                assert!(-s.precession > third);
                assert!(
                    point.stability.is_stable(),
                    "upper band unstable at {}: {}",
                    s.spin,
                    point.stability.least_damped
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "{checked} upper-band points");
}

/// The rotating-frame Jacobian by central differences of the integrator's right-hand
/// side, steps `1e-8` of each coordinate's natural size (its pair's magnitude on the orbit,
/// times |ω| for velocities: far below the friction's velocity scale v_ε).
fn finite_difference_jacobian(
    model: &mut SteadyModel,
    solution: &SteadySolution,
) -> nalgebra::DMatrix<f64> {
    let state = &solution.state;
    let dim = state.len();
    let scales = rub_steady::scaled_settings(model, state, solution.precession, solution.spin)
        .unknown_scales;
    let mut matrix = nalgebra::DMatrix::zeros(dim, dim);
    for col in 0..dim {
        let step = 1e-8 * scales[col];
        let mut plus = state.clone();
        plus[col] += step;
        let mut minus = state.clone();
        minus[col] -= step;
        let f_plus = model.rhs(&plus, solution.spin).unwrap();
        let f_minus = model.rhs(&minus, solution.spin).unwrap();
        for row in 0..dim {
            matrix[(row, col)] = (f_plus[row] - f_minus[row]) / (2.0 * step);
        }
    }
    // − ωJ, J the rotation generator (applied to unit vectors).
    let mut unit = vec![0.0; dim];
    let mut image = vec![0.0; dim];
    for col in 0..dim {
        unit.fill(0.0);
        unit[col] = 1.0;
        model.apply_generator(&unit, &mut image);
        for row in 0..dim {
            matrix[(row, col)] -= solution.precession * image[row];
        }
    }
    matrix
}

fn check_against_finite_differences(model: &mut SteadyModel, solution: &SteadySolution) {
    let analytic = model
        .rotating_jacobian(&solution.state, solution.precession, solution.spin)
        .unwrap();
    let numeric = finite_difference_jacobian(model, solution);
    // Central differences with h = 1e-8 of each coordinate's size: truncation (h/v_ε)²
    // below 1e-14 and rounding ε|f|/h below 1e-10 of the largest entry; 1e-6 leaves margin.
    let scale = analytic.amax();
    let worst = (&analytic - &numeric).amax();
    assert!(
        worst <= 1e-6 * scale,
        "Jacobian mismatch {worst:e} of {scale:e}"
    );
    let mut ours = eigenvalues(&analytic).unwrap();
    let theirs = eigenvalues(&numeric).unwrap();
    let radius = ours.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
    // Every eigenvalue of one has a partner in the other within 1e-5 of the spectral
    // radius (first-order perturbation of simple eigenvalues by a 1e-6 relative change,
    // times a condition number of order 10 on these lightly damped models).
    for value in &theirs {
        let idx = (0..ours.len())
            .min_by(|a, b| {
                (ours[*a] - value)
                    .norm()
                    .total_cmp(&(ours[*b] - value).norm())
            })
            .unwrap();
        let distance = (ours[idx] - value).norm();
        assert!(
            distance <= 1e-5 * radius,
            "eigenvalue {value} unmatched ({distance:e})"
        );
        ours.remove(idx);
    }
    // The stability report's eigenvalues are these, without the symmetry's zero.
    let report = stability(model, &solution.state, solution.precession, solution.spin).unwrap();
    assert!(
        report.symmetry_eigenvalue <= 1e-9 * radius,
        "{}",
        report.symmetry_eigenvalue
    );
    assert_eq!(report.eigenvalues.len(), solution.state.len() - 1);
}

#[test]
fn linearisation_matches_finite_differences_of_the_integrators_right_hand_side() {
    // black-case-a: stable whirl inside the window, and unstable whip at W₂.
    let spin = 0.025;
    let (mut model, whirl) = common::black_whirl(spin);
    assert_eq!(whirl.regime(), SolutionRegime::Whirl);
    check_against_finite_differences(&mut model, &whirl);
    let root = &common::black_rigid_whip()[2];
    let whip = black_from_rigid(&mut model, &root.forces, 0.05);
    check_against_finite_differences(&mut model, &whip);
    // The study's two-bushing rotor (gyroscopic, two contacts): conical whirl.
    let (system, laws, slip) = common::study_centred();
    let mut model = SteadyModel::new(&system, laws, slip).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 2.0e7 }).unwrap();
    let phases = [0.0, std::f64::consts::PI];
    let forces = rub_steady::rolling_forces(&analytic, 6.0, &phases).unwrap();
    let start = orbit_state(&analytic, &model, &forces, 6.0).unwrap();
    let conical = solve_steady(&mut model, &start, -forces.backward_precession, 6.0).unwrap();
    assert_eq!(conical.regime(), SolutionRegime::Whirl);
    check_against_finite_differences(&mut model, &conical);
}

/// Largest `‖y(t) − R(ωt) y₀‖∞ / ‖y₀‖∞` over the samples, and the radial deviation
/// `|d₁(t)| − |d₁*|` at each sample.
struct Drift<'a> {
    model: &'a SteadyModel,
    reference: &'a SteadySolution,
    worst: f64,
    radial: Vec<(f64, f64)>,
}

impl Observer for Drift<'_> {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        let expected = self.model.rotate(
            &self.reference.state,
            self.reference.precession * sample.time,
        );
        let size = self
            .reference
            .state
            .iter()
            .fold(0.0_f64, |a, b| a.max(b.abs()));
        let error = expected
            .iter()
            .zip(sample.state)
            .fold(0.0_f64, |a, (e, s)| a.max((e - s).abs()));
        self.worst = self.worst.max(error / size);
        let clearance = self.model.clearances()[0];
        let radius = self.reference.contacts[0].displacement_ratio * clearance;
        self.radial
            .push((sample.time, sample.contacts[0].displacement.norm() - radius));
    }
}

fn integrate(
    model: &mut SteadyModel,
    solution: &SteadySolution,
    start: &[f64],
    duration: f64,
) -> (f64, Vec<(f64, f64)>) {
    let mut equations = model.equations_at(solution.spin).unwrap();
    let period = 2.0 * std::f64::consts::PI / solution.precession.abs();
    let mut observer = Drift {
        model,
        reference: solution,
        worst: 0.0,
        radial: Vec::new(),
    };
    let settings = common::dormand_prince_settings(duration, period / 16.0);
    simulate(&mut equations, start, &settings, &mut observer).unwrap();
    (observer.worst, observer.radial)
}

#[test]
fn stable_whirl_integrated_from_its_own_state_stays_on_it() {
    let spin = 0.025;
    let (mut model, whirl) = common::black_whirl(spin);
    assert!(stability(&mut model, &whirl.state, whirl.precession, spin)
        .unwrap()
        .is_stable());
    let period = 2.0 * std::f64::consts::PI / whirl.precession.abs();
    let state = whirl.state.clone();
    let (drift, _) = integrate(&mut model, &whirl, &state, 100.0 * period);
    // The bar: relative drift ≤ 1e-6 over 100 periods (the integrator at rtol
    // 1e-11 contributes ~1e-9; a wrong steady state would drift by its residual/|λ|).
    assert!(drift <= 1e-6, "drift {drift:e} over 100 periods");
}

/// The complex amplitude `wᵀ(R(−ωt)y(t) − y₀)` of one mode along the samples: `w` the
/// left eigenvector of the rotating-frame Jacobian, so a solution near the steady state
/// gives `c(t) = c(0) e^{λt}` for that mode whatever the others do.
struct ModalAmplitude<'a> {
    model: &'a SteadyModel,
    reference: &'a SteadySolution,
    left: nalgebra::DVector<num_complex::Complex64>,
    samples: Vec<(f64, num_complex::Complex64)>,
}

impl Observer for ModalAmplitude<'_> {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        let back = self
            .model
            .rotate(sample.state, -self.reference.precession * sample.time);
        let amplitude = back
            .iter()
            .zip(&self.reference.state)
            .zip(self.left.iter())
            .map(|((y, y0), w)| w * (y - y0))
            .sum();
        self.samples.push((sample.time, amplitude));
    }
}

#[test]
fn stable_whirl_perturbed_along_its_least_damped_mode_decays_at_the_predicted_rate() {
    // "Stays on it when stable" made quantitative: the whirl at 0.025 (black-case-a) is
    // perturbed by 1e-6 C along the real part of its least-damped eigenvector; integrated
    // by the integrator, that mode's amplitude must decay as e^{λt} with the predicted λ.
    let spin = 0.025;
    let (mut model, whirl) = common::black_whirl(spin);
    let report = stability(&mut model, &whirl.state, whirl.precession, spin).unwrap();
    assert!(report.is_stable());
    let lambda = report.least_damped;
    assert!(lambda.re < 0.0 && lambda.im.abs() > 0.1, "{lambda}");
    let matrix = model
        .rotating_jacobian(&whirl.state, whirl.precession, spin)
        .unwrap();
    let right = rub_steady::eigenvector(&matrix, lambda).unwrap();
    let left = rub_steady::eigenvector(&matrix.transpose(), lambda).unwrap();
    let largest = right.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
    let perturbed: Vec<f64> = whirl
        .state
        .iter()
        .zip(right.iter())
        .map(|(y, v)| y + 1e-6 * v.re / largest)
        .collect();
    let mut equations = model.equations_at(spin).unwrap();
    let mut observer = ModalAmplitude {
        model: &model,
        reference: &whirl,
        left,
        samples: Vec::new(),
    };
    let settings = common::dormand_prince_settings(60.0, 0.5);
    simulate(&mut equations, &perturbed, &settings, &mut observer).unwrap();
    // Samples every 0.5 s: the phase advances by ν·0.5 ≈ 1.4 rad < π per sample, so the
    // sum of the per-sample phase increments unwraps it without using the prediction.
    let window: Vec<(f64, num_complex::Complex64)> = observer
        .samples
        .iter()
        .copied()
        .filter(|(t, _)| (10.0 - 1e-9..=50.0 + 1e-9).contains(t))
        .collect();
    let ((t1, c1), (t2, c2)) = (window[0], *window.last().unwrap());
    assert!(t2 - t1 > 39.0);
    let sigma = (c2.norm() / c1.norm()).ln() / (t2 - t1);
    let phase: f64 = window.windows(2).map(|p| (p[1].1 / p[0].1).arg()).sum();
    let nu = phase / (t2 - t1);
    // The real perturbation also excites λ̄, whose left eigenvector is orthogonal to w, so
    // c(t) holds λ alone. Nonlinear terms are O(1e-6) of the perturbation and the
    // integrator's error ~1e-9 of the state: σ to 1e-3 relative (|σ| ≈ 0.025 1/s) and
    // the rotating-frame frequency ν to 1e-5 relative.
    let sigma_error = (sigma - lambda.re).abs() / lambda.re.abs();
    assert!(
        sigma_error <= 1e-3,
        "decay {sigma} vs {} ({sigma_error:e})",
        lambda.re
    );
    let nu_error = (nu - lambda.im).abs() / lambda.im.abs();
    assert!(
        nu_error <= 1e-5,
        "frequency {nu} vs {} ({nu_error:e})",
        lambda.im
    );
}

#[test]
fn unstable_whip_leaves_with_the_predicted_growth_rate() {
    let (system, laws, slip) = common::black_case_a();
    let mut model = SteadyModel::new(&system, laws, slip).unwrap();
    let root = &common::black_rigid_whip()[2];
    let spin = 0.05;
    let whip = black_from_rigid(&mut model, &root.forces, spin);
    let report = stability(&mut model, &whip.state, whip.precession, spin).unwrap();
    let growth = report.least_damped;
    assert!(growth.re > 0.0 && growth.im == 0.0, "{growth}");
    // Perturb along the real eigenvector by 1e-9 of the clearance.
    let (vector, largest) = common::real_eigenvector(&mut model, &whip, spin, growth);
    let start: Vec<f64> = whip
        .state
        .iter()
        .zip(&vector)
        .map(|(y, v)| y + 1e-9 * v / largest)
        .collect();
    let (_, radial) = integrate(&mut model, &whip, &start, 7.0);
    let at = |time: f64| {
        radial
            .iter()
            .min_by(|a, b| (a.0 - time).abs().total_cmp(&(b.0 - time).abs()))
            .unwrap()
    };
    let (t1, r1) = *at(2.0);
    let (t2, r2) = *at(6.0);
    let measured = (r2.abs() / r1.abs()).ln() / (t2 - t1);
    // Growth over e^7 stays linear (deviation ≤ 1e-5 C against a 1e-3 C penetration);
    // the other modes start at rounding (the eigenvector is exact to ~1e-12), so the rate
    // agrees to the integrator's accuracy; 1e-3 relative leaves margin.
    let error = (measured - growth.re).abs() / growth.re;
    assert!(
        error <= 1e-3,
        "measured {measured}, predicted {} ({error:e})",
        growth.re
    );
}

#[test]
fn study_upper_in_phase_band_is_unstable_at_11_rad_per_s() {
    // docs/study.md: from the exact rolling start at 11.0 rad/s (upper in-phase band edge
    // 10.96 rigid, 10.966 compliant) the rotor drops into whip. Steady solutions say why:
    // with the integrator's regularised friction the band's branch folds just above
    // 11.0 and is unstable from the fold to ≈ 11.23 rad/s.
    let report = common::study_centred_branches((10.8, 11.6), (700.0, 1100.0));
    let branch = report
        .branches
        .iter()
        .find(|b| matches!(&b.seed, Seed::Whirl { phases } if phases[1] == 0.0))
        .expect("in-phase whirl branch");
    let fold = branch
        .folds
        .first()
        .expect("a fold at the band's compliant edge");
    assert!(fold.spin > 11.0 && fold.spin < 11.01, "{fold:?}");
    // docs/analytic.md quotes this fold as 11.0016 rad/s for this model
    // (v_ε = 1e-3ΩR at each spin; `rubsim branches` holds the sweep's v_ε: 10.981): the fold is
    // bisected to 1e-10 of a step, so the quoted four decimals must hold (±5e-5, half the
    // last digit). It lies above 11.0, so at 11.0 the band has no steady solution at all.
    assert!((fold.spin - 11.0016).abs() <= 5e-5, "{fold:?}");
    let mut unstable_near = 0;
    for point in &branch.points {
        let s = &point.solution;
        if s.regime() == SolutionRegime::Whirl && s.spin <= 11.1 {
            assert!(!point.stability.is_stable(), "stable whirl at {}", s.spin);
            unstable_near += 1;
        }
        assert!(
            s.spin >= fold.spin * (1.0 - 1e-9),
            "a point below the fold: {}",
            s.spin
        );
    }
    assert!(unstable_near >= 3);
    let stable_from = report
        .stable_segments
        .iter()
        .filter(|s| std::ptr::eq(&report.branches[s.branch], branch))
        .map(|s| s.spin_interval.0)
        .fold(f64::INFINITY, f64::min);
    assert!(
        stable_from > 11.15 && stable_from < 11.3,
        "stable from {stable_from}"
    );
}
