//! Dry-friction whip (every contact slipping) and mixed solutions (one contact
//! rolling, the others slipping), physics.md §2.2.
//!
//! Whip: `F_j = −μ_j N_j` at every contact; unknowns `W, φ_2…φ_n, N_1…N_n`. The normal and
//! friction forces follow linearly from `(W, φ)` through the kernel of [`crate::model`]
//! (`f = A⁻¹c`), so the problem reduces to `n` equations in `(W, φ_2…φ_n)`:
//!
//! ```text
//! g_j(W, φ) = (F_j + μ_j N_j) / (|N_j − iF_j| √(1 + μ_j²)) = 0      (sine of the angle between
//!                                                                  −N_j + iF_j and −1 − iμ_j)
//! ```
//!
//! bounded and smooth, found on a `W × φ` grid (Brent for one contact, Newton for more),
//! then kept only with `N_j > 0` and forward slip `v_j = ΩR_j − W|d_j| > 0` (physics.md §1).
//! Each kept solution is checked against the unreduced equations `A f − c = 0` with
//! `f_j = N_j(−1 − iμ_j)e^{iφ_j}`.
//!
//! Mixed: contact `r` rolls (`Ω = W|d_r|/R_r`), the others slip; at each `W` of a grid the
//! `n − 1` phases solve `g_j = 0, j ≠ r`; admissible iff `N_j > 0`, `|F_r| ≤ μ_r N_r` and
//! forward slip at the others (which needs `R_j/|d_j| > R_r/|d_r|`).
//! This module knows nothing of whirl bands or maps.

use std::f64::consts::TAU;

use crate::error::{require_precession_grid, AnalyticError, Result};
use crate::model::{ContactForces, RubModel, SpinRule, Workspace};
use crate::roots::{grid_roots, Axis, RootSearchWork, RootTolerances};

/// Which spin the whip solutions are sought at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WhipSpin {
    /// At a given spin `Ω` (rad/s); solutions without forward slip everywhere are dropped.
    Fixed(f64),
    /// At the least spin for which the solution slips forwards at every contact,
    /// `Ω = W max_j |d_j|/R_j`: the onset of whip, where it leaves whirl (one contact at
    /// zero slip). Without polar inertia whip frequencies do not depend on `Ω`, and these
    /// are the whip solutions at every spin above their `minimum_spin`.
    Onset,
}

/// A search for whip solutions.
#[derive(Debug, Clone, PartialEq)]
pub struct WhipRequest {
    /// Lowest backward precession `W` (rad/s), > 0.
    pub min_backward_precession: f64,
    /// Highest backward precession `W` (rad/s).
    pub max_backward_precession: f64,
    /// `W` grid points, ≥ 2.
    pub precession_points: usize,
    /// Grid points per relative phase over `[0, 2π)` (used with two or more contacts), ≥ 4.
    pub phase_points: usize,
    /// Spin of the search.
    pub spin: WhipSpin,
}

/// One whip solution.
#[derive(Debug, Clone, PartialEq)]
pub struct WhipSolution {
    /// Forces with `F_j = −μ_j N_j` imposed (N), phases (rad), `W` and `Ω` (rad/s).
    pub forces: ContactForces,
    /// Least spin at which this solution slips forwards at every contact,
    /// `W max_j |d_j|/R_j` (rad/s); exact for models without polar inertia.
    pub minimum_spin: f64,
    /// Slip ratio `1 − W|d_j|/(ΩR_j)` per contact (dimensionless; > 0 forward slip).
    pub slip_ratio: Vec<f64>,
    /// `max_j |(A f − c)_j| / C_j` of the unreduced equations (dimensionless).
    pub residual: f64,
}

/// Roots dropped, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rejections {
    /// Some `N_j ≤ 0` (the contact would pull).
    pub normal_force: usize,
    /// Some contact slips backwards (`v_j ≤ 0`).
    pub slip: usize,
    /// Residual of the unreduced equations above `1e-10`.
    pub residual: usize,
}

/// Whip solutions in a range of `W`.
#[derive(Debug, Clone, PartialEq)]
pub struct WhipReport {
    /// Kept solutions, by increasing `W`.
    pub solutions: Vec<WhipSolution>,
    /// Roots of the reduced equations that were dropped.
    pub rejections: Rejections,
    /// Grid evaluations, local starts and iterations.
    pub work: RootSearchWork,
}

