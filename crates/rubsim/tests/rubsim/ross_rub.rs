//! The unbalance-driven partial rub of the imported ROSS rotor
//! (`configs/ross-unbalance-rub.toml`, docs/analytic.md, "Unbalance-driven partial rub of
//! a ROSS rotor"): its stepped sweep up and down against the jumps its synchronous
//! periodic orbits predict, the case file run as it is.
//!
//! "Within one speed step": the sweep's jump (the largest step of the settled mean `|d|`
//! of its direction) is known to lie between the two speeds of that step, so a prediction
//! within one step of their midpoint is as close as the sweep can tell. For every predicted
//! jump the change of `|d|` its orbits predict and the sweep's step across it are printed.

use std::collections::BTreeSet;
use std::path::Path;

use rub_steady::PeriodicOrbit;
use rub_sweep::periodic::PeriodicTrace;
use rub_sweep::{Direction, MapPlan, NullSink, SweepResult};

/// `|d(0)|` (m), the contact distance at the orbit's start, of `orbit`.
fn distance(trace: &PeriodicTrace, orbit: &PeriodicOrbit) -> f64 {
    let n = trace.model.n_coordinates();
    let [x, y] = trace.model.contact_displacement(0, &orbit.state[..n]);
    x.hypot(y)
}

/// The orbit of `run` nearest `spin`.
fn nearest_orbit(run: &[PeriodicOrbit], spin: f64) -> &PeriodicOrbit {
    run.iter()
        .min_by(|a, b| (a.spin - spin).abs().total_cmp(&(b.spin - spin).abs()))
        .expect("a stable segment has a point")
}

/// The largest relative change of `|d(0)|` between the stable orbit a jump leaves (the
/// end `stable_until` of its segment) and the stable orbits of the other segments that
/// reach `spin`: how large a jump the orbits predict. `None` when no other stable segment
/// reaches it (the jump lands on a motion not traced).
fn predicted_change(trace: &PeriodicTrace, spin: f64, stable_until: f64) -> Option<f64> {
    let mut leaving = None;
    let mut others = Vec::new();
    for branch in &trace.branches {
        for segment in &branch.segments {
            let run = &branch.points[segment.points.0..=segment.points.1];
            let (lo, hi) = (
                segment.spins.0.min(segment.spins.1),
                segment.spins.0.max(segment.spins.1),
            );
            let end = nearest_orbit(run, stable_until);
            if (end.spin - stable_until).abs() < 1e-12 {
                leaving = Some(distance(trace, end));
            } else if (lo..=hi).contains(&spin) {
                others.push(distance(trace, nearest_orbit(run, spin)));
            }
        }
    }
    let leaving = leaving?;
    others
        .into_iter()
        .map(|d| (d - leaving).abs() / d.max(leaving))
        .reduce(f64::min)
}

