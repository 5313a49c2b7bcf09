//! Dry-friction whirl: every contact rolling (physics.md §2.2, "All contacts rolling").
//!
//! Rolling at contact `j` needs `ω = −ΩR_j/|d_j|`; with rigid contacts `|d_j| = C_j`, so all
//! contacts can roll together only with equal `R/C`. Given the backward precession
//! `W = −ω` and the phases, the spin is `Ω = W·C/R` (contact 1 with a compliant
//! contact: `Ω = W|d_1|/R_1`), the forces follow from the linear kernel of
//! [`crate::model`], and the whirl is admissible iff `N_j > 0` and `|F_j| ≤ μ_j N_j` at
//! every contact. Band edges are the zeros of the cone margin
//! `m(W) = min_j (μ_j N_j − |F_j|)` (N), bracketed on the scan grid and refined by Brent.
//! This module knows nothing of whip solutions or of maps.

use crate::error::{require_precession_grid, AnalyticError, Result};
use crate::model::{ContactForces, RubModel, SpinRule, Workspace};
use crate::roots::brent;

/// A scan of whirl over backward precession at fixed phases.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlRequest {
    /// Lowest backward precession `W` scanned (rad/s), > 0.
    pub min_backward_precession: f64,
    /// Highest backward precession `W` scanned (rad/s).
    pub max_backward_precession: f64,
    /// Grid points, equally spaced, ≥ 2.
    pub points: usize,
    /// Contact phases `φ_j` (rad); `[0, 0]` in phase, `[0, π]` out of phase.
    pub phases: Vec<f64>,
}

/// Why a whirl band ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeCause {
    /// The scan range ends here; the band may continue.
    ScanLimit,
    /// `|F_j| = μ_j N_j` at this contact: whip frequency at the edge of the cone.
    FrictionCone {
        /// Contact index.
        contact: usize,
    },
    /// `N_j = 0` at this contact: it lifts off.
    NormalForce {
        /// Contact index.
        contact: usize,
    },
}

/// One edge of a whirl band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandEdge {
    /// Backward precession `W` (rad/s), refined to `1e-12` relative.
    pub backward_precession: f64,
    /// Rolling spin `Ω` at this edge (rad/s): `W·C/R` with rigid contact.
    pub spin: f64,
    /// What ends the band here.
    pub cause: EdgeCause,
}

/// A maximal interval of admissible whirl.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhirlBand {
    /// Lower edge (lowest `W`, lowest `Ω`).
    pub lower: BandEdge,
    /// Upper edge.
    pub upper: BandEdge,
}

/// Whirl at one backward precession: forces and admissibility.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlPoint {
    /// The forces (N), spin (rad/s) and phases (rad).
    pub forces: ContactForces,
    /// Friction-cone margin `μ_j N_j − |F_j|` per contact (N), ≥ 0 inside the cone.
    pub cone_margin: Vec<f64>,
    /// Friction needed to roll, `max_j |F_j|/N_j` (dimensionless); `+∞` if some `N_j ≤ 0`.
    pub required_friction: f64,
    /// `N_j > 0` and `|F_j| ≤ μ_j N_j` at every contact.
    pub admissible: bool,
    /// Largest relative spread of the per-contact rolling spins `W|d_j|/R_j` about `Ω`
    /// (dimensionless): 0 with rigid contacts and equal `R/C`; with a compliant contact,
    /// nonzero when the normal forces differ (all contacts cannot then roll exactly).
    pub rolling_spin_mismatch: f64,
}

/// A whirl scan over backward precession.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlScan {
    /// Phases `φ_j` (rad).
    pub phases: Vec<f64>,
    /// Grid of backward precession `W` (rad/s).
    pub backward_precession: Vec<f64>,
    /// Rolling spin `Ω` at each grid point (rad/s).
    pub spin: Vec<f64>,
    /// `N_j` per contact then per grid point, `[contact][point]` (N).
    pub normal_force: Vec<Vec<f64>>,
    /// `F_j`, `[contact][point]` (N).
    pub friction_force: Vec<Vec<f64>>,
    /// `μ_j N_j − |F_j|`, `[contact][point]` (N).
    pub cone_margin: Vec<Vec<f64>>,
    /// `max_j |F_j|/N_j` per point (dimensionless, `+∞` if some `N_j ≤ 0`).
    pub required_friction: Vec<f64>,
    /// Admissible at each point.
    pub admissible: Vec<bool>,
    /// Bands, with edges refined by Brent.
    pub bands: Vec<WhirlBand>,
    /// Receptance evaluations spent (grid and refinement).
    pub receptance_evaluations: u64,
}

