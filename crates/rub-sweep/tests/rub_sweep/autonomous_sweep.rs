//! Sweeps of an anisotropic model without unbalance on its free-period orbits
//! (`rub_sweep::autonomous`): black-case-a with the rotor support `k_y = r k_x`. Its
//! whirl is an orbit of free period, not a circle; the prediction (traced on the shooting
//! equations, seeded from the isotropic average) is checked against the model's own
//! stepped sweep (the integrator, which never uses the shooting equations) at `r = 1.01`,
//! and `start = "steady"` at `r = 1.05` against a Dormand–Prince run of the orbit it
//! starts from.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use rub_dynamics::{
    simulate, FrictionLaw, IntegratorOptions, Method, Observer, Regime, Sample, SimulationSettings,
};
use rub_model::{Body, Support, System};
use rub_sweep::{
    autonomous, jump_reports, run_map, Direction, MapPlan, NullSink, StartState, SteadyOutcome,
    SweepCase,
};

/// Rotor support anisotropy `k_y/k_x` of the steady start.
const RATIO: f64 = 1.05;

/// Rotor support anisotropy `k_y/k_x` of the jump: at 1 % the whirl rolls throughout
/// one period up to its multiplier crossing, so the sweep's regime (whirl, every sample
/// rolling, physics.md §4) ends in the speed step of the crossing. At 5 % part of each
/// period slips from about 0.0295 rad/s on, a step before the crossing at 0.0306, and the
/// sweep classifies that stable orbit as a modulated whip.
const JUMP_RATIO: f64 = 1.01;

/// black-case-a (physics.md §2.1) with the rotor support `k_y = RATIO k_x`.
fn anisotropic_system(ratio: f64) -> System {
    let mut rotor = Body::point_mass("rotor", CASE.rotor_mass).unwrap();
    rotor
        .add_support(
            0.0,
            Support {
                stiffness_x: CASE.rotor_stiffness,
                stiffness_y: ratio * CASE.rotor_stiffness,
                damping_x: CASE.rotor_damping,
                damping_y: CASE.rotor_damping,
            },
        )
        .unwrap();
    let mut stator = Body::point_mass("stator", CASE.stator_mass).unwrap();
    stator
        .add_support(
            0.0,
            Support {
                stiffness_x: CASE.stator_stiffness,
                stiffness_y: CASE.stator_stiffness,
                damping_x: CASE.stator_damping,
                damping_y: CASE.stator_damping,
            },
        )
        .unwrap();
    let contact = black_system(FRICTION).contacts()[0].clone();
    System::new(rotor, stator, Vec::new(), vec![contact]).unwrap()
}

/// The cheap black-case-a case (`tanh`, `v_ε = 1e-3`, Dormand–Prince at rtol 1e-6) on
/// the anisotropic system.
fn anisotropic_case(ratio: f64) -> SweepCase {
    SweepCase {
        system: anisotropic_system(ratio),
        ..black_case(
            FRICTION,
            FrictionLaw::Tanh { slip_scale: 1e-3 },
            integrator(1e-6),
        )
    }
}

fn anisotropic(point: &rub_sweep::GridPoint) -> rub_sweep::Result<SweepCase> {
    Ok(anisotropic_case(point.value("ratio").unwrap_or(RATIO)))
}

/// Speed step of the stepped sweep (rad/s): 3 % of the upper whirl edge.
const STEP: f64 = 1e-3;

// About 100 s of CPU in the test profile (the trace and 8 settled speeds): slow.
#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn the_predicted_jump_up_of_an_anisotropic_rotor_lies_within_one_step_of_the_simulated() {
    // Rising from 0.027 (inside the isotropic whirl window 0.0207–0.0306) in steps of
    // 1e-3 past its upper edge.
    let speeds: Vec<f64> = (0..8).map(|k| 0.027 + STEP * k as f64).collect();
    let settings = cheap_settings(speeds, vec![]);
    let ratio = rub_sweep::ParameterAxis {
        name: "ratio".into(),
        values: vec![JUMP_RATIO],
    };
    let jobs = MapPlan::new(vec![ratio], settings)
        .unwrap()
        .jobs(&anisotropic)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let up = &results[0];
    assert!(up.is_complete(), "{:?}", up.failure);
    let SteadyOutcome::Predicted(prediction) = &up.steady else {
        panic!("no prediction: {:?}", up.steady);
    };
    assert_eq!(prediction.method, autonomous::METHOD);
    let report = &jump_reports(&results)[0];
    let simulated = report.jump_up.expect("the up sweep leaves whirl");
    eprintln!(
        "anisotropy {JUMP_RATIO}: predicted jump-up {:?}; simulated {simulated:?}; regimes {:?}",
        prediction
            .jump_up
            .iter()
            .map(|j| (j.spin, j.kind))
            .collect::<Vec<_>>(),
        up.regimes()
    );
    let nearest = prediction
        .jump_up
        .iter()
        .min_by(|a, b| {
            (a.spin - simulated.midpoint)
                .abs()
                .total_cmp(&(b.spin - simulated.midpoint).abs())
        })
        .expect("a predicted jump-up");
    // The simulated jump lies between its last whirl speed and the next one: the
    // midpoint is within half a step of it, and a prediction in that interval within
    // half a step of the midpoint; one step bounds both.
    assert!(
        (nearest.spin - simulated.midpoint).abs() <= STEP,
        "predicted {} against simulated {simulated:?}",
        nearest.spin
    );
    assert!(
        (simulated.whirl_spin..=simulated.non_whirl_spin).contains(&nearest.spin),
        "predicted {} outside the simulated jump's step {simulated:?}",
        nearest.spin
    );
}

