//! `rubsim branches` on a model whose free-period whirl and whip are not circles
//! (anisotropic supports, gravity; no unbalance): the circular branches of its isotropic
//! average seed them, each carried onto the model by a homotopy in the anisotropy and
//! gravity at its seed spin and continued in spin over the range
//! ([`rub_steady::trace_autonomous`], docs/analytic.md "Periodic orbits by shooting").

use anyhow::Context;
use rub_dynamics::ContactLaw;
use rub_steady::{trace_branches, BranchRequest, PeriodicBranch, PeriodicOptions, SlipScaling};

use crate::InputError;

/// The branches found (each with its seed's text) and the seeds that gave none (why).
pub struct AutonomousBranches {
    /// Traced branches and how each was seeded.
    pub branches: Vec<(PeriodicBranch, String)>,
    /// Seeds that did not reach the model, or whose continuation failed.
    pub failed_seeds: Vec<String>,
}

/// The circular branches of `case`'s isotropic average over `range` with `laws`, each
/// seed carried onto the model with `options` and continued in spin.
pub fn trace(
    case: &rub_config::Case,
    range: (f64, f64),
    laws: &[ContactLaw],
    options: &PeriodicOptions,
    max_points: usize,
) -> anyhow::Result<AutonomousBranches> {
    let average = case.system.with_anisotropy_scaled(0.0);
    let request = BranchRequest::for_system(
        &average,
        range,
        case.regions.precession_range,
        case.regions.whip_precession_points,
        case.regions.whip_phase_points,
    )
    .map_err(|e| InputError(format!("branches (isotropic average): {e}")))?;
    let report = trace_branches(&average, laws, SlipScaling::Fixed, &request)
        .context("circular branches of the isotropic average (the seeds)")?;
    let seeded = rub_steady::trace_autonomous(&case.system, options, &report, range, max_points)
        .context("periodic orbits seeded from the isotropic average")?;
    let mut out = AutonomousBranches {
        branches: Vec::new(),
        failed_seeds: report
            .failed_seeds
            .iter()
            .map(|(seed, message)| {
                format!(
                    "{} (isotropic average): {message}",
                    crate::branches::seed_label(seed)
                )
            })
            .collect(),
    };
    for s in seeded {
        let steps = s.homotopy.as_ref().map_or(0, |h| h.steps);
        let label = format!(
            "{} of circular branch {} of the isotropic average, its orbit at {:.6} rad/s carried onto the model (homotopy in anisotropy and gravity, {steps} points)",
            crate::branches::seed_label(&s.seed),
            s.circular_branch,
            s.seed_spin
        );
        match (s.branch, s.lost) {
            (Some(branch), _) => out.branches.push((branch, label)),
            (None, lost) => out.failed_seeds.push(format!(
                "{label}: {}",
                lost.unwrap_or_else(|| "no orbit".into())
            )),
        }
    }
    Ok(out)
}
