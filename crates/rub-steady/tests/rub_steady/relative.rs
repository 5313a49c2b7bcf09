//! Relative periodic orbits (`rub_steady::relative`): the isotropic-limit identity with
//! the circular solutions, and the modulated whip born at black-case-a's Hopf point,
//! its criticality and its match with direct simulation (docs/analytic.md, "The
//! modulated whip: a relative periodic orbit").

use std::f64::consts::PI;

use crate::common;

use rub_dynamics::{simulate, IntegratorOptions, Method, Observer, Sample, SimulationSettings};
use rub_steady::{
    continue_branch, find_hopf, solve_relative, stability, AmplitudeProblem, HopfPoint,
    RelativeModel, RelativeOrbit, SlipScaling, SteadyModel, DEFAULT_STEPS_PER_PERIOD,
};

#[test]
fn relative_orbit_of_a_circular_whirl_is_the_circular_solution_rotated_by_omega_t() {
    // A circular orbit y(t) = R(ωt)y₀ closes after any T up to the rotation θ = ωT. With
    // the period fixed at T = 1.3 s (not a multiple of 2π/ν of any rotating-frame pair,
    // which would make θ resonant), the relative-orbit equations started off the circle
    // (state perturbed by 1e-4 C, θ by 1e-3) must return the circular state, θ = ωT, and
    // multipliers e^{λT} of the rotating-frame eigenvalues (the rotation's zero is the
    // deflated multiplier 1).
    let spin = 0.025;
    let (mut circular, whirl) = common::black_whirl(spin);
    let rotating = stability(&mut circular, &whirl.state, whirl.precession, spin).unwrap();
    let mut model = RelativeModel::new(&circular, DEFAULT_STEPS_PER_PERIOD).unwrap();
    let period = 1.3;
    model.fix_period(Some(period));
    let start: Vec<f64> = whirl
        .state
        .iter()
        .enumerate()
        .map(|(i, y)| y + 1e-4 * (0.3 + 0.1 * i as f64).sin())
        .collect();
    let rotation = whirl.precession * period;
    let orbit = solve_relative(&mut model, &start, period, rotation + 1e-3, spin).unwrap();
    // The discrete map's fixed point is off the exact one by the SDIRK global error,
    // (|ω|h)⁴ ≈ (1.44 × 1.3/2000)⁴ ≈ 1e-12 per step of rotation, and by the 1e-11
    // Newton tolerance; 1e-8 bounds both with the margin of the periodic-orbit test.
    let rotation_error = (orbit.rotation - rotation).abs() / rotation.abs();
    assert!(
        rotation_error <= 1e-8,
        "θ {} vs ωT {rotation} ({rotation_error:e})",
        orbit.rotation
    );
    // The rotation section through the perturbed start fixes the orbit's orientation
    // only to first order in the perturbation; the state is compared after turning it
    // so that contact 1 lies along +x, the circular solver's phase.
    let n = circular.n_coordinates();
    let [dx, dy] = circular.contact_displacement(0, &orbit.state[..n]);
    let turned = circular.rotate(&orbit.state, -dy.atan2(dx));
    let state_error = common::relative_state_error(&turned, &whirl.state);
    assert!(state_error <= 1e-8, "state differs by {state_error:e}");
    let expected = common::multipliers_over(&rotating.eigenvalues, period);
    // R(λh)^N against e^{λT}: |λ|h ≤ 1.5 × 1.3/2000 ≈ 1e-3 for the rotor modes, relative
    // error N(λh)⁵/120 ≈ 2e-14; stiff modes below 1e-30 on both sides. 1e-6 is the bar of
    // the periodic-orbit tests.
    let mismatch = common::largest_mismatch(&orbit.stability.multipliers, &expected);
    assert!(mismatch <= 1e-6, "multipliers differ by {mismatch:e}");
    // One deflated multiplier (the rotation), 1 to the Newton tolerance.
    assert_eq!(orbit.trivial_distances.len(), 1);
    assert!(
        orbit.trivial_distances[0] <= 1e-8,
        "{:?}",
        orbit.trivial_distances
    );
    assert_eq!(orbit.stability.is_stable(), rotating.is_stable());
    eprintln!(
        "circular limit: θ {rotation_error:.1e}, state {state_error:.1e}, multipliers \
         {mismatch:.1e} off e^(λT), rotation multiplier {:.1e} off 1",
        orbit.trivial_distances[0]
    );
}

/// Rotor radius `|q_rotor|` (coordinates 0, 1: black-case-a's rotor pair) over a state.
fn rotor_radius(state: &[f64]) -> f64 {
    state[0].hypot(state[1])
}

