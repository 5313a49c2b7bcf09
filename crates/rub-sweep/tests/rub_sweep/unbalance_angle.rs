//! A stepped sweep carries the unbalance angle `θ = Ω t` from speed to speed: a linear,
//! unbalanced Jeffcott rotor below contact (black-case-a's rotor, the stator untouched)
//! settled on its forced circle `d = D(Ω) e^{iΩt}`, `D(Ω) = meΩ²/(k − mΩ² + icΩ)`, at one
//! speed starts the next speed a distance `|D(Ω₁) − D(Ω₂)|` from the next circle when
//! the force continues at the angle it ended on, and `|D(Ω₁) e^{iθ} − D(Ω₂)|` (up to
//! `|D₁| + |D₂|`) when it jumps back to its configured phase.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use num_complex::Complex64;
use rub_analytic::SingleContact;
use rub_sweep::{run_map, MapPlan, NullSink, SettleSettings, StartState, SweepMode};

/// Unbalance `m e` (kg·m): at Ω ≤ 0.52 the response radius is below 0.04, far inside
/// the clearance C = 1.
const MASS_ECCENTRICITY: f64 = 0.1;

/// Black-case-a with ten times its rotor damping (ζ = 0.1, decay rate σ = c/2m = 0.1/s),
/// so transients decay within the test's few tens of seconds of model time.
const RIG: SingleContact = SingleContact {
    rotor_damping: 0.2,
    ..CASE
};

/// `D(Ω)`, the forced circle's complex amplitude.
fn forced(spin: f64) -> Complex64 {
    let (m, k, c) = (RIG.rotor_mass, RIG.rotor_stiffness, RIG.rotor_damping);
    MASS_ECCENTRICITY * spin * spin / Complex64::new(k - m * spin * spin, c * spin)
}

#[test]
fn a_stepped_sweep_continues_the_unbalance_angle() {
    let system = rub_analytic::reference::single_contact_system(&RIG).unwrap();
    let builder = |point: &rub_sweep::GridPoint| {
        let mut case = cheap_builder(point)?;
        case.system = system.clone();
        case.unbalances.push(rub_dynamics::Unbalance {
            station: 0.0,
            mass_eccentricity: MASS_ECCENTRICITY,
            phase: 0.0,
        });
        Ok(case)
    };
    let (spin1, spin2) = (0.5, 0.52);
    let period1 = std::f64::consts::TAU / spin1;
    // Settle for exactly two check windows of two periods of Ω₁ each, record one and a
    // half periods: the first speed ends at θ ≡ π (mod 2π), where the configured phase
    // 0 is farthest from the angle reached.
    let mut settings = cheap_settings(vec![spin1, spin2], vec![]);
    settings.mode = SweepMode::Stepped(SettleSettings {
        min_settle_time: 4.0 * period1,
        max_settle_time: 4.0 * period1,
        check_window: 2.0 * period1,
        stationarity_tolerance: 1e-3,
    });
    settings.record_window = 1.5 * period1;
    settings.start = StartState::Rest {
        perturbation: 0.0,
        imperfection: 0.0,
    };
    let jobs = MapPlan::new(vec![], settings.clone())
        .unwrap()
        .jobs(&builder)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let up = &results[0];
    assert!(up.is_complete(), "{:?}", up.failure);
    let (first, second) = (&up.speeds[0], &up.speeds[1]);

    // The free motion `x(t)` of m ẍ + c ẋ + k x = 0 (complex x, isotropic rotor) from
    // `x₀, v₀` is `e^{−σt}(x₀ cos ω_d t + (v₀ + σx₀)/ω_d sin ω_d t)`, so
    // `|x(t)| ≤ e^{−σt}(|x₀| + (|v₀| + σ|x₀|)/ω_d)`. The motion is the forced circle plus
    // that free motion (linear, no contact), and `||d| − |D|| ≤ |x|`.
    let (m, k, c) = (RIG.rotor_mass, RIG.rotor_stiffness, RIG.rotor_damping);
    let sigma = c / (2.0 * m);
    let omega_d = (k / m - sigma * sigma).sqrt();
    let free = |x0: f64, v0: f64, t: f64| (-sigma * t).exp() * (x0 + (v0 + sigma * x0) / omega_d);
    let (d1, d2) = (forced(spin1), forced(spin2));
    // The first speed starts at rest at 0: x₀ = −D₁, v₀ = −iΩ₁D₁. Its free motion lasts
    // through the first speed and the second one's settle time.
    let first_end = first.settle_time + settings.record_window;
    let residual = free(d1.norm(), spin1 * d1.norm(), first_end + second.settle_time);
    // With the angle carried, the second speed starts on the first circle at the angle
    // the second circle has there: x₀ = D₁ − D₂, v₀ = i(Ω₁D₁ − Ω₂D₂).
    let carried = free(
        (d1 - d2).norm(),
        (spin1 * d1 - spin2 * d2).norm(),
        second.settle_time,
    );
    // Reset to phase 0 at θ ≡ π, it would start at x₀ = −D₁ − D₂: |x₀| = 0.070 against
    // |D₁ − D₂| = 0.0037 carried, a free motion about 19 times larger, which after the
    // 50 s settle (e^{−5} ≈ 6.7e-3) is still up to ≈ 5e-4 against a bound of ≈ 4e-5.
    // The integrator's relative tolerance 1e-6 adds at most 1e-5 |D₂| (periodic_start.rs).
    let bound = carried + residual + 1e-5 * d2.norm();
    let exact = d2.norm();
    let d = &second.contacts[0].displacement;
    for value in [d.min, d.max] {
        assert!(
            (value - exact).abs() <= bound,
            "|d| {value} at {spin2} against {exact}: off by {} > {bound} (settled {} s)",
            (value - exact).abs(),
            second.settle_time
        );
    }
}
