//! The analytic prediction stored next to each simulated sweep: the same linear model
//! with rigid contact (physics.md §2) through `rub_analytic` — whirl spin windows per
//! phase case, the whip frequency `W_1` that bounds the lowest whirl band from above, all
//! whip roots at onset, and the pinned ("bounce") precessions at rest. Also the rigid-
//! contact rolling orbit used as the named start state `Rolling`. No integration here.

use std::f64::consts::PI;

use rub_analytic::{
    whip_solutions, whirl_scan, ContactLaw as AnalyticContactLaw, EdgeCause, RubModel, SpinWindow,
    WhipRequest, WhipSpin, WhirlOutcome, WhirlRequest,
};
use rub_dynamics::ContactLaw;
use rub_model::System;

use crate::plan::AnalyticSettings;

/// Whirl windows at one set of contact phases.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticWhirlCase {
    /// "single contact", "in phase" or "out of phase".
    pub label: String,
    /// Contact phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// Spin windows of admissible whirl (rad/s), with their backward precessions (rad/s).
    pub windows: Vec<SpinWindow>,
    /// Backward precession `W_1` (rad/s) at the upper edge of the lowest window that ends
    /// on the friction cone (the whip frequency there); `None` if no window ends so.
    pub upper_whip_backward_precession: Option<f64>,
}

/// The whirl windows for the simulation's own linear contact stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct CompliantComparison {
    /// `k_c` (N/m) of every contact.
    pub contact_stiffness: f64,
    /// Whirl per phase case, as [`AnalyticComparison::whirl`] but with `|d_j| = C_j + N_j/k_c`.
    pub whirl: Vec<AnalyticWhirlCase>,
}

/// The analytic comparison of one grid point: rigid contact, and the simulation's linear
/// contact spring when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticComparison {
    /// `R/C` common to all contacts (dimensionless), `None` if unequal (no whirl).
    pub radius_to_clearance: Option<f64>,
    /// Searched range of backward precession `[min, max]` (rad/s).
    pub backward_precession_range: [f64; 2],
    /// Whirl per phase case (empty with unequal `R/C`), rigid contact.
    pub whirl: Vec<AnalyticWhirlCase>,
    /// The same with the simulation's linear contact stiffness (`None` when the contact
    /// law is not linear with one stiffness).
    pub compliant: Option<CompliantComparison>,
    /// The whip frequency `W_1` (rad/s, backward): the first whirl case's
    /// `upper_whip_backward_precession`, or else the lowest whip root.
    pub whip_backward_precession: Option<f64>,
    /// Backward precession of every whip solution at onset (rad/s), increasing.
    pub whip_roots: Vec<f64>,
    /// Least spin of each whip solution (rad/s), same order.
    pub whip_onset_spins: Vec<f64>,
    /// Signed precessions of the pinned system at zero spin (rad/s).
    pub pinned_precessions: Vec<f64>,
}

/// The analytic comparison or why it could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalyticOutcome {
    /// Computed.
    Computed(AnalyticComparison),
    /// The analytic solver refused the model (e.g. anisotropic supports).
    Failed {
        /// The solver's message.
        message: String,
    },
}

/// Computes the comparison for `system` over the sweep's speeds (rad/s), with rigid
/// contact and, when `compliant_stiffness` is given (see [`common_linear_stiffness`]),
/// with that linear contact spring too.
pub fn analytic_comparison(
    system: &System,
    speeds: &[f64],
    settings: &AnalyticSettings,
    compliant_stiffness: Option<f64>,
) -> AnalyticOutcome {
    match compute(system, speeds, settings, compliant_stiffness) {
        Ok(comparison) => AnalyticOutcome::Computed(comparison),
        Err(error) => AnalyticOutcome::Failed {
            message: error.to_string(),
        },
    }
}

