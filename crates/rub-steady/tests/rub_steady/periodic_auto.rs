//! Free-period (autonomous) orbits seeded from the circular branches of the isotropic
//! average and carried onto the model by a homotopy in the anisotropy and gravity
//! (`rub_steady::trace_autonomous`, `homotopy_to_model`), against two independent
//! answers: with anisotropy ratio 1 the circular branches themselves (rotating-frame
//! equilibria and their eigenvalues), and with a small anisotropy and gravity a direct
//! simulation by Dormand–Prince (rub-dynamics), which never uses the shooting equations.

use std::f64::consts::PI;

use crate::common;

use rub_dynamics::{simulate, Observer, Sample};
use rub_model::{Body, Support, System};
use rub_steady::{
    homotopy_to_model, solve_steady, stability, trace_autonomous, trace_branches, BranchRequest,
    Forcing, PeriodicModel, PeriodicOptions, SteadyModel,
};

fn options(gravity: [f64; 2]) -> PeriodicOptions {
    let (_, laws, slip) = common::black_case_a();
    common::periodic_options(laws, slip, Vec::new(), gravity)
}

/// black-case-a (m = 1, c_r = 0.02, c_s = 0.08, R = 50, C = 1, μ = 0.3) with the rotor
/// and stator supports `k_x`, `k_y = ratio k_x` (rotor k_x = 1, stator k_x = 4).
fn black_with_ratio(ratio: f64) -> System {
    let support = |k: f64, c: f64| Support {
        stiffness_x: k,
        stiffness_y: ratio * k,
        damping_x: c,
        damping_y: c,
    };
    let mut rotor = Body::point_mass("rotor", 1.0).unwrap();
    rotor.add_support(0.0, support(1.0, 0.02)).unwrap();
    let mut stator = Body::point_mass("stator", 1.0).unwrap();
    stator.add_support(0.0, support(4.0, 0.08)).unwrap();
    let contact = common::black_contact();
    System::new(rotor, stator, Vec::new(), vec![contact]).unwrap()
}

/// The circular solution at the orbit's spin through its state (turned so that contact
/// 1 lies along +x, the circular solver's phase condition) and the largest relative
/// state, period and multiplier differences of the orbit from it.
fn against_circular(
    circular: &mut SteadyModel,
    orbit: &rub_steady::PeriodicOrbit,
) -> (f64, f64, f64) {
    let n = circular.n_coordinates();
    let [dx, dy] = circular.contact_displacement(0, &orbit.state[..n]);
    let start = circular.rotate(&orbit.state, -dy.atan2(dx));
    let solution = solve_steady(circular, &start, -2.0 * PI / orbit.period, orbit.spin).unwrap();
    let period = 2.0 * PI / solution.precession.abs();
    let state_error = common::relative_state_error(&start, &solution.state);
    let rotating = stability(circular, &solution.state, solution.precession, orbit.spin).unwrap();
    let expected = common::multipliers_over(&rotating.eigenvalues, period);
    let mismatch = common::largest_mismatch(&orbit.stability.multipliers, &expected);
    assert_eq!(
        orbit.stability.is_stable(),
        rotating.is_stable(),
        "spin {}: stability verdict",
        orbit.spin
    );
    (
        state_error,
        (orbit.period - period).abs() / period,
        mismatch,
    )
}