/// Acceptance of a solution of the unreduced equations: with `W` refined to rounding and
/// the residual measured in units of the clearance, 1e-10 leaves two decades over the
/// ~1e-12 the solves reach on lightly damped models.
pub const WHIP_RESIDUAL_TOLERANCE: f64 = 1e-10;

/// Root-finding tolerances of the reduced, bounded `g`: Brent to rounding of `W`, Newton to
/// `1e-14` (near `f64` rounding of a sine), acceptance `1e-9` (a pole gives `|g| ~ 1`).
fn tolerances(
    max_backward_precession: f64,
    n_unknowns: usize,
    phases_only: bool,
) -> RootTolerances {
    let mut merge = vec![1e-8; n_unknowns];
    if !phases_only {
        merge[0] = 1e-9 * max_backward_precession;
    }
    RootTolerances {
        brent: 4.0 * f64::EPSILON * max_backward_precession,
        newton_residual: 1e-14,
        accept_residual: 1e-9,
        merge,
    }
}

/// `g_j` of the module doc, written into `out[slot]` for every contact in `contacts`.
fn friction_angle_residuals(
    model: &RubModel,
    forces: &ContactForces,
    skip: Option<usize>,
    out: &mut [f64],
) {
    let mut slot = 0;
    for (contact_idx, contact) in model.contacts().iter().enumerate() {
        if Some(contact_idx) == skip {
            continue;
        }
        let normal = forces.normal_force[contact_idx];
        let friction = forces.friction_force[contact_idx];
        let mu = contact.friction_coefficient;
        out[slot] = (friction + mu * normal) / (normal.hypot(friction) * (1.0 + mu * mu).sqrt());
        slot += 1;
    }
}

/// The kernel, with singular points turned into "undefined" for the scan.
fn forces_or_undefined<'w>(
    model: &RubModel,
    backward_precession: f64,
    rule: SpinRule,
    phases: &[f64],
    workspace: &'w mut Workspace,
) -> Result<Option<&'w ContactForces>> {
    match model.solve_forces(backward_precession, rule, phases, workspace) {
        Ok(forces) => Ok(Some(forces)),
        Err(
            AnalyticError::SingularDynamicStiffness { .. }
            | AnalyticError::SingularContactEquations { .. }
            | AnalyticError::SpinFixedPoint { .. },
        ) => Ok(None),
        Err(other) => Err(other),
    }
}

fn slip_ratios(model: &RubModel, forces: &ContactForces) -> Vec<f64> {
    model
        .contacts()
        .iter()
        .zip(&forces.displacement_magnitude)
        .map(|(contact, d)| 1.0 - forces.backward_precession * d / (forces.spin * contact.radius))
        .collect()
}

fn minimum_spin(model: &RubModel, forces: &ContactForces) -> f64 {
    model
        .contacts()
        .iter()
        .zip(&forces.displacement_magnitude)
        .fold(0.0_f64, |acc, (contact, d)| {
            acc.max(forces.backward_precession * d / contact.radius)
        })
}