/// The whirl windows of each phase case (empty with unequal `R/C`).
fn whirl_cases(
    model: &RubModel,
    cases: &[(String, Vec<f64>)],
    min_w: f64,
    max_w: f64,
    points: usize,
) -> rub_analytic::Result<Vec<AnalyticWhirlCase>> {
    let mut whirl = Vec::new();
    if model.common_radius_to_clearance().is_none() {
        return Ok(whirl);
    }
    for (label, phases) in cases {
        let outcome = whirl_scan(
            model,
            &WhirlRequest {
                min_backward_precession: min_w,
                max_backward_precession: max_w,
                points,
                phases: phases.clone(),
            },
        )?;
        let (windows, upper) = match outcome {
            WhirlOutcome::Solved(scan) => {
                let upper = scan
                    .bands
                    .iter()
                    .find(|band| matches!(band.upper.cause, EdgeCause::FrictionCone { .. }))
                    .map(|band| band.upper.backward_precession);
                let windows = scan
                    .bands
                    .iter()
                    .map(|band| SpinWindow {
                        min_spin: band.lower.spin,
                        max_spin: band.upper.spin,
                        min_backward_precession: band.lower.backward_precession,
                        max_backward_precession: band.upper.backward_precession,
                    })
                    .collect();
                (windows, upper)
            }
            WhirlOutcome::UnequalRadiusToClearance { .. } => (Vec::new(), None),
        };
        whirl.push(AnalyticWhirlCase {
            label: label.clone(),
            phases: phases.clone(),
            windows,
            upper_whip_backward_precession: upper,
        });
    }
    Ok(whirl)
}

/// The linear contact stiffness `k_c` (N/m) common to every contact law when each is
/// linear (`n = 1`) with the same `k`: the case the compliant analytic solver describes
/// exactly; `None` otherwise (Hertzian or unequal contacts).
pub fn common_linear_stiffness(laws: &[ContactLaw]) -> Option<f64> {
    let first = laws.first()?.normal();
    laws.iter()
        .all(|law| law.normal().exponent == 1.0 && law.normal().stiffness == first.stiffness)
        .then_some(first.stiffness)
}

fn compute(
    system: &System,
    speeds: &[f64],
    settings: &AnalyticSettings,
    compliant_stiffness: Option<f64>,
) -> rub_analytic::Result<AnalyticComparison> {
    let model = RubModel::new(system, AnalyticContactLaw::Rigid)?;
    let ratios = model.radius_to_clearance_ratios();
    let min_ratio = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let max_ratio = ratios.iter().copied().fold(0.0_f64, f64::max);
    let min_speed = speeds.iter().copied().fold(f64::INFINITY, f64::min).abs();
    let max_speed = speeds.iter().copied().fold(0.0_f64, |a, b| a.max(b.abs()));
    let min_w = settings
        .min_backward_precession
        .unwrap_or(0.5 * min_ratio * min_speed);
    let max_w = settings
        .max_backward_precession
        .unwrap_or(1.5 * max_ratio * max_speed);
    let n_c = model.n_contacts();
    let mut cases = Vec::new();
    if n_c == 1 {
        cases.push(("single contact".to_string(), vec![0.0]));
    } else {
        cases.push(("in phase".to_string(), vec![0.0; n_c]));
        let mut out_of_phase = vec![PI; n_c];
        out_of_phase[0] = 0.0;
        cases.push(("out of phase".to_string(), out_of_phase));
    }
    let radius_to_clearance = model.common_radius_to_clearance();
    let whirl = whirl_cases(&model, &cases, min_w, max_w, settings.whirl_points)?;
    // The same scan for the linear contact spring of the simulation (physics.md §2.2):
    // the analytic answer for the contact stiffness the integrator uses.
    let compliant = match compliant_stiffness {
        Some(stiffness) => {
            let compliant_model = RubModel::new(system, AnalyticContactLaw::Linear { stiffness })?;
            Some(CompliantComparison {
                contact_stiffness: stiffness,
                whirl: whirl_cases(
                    &compliant_model,
                    &cases,
                    min_w,
                    max_w,
                    settings.whirl_points,
                )?,
            })
        }
        None => None,
    };
    let whip = whip_solutions(
        &model,
        &WhipRequest {
            min_backward_precession: min_w,
            max_backward_precession: max_w,
            precession_points: settings.whip_precession_points,
            phase_points: settings.whip_phase_points,
            spin: WhipSpin::Onset,
        },
    )?;
    let whip_roots: Vec<f64> = whip
        .solutions
        .iter()
        .map(|solution| solution.forces.backward_precession)
        .collect();
    let whip_onset_spins = whip
        .solutions
        .iter()
        .map(|solution| solution.minimum_spin)
        .collect();
    let whip_backward_precession = whirl
        .first()
        .and_then(|case| case.upper_whip_backward_precession)
        .or(whip_roots.first().copied());
    Ok(AnalyticComparison {
        radius_to_clearance,
        backward_precession_range: [min_w, max_w],
        whirl,
        compliant,
        whip_backward_precession,
        whip_roots,
        whip_onset_spins,
        pinned_precessions: model.pinned_precessions(0.0)?,
    })
}

