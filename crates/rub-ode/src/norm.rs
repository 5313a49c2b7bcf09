//! The error norms of the step-size control: the tolerances of a norm ([`Tolerances`]),
//! each component's absolute tolerance in its own units ([`absolute_tolerances`]), the
//! weighted RMS of the implicit methods' Newton and error tests ([`weighted_rms`]) and the
//! scaled RMS of the embedded estimates ([`error_norm`]).

use crate::traits::OdeSystem;

/// The tolerances of an error norm: one relative tolerance and one absolute tolerance per
/// state component (`atol · scale_i`, [`OdeSystem::tolerance_scales`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tolerances<'a> {
    /// Relative tolerance (dimensionless).
    pub relative: f64,
    /// Absolute tolerance of each component, in its units.
    pub absolute: &'a [f64],
}

impl Tolerances<'_> {
    /// `atol_i + rtol·magnitude`: the scale component `index` is held to when its size is
    /// `magnitude` (`|y_i|`, or `max(|y_i|, |ŷ_i|)` across a step). The one form of every
    /// method's error and Newton weights.
    pub(crate) fn scale(&self, index: usize, magnitude: f64) -> f64 {
        self.absolute[index] + self.relative * magnitude
    }
}

/// The absolute tolerance of each state component: `atol · scale_i` with the system's
/// [`OdeSystem::tolerance_scales`] at `(t, y)`; a scale that is not finite and positive
/// counts as 1.
pub fn absolute_tolerances<S: OdeSystem>(
    system: &S,
    time: f64,
    state: &[f64],
    absolute_tolerance: f64,
) -> Vec<f64> {
    let mut scales = vec![1.0; state.len()];
    system.tolerance_scales(time, state, &mut scales);
    scales
        .iter()
        .map(|scale| {
            let scale = if scale.is_finite() && *scale > 0.0 {
                *scale
            } else {
                1.0
            };
            absolute_tolerance * scale
        })
        .collect()
}

/// `sqrt(mean((v_i w_i)²))`: the RMS of `values` weighted by `weight` (inverse scales),
/// shared by the implicit steppers' Newton and error tests.
pub(crate) fn weighted_rms(values: &[f64], weight: &[f64]) -> f64 {
    let sum: f64 = values
        .iter()
        .zip(weight)
        .map(|(value, weight)| (value * weight).powi(2))
        .sum();
    (sum / values.len().max(1) as f64).sqrt()
}

/// Scaled RMS norm `sqrt(mean((e_i / (atol_i + rtol·max(|y_i|, |ŷ_i|)))²))`.
pub(crate) fn error_norm(
    error: &[f64],
    state: &[f64],
    new_state: &[f64],
    tolerances: Tolerances<'_>,
) -> f64 {
    let mut sum = 0.0;
    for idx in 0..error.len() {
        let scale = tolerances.scale(idx, state[idx].abs().max(new_state[idx].abs()));
        let ratio = error[idx] / scale;
        sum += ratio * ratio;
    }
    (sum / error.len().max(1) as f64).sqrt()
}
