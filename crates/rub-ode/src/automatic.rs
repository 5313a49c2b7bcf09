//! [`Method::Automatic`]'s choice before the run: the stiffness ratio of the Jacobian's
//! spectral radius (power iteration) against the system's reference frequency; on a
//! stiff-looking start of a second-order system with a lightly damped high mode RADAU5
//! (BDF of order 3–5 is unstable on a band of steps of that mode), on another stiff-looking
//! start a BDF/DP5 trial over the first part of the span.

use num_complex::Complex64;

use crate::driver::{integrate_with, run_method, Driver, RunEnd, STIFFNESS_THRESHOLD, STIFF_STEPS};
use crate::error::{OdeError, Result};
use crate::options::{IntegratorOptions, Method, SolverKind};
use crate::recovery::Recovery;
use crate::stats::StepStats;
use crate::traits::{OdeSystem, StepSink};

/// Stiffness ratio `ρ(J)/ω_ref` at or above which [`Method::Automatic`] tries BDF against
/// DP5 on a system with a reference frequency; below it, DP5. Measured on every shipped
/// config (`scripts/method_choice.py`, docs/validation.md "Automatic method choice"): the
/// loaded rub starts have ratios 15–1.3e4, the starts without contact force 1.1–2.7, and
/// DP5 is the fastest method meeting the tolerance on the latter.
pub const AUTOMATIC_STIFFNESS_RATIO: f64 = 10.0;
/// Power-iteration steps of the spectral-radius estimate.
const POWER_ITERATIONS: usize = 96;

/// Share of the span over which a stiff-looking start is tried with BDF and DP5.
pub const AUTOMATIC_TRIAL_FRACTION: f64 = 0.05;
/// A BDF step costs about this many DP5 steps (callgrind on black-case-a: 9.5 k against
/// 5.8 k instructions, 1.6×; 1.6× in CPU time on the two-bushing rotor; less on the beam
/// models, where a DP5 step is six dense right-hand sides): BDF wins the trial when its
/// steps times this are fewer than DP5's.
pub const AUTOMATIC_BDF_STEP_WEIGHT: f64 = 2.0;

/// A mode at or above this multiple of `ω_ref` is a *high mode* of the light-damping test
/// ([`AUTOMATIC_LIGHT_DAMPING`]): far enough above the orbit that BDF's accuracy-limited
/// step on the orbit would reach its unstable band. Placed between the measured cases:
/// black-case-a's contact mode (`√(2k_c/m) = 28` rad/s, ζ ≈ 0.03) lies at 16–23 `ω_ref`,
/// where BDF's own step at rtol 1e-8 (`h·ω_ref ≈ 0.03`, 827 steps per 20 units) keeps
/// `h·ω ≈ 0.7`, at the band's lower end, and BDF runs unhindered; the flexible casing's
/// undamped modes (0.7–1.5e5 rad/s) lie at 70–300 `ω_ref` (Ω = 5–10 rad/s, R/C = 100),
/// where BDF's step is held at `0.71/ω`.
pub const AUTOMATIC_LIGHT_MODE_RATIO: f64 = 50.0;

/// Damping ratio below which a high mode (natural frequency at or above
/// [`AUTOMATIC_LIGHT_MODE_RATIO`] `· ω_ref`) of a second-order system makes
/// [`Method::Automatic`] take RADAU5 on a stiff-looking start: `cos 86.03°`, from BDF3's
/// stability angle. BDF of order `k` is A(α)-stable with α = 86.03°, 73.35°, 51.84° for
/// `k` = 3, 4, 5 (Hairer & Wanner II, §V.2); a mode `λ = ω(−ζ ± i√(1 − ζ²))` lies at the
/// angle `arccos ζ` from the negative real axis, so below this ratio every order from 3
/// to 5 is unstable on a band of steps of that mode ([`bdf5_unstable_band`]): BDF holds
/// its step below the band or drops to order 2, whose error control is erratic, while
/// RADAU5 (L-stable) damps the mode at any step. Above it BDF3 stays stable, and the
/// BDF/DP5 trial decides.
pub const AUTOMATIC_LIGHT_DAMPING: f64 = 0.0692;

pub(crate) struct AutomaticChoice {
    pub(crate) solver: SolverKind,
    pub(crate) switch_to_bdf: bool,
    pub(crate) reason: String,
}

/// Receives nothing: the sink of the automatic mode's trial runs.
pub(crate) struct NullSink;

