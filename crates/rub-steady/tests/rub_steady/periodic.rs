//! Periodic orbits by shooting against the two limits with independent answers: the
//! circular whirl and whip of an isotropic model (rotating-frame equilibria, their
//! eigenvalues), and the linear unbalance response of a rotor below contact (closed
//! form, the linear eigenvalues).

use std::f64::consts::PI;

use crate::common;

use num_complex::Complex64;
use rub_analytic::{ContactLaw as AnalyticLaw, RubModel};
use rub_dynamics::Unbalance;
use rub_steady::{
    orbit_state, solve_periodic, solve_steady, stability, Forcing, MultiplierKind, PeriodicModel,
    PeriodicOptions, SteadyModel, SteadySolution,
};

/// Shooting options without gravity.
fn options(
    laws: Vec<rub_dynamics::ContactLaw>,
    slip: rub_steady::SlipScaling,
    unbalances: Vec<Unbalance>,
) -> PeriodicOptions {
    common::periodic_options(laws, slip, unbalances, [0.0, 0.0])
}

/// The fixed-frame periodic orbit through a circular solution `(y₀, ω)` and the
/// rotating-frame eigenvalues' prediction of its multipliers.
///
/// On an isotropic model the circular orbit is `y(t) = R(ωt) y₀`. A perturbation written
/// `δy(t) = R(ωt) η(t)` obeys `η̇ = (R⁻¹ ∂f/∂y R − ωJ) η = A η`, with `A` the rotating-frame
/// Jacobian at `y₀` (`f` commutes with `R`, so `R⁻¹ ∂f/∂y(R y₀) R = ∂f/∂y(y₀)`). Over the
/// fixed-frame period `T = 2π/|ω|` the monodromy is therefore `M = R(ωT) e^{AT}`, and
/// `R(±2π) = I`: the multipliers are `e^{λ_k T}` of the rotating-frame eigenvalues `λ_k`,
/// the rotation's zero giving the time-shift multiplier 1.
fn check_circular(model: &mut SteadyModel, solution: &SteadySolution, what: &str) {
    let (system, laws, slip) = common::black_case_a();
    let spin = solution.spin;
    let period = 2.0 * PI / solution.precession.abs();
    let rotating = stability(model, &solution.state, solution.precession, spin).unwrap();
    let mut shooting = PeriodicModel::new(&system, &options(laws, slip, Vec::new())).unwrap();
    assert_eq!(shooting.forcing(), Forcing::Autonomous);
    let orbit = solve_periodic(&mut shooting, &solution.state, period, spin).unwrap();
    // The orbit and the period: the discrete map's fixed point differs from the exact
    // orbit by the O(h⁴) global error, (|ω|h)⁴ ≈ (2π/2000)⁴ ≈ 1e-10 per radian of
    // precession; 1e-8 relative bounds it over the 2π of one period.
    let period_error = (orbit.period - period).abs() / period;
    assert!(
        period_error <= 1e-8,
        "{what}: period {} vs {period} ({period_error:e})",
        orbit.period
    );
    let scale = solution.state.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let state_error = orbit
        .state
        .iter()
        .zip(&solution.state)
        .fold(0.0_f64, |a, (p, c)| a.max((p - c).abs()))
        / scale;
    assert!(
        state_error <= 1e-8,
        "{what}: state differs by {state_error:e}"
    );
    let floquet = &orbit.stability;
    // The time-shift multiplier is 1 to the Newton tolerance of the orbit (1e-11).
    let trivial = floquet.trivial_distance.unwrap();
    assert!(
        trivial <= 1e-8,
        "{what}: time-shift multiplier off 1 by {trivial:e}"
    );
    let expected = common::multipliers_over(&rotating.eigenvalues, period);
    // 1e-6 is the bar. The discrete multipliers are R(λh)^N against e^{λT}, with
    // R the SDIRK stability function: relative error N·O((λh)⁵) ≈ 2000 × (3e-3)⁵ ≈ 5e-10
    // for the rotor modes (|λ| ≤ 1.5/s, h = T/2000), and both sides below 1e-30 for the
    // stiff contact and friction modes (Re λ T < −70).
    let mismatch = common::largest_mismatch(&floquet.multipliers, &expected);
    assert!(
        mismatch <= 1e-6,
        "{what}: multipliers differ by {mismatch:e}"
    );
    eprintln!(
        "{what}: period {period_error:.1e}, state {state_error:.1e}, time-shift multiplier \
         {trivial:.1e}, multipliers {mismatch:.1e} off e^(λT); least stable {:.6} ({})",
        floquet.least_stable,
        floquet.least_stable_kind.name()
    );
    assert_eq!(
        floquet.is_stable(),
        rotating.is_stable(),
        "{what}: stability verdict"
    );
    let least = (rotating.least_damped * period).exp();
    assert!(
        (floquet.least_stable - least).norm() <= 1e-6 * least.norm().max(1.0),
        "{what}: least stable {} vs e^(λT) = {least}",
        floquet.least_stable
    );
}