/// The rigid-contact backward rolling orbit at spin `Ω` (rad/s) with contact phases
/// `φ_j` (rad): `ω = −RCl·Ω`, `c_j = C_j e^{iφ_j}`, `A = B Z⁻¹ Bᵀ`, `f = A⁻¹ c`,
/// `q = Z(ω, Ω)⁻¹ Bᵀ f` (physics.md §2.2). Returns the physical displacement and velocity
/// in full real coordinates (`q[x] = Re`, `q[y] = y_sign·Im`, velocity from `iωq`).
pub(crate) fn rolling_orbit(
    system: &System,
    spin: f64,
    phases: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let assembly = system.coupled();
    // An anisotropic model has no circular rolling orbit: the start is the orbit of its
    // isotropic average (the caller reports the mismatch, `PlanarAssembly::
    // isotropic_average`); the integration uses the model itself.
    let form = assembly
        .isotropic_average()
        .0
        .complex_form()
        .map_err(|error| error.to_string())?;
    let real = assembly.real_form();
    let contacts = system.contacts();
    let n_c = contacts.len();
    if n_c == 0 {
        return Err("the model has no contact station: no rolling orbit".into());
    }
    let first = contacts[0].radius_to_clearance();
    // With unequal R/C no orbit rolls at every contact; the start rolls at contact 1
    // (ω = −Ω R₁/C₁) with every contact at its clearance, a valid initial condition
    // from which the integrator finds the mixed or slipping state.
    let phases: Vec<f64> = if phases.is_empty() {
        vec![0.0; n_c]
    } else if phases.len() == n_c {
        phases.to_vec()
    } else {
        return Err(format!(
            "rolling start: {} phases given, the model has {n_c} contacts",
            phases.len()
        ));
    };
    // The rigid-contact orbit of `rub_analytic` (one solution for every engine).
    let model = RubModel::from_form(form, contacts, AnalyticContactLaw::Rigid)
        .map_err(|error| error.to_string())?;
    let orbit = rub_analytic::rolling_orbit(&model, first * spin, &phases)
        .map_err(|error| error.to_string())?;
    Ok(real.physical_state(&orbit.coordinates, orbit.precession))
}

/// The minimum-norm physical displacement with relative contact displacement `d_1 =
/// perturbation` (m) along +x at contact 1 and `d_j = (1 + imperfection) perturbation` at
/// contacts 2.., zero velocity; inside the reduced space of `model` when it is reduced.
pub(crate) fn perturbed_rest(
    system: &System,
    perturbation: f64,
    imperfection: f64,
    model: &rub_dynamics::EquationsOfMotion,
) -> Result<Vec<f64>, String> {
    let real = system.coupled().real_form();
    let target: Vec<f64> = (0..system.contacts().len())
        .map(|j| {
            if j == 0 {
                perturbation
            } else {
                (1.0 + imperfection) * perturbation
            }
        })
        .collect();
    real.rest_displacement(&target, model.reduction_basis())
        .ok_or_else(|| {
            "contact maps are linearly dependent: cannot place the start perturbation".to_string()
        })
}
