//! Black's reference case A (physics.md §2.1) swept up and down with a compliant contact
//! (`k_c = 400 = 100·max(k)`, `tanh` friction with `v_ε = 9e-4 = 1e-3·ΩR` at the lowest
//! speed), against the rigid-contact analytic window `0.020698 ≤ Ω ≤ 0.030234` and whip
//! root `W_1 = 1.51169`.
//!
//! Grid: steps of 2e-4 rad/s, so a jump's midpoint is within 1e-4 (0.33 % at the upper
//! edge, 0.5 % at the lower) of where the regime changes. Up sweep: from the rolling
//! orbit at 0.0216 (from rest nothing ever touches: there is no forcing) to 0.036. Down
//! sweep: from the rolling orbit at 0.036 (which settles in whip) to 0.018.
//!
//! What the simulation gives: the whirl-to-whip jump sits at the *compliant* edge,
//! `Ω = W_1 |d|/R` with `|d| = C + N/k_c ≈ 1.0117 C`, i.e. ≈ 1.2 % above the rigid 0.030234
//! (checked against `rub_analytic` with the same linear contact to 0.5 %); it is the same
//! rising and falling (zero hysteresis on this grid). At the lower end, whirl turns into a
//! thin whip sliver and then loses contact (`N → 0` at `W_0`, no compliance shift); the
//! down sweep's exit from whirl is within 2 % of 0.020698.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use rub_analytic::{whirl_scan, ContactLaw as AnalyticContactLaw, RubModel, WhirlRequest};
use rub_dynamics::{FrictionLaw, Regime};
use rub_sweep::{
    jump_reports, run_map, AnalyticOutcome, AnalyticSettings, Direction, GridPoint, MapPlan,
    NullSink, SettleSettings, SpectrumSettings, StartState, SweepMode, SweepSettings,
};

const STEP: f64 = 2e-4;

fn speeds(from: f64, to: f64) -> Vec<f64> {
    let count = ((to - from).abs() / STEP).round() as usize;
    let sign = (to - from).signum();
    (0..=count).map(|k| from + sign * STEP * k as f64).collect()
}

fn relative(value: f64, reference: f64) -> f64 {
    ((value - reference) / reference).abs()
}