#[test]
fn with_anisotropy_ratio_one_the_seeded_orbits_are_the_circular_branches() {
    // Ratio 1 and no gravity: the homotopy's every blend is the model itself, so the
    // orbits traced by the autonomous path must be the circular whirl and whip.
    let system = black_with_ratio(1.0);
    let (_, laws, slip) = common::black_case_a();
    let range = (0.0245, 0.0255);
    let request = BranchRequest::for_system(&system, range, None, 200, 8).unwrap();
    let report = trace_branches(&system, &laws, slip, &request).unwrap();
    assert!(!report.branches.is_empty());
    let seeded = trace_autonomous(&system, &options([0.0, 0.0]), &report, range, 40).unwrap();
    assert_eq!(seeded.len(), report.branches.len());
    let mut circular = SteadyModel::new(&system, laws, slip).unwrap();
    let mut checked = 0;
    let mut worst = [0.0_f64; 3];
    for s in &seeded {
        let homotopy = s.homotopy.as_ref().unwrap();
        // Nothing changes along s: one step past s = 1 after the start.
        assert!(homotopy.lost.is_none(), "{:?}", homotopy.lost);
        let branch = s.branch.as_ref().unwrap();
        assert!(branch.points.len() >= 2);
        for orbit in &branch.points {
            let (state, period, multipliers) = against_circular(&mut circular, orbit);
            // The bars of the isotropic shooting checks (docs/analytic.md): the discrete
            // map's O(h⁴) global error, (2π/2000)⁴ ≈ 1e-10 per radian of precession,
            // and the 1e-11 Newton tolerance, so 1e-8 on state and period; the
            // multipliers R(λh)^N against e^{λT}, N·O((λh)⁵) ≈ 5e-10, so 1e-6 (the bar of the isotropic checks).
            assert!(state <= 1e-8, "spin {}: state {state:e}", orbit.spin);
            assert!(period <= 1e-8, "spin {}: period {period:e}", orbit.spin);
            assert!(
                multipliers <= 1e-6,
                "spin {}: multipliers {multipliers:e}",
                orbit.spin
            );
            checked += 1;
            worst = [
                worst[0].max(state),
                worst[1].max(period),
                worst[2].max(multipliers),
            ];
        }
    }
    eprintln!(
        "ratio 1: {} seeds, {checked} orbits; largest state {:.1e}, period {:.1e}, \
         multipliers {:.1e} off the circular branches",
        seeded.len(),
        worst[0],
        worst[1],
        worst[2]
    );
}

/// Keeps every sample's state.
struct Keep(Vec<(f64, Vec<f64>)>);

impl Observer for Keep {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        self.0.push((sample.time, sample.state.to_vec()));
    }
}