impl StepSink for NullSink {
    fn on_sample(&mut self, _time: f64, _state: &[f64]) {}
}

/// The trial of a stiff-looking start: BDF, then DP5 with a step budget of
/// [`AUTOMATIC_BDF_STEP_WEIGHT`] × BDF's steps, over the first
/// [`AUTOMATIC_TRIAL_FRACTION`] of the span, into no output. Returns whether BDF won and
/// the sentence saying so; the trials' work is added to `stats`.
fn trial<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    stats: &mut StepStats,
) -> (bool, String) {
    let trial_end = time + AUTOMATIC_TRIAL_FRACTION * (end_time - time);
    let mut add = |work: &StepStats| *stats += *work;
    let span = format!("trial to t = {trial_end:.4e} s");
    let bdf_options = IntegratorOptions {
        method: Method::Bdf,
        ..*options
    };
    let bdf = match integrate_with(
        system,
        time,
        state,
        trial_end,
        &bdf_options,
        &mut NullSink,
        false,
    ) {
        Ok(run) => run.stats,
        Err(error) => return (false, format!("{span}: bdf failed ({error})")),
    };
    add(&bdf);
    let budget = (AUTOMATIC_BDF_STEP_WEIGHT * bdf.steps as f64).ceil() as usize;
    let dopri_options = IntegratorOptions {
        method: Method::DormandPrince,
        max_steps: budget.max(1),
        ..*options
    };
    match integrate_with(
        system,
        time,
        state,
        trial_end,
        &dopri_options,
        &mut NullSink,
        false,
    ) {
        Ok(run) => {
            add(&run.stats);
            let bdf_wins = budget < run.stats.steps;
            (
                bdf_wins,
                format!(
                    "{span}: bdf {} steps × {AUTOMATIC_BDF_STEP_WEIGHT} {} dopri5 {} steps",
                    bdf.steps,
                    if bdf_wins { "<" } else { ">=" },
                    run.stats.steps
                ),
            )
        }
        Err(OdeError::TooManySteps {
            stats: work,
            time: at,
            ..
        }) => {
            add(&work);
            (
                true,
                format!(
                    "{span}: bdf {} steps × {AUTOMATIC_BDF_STEP_WEIGHT} < dopri5 (over its \
                     budget of {budget} steps at t = {:.4e} s)",
                    bdf.steps, at
                ),
            )
        }
        Err(error) => (true, format!("{span}: dopri5 failed ({error})")),
    }
}

/// [`Method::Automatic`]'s choice at the start (see there).
pub(crate) fn automatic_choice<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    end_time: f64,
    options: &IntegratorOptions,
    stats: &mut StepStats,
) -> AutomaticChoice {
    let Some(reference) = system
        .reference_frequency(time, state)
        .filter(|w| w.is_finite())
    else {
        return AutomaticChoice {
            solver: SolverKind::DormandPrince,
            switch_to_bdf: false,
            reason: "dopri5: generic system (no reference frequency), RODAS4 if DP5's \
                     stiffness test fires"
                .into(),
        };
    };
    let jacobian = analytic_jacobian(system, time, state, stats);
    let radius = jacobian.as_deref().and_then(spectral_radius);
    match radius {
        Some(radius) if reference > 0.0 && radius.is_finite() => {
            let ratio = radius / reference;
            let stiff = ratio >= AUTOMATIC_STIFFNESS_RATIO;
            let ratio_text = format!(
                "stiffness ratio ρ(J)/ω_ref = {radius:.3e}/{reference:.3e} rad/s = {ratio:.3e} \
                 {} {AUTOMATIC_STIFFNESS_RATIO}",
                if stiff { ">=" } else { "<" },
            );
            let checked = stiff && system.second_order().is_some();
            let light = match (checked, jacobian.as_deref()) {
                (true, Some(jacobian)) => {
                    lightest_mode(jacobian, AUTOMATIC_LIGHT_MODE_RATIO * reference)
                }
                _ => None,
            };
            if let Some(mode) = light.filter(|mode| mode.damping < AUTOMATIC_LIGHT_DAMPING) {
                return AutomaticChoice {
                    solver: SolverKind::Radau,
                    switch_to_bdf: true,
                    reason: format!("radau5: {ratio_text}; {}", light_text(&mode)),
                };
            }
            let (bdf, trial_text) = if stiff {
                let (bdf, text) = trial(system, time, state, end_time, options, stats);
                (bdf, format!("; {text}"))
            } else {
                (false, String::new())
            };
            let light_text = match light {
                Some(mode) => format!(
                    "; lightest high mode ζ = {:.3e} >= {AUTOMATIC_LIGHT_DAMPING}",
                    mode.damping
                ),
                None if checked => {
                    format!("; no oscillatory mode at or above {AUTOMATIC_LIGHT_MODE_RATIO} ω_ref")
                }
                None => String::new(),
            };
            AutomaticChoice {
                solver: if bdf {
                    SolverKind::Bdf
                } else {
                    SolverKind::DormandPrince
                },
                switch_to_bdf: true,
                reason: format!(
                    "{}: {ratio_text}{light_text}{trial_text}",
                    if bdf { "bdf" } else { "dopri5" }
                ),
            }
        }
        _ => AutomaticChoice {
            solver: SolverKind::DormandPrince,
            switch_to_bdf: true,
            reason: format!(
                "dopri5: no stiffness ratio (ω_ref = {reference:.3e} rad/s, ρ(J) {}), BDF if \
                 DP5's stiffness test fires",
                radius.map_or("not available".to_string(), |r| format!("= {r:.3e} 1/s"))
            ),
        },
    }
}