#[test]
#[ignore = "slow: scripts/test.sh runs it after the other tests (scripts/test-slow.sh alone)"]
fn black_case_a_up_and_down_against_the_analytic_window_and_whip_root() {
    let settings = SweepSettings {
        up_speeds: speeds(0.0216, 0.036),
        down_speeds: speeds(0.036, 0.018),
        // Slowest mode decays as e^{−ζω t}, ζω ≈ 0.01–0.04: continuation starts each speed
        // near its orbit, so 50–400 s of settling with a 1e-4 stationarity test suffices.
        mode: SweepMode::Stepped(SettleSettings {
            min_settle_time: 50.0,
            max_settle_time: 400.0,
            check_window: 25.0,
            stationarity_tolerance: 1e-4,
        }),
        record_window: 50.0,
        start: StartState::Rolling { phases: vec![] },
        spectrum: SpectrumSettings {
            bins: 256,
            max_frequency: 3.0,
        },
        analytic: AnalyticSettings::default(),
    };
    let plan = MapPlan::new(vec![], settings).unwrap();
    let builder = |_: &GridPoint| {
        Ok(black_case(
            FRICTION,
            FrictionLaw::Tanh { slip_scale: 9e-4 },
            integrator(1e-7),
        ))
    };
    let jobs = plan.jobs(&builder).unwrap();
    let results = run_map(&jobs, 2, &BTreeSet::new(), &mut NullSink).unwrap();
    let (up, down) = (&results[0], &results[1]);
    assert_eq!(
        (up.direction, down.direction),
        (Direction::Up, Direction::Down)
    );
    assert!(up.is_complete() && down.is_complete());

    // The analytic comparison stored with the sweep reproduces physics.md §2.1.
    let AnalyticOutcome::Computed(analytic) = &up.analytic else {
        panic!("analytic comparison failed: {:?}", up.analytic)
    };
    let window = analytic.whirl[0].windows[0];
    assert!((window.min_spin - WINDOW_LOW).abs() < 1e-6, "{window:?}");
    assert!((window.max_spin - WINDOW_HIGH).abs() < 1e-6, "{window:?}");
    let whip_root = analytic.whip_backward_precession.unwrap();
    assert!((whip_root - WHIP_ROOT).abs() < 1e-5, "{whip_root}");
    assert_eq!(analytic.whip_roots.len(), 3);
    // Pinned (bounce) frequency: √((k_r + k_s)/(m_r + m_s)) = √2.5, lowered by damping.
    assert!(relative(analytic.pinned_precessions[1], 2.5_f64.sqrt()) < 2e-4);

    // Jumps: within 2 % of the rigid-contact window edges.
    let report = &jump_reports(&results)[0];
    let jump_up = report.jump_up.expect("the up sweep leaves whirl");
    let jump_down = report.jump_down.expect("the down sweep re-enters whirl");
    let lower = report
        .down_exit
        .expect("the down sweep leaves whirl at the lower edge");
    assert_eq!(jump_up.non_whirl_regime, Regime::Whip);
    for (jump, edge) in [
        (&jump_up, WINDOW_HIGH),
        (&jump_down, WINDOW_HIGH),
        (&lower, WINDOW_LOW),
    ] {
        assert!(relative(jump.midpoint, edge) < 0.02, "{jump:?} vs {edge}");
    }
    let hysteresis = report.hysteresis.unwrap();
    assert!(hysteresis.abs() <= STEP * 1.0001, "hysteresis {hysteresis}");
    // … and within 0.5 % of the compliant-contact edge W_1|d|/R of the same linear contact.
    let compliant = RubModel::new(
        &black_system(FRICTION),
        AnalyticContactLaw::Linear {
            stiffness: CONTACT_STIFFNESS,
        },
    )
    .unwrap();
    let scan = whirl_scan(
        &compliant,
        &WhirlRequest {
            min_backward_precession: 0.9,
            max_backward_precession: 1.8,
            points: 400,
            phases: vec![0.0],
        },
    )
    .unwrap();
    let compliant_high = scan.scan().unwrap().bands[0].upper.spin;
    assert!(
        compliant_high > WINDOW_HIGH * 1.005,
        "compliance raises the edge: {compliant_high}"
    );
    for jump in [&jump_up, &jump_down] {
        assert!(
            relative(jump.midpoint, compliant_high) < 0.005,
            "{jump:?} vs {compliant_high}"
        );
    }

    // Regimes speed by speed, away from the edges by 2 %.
    for sweep in [up, down] {
        for speed in &sweep.speeds {
            let contact = &speed.contacts[0];
            if speed.spin > WINDOW_LOW * 1.02 && speed.spin < WINDOW_HIGH * 0.98 {
                assert_eq!(
                    speed.regime,
                    Regime::Whirl,
                    "{:?} at {}",
                    sweep.direction,
                    speed.spin
                );
                // Rolling: ω = −ΩR/|d| with the measured |d|.
                assert!(contact.rolling_error < 1e-3, "{contact:?}");
            } else if speed.spin > WINDOW_HIGH * 1.02 {
                // Whip, steady or modulated (it re-sticks for part of each cycle).
                assert!(
                    matches!(speed.regime, Regime::Whip | Regime::ModulatedWhip),
                    "{:?} at {}",
                    sweep.direction,
                    speed.spin
                );
                // Whip at the band edge, independent of spin: within 1 % of W_1.
                assert!(
                    relative(-contact.mean_precession, WHIP_ROOT) < 0.01,
                    "{} at {}",
                    contact.mean_precession,
                    speed.spin
                );
                assert!(relative(-contact.spectrum_peak.frequency, WHIP_ROOT) < 0.01);
                assert!(contact.slip_ratio > 0.01);
                assert!(contact.drag_torque.mean > 0.0);
            } else if speed.spin < WINDOW_LOW * 0.98 {
                assert_eq!(
                    speed.regime,
                    Regime::NoContact,
                    "{:?} at {}",
                    sweep.direction,
                    speed.spin
                );
            }
        }
    }
    // The stored cascade spectrum peaks at the backward whip line.
    let whip_speed = down.speeds.first().unwrap();
    let bins = &whip_speed.spectrum;
    let peak = (0..bins.len())
        .max_by(|&a, &b| bins[a].total_cmp(&bins[b]))
        .unwrap();
    let peak_frequency = -3.0 + 6.0 * peak as f64 / 255.0;
    assert!(
        (peak_frequency + WHIP_ROOT).abs() < 6.0 / 255.0,
        "{peak_frequency}"
    );

    // Work done, a snapshot so that a change in cost shows in review. Exact: the map is
    // deterministic whatever the thread count (tests/rub_sweep/map.rs).
    let steps: Vec<usize> = results.iter().map(|r| r.total_stats.steps).collect();
    insta::with_settings!({
        description => "the DP5 steps (up, down) of the whole black-case-a map: step control \
            and each state's own absolute tolerance over 5.45 M steps",
        omit_expression => true,
    }, {
        insta::assert_debug_snapshot!("map_steps_up_down", steps);
    });
    let settled: Vec<usize> = results
        .iter()
        .map(|r| r.speeds.iter().filter(|s| s.stationary).count())
        .collect();
    // Every speed passes the stationarity test in distribution (run.rs, MODULATION_SHARE),
    // the modulated whip far above the edge too (the mean-only test left it at the limit),
    // but one: 0.0208 falling, just above the lower edge 0.020698, where the orbit is
    // still leaving contact slowly at the 400 s limit.
    assert_eq!(settled, vec![73, 90], "stationary speeds (up, down)");
    let unsettled: Vec<f64> = results
        .iter()
        .flat_map(|r| r.speeds.iter().filter(|s| !s.stationary).map(|s| s.spin))
        .collect();
    assert_eq!(unsettled, vec![0.0208], "unsettled speeds");
}