/// Whirl is available only with equal `R/C`; otherwise this says why.
#[derive(Debug, Clone, PartialEq)]
pub enum WhirlOutcome {
    /// The scan.
    Solved(WhirlScan),
    /// Rolling at every contact needs `ω = −ΩR_j/C_j` for all `j` at once: impossible
    /// with unequal `R_j/C_j` (dimensionless, one per contact). Whip and mixed solutions
    /// still exist.
    UnequalRadiusToClearance {
        /// `R_j/C_j` per contact.
        ratios: Vec<f64>,
    },
}

impl WhirlOutcome {
    /// The scan, if whirl was possible.
    pub fn scan(&self) -> Option<&WhirlScan> {
        match self {
            WhirlOutcome::Solved(scan) => Some(scan),
            WhirlOutcome::UnequalRadiusToClearance { .. } => None,
        }
    }
}

/// A grid point exactly on an undamped natural frequency makes `Z` singular; the scan
/// then moves it by this relative amount (far below any tolerance reported).
pub(crate) const SINGULAR_NUDGE: f64 = 1e-10;

/// Kernel solve at a scan point, nudged off an exactly singular `Z` or `A` once.
pub(crate) fn scan_forces<'w>(
    model: &RubModel,
    backward_precession: f64,
    phases: &[f64],
    workspace: &'w mut Workspace,
) -> Result<&'w ContactForces> {
    match model.solve_forces_into(
        backward_precession,
        SpinRule::RollingAt(0),
        phases,
        workspace,
    ) {
        Ok(()) => {}
        Err(
            AnalyticError::SingularDynamicStiffness { .. }
            | AnalyticError::SingularContactEquations { .. },
        ) => {
            model.solve_forces_into(
                backward_precession * (1.0 + SINGULAR_NUDGE),
                SpinRule::RollingAt(0),
                phases,
                workspace,
            )?;
        }
        Err(other) => return Err(other),
    }
    Ok(&workspace.forces)
}

/// Brent tolerance on band edges, relative to `W`: well inside the 1e-9 contract.
const EDGE_RELATIVE_TOLERANCE: f64 = 1e-13;

/// Whirl at one backward precession `W` (rad/s) and phases `φ_j` (rad), reusing `workspace`.
/// Does not check equal `R/C`: the spin is that of contact 1 rolling.
pub fn whirl_point_with(
    model: &RubModel,
    backward_precession: f64,
    phases: &[f64],
    workspace: &mut Workspace,
) -> Result<WhirlPoint> {
    model.check_phases(phases)?;
    let forces = model
        .solve_forces(
            backward_precession,
            SpinRule::RollingAt(0),
            phases,
            workspace,
        )?
        .clone();
    Ok(assess(model, forces))
}

/// Whirl at one backward precession `W` (rad/s) and phases `φ_j` (rad).
pub fn whirl_point(
    model: &RubModel,
    backward_precession: f64,
    phases: &[f64],
) -> Result<WhirlPoint> {
    whirl_point_with(model, backward_precession, phases, &mut model.workspace())
}

fn assess(model: &RubModel, forces: ContactForces) -> WhirlPoint {
    let mut cone_margin = Vec::with_capacity(model.n_contacts());
    let mut required_friction = 0.0_f64;
    let mut rolling_spin_mismatch = 0.0_f64;
    for (contact_idx, contact) in model.contacts().iter().enumerate() {
        let normal = forces.normal_force[contact_idx];
        let friction = forces.friction_force[contact_idx];
        cone_margin.push(contact.friction_coefficient * normal - friction.abs());
        required_friction = if normal > 0.0 {
            required_friction.max(friction.abs() / normal)
        } else {
            f64::INFINITY
        };
        let rolling_spin = forces.backward_precession * forces.displacement_magnitude[contact_idx]
            / contact.radius;
        rolling_spin_mismatch =
            rolling_spin_mismatch.max((rolling_spin - forces.spin).abs() / forces.spin.abs());
    }
    let admissible =
        forces.normal_force.iter().all(|n| *n > 0.0) && cone_margin.iter().all(|m| *m >= 0.0);
    WhirlPoint {
        forces,
        cone_margin,
        required_friction,
        admissible,
        rolling_spin_mismatch,
    }
}

