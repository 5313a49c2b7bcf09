//! Every bad grid and bad sweep setting gets an error naming the offending value.

use crate::common;

use common::*;
use rub_sweep::{
    in_shard, run_map, shard, MapPlan, NullSink, ParameterAxis, SettleSettings, SweepError,
    SweepMode,
};

fn settings() -> rub_sweep::SweepSettings {
    cheap_settings(vec![0.024, 0.028], vec![0.028, 0.024])
}

fn plan_error(axes: Vec<ParameterAxis>, settings: rub_sweep::SweepSettings) -> SweepError {
    MapPlan::new(axes, settings).unwrap_err()
}

fn axis(name: &str, values: Vec<f64>) -> ParameterAxis {
    ParameterAxis {
        name: name.into(),
        values,
    }
}

#[test]
fn bad_grids_are_refused_with_the_axis_named() {
    let error = plan_error(
        vec![axis("mu", vec![0.3]), axis("clearance", vec![])],
        settings(),
    );
    assert_eq!(
        error,
        SweepError::EmptyAxis {
            index: 1,
            name: "clearance".into()
        }
    );
    assert_eq!(
        error.to_string(),
        "parameter axis 1 (\"clearance\") has no values"
    );
    let error = plan_error(vec![axis("mu", vec![0.3, f64::NAN])], settings());
    assert_eq!(error.to_string(), "axis \"mu\"[1] = NaN: must be finite");
    let error = plan_error(
        vec![axis("mu", vec![0.3]), axis("mu", vec![0.2])],
        settings(),
    );
    assert!(
        matches!(error, SweepError::AxisName { index: 1, .. }),
        "{error}"
    );
    let error = plan_error(vec![axis("", vec![0.3])], settings());
    assert!(error.to_string().contains("must not be empty"), "{error}");
    // No axes is one grid point; a product of axes is row-major, last axis fastest.
    let plan = MapPlan::new(
        vec![axis("a", vec![1.0, 2.0]), axis("b", vec![10.0, 20.0, 30.0])],
        settings(),
    )
    .unwrap();
    assert_eq!(plan.n_grid_points(), 6);
    assert_eq!(plan.n_jobs(), 12);
    assert_eq!(plan.grid_point(4).values, [2.0, 20.0]);
    assert_eq!(MapPlan::new(vec![], settings()).unwrap().n_grid_points(), 1);
}

#[test]
fn bad_sweep_settings_are_refused_with_their_numbers() {
    let mut no_speeds = settings();
    no_speeds.up_speeds.clear();
    no_speeds.down_speeds.clear();
    assert_eq!(plan_error(vec![], no_speeds), SweepError::NoSpeeds);

    let mut unsorted = settings();
    unsorted.up_speeds = vec![0.024, 0.030, 0.028];
    assert_eq!(
        plan_error(vec![], unsorted).to_string(),
        "up_speeds[2] = 0.028 rad/s after 0.03 rad/s: up speeds must be strictly ascending"
    );
    let mut duplicate = settings();
    duplicate.down_speeds = vec![0.028, 0.028];
    assert!(matches!(
        plan_error(vec![], duplicate),
        SweepError::NotMonotonic { index: 1, value, .. } if value == 0.028
    ));
    let mut nan_speed = settings();
    nan_speed.up_speeds = vec![0.024, f64::NAN];
    assert_eq!(
        plan_error(vec![], nan_speed).to_string(),
        "up_speeds[1] = NaN: must be finite"
    );

    let settle = |min: f64, max: f64, window: f64, tolerance: f64| {
        let mut bad = settings();
        bad.mode = SweepMode::Stepped(SettleSettings {
            min_settle_time: min,
            max_settle_time: max,
            check_window: window,
            stationarity_tolerance: tolerance,
        });
        plan_error(vec![], bad)
    };
    assert_eq!(
        settle(-1.0, 30.0, 10.0, 1e-3).to_string(),
        "min_settle_time = -1: must be >= 0"
    );
    assert_eq!(
        settle(40.0, 30.0, 10.0, 1e-3),
        SweepError::SettleBounds {
            min: 40.0,
            max: 30.0
        }
    );
    assert_eq!(
        settle(40.0, 30.0, 10.0, 1e-3).to_string(),
        "min_settle_time = 40 s exceeds max_settle_time = 30 s"
    );
    assert!(settle(0.0, 30.0, 0.0, 1e-3)
        .to_string()
        .starts_with("check_window = 0"));
    assert!(settle(0.0, 30.0, 10.0, f64::NAN)
        .to_string()
        .starts_with("stationarity_tolerance = NaN"));

    let mut ramp = settings();
    ramp.mode = SweepMode::Ramp {
        ramp_rate: -1e-4,
        initial_settle: SettleSettings {
            min_settle_time: 0.0,
            max_settle_time: 10.0,
            check_window: 10.0,
            stationarity_tolerance: 1e-3,
        },
    };
    assert_eq!(
        plan_error(vec![], ramp).to_string(),
        "ramp_rate = -0.0001: must be > 0"
    );
    let mut record = settings();
    record.record_window = 0.0;
    assert!(plan_error(vec![], record)
        .to_string()
        .starts_with("record_window = 0"));
}

#[test]
fn windows_shorter_than_the_analysis_needs_and_bad_cases_are_refused() {
    let mut short = settings();
    short.record_window = 0.5;
    let plan = MapPlan::new(vec![], short).unwrap();
    let error = plan.jobs(&cheap_builder).unwrap_err();
    assert_eq!(
        error.to_string(),
        "record_window = 0.5 s holds 11 samples at sample_interval = 0.05 s; at least 16 are needed"
    );
    // A case whose contact laws do not match its contacts names the grid point.
    let plan = MapPlan::new(vec![axis("mu", vec![0.3, 0.2])], settings()).unwrap();
    let error = plan
        .jobs(&|point: &rub_sweep::GridPoint| {
            let mut case = cheap_builder(point)?;
            if point.grid_idx == 1 {
                case.contact_laws.clear();
            }
            Ok(case)
        })
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "grid point 1: contact laws (one per contact station): expected 1, got 0"
    );
    // Shards and threads.
    assert_eq!(
        in_shard(5, 2, 2).unwrap_err(),
        SweepError::Shard { index: 2, count: 2 }
    );
    assert_eq!(
        shard(vec![], 0, 0).unwrap_err().to_string(),
        "shard 0/0: need count ≥ 1 and index < count"
    );
    assert_eq!(
        run_map(&[], 0, &Default::default(), &mut NullSink).unwrap_err(),
        SweepError::Threads { threads: 0 }
    );
    let jobs = MapPlan::new(vec![], settings())
        .unwrap()
        .jobs(&cheap_builder)
        .unwrap();
    let twice = vec![jobs[0].clone(), jobs[0].clone()];
    assert_eq!(
        run_map(&twice, 1, &Default::default(), &mut NullSink).unwrap_err(),
        SweepError::DuplicateJob { job_id: 0 }
    );
}
