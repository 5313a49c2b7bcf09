//! `StartState::Steady`: every speed starts from the stable steady solution of
//! the compliant model at that speed, so the speeds are independent; the map's numbers
//! must not depend on the thread count (1 vs 2 threads, bit for bit), each speed inside
//! the stable whirl branch starts (and stays) on it, a speed without a stable steady
//! solution takes the rolling fallback and says so, and a ramp is refused when the plan is
//! made. Cheap black-case-a builder (coarse `v_ε`, short windows): these tests pin the
//! machinery.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use rub_dynamics::Regime;
use rub_sweep::{
    run_map, MapPlan, NullSink, StartState, SteadyOutcome, SweepResult, SweepSettings,
};

fn steady_settings() -> SweepSettings {
    let mut settings = cheap_settings(vec![0.024, 0.028, 0.034], vec![0.034, 0.028, 0.024]);
    settings.start = StartState::Steady { phases: vec![] };
    settings
}

#[test]
fn steady_start_is_independent_of_the_thread_count_and_starts_on_the_stable_branch() {
    let jobs = MapPlan::new(vec![], steady_settings())
        .unwrap()
        .jobs(&cheap_builder)
        .unwrap();
    let one = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let two = run_map(&jobs, 2, &BTreeSet::new(), &mut NullSink).unwrap();
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
    let up: &SweepResult = &one[0];
    assert!(up.is_complete(), "{:?}", up.failure);
    // The prediction is there and the compliant window (0.0207–0.0306 at μ = 0.3) holds
    // 0.024 and 0.028 on the stable whirl branch; 0.034 lies above every stable steady
    // solution (the whip above the band is unstable: Hopf), so it falls back.
    let SteadyOutcome::Predicted(prediction) = &up.steady else {
        panic!("no prediction: {:?}", up.steady);
    };
    assert!(!prediction.jump_up.is_empty());
    assert_eq!(up.steady_starts.len(), 3);
    assert!(up.steady_starts[0].is_some() && up.steady_starts[1].is_some());
    assert_eq!(up.steady_starts[2], None, "{:?}", up.steady_starts);
    for speed in &up.speeds[..2] {
        assert_eq!(speed.regime, Regime::Whirl, "at {}", speed.spin);
        // Started on the steady orbit, the first check windows already agree: settling
        // ends at the minimum (the stationarity test passes at the first chance).
        assert!(speed.stationary, "at {}", speed.spin);
        assert!(
            speed.settle_time <= 10.0 + 1e-9 + 10.0,
            "settled for {} s at {}",
            speed.settle_time,
            speed.spin
        );
    }
    // The down sweep's preference (whip) finds no stable whip at 0.028 either: whirl is
    // taken there (same branch), so the two directions agree inside the window.
    let down = &one[1];
    assert_eq!(down.steady_starts[1], up.steady_starts[1]);
    assert_eq!(down.speeds[1].regime, Regime::Whirl);
}

#[test]
fn steady_start_plans_a_gravity_loaded_model_and_refuses_a_ramp() {
    // Gravity without an unbalance: no circular equilibrium and no forced orbit; its
    // steady motions are free-period orbits (`autonomous_sweep.rs`), so the jobs are
    // planned (an unbalanced model starts from its synchronous orbits,
    // `periodic_start.rs`).
    let loaded = |point: &rub_sweep::GridPoint| {
        let mut case = cheap_builder(point)?;
        case.gravity = [0.0, -1e-3];
        Ok(case)
    };
    let jobs = MapPlan::new(vec![], steady_settings())
        .unwrap()
        .jobs(&loaded)
        .unwrap();
    assert!(rub_sweep::autonomous::applies(&jobs[0].case));
    let mut ramp = steady_settings();
    ramp.mode = rub_sweep::SweepMode::Ramp {
        ramp_rate: 1e-4,
        initial_settle: ramp.first_settle(),
    };
    let error = MapPlan::new(vec![], ramp).unwrap_err();
    assert!(error.to_string().contains("stepped"), "{error}");
}
