//! `[sweep] mode = "transient"` with `[spin] mode = "free"`: the run-up and coast-down of
//! `rubsim sweep` (physics.md §6), in which the speed moves because the torque does. The
//! run-up starts on `[simulate]`'s initial state at `spin_min` with the `[spin]` drive
//! acting; the coast-down starts at `spin_max` with the drive removed at `t = 0`. Each
//! transient runs for its own duration and is labelled in windows of
//! `[spin] track_window_s`. The keys of a stepped or ramped sweep are refused here, with
//! their key path.

use crate::error::ConfigError;
use crate::rules::{invalid, positive, structural};
use crate::schema::{keys_given, SpinFile, SweepFile};
use crate::Case;

type Result<T> = std::result::Result<T, ConfigError>;

/// One transient: where it starts and how long it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transient {
    /// Spin at `t = 0` (rad/s).
    pub start_spin: f64,
    /// Simulated time (s).
    pub duration: f64,
}

/// Validated transient sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientConfig {
    /// The run-up (`directions` "up" or "up-down"): from `spin_min`, drive on.
    pub run_up: Option<Transient>,
    /// The coast-down (`directions` "down" or "up-down"): from `spin_max`, drive off.
    pub coast_down: Option<Transient>,
    /// `[sweep] spin_min` (rad/s): the run-up's start, the low end of the analytic scan.
    pub spin_min: f64,
    /// `[sweep] spin_max` (rad/s): the coast-down's start, the high end of the scan.
    pub spin_max: f64,
    /// Window of the regime track (s), `[spin] track_window_s`.
    pub window: f64,
}

/// Keys of `[sweep]` that only a stepped or ramped sweep reads, with whether each is set.
fn stepped_keys(file: &SweepFile) -> [(&'static str, bool); 15] {
    keys_given!(file;
        spin_steps,
        up_start_rad_per_s,
        ramp_rate_rad_per_s2,
        settle_min_s,
        settle_max_s,
        check_window_s,
        stationarity_tolerance,
        record_window_s,
        start,
        start_phases_deg,
        rest_perturbation_m,
        start_imperfection_rad,
        spectrum_bins,
        spectrum_max_rad_per_s,
        grid,
    )
}

/// Whether `[sweep]` asks for a transient sweep.
pub fn is_transient(file: &SweepFile) -> bool {
    file.mode.as_deref() == Some("transient")
}

/// Refuses the transient-only keys of `[sweep]` in a stepped or ramped sweep.
pub fn refuse_transient_keys(file: &SweepFile) -> Result<()> {
    for (key, set) in keys_given!(file; run_up_duration_s, coast_down_duration_s) {
        if set {
            return Err(structural(
                &format!("sweep.{key}"),
                "belongs to mode = \"transient\" (a free-spin run-up or coast-down)",
            ));
        }
    }
    Ok(())
}

/// Validates a transient `[sweep]` of `case` (whose `[spin]` is `spin_file`).
pub fn transient_config(
    case: &Case,
    file: &SweepFile,
    spin_file: Option<&SpinFile>,
) -> Result<TransientConfig> {
    let Some(options) = &case.spin else {
        return Err(invalid(
            "sweep.mode",
            "\"transient\"",
            "needs [spin] mode = \"free\": the speed of a run-up or coast-down is a state moved by the drive torque (a prescribed ramp is mode = \"ramp\")",
        ));
    };
    if let Some((key, _)) = stepped_keys(file).iter().find(|(_, set)| *set) {
        return Err(structural(
            &format!("sweep.{key}"),
            "belongs to mode = \"stepped\" or \"ramp\"; a transient sweep runs one run-up and one coast-down (docs/config.md)",
        ));
    }
    if file.steady_prediction == Some(true) {
        return Err(invalid(
            "sweep.steady_prediction",
            "true",
            "a transient sweep traces no steady branches (run rubsim branches on the same model)",
        ));
    }
    if spin_file.and_then(|f| f.drive_end_time_s).is_some() {
        return Err(structural(
            "spin.drive_end_time_s",
            "a transient sweep removes the drive itself (at t = 0 for the coast-down); drop the key",
        ));
    }
    if case.simulate.is_none() {
        return Err(structural(
            "simulate",
            "a transient sweep needs [simulate] (integrator, tolerances, initial_state)",
        ));
    }
    let (spin_min, spin_max) = crate::sweep::speed_range(file)?;
    let (up, down) = crate::sweep::directions(file)?;
    if up && options.drive == rub_dynamics::DriveTorque::None {
        return Err(invalid(
            "spin.drive",
            "\"none\"",
            "a run-up (sweep.directions = \"up\" or \"up-down\") needs a drive torque; with no drive set directions = \"down\" (a coast-down)",
        ));
    }
    let window = crate::spin::track_window(spin_file)?.ok_or_else(|| {
        structural(
            "spin.track_window_s",
            "a transient sweep labels its regimes in windows of this length (s); give it",
        )
    })?;
    let transient = |run: bool, key: &str, value: Option<f64>, start_spin: f64| -> Result<_> {
        let path = format!("sweep.{key}");
        if !run {
            return match value {
                Some(_) => Err(structural(
                    &path,
                    format!(
                        "sweep.directions = \"{}\" does not run this transient",
                        file.directions.as_deref().unwrap_or("up-down")
                    ),
                )),
                None => Ok(None),
            };
        }
        let duration = positive(
            &path,
            value.ok_or_else(|| structural(&path, "give the transient's duration (s)"))?,
        )?;
        if duration < 2.0 * window {
            return Err(invalid(
                &path,
                duration,
                &format!(
                    "must be at least two track windows (2 × spin.track_window_s = {} s) to see a change of state",
                    2.0 * window
                ),
            ));
        }
        Ok(Some(Transient {
            start_spin,
            duration,
        }))
    };
    Ok(TransientConfig {
        run_up: transient(up, "run_up_duration_s", file.run_up_duration_s, spin_min)?,
        coast_down: transient(
            down,
            "coast_down_duration_s",
            file.coast_down_duration_s,
            spin_max,
        )?,
        spin_min,
        spin_max,
        window,
    })
}