/// Dormand–Prince from `start` over `duration` at rtol 1e-11, atol 1e-13, samples every
/// `interval`.
fn dormand_prince(
    model: &PeriodicModel,
    start: &[f64],
    duration: f64,
    interval: f64,
) -> Vec<(f64, Vec<f64>)> {
    let mut equations = model.equations().clone();
    let settings = common::dormand_prince_settings(duration, interval);
    let mut keep = Keep(Vec::new());
    simulate(&mut equations, start, &settings, &mut keep).unwrap();
    keep.0
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Distance (∞-norm) from `point` to the polyline through `samples`.
fn distance_to_polyline(point: &[f64], samples: &[(f64, Vec<f64>)]) -> f64 {
    let mut best = f64::INFINITY;
    for pair in samples.windows(2) {
        let (a, b) = (&pair[0].1, &pair[1].1);
        let ab: Vec<f64> = b.iter().zip(a).map(|(x, y)| x - y).collect();
        let ap: Vec<f64> = point.iter().zip(a).map(|(x, y)| x - y).collect();
        let length: f64 = ab.iter().map(|v| v * v).sum();
        let t = if length > 0.0 {
            (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let nearest: Vec<f64> = a.iter().zip(&ab).map(|(x, v)| x + t * v).collect();
        best = best.min(distance(point, &nearest));
    }
    best
}

#[test]
fn a_small_anisotropy_with_gravity_gives_an_orbit_that_direct_simulation_confirms() {
    // Supports k_y = 1.05 k_x and gravity g_y = −0.02 (sag 0.02/k ≪ C): the rolling
    // whirl at 0.025 rad/s of the isotropic average carried onto this model.
    let system = black_with_ratio(1.05);
    let settings = options([0.0, -0.02]);
    let spin = 0.025;
    let (_, whirl) = common::black_whirl(spin);
    // The start is black-case-a's whirl (k = 1, 4); the isotropic average has the means
    // 1.025 and 4.1, and Newton at s = 0 absorbs that 2.5 % change.
    let average = system.with_anisotropy_scaled(0.0);
    let average_k = average.rotor().stiffness(0)[(0, 0)];
    // (1 + 1.05)/2 in floating point: one rounding of 1.025.
    assert!((average_k - 1.025).abs() <= 1e-15);
    let period = 2.0 * PI / whirl.precession.abs();
    let outcome = homotopy_to_model(&system, &settings, &whirl.state, period, spin).unwrap();
    assert!(outcome.lost.is_none(), "{:?}", outcome.lost);
    let orbit = outcome.orbit.unwrap();
    let mut model = PeriodicModel::new(&system, &settings).unwrap();
    assert_eq!(model.forcing(), Forcing::Autonomous);
    // The orbit is a fixed point of the model itself (not only of the last blend): a
    // fresh Newton solve from it moves it by no more than the shooting's closure
    // tolerance allows (1e-9 of the state's scale).
    let again = rub_steady::solve_periodic(&mut model, &orbit.state, orbit.period, spin).unwrap();
    let scale = orbit.state.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(distance(&again.state, &orbit.state) <= 1e-9 * scale);
    assert!(orbit.stability.is_stable(), "{:?}", orbit.stability);
    // Not a circle: the contact radius varies along the orbit.
    let samples = dormand_prince(&model, &orbit.state, orbit.period, orbit.period / 4000.0);
    let n = model.n_coordinates();
    let radii: Vec<f64> = samples
        .iter()
        .map(|(_, y)| {
            let [x, y] = model.contact_displacement(0, &y[..n]);
            x.hypot(y)
        })
        .collect();
    let spread = radii.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - radii.iter().cloned().fold(f64::INFINITY, f64::min);
    // One period of the integrator from y₀ returns to y₀. The shooting's fixed-step map
    // differs from the exact flow by its O(h⁴) global error, ≤ 2e-9 relative on the
    // circular whirl (docs/analytic.md); Dormand–Prince at rtol 1e-11 over ~2000 steps
    // adds ≤ 1e-8 relative. 5e-8 relative bounds the sum.
    let end = &samples.last().unwrap().1;
    let closure = distance(end, &orbit.state) / scale;
    assert!(
        (samples.last().unwrap().0 - orbit.period).abs() <= 1e-9 * orbit.period,
        "the run ends at T"
    );
    assert!(closure <= 5e-8, "DP5 closure {closure:e}");
    // A start perturbed by 1e-2 C in x settles onto the orbit: after K periods the
    // transverse perturbation is ≤ |μ|^K of its size (μ the least-stable multiplier),
    // times a mode-mixing factor (10 allowed); the polyline of 4000 samples per period
    // is within (2π/4000)²/8 ≈ 3e-7 of the orbit, the floor of the check.
    let least = orbit.stability.least_stable.norm();
    let periods = ((1e-4_f64).ln() / least.ln()).ceil().max(5.0);
    let mut perturbed = orbit.state.clone();
    perturbed[0] += 1e-2;
    let run = dormand_prince(
        &model,
        &perturbed,
        periods * orbit.period,
        orbit.period / 8.0,
    );
    let last = &run.last().unwrap().1;
    let off = distance_to_polyline(last, &samples) / scale;
    let bound = 10.0 * 1e-2 * least.powf(periods) + 1e-6;
    eprintln!(
        "anisotropy 1.05, g = -0.02: radius spread {spread:.3e}, DP5 closure {closure:.1e}, \
         |mu| {least:.6}, after {periods} periods {off:.2e} off the orbit (bound {bound:.1e}), \
         homotopy {} points",
        outcome.steps
    );
    assert!(spread > 1e-4, "radius spread {spread:e}: a circle");
    assert!(
        off <= bound,
        "{off:e} off the orbit after {periods} periods"
    );
    // The settled motion repeats with the orbit's period.
    let k = run.len() - 1;
    let repeat = distance(&run[k].1, &run[k - 8].1) / scale;
    assert!(repeat <= bound, "period mismatch {repeat:e}");
}