/// The sentence of a RADAU5 choice: the mode, the rule and BDF5's unstable steps on it.
fn light_text(mode: &Mode) -> String {
    let band = bdf5_unstable_band(mode.damping).map_or(String::new(), |(low, high)| {
        format!(
            "; BDF5 unstable on it for h·ω ∈ [{low:.3}, {high:.3}], h ∈ [{:.3e}, {:.3e}] s",
            low / mode.frequency,
            high / mode.frequency
        )
    });
    format!(
        "lightest high mode (ω >= {AUTOMATIC_LIGHT_MODE_RATIO} ω_ref) ζ = {:.3e} at ω = {:.3e} \
         rad/s < {AUTOMATIC_LIGHT_DAMPING} (BDF3's stability angle){band}",
        mode.damping, mode.frequency
    )
}

/// An oscillatory mode of the Jacobian: natural frequency `|λ|` (rad/s), damping ratio
/// `−Re λ/|λ|`.
#[derive(Debug, Clone, Copy)]
struct Mode {
    frequency: f64,
    damping: f64,
}

/// The oscillatory mode (`Im λ ≠ 0`) of the row-major Jacobian with the smallest damping
/// ratio among those with `|λ| >= frequency`; `None` if there is none or the eigenvalues
/// are not finite.
fn lightest_mode(jacobian: &[f64], frequency: f64) -> Option<Mode> {
    let dim = (jacobian.len() as f64).sqrt() as usize;
    if dim == 0 || dim * dim != jacobian.len() || jacobian.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let matrix = nalgebra::DMatrix::from_row_slice(dim, dim, jacobian);
    let eigenvalues: Vec<Complex64> = matrix.complex_eigenvalues().iter().copied().collect();
    eigenvalues
        .into_iter()
        .filter(|value| value.im != 0.0 && value.norm() >= frequency && value.is_finite())
        .map(|value| Mode {
            frequency: value.norm(),
            damping: -value.re / value.norm(),
        })
        .min_by(|a, b| a.damping.total_cmp(&b.damping))
}

/// The band of `h·ω` on which BDF5 is unstable for a mode of damping ratio `damping`
/// (`hλ = hω(−ζ + i√(1 − ζ²))`), from the crossings of that ray with the boundary locus
/// `hλ(θ) = Σ_{j ≤ 5} (1 − e^{−iθ})^j / j`, `θ ∈ (0, π]`, of BDF5's stability region;
/// `None` when the ray crosses it nowhere (`ζ >= cos 51.84°`: stable at every step).
pub fn bdf5_unstable_band(damping: f64) -> Option<(f64, f64)> {
    const SAMPLES: usize = 20_000;
    let direction = Complex64::new(-damping, (1.0 - damping * damping).max(0.0).sqrt());
    // The locus rotated so that the ray is the positive real axis.
    let rotated = |theta: f64| {
        let step = Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -theta);
        let mut power = Complex64::new(1.0, 0.0);
        let mut sum = Complex64::new(0.0, 0.0);
        for j in 1..=5 {
            power *= step;
            sum += power / j as f64;
        }
        sum * direction.conj()
    };
    let mut band: Option<(f64, f64)> = None;
    // Near θ = 0 the locus is tangent to the imaginary axis (`hλ ≈ iθ − θ⁶/6`), where the
    // sign of the crossing test is rounding; the band starts far above |hλ| = 0.05.
    let start = 0.05;
    let mut previous = rotated(start);
    for k in 1..=SAMPLES {
        let theta = start + (std::f64::consts::PI - start) * k as f64 / SAMPLES as f64;
        let value = rotated(theta);
        if (previous.im < 0.0) != (value.im < 0.0) {
            let fraction = previous.im / (previous.im - value.im);
            let radius = previous.re + fraction * (value.re - previous.re);
            if radius > 0.0 {
                band = Some(band.map_or((radius, radius), |(low, high)| {
                    (low.min(radius), high.max(radius))
                }));
            }
        }
        previous = value;
    }
    band
}