/// Half the range and the mean of `values`.
fn half_range(values: &[f64]) -> (f64, f64) {
    let max = values.iter().fold(f64::MIN, |a, b| a.max(*b));
    let min = values.iter().fold(f64::MAX, |a, b| a.min(*b));
    (0.5 * (max - min), 0.5 * (max + min))
}

/// The rotor-radius modulation of a relative orbit: half its range over one period,
/// sampled on every step of the shooting's discrete flow.
fn orbit_amplitude(model: &mut RelativeModel, orbit: &RelativeOrbit) -> f64 {
    let states = model
        .states_over_period(orbit, DEFAULT_STEPS_PER_PERIOD)
        .unwrap();
    let radii: Vec<f64> = states.iter().map(|y| rotor_radius(y)).collect();
    half_range(&radii).0
}

/// Records the rotor radius of the simulation after `from` (s).
struct RadiusRecorder {
    from: f64,
    samples: Vec<(f64, f64)>,
}

impl Observer for RadiusRecorder {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        if sample.time >= self.from {
            self.samples.push((sample.time, rotor_radius(sample.state)));
        }
    }
}

/// The settled modulation of a simulation: half the range of the rotor radius and its
/// frequency (2π over the mean spacing of upward crossings of its mean).
fn settled_modulation(samples: &[(f64, f64)]) -> (f64, f64) {
    let radii: Vec<f64> = samples.iter().map(|s| s.1).collect();
    let (amplitude, mean) = half_range(&radii);
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].1 < mean && w[1].1 >= mean)
        .map(|w| w[0].0 + (mean - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .collect();
    let count = crossings.len() - 1;
    let period = (crossings[count] - crossings[0]) / count as f64;
    (amplitude, 2.0 * PI / period)
}

/// DP5 from the circular orbit at `spin` perturbed by `1e-6 C` along the Hopf
/// eigenvector, for `duration` s; the rotor radius over the last `window` s.
fn simulate_from_circle(
    circular: &mut SteadyModel,
    hopf: &HopfPoint,
    spin: f64,
    duration: f64,
    window: f64,
) -> Vec<(f64, f64)> {
    let here = rub_steady::solve_steady(
        circular,
        &hopf.circular.state,
        hopf.circular.precession,
        spin,
    )
    .unwrap();
    let start: Vec<f64> = here
        .state
        .iter()
        .zip(&hopf.eigenvector)
        .map(|(y, v)| y + 1e-6 * v.re)
        .collect();
    let mut equations = circular.equations_at(spin).unwrap();
    let mut observer = RadiusRecorder {
        from: duration - window,
        samples: Vec::new(),
    };
    let settings = SimulationSettings {
        start_time: 0.0,
        end_time: duration,
        integrator: IntegratorOptions {
            method: Method::DormandPrince,
            relative_tolerance: 1e-10,
            absolute_tolerance: 1e-12,
            sample_interval: 2e-3,
            ..IntegratorOptions::default()
        },
    };
    simulate(&mut equations, &start, &settings, &mut observer).unwrap();
    observer.samples
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn hopf_point_of_black_case_a_is_supercritical_and_its_modulated_whip_matches_simulation() {
    // The circular whirl branch of black-case-a (v_ε = 1e-3 ΩR) from 0.029 rad/s up to
    // its first Hopf point.
    let (mut circular, whirl) = common::black_whirl(0.029);
    let hopf = find_hopf(&mut circular, &whirl, 2e-5, 0.0315).unwrap();
    let spin_h = hopf.circular.spin;
    // The Neimark–Sacker point of the fixed-frame shooting (docs/analytic.md; located
    // independently on the circular eigenvalues by periodic.rs'
    // `continued_whirl_orbits_follow_the_circular_branch_to_its_hopf_point_as_neimark_sacker`,
    // to 3e-11) is this Hopf point; the bisection here stops at 1e-12 in spin, so 1e-9
    // leaves room for the ten digits quoted. dσ/dΩ > 0: the circular orbit is unstable
    // above it.
    assert!((spin_h - 0.0307270032).abs() <= 1e-9, "Hopf at {spin_h}");
    assert!(hopf.growth_slope > 0.0);
    let mut model = RelativeModel::new(&circular, DEFAULT_STEPS_PER_PERIOD).unwrap();
    let mut problem = AmplitudeProblem::new(&mut model, &hopf);
    // ε = 1e-5 C: the first-order start is off by O(ε²) while the friction's slip band
    // (v_ε ≈ 1.5e-3 against the modulation's velocity ενC ≈ 3e-5) stays linear.
    let amplitude = 1e-5;
    let start = problem.start(&hopf, amplitude);
    let first = problem.solve(&start, amplitude).unwrap();
    let mut settings = problem.settings(&first);
    settings.parameter_scale = 1e-4;
    settings.initial_step = 0.05;
    settings.max_step = 0.5;
    settings.parameter_range = (0.0, 2e-4);
    settings.max_points = 12;
    let run = continue_branch(&mut problem, &first, amplitude, 1.0, &settings).unwrap();
    let mut near = Vec::new();
    for point in &run.points {
        let orbit = problem.orbit(&point.unknowns).unwrap();
        let size = orbit_amplitude(problem.model, &orbit);
        near.push((orbit, size));
    }
    // Criticality: every orbit lies above Ω_H, where the circular orbit is unstable, and
    // is stable itself (its least-stable multiplier, the time shift and rotation
    // deflated, inside the unit circle): supercritical.
    for (orbit, size) in &near {
        assert!(orbit.spin > spin_h, "orbit at {} below Ω_H", orbit.spin);
        assert!(
            orbit.stability.is_stable(),
            "unstable at {}: {}",
            orbit.spin,
            orbit.stability.least_stable
        );
        // The deflated multipliers are 1 to the Newton tolerance over the amplitude
        // (the time shift's eigenvector f − ωJy is O(ε)).
        assert!(
            orbit.trivial_distances.iter().all(|d| *d <= 1e-4),
            "{:?}",
            orbit.trivial_distances
        );
        eprintln!(
            "Ω − Ω_H {:.4e}: amplitude {size:.5e}, modulation {:.6} rad/s, |μ| {:.6}",
            orbit.spin - spin_h,
            orbit.modulation_frequency(),
            orbit.stability.least_stable.norm()
        );
    }
    // Amplitude ∝ sqrt(Ω − Ω_H) near the Hopf point: the ratio a/sqrt(ΔΩ) of the two
    // smallest orbits with ΔΩ > 1e-8 (below, the ΔΩ of the 1e-11 Newton tolerance is
    // not resolved) agrees to 2 %, the O(a²) correction at these amplitudes.
    let fits: Vec<f64> = near
        .iter()
        .filter(|(o, _)| o.spin - spin_h > 1e-8)
        .map(|(o, a)| a / (o.spin - spin_h).sqrt())
        .collect();
    assert!(fits.len() >= 2);
    assert!(
        (fits[1] / fits[0] - 1.0).abs() <= 0.02,
        "a/sqrt(ΔΩ): {fits:?}"
    );
    // The modulation frequency tends to the Hopf pair's ν; at the smallest ΔΩ of the fit
    // (~1e-9) it moves by O(ΔΩ · dν/dΩ) ~ 1e-6 relative, well inside 1e-3.
    let smallest = &near[0].0;
    assert!(
        (smallest.modulation_frequency() - hopf.eigenvalue.im).abs() <= 1e-3 * hopf.eigenvalue.im
    );
}

/// Continues the modulated whip of `hopf` in spin from the amplitude branch's last point
/// and solves it at `Ω_H + ΔΩ` for each of `offsets`.
fn orbits_at(
    model: &mut RelativeModel,
    last: &[f64],
    spin_h: f64,
    offsets: &[f64],
) -> Vec<RelativeOrbit> {
    let size = last.len() - 1;
    let (unknowns, spin) = (&last[..size], last[size]);
    let top = spin_h + offsets.iter().fold(0.0_f64, |a, b| a.max(*b));
    let mut settings = model.settings(unknowns, spin);
    settings.initial_step = 1e-4;
    settings.max_step = 2e-3;
    settings.parameter_range = (spin_h, top + 1e-5);
    settings.max_points = 80;
    let run = continue_branch(model, unknowns, spin, 1.0, &settings).unwrap();
    offsets
        .iter()
        .map(|offset| {
            let target = spin_h + offset;
            let point = run
                .points
                .iter()
                .min_by(|a, b| {
                    (a.parameter - target)
                        .abs()
                        .total_cmp(&(b.parameter - target).abs())
                })
                .unwrap();
            let state = &point.unknowns[..size - 2];
            let (period, rotation) = (point.unknowns[size - 2], point.unknowns[size - 1]);
            solve_relative(model, state, period, rotation, target).unwrap()
        })
        .collect()
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn modulated_whip_above_the_hopf_point_matches_direct_simulation() {
    let (mut circular, whirl) = common::black_whirl(0.029);
    let hopf = find_hopf(&mut circular, &whirl, 2e-5, 0.0315).unwrap();
    let spin_h = hopf.circular.spin;
    let mut model = RelativeModel::new(&circular, DEFAULT_STEPS_PER_PERIOD).unwrap();
    let mut problem = AmplitudeProblem::new(&mut model, &hopf);
    let amplitude = 1e-4;
    let guess = problem.start(&hopf, 1e-5);
    let small = problem.solve(&guess, 1e-5).unwrap();
    let mut settings = problem.settings(&small);
    settings.parameter_scale = 1e-4;
    settings.parameter_range = (0.0, amplitude);
    settings.initial_step = 0.05;
    settings.max_step = 0.5;
    let run = continue_branch(&mut problem, &small, 1e-5, 1.0, &settings).unwrap();
    let last = run.points.last().unwrap().unknowns.clone();
    let offsets = [5e-6, 2e-5, 6e-5];
    let orbits = orbits_at(&mut model, &last, spin_h, &offsets);
    for orbit in &orbits {
        let predicted = orbit_amplitude(&mut model, orbit);
        let frequency = orbit.modulation_frequency();
        let samples = simulate_from_circle(&mut circular, &hopf, orbit.spin, 800.0, 60.0);
        let (simulated, simulated_frequency) = settled_modulation(&samples);
        eprintln!(
            "Ω {:.9} (Ω − Ω_H {:.1e}): amplitude {predicted:.6e} vs simulated {simulated:.6e}, \
             modulation {frequency:.6} vs {simulated_frequency:.6} rad/s, mean precession {:.6}, \
             multipliers {:.6} {:.6}, trivial {:?}",
            orbit.spin,
            orbit.spin - spin_h,
            orbit.mean_precession(),
            orbit.stability.multipliers[0],
            orbit.stability.multipliers[1],
            orbit.trivial_distances
        );
        assert!(orbit.stability.is_stable());
        let amplitude_error = (simulated - predicted).abs() / predicted;
        let frequency_error = (simulated_frequency - frequency).abs() / frequency;
        eprintln!("  errors: amplitude {amplitude_error:.2e}, frequency {frequency_error:.2e}");
        // Amplitude: the simulation's extremes are read from samples 2e-3 s apart, which
        // cut a peak of a modulation at ν ≈ 3.4 rad/s by up to a(νδ)²/8 ≈ 5.6e-6 a (the
        // orbit's 2000 samples per period, by 1.2e-6 a); the DP5 error at rtol 1e-10 and
        // the transient left after 740 s (the slowest other mode decays at 0.024 1/s,
        // e^{−18}) are far below. 3e-5 is five times the sampling bound.
        assert!(
            amplitude_error <= 3e-5,
            "Ω {}: amplitude {predicted:e} vs simulated {simulated:e}",
            orbit.spin
        );
        // Frequency: about 30 crossings over 60 s, each interpolated linearly between
        // samples 2e-3 s apart (error O(δ²) of the crossing time, 1e-7 s over the
        // 56 s spanned); 1e-6 relative bounds it.
        assert!(
            frequency_error <= 1e-6,
            "Ω {}: modulation {frequency} vs simulated {simulated_frequency}",
            orbit.spin
        );
    }
}

/// black-case-a's model with the contact laws' friction `v_ε` set by `slip`
/// (`Fixed(v)` in m/s or a fraction of `ΩR`).
fn black_model(slip: SlipScaling, fixed_slip_scale: f64) -> SteadyModel {
    let (system, laws, _) = common::black_case_a();
    let laws = laws
        .iter()
        .map(|law| {
            rub_dynamics::ContactLaw::new(
                *law.normal(),
                rub_dynamics::FrictionLaw::Tanh {
                    slip_scale: fixed_slip_scale,
                },
            )
            .unwrap()
        })
        .collect();
    SteadyModel::new(&system, laws, slip).unwrap()
}

/// The largest real part of the complex pairs of a circular solution.
fn complex_growth(model: &mut SteadyModel, solution: &rub_steady::SteadySolution) -> f64 {
    stability(model, &solution.state, solution.precession, solution.spin)
        .unwrap()
        .eigenvalues
        .iter()
        .filter(|v| v.im > 0.0)
        .map(|v| v.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The Hopf point of black-case-a's whirl branch with the friction of `models.last()`:
/// the circular solution at `from` (the Hopf point of another `v_ε`) carried through
/// `models` in turn at that spin (a homotopy in `v_ε`), stepped down in spin (secant
/// predictor) until its complex pairs are damped, then [`find_hopf`] upwards.
fn hopf_after_homotopy(
    mut models: Vec<SteadyModel>,
    from: &rub_steady::SteadySolution,
) -> (SteadyModel, HopfPoint) {
    let mut solution = from.clone();
    for model in models.iter_mut() {
        solution = rub_steady::solve_steady(model, &solution.state, solution.precession, from.spin)
            .unwrap();
    }
    let mut model = models.pop().unwrap();
    let mut previous: Option<rub_steady::SteadySolution> = None;
    while complex_growth(&mut model, &solution) >= 0.0 {
        let (guess, precession) = match &previous {
            Some(before) => (
                solution
                    .state
                    .iter()
                    .zip(&before.state)
                    .map(|(a, b)| 2.0 * a - b)
                    .collect::<Vec<_>>(),
                2.0 * solution.precession - before.precession,
            ),
            None => (solution.state.clone(), solution.precession),
        };
        let next =
            rub_steady::solve_steady(&mut model, &guess, precession, solution.spin - 5e-6).unwrap();
        assert!(next.spin > 0.0301, "no damped whirl above 0.0301");
        previous = Some(std::mem::replace(&mut solution, next));
    }
    let hopf = find_hopf(&mut model, &solution, 2e-6, 0.0315).unwrap();
    (model, hopf)
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn hopf_point_stays_supercritical_as_the_slip_scale_changes() {
    let (mut base, whirl) = common::black_whirl(0.029);
    let reference = find_hopf(&mut base, &whirl, 2e-5, 0.0315).unwrap();
    let (_, upper_edge) = common::black_compliant_window();
    let relative = |f: f64| black_model(SlipScaling::RelativeToSpin { fraction: f }, 1.0);
    let fixed = |v: f64| black_model(SlipScaling::Fixed, v);
    let cases: Vec<(&str, Vec<SteadyModel>)> = vec![
        ("v_ε = 5e-4 ΩR", [8e-4, 6.5e-4, 5e-4].map(relative).to_vec()),
        (
            "v_ε = 2e-3 ΩR",
            [1.3e-3, 1.6e-3, 2e-3].map(relative).to_vec(),
        ),
        // The case file's held v_ε, from 1e-3 Ω_H R = 1.536e-3 m/s down.
        (
            "v_ε = 9e-4 m/s",
            [1.536e-3, 1.3e-3, 1.1e-3, 9e-4].map(fixed).to_vec(),
        ),
    ];
    let mut spins = Vec::new();
    for (name, models) in cases {
        let (circular, hopf) = hopf_after_homotopy(models, &reference.circular);
        let spin_h = hopf.circular.spin;
        let mut model = RelativeModel::new(&circular, DEFAULT_STEPS_PER_PERIOD).unwrap();
        let mut problem = AmplitudeProblem::new(&mut model, &hopf);
        let start = problem.start(&hopf, 1e-6);
        let small = problem.solve(&start, 1e-6).unwrap();
        let mut settings = problem.settings(&small);
        settings.parameter_scale = 1e-4;
        settings.parameter_range = (0.0, 3e-5);
        settings.initial_step = 0.02;
        settings.max_step = 0.5;
        let run = continue_branch(&mut problem, &small, 1e-6, 1.0, &settings).unwrap();
        assert!(run.points.len() >= 4, "{name}: {:?}", run.failure);
        for point in &run.points {
            let orbit = problem.orbit(&point.unknowns).unwrap();
            let size = orbit_amplitude(problem.model, &orbit);
            eprintln!(
                "{name}: Ω_H {spin_h:.10}, ΔΩ {:.3e}, a/sqrt(ΔΩ) {:.5}, |μ| {:.6}",
                orbit.spin - spin_h,
                size / (orbit.spin - spin_h).sqrt(),
                orbit.stability.least_stable.norm()
            );
            // Supercritical at every v_ε: above Ω_H (the circular orbit unstable there,
            // dσ/dΩ > 0) and stable.
            assert!(hopf.growth_slope > 0.0);
            assert!(orbit.spin > spin_h, "{name}: orbit at {}", orbit.spin);
            assert!(orbit.stability.is_stable(), "{name}: at {}", orbit.spin);
        }
        spins.push(spin_h);
    }
    // The Hopf spin rises with v_ε (5e-4, 1e-3, 2e-3 of ΩR) and stays above the edge of
    // the compliant rolling window (the cone edge of the exact friction limit).
    assert!(upper_edge < spins[0] && spins[0] < reference.circular.spin);
    assert!(reference.circular.spin < spins[1]);
    // The case file's v_ε gives the Hopf point the sweeps of configs/black-case-a.toml
    // see (0.030675 to the six digits quoted for it).
    assert!((spins[2] - 0.030675).abs() <= 1e-6, "{}", spins[2]);
}
