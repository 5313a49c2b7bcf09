//! tb-overhung's mixed regularised whirl (one bushing slipping, one rolling) between its
//! Hopf point (4.415 rad/s) and its whip (5.566): the integrator started on the circular
//! orbit plus a small part of the unstable pair's eigenvector.

use crate::common;

use num_complex::Complex64;
use rub_steady::{stability, SlipScaling, SolutionRegime, SteadyModel};

/// The largest `||d_j| − r_j|/r_j` over samples in `[from, to)`.
fn radial_departure(record: &common::ContactRecord, radii: &[f64], from: f64, to: f64) -> f64 {
    record
        .samples
        .iter()
        .filter(|s| s.0 >= from && s.0 < to)
        .flat_map(|s| s.1.iter().zip(radii).map(|(d, r)| (d - r).abs() / r))
        .fold(0.0, f64::max)
}

#[test]
fn overhung_mixed_whirl_grows_at_its_rate_then_saturates_on_a_small_modulated_orbit() {
    // The stepped sweep of configs/study/tb-overhung.toml settles at 4.5–5.5 rad/s within
    // d_leave of this branch, which the linearisation calls unstable (a pair +43.9 …
    // +78.3 1/s). At 4.75 rad/s the integrator (DP5, no numerical damping at resolved
    // frequencies) started on the circular orbit plus 1e-9 of the state along the pair's
    // eigenvector shows the departure growing at the pair's rate, then saturating: the
    // slipping bushing's slip swings by about ±5 v_ε, where tanh friction saturates, and
    // the orbit stays a small modulated one about the circular orbit (the Hopf point at
    // 4.415 rad/s is supercritical) instead of leaving it.
    // tb-overhung's contact law (configs/study/tb-overhung.toml): k_c 2e7 N/m, α 50 s/m,
    // tanh friction at v_ε = 4e-6 m/s.
    let laws = vec![common::tanh_law(2e7, 50.0, 4e-6); 2];
    let (rotor, system, whirl) = common::overhung_conical_solution(&laws, (4.7, 4.8), 4.75);
    let spin = whirl.spin;
    assert!((spin - 4.75).abs() < 0.02 && whirl.regime() == SolutionRegime::Mixed);
    let mut model = SteadyModel::new(&system, laws, SlipScaling::Fixed).unwrap();
    let report = stability(&mut model, &whirl.state, whirl.precession, spin).unwrap();
    let pair: Complex64 = report.least_damped;
    assert!(pair.re > 40.0 && pair.im.abs() > 1000.0, "{pair}");
    let perturbed = common::perturbed_along(&mut model, &whirl, spin, pair, 1e-9);
    let mut equations = model.equations_at(spin).unwrap();
    let mut record = common::ContactRecord::default();
    let settings = common::tight_settings(0.3, 2e-5);
    rub_dynamics::simulate(&mut equations, &perturbed, &settings, &mut record).unwrap();
    let radii: Vec<f64> = whirl
        .contacts
        .iter()
        .map(|c| c.displacement_ratio * rotor.clearance)
        .collect();
    // Envelopes over 5 ms windows (1.4 periods of the pair at 1744 rad/s) starting at 10
    // and 80 ms: e^0.6 … e^5 of growth, the departure 1e-11 … 1e-9 of the radius, linear.
    let window = 5e-3;
    let (t1, t2) = (0.01, 0.08);
    let growth = (radial_departure(&record, &radii, t2, t2 + window)
        / radial_departure(&record, &radii, t1, t1 + window))
    .ln()
        / (t2 - t1);
    // Tolerance 5 %: each envelope is a maximum over a window in which the envelope grows
    // by e^0.32 (at the same relative position in both windows, nearly cancelling in the
    // ratio), sampled at 2e-5 s against a period of 3.6e-3 s (≤ 0.2 %); the stable modes
    // excited by the eigenvector's rounding decay. Measured 64.2 against 63.94 1/s.
    assert!(
        (growth - pair.re).abs() <= 0.05 * pair.re,
        "measured {growth}, predicted {}",
        pair.re
    );
    // Saturation: over 0.2–0.3 s linear growth would have reached e^(64 × 0.29) × 1e-11 ≈
    // 1e-3 of the radius; the orbit stays below 1e-5 (measured 1.2e-6), a modulated orbit
    // 1e-6 from the circular one, far inside the sweep's distance d_leave = 0.1.
    let late = radial_departure(&record, &radii, 0.2, 0.3);
    assert!(late < 1e-5, "radial departure {late} over 0.2–0.3 s");
    // The modulation is the slipping bushing's: its slip swings over more than ±2 v_ε
    // about the circular orbit's (measured 1.5e-5 … 5.8e-5 m/s about 3.7e-5) and stays
    // forward (the bushing keeps slipping: the state stays a mixed one).
    let slips: Vec<f64> = record
        .samples
        .iter()
        .filter(|s| s.0 >= 0.2)
        .map(|s| s.2[0])
        .collect();
    let (lo, hi) = slips
        .iter()
        .fold((f64::MAX, f64::MIN), |a, v| (a.0.min(*v), a.1.max(*v)));
    assert!(hi - lo > 4.0 * 4e-6 && lo > 0.0, "slip {lo} … {hi} m/s");
}