/// `∂f/∂y` at `(t, y)` from the system's analytic Jacobian (row-major), counted as one
/// Jacobian evaluation; `None` if it has none.
fn analytic_jacobian<S: OdeSystem>(
    system: &mut S,
    time: f64,
    state: &[f64],
    stats: &mut StepStats,
) -> Option<Vec<f64>> {
    let dim = state.len();
    let mut jacobian = vec![0.0; dim * dim];
    if !system.jacobian(time, state, &mut jacobian) {
        return None;
    }
    stats.jacobian_calls += 1;
    Some(jacobian)
}

/// The spectral radius of the row-major Jacobian `jacobian` by power iteration from a fixed start
/// vector (deterministic): the mean growth `‖J^k x‖` over the second half of
/// [`POWER_ITERATIONS`] steps, which converges to `max|λ|` also when the dominant
/// eigenvalues are a complex pair (the norm oscillates, its mean growth does not).
fn spectral_radius(jacobian: &[f64]) -> Option<f64> {
    let dim = (jacobian.len() as f64).sqrt() as usize;
    let mut vector: Vec<f64> = (0..dim).map(|i| ((i + 1) as f64).sin()).collect();
    let mut next = vec![0.0; dim];
    let mut log_growth = 0.0;
    for iteration in 0..POWER_ITERATIONS {
        for (row, out) in next.iter_mut().enumerate() {
            *out = jacobian[row * dim..(row + 1) * dim]
                .iter()
                .zip(&vector)
                .map(|(a, x)| a * x)
                .sum();
        }
        let norm = next.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            // J x = 0 on the whole Krylov space: no eigenvalue away from zero is reached.
            return (norm == 0.0).then_some(0.0);
        }
        if iteration >= POWER_ITERATIONS / 2 {
            log_growth += norm.ln();
        }
        for (x, v) in vector.iter_mut().zip(&next) {
            *x = v / norm;
        }
    }
    Some((log_growth / (POWER_ITERATIONS - POWER_ITERATIONS / 2) as f64).exp())
}