/// Every whip solution with `N_j > 0` and forward slip in the requested range of `W`.
pub fn whip_solutions(model: &RubModel, request: &WhipRequest) -> Result<WhipReport> {
    require_precession_grid(
        request.min_backward_precession,
        request.max_backward_precession,
        request.precession_points,
    )?;
    let n_c = model.n_contacts();
    if n_c > 1 && request.phase_points < 4 {
        return Err(AnalyticError::OutOfRange {
            name: "phase points".into(),
            value: request.phase_points as f64,
            requirement: "must be >= 4".into(),
        });
    }
    let rule = match request.spin {
        WhipSpin::Fixed(spin) => {
            crate::error::require_positive("spin", spin)?;
            SpinRule::Fixed(spin)
        }
        WhipSpin::Onset => SpinRule::OnsetOfSlip,
    };
    let mut axes = vec![Axis {
        min: request.min_backward_precession,
        max: request.max_backward_precession,
        points: request.precession_points,
        periodic: false,
    }];
    for _ in 1..n_c {
        axes.push(Axis {
            min: 0.0,
            max: TAU,
            points: request.phase_points,
            periodic: true,
        });
    }
    let mut workspace = model.workspace();
    let mut phases = vec![0.0; n_c];
    let mut g = |x: &[f64], out: &mut [f64]| -> Result<bool> {
        phases[1..].copy_from_slice(&x[1..]);
        match forces_or_undefined(model, x[0], rule, &phases, &mut workspace)? {
            Some(forces) => {
                friction_angle_residuals(model, forces, None, out);
                Ok(true)
            }
            None => Ok(false),
        }
    };
    let (roots, work) = grid_roots(
        &axes,
        &tolerances(request.max_backward_precession, n_c, false),
        &mut g,
    )?;
    let mut report = WhipReport {
        solutions: Vec::new(),
        rejections: Rejections::default(),
        work,
    };
    let mut workspace = model.workspace();
    for root in roots {
        let mut phases = vec![0.0; n_c];
        phases[1..].copy_from_slice(&root[1..]);
        let Some(forces) = forces_or_undefined(model, root[0], rule, &phases, &mut workspace)?
        else {
            continue;
        };
        let mut forces = forces.clone();
        if forces.normal_force.iter().any(|n| *n <= 0.0) {
            report.rejections.normal_force += 1;
            continue;
        }
        for (contact_idx, contact) in model.contacts().iter().enumerate() {
            forces.friction_force[contact_idx] =
                -contact.friction_coefficient * forces.normal_force[contact_idx];
        }
        let slip_ratio = slip_ratios(model, &forces);
        // At onset the limiting contact has zero slip by construction (rounding allowed).
        let slip_floor = match request.spin {
            WhipSpin::Fixed(_) => 0.0,
            WhipSpin::Onset => -1e-12,
        };
        if slip_ratio.iter().any(|s| *s <= slip_floor) {
            report.rejections.slip += 1;
            continue;
        }
        let residual = model.contact_equation_residual(&forces)?;
        if residual > WHIP_RESIDUAL_TOLERANCE {
            report.rejections.residual += 1;
            continue;
        }
        report.solutions.push(WhipSolution {
            minimum_spin: minimum_spin(model, &forces),
            forces,
            slip_ratio,
            residual,
        });
    }
    report.solutions.sort_by(|a, b| {
        a.forces
            .backward_precession
            .total_cmp(&b.forces.backward_precession)
    });
    Ok(report)
}

/// A search for mixed solutions with one rolling contact.
#[derive(Debug, Clone, PartialEq)]
pub struct MixedRequest {
    /// The rolling contact.
    pub rolling_contact: usize,
    /// Lowest backward precession `W` (rad/s), > 0.
    pub min_backward_precession: f64,
    /// Highest backward precession `W` (rad/s).
    pub max_backward_precession: f64,
    /// `W` grid points, ≥ 2.
    pub precession_points: usize,
    /// Grid points per relative phase over `[0, 2π)`, ≥ 4.
    pub phase_points: usize,
}

/// One mixed solution at a grid `W`.
#[derive(Debug, Clone, PartialEq)]
pub struct MixedSolution {
    /// Forces (N), phases (rad), `W` and the rolling spin `Ω` (rad/s); `F_j = −μ_j N_j`
    /// imposed at the slipping contacts.
    pub forces: ContactForces,
    /// `μ_r N_r − |F_r|` at the rolling contact (N).
    pub rolling_cone_margin: f64,
    /// Slip ratio `1 − W|d_j|/(ΩR_j)` per contact (0 at the rolling one).
    pub slip_ratio: Vec<f64>,
    /// `N_j > 0` everywhere, inside the cone at the rolling contact, forward slip elsewhere.
    pub admissible: bool,
}

/// A run of grid points with an admissible mixed solution (edges at grid resolution).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedBand {
    /// Lowest admissible grid `W` (rad/s).
    pub min_backward_precession: f64,
    /// Highest admissible grid `W` (rad/s).
    pub max_backward_precession: f64,
    /// Rolling spin at the lowest (rad/s).
    pub min_spin: f64,
    /// Rolling spin at the highest (rad/s).
    pub max_spin: f64,
}

/// Mixed solutions of one rolling contact.
#[derive(Debug, Clone, PartialEq)]
pub struct MixedReport {
    /// The rolling contact.
    pub rolling_contact: usize,
    /// Every root with `N_j > 0` at every contact, by `W`.
    pub solutions: Vec<MixedSolution>,
    /// Admissible runs.
    pub bands: Vec<MixedBand>,
}