/// `min_j (μ_j N_j − |F_j|)` (N) and the contact attaining it.
fn margin(model: &RubModel, forces: &ContactForces) -> (f64, usize) {
    let mut worst = (f64::INFINITY, 0);
    for (contact_idx, contact) in model.contacts().iter().enumerate() {
        let value = contact.friction_coefficient * forces.normal_force[contact_idx]
            - forces.friction_force[contact_idx].abs();
        if value < worst.0 {
            worst = (value, contact_idx);
        }
    }
    worst
}

/// Whirl scan and bands (physics.md §2.2); answers `UnequalRadiusToClearance` when the
/// contacts cannot all roll.
pub fn whirl_scan(model: &RubModel, request: &WhirlRequest) -> Result<WhirlOutcome> {
    require_precession_grid(
        request.min_backward_precession,
        request.max_backward_precession,
        request.points,
    )?;
    model.check_phases(&request.phases)?;
    if model.common_radius_to_clearance().is_none() {
        return Ok(WhirlOutcome::UnequalRadiusToClearance {
            ratios: model.radius_to_clearance_ratios(),
        });
    }
    let n_c = model.n_contacts();
    let mut workspace = model.workspace();
    let mut scan = WhirlScan {
        phases: request.phases.clone(),
        backward_precession: Vec::with_capacity(request.points),
        spin: Vec::with_capacity(request.points),
        normal_force: vec![Vec::with_capacity(request.points); n_c],
        friction_force: vec![Vec::with_capacity(request.points); n_c],
        cone_margin: vec![Vec::with_capacity(request.points); n_c],
        required_friction: Vec::with_capacity(request.points),
        admissible: Vec::with_capacity(request.points),
        bands: Vec::new(),
        receptance_evaluations: 0,
    };
    let span = request.max_backward_precession - request.min_backward_precession;
    let mut margins = Vec::with_capacity(request.points);
    for point_idx in 0..request.points {
        let w =
            request.min_backward_precession + span * point_idx as f64 / (request.points - 1) as f64;
        let point = assess(
            model,
            scan_forces(model, w, &request.phases, &mut workspace)?.clone(),
        );
        margins.push(margin(model, &point.forces).0);
        scan.backward_precession.push(w);
        scan.spin.push(point.forces.spin);
        for contact_idx in 0..n_c {
            scan.normal_force[contact_idx].push(point.forces.normal_force[contact_idx]);
            scan.friction_force[contact_idx].push(point.forces.friction_force[contact_idx]);
            scan.cone_margin[contact_idx].push(point.cone_margin[contact_idx]);
        }
        scan.required_friction.push(point.required_friction);
        scan.admissible.push(point.admissible);
    }
    // Maximal runs of admissible points; edges refined between the last inadmissible
    // and the first admissible grid point.
    let mut point_idx = 0;
    while point_idx < request.points {
        if !scan.admissible[point_idx] {
            point_idx += 1;
            continue;
        }
        let start = point_idx;
        while point_idx + 1 < request.points && scan.admissible[point_idx + 1] {
            point_idx += 1;
        }
        let end = point_idx;
        let lower = if start == 0 {
            BandEdge {
                backward_precession: scan.backward_precession[0],
                spin: scan.spin[0],
                cause: EdgeCause::ScanLimit,
            }
        } else {
            refine_edge(
                model,
                &request.phases,
                &scan.backward_precession,
                &margins,
                start - 1,
                &mut workspace,
            )?
        };
        let upper = if end + 1 == request.points {
            BandEdge {
                backward_precession: scan.backward_precession[end],
                spin: scan.spin[end],
                cause: EdgeCause::ScanLimit,
            }
        } else {
            refine_edge(
                model,
                &request.phases,
                &scan.backward_precession,
                &margins,
                end,
                &mut workspace,
            )?
        };
        scan.bands.push(WhirlBand { lower, upper });
        point_idx += 1;
    }
    scan.receptance_evaluations = workspace.receptance_evaluations();
    Ok(WhirlOutcome::Solved(scan))
}