/// The run of [`Method::Automatic`] after its `choice`, from the driver's state, through
/// `recovery`: BDF, or DP5 with its stiffness test handing over to BDF (or RODAS4 on a
/// generic system) when it fires. Returns the method that finished, when DP5 handed over
/// (s) and the choice's reason with the hand-over appended.
pub(crate) fn run_automatic<S: OdeSystem, K: StepSink>(
    choice: AutomaticChoice,
    options: &IntegratorOptions,
    (driver, recovery): (&mut Driver, &mut Recovery),
    system: &mut S,
    sink: &mut K,
    stats: &mut StepStats,
) -> Result<(SolverKind, Option<f64>, String)> {
    let mut reason = choice.reason;
    if matches!(choice.solver, SolverKind::Bdf | SolverKind::Radau) {
        let chosen = choice.solver;
        let first = run_method(chosen, options, driver, system, sink, stats, false);
        let solver = recovery.finish(first, chosen, driver, system, sink, stats)?;
        return Ok((solver, None, reason));
    }
    let dopri = SolverKind::DormandPrince;
    match run_method(dopri, options, driver, system, sink, stats, true) {
        Ok(RunEnd::Finished) => Ok((dopri, None, reason)),
        Err(error) => {
            let solver = recovery.finish(Err(error), dopri, driver, system, sink, stats)?;
            Ok((solver, None, reason))
        }
        Ok(RunEnd::Stiff) => {
            let at = driver.time;
            let implicit = if choice.switch_to_bdf {
                SolverKind::Bdf
            } else {
                SolverKind::Rodas
            };
            let first = run_method(implicit, options, driver, system, sink, stats, false);
            let target = recovery.finish(first, implicit, driver, system, sink, stats)?;
            reason.push_str(&format!(
                "; DP5's stiffness test fired (h·ρ > {STIFFNESS_THRESHOLD} on \
                 {STIFF_STEPS} steps) at t = {:.6e} s: {} for the rest",
                at,
                target.name()
            ));
            Ok((target, Some(at), reason))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{bdf5_unstable_band, lightest_mode, AUTOMATIC_LIGHT_DAMPING};

    /// On an undamped mode the band's ends are where BDF5's boundary locus crosses the
    /// imaginary axis: `Re hλ(θ) = 0`, solved here by bisection to 1e-13 (the band's
    /// linear interpolation between 20 000 samples is exact to ~1e-6; 1e-4 allowed).
    /// Those ends, 0.711 and 9.392, round to the `[0.71, 9.4]` the docs quote. The band
    /// vanishes once the mode's angle `arccos ζ` is inside BDF5's stability angle
    /// α₅ = 51.84° (Hairer & Wanner II §V.2): `cos α₅ = 0.6179`, bracketed by ±0.001.
    #[test]
    fn the_bdf5_band_spans_its_stability_angle() {
        use num_complex::Complex64;
        let locus = |theta: f64| {
            let step = Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -theta);
            (1..=5).map(|j| step.powu(j) / j as f64).sum::<Complex64>()
        };
        let mut crossings = Vec::new();
        let samples = 1000;
        for k in 0..samples {
            let span = std::f64::consts::PI - 0.05;
            let (mut a, mut b) = (
                0.05 + span * k as f64 / samples as f64,
                0.05 + span * (k + 1) as f64 / samples as f64,
            );
            if (locus(a).re < 0.0) == (locus(b).re < 0.0) {
                continue;
            }
            while b - a > 1e-13 {
                let middle = 0.5 * (a + b);
                if (locus(a).re < 0.0) == (locus(middle).re < 0.0) {
                    a = middle;
                } else {
                    b = middle;
                }
            }
            crossings.push(locus(a).im.abs());
        }
        let exact_low = crossings.iter().copied().fold(f64::INFINITY, f64::min);
        let exact_high = crossings.iter().copied().fold(0.0, f64::max);
        let (low, high) = bdf5_unstable_band(0.0).expect("undamped: a band");
        assert!((low - exact_low).abs() < 1e-4, "{low} vs {exact_low}");
        assert!((high - exact_high).abs() < 1e-4, "{high} vs {exact_high}");
        assert!((low - 0.711).abs() < 1e-3 && (high - 9.392).abs() < 1e-3);
        let (low, high) = bdf5_unstable_band(AUTOMATIC_LIGHT_DAMPING).expect("a band");
        assert!(
            low > exact_low && high < exact_high,
            "damping narrows it: {low}, {high}"
        );
        assert!(bdf5_unstable_band(0.617).is_some());
        assert!(bdf5_unstable_band(0.619).is_none());
    }

    /// `J` of two decoupled oscillators `q̈ + 2ζω q̇ + ω² q = 0`: the lightest mode above a
    /// frequency is found with its exact `ω` and `ζ` (to 1e-9 relative, the QR iteration's
    /// backward error on a 4 × 4 block-diagonal matrix).
    #[test]
    fn the_lightest_high_mode_has_the_oscillator_s_ratio() {
        let (slow, fast) = ((1.0, 0.001), (1e3, 0.02));
        let mut jacobian = vec![0.0; 16];
        for (i, (omega, zeta)) in [slow, fast].into_iter().enumerate() {
            jacobian[i * 4 + 2 + i] = 1.0;
            jacobian[(2 + i) * 4 + i] = -omega * omega;
            jacobian[(2 + i) * 4 + 2 + i] = -2.0 * zeta * omega;
        }
        let mode = lightest_mode(&jacobian, 10.0).expect("the fast mode");
        assert!((mode.frequency / 1e3 - 1.0).abs() < 1e-9, "{mode:?}");
        assert!((mode.damping / 0.02 - 1.0).abs() < 1e-9, "{mode:?}");
        let mode = lightest_mode(&jacobian, 0.5).expect("both modes");
        assert!((mode.damping / 0.001 - 1.0).abs() < 1e-9, "{mode:?}");
        assert!(lightest_mode(&jacobian, 2e3).is_none());
    }
}