#[test]
fn isotropic_whirl_and_whip_orbits_reproduce_the_circular_solutions_and_their_eigenvalues() {
    // Stable rolling whirl inside the window.
    let (mut model, whirl) = common::black_whirl(0.025);
    check_circular(&mut model, &whirl, "whirl at 0.025 rad/s");
    // Unstable whip at the third root (real growth rate: a multiplier through +1's side).
    let (system, _, _) = common::black_case_a();
    let rigid = RubModel::new(&system, AnalyticLaw::Rigid).unwrap();
    let roots = common::black_rigid_whip();
    let root = &roots[2];
    let spin = 0.05;
    let start = orbit_state(&rigid, &model, &root.forces, spin).unwrap();
    let whip = solve_steady(&mut model, &start, -root.forces.backward_precession, spin).unwrap();
    check_circular(&mut model, &whip, "whip at W₃, 0.05 rad/s");
}

#[test]
fn unbalance_below_contact_gives_the_linear_response_and_the_linear_multipliers() {
    // black-case-a's Jeffcott rotor (m = 1, k = 1, c = 0.02) with m e = 1 at phase 0.3,
    // at Ω = 0.5 (half the natural frequency): |z| = meΩ²/|k − mΩ² + icΩ| ≈ 0.333 < C = 1,
    // so the contact never closes and the motion is linear.
    let (system, laws, slip) = common::black_case_a();
    let (spin, phase, me) = (0.5, 0.3, 1.0);
    let unbalance = Unbalance {
        station: 0.0,
        mass_eccentricity: me,
        phase,
    };
    let mut model = PeriodicModel::new(&system, &options(laws, slip, vec![unbalance])).unwrap();
    assert_eq!(model.forcing(), Forcing::Synchronous);
    let dim = model.state_dimension();
    let orbit = solve_periodic(&mut model, &vec![0.0; dim], 0.0, spin).unwrap();
    assert!((orbit.period - 2.0 * PI / spin).abs() <= 1e-15 * orbit.period);
    // z(t) = meΩ² e^{i(Ωt + φ)} / (k − mΩ² + icΩ), ż = iΩ z; the stator stays at rest, so
    // the relative contact displacement is z itself.
    let exact = me * spin * spin * Complex64::from_polar(1.0, phase)
        / Complex64::new(1.0 - spin * spin, 0.02 * spin);
    let n = model.n_coordinates();
    let [dx, dy] = model.contact_displacement(0, &orbit.state[..n]);
    let [vx, vy] = model.contact_displacement(0, &orbit.state[n..2 * n]);
    // The forced response of the discrete map differs from the exact one by the local
    // O((Ωh)⁴) error of a step, (Ωh)⁴ = (2π/2000)⁴ ≈ 1e-10, and by the 1e-11 Newton
    // tolerance; 1e-8 relative bounds both.
    let error = (Complex64::new(dx, dy) - exact).norm() / exact.norm();
    assert!(
        error <= 1e-8,
        "displacement {dx} + {dy}i vs {exact} ({error:e})"
    );
    let velocity = Complex64::new(0.0, spin) * exact;
    let error = (Complex64::new(vx, vy) - velocity).norm() / velocity.norm();
    assert!(
        error <= 1e-8,
        "velocity {vx} + {vy}i vs {velocity} ({error:e})"
    );
    // The linear system's eigenvalues: −c/2m ± i√(k/m − (c/2m)²) for the rotor (k = 1,
    // c = 0.02) and the stator (k = 4, c = 0.08), each in x and in y.
    let period = orbit.period;
    let expected: Vec<Complex64> = [(1.0, 0.02), (4.0, 0.08)]
        .iter()
        .flat_map(|&(k, c): &(f64, f64)| {
            let decay = -c / 2.0;
            let frequency = (k - decay * decay).sqrt();
            [1.0, 1.0, -1.0, -1.0]
                .map(|sign| (Complex64::new(decay, sign * frequency) * period).exp())
        })
        .collect();
    // R(λh)^N against e^{λT}: |λ|h ≤ 2 × 2π/(0.5 × 2000) = 0.013, relative error
    // N·O((λh)⁵) ≈ 2000 × 4e-10 / 120 ≈ 1e-8; 1e-6 is the bar.
    let floquet = &orbit.stability;
    assert!(floquet.trivial_distance.is_none());
    let mismatch = common::largest_mismatch(&floquet.multipliers, &expected);
    assert!(mismatch <= 1e-6, "multipliers differ by {mismatch:e}");
    eprintln!("linear unbalance response: multipliers {mismatch:.1e} off e^(λT)");
    assert!(floquet.is_stable());
    // Least stable: the rotor's lightly damped pair, e^{−0.01 T}, a complex pair.
    assert_eq!(floquet.least_stable_kind, MultiplierKind::NeimarkSacker);
    let modulus = (-0.01 * period).exp();
    assert!((floquet.least_stable.norm() - modulus).abs() <= 1e-6);
}

