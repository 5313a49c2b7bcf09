//! Speed-up and speed-down sweeps of the rub simulator (physics.md §4): plans over a
//! parameter grid, stepped or ramped spin with continuation from speed to speed,
//! settling to stationarity, per-speed classification through `rub_dynamics::analyse`,
//! jump-up/jump-down and hysteresis, the rigid-contact analytic prediction from
//! `rub_analytic` alongside, and a parallel, resumable, shardable map runner.
//!
//! The CLI's path: build [`SweepSettings`] and [`ParameterAxis`]es into a [`MapPlan`],
//! expand it with a [`CaseBuilder`] into [`SweepJob`]s ([`MapPlan::jobs`]), optionally
//! keep one [`shard`], then [`run_map`] with a [`SweepSink`] that persists each
//! [`SweepResult`] as it arrives; finally [`jump_reports`] on the collected results.
//!
//! Units are SI (m, N, s, rad, rad/s). This crate prints nothing and writes no files.

pub mod analytic;
pub mod autonomous;
pub mod branch_check;
pub mod departure;
pub mod error;
pub mod jumps;
pub mod map;
pub mod periodic;
pub mod plan;
pub mod run;
pub mod steady;

pub use analytic::{
    analytic_comparison, common_linear_stiffness, AnalyticComparison, AnalyticOutcome,
    AnalyticWhirlCase, CompliantComparison,
};
pub use branch_check::{check_speed, check_state, check_window, BranchCheck, DEPARTURE_DISTANCE};
pub use departure::{departure_jump, departures, Departure};
pub use error::{Result, SweepError};
pub use jumps::{
    crossings, jump_report, jump_report_from_crossings, jump_reports, largest_amplitude_step,
    whirl_crossings, AmplitudeStep, JumpLocation, JumpReport, WhirlCrossings,
};
pub use map::{run_map, run_map_until, NullSink, SweepSink};
pub use plan::{
    in_shard, shard, AnalyticSettings, CaseBuilder, Direction, GridPoint, MapPlan, ParameterAxis,
    SettleSettings, SpectrumSettings, StartState, SweepCase, SweepJob, SweepMode, SweepSettings,
    MAX_AXES, MAX_GRID_POINTS, MAX_SPECTRUM_BINS, MAX_SPEEDS,
};
pub use run::{
    add_stats, initial_state, run_sweep, run_sweep_with_progress, system_regime, SpeedResult,
    SweepFailure, SweepResult,
};
pub use steady::{steady_scope, SpeedStart, SteadyOutcome, SteadyPrediction};