#[test]
#[ignore = "study: scripts/ross-rub-check.sh runs it (a 23-speed sweep each way and two branches of synchronous orbits of a 6-coordinate ROSS model, about 160 s on 2 idle cores)"]
fn ross_rotor_predicted_jumps_lie_within_one_speed_step_of_its_stepped_sweep() {
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/ross-unbalance-rub.toml"),
    )
    .unwrap();
    let case = rub_config::sweep::case_at(&source, &[], &[]).unwrap();
    let config = case.sweep.clone().unwrap();
    let sweep_case = rub_config::sweep::sweep_case(&case, config.slip_reference_spin).unwrap();
    assert!(rub_sweep::periodic::applies(&sweep_case));
    // The orbits traced once here (the sweep jobs' own prediction switched off: the same
    // trace, by `rub_sweep::periodic::trace` on the same case and range).
    let mut settings = config.settings.clone();
    let range = rub_sweep::steady::sweep_spin_range(&settings);
    let trace = rub_sweep::periodic::trace(&sweep_case, range).unwrap();
    let prediction = rub_sweep::periodic::prediction(&trace, &settings);
    for (index, branch) in trace.branches.iter().enumerate() {
        let spins = branch.points.iter().map(|p| p.spin);
        println!(
            "branch {index}: {} orbits over {:.3}–{:.3} rad/s, {} stable segments, stop {:?}",
            branch.points.len(),
            spins.clone().fold(f64::INFINITY, f64::min),
            spins.fold(f64::NEG_INFINITY, f64::max),
            branch.segments.len(),
            branch.stop
        );
        for segment in &branch.segments {
            println!(
                "  stable {:.4}–{:.4} rad/s, ends {} / {}",
                segment.spins.0,
                segment.spins.1,
                segment.ends.0.name(),
                segment.ends.1.name()
            );
        }
    }
    settings.analytic.steady_prediction = false;
    let built = sweep_case.clone();
    let builder = move |_: &rub_sweep::GridPoint| Ok(built.clone());
    let jobs = MapPlan::new(vec![], settings)
        .unwrap()
        .jobs(&builder)
        .unwrap();
    let results = rub_sweep::run_map(&jobs, 2, &BTreeSet::new(), &mut NullSink).unwrap();
    let step = (range.1 - range.0) / (config.settings.up_speeds.len() - 1) as f64;
    let sweep = |direction: Direction| -> &SweepResult {
        results
            .iter()
            .find(|r| r.direction == direction)
            .expect("both directions")
    };
    for (direction, predicted) in [
        (Direction::Up, &prediction.jump_up),
        (Direction::Down, &prediction.jump_down),
    ] {
        let result = sweep(direction);
        assert!(result.is_complete(), "{direction:?}: {:?}", result.failure);
        let spins: Vec<f64> = result.speeds.iter().map(|s| s.spin).collect();
        let amplitudes: Vec<f64> = result
            .speeds
            .iter()
            .map(|s| s.contacts[0].displacement.mean)
            .collect();
        let simulated =
            rub_sweep::largest_amplitude_step(&spins, std::slice::from_ref(&amplitudes)).unwrap();
        let listed: Vec<(f64, String)> =
            predicted.iter().map(|j| (j.spin, j.kind.name())).collect();
        println!(
            "{direction:?}: simulated jump {} -> {} rad/s ({:+.1} % of |d|), predicted {listed:?}",
            simulated.from_spin,
            simulated.to_spin,
            100.0 * simulated.relative_change
        );
        // The case is built to show a clear jump each way (into and out of the rub).
        assert!(
            simulated.relative_change.abs() > 0.3,
            "{direction:?}: no clear jump: {simulated:?}"
        );
        let nearest = predicted
            .iter()
            .map(|j| j.spin)
            .min_by(|a, b| {
                (a - simulated.midpoint)
                    .abs()
                    .total_cmp(&(b - simulated.midpoint).abs())
            })
            .unwrap_or(f64::NAN);
        assert!(
            (nearest - simulated.midpoint).abs() <= step,
            "{direction:?}: nearest prediction {nearest} vs simulated {} (step {step})",
            simulated.midpoint
        );
        // Printed for every predicted jump, not asserted: the change of |d(0)| between the
        // stable orbit it leaves and another stable orbit at its spin, and the sweep's
        // largest relative step of |d| over the step across it and the next. The fold pair
        // at 201.08–201.09 rad/s bounds a stable segment 0.01 rad/s wide, which 5 rad/s
        // steps cannot resolve (docs/analytic.md, "Unbalance-driven partial rub of a ROSS
        // rotor").
        for jump in predicted {
            let change = predicted_change(&trace, jump.spin, jump.stable_until);
            let across = spins
                .windows(2)
                .position(|w| (w[0].min(w[1])..=w[0].max(w[1])).contains(&jump.spin));
            let seen = across.map(|i| {
                (i..(i + 2).min(spins.len() - 1))
                    .map(|k| {
                        (amplitudes[k + 1] - amplitudes[k]).abs()
                            / amplitudes[k + 1].max(amplitudes[k])
                    })
                    .fold(0.0_f64, f64::max)
            });
            println!(
                "  {} at {:.4} rad/s: orbits' |d(0)| change {change:?}, sweep's |d| step {seen:?}",
                jump.kind.name(),
                jump.spin
            );
        }
    }
}