/// `max Re λ` over the complex eigenvalues of the circular solution at `spin`, solved
/// from the orbit through `state` with precession `precession`; the solution returned for the next guess.
fn complex_growth(
    model: &mut SteadyModel,
    state: &[f64],
    precession: f64,
    spin: f64,
) -> (f64, SteadySolution) {
    // A point of the circular orbit turned so that contact 1 lies along +x, the circular
    // solver's phase condition.
    let n = model.n_coordinates();
    let [dx, dy] = model.contact_displacement(0, &state[..n]);
    let start = model.rotate(state, -dy.atan2(dx));
    let solution = solve_steady(model, &start, precession, spin).unwrap();
    let report = stability(model, &solution.state, solution.precession, spin).unwrap();
    let growth = report
        .eigenvalues
        .iter()
        .filter(|v| v.im != 0.0)
        .map(|v| v.re)
        .fold(f64::NEG_INFINITY, f64::max);
    (growth, solution)
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn continued_whirl_orbits_follow_the_circular_branch_to_its_hopf_point_as_neimark_sacker() {
    let (system, laws, slip) = common::black_case_a();
    let mut circular = SteadyModel::new(&system, laws.clone(), slip).unwrap();
    let analytic = RubModel::new(&system, AnalyticLaw::Linear { stiffness: 400.0 }).unwrap();
    // Rolling whirl at 0.029 rad/s, inside the window below its upper edge 0.030234.
    let spin = 0.029;
    let forces = rub_steady::rolling_forces(&analytic, spin, &[0.0]).unwrap();
    let start = orbit_state(&analytic, &circular, &forces, spin).unwrap();
    let whirl = solve_steady(&mut circular, &start, -forces.backward_precession, spin).unwrap();
    let mut model = PeriodicModel::new(&system, &options(laws, slip, Vec::new())).unwrap();
    let period = 2.0 * PI / whirl.precession.abs();
    let first = solve_periodic(&mut model, &whirl.state, period, spin).unwrap();
    let branch = rub_steady::trace_periodic(&mut model, &first, (0.018, 0.0312), 1.0, 300).unwrap();
    assert_eq!(
        branch.stop,
        rub_steady::StopReason::ParameterRange,
        "{:?}",
        branch.failure
    );
    // Every point is a circular orbit of the same spin: its period is 2π/|ω| of the
    // circular solution there, to the 1e-8 of the isotropic test above.
    for orbit in branch.points.iter().step_by(5) {
        let guess = -2.0 * PI / orbit.period;
        let (_, solution) = complex_growth(&mut circular, &orbit.state, guess, orbit.spin);
        let expected = 2.0 * PI / solution.precession.abs();
        let error = (orbit.period - expected).abs() / expected;
        assert!(
            error <= 1e-8,
            "spin {}: period {} vs {expected}",
            orbit.spin,
            orbit.period
        );
    }
    // Up to 0.0312 the stable segment ends where a complex pair of multipliers leaves the
    // unit circle: the Hopf point of the circular branch (the first of its crossings).
    assert!(!branch.bifurcations.is_empty());
    assert!(
        branch
            .bifurcations
            .iter()
            .all(|b| b.kind == MultiplierKind::NeimarkSacker && b.located),
        "{:?}",
        branch.bifurcations
    );
    let torus = &branch.bifurcations[0];
    let last = branch.segments.last().unwrap();
    assert_eq!(last.ends.1, rub_steady::PeriodicJump::NeimarkSacker);
    assert_eq!(last.points.1, torus.after_point);
    // The circular Hopf point by bisection on the complex pair's real part between the
    // two points around the crossing, to 1e-12 relative.
    let (a, b) = (
        &branch.points[torus.after_point],
        &branch.points[torus.after_point + 1],
    );
    let (mut low, mut high) = (a.spin, b.spin);
    let (mut state, mut precession) = (a.state.clone(), -2.0 * PI / a.period);
    let (growth_low, _) = complex_growth(&mut circular, &state, precession, low);
    let (growth_high, _) = complex_growth(&mut circular, &b.state, -2.0 * PI / b.period, high);
    assert!(growth_low < 0.0 && growth_high > 0.0);
    let slope = (growth_high - growth_low) / (high - low);
    while high - low > 1e-12 * high {
        let middle = 0.5 * (low + high);
        let (growth, solution) = complex_growth(&mut circular, &state, precession, middle);
        (state, precession) = (solution.state, solution.precession);
        if growth < 0.0 {
            low = middle;
        } else {
            high = middle;
        }
    }
    let hopf = 0.5 * (low + high);
    // The Neimark–Sacker spin solves ln|μ| = 0, the Hopf spin Re λ = 0, and
    // ln|μ| = T Re λ up to the shooting's multiplier error (≤ 1e-9 by the estimate of the
    // isotropic test); so they differ by at most 1e-9/(T dRe λ/dΩ), plus the 1e-10
    // relative of the regula falsi. Ten times that bound is the tolerance.
    let bound = 10.0 * (1e-9 / (torus.period * slope) + 1e-10 * hopf);
    eprintln!(
        "Neimark–Sacker at {:.10} rad/s (arg μ = {:.4}), circular Hopf at {hopf:.10}, \
         bound {bound:.1e}; {} points, {} crossings",
        torus.spin,
        torus.angle,
        branch.points.len(),
        branch.bifurcations.len()
    );
    assert!(
        (torus.spin - hopf).abs() <= bound,
        "Neimark–Sacker at {} vs Hopf at {hopf} (bound {bound:e})",
        torus.spin
    );
}

/// The eigenvalue pair `−c/2m ± i√(k/m − (c/2m)²)` of a mass-spring-damper, `m = 1`.
fn pair(stiffness: f64, damping: f64) -> [Complex64; 2] {
    let decay = -damping / 2.0;
    let frequency = (stiffness - decay * decay).sqrt();
    [
        Complex64::new(decay, frequency),
        Complex64::new(decay, -frequency),
    ]
}

#[test]
fn anisotropic_gravity_loaded_unbalance_below_contact_gives_the_linear_response() {
    use rub_model::{Body, Support, System};
    // black-case-a with the rotor support anisotropic (k_x = 1, k_y = 1.5), gravity
    // g_y = −0.1 on rotor and stator, m e = 1 at phase 0.3, Ω = 0.5: the rotor's orbit is
    // an ellipse about its sag, |d| ≤ 0.33 + 0.2 + 0.05 < C = 1, so the motion is linear.
    let (kx, ky, c, ks, cs, g) = (1.0, 1.5, 0.02, 4.0, 0.08, -0.1);
    let mut rotor = Body::point_mass("rotor", 1.0).unwrap();
    let support = Support {
        stiffness_x: kx,
        stiffness_y: ky,
        damping_x: c,
        damping_y: c,
    };
    rotor.add_support(0.0, support).unwrap();
    let mut stator = Body::point_mass("stator", 1.0).unwrap();
    stator.add_support(0.0, Support::isotropic(ks, cs)).unwrap();
    let contact = common::black_contact();
    let system = System::new(rotor, stator, Vec::new(), vec![contact]).unwrap();
    let (_, laws, slip) = common::black_case_a();
    let (spin, phase, me) = (0.5, 0.3, 1.0);
    let unbalance = Unbalance {
        station: 0.0,
        mass_eccentricity: me,
        phase,
    };
    let mut settings = options(laws, slip, vec![unbalance]);
    settings.gravity = [0.0, g];
    let mut model = PeriodicModel::new(&system, &settings).unwrap();
    let dim = model.state_dimension();
    let orbit = solve_periodic(&mut model, &vec![0.0; dim], 0.0, spin).unwrap();
    // x: ẍ + cẋ + k_x x = meΩ² cos(Ωt + φ), y: the same with k_y, sin and the sag g/k_y;
    // the stator sags by g/k_s. So d = (Re[A_x e^{iφ}], Re[−i A_y e^{iφ}] + g/k_y − g/k_s)
    // at t = 0 with A = meΩ²/(k − Ω² + icΩ), and ḋ = (Re[iΩA_x e^{iφ}], Re[ΩA_y e^{iφ}]).
    let rotation = Complex64::from_polar(1.0, phase);
    let amplitude = |k: f64| me * spin * spin / Complex64::new(k - spin * spin, c * spin);
    let (ax, ay) = (amplitude(kx) * rotation, amplitude(ky) * rotation);
    let expected = [
        ax.re,
        (Complex64::new(0.0, -1.0) * ay).re + g / ky - g / ks,
        (Complex64::new(0.0, spin) * ax).re,
        (spin * ay).re,
    ];
    let n = model.n_coordinates();
    let [dx, dy] = model.contact_displacement(0, &orbit.state[..n]);
    let [vx, vy] = model.contact_displacement(0, &orbit.state[n..2 * n]);
    // As for the isotropic rotor above: the O((Ωh)⁴) ≈ 1e-10 local error of the forced
    // discrete map and the 1e-11 Newton tolerance, against a response of size 0.1–0.3;
    // 1e-9 absolute bounds both.
    for (what, (got, want)) in ["d_x", "d_y", "v_x", "v_y"]
        .iter()
        .zip([dx, dy, vx, vy].iter().zip(&expected))
    {
        assert!((got - want).abs() <= 1e-9, "{what}: {got} vs {want}");
    }
    // Multipliers e^{λT} of the rotor's x and y pairs (k_x, k_y) and the stator's two.
    let period = orbit.period;
    let expected: Vec<Complex64> = [pair(kx, c), pair(ky, c), pair(ks, cs), pair(ks, cs)]
        .iter()
        .flatten()
        .map(|lambda| (lambda * period).exp())
        .collect();
    // The error bound of the isotropic linear test (|λ|h ≤ 0.013).
    let mismatch = common::largest_mismatch(&orbit.stability.multipliers, &expected);
    assert!(mismatch <= 1e-6, "multipliers differ by {mismatch:e}");
    eprintln!("anisotropic gravity-loaded response: multipliers {mismatch:.1e} off e^(λT)");
}
