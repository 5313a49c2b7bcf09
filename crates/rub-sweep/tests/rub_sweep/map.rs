//! The parallel map runner: results independent of the thread count (bit for bit), a
//! failing sweep recorded while the others complete, resume equal to an uninterrupted
//! run, shards whose union is the unsharded map, and the sink seeing every sweep once.
//! Uses the cheap black-case-a builder (coarse friction regularisation, short windows):
//! these tests pin the machinery, not the physics.

use crate::common;

use std::collections::BTreeSet;

use common::*;
use rub_dynamics::Regime;
use rub_sweep::{
    jump_report, run_map, shard, Direction, MapPlan, NullSink, ParameterAxis, SweepJob,
    SweepResult, SweepSink,
};

/// Bit-for-bit equality through `Debug` (shortest round-trip floats; NaN-safe).
fn fingerprint(results: &[SweepResult]) -> String {
    format!("{results:?}")
}

fn plan(axes: Vec<ParameterAxis>) -> MapPlan {
    MapPlan::new(
        axes,
        cheap_settings(vec![0.024, 0.028, 0.032], vec![0.032, 0.028, 0.024]),
    )
    .unwrap()
}

fn friction_jobs() -> Vec<SweepJob> {
    plan(vec![ParameterAxis {
        name: "mu".into(),
        values: vec![0.3, 0.25],
    }])
    .jobs(&cheap_builder)
    .unwrap()
}

#[derive(Default)]
struct RecordingSink {
    done: Vec<usize>,
    speeds: Vec<(usize, usize)>,
}

impl SweepSink for RecordingSink {
    fn on_sweep_done(&mut self, result: &SweepResult) {
        self.done.push(result.job_id);
    }
    fn on_speed_done(&mut self, job_id: usize, speed_idx: usize, _spin: f64) {
        self.speeds.push((job_id, speed_idx));
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count_and_resume_and_shards_agree() {
    let jobs = friction_jobs();
    assert_eq!(
        jobs.iter().map(|job| job.job_id).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    assert_eq!(jobs[1].direction, Direction::Down);
    assert_eq!(jobs[2].point.value("mu"), Some(0.25));
    let mut sink = RecordingSink::default();
    let one = run_map(&jobs, 1, &BTreeSet::new(), &mut sink).unwrap();
    let two = run_map(&jobs, 2, &BTreeSet::new(), &mut NullSink).unwrap();
    assert_eq!(fingerprint(&one), fingerprint(&two));
    assert_eq!(
        one.iter().map(|r| r.job_id).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    assert!(one.iter().all(SweepResult::is_complete));
    // The sink saw every sweep once and every speed once.
    let mut done = sink.done.clone();
    done.sort_unstable();
    assert_eq!(done, [0, 1, 2, 3]);
    assert_eq!(sink.speeds.len(), 12);

    // Resume: jobs 0 and 2 were already complete; exactly 1 and 3 run, identically.
    let completed: BTreeSet<usize> = [0, 2].into_iter().collect();
    let mut resumed_sink = RecordingSink::default();
    let resumed = run_map(&jobs, 2, &completed, &mut resumed_sink).unwrap();
    assert_eq!(resumed.iter().map(|r| r.job_id).collect::<Vec<_>>(), [1, 3]);
    let mut resumed_done = resumed_sink.done.clone();
    resumed_done.sort_unstable();
    assert_eq!(resumed_done, [1, 3]);
    assert_eq!(
        fingerprint(&resumed),
        fingerprint(&[one[1].clone(), one[3].clone()])
    );

    // Shards 0/2 and 1/2: disjoint, their union is the whole map with the same numbers.
    let first = shard(jobs.clone(), 0, 2).unwrap();
    let second = shard(jobs.clone(), 1, 2).unwrap();
    assert_eq!(
        first.iter().map(|job| job.job_id).collect::<Vec<_>>(),
        [0, 2]
    );
    assert_eq!(
        second.iter().map(|job| job.job_id).collect::<Vec<_>>(),
        [1, 3]
    );
    let mut merged = run_map(&first, 1, &BTreeSet::new(), &mut NullSink).unwrap();
    merged.extend(run_map(&second, 2, &BTreeSet::new(), &mut NullSink).unwrap());
    merged.sort_by_key(|r| r.job_id);
    assert_eq!(fingerprint(&merged), fingerprint(&one));

    // The numbers are physical: rolling at 0.024 and 0.028, whip at 0.032 (μ = 0.3).
    let regimes: Vec<Regime> = one[0].speeds.iter().map(|s| s.regime).collect();
    assert_eq!(regimes[0], Regime::Whirl, "{:?}", one[0].regimes());
    assert!(
        matches!(regimes[2], Regime::Whip | Regime::ModulatedWhip),
        "{:?}",
        one[0].regimes()
    );
    assert_eq!(one[0].speeds[0].spectrum.len(), 32);
}

#[test]
fn a_failing_sweep_is_recorded_and_the_map_continues() {
    // Axis "max_steps": the second grid point has a budget of 200 steps per window.
    let jobs = plan(vec![ParameterAxis {
        name: "max_steps".into(),
        values: vec![2e7, 200.0],
    }])
    .jobs(&cheap_builder)
    .unwrap();
    let mut sink = RecordingSink::default();
    let results = run_map(&jobs, 2, &BTreeSet::new(), &mut sink).unwrap();
    assert_eq!(results.len(), 4);
    assert!(results[0].is_complete() && results[1].is_complete());
    for failed in &results[2..] {
        let failure = failed.failure.as_ref().expect("budget of 200 steps fails");
        assert_eq!(failure.speed_idx, 0);
        assert_eq!(failed.speeds.len(), 0);
        assert!(
            failure.message.contains("step budget of 200 exhausted"),
            "{}",
            failure.message
        );
    }
    let mut done = sink.done;
    done.sort_unstable();
    assert_eq!(done, [0, 1, 2, 3]);
}

#[test]
fn jumps_are_none_without_whirl_and_zero_hysteresis_is_reported() {
    let jobs = friction_jobs();
    let results = run_map(&jobs[..2], 2, &BTreeSet::new(), &mut NullSink).unwrap();
    let (up, down) = (&results[0], &results[1]);
    let report = jump_report(0, Some(up), Some(down));
    let jump_up = report.jump_up.expect("up sweep leaves whirl");
    let jump_down = report.jump_down.expect("down sweep re-enters whirl");
    assert!(matches!(
        jump_up.non_whirl_regime,
        Regime::Whip | Regime::ModulatedWhip
    ));
    assert_eq!(
        jump_up.midpoint,
        0.5 * (jump_up.whirl_spin + jump_up.non_whirl_spin)
    );
    assert_eq!(
        report.hysteresis,
        Some(jump_up.midpoint - jump_down.midpoint)
    );
    // Relabel every speed as whip: no whirl seen, no jumps, no hysteresis.
    let mut whip_up = up.clone();
    let mut whip_down = down.clone();
    for speed in whip_up.speeds.iter_mut().chain(whip_down.speeds.iter_mut()) {
        speed.regime = Regime::Whip;
    }
    let none = jump_report(0, Some(&whip_up), Some(&whip_down));
    assert_eq!(none.jump_up, None);
    assert_eq!(none.jump_down, None);
    assert_eq!(none.hysteresis, None);
    assert_eq!(none.up.unwrap().whirl_spin_range, None);
}