/// Keeps every sample's state.
struct Keep(Vec<Vec<f64>>);

impl Observer for Keep {
    fn on_sample(&mut self, sample: &Sample<'_>) {
        self.0.push(sample.state.to_vec());
    }
}

// About 25 s of CPU in the test profile (two traces and two settled speeds): slow.
#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn steady_start_of_an_anisotropic_rotor_lands_on_its_free_period_orbit() {
    let speeds = vec![0.026, 0.028];
    let mut settings = cheap_settings(speeds.clone(), vec![]);
    settings.start = StartState::Steady { phases: vec![] };
    let case = anisotropic_case(RATIO);
    let trace = autonomous::trace(&case, (0.026, 0.028), &settings).unwrap();
    let jobs = MapPlan::new(vec![], settings)
        .unwrap()
        .jobs(&anisotropic)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let up = &results[0];
    assert!(up.is_complete(), "{:?}", up.failure);
    assert!(
        up.steady_starts.iter().all(Option::is_some),
        "{:?}",
        up.steady_starts
    );
    for speed in &up.speeds {
        let spin = speed.spin;
        let autonomous::OrbitStart::Orbit { state, period, .. } =
            autonomous::speed_start(&trace, spin, Direction::Up)
        else {
            panic!("no stable orbit at {spin}");
        };
        // One period of Dormand–Prince (rtol 1e-11) from the start returns to it: the
        // shooting map's O(h⁴) global error (≤ 2e-9 relative on black-case-a's whirl,
        // docs/analytic.md) and DP5's own over ~2000 steps (≤ 1e-8) are bounded by 5e-8.
        let mut equations = rub_dynamics::EquationsOfMotion::new(
            &case.system,
            &case.model_options(rub_dynamics::SpinProfile::Constant { spin }),
        )
        .unwrap();
        let mut keep = Keep(Vec::new());
        let dp5 = SimulationSettings {
            start_time: 0.0,
            end_time: period,
            integrator: IntegratorOptions {
                method: Method::DormandPrince,
                relative_tolerance: 1e-11,
                absolute_tolerance: 1e-13,
                sample_interval: period / 4000.0,
                ..IntegratorOptions::default()
            },
        };
        simulate(&mut equations, &state, &dp5, &mut keep).unwrap();
        let scale = state.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let end = keep.0.last().unwrap();
        let closure = end
            .iter()
            .zip(&state)
            .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()))
            / scale;
        assert!(closure <= 5e-8, "at {spin}: DP5 closure {closure:e}");
        // The orbit's |d| over one period (4000 samples: the extremes within
        // (2π/4000)²/8 ≈ 3e-7 of their spread).
        let n = trace.model.n_coordinates();
        let radii: Vec<f64> = keep
            .0
            .iter()
            .map(|y| {
                let [x, y] = trace.model.contact_displacement(0, &y[..n]);
                x.hypot(y)
            })
            .collect();
        let lo = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = radii.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let spread = hi - lo;
        // Not a circle: |d| varies along the orbit.
        assert!(spread > 1e-4 * CLEARANCE, "at {spin}: spread {spread:e}");
        // The sweep, started on the orbit, is settled at the first check and stays on it:
        // whirl, and its record window's smallest and largest |d| those of the orbit. The
        // window is sampled every 0.05 time units, so its extremes miss the orbit's by up
        // to (ν Δt)²/8 of the spread for a modulation of angular frequency ν ≤ 2|ω|
        // (≈ 2.6 on this whirl): ≤ 2.2e-3 of the spread, bounded by 1 %; the sweep's
        // integrator (rtol 1e-6) adds 1e-5 C.
        assert!(speed.stationary, "at {spin}");
        assert!(
            speed.settle_time <= 20.0 + 1e-9,
            "at {spin}: {}",
            speed.settle_time
        );
        assert_eq!(speed.regime, Regime::Whirl, "at {spin}");
        let d = &speed.contacts[0].displacement;
        let bound = 1e-2 * spread + 1e-5 * CLEARANCE;
        eprintln!(
            "at {spin}: orbit |d| {lo:.6}–{hi:.6} (period {period:.6}, DP5 closure {closure:.1e}); \
             sweep {:.6}–{:.6}",
            d.min, d.max
        );
        assert!(
            (d.min - lo).abs() <= bound && (d.max - hi).abs() <= bound,
            "at {spin}: sweep |d| {}–{} against the orbit's {lo}–{hi} (bound {bound:e})",
            d.min,
            d.max
        );
    }
}
