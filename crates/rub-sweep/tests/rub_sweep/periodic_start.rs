//! Sweeps of an unbalanced model on its synchronous periodic orbits (`rub_sweep::periodic`):
//! black-case-a with an unbalance below contact is a linear Jeffcott rotor whose forced
//! orbit is the circle `|d| = meΩ²/|k − mΩ² + icΩ|` (the stator is not touched), so the
//! prediction has no jump, `start = "steady"` starts every speed on that orbit (settled
//! at the first check, amplitude equal to the closed form), and the jumps of a branch
//! follow its stable segments' ends.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use num_complex::Complex64;
use rub_steady::{
    FloquetStability, JumpKind, MultiplierKind, PeriodicBifurcation, PeriodicBranch, PeriodicJump,
    PeriodicOrbit, PeriodicSegment, StopReason,
};
use rub_sweep::{run_map, MapPlan, NullSink, StartState, SteadyOutcome};

/// Unbalance `m e` (kg·m) at the rotor: at Ω ≤ 0.6 the response radius is at most
/// 0.1·0.36/0.64 = 0.056, far inside the clearance C = 1.
const MASS_ECCENTRICITY: f64 = 0.1;

#[test]
fn steady_start_of_an_unbalanced_rotor_is_its_forced_orbit() {
    let unbalanced = |point: &rub_sweep::GridPoint| {
        let mut case = cheap_builder(point)?;
        case.unbalances.push(rub_dynamics::Unbalance {
            station: 0.0,
            mass_eccentricity: MASS_ECCENTRICITY,
            phase: 0.0,
        });
        Ok(case)
    };
    let speeds = vec![0.4, 0.5, 0.6];
    let mut settings = cheap_settings(speeds.clone(), vec![]);
    settings.start = StartState::Steady { phases: vec![] };
    let jobs = MapPlan::new(vec![], settings)
        .unwrap()
        .jobs(&unbalanced)
        .unwrap();
    let results = run_map(&jobs, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    let up = &results[0];
    assert!(up.is_complete(), "{:?}", up.failure);
    let SteadyOutcome::Predicted(prediction) = &up.steady else {
        panic!("no prediction: {:?}", up.steady);
    };
    assert_eq!(prediction.method, rub_sweep::periodic::METHOD);
    // A linear, damped rotor: every multiplier inside the unit circle, no jump.
    assert!(prediction.jump_up.is_empty() && prediction.jump_down.is_empty());
    assert_eq!(up.steady_starts, vec![Some(0); speeds.len()]);
    let (m, k, c) = (CASE.rotor_mass, CASE.rotor_stiffness, CASE.rotor_damping);
    for speed in &up.speeds {
        let spin = speed.spin;
        let exact =
            MASS_ECCENTRICITY * spin * spin / Complex64::new(k - m * spin * spin, c * spin).norm();
        // Started on the orbit, the first two check windows agree: settled at the minimum.
        assert!(speed.stationary, "at {spin}");
        assert!(
            speed.settle_time <= 20.0 + 1e-9,
            "settled for {} s at {spin}",
            speed.settle_time
        );
        // The record window's |d| against the closed form: the integrator's relative
        // tolerance is 1e-6 and the shooting orbit's closure below 1e-9 (N = 2000 steps of
        // an order-4 method), so 1e-5 leaves a factor 10 for the accumulated error.
        // On the circle |d| is constant: its smallest, mean and largest value over the
        // record window all equal the closed form.
        let d = &speed.contacts[0].displacement;
        for value in [d.min, d.mean, d.max] {
            assert!(
                (value / exact - 1.0).abs() < 1e-5,
                "at {spin}: |d| {value} against {exact}"
            );
        }
    }
}

fn orbit(spin: f64, stable: bool) -> PeriodicOrbit {
    let modulus = if stable { 0.5 } else { 1.5 };
    let multiplier = Complex64::new(modulus, 0.0);
    PeriodicOrbit {
        spin,
        period: 2.0 * std::f64::consts::PI / spin,
        state: vec![spin],
        closure: 0.0,
        stability: FloquetStability {
            multipliers: vec![multiplier],
            trivial_distance: None,
            unstable_count: usize::from(!stable),
            least_stable: multiplier,
            least_stable_kind: MultiplierKind::Fold,
            least_stable_exponent: multiplier.ln() * (spin / (2.0 * std::f64::consts::PI)),
            mode_shape: vec![],
        },
    }
}

#[test]
fn predicted_jumps_are_the_stable_segments_ends() {
    // An S-curve traced up: stable 1.0–2.0, fold at 2.05, unstable back to a fold at
    // 1.45, stable again 1.5–3.0 where a Neimark–Sacker crossing at 2.55 ends it... and
    // the range ends at 3.0 on the last stable run (no prediction there).
    let spins = [1.0, 1.5, 2.0, 1.8, 1.5, 1.6, 2.0, 2.5, 2.6, 3.0];
    let stable = [
        true, true, true, false, false, true, true, true, false, true,
    ];
    let points: Vec<PeriodicOrbit> = spins
        .iter()
        .zip(stable)
        .map(|(s, t)| orbit(*s, t))
        .collect();
    let bifurcation = |kind, spin, after_point| PeriodicBifurcation {
        kind,
        spin,
        period: 1.0,
        angle: 0.0,
        after_point,
        located: true,
    };
    let branch = PeriodicBranch {
        points,
        bifurcations: vec![
            bifurcation(MultiplierKind::Fold, 2.05, 2),
            bifurcation(MultiplierKind::Fold, 1.45, 4),
            bifurcation(MultiplierKind::NeimarkSacker, 2.55, 7),
            bifurcation(MultiplierKind::NeimarkSacker, 2.8, 8),
        ],
        segments: vec![
            PeriodicSegment {
                points: (0, 2),
                spins: (1.0, 2.0),
                ends: (PeriodicJump::None, PeriodicJump::Fold),
            },
            PeriodicSegment {
                points: (5, 7),
                spins: (1.6, 2.5),
                ends: (PeriodicJump::Fold, PeriodicJump::NeimarkSacker),
            },
            PeriodicSegment {
                points: (9, 9),
                spins: (3.0, 3.0),
                ends: (PeriodicJump::NeimarkSacker, PeriodicJump::None),
            },
        ],
        stop: StopReason::ParameterRange,
        failure: None,
    };
    let (up, down, coexistence) = rub_sweep::periodic::jumps(std::slice::from_ref(&branch));
    let listed = |jumps: &[rub_steady::PredictedJump]| -> Vec<(f64, JumpKind, f64)> {
        jumps
            .iter()
            .map(|j| (j.spin, j.kind, j.stable_until))
            .collect()
    };
    assert_eq!(
        listed(&up),
        vec![
            (2.05, JumpKind::Fold, 2.0),
            (2.55, JumpKind::NeimarkSacker, 2.5)
        ]
    );
    assert_eq!(
        listed(&down),
        vec![
            (1.45, JumpKind::Fold, 1.6),
            (2.8, JumpKind::NeimarkSacker, 3.0)
        ]
    );
    // The lower run (1.0–2.0) and the upper one (1.6–2.5) overlap over 1.6–2.0.
    assert_eq!(coexistence, vec![(1.6, 2.0)]);
}

#[test]
fn a_stable_segment_traced_from_both_seeds_is_one_prediction() {
    // Branch 0, traced up from the lowest speed: stable 1.0–2.0 up to a fold at 2.05, the
    // branch then ends short (a failed step at 2.4 on the unstable side). Branch 1, traced
    // down from the highest speed 4.0: stable 4.0–3.0 down to a fold at 2.95 (a falling
    // jump, a hardening rub's lower branch), unstable to a fold at 2.05 and back down the
    // stable run 2.0–1.0 that branch 0 holds, ending at the range's low end.
    let branch = |spins: &[f64], stable: &[bool], bifurcations, segments| PeriodicBranch {
        points: spins
            .iter()
            .zip(stable)
            .map(|(s, t)| orbit(*s, *t))
            .collect(),
        bifurcations,
        segments,
        stop: StopReason::ParameterRange,
        failure: None,
    };
    let bifurcation = |spin, after_point| PeriodicBifurcation {
        kind: MultiplierKind::Fold,
        spin,
        period: 1.0,
        angle: 0.0,
        after_point,
        located: true,
    };
    let rising = branch(
        &[1.0, 1.5, 2.0, 2.2, 2.4],
        &[true, true, true, false, false],
        vec![bifurcation(2.05, 2)],
        vec![PeriodicSegment {
            points: (0, 2),
            spins: (1.0, 2.0),
            ends: (PeriodicJump::None, PeriodicJump::Fold),
        }],
    );
    let falling = branch(
        &[4.0, 3.5, 3.0, 2.5, 2.2, 2.0, 1.5, 1.0],
        &[true, true, true, false, false, true, true, true],
        vec![bifurcation(2.95, 2), bifurcation(2.05, 4)],
        vec![
            PeriodicSegment {
                points: (0, 2),
                spins: (4.0, 3.0),
                ends: (PeriodicJump::None, PeriodicJump::Fold),
            },
            PeriodicSegment {
                points: (5, 7),
                spins: (2.0, 1.0),
                ends: (PeriodicJump::Fold, PeriodicJump::None),
            },
        ],
    );
    let (up, down, coexistence) = rub_sweep::periodic::jumps(&[rising, falling]);
    let listed = |jumps: &[rub_steady::PredictedJump]| -> Vec<(f64, usize)> {
        jumps.iter().map(|j| (j.spin, j.branch)).collect()
    };
    // The rising fold at 2.05 once (from branch 0, listed first); the falling fold at 2.95
    // from branch 1.
    assert_eq!(listed(&up), vec![(2.05, 0)]);
    assert_eq!(listed(&down), vec![(2.95, 1)]);
    // The two distinct stable runs (1.0–2.0 and 3.0–4.0) do not overlap; the run traced
    // twice is not a coexistence with itself.
    assert!(coexistence.is_empty(), "{coexistence:?}");
}
