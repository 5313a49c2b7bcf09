//! `[simulate] accuracy`: the relative accuracy asked of a run's answers (mean normal
//! force, mean precession, orbit radius), turned into the integrators' relative tolerance
//! by a convergence rule per method family, fitted on the work-precision data of
//! docs/validation.md ("Accuracy rule"). `relative_tolerance`, when given, overrides it.

use rub_dynamics::Method;

/// Loosest and tightest accuracy accepted: the range over which the rules' data holds
/// (docs/validation.md "Accuracy rule").
pub const ACCURACY_RANGE: (f64, f64) = (1e-5, 1e-2);

/// `relative_tolerance` when neither it nor `accuracy` is given.
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-8;

/// `absolute_tolerance_m` when it is not given (m): `1e-2 × rtol × C_min`, the
/// displacement tolerance from which each other state's follows in its own units.
pub fn default_absolute_tolerance(relative_tolerance: f64, min_clearance: f64) -> f64 {
    1e-2 * relative_tolerance * min_clearance
}

/// Loosest relative tolerance the rules give: the loosest of their data.
pub const LOOSEST_RELATIVE_TOLERANCE: f64 = 1e-3;

/// Margin between the largest error a method family was measured to make at a tolerance
/// and the accuracy it is given that tolerance for.
pub const SAFETY: f64 = 3.0;

/// The measured convergence of one method family: over flex.toml (full and reduced,
/// Ω = 5, 7, 10 rad/s) and black-case-a (whirl and whip), settled runs, the relative
/// error of mean N and of mean precession against a tight reference stayed below
/// `gain × rtol^order`. The rule inverts it with the margin [`SAFETY`]:
/// `rtol = (accuracy / (SAFETY × gain))^(1/order)`, at most
/// [`LOOSEST_RELATIVE_TOLERANCE`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccuracyRule {
    /// The methods it covers, as named in the config.
    pub family: &'static str,
    /// Largest measured `error / rtol^order`.
    pub gain: f64,
    /// The power of rtol the error follows (1: the error is proportional to rtol).
    pub order: f64,
}

impl AccuracyRule {
    /// The rule of `method`. `"automatic"` takes the strictest of its candidates (BDF,
    /// Dormand–Prince and RADAU5: BDF's gain), so the accuracy holds whichever it picks.
    pub fn of(method: Method) -> Self {
        let (family, gain, order) = match method {
            // The largest measured ratios, rounded up: BDF 34.8 (black-case-a whip,
            // precession at rtol 1e-7; over rtol <= 1e-4, the range this rule uses),
            // RADAU5 4.32 (full flex at Ω = 7, N at rtol 1e-3), RODAS4 4.78
            // (black-case-a only), Dormand–Prince 18.6 (black-case-a whirl, N at 1e-4).
            Method::Bdf => ("bdf", 35.0, 1.0),
            Method::Radau => ("radau5", 5.0, 1.0),
            Method::Rodas => ("rodas4", 5.0, 1.0),
            Method::DormandPrince => ("explicit", 20.0, 1.0),
            Method::Automatic => ("automatic", 35.0, 1.0),
            // Second order: steps ∝ rtol^(−1/3), error ∝ h² ∝ rtol^(2/3); the largest
            // measured `error / rtol^(2/3)` is 14 (black-case-a whirl, N at rtol 1e-4).
            Method::GeneralizedAlpha => ("generalized-alpha", 14.0, 2.0 / 3.0),
        };
        AccuracyRule {
            family,
            gain,
            order,
        }
    }

    /// The relative tolerance that meets `accuracy`, never looser than the loosest rtol
    /// measured (a guard: with the gains above no accuracy in the allowed range reaches it).
    pub fn relative_tolerance(&self, accuracy: f64) -> f64 {
        self.uncapped(accuracy).min(LOOSEST_RELATIVE_TOLERANCE)
    }

    /// The inverted measurement before the cap.
    fn uncapped(&self, accuracy: f64) -> f64 {
        (accuracy / (SAFETY * self.gain)).powf(1.0 / self.order)
    }

    /// The rule as recorded with a run, its numbers written out.
    pub fn describe(&self, accuracy: f64) -> String {
        let rtol = self.uncapped(accuracy);
        let rule = if self.order == 1.0 {
            format!(
                "accuracy = {accuracy:e}: relative_tolerance = accuracy / ({SAFETY} x {}) = \
                 {rtol:.3e} ({}: error <= {} x rtol measured)",
                self.gain, self.family, self.gain
            )
        } else {
            format!(
                "accuracy = {accuracy:e}: relative_tolerance = (accuracy / ({SAFETY} x {}))^{:.3} \
                 = {rtol:.3e} ({}: error <= {} x rtol^{:.3} measured)",
                self.gain,
                1.0 / self.order,
                self.family,
                self.gain,
                self.order
            )
        };
        if rtol > LOOSEST_RELATIVE_TOLERANCE {
            format!("{rule}, capped at {LOOSEST_RELATIVE_TOLERANCE:e} (the loosest measured)")
        } else {
            rule
        }
    }
}

/// The relative tolerance of a run and the rule it came from, as recorded: from
/// `relative_tolerance` when given (it wins over `accuracy`), else from `accuracy` by
/// [`AccuracyRule`], else [`DEFAULT_RELATIVE_TOLERANCE`].
pub fn resolve(
    method: Method,
    relative_tolerance: Option<f64>,
    accuracy: Option<f64>,
) -> (f64, String) {
    match (relative_tolerance, accuracy) {
        (Some(rtol), Some(accuracy)) => (
            rtol,
            format!("relative_tolerance = {rtol:e} given: it overrides accuracy = {accuracy:e}"),
        ),
        (Some(rtol), None) => (rtol, format!("relative_tolerance = {rtol:e} given")),
        (None, Some(accuracy)) => {
            let rule = AccuracyRule::of(method);
            (rule.relative_tolerance(accuracy), rule.describe(accuracy))
        }
        (None, None) => (
            DEFAULT_RELATIVE_TOLERANCE,
            format!("relative_tolerance = {DEFAULT_RELATIVE_TOLERANCE:e} (default)"),
        ),
    }
}