/// Refines the zero of the cone margin between grid points `left` and `left + 1`.
fn refine_edge(
    model: &RubModel,
    phases: &[f64],
    grid: &[f64],
    margins: &[f64],
    left: usize,
    workspace: &mut Workspace,
) -> Result<BandEdge> {
    let (a, b) = (grid[left], grid[left + 1]);
    let (fa, fb) = (margins[left], margins[left + 1]);
    let tolerance = EDGE_RELATIVE_TOLERANCE * b;
    let mut f = |w: f64| -> Result<f64> {
        let forces = scan_forces(model, w, phases, workspace)?;
        Ok(margin(model, forces).0)
    };
    let edge = if fa.is_finite() && fb.is_finite() && fa * fb <= 0.0 {
        brent(a, b, fa, fb, tolerance, &mut f)?.0
    } else {
        // A margin that is NaN (should not happen with finite forces): keep the grid point.
        if margins[left] >= 0.0 {
            a
        } else {
            b
        }
    };
    let forces = scan_forces(model, edge, phases, workspace)?;
    let (_, contact) = margin(model, forces);
    let largest = forces
        .normal_force
        .iter()
        .chain(&forces.friction_force)
        .fold(0.0_f64, |acc, v| acc.max(v.abs()));
    // At a lift-off edge N_j and F_j vanish together; at a cone edge N_j stays finite.
    let cause = if forces.normal_force[contact].abs() <= 1e-6 * largest {
        EdgeCause::NormalForce { contact }
    } else {
        EdgeCause::FrictionCone { contact }
    };
    Ok(BandEdge {
        backward_precession: edge,
        spin: forces.spin,
        cause,
    })
}

/// A scan of whirl over the phase of one contact.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseScanRequest {
    /// Precession grid and the base phases (rad).
    pub whirl: WhirlRequest,
    /// The contact whose phase is scanned over `[0, 2π)` (usually 1, the second).
    pub scanned_contact: usize,
    /// Phase grid points over `[0, 2π)`, ≥ 1.
    pub phase_points: usize,
}

/// Whirl over the relative phase: the one-parameter family of physics.md §2.2.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseScan {
    /// Scanned phase values `φ` of the scanned contact (rad).
    pub relative_phase: Vec<f64>,
    /// Backward precession grid `W` (rad/s).
    pub backward_precession: Vec<f64>,
    /// `max_j |F_j|/N_j`, row-major `[phase][W]` (dimensionless, `+∞` where some `N_j ≤ 0`).
    pub required_friction: Vec<f64>,
    /// Admissible at the model's `μ`, row-major `[phase][W]`.
    pub admissible: Vec<bool>,
    /// Refined bands at each phase.
    pub bands: Vec<Vec<WhirlBand>>,
}

/// Whirl scans over the phase of `scanned_contact`.
pub fn whirl_phase_scan(model: &RubModel, request: &PhaseScanRequest) -> Result<Option<PhaseScan>> {
    model.check_contact_index(request.scanned_contact)?;
    if request.phase_points == 0 {
        return Err(AnalyticError::OutOfRange {
            name: "phase points".into(),
            value: 0.0,
            requirement: "must be >= 1".into(),
        });
    }
    let mut out = PhaseScan {
        relative_phase: Vec::with_capacity(request.phase_points),
        backward_precession: Vec::new(),
        required_friction: Vec::new(),
        admissible: Vec::new(),
        bands: Vec::new(),
    };
    for phase_idx in 0..request.phase_points {
        let phase = std::f64::consts::TAU * phase_idx as f64 / request.phase_points as f64;
        let mut whirl = request.whirl.clone();
        whirl.phases[request.scanned_contact] = phase;
        let scan = match whirl_scan(model, &whirl)? {
            WhirlOutcome::Solved(scan) => scan,
            WhirlOutcome::UnequalRadiusToClearance { .. } => return Ok(None),
        };
        if phase_idx == 0 {
            out.backward_precession = scan.backward_precession.clone();
        }
        out.relative_phase.push(phase);
        out.required_friction
            .extend_from_slice(&scan.required_friction);
        out.admissible.extend_from_slice(&scan.admissible);
        out.bands.push(scan.bands);
    }
    Ok(Some(out))
}
