//! Set-ups shared by the integration tests of `rub-analytic`.

use rub_analytic::{whirl_scan, RubModel, WhirlOutcome, WhirlRequest};

/// The whirl scan of a single-contact `model` at its contact's phase 0 over
/// `W ∈ [min, max]` (rad/s) on `points` points.
pub fn single_scan(
    model: &RubModel,
    (min, max): (f64, f64),
    points: usize,
) -> rub_analytic::Result<WhirlOutcome> {
    whirl_scan(
        model,
        &WhirlRequest {
            min_backward_precession: min,
            max_backward_precession: max,
            points,
            phases: vec![0.0],
        },
    )
}