/// Mixed solutions (physics.md §2.2, "Mixed"). Needs two or more contacts.
pub fn mixed_solutions(model: &RubModel, request: &MixedRequest) -> Result<MixedReport> {
    require_precession_grid(
        request.min_backward_precession,
        request.max_backward_precession,
        request.precession_points,
    )?;
    model.check_contact_index(request.rolling_contact)?;
    let n_c = model.n_contacts();
    let mut report = MixedReport {
        rolling_contact: request.rolling_contact,
        solutions: Vec::new(),
        bands: Vec::new(),
    };
    if n_c < 2 {
        return Ok(report);
    }
    if request.phase_points < 4 {
        return Err(AnalyticError::OutOfRange {
            name: "phase points".into(),
            value: request.phase_points as f64,
            requirement: "must be >= 4".into(),
        });
    }
    let rolling = request.rolling_contact;
    let rule = SpinRule::RollingAt(rolling);
    let axes: Vec<Axis> = (1..n_c)
        .map(|_| Axis {
            min: 0.0,
            max: TAU,
            points: request.phase_points,
            periodic: true,
        })
        .collect();
    let mut tolerances = tolerances(request.max_backward_precession, n_c - 1, true);
    tolerances.brent = 4.0 * f64::EPSILON * TAU;
    let span = request.max_backward_precession - request.min_backward_precession;
    let mut workspace = model.workspace();
    let mut band_start: Option<(f64, f64)> = None;
    let mut last_admissible: Option<(f64, f64)> = None;
    for point_idx in 0..request.precession_points {
        let w = request.min_backward_precession
            + span * point_idx as f64 / (request.precession_points - 1) as f64;
        let mut phases = vec![0.0; n_c];
        let mut g = |x: &[f64], out: &mut [f64]| -> Result<bool> {
            phases[1..].copy_from_slice(x);
            match forces_or_undefined(model, w, rule, &phases, &mut workspace)? {
                Some(forces) => {
                    friction_angle_residuals(model, forces, Some(rolling), out);
                    Ok(true)
                }
                None => Ok(false),
            }
        };
        let (roots, _) = grid_roots(&axes, &tolerances, &mut g)?;
        let mut any_admissible = false;
        for root in roots {
            let mut phases = vec![0.0; n_c];
            phases[1..].copy_from_slice(&root);
            let Some(forces) = forces_or_undefined(model, w, rule, &phases, &mut workspace)? else {
                continue;
            };
            let mut forces = forces.clone();
            if forces.normal_force.iter().any(|n| *n <= 0.0) {
                continue;
            }
            for (contact_idx, contact) in model.contacts().iter().enumerate() {
                if contact_idx != rolling {
                    forces.friction_force[contact_idx] =
                        -contact.friction_coefficient * forces.normal_force[contact_idx];
                }
            }
            let contact = &model.contacts()[rolling];
            let rolling_cone_margin = contact.friction_coefficient * forces.normal_force[rolling]
                - forces.friction_force[rolling].abs();
            let mut slip_ratio = slip_ratios(model, &forces);
            slip_ratio[rolling] = 0.0;
            let admissible = rolling_cone_margin >= 0.0
                && slip_ratio
                    .iter()
                    .enumerate()
                    .all(|(contact_idx, s)| contact_idx == rolling || *s > 0.0);
            any_admissible |= admissible;
            report.solutions.push(MixedSolution {
                forces,
                rolling_cone_margin,
                slip_ratio,
                admissible,
            });
        }
        let spin = w * model.contacts()[rolling].clearance / model.contacts()[rolling].radius;
        if any_admissible {
            band_start.get_or_insert((w, spin));
            last_admissible = Some((w, spin));
        } else if let (Some(start), Some(end)) = (band_start.take(), last_admissible.take()) {
            report.bands.push(MixedBand {
                min_backward_precession: start.0,
                max_backward_precession: end.0,
                min_spin: start.1,
                max_spin: end.1,
            });
        }
    }
    if let (Some(start), Some(end)) = (band_start, last_admissible) {
        report.bands.push(MixedBand {
            min_backward_precession: start.0,
            max_backward_precession: end.0,
            min_spin: start.1,
            max_spin: end.1,
        });
    }
    Ok(report)
}
